//! Every foreign call of the performance tools, in one place: the packaged FMUs imported by the
//! `fmi` crate and called through their C ABI (fmi-sys's `Fmi2Binding`), and the hand-written C
//! plant of `perf/c/` loaded with libloading. Each `unsafe` is one call with its SAFETY line;
//! everything else in `perf` is safe Rust.

use fmi::fmi2::import::Fmi2Import;
use fmi::traits::FmiImport;
use fmi_sys::fmi2::*;
use lugre_servo::master::Slave;
use std::ffi::{CString, c_void};
use std::path::Path;
use std::ptr::{NonNull, null, null_mut};

type DoStepFn = unsafe extern "C" fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;
type SetRealFn = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Real,
) -> fmi2Status;
type GetRealFn = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *mut fmi2Real,
) -> fmi2Status;

/// An FMU's shared library, reached through its raw C ABI: the `fmi` crate unpacks the archive,
/// parses the model description and loads the library; the three calls of the hot loops are
/// kept as plain function pointers so that a step costs one indirect call.
pub struct FmuLibrary {
    /// Declared before `import` so that it is dropped first: the library file lives in the
    /// import's temporary folder.
    binding: Fmi2Binding,
    /// Owns the unpacked archive (deleted when dropped).
    _import: Fmi2Import,
    guid: CString,
    model_identifier: String,
    do_step: DoStepFn,
    set_real: SetRealFn,
    get_real: GetRealFn,
}

impl FmuLibrary {
    /// Imports the archive `fmu` (a temporary folder of its own per load, so a library this
    /// process has mapped is never overwritten) and loads the co-simulation library.
    pub fn load(fmu: &Path) -> Result<FmuLibrary, String> {
        let import = fmi::import::from_path::<Fmi2Import>(fmu)
            .map_err(|e| format!("cannot import {}: {e}", fmu.display()))?;
        let description = import.model_description();
        let id = description
            .co_simulation
            .as_ref()
            .ok_or_else(|| format!("{} is not a co-simulation FMU", fmu.display()))?
            .model_identifier
            .clone();
        let guid = CString::new(description.guid.as_str()).map_err(|e| e.to_string())?;
        let binding = FmiImport::binding(&import, &id).map_err(|e| format!("loading {id}: {e}"))?;
        let missing = |name: &str| format!("{id} does not export {name}");
        let do_step = *binding
            .fmi2DoStep
            .as_ref()
            .map_err(|_| missing("fmi2DoStep"))?;
        let set_real = *binding
            .fmi2SetReal
            .as_ref()
            .map_err(|_| missing("fmi2SetReal"))?;
        let get_real = *binding
            .fmi2GetReal
            .as_ref()
            .map_err(|_| missing("fmi2GetReal"))?;
        Ok(FmuLibrary {
            binding,
            _import: import,
            guid,
            model_identifier: id,
            do_step,
            set_real,
            get_real,
        })
    }

    pub fn model_identifier(&self) -> &str {
        &self.model_identifier
    }

    /// A co-simulation instance named `name`, logging through fmi-sys's bridge to the `log`
    /// crate (silent unless the program installs a logger).
    pub fn instantiate(&self, name: &str) -> Result<FmuInstance<'_>, String> {
        let cname = CString::new(name).map_err(|e| e.to_string())?;
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: null_mut(),
        });
        let ty = fmi2Type_fmi2CoSimulation;
        // SAFETY: valid C strings and a callback table that lives as long as the instance.
        let c = unsafe {
            self.binding.fmi2Instantiate(
                cname.as_ptr(),
                ty,
                self.guid.as_ptr(),
                null(),
                &*callbacks,
                0,
                0,
            )
        };
        if c.is_null() {
            return Err(format!(
                "{}: fmi2Instantiate({name}) returned NULL",
                self.model_identifier
            ));
        }
        Ok(FmuInstance {
            lib: self,
            c,
            _callbacks: callbacks,
            name: name.to_owned(),
        })
    }
}

/// An instance of a loaded FMU. The `raw_*` calls return the status as it is; `check` turns one
/// into an error message, and the [`Slave`] implementation does so for the master.
pub struct FmuInstance<'a> {
    lib: &'a FmuLibrary,
    c: fmi2Component,
    _callbacks: Box<fmi2CallbackFunctions>,
    name: String,
}

