//! Levenberg–Marquardt on a residual vector: the local stage of the hybrid identification.
//!
//! Minimises `½‖r(p)‖²` with steps `(JᵀJ + μ·diag(JᵀJ))·δ = −Jᵀr` (Marquardt's scaling, so
//! the step does not depend on the parameters' units); μ starts at `mu0` and is divided by
//! `mu_down` after a successful step, multiplied by `mu_up` after a failed one. The
//! Jacobian is numeric (central differences of step `1e-6·scale_j`), so any model works.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// A residual vector `r(p)` of fixed length.
pub trait Residuals<const N: usize> {
    /// Number of residuals.
    fn len(&self) -> usize;
    /// Whether there are none.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Writes `r(p)` into `out` (length [`len`](Self::len)).
    fn eval(&self, p: &[f64; N], out: &mut [f64]);
}

/// LM settings; all have defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LmSettings {
    /// Largest number of iterations (100).
    pub max_iterations: usize,
    /// Initial damping (1e-3, as MATLAB's trainlm).
    pub mu0: f64,
    /// Damping factor after a failed step (10).
    pub mu_up: f64,
    /// Damping divisor after a successful step (10).
    pub mu_down: f64,
    /// Stop when every step component is below this fraction of its scale (1e-10).
    pub step_tol: f64,
    /// Stop when a successful step lowers the cost by less than this fraction (1e-14).
    pub cost_tol: f64,
}

impl Default for LmSettings {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            mu0: 1e-3,
            mu_up: 10.0,
            mu_down: 10.0,
            step_tol: 1e-10,
            cost_tol: 1e-14,
        }
    }
}

/// Why LM stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum LmStatus {
    /// The step became negligible.
    SmallStep,
    /// The cost stopped decreasing.
    SmallDecrease,
    /// The damping grew without finding a better point (at a minimum to rounding).
    Stalled,
    /// The iteration limit was reached.
    MaxIterations,
}

/// Outcome of LM.
#[derive(Debug, Clone, PartialEq)]
pub struct LmResult<const N: usize> {
    /// The minimiser.
    pub p: [f64; N],
    /// `½‖r‖²` there.
    pub cost: f64,
    /// `½‖r‖²` at the start.
    pub initial_cost: f64,
    /// Iterations (Jacobian evaluations).
    pub iterations: usize,
    /// Why it stopped.
    pub status: LmStatus,
    /// `JᵀJ` at the minimiser, in the parameters' own units.
    pub jtj: DMatrix<f64>,
}

/// Why LM cannot run.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LmError {
    /// A parameter scale is not positive and finite.
    #[error("LM scale {index} = {value}: must be positive and finite")]
    Scale {
        /// Parameter index.
        index: usize,
        /// The scale.
        value: f64,
    },
    /// The residual vector is empty.
    #[error("LM: no residuals")]
    NoResiduals,
    /// The cost at the starting point is not finite.
    #[error("LM: the cost at the starting point is not finite")]
    NonFiniteStart,
}

fn cost(r: &[f64]) -> f64 {
    0.5 * r.iter().map(|x| x * x).sum::<f64>()
}

/// Numeric Jacobian (central differences), returned scaled: column j is `∂r/∂p_j · scale_j`.
fn jacobian<const N: usize>(
    res: &impl Residuals<N>,
    p: &[f64; N],
    scale: &[f64; N],
) -> DMatrix<f64> {
    let n = res.len();
    let mut j = DMatrix::zeros(n, N);
    let (mut rp, mut rm) = (vec![0.0; n], vec![0.0; n]);
    for c in 0..N {
        let h = 1e-6 * scale[c];
        let (mut pp, mut pm) = (*p, *p);
        pp[c] += h;
        pm[c] -= h;
        res.eval(&pp, &mut rp);
        res.eval(&pm, &mut rm);
        for k in 0..n {
            j[(k, c)] = (rp[k] - rm[k]) / (2.0 * h) * scale[c];
        }
    }
    j
}

