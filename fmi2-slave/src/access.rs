//! What a get or set may do with each value reference, as a few bits per variable, computed
//! once per description ([`crate::FmuInfo`]): the hot path of fmi2Get/SetReal checks a value
//! reference with one index and one mask instead of reading the variable's declaration. A
//! value reference the bits refuse, or a value whose variable has bounds, takes the full check
//! (`values.rs`), which names the cause.

use model_description::{Causality, Kind, ModelDescription, Variability};

/// The bits of one variable (0 for a value reference that names none).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Access(u8);

impl Access {
    /// A value reference that names no variable.
    pub const NONE: Access = Access(0);
    /// Got and set by fmi2Get/SetReal, Integer (and enumerations), Boolean.
    pub const REAL: u8 = 1;
    pub const INTEGER: u8 = 2;
    pub const BOOLEAN: u8 = 4;
    /// May be set before initialization ends (a parameter or an input, not constant).
    pub const SET_BEFORE: u8 = 8;
    /// May be set after it (an input or a tunable parameter).
    pub const SET_AFTER: u8 = 16;
    /// A parameter: setting it means configuring the model again.
    pub const PARAMETER: u8 = 32;
    /// A local: reading it may need the model's on-demand locals.
    pub const LOCAL: u8 = 64;
    /// A set value must pass more than finiteness: a min, a max or an enumeration's items.
    pub const BOUNDED: u8 = 128;

    /// Whether every bit of `mask` is set.
    #[inline]
    pub const fn has(self, mask: u8) -> bool {
        self.0 & mask == mask
    }

    fn of(var: &model_description::Variable) -> Access {
        let ty = match var.kind {
            Kind::Real { .. } => Self::REAL,
            Kind::Integer | Kind::Enumeration { .. } => Self::INTEGER,
            Kind::Boolean => Self::BOOLEAN,
        };
        let mut bits = ty;
        if var.is_settable() {
            bits |= Self::SET_BEFORE;
            if var.causality != Causality::Parameter || var.variability == Variability::Tunable {
                bits |= Self::SET_AFTER;
            }
        }
        if var.causality == Causality::Parameter {
            bits |= Self::PARAMETER;
        }
        if var.causality == Causality::Local {
            bits |= Self::LOCAL;
        }
        let enumeration = matches!(var.kind, Kind::Enumeration { .. });
        if var.min.is_some() || var.max.is_some() || enumeration {
            bits |= Self::BOUNDED;
        }
        Access(bits)
    }

    /// The bits of every variable of `md`, by value reference.
    pub fn table(md: &ModelDescription) -> Vec<Access> {
        md.variables.iter().map(Access::of).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_description::Variable;

    #[test]
    fn the_bits_say_what_the_full_checks_would() {
        let input = Variable::input_real("u", 0.0, "N", "thrust");
        let a = Access::of(&input);
        assert!(a.has(Access::REAL | Access::SET_BEFORE | Access::SET_AFTER));
        assert!(!a.has(Access::PARAMETER) && !a.has(Access::BOUNDED) && !a.has(Access::INTEGER));
        assert!(crate::settable(&input, true).is_ok());
        let bounded = input.bounds(Some(-1.0), None);
        assert!(Access::of(&bounded).has(Access::BOUNDED));
    }
}
