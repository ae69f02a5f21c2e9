//! The two identification methods against each other and against independent checks:
//! (a) bounded linear least squares and the hybrid GA + LM agree on clean data of known
//! parameters, and both recover them; (b) when bounds bind, the linear method's result meets
//! the optimality (KKT) conditions, checked from sums over the data written here; (c) a model
//! mismatch the fit does not know about (velocity estimated from noisy displacement, a coil
//! lag on the current, an unmodelled hysteresis) biases the parameters and the predicted
//! force by no more than stated bounds.
#![allow(clippy::needless_range_loop)]

mod support;

use mre_fit::campaign::{BenchTest, Campaign};
use mre_fit::identify::{
    identify, Bounds, IdentifyMethod, IdentifySettings, Prepared, VelocityOptions,
};
use mre_model::isolator::PARAM_NAMES;
use mre_model::IsolatorParams;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use support::{campaign, perturbed, with};

/// Factors applied to the article's parameters (each ±10–30 %).
const PERTURB: [f64; 8] = [1.2, 0.85, 1.3, 0.8, 1.15, 0.75, 1.25, 0.9];

fn truth() -> IsolatorParams<f64> {
    perturbed(PERTURB)
}

fn max_rel_diff(a: &IsolatorParams<f64>, b: &IsolatorParams<f64>) -> f64 {
    let (a, b) = (a.to_array(), b.to_array());
    (0..8)
        .map(|k| (a[k] - b[k]).abs() / b[k].abs())
        .fold(0.0, f64::max)
}

#[test]
fn both_methods_agree_on_clean_data_and_recover_the_truth() {
    let p = truth();
    let c = campaign(&p, 0.0, 21);
    let lin = identify(&c.tests, &with(IdentifyMethod::Linear), 1).unwrap();
    let hga = identify(&c.tests, &with(IdentifyMethod::Hga), 1).unwrap();
    let agree = max_rel_diff(&lin.result.params, &hga.result.params);
    let lin_err = max_rel_diff(&lin.result.params, &p);
    let hga_err = max_rel_diff(&hga.result.params, &p);
    eprintln!(
        "clean data: linear vs hga {agree:.2e}, linear vs truth {lin_err:.2e}, hga vs truth {hga_err:.2e}"
    );
    assert!(agree < 1e-6, "linear vs hga: {agree:.2e}");
    assert!(lin_err < 1e-6, "linear vs truth: {lin_err:.2e}");
    assert!(hga_err < 1e-6, "hga vs truth: {hga_err:.2e}");
    assert_eq!(lin.result.report.method, IdentifyMethod::Linear);
    assert_eq!(hga.result.report.method, IdentifyMethod::Hga);
    let l = lin.result.report.linear.as_ref().unwrap();
    assert!(l.at_bounds.is_empty() && l.active_set_iterations == 0);

    // With 1 % force noise both still find the same least-squares optimum (the box does not
    // bind), and their standard errors agree.
    let c = campaign(&p, 0.01, 22);
    let lin = identify(&c.tests, &with(IdentifyMethod::Linear), 1).unwrap();
    let hga = identify(&c.tests, &with(IdentifyMethod::Hga), 1).unwrap();
    let agree = max_rel_diff(&lin.result.params, &hga.result.params);
    let se = max_rel_diff(&lin.result.std_error, &hga.result.std_error);
    eprintln!("1 % noise: linear vs hga {agree:.2e}, standard errors {se:.2e}");
    assert!(agree < 1e-6, "noisy: linear vs hga {agree:.2e}");
    assert!(se < 1e-3, "noisy: standard errors differ by {se:.2e}");
    let (jl, jh) = (lin.result.report.j, hga.result.report.j);
    assert!((jl - jh).abs() <= 1e-9 * jl, "J {jl} vs {jh}");
}

