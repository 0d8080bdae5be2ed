//! What an FMU is: its typed variable table, units, model structure and log categories, rendered
//! as an FMI 2.0 `modelDescription.xml` with a GUID derived from the content, and as an FMI 3.0 one
//! ([`fmi3`]) with an instantiation token derived the same way.
//!
//! Knows nothing of the C ABI or of any model: an FMU crate declares its variables once (with the
//! [`variables!`] macro) and both its runtime and its XML come from that declaration.

#[cfg(feature = "fmi3")]
pub mod fmi3;
mod guid;
pub mod time;
mod units;
mod variable;
mod xml;

pub use guid::content_guid;
pub use time::{same_time, time_reached, time_tolerance};
pub use units::{BaseUnit, UnitElements, unit_definition, write_unit_definitions};
pub use variable::{Causality, DependencyKind, Initial, Kind, Variability, Variable};

/// A named log category of `<LogCategories>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LogCategory {
    pub name: &'static str,
    pub description: &'static str,
}

/// An enumeration type of `<TypeDefinitions>`; items are numbered from 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EnumerationType {
    pub name: &'static str,
    pub description: &'static str,
    /// (name, description), item value = position + 1.
    pub items: &'static [(&'static str, &'static str)],
}

/// `<DefaultExperiment>`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub tolerance: Option<f64>,
    pub step_size: f64,
}

/// Co-simulation capability flags written into `<CoSimulation>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CoSimulationCapabilities {
    pub can_handle_variable_communication_step_size: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
}

/// Model-exchange capability flags written into `<ModelExchange>` (the FMU-state flags are the
/// co-simulation ones: one instance layer serves both).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ModelExchangeCapabilities {
    pub provides_directional_derivative: bool,
    pub completed_integrator_step_not_needed: bool,
}

/// The complete description of one FMU.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelDescription {
    pub model_name: &'static str,
    pub model_identifier: &'static str,
    pub description: &'static str,
    pub author: &'static str,
    pub version: &'static str,
    pub generation_tool: &'static str,
    pub capabilities: CoSimulationCapabilities,
    /// `Some`: the same binary also implements FMI 2.0 model exchange (`<ModelExchange>` with
    /// the same modelIdentifier, `<Derivatives>` from the variables' `derivative`).
    pub model_exchange: Option<ModelExchangeCapabilities>,
    pub enumerations: Vec<EnumerationType>,
    pub log_categories: Vec<LogCategory>,
    pub default_experiment: DefaultExperiment,
    /// Index in this vector == value reference.
    pub variables: Vec<Variable>,
}

/// Why a description cannot be rendered.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DescriptionError(pub String);

impl std::fmt::Display for DescriptionError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for DescriptionError {}

impl ModelDescription {
    /// The variable with value reference `vr`, if any.
    pub fn variable(&self, vr: u32) -> Option<&Variable> {
        self.variables.get(vr as usize)
    }

    /// The variable named `name` and its value reference.
    pub fn find(&self, name: &str) -> Option<(u32, &Variable)> {
        self.variables
            .iter()
            .enumerate()
            .find(|(_, v)| v.name == name)
            .map(|(i, v)| (i as u32, v))
    }

    /// Value references of the outputs, in declaration order (the `<Outputs>` list).
    pub fn outputs(&self) -> impl Iterator<Item = (u32, &Variable)> {
        self.variables
            .iter()
            .enumerate()
            .filter(|(_, v)| v.causality == Causality::Output)
            .map(|(i, v)| (i as u32, v))
    }

    /// The state derivatives in `<Derivatives>` order (value-reference order): (vr of the
    /// derivative, its variable, vr of its state). The state vector of model exchange is the
    /// states in this order.
    pub fn derivatives(&self) -> impl Iterator<Item = (u32, &Variable, u32)> {
        self.variables.iter().enumerate().filter_map(|(i, v)| {
            let (vr, _) = self.find(v.derivative_of?)?;
            Some((i as u32, v, vr))
        })
    }

