//! What an FMU model provides to the slave layer.

use crate::Log;
use model_description::ModelDescription;

/// A model description built once per process, with its XML and GUID.
pub struct FmuInfo {
    pub description: ModelDescription,
    pub guid: String,
    pub xml: String,
}

impl FmuInfo {
    /// Renders the description. Panics on an inconsistent description: that is a bug in the
    /// FMU's declaration, caught by its unit tests before any binary ships.
    pub fn new(description: ModelDescription) -> Self {
        let xml = description
            .to_xml()
            .unwrap_or_else(|e| panic!("bad model description: {e}"));
        let guid = description.guid().expect("rendered above");
        FmuInfo {
            description,
            guid,
            xml,
        }
    }
}

/// The model behind an FMU: plain Rust, no FFI.
///
/// Every variable value lives in [`Model::values`] (index == value reference, integers and
/// booleans stored exactly as f64). The slave layer checks call order, value references, types,
/// causality, finiteness and bounds before the model sees a value.
pub trait Model: Sized + Send + Clone + 'static {
    /// The description, built once (typically in a `OnceLock`).
    fn info() -> &'static FmuInfo;

    /// A model with every variable at its start value.
    fn new() -> Self;

    fn values(&self) -> &[f64];
    fn values_mut(&mut self) -> &mut [f64];

    /// Validates the parameters and start inputs and (re)builds the internal state from them,
    /// at `start_time`. Called whenever a parameter may have changed before values are read in
    /// initialization mode, and at fmi2ExitInitializationMode. The error names the variable and
    /// its value. Warnings go through `log`.
    fn configure(&mut self, start_time: f64, log: &mut Log) -> Result<(), String>;

    /// Recomputes the calculated outputs at time `t` from the internal state and the current
    /// inputs.
    fn update_outputs(&mut self, t: f64);

    /// Advances the internal state from `t` to `t + h` with the inputs held. On `Err` the
    /// state must be as it was at `t`; the layer answers fmi2Discard with the message.
    fn do_step(&mut self, t: f64, h: f64, log: &mut Log) -> Result<(), String>;

    /// Appends the state beyond the value table that a serialized FMU state must carry
    /// (integrator states, the step-size memory) to `out`; nothing before configure.
    fn save_internal(&self, out: &mut Vec<f64>);

    /// Restores what [`Model::save_internal`] wrote, after [`Model::configure`] rebuilt the model
    /// from the restored values. The error says what is wrong with `data`.
    fn restore_internal(&mut self, data: &[f64]) -> Result<(), String>;
}
