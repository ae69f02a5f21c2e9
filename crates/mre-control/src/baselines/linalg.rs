//! Fixed-size solvers run once at construction (no heap, `no_std`): the discrete algebraic
//! Riccati equation by the structure-preserving doubling algorithm, the continuous Lyapunov
//! equation by Smith's doubling, and an upper bound of the spectral radius by repeated squaring.

use mre_model::{c, real::to_f64, Real};
use nalgebra::{SMatrix, SVector};

use super::error::BaselineError;

pub use mre_model::discretize::norm1;

fn all_finite<T: Real, const R: usize, const C: usize>(a: &SMatrix<T, R, C>) -> bool {
    a.iter().all(|v| v.is_finite())
}

fn symmetrize<T: Real, const S: usize>(a: &SMatrix<T, S, S>) -> SMatrix<T, S, S> {
    (a + a.transpose()) * c::<T>(0.5)
}

/// Upper bound of the spectral radius `ρ(M) ≤ ‖M^m‖₁^{1/m}`, `m = 2^squarings`, by repeated
/// squaring with renormalisation (the factor removed is kept as a logarithm, so nothing
/// overflows). The bound tends to `ρ(M)` as `m` grows (Gelfand's formula); with 30 squarings
/// a Jordan factor `m^j` inflates it by at most `exp(j·ln m / m) − 1 ≈ 1e-8·j`.
pub fn spectral_radius_bound<T: Real, const S: usize>(m: &SMatrix<T, S, S>, squarings: u32) -> T {
    if !all_finite(m) {
        return T::max_value().unwrap_or(T::one() / T::default_epsilon());
    }
    let n0 = norm1(m);
    if n0 == T::zero() {
        return T::zero();
    }
    let mut a = m / n0;
    // ln ‖M^{2^k}‖ = ln_scale + ln ‖a‖ with a = M^{2^k} / exp(ln_scale).
    let mut ln_scale = n0.ln();
    let mut power = T::one();
    for _ in 0..squarings {
        a = a * a;
        power *= c::<T>(2.0);
        ln_scale *= c::<T>(2.0);
        let s = norm1(&a);
        if s == T::zero() {
            return T::zero();
        }
        a /= s;
        ln_scale += s.ln();
    }
    (ln_scale / power).exp()
}

/// Determinant by Gaussian elimination with partial pivoting (nalgebra's needs a
/// type-level dimension bound that a generic const size does not give).
pub fn determinant<T: Real, const S: usize>(a: &SMatrix<T, S, S>) -> T {
    let mut m = *a;
    let mut det = T::one();
    for col in 0..S {
        let mut piv = col;
        for r in (col + 1)..S {
            if m[(r, col)].abs() > m[(piv, col)].abs() {
                piv = r;
            }
        }
        if m[(piv, col)] == T::zero() {
            return T::zero();
        }
        if piv != col {
            m.swap_rows(piv, col);
            det = -det;
        }
        let d = m[(col, col)];
        det *= d;
        for r in (col + 1)..S {
            let f = m[(r, col)] / d;
            for k in col..S {
                let v = m[(col, k)];
                m[(r, k)] -= f * v;
            }
        }
    }
    det
}

/// Options of the doubling solvers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DoublingOptions<T> {
    /// Largest number of doublings (each doubles the horizon summed).
    pub max_doublings: u32,
    /// Stop when the relative change of the solution falls below this.
    pub tolerance: T,
    /// Accept the solution when its relative residual is at most this.
    pub residual_tolerance: T,
}

impl<T: Real> Default for DoublingOptions<T> {
    /// 64 doublings, stop at 100·ε relative change, accept at √ε relative residual
    /// (1.5e-8 for f64, 3.5e-4 for f32).
    fn default() -> Self {
        Self {
            max_doublings: 64,
            tolerance: T::default_epsilon() * c(100.0),
            residual_tolerance: T::default_epsilon().sqrt(),
        }
    }
}

