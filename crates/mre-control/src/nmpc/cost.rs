//! The floor-acceleration part of the nonlinear MPC's Gauss–Newton objective, accumulated
//! point by point over the horizon (period ends and, optionally, the substeps inside each
//! period): a least-squares term and a smooth peak (L∞) surrogate.
//!
//! The peak surrogate is the squared p-norm of the normalised accelerations,
//! `w_peak · M²` with `M = (Σ_points Σ_floors |a/a_ref|^p)^{1/p}`, which tends to the squared
//! peak `max |a/a_ref|²` as `p` grows. Its Gauss–Newton model is the iteratively reweighted
//! least-squares one (IRLS for an `ℓ_p` norm, e.g. Burrus, "Iterative reweighted least squares",
//! OpenStax CNX 2012): the weights `ω = |a/a_ref|^{p−2} · M^{2−p}` give the gradient of `M²`
//! at the linearisation; the Hessian is the norm's own curvature in the accelerations,
//! `(p−1)·diag(ω) − (p−2)·γγᵀ/M²` (`γ` the gradient), positive semi-definite because `M²` is
//! convex, carried through the linearised accelerations (Gauss–Newton in the currents). The fixed-size backend takes only box and rate rows, so an epigraph variable
//! `s ≥ |a_j|` (N·F general rows) is not available to the RTI; this is the smooth alternative.
//!
//! The sums are accumulated normalised by the running largest `|a/a_ref|`, so that `|a|^{p}`
//! neither overflows in `f32` nor loses the small points (the log-sum-exp device).

use mre_model::{c, Real};
use nalgebra::{SMatrix, SVector};

/// Accumulated acceleration terms: Hessian and gradient (in the plan's correction) of the
/// least-squares part and of the p-norm part, over every costed point.
#[derive(Debug, Clone, PartialEq)]
pub struct AccelCost<T, const N: usize> {
    /// `Σ ∇a ∇aᵀ / a_ref²` (upper triangle only: entry `(l, k)`, `l ≤ k`).
    h2: SMatrix<T, N, N>,
    /// `Σ a ∇a / a_ref²`.
    g2: [T; N],
    /// `Σ (|y|/m)^{p−2} ∇y ∇yᵀ`, `y = a/a_ref` (upper triangle only).
    hp: SMatrix<T, N, N>,
    /// `Σ (|y|/m)^{p−2} y ∇y`.
    gp: [T; N],
    /// `Σ (|y|/m)^p`.
    sp: T,
    /// The largest `|y|` so far, `m`.
    m: T,
    /// `1 / a_ref` (s²/m).
    inv_ref: T,
    /// The exponent `p` (even, ≥ 2).
    p: i32,
    /// Whether the peak part is accumulated at all.
    peak: bool,
    /// Number of points accumulated.
    points: usize,
}

impl<T: Real, const N: usize> AccelCost<T, N> {
    /// An empty accumulator for the reference acceleration `accel_ref` (m/s²) and the peak
    /// exponent `p` (`peak`: whether to accumulate the peak part).
    pub fn new(accel_ref: T, p: i32, peak: bool) -> Self {
        Self {
            h2: SMatrix::zeros(),
            g2: [T::zero(); N],
            hp: SMatrix::zeros(),
            gp: [T::zero(); N],
            sp: T::zero(),
            m: T::zero(),
            inv_ref: T::one() / accel_ref,
            p: p.max(2),
            peak,
            points: 0,
        }
    }

    /// Adds one point: the accelerations `a` (m/s²) of `F` floors at a point of period `j`,
    /// with their derivatives `d[f][k] = ∂a_f/∂u_k` (zero for `k > j`).
    pub fn add<const F: usize>(&mut self, j: usize, a: &[T; F], d: &[[T; N]; F]) {
        self.add_point(j, a, d, true);
    }

