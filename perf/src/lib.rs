//! Performance tools: the comparison harness (`bench-compare`), real-time stepping (`hil`), and
//! what the criterion benches in `benches/` share (the FMUs through their C ABI, the closed loop
//! in plain Rust, motion phases). Every closed loop here is run by the one Gauss-Seidel master
//! of `lugre_servo::master`. Figures, never timed assertions: nothing here fails because
//! something is slow.

pub mod accuracy;
pub mod compare;
pub mod driver;
pub mod ffi;
pub mod hil;
pub mod phases;
pub mod plain_loop;
pub mod scenario;