/// A solved single-input discrete LQR problem.
#[derive(Debug, Clone, PartialEq)]
pub struct DareSolution<T, const S: usize> {
    /// Stabilising solution `P` of the Riccati equation.
    pub p: SMatrix<T, S, S>,
    /// Gain row: the optimal input is `u = −k·z`.
    pub k: SVector<T, S>,
    /// Doublings taken.
    pub doublings: u32,
    /// Relative residual `‖Res(P)‖₁ / ‖P‖₁`.
    pub residual: T,
    /// Upper bound of the spectral radius of the closed loop `A − b kᵀ`.
    pub spectral_radius: T,
}

/// Residual of the DARE with cross term,
/// `AᵀPA − (AᵀPb + n)(bᵀPA + nᵀ)/(r + bᵀPb) + Q − P`.
pub fn dare_residual<T: Real, const S: usize>(
    a: &SMatrix<T, S, S>,
    b: &SVector<T, S>,
    q: &SMatrix<T, S, S>,
    n: &SVector<T, S>,
    r: T,
    p: &SMatrix<T, S, S>,
) -> SMatrix<T, S, S> {
    let g = a.transpose() * p * b + n;
    let den = r + (b.transpose() * p * b)[(0, 0)];
    a.transpose() * p * a - g * g.transpose() / den + q - p
}

/// Solves the discrete algebraic Riccati equation of
/// `min Σ zᵀQz + 2zᵀn·u + r·u²` subject to `z⁺ = A z + b u` (one input).
///
/// The cross term is removed first (`Ā = A − b nᵀ/r`, `Q̄ = Q − n nᵀ/r`), then the
/// structure-preserving doubling algorithm (Chu, Fan and Lin 2005) iterates
/// `W = I + G H`, `A ← A W⁻¹ A`, `G ← G + A W⁻¹ G Aᵀ`, `H ← H + Aᵀ H W⁻¹ A` from
/// `(Ā, b bᵀ/r, Q̄)`; `H` converges quadratically to `P`. The result is checked: finite,
/// relative residual within tolerance, closed loop with spectral radius below one.
pub fn solve_dare<T: Real, const S: usize>(
    a: &SMatrix<T, S, S>,
    b: &SVector<T, S>,
    q: &SMatrix<T, S, S>,
    n: &SVector<T, S>,
    r: T,
    opts: &DoublingOptions<T>,
) -> Result<DareSolution<T, S>, BaselineError> {
    const WHAT: &str = "discrete algebraic Riccati equation";
    if !(all_finite(a) && all_finite(b) && all_finite(q) && all_finite(n) && r.is_finite()) {
        return Err(BaselineError::Singular {
            what: "LQR design data (not finite)",
        });
    }
    if r <= T::zero() {
        return Err(BaselineError::setting(
            "lqr",
            "input weight r",
            "must be > 0",
            r,
        ));
    }
    let id = SMatrix::<T, S, S>::identity();
    let mut ak = a - b * n.transpose() / r;
    let mut g = b * b.transpose() / r;
    let mut h = symmetrize(&(q - n * n.transpose() / r));
    let mut doublings = 0u32;
    let mut converged = false;
    while doublings < opts.max_doublings {
        let w = id + g * h;
        let wi = w.try_inverse().ok_or(BaselineError::Singular {
            what: "doubling matrix I + G·H",
        })?;
        let a_wi = ak * wi;
        let h_next = symmetrize(&(h + ak.transpose() * h * wi * ak));
        let g_next = symmetrize(&(g + a_wi * g * ak.transpose()));
        ak = a_wi * ak;
        doublings += 1;
        if !(all_finite(&h_next) && all_finite(&g_next) && all_finite(&ak)) {
            return Err(BaselineError::NotConverged {
                what: WHAT,
                iterations: doublings,
                residual: f64::INFINITY,
            });
        }
        let change = norm1(&(h_next - h));
        h = h_next;
        g = g_next;
        if change <= opts.tolerance * norm1(&h) {
            converged = true;
            break;
        }
    }
    let p = h;
    let den = r + (b.transpose() * p * b)[(0, 0)];
    if !(den.is_finite() && den > T::zero()) {
        return Err(BaselineError::Singular { what: "r + bᵀPb" });
    }
    let k = (a.transpose() * p * b + n) / den;
    let scale = norm1(&p).max(T::min_value().unwrap_or(T::zero()));
    let residual = norm1(&dare_residual(a, b, q, n, r, &p)) / scale;
    let accepted = residual <= opts.residual_tolerance;
    if !converged || !accepted {
        return Err(BaselineError::NotConverged {
            what: WHAT,
            iterations: doublings,
            residual: to_f64(residual),
        });
    }
    let acl = a - b * k.transpose();
    let rho = spectral_radius_bound(&acl, 30);
    let contractive = rho < T::one();
    if !contractive {
        return Err(BaselineError::Unstable {
            what: "LQR closed loop A − b·K",
            spectral_radius: to_f64(rho),
        });
    }
    Ok(DareSolution {
        p,
        k,
        doublings,
        residual,
        spectral_radius: rho,
    })
}

