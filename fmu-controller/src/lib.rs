//! The adaptive position controller of the paper's sec. 3 (cases I-V, with its mass
//! estimator, and case VI) as an FMI 2.0 and 3.0 FMU, co-simulation and model exchange, modelIdentifier `AdaptiveController`.
//!
//! The control law is plain Rust with no FFI (modules below [`variables`]); [`variables`]
//! declares the FMU's variables once; [`fmu`] maps them onto the [`controller::Controller`];
//! the C symbols are exported by the `cdylib/` crate beside it.

pub mod case_vi;
pub mod controller;
pub mod dynamics;
pub mod filters;
pub mod fmu;
pub mod hold;
pub mod interface;
pub mod law;
pub mod mass_estimator;
pub mod notices;
pub mod observer;
pub mod params;
pub mod projection;
pub mod protection;
pub mod reference;
pub mod spr;
pub mod spr_verdict;
pub mod step_watch;
pub mod variables;

pub use fmu::{AdaptiveController, description, fmu_info};

/// The hand-written part of the FMU's `documentation/index.html`.
pub const DOCUMENTATION_HTML: &str = include_str!("../documentation/model.html");

/// This crate's name; the crate that exports its FMI symbols is `<CRATE_NAME>-cdylib`
/// (`cdylib/`), so the packager derives every other name from this one and the model identifier.
pub const CRATE_NAME: &str = env!("CARGO_PKG_NAME");
