//! The per-sample side of a study (Monte Carlo runs and sweeps of the closed loop): samples in,
//! rows of figures of merit out, as JSON lines. The study itself (its spec, the draws, the engines
//! that farm samples out, the tables and plots) is the Python package `study/lugre_study`, which
//! calls `lugre-servo study-run`; the samples run here, on the packaged FMUs and the Rust master.

pub mod merit;
pub mod runner;
pub mod sample;

pub use merit::Row;
pub use runner::{check_stream, run_stream};
pub use sample::Sample;
