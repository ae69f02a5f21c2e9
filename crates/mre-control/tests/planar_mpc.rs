//! The planar MPC in a closed loop: each pad's clamp holds at every control instant.

// Per-pad arrays read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use mre_control::planar::PlanarMeasurement;
use mre_control::planar_registry::{self as mpc_registry, PLANAR_MPC_NAMES};
use mre_control::registry::ControllersConfig;
use mre_model::planar::{PlanarBuilding, PlanarPlant, PlanarState, PADS};
use mre_model::{Btu, Isolator, ShearBuilding};

fn btu() -> Btu<f64> {
    Btu::for_mass(ShearBuilding::<f64, 3>::cabinet().total_mass()).unwrap()
}

/// Each pad's current stays in [0, I_safe(|u_k|)] at every control instant of a 0.4 g
/// two-component closed loop on the eccentric cabinet, for both inverses; the law works
/// (currents vary) and its QPs are solved.
#[test]
fn each_pads_clamp_holds_in_a_closed_loop() {
    let iso = Isolator::default();
    let plant = PlanarPlant::isolated(PlanarBuilding::cabinet(), &iso, &btu()).unwrap();
    let cfg = ControllersConfig::default();
    for name in PLANAR_MPC_NAMES {
        let mut ctl = mpc_registry::build::<3, 18>(name, &cfg, iso, btu(), &plant, 5e-3).unwrap();
        assert_eq!(ctl.name(), name);
        let mut s = PlanarState::<f64, 3>::rest();
        let g = 9.81 * 0.4;
        let ground = |t: f64| {
            [
                g * (2.0 * std::f64::consts::PI * 1.3 * t).sin() * (-0.3 * t).exp(),
                0.8 * g * (2.0 * std::f64::consts::PI * 0.9 * t + 0.5).sin() * (-0.3 * t).exp(),
            ]
        };
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for step in 0..1200 {
            let t = step as f64 * 5e-3;
            let m = PlanarMeasurement {
                t,
                state: s,
                ag: ground(t),
            };
            let i = ctl.step(&m);
            for k in 0..PADS {
                let u = plant.pad_deflection(&s, k).norm();
                let safe = plant.pads[k].isolator.safe_current(u);
                assert!(
                    i[k] >= 0.0 && i[k] <= safe + 1e-12,
                    "{name} pad {k} at {t} s: {} A, I_safe {safe} A",
                    i[k]
                );
                lo = lo.min(i[k]);
                hi = hi.max(i[k]);
            }
            for sub in 0..5 {
                let ts = t + sub as f64 * 1e-3;
                s = plant.rk4_step(
                    &s,
                    1e-3,
                    [ground(ts), ground(ts + 5e-4), ground(ts + 1e-3)],
                    i,
                );
            }
            assert!(s.is_finite());
        }
        assert!(hi - lo > 0.5, "{name}: currents {lo}..{hi} A");
    }
}
