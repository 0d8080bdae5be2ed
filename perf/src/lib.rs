//! Performance tools: the comparison harness (`bench-compare`), real-time stepping (`hil`), and
//! what the criterion benches in `benches/` share (the FMUs through their C ABI, motion phases).
//! Figures, never timed assertions: nothing here fails because something is slow.

pub mod compare;
pub mod driver;
pub mod ffi;
pub mod hil;
pub mod phases;
