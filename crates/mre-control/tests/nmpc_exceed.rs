//! The nonlinear MPC's peak-memory (exceedance) term (`nmpc/exceed.rs`): its gradient and
//! Gauss–Newton curvature against central differences of the cost along the linearised
//! accelerations, exactly zero below the threshold and positive above, the memory's decay
//! against the analytic exponential, `reset`, the term off leaving the law bit-identical,
//! f32/f64 agreement and bad settings.

#![allow(clippy::needless_range_loop)]

mod mpc_support;
mod nmpc_support;

use mpc_support::*;
use mre_control::nmpc::exceed::{add_exceedance, exceedance_cost, PeakMemory};
use mre_control::nmpc::{Linearisation, Nmpc, NmpcSettings};
use mre_control::{Controller, Measurement};
use mre_model::{Actuation, Plant};
use nalgebra::{SMatrix, SVector};
use nmpc_support::*;

const N: usize = 20;

/// The term on, with a held memory and the defaults otherwise.
fn on(w: f64) -> NmpcSettings {
    NmpcSettings {
        weight_exceed: w,
        exceed_ratio: 0.8,
        exceed_floor: 0.5,
        ..NmpcSettings::default()
    }
}

/// A synthetic linearisation: accelerations of a few m/s² with lower-triangular derivatives
/// (deterministic, no two values alike).
fn synthetic() -> Linearisation<f64, 3, N> {
    let mut lin = Linearisation::<f64, 3, N>::default();
    for j in 0..N {
        for f in 0..3 {
            lin.accel[j][f] = 4.0 * ((1.3 * j as f64 + 2.1 * f as f64).sin());
            for k in 0..=j {
                lin.d_accel[j][f][k] = 0.3 * ((0.7 * k as f64 - 1.1 * j as f64 + f as f64).cos());
            }
        }
    }
    lin
}

/// The accelerations of the linear model `a + D·δ`.
fn moved(lin: &Linearisation<f64, 3, N>, d: &[f64; N]) -> [[f64; 3]; N] {
    core::array::from_fn(|j| {
        core::array::from_fn(|f| {
            lin.accel[j][f] + (0..N).map(|k| lin.d_accel[j][f][k] * d[k]).sum::<f64>()
        })
    })
}

/// Gradient and curvature of the term vs central (and second) differences of its value along
/// the linearised accelerations.
fn assert_matches_differences(
    lin: &Linearisation<f64, 3, N>,
    w_ref: f64,
    blocks: &[f64; N],
    theta: &[f64; 3],
    dh: &SMatrix<f64, N, N>,
    dg: &SVector<f64, N>,
) {
    let cost = |d: &[f64; N]| exceedance_cost(w_ref, blocks, &moved(lin, d), theta);
    let h = 1e-6;
    for k in 0..N {
        let (mut up, mut dn) = ([0.0; N], [0.0; N]);
        up[k] = h;
        dn[k] = -h;
        let fd = (cost(&up) - cost(&dn)) / (2.0 * h);
        assert!(
            (fd - dg[k]).abs() <= 1e-7 * dg.amax().max(1e-9),
            "gradient[{k}]: {} vs {fd}",
            dg[k]
        );
    }
    // The curvature: on the active side the residuals are linear in δ, so Gauss–Newton is the
    // cost's own Hessian there (second differences, exact up to rounding).
    let e = 1e-4;
    for k in 0..N {
        for l in 0..N {
            let at = |sk: f64, sl: f64| {
                let mut d = [0.0; N];
                d[k] += sk * e;
                d[l] += sl * e;
                cost(&d)
            };
            let fd =
                (at(1.0, 1.0) - at(1.0, -1.0) - at(-1.0, 1.0) + at(-1.0, -1.0)) / (4.0 * e * e);
            let hkl = if l >= k { dh[(k, l)] } else { dh[(l, k)] };
            assert!(
                (fd - hkl).abs() <= 1e-5 * dh.amax(),
                "curvature ({k}, {l}): {hkl} vs {fd}"
            );
        }
    }
}

#[test]
fn gradient_and_curvature_match_differences_along_the_linearised_accelerations() {
    let lin = synthetic();
    let theta = [2.0, 2.5, 3.0];
    // Decisions of unequal lengths (the per-point weights of move blocking).
    let blocks: [f64; N] = core::array::from_fn(|j| 1.0 + (j % 3) as f64);
    let w_ref = 0.7;
    let (mut h, mut g) = (SMatrix::<f64, N, N>::zeros(), SVector::<f64, N>::zeros());
    add_exceedance(w_ref, &blocks, &lin, &theta, &mut h, &mut g);
    let active = (0..N)
        .flat_map(|j| (0..3).map(move |f| (j, f)))
        .filter(|&(j, f)| lin.accel[j][f].abs() > theta[f])
        .count();
    assert!((10..50).contains(&active), "points above θ: {active}");
    assert!(g.amax() > 0.0);
    assert_matches_differences(&lin, w_ref, &blocks, &theta, &h, &g);
}

