//! What an FMU model provides to the slave layer.

use crate::Log;
use crate::info::FmuInfo;
use model_description::ModelDescription;

/// The model behind an FMU: plain Rust, no FFI.
///
/// Every variable value lives in [`Model::values`] (index == value reference, integers and
/// booleans stored exactly as f64). The slave layer checks call order, value references, types,
/// causality, finiteness and bounds before the model sees a value.
pub trait Model: Sized + Send + Clone + 'static {
    /// The description, built once (typically in an [`InfoCell`]). No reference to it is kept
    /// across FMI calls.
    fn info() -> &'static FmuInfo;

    /// The cell [`Model::info`] builds its description in, if it has one: the export macros
    /// free it when the FMU binary is unloaded (the `unsafe` stays in the FMI layer). Default:
    /// none, for a description that lives as long as the process.
    fn info_cell() -> Option<&'static crate::InfoCell> {
        None
    }

    /// A model with every variable at its start value.
    fn new() -> Self;

    fn values(&self) -> &[f64];
    fn values_mut(&mut self) -> &mut [f64];

    /// Validates the parameters and start inputs and (re)builds the internal state from them,
    /// at `start_time`. Called whenever a parameter may have changed before values are read in
    /// initialization mode, and at fmi2ExitInitializationMode. The error names the variable and
    /// its value. Warnings go through `log`.
    ///
    /// What it builds must follow from the parameters and `start_time` (inputs are checked, not
    /// kept): a deserialized FMU state rebuilds the model with the inputs at their start values,
    /// then puts the saved values and [`Model::restore_internal`] back.
    fn configure(&mut self, start_time: f64, log: &mut Log) -> Result<(), String>;

    /// Recomputes the calculated outputs at time `t` from the internal state and the current
    /// inputs.
    fn update_outputs(&mut self, t: f64);

    /// Brings the outputs up to date after an input or the state changed, at `t`, for a get
    /// that reads only continuous states when `only_states` (the variables `<Derivatives>`
    /// names), and says whether it brought all of them (as [`Model::update_outputs`] does). A
    /// model whose value table keeps plain copies of its state may copy only those for such a
    /// get (a master reads the position after every step), leaving the computed outputs to the
    /// next get that asks for one: it returns false, and the layer calls again then. Default:
    /// all.
    fn refresh_outputs(&mut self, t: f64, only_states: bool) -> bool {
        let _ = only_states;
        self.update_outputs(t);
        true
    }

    /// Recomputes the local variables that cost more than the outputs and that a master
    /// seldom reads (state derivatives of a co-simulation instance), at time `t`, after
    /// [`Model::update_outputs`]: the layer calls it before a get that asks for a local.
    /// Default: the locals are filled by `update_outputs`.
    fn update_locals(&mut self, _t: f64) {}

    /// Advances the internal state from `t` to `t + h` with the inputs held. On `Err` the
    /// state must be as it was at `t`; the layer answers [`Model::step_failure`] with the
    /// message.
    fn do_step(&mut self, t: f64, h: f64, log: &mut Log) -> Result<(), String>;

    /// The status of a failed [`Model::do_step`]: fmi2Discard by default (the master may retry
    /// with a smaller step), or fmi2Error for a model that promises never to discard (a
    /// fixed-cost step: a failure there is an overflow a retry would meet again). Either way
    /// the state stays at the step's start and the instance accepts what follows a discard.
    fn step_failure(&self) -> crate::Status {
        crate::Status::Discard
    }

    /// Appends the state beyond the value table that a serialized FMU state must carry
    /// (integrator states, the step-size memory) to `out`; nothing before configure.
    fn save_internal(&self, out: &mut Vec<f64>);

    /// Restores what [`Model::save_internal`] wrote, after [`Model::configure`] rebuilt the model
    /// from the restored values. The error says what is wrong with `data`.
    fn restore_internal(&mut self, data: &[f64]) -> Result<(), String>;
}

/// The continuous-time view of a [`Model`] that model exchange serves: its states are the
/// variables the description declares with a derivative (`<Derivatives>` order), and the
/// importer's solver integrates them. Time events only: no event indicators.
///
/// Slices have the length of the description's state vector; the layer checks it, and that
/// every value handed in is finite, before the model sees them.
pub trait ModelExchange: Model {
    /// The continuous states at the current point. Called once configured.
    fn continuous_states(&self, x: &mut [f64]);

