//! The nonlinear MPC's horizon as a setting and its non-uniform move blocking
//! (`nmpc::blocks`): the prediction of a non-uniform schedule is the plant's RK4 over each
//! decision's own length, its sensitivities and the blocked objective's gradient and
//! curvature match central differences, the schedule of ones is today's controller bit for
//! bit, the plan is mapped onto the new grid, the bounds hold in closed loop, and bad horizons
//! and schedules are refused naming what is wrong.

#![allow(clippy::needless_range_loop)]

mod mpc_support;
mod nmpc_support;

use mpc_support::*;
use mre_control::nmpc::{Linearisation, Nmpc, NmpcAtHorizon, NmpcSettings};
use mre_control::Controller;
use mre_model::{Actuation, Plant};
use nmpc_support::*;

const N: usize = 10;

/// The schedule under test, written out independently of the rule: 10 decisions over 20
/// periods (100 ms), the first four one period long.
const LENGTHS: [usize; N] = [1, 1, 1, 1, 2, 2, 3, 3, 3, 3];

/// Horizon 10 with the schedule above (exact per-substep sensitivities unless said).
fn blocked() -> NmpcSettings {
    NmpcSettings {
        horizon: N,
        block_span: 20,
        block_ones: 4,
        sensitivities_one_step: false,
        ..NmpcSettings::default()
    }
}

#[test]
fn non_uniform_prediction_is_the_plants_rk4_over_each_decision() {
    let (z0, ag) = strong_motion_held();
    let u: [f64; N] = core::array::from_fn(|j| (j as f64 * 1.37) % 6.0);
    for one_step in [false, true] {
        let s = NmpcSettings {
            sensitivities_one_step: one_step,
            ..blocked()
        };
        let ctl = Nmpc::<f64, 3, N>::new(&s, plant()).unwrap();
        let worst = worst_held_vs_plant_rk4(&ctl, &z0, ag, &u, &LENGTHS);
        assert!(
            worst <= 1e-9,
            "one_step {one_step}: non-uniform prediction vs plant RK4: {worst:e}"
        );
    }
}

#[test]
fn non_uniform_sensitivities_match_central_differences() {
    let ctl = Nmpc::<f64, 3, N>::new(&blocked(), plant()).unwrap();
    let (z, ag) = strong_motion_held();
    let base: [f64; N] = core::array::from_fn(|j| 1.0 + 0.3 * j as f64);
    let lin = qp_of(&ctl, &z, ag, &base).2;
    let h = 1e-5;
    let mut worst = 0.0_f64;
    for k in 0..N {
        let (mut up, mut dn) = (base, base);
        up[k] += h;
        dn[k] -= h;
        let (lu, ld) = (qp_of(&ctl, &z, ag, &up).2, qp_of(&ctl, &z, ag, &dn).2);
        worst = worst.max(worst_sensitivity_gap(&lin, &lu, &ld, k, h));
        for j in 0..k {
            assert_eq!(lin.d_x1_end[j][k], 0.0, "causality");
        }
    }
    assert!(
        worst < 1e-5,
        "sensitivities vs central differences: {worst:e}"
    );
}

/// `½·Σ_j B_j·Σ_f (a_{j,f} / a_ref)²`: the least-squares acceleration term of weight 1, each
/// decision's end standing for its `B_j` period ends (`b[j]`).
fn accel_value(l: &Linearisation<f64, 3, N>, a_ref: f64, b: &[usize; N]) -> f64 {
    let mut v = 0.0;
    for j in 0..N {
        for f in 0..3 {
            let y = l.accel[j][f] / a_ref;
            v += 0.5 * b[j] as f64 * y * y;
        }
    }
    v
}