    /// Whether the variable named `name` is a continuous-time state.
    pub fn is_state(&self, name: &str) -> bool {
        self.variables.iter().any(|v| v.derivative_of == Some(name))
    }

    /// Checks the description for internal consistency: unique names, known units and
    /// enumeration types, dependencies that name inputs, start values where FMI 2.0 needs them.
    pub fn check(&self) -> Result<(), DescriptionError> {
        let mut names = std::collections::HashSet::new();
        for v in &self.variables {
            if !names.insert(v.name) {
                return Err(DescriptionError(format!(
                    "duplicate variable name '{}'",
                    v.name
                )));
            }
            v.check()
                .map_err(|e| DescriptionError(format!("variable '{}': {e}", v.name)))?;
            if let Kind::Real { unit: Some(u) } = v.kind
                && unit_definition(u).is_none()
            {
                return Err(DescriptionError(format!(
                    "variable '{}': unit '{u}' has no definition",
                    v.name
                )));
            }
            if let Kind::Enumeration { type_name } = v.kind {
                let Some(ty) = self.enumerations.iter().find(|e| e.name == type_name) else {
                    return Err(DescriptionError(format!(
                        "variable '{}': unknown enumeration type '{type_name}'",
                        v.name
                    )));
                };
                if let Some(s) = v.start
                    && (s < 1.0 || s > ty.items.len() as f64)
                {
                    return Err(DescriptionError(format!(
                        "variable '{}': start {s} is not an item of '{type_name}'",
                        v.name
                    )));
                }
            }
            for dep in v.depends_on {
                match self.find(dep) {
                    Some((_, d)) if d.causality == Causality::Input => {}
                    Some(_) => {
                        return Err(DescriptionError(format!(
                            "variable '{}': dependency '{dep}' is not an input",
                            v.name
                        )));
                    }
                    None => {
                        return Err(DescriptionError(format!(
                            "variable '{}': dependency '{dep}' does not exist",
                            v.name
                        )));
                    }
                }
            }
            self.check_structure(v)?;
            self.check_states(v)?;
        }
        Ok(())
    }

    /// The dependency kinds match the dependencies, and initial dependencies name parameters.
    fn check_structure(&self, v: &Variable) -> Result<(), DescriptionError> {
        let err = |m: String| Err(DescriptionError(format!("variable '{}': {m}", v.name)));
        if !v.depends_kinds.is_empty() && v.depends_kinds.len() != v.depends_on.len() {
            return err(format!(
                "{} dependency kinds for {} dependencies",
                v.depends_kinds.len(),
                v.depends_on.len()
            ));
        }
        for dep in v.initial_depends_on {
            match self.find(dep) {
                Some((_, d)) if d.causality == Causality::Parameter => {}
                _ => return err(format!("initial dependency '{dep}' is not a parameter")),
            }
        }
        Ok(())
    }

    /// A derivative names a continuous Real state, and state dependencies name states, of a
    /// description that has model exchange.
    fn check_states(&self, v: &Variable) -> Result<(), DescriptionError> {
        let err = |m: String| Err(DescriptionError(format!("variable '{}': {m}", v.name)));
        if let Some(state) = v.derivative_of {
            match self.find(state) {
                Some((_, s))
                    if matches!(s.kind, Kind::Real { .. })
                        && s.variability == Variability::Continuous => {}
                _ => return err(format!("derivative of '{state}', not a continuous Real")),
            }
            if self.model_exchange.is_none() {
                return err("a state derivative in a description without model exchange".into());
            }
        }
        for dep in v.state_depends_on {
            if !self.is_state(dep) {
                return err(format!(
                    "state dependency '{dep}' is not a continuous-time state"
                ));
            }
        }
        Ok(())
    }

