//! The TOML run configuration: structure, isolator, rolling supports, record, step sizes and
//! controller settings. Every field is optional over the DESIGN defaults; unknown keys are
//! errors. Pure data: the models are built from it on demand, nothing here runs.

use std::path::Path;

use mre_control::registry::ControllersConfig;
use mre_model::{Btu, Isolator, IsolatorLimits, IsolatorParams, ShearBuilding};
use serde::{Deserialize, Serialize};

use crate::error::{toml_error, Error, Result};

pub mod dotted;
pub mod imperfect;
pub mod robust;
pub mod sim;

pub use imperfect::{
    Channel, FaultConfig, FaultKind, PlantBtu, PlantConfig, PlantIsolator, PlantStructure,
    SensorConfig, VelocitySource,
};
pub use robust::{Distribution, RobustConfig};
pub use sim::SimSettings;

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
    /// Target peak ground acceleration (g): the record is scaled to it (then `scale` must
    /// stay 1). Absent: `scale` applies.
    pub pga_g: Option<f64>,
    /// Duration to simulate (s); the whole record when absent.
    pub duration: Option<f64>,
}

impl RecordConfig {
    /// The factor a record is scaled by: `scale`, or with `pga_g` the factor
    /// `factor_for_pga(pga_g)` that brings the record to it (then `scale` must stay 1).
    pub fn scale_factor(&self, factor_for_pga: impl FnOnce(f64) -> Result<f64>) -> Result<f64> {
        match self.pga_g {
            None => Ok(self.scale),
            Some(_) if self.scale != 1.0 => Err(Error::config(
                "record.pga_g",
                "give either a scale factor or a target PGA, not both",
            )),
            Some(target) => factor_for_pga(target),
        }
    }

    /// The duration to simulate (s) of a record `full_s` long: `duration`, at most the
    /// record's, or the whole record when absent.
    pub fn duration_of(&self, full_s: f64) -> Result<f64> {
        match self.duration {
            None => Ok(full_s),
            Some(d) if d.is_finite() && d > 0.0 => Ok(d.min(full_s)),
            Some(d) => Err(Error::config(
                "record.duration",
                format!("must be a positive number of seconds, got {d}"),
            )),
        }
    }
}

impl Default for RecordConfig {
    fn default() -> Self {
        Self {
            name: "elcentro".into(),
            scale: 1.0,
            pga_g: None,
            duration: None,
        }
    }
}

/// The coil of the isolator's electromagnet.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CoilConfig {
    /// Coil resistance (Ω), for the coil energy ∫R·I² dt. Default 2.0 Ω: the article's coil,
    /// 1000 turns of AWG 20 (0.821 mm, 33.3 mΩ/m) at a mean turn of 60 mm, is about 60 m of
    /// wire (DESIGN §10: a few ohms for turns of 50–70 mm).
    pub resistance_ohm: f64,
    /// Time constant L/R of the coil (s): the current follows the command through a
    /// first-order lag. Default 0 (the article's instantaneous current); L is not published,
    /// 10–50 ms is the usual range (DESIGN §10).
    pub tau_s: f64,
    /// Slew-rate limit of the driver (A/s); 0: none.
    pub slew_a_per_s: f64,
}

