//! The run-time state of the loop's imperfections (DESIGN §10): sensors (noise, delay,
//! quantisation, bias, estimated velocity), coil dynamics (`[coil] tau_s`, `slew_a_per_s`) and
//! faults at given times. Their configuration is pure data in [`crate::config::imperfect`];
//! the fault reports of a run are [`crate::report::fault_reports`].
//!
//! [`Imperfect`] is the run-time state the closed loop ([`crate::sim::run_isolated_with`])
//! calls at each control instant ([`Imperfect::measure`]) and each plant step
//! ([`Imperfect::current`]); it allocates once, when built.

use mre_control::Measurement;
use mre_model::State;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::config::{Channel, Config, FaultConfig, FaultKind, SensorConfig, VelocitySource};

/// A standard normal number (Box–Muller).
pub(crate) fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

fn quantise(v: f64, range: f64, bits: u32) -> f64 {
    if bits == 0 || !v.is_finite() {
        return v;
    }
    let levels = (2.0_f64).powi(bits as i32);
    let q = 2.0 * range / levels;
    ((v / q).round() * q).clamp(-range, range)
}

/// The per-plant-step gain of the coil's first-order lag, `g = 1 − e^{−dt/τ}`
/// (dimensionless, in (0, 1] for `tau_s` > 0), from the time constant `tau_s` (s) and the
/// plant step `dt` (s). The closed loop's coil ([`Imperfect::current`]) and the bound's
/// (`crate::bound::coil::CoilLag`) both take it from here, so their gains are the same bits.
pub fn lag_gain(tau_s: f64, dt: f64) -> f64 {
    1.0 - (-dt / tau_s).exp()
}

/// One plant step of the coil's first-order lag: the current (A) after the step, from the
/// current `coil` (A) before it, the command `cmd` (A) and the gain `gain` of [`lag_gain`]:
/// `coil + (cmd − coil)·gain`, unclamped. The one expression the closed loop and the bound
/// share, so that a bound's trajectory is the replayed run's, number for number.
#[inline]
pub fn lag_step(coil: f64, cmd: f64, gain: f64) -> f64 {
    coil + (cmd - coil) * gain
}

/// The run-time state of the imperfections of one run.
#[derive(Debug, Clone)]
pub struct Imperfect<const N: usize> {
    sensors: SensorConfig,
    tau_s: f64,
    /// The plant step (s) `gain` was computed for (NaN before the first lagged step).
    gain_dt: f64,
    /// [`lag_gain`] of `tau_s` at `gain_dt`: computed once per run, since the plant step
    /// is fixed, and again only if a call passes another step.
    gain: f64,
    slew_a_per_s: f64,
    faults: Vec<FaultConfig>,
    i_max: f64,
    ts: f64,
    rng: ChaCha8Rng,
    /// The last `delay + 1` corrupted measurements, a ring.
    ring: Vec<Measurement<f64, N>>,
    head: usize,
    filled: usize,
    x_prev: Option<[f64; N]>,
    v_hat: [f64; N],
    /// Values held by each sensor-stuck fault (captured at its time).
    stuck: Vec<Option<Measurement<f64, N>>>,
    current: f64,
    held: Option<f64>,
}

impl<const N: usize> Imperfect<N> {
    /// The state for a run of `cfg` (sensors, coil, faults) with control period `ts` (s) and
    /// device current limit `i_max` (A).
    pub fn new(cfg: &Config, i_max: f64) -> Self {
        let s = cfg.sensors;
        let delay = usize::try_from(s.delay_periods).unwrap_or(0);
        Self {
            sensors: s,
            tau_s: cfg.coil.tau_s,
            gain_dt: f64::NAN,
            gain: 0.0,
            slew_a_per_s: cfg.coil.slew_a_per_s,
            faults: cfg.faults.clone(),
            i_max,
            ts: cfg.sim.ts,
            rng: ChaCha8Rng::seed_from_u64(s.seed),
            ring: vec![
                Measurement {
                    t: 0.0,
                    state: State::rest(),
                    ag: 0.0,
                };
                delay + 1
            ],
            head: 0,
            filled: 0,
            x_prev: None,
            v_hat: [0.0; N],
            stuck: vec![None; cfg.faults.len()],
            current: 0.0,
            held: None,
        }
    }

