//! The coil's first-order lag in the bound (`[coil] tau_s`, DESIGN §10, §12).
//!
//! With a lag the schedule is the COMMANDED current: at the start of period `j` the command
//! `c_j = min(u_j, I_safe(x_r1))` (the safety clamp, as without a lag), and the coil current
//! over every plant step `k` follows it,
//! `i_k = i_{k−1} + (c_{j(k)} − i_{k−1})·g`, `g = 1 − e^{−dt/τ}`, `i_{−1} = 0`,
//! then `[0, i_max]`: the closed loop's coil arithmetic per plant step (`lag_gain` and
//! `lag_step` in `crate::imperfect`, which `Imperfect::current` uses), so the bound's
//! trajectory is the replayed run's, number for number. The lag is linear and does not depend on the state, so its
//! adjoint is the backward filter `μ_k = ∂J/∂i_k|direct + (1 − g)·μ_{k+1}`, and
//! `∂J/∂c_j = g·Σ_{k ∈ period j} μ_k`.

use crate::imperfect::{lag_gain, lag_step};

/// The coil lag of a plan: time constant and per-step gain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoilLag {
    /// Time constant L/R (s), > 0.
    pub tau_s: f64,
    /// Gain per plant step `g = 1 − e^{−dt/τ}` (dimensionless, in (0, 1]).
    pub gain: f64,
}

impl CoilLag {
    /// The lag of time constant `tau_s` (s) at plant step `dt` (s); `None` for `tau_s = 0`
    /// (the instantaneous coil, the bound without a lag) or a value that is not a positive
    /// finite number.
    pub fn new(tau_s: f64, dt: f64) -> Option<Self> {
        if !(tau_s.is_finite() && tau_s > 0.0) {
            return None;
        }
        // The closed loop's coil takes its gain from the same function: the same bits.
        Some(Self {
            tau_s,
            gain: lag_gain(tau_s, dt),
        })
    }

    /// The coil current (A) over the next plant step, from the current `coil` (A) over the
    /// step before and the command `cmd` (A), within `[0, i_max]`.
    pub fn step(&self, coil: f64, cmd: f64, i_max: f64) -> f64 {
        let i = lag_step(coil, cmd, self.gain);
        if i.is_finite() {
            i.clamp(0.0, i_max)
        } else {
            0.0
        }
    }

    /// The commands (A, one per control period of `ratio` plant steps) that produced the
    /// coil currents `coil` (A, one per plant step, as a run's trace): at each period's first
    /// step the lag inverted, `c_j = i_{jr−1} + (i_{jr} − i_{jr−1})/g`, within `[0, i_max]`.
    /// A controller's own commands, recovered from its lagged run, start the bound.
    pub fn commands_from_coil(
        &self,
        coil: &[f64],
        ratio: usize,
        periods: usize,
        i_max: f64,
    ) -> Vec<f64> {
        (0..periods)
            .map(|j| {
                let k = j * ratio;
                let Some(&now) = coil.get(k) else {
                    return 0.0;
                };
                let before = if k == 0 {
                    0.0
                } else {
                    coil.get(k - 1).copied().unwrap_or(0.0)
                };
                let c = before + (now - before) / self.gain;
                if c.is_finite() {
                    c.clamp(0.0, i_max)
                } else {
                    0.0
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed loop's lag, with its gain cached per plant step, against the bound's
    /// `CoilLag` and against the expression written out in full (the one both used before
    /// they shared `lag_step`): the same bits at every step, also when the step changes.
    #[test]
    fn cached_lag_is_the_bounds_lag_bit_for_bit() {
        let mut cfg = crate::config::Config::default();
        cfg.coil.tau_s = 0.013;
        let mut imp = crate::imperfect::Imperfect::<3>::new(&cfg, 6.0);
        let cmds = [4.0, 6.5, -1.0, 0.3, 5.999, 2.0];
        let steps = [1e-3, 1e-3, 5e-4, 5e-4, 1e-3, 2.5e-4];
        let (mut by_hand, mut coil) = (0.0_f64, 0.0_f64);
        let mut t = 0.0;
        for (k, (&cmd, &dt)) in cmds.iter().cycle().zip(steps.iter().cycle()).enumerate() {
            if k == 60 {
                break;
            }
            let i = imp.current(t, cmd, dt);
            let full = by_hand + (cmd - by_hand) * (1.0 - (-dt / cfg.coil.tau_s).exp());
            by_hand = full.clamp(0.0, 6.0);
            let lag = CoilLag::new(cfg.coil.tau_s, dt).unwrap();
            coil = lag.step(coil, cmd, 6.0);
            assert_eq!(i.to_bits(), by_hand.to_bits(), "step {k}");
            assert_eq!(i.to_bits(), coil.to_bits(), "step {k}");
            t += dt;
        }
    }

    #[test]
    fn one_time_constant_reaches_one_minus_one_over_e() {
        let lag = CoilLag::new(0.02, 1e-3).unwrap();
        let mut i = 0.0;
        for _ in 0..20 {
            i = lag.step(i, 4.0, 6.0);
        }
        assert!((i - 4.0 * (1.0 - (-1.0_f64).exp())).abs() < 1e-12, "{i}");
        assert!(CoilLag::new(0.0, 1e-3).is_none());
        assert!(CoilLag::new(f64::NAN, 1e-3).is_none());
    }

    #[test]
    fn commands_are_recovered_from_the_coil() {
        let lag = CoilLag::new(0.02, 1e-3).unwrap();
        let cmds = [1.0, 5.5, 0.0, 3.25, 6.0];
        let mut coil = Vec::new();
        let mut i = 0.0;
        for c in cmds {
            for _ in 0..5 {
                i = lag.step(i, c, 6.0);
                coil.push(i);
            }
        }
        let back = lag.commands_from_coil(&coil, 5, cmds.len(), 6.0);
        for (b, c) in back.iter().zip(cmds) {
            assert!((b - c).abs() < 1e-12, "{b} vs {c}");
        }
    }
}