#[test]
fn the_controllers_contribution_is_the_term_at_its_memory() {
    // One measured step of the strong motion fills the memory; the QP's contribution of the
    // term (on minus off, same measurement) is the term at the memory's thresholds and
    // matches differences of its value along the prediction's own linearisation.
    let (z, t, ag) = strong_motion_state();
    let m = Measurement { t, state: z, ag };
    // The force-rate term off in both: it starts from the current in effect, which the two
    // controllers' first commands make differ.
    let rate_off = NmpcSettings {
        weight_accel_rate: 0.0,
        weight_exceed: 0.0,
        ..NmpcSettings::default()
    };
    let with_s = NmpcSettings {
        weight_accel_rate: 0.0,
        ..on(2.0)
    };
    let mut with = Nmpc::<f64, 3, N>::new(&with_s, plant()).unwrap();
    let mut without = Nmpc::<f64, 3, N>::new(&rate_off, plant()).unwrap();
    with.step(&m);
    without.step(&m);
    let mem = *with.peak_memory().memory();
    let a = plant().absolute_accel(&z, ag, Actuation::Current(0.0));
    let peak = (0..3).fold(0.0_f64, |p, f| p.max(a[f].abs()));
    assert_eq!(mem, [peak; 3], "memory = the measured peak over the floors");
    let base: [f64; N] = core::array::from_fn(|j| 0.5 + 0.2 * j as f64);
    let qp = |c: &Nmpc<f64, 3, N>| {
        let mut lin = Linearisation::<f64, 3, N>::default();
        let cost = c.predict_into(&z, ag, &base, &mut lin);
        let q = c.build_qp(&lin, &cost, &base, base[0]);
        (q.h, q.step.g, lin)
    };
    let ((ha, ga, lin), (hb, gb, _)) = (qp(&with), qp(&without));
    let (dh, dg) = (ha - hb, ga - gb);
    let theta = with.peak_memory().thresholds();
    assert_eq!(theta, [(0.8 * peak).max(0.5); 3]);
    let active = (0..N)
        .flat_map(|j| (0..3).map(move |f| (j, f)))
        .filter(|&(j, f)| lin.accel[j][f].abs() > theta[f])
        .count();
    assert!(active > 0, "the prediction exceeds 0.8 × the measured peak");
    // w_ref = weight / accel_ref² (accel_ref 1 m/s² by default).
    assert_matches_differences(&lin, 2.0, &[1.0; N], &theta, &dh, &dg);
}

#[test]
fn exactly_zero_below_the_threshold_and_positive_above() {
    // One point stands out (−6 m/s², the others within ±4).
    let mut lin = synthetic();
    lin.accel[7][1] = -6.0;
    let blocks = [1.0; N];
    let peak = 6.0;
    // Every acceleration at or below θ: nothing at all.
    let below = [peak; 3];
    let (mut h, mut g) = (SMatrix::<f64, N, N>::zeros(), SVector::<f64, N>::zeros());
    add_exceedance(1.0, &blocks, &lin, &below, &mut h, &mut g);
    assert_eq!(exceedance_cost(1.0, &blocks, &lin.accel, &below), 0.0);
    assert!(h.iter().all(|&x| x == 0.0) && g.iter().all(|&x| x == 0.0));
    // Just below the peak: only the peak's point is active, with the analytic value.
    let theta = [peak - 0.1; 3];
    let v = exceedance_cost(2.0, &blocks, &lin.accel, &theta);
    assert!((v - 0.5 * 2.0 * 0.1 * 0.1).abs() < 1e-12, "value {v}");
    add_exceedance(2.0, &blocks, &lin, &theta, &mut h, &mut g);
    assert!(g.amax() > 0.0 && h.amax() > 0.0);
    // The weight 0: nothing.
    let (mut h0, mut g0) = (SMatrix::<f64, N, N>::zeros(), SVector::<f64, N>::zeros());
    add_exceedance(0.0, &blocks, &lin, &[0.0; 3], &mut h0, &mut g0);
    assert!(h0.iter().all(|&x| x == 0.0) && g0.iter().all(|&x| x == 0.0));
}

