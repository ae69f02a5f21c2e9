//! Imperfections of the loop (DESIGN §10), each off by default: a plant apart from the
//! controller's model (`[plant]`), sensors (`[sensors]`: noise, delay, quantisation, bias,
//! estimated velocity), coil dynamics (`[coil] tau_s`, `slew_a_per_s`) and faults at given
//! times (`[[faults]]`).
//!
//! [`Imperfect`] is the run-time state the closed loop ([`crate::sim::run_isolated_with`])
//! calls at each control instant ([`Imperfect::measure`]) and each plant step
//! ([`Imperfect::current`]); it allocates once, when built.

use mre_control::Measurement;
use mre_model::{IsolatorParams, State};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::config::Config;
use crate::error::{Error, Result};
use crate::sim::Trace;

/// Seconds after a fault over which its response is reported (s).
pub const FAULT_WINDOW_S: f64 = 5.0;

/// Overrides of the plant's structure (absent: the nominal `[structure]` value).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlantStructure {
    /// Floor masses of the plant (kg).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub masses: Option<Vec<f64>>,
    /// Storey stiffnesses of the plant (N/m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<Vec<f64>>,
    /// Storey dampings of the plant (N·s/m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damping: Option<Vec<f64>>,
}

/// Overrides of the plant's isolator parameters, SI (absent: the nominal `[isolator]` value).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[allow(missing_docs)]
pub struct PlantIsolator {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k1: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k0: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sigma2: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sigma1: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sigma0: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha2: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha1: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha0: Option<f64>,
}

impl PlantIsolator {
    fn slots(&mut self) -> [&mut Option<f64>; 8] {
        [
            &mut self.k1,
            &mut self.k0,
            &mut self.sigma2,
            &mut self.sigma1,
            &mut self.sigma0,
            &mut self.alpha2,
            &mut self.alpha1,
            &mut self.alpha0,
        ]
    }

    /// Sets every parameter to `nominal × factors` (order of [`IsolatorParams::to_array`]).
    pub fn scaled(nominal: &IsolatorParams<f64>, factors: &[f64; 8]) -> Self {
        let mut p = Self::default();
        for ((slot, n), f) in p.slots().into_iter().zip(nominal.to_array()).zip(factors) {
            *slot = Some(n * f);
        }
        p
    }

    fn apply(mut self, nominal: &IsolatorParams<f64>) -> IsolatorParams<f64> {
        let mut a = nominal.to_array();
        for (v, slot) in a.iter_mut().zip(self.slots()) {
            if let Some(x) = slot {
                *v = *x;
            }
        }
        IsolatorParams::from_array(a)
    }
}

/// Overrides of the plant's rolling supports.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlantBtu {
    /// Rolling-resistance coefficient of the plant (–).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mu: Option<f64>,
}

/// `[plant]`: the plant as built, where it differs from the nominal model the controllers
/// keep (payload, ageing elastomer, …). Empty: the plant is the model.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlantConfig {
    /// Structure overrides.
    pub structure: PlantStructure,
    /// Isolator parameter overrides.
    pub isolator: PlantIsolator,
    /// Rolling-support overrides.
    pub btu: PlantBtu,
}

impl PlantConfig {
    /// Whether nothing is overridden.
    pub fn is_nominal(&self) -> bool {
        *self == Self::default()
    }

    /// The configuration of the plant: `nominal` with the overrides applied (the controllers
    /// are built from `nominal`). Checks that masses and stiffnesses stay positive.
    pub fn apply(&self, nominal: &Config) -> Result<Config> {
        let mut c = nominal.clone();
        let s = &self.structure;
        for (key, over, slot) in [
            ("plant.structure.masses", &s.masses, &mut c.structure.masses),
            (
                "plant.structure.stiffness",
                &s.stiffness,
                &mut c.structure.stiffness,
            ),
            (
                "plant.structure.damping",
                &s.damping,
                &mut c.structure.damping,
            ),
        ] {
            if let Some(v) = over {
                if v.len() != slot.len() {
                    return Err(Error::config(
                        key,
                        format!(
                            "has {} entries; the nominal structure has {}",
                            v.len(),
                            slot.len()
                        ),
                    ));
                }
                let ok = |x: &f64| {
                    x.is_finite() && (*x > 0.0 || (key.ends_with("damping") && *x >= 0.0))
                };
                if let Some(bad) = v.iter().find(|x| !ok(x)) {
                    return Err(Error::config(
                        key,
                        format!("must be positive and finite, got {bad}"),
                    ));
                }
                slot.clone_from(v);
            }
        }
        c.isolator = self.isolator.apply(&nominal.isolator);
        if !(c.isolator.k0.is_finite() && c.isolator.k0 > 0.0) {
            return Err(Error::config(
                "plant.isolator.k0",
                format!("must be a positive stiffness (N/m), got {}", c.isolator.k0),
            ));
        }
        if let Some(mu) = self.btu.mu {
            c.btu.mu = mu;
        }
        Ok(c)
    }
}

