//! Identification recovers known parameters from synthetic campaigns made with parameters
//! other than the defaults, by both methods (bounded linear least squares, the default, and
//! the article's hybrid GA + LM); GA and LM each do their share; velocity estimation; errors.
#![allow(clippy::needless_range_loop)]

mod support;

use mre_fit::campaign::{generate, read_params_file, BenchTest, CampaignSettings};
use mre_fit::identify::velocity::{estimate_velocity, VelocityOptions};
use mre_fit::identify::{
    identify, Bounds, IdentifiedParams, IdentifyMethod, IdentifySettings, Prepared,
};
use mre_model::isolator::PARAM_NAMES;
use mre_model::IsolatorParams;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use support::{assert_recovered, campaign, perturbed, with};

/// Factors applied to the article's parameters (each ±10–30 %).
const PERTURB_A: [f64; 8] = [1.2, 0.85, 1.3, 0.8, 1.15, 0.75, 1.25, 0.9];
const PERTURB_B: [f64; 8] = [0.8, 1.25, 0.7, 1.3, 0.9, 1.1, 0.8, 1.2];

/// The article's hybrid GA + LM.
fn hga() -> IdentifySettings {
    with(IdentifyMethod::Hga)
}

/// The error and its sources, as anyhow's `{:#}` prints them.
fn chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut c = e.source();
    while let Some(x) = c {
        s += ": ";
        s += &x.to_string();
        c = x.source();
    }
    s
}

fn rel_errors(got: &IsolatorParams<f64>, want: &IsolatorParams<f64>) -> [f64; 8] {
    let (g, w) = (got.to_array(), want.to_array());
    let mut e = [0.0; 8];
    for k in 0..8 {
        e[k] = (g[k] - w[k]).abs() / w[k].abs();
    }
    e
}

#[test]
fn recovers_perturbed_parameters_without_noise() {
    for (f, seed, method) in [
        (PERTURB_A, 3, IdentifyMethod::Hga),
        (PERTURB_B, 4, IdentifyMethod::Hga),
        (PERTURB_A, 3, IdentifyMethod::Linear),
        (PERTURB_B, 4, IdentifyMethod::Linear),
    ] {
        let truth = perturbed(f);
        let c = campaign(&truth, 0.0, seed);
        let id = identify(&c.tests, &with(method), 1).unwrap();
        assert_eq!(id.result.report.method, method);
        let e = rel_errors(&id.result.params, &truth);
        for k in 0..8 {
            assert!(
                e[k] < 0.01,
                "{}: relative error {:.2e}",
                PARAM_NAMES[k],
                e[k]
            );
        }
        // Noise-free data: both land on the exact parameters (to rounding).
        assert!(e.iter().all(|&x| x < 1e-6), "{e:?}");
        assert!(id.result.report.j < 1e-12, "J = {}", id.result.report.j);
    }
}

#[test]
fn recovers_with_one_percent_noise_within_three_percent_or_three_std_errors() {
    for (f, seed, method) in [
        (PERTURB_A, 5, IdentifyMethod::Hga),
        (PERTURB_B, 6, IdentifyMethod::Hga),
        (PERTURB_A, 5, IdentifyMethod::Linear),
        (PERTURB_B, 6, IdentifyMethod::Linear),
    ] {
        let truth = perturbed(f);
        let c = campaign(&truth, 0.01, seed);
        let id = identify(&c.tests, &with(method), 2).unwrap();
        let (got, se, want) = (
            id.result.params.to_array(),
            id.result.std_error.to_array(),
            truth.to_array(),
        );
        assert_recovered(got, se, want);
        // The force is predicted to the noise level: RMS error ≈ RMS of the added noise.
        let n: usize = c.specs.iter().map(|s| s.samples).sum();
        let noise_rms = (c
            .specs
            .iter()
            .map(|s| s.noise_std_n.powi(2) * s.samples as f64)
            .sum::<f64>()
            / n as f64)
            .sqrt();
        let rms = id.result.report.rms_error_n;
        assert!(
            (rms / noise_rms - 1.0).abs() < 0.05,
            "RMS error {rms:.4} N vs noise {noise_rms:.4} N"
        );
        // The well-determined stiffness parameters are recovered far better than 3 %.
        assert!(rel_errors(&id.result.params, &truth)[1] < 0.005);
    }
}

