//! The thin C-ABI layer: pointer and array guards, conversions between C and Rust types, the
//! instance's panic boundary. Every exported function of [`crate::export_fmi2!`] is one call into
//! here (inside the macro's own panic boundary, [`panic_boundary`]), and here is the `unsafe`
//! code of the project, but for the master's logger callback (`logger.rs`) and the description's
//! lazy cell freed at unload (`InfoCell`, `info.rs`).
//!
//! # Safety
//!
//! Each function's contract is the FMI 2.0 API's for its C function, as far as it is needed to
//! read and write memory. What the functions check (NULL, alignment, which instance made a state)
//! need not be guaranteed; the rest must:
//! - a component `c` is NULL or points to at least 8 readable bytes, and if it is an instance of
//!   this layer, it is not freed and no other thread calls with it at the same time;
//! - an array is NULL, misaligned, or valid for reads (for writes, if it is an output) of the
//!   count given with it;
//! - a string is NULL or NUL-terminated;
//! - an FMU state pointer may be anything: it is read only if the instance made it.

// fmi-sys keeps the C names of the standard's enum constants.
#![allow(non_upper_case_globals)]

mod fmu_state;
mod guard;
mod lifecycle;
mod me;
pub mod shared;
mod status;
mod values;

pub use fmu_state::*;
pub use guard::{PanicDefault, States, c_str, panic_boundary, slice, slice_mut};
pub use lifecycle::*;
pub use me::*;
pub use status::*;
pub use values::*;

crate::__standard_abi!(crate::Fmi2);
