//! Identification of the isolator's eight parameters from bench tests (DESIGN §5.4).
//!
//! The force law is linear in the parameters for known (x, v, I), `F = Φ(x, v, I)·p`, so the
//! least-squares fit is a linear problem. Two methods ([`IdentifyMethod`]):
//! - [`IdentifyMethod::Linear`] (the default): bounded linear least squares, solved exactly
//!   ([`linear`]: QR of the column-scaled Φ; if the optimum leaves the [`Bounds`] box, an
//!   active-set solve of the box-constrained problem). Standard errors `σ²·(ΦᵀΦ)⁻¹`.
//! - [`IdentifyMethod::Hga`]: the article's hybrid genetic algorithm: a GA searches the box for
//!   the smallest J ([`data`] defines J), then Levenberg–Marquardt (unbounded) refines the GA's
//!   best on the residuals; the QR solution is computed beside it as a check. Standard errors
//!   from the Jacobian at the optimum, `cov = σ²·(JᵀJ)⁻¹`.
//!
//! In both, `σ² = Σr²/(n − p)` (residuals in N, p free parameters). The errors assume
//! independent noise of one variance; the campaign's noise is proportional to each test's force
//! amplitude, so they are approximate.
//!
//! Modules: [`velocity`] (velocity from displacement), [`data`] (rows and J), [`linear`],
//! [`ga`], [`lm`].

// Small dense linear algebra reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

pub mod data;
pub mod ga;
pub mod linear;
pub mod lm;
pub mod velocity;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use mre_model::isolator::PARAM_NAMES;
use mre_model::IsolatorParams;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::campaign::{line_col, BenchTest};
pub use data::{Objective, Prepared, VelocitySource};
pub use ga::GaSettings;
pub use linear::BoundState;
pub use lm::LmSettings;
pub use velocity::VelocityOptions;

/// A setting out of its range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("identification setting `{name}` = {value}: {why}")]
pub struct SettingError {
    /// The setting.
    pub name: &'static str,
    /// Its value.
    pub value: f64,
    /// What is required.
    pub why: &'static str,
}

/// The identification method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IdentifyMethod {
    /// Bounded linear least squares, exact (the default).
    #[default]
    Linear,
    /// The article's hybrid GA + Levenberg–Marquardt.
    Hga,
}

impl IdentifyMethod {
    /// Every method, by name.
    pub const ALL: [IdentifyMethod; 2] = [IdentifyMethod::Linear, IdentifyMethod::Hga];

    /// The name used on the command line, in Python and in `params.json`.
    pub fn name(self) -> &'static str {
        match self {
            IdentifyMethod::Linear => "linear",
            IdentifyMethod::Hga => "hga",
        }
    }
}

impl std::fmt::Display for IdentifyMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// An unknown method name.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("unknown identification method `{0}` (expected linear or hga)")]
pub struct UnknownMethod(pub String);

impl std::str::FromStr for IdentifyMethod {
    type Err = UnknownMethod;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| UnknownMethod(s.to_string()))
    }
}

/// The box of admissible parameters (SI): the GA's search space, and the constraint of the
/// linear method.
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

/// What is wrong with a bounds table. Lines and columns are 1-based.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BoundsError {
    /// Not TOML of `name = [lo, hi]` entries.
    #[error("line {line}, column {column}: {msg} (expected `name = [lo, hi]`)")]
    Toml {
        /// Line of the error (0 if unknown).
        line: usize,
        /// Column of the error (0 if unknown).
        column: usize,
        /// The parser's message (without its own position and excerpt).
        msg: String,
    },
    /// A key is not one of the eight parameters.
    #[error("line {line}: unknown parameter `{name}` (expected one of k1, k0, sigma2, sigma1, sigma0, alpha2, alpha1, alpha0)")]
    UnknownParameter {
        /// The key.
        name: String,
        /// Its line.
        line: usize,
    },
    /// `lo < hi` with both finite does not hold for an entry of a bounds table.
    #[error("line {line}: `{name}` needs finite lo < hi, got [{lo}, {hi}]")]
    RangeAt {
        /// The parameter.
        name: &'static str,
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
        /// Its line.
        line: usize,
    },
    /// `lo < hi` with both finite does not hold.
    #[error("`{name}` needs finite lo < hi, got [{lo}, {hi}]")]
    Range {
        /// The parameter.
        name: &'static str,
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
}

