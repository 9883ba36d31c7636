//! A counting global allocator: every allocation made on the calling thread is counted
//! (the harness's other threads, and tests running in parallel, are not), for the tests
//! that a step allocates nothing. A test binary installs it with
//!
//! ```ignore
//! #[global_allocator]
//! static GLOBAL: test_support::alloc::Counting = test_support::alloc::Counting;
//! ```
//!
//! and reads [`allocations`] before and after the calls it watches.
//!
//! The one `unsafe` of the crate: `GlobalAlloc` is an unsafe trait, and its methods are
//! unsafe functions. Each forwards its arguments unchanged to `System`, whose contract is
//! the caller's, so the allocator is exactly as sound as `System`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// The allocator: `System`, counting allocations, zeroed allocations and reallocations.
pub struct Counting;

thread_local! {
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

fn count() {
    // try_with: the allocator may run while this thread's locals are being torn down.
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
}

/// The allocations counted on this thread so far (while [`Counting`] is the global
/// allocator; otherwise always 0).
pub fn allocations() -> u64 {
    ALLOCS.with(|c| c.get())
}

// SAFETY: every method forwards to `System` with the caller's arguments (see the module).
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: the caller's contract for `alloc`, passed on.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: as for `alloc`.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: `ptr` came from this allocator, which is `System`'s.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as for `realloc`.
        unsafe { System.dealloc(ptr, layout) }
    }
}
