//! The objectives of the bound (DESIGN §12): smoothed J2 and J1 of the absolute floor
//! accelerations, their weighted mix, and a penalty on the variation of the schedule.
//!
//! - J2 (true): `max_i √(MS_i)`, `MS_i = (1/R)·Σ_k a_ki²` over the `R` rows of the trace
//!   (the RMS of `summary.json`). Smoothed: the max over floors becomes a log-sum-exp,
//!   `S = m* + (1/β)·ln Σ_i exp(β(MS_i − m*))`, `J2s = √S`; `S − max MS ∈ [0, ln N / β]`.
//! - J1 (true): `max_{k,i} |a_ki|`. Smoothed: `J1s = M + s·ln Σ_{k,i} (e^{(a−M)/s} + e^{(−a−M)/s})`,
//!   `M = max|a|`, with a scale `s` (m/s²) sharpened in stages; `J1s − J1 ∈ [0, s·ln(2NR)]`.
//! - Objective: `w2·J2s + w1·J1s + ρ·(1/(K−1))·Σ_j (u_{j+1} − u_j)²` (ρ in objective units per A²).

/// Which index the bound minimises.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// RMS absolute acceleration, max over floors.
    J2,
    /// Peak absolute acceleration, max over floors.
    J1,
    /// `a·J2/J2_ref + b·J1/J1_ref`, each index over the constant current best for it.
    Mix {
        /// Weight of J2/J2_ref.
        a: f64,
        /// Weight of J1/J1_ref.
        b: f64,
    },
}

impl Target {
    /// Name in tables (`j2`, `j1`, `mix`).
    pub fn name(&self) -> &'static str {
        match self {
            Target::J2 => "j2",
            Target::J1 => "j1",
            Target::Mix { .. } => "mix",
        }
    }

    /// Whether J1 enters (and so needs the sharpening stages).
    pub fn uses_j1(&self) -> bool {
        !matches!(self, Target::J2)
    }
}

/// One smooth objective, fully specified (weights and smoothing fixed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Objective {
    /// Weight of the smoothed J2 (per m/s²).
    pub w_j2: f64,
    /// Weight of the smoothed J1 (per m/s²).
    pub w_j1: f64,
    /// Sharpness β of the max over floors of the mean squares (1/(m/s²)²).
    pub j2_beta: f64,
    /// Scale s of the smoothed peak (m/s²).
    pub j1_scale: f64,
    /// Weight ρ of the mean squared variation of the schedule (objective units per A²).
    pub rate_penalty: f64,
}

/// The true J1 and J2 (m/s²) of row-major accelerations with `floors` per row.
pub fn true_indices(accel: &[f64], floors: usize) -> (f64, f64) {
    let rows = accel.len() / floors.max(1);
    let mut peak = 0.0f64;
    let mut j2 = 0.0f64;
    for i in 0..floors {
        // As `report::Summary::new`: fold per floor in row order.
        let (s, n) = accel
            .iter()
            .skip(i)
            .step_by(floors)
            .fold((0.0, 0usize), |(s, n), v| (s + v * v, n + 1));
        let p = accel
            .iter()
            .skip(i)
            .step_by(floors)
            .fold(0.0f64, |m, v| m.max(v.abs()));
        peak = peak.max(p);
        if n > 0 {
            j2 = j2.max((s / n as f64).sqrt());
        }
    }
    let _ = rows;
    (peak, j2)
}

