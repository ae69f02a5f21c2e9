//! Identification of the isolator's eight parameters from bench tests by a hybrid genetic
//! algorithm (DESIGN §5.4): a GA searches the bounded box for the smallest J
//! ([`data`] defines J), then Levenberg–Marquardt refines the GA's best on the residuals.
//!
//! The force law is linear in the parameters for known (x, v, I), `F = Φ(x, v, I)·p`, so the
//! least-squares optimum is also the solution of a linear problem; it is computed by QR as an
//! independent check of LM ([`Identification::linear_check`]). Standard errors come from
//! the Jacobian at the optimum: `cov = σ²·(JᵀJ)⁻¹`, `σ² = Σr²/(n − 8)` (residuals in N). They
//! assume independent noise of one variance; the campaign's noise is proportional to each
//! test's force amplitude, so they are approximate.
//!
//! Modules: [`velocity`] (velocity from displacement), [`data`] (rows and J), [`ga`], [`lm`].

// Small dense linear algebra reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

pub mod data;
pub mod ga;
pub mod lm;
pub mod velocity;

use std::collections::BTreeMap;

use mre_model::isolator::PARAM_NAMES;
use mre_model::IsolatorParams;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::campaign::BenchTest;
pub use data::{Objective, Prepared, VelocitySource};
pub use ga::GaSettings;
pub use lm::LmSettings;
pub use velocity::VelocityOptions;

/// The search box of the GA, per parameter (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Lower ends.
    pub lo: IsolatorParams<f64>,
    /// Upper ends.
    pub hi: IsolatorParams<f64>,
}

impl Default for Bounds {
    /// The article's value `p` ± 3·|p| for every parameter (k1, σ2, σ1, α2, α1, α0), except
    /// the zero-current stiffness and damping k0, σ0, which must be positive: `[0, 4·p]`.
    /// Every parameter may so lie anywhere from −2× to 4× the article's value.
    fn default() -> Self {
        let a = IsolatorParams::<f64>::default().to_array();
        let mut lo = [0.0; 8];
        let mut hi = [0.0; 8];
        for k in 0..8 {
            lo[k] = a[k] - 3.0 * a[k].abs();
            hi[k] = a[k] + 3.0 * a[k].abs();
        }
        for k in [1, 4] {
            lo[k] = 0.0;
            hi[k] = 4.0 * a[k];
        }
        Self {
            lo: IsolatorParams::from_array(lo),
            hi: IsolatorParams::from_array(hi),
        }
    }
}

impl Bounds {
    /// Reads bounds from TOML: `name = [lo, hi]` for any of the eight keys (SI); the others
    /// keep their defaults. Unknown keys and `lo ≥ hi` are errors.
    pub fn from_toml(text: &str) -> Result<Self, String> {
        let t: BTreeMap<String, [f64; 2]> =
            toml::from_str(text).map_err(|e| format!("bounds: {e}"))?;
        let mut b = Self::default();
        let (mut lo, mut hi) = (b.lo.to_array(), b.hi.to_array());
        for (k, [l, h]) in t {
            let Some(j) = PARAM_NAMES.iter().position(|n| *n == k) else {
                return Err(format!(
                    "bounds: unknown parameter `{k}` (expected one of {})",
                    PARAM_NAMES.join(", ")
                ));
            };
            lo[j] = l;
            hi[j] = h;
        }
        b.lo = IsolatorParams::from_array(lo);
        b.hi = IsolatorParams::from_array(hi);
        b.validate()?;
        Ok(b)
    }

    /// Checks `lo < hi`, all finite.
    pub fn validate(&self) -> Result<(), String> {
        let (lo, hi) = (self.lo.to_array(), self.hi.to_array());
        for k in 0..8 {
            if !(lo[k].is_finite() && hi[k].is_finite() && lo[k] < hi[k]) {
                return Err(format!(
                    "bounds: `{}` needs finite lo < hi, got [{}, {}]",
                    PARAM_NAMES[k], lo[k], hi[k]
                ));
            }
        }
        Ok(())
    }

    /// Whether `p` lies in the box.
    pub fn contains(&self, p: &IsolatorParams<f64>) -> bool {
        let (lo, hi, p) = (self.lo.to_array(), self.hi.to_array(), p.to_array());
        (0..8).all(|k| lo[k] <= p[k] && p[k] <= hi[k])
    }

    /// Widths `hi − lo`.
    pub fn widths(&self) -> [f64; 8] {
        let (lo, hi) = (self.lo.to_array(), self.hi.to_array());
        let mut w = [0.0; 8];
        for k in 0..8 {
            w[k] = hi[k] - lo[k];
        }
        w
    }
}

/// Settings of an identification.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct IdentifySettings {
    /// The GA.
    pub ga: GaSettings,
    /// Levenberg–Marquardt.
    pub lm: LmSettings,
    /// Velocity estimation where a test has none.
    pub velocity: VelocityOptions,
    /// Estimate velocity for every test, ignoring a velocity column.
    pub estimate_velocity: bool,
    /// The GA's box.
    pub bounds: Bounds,
}

