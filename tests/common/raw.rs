//! An FMU driven in-process through the very functions its cdylib exports
//! (`fmi2_slave::abi`), with the master's logger bridged to the log capture.

use fmi2_slave::Model;
use fmi2_slave::abi;
use fmi2_slave::sys::*;
use fmu_controller::AdaptiveController;
use fmu_plant::LuGreMover;
use model_description::Causality;
use std::ffi::CString;
use std::ptr::{null, null_mut};

/// The plant's unknowns of model exchange (the state derivatives, then every output) and its
/// knowns (the states, then the inputs), for the directional-derivative tests.
pub const PLANT_ME_UNKNOWNS: [u32; 10] = {
    use fmu_plant::variables::PlantVar as P;
    [
        P::DerX.vr(),
        P::DerV.vr(),
        P::DerZ.vr(),
        P::X.vr(),
        P::Vel.vr(),
        P::A.vr(),
        P::F.vr(),
        P::Z.vr(),
        P::M.vr(),
        P::Theta.vr(),
    ]
};
pub const PLANT_ME_KNOWNS: [u32; 5] = {
    use fmu_plant::variables::PlantVar as P;
    [P::X.vr(), P::Vel.vr(), P::Z.vr(), P::U.vr(), P::MLoad.vr()]
};

/// Value references of `names` in `M`'s description, in that order; panics on a name that is
/// not one of its outputs.
pub fn output_vrs<M: Model, const N: usize>(names: [&str; N]) -> [u32; N] {
    let description = &M::info().description;
    names.map(|name| match description.find(name) {
        Some((vr, v)) if v.causality == Causality::Output => vr,
        _ => panic!("{} has no output {name}", description.model_name),
    })
}

/// Every output of the plant ([`test_support::outputs::PLANT`]), for comparing traces.
pub fn plant_outputs() -> [u32; 7] {
    output_vrs::<LuGreMover, 7>(test_support::outputs::PLANT)
}

/// Every output of the controller ([`test_support::outputs::CONTROLLER`]).
pub fn controller_outputs() -> [u32; 9] {
    output_vrs::<AdaptiveController, 9>(test_support::outputs::CONTROLLER)
}

pub const OK: fmi2Status = fmi2Status_fmi2OK;
pub const WARNING: fmi2Status = fmi2Status_fmi2Warning;
pub const DISCARD: fmi2Status = fmi2Status_fmi2Discard;
pub const ERROR: fmi2Status = fmi2Status_fmi2Error;