/// Solves the continuous Lyapunov equation `AᵀP + PA = −Q` for a stable `A`.
///
/// Smith's method: with a shift `p > 0`, `M = A − pI` and the Cayley transform
/// `U = (A + pI)M⁻¹` (spectral radius < 1 when `A` is stable), the equation becomes
/// `P = UᵀPU + 2p·M⁻ᵀQM⁻¹`, summed by doubling (`P ← P + UᵀPU`, `U ← U²`). The shift is the
/// geometric mean of the eigenvalue moduli, `|det A|^{1/S}`. Returns `P` and the relative
/// residual `‖AᵀP + PA + Q‖₁ / (2‖A‖₁‖P‖₁ + ‖Q‖₁)`; fails on an unstable or singular `A`.
pub fn solve_lyapunov<T: Real, const S: usize>(
    a: &SMatrix<T, S, S>,
    q: &SMatrix<T, S, S>,
    opts: &DoublingOptions<T>,
) -> Result<(SMatrix<T, S, S>, T), BaselineError> {
    const WHAT: &str = "continuous Lyapunov equation";
    if !(all_finite(a) && all_finite(q)) {
        return Err(BaselineError::Singular {
            what: "Lyapunov data (not finite)",
        });
    }
    let det = determinant(a).abs();
    if !(det.is_finite() && det > T::zero()) {
        return Err(BaselineError::Unstable {
            what: "Lyapunov design matrix A (singular: a free or marginal mode)",
            spectral_radius: 1.0,
        });
    }
    let shift = (det.ln() / c::<T>(S as f64)).exp();
    let id = SMatrix::<T, S, S>::identity();
    let mi = (a - id * shift)
        .try_inverse()
        .ok_or(BaselineError::Singular {
            what: "A − p·I (Lyapunov shift)",
        })?;
    let mut u = (a + id * shift) * mi;
    let rho = spectral_radius_bound(&u, 30);
    let contractive = rho < T::one();
    if !contractive {
        return Err(BaselineError::Unstable {
            what: "Lyapunov design matrix A (Cayley transform not contractive)",
            spectral_radius: to_f64(rho),
        });
    }
    let mut p = symmetrize(&(mi.transpose() * q * mi * (c::<T>(2.0) * shift)));
    let mut doublings = 0u32;
    let mut converged = false;
    while doublings < opts.max_doublings {
        let inc = u.transpose() * p * u;
        p = symmetrize(&(p + inc));
        u = u * u;
        doublings += 1;
        if !all_finite(&p) {
            break;
        }
        if norm1(&inc) <= opts.tolerance * norm1(&p) {
            converged = true;
            break;
        }
    }
    let res = a.transpose() * p + p * a + q;
    let residual = norm1(&res) / (c::<T>(2.0) * norm1(a) * norm1(&p) + norm1(q));
    let accepted = residual <= opts.residual_tolerance;
    if !converged || !accepted {
        return Err(BaselineError::NotConverged {
            what: WHAT,
            iterations: doublings,
            residual: to_f64(residual),
        });
    }
    Ok((p, residual))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Vector2};

    #[test]
    fn spectral_radius_of_known_matrices() {
        let m = Matrix2::new(0.5, 1.0, 0.0, 0.9_f64);
        let rho = spectral_radius_bound(&m, 30);
        assert!((rho - 0.9).abs() < 1e-6, "{rho}");
        // A rotation scaled by 0.99: ρ = 0.99 although ‖M‖₁ > 1.
        let (cs, sn) = (0.99 * 0.3_f64.cos(), 0.99 * 0.3_f64.sin());
        let r = Matrix2::new(cs, -sn * 3.0, sn / 3.0, cs);
        assert!(norm1(&r) > 0.99);
        assert!((spectral_radius_bound(&r, 30) - 0.99).abs() < 1e-6);
        assert_eq!(spectral_radius_bound(&Matrix2::<f64>::zeros(), 10), 0.0);
    }

    #[test]
    fn scalar_dare_matches_closed_form() {
        // z⁺ = a z + b u, cost q z² + r u²: p = a²p − a²b²p²/(r + b²p) + q, a quadratic in p.
        let (a, b, q, r) = (1.2_f64, 0.5, 2.0, 0.7);
        let sol = solve_dare(
            &SMatrix::<f64, 1, 1>::new(a),
            &SVector::<f64, 1>::new(b),
            &SMatrix::<f64, 1, 1>::new(q),
            &SVector::<f64, 1>::zeros(),
            r,
            &DoublingOptions::default(),
        )
        .unwrap();
        // b²p² + (r − a²r − q b²)p − q r = 0.
        let (qa, qb, qc) = (b * b, r - a * a * r - q * b * b, -q * r);
        let p = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
        assert!(
            (sol.p[(0, 0)] - p).abs() < 1e-12 * p,
            "{} vs {p}",
            sol.p[(0, 0)]
        );
        assert!((a - b * sol.k[0]).abs() < 1.0);
    }

    #[test]
    fn dare_refuses_unstabilisable() {
        // An unstable mode the input cannot reach.
        let a = Matrix2::new(1.5, 0.0, 0.0, 0.5_f64);
        let b = Vector2::new(0.0, 1.0);
        let e = solve_dare(
            &a,
            &b,
            &Matrix2::identity(),
            &Vector2::zeros(),
            1.0,
            &DoublingOptions::default(),
        );
        assert!(e.is_err(), "{e:?}");
    }

    #[test]
    fn lyapunov_of_damped_oscillator() {
        // ẍ + 2ζω ẋ + ω² x = 0 with Q = diag(0, 1): P has the closed form below.
        let (w, z) = (3.0_f64, 0.1);
        let a = Matrix2::new(0.0, 1.0, -w * w, -2.0 * z * w);
        let q = Matrix2::new(0.0, 0.0, 0.0, 1.0);
        let (p, res) = solve_lyapunov(&a, &q, &DoublingOptions::default()).unwrap();
        assert!(res < 1e-12);
        // By hand: p12 = 0, p22 = 1/(4ζω), p11 = ω²·p22.
        let p22 = 1.0 / (4.0 * z * w);
        assert!((p[(1, 1)] - p22).abs() < 1e-10 * p22, "{p}");
        assert!((p[(0, 0)] - w * w * p22).abs() < 1e-10 * w * w * p22);
        assert!(p[(0, 1)].abs() < 1e-10 * p22);
        // Unstable A is refused.
        let bad = Matrix2::new(0.0, 1.0, -w * w, 0.5);
        assert!(solve_lyapunov(&bad, &q, &DoublingOptions::default()).is_err());
    }
}
