//! The counting global allocator of the allocation-freedom tests (`alloc_*.rs`,
//! `baselines_alloc.rs`): one copy, included by each test file with `mod alloc_support;`
//! (a test file is its own crate, so each gets its own global allocator).
//!
//! Allocations are counted per thread, so that the test harness's other threads (which may
//! allocate while a test runs, e.g. on a loaded machine or with tests in parallel) are not
//! counted: [`count`] sees only what the closure itself allocates.
#![allow(dead_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// Forwards to the system allocator; counts `alloc` and `realloc` calls of each thread.
pub struct Counting;

thread_local! {
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

/// One more allocation on this thread (a no-op while the thread's storage is torn down).
fn bump() {
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: every call is forwarded unchanged to the system allocator; only a counter of this
// thread (a `Cell` with a const initialiser: no allocation, no destructor) is touched.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        bump();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        bump();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations (and reallocations) this thread has made so far.
pub fn allocations() -> u64 {
    ALLOCS.with(|c| c.get())
}

/// Runs `f` and returns its result with the allocations this thread made meanwhile.
pub fn count<R>(f: impl FnOnce() -> R) -> (R, u64) {
    let before = allocations();
    let r = f();
    (r, allocations() - before)
}

/// The counter sees allocations (so that a zero from [`count`] means something).
pub fn assert_counter_works() {
    let (v, n) = count(|| std::hint::black_box(Vec::<u8>::with_capacity(16)));
    assert!(
        n >= 1 && v.capacity() >= 16,
        "the counting allocator missed an allocation"
    );
}
