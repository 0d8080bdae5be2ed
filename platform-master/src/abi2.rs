//! The FMI 2.0 C API of a loaded binary (fmi-sys's bindings, loaded with dlopen/LoadLibrary):
//! the thin unsafe layer of this master.

use crate::slave::{Exchange, Interface, Parameter, Slave, Values};
use fmi2_slave::sys::{self, Fmi2Binding, fmi2Component, fmi2FMUstate, fmi2Status};
use std::ffi::{CString, c_void};
use std::path::Path;

unsafe extern "C" {
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    // SAFETY: calloc of the C runtime, as FMI 2.0 asks of allocateMemory.
    unsafe { calloc(n, size) }
}

unsafe extern "C" fn release(p: *mut c_void) {
    // SAFETY: p came from `allocate` (or is null), as FMI 2.0 guarantees of freeMemory.
    unsafe { free(p) }
}

fn callbacks() -> Box<sys::fmi2CallbackFunctions> {
    Box::new(sys::fmi2CallbackFunctions {
        logger: Some(sys::logger::callback_logger_handler),
        allocateMemory: Some(allocate),
        freeMemory: Some(release),
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    })
}

/// An instance of an FMI 2.0 binary, co-simulation or model exchange; freed, and the library unloaded, on drop.
pub struct Instance {
    name: String,
    lib: Fmi2Binding,
    c: fmi2Component,
    /// FMI 2.0 lets the FMU keep the pointer for the instance's life: dropped after it.
    _callbacks: Box<sys::fmi2CallbackFunctions>,
}

fn check(name: &str, call: &str, status: fmi2Status) -> Result<(), String> {
    if status == sys::fmi2Status_fmi2OK {
        Ok(())
    } else {
        Err(format!("{name}: {call} answered status {status}"))
    }
}

impl Instance {
    /// Loads `library`, instantiates it for `interface` as `name` with the GUID `guid`, sets
    /// `params` and initializes it at t = 0.
    pub fn start(
        library: &Path,
        name: &str,
        guid: &str,
        params: &[Parameter],
        interface: Interface,
    ) -> Result<Instance, String> {
        // SAFETY: loading an FMU binary runs no initialisation code beyond its runtime's.
        let lib = unsafe { Fmi2Binding::new(library) }
            .map_err(|e| format!("cannot load {}: {e}", library.display()))?;
        let c_name = CString::new(name).map_err(|e| e.to_string())?;
        let c_guid = CString::new(guid).map_err(|e| e.to_string())?;
        let functions = callbacks();
        // SAFETY: the arguments are NUL-terminated strings and callbacks valid for the process.
        let c = unsafe {
            lib.fmi2Instantiate(
                c_name.as_ptr(),
                match interface {
                    Interface::CoSimulation => sys::fmi2Type_fmi2CoSimulation,
                    Interface::ModelExchange => sys::fmi2Type_fmi2ModelExchange,
                },
                c_guid.as_ptr(),
                c"".as_ptr(),
                &*functions,
                0,
                0,
            )
        };
        if c.is_null() {
            return Err(format!("{name}: fmi2Instantiate failed"));
        }
        let inst = Instance {
            name: name.to_owned(),
            lib,
            c,
            _callbacks: functions,
        };
        // SAFETY: `c` is the live instance; no tolerance, start 0, no stop time.
        let s = unsafe { inst.lib.fmi2SetupExperiment(inst.c, 0, 0.0, 0.0, 0, 0.0) };
        check(name, "fmi2SetupExperiment", s)?;
        for p in params {
            // SAFETY: one value reference and one value, on the live instance.
            let (call, s) = unsafe {
                match *p {
                    Parameter::Integer(vr, v) => (
                        "fmi2SetInteger",
                        inst.lib.fmi2SetInteger(inst.c, &vr, 1, &v),
                    ),
                    Parameter::Enumeration(vr, v) => (
                        "fmi2SetInteger",
                        inst.lib.fmi2SetInteger(inst.c, &vr, 1, &(v as i32)),
                    ),
                    Parameter::Real(vr, v) => {
                        ("fmi2SetReal", inst.lib.fmi2SetReal(inst.c, &vr, 1, &v))
                    }
                }
            };
            check(name, call, s)?;
        }
        // SAFETY: the live instance, in the order the standard defines.
        let s = unsafe { inst.lib.fmi2EnterInitializationMode(inst.c) };
        check(name, "fmi2EnterInitializationMode", s)?;
        // SAFETY: as above.
        let s = unsafe { inst.lib.fmi2ExitInitializationMode(inst.c) };
        check(name, "fmi2ExitInitializationMode", s)?;
        Ok(inst)
    }
}

impl Values for Instance {
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), String> {
        assert_eq!(vrs.len(), out.len());
        // SAFETY: both arrays hold vrs.len() elements.
        let s = unsafe {
            self.lib
                .fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        };
        check(&self.name, "fmi2GetReal", s)
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: both arrays hold vrs.len() elements.
        let s = unsafe {
            self.lib
                .fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        };
        check(&self.name, "fmi2SetReal", s)
    }
}