/// Minimises `½‖r(p)‖²` from `p0`; `scale` are positive typical magnitudes of the parameters.
pub fn minimize<const N: usize>(
    res: &impl Residuals<N>,
    p0: [f64; N],
    scale: [f64; N],
    s: &LmSettings,
) -> Result<LmResult<N>, LmError> {
    if let Some(k) = scale.iter().position(|&x| !(x.is_finite() && x > 0.0)) {
        return Err(LmError::Scale {
            index: k,
            value: scale[k],
        });
    }
    if res.is_empty() {
        return Err(LmError::NoResiduals);
    }
    let n = res.len();
    let mut p = p0;
    let mut r = vec![0.0; n];
    res.eval(&p, &mut r);
    let mut c = cost(&r);
    if !c.is_finite() {
        return Err(LmError::NonFiniteStart);
    }
    let initial_cost = c;
    let mut mu = s.mu0;
    let mut status = LmStatus::MaxIterations;
    let mut iterations = 0;
    let mut trial = vec![0.0; n];
    'outer: while iterations < s.max_iterations {
        iterations += 1;
        let j = jacobian(res, &p, &scale);
        let a = j.transpose() * &j;
        let g = j.transpose() * DVector::from_column_slice(&r);
        loop {
            let mut m = a.clone();
            for d in 0..N {
                m[(d, d)] += mu * a[(d, d)].max(1e-300);
            }
            let Some(delta) = m.cholesky().map(|ch| ch.solve(&(-&g))) else {
                mu *= s.mu_up;
                if mu > 1e20 {
                    status = LmStatus::Stalled;
                    break 'outer;
                }
                continue;
            };
            let mut q = p;
            for k in 0..N {
                q[k] += delta[k] * scale[k];
            }
            res.eval(&q, &mut trial);
            let ct = cost(&trial);
            if ct.is_finite() && ct < c {
                let decrease = (c - ct) / c.max(f64::MIN_POSITIVE);
                p = q;
                std::mem::swap(&mut r, &mut trial);
                c = ct;
                mu /= s.mu_down;
                if delta.iter().all(|d| d.abs() < s.step_tol) {
                    status = LmStatus::SmallStep;
                    break 'outer;
                }
                if decrease < s.cost_tol {
                    status = LmStatus::SmallDecrease;
                    break 'outer;
                }
                break;
            }
            if delta.iter().all(|d| d.abs() < s.step_tol) {
                status = LmStatus::SmallStep;
                break 'outer;
            }
            mu *= s.mu_up;
            if mu > 1e20 {
                status = LmStatus::Stalled;
                break 'outer;
            }
        }
    }
    // JᵀJ in the parameters' own units: J_own = J_scaled · diag(1/scale).
    let j = jacobian(res, &p, &scale);
    let mut jtj = j.transpose() * &j;
    for a in 0..N {
        for b in 0..N {
            jtj[(a, b)] /= scale[a] * scale[b];
        }
    }
    Ok(LmResult {
        p,
        cost: c,
        initial_cost,
        iterations,
        status,
        jtj,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rosenbrock as residuals: r = (10(y − x²), 1 − x).
    struct Rosen;
    impl Residuals<2> for Rosen {
        fn len(&self) -> usize {
            2
        }
        fn eval(&self, p: &[f64; 2], out: &mut [f64]) {
            out[0] = 10.0 * (p[1] - p[0] * p[0]);
            out[1] = 1.0 - p[0];
        }
    }

    #[test]
    fn solves_rosenbrock() {
        let r = minimize(&Rosen, [-1.2, 1.0], [1.0, 1.0], &LmSettings::default()).unwrap();
        assert!(
            (r.p[0] - 1.0).abs() < 1e-8 && (r.p[1] - 1.0).abs() < 1e-8,
            "{:?}",
            r.p
        );
        assert!(r.cost < 1e-16);
    }

    /// Exponential fit y = a·e^{b t}: nonlinear, known optimum for exact data.
    struct Expo(Vec<(f64, f64)>);
    impl Residuals<2> for Expo {
        fn len(&self) -> usize {
            self.0.len()
        }
        fn eval(&self, p: &[f64; 2], out: &mut [f64]) {
            for (o, &(t, y)) in out.iter_mut().zip(&self.0) {
                *o = y - p[0] * (p[1] * t).exp();
            }
        }
    }

    #[test]
    fn fits_an_exponential_with_badly_scaled_parameters() {
        let data: Vec<_> = (0..30)
            .map(|k| {
                let t = k as f64 * 0.1;
                (t, 3.0e6 * (-1.5e-0 * t).exp())
            })
            .collect();
        let r = minimize(
            &Expo(data),
            [1.0e6, -0.5],
            [1e6, 1.0],
            &LmSettings::default(),
        )
        .unwrap();
        assert!((r.p[0] / 3.0e6 - 1.0).abs() < 1e-9, "{:?}", r.p);
        assert!((r.p[1] + 1.5).abs() < 1e-9, "{:?}", r.p);
    }
}
