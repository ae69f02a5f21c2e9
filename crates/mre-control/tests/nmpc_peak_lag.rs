//! The nonlinear MPC's additions of issue 26 (DESIGN §13): the coil lag as a state of the
//! prediction (equal to the plant's RK4 driven through the simulation's coil lag), the floor
//! accelerations inside each period and their sensitivities, the smooth peak (p-norm)
//! surrogate's value and gradient, the second Gauss–Newton iteration, and the bounds, f32/f64
//! agreement and allocation-freedom with every option on.

#![allow(clippy::needless_range_loop)]

mod mpc_support;
mod nmpc_support;

use mpc_support::*;
use mre_control::nmpc::{forward, AccelCost, CoilLag, LinearPart, Linearisation, Sensitivities};
use mre_control::nmpc::{Nmpc, NmpcSettings};
use mre_model::{Actuation, Plant, State};
use nmpc_support::*;
use rand::Rng;

const N: usize = 20;
/// A 20 ms coil (the robustness target of issue 26).
const TAU: f64 = 0.02;

fn beta() -> f64 {
    1.0 - (-PLANT_DT / TAU).exp()
}

/// Every option of issue 26 on.
fn all_on() -> NmpcSettings {
    NmpcSettings {
        weight_peak: 20.0,
        peak_power: 8,
        accel_every_substep: true,
        sqp_iterations: 2,
        sqp_step_a: 0.5,
        coil_tau_s: TAU,
        ..NmpcSettings::default()
    }
}

/// The accelerations at a substep inside a period and their derivatives.
type Inner = ([f64; 3], [[f64; N]; 3]);

/// The prediction with the coil lag and the ground known, and every substep's accelerations.
fn predict(
    z: &State<f64, 3>,
    t0: f64,
    u: &[f64; N],
    i0: f64,
    derivatives: bool,
) -> (Linearisation<f64, 3, N>, Vec<Inner>) {
    let rec = elcentro();
    let p = plant();
    let lp = LinearPart::of(&p);
    let mut lin = Linearisation::<f64, 3, N>::default();
    let mut inner = Vec::new();
    let mut sink = |_j: usize, _s: usize, a: &[f64; 3], d: &[[f64; N]; 3]| inner.push((*a, *d));
    forward(
        &p,
        &lp,
        z,
        u,
        TS,
        SUBSTEPS,
        |j, s| {
            let tt = t0 + j as f64 * TS + s as f64 * PLANT_DT;
            [tt, tt + PLANT_DT / 2.0, tt + PLANT_DT].map(|x| ag_at(&rec, x))
        },
        derivatives,
        Some(CoilLag { beta: beta(), i0 }),
        Some(&mut sink),
        Sensitivities::Transition,
        &mut lin,
    );
    (lin, inner)
}

#[test]
fn coil_lag_prediction_is_the_plants_rk4_through_the_lag() {
    let rec = elcentro();
    let p = plant();
    let (z0, t0, _) = strong_motion_state();
    let u: [f64; N] = core::array::from_fn(|j| (j as f64 * 1.37) % 6.0);
    let i0 = 2.2;
    let (lin, inner) = predict(&z0, t0, &u, i0, false);
    assert_eq!(inner.len(), N * (SUBSTEPS - 1));
    // The plant driven as the simulation's coil drives it: the current updated at the start
    // of each plant step, `i ← i + (u − i)(1 − e^{−dt/τ})`, then held over the step.
    let (mut s, mut i) = (z0, i0);
    let mut worst = 0.0_f64;
    let mut n_inner = 0;
    for j in 0..N {
        for k in 0..SUBSTEPS {
            i += (u[j] - i) * beta();
            let tt = t0 + j as f64 * TS + k as f64 * PLANT_DT;
            let ag = [tt, tt + PLANT_DT / 2.0, tt + PLANT_DT].map(|x| ag_at(&rec, x));
            s = p.rk4_step(&s, PLANT_DT, ag, Actuation::Current(i));
            let a = p.absolute_accel(&s, ag[2], Actuation::Current(i));
            let pred = if k + 1 < SUBSTEPS {
                n_inner += 1;
                inner[n_inner - 1].0
            } else {
                lin.accel[j]
            };
            for f in 0..3 {
                worst = worst.max((pred[f] - a[f]).abs() / a.norm().max(1e-6));
            }
        }
        worst = worst
            .max((lin.states[j].x - s.x).norm() / s.x.norm().max(1e-6))
            .max((lin.states[j].v - s.v).norm() / s.v.norm().max(1e-6));
    }
    assert!(worst <= 1e-9, "lagged prediction vs plant RK4: {worst:e}");
}