/// How the controller's velocities are obtained.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum VelocitySource {
    /// Measured (with the velocity channels' noise, bias and quantisation).
    #[default]
    Measured,
    /// Estimated from the measured displacements: backward difference over one control
    /// period through a first-order low-pass of cut-off `velocity_filter_hz`,
    /// v̂ₖ = v̂ₖ₋₁ + β·((xₖ − xₖ₋₁)/Ts − v̂ₖ₋₁), β = 1 − exp(−2π·f_c·Ts).
    Estimated,
}

/// `[sensors]`: what the controller sees instead of the true state. All zero: perfect.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorConfig {
    /// Standard deviation of the white noise on every displacement channel (m).
    pub noise_x_m: f64,
    /// Standard deviation of the white noise on every velocity channel (m/s).
    pub noise_v_mps: f64,
    /// Standard deviation of the white noise on the ground acceleration (m/s²).
    pub noise_ag_mps2: f64,
    /// Bias on every displacement channel (m).
    pub bias_x_m: f64,
    /// Bias on every velocity channel (m/s).
    pub bias_v_mps: f64,
    /// Bias on the ground acceleration (m/s²).
    pub bias_ag_mps2: f64,
    /// Measurement delay in whole control periods (0: none).
    pub delay_periods: i64,
    /// Quantisation: bits over each channel's range ±range (0: none).
    pub quant_bits: u32,
    /// Full scale of the displacement channels, ± (m).
    pub range_x_m: f64,
    /// Full scale of the velocity channels, ± (m/s).
    pub range_v_mps: f64,
    /// Full scale of the ground-acceleration channel, ± (m/s²).
    pub range_ag_mps2: f64,
    /// Velocities measured or estimated.
    pub velocity: VelocitySource,
    /// Cut-off of the velocity estimator's low-pass (Hz).
    pub velocity_filter_hz: f64,
    /// Seed of the noise.
    pub seed: u64,
}

impl Default for SensorConfig {
    fn default() -> Self {
        Self {
            noise_x_m: 0.0,
            noise_v_mps: 0.0,
            noise_ag_mps2: 0.0,
            bias_x_m: 0.0,
            bias_v_mps: 0.0,
            bias_ag_mps2: 0.0,
            delay_periods: 0,
            quant_bits: 0,
            range_x_m: 0.05,
            range_v_mps: 1.0,
            range_ag_mps2: 20.0,
            velocity: VelocitySource::Measured,
            velocity_filter_hz: 20.0,
            seed: 0,
        }
    }
}

impl SensorConfig {
    /// Whether the sensors are perfect (the seed and ranges do not matter then).
    pub fn is_perfect(&self) -> bool {
        let p = Self::default();
        self.noise_x_m == 0.0
            && self.noise_v_mps == 0.0
            && self.noise_ag_mps2 == 0.0
            && self.bias_x_m == 0.0
            && self.bias_v_mps == 0.0
            && self.bias_ag_mps2 == 0.0
            && self.delay_periods == 0
            && self.quant_bits == 0
            && self.velocity == p.velocity
    }

    /// Checks the values; errors name the key.
    pub fn validate(&self) -> Result<()> {
        for (key, v) in [
            ("sensors.noise_x_m", self.noise_x_m),
            ("sensors.noise_v_mps", self.noise_v_mps),
            ("sensors.noise_ag_mps2", self.noise_ag_mps2),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::config(
                    key,
                    format!("a noise standard deviation must be finite and >= 0, got {v}"),
                ));
            }
        }
        for (key, v) in [
            ("sensors.bias_x_m", self.bias_x_m),
            ("sensors.bias_v_mps", self.bias_v_mps),
            ("sensors.bias_ag_mps2", self.bias_ag_mps2),
        ] {
            if !v.is_finite() {
                return Err(Error::config(key, format!("must be finite, got {v}")));
            }
        }
        if !(0..=1000).contains(&self.delay_periods) {
            return Err(Error::config(
                "sensors.delay_periods",
                format!(
                    "a delay is 0 to 1000 whole control periods, got {}",
                    self.delay_periods
                ),
            ));
        }
        if self.quant_bits > 32 {
            return Err(Error::config(
                "sensors.quant_bits",
                format!("1 to 32 bits (0: none), got {}", self.quant_bits),
            ));
        }
        for (key, v) in [
            ("sensors.range_x_m", self.range_x_m),
            ("sensors.range_v_mps", self.range_v_mps),
            ("sensors.range_ag_mps2", self.range_ag_mps2),
            ("sensors.velocity_filter_hz", self.velocity_filter_hz),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::config(
                    key,
                    format!("must be positive and finite, got {v}"),
                ));
            }
        }
        Ok(())
    }
}