    /// Adds the peak part only of one point (as [`Self::add`] does, without its least-squares
    /// part; counted in [`Self::points`]): for the period ends whose least-squares part goes in
    /// through [`Self::add_residual`] (see [`crate::nmpc::jerk::add_period_ends`]). Nothing
    /// but the count without the peak part.
    pub fn add_peak<const F: usize>(&mut self, j: usize, a: &[T; F], d: &[[T; N]; F]) {
        if self.peak {
            self.add_point(j, a, d, false);
        } else {
            self.points += F;
        }
    }

    /// [`Self::add`] (`ls`) or [`Self::add_peak`] (`!ls`): one body, so that the peak part's
    /// code is in the firmware once.
    fn add_point<const F: usize>(&mut self, j: usize, a: &[T; F], d: &[[T; N]; F], ls: bool) {
        let upto = (j + 1).min(N);
        for f in 0..F {
            let y = a[f] * self.inv_ref;
            // The normalised gradient ∇y = ∇a / a_ref, scaled once.
            let mut row = [T::zero(); N];
            for k in 0..upto {
                row[k] = d[f][k] * self.inv_ref;
            }
            if ls {
                for k in 0..upto {
                    let rk = row[k];
                    self.g2[k] += rk * y;
                    // Stored as the upper triangle (l ≤ k): column k is contiguous.
                    let col = &mut self.h2.as_mut_slice()[k * N..k * N + k + 1];
                    for (h, r) in col.iter_mut().zip(&row[..=k]) {
                        *h += rk * *r;
                    }
                }
            }
            self.points += 1;
            if !self.peak {
                continue;
            }
            let ay = y.abs();
            if ay > self.m {
                if self.m > T::zero() {
                    let r = self.m / ay;
                    let rp2 = r.powi(self.p - 2);
                    self.hp *= rp2;
                    for g in self.gp.iter_mut() {
                        *g *= rp2;
                    }
                    self.sp *= rp2 * r * r;
                }
                self.m = ay;
            }
            if self.m <= T::zero() {
                continue;
            }
            let r = ay / self.m;
            let w = r.powi(self.p - 2);
            self.sp += w * r * r;
            for k in 0..upto {
                let rk = row[k] * w;
                self.gp[k] += rk * y;
                let col = &mut self.hp.as_mut_slice()[k * N..k * N + k + 1];
                for (h, r) in col.iter_mut().zip(&row[..=k]) {
                    *h += rk * *r;
                }
            }
        }
    }

    /// Adds further least-squares residuals `r` (m/s², e.g. the acceleration changes of
    /// [`crate::nmpc::jerk`]) of period `j`, with rows `d[f][k] = ∂r_f/∂u_k`, to the
    /// least-squares part with the relative weight `scale`: after [`Self::add_to`]'s `w_l2`
    /// they cost `½·w_l2·scale·Σ (r/a_ref)²`. Not counted in [`Self::points`]; no peak part.
    pub fn add_residual<const F: usize>(
        &mut self,
        j: usize,
        scale: T,
        r: &[T; F],
        d: &[[T; N]; F],
    ) {
        let upto = (j + 1).min(N);
        let s2 = scale * self.inv_ref * self.inv_ref;
        // Every floor's row at once per Hessian entry (one load and store of each entry for
        // the F rank-one updates): per entry and per gradient element the floors are added in
        // the same order as F separate passes would, so the sums are the same bit for bit.
        for k in 0..upto {
            let rk: [T; F] = core::array::from_fn(|f| d[f][k] * s2);
            for f in 0..F {
                self.g2[k] += rk[f] * r[f];
            }
            // The same upper-triangle storage as `add` (column k contiguous), which
            // `add_to` reads. Column k by `chunks_exact_mut`, its entries 0..=k by `take`: no
            // slice bound is left to check (with the range `k·N..k·N + k + 1`, N = 10's
            // instance kept a reachable panic in the firmware's no-panic build; this form
            // costs the MCU's N = 20 step about 1k instructions more, as `get_mut` or the
            // storage's column arrays do; at N = 10 it is 1k cheaper than `get_mut`).
            let Some(column) = self.h2.as_mut_slice().chunks_exact_mut(N).nth(k) else {
                continue;
            };
            for (l, h) in column.iter_mut().take(k + 1).enumerate() {
                let mut acc = *h;
                for f in 0..F {
                    acc += rk[f] * d[f][l];
                }
                *h = acc;
            }
        }
    }

