//! The ground-motion previews of nmpc (h32b, issue 26): the preview oracle makes the
//! controller's own prediction the plant's RK4 trajectory under the true ground motion, and
//! the causal forecasts (`slope`, `oscillator`) are their formulas, from the history they keep.

#![allow(clippy::needless_range_loop)]

mod mpc_support;
mod nmpc_support;

use mpc_support::*;
use mre_control::nmpc::preview::PreviewModel;
use mre_control::nmpc::{Linearisation, Nmpc, NmpcPreview, NmpcSettings};
use mre_control::Controller;
use nmpc_support::*;

const N: usize = 20;

#[test]
fn oracle_prediction_is_the_plants_rk4_under_the_true_ground() {
    let rec = elcentro();
    let p = plant();
    let mut ctl = Nmpc::<f64, 3, N>::new(&NmpcSettings::default(), p).unwrap();
    let mut last = None;
    // Strong motion: El Centro ×1.0 at 2.5 s, where the ground changes fast over 100 ms.
    run_nmpc(&mut ctl, &rec, 2.5, None, |_, st| last = Some(st.m));
    let m = last.unwrap();
    let t0 = m.t;
    assert!(ctl.preview_ground(&|tau| ag_at(&rec, t0 + tau)));
    let u: [f64; N] = core::array::from_fn(|j| (j as f64 * 0.37) % 6.0);
    let mut lin = Linearisation::<f64, 3, N>::default();
    ctl.predict_into(&m.state, m.ag, &u, &mut lin);
    let worst = worst_vs_plant_rk4(&p, &rec, t0, &m.state, &u, &lin);
    assert!(worst <= 1e-9, "oracle prediction vs plant RK4: {worst:e}");
    // The held preview, from the same state, is not that trajectory (the check can fail).
    let held = Nmpc::<f64, 3, N>::new(&NmpcSettings::default(), p).unwrap();
    let mut lin_h = Linearisation::<f64, 3, N>::default();
    held.predict_into(&m.state, m.ag, &u, &mut lin_h);
    let gap = (lin_h.states[N - 1].x - lin.states[N - 1].x).norm() / lin.states[N - 1].x.norm();
    assert!(gap > 1e-3, "hold vs oracle at the horizon's end: {gap:e}");
    // The oracle lasts one step: after it, the prediction is the held one again.
    ctl.step(&m);
    let mut lin_after = Linearisation::<f64, 3, N>::default();
    ctl.predict_into(&m.state, m.ag, &u, &mut lin_after);
    assert_eq!(lin_after.states[N - 1].x, lin_h.states[N - 1].x);
}

/// The forecast `kind` after measuring `samples` (m/s², one per control period `TS`).
fn after(kind: NmpcPreview, tau: f64, samples: &[f64]) -> PreviewModel<f64> {
    let mut p = PreviewModel::<f64>::new(kind, tau, TS, SUBSTEPS);
    for &a in samples {
        p.observe(a);
    }
    p
}

/// The RK4 stage times (s after the measurement) of substep `s` of period `j`.
fn stage_times(j: usize, s: usize) -> [f64; 3] {
    let t = (j * SUBSTEPS + s) as f64 * PLANT_DT;
    [t, t + PLANT_DT / 2.0, t + PLANT_DT]
}

#[test]
fn slope_forecast_is_the_value_plus_the_decaying_slope() {
    let tau = 0.05;
    let (a_prev, a0) = (1.3, -0.4);
    let p = after(NmpcPreview::Slope, tau, &[7.0, a_prev, a0]);
    let slope = (a0 - a_prev) / TS;
    assert!((p.history().0 - slope).abs() <= 1e-12 * slope.abs());
    for (j, s) in [(0, 0), (0, 4), (6, 2), (N - 1, SUBSTEPS - 1)] {
        let want = stage_times(j, s).map(|t| a0 + slope * tau * (1.0 - (-t / tau).exp()));
        let got = p.triple(a0, j, s);
        for q in 0..3 {
            assert!(
                (got[q] - want[q]).abs() <= 1e-12 * want[q].abs().max(1.0),
                "slope at period {j} substep {s}: {got:?} vs {want:?}"
            );
        }
    }
    // Its first value is the measurement, and a fresh forecast (no history) is the hold.
    assert_eq!(p.triple(a0, 0, 0)[0], a0);
    let fresh = after(NmpcPreview::Slope, tau, &[a0]);
    assert_eq!(fresh.triple(a0, 5, 1), [a0; 3]);
    // Reset forgets the history.
    let mut r = p;
    r.reset();
    assert_eq!(r.history().0, 0.0);
}

