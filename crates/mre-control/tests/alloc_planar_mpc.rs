//! Heap allocations of the planar MPC's control step (both inverses), counted by the global
//! allocator: none over 2,000 steps of a two-component closed loop on the eccentric cabinet,
//! the pads' lines turning (so the Hessian is factorised again on the way).

mod alloc_support;

use alloc_support::count;
use mre_control::planar::PlanarMeasurement;
use mre_control::planar_registry::{self as mpc_registry, PLANAR_MPC_NAMES};
use mre_control::registry::ControllersConfig;
use mre_model::planar::{PlanarBuilding, PlanarPlant, PlanarState};
use mre_model::{Btu, Isolator};

#[test]
fn the_planar_mpc_step_does_not_allocate() {
    let iso = Isolator::default();
    let btu = Btu::for_mass(PlanarBuilding::<f64, 3>::cabinet().shear().total_mass()).unwrap();
    let plant = PlanarPlant::isolated(PlanarBuilding::cabinet(), &iso, &btu).unwrap();
    let cfg = ControllersConfig::default();
    let ground = |t: f64| [3.0 * (7.0 * t).sin(), 2.5 * (5.3 * t + 0.4).sin()];
    for name in PLANAR_MPC_NAMES {
        let mut ctl = mpc_registry::build::<3, 18>(name, &cfg, iso, btu, &plant, 5e-3).unwrap();
        let (acc, allocs) = count(|| {
            let mut s = PlanarState::<f64, 3>::rest();
            let mut acc = 0.0;
            for step in 0..2000 {
                let t = step as f64 * 5e-3;
                let m = PlanarMeasurement {
                    t,
                    state: s,
                    ag: ground(t),
                };
                let i = ctl.step(&m);
                acc += i[0] + i[1];
                s = plant.rk4_step(
                    &s,
                    5e-3,
                    [ground(t), ground(t + 2.5e-3), ground(t + 5e-3)],
                    i,
                );
            }
            acc
        });
        assert!(acc.is_finite() && acc > 0.0, "{name}: {acc}");
        println!("{name}: {allocs} allocations over 2000 steps");
        assert_eq!(allocs, 0, "{name}");
    }
}