    /// Replaces the continuous states (the importer's solver owns them).
    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), String>;

    /// dx/dt at time `t` with the current states and inputs; the error says why there is none
    /// (a total mass that is not positive, say).
    fn derivatives(&self, t: f64, dx: &mut [f64]) -> Result<(), String>;

    /// The earliest time event after `t` (one not reached at `t`), if any.
    fn next_time_event(&self, t: f64) -> Option<f64>;

    /// Puts the time events reached at `t` into effect: until the next event iteration the
    /// derivatives and outputs are those of the stretch that begins at `t`, whatever time the
    /// importer's solver evaluates them at (it may step up to the next event time, and its
    /// error control must see a smooth right-hand side up to it). Called when initialization
    /// ends and at every fmi2NewDiscreteStates. Returns whether the right-hand side differs
    /// from the previous stretch's (a time event, or an input changed at the event): the
    /// importer's solver must then restart, which fmi2NewDiscreteStates reports as
    /// valuesOfContinuousStatesChanged (a solver that integrated ahead with the old right-hand
    /// side, as CVode does, would otherwise interpolate across the jump).
    fn enter_stretch(&mut self, t: f64) -> bool;

    /// Called after each fmi2GetDerivatives (fmi3GetContinuousStateDerivatives) that
    /// succeeded, with its time and derivatives: a model may watch how the importer's own
    /// integration goes and tell it through `log` (a warning makes the call return
    /// fmi2Warning). Default: nothing.
    fn watch_derivatives(&mut self, _t: f64, _dx: &[f64], _log: &mut crate::Log) {}

    /// The directional derivative sum_j d unknown_i / d known_j seed_j at time `t`, from the
    /// model's own partial derivatives. The layer has checked that every unknown is an output
    /// or a state derivative and every known an input or a state.
    /// The layer calls it only when the description says `providesDirectionalDerivative`; a
    /// model without its partial derivatives keeps this default.
    fn directional_derivative(
        &self,
        _t: f64,
        _refs: (&[u32], &[u32]),
        _seed: &[f64],
        _out: &mut [f64],
    ) -> Result<(), String> {
        Err("this model has no partial derivatives to offer".into())
    }
}

/// The description of an FMU served by this layer: the co-simulation capabilities the layer
/// implements (variable communication steps, FMU state and its serialization), its log
/// categories and the project's authorship, with what is the model's own (model exchange, if
/// the model implements [`ModelExchange`] and its cdylib exports it).
pub fn describe(
    model_identifier: &'static str,
    description: &'static str,
    version: &'static str,
    enumerations: Vec<model_description::EnumerationType>,
    default_experiment: model_description::DefaultExperiment,
    variables: Vec<model_description::Variable>,
    model_exchange: Option<model_description::ModelExchangeCapabilities>,
) -> ModelDescription {
    ModelDescription {
        model_name: model_identifier,
        model_identifier,
        description,
        author: "lugre-servo project",
        version,
        generation_tool: concat!("lugre-servo ", env!("CARGO_PKG_VERSION")),
        capabilities: model_description::CoSimulationCapabilities {
            can_handle_variable_communication_step_size: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
        },
        model_exchange,
        enumerations,
        log_categories: crate::Category::declarations(),
        default_experiment,
        variables,
    }
}

/// Declares an FMU's description once, in its model crate: `description()`, built from the
/// fields given and the variable table, and `fmu_info()`, that description with its XML and GUID,
/// built once per process, kept in a `static INFO` of the calling module (which
/// the FMI layer frees when the binary is unloaded (`Model::info_cell`), see [`InfoCell`]).
///
/// `experiment: (start, stop, step)` is the default experiment; the version is the calling
/// crate's; `model_exchange: ModelExchangeCapabilities { .. }` (optional, last) declares the
/// `<ModelExchange>` interface of the same binary.
#[macro_export]
macro_rules! fmu_description {
    (
        model_identifier: $id:expr,
        description: $description:expr,
        enumerations: [$($enumeration:expr),* $(,)?],
        experiment: ($start:expr, $stop:expr, $step:expr),
        variables: $variables:expr
        $(, model_exchange: $me:expr)? $(,)?
    ) => {
        /// The FMU's description, built from its variable declaration alone.
        pub fn description() -> $crate::__model_description::ModelDescription {
            $crate::describe(
                $id,
                $description,
                env!("CARGO_PKG_VERSION"),
                vec![$($enumeration),*],
                $crate::__model_description::DefaultExperiment {
                    start_time: $start,
                    stop_time: $stop,
                    tolerance: None,
                    step_size: $step,
                },
                $variables,
                None $(.or(Some($me)))?,
            )
        }

        /// The description with its XML and GUID, built once per process.
        #[inline]
        pub fn fmu_info() -> &'static $crate::FmuInfo {
            INFO.get_or_init(|| $crate::FmuInfo::new(description()))
        }

        /// Where [`fmu_info`] keeps it; the FMI layer frees it at unload (`Model::info_cell`).
        static INFO: $crate::InfoCell = $crate::InfoCell::new();
    };
}
