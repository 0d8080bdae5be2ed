//! The SI units the FMUs use, with their base-unit exponents for `<UnitDefinitions>`.

/// Exponents of the SI base units (kg, m, s) of a unit; all others are zero here.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BaseUnit {
    pub kg: i8,
    pub m: i8,
    pub s: i8,
}

const fn base(kg: i8, m: i8, s: i8) -> BaseUnit {
    BaseUnit { kg, m, s }
}

/// The definition of a unit by name, `None` for a unit this project does not know.
pub fn unit_definition(name: &str) -> Option<BaseUnit> {
    Some(match name {
        "m" => base(0, 1, 0),
        "m/s" => base(0, 1, -1),
        "m/s2" => base(0, 1, -2),
        "s" => base(0, 0, 1),
        "1/s" => base(0, 0, -1),
        "1/s2" => base(0, 0, -2),
        "1/kg" => base(-1, 0, 0),
        "1/m2" => base(0, -2, 0),
        "kg" => base(1, 0, 0),
        "N" => base(1, 1, -2),
        "N/m" => base(1, 0, -2),
        "N.s/m" => base(1, 0, -1),
        "1" => base(0, 0, 0),
        _ => return None,
    })
}