/// A saved FMU state (fmi2GetFMUstate), freed with the instance that made it.
pub struct FmuState(fmi2FMUstate);

impl FmuInstance<'_> {
    /// `Ok` for fmi2OK and fmi2Warning, else an error naming the call.
    pub fn check(&self, status: fmi2Status, call: &str) -> Result<(), String> {
        if status == fmi2Status_fmi2OK || status == fmi2Status_fmi2Warning {
            Ok(())
        } else {
            Err(format!("{}: {call} returned status {status}", self.name))
        }
    }

    /// setupExperiment(t0 = 0), the given Real and Integer parameters, then initialization.
    pub fn initialize(&self, reals: &[(u32, f64)], integers: &[(u32, i32)]) -> Result<(), String> {
        let b = &self.lib.binding;
        // SAFETY: a live instance; scalar arguments only.
        let s = unsafe { b.fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0) };
        self.check(s, "fmi2SetupExperiment")?;
        for &(vr, x) in reals {
            self.check(self.raw_set_real(&[vr], &[x]), "fmi2SetReal")?;
        }
        for &(vr, i) in integers {
            // SAFETY: a live instance and one-element arrays.
            let s = unsafe { b.fmi2SetInteger(self.c, &vr, 1, &i) };
            self.check(s, "fmi2SetInteger")?;
        }
        // SAFETY: a live instance.
        let s = unsafe { b.fmi2EnterInitializationMode(self.c) };
        self.check(s, "fmi2EnterInitializationMode")?;
        // SAFETY: a live instance.
        let s = unsafe { b.fmi2ExitInitializationMode(self.c) };
        self.check(s, "fmi2ExitInitializationMode")
    }

    /// fmi2Reset then [`FmuInstance::initialize`] again.
    pub fn restart(&self, reals: &[(u32, f64)], integers: &[(u32, i32)]) -> Result<(), String> {
        // SAFETY: a live instance.
        let s = unsafe { self.lib.binding.fmi2Reset(self.c) };
        self.check(s, "fmi2Reset")?;
        self.initialize(reals, integers)
    }

    /// fmi2SetReal, its status as it is.
    #[inline]
    pub fn raw_set_real(&self, vrs: &[u32], values: &[f64]) -> fmi2Status {
        let n = vrs.len().min(values.len());
        // SAFETY: both arrays hold at least n elements.
        unsafe { (self.lib.set_real)(self.c, vrs.as_ptr(), n, values.as_ptr()) }
    }

    /// fmi2GetReal, its status as it is.
    #[inline]
    pub fn raw_get_real(&self, vrs: &[u32], out: &mut [f64]) -> fmi2Status {
        let n = vrs.len().min(out.len());
        // SAFETY: both arrays hold at least n elements.
        unsafe { (self.lib.get_real)(self.c, vrs.as_ptr(), n, out.as_mut_ptr()) }
    }

    /// fmi2DoStep (noSetFMUStatePriorToCurrentPoint true), its status as it is.
    #[inline]
    pub fn raw_do_step(&self, t: f64, h: f64) -> fmi2Status {
        // SAFETY: a live instance; scalar arguments only.
        unsafe { (self.lib.do_step)(self.c, t, h, 1) }
    }

    pub fn get_state(&self) -> Result<FmuState, String> {
        let mut s: fmi2FMUstate = null_mut();
        // SAFETY: a live instance and a valid out-pointer.
        let status = unsafe { self.lib.binding.fmi2GetFMUstate(self.c, &mut s) };
        self.check(status, "fmi2GetFMUstate")?;
        Ok(FmuState(s))
    }

    #[inline]
    pub fn set_state(&self, state: &FmuState) -> fmi2Status {
        // SAFETY: a live instance and a state it made (states are only made by get_state).
        unsafe { self.lib.binding.fmi2SetFMUstate(self.c, state.0) }
    }

    /// Frees states made by this instance.
    pub fn free_states(&self, states: Vec<FmuState>) {
        for mut s in states {
            // SAFETY: a state this instance made, freed once (the Vec is consumed).
            unsafe { self.lib.binding.fmi2FreeFMUstate(self.c, &mut s.0) };
        }
    }
}