impl CoilConfig {
    /// Checks the coil dynamics; errors name the key.
    pub fn validate(&self) -> Result<()> {
        for (key, v, what) in [
            ("coil.tau_s", self.tau_s, "a time constant L/R (s)"),
            ("coil.slew_a_per_s", self.slew_a_per_s, "a slew rate (A/s)"),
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
}

impl Default for CoilConfig {
    fn default() -> Self {
        Self {
            resistance_ohm: 2.0,
            tau_s: 0.0,
            slew_a_per_s: 0.0,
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
    /// The coil.
    pub coil: CoilConfig,
    /// Ground motion.
    pub record: RecordConfig,
    /// Step sizes and the divergence stop.
    pub sim: SimSettings,
    /// Controller settings, one table per controller.
    pub controllers: ControllersConfig,
    /// The plant where it differs from the model above (the controllers keep the model).
    pub plant: PlantConfig,
    /// Sensor imperfections (perfect by default).
    pub sensors: SensorConfig,
    /// Faults at given times (none by default).
    pub faults: Vec<FaultConfig>,
    /// Mismatch ranges of `mre-sim robust`.
    pub robust: RobustConfig,
    /// The preview-oracle study (`run|suite --preview-oracle`, never a TOML key): nmpc is
    /// handed the TRUE future ground acceleration before each step (`crate::oracle`).
    #[serde(skip)]
    pub preview_oracle: bool,
}

/// A parameters-file error as this crate's error, with the same message.
fn params_error(e: mre_model::params_file::ParamsFileError) -> Error {
    use mre_model::params_file::ParamsFileError as P;
    match e {
        P::Io { path, source } => Error::Read { path, source },
        P::Syntax {
            path,
            line,
            column,
            message,
        } => Error::Json {
            path,
            line: Some(line),
            column: Some(column),
            message,
        },
        P::Params { path, message } => Error::Params {
            path,
            message: format!("isolator parameters: {message}"),
        },
        other => Error::Params {
            path: other.path().to_path_buf(),
            message: other.to_string(),
        },
    }
}

/// Most floors a structure may have: the const-generic core is instantiated for 1 to
/// [`MAX_FLOORS`](mre_model::MAX_FLOORS) floors.
pub use mre_model::MAX_FLOORS;

impl Config {
    /// Whether the configuration asks for no imperfection of the loop (sensors, coil dynamics
    /// or faults); the plant overrides are apart (they change the plant, not the loop).
    pub fn loop_is_ideal(&self) -> bool {
        self.sensors.is_perfect()
            && self.coil.tau_s == 0.0
            && self.coil.slew_a_per_s == 0.0
            && self.faults.is_empty()
    }

    /// Reads a TOML file; errors name the file, the line and the offending key.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::read(path, e))?;
        Self::from_toml(&text).map_err(|e| toml_error(path, &text, &e))
    }

    /// Parses TOML text (errors carry the span; see [`Config::read`] for located errors).
    pub fn from_toml(text: &str) -> Result<Self, toml::de::Error> {
        toml::from_str(text)
    }

    /// Parses TOML text given under the name `name` (used in errors instead of a path).
    pub fn from_toml_named(text: &str, name: &str) -> Result<Self> {
        Self::from_toml(text).map_err(|e| toml_error(Path::new(name), text, &e))
    }

    /// Replaces the isolator parameters by those of an identified `params.json` (all eight
    /// parameters; `std_error` and `report` skipped) or of a TOML file's `[isolator]` table,
    /// read by the reader `mre-sim campaign --params` uses too
    /// ([`mre_model::params_file`], whose rules say what is refused).
    pub fn load_params_json(&mut self, path: &Path) -> Result<()> {
        self.isolator = mre_model::params_file::read_params_file(path).map_err(params_error)?;
        Ok(())
    }

    /// As [`load_params_json`](Self::load_params_json), from the file's text; `path` names
    /// it in errors and its extension (`.toml`) chooses the format.
    pub fn set_params_json(&mut self, text: &str, path: &Path) -> Result<()> {
        self.isolator =
            mre_model::params_file::parse_params_str(text, path).map_err(params_error)?;
        Ok(())
    }

    /// Number of floors of the structure: the common length of `masses`, `stiffness` and
    /// `damping`, from 1 to [`MAX_FLOORS`].
    pub fn floors(&self) -> Result<usize> {
        let s = &self.structure;
        let n = s.masses.len();
        for (key, len) in [
            ("structure.stiffness", s.stiffness.len()),
            ("structure.damping", s.damping.len()),
        ] {
            if len != n {
                return Err(Error::config(
                    key,
                    format!(
                        "has {len} entries; masses, stiffness and damping must all have one \
                         per floor (masses has {n})"
                    ),
                ));
            }
        }
        if !(1..=MAX_FLOORS).contains(&n) {
            return Err(Error::config(
                "structure.masses",
                format!("has {n} entries; a structure has 1 to {MAX_FLOORS} floors"),
            ));
        }
        Ok(n)
    }

    /// The structure with `N` floors; errors if the arrays have another length or bad values.
    pub fn building<const N: usize>(&self) -> Result<ShearBuilding<f64, N>> {
        let s = &self.structure;
        let arr = |v: &Vec<f64>, what: &str| -> Result<[f64; N]> {
            <[f64; N]>::try_from(v.as_slice()).map_err(|_| {
                Error::config(
                    format!("structure.{what}"),
                    format!(
                        "has {} entries; masses, stiffness and damping must all have {N}",
                        v.len()
                    ),
                )
            })
        };
        ShearBuilding::new(
            arr(&s.masses, "masses")?,
            arr(&s.stiffness, "stiffness")?,
            arr(&s.damping, "damping")?,
        )
        .map_err(|source| Error::Model {
            section: "structure",
            source,
        })
    }

    /// The isolator (parameters and limits), validated.
    pub fn isolator(&self) -> Result<Isolator<f64>> {
        Isolator::new(self.isolator, self.limits).map_err(|source| Error::Model {
            section: "isolator",
            source,
        })
    }

    /// The rolling supports carrying the structure.
    pub fn btu(&self, total_mass_kg: f64) -> Result<Btu<f64>> {
        Btu::new(self.btu.mu, total_mass_kg * mre_model::G, self.btu.v_eps).map_err(|source| {
            Error::Model {
                section: "btu",
                source,
            }
        })
    }

    /// Sets one value by its dotted key, e.g. `("record.scale", 0.5)` or
    /// `("controllers.passive.current_a", 3.0)`, with the same checks as a TOML file
    /// (unknown keys and wrong types are errors naming the key).
    pub fn set(&mut self, key: &str, value: impl Into<toml::Value>) -> Result<()> {
        let value: toml::Value = value.into();
        let mut tree = toml::Value::try_from(&*self)
            .map_err(|e| Error::config(key, format!("cannot represent the configuration: {e}")))?;
        let root = tree
            .as_table_mut()
            .ok_or_else(|| Error::config(key, "the configuration is not a table"))?;
        dotted::set_dotted(root, key, value).map_err(|m| Error::config(key, m))?;
        let cfg: Config = tree
            .try_into()
            .map_err(|e: toml::de::Error| Error::config(key, e.message().trim().to_string()))?;
        *self = cfg;
        Ok(())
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
        assert!(crate::error::report(&e).contains("floor mass"), "{e}");
        let c = Config::from_toml("[structure]\nmasses = [30.0, 30.0]\n").unwrap();
        assert!(c
            .building::<3>()
            .unwrap_err()
            .to_string()
            .contains("2 entries"));
        let c = Config::from_toml("[structure]\nmasses = [300.0, 300.0, 300.0]\n").unwrap();
        let b = c.building::<3>().unwrap();
        let e = c.btu(b.total_mass()).unwrap_err();
        assert!(crate::error::report(&e).contains("retract"), "{e}");
    }

    #[test]
    fn floors_are_counted_and_bounded() {
        assert_eq!(Config::default().floors().unwrap(), 3);
        let c = Config::from_toml(
            "[structure]\nmasses = [30.0]\nstiffness = [2e5]\ndamping = [200.0]\n",
        )
        .unwrap();
        assert_eq!(c.floors().unwrap(), 1);
        let c = Config::from_toml("[structure]\nmasses = [30.0, 30.0]\n").unwrap();
        let e = c.floors().unwrap_err();
        assert!(e.to_string().starts_with("structure.stiffness"), "{e}");
        let seven = "[structure]\nmasses = [1.0,1.0,1.0,1.0,1.0,1.0,1.0]\n\
                     stiffness = [1.0,1.0,1.0,1.0,1.0,1.0,1.0]\n\
                     damping = [1.0,1.0,1.0,1.0,1.0,1.0,1.0]\n";
        let e = Config::from_toml(seven).unwrap().floors().unwrap_err();
        assert!(e.to_string().contains("1 to 6 floors"), "{e}");
    }

    #[test]
    fn set_checks_keys_and_types() {
        let mut c = Config::default();
        c.set("record.scale", 0.5).unwrap();
        c.set("controllers.passive.current_a", 3).unwrap();
        assert_eq!(c.record.scale, 0.5);
        assert_eq!(c.controllers.passive.current_a, 3.0);
        let e = c.set("record.scael", 0.5).unwrap_err();
        assert!(e.to_string().contains("scael"), "{e}");
        let e = c.set("sim.dt", "fast").unwrap_err();
        assert!(e.to_string().starts_with("sim.dt"), "{e}");
        assert_eq!(
            c.sim.dt, 1e-3,
            "a refused value leaves the config as it was"
        );
    }

    #[test]
    fn toml_errors_carry_line_and_column() {
        let text = "[sim]\ndt = 0.001\nts = \"fast\"\n";
        let err = toml::from_str::<Config>(text).unwrap_err();
        let e = crate::error::toml_error(std::path::Path::new("my.toml"), text, &err);
        match &e {
            crate::error::Error::ConfigFile { line, column, .. } => {
                assert_eq!(*line, Some(3));
                assert_eq!(*column, Some(6));
            }
            other => panic!("{other:?}"),
        }
        assert!(
            e.to_string().starts_with("my.toml, line 3, column 6: "),
            "{e}"
        );
    }
}