/// `Φᵀ(Φp − F)` (N²/unit, the half-gradient of the squared error) and the column norms
/// `‖φ_j‖`, by direct sums over the rows.
fn gradient(data: &Prepared, p: &IsolatorParams<f64>) -> ([f64; 8], [f64; 8]) {
    let (mut g, mut n2) = ([0.0; 8], [0.0; 8]);
    for k in 0..data.len() {
        let phi = data.regressors(k);
        let r = data.model(p, k) - data.f[k];
        for j in 0..8 {
            g[j] += phi[j] * r;
            n2[j] += phi[j] * phi[j];
        }
    }
    (g, n2.map(f64::sqrt))
}

#[test]
fn bounded_fit_meets_the_kkt_conditions_where_bounds_bind() {
    let p = truth();
    let c = campaign(&p, 0.01, 23);
    let data = Prepared::new(&c.tests, &VelocityOptions::default(), false).unwrap();
    let fnorm = data.f.iter().map(|f| f * f).sum::<f64>().sqrt();
    // Boxes that exclude the truth: k0 capped below it, α0 floored above it, and both plus
    // σ1 capped below it.
    let cases: [&[(usize, f64, bool)]; 3] = [
        &[(1, 0.95, true)],
        &[(7, 1.10, false)],
        &[(1, 0.97, true), (7, 1.05, false), (3, 0.7, true)],
    ];
    for case in cases {
        let mut b = Bounds::default();
        let (mut lo, mut hi) = (b.lo.to_array(), b.hi.to_array());
        let t = p.to_array();
        for &(k, f, upper) in case {
            if upper {
                hi[k] = f * t[k];
            } else {
                lo[k] = f * t[k];
            }
        }
        b.lo = IsolatorParams::from_array(lo);
        b.hi = IsolatorParams::from_array(hi);
        let s = IdentifySettings {
            bounds: b,
            ..Default::default()
        };
        let id = identify(&c.tests, &s, 1).unwrap();
        let q = id.result.params.to_array();
        let rep = id.result.report.linear.as_ref().unwrap();
        // A single bound moved across the truth binds; of three, at least two do (with k0
        // capped, the correlated α0 moves up past its floor, which then need not bind).
        if let [(k, _, _)] = case {
            assert_eq!(rep.at_bounds, [PARAM_NAMES[*k]], "{}", PARAM_NAMES[*k]);
        } else {
            assert!(rep.at_bounds.len() >= 2, "{:?}", rep.at_bounds);
        }
        assert!(b.contains(&id.result.params), "{q:?} outside the box");
        let (g, norm) = gradient(&data, &id.result.params);
        for j in 0..8 {
            // The gradient in units of ‖φ_j‖·‖F‖ (a dimensionless directional slope).
            let gj = g[j] / (norm[j] * fnorm);
            let held = rep.at_bounds.iter().any(|n| n == PARAM_NAMES[j]);
            if !held {
                assert!(
                    gj.abs() < 1e-9,
                    "{}: free, gradient {gj:.2e}",
                    PARAM_NAMES[j]
                );
                assert!(
                    lo[j] < q[j] && q[j] < hi[j],
                    "{}: free at a bound",
                    PARAM_NAMES[j]
                );
            } else if q[j] == lo[j] {
                // At a lower bound the error must grow inwards: gradient ≥ 0 (here > 0: the
                // bound is active, not merely touched).
                assert!(gj > 1e-6, "{}: at lo, gradient {gj:.2e}", PARAM_NAMES[j]);
            } else {
                assert_eq!(q[j], hi[j], "{}: held but not at a bound", PARAM_NAMES[j]);
                assert!(gj < -1e-6, "{}: at hi, gradient {gj:.2e}", PARAM_NAMES[j]);
            }
            // Held parameters have no standard error; free ones do.
            let se = id.result.std_error.to_array()[j];
            assert_eq!(se == 0.0, held, "{}: std error {se}", PARAM_NAMES[j]);
        }
        // The constrained optimum costs more than the unconstrained one, and less than the
        // truth clipped into the box.
        let r = &id.result.report;
        assert!(r.j >= r.j_linear);
        let mut clipped = t;
        for k in 0..8 {
            clipped[k] = clipped[k].clamp(lo[k], hi[k]);
        }
        assert!(r.j <= data.j_direct(&IsolatorParams::from_array(clipped)));
        assert_eq!(
            rep.at_bounds.len(),
            (0..8).filter(|&k| q[k] == lo[k] || q[k] == hi[k]).count()
        );
        eprintln!(
            "bounds {:?}: at bounds {:?}, {} active-set iterations, J {:.4e} vs unconstrained {:.4e}",
            case.iter().map(|c| PARAM_NAMES[c.0]).collect::<Vec<_>>(),
            rep.at_bounds,
            rep.active_set_iterations,
            r.j,
            r.j_linear
        );
    }
}

