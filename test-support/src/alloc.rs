//! A counting global allocator. A test binary that proves a path does not allocate (or frees
//! all it allocated) installs it with
//!
//! ```
//! #[global_allocator]
//! static ALLOC: test_support::alloc::Counting = test_support::alloc::Counting;
//! # fn main() {
//! # use test_support::alloc::{counted, net_bytes};
//! # let before = net_bytes();
//! let (v, n) = counted(|| vec![1u8; 16]);
//! assert_eq!((v.len(), n), (16, 1));
//! # drop(v);
//! # assert_eq!(net_bytes(), before);
//! # }
//! ```
//!
//! and reads this thread's counters around the code under test: [`counted`] for the
//! allocations inside a call, [`allocations`] for a running count, [`net_bytes`] for a leak
//! check. Per thread, so the test harness and tests running in parallel on other threads do not
//! count.
//!
//! Without the `#[global_allocator]` line the counters stay at zero: each test that relies on
//! them also checks that they see a `Vec` allocate.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// Forwards to [`System`]; counts, per thread, the allocations (alloc, alloc_zeroed, realloc)
/// and the net bytes held.
pub struct Counting;

thread_local! {
    // Const-initialised and without Drop: touching them never allocates, and they need no
    // destructor registration.
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
    static NET_BYTES: Cell<i64> = const { Cell::new(0) };
}

fn note(allocations: u64, bytes: i64) {
    // try_with: thread-locals may be gone while a thread shuts down.
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + allocations));
    let _ = NET_BYTES.try_with(|n| n.set(n.get() + bytes));
}

fn size(layout: Layout) -> i64 {
    layout.size() as i64
}

// SAFETY: every method forwards its arguments unchanged to `System`, which upholds the
// `GlobalAlloc` contract; the counting touches only const-initialised thread-locals, which
// neither allocate nor unwind.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(1, size(layout));
        // SAFETY: the caller's contract, passed on.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note(1, size(layout));
        // SAFETY: the caller's contract, passed on.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        note(0, -size(layout));
        // SAFETY: the caller's contract, passed on (every block came from `System`, through
        // this allocator).
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(1, new_size as i64 - size(layout));
        // SAFETY: the caller's contract, passed on (as for dealloc).
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Allocations (alloc, alloc_zeroed, realloc) this thread has made so far.
pub fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

/// Bytes this thread has allocated and not freed so far (negative when it freed blocks other
/// threads allocated).
pub fn net_bytes() -> i64 {
    NET_BYTES.with(Cell::get)
}

/// Runs `f`; returns its result and the allocations this thread made inside it.
pub fn counted<T>(f: impl FnOnce() -> T) -> (T, u64) {
    let before = allocations();
    let r = f();
    (r, allocations() - before)
}