#[test]
fn oscillator_forecast_finds_the_frequency_and_matches_value_and_slope() {
    // A 1.5 Hz sine sampled at the control period, 4 s of it.
    let f = 1.5;
    let w = 2.0 * std::f64::consts::PI * f;
    let samples: Vec<f64> = (0..800)
        .map(|k| 2.0 * (w * k as f64 * TS + 0.3).sin())
        .collect();
    let tau = 0.2;
    let p = after(NmpcPreview::Oscillator, tau, &samples);
    let (slope, omega) = p.history();
    // The crossings fall on the 5 ms grid: each half-period is within one period of the true.
    assert!(
        (omega - w).abs() <= 0.02 * w,
        "estimated ω {omega} vs {w} rad/s"
    );
    let a0 = *samples.last().unwrap();
    let b = (slope + a0 / tau) / omega;
    for (j, s) in [(0, 0), (0, 2), (9, 3), (N - 1, SUBSTEPS - 1)] {
        let want = stage_times(j, s)
            .map(|t| (-t / tau).exp() * (a0 * (omega * t).cos() + b * (omega * t).sin()));
        let got = p.triple(a0, j, s);
        for q in 0..3 {
            assert!(
                (got[q] - want[q]).abs() <= 1e-12 * a0.abs().max(1.0),
                "oscillator at period {j} substep {s}: {got:?} vs {want:?}"
            );
        }
    }
    // It starts at the measured value with the measured slope (central difference at t = 0
    // of the formula's continuation to both sides).
    let g = |t: f64| (-t / tau).exp() * (a0 * (omega * t).cos() + b * (omega * t).sin());
    let h = 1e-6;
    assert!((g(0.0) - a0).abs() < 1e-12);
    assert!(((g(h) - g(-h)) / (2.0 * h) - slope).abs() <= 1e-5 * slope.abs().max(1.0));
    // And it forecasts the sine better than the hold over the 100 ms horizon.
    let t_last = (samples.len() - 1) as f64 * TS;
    let (mut e_osc, mut e_hold) = (0.0, 0.0);
    for j in 0..N {
        let t = stage_times(j, 0)[0];
        let truth = 2.0 * (w * (t_last + t) + 0.3).sin();
        e_osc += (p.triple(a0, j, 0)[0] - truth).powi(2);
        e_hold += (a0 - truth).powi(2);
    }
    assert!(e_osc < e_hold, "oscillator {e_osc} vs hold {e_hold}");
}

#[test]
fn planar_nmpc_refuses_the_one_dimensional_forecasts() {
    for kind in [NmpcPreview::Slope, NmpcPreview::Oscillator] {
        let s = mre_control::planar::PlanarNmpcSettings {
            preview: kind,
            ..Default::default()
        };
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("planar_nmpc preview"), "{e}");
    }
}

#[test]
fn f32_forecasts_agree_with_f64() {
    // The f32 twin of each forecast one step from the f64 loop's states (El Centro ×0.3, the
    // first 2.5 s), within the 0.05 A the other nmpc options are held to.
    for kind in [NmpcPreview::Slope, NmpcPreview::Oscillator] {
        let s = NmpcSettings {
            preview: kind,
            preview_tau_s: 0.05,
            ..NmpcSettings::default()
        };
        let worst = f32_worst_gap::<N>(&s, 0.3, 2.5);
        assert!(worst <= 0.05, "{kind:?}: f32 vs f64 worst {worst} A");
    }
}