/// Each test with its velocity removed and `x_noise_m` RMS uniform noise on the displacement
/// (the fit must estimate the velocity), and its force recomputed by `force(test, k)`.
fn mismatched(
    c: &Campaign,
    x_noise_m: f64,
    seed: u64,
    mut force: impl FnMut(&BenchTest, usize, &mut f64),
) -> Vec<BenchTest> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    c.tests
        .iter()
        .map(|t| {
            let mut u = t.clone();
            for k in 0..u.len() {
                force(t, k, &mut u.force_n[k]);
            }
            u.velocity_mps = None;
            for x in &mut u.displacement_m {
                *x += x_noise_m * 3f64.sqrt() * (2.0 * rng.random::<f64>() - 1.0);
            }
            u
        })
        .collect()
}

/// Per-parameter relative bias and the RMS error of the predicted force relative to the RMS
/// force, over the clean campaign's (x, v, I).
fn bias(c: &Campaign, got: &IsolatorParams<f64>, truth: &IsolatorParams<f64>) -> ([f64; 8], f64) {
    let (g, w) = (got.to_array(), truth.to_array());
    let mut rel = [0.0; 8];
    for k in 0..8 {
        rel[k] = (g[k] - w[k]) / w[k].abs();
    }
    let (mut se, mut sf) = (0.0, 0.0);
    for t in &c.tests {
        let v = t.velocity_mps.as_ref().unwrap();
        for k in 0..t.len() {
            let (x, i) = (t.displacement_m[k], t.current_a[k]);
            let f = truth.force(x, v[k], i);
            se += (got.force(x, v[k], i) - f).powi(2);
            sf += f * f;
        }
    }
    (rel, (se / sf).sqrt())
}

fn report(name: &str, rel: &[f64; 8], force: f64) {
    let cols: Vec<String> = (0..8)
        .map(|k| format!("{} {:+.4}%", PARAM_NAMES[k], 100.0 * rel[k]))
        .collect();
    eprintln!(
        "{name}: force {:.3}% RMS; {}",
        100.0 * force,
        cols.join(", ")
    );
}

/// The first-order coil lag `τ·İ_eff + I_eff = I` on each test's current (exact for a
/// current held over each sample), the force computed with `I_eff`.
fn lagged_currents(t: &BenchTest, tau_s: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(t.len());
    let mut i_eff = t.current_a[0];
    for k in 0..t.len() {
        if k > 0 {
            let a = (-(t.time_s[k] - t.time_s[k - 1]) / tau_s).exp();
            i_eff = a * i_eff + (1.0 - a) * t.current_a[k - 1];
        }
        out.push(i_eff);
    }
    out
}

/// A Dahl hysteresis force `F_h·z`, `dz/dx = (1 − z·sgn(dx))/x_y` (exact for the linear
/// displacement between samples), of amplitude `F_h = share × the test's peak force`.
fn dahl(t: &BenchTest, share: f64, x_y: f64) -> Vec<f64> {
    let fmax = t.force_n.iter().fold(0.0_f64, |m, f| m.max(f.abs()));
    let mut z = 0.0_f64;
    let mut out = Vec::with_capacity(t.len());
    for k in 0..t.len() {
        if k > 0 {
            let dx = t.displacement_m[k] - t.displacement_m[k - 1];
            if dx != 0.0 {
                let s = dx.signum();
                z = s + (z - s) * (-dx.abs() / x_y).exp();
            }
        }
        out.push(share * fmax * z);
    }
    out
}

