//! The weights file (JSON, `std`): architecture, parameters, normalisation, the range of each
//! input seen in training, and the training metadata.
//!
//! Loading checks the architecture, every array's shape and every number's finiteness, and
//! names what is wrong. JSON has no NaN: `serde_json` writes a NaN as `null`, which fails to
//! load as a number.

use std::fmt;
use std::path::{Path, PathBuf};

use mre_model::{Isolator, Real};
use serde::{Deserialize, Serialize};

use super::mlp::{check_finite, check_minmax, MlpParams};
use super::nn_inverse::{NnInverse, NN_INPUTS};
use super::NnError;

/// The value of [`NnWeights::format`].
pub const FORMAT: &str = "mre-nn-inverse/1";
/// Input names in order, as in the training CSV.
pub const INPUT_NAMES: [&str; NN_INPUTS] = ["x_m", "x_prev_m", "v_mps", "force_n"];
/// Output name, as in the training CSV.
pub const OUTPUT_NAME: &str = "current_a";

/// A trained network as stored on disk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NnWeights {
    /// File format tag, [`FORMAT`].
    pub format: String,
    /// Layer sizes and activations.
    pub architecture: Architecture,
    /// Min/max scaling of inputs and output to [−1, 1].
    pub normalisation: Normalisation,
    /// The range of each input seen in training; the inverse clamps its inputs to it.
    pub training_range: InputRange,
    /// Weights and biases.
    pub layers: Layers,
    /// How the network was trained and how well it does.
    pub training: TrainingMeta,
}

/// Layer sizes and activations: `inputs → hidden (tanh) → outputs (linear)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Architecture {
    /// Number of inputs (4).
    pub inputs: usize,
    /// Number of hidden units (50 in the article).
    pub hidden: usize,
    /// Number of outputs (1).
    pub outputs: usize,
    /// Hidden activation, `"tanh"`.
    pub hidden_activation: String,
    /// Output activation, `"linear"`.
    pub output_activation: String,
    /// Names of the inputs, in order (with units), e.g. `"x_m"`.
    pub input_names: Vec<String>,
    /// Name of the output (with unit), `"current_a"`.
    pub output_name: String,
    /// Control period Ts between `x` and `x_prev`, s.
    pub sample_period_s: f64,
}

/// `mapminmax`-like scaling: `xn = 2 (x − min)/(max − min) − 1`, the same for the output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Normalisation {
    /// Scaling kind, `"mapminmax"`.
    pub kind: String,
    /// Physical value of each input mapped to −1.
    pub input_min: Vec<f64>,
    /// Physical value of each input mapped to +1.
    pub input_max: Vec<f64>,
    /// Physical output for a network output of −1.
    pub output_min: f64,
    /// Physical output for a network output of +1.
    pub output_max: f64,
}

/// Per-input minimum and maximum.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputRange {
    /// Minimum of each input.
    pub min: Vec<f64>,
    /// Maximum of each input.
    pub max: Vec<f64>,
}

/// Weights and biases, on normalised inputs and output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Layers {
    /// Hidden weights, `hidden` rows of `inputs` numbers.
    pub w1: Vec<Vec<f64>>,
    /// Hidden biases, `hidden` numbers.
    pub b1: Vec<f64>,
    /// Output weights, `hidden` numbers.
    pub w2: Vec<f64>,
    /// Output bias.
    pub b2: f64,
}

/// Training metadata (informative: loading does not depend on it).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct TrainingMeta {
    /// Algorithm, e.g. `"levenberg-marquardt"`.
    pub algorithm: String,
    /// Seed of the weight initialisation.
    pub seed: u64,
    /// Epochs run.
    pub epochs: u32,
    /// Epoch of the best validation error (the weights stored).
    pub best_epoch: u32,
    /// Why training stopped.
    pub stop_reason: String,
    /// Final damping μ.
    pub mu_final: f64,
    /// Training samples.
    pub train_samples: usize,
    /// Validation samples.
    pub val_samples: usize,
    /// Mean squared error of the current on the training set, A².
    pub train_mse_a2: f64,
    /// Mean squared error of the current on the validation set, A².
    pub val_mse_a2: f64,
    /// Coefficient of determination of the current, training set (none if the current is
    /// constant there).
    pub train_r2: Option<f64>,
    /// Coefficient of determination of the current, validation set.
    pub val_r2: Option<f64>,
    /// The training data file.
    pub data: DataInfo,
    /// Force error on the validation set, network vs analytic inverse.
    pub force_error: Option<ForceErrorMeta>,
    /// The test set of a whole-test three-way split, looked at once, at the end (absent for
    /// a two-way split; added in issue 12, older files load without it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub test: Option<TestSetMeta>,
    /// How the stored network was chosen among several seeds (absent for one seed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub selection: Option<SeedSelection>,
}

