//! The nonlinear MPC's objective options of issue 26's third round: the decaying ground
//! preview, the terminal cost (the Lyapunov value function of the linearised plant) and the
//! hardening term, move blocking. Values against independent computations, gradients and Gauss–Newton
//! curvatures against central differences of the prediction, bounds and f32/f64 agreement in
//! closed loop, bad settings.

#![allow(clippy::needless_range_loop)]

mod mpc_support;
mod nmpc_support;

use mpc_support::*;
use mre_control::nmpc::preview::PreviewModel;
use mre_control::nmpc::{Linearisation, Nmpc, NmpcPreview, NmpcSettings};
use mre_model::{Actuation, Btu, IsolatedPlant, Plant, State};
use nalgebra::SVector;
use nmpc_support::*;

const N: usize = 20;

/// The defaults with the terminal cost and the hardening term off (the base the terms'
/// contributions are measured against), with the exact per-substep sensitivities (the
/// gradients and curvatures are checked against central differences of the prediction; the
/// default one-step sensitivities approximate them, test `nmpc_linearise_cost`).
fn terms_off() -> NmpcSettings {
    NmpcSettings {
        weight_terminal: 0.0,
        weight_hardening: 0.0,
        sensitivities_one_step: false,
        ..NmpcSettings::default()
    }
}

/// The new options on (with the defaults otherwise).
fn new_on() -> NmpcSettings {
    NmpcSettings {
        preview: NmpcPreview::Decay,
        preview_tau_s: 0.05,
        weight_terminal: 0.5,
        terminal_current_a: 3.0,
        weight_hardening: 1.0,
        hardening_ref_n: 100.0,
        ..NmpcSettings::default()
    }
}

#[test]
fn decay_preview_is_the_exponential_and_hold_zero_are_constant() {
    let tau = 0.07;
    let p = PreviewModel::<f64>::new(NmpcPreview::Decay, tau, TS, SUBSTEPS);
    let ag = -3.2;
    for (j, s) in [(0, 0), (0, 3), (7, 2), (N - 1, SUBSTEPS - 1)] {
        let t = (j * SUBSTEPS + s) as f64 * PLANT_DT;
        let want = [t, t + PLANT_DT / 2.0, t + PLANT_DT].map(|tt| ag * (-tt / tau).exp());
        let got = p.triple(ag, j, s);
        for q in 0..3 {
            assert!(
                (got[q] - want[q]).abs() <= 1e-12 * ag.abs(),
                "decay at period {j} substep {s}: {got:?} vs {want:?}"
            );
        }
    }
    let hold = PreviewModel::<f64>::new(NmpcPreview::Hold, tau, TS, SUBSTEPS);
    let zero = PreviewModel::<f64>::new(NmpcPreview::Zero, tau, TS, SUBSTEPS);
    assert_eq!(hold.triple(ag, 9, 2), [ag; 3]);
    assert_eq!(zero.triple(ag, 9, 2), [0.0; 3]);
}

/// The isolated plant without rolling friction (the terminal cost's linear model leaves the
/// BTU out).
fn frictionless() -> IsolatedPlant<f64, 3> {
    let mut p = plant();
    p.btu = Btu::frictionless();
    p
}

#[test]
fn terminal_value_is_the_plants_free_response_cost() {
    // Independent check: the plant's own RK4 at the nominal current from a small state (the
    // cubic term negligible), ground at rest, no friction; the normalised accelerations at the
    // end of every period summed over 150 s equal 2·value.
    let s = NmpcSettings {
        weight_terminal: 1.0,
        terminal_current_a: 2.5,
        ..NmpcSettings::default()
    };
    let p = frictionless();
    let ctl = Nmpc::<f64, 3, N>::new(&s, p).unwrap();
    let t = ctl.terminal_cost().expect("terminal cost on");
    // P symmetric (the two diagonal blocks) and positive definite on a few states.
    assert!((t.pxx - t.pxx.transpose()).norm() <= 1e-9 * t.pxx.norm());
    assert!((t.pvv - t.pvv.transpose()).norm() <= 1e-9 * t.pvv.norm());
    for z in [
        State {
            x: SVector::from([1e-6, 2e-7, -1e-7]),
            v: SVector::from([1e-5, -3e-6, 2e-6]),
        },
        State {
            x: SVector::from([-4e-7, 1e-7, 3e-7]),
            v: SVector::from([0.0, 5e-6, -1e-6]),
        },
    ] {
        let value = t.value(&z);
        assert!(value > 0.0);
        let mut st = z;
        let mut sum = 0.0;
        let act = Actuation::Current(2.5);
        for _ in 0..(150.0 / TS) as usize {
            for _ in 0..SUBSTEPS {
                st = p.rk4_step(&st, PLANT_DT, [0.0; 3], act);
            }
            let a = p.absolute_accel(&st, 0.0, act);
            sum += a.norm_squared() / (s.accel_ref * s.accel_ref);
        }
        let rel = (0.5 * sum - value).abs() / value;
        assert!(
            rel < 1e-5,
            "free response ½Σ|a|² {} vs value {value}: {rel:e}",
            0.5 * sum
        );
    }
}