#[test]
fn model_mismatch_biases_stay_within_stated_bounds() {
    let p = truth();
    // Noise-free forces: every error below is bias from the mismatch, not scatter.
    let c = campaign(&p, 0.0, 24);
    let s = with(IdentifyMethod::Linear);
    let x_noise = 1e-6; // 1 µm RMS: a good LVDT.

    // 1. Velocity estimated from noisy displacement only.
    let tests = mismatched(&c, x_noise, 1, |_, _, _| {});
    let id = identify(&tests, &s, 1).unwrap();
    let (rel_v, force_v) = bias(&c, &id.result.params, &p);
    report("estimated velocity", &rel_v, force_v);

    // 2. ... and a 10 ms first-order coil lag on the current the file does not show.
    let mut lagged: Vec<Vec<f64>> = c.tests.iter().map(|t| lagged_currents(t, 10e-3)).collect();
    let mut test_k = 0usize;
    let mut last_id = String::new();
    let tests = mismatched(&c, x_noise, 2, |t, k, f| {
        if t.id != last_id {
            last_id = t.id.clone();
            test_k = c.tests.iter().position(|u| u.id == t.id).unwrap();
        }
        let v = t.velocity_mps.as_ref().unwrap()[k];
        *f = p.force(t.displacement_m[k], v, lagged[test_k][k]);
    });
    let id = identify(&tests, &s, 1).unwrap();
    let (rel_lag, force_lag) = bias(&c, &id.result.params, &p);
    report("estimated velocity + 10 ms coil lag", &rel_lag, force_lag);
    lagged.clear();

    // 3. ... and an unmodelled Dahl hysteresis of 2 % of each test's peak force
    //    (x_y = 0.1 mm).
    let hyst: Vec<Vec<f64>> = c.tests.iter().map(|t| dahl(t, 0.02, 1e-4)).collect();
    let mut test_k = 0usize;
    let mut last_id = String::new();
    let tests = mismatched(&c, x_noise, 3, |t, k, f| {
        if t.id != last_id {
            last_id = t.id.clone();
            test_k = c.tests.iter().position(|u| u.id == t.id).unwrap();
        }
        *f += hyst[test_k][k];
    });
    let id = identify(&tests, &s, 1).unwrap();
    let (rel_h, force_h) = bias(&c, &id.result.params, &p);
    report("estimated velocity + 2 % Dahl hysteresis", &rel_h, force_h);

    // Stated bounds: about twice the figures measured when this test was written (recorded
    // in the change's report); the data are noise-free and seeded, so the figures are fixed.
    // The force prediction is what matters: a mismatch the law cannot express ends up in it.
    assert!(
        force_v < 2e-4,
        "velocity estimate: force bias {force_v:.2e}"
    );
    assert!(force_lag < 2e-4, "coil lag: force bias {force_lag:.2e}");
    assert!(force_h < 3e-2, "hysteresis: force bias {force_h:.2e}");
    // Per parameter (k1, k0, σ2, σ1, σ0, α2, α1, α0). The stiffness terms are robust; the
    // damping terms, a few per cent of the force, absorb the friction-like hysteresis.
    for (rel, name, tol) in [
        (
            &rel_v,
            "velocity",
            [1e-4, 6e-5, 1.2e-2, 1e-4, 2.5e-3, 3e-5, 1.3e-3, 3e-4],
        ),
        (
            &rel_lag,
            "coil lag",
            [1e-4, 2.5e-4, 4e-3, 2e-3, 2.5e-3, 4e-4, 2e-3, 1e-4],
        ),
        (
            &rel_h,
            "hysteresis",
            [7e-3, 2e-2, 3.5, 1.0, 1.0, 2.5e-2, 0.15, 4e-2],
        ),
    ] {
        for k in 0..8 {
            assert!(
                rel[k].abs() < tol[k],
                "{name}: {} bias {:.2e} (bound {:.0e})",
                PARAM_NAMES[k],
                rel[k],
                tol[k]
            );
        }
    }
}