/// The test set of a whole-test split and the stored network's figures on it.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct TestSetMeta {
    /// How the data were split.
    pub split: String,
    /// Test ids of the validation (early-stopping) set.
    pub validation_tests: Vec<String>,
    /// Test ids of the test set.
    pub test_tests: Vec<String>,
    /// Test samples.
    pub samples: usize,
    /// Mean squared error of the current on the test set, A².
    pub mse_a2: f64,
    /// Coefficient of determination of the current on the test set.
    pub r2: Option<f64>,
    /// Force error on the test set, network vs analytic inverse.
    pub force_error: ForceErrorMeta,
}

/// The seeds trained and the one stored.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct SeedSelection {
    /// The rule, e.g. lowest validation (early-stopping) MSE of the current.
    pub rule: String,
    /// The seed stored.
    pub chosen_seed: u64,
    /// Every seed's figures.
    pub seeds: Vec<SeedFigures>,
}

/// One seed's training outcome and figures.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct SeedFigures {
    /// Seed of the weight initialisation.
    pub seed: u64,
    /// Epochs run.
    pub epochs: u32,
    /// Epoch of the best validation error.
    pub best_epoch: u32,
    /// Why training stopped.
    pub stop_reason: String,
    /// Validation (early-stopping) MSE of the current, A².
    pub val_mse_a2: f64,
    /// Validation R² of the current.
    pub val_r2: Option<f64>,
    /// Test-set MSE of the current, A².
    pub test_mse_a2: f64,
    /// Test-set R² of the current.
    pub test_r2: Option<f64>,
    /// Force error on the test set, network vs analytic inverse.
    pub test_force_error: ForceErrorMeta,
}

/// Identifies the training data.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct DataInfo {
    /// File name (without directories).
    pub file: String,
    /// Size, bytes.
    pub bytes: u64,
    /// SHA-256 of the file, hex.
    pub sha256: String,
}

/// The MRE force produced by each inverse's (clamped) current vs the wanted force, on the
/// validation set, N.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct ForceErrorMeta {
    /// RMS force error of the network, N.
    pub nn_rms_n: f64,
    /// Peak force error of the network, N.
    pub nn_peak_n: f64,
    /// RMS force error of the analytic inverse, N.
    pub analytic_rms_n: f64,
    /// Peak force error of the analytic inverse, N.
    pub analytic_peak_n: f64,
    /// R² of the analytic inverse's current against the data's current (for comparison with
    /// the network's validation R²: the current is poorly determined where the force barely
    /// depends on it), if defined.
    pub analytic_current_r2: Option<f64>,
    /// MSE of the analytic inverse's current against the data's current, A².
    pub analytic_current_mse_a2: f64,
    /// RMS of the wanted force itself, N (for scale).
    pub force_rms_n: f64,
    /// Fraction of validation steps with an input outside the training range.
    pub nn_out_of_range_fraction: f64,
    /// Fraction of validation steps where the safety clamp lowered the network's current.
    pub nn_clamped_fraction: f64,
}