/// The least-squares acceleration term of weight 1 of `s` (weight_accel 2 against 1, the
/// force-rate term's own weight does not depend on weight_accel) against differences, each
/// decision end weighing `b[j]`.
fn check_accel_term(s: &NmpcSettings, a_ref: f64, b: &[usize; N], what: &str) {
    let (z, ag) = strong_motion_held();
    let base: [f64; N] = core::array::from_fn(|j| 1.0 + 0.3 * j as f64);
    let at = |w: f64| {
        let c = NmpcSettings {
            weight_accel: w,
            ..*s
        };
        Nmpc::<f64, 3, N>::new(&c, plant()).unwrap()
    };
    let (two, one) = (at(2.0), at(1.0));
    let (h2, g2, _) = qp_of(&two, &z, ag, &base);
    let (h1, g1, _) = qp_of(&one, &z, ag, &base);
    check_term(
        &one,
        &z,
        ag,
        &base,
        &(h2 - h1),
        &(g2 - g1),
        |l| accel_value(l, a_ref, b),
        |l| {
            let mut r = Vec::new();
            for j in 0..N {
                for f in 0..3 {
                    r.push((b[j] as f64, l.accel[j][f] / a_ref));
                }
            }
            r
        },
        what,
    );
}

#[test]
fn blocked_objective_gradient_and_curvature_match_differences() {
    let (z, ag) = strong_motion_held();
    let base: [f64; N] = core::array::from_fn(|j| 1.0 + 0.3 * j as f64);
    let (a_ref, rate_ref, w_rate) = (1.5, 0.5, 3.0);
    let s = NmpcSettings {
        accel_ref: a_ref,
        accel_rate_ref: rate_ref,
        weight_accel_rate: w_rate,
        weight_terminal: 0.0,
        intensity_power: 0.0,
        ..blocked()
    };
    check_accel_term(&s, a_ref, &LENGTHS, "acceleration term");
    // Each decision end once (`block_weigh_periods` off).
    let once = NmpcSettings {
        block_weigh_periods: false,
        ..s
    };
    check_accel_term(&once, a_ref, &[1; N], "acceleration term, each end once");
    let one = Nmpc::<f64, 3, N>::new(
        &NmpcSettings {
            weight_accel: 1.0,
            ..s
        },
        plant(),
    )
    .unwrap();
    let (h1, g1, _) = qp_of(&one, &z, ag, &base);
    // The force-rate term: on against off.
    let off = Nmpc::<f64, 3, N>::new(
        &NmpcSettings {
            weight_accel: 1.0,
            weight_accel_rate: 0.0,
            ..s
        },
        plant(),
    )
    .unwrap();
    let (h0, g0, _) = qp_of(&off, &z, ag, &base);
    // A fresh controller's current in effect is 0 A (its coil estimate).
    let a0 = plant().absolute_accel(&z, ag, Actuation::Current(0.0));
    let a_start = [a0[0], a0[1], a0[2]];
    check_term(
        &one,
        &z,
        ag,
        &base,
        &(h1 - h0),
        &(g1 - g0),
        |l| w_rate * rate_value(l, &a_start, rate_ref, &LENGTHS),
        |l| {
            let rows = rate_rows(l, &a_start, rate_ref, &LENGTHS);
            rows.into_iter().map(|(b, r)| (w_rate * b, r)).collect()
        },
        "force-rate term",
    );
}

#[test]
fn a_schedule_of_ones_is_todays_controller_bit_for_bit() {
    // block_span = horizon with every decision one period: the non-uniform path (the plan
    // mapped onto the new grid) against the uniform one, over 2 s of El Centro ×1.0.
    let ones = NmpcSettings {
        block_span: 20,
        block_ones: 20,
        ..NmpcSettings::default()
    };
    let mut a = Nmpc::<f64, 3, 20>::new(&NmpcSettings::default(), plant()).unwrap();
    let mut b = Nmpc::<f64, 3, 20>::new(&ones, plant()).unwrap();
    let mut currents = Vec::new();
    run_nmpc(&mut a, &elcentro(), 2.0, None, |_, st| {
        currents.push(st.cmd.current)
    });
    let mut k = 0;
    run_nmpc(&mut b, &elcentro(), 2.0, None, |c, st| {
        assert_eq!(st.cmd.current.to_bits(), currents[k].to_bits(), "step {k}");
        assert_eq!(c.plan().len(), 20);
        k += 1;
    });
    assert_eq!(k, currents.len());
    assert!(currents.iter().any(|&i| i > 0.1), "the controller acts");
}

