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
    /// Every bit: what [`Access::both`] starts from.
    pub const ALL: Access = Access(u8::MAX);
    /// The two bits of the base type, one of the codes below (never 0 for a variable): a code,
    /// not a bit per type, keeps every bit in one byte.
    const TYPE: u8 = 3;
    /// Got and set by fmi2Get/SetReal, Integer (and enumerations), Boolean.
    pub const REAL: u8 = 1;
    pub const INTEGER: u8 = 2;
    pub const BOOLEAN: u8 = 3;
    /// May be set before initialization ends (a parameter or an input, not constant).
    pub const SET_BEFORE: u8 = 4;
    /// May be set after it (an input or a tunable parameter).
    pub const SET_AFTER: u8 = 8;
    /// A parameter: setting it means configuring the model again.
    pub const PARAMETER: u8 = 16;
    /// A local: reading it may need the model's on-demand locals.
    pub const LOCAL: u8 = 32;
    /// A set value must pass more than finiteness: a min, a max or an enumeration's items.
    pub const BOUNDED: u8 = 64;
    /// A continuous state of the description (it has a derivative in `<Derivatives>`): a get
    /// of only states lets the model copy its state instead of computing its outputs
    /// ([`crate::Model::refresh_outputs`]).
    pub const STATE: u8 = 128;

    /// The bits either has: of several value references, whether one of them has a bit.
    #[inline]
    pub const fn either(self, other: Access) -> Access {
        Access(self.0 | other.0)
    }

    /// The bits both have: of several value references, whether all of them have a bit.
    #[inline]
    pub const fn both(self, other: Access) -> Access {
        Access(self.0 & other.0)
    }

    /// Whether every bit of `mask` is set.
    #[inline]
    pub const fn has(self, mask: u8) -> bool {
        self.0 & mask == mask
    }

    /// Whether the variable is of the base type `code` (REAL, INTEGER or BOOLEAN; 0, the
    /// code of no variable, is never).
    #[inline]
    pub const fn is_of(self, code: u8) -> bool {
        code != 0 && self.0 & Self::TYPE == code
    }

    /// Whether a set of the base type `code` may write a finite value without the full check:
    /// of that type, with the `settable` bit (SET_BEFORE or SET_AFTER) and without bounds.
    #[inline]
    pub const fn plain_set(self, code: u8, settable: u8) -> bool {
        code != 0 && self.0 & (Self::TYPE | settable | Self::BOUNDED) == code | settable
    }

    fn of(md: &ModelDescription, var: &model_description::Variable) -> Access {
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
        if md.is_state(var.name) {
            bits |= Self::STATE;
        }
        Access(bits)
    }

    /// The bits of `vr` in `table` (none for a value reference that names no variable).
    #[inline]
    pub fn of_vr(table: &[Access], vr: u32) -> Access {
        table.get(vr as usize).copied().unwrap_or(Access::NONE)
    }

    /// The bits of every variable of `md`, by value reference.
    pub fn table(md: &ModelDescription) -> Vec<Access> {
        md.variables.iter().map(|v| Access::of(md, v)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_description::Variable;

    #[test]
    fn the_bits_say_what_the_full_checks_would() {
        let input = Variable::input_real("u", 0.0, "N", "thrust");
        let bounded = input.bounds(Some(-1.0), None);
        let md = crate::describe(
            "Demo",
            "demo",
            "1",
            vec![],
            model_description::DefaultExperiment {
                start_time: 0.0,
                stop_time: 1.0,
                tolerance: None,
                step_size: 1e-3,
            },
            vec![
                input,
                bounded,
                Variable::output_real("x", "m", "position"),
                Variable::derivative("der_x", "x", "m/s", "velocity"),
            ],
            None,
        );
        let [u, bounded, x, der_x] = Access::table(&md)[..] else {
            panic!("four variables");
        };
        assert!(u.is_of(Access::REAL) && u.has(Access::SET_BEFORE | Access::SET_AFTER));
        assert!(!u.has(Access::PARAMETER) && !u.has(Access::BOUNDED));
        assert!(!u.is_of(Access::INTEGER) && !u.is_of(Access::BOOLEAN) && !u.is_of(0));
        assert!(crate::settable(&md.variables[0], true).is_ok());
        assert!(u.plain_set(Access::REAL, Access::SET_AFTER));
        assert!(!u.plain_set(Access::INTEGER, Access::SET_AFTER) && !u.plain_set(0, 0));
        assert!(
            bounded.has(Access::BOUNDED) && !bounded.plain_set(Access::REAL, Access::SET_AFTER)
        );
        // An output is of its type but settable at no time.
        assert!(x.is_of(Access::REAL) && !x.plain_set(Access::REAL, Access::SET_BEFORE));
        assert!(!Access::NONE.is_of(Access::REAL) && !Access::NONE.plain_set(Access::REAL, 0));
        // The state is the variable a derivative names, not the derivative or an input.
        assert!(x.has(Access::STATE));
        assert!(!der_x.has(Access::STATE) && !u.has(Access::STATE));
        assert!(Access::ALL.both(x).has(Access::STATE) && !x.both(u).has(Access::STATE));
        assert!(Access::NONE.either(der_x).has(Access::LOCAL) && !u.either(x).has(Access::LOCAL));
    }
}