#[test]
fn ga_alone_gets_close_and_lm_finishes_at_the_linear_optimum() {
    let truth = perturbed(PERTURB_A);
    let c = campaign(&truth, 0.01, 7);
    let id = identify(&c.tests, &hga(), 3).unwrap();
    let r = &id.result.report;
    let h = r.hga.as_ref().unwrap();
    let ga = id.ga.as_ref().unwrap();
    let first = ga.history[0];
    // The GA does the work: from its initial population's best to within 2× the optimum.
    assert!(h.j_ga < 2.0 * r.j, "GA J {} vs optimum {}", h.j_ga, r.j);
    // Its excess over the optimum shrinks at least 50-fold from the initial population's best.
    let shrink = (h.j_ga - r.j) / (first - r.j);
    assert!(
        shrink < 0.02,
        "GA J {} vs initial best {first}, optimum {}",
        h.j_ga,
        r.j
    );
    assert!(ga.history.windows(2).all(|w| w[1] <= w[0]));
    // LM improves on the GA and agrees with the exact linear least-squares solution.
    assert!(r.j <= h.j_ga);
    assert!((r.j - r.j_linear).abs() <= 1e-9 * r.j_linear);
    assert!(h.lm_vs_linear_rel < 1e-8, "{}", h.lm_vs_linear_rel);
    // ...and in units of the standard errors the difference is negligible too.
    let (p, q, se) = (
        id.result.params.to_array(),
        id.linear_check.to_array(),
        id.result.std_error.to_array(),
    );
    assert!((0..8).all(|k| (p[k] - q[k]).abs() < 1e-4 * se[k]));
    // Independent optimality check: the gradient of J vanishes at the result.
    let data = Prepared::new(&c.tests, &VelocityOptions::default(), false).unwrap();
    let p = id.result.params.to_array();
    for k in 0..8 {
        let h = 1e-4 * p[k].abs();
        let (mut a, mut b) = (p, p);
        a[k] += h;
        b[k] -= h;
        let ja = data.j_direct(&IsolatorParams::from_array(a));
        let jb = data.j_direct(&IsolatorParams::from_array(b));
        let j0 = data.j_direct(&id.result.params);
        // A minimum: both neighbours are higher, symmetrically (no first-order term).
        assert!(ja >= j0 && jb >= j0, "{}", PARAM_NAMES[k]);
        assert!(
            (ja - jb).abs() <= 1e-3 * (ja + jb - 2.0 * j0) + 1e-18,
            "{}",
            PARAM_NAMES[k]
        );
    }
}

#[test]
fn objective_closed_form_equals_direct_sum() {
    let c = campaign(&perturbed(PERTURB_B), 0.015, 8);
    let data = Prepared::new(&c.tests, &VelocityOptions::default(), false).unwrap();
    let obj = mre_fit::identify::Objective::new(&data, Bounds::default().widths());
    for p in [
        IsolatorParams::<f64>::default(),
        perturbed(PERTURB_A),
        perturbed([0.0; 8]),
    ] {
        let (a, b) = (obj.j(&p.to_array()), data.j_direct(&p));
        assert!((a - b).abs() <= 1e-9 * b.max(1e-6), "{a} vs {b}");
    }
    // The regressors reproduce the model force (the law is linear in the parameters).
    let p = perturbed(PERTURB_A).to_array();
    for k in (0..data.len()).step_by(97) {
        let phi = data.regressors(k);
        let f: f64 = (0..8).map(|j| phi[j] * p[j]).sum();
        let m = data.model(&IsolatorParams::from_array(p), k);
        assert!((f - m).abs() <= 1e-9 * m.abs().max(1.0));
    }
}

fn strip_velocity(tests: &[BenchTest], x_noise_m: f64, seed: u64) -> Vec<BenchTest> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    tests
        .iter()
        .map(|t| {
            let mut t = t.clone();
            t.velocity_mps = None;
            for x in &mut t.displacement_m {
                // Uniform noise of the given standard deviation.
                *x += x_noise_m * 3f64.sqrt() * (2.0 * rng.random::<f64>() - 1.0);
            }
            t
        })
        .collect()
}

#[test]
fn velocity_estimate_on_a_noisy_sine_matches_the_derivative() {
    let ts = 0.005;
    for (f_hz, amp, noise, tol) in [
        (10.0, 2e-3, 0.0, 2e-3), // fast: bias only
        (2.0, 2e-3, 2e-6, 1e-2), // 0.1 % displacement noise
        (0.5, 1e-3, 2e-6, 2e-2), // slow, 0.2 % noise
    ] {
        let w = std::f64::consts::TAU * f_hz;
        let t: Vec<f64> = (0..800).map(|k| k as f64 * ts).collect();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let x: Vec<f64> = t
            .iter()
            .map(|&s| amp * (w * s).sin() + noise * 3f64.sqrt() * (2.0 * rng.random::<f64>() - 1.0))
            .collect();
        let (v, m) = estimate_velocity(&t, &x, &VelocityOptions::default()).unwrap();
        let vamp = amp * w;
        let rms = (t
            .iter()
            .zip(&v)
            .map(|(&s, &vk)| (vk - vamp * (w * s).cos()).powi(2))
            .sum::<f64>()
            / t.len() as f64)
            .sqrt();
        assert!(
            rms < tol * vamp,
            "{f_hz} Hz: RMS error {:.3e} of {vamp:.3e} (m = {m})",
            rms
        );
        // Plain differencing of the same data is much worse when there is noise.
        if noise > 0.0 {
            let fd: f64 = (1..t.len())
                .map(|k| ((x[k] - x[k - 1]) / ts - vamp * (w * (t[k] - 0.5 * ts)).cos()).powi(2))
                .sum::<f64>()
                / (t.len() - 1) as f64;
            assert!(
                fd.sqrt() > 2.0 * rms,
                "{f_hz} Hz: differencing {:.3e} vs {rms:.3e}",
                fd.sqrt()
            );
        }
    }
}

