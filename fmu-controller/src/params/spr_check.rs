//! How the SPR verdict of eq 11-15 is reported (the verdict itself: `crate::spr_verdict`).

/// How the verdict is reported when G(s) is not SPR.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SprCheck {
    /// Logged once under `logEvents`; every call returns fmi2OK. Default.
    Inform,
    /// Logged once as a warning: the call that initializes returns fmi2Warning.
    Warning,
    /// Initialization is refused with fmi2Error and the reason.
    Error,
}

impl SprCheck {
    /// Its item in the FMU's enumeration `SprCheck`, numbered from 1 in declaration order.
    pub const fn item(self) -> i32 {
        self as i32 + 1
    }

    pub fn from_item(item: i64) -> Result<Self, String> {
        match item {
            1 => Ok(SprCheck::Inform),
            2 => Ok(SprCheck::Warning),
            3 => Ok(SprCheck::Error),
            other => Err(format!("spr_check = {other}: expected 1, 2 or 3")),
        }
    }
}

/// The enumeration items of `spr_check`.
pub const SPR_CHECK_ITEMS: [(&str, &str); 3] = [
    (
        "inform",
        "log the verdict once under logEvents, return fmi2OK (default)",
    ),
    ("warning", "log it once as a warning: fmi2Warning"),
    (
        "error",
        "refuse initialization (fmi2Error) when G(s) is not SPR",
    ),
];