/// Why a weights file could not be loaded.
#[derive(Debug)]
#[non_exhaustive]
pub enum LoadError {
    /// The file could not be read.
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The text is not a weights file (syntax, a missing field, `null` for a number, …).
    Json {
        /// The file, if loaded from one.
        path: Option<PathBuf>,
        /// The cause, with line and column.
        source: serde_json::Error,
    },
    /// The file parses but the network it describes is not valid.
    Invalid {
        /// The file, if loaded from one.
        path: Option<PathBuf>,
        /// What is wrong.
        source: NnError,
    },
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let at = |p: &Option<PathBuf>| match p {
            Some(p) => format!("{}: ", p.display()),
            None => String::new(),
        };
        match self {
            LoadError::Io { path, source } => {
                write!(f, "cannot read weights file {}: {source}", path.display())
            }
            LoadError::Json { path, source } => {
                write!(f, "{}not a valid weights file: {source}", at(path))
            }
            LoadError::Invalid { path, source } => {
                write!(f, "{}invalid network: {source}", at(path))
            }
        }
    }
}

impl std::error::Error for LoadError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            LoadError::Io { source, .. } => Some(source),
            LoadError::Json { source, .. } => Some(source),
            LoadError::Invalid { source, .. } => Some(source),
        }
    }
}

fn shape(what: &'static str, expected: usize, got: usize) -> Result<(), NnError> {
    if expected == got {
        Ok(())
    } else {
        Err(NnError::Shape {
            what,
            expected,
            got,
        })
    }
}

fn fixed<const N: usize>(what: &'static str, v: &[f64]) -> Result<[f64; N], NnError> {
    shape(what, N, v.len())?;
    let mut a = [0.0; N];
    a.copy_from_slice(v);
    Ok(a)
}

impl NnWeights {
    /// Parses and validates a weights file's text.
    pub fn from_json_str(text: &str) -> Result<Self, LoadError> {
        let w: Self =
            serde_json::from_str(text).map_err(|source| LoadError::Json { path: None, source })?;
        w.validate()
            .map_err(|source| LoadError::Invalid { path: None, source })?;
        Ok(w)
    }

