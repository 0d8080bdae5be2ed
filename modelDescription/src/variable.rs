//! One scalar variable of an FMU and the FMI 2.0 rules on its attributes.

/// FMI 2.0 causality.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

/// FMI 2.0 variability.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// FMI 2.0 `initial` attribute.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

/// The type of a variable. Every value is stored as f64 at run time: integers, enumerations
/// and booleans are exact in it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Real { unit: Option<&'static str> },
    Integer,
    Boolean,
    Enumeration { type_name: &'static str },
}

impl Kind {
    /// The FMI 2.0 base type of a value of this kind (what fmi2Get/SetXxx function it takes).
    pub fn base_type(self) -> &'static str {
        match self {
            Kind::Real { .. } => "Real",
            Kind::Integer | Kind::Enumeration { .. } => "Integer",
            Kind::Boolean => "Boolean",
        }
    }
}

/// One `<ScalarVariable>`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variable {
    pub name: &'static str,
    pub description: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub kind: Kind,
    pub start: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// `nominal` of a Real: the magnitude a master can scale it by (FMI 2.0, > 0).
    pub nominal: Option<f64>,
    /// For outputs: the inputs this output depends on directly (the `<Outputs>` dependencies).
    pub depends_on: &'static [&'static str],
    /// For outputs: how each of [`Variable::depends_on`] enters (empty: all `dependent`, the
    /// FMI default; otherwise one per dependency).
    pub depends_kinds: &'static [DependencyKind],
    /// For calculated outputs: the parameters its initial value depends on, besides the inputs
    /// of [`Variable::depends_on`] (the `<InitialUnknowns>` dependencies).
    pub initial_depends_on: &'static [&'static str],
    /// For a state derivative: the name of the continuous-time state it is the derivative of
    /// (FMI 2.0 `derivative`; the state vector is the states in the order of their
    /// derivatives' value references).
    pub derivative_of: Option<&'static str>,
    /// For outputs and state derivatives: the continuous-time states it depends on, the knowns
    /// a model-exchange importer has besides the inputs (co-simulation has only the inputs).
    pub state_depends_on: &'static [&'static str],
    /// For a calculated state or state derivative whose initial value depends on (nearly) every
    /// parameter: its `<InitialUnknowns>` entry has no `dependencies`, which FMI reads as "all
    /// knowns".
    pub initial_depends_on_all: bool,
}

/// FMI 2.0 `dependenciesKind`: how a known enters an unknown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DependencyKind {
    /// No particular structure (the default).
    Dependent,
    /// A constant factor: unknown = c v + ...
    Constant,
    /// A factor that depends only on fixed parameters.
    Fixed,
}

/// Causality, variability and `initial` of each role a variable of these FMUs plays.
type Role = (Causality, Variability, Option<Initial>);
const PARAMETER: Role = (
    Causality::Parameter,
    Variability::Fixed,
    Some(Initial::Exact),
);
const INPUT: Role = (Causality::Input, Variability::Continuous, None);
const OUTPUT: Role = (
    Causality::Output,
    Variability::Continuous,
    Some(Initial::Calculated),
);
const LOCAL: Role = (
    Causality::Local,
    Variability::Continuous,
    Some(Initial::Calculated),
);
const CALCULATED: Role = (
    Causality::CalculatedParameter,
    Variability::Fixed,
    Some(Initial::Calculated),
);

/// A Real of `unit` ("" for none).
const fn real(unit: &'static str) -> Kind {
    Kind::Real {
        unit: unit_or_none(unit),
    }
}

impl Variable {
    const fn new(
        name: &'static str,
        (causality, variability, initial): Role,
        kind: Kind,
        start: Option<f64>,
        description: &'static str,
    ) -> Self {
        Variable {
            name,
            description,
            causality,
            variability,
            initial,
            kind,
            start,
            min: None,
            max: None,
            nominal: None,
            depends_on: &[],
            depends_kinds: &[],
            initial_depends_on: &[],
            derivative_of: None,
            state_depends_on: &[],
            initial_depends_on_all: false,
        }
    }

    /// A fixed Real parameter (`initial="exact"`).
    pub const fn parameter_real(
        name: &'static str,
        start: f64,
        unit: &'static str,
        description: &'static str,
    ) -> Self {
        Self::new(name, PARAMETER, real(unit), Some(start), description)
    }

    /// A fixed Integer parameter.
    pub const fn parameter_integer(
        name: &'static str,
        start: i32,
        description: &'static str,
    ) -> Self {
        Self::new(
            name,
            PARAMETER,
            Kind::Integer,
            Some(start as f64),
            description,
        )
    }

    /// A fixed Boolean parameter.
    pub const fn parameter_boolean(
        name: &'static str,
        start: bool,
        description: &'static str,
    ) -> Self {
        let start = if start { 1.0 } else { 0.0 };
        Self::new(name, PARAMETER, Kind::Boolean, Some(start), description)
    }

    /// A fixed Enumeration parameter; `start` is the item value (1-based).
    pub const fn parameter_enumeration(
        name: &'static str,
        type_name: &'static str,
        start: i32,
        description: &'static str,
    ) -> Self {
        let kind = Kind::Enumeration { type_name };
        Self::new(name, PARAMETER, kind, Some(start as f64), description)
    }

    /// A continuous Real input with its start value.
    pub const fn input_real(
        name: &'static str,
        start: f64,
        unit: &'static str,
        description: &'static str,
    ) -> Self {
        Self::new(name, INPUT, real(unit), Some(start), description)
    }

    /// A continuous Real output computed by the FMU (`initial="calculated"`), with no direct
    /// dependency on any input unless [`Variable::depends`] says so.
    pub const fn output_real(
        name: &'static str,
        unit: &'static str,
        description: &'static str,
    ) -> Self {
        Self::new(name, OUTPUT, real(unit), None, description)
    }

