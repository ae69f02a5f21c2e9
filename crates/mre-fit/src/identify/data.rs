//! Test data prepared for identification: one row per sample (x, v, I, F), velocity measured
//! or estimated, and the evaluation function J.
//!
//! J is the normalised squared prediction error over all tests together,
//! `J(p) = Σ_tests Σ_t (F_meas − F_model(p))² / Σ_tests Σ_t F_meas²`: every sample counts
//! alike, so a test weighs by its length and force level (large-force tests dominate, as a
//! bench's measurements would). J = 0 is a perfect fit; noise of relative level ε on the
//! force gives J ≈ ε²·(peak²/mean square) ≈ 2ε² for sines.

use mre_model::IsolatorParams;

use super::velocity::{estimate_velocity, VelocityError, VelocityOptions};
use crate::campaign::BenchTest;

/// Where a test's velocity came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VelocitySource {
    /// The file's `velocity_mps` column.
    Measured,
    /// Local-polynomial derivative of the displacement with this half-window (samples).
    Estimated {
        /// Half-window, samples.
        half_window: usize,
    },
}

/// One test's rows in a [`Prepared`] set.
#[derive(Debug, Clone, PartialEq)]
pub struct PreparedTest {
    /// Test identifier.
    pub id: String,
    /// First row.
    pub start: usize,
    /// One past the last row.
    pub end: usize,
    /// Velocity source.
    pub velocity: VelocitySource,
}

/// All tests as flat columns.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Prepared {
    /// Deflection, m.
    pub x: Vec<f64>,
    /// Velocity, m/s.
    pub v: Vec<f64>,
    /// Current, A.
    pub i: Vec<f64>,
    /// Measured force, N.
    pub f: Vec<f64>,
    /// The tests.
    pub tests: Vec<PreparedTest>,
}

/// Why data cannot be prepared.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PrepareError {
    /// Velocity estimation failed for a test.
    #[error("test `{test}`: velocity estimation")]
    Velocity {
        /// Test identifier.
        test: String,
        /// Cause.
        #[source]
        source: VelocityError,
    },
    /// A test's column differs in length from its `time_s` column.
    #[error("test `{test}`: column {column} has {len} samples, time_s {expected}")]
    ColumnLength {
        /// Test identifier.
        test: String,
        /// The column.
        column: &'static str,
        /// Its length.
        len: usize,
        /// The length of `time_s`.
        expected: usize,
    },
    /// A test's column holds a non-finite value.
    #[error("test `{test}`: {column} sample {sample} is not finite")]
    NotFinite {
        /// Test identifier.
        test: String,
        /// The column.
        column: &'static str,
        /// Sample index (0-based, within the test).
        sample: usize,
    },
    /// No rows, or all forces zero.
    #[error("no usable data: {0}")]
    NoData(&'static str),
}

/// Equal column lengths and finite values.
fn check_test(t: &BenchTest) -> Result<(), PrepareError> {
    let n = t.time_s.len();
    let mut cols: Vec<(&'static str, &[f64])> = vec![
        ("time_s", &t.time_s),
        ("displacement_m", &t.displacement_m),
        ("current_a", &t.current_a),
        ("force_n", &t.force_n),
    ];
    if let Some(v) = &t.velocity_mps {
        cols.push(("velocity_mps", v));
    }
    for (column, c) in cols {
        if c.len() != n {
            return Err(PrepareError::ColumnLength {
                test: t.id.clone(),
                column,
                len: c.len(),
                expected: n,
            });
        }
        if let Some(sample) = c.iter().position(|x| !x.is_finite()) {
            return Err(PrepareError::NotFinite {
                test: t.id.clone(),
                column,
                sample,
            });
        }
    }
    Ok(())
}

