//! Heap allocations of the nonlinear MPC's control step, counted by a global allocator: none
//! over 400 steps of El Centro ×1.0 (measurements made before counting).

mod mpc_support;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use mpc_support::*;
use mre_control::nmpc::{Nmpc, NmpcSettings};
use mre_control::{Controller, Measurement};
use mre_model::{Actuation, Plant, State};

struct Counting;

static COUNT: AtomicU64 = AtomicU64::new(0);
static ON: AtomicBool = AtomicBool::new(false);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if ON.load(Ordering::Relaxed) {
            COUNT.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if ON.load(Ordering::Relaxed) {
            COUNT.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn nmpc_step_allocates_nothing() {
    let rec = elcentro();
    let p = plant();
    let mut ctl = Nmpc::<f64, 3, 20>::new(&NmpcSettings::default(), p).unwrap();
    // The closed loop first, to collect the measurements it meets.
    let mut ms = Vec::with_capacity(400);
    let mut s = State::<f64, 3>::rest();
    for k in 0..400 {
        let t = k as f64 * PLANT_DT * SUBSTEPS as f64;
        let m = Measurement {
            t,
            state: s,
            ag: ag_at(&rec, t),
        };
        ms.push(m);
        let i = ctl.step(&m).current;
        for j in 0..SUBSTEPS {
            let t0 = t + j as f64 * PLANT_DT;
            let ag = [t0, t0 + PLANT_DT / 2.0, t0 + PLANT_DT].map(|tt| ag_at(&rec, tt));
            s = p.rk4_step(&s, PLANT_DT, ag, Actuation::Current(i));
        }
    }
    ctl.reset();
    COUNT.store(0, Ordering::SeqCst);
    ON.store(true, Ordering::SeqCst);
    let mut sum = 0.0;
    for m in &ms {
        sum += ctl.step(m).current;
    }
    ON.store(false, Ordering::SeqCst);
    let n = COUNT.load(Ordering::SeqCst);
    assert!(sum.is_finite());
    assert_eq!(n, 0, "allocations in 400 nmpc steps");
}