#[test]
fn identifies_without_a_velocity_column() {
    let truth = perturbed(PERTURB_A);
    let c = campaign(&truth, 0.01, 9);
    // 1 µm RMS displacement noise (a good LVDT), velocity estimated from displacement.
    let tests = strip_velocity(&c.tests, 1e-6, 2);
    for method in IdentifyMethod::ALL {
        let id = identify(&tests, &with(method), 4).unwrap();
        assert!(id.result.report.tests.iter().all(|t| matches!(
            t.velocity,
            mre_fit::identify::VelocitySource::Estimated { .. }
        )));
        let (got, se, want) = (
            id.result.params.to_array(),
            id.result.std_error.to_array(),
            truth.to_array(),
        );
        assert_recovered(got, se, want);
    }
}

#[test]
fn deterministic_for_a_seed() {
    let c = campaign(&perturbed(PERTURB_B), 0.015, 10);
    let s = hga();
    let a = identify(&c.tests, &s, 11).unwrap();
    let b = identify(&c.tests, &s, 11).unwrap();
    assert_eq!(
        serde_json::to_string(&a.result).unwrap(),
        serde_json::to_string(&b.result).unwrap()
    );
    let other = identify(&c.tests, &s, 12).unwrap();
    assert_ne!(
        a.ga.as_ref().unwrap().best,
        other.ga.as_ref().unwrap().best,
        "another seed, another GA path"
    );
    // ...but the same optimum.
    let e = rel_errors(&other.result.params, &a.result.params);
    assert!(e.iter().all(|&x| x < 1e-6), "{e:?}");
}

#[test]
fn params_json_reads_as_an_isolator_section() {
    let c = campaign(&perturbed(PERTURB_A), 0.01, 12);
    for method in IdentifyMethod::ALL {
        let id = identify(&c.tests, &with(method), 1).unwrap();
        let json = serde_json::to_string_pretty(&id.result).unwrap();
        let back: IdentifiedParams = serde_json::from_str(&json).unwrap();
        // serde_json's default float parser is correct to within one ulp, not exact (its
        // `float_roundtrip` feature is off, as the shipped weights are read with it): 1e-15.
        let e = rel_errors(&back.isolator_params(), &id.result.params);
        assert!(e.iter().all(|&x| x <= 1e-15), "{e:?}");
        let mut v: serde_json::Value = serde_json::from_str(&json).unwrap();
        let obj = v.as_object_mut().unwrap();
        for k in PARAM_NAMES {
            assert!(obj.contains_key(k), "{k} at the top level");
            assert!(obj["std_error"].get(k).is_some(), "std_error.{k}");
        }
        obj.remove("std_error");
        obj.remove("report");
        let p: IsolatorParams<f64> = serde_json::from_value(v).unwrap();
        assert_eq!(p, id.result.params);
        let path = std::env::temp_dir().join(format!("mre-identify-{}.json", std::process::id()));
        std::fs::write(&path, &json).unwrap();
        assert_eq!(read_params_file(&path).unwrap(), id.result.params);
        // The file says which method ran.
        assert_eq!(
            serde_json::from_str::<serde_json::Value>(&json).unwrap()["report"]["method"],
            method.name()
        );
    }
}

