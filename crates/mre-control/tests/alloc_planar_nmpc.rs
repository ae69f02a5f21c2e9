//! Heap allocations of `planar-nmpc`'s control step, counted by the global allocator: none
//! over 1,000 steps of a two-component closed loop on the eccentric cabinet.

mod alloc_support;

use alloc_support::count;
use mre_control::planar::PlanarMeasurement;
use mre_control::planar_registry::{self as registry, PLANAR_NMPC};
use mre_control::registry::ControllersConfig;
use mre_model::planar::{PlanarBuilding, PlanarPlant, PlanarState};
use mre_model::{Btu, Isolator};

#[test]
fn the_planar_nmpc_step_does_not_allocate() {
    let iso = Isolator::default();
    let btu = Btu::for_mass(PlanarBuilding::<f64, 3>::cabinet().shear().total_mass()).unwrap();
    let plant = PlanarPlant::isolated(PlanarBuilding::cabinet(), &iso, &btu).unwrap();
    let cfg = ControllersConfig::default();
    let ground = |t: f64| [3.0 * (7.0 * t).sin(), 2.5 * (5.3 * t + 0.4).sin()];
    let mut ctl = registry::build::<3, 18>(PLANAR_NMPC, &cfg, iso, btu, &plant, 5e-3).unwrap();
    let (acc, allocs) = count(|| {
        let mut s = PlanarState::<f64, 3>::rest();
        let mut acc = 0.0;
        for step in 0..1000 {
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
    assert!(acc.is_finite() && acc > 0.0, "{acc}");
    assert_eq!(allocs, 0);
}
