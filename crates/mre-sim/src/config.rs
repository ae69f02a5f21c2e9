//! The TOML run configuration: structure, isolator, rolling supports, record, step sizes and
//! controller settings. Every field is optional over the DESIGN defaults; unknown keys are errors.

use std::path::Path;

use mre_model::{Btu, Isolator, IsolatorLimits, IsolatorParams, ShearBuilding};
use serde::{Deserialize, Serialize};

use crate::sim::SimSettings;

/// The structure above the isolator (DESIGN §3); index 0 is floor/storey 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StructureConfig {
    /// Floor masses (kg).
    pub masses: Vec<f64>,
    /// Storey stiffnesses (N/m); storey 1 is used only on the fixed base.
    pub stiffness: Vec<f64>,
    /// Storey dampings (N·s/m); storey 1 is used only on the fixed base.
    pub damping: Vec<f64>,
}

impl Default for StructureConfig {
    /// The reference rack cabinet (DESIGN §3): 3 × 30 kg, 2.15e5 N/m, 228 N·s/m.
    fn default() -> Self {
        Self {
            masses: vec![30.0; 3],
            stiffness: vec![2.15e5; 3],
            damping: vec![228.0; 3],
        }
    }
}

/// Rolling supports (DESIGN §2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BtuConfig {
    /// Rolling-resistance coefficient (–); DESIGN §2: 0.01.
    pub mu: f64,
    /// Sign regularisation velocity (m/s); DESIGN §2: 1e-3.
    pub v_eps: f64,
}

impl Default for BtuConfig {
    fn default() -> Self {
        Self {
            mu: 0.01,
            v_eps: 1e-3,
        }
    }
}

/// The ground motion of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RecordConfig {
    /// `elcentro` (PEER NGA RSN 6, the default), `elcentro-chopra`, or a path (.AT2 or .csv).
    pub name: String,
    /// Scale factor on the accelerations (–).
    pub scale: f64,
    /// Duration to simulate (s); the whole record when absent.
    pub duration: Option<f64>,
}

impl Default for RecordConfig {
    fn default() -> Self {
        Self {
            name: "elcentro".into(),
            scale: 1.0,
            duration: None,
        }
    }
}

/// A whole configuration file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// The cabinet.
    pub structure: StructureConfig,
    /// The eight isolator parameters in SI (the keys of an identified `params.json`).
    pub isolator: IsolatorParams<f64>,
    /// Current range, safety clamp and identification envelope.
    pub limits: IsolatorLimits<f64>,
    /// Rolling supports.
    pub btu: BtuConfig,
    /// Ground motion.
    pub record: RecordConfig,
    /// Step sizes and the divergence stop.
    pub sim: SimSettings,
    /// Controller settings, one table per controller.
    pub controllers: crate::controllers::ControllersConfig,
}

impl Config {
    /// Reads a TOML file; errors name the file and the offending key.
    pub fn read(path: &Path) -> anyhow::Result<Self> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| anyhow::anyhow!("cannot read config {}: {e}", path.display()))?;
        Self::from_toml(&text).map_err(|e| anyhow::anyhow!("config {}: {e}", path.display()))
    }

    /// Parses TOML text.
    pub fn from_toml(text: &str) -> Result<Self, toml::de::Error> {
        toml::from_str(text)
    }

    /// Replaces the isolator parameters by those of an identified `params.json` (its eight
    /// top-level keys; other keys such as `std_error` are ignored).
    pub fn load_params_json(&mut self, path: &Path) -> anyhow::Result<()> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| anyhow::anyhow!("cannot read parameters {}: {e}", path.display()))?;
        let v: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| anyhow::anyhow!("parameters {}: {e}", path.display()))?;
        let mut arr = [0.0; 8];
        for (slot, key) in arr.iter_mut().zip(mre_model::isolator::PARAM_NAMES) {
            *slot = v.get(key).and_then(|x| x.as_f64()).ok_or_else(|| {
                anyhow::anyhow!("parameters {}: missing number `{key}`", path.display())
            })?;
        }
        self.isolator = IsolatorParams::from_array(arr);
        Ok(())
    }

    /// The structure with `N` floors; errors if the arrays have another length or bad values.
    pub fn building<const N: usize>(&self) -> anyhow::Result<ShearBuilding<f64, N>> {
        let s = &self.structure;
        let arr = |v: &Vec<f64>, what: &str| -> anyhow::Result<[f64; N]> {
            <[f64; N]>::try_from(v.as_slice()).map_err(|_| {
                anyhow::anyhow!(
                    "structure.{what} has {} entries; masses, stiffness and damping must all have {N}",
                    v.len()
                )
            })
        };
        ShearBuilding::new(
            arr(&s.masses, "masses")?,
            arr(&s.stiffness, "stiffness")?,
            arr(&s.damping, "damping")?,
        )
        .map_err(|e| anyhow::anyhow!("structure: {e}"))
    }

    /// The isolator (parameters and limits), validated.
    pub fn isolator(&self) -> anyhow::Result<Isolator<f64>> {
        Isolator::new(self.isolator, self.limits).map_err(|e| anyhow::anyhow!("isolator: {e}"))
    }

    /// The rolling supports carrying the structure.
    pub fn btu(&self, total_mass_kg: f64) -> anyhow::Result<Btu<f64>> {
        Btu::new(self.btu.mu, total_mass_kg * mre_model::G, self.btu.v_eps)
            .map_err(|e| anyhow::anyhow!("btu: {e}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_config_is_the_design_default() {
        let c = Config::from_toml("").unwrap();
        assert_eq!(c, Config::default());
        assert_eq!(c.isolator.k0, 46.82e3);
        assert_eq!(c.sim.dt, 1e-3);
        let b = c.building::<3>().unwrap();
        assert_eq!(b.total_mass(), 90.0);
    }

    #[test]
    fn partial_sections_keep_other_defaults() {
        let c = Config::from_toml("[isolator]\nk0 = 5e4\n[sim]\nts = 0.01\n").unwrap();
        assert_eq!(c.isolator.k0, 5e4);
        assert_eq!(c.isolator.k1, 6.44e3);
        assert_eq!(c.sim.ts, 0.01);
        assert_eq!(c.sim.dt, 1e-3);
    }

    #[test]
    fn unknown_keys_and_bad_values_are_errors() {
        let e = Config::from_toml("[isolator]\nk9 = 1.0\n").unwrap_err();
        assert!(e.to_string().contains("k9"), "{e}");
        let c = Config::from_toml("[structure]\nmasses = [30.0, -30.0, 30.0]\n").unwrap();
        let e = c.building::<3>().unwrap_err();
        assert!(e.to_string().contains("floor mass"), "{e}");
        let c = Config::from_toml("[structure]\nmasses = [30.0, 30.0]\n").unwrap();
        assert!(c
            .building::<3>()
            .unwrap_err()
            .to_string()
            .contains("2 entries"));
        let c = Config::from_toml("[structure]\nmasses = [300.0, 300.0, 300.0]\n").unwrap();
        let b = c.building::<3>().unwrap();
        assert!(c
            .btu(b.total_mass())
            .unwrap_err()
            .to_string()
            .contains("retract"));
    }
}