#[test]
fn bad_inputs_get_clear_errors() {
    let c = campaign(&IsolatorParams::default(), 0.01, 13);
    for method in IdentifyMethod::ALL {
        let s = with(method);
        // A test too short to estimate velocity, named in the message.
        let mut short = c.tests[..2].to_vec();
        short[1].id = "tiny".into();
        short[1].time_s.truncate(3);
        short[1].displacement_m.truncate(3);
        short[1].current_a.truncate(3);
        short[1].force_n.truncate(3);
        short[1].velocity_mps = None;
        let e = identify(&short, &s, 1).unwrap_err();
        let e = chain(&e);
        assert!(e.contains("tiny") && e.contains("too few"), "{e}");
        // Mismatched columns and NaN, from library callers.
        let mut ragged = c.tests[..2].to_vec();
        ragged[0].force_n.pop();
        let e = identify(&ragged, &s, 1).unwrap_err();
        let e = chain(&e);
        assert!(e.contains("force_n") && e.contains("samples"), "{e}");
        let mut nan = c.tests[..2].to_vec();
        nan[1].displacement_m[5] = f64::NAN;
        let e = identify(&nan, &s, 1).unwrap_err();
        let e = chain(&e);
        assert!(e.contains("displacement_m sample 5"), "{e}");
        // All forces zero.
        let mut zero = c.tests[..2].to_vec();
        for t in &mut zero {
            t.force_n.iter_mut().for_each(|f| *f = 0.0);
        }
        let e = identify(&zero, &s, 1).unwrap_err();
        let e = chain(&e);
        // Refused up front by the plausibility check of the data (a constant force column).
        assert!(e.contains("force_n is constant (0 N)"), "{e}");
        // Constant zero current cannot determine the current terms.
        let mut no_current = c.tests.clone();
        for t in &mut no_current {
            t.current_a.iter_mut().for_each(|i| *i = 0.0);
        }
        let e = identify(&no_current, &s, 1).unwrap_err();
        let e = chain(&e);
        assert!(e.contains("do not determine"), "{e}");
    }
    // Bounds.
    let e = Bounds::from_toml("k0 = [1.0, 0.5]\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("k0"), "{e}");
    let e = Bounds::from_toml("kappa = [0.0, 1.0]\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("kappa"), "{e}");
    // The line of an unknown key, and of a syntax error.
    let e = Bounds::from_toml("k1 = [0.0, 2.0e4]\nkappa = [0.0, 1.0]\n").unwrap_err();
    assert!(e.to_string().contains("line 2"), "{e}");
    let e = Bounds::from_toml("k1 = [0.0, 2.0e4]\nk0 = [2.0, 1.0]\n").unwrap_err();
    assert!(
        e.to_string().contains("line 2") && e.to_string().contains("k0"),
        "{e}"
    );
    let e = Bounds::from_toml("k1 = [0.0, 2.0e4]\nk0 = 3\n").unwrap_err();
    assert!(
        matches!(e, mre_fit::identify::BoundsError::Toml { line: 2, .. }),
        "{e:?}"
    );
    let b = Bounds::from_toml("k1 = [0.0, 2.0e4]\n").unwrap();
    assert_eq!((b.lo.k1, b.hi.k1), (0.0, 2.0e4));
    assert!(Bounds::default().contains(&perturbed(PERTURB_A)));
    assert!(Bounds::default().contains(&perturbed(PERTURB_B)));
    assert!(Bounds::default().contains(&IsolatorParams::default()));
}

#[test]
fn reported_std_errors_match_the_scatter_over_noise_seeds() {
    // Twelve campaigns that differ only in their noise: the scatter of each estimate around
    // the truth should match the reported standard error (within sampling error of 12 draws).
    let truth = perturbed(PERTURB_A);
    let settings = CampaignSettings {
        noise: 0.01,
        tests: 24,
        train_rows: 9_000,
        validation_rows: 1_000,
        ..Default::default()
    };
    for method in IdentifyMethod::ALL {
        let s = IdentifySettings {
            method,
            ga: mre_fit::identify::GaSettings {
                generations: 60,
                ..Default::default()
            },
            ..Default::default()
        };
        let runs = 12;
        let mut z2 = [0.0; 8];
        for seed in 0..runs {
            // The test layout depends on the seed, so fix it by reusing seed 0's deflections
            // and currents and redrawing only the noise.
            let clean = generate(
                &CampaignSettings {
                    noise: 0.0,
                    ..settings.clone()
                },
                &truth,
                0,
            )
            .unwrap();
            let mut rng = ChaCha8Rng::seed_from_u64(100 + seed);
            let mut tests = clean.tests.clone();
            for (t, spec) in tests.iter_mut().zip(&clean.specs) {
                let sd = 0.01 * spec.force_amplitude_n;
                for f in &mut t.force_n {
                    let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random::<f64>());
                    *f += sd * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
                }
            }
            let id = identify(&tests, &s, 1).unwrap();
            let (g, se, w) = (
                id.result.params.to_array(),
                id.result.std_error.to_array(),
                truth.to_array(),
            );
            for k in 0..8 {
                z2[k] += ((g[k] - w[k]) / se[k]).powi(2) / runs as f64;
            }
        }
        for k in 0..8 {
            eprintln!("{method} {}: z² = {:.2}", PARAM_NAMES[k], z2[k]);
            // E[z²] = 1 for calibrated errors; with 12 draws, 0.25…2.5 covers sampling spread.
            assert!(
                (0.25..2.5).contains(&z2[k]),
                "{}: mean squared error / std error² = {:.2}",
                PARAM_NAMES[k],
                z2[k]
            );
        }
    }
}
