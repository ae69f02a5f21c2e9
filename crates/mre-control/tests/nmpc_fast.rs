//! The fast variant of `nmpc` (`nmpc::fast`: N = 10 blocked over 100 ms, two RK4 substeps per
//! control period): its prediction against the plant's fine (1 ms) RK4 along the same plan
//! within a stated tolerance, and its closed loop keeps the bounds.

#![allow(clippy::needless_range_loop)]

mod mpc_support;
mod nmpc_support;

use mpc_support::*;
use mre_control::nmpc::fast::{fast_settings, FAST_HORIZON};
use mre_control::nmpc::{blocks, Linearisation, Nmpc};
use mre_model::{Actuation, Plant};
use nmpc_support::*;

const N: usize = FAST_HORIZON;

/// The fast prediction's floor accelerations against the plant's 1-ms RK4 along the same plan
/// (the current of each decision held over its periods, the ground acceleration held at its
/// last measured value, as the prediction assumes): the worst error over the horizon relative
/// to the largest floor acceleration of the fine prediction. Tolerance 0.5 %: an RK4 of 2.5 ms
/// against one of 1 ms on the cabinet, over 100 ms of strong motion with the currents moving
/// 0–6 A (measured 1.75e-3 on the accelerations, 1.07e-3 on the stroke; printed). The stroke
/// (m) within 0.5 % of its largest value along the horizon as well.
#[test]
fn fast_prediction_follows_the_fine_rk4_within_half_a_percent() {
    let p = plant();
    let (z0, _, ag) = strong_motion_state();
    let s = fast_settings();
    let lengths = blocks::lengths::<N>(&s.schedule());
    let ctl = Nmpc::<f64, 3, N>::new(&s, p).unwrap();
    let mut worst_accel = 0.0_f64;
    let mut worst_stroke = 0.0_f64;
    for plan in 0..3 {
        let u: [f64; N] = core::array::from_fn(|j| ((j + plan) as f64 * 1.37 + plan as f64) % 6.0);
        let mut lin = Linearisation::<f64, 3, N>::default();
        ctl.predict_into(&z0, ag, &u, &mut lin);
        let mut st = z0;
        let (mut a_scale, mut x_scale) = (0.0_f64, 0.0_f64);
        let (mut a_err, mut x_err) = (0.0_f64, 0.0_f64);
        for j in 0..N {
            for _ in 0..lengths[j] * SUBSTEPS {
                st = p.rk4_step(&st, PLANT_DT, [ag; 3], Actuation::Current(u[j]));
            }
            let a = p.absolute_accel(&st, ag, Actuation::Current(u[j]));
            for f in 0..3 {
                a_scale = a_scale.max(a[f].abs());
                a_err = a_err.max((lin.accel[j][f] - a[f]).abs());
            }
            x_scale = x_scale.max(st.x[0].abs());
            x_err = x_err.max((lin.x1_end[j] - st.x[0]).abs());
        }
        worst_accel = worst_accel.max(a_err / a_scale);
        worst_stroke = worst_stroke.max(x_err / x_scale);
    }
    println!("fast vs 1-ms RK4: accelerations {worst_accel:.3e}, stroke {worst_stroke:.3e}");
    assert!(worst_accel <= 5e-3, "accelerations {worst_accel:e}");
    assert!(worst_stroke <= 5e-3, "stroke {worst_stroke:e}");
}

/// The fast variant in closed loop on 3 s of El Centro ×1.0: no fallback, every command and
/// plan current within its cap.
#[test]
fn fast_variant_keeps_the_bounds_in_closed_loop() {
    let peak = assert_closed_loop_keeps_the_bounds::<N>(&fast_settings(), 3.0);
    assert!(peak > 1e-3, "the record moves the isolator: {peak}");
}

/// Its f32 twin follows it (the shared 0.05 A tolerance of `nmpc_support`).
#[test]
fn fast_f32_follows_f64() {
    assert_f32_follows_f64::<N>(&fast_settings(), "fast variant");
}
