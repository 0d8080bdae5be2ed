//! An FMU instance, whichever FMI version reaches it: in co-simulation step mode what the closed
//! loop and the FMU-state round trip need of it; in model exchange what a fixed-step integrator
//! of the loop needs.

/// A parameter set before initialization: an Integer (FMI 2.0 fmi2SetInteger, FMI 3.0
/// fmi3SetInt32), an Enumeration (fmi2SetInteger, fmi3SetInt64) or a Real (fmi2SetReal,
/// fmi3SetFloat64).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Parameter {
    Integer(u32, i32),
    Enumeration(u32, i64),
    Real(u32, f64),
}

/// The interface an instance is instantiated for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    CoSimulation,
    ModelExchange,
}

/// The Real values of an instance, in either interface.
pub trait Values {
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), String>;
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String>;
}

/// A co-simulation instance.
pub trait Slave: Values {
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String>;
    /// The instance's FMU state in its serialized form.
    fn serialize_state(&mut self) -> Result<Vec<u8>, String>;
    /// Sets the instance to the serialized FMU state `bytes`.
    fn restore_state(&mut self, bytes: &[u8]) -> Result<(), String>;
}

/// A model-exchange instance (initialized: in event mode).
pub trait Exchange: Values {
    fn set_time(&mut self, t: f64) -> Result<(), String>;
    fn set_states(&mut self, x: &[f64]) -> Result<(), String>;
    fn states(&mut self, x: &mut [f64]) -> Result<(), String>;
    fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), String>;
    fn enter_event_mode(&mut self) -> Result<(), String>;
    /// Discrete-state updates until the FMU needs no further one, then continuous-time mode;
    /// the next time event, if the FMU announces one.
    fn event_iteration(&mut self) -> Result<Option<f64>, String>;
    /// fmi2/fmi3CompletedIntegratorStep; an error if the FMU asks for an event or to terminate
    /// (the models have time events only, which the master handles).
    fn completed_integrator_step(&mut self) -> Result<(), String>;
}