/// The contribution of one term to the QP: the difference of two controllers that differ only
/// in it.
fn term_contribution(
    with: &NmpcSettings,
    without: &NmpcSettings,
    z: &State<f64, 3>,
    ag: f64,
    base: &[f64; N],
) -> (nalgebra::SMatrix<f64, N, N>, SVector<f64, N>) {
    let a = Nmpc::<f64, 3, N>::new(with, plant()).unwrap();
    let b = Nmpc::<f64, 3, N>::new(without, plant()).unwrap();
    let (ha, ga, _) = qp_of(&a, z, ag, base);
    let (hb, gb, _) = qp_of(&b, z, ag, base);
    (ha - hb, ga - gb)
}

#[test]
fn terminal_gradient_and_curvature_match_differences() {
    let (z, ag) = strong_motion_held();
    let w = 0.7;
    let on = NmpcSettings {
        weight_terminal: w,
        ..terms_off()
    };
    let off = terms_off();
    let base: [f64; N] = core::array::from_fn(|j| 1.0 + 0.2 * j as f64);
    let (dh, dg) = term_contribution(&on, &off, &z, ag, &base);
    let ctl = Nmpc::<f64, 3, N>::new(&on, plant()).unwrap();
    let t = *ctl.terminal_cost().unwrap();
    let end = |u: &[f64; N]| qp_of(&ctl, &z, ag, u).2.states[N - 1];
    let h = 1e-5;
    // Sensitivities of the end state by central differences.
    let mut d: Vec<State<f64, 3>> = Vec::new();
    for k in 0..N {
        let (mut up, mut dn) = (base, base);
        up[k] += h;
        dn[k] -= h;
        let (eu, ed) = (end(&up), end(&dn));
        // Gradient: the value's central difference.
        let fd = w * (t.value(&eu) - t.value(&ed)) / (2.0 * h);
        assert!(
            (fd - dg[k]).abs() <= 1e-5 * dg.amax().max(1e-9),
            "gradient[{k}]: {} vs {fd}",
            dg[k]
        );
        d.push(State {
            x: (eu.x - ed.x) / (2.0 * h),
            v: (eu.v - ed.v) / (2.0 * h),
        });
    }
    // Gauss–Newton curvature w·DᵀPD with D from the differences.
    let mut worst = 0.0_f64;
    for k in 0..N {
        for l in 0..N {
            let sum = State {
                x: d[k].x + d[l].x,
                v: d[k].v + d[l].v,
            };
            let dif = State {
                x: d[k].x - d[l].x,
                v: d[k].v - d[l].v,
            };
            // value(a + b) − value(a − b) = 2·aᵀPb.
            let dpd = 0.5 * (t.value(&sum) - t.value(&dif));
            worst = worst.max((w * dpd - dh[(k, l)]).abs());
        }
    }
    assert!(
        worst <= 1e-5 * dh.amax(),
        "curvature vs differences: {worst:e} (scale {:e})",
        dh.amax()
    );
    assert!(dh.amax() > 0.0 && dg.amax() > 0.0, "the term is active");
}

/// `½ Σ_j (α(u_j)·x_j³)²/F_ref²` over the periods hardening at `mask`.
fn hardening_value(
    ctl: &Nmpc<f64, 3, N>,
    lin: &Linearisation<f64, 3, N>,
    u: &[f64; N],
    mask: &[bool; N],
    f_ref: f64,
) -> f64 {
    let q = ctl.plant().isolator.params();
    (0..N)
        .filter(|&j| mask[j])
        .map(|j| {
            let x = lin.x1_end[j];
            let r = q.alpha(u[j]) * x * x * x / f_ref;
            0.5 * r * r
        })
        .sum()
}

