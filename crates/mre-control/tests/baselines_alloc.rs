//! The control step of every baseline makes no heap allocation (counted by a wrapping
//! global allocator, per thread).

mod alloc_support;

use mre_control::baselines::{build, BaselineConfig, NAMES};
use mre_control::{Controller, Measurement};
use mre_model::{Btu, Isolator, ShearBuilding, State};

#[test]
fn control_steps_do_not_allocate() {
    let bld = ShearBuilding::<f64, 3>::cabinet();
    let iso = Isolator::<f64>::default();
    let btu = Btu::for_mass(bld.total_mass()).unwrap();
    let cfg = BaselineConfig::<f64>::default();
    alloc_support::assert_counter_works();
    for name in NAMES {
        let mut c = build::<f64, 3, 6>(name, iso, btu, bld, 5e-3, &cfg).unwrap();
        let before = alloc_support::allocations();
        let mut sum = 0.0;
        for k in 0..1000 {
            let t = k as f64 * 5e-3;
            let x1 = 4e-3 * (7.0 * t).sin();
            let v1 = 0.03 * (7.0 * t).cos();
            let m = Measurement {
                t,
                state: State {
                    x: [x1, x1 * 1.05, x1 * 1.1].into(),
                    v: [v1, v1 * 1.05, v1 * 1.1].into(),
                },
                ag: if k == 500 { f64::NAN } else { (3.0 * t).sin() },
            };
            sum += c.step(&m).current;
        }
        let after = alloc_support::allocations();
        assert_eq!(
            after - before,
            0,
            "{name} allocated {} times",
            after - before
        );
        assert!(sum.is_finite());
    }
}
