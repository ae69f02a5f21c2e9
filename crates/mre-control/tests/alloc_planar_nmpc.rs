//! Heap allocations of `planar-nmpc`'s control step, counted by the global allocator: none
//! over 1,000 steps of a two-component closed loop on the eccentric cabinet (the loop of
//! `alloc_planar_mpc.rs`).

mod alloc_support;
mod planar_support;

use alloc_support::count;
use mre_control::planar_registry::{self as registry, PLANAR_NMPC};
use mre_control::registry::ControllersConfig;
use mre_model::planar::Plan;
use mre_model::Isolator;
use planar_support::{btu, closed_loop, plant_with, steady_sines};

#[test]
fn the_planar_nmpc_step_does_not_allocate() {
    let plant = plant_with(Plan::default());
    let cfg = ControllersConfig::default();
    let mut ctl =
        registry::build::<3, 18>(PLANAR_NMPC, &cfg, Isolator::default(), btu(), &plant, 5e-3)
            .unwrap();
    let (acc, allocs) = count(|| {
        let mut acc = 0.0;
        closed_loop(&mut *ctl, &plant, steady_sines, 1000, 1, |_, _, _, i| {
            acc += i[0] + i[1]
        });
        acc
    });
    assert!(acc.is_finite() && acc > 0.0, "{acc}");
    assert_eq!(allocs, 0);
}
