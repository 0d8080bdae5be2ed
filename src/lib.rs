//! The user-facing side of the LuGre servo FMUs, by role:
//!
//! - [`package`]: the FMU cdylibs built and written as reproducible .fmu archives, with their
//!   documentation, and the closed loop of both as an SSP;
//! - [`master`]: the one Gauss-Seidel co-simulation master, generic over how an FMU is reached,
//!   with the `fmi` importer as the way this crate reaches them;
//! - [`continuous`]: the same closed loop integrated as one continuous system, which every
//!   co-simulation is compared with;
//! - [`paper`]: the paper's scenario end to end (results, figures, report) and the sweep of its
//!   ambiguous readings;
//! - [`soak`]: the memory soak that valgrind runs;
//! - [`study`]: one sample of a Monte Carlo study or sweep, as `lugre-servo study-run` runs it
//!   for the study driver (`study/lugre_study`).
//!
//! Data flows one way: package -> master -> paper.

pub mod continuous;
pub mod master;
pub mod package;
pub mod paper;
pub mod soak;
pub mod study;

// The Rust blocks of the project's pages, run as doctests by `scripts/docs_check.py examples`.
#[cfg(all(doctest, docs_examples))]
pub mod docs_examples;
