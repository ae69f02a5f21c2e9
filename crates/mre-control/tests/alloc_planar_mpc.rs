//! Heap allocations of the planar MPC's control step (both inverses), counted by the global
//! allocator: none over 2,000 steps of a two-component closed loop on the eccentric cabinet,
//! the pads' lines turning (so the Hessian is factorised again on the way).

mod alloc_support;
mod planar_support;

use alloc_support::count;
use mre_control::planar_registry::{self as mpc_registry, PLANAR_MPC_NAMES};
use mre_control::registry::ControllersConfig;
use mre_model::planar::Plan;
use mre_model::Isolator;
use planar_support::{btu, closed_loop, plant_with, steady_sines};

#[test]
fn the_planar_mpc_step_does_not_allocate() {
    let plant = plant_with(Plan::default());
    let cfg = ControllersConfig::default();
    for name in PLANAR_MPC_NAMES {
        let mut ctl =
            mpc_registry::build::<3, 18>(name, &cfg, Isolator::default(), btu(), &plant, 5e-3)
                .unwrap();
        let (acc, allocs) = count(|| {
            let mut acc = 0.0;
            closed_loop(&mut *ctl, &plant, steady_sines, 2000, 1, |_, _, _, i| {
                acc += i[0] + i[1]
            });
            acc
        });
        assert!(acc.is_finite() && acc > 0.0, "{name}: {acc}");
        println!("{name}: {allocs} allocations over 2000 steps");
        assert_eq!(allocs, 0, "{name}");
    }
}