    /// The `<Outputs>` and `<Derivatives>` dependencies of `v`: (one-based index, kind),
    /// ordered by index: its inputs, and with model exchange its states too.
    pub fn output_dependencies(&self, v: &Variable) -> Vec<(u32, DependencyKind)> {
        let inputs = v.depends_on.iter().enumerate().map(|(i, n)| {
            let kind = v.depends_kinds.get(i).copied();
            (n, kind.unwrap_or(DependencyKind::Dependent))
        });
        let states = v
            .state_depends_on
            .iter()
            .filter(|_| self.model_exchange.is_some())
            .map(|n| (n, DependencyKind::Dependent));
        let mut deps: Vec<(u32, DependencyKind)> = inputs
            .chain(states)
            .filter_map(|(n, kind)| self.find(n).map(|(vr, _)| (vr + 1, kind)))
            .collect();
        deps.sort_by_key(|d| d.0);
        deps
    }

    /// Whether `v` is an `<InitialUnknowns>` entry with listed dependencies: `None` if it is not
    /// one (or is a calculated parameter, listed without them), `Some(None)` if it depends on
    /// every known (no `dependencies`), else `Some(Some(one-based indices))`. The entries are
    /// the calculated outputs, continuous-time states and state derivatives.
    pub fn initial_unknown(&self, v: &Variable) -> Option<Option<Vec<u32>>> {
        let exposed = v.causality == Causality::Output
            || v.derivative_of.is_some()
            || (v.causality == Causality::Local && self.is_state(v.name));
        if v.initial != Some(Initial::Calculated) || !exposed {
            return None;
        }
        Some((!v.initial_depends_on_all).then(|| self.initial_dependencies(v)))
    }

    /// The `<InitialUnknowns>` dependencies of `v`: one-based indices of its inputs and
    /// initial parameters, ordered.
    pub fn initial_dependencies(&self, v: &Variable) -> Vec<u32> {
        let mut deps: Vec<u32> = v
            .depends_on
            .iter()
            .chain(v.initial_depends_on)
            .filter_map(|n| self.find(n).map(|(vr, _)| vr + 1))
            .collect();
        deps.sort_unstable();
        deps.dedup();
        deps
    }
}

/// Declares an FMU's variables once: an enum whose discriminants are the value references, and
/// the table of [`Variable`]s that the runtime and the XML are built from.
///
/// ```
/// model_description::variables! {
///     /// Demo variables.
///     pub enum DemoVar {
///         U => model_description::Variable::input_real("u", 0.0, "N", "Thrust"),
///         X => model_description::Variable::output_real("x", "m", "Position"),
///     }
/// }
/// assert_eq!(DemoVar::X.vr(), 1);
/// assert_eq!(DemoVar::table()[1].name, "x");
/// ```
#[macro_export]
macro_rules! variables {
    ($(#[$meta:meta])* $vis:vis enum $name:ident { $($var:ident => $spec:expr),+ $(,)? }) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        #[repr(u32)]
        $vis enum $name { $($var),+ }

        impl $name {
            /// Every variable, in value-reference order.
            pub const ALL: &'static [$name] = &[$($name::$var),+];
            /// Number of variables.
            pub const COUNT: usize = Self::ALL.len();

            /// The FMI value reference.
            pub const fn vr(self) -> u32 {
                self as u32
            }

            /// Index into a value array of length [`Self::COUNT`].
            pub const fn index(self) -> usize {
                self as usize
            }

            /// The declaration of this variable.
            pub fn spec(self) -> $crate::Variable {
                match self {
                    $($name::$var => $spec),+
                }
            }

            /// The variable table, index == value reference.
            pub fn table() -> Vec<$crate::Variable> {
                Self::ALL.iter().map(|v| v.spec()).collect()
            }

            /// The start values of every variable (0 where none is declared).
            pub fn start_values() -> [f64; Self::COUNT] {
                let mut values = [0.0; Self::COUNT];
                for v in Self::ALL {
                    values[v.index()] = v.spec().start.unwrap_or(0.0);
                }
                values
            }
        }
    };
}
