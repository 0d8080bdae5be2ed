//! Open-loop thrust profiles for exercising the plant alone: each reaches one friction regime.

use std::f64::consts::PI;

/// A named force profile u(t) in newtons.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Profile {
    /// 0.1 N/s: presliding. At constant mass it breaks away near Fs = 1.5 N at about 15 s; with
    /// the default load schedule the break-away force grows with M (Fs M/M0), so it stays stuck.
    Ramp,
    /// 2 N at 0.25 Hz: sliding both ways, sticking around each reversal.
    Sine,
    /// At rest until 8 s, then a 4 N sine at 1.5 rad/s: sliding and reversing across the 10 s
    /// load step, mostly stuck after the 20 s one (break-away force 4.5 N at 3 kg).
    Loaded,
}

impl Profile {
    pub const ALL: [Profile; 3] = [Profile::Ramp, Profile::Sine, Profile::Loaded];

    pub fn name(self) -> &'static str {
        match self {
            Profile::Ramp => "ramp",
            Profile::Sine => "sine",
            Profile::Loaded => "loaded",
        }
    }

    pub fn from_name(name: &str) -> Option<Profile> {
        Profile::ALL.into_iter().find(|p| p.name() == name)
    }

    pub fn force(self, t: f64) -> f64 {
        match self {
            Profile::Ramp => 0.1 * t,
            Profile::Sine => 2.0 * (2.0 * PI * 0.25 * t).sin(),
            Profile::Loaded if t < 8.0 => 0.0,
            Profile::Loaded => 4.0 * (1.5 * (t - 8.0)).sin(),
        }
    }
}