#[test]
fn the_plan_is_mapped_onto_the_new_grid() {
    let mut ctl = Nmpc::<f64, 3, N>::new(&blocked(), plant()).unwrap();
    run_nmpc(&mut ctl, &elcentro(), 2.5, None, |_, _| {});
    let plan = *ctl.plan();
    let shifted = ctl.shifted_plan();
    // Old decision starts (periods) 0 1 2 3 4 6 8 11 14 17; the new decision j starts one
    // period later on the old grid: 1 2 3 4 5 7 9 12 15 18 → old decisions below.
    let from = [1, 2, 3, 4, 4, 5, 6, 7, 8, 9];
    for j in 0..N {
        assert_eq!(shifted[j], plan[from[j]], "decision {j}");
    }
}

#[test]
fn non_uniform_schedules_keep_the_bounds_in_closed_loop() {
    for s in [
        NmpcSettings {
            sensitivities_one_step: true,
            ..blocked()
        },
        NmpcSettings {
            block_span: 30,
            block_ones: 3,
            coil_tau_s: 0.02,
            ..blocked()
        },
    ] {
        let peak_stroke = assert_closed_loop_keeps_the_bounds::<N>(&s, 3.5);
        assert!(peak_stroke < 0.016, "peak stroke {peak_stroke}");
    }
    // The registry's instances, each at its own horizon.
    for n in [10, 15, 20] {
        let s = NmpcSettings {
            horizon: n,
            ..NmpcSettings::default()
        };
        let c = NmpcAtHorizon::new(&s, plant()).unwrap();
        assert_eq!(c.horizon(), n);
        assert_eq!(Controller::<f64, 3>::name(&c), "nmpc");
    }
}

#[test]
fn f32_follows_f64_with_a_non_uniform_schedule() {
    assert_f32_follows_f64::<N>(
        &NmpcSettings {
            sensitivities_one_step: true,
            ..blocked()
        },
        "with a non-uniform schedule",
    );
}

#[test]
fn bad_horizons_and_schedules_are_refused_naming_them() {
    // A horizon the controller is not compiled for names both.
    let e = Nmpc::<f64, 3, N>::new(&NmpcSettings::default(), plant())
        .unwrap_err()
        .to_string();
    assert!(e.contains("horizon 20") && e.contains("10"), "{e}");
    // The registry's instances: the allowed horizons listed.
    let s = NmpcSettings {
        horizon: 12,
        ..NmpcSettings::default()
    };
    let e = NmpcAtHorizon::<f64, 3>::new(&s, plant())
        .unwrap_err()
        .to_string();
    assert!(e.contains("12") && e.contains("10, 15, 20"), "{e}");
    let b = blocked;
    assert_each_refused_naming::<N>(&[
        (NmpcSettings { horizon: 1, ..b() }, "horizon"),
        // Shorter than one period per decision, longer than 10 per decision.
        (
            NmpcSettings {
                block_span: 9,
                ..b()
            },
            "block_span",
        ),
        (
            NmpcSettings {
                block_span: 101,
                ..b()
            },
            "block_span",
        ),
        // A decision too long for the substep storage (6 periods · 10 substeps > 50).
        (
            NmpcSettings {
                block_span: 60,
                block_ones: 0,
                substeps: 10,
                ..b()
            },
            "block_span",
        ),
        // More ones than decisions; all ones with a longer span.
        (
            NmpcSettings {
                block_ones: 11,
                ..b()
            },
            "block_ones",
        ),
        (
            NmpcSettings {
                block_ones: 10,
                ..b()
            },
            "block_ones",
        ),
        // Non-uniform and uniform blocking at once.
        (
            NmpcSettings {
                move_block: 2,
                ..b()
            },
            "move_block",
        ),
    ]);
}