pub fn callbacks() -> fmi2CallbackFunctions {
    super::init_log_capture();
    fmi2CallbackFunctions {
        logger: Some(logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    }
}

/// One instance of `M` with the standard call sequence wrapped.
pub struct Raw<M: Model> {
    pub c: fmi2Component,
    pub name: String,
    _m: std::marker::PhantomData<M>,
}

impl<M: Model> Raw<M> {
    pub fn new(name: &str) -> Self {
        Self::of_type(name, fmi2Type_fmi2CoSimulation)
    }

    /// An instance for `fmu_type` (co-simulation or model exchange).
    pub fn of_type(name: &str, fmu_type: fmi2Type) -> Self {
        let cb = callbacks();
        let n = CString::new(name).unwrap();
        let g = CString::new(M::info().guid.as_str()).unwrap();
        // SAFETY: NUL-terminated strings and a callback struct that live across the call.
        let c = unsafe { abi::instantiate::<M>(n.as_ptr(), fmu_type, g.as_ptr(), &cb, 1) };
        assert!(!c.is_null(), "instantiate {name}");
        Raw {
            c,
            name: name.to_owned(),
            _m: std::marker::PhantomData,
        }
    }

    /// Instantiated, parameters set, initialized at t = 0.
    pub fn started(name: &str, reals: &[(u32, f64)], ints: &[(u32, i32)]) -> Self {
        let r = Self::new(name);
        // SAFETY: `r.c` is a live instance (here and below).
        assert_eq!(
            unsafe { abi::setup_experiment::<M>(r.c, 0, 0.0, 0.0, 0, 0.0) },
            OK
        );
        for &(vr, x) in reals {
            assert_eq!(r.set(&[vr], &[x]), OK);
        }
        for &(vr, i) in ints {
            assert_eq!(unsafe { abi::set_integer::<M>(r.c, &vr, 1, &i) }, OK);
        }
        assert_eq!(unsafe { abi::enter_initialization_mode::<M>(r.c) }, OK);
        let s = unsafe { abi::exit_initialization_mode::<M>(r.c) };
        assert!(s == OK || s == WARNING, "exit init: {s}");
        r
    }

    pub fn set(&self, vrs: &[u32], xs: &[f64]) -> fmi2Status {
        assert_eq!(vrs.len(), xs.len());
        // SAFETY: a live instance; both slices have vrs.len() elements.
        unsafe { abi::set_real::<M>(self.c, vrs.as_ptr(), vrs.len(), xs.as_ptr()) }
    }

    pub fn get(&self, vrs: &[u32], out: &mut [f64]) -> fmi2Status {
        assert_eq!(vrs.len(), out.len());
        // SAFETY: a live instance; both slices have vrs.len() elements.
        unsafe { abi::get_real::<M>(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
    }

    pub fn step(&self, t: f64, h: f64) -> fmi2Status {
        // SAFETY: a live instance.
        unsafe { abi::do_step::<M>(self.c, t, h, 1) }
    }

    pub fn get_state(&self) -> fmi2FMUstate {
        let mut s: fmi2FMUstate = null_mut();
        // SAFETY: a live instance and a writable state pointer.
        assert_eq!(unsafe { abi::get_fmu_state::<M>(self.c, &mut s) }, OK);
        assert!(!s.is_null());
        s
    }

    pub fn set_state(&self, s: fmi2FMUstate) -> fmi2Status {
        // SAFETY: a live instance; the state pointer is looked up, never read unchecked.
        unsafe { abi::set_fmu_state::<M>(self.c, s) }
    }

    pub fn free_state(&self, s: &mut fmi2FMUstate) -> fmi2Status {
        // SAFETY: a live instance and a writable state pointer.
        unsafe { abi::free_fmu_state::<M>(self.c, s) }
    }

    pub fn serialize(&self, s: fmi2FMUstate) -> Vec<u8> {
        let mut n = 0usize;
        // SAFETY: a live instance, a writable size and a buffer of n bytes.
        assert_eq!(
            unsafe { abi::serialized_fmu_state_size::<M>(self.c, s, &mut n) },
            OK
        );
        let mut buf = vec![0 as fmi2Byte; n];
        assert_eq!(
            unsafe { abi::serialize_fmu_state::<M>(self.c, s, buf.as_mut_ptr(), n) },
            OK
        );
        buf.into_iter().map(|b| b as u8).collect()
    }

    pub fn deserialize(&self, bytes: &[u8], out: &mut fmi2FMUstate) -> fmi2Status {
        let buf: Vec<fmi2Byte> = bytes.iter().map(|&b| b as fmi2Byte).collect();
        // SAFETY: a live instance, a buffer of buf.len() bytes and a writable state pointer.
        unsafe {
            abi::deserialize_fmu_state::<M>(
                self.c,
                if buf.is_empty() { null() } else { buf.as_ptr() },
                buf.len(),
                out,
            )
        }
    }
}

impl<M: Model> Drop for Raw<M> {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { abi::free_instance::<M>(self.c) };
    }
}

/// The in-process instance as the project's master sees an FMU, so the tests' closed loops use
/// the one Gauss-Seidel exchange (`lugre_servo::master`).
impl<M: Model> lugre_servo::master::Slave for Raw<M> {
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), String> {
        match self.get(vrs, out) {
            OK => Ok(()),
            s => Err(format!("{}: fmi2GetReal answered {s}", self.name)),
        }
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        match self.set(vrs, values) {
            OK => Ok(()),
            s => Err(format!("{}: fmi2SetReal answered {s}", self.name)),
        }
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        match self.step(t, h) {
            OK => Ok(()),
            s => Err(format!("{}: fmi2DoStep at t = {t} answered {s}", self.name)),
        }
    }
}

/// One Gauss-Seidel step of the closed loop from t_k = k h through the project's master: the
/// exchange, then every output of the plant and of the controller at t_k (in that order), then
/// both steps.
pub fn loop_step(
    plant: &mut Raw<LuGreMover>,
    ctrl: &mut Raw<AdaptiveController>,
    k: usize,
    h: f64,
) -> [f64; 16] {
    use lugre_servo::master::{self, Slave};
    master::exchange(plant, ctrl).unwrap();
    let (mut p_out, mut c_out) = ([0.0; 7], [0.0; 9]);
    plant.get_real(&plant_outputs(), &mut p_out).unwrap();
    ctrl.get_real(&controller_outputs(), &mut c_out).unwrap();
    master::step_both(plant, ctrl, k, h).unwrap();
    let mut row = [0.0; 16];
    row[..7].copy_from_slice(&p_out);
    row[7..].copy_from_slice(&c_out);
    row
}