#[test]
fn lagged_and_inner_sensitivities_match_central_differences() {
    let (z0, t0, _) = strong_motion_state();
    let base: [f64; N] = core::array::from_fn(|j| 1.0 + 0.2 * j as f64);
    let (lin, inner) = predict(&z0, t0, &base, 1.5, true);
    let h = 1e-5;
    let mut worst = 0.0_f64;
    for k in [0, 4, 12, N - 1] {
        let (mut up, mut dn) = (base, base);
        up[k] += h;
        dn[k] -= h;
        let ((lu, iu), (ld, id)) = (
            predict(&z0, t0, &up, 1.5, false),
            predict(&z0, t0, &dn, 1.5, false),
        );
        worst = worst.max(worst_sensitivity_gap(&lin, &lu, &ld, k, h));
        for (q, (a, d)) in inner.iter().enumerate() {
            for f in 0..3 {
                let fd = (iu[q].0[f] - id[q].0[f]) / (2.0 * h);
                worst = worst.max((fd - d[f][k]).abs());
                let _ = a;
            }
        }
    }
    // The lag makes a move act on the later periods too.
    assert!(lin.d_accel[5][0][3].abs() > 1e-3, "lagged causality");
    // Scales: 0.1 mm/A for the stroke, 1 m/s² per A for the accelerations.
    assert!(
        worst < 1e-5,
        "sensitivity vs central differences: {worst:e}"
    );
}

/// `½ w M²` of the p-norm of `a + D δ` (m/s², accel_ref 1), the surrogate's exact value.
fn half_sq_norm(a: &[[f64; 3]], d: &[[[f64; N]; 3]], delta: &[f64; N], p: i32) -> f64 {
    let mut s = 0.0;
    for (aa, dd) in a.iter().zip(d) {
        for f in 0..3 {
            let y = aa[f] + (0..N).map(|k| dd[f][k] * delta[k]).sum::<f64>();
            s += y.abs().powi(p);
        }
    }
    0.5 * s.powf(2.0 / p as f64)
}

