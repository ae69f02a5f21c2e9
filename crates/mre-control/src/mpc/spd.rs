//! The inverse of a symmetric positive definite `N × N` matrix on fixed arrays, in place
//! (one `N × N` workspace and one row of reciprocals): Cholesky `H = L·Lᵀ` in the lower
//! triangle, the triangular inverse `W = L⁻¹` stored transposed in the upper triangle (its
//! diagonal apart), and `H⁻¹ = Wᵀ·W` written into the lower triangle. About `N³/2`
//! multiply-adds, each of the three as dot products of contiguous row pieces (no strided
//! column walks, no bounds checks in the inner loops, no division but `N` reciprocals), no
//! heap, no panic; used where the Hessian changes every step ([`super::FixedQp::set_hessian`],
//! the nonlinear MPC's Gauss–Newton Hessian).
//!
//! Why not nalgebra's `Cholesky::new(..).inverse()`: it gives the same matrix to rounding, but
//! through generic column views and an identity right-hand side; on the Cortex-M4F (`f32`,
//! N = 20) it took 134k instructions per call (`nmpc-profile`), this routine a small fraction
//! of that (README "Firmware").

use mre_model::Real;
use nalgebra::SMatrix;

/// `Σ a_k·b_k` over two equally long slices (zip: no bounds checks).
#[inline(always)]
fn dot<T: Real>(a: &[T], b: &[T]) -> T {
    a.iter().zip(b).fold(T::zero(), |s, (x, y)| s + *x * *y)
}

/// Writes `H⁻¹` of the symmetric positive definite `h` (only its lower triangle is read)
/// into the lower triangle of `w` (row-major, `w[i][j]` for `j ≤ i`; the strict upper
/// triangle is left holding `L⁻ᵀ`). Returns `false`, with `w` overwritten, when `h` is not
/// positive definite to working precision (a pivot ≤ 0) or a value is not finite.
pub(crate) fn spd_inverse_lower<T: Real, const N: usize>(
    h: &SMatrix<T, N, N>,
    w: &mut [[T; N]; N],
) -> bool {
    // 1. Cholesky, row-major lower: w[i][..=i] = L's row i; inv[i] = 1 / L_ii.
    let mut inv = [T::zero(); N];
    for i in 0..N {
        let (done, rest) = w.split_at_mut(i);
        let row = &mut rest[0];
        for (j, lj) in done.iter().enumerate() {
            // (i, j), j < i: (h_ij − Σ_{k<j} L_ik·L_jk) / L_jj.
            let s = h[(i, j)] - dot(&row[..j], &lj[..j]);
            row[j] = s * inv[j];
        }
        let d = h[(i, i)] - dot(&row[..i], &row[..i]);
        if !d.is_finite() || d <= T::zero() {
            return false;
        }
        let d = d.sqrt();
        row[i] = d;
        inv[i] = T::one() / d;
    }
    // 2. W = L⁻¹ row by row, stored transposed: W_ij (j < i) at w[j][i], W_ii in `inv`.
    //    W_ij = −(Σ_{k=j}^{i−1} L_ik·W_kj) / L_ii, and W_kj = w[j][k] (k > j), W_jj = inv[j]:
    //    a dot of row i's lower piece with row j's upper piece.
    for i in 0..N {
        for j in 0..i {
            let (upper, lower) = w.split_at_mut(i);
            let (li, uj) = (&lower[0], &upper[j]);
            let s = li[j] * inv[j] + dot(&li[j + 1..i], &uj[j + 1..i]);
            upper[j][i] = -s * inv[i];
        }
    }
    // 3. H⁻¹ = Wᵀ·W: (i, j), j ≤ i, = Σ_{k≥i} W_ki·W_kj = W_ii·W_ij + Σ_{k>i} w[i][k]·w[j][k]
    //    (rows of the upper triangle, never overwritten), written into the lower triangle.
    for i in 0..N {
        let (upper, lower) = w.split_at_mut(i);
        let row = &mut lower[0];
        for (j, uj) in upper.iter().enumerate() {
            row[j] = inv[i] * uj[i] + dot(&row[i + 1..], &uj[i + 1..]);
        }
        row[i] = inv[i] * inv[i] + dot(&row[i + 1..], &row[i + 1..]);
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