#[test]
fn memory_decays_as_the_analytic_exponential_and_holds_at_tau_zero() {
    let (ts, tau) = (0.005, 0.8);
    let mut m = PeakMemory::<f64, 3>::new(ts, tau, false, 1.0, 0.0);
    m.update(&[1.0, -5.0, 3.0]);
    assert_eq!(m.memory(), &[5.0; 3], "the largest over the floors");
    for k in 1..=400 {
        m.update(&[0.1, -0.2, 0.1]);
        let want = (5.0 * (-(k as f64) * ts / tau).exp()).max(0.2);
        assert!(
            (m.memory()[0] - want).abs() <= 1e-12 * want,
            "step {k}: {} vs {want}",
            m.memory()[0]
        );
    }
    // Per floor: each floor its own peak, each decaying.
    let mut p = PeakMemory::<f64, 3>::new(ts, tau, true, 0.5, 1.0);
    p.update(&[1.0, -5.0, 3.0]);
    p.update(&[0.0; 3]);
    let d = (-ts / tau).exp();
    for (got, want) in p.memory().iter().zip([d, 5.0 * d, 3.0 * d]) {
        assert!((got - want).abs() < 1e-15);
    }
    // Thresholds max(ratio·m, floor).
    let th = p.thresholds();
    assert_eq!(th[0], 1.0);
    assert!((th[1] - 2.5 * d).abs() < 1e-15);
    // τ = 0: held.
    let mut hold = PeakMemory::<f64, 3>::new(ts, 0.0, false, 1.0, 0.0);
    hold.update(&[4.0, 0.0, 0.0]);
    for _ in 0..1000 {
        hold.update(&[0.0; 3]);
    }
    assert_eq!(hold.memory(), &[4.0; 3]);
    hold.reset();
    assert_eq!(hold.memory(), &[0.0; 3]);
}

/// The commands of a controller with `s` over `seconds` of El Centro ×1.0.
fn commands(ctl: &mut Nmpc<f64, 3, N>, seconds: f64) -> Vec<f64> {
    let mut out = Vec::new();
    run_nmpc(ctl, &elcentro(), seconds, None, |_, st| {
        out.push(st.cmd.current)
    });
    out
}

#[test]
fn reset_clears_the_memory_and_a_reset_controller_repeats_a_fresh_one() {
    let s = NmpcSettings {
        exceed_tau_s: 1.0,
        ..on(1.0)
    };
    let mut ctl = Nmpc::<f64, 3, N>::new(&s, plant()).unwrap();
    let first = commands(&mut ctl, 3.0);
    assert!(ctl.peak_memory().memory()[0] > 1.0, "the memory filled");
    ctl.reset();
    assert_eq!(ctl.peak_memory().memory(), &[0.0; 3]);
    assert_eq!(commands(&mut ctl, 3.0), first);
}

#[test]
fn off_the_law_is_bit_identical_whatever_the_other_keys() {
    // weight_exceed = 0: the memory is not even updated, and the other keys of the term change
    // nothing; the term on changes the commands.
    let zero = NmpcSettings {
        weight_exceed: 0.0,
        ..NmpcSettings::default()
    };
    let off = NmpcSettings {
        exceed_ratio: 0.3,
        exceed_tau_s: 0.5,
        exceed_floor: 0.0,
        exceed_per_floor: true,
        ..zero
    };
    let mut a = Nmpc::<f64, 3, N>::new(&zero, plant()).unwrap();
    let mut b = Nmpc::<f64, 3, N>::new(&off, plant()).unwrap();
    let ca = commands(&mut a, 4.0);
    assert_eq!(ca, commands(&mut b, 4.0));
    assert_eq!(b.peak_memory().memory(), &[0.0; 3]);
    let mut c = Nmpc::<f64, 3, N>::new(&on(5.0), plant()).unwrap();
    assert_ne!(ca, commands(&mut c, 4.0));
}

#[test]
fn closed_loop_keeps_the_bounds_and_f32_follows_f64() {
    let s = NmpcSettings {
        exceed_tau_s: 2.0,
        exceed_per_floor: true,
        ..on(2.0)
    };
    assert_closed_loop_keeps_the_bounds::<N>(&s, 4.0);
    assert_f32_follows_f64::<N>(&s, "exceedance term");
}

#[test]
fn bad_settings_are_refused_naming_the_key() {
    let d = NmpcSettings::default();
    assert_each_refused_naming::<N>(&[
        (
            NmpcSettings {
                weight_exceed: -1.0,
                ..d
            },
            "weight_exceed",
        ),
        (
            NmpcSettings {
                weight_exceed: f64::NAN,
                ..d
            },
            "weight_exceed",
        ),
        (
            NmpcSettings {
                exceed_ratio: 0.0,
                ..d
            },
            "exceed_ratio",
        ),
        (
            NmpcSettings {
                exceed_ratio: 3.0,
                ..d
            },
            "exceed_ratio",
        ),
        (
            NmpcSettings {
                exceed_tau_s: f64::INFINITY,
                ..d
            },
            "exceed_tau_s",
        ),
        (
            NmpcSettings {
                exceed_floor: -0.5,
                ..d
            },
            "exceed_floor",
        ),
    ]);
}
