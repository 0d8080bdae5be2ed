//! Every foreign call of the performance tools, in one place: the packaged FMUs loaded from
//! their archives with `dlopen` (fmi-sys's `Fmi2Binding`) and called through their C ABI, and
//! the hand-written C plant of `bench/c/` loaded with libloading. Each `unsafe` is one call with
//! its SAFETY line; everything else in `perf` is safe Rust.

use fmi_sys::fmi2::*;
use std::ffi::{CString, c_void};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::ptr::{NonNull, null, null_mut};
use std::sync::atomic::{AtomicUsize, Ordering};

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

/// An FMU's shared library, extracted from its .fmu archive and loaded.
pub struct FmuLibrary {
    binding: Fmi2Binding,
    guid: CString,
    model_identifier: String,
    do_step: DoStepFn,
    set_real: SetRealFn,
    get_real: GetRealFn,
}

/// Reads one entry of a zip archive.
fn read_entry(zip: &mut zip::ZipArchive<std::fs::File>, name: &str) -> Result<Vec<u8>, String> {
    let mut entry = zip.by_name(name).map_err(|e| format!("{name}: {e}"))?;
    let mut bytes = Vec::new();
    entry
        .read_to_end(&mut bytes)
        .map_err(|e| format!("{name}: {e}"))?;
    Ok(bytes)
}

/// The value of `attr="..."` in the first tag of `xml` that has it.
fn attribute<'a>(xml: &'a str, attr: &str) -> Option<&'a str> {
    let key = format!(" {attr}=\"");
    let start = xml.find(&key)? + key.len();
    let len = xml[start..].find('"')?;
    Some(&xml[start..start + len])
}

impl FmuLibrary {
    /// Opens the archive `fmu`, reads the GUID and model identifier from its
    /// modelDescription.xml, writes `binaries/linux64/<id>.so` under `work_dir` (a new file per
    /// load: a library mapped by this process is never overwritten) and loads it.
    pub fn load(fmu: &Path, work_dir: &Path) -> Result<FmuLibrary, String> {
        static LOADS: AtomicUsize = AtomicUsize::new(0);
        let file =
            std::fs::File::open(fmu).map_err(|e| format!("cannot open {}: {e}", fmu.display()))?;
        let mut zip = zip::ZipArchive::new(file).map_err(|e| format!("{}: {e}", fmu.display()))?;
        let xml = String::from_utf8(read_entry(&mut zip, "modelDescription.xml")?)
            .map_err(|e| format!("modelDescription.xml: {e}"))?;
        let guid = attribute(&xml, "guid").ok_or("modelDescription.xml has no guid")?;
        let id = attribute(
            &xml[xml.find("<CoSimulation").unwrap_or(0)..],
            "modelIdentifier",
        )
        .ok_or("modelDescription.xml has no CoSimulation modelIdentifier")?
        .to_owned();
        let so = read_entry(&mut zip, &format!("binaries/linux64/{id}.so"))?;
        std::fs::create_dir_all(work_dir)
            .map_err(|e| format!("cannot create {}: {e}", work_dir.display()))?;
        let n = LOADS.fetch_add(1, Ordering::Relaxed);
        let path: PathBuf = work_dir.join(format!("{id}-{}-{n}.so", std::process::id()));
        std::fs::write(&path, so).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        // SAFETY: the library is one of this project's FMUs, whose initialisers have no preconditions.
        let binding = unsafe { Fmi2Binding::new(&path) }
            .map_err(|e| format!("dlopen {}: {e}", path.display()))?;
        // The mapping stays valid; the file is not needed any more.
        let _ = std::fs::remove_file(&path);
        let missing = |name: &str| format!("{id}.so does not export {name}");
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
            guid: CString::new(guid).map_err(|e| e.to_string())?,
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

/// An instance of a loaded FMU. Status codes are returned as they are, so that the hot loops
/// make no allocation; `check` turns one into an error message.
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
            self.check(self.set_real(&[vr], &[x]), "fmi2SetReal")?;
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

    #[inline]
    pub fn set_real(&self, vrs: &[u32], values: &[f64]) -> fmi2Status {
        let n = vrs.len().min(values.len());
        // SAFETY: both arrays hold at least n elements.
        unsafe { (self.lib.set_real)(self.c, vrs.as_ptr(), n, values.as_ptr()) }
    }

    #[inline]
    pub fn get_real(&self, vrs: &[u32], out: &mut [f64]) -> fmi2Status {
        let n = vrs.len().min(out.len());
        // SAFETY: both arrays hold at least n elements.
        unsafe { (self.lib.get_real)(self.c, vrs.as_ptr(), n, out.as_mut_ptr()) }
    }

    #[inline]
    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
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

impl Drop for FmuInstance<'_> {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { self.lib.binding.fmi2FreeInstance(self.c) };
    }
}

/// The C plant of `bench/c/lugre_plant.c`, loaded from the shared library the harness built.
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
        // SAFETY: the library is bench/c/lugre_plant.c, which has no initialisers.
        let lib = unsafe { libloading::Library::new(path) }
            .map_err(|e| format!("dlopen {}: {e}", path.display()))?;
        macro_rules! sym {
            ($name:literal) => {
                // SAFETY: the type is the C declaration of that symbol in bench/c/lugre_plant.c.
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
    /// [`crate::perf::driver::c_params`]).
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
