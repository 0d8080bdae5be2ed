//! An FMU instance in co-simulation step mode, whichever FMI version reaches it: what the closed
//! loop and the FMU-state round trip need of it.

/// A parameter set before initialization: an Integer (FMI 2.0 fmi2SetInteger, FMI 3.0
/// fmi3SetInt32) or an Enumeration (fmi2SetInteger, fmi3SetInt64).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Parameter {
    Integer(u32, i32),
    Enumeration(u32, i64),
}

pub trait Slave {
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), String>;
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String>;
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String>;
    /// The instance's FMU state in its serialized form.
    fn serialize_state(&mut self) -> Result<Vec<u8>, String>;
    /// Sets the instance to the serialized FMU state `bytes`.
    fn restore_state(&mut self, bytes: &[u8]) -> Result<(), String>;
}