/// A bounds file that cannot be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BoundsFileError {
    /// The file cannot be read.
    #[error("cannot read {path}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// Its content is wrong.
    #[error("bounds file {path}")]
    Bounds {
        /// The file.
        path: PathBuf,
        /// What is wrong (with the line where there is one).
        #[source]
        source: BoundsError,
    },
}

impl Bounds {
    /// Reads bounds from TOML: `name = [lo, hi]` for any of the eight keys (SI); the others
    /// keep their defaults. Unknown keys and `lo ≥ hi` are errors.
    pub fn from_toml(text: &str) -> Result<Self, BoundsError> {
        let t: BTreeMap<toml::Spanned<String>, [f64; 2]> =
            toml::from_str(text).map_err(|source: toml::de::Error| {
                let (line, column) = source.span().map_or((0, 0), |s| line_col(text, s.start));
                BoundsError::Toml {
                    line,
                    column,
                    msg: source.message().to_string(),
                }
            })?;
        let mut b = Self::default();
        let (mut lo, mut hi) = (b.lo.to_array(), b.hi.to_array());
        for (k, [l, h]) in t {
            let Some(j) = PARAM_NAMES.iter().position(|n| *n == k.get_ref()) else {
                return Err(BoundsError::UnknownParameter {
                    line: line_col(text, k.span().start).0,
                    name: k.into_inner(),
                });
            };
            if !(l.is_finite() && h.is_finite() && l < h) {
                return Err(BoundsError::RangeAt {
                    name: PARAM_NAMES[j],
                    lo: l,
                    hi: h,
                    line: line_col(text, k.span().start).0,
                });
            }
            lo[j] = l;
            hi[j] = h;
        }
        b.lo = IsolatorParams::from_array(lo);
        b.hi = IsolatorParams::from_array(hi);
        b.validate()?;
        Ok(b)
    }

