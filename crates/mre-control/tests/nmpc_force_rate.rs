//! The nonlinear MPC's objective options of issue 26's fourth round: the force-rate term (the
//! floor-acceleration changes between period ends, `weight_accel_rate`) and the
//! intensity-scheduled current-rate weight (`intensity_power`). Value, gradient and Gauss–Newton
//! curvature of the force-rate term against central differences of the prediction; the
//! schedule of the current-rate weight against its own formula; bounds and f32/f64 agreement in closed loop; bad settings.

#![allow(clippy::needless_range_loop)]

mod mpc_support;
mod nmpc_support;

use mpc_support::*;
use mre_control::nmpc::intensity::IntensitySchedule;
use mre_control::nmpc::{Nmpc, NmpcSettings};
use mre_model::{Actuation, Plant};
use nmpc_support::*;

const N: usize = 20;

#[test]
fn accel_rate_gradient_and_curvature_match_differences() {
    let (z, ag) = strong_motion_held();
    let (w, rate_ref) = (3.0, 0.5);
    // weight_accel 2 and accel_ref 1.5: the term's scale must not depend on them.
    let off = NmpcSettings {
        weight_accel: 2.0,
        accel_ref: 1.5,
        weight_accel_rate: 0.0,
        // Exact sensitivities: the differences below are of the prediction itself.
        sensitivities_one_step: false,
        ..NmpcSettings::default()
    };
    let on = NmpcSettings {
        weight_accel_rate: w,
        accel_rate_ref: rate_ref,
        ..off
    };
    let base: [f64; N] = core::array::from_fn(|j| 1.0 + 0.2 * j as f64);
    let a = Nmpc::<f64, 3, N>::new(&on, plant()).unwrap();
    let b = Nmpc::<f64, 3, N>::new(&off, plant()).unwrap();
    let (ha, ga, lin) = qp_of(&a, &z, ag, &base);
    let (hb, gb, _) = qp_of(&b, &z, ag, &base);
    // A fresh controller's current in effect is 0 A (its coil estimate).
    let a0 = plant().absolute_accel(&z, ag, Actuation::Current(0.0));
    let a_start = [a0[0], a0[1], a0[2]];
    // Every period its own decision: r_{j,f} = (a_{j,f} − a_{j−1,f}) / rate_ref.
    let ones = [1; N];
    assert!(rate_value(&lin, &a_start, rate_ref, &ones) > 0.0);
    check_term(
        &a,
        &z,
        ag,
        &base,
        &(ha - hb),
        &(ga - gb),
        |l| w * rate_value(l, &a_start, rate_ref, &ones),
        |l| {
            let rows = rate_rows(l, &a_start, rate_ref, &ones);
            rows.into_iter().map(|(_, r)| (w, r)).collect()
        },
        "force-rate term",
    );
}

#[test]
fn intensity_estimate_is_the_decaying_maximum_and_scales_the_rate_weight() {
    let (ts, tau, aref, p) = (5e-3, 0.5, 2.0, 1.5);
    let mut sch = IntensitySchedule::<f64>::new(ts, tau, aref, p);
    assert!(sch.is_on());
    let rec = elcentro();
    let mut e = 0.0_f64;
    for k in 0..2000 {
        let ag = ag_at(&rec, k as f64 * ts);
        sch.update(ag);
        e = ag.abs().max(e * (-ts / tau).exp());
        assert!((sch.estimate() - e).abs() <= 1e-12 * e.max(1.0), "step {k}");
        let want = (aref / e.clamp(aref / 10.0, aref * 10.0)).powf(p);
        assert!((sch.scale() - want).abs() <= 1e-12 * want, "step {k}");
    }
    sch.reset();
    assert_eq!(sch.estimate(), 0.0);
    assert_eq!(
        IntensitySchedule::<f64>::new(ts, tau, aref, 0.0).scale(),
        1.0
    );

    // In the QP: a fresh controller has seen no ground motion (estimate clamped to a_ref/10),
    // so its current-rate weight is 10^p times the set one: the same Hessian and gradient as an
    // unscheduled controller with that weight multiplied by 10^p (the level weight unchanged).
    let (z, ag) = strong_motion_held();
    let base: [f64; N] = core::array::from_fn(|j| 2.0 + 0.1 * j as f64);
    let sched = NmpcSettings {
        intensity_power: p,
        intensity_ref: aref,
        ..NmpcSettings::default()
    };
    let f = 10f64.powf(p);
    let d = NmpcSettings::default();
    let plain = NmpcSettings {
        weight_rate: d.weight_rate * f,
        intensity_power: 0.0,
        ..d
    };
    let a = Nmpc::<f64, 3, N>::new(&sched, plant()).unwrap();
    let b = Nmpc::<f64, 3, N>::new(&plain, plant()).unwrap();
    assert!((a.intensity().1 - f).abs() <= 1e-12 * f);
    let (ha, ga, _) = qp_of(&a, &z, ag, &base);
    let (hb, gb, _) = qp_of(&b, &z, ag, &base);
    assert!((ha - hb).amax() <= 1e-12 * hb.amax(), "Hessian");
    assert!((ga - gb).amax() <= 1e-12 * gb.amax(), "gradient");
}

/// The force-rate term and the schedule on (with the defaults otherwise).
fn new_on() -> NmpcSettings {
    NmpcSettings {
        weight_accel_rate: 0.3,
        intensity_power: 1.0,
        ..NmpcSettings::default()
    }
}

#[test]
fn new_options_keep_the_bounds_in_closed_loop_without_fallbacks() {
    assert_closed_loop_keeps_the_bounds::<N>(&new_on(), 3.5);
}

#[test]
fn f32_follows_f64_with_the_new_options() {
    assert_f32_follows_f64::<N>(&new_on(), "with the force-rate term and the schedule");
}

#[test]
fn bad_new_settings_are_errors_that_name_them() {
    let d = NmpcSettings::default;
    assert_each_refused_naming::<N>(&[
        (
            NmpcSettings {
                weight_accel_rate: -1.0,
                ..d()
            },
            "weight_accel_rate",
        ),
        (
            NmpcSettings {
                weight_accel_rate: 1.0,
                weight_accel: 0.0,
                ..d()
            },
            "weight_accel_rate (needs weight_accel > 0)",
        ),
        (
            NmpcSettings {
                accel_rate_ref: f64::NAN,
                ..d()
            },
            "accel_rate_ref",
        ),
        (
            NmpcSettings {
                intensity_power: 4.5,
                ..d()
            },
            "intensity_power",
        ),
        (
            NmpcSettings {
                intensity_power: f64::INFINITY,
                ..d()
            },
            "intensity_power",
        ),
        (
            NmpcSettings {
                intensity_ref: 0.0,
                ..d()
            },
            "intensity_ref",
        ),
        (
            NmpcSettings {
                intensity_tau_s: -2.0,
                ..d()
            },
            "intensity_tau_s",
        ),
    ]);
}
