//! The inverse of a symmetric positive definite `N × N` matrix on fixed arrays, in place
//! (one `N × N` workspace): Cholesky `H = L·Lᵀ`, the triangular inverse `W = L⁻¹`, and
//! `H⁻¹ = Wᵀ·W`, each written over the previous in the lower triangle. About `N³/2`
//! multiply-adds, no heap, no panic; used where the Hessian changes every step
//! ([`super::FixedQp::set_hessian`], the nonlinear MPC's Gauss–Newton Hessian).
//!
//! Why not nalgebra's `Cholesky::new(..).inverse()`: it gives the same matrix to rounding, but
//! through generic column views and an identity right-hand side; on the Cortex-M4F (`f32`,
//! N = 20) it took 134k instructions per call (`nmpc-profile`), this routine a small fraction
//! of that (README "Firmware").

use mre_model::Real;
use nalgebra::SMatrix;

/// Writes `H⁻¹` of the symmetric positive definite `h` (only its lower triangle is read)
/// into the lower triangle of `w` (row-major, `w[i][j]` for `j ≤ i`). Returns `false`, with
/// `w` overwritten, when `h` is not positive definite to working precision (a pivot ≤ 0) or
/// a value is not finite.
pub(crate) fn spd_inverse_lower<T: Real, const N: usize>(
    h: &SMatrix<T, N, N>,
    w: &mut [[T; N]; N],
) -> bool {
    // Cholesky, row-major lower: w = L.
    for j in 0..N {
        let mut d = h[(j, j)];
        for k in 0..j {
            d -= w[j][k] * w[j][k];
        }
        if !d.is_finite() || d <= T::zero() {
            return false;
        }
        let d = d.sqrt();
        w[j][j] = d;
        let inv = T::one() / d;
        for i in (j + 1)..N {
            let mut s = h[(i, j)];
            for k in 0..j {
                s -= w[i][k] * w[j][k];
            }
            w[i][j] = s * inv;
        }
    }
    // w = L⁻¹, column by column (column j reads L's rows below it, not yet overwritten).
    for j in 0..N {
        w[j][j] = T::one() / w[j][j];
        for i in (j + 1)..N {
            let mut s = w[i][j] * w[j][j];
            for k in (j + 1)..i {
                s += w[i][k] * w[k][j];
            }
            // L_ii is still in place: column i is inverted later.
            w[i][j] = -s / w[i][i];
        }
    }
    // w = Wᵀ·W, lower triangle, row i with j ascending: (i, j) reads rows ≥ i only, and of
    // row i only (i, j) itself and (i, i), which is written last.
    for i in 0..N {
        for j in 0..=i {
            let mut s = T::zero();
            for k in i..N {
                s += w[k][i] * w[k][j];
            }
            w[i][j] = s;
        }
    }
    (0..N).all(|i| w[i][i] > T::zero() && w[i][..=i].iter().all(|v| v.is_finite()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A symmetric positive definite matrix `A·Aᵀ + δ·I` from a fixed pseudo-random `A`.
    fn spd<const N: usize>(seed: u64, delta: f64) -> SMatrix<f64, N, N> {
        let mut x = seed;
        let a = SMatrix::<f64, N, N>::from_fn(|_, _| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        });
        a * a.transpose() + SMatrix::identity() * delta
    }

    #[test]
    fn inverse_matches_nalgebra_and_is_an_inverse() {
        for seed in 1..20 {
            let h = spd::<20>(seed, 1e-2);
            let mut w = [[0.0; 20]; 20];
            assert!(spd_inverse_lower(&h, &mut w));
            let reference = nalgebra::Cholesky::new(h).unwrap().inverse();
            let m = SMatrix::<f64, 20, 20>::from_fn(|i, j| if j <= i { w[i][j] } else { w[j][i] });
            let scale = reference.amax();
            assert!((m - reference).amax() <= 1e-10 * scale, "seed {seed}");
            assert!((m * h - SMatrix::<f64, 20, 20>::identity()).amax() <= 1e-8);
        }
    }

    #[test]
    fn refuses_indefinite_and_non_finite() {
        let mut h = spd::<5>(3, 0.0);
        h[(2, 2)] = -1.0;
        let mut w = [[0.0; 5]; 5];
        assert!(!spd_inverse_lower(&h, &mut w));
        let mut h = spd::<5>(4, 1.0);
        h[(4, 1)] = f64::NAN;
        assert!(!spd_inverse_lower(&h, &mut w));
        assert!(!spd_inverse_lower(&SMatrix::<f64, 5, 5>::zeros(), &mut w));
    }
}