/// What fails.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FaultKind {
    /// The coil circuit opens: the current is 0 from then on.
    CoilOpen,
    /// The driver sticks: the current stays at its value at the fault time.
    CurrentStuck,
    /// The driver is derated: the current cannot exceed `i_max_a` from then on.
    IMaxDerated,
    /// A sensor channel reads NaN for `duration_s` (for ever when absent).
    SensorLost,
    /// A sensor channel holds its value at the fault time for `duration_s` (for ever when
    /// absent).
    SensorStuck,
}

impl FaultKind {
    /// The kebab-case name (as in the TOML).
    pub fn label(self) -> &'static str {
        match self {
            FaultKind::CoilOpen => "coil-open",
            FaultKind::CurrentStuck => "current-stuck",
            FaultKind::IMaxDerated => "i-max-derated",
            FaultKind::SensorLost => "sensor-lost",
            FaultKind::SensorStuck => "sensor-stuck",
        }
    }

    fn is_sensor(self) -> bool {
        matches!(self, FaultKind::SensorLost | FaultKind::SensorStuck)
    }
}

/// A sensor channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Channel {
    /// Floor displacements.
    X,
    /// Floor velocities.
    V,
    /// Ground acceleration.
    Ag,
}

/// One `[[faults]]` entry.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultConfig {
    /// What fails.
    pub kind: FaultKind,
    /// When (s from the start of the record).
    pub t_s: f64,
    /// How long, for the sensor faults (s); absent: to the end.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
    /// The channel, for the sensor faults.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub channel: Option<Channel>,
    /// The floor (1-based) of an `x` or `v` channel; absent: every floor.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floor: Option<usize>,
    /// The derated current limit, for `i-max-derated` (A).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub i_max_a: Option<f64>,
}

impl FaultConfig {
    fn end(&self) -> f64 {
        self.duration_s.map_or(f64::INFINITY, |d| self.t_s + d)
    }

    fn active(&self, t: f64) -> bool {
        t >= self.t_s && t < self.end()
    }

    /// Checks the fault against a record of `duration` s and `floors` floors; errors name the
    /// key `faults[i].…`.
    pub fn validate(&self, i: usize, duration: f64, floors: usize, i_max: f64) -> Result<()> {
        let key = |k: &str| format!("faults[{i}].{k}");
        if !(self.t_s.is_finite() && self.t_s >= 0.0 && self.t_s <= duration) {
            return Err(Error::config(
                key("t_s"),
                format!(
                    "a fault time must lie within the record, 0 to {duration} s, got {}",
                    self.t_s
                ),
            ));
        }
        if let Some(d) = self.duration_s {
            if !(d.is_finite() && d > 0.0) {
                return Err(Error::config(
                    key("duration_s"),
                    format!("must be a positive number of seconds, got {d}"),
                ));
            }
        }
        match (self.kind.is_sensor(), self.channel) {
            (true, None) => {
                return Err(Error::config(
                    key("channel"),
                    "a sensor fault needs a channel: \"x\", \"v\" or \"ag\"",
                ))
            }
            (false, Some(c)) => {
                return Err(Error::config(
                    key("channel"),
                    format!(
                        "only for a sensor fault; a {} fault acts on the coil current, not on \
                         channel {c:?}",
                        self.kind.label()
                    ),
                ))
            }
            (false, _) if self.floor.is_some() => {
                return Err(Error::config(key("floor"), "only for a sensor fault"))
            }
            _ => {}
        }
        if let Some(f) = self.floor {
            if self.channel == Some(Channel::Ag) || !(1..=floors).contains(&f) {
                return Err(Error::config(
                    key("floor"),
                    format!("a floor of an x or v channel, 1 to {floors}, got {f}"),
                ));
            }
        }
        match (self.kind, self.i_max_a) {
            (FaultKind::IMaxDerated, None) => Err(Error::config(
                key("i_max_a"),
                "an i-max-derated fault needs the derated limit (A)",
            )),
            (FaultKind::IMaxDerated, Some(a)) if !(a.is_finite() && a >= 0.0 && a <= i_max) => {
                Err(Error::config(
                    key("i_max_a"),
                    format!("a derated limit lies in 0 to i_max = {i_max} A, got {a}"),
                ))
            }
            (FaultKind::IMaxDerated, Some(_)) => Ok(()),
            (_, Some(_)) => Err(Error::config(
                key("i_max_a"),
                "only for an i-max-derated fault",
            )),
            _ => Ok(()),
        }
    }
}

