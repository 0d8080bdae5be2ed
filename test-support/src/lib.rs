//! What the workspace's tests share, so that each test binary does not carry its own copy:
//!
//! - [`alloc`]: a counting global allocator, for the tests that prove a code path does not
//!   touch the heap or frees all it took;
//! - [`lugre`]: the paper's plant written again from the paper (Table 1, eq. 1-6), independent
//!   of fmu-plant's code, and the tight DOPRI5 reference step the tests compare with;
//! - [`outputs`]: the names of the FMUs' outputs, in the order the tests compare them.
//!
//! A dev-dependency only; it depends on neither FMU crate (see Cargo.toml).

pub mod alloc;
pub mod lugre;
pub mod outputs;