    /// Reads, parses and validates a weights file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, LoadError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| LoadError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_json_str(&text).map_err(|e| match e {
            LoadError::Json { source, .. } => LoadError::Json {
                path: Some(path.to_path_buf()),
                source,
            },
            LoadError::Invalid { source, .. } => LoadError::Invalid {
                path: Some(path.to_path_buf()),
                source,
            },
            other => other,
        })
    }

    /// The file as pretty JSON (the form written to disk), with a final newline.
    pub fn to_json_string(&self) -> String {
        // Serialising plain structs of numbers and strings cannot fail.
        let mut s = serde_json::to_string_pretty(self).unwrap_or_default();
        s.push('\n');
        s
    }

    /// Checks the format tag, architecture, shapes, finiteness and ranges.
    pub fn validate(&self) -> Result<(), NnError> {
        if self.format != FORMAT {
            return Err(NnError::Unsupported {
                what: "format",
                expected: FORMAT,
            });
        }
        let a = &self.architecture;
        shape("architecture.inputs", NN_INPUTS, a.inputs)?;
        shape("architecture.outputs", 1, a.outputs)?;
        if a.hidden == 0 {
            return Err(NnError::Shape {
                what: "architecture.hidden (at least 1)",
                expected: 1,
                got: 0,
            });
        }
        if a.hidden_activation != "tanh" {
            return Err(NnError::Unsupported {
                what: "architecture.hidden_activation",
                expected: "\"tanh\"",
            });
        }
        if a.output_activation != "linear" {
            return Err(NnError::Unsupported {
                what: "architecture.output_activation",
                expected: "\"linear\"",
            });
        }
        shape("architecture.input_names", NN_INPUTS, a.input_names.len())?;
        if !(a.sample_period_s.is_finite() && a.sample_period_s > 0.0) {
            return Err(NnError::EmptyRange {
                what: "architecture.sample_period_s (must be > 0)",
                index: 0,
                lo: 0.0,
                hi: a.sample_period_s,
            });
        }
        let n = &self.normalisation;
        if n.kind != "mapminmax" {
            return Err(NnError::Unsupported {
                what: "normalisation.kind",
                expected: "\"mapminmax\"",
            });
        }
        shape("normalisation.input_min", NN_INPUTS, n.input_min.len())?;
        shape("normalisation.input_max", NN_INPUTS, n.input_max.len())?;
        let r = &self.training_range;
        shape("training_range.min", NN_INPUTS, r.min.len())?;
        shape("training_range.max", NN_INPUTS, r.max.len())?;
        for i in 0..NN_INPUTS {
            if !r.min[i].is_finite() {
                return Err(NnError::NotFinite {
                    what: "training_range.min",
                    index: i,
                    sub: None,
                });
            }
            if !r.max[i].is_finite() {
                return Err(NnError::NotFinite {
                    what: "training_range.max",
                    index: i,
                    sub: None,
                });
            }
            if r.max[i] < r.min[i] {
                return Err(NnError::EmptyRange {
                    what: "training_range",
                    index: i,
                    lo: r.min[i],
                    hi: r.max[i],
                });
            }
        }
        let l = &self.layers;
        shape("layers.w1 rows (hidden)", a.hidden, l.w1.len())?;
        for (h, row) in l.w1.iter().enumerate() {
            shape("layers.w1 row length (inputs)", NN_INPUTS, row.len())?;
            if let Some(i) = row.iter().position(|w| !w.is_finite()) {
                return Err(NnError::NotFinite {
                    what: "layers.w1",
                    index: h,
                    sub: Some(i),
                });
            }
        }
        shape("layers.b1 (hidden)", a.hidden, l.b1.len())?;
        shape("layers.w2 (hidden)", a.hidden, l.w2.len())?;
        for (what, v) in [
            ("layers.b1", &l.b1[..]),
            ("layers.w2", &l.w2[..]),
            ("layers.b2", core::slice::from_ref(&l.b2)),
            ("normalisation.input_min", &n.input_min[..]),
            ("normalisation.input_max", &n.input_max[..]),
            (
                "normalisation.output_min",
                core::slice::from_ref(&n.output_min),
            ),
            (
                "normalisation.output_max",
                core::slice::from_ref(&n.output_max),
            ),
        ] {
            check_finite(what, v)?;
        }
        // Lengths were checked above, so the pairs cover all NN_INPUTS inputs.
        check_minmax(
            ["normalisation.input", "normalisation.output"],
            &n.input_min,
            &n.input_max,
            n.output_min,
            n.output_max,
        )
    }

    /// The fixed-size parameters for a network of `H` hidden units (checked against the file).
    pub fn to_params<const H: usize>(&self) -> Result<MlpParams<NN_INPUTS, H>, NnError> {
        self.validate()?;
        shape("architecture.hidden", H, self.architecture.hidden)?;
        let l = &self.layers;
        let mut w1 = [[0.0; NN_INPUTS]; H];
        for (dst, src) in w1.iter_mut().zip(l.w1.iter()) {
            *dst = fixed("layers.w1 row", src)?;
        }
        let n = &self.normalisation;
        Ok(MlpParams {
            w1,
            b1: fixed("layers.b1", &l.b1)?,
            w2: fixed("layers.w2", &l.w2)?,
            b2: l.b2,
            input_min: fixed("normalisation.input_min", &n.input_min)?,
            input_max: fixed("normalisation.input_max", &n.input_max)?,
            output_min: n.output_min,
            output_max: n.output_max,
        })
    }

    /// The training range as fixed arrays `(min, max)`.
    pub fn training_range_arrays(&self) -> Result<([f64; NN_INPUTS], [f64; NN_INPUTS]), NnError> {
        Ok((
            fixed("training_range.min", &self.training_range.min)?,
            fixed("training_range.max", &self.training_range.max)?,
        ))
    }

    /// The inverse model this file describes, with `H` hidden units and the given isolator.
    pub fn to_inverse<T: Real, const H: usize>(
        &self,
        isolator: Isolator<T>,
    ) -> Result<NnInverse<T, H>, NnError> {
        let p = self.to_params::<H>()?;
        let (lo, hi) = self.training_range_arrays()?;
        NnInverse::new(&p, lo, hi, isolator)
    }
}

impl<T: Real> NnInverse<T, 50> {
    /// Loads the 4-50-1 network from a weights file, with the given isolator.
    pub fn load(path: impl AsRef<Path>, isolator: Isolator<T>) -> Result<Self, LoadError> {
        let path = path.as_ref();
        let w = NnWeights::load(path)?;
        w.to_inverse(isolator).map_err(|source| LoadError::Invalid {
            path: Some(path.to_path_buf()),
            source,
        })
    }
}
