//! The planar MPC in a closed loop: each pad's clamp holds at every control instant.

// Per-pad arrays read best with explicit indices.
#![allow(clippy::needless_range_loop)]

mod planar_support;

use mre_control::planar_registry::{self as mpc_registry, PLANAR_MPC_NAMES};
use mre_control::registry::ControllersConfig;
use mre_model::planar::{Plan, PADS};
use mre_model::Isolator;
use planar_support::{btu, closed_loop, plant_with, two_component};

/// Each pad's current stays in [0, I_safe(|u_k|)] at every control instant of a 0.4 g
/// two-component closed loop on the eccentric cabinet, for both inverses; the law works
/// (currents vary) and its QPs are solved.
#[test]
fn each_pads_clamp_holds_in_a_closed_loop() {
    let iso = Isolator::default();
    let plant = plant_with(Plan::default());
    let cfg = ControllersConfig::default();
    for name in PLANAR_MPC_NAMES {
        let mut ctl = mpc_registry::build::<3, 18>(name, &cfg, iso, btu(), &plant, 5e-3).unwrap();
        assert_eq!(ctl.name(), name);
        let ground = |t: f64| two_component(0.4, 0.0, t);
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        let end = closed_loop(&mut *ctl, &plant, ground, 1200, 5, |_, t, s, i| {
            assert!(s.is_finite());
            for k in 0..PADS {
                let u = plant.pad_deflection(s, k).norm();
                let safe = plant.pads[k].isolator.safe_current(u);
                assert!(
                    i[k] >= 0.0 && i[k] <= safe + 1e-12,
                    "{name} pad {k} at {t} s: {} A, I_safe {safe} A",
                    i[k]
                );
                lo = lo.min(i[k]);
                hi = hi.max(i[k]);
            }
        });
        assert!(end.is_finite());
        assert!(hi - lo > 0.5, "{name}: currents {lo}..{hi} A");
    }
}