    /// Number of floor-points accumulated.
    pub fn points(&self) -> usize {
        self.points
    }

    /// The p-norm `M` of the normalised accelerations (dimensionless; 0 without the peak part).
    pub fn peak_norm(&self) -> T {
        if !self.peak || self.sp <= T::zero() {
            return T::zero();
        }
        self.m * self.sp.powf(T::one() / c::<T>(self.p as f64))
    }

    /// The peak part's factors of [`Self::add_to`]: `σ = S^{−(p−2)/p}` (the common factor of
    /// the IRLS weights), `p − 1` and the rank-one coefficient `(p−2)·σ²/M²`; `None` when the
    /// peak part is off or empty. The Hessian of ½M² in the normalised accelerations is
    /// (p−1)·diag(ω) − (p−2)·γγᵀ/M² with γ its gradient (positive semi-definite: M² is convex);
    /// through the linearised accelerations it is exact for a linear prediction:
    /// (p−1)·σ·H_p − (p−2)·σ²·g_p g_pᵀ/M².
    fn peak_factors(&self, w_peak: T) -> Option<(T, T, T)> {
        if !self.peak || self.sp <= T::zero() || w_peak <= T::zero() {
            return None;
        }
        let sigma = self.sp.powf(-c::<T>((self.p - 2) as f64 / self.p as f64));
        let pm1 = c::<T>((self.p - 1) as f64);
        let m2 = self.peak_norm() * self.peak_norm();
        let rank1 = if m2 > T::zero() {
            c::<T>((self.p - 2) as f64) * sigma * sigma / m2
        } else {
            T::zero()
        };
        Some((sigma, pm1, rank1))
    }

    /// Adds `w_l2 ·` the least-squares part and `w_peak ·` the peak part to the lower
    /// triangle of `h` and to `g`.
    pub fn add_to(&self, w_l2: T, w_peak: T, h: &mut SMatrix<T, N, N>, g: &mut SVector<T, N>) {
        for k in 0..N {
            g[k] += w_l2 * self.g2[k];
            for l in 0..=k {
                h[(k, l)] += w_l2 * self.h2[(l, k)];
            }
        }
        let Some((sigma, pm1, rank1)) = self.peak_factors(w_peak) else {
            return;
        };
        for k in 0..N {
            g[k] += w_peak * sigma * self.gp[k];
            for l in 0..=k {
                h[(k, l)] +=
                    w_peak * (pm1 * sigma * self.hp[(l, k)] - rank1 * self.gp[k] * self.gp[l]);
            }
        }
    }

    /// [`Self::add_to`] into the upper triangle of `h` (entries `(l, k)`, `l ≤ k`: column `k`
    /// contiguous, as the accumulator stores it: whole-column adds), the same values.
    pub fn add_to_upper(
        &self,
        w_l2: T,
        w_peak: T,
        h: &mut SMatrix<T, N, N>,
        g: &mut SVector<T, N>,
    ) {
        for k in 0..N {
            g[k] += w_l2 * self.g2[k];
            let src = &self.h2.as_slice()[k * N..k * N + k + 1];
            let dst = &mut h.as_mut_slice()[k * N..k * N + k + 1];
            for (d, s) in dst.iter_mut().zip(src) {
                *d += w_l2 * *s;
            }
        }
        let Some((sigma, pm1, rank1)) = self.peak_factors(w_peak) else {
            return;
        };
        for k in 0..N {
            g[k] += w_peak * sigma * self.gp[k];
            let src = &self.hp.as_slice()[k * N..k * N + k + 1];
            let dst = &mut h.as_mut_slice()[k * N..k * N + k + 1];
            for ((d, s), gl) in dst.iter_mut().zip(src).zip(&self.gp[..=k]) {
                *d += w_peak * (pm1 * sigma * *s - rank1 * self.gp[k] * *gl);
            }
        }
    }
}
