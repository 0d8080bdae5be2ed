//! The FMI 3.0 C API of a loaded binary (fmi-sys's bindings, loaded with dlopen/LoadLibrary):
//! the thin unsafe layer of this master.

use crate::slave::{Exchange, Interface, Parameter, Slave, Values};
use fmi3_slave::sys::{
    self, Fmi3Binding, fmi3FMUState, fmi3Instance, fmi3InstanceEnvironment, fmi3Status, fmi3String,
};
use std::ffi::{CStr, CString};
use std::path::Path;

/// The FMU's log on standard error.
unsafe extern "C" fn log_message(
    _env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: the FMU passes NUL-terminated strings valid for the call (category may be null).
    let (category, message) = unsafe {
        (
            if category.is_null() {
                "".into()
            } else {
                CStr::from_ptr(category).to_string_lossy()
            },
            CStr::from_ptr(message).to_string_lossy(),
        )
    };
    eprintln!("FMU log (status {status}, {category}): {message}");
}

/// An instance of an FMI 3.0 binary, co-simulation or model exchange; freed, and the library unloaded, on drop.
pub struct Instance {
    name: String,
    lib: Fmi3Binding,
    c: fmi3Instance,
}

fn check(name: &str, call: &str, status: fmi3Status) -> Result<(), String> {
    if status == sys::fmi3Status_fmi3OK {
        Ok(())
    } else {
        Err(format!("{name}: {call} answered status {status}"))
    }
}

impl Instance {
    /// Loads `library`, instantiates it for `interface` as `name` with the instantiation token
    /// `token`, sets `params` and initializes it at t = 0.
    pub fn start(
        library: &Path,
        name: &str,
        token: &str,
        params: &[Parameter],
        interface: Interface,
    ) -> Result<Instance, String> {
        // SAFETY: loading an FMU binary runs no initialisation code beyond its runtime's.
        let lib = unsafe { Fmi3Binding::new(library) }
            .map_err(|e| format!("cannot load {}: {e}", library.display()))?;
        let c_name = CString::new(name).map_err(|e| e.to_string())?;
        let c_token = CString::new(token).map_err(|e| e.to_string())?;
        let c = match interface {
            // SAFETY: NUL-terminated strings, no intermediate variables, a callback valid for
            // the process.
            Interface::CoSimulation => unsafe {
                lib.fmi3InstantiateCoSimulation(
                    c_name.as_ptr(),
                    c_token.as_ptr(),
                    c"".as_ptr(),
                    false,
                    false,
                    false,
                    false,
                    std::ptr::null(),
                    0,
                    std::ptr::null_mut(),
                    Some(log_message),
                    None,
                )
            },
            // SAFETY: as above.
            Interface::ModelExchange => unsafe {
                lib.fmi3InstantiateModelExchange(
                    c_name.as_ptr(),
                    c_token.as_ptr(),
                    c"".as_ptr(),
                    false,
                    false,
                    std::ptr::null_mut(),
                    Some(log_message),
                )
            },
        };
        if c.is_null() {
            return Err(format!("{name}: fmi3Instantiate ({interface:?}) failed"));
        }
        let inst = Instance {
            name: name.to_owned(),
            lib,
            c,
        };
        for p in params {
            // SAFETY: one value reference and one value, on the live instance.
            let (call, s) = unsafe {
                match *p {
                    Parameter::Integer(vr, v) => {
                        ("fmi3SetInt32", inst.lib.fmi3SetInt32(inst.c, &vr, 1, &v, 1))
                    }
                    Parameter::Enumeration(vr, v) => {
                        ("fmi3SetInt64", inst.lib.fmi3SetInt64(inst.c, &vr, 1, &v, 1))
                    }
                    Parameter::Real(vr, v) => (
                        "fmi3SetFloat64",
                        inst.lib.fmi3SetFloat64(inst.c, &vr, 1, &v, 1),
                    ),
                }
            };
            check(name, call, s)?;
        }
        // SAFETY: the live instance; no tolerance, start 0, no stop time.
        let s = unsafe {
            inst.lib
                .fmi3EnterInitializationMode(inst.c, false, 0.0, 0.0, false, 0.0)
        };
        check(name, "fmi3EnterInitializationMode", s)?;
        // SAFETY: as above.
        let s = unsafe { inst.lib.fmi3ExitInitializationMode(inst.c) };
        check(name, "fmi3ExitInitializationMode", s)?;
        Ok(inst)
    }
}

impl Values for Instance {
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), String> {
        assert_eq!(vrs.len(), out.len());
        // SAFETY: both arrays hold vrs.len() elements.
        let s = unsafe {
            self.lib
                .fmi3GetFloat64(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len())
        };
        check(&self.name, "fmi3GetFloat64", s)
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: both arrays hold vrs.len() elements.
        let s = unsafe {
            self.lib.fmi3SetFloat64(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        };
        check(&self.name, "fmi3SetFloat64", s)
    }
}

