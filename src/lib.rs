//! The user-facing side of the LuGre servo FMUs: packaging the cdylibs into .fmu archives, and
//! (through the `fmi` importer) running them.

pub mod archive;
pub mod closed_loop;
pub mod continuous;
pub mod docs;
pub mod fmu_log;
pub mod open_loop;
pub mod package;
pub mod paper;
pub mod perf;
pub mod plots;
pub mod profiles;
pub mod report;
pub mod slave;
pub mod soak;
pub mod ssp;
pub mod sweep;