/// The raw instance in the one Gauss-Seidel master; an error message is made only on failure,
/// so the loop allocates nothing while the FMUs succeed.
impl Slave for FmuInstance<'_> {
    #[inline]
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), String> {
        self.check(self.raw_get_real(vrs, out), "fmi2GetReal")
    }

    #[inline]
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        self.check(self.raw_set_real(vrs, values), "fmi2SetReal")
    }

    #[inline]
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        self.check(self.raw_do_step(t, h), "fmi2DoStep")
            .map_err(|e| format!("{e} at t = {t}"))
    }
}

impl Drop for FmuInstance<'_> {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { self.lib.binding.fmi2FreeInstance(self.c) };
    }
}

/// The C plant of `perf/c/lugre_plant.c`, loaded from the shared library the harness built.
pub struct CPlantLibrary {
    _lib: libloading::Library,
    new: extern "C" fn(*const f64, u32) -> *mut c_void,
    free: extern "C" fn(*mut c_void),
    reset: extern "C" fn(*mut c_void),
    state: extern "C" fn(*const c_void, *mut f64),
    step_rodas4: extern "C" fn(*mut c_void, f64, f64, f64, *mut u32) -> i32,
    step_first_order: extern "C" fn(*mut c_void, f64, f64, f64, u32) -> i32,
}

impl CPlantLibrary {
    pub fn load(path: &Path) -> Result<CPlantLibrary, String> {
        // SAFETY: the library is perf/c/lugre_plant.c, which has no initialisers.
        let lib = unsafe { libloading::Library::new(path) }
            .map_err(|e| format!("dlopen {}: {e}", path.display()))?;
        macro_rules! sym {
            ($name:literal) => {
                // SAFETY: the type is the C declaration of that symbol in perf/c/lugre_plant.c.
                *unsafe { lib.get(concat!($name, "\0").as_bytes()) }
                    .map_err(|e| format!("{}: {e}", $name))?
            };
        }
        Ok(CPlantLibrary {
            new: sym!("lp_new"),
            free: sym!("lp_free"),
            reset: sym!("lp_reset"),
            state: sym!("lp_state"),
            step_rodas4: sym!("lp_step_rodas4"),
            step_first_order: sym!("lp_step_first_order"),
            _lib: lib,
        })
    }

    /// A plant with the parameters in the order of lugre_plant.c's enum (see
    /// `driver::c_params`).
    pub fn plant(&self, params: &[f64]) -> Result<CPlant<'_>, String> {
        let p = (self.new)(params.as_ptr(), params.len() as u32);
        let p = NonNull::new(p).ok_or("lp_new refused the parameters")?;
        Ok(CPlant { lib: self, p })
    }
}

/// One C plant; the pointer is only ever passed back to the library that made it.
pub struct CPlant<'a> {
    lib: &'a CPlantLibrary,
    p: NonNull<c_void>,
}

impl CPlant<'_> {
    /// RODAS4 over [t, t + h]; the integrator steps it took, or the C error code.
    #[inline]
    pub fn step_rodas4(&mut self, t: f64, h: f64, u: f64) -> Result<u32, i32> {
        let mut substeps = 0u32;
        match (self.lib.step_rodas4)(self.p.as_ptr(), t, h, u, &mut substeps) {
            0 => Ok(substeps),
            rc => Err(rc),
        }
    }

    /// The first-order scheme with `n` substeps over [t, t + h].
    #[inline]
    pub fn step_first_order(&mut self, t: f64, h: f64, u: f64, n: u32) -> Result<(), i32> {
        match (self.lib.step_first_order)(self.p.as_ptr(), t, h, u, n) {
            0 => Ok(()),
            rc => Err(rc),
        }
    }

    #[inline]
    pub fn state(&self) -> [f64; 3] {
        let mut y = [0.0; 3];
        (self.lib.state)(self.p.as_ptr(), y.as_mut_ptr());
        y
    }

    pub fn reset(&mut self) {
        (self.lib.reset)(self.p.as_ptr());
    }
}

impl Drop for CPlant<'_> {
    fn drop(&mut self) {
        (self.lib.free)(self.p.as_ptr());
    }
}