    fn noisy(&mut self, v: f64, sd: f64, bias: f64, range: f64) -> f64 {
        let mut y = v;
        if bias != 0.0 {
            y += bias;
        }
        if sd > 0.0 {
            y += sd * normal(&mut self.rng);
        }
        quantise(y, range, self.sensors.quant_bits)
    }

    /// Sensor faults of channel `ch` active at `t`, applied to `out` (whose `ch` values are
    /// already the measured ones; a stuck fault holds them from its first active instant).
    fn apply_faults(&mut self, out: &mut Measurement<f64, N>, t: f64, ch: Channel) {
        for (k, f) in self.faults.iter().enumerate() {
            if !f.kind.is_sensor() || f.channel != Some(ch) || !f.active(t) {
                continue;
            }
            let held = *self.stuck[k].get_or_insert(*out);
            let pick = |i: usize| f.floor.is_none_or(|n| n == i + 1);
            let lost = f.kind == FaultKind::SensorLost;
            match ch {
                Channel::Ag => out.ag = if lost { f64::NAN } else { held.ag },
                Channel::X => {
                    for i in (0..N).filter(|&i| pick(i)) {
                        out.state.x[i] = if lost { f64::NAN } else { held.state.x[i] };
                    }
                }
                Channel::V => {
                    for i in (0..N).filter(|&i| pick(i)) {
                        out.state.v[i] = if lost { f64::NAN } else { held.state.v[i] };
                    }
                }
            }
        }
    }

    /// What the controller sees at a control instant, from the true measurement `m`:
    /// displacements (noise, bias, quantisation, faults), then velocities (measured, or
    /// estimated from those displacements; then their faults), then the ground acceleration,
    /// then the delay.
    pub fn measure(&mut self, m: &Measurement<f64, N>) -> Measurement<f64, N> {
        let s = self.sensors;
        let mut out = *m;
        for i in 0..N {
            out.state.x[i] = self.noisy(m.state.x[i], s.noise_x_m, s.bias_x_m, s.range_x_m);
        }
        self.apply_faults(&mut out, m.t, Channel::X);
        match s.velocity {
            VelocitySource::Measured => {
                for i in 0..N {
                    out.state.v[i] =
                        self.noisy(m.state.v[i], s.noise_v_mps, s.bias_v_mps, s.range_v_mps);
                }
            }
            VelocitySource::Estimated => {
                let beta = 1.0 - (-std::f64::consts::TAU * s.velocity_filter_hz * self.ts).exp();
                let x: [f64; N] = std::array::from_fn(|i| out.state.x[i]);
                if let Some(prev) = self.x_prev {
                    for i in 0..N {
                        let raw = (x[i] - prev[i]) / self.ts;
                        if raw.is_finite() {
                            self.v_hat[i] += beta * (raw - self.v_hat[i]);
                        }
                    }
                }
                self.x_prev = Some(x);
                for i in 0..N {
                    out.state.v[i] = self.v_hat[i];
                }
            }
        }
        self.apply_faults(&mut out, m.t, Channel::V);
        out.ag = self.noisy(m.ag, s.noise_ag_mps2, s.bias_ag_mps2, s.range_ag_mps2);
        self.apply_faults(&mut out, m.t, Channel::Ag);
        // Delay: the ring holds the last delay + 1 samples; the oldest is seen.
        let len = self.ring.len();
        if len == 1 {
            return out;
        }
        self.ring[self.head] = out;
        self.head = (self.head + 1) % len;
        self.filled = (self.filled + 1).min(len);
        let oldest = if self.filled < len { 0 } else { self.head };
        let mut seen = self.ring[oldest];
        seen.t = m.t;
        seen
    }