impl Slave for Instance {
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        // SAFETY: the live instance.
        let s = unsafe { self.lib.fmi2DoStep(self.c, t, h, 1) };
        check(&self.name, &format!("fmi2DoStep at t = {t}"), s)
    }

    fn serialize_state(&mut self) -> Result<Vec<u8>, String> {
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: a null state asks the FMU for a new one.
        let s = unsafe { self.lib.fmi2GetFMUstate(self.c, &mut state) };
        check(&self.name, "fmi2GetFMUstate", s)?;
        let mut size = 0usize;
        // SAFETY: `state` is the FMU's state of this instance.
        let s = unsafe {
            self.lib
                .fmi2SerializedFMUstateSize(self.c, state, &mut size)
        };
        let result = check(&self.name, "fmi2SerializedFMUstateSize", s).and_then(|()| {
            let mut bytes = vec![0u8; size];
            // SAFETY: `bytes` holds the `size` bytes the FMU asked for.
            let s = unsafe {
                self.lib
                    .fmi2SerializeFMUstate(self.c, state, bytes.as_mut_ptr().cast(), size)
            };
            check(&self.name, "fmi2SerializeFMUstate", s).map(|()| bytes)
        });
        // SAFETY: the state is the FMU's, freed once.
        let s = unsafe { self.lib.fmi2FreeFMUstate(self.c, &mut state) };
        check(&self.name, "fmi2FreeFMUstate", s)?;
        result
    }

    fn restore_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: `bytes` is read for its length only.
        let s = unsafe {
            self.lib
                .fmi2DeSerializeFMUstate(self.c, bytes.as_ptr().cast(), bytes.len(), &mut state)
        };
        check(&self.name, "fmi2DeSerializeFMUstate", s)?;
        // SAFETY: `state` is the one just deserialized.
        let s = unsafe { self.lib.fmi2SetFMUstate(self.c, state) };
        let set = check(&self.name, "fmi2SetFMUstate", s);
        // SAFETY: the state is the FMU's, freed once.
        let s = unsafe { self.lib.fmi2FreeFMUstate(self.c, &mut state) };
        set.and(check(&self.name, "fmi2FreeFMUstate", s))
    }
}

impl Exchange for Instance {
    fn set_time(&mut self, t: f64) -> Result<(), String> {
        // SAFETY: the live instance.
        let s = unsafe { self.lib.fmi2SetTime(self.c, t) };
        check(&self.name, "fmi2SetTime", s)
    }

    fn set_states(&mut self, x: &[f64]) -> Result<(), String> {
        // SAFETY: `x` holds x.len() elements.
        let s = unsafe {
            self.lib
                .fmi2SetContinuousStates(self.c, x.as_ptr(), x.len())
        };
        check(&self.name, "fmi2SetContinuousStates", s)
    }

    fn states(&mut self, x: &mut [f64]) -> Result<(), String> {
        // SAFETY: `x` holds x.len() writable elements.
        let s = unsafe {
            self.lib
                .fmi2GetContinuousStates(self.c, x.as_mut_ptr(), x.len())
        };
        check(&self.name, "fmi2GetContinuousStates", s)
    }

    fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), String> {
        // SAFETY: `dx` holds dx.len() writable elements.
        let s = unsafe {
            self.lib
                .fmi2GetDerivatives(self.c, dx.as_mut_ptr(), dx.len())
        };
        check(&self.name, "fmi2GetDerivatives", s)
    }

    fn enter_event_mode(&mut self) -> Result<(), String> {
        // SAFETY: the live instance.
        let s = unsafe { self.lib.fmi2EnterEventMode(self.c) };
        check(&self.name, "fmi2EnterEventMode", s)
    }

    fn event_iteration(&mut self) -> Result<Option<f64>, String> {
        loop {
            let mut info = sys::fmi2EventInfo {
                newDiscreteStatesNeeded: 0,
                terminateSimulation: 0,
                nominalsOfContinuousStatesChanged: 0,
                valuesOfContinuousStatesChanged: 0,
                nextEventTimeDefined: 0,
                nextEventTime: 0.0,
            };
            // SAFETY: the live instance and a writable event info.
            let s = unsafe { self.lib.fmi2NewDiscreteStates(self.c, &mut info) };
            check(&self.name, "fmi2NewDiscreteStates", s)?;
            if info.terminateSimulation != 0 {
                return Err(format!(
                    "{}: fmi2NewDiscreteStates asked to terminate",
                    self.name
                ));
            }
            if info.newDiscreteStatesNeeded == 0 {
                // SAFETY: the live instance, in event mode.
                let s = unsafe { self.lib.fmi2EnterContinuousTimeMode(self.c) };
                check(&self.name, "fmi2EnterContinuousTimeMode", s)?;
                return Ok((info.nextEventTimeDefined != 0).then_some(info.nextEventTime));
            }
        }
    }

    fn completed_integrator_step(&mut self) -> Result<(), String> {
        let (mut enter, mut terminate) = (0, 0);
        // SAFETY: the live instance and two writable flags.
        let s = unsafe {
            self.lib
                .fmi2CompletedIntegratorStep(self.c, 1, &mut enter, &mut terminate)
        };
        check(&self.name, "fmi2CompletedIntegratorStep", s)?;
        if enter != 0 || terminate != 0 {
            return Err(format!(
                "{}: fmi2CompletedIntegratorStep asked for an event or to terminate",
                self.name
            ));
        }
        Ok(())
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: the live instance, freed once; the library outlives the call.
        unsafe {
            self.lib.fmi2Terminate(self.c);
            self.lib.fmi2FreeInstance(self.c);
        }
    }
}