    /// Reads a bounds file (TOML, see [`from_toml`](Self::from_toml)).
    pub fn read(path: &Path) -> Result<Self, BoundsFileError> {
        let text = std::fs::read_to_string(path).map_err(|source| BoundsFileError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml(&text).map_err(|source| BoundsFileError::Bounds {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Checks `lo < hi`, all finite.
    pub fn validate(&self) -> Result<(), BoundsError> {
        let (lo, hi) = (self.lo.to_array(), self.hi.to_array());
        for k in 0..8 {
            if !(lo[k].is_finite() && hi[k].is_finite() && lo[k] < hi[k]) {
                return Err(BoundsError::Range {
                    name: PARAM_NAMES[k],
                    lo: lo[k],
                    hi: hi[k],
                });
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

/// The GA seed used when none is given (`mre-sim identify`, `mre.identify`).
pub const DEFAULT_SEED: u64 = 1;

/// Settings of an identification.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct IdentifySettings {
    /// The method (default: bounded linear least squares).
    pub method: IdentifyMethod,
    /// The GA (method `hga`).
    pub ga: GaSettings,
    /// Levenberg–Marquardt (method `hga`).
    pub lm: LmSettings,
    /// Velocity estimation where a test has none.
    pub velocity: VelocityOptions,
    /// Estimate velocity for every test, ignoring a velocity column.
    pub estimate_velocity: bool,
    /// The box: the GA's search space, the linear method's constraint.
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

/// How the hybrid GA + LM went (method `hga`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HgaReport {
    /// J of the GA's best, before LM.
    pub j_ga: f64,
    /// Largest relative difference between LM's and the linear solution's parameters,
    /// `max_k |p_k − p_lin,k| / |p_lin,k|`.
    pub lm_vs_linear_rel: f64,
    /// GA seed.
    pub seed: u64,
    /// Population.
    pub population: usize,
    /// Generations.
    pub generations: usize,
    /// GA evaluations.
    pub ga_evaluations: usize,
    /// LM iterations.
    pub lm_iterations: usize,
    /// LM stop reason.
    pub lm_status: lm::LmStatus,
    /// Parameters that ended outside the GA's box (LM is unbounded).
    pub outside_bounds: Vec<String>,
}

/// How the bounded linear least squares went (method `linear`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinearReport {
    /// Parameters held at a bound of the box (their standard error is reported as zero).
    pub at_bounds: Vec<String>,
    /// Active-set iterations (0: the unconstrained optimum lies in the box).
    pub active_set_iterations: usize,
}

/// Summary of an identification (the `report` of `params.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// The method that ran.
    pub method: IdentifyMethod,
    /// J at the result (see [`data`]).
    pub j: f64,
    /// J of the unconstrained linear least-squares solution (the exact optimum without
    /// bounds, for comparison).
    pub j_linear: f64,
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
    /// Method `linear`: the active bounds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear: Option<LinearReport>,
    /// Method `hga`: the GA and LM figures.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hga: Option<HgaReport>,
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

/// The GA's path (method `hga`).
#[derive(Debug, Clone, PartialEq)]
pub struct GaTrace {
    /// The GA's best (before LM).
    pub best: IsolatorParams<f64>,
    /// Best J per GA generation.
    pub history: Vec<f64>,
}

/// Everything an identification produces.
#[derive(Debug, Clone, PartialEq)]
pub struct Identification {
    /// Parameters, standard errors and report.
    pub result: IdentifiedParams,
    /// The unconstrained linear least-squares solution.
    pub linear_check: IsolatorParams<f64>,
    /// Covariance of the parameters (SI), array order.
    pub covariance: DMatrix<f64>,
    /// Method `hga`: the GA's path.
    pub ga: Option<GaTrace>,
}

/// Why identification failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IdentifyError {
    /// Preparing the data failed.
    #[error(transparent)]
    Data(#[from] data::PrepareError),
    /// The bounds are wrong.
    #[error("bounds")]
    Bounds(#[source] BoundsError),
    /// The GA cannot run.
    #[error("GA")]
    Ga(#[source] ga::GaError),
    /// LM cannot run.
    #[error("Levenberg–Marquardt")]
    Lm(#[source] lm::LmError),
    /// The optimum is not determined by the data.
    #[error("the data do not determine all eight parameters ({stage}): {detail}")]
    Singular {
        /// Where it showed.
        stage: &'static str,
        /// Which parameter, where known.
        detail: String,
    },
    /// The box-constrained solve failed.
    #[error("bounded least squares")]
    BoxQp(#[source] linear::BoxQpError),
    /// The data cannot come from a bench test of an isolator (refused before fitting).
    #[error("the data cannot come from an isolator bench test: {detail}")]
    Implausible {
        /// What is wrong, naming the column and the test.
        detail: String,
    },
    /// The fitted model explains too little of the measured force to be used.
    #[error(
        "the fit is not usable: RMS force error {rms_error_n:.4e} N is {:.0} % of the RMS force \
         {rms_force_n:.4e} N (at most {:.0} % allowed); are the columns swapped, or the data \
         not from this isolator model?",
        100.0 * rms_error_n / rms_force_n.max(f64::MIN_POSITIVE),
        100.0 * MAX_RELATIVE_RMS_ERROR
    )]
    PoorFit {
        /// RMS force error of the fit (N).
        rms_error_n: f64,
        /// RMS of the measured force (N).
        rms_force_n: f64,
    },
}

/// Largest RMS force error of a usable fit, as a fraction of the RMS measured force (a
/// campaign with 1–2 % noise fits to a few per cent).
pub const MAX_RELATIVE_RMS_ERROR: f64 = 0.3;
/// Largest plausible bench-test deflection (m): the isolator's stop is centimetres away.
pub const MAX_PLAUSIBLE_DEFLECTION_M: f64 = 0.5;

/// Refuses data that no bench test of the isolator produces: a force that never changes, or
/// deflections of metres (force and deflection columns swapped, or mm written as m).
pub fn check_plausible(tests: &[BenchTest]) -> Result<(), IdentifyError> {
    let implausible = |detail: String| Err(IdentifyError::Implausible { detail });
    for t in tests {
        let peak = t.displacement_m.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if peak > MAX_PLAUSIBLE_DEFLECTION_M {
            return implausible(format!(
                "test `{}`: displacement_m reaches {peak:.4e} m, beyond any isolator stroke \
                 ({MAX_PLAUSIBLE_DEFLECTION_M} m); are the force and displacement columns swapped, \
                 or is it in mm?",
                t.id
            ));
        }
    }
    let (lo, hi) = tests
        .iter()
        .flat_map(|t| t.force_n.iter())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &f| {
            (l.min(f), h.max(f))
        });
    if lo.is_finite() && hi - lo <= 1e-9 * hi.abs().max(lo.abs()).max(1.0) {
        return implausible(format!(
            "force_n is constant ({lo} N) in every test: nothing to identify"
        ));
    }
    Ok(())
}

impl From<linear::LinearError> for IdentifyError {
    fn from(e: linear::LinearError) -> Self {
        match e {
            linear::LinearError::RankDeficient { column } => IdentifyError::Singular {
                stage: "linear least squares",
                detail: format!(
                    "regressor of `{}` is zero or dependent on the others",
                    PARAM_NAMES[column]
                ),
            },
            linear::LinearError::BoxQp(e) => IdentifyError::BoxQp(e),
        }
    }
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

/// The linear least-squares solution `argmin ‖F − Φp‖` by QR of the column-scaled Φ
/// (no bounds).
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

/// Per-test and overall force errors of `params` on `data`: (tests, RMS, peak abs, peak rel).
fn force_errors(data: &Prepared, params: &IsolatorParams<f64>) -> (Vec<TestError>, f64, f64, f64) {
    let n = data.len();
    let mut tests_err = Vec::with_capacity(data.tests.len());
    let (mut peak_abs, mut peak_rel, mut sq) = (0.0_f64, 0.0_f64, 0.0);
    for t in &data.tests {
        let (mut pk_f, mut pk_e, mut s2) = (0.0_f64, 0.0_f64, 0.0);
        for k in t.start..t.end {
            let e = data.f[k] - data.model(params, k);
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
    (tests_err, (sq / n.max(1) as f64).sqrt(), peak_abs, peak_rel)
}

/// Sum of squared force residuals, N².
fn ssr(data: &Prepared, params: &IsolatorParams<f64>) -> f64 {
    (0..data.len())
        .map(|k| (data.f[k] - data.model(params, k)).powi(2))
        .sum()
}

/// Identifies the parameters from `tests` with the method of `s` (`seed`: the GA's).
pub fn identify(
    tests: &[BenchTest],
    s: &IdentifySettings,
    seed: u64,
) -> Result<Identification, IdentifyError> {
    s.bounds.validate().map_err(IdentifyError::Bounds)?;
    check_plausible(tests)?;
    let data = Prepared::new(tests, &s.velocity, s.estimate_velocity)?;
    let id = match s.method {
        IdentifyMethod::Linear => identify_linear(&data, s),
        IdentifyMethod::Hga => identify_hga(&data, s, seed),
    }?;
    let (sum, n) = tests
        .iter()
        .flat_map(|t| t.force_n.iter())
        .fold((0.0, 0usize), |(s, n), f| (s + f * f, n + 1));
    let rms_force_n = (sum / n.max(1) as f64).sqrt();
    let rms_error_n = id.result.report.rms_error_n;
    if rms_error_n.is_nan() || rms_error_n > MAX_RELATIVE_RMS_ERROR * rms_force_n {
        return Err(IdentifyError::PoorFit {
            rms_error_n,
            rms_force_n,
        });
    }
    Ok(id)
}

/// Bounded linear least squares ([`linear`]).
fn identify_linear(data: &Prepared, s: &IdentifySettings) -> Result<Identification, IdentifyError> {
    let (lo, hi) = (s.bounds.lo.to_array(), s.bounds.hi.to_array());
    let fit = linear::fit(data, &lo, &hi)?;
    let params = IsolatorParams::from_array(fit.p);
    let unconstrained = IsolatorParams::from_array(fit.unconstrained);
    let n = data.len();
    let sigma2 = ssr(data, &params) / (n.saturating_sub(fit.free).max(1)) as f64;
    let cov = fit.inv_normal * sigma2;
    let mut se = [0.0; 8];
    for k in 0..8 {
        se[k] = cov[(k, k)].max(0.0).sqrt();
    }
    let (tests_err, rms, peak_abs, peak_rel) = force_errors(data, &params);
    let at_bounds = (0..8)
        .filter(|&k| fit.state[k] != BoundState::Free)
        .map(|k| PARAM_NAMES[k].to_string())
        .collect();
    let report = Report {
        method: IdentifyMethod::Linear,
        j: data.j_direct(&params),
        j_linear: data.j_direct(&unconstrained),
        rms_error_n: rms,
        peak_abs_error_n: peak_abs,
        peak_rel_error: peak_rel,
        sigma_n: sigma2.sqrt(),
        samples: n,
        linear: Some(LinearReport {
            at_bounds,
            active_set_iterations: fit.iterations,
        }),
        hga: None,
        tests: tests_err,
    };
    Ok(Identification {
        result: IdentifiedParams {
            params,
            std_error: IsolatorParams::from_array(se),
            report,
        },
        linear_check: unconstrained,
        covariance: cov,
        ga: None,
    })
}

/// The article's hybrid GA + LM.
fn identify_hga(
    data: &Prepared,
    s: &IdentifySettings,
    seed: u64,
) -> Result<Identification, IdentifyError> {
    let widths = s.bounds.widths();
    let objective = Objective::new(data, widths);
    let (lo, hi) = (s.bounds.lo.to_array(), s.bounds.hi.to_array());
    let ga = ga::minimize(|p| objective.j(p), &lo, &hi, &s.ga, seed).map_err(IdentifyError::Ga)?;
    let ga_best = IsolatorParams::from_array(ga.best);
    let j_ga = data.j_direct(&ga_best);

    let norm = data.f.iter().map(|f| f * f).sum::<f64>().sqrt();
    let res = ForceResiduals { data, norm };
    let fit = lm::minimize(&res, ga.best, widths, &s.lm).map_err(IdentifyError::Lm)?;
    let params = IsolatorParams::from_array(fit.p);
    let j = data.j_direct(&params);

    // Covariance: σ²·(JᵀJ)⁻¹ with J = ∂F/∂p in N per unit (LM's JᵀJ is of r = residual/norm).
    let n = data.len();
    let sigma2 = ssr(data, &params) / (n.saturating_sub(8).max(1)) as f64;
    let mut a = fit.jtj.clone() * (norm * norm);
    // Invert in scaled form for conditioning.
    for r in 0..8 {
        for c in 0..8 {
            a[(r, c)] *= widths[r] * widths[c];
        }
    }
    let inv =
        a.clone()
            .cholesky()
            .map(|ch| ch.inverse())
            .ok_or_else(|| IdentifyError::Singular {
                stage: "singular Jacobian",
                detail: format!("JᵀJ (scaled) = {a:.3e}"),
            })?;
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

    let linear = linear_least_squares(data, &widths).ok_or(IdentifyError::Singular {
        stage: "linear least squares",
        detail: "the triangular factor is singular".into(),
    })?;
    let j_linear = data.j_direct(&linear);
    let pa = params.to_array();
    let la = linear.to_array();
    let lm_vs_linear = (0..8)
        .map(|k| (pa[k] - la[k]).abs() / la[k].abs().max(f64::MIN_POSITIVE))
        .fold(0.0, f64::max);

    let (tests_err, rms, peak_abs, peak_rel) = force_errors(data, &params);
    let outside_bounds = (0..8)
        .filter(|&k| pa[k] < lo[k] || pa[k] > hi[k])
        .map(|k| PARAM_NAMES[k].to_string())
        .collect();
    let report = Report {
        method: IdentifyMethod::Hga,
        j,
        j_linear,
        rms_error_n: rms,
        peak_abs_error_n: peak_abs,
        peak_rel_error: peak_rel,
        sigma_n: sigma2.sqrt(),
        samples: n,
        linear: None,
        hga: Some(HgaReport {
            j_ga,
            lm_vs_linear_rel: lm_vs_linear,
            seed,
            population: s.ga.population,
            generations: s.ga.generations,
            ga_evaluations: ga.evaluations,
            lm_iterations: fit.iterations,
            lm_status: fit.status,
            outside_bounds,
        }),
        tests: tests_err,
    };
    Ok(Identification {
        result: IdentifiedParams {
            params,
            std_error: IsolatorParams::from_array(se),
            report,
        },
        linear_check: linear,
        covariance: cov,
        ga: Some(GaTrace {
            best: ga_best,
            history: ga.history,
        }),
    })
}