    /// The coil current over the plant step starting at `t`, for the commanded current
    /// `cmd` (A), the plant step `dt` (s): lag, slew limit, coil and driver faults, then the
    /// device range `[0, i_max]`. Always finite.
    pub fn current(&mut self, t: f64, cmd: f64, dt: f64) -> f64 {
        let cmd = if cmd.is_finite() { cmd } else { 0.0 };
        let mut i = if self.tau_s > 0.0 {
            // NaN never equals itself: the first lagged step computes the gain.
            if dt != self.gain_dt {
                self.gain = lag_gain(self.tau_s, dt);
                self.gain_dt = dt;
            }
            lag_step(self.current, cmd, self.gain)
        } else {
            cmd
        };
        if self.slew_a_per_s > 0.0 {
            let d = self.slew_a_per_s * dt;
            i = i.clamp(self.current - d, self.current + d);
        }
        let mut limit = self.i_max;
        for f in &self.faults {
            if t < f.t_s {
                continue;
            }
            match f.kind {
                FaultKind::CoilOpen => i = 0.0,
                FaultKind::CurrentStuck => i = *self.held.get_or_insert(self.current),
                FaultKind::IMaxDerated => limit = limit.min(f.i_max_a.unwrap_or(limit)),
                _ => {}
            }
        }
        let i = if i.is_finite() {
            i.clamp(0.0, limit)
        } else {
            0.0
        };
        self.current = i;
        i
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lag_follows_first_order_and_slew_limits() {
        let mut cfg = Config::default();
        cfg.coil.tau_s = 0.02;
        let mut imp = Imperfect::<3>::new(&cfg, 6.0);
        let dt = 1e-3;
        let mut i = 0.0;
        for k in 0..20 {
            i = imp.current(k as f64 * dt, 4.0, dt);
        }
        // After one time constant: 1 − e⁻¹ of the step.
        assert!((i - 4.0 * (1.0 - (-1.0_f64).exp())).abs() < 1e-9, "{i}");
        cfg.coil.tau_s = 0.0;
        cfg.coil.slew_a_per_s = 100.0;
        let mut imp = Imperfect::<3>::new(&cfg, 6.0);
        assert!((imp.current(0.0, 4.0, dt) - 0.1).abs() < 1e-12);
        assert!((imp.current(dt, 4.0, dt) - 0.2).abs() < 1e-12);
    }

    #[test]
    fn delay_shows_the_sample_of_d_periods_ago() {
        let mut cfg = Config::default();
        cfg.sensors.delay_periods = 2;
        let mut imp = Imperfect::<1>::new(&cfg, 6.0);
        let seen: Vec<f64> = (0..5)
            .map(|k| {
                let mut st = State::<f64, 1>::rest();
                st.x[0] = k as f64;
                imp.measure(&Measurement {
                    t: k as f64,
                    state: st,
                    ag: 0.0,
                })
                .state
                .x[0]
            })
            .collect();
        assert_eq!(seen, vec![0.0, 0.0, 0.0, 1.0, 2.0]);
    }

    #[test]
    fn estimated_velocity_tracks_a_ramp() {
        let mut cfg = Config::default();
        cfg.sensors.velocity = VelocitySource::Estimated;
        let mut imp = Imperfect::<1>::new(&cfg, 6.0);
        let mut v = 0.0;
        for k in 0..400 {
            let t = k as f64 * cfg.sim.ts;
            let mut st = State::<f64, 1>::rest();
            st.x[0] = 0.01 * t;
            st.v[0] = 123.0; // ignored: the velocity is estimated
            v = imp
                .measure(&Measurement {
                    t,
                    state: st,
                    ag: 0.0,
                })
                .state
                .v[0];
        }
        assert!((v - 0.01).abs() < 1e-9, "{v}");
    }

    #[test]
    fn quantisation_rounds_to_the_lsb() {
        assert_eq!(quantise(0.0123, 1.0, 0), 0.0123);
        let q = 2.0 / 256.0;
        assert_eq!(quantise(0.0123, 1.0, 8), (0.0123_f64 / q).round() * q);
        assert_eq!(quantise(5.0, 1.0, 8), 1.0);
    }
}
