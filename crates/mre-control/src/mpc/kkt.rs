//! An independent check of optimality for `min ½uᵀHu + gᵀu s.t. lb ≤ Au ≤ ub` (KKT conditions),
//! written apart from both solvers so that tests (and others) can judge any solution.
//!
//! Convention: `H u + g + Aᵀ y = 0`, `y_i ≥ 0` where row i is at its upper bound, `y_i ≤ 0`
//! where at its lower bound. Dense row-major slices, `f64`, no allocation.

/// How far a primal–dual pair is from satisfying the KKT conditions (absolute values).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct KktReport {
    /// `‖H u + g + Aᵀ y‖_∞`.
    pub stationarity: f64,
    /// `max_i max(lb_i − (Au)_i, (Au)_i − ub_i, 0)`.
    pub primal: f64,
    /// Dual feasibility: the largest multiplier that points at a bound its row does not touch
    /// (`y_i > 0` with `(Au)_i < ub_i − active_tol`, or `y_i < 0` with `(Au)_i > lb_i + active_tol`).
    pub dual: f64,
    /// `max_i max(y_i⁺ · (ub_i − (Au)_i), y_i⁻ · ((Au)_i − lb_i))`.
    pub complementarity: f64,
    /// A scale for the residuals: `max(‖g‖_∞, ‖H u‖_∞, ‖Aᵀ y‖_∞, 1e-300)`.
    pub scale: f64,
}

impl KktReport {
    /// Whether every condition holds: stationarity and dual feasibility to `rel·scale + abs`,
    /// primal feasibility to `feas` (units of `Au`), complementarity to `comp` (objective
    /// units: multiplier × distance).
    pub fn holds(&self, rel: f64, abs: f64, feas: f64, comp: f64) -> bool {
        self.stationarity <= rel * self.scale + abs
            && self.dual <= rel * self.scale + abs
            && self.primal <= feas
            && self.complementarity <= comp
    }
}

/// Checks a primal–dual pair. `h` is `n × n`, `a` is `m × n` (both row-major), `lb`, `ub`, `y`
/// have `m` entries; a row counts as touching a bound within `active_tol` (units of `Au`).
/// Returns `None` if the sizes do not fit.
#[allow(clippy::too_many_arguments)]
pub fn check(
    h: &[f64],
    g: &[f64],
    a: &[f64],
    lb: &[f64],
    ub: &[f64],
    u: &[f64],
    y: &[f64],
    active_tol: f64,
) -> Option<KktReport> {
    let n = g.len();
    let m = lb.len();
    if h.len() != n * n || a.len() != m * n || ub.len() != m || u.len() != n || y.len() != m {
        return None;
    }
    let mut r = KktReport {
        scale: 1e-300,
        ..KktReport::default()
    };
    for k in 0..n {
        let hu: f64 = (0..n).map(|j| h[k * n + j] * u[j]).sum();
        let aty: f64 = (0..m).map(|i| a[i * n + k] * y[i]).sum();
        r.stationarity = r.stationarity.max((hu + g[k] + aty).abs());
        r.scale = r.scale.max(g[k].abs()).max(hu.abs()).max(aty.abs());
    }
    for i in 0..m {
        let au: f64 = (0..n).map(|j| a[i * n + j] * u[j]).sum();
        r.primal = r.primal.max(lb[i] - au).max(au - ub[i]);
        let (yp, ym) = (y[i].max(0.0), (-y[i]).max(0.0));
        // A positive multiplier pushes toward the upper bound: wrong unless u sits there.
        r.complementarity = r
            .complementarity
            .max(yp * (ub[i] - au).max(0.0))
            .max(ym * (au - lb[i]).max(0.0));
        if yp > 0.0 && ub[i] - au > active_tol {
            r.dual = r.dual.max(yp);
        }
        if ym > 0.0 && au - lb[i] > active_tol {
            r.dual = r.dual.max(ym);
        }
    }
    Some(r)
}
