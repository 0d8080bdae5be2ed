//! What the workspace's tests share, so that each test binary does not carry its own copy:
//!
//! - [`alloc`]: a counting global allocator, for the tests that prove a code path does not
//!   touch the heap or frees all it took.
//!
//! A dev-dependency only; it depends on neither FMU crate (see Cargo.toml).

pub mod alloc;
