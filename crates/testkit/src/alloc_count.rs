//! A counting global allocator for the allocation tests: a test binary
//! installs [`CountingAlloc`] as its `#[global_allocator]` and asserts that an
//! analysis's inner loop allocates nothing (the count for N and for 2N
//! iterations is the same, so that the set-up's allocations cancel).
//!
//! `GlobalAlloc` is an unsafe trait, so this module is the one place of the
//! workspace that allows unsafe code (the crate denies it, the workspace
//! forbids it): each method passes its call to the system allocator
//! unchanged and counts it.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    // Per thread: the test harness runs tests in parallel.
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn count() {
    // During thread teardown the counter may be gone; that allocation is not ours to count.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

/// The system allocator, counting every allocation and reallocation of the calling thread.
pub struct CountingAlloc;

// SAFETY: every method forwards to `System` with the caller's arguments, so
// `System`'s guarantees hold unchanged; the counter is a thread-local `Cell`
// initialised without allocation.
unsafe impl GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: the caller's contract is `System::alloc`'s.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: as `alloc`.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System` through this allocator with `layout`.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: as `dealloc`, and the caller's contract on `new_size` is `System::realloc`'s.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Allocations (and reallocations) made by the calling thread so far, under [`CountingAlloc`].
pub fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

/// The allocations `f` makes on the calling thread, and its result.
pub fn allocations_in<R>(f: impl FnOnce() -> R) -> (u64, R) {
    let before = allocations();
    let r = f();
    (allocations() - before, r)
}