impl Objective {
    /// The smoothed value of the acceleration part, and its gradient into `grad_a` (same
    /// layout as `accel`), overwritten.
    pub fn accel_part(&self, accel: &[f64], floors: usize, grad_a: &mut [f64]) -> f64 {
        grad_a.iter_mut().for_each(|g| *g = 0.0);
        let rows = (accel.len() / floors) as f64;
        let mut value = 0.0;
        if self.w_j2 != 0.0 {
            let ms: Vec<f64> = (0..floors)
                .map(|i| {
                    accel
                        .iter()
                        .skip(i)
                        .step_by(floors)
                        .map(|a| a * a)
                        .sum::<f64>()
                        / rows
                })
                .collect();
            let top = ms.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let e: Vec<f64> = ms
                .iter()
                .map(|m| (self.j2_beta * (m - top)).exp())
                .collect();
            let z: f64 = e.iter().sum();
            let smax = top + z.ln() / self.j2_beta;
            let j2s = smax.max(0.0).sqrt();
            value += self.w_j2 * j2s;
            if j2s > 0.0 {
                for (k, g) in grad_a.iter_mut().enumerate() {
                    let i = k % floors;
                    *g += self.w_j2 * (e[i] / z) / (2.0 * j2s) * 2.0 * accel[k] / rows;
                }
            }
        }
        if self.w_j1 != 0.0 {
            let s = self.j1_scale;
            let top = accel.iter().fold(0.0f64, |m, a| m.max(a.abs()));
            let mut z = 0.0;
            for &a in accel {
                z += ((a - top) / s).exp() + ((-a - top) / s).exp();
            }
            value += self.w_j1 * (top + s * z.ln());
            for (g, &a) in grad_a.iter_mut().zip(accel) {
                *g += self.w_j1 * (((a - top) / s).exp() - ((-a - top) / s).exp()) / z;
            }
        }
        value
    }

    /// The penalty on the schedule's variation alone (objective units), as
    /// [`Objective::rate_part`] gives it, without a gradient (nothing allocated).
    pub fn rate_value(&self, u: &[f64]) -> f64 {
        if self.rate_penalty == 0.0 || u.len() < 2 {
            return 0.0;
        }
        let c = self.rate_penalty / (u.len() - 1) as f64;
        u.windows(2).fold(0.0, |v, w| {
            let d = w[1] - w[0];
            v + c * d * d
        })
    }

    /// The penalty on the schedule's variation, its gradient added into `grad_u`.
    pub fn rate_part(&self, u: &[f64], grad_u: &mut [f64]) -> f64 {
        if self.rate_penalty == 0.0 || u.len() < 2 {
            return 0.0;
        }
        let c = self.rate_penalty / (u.len() - 1) as f64;
        let mut v = 0.0;
        for j in 0..u.len() - 1 {
            let d = u[j + 1] - u[j];
            v += c * d * d;
            grad_u[j + 1] += 2.0 * c * d;
            grad_u[j] -= 2.0 * c * d;
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::Objective;

    fn with_penalty(rate_penalty: f64) -> Objective {
        Objective {
            w_j2: 1.0,
            w_j1: 0.0,
            j2_beta: 1.0,
            j1_scale: 1.0,
            rate_penalty,
        }
    }

    /// The value-only penalty is the gradient version's value, bit for bit, and both agree
    /// with the penalty written out by hand.
    #[test]
    fn rate_value_equals_rate_part() {
        // A schedule with every kind of step (up, down, none), deterministic.
        let u: Vec<f64> = (0..257)
            .map(|j| 3.0 + 2.5 * ((j as f64) * 0.37).sin() * ((j % 7) as f64 / 6.0))
            .collect();
        for rho in [0.0, 1e-3, 0.2, 7.5] {
            let obj = with_penalty(rho);
            let mut g = vec![0.0; u.len()];
            let with_grad = obj.rate_part(&u, &mut g);
            assert_eq!(
                obj.rate_value(&u).to_bits(),
                with_grad.to_bits(),
                "rho {rho}"
            );
            let by_hand = rho / (u.len() - 1) as f64
                * u.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum::<f64>();
            assert!(
                (with_grad - by_hand).abs() <= 1e-12 * by_hand.max(1.0),
                "rho {rho}"
            );
            if rho > 0.0 {
                assert!(with_grad > 0.0);
            }
        }
        // One period or none: no variation.
        assert_eq!(with_penalty(1.0).rate_value(&[2.0]), 0.0);
        assert_eq!(with_penalty(1.0).rate_value(&[]), 0.0);
    }
}