/// Prediction errors of the identified model on one test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TestError {
    /// Test identifier.
    pub id: String,
    /// Samples.
    pub samples: usize,
    /// Peak |F_meas|, N.
    pub peak_force_n: f64,
    /// Peak |F_meas − F_model|, N.
    pub peak_abs_error_n: f64,
    /// Peak error relative to the peak force (the article's 6 % figure).
    pub peak_rel_error: f64,
    /// RMS error, N.
    pub rms_error_n: f64,
    /// Where the velocity came from.
    pub velocity: VelocitySource,
}

/// Summary of an identification (the `report` of `params.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// J at the result (see [`data`]).
    pub j: f64,
    /// J of the GA's best, before LM.
    pub j_ga: f64,
    /// J of the linear least-squares solution (the exact optimum, for comparison).
    pub j_linear: f64,
    /// Largest relative difference between LM's and the linear solution's parameters,
    /// `max_k |p_k − p_lin,k| / |p_lin,k|`.
    pub lm_vs_linear_rel: f64,
    /// RMS force error over all samples, N.
    pub rms_error_n: f64,
    /// Peak |F_meas − F_model| over all samples, N.
    pub peak_abs_error_n: f64,
    /// Largest per-test peak relative error.
    pub peak_rel_error: f64,
    /// Residual standard deviation σ, N.
    pub sigma_n: f64,
    /// Samples used.
    pub samples: usize,
    /// GA seed, population, generations and objective evaluations.
    pub seed: u64,
    /// Population.
    pub population: usize,
    /// Generations.
    pub generations: usize,
    /// GA evaluations.
    pub ga_evaluations: usize,
    /// LM iterations and stop reason.
    pub lm_iterations: usize,
    /// LM stop reason.
    pub lm_status: lm::LmStatus,
    /// Parameters that ended outside the GA's box (LM is unbounded).
    pub outside_bounds: Vec<String>,
    /// Per-test errors.
    pub tests: Vec<TestError>,
}

/// The content of `params.json`: the eight parameters at the top level (the keys of the
/// config's `[isolator]` table), their standard errors under `std_error`, and a `report`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IdentifiedParams {
    /// Identified parameters (SI).
    #[serde(flatten)]
    pub params: IsolatorParams<f64>,
    /// Standard errors (SI, same keys).
    pub std_error: IsolatorParams<f64>,
    /// How the fit went.
    pub report: Report,
}

impl IdentifiedParams {
    /// The identified parameters.
    pub fn isolator_params(&self) -> IsolatorParams<f64> {
        self.params
    }
}

/// Everything an identification produces.
#[derive(Debug, Clone, PartialEq)]
pub struct Identification {
    /// Parameters, standard errors and report.
    pub result: IdentifiedParams,
    /// The GA's best (before LM).
    pub ga_best: IsolatorParams<f64>,
    /// Best J per GA generation.
    pub ga_history: Vec<f64>,
    /// The linear least-squares solution.
    pub linear_check: IsolatorParams<f64>,
    /// Covariance of the parameters (SI), array order.
    pub covariance: DMatrix<f64>,
}

/// Why identification failed.
#[derive(Debug, thiserror::Error)]
pub enum IdentifyError {
    /// Preparing the data failed.
    #[error(transparent)]
    Data(#[from] data::PrepareError),
    /// A setting is wrong.
    #[error("{0}")]
    Settings(String),
    /// The optimum is not determined by the data.
    #[error("the data do not determine all eight parameters (singular Jacobian): {0}")]
    Singular(String),
}

/// Residuals for LM: `(F_meas − F_model(p))/√ΣF²`, so that `½‖r‖² = J/2`.
struct ForceResiduals<'a> {
    data: &'a Prepared,
    norm: f64,
}

impl lm::Residuals<8> for ForceResiduals<'_> {
    fn len(&self) -> usize {
        self.data.len()
    }
    fn eval(&self, p: &[f64; 8], out: &mut [f64]) {
        let q = IsolatorParams::from_array(*p);
        for (k, o) in out.iter_mut().enumerate() {
            *o = (self.data.f[k] - self.data.model(&q, k)) / self.norm;
        }
    }
}

/// The linear least-squares solution `argmin ‖F − Φp‖` by QR of the column-scaled Φ.
pub fn linear_least_squares(data: &Prepared, scale: &[f64; 8]) -> Option<IsolatorParams<f64>> {
    let n = data.len();
    let mut phi = DMatrix::zeros(n, 8);
    for k in 0..n {
        let r = data.regressors(k);
        for j in 0..8 {
            phi[(k, j)] = r[j] * scale[j];
        }
    }
    let qr = phi.qr();
    let qtf = qr.q().transpose() * DVector::from_column_slice(&data.f);
    let u = qr.r().solve_upper_triangular(&qtf)?;
    let mut p = [0.0; 8];
    for j in 0..8 {
        p[j] = u[j] * scale[j];
    }
    p.iter()
        .all(|x| x.is_finite())
        .then(|| IsolatorParams::from_array(p))
}

