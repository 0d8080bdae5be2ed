//! A model-exchange master's calls on an FMU driven in-process through the functions its
//! cdylib exports (`fmi2_slave::abi`), for the model-exchange tests of either FMU.

use super::raw::Raw;
use fmi2_slave::ModelExchange;
use fmi2_slave::abi;
use fmi2_slave::sys::*;

use super::raw::OK;

/// A model-exchange instance and the calls of a model-exchange master.
pub struct Me<M: ModelExchange>(pub Raw<M>);

impl<M: ModelExchange> Me<M> {
    /// Instantiated for model exchange, with `reals` set, initialized at t = 0: in event mode.
    pub fn initialized(name: &str, reals: &[(u32, f64)]) -> Self {
        Self::initialized_with(name, reals, &[])
    }

    /// As [`Me::initialized`], with Integer, Enumeration and Boolean parameters `ints` set too
    /// (a Boolean's value reference as `!vr`).
    pub fn initialized_with(name: &str, reals: &[(u32, f64)], ints: &[(u32, i32)]) -> Self {
        let r = Raw::<M>::of_type(name, fmi2Type_fmi2ModelExchange);
        // SAFETY: a live instance.
        assert_eq!(
            unsafe { abi::setup_experiment::<M>(r.c, 0, 0.0, 0.0, 0, 0.0) },
            OK
        );
        for &(vr, x) in reals {
            assert_eq!(r.set(&[vr], &[x]), OK);
        }
        for &(vr, i) in ints {
            let s = if vr > u32::MAX / 2 {
                // SAFETY: a live instance; one value reference and one value.
                unsafe { abi::set_boolean::<M>(r.c, &!vr, 1, &i) }
            } else {
                // SAFETY: a live instance; one value reference and one value.
                unsafe { abi::set_integer::<M>(r.c, &vr, 1, &i) }
            };
            assert_eq!(s, OK);
        }
        // SAFETY: a live instance.
        assert_eq!(unsafe { abi::enter_initialization_mode::<M>(r.c) }, OK);
        // SAFETY: a live instance.
        let s = unsafe { abi::exit_initialization_mode_me::<M>(r.c) };
        assert!(
            s == OK || s == fmi2Status_fmi2Warning,
            "exit initialization: {s}"
        );
        Me(r)
    }

    pub fn c(&self) -> fmi2Component {
        self.0.c
    }

    pub fn set_time(&self, t: f64) -> fmi2Status {
        // SAFETY: a live instance.
        unsafe { abi::set_time::<M>(self.c(), t) }
    }

    pub fn set_states(&self, x: &[f64]) -> fmi2Status {
        // SAFETY: a live instance; `x` has x.len() elements.
        unsafe { abi::set_continuous_states::<M>(self.c(), x.as_ptr(), x.len()) }
    }

    pub fn states(&self, x: &mut [f64]) -> fmi2Status {
        // SAFETY: a live instance; `x` has x.len() writable elements.
        unsafe { abi::get_continuous_states::<M>(self.c(), x.as_mut_ptr(), x.len()) }
    }

    pub fn derivatives(&self, dx: &mut [f64]) -> fmi2Status {
        // SAFETY: a live instance; `dx` has dx.len() writable elements.
        unsafe { abi::get_derivatives::<M>(self.c(), dx.as_mut_ptr(), dx.len()) }
    }

    pub fn new_discrete_states(&self) -> (fmi2Status, fmi2EventInfo) {
        let mut info = fmi2EventInfo {
            newDiscreteStatesNeeded: 1,
            terminateSimulation: 1,
            nominalsOfContinuousStatesChanged: 1,
            valuesOfContinuousStatesChanged: 1,
            nextEventTimeDefined: 0,
            nextEventTime: -1.0,
        };
        // SAFETY: a live instance and a writable event info.
        let s = unsafe { abi::new_discrete_states::<M>(self.c(), &mut info) };
        (s, info)
    }

    pub fn enter_continuous_time_mode(&self) -> fmi2Status {
        // SAFETY: a live instance.
        unsafe { abi::enter_continuous_time_mode::<M>(self.c()) }
    }

    pub fn enter_event_mode(&self) -> fmi2Status {
        // SAFETY: a live instance.
        unsafe { abi::enter_event_mode::<M>(self.c()) }
    }

    pub fn completed_integrator_step(&self) -> fmi2Status {
        let (mut enter, mut terminate) = (1, 1);
        // SAFETY: a live instance and two writable flags.
        let s =
            unsafe { abi::completed_integrator_step::<M>(self.c(), 1, &mut enter, &mut terminate) };
        assert_eq!((enter, terminate), (0, 0), "no event asked for");
        s
    }

    pub fn directional(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> fmi2Status {
        assert_eq!((knowns.len(), unknowns.len()), (seed.len(), out.len()));
        // SAFETY: a live instance; the arrays have the lengths passed with them.
        unsafe {
            abi::get_directional_derivative::<M>(
                self.c(),
                (unknowns.as_ptr(), unknowns.len()),
                (knowns.as_ptr(), knowns.len()),
                seed.as_ptr(),
                out.as_mut_ptr(),
            )
        }
    }

    /// The event iteration at the current time: one fmi2NewDiscreteStates, then continuous-time
    /// mode; the next time event.
    pub fn event_iteration(&self) -> Option<f64> {
        let (s, info) = self.new_discrete_states();
        assert_eq!(s, OK);
        assert_eq!(info.newDiscreteStatesNeeded, 0);
        assert_eq!(info.terminateSimulation, 0);
        assert_eq!(self.enter_continuous_time_mode(), OK);
        (info.nextEventTimeDefined != 0).then_some(info.nextEventTime)
    }

    pub fn completed_integrator_step_status(&self) -> fmi2Status {
        let (mut enter, mut terminate) = (0, 0);
        // SAFETY: a live instance and two writable flags.
        unsafe { abi::completed_integrator_step::<M>(self.c(), 1, &mut enter, &mut terminate) }
    }
}