/// A fault and the response after it, in `summary.json` (`faults`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FaultReport {
    /// What failed (`coil-open`, …).
    pub kind: String,
    /// When (s).
    pub t_s: f64,
    /// Until when (s), for a windowed sensor fault.
    pub until_s: Option<f64>,
    /// The channel of a sensor fault (`x`, `v`, `ag`, with the floor, e.g. `v1`).
    pub channel: Option<String>,
    /// Peak absolute floor acceleration, max over floors, in the 5 s after the fault (m/s²).
    pub peak_accel_after_mps2: f64,
    /// RMS absolute floor acceleration, max over floors, in the 5 s after the fault (m/s²).
    pub rms_accel_after_mps2: f64,
    /// Peak coil current in the 5 s after the fault (A).
    pub peak_current_after_a: f64,
}

/// The fault reports of a run.
pub fn fault_reports(faults: &[FaultConfig], trace: &Trace) -> Vec<FaultReport> {
    faults
        .iter()
        .map(|f| {
            let rows: Vec<usize> = (0..trace.len())
                .filter(|&k| trace.t[k] >= f.t_s && trace.t[k] <= f.t_s + FAULT_WINDOW_S)
                .collect();
            let mut peak = 0.0_f64;
            let mut rms = 0.0_f64;
            for i in 0..trace.floors {
                let (mut p, mut s2) = (0.0_f64, 0.0);
                for &k in &rows {
                    let a = trace.a_row(k)[i];
                    p = p.max(a.abs());
                    s2 += a * a;
                }
                peak = peak.max(p);
                if !rows.is_empty() {
                    rms = rms.max((s2 / rows.len() as f64).sqrt());
                }
            }
            let peak_current = rows
                .iter()
                .filter_map(|&k| trace.current[k])
                .fold(0.0_f64, |m, i| m.max(i.abs()));
            let channel = f.channel.map(|c| {
                let base = match c {
                    Channel::X => "x",
                    Channel::V => "v",
                    Channel::Ag => "ag",
                };
                match f.floor {
                    Some(n) => format!("{base}{n}"),
                    None => base.to_string(),
                }
            });
            FaultReport {
                kind: f.kind.label().into(),
                t_s: f.t_s,
                until_s: f.duration_s.map(|d| f.t_s + d),
                channel,
                peak_accel_after_mps2: peak,
                rms_accel_after_mps2: rms,
                peak_current_after_a: peak_current,
            }
        })
        .collect()
}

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

/// The run-time state of the imperfections of one run.
#[derive(Debug, Clone)]
pub struct Imperfect<const N: usize> {
    sensors: SensorConfig,
    tau_s: f64,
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
            self.current + (cmd - self.current) * (1.0 - (-dt / self.tau_s).exp())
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

/// Whether a configuration asks for any imperfection of the loop (sensors, coil dynamics or
/// faults); the plant overrides are apart (they change the plant, not the loop).
pub fn loop_is_ideal(cfg: &Config) -> bool {
    cfg.sensors.is_perfect()
        && cfg.coil.tau_s == 0.0
        && cfg.coil.slew_a_per_s == 0.0
        && cfg.faults.is_empty()
}

/// Checks the coil dynamics; errors name the key.
pub fn validate_coil(cfg: &Config) -> Result<()> {
    for (key, v, what) in [
        ("coil.tau_s", cfg.coil.tau_s, "a time constant L/R (s)"),
        (
            "coil.slew_a_per_s",
            cfg.coil.slew_a_per_s,
            "a slew rate (A/s)",
        ),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(Error::config(
                key,
                format!("{what} must be finite and >= 0 (0: none), got {v}"),
            ));
        }
    }
    Ok(())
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