/// Identifies the parameters from `tests` (GA seeded with `seed`, then LM).
pub fn identify(
    tests: &[BenchTest],
    s: &IdentifySettings,
    seed: u64,
) -> Result<Identification, IdentifyError> {
    s.bounds.validate().map_err(IdentifyError::Settings)?;
    let data = Prepared::new(tests, &s.velocity, s.estimate_velocity)?;
    let widths = s.bounds.widths();
    let objective = Objective::new(&data, widths);
    let (lo, hi) = (s.bounds.lo.to_array(), s.bounds.hi.to_array());
    let ga =
        ga::minimize(|p| objective.j(p), &lo, &hi, &s.ga, seed).map_err(IdentifyError::Settings)?;
    let ga_best = IsolatorParams::from_array(ga.best);
    let j_ga = data.j_direct(&ga_best);

    let norm = data.f.iter().map(|f| f * f).sum::<f64>().sqrt();
    let res = ForceResiduals { data: &data, norm };
    let fit = lm::minimize(&res, ga.best, widths, &s.lm).map_err(IdentifyError::Settings)?;
    let params = IsolatorParams::from_array(fit.p);
    let j = data.j_direct(&params);

    // Covariance: σ²·(JᵀJ)⁻¹ with J = ∂F/∂p in N per unit (LM's JᵀJ is of r = residual/norm).
    let n = data.len();
    let ssr: f64 = (0..n)
        .map(|k| (data.f[k] - data.model(&params, k)).powi(2))
        .sum();
    let sigma2 = ssr / (n.saturating_sub(8).max(1)) as f64;
    let mut a = fit.jtj.clone() * (norm * norm);
    // Invert in scaled form for conditioning.
    for r in 0..8 {
        for c in 0..8 {
            a[(r, c)] *= widths[r] * widths[c];
        }
    }
    let inv = a
        .clone()
        .cholesky()
        .map(|ch| ch.inverse())
        .ok_or_else(|| IdentifyError::Singular(format!("JᵀJ (scaled) = {a:.3e}")))?;
    let mut cov = inv * sigma2;
    for r in 0..8 {
        for c in 0..8 {
            cov[(r, c)] *= widths[r] * widths[c];
        }
    }
    let mut se = [0.0; 8];
    for k in 0..8 {
        se[k] = cov[(k, k)].max(0.0).sqrt();
    }

    let linear = linear_least_squares(&data, &widths)
        .ok_or_else(|| IdentifyError::Singular("linear least squares".into()))?;
    let j_linear = data.j_direct(&linear);
    let pa = params.to_array();
    let la = linear.to_array();
    let lm_vs_linear = (0..8)
        .map(|k| (pa[k] - la[k]).abs() / la[k].abs().max(f64::MIN_POSITIVE))
        .fold(0.0, f64::max);

    let mut tests_err = Vec::with_capacity(data.tests.len());
    let (mut peak_abs, mut peak_rel, mut sq) = (0.0_f64, 0.0_f64, 0.0);
    for t in &data.tests {
        let (mut pk_f, mut pk_e, mut s2) = (0.0_f64, 0.0_f64, 0.0);
        for k in t.start..t.end {
            let e = data.f[k] - data.model(&params, k);
            pk_f = pk_f.max(data.f[k].abs());
            pk_e = pk_e.max(e.abs());
            s2 += e * e;
        }
        sq += s2;
        let samples = t.end - t.start;
        let rel = if pk_f > 0.0 { pk_e / pk_f } else { 0.0 };
        peak_abs = peak_abs.max(pk_e);
        peak_rel = peak_rel.max(rel);
        tests_err.push(TestError {
            id: t.id.clone(),
            samples,
            peak_force_n: pk_f,
            peak_abs_error_n: pk_e,
            peak_rel_error: rel,
            rms_error_n: (s2 / samples.max(1) as f64).sqrt(),
            velocity: t.velocity,
        });
    }
    let outside_bounds = (0..8)
        .filter(|&k| pa[k] < lo[k] || pa[k] > hi[k])
        .map(|k| PARAM_NAMES[k].to_string())
        .collect();
    let report = Report {
        j,
        j_ga,
        j_linear,
        lm_vs_linear_rel: lm_vs_linear,
        rms_error_n: (sq / n as f64).sqrt(),
        peak_abs_error_n: peak_abs,
        peak_rel_error: peak_rel,
        sigma_n: sigma2.sqrt(),
        samples: n,
        seed,
        population: s.ga.population,
        generations: s.ga.generations,
        ga_evaluations: ga.evaluations,
        lm_iterations: fit.iterations,
        lm_status: fit.status,
        outside_bounds,
        tests: tests_err,
    };
    Ok(Identification {
        result: IdentifiedParams {
            params,
            std_error: IsolatorParams::from_array(se),
            report,
        },
        ga_best,
        ga_history: ga.history,
        linear_check: linear,
        covariance: cov,
    })
}