    /// A Real computed from the parameters at initialization (`causality="calculatedParameter"`,
    /// fixed, `initial="calculated"`, no start value).
    pub const fn calculated_real(
        name: &'static str,
        unit: &'static str,
        description: &'static str,
    ) -> Self {
        Self::new(name, CALCULATED, real(unit), None, description)
    }

    /// A Boolean computed from the parameters at initialization (see [`Variable::calculated_real`]).
    pub const fn calculated_boolean(name: &'static str, description: &'static str) -> Self {
        Self::new(name, CALCULATED, Kind::Boolean, None, description)
    }

    /// The derivative of the continuous-time state `state`: a local, calculated Real (FMI 2.0
    /// `derivative`), listed in `<Derivatives>`.
    pub const fn derivative(
        name: &'static str,
        state: &'static str,
        unit: &'static str,
        description: &'static str,
    ) -> Self {
        let mut v = Self::new(name, LOCAL, real(unit), None, description);
        v.derivative_of = Some(state);
        v
    }

    /// A continuous-time state that is no output: a local, calculated Real (its initial value
    /// comes from the parameters), named by the `derivative` of a [`Variable::derivative`].
    pub const fn state_real(
        name: &'static str,
        unit: &'static str,
        description: &'static str,
    ) -> Self {
        Self::new(name, LOCAL, real(unit), None, description)
    }

    /// Declares that the initial value depends on every known (see
    /// [`Variable::initial_depends_on_all`]).
    pub const fn initial_depends_all(mut self) -> Self {
        self.initial_depends_on_all = true;
        self
    }

    /// The continuous-time states an output or a state derivative depends on (model exchange;
    /// the inputs are [`Variable::depends`]).
    pub const fn state_depends(mut self, states: &'static [&'static str]) -> Self {
        self.state_depends_on = states;
        self
    }

    /// The `nominal` attribute (Reals only): the size of the value in normal operation.
    pub const fn nominal(mut self, nominal: f64) -> Self {
        self.nominal = Some(nominal);
        self
    }

    /// The inputs an output depends on directly (direct feedthrough).
    pub const fn depends(mut self, inputs: &'static [&'static str]) -> Self {
        self.depends_on = inputs;
        self
    }

    /// How each dependency of [`Variable::depends`] enters, one per dependency.
    pub const fn kinds(mut self, kinds: &'static [DependencyKind]) -> Self {
        self.depends_kinds = kinds;
        self
    }

    /// The parameters the initial value of a calculated output depends on (the inputs of
    /// [`Variable::depends`] are added to them).
    pub const fn initial_depends(mut self, parameters: &'static [&'static str]) -> Self {
        self.initial_depends_on = parameters;
        self
    }

    /// Bounds declared in the XML (`min`, `max`); the runtime refuses values outside them.
    pub const fn bounds(mut self, min: Option<f64>, max: Option<f64>) -> Self {
        self.min = min;
        self.max = max;
        self
    }

    /// Whether FMI 2.0 lets a master set this variable at all (outside any call-order rule).
    pub fn is_settable(&self) -> bool {
        self.variability != Variability::Constant
            && matches!(self.causality, Causality::Parameter | Causality::Input)
    }

    /// FMI 2.0 table of valid causality/variability/initial combinations, restricted to what
    /// this project declares, plus the start-value rules.
    pub(crate) fn check(&self) -> Result<(), String> {
        use Causality as C;
        use Variability as V;
        match (self.causality, self.variability) {
            (C::Parameter, V::Fixed | V::Tunable) => {
                if self.initial != Some(Initial::Exact) || self.start.is_none() {
                    return Err("a parameter needs initial=\"exact\" and a start value".into());
                }
            }
            (C::Input, V::Continuous | V::Discrete) => {
                if self.initial.is_some() || self.start.is_none() {
                    return Err("an input needs a start value and no initial attribute".into());
                }
            }
            (C::Output, V::Continuous | V::Discrete) => {
                if self.initial == Some(Initial::Calculated) && self.start.is_some() {
                    return Err("a calculated output must not have a start value".into());
                }
            }
            (C::CalculatedParameter, V::Fixed | V::Tunable) => {
                if self.initial == Some(Initial::Exact) || self.start.is_some() {
                    return Err(
                        "a calculated parameter needs initial=\"calculated\" and no start value"
                            .into(),
                    );
                }
            }
            (C::Local, _) => {}
            (c, v) => {
                return Err(format!(
                    "causality {c:?} with variability {v:?} is not used here"
                ));
            }
        }
        if self.description.is_empty() {
            return Err("every variable needs a description".into());
        }
        if let (Some(lo), Some(hi)) = (self.min, self.max)
            && lo > hi
        {
            return Err(format!("min {lo} > max {hi}"));
        }
        if let Some(n) = self.nominal
            && !(matches!(self.kind, Kind::Real { .. }) && n.is_finite() && n > 0.0)
        {
            return Err(format!("nominal {n}: only a Real has one, finite and > 0"));
        }
        if let Some(s) = self.start {
            if !s.is_finite() {
                return Err(format!("start value {s} is not finite"));
            }
            if self.min.is_some_and(|lo| s < lo) || self.max.is_some_and(|hi| s > hi) {
                return Err(format!("start value {s} is outside [min, max]"));
            }
            if matches!(self.kind, Kind::Integer | Kind::Enumeration { .. }) && s.fract() != 0.0 {
                return Err(format!("start value {s} is not an integer"));
            }
        }
        Ok(())
    }
}

const fn unit_or_none(unit: &'static str) -> Option<&'static str> {
    if unit.is_empty() { None } else { Some(unit) }
}
