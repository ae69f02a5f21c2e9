//! The network inverse allocates nothing per step: a counting global allocator.
//!
//! Allocations are counted per thread, so that the test harness's own threads (which may
//! allocate while this test runs, e.g. on a loaded machine) are not counted.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use mre_control::nn::NnInverse;
use mre_control::InverseModel;

struct Counting;

thread_local! {
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: forwards to the system allocator, only counting calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn run<T: mre_model::Real>(nn: &mut NnInverse<T>) -> T {
    let mut sum = T::zero();
    for k in 0..10_000 {
        let t = mre_model::c::<T>(k as f64 * 5e-3);
        let x = mre_model::c::<T>(3e-3) * (t * mre_model::c(12.0)).sin();
        let v = mre_model::c::<T>(0.036) * (t * mre_model::c(12.0)).cos();
        let f = mre_model::c::<T>(150.0) * (t * mre_model::c(7.0)).sin();
        sum += nn.current(x, v, f).current;
    }
    sum
}

#[test]
fn ten_thousand_steps_allocate_nothing() {
    let mut n64 = NnInverse::<f64>::default_network();
    let mut n32 = NnInverse::<f32>::default_network();
    // The counter sees this thread's allocations: one is counted here.
    let c0 = ALLOCS.with(|a| a.get());
    let probe: Vec<u8> = Vec::with_capacity(16);
    assert!(ALLOCS.with(|a| a.get()) > c0 && probe.capacity() >= 16);
    let before = ALLOCS.with(|a| a.get());
    let s64 = run(&mut n64);
    let s32 = run(&mut n32);
    let after = ALLOCS.with(|a| a.get());
    assert_eq!(after - before, 0, "allocations during 2 × 10,000 steps");
    assert!(s64.is_finite() && s32.is_finite() && s64 > 0.0);
    assert_eq!(n64.stats().steps, 10_000);
}