impl Prepared {
    /// Flattens tests, estimating velocity where a test has none (or everywhere, when
    /// `force_estimate` is set).
    pub fn new(
        tests: &[BenchTest],
        opts: &VelocityOptions,
        force_estimate: bool,
    ) -> Result<Self, PrepareError> {
        let mut p = Prepared::default();
        for t in tests {
            check_test(t)?;
            let start = p.x.len();
            let (v, src) = match (&t.velocity_mps, force_estimate) {
                (Some(v), false) => (v.clone(), VelocitySource::Measured),
                _ => {
                    let (v, m) = estimate_velocity(&t.time_s, &t.displacement_m, opts).map_err(
                        |source| PrepareError::Velocity {
                            test: t.id.clone(),
                            source,
                        },
                    )?;
                    (v, VelocitySource::Estimated { half_window: m })
                }
            };
            p.x.extend_from_slice(&t.displacement_m);
            p.v.extend_from_slice(&v);
            p.i.extend_from_slice(&t.current_a);
            p.f.extend_from_slice(&t.force_n);
            p.tests.push(PreparedTest {
                id: t.id.clone(),
                start,
                end: p.x.len(),
                velocity: src,
            });
        }
        if p.x.len() < 9 {
            return Err(PrepareError::NoData(
                "fewer than 9 samples for 8 parameters",
            ));
        }
        if p.f.iter().all(|&f| f == 0.0) {
            return Err(PrepareError::NoData("every force is zero"));
        }
        Ok(p)
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Model force at row `k`, N.
    #[inline]
    pub fn model(&self, p: &IsolatorParams<f64>, k: usize) -> f64 {
        p.force(self.x[k], self.v[k], self.i[k])
    }

    /// J by direct summation over the rows.
    pub fn j_direct(&self, p: &IsolatorParams<f64>) -> f64 {
        let (mut num, mut den) = (0.0, 0.0);
        for k in 0..self.len() {
            num += (self.f[k] - self.model(p, k)).powi(2);
            den += self.f[k] * self.f[k];
        }
        num / den
    }

    /// The regressors of row `k`: the force of each unit parameter vector, so that
    /// `F(p) = Σ_j p_j·φ_j` (the force law is linear in the eight parameters).
    pub fn regressors(&self, k: usize) -> [f64; 8] {
        let mut phi = [0.0; 8];
        for (j, out) in phi.iter_mut().enumerate() {
            let mut e = [0.0; 8];
            e[j] = 1.0;
            *out = IsolatorParams::from_array(e).force(self.x[k], self.v[k], self.i[k]);
        }
        phi
    }
}

/// J in closed form from the normal-equation sums, for the many evaluations of the GA:
/// `J(p) = (pᵀGp − 2bᵀp + c)/c` with `G = ΦᵀΦ`, `b = ΦᵀF`, `c = FᵀF` (scaled by the
/// parameter scales for conditioning). Equal to [`Prepared::j_direct`] up to rounding.
#[derive(Debug, Clone, PartialEq)]
pub struct Objective {
    scale: [f64; 8],
    g: [[f64; 8]; 8],
    b: [f64; 8],
    c: f64,
}

impl Objective {
    /// Accumulates the sums; `scale` are typical parameter magnitudes (any positive values).
    pub fn new(data: &Prepared, scale: [f64; 8]) -> Self {
        let mut g = [[0.0; 8]; 8];
        let mut b = [0.0; 8];
        let mut c = 0.0;
        for k in 0..data.len() {
            let mut phi = data.regressors(k);
            for (p, s) in phi.iter_mut().zip(scale) {
                *p *= s;
            }
            for r in 0..8 {
                for q in r..8 {
                    g[r][q] += phi[r] * phi[q];
                }
                b[r] += phi[r] * data.f[k];
            }
            c += data.f[k] * data.f[k];
        }
        for r in 0..8 {
            for q in 0..r {
                g[r][q] = g[q][r];
            }
        }
        Self { scale, g, b, c }
    }

    /// J at parameters `p` (array order of [`IsolatorParams::to_array`]).
    pub fn j(&self, p: &[f64; 8]) -> f64 {
        let mut u = [0.0; 8];
        for k in 0..8 {
            u[k] = p[k] / self.scale[k];
        }
        let mut quad = 0.0;
        let mut lin = 0.0;
        for r in 0..8 {
            let gu: f64 = (0..8).map(|q| self.g[r][q] * u[q]).sum();
            quad += u[r] * gu;
            lin += self.b[r] * u[r];
        }
        ((quad - 2.0 * lin + self.c) / self.c).max(0.0)
    }
}
