//! The LuGre mover plant (paper eq. 1-6) as an FMI 2.0 co-simulation FMU, modelIdentifier
//! `LuGreMover`.
//!
//! The physics ([`lugre`], [`load`], [`model`]) is plain Rust with no FFI; [`variables`] declares
//! the FMU's variables once; [`fmu`] maps them onto the model; the C symbols are exported by the
//! `cdylib/` crate beside it (`fmi2_slave::export_fmi2!`).

pub mod fmu;
pub mod load;
pub mod lugre;
pub mod model;
pub mod partials;
pub mod variables;

pub use fmu::{LuGreMover, description, fmu_info};

/// The hand-written part of the FMU's `documentation/index.html`.
pub const DOCUMENTATION_HTML: &str = include_str!("../documentation/model.html");

/// This crate's name; the crate that exports its FMI symbols is `<CRATE_NAME>-cdylib`
/// (`cdylib/`), so the packager derives every other name from this one and the model identifier.
pub const CRATE_NAME: &str = env!("CARGO_PKG_NAME");