impl Slave for Instance {
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        let (mut event, mut terminate, mut early) = (false, false, false);
        let mut last = 0.0;
        // SAFETY: the live instance and four outputs of the types the API defines.
        let s = unsafe {
            self.lib.fmi3DoStep(
                self.c,
                t,
                h,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        check(&self.name, &format!("fmi3DoStep at t = {t}"), s)?;
        if terminate || early {
            return Err(format!(
                "{}: fmi3DoStep at t = {t} ended early or asked to terminate",
                self.name
            ));
        }
        Ok(())
    }

    fn serialize_state(&mut self) -> Result<Vec<u8>, String> {
        let mut state: fmi3FMUState = std::ptr::null_mut();
        // SAFETY: a null state asks the FMU for a new one.
        let s = unsafe { self.lib.fmi3GetFMUState(self.c, &mut state) };
        check(&self.name, "fmi3GetFMUState", s)?;
        let mut size = 0usize;
        // SAFETY: `state` is the FMU's state of this instance.
        let s = unsafe {
            self.lib
                .fmi3SerializedFMUStateSize(self.c, state, &mut size)
        };
        let result = check(&self.name, "fmi3SerializedFMUStateSize", s).and_then(|()| {
            let mut bytes = vec![0u8; size];
            // SAFETY: `bytes` holds the `size` bytes the FMU asked for.
            let s = unsafe {
                self.lib
                    .fmi3SerializeFMUState(self.c, state, bytes.as_mut_ptr(), size)
            };
            check(&self.name, "fmi3SerializeFMUState", s).map(|()| bytes)
        });
        // SAFETY: the state is the FMU's, freed once.
        let s = unsafe { self.lib.fmi3FreeFMUState(self.c, &mut state) };
        check(&self.name, "fmi3FreeFMUState", s)?;
        result
    }

    fn restore_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        let mut state: fmi3FMUState = std::ptr::null_mut();
        // SAFETY: `bytes` is read for its length only.
        let s = unsafe {
            self.lib
                .fmi3DeserializeFMUState(self.c, bytes.as_ptr(), bytes.len(), &mut state)
        };
        check(&self.name, "fmi3DeserializeFMUState", s)?;
        // SAFETY: `state` is the one just deserialized.
        let s = unsafe { self.lib.fmi3SetFMUState(self.c, state) };
        let set = check(&self.name, "fmi3SetFMUState", s);
        // SAFETY: the state is the FMU's, freed once.
        let s = unsafe { self.lib.fmi3FreeFMUState(self.c, &mut state) };
        set.and(check(&self.name, "fmi3FreeFMUState", s))
    }
}

impl Exchange for Instance {
    fn set_time(&mut self, t: f64) -> Result<(), String> {
        // SAFETY: the live instance.
        let s = unsafe { self.lib.fmi3SetTime(self.c, t) };
        check(&self.name, "fmi3SetTime", s)
    }

    fn set_states(&mut self, x: &[f64]) -> Result<(), String> {
        // SAFETY: `x` holds x.len() elements.
        let s = unsafe {
            self.lib
                .fmi3SetContinuousStates(self.c, x.as_ptr(), x.len())
        };
        check(&self.name, "fmi3SetContinuousStates", s)
    }

    fn states(&mut self, x: &mut [f64]) -> Result<(), String> {
        // SAFETY: `x` holds x.len() writable elements.
        let s = unsafe {
            self.lib
                .fmi3GetContinuousStates(self.c, x.as_mut_ptr(), x.len())
        };
        check(&self.name, "fmi3GetContinuousStates", s)
    }

    fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), String> {
        // SAFETY: `dx` holds dx.len() writable elements.
        let s = unsafe {
            self.lib
                .fmi3GetContinuousStateDerivatives(self.c, dx.as_mut_ptr(), dx.len())
        };
        check(&self.name, "fmi3GetContinuousStateDerivatives", s)
    }

    fn enter_event_mode(&mut self) -> Result<(), String> {
        // SAFETY: the live instance.
        let s = unsafe { self.lib.fmi3EnterEventMode(self.c) };
        check(&self.name, "fmi3EnterEventMode", s)
    }

    fn event_iteration(&mut self) -> Result<Option<f64>, String> {
        loop {
            let (mut needed, mut terminate, mut nominals, mut values) =
                (false, false, false, false);
            let (mut defined, mut next) = (false, 0.0);
            // SAFETY: the live instance and six writable outputs of the types the API defines.
            let s = unsafe {
                self.lib.fmi3UpdateDiscreteStates(
                    self.c,
                    &mut needed,
                    &mut terminate,
                    &mut nominals,
                    &mut values,
                    &mut defined,
                    &mut next,
                )
            };
            check(&self.name, "fmi3UpdateDiscreteStates", s)?;
            if terminate {
                return Err(format!(
                    "{}: fmi3UpdateDiscreteStates asked to terminate",
                    self.name
                ));
            }
            if !needed {
                // SAFETY: the live instance, in event mode.
                let s = unsafe { self.lib.fmi3EnterContinuousTimeMode(self.c) };
                check(&self.name, "fmi3EnterContinuousTimeMode", s)?;
                return Ok(defined.then_some(next));
            }
        }
    }

    fn completed_integrator_step(&mut self) -> Result<(), String> {
        let (mut enter, mut terminate) = (false, false);
        // SAFETY: the live instance and two writable flags.
        let s = unsafe {
            self.lib
                .fmi3CompletedIntegratorStep(self.c, true, &mut enter, &mut terminate)
        };
        check(&self.name, "fmi3CompletedIntegratorStep", s)?;
        if enter || terminate {
            return Err(format!(
                "{}: fmi3CompletedIntegratorStep asked for an event or to terminate",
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
            self.lib.fmi3Terminate(self.c);
            self.lib.fmi3FreeInstance(self.c);
        }
    }
}
