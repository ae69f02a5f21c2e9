//! The peak-memory (exceedance) term of the nonlinear MPC's objective: floor accelerations
//! cost only beyond a decaying memory of the peak measured so far.
//!
//! The record's J1 is a running maximum: an acceleration below the peak already reached costs
//! nothing in J1, one above it costs all of the excess. The horizon's least squares does not
//! know this; this term does, in a smooth (quadratic) form. The controller keeps a memory `m`
//! of the absolute floor acceleration it estimates from each measurement (m/s²; the largest
//! over the floors, or one per floor), decaying with a time constant τ,
//! `m_k = max(|a_k|, m_{k−1}·e^{−Ts/τ})` (τ = 0: held, no decay); the threshold is
//! `θ = max(ratio·m, floor)` (the floor, m/s², keeps the record's first quiet steps from
//! becoming a hard least squares on tiny accelerations), and the term costs
//! `½·w·Σ_j b_j·Σ_f (max(0, |a_jf| − θ_f) / a_ref)²` over the period ends (`b_j` the
//! decision's length in periods, [`super::blocks`]). Gauss–Newton on the active side at the
//! linearisation, like the soft stroke bound and [`super::hardening`]: the residual's gradient
//! is `sign(a_jf)·∂a_jf/∂u / a_ref`.

use mre_model::{c, Actuation, IsolatedPlant, Plant, Real, State};
use nalgebra::{SMatrix, SVector};

use super::model::Linearisation;
use crate::mpc::MpcError;

/// The decaying memory of the measured absolute floor-acceleration peak (m/s²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeakMemory<T, const F: usize> {
    /// `e^{−Ts/τ}` per control period (1 with τ = 0: held).
    decay: T,
    /// One memory per floor (else every floor holds the largest over the floors).
    per_floor: bool,
    /// The threshold's fraction of the memory and its least value (m/s²).
    ratio: T,
    floor: T,
    /// The memory of each floor (m/s²).
    m: [T; F],
}

impl<T: Real, const F: usize> PeakMemory<T, F> {
    /// The memory for control period `ts_s` (s) and decay time constant `tau_s` (s; 0: held,
    /// no decay), one per floor if `per_floor`, with thresholds `max(ratio·m, floor)` (floor in
    /// m/s²).
    pub fn new(ts_s: f64, tau_s: f64, per_floor: bool, ratio: f64, floor: f64) -> Self {
        let decay = if tau_s > 0.0 {
            nalgebra::ComplexField::exp(-ts_s / tau_s)
        } else {
            1.0
        };
        Self {
            decay: c(decay),
            per_floor,
            ratio: c(ratio),
            floor: c(floor),
            m: [T::zero(); F],
        }
    }

    /// Takes this period's absolute floor accelerations `a` (m/s²).
    pub fn update(&mut self, a: &[T; F]) {
        if self.per_floor {
            for f in 0..F {
                self.m[f] = a[f].abs().max(self.m[f] * self.decay);
            }
        } else {
            let peak = a.iter().fold(T::zero(), |p, x| p.max(x.abs()));
            let held = self.m.first().map_or(T::zero(), |&m| m * self.decay);
            self.m = [peak.max(held); F];
        }
    }

    /// The memory of each floor (m/s²).
    pub fn memory(&self) -> &[T; F] {
        &self.m
    }

    /// The thresholds `θ_f = max(ratio·m_f, floor)` (m/s²).
    pub fn thresholds(&self) -> [T; F] {
        core::array::from_fn(|f| (self.ratio * self.m[f]).max(self.floor))
    }

    /// Forgets the memory (a new run).
    pub fn reset(&mut self) {
        self.m = [T::zero(); F];
    }
}

/// The absolute floor accelerations (m/s²) at state `z` with ground acceleration `ag` (m/s²)
/// and coil current `i` (A): the plant's own, out of line so that the step's callers (the peak
/// memory and the force-rate term's start) share one copy of the plant's derivative in the
/// firmware's flash.
#[inline(never)]
pub fn floor_accel<T: Real, const F: usize>(
    plant: &IsolatedPlant<T, F>,
    z: &State<T, F>,
    ag: T,
    i: T,
) -> [T; F] {
    let a = plant.absolute_accel(z, ag, Actuation::Current(i));
    core::array::from_fn(|f| a[f])
}

/// The term's value `½·w_ref·Σ_j b_j·Σ_f max(0, |a_jf| − θ_f)²` for the accelerations `accel`
/// (m/s²) at the period ends, `w_ref = weight / a_ref²` (for tests and studies).
pub fn exceedance_cost<T: Real, const F: usize, const N: usize>(
    w_ref: T,
    blocks: &[T; N],
    accel: &[[T; F]; N],
    theta: &[T; F],
) -> T {
    let mut sum = T::zero();
    for j in 0..N {
        for f in 0..F {
            let e = accel[j][f].abs() - theta[f];
            if e > T::zero() {
                sum += blocks[j] * e * e;
            }
        }
    }
    c::<T>(0.5) * w_ref * sum
}

/// Adds `w_ref = weight / a_ref²` times the Gauss–Newton model of the term (thresholds
/// `theta`, m/s²) over the period ends of `lin` where an acceleration exceeds its threshold
/// (`b_j` the decision's length in periods) to the upper triangle of `h` and to `g`. Out of
/// line: inlined into the QP's assembly it cost the firmware 1.6 KiB of flash.
#[inline(never)]
pub fn add_exceedance<T: Real, const F: usize, const N: usize>(
    w_ref: T,
    blocks: &[T; N],
    lin: &Linearisation<T, F, N>,
    theta: &[T; F],
    h: &mut SMatrix<T, N, N>,
    g: &mut SVector<T, N>,
) {
    if w_ref <= T::zero() {
        return;
    }
    for j in 0..N {
        for f in 0..F {
            let a = lin.accel[j][f];
            let excess = a.abs() - theta[f];
            if excess <= T::zero() {
                continue;
            }
            let sgn = if a > T::zero() { T::one() } else { -T::one() };
            let row = &lin.d_accel[j][f];
            let wj = w_ref * blocks[j];
            for k in 0..=j {
                g[k] += wj * sgn * row[k] * excess;
                let wk = wj * row[k];
                // The upper triangle (l, k), l ≤ k: column k is contiguous.
                let col = &mut h.as_mut_slice()[k * N..k * N + k + 1];
                for (e, r) in col.iter_mut().zip(&row[..=k]) {
                    *e += wk * *r;
                }
            }
        }
    }
}

/// Checks the term's keys: `weight_exceed`, `exceed_tau_s` and `exceed_floor` finite and ≥ 0,
/// `exceed_ratio` in 0.1–2. Errors name the key (`nmpc exceed_ratio`).
pub fn check(weight: f64, ratio: f64, tau_s: f64, floor: f64) -> Result<(), MpcError> {
    for (what, value) in [
        ("nmpc weight_exceed", weight),
        ("nmpc exceed_tau_s (s; 0: the memory is held)", tau_s),
        ("nmpc exceed_floor (m/s²)", floor),
    ] {
        if !(value.is_finite() && value >= 0.0) {
            return Err(MpcError::Negative { what, value });
        }
    }
    if !(ratio.is_finite() && (0.1..=2.0).contains(&ratio)) {
        return Err(MpcError::OutOfRange {
            what: "nmpc exceed_ratio (0.1 to 2)",
            value: ratio,
        });
    }
    Ok(())
}