#[test]
fn peak_surrogate_value_and_gradient_are_the_p_norms() {
    let mut r = rng(7);
    let pts = 40;
    let a: Vec<[f64; 3]> = (0..pts)
        .map(|_| core::array::from_fn(|_| r.random_range(-20.0..20.0)))
        .collect();
    let d: Vec<[[f64; N]; 3]> = (0..pts)
        .map(|q| {
            let j = q / 2;
            core::array::from_fn(|_| {
                core::array::from_fn(|k| {
                    if k <= j {
                        r.random_range(-3.0..3.0)
                    } else {
                        0.0
                    }
                })
            })
        })
        .collect();
    for p in [2, 8, 32] {
        let mut cost = AccelCost::<f64, N>::new(1.0, p, true);
        for q in 0..pts {
            cost.add(q / 2, &a[q], &d[q]);
        }
        let zero = [0.0; N];
        let m = (2.0 * half_sq_norm(&a, &d, &zero, p)).sqrt();
        assert!(
            (cost.peak_norm() - m).abs() <= 1e-10 * m,
            "p = {p}: {} vs {m}",
            cost.peak_norm()
        );
        let mut hm = nalgebra::SMatrix::<f64, N, N>::zeros();
        let mut g = nalgebra::SVector::<f64, N>::zeros();
        cost.add_to(0.0, 1.0, &mut hm, &mut g);
        let h = 1e-6;
        for k in 0..N {
            let (mut up, mut dn) = (zero, zero);
            up[k] = h;
            dn[k] = -h;
            let fd = (half_sq_norm(&a, &d, &up, p) - half_sq_norm(&a, &d, &dn, p)) / (2.0 * h);
            assert!(
                (fd - g[k]).abs() <= 1e-6 * fd.abs().max(1.0),
                "p = {p}, k = {k}: gradient {} vs {fd}",
                g[k]
            );
            assert!(hm[(k, k)] >= 0.0);
        }
        // The Hessian is the exact one of the surrogate for a linear prediction: vᵀHv against
        // a second difference along random directions (lower triangle mirrored).
        for l in 0..N {
            for k in 0..l {
                hm[(k, l)] = hm[(l, k)];
            }
        }
        for _ in 0..5 {
            let v: [f64; N] = core::array::from_fn(|_| r.random_range(-1.0..1.0));
            let e = 1e-4;
            let (up, dn) = (v.map(|x| x * e), v.map(|x| -x * e));
            let fd = (half_sq_norm(&a, &d, &up, p) - 2.0 * half_sq_norm(&a, &d, &zero, p)
                + half_sq_norm(&a, &d, &dn, p))
                / (e * e);
            let vv = nalgebra::SVector::<f64, N>::from_column_slice(&v);
            let vhv = (vv.transpose() * hm * vv)[(0, 0)];
            assert!(vhv >= -1e-9, "p = {p}: not positive semi-definite, {vhv}");
            assert!(
                (vhv - fd).abs() <= 1e-4 * fd.abs().max(1.0),
                "p = {p}: curvature {vhv} vs {fd}"
            );
        }
    }
    // As p grows the norm tends to the peak; the running normalisation keeps f32 finite at
    // accelerations whose 32nd power overflows f32 (1e4^32).
    let peak = a.iter().flatten().fold(0.0_f64, |m, v| m.max(v.abs()));
    let mut c64 = AccelCost::<f64, N>::new(1.0, 64, true);
    let mut c32 = AccelCost::<f32, N>::new(1e-3, 32, true);
    for q in 0..pts {
        c64.add(q / 2, &a[q], &d[q]);
        let a32 = a[q].map(|v| v as f32 * 10.0);
        let d32 = d[q].map(|row| row.map(|v| v as f32));
        c32.add(q / 2, &a32, &d32);
    }
    let m64 = c64.peak_norm();
    assert!(m64 >= peak && m64 <= peak * (3.0 * pts as f64).powf(1.0 / 64.0) + 1e-12);
    let m32 = c32.peak_norm();
    assert!(
        m32.is_finite() && m32 >= 1e4 * peak as f32 * 0.999,
        "f32 norm {m32}"
    );
}

#[test]
fn all_options_keep_the_bounds_and_track_the_coil() {
    let p = plant();
    let mut ctl = Nmpc::<f64, 3, N>::new(&all_on(), p).unwrap();
    let mut worst_coil = 0.0_f64;
    let mut steps = 0;
    // The plant through a coil lag, like the simulation's coil.
    run_nmpc(&mut ctl, &elcentro(), 3.0, Some(beta()), |c, st| {
        steps += 1;
        assert_command_within_cap(st);
        // The controller's coil estimate is the coil (no mismatch): same lag, same commands.
        worst_coil = worst_coil.max((c.coil_estimate() - st.coil).abs());
        assert_plan_within_caps(c);
    });
    assert_eq!(steps, 600);
    assert!(worst_coil < 1e-12, "coil estimate off by {worst_coil}");
}

#[test]
fn f32_follows_f64_with_every_option() {
    assert_f32_follows_f64::<N>(&all_on(), "with every option");
}

#[test]
fn bad_new_settings_are_errors_that_name_them() {
    assert_each_refused_naming::<N>(&[
        (
            NmpcSettings {
                weight_peak: -1.0,
                ..Default::default()
            },
            "weight_peak",
        ),
        (
            NmpcSettings {
                peak_power: 7,
                ..Default::default()
            },
            "peak_power",
        ),
        (
            NmpcSettings {
                peak_power: 0,
                ..Default::default()
            },
            "peak_power",
        ),
        (
            NmpcSettings {
                sqp_iterations: 0,
                ..Default::default()
            },
            "sqp_iterations",
        ),
        (
            NmpcSettings {
                sqp_step_a: f64::NAN,
                ..Default::default()
            },
            "sqp_step_a",
        ),
        (
            NmpcSettings {
                coil_tau_s: -0.01,
                ..Default::default()
            },
            "coil_tau_s",
        ),
    ]);
}
