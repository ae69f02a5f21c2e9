//! `[plant]`, `[sensors]` and `[[faults]]`: the imperfections of the loop as configured
//! (pure data, each off by default; DESIGN §10). Their run-time state is
//! [`crate::imperfect::Imperfect`].

use mre_model::IsolatorParams;
use serde::{Deserialize, Serialize};

use super::Config;
use crate::error::{Error, Result};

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

    pub(crate) fn is_sensor(self) -> bool {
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
    pub(crate) fn end(&self) -> f64 {
        self.duration_s.map_or(f64::INFINITY, |d| self.t_s + d)
    }

    pub(crate) fn active(&self, t: f64) -> bool {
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