#[test]
fn hardening_gradient_and_curvature_match_differences() {
    let (z, ag) = strong_motion_held();
    let (w, f_ref) = (2.0, 150.0);
    let on = NmpcSettings {
        weight_hardening: w,
        hardening_ref_n: f_ref,
        ..terms_off()
    };
    let off = terms_off();
    // Low currents: the cubic term hardens on most of the horizon.
    let base: [f64; N] = core::array::from_fn(|j| 0.5 + 0.1 * j as f64);
    let (dh, dg) = term_contribution(&on, &off, &z, ag, &base);
    let ctl = Nmpc::<f64, 3, N>::new(&on, plant()).unwrap();
    let q = *ctl.plant().isolator.params();
    let mask: [bool; N] = core::array::from_fn(|j| q.alpha(base[j]) > 0.0);
    assert!(
        mask.iter().filter(|m| **m).count() >= 10,
        "hardening active"
    );
    let lin_of = |u: &[f64; N]| qp_of(&ctl, &z, ag, u).2;
    let h = 1e-5;
    // Residual rows r_j = ∂(α x³/F_ref)/∂u by differences.
    let mut rows = vec![[0.0; N]; N];
    for k in 0..N {
        let (mut up, mut dn) = (base, base);
        up[k] += h;
        dn[k] -= h;
        let (lu, ld) = (lin_of(&up), lin_of(&dn));
        let fd = w
            * (hardening_value(&ctl, &lu, &up, &mask, f_ref)
                - hardening_value(&ctl, &ld, &dn, &mask, f_ref))
            / (2.0 * h);
        assert!(
            (fd - dg[k]).abs() <= 1e-5 * dg.amax().max(1e-9),
            "gradient[{k}]: {} vs {fd}",
            dg[k]
        );
        for j in 0..N {
            let r = |l: &Linearisation<f64, 3, N>, u: &[f64; N]| {
                let x = l.x1_end[j];
                q.alpha(u[j]) * x * x * x / f_ref
            };
            rows[j][k] = (r(&lu, &up) - r(&ld, &dn)) / (2.0 * h);
        }
    }
    let mut worst = 0.0_f64;
    for k in 0..N {
        for l in 0..N {
            let gn: f64 = (0..N)
                .filter(|&j| mask[j])
                .map(|j| rows[j][k] * rows[j][l])
                .sum();
            worst = worst.max((w * gn - dh[(k, l)]).abs());
        }
    }
    assert!(
        worst <= 1e-5 * dh.amax(),
        "curvature vs differences: {worst:e} (scale {:e})",
        dh.amax()
    );
}

#[test]
fn blocked_prediction_is_the_plants_rk4_over_the_longer_horizon() {
    // move_block 2: each decision held for 2 periods, the prediction spans 40 periods (200 ms),
    // the ground held; equal to the plant's own RK4 with the same currents.
    let s = NmpcSettings {
        move_block: 2,
        ..NmpcSettings::default()
    };
    let ctl = Nmpc::<f64, 3, N>::new(&s, plant()).unwrap();
    let (z0, ag) = strong_motion_held();
    let u: [f64; N] = core::array::from_fn(|j| (j as f64 * 1.37) % 6.0);
    let worst = worst_held_vs_plant_rk4(&ctl, &z0, ag, &u, &[2; N]);
    assert!(worst <= 1e-9, "blocked prediction vs plant RK4: {worst:e}");
}

#[test]
fn new_options_keep_the_bounds_in_closed_loop_without_fallbacks() {
    for s in [
        new_on(),
        NmpcSettings {
            move_block: 2,
            ..new_on()
        },
    ] {
        closed_loop_keeps_the_bounds(&s);
    }
}

fn closed_loop_keeps_the_bounds(settings: &NmpcSettings) {
    let peak_stroke = assert_closed_loop_keeps_the_bounds::<N>(settings, 3.5);
    // El Centro ×1.0 over its strong part: the stroke stays inside the clamp's zero (16 mm).
    assert!(peak_stroke < 0.016, "peak stroke {peak_stroke}");
}

#[test]
fn f32_follows_f64_with_the_new_options() {
    assert_f32_follows_f64::<N>(&new_on(), "with the new options");
}

#[test]
fn bad_new_settings_are_errors_that_name_them() {
    let d = NmpcSettings::default;
    assert_each_refused_naming::<N>(&[
        (
            NmpcSettings {
                preview_tau_s: 0.0,
                ..d()
            },
            "preview_tau_s",
        ),
        (
            NmpcSettings {
                weight_terminal: -1.0,
                ..d()
            },
            "weight_terminal",
        ),
        (
            NmpcSettings {
                terminal_current_a: 7.0,
                ..d()
            },
            "terminal_current_a",
        ),
        (
            NmpcSettings {
                terminal_current_a: f64::NAN,
                ..d()
            },
            "terminal_current_a",
        ),
        (
            NmpcSettings {
                weight_hardening: f64::INFINITY,
                ..d()
            },
            "weight_hardening",
        ),
        (
            NmpcSettings {
                hardening_ref_n: 0.0,
                ..d()
            },
            "hardening_ref_n",
        ),
        (
            NmpcSettings {
                move_block: 0,
                ..d()
            },
            "move_block",
        ),
        (
            NmpcSettings {
                move_block: 11,
                substeps: 1,
                ..d()
            },
            "move_block",
        ),
        (
            NmpcSettings {
                move_block: 3,
                substeps: 20,
                ..d()
            },
            "move_block",
        ),
    ]);
}
