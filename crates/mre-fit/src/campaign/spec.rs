//! What a campaign is made of: test specifications (deflection, current, role), the
//! synthesised tests and inverse-model rows, and the whole-test role rule.

use mre_model::IsolatorParams;
use serde::{Deserialize, Serialize};

use super::CampaignSettings;

/// Whole-test roles of `n` tests with `n_val` validation and `n_test` test tests: the
/// `n_val + n_test` held-out tests spread evenly over the list (index ⌊(j + ½)·n/n_held⌋,
/// never index 0), the j-th of them a test test where ⌊(j + 1)·n_test/n_held⌋ steps up
/// (so the two kinds alternate), a validation test otherwise. The campaign assigns its roles
/// with it and the trainer's whole-test split ([`crate::train::data`]) uses it too, so the
/// two agree whenever the counts do. With `n_test = 0` it is the article campaign's rule.
/// Fewer held-out tests come back if they do not fit (callers check the counts).
pub fn held_out_roles(n: usize, n_val: usize, n_test: usize) -> Vec<Role> {
    let mut roles = vec![Role::Train; n];
    let n_held = n_val + n_test;
    if n < 2 || n_held == 0 {
        return roles;
    }
    for j in 0..n_held {
        let k = (((j as f64 + 0.5) * n as f64 / n_held as f64) as usize).clamp(1, n - 1);
        let is_test = (j + 1) * n_test / n_held > j * n_test / n_held;
        roles[k] = if is_test {
            Role::Test
        } else {
            Role::Validation
        };
    }
    roles
}

/// One sine of a deflection: `a·sin(2π f t + φ)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sine {
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// Amplitude, m.
    pub amplitude_m: f64,
    /// Phase, rad.
    pub phase_rad: f64,
}

/// The coil current of a test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum CurrentProfile {
    /// Constant current, A.
    Constant {
        /// Current, A.
        current_a: f64,
    },
    /// Raised cosine between `low_a` and `high_a`:
    /// `I(t) = low + (high − low)·(1 − cos(2π f t + φ))/2`.
    Slow {
        /// Lowest current, A.
        low_a: f64,
        /// Highest current, A.
        high_a: f64,
        /// Frequency, Hz.
        frequency_hz: f64,
        /// Phase, rad.
        phase_rad: f64,
    },
    /// Piecewise-constant random levels: `levels_a[k]` from `start_s[k]` until the next
    /// start (the first start is 0). The bench applies `min(I, I_safe(x(t)))`.
    Steps {
        /// Start of each level, s (increasing, the first 0).
        start_s: Vec<f64>,
        /// The levels, A.
        levels_a: Vec<f64>,
    },
    /// Slow triangle sweep between `low_a` and `high_a` at `frequency_hz`, starting at the
    /// fraction `phase` of a period (0: at `low_a`, rising). The bench applies
    /// `min(I, I_safe(x(t)))`.
    Sweep {
        /// Lowest current, A.
        low_a: f64,
        /// Highest current, A.
        high_a: f64,
        /// Frequency, Hz.
        frequency_hz: f64,
        /// Phase, fraction of a period in [0, 1).
        phase: f64,
    },
}

impl CurrentProfile {
    /// Commanded current at time `t` (s), A (before the safety clamp of
    /// [`clamped_per_sample`](Self::clamped_per_sample) profiles).
    pub fn at(&self, t: f64) -> f64 {
        match self {
            CurrentProfile::Constant { current_a } => *current_a,
            CurrentProfile::Slow {
                low_a,
                high_a,
                frequency_hz,
                phase_rad,
            } => {
                let w = std::f64::consts::TAU * frequency_hz;
                low_a + (high_a - low_a) * 0.5 * (1.0 - (w * t + phase_rad).cos())
            }
            CurrentProfile::Steps { start_s, levels_a } => {
                let k = start_s.partition_point(|&s| s <= t).max(1) - 1;
                levels_a.get(k).copied().unwrap_or(0.0)
            }
            CurrentProfile::Sweep {
                low_a,
                high_a,
                frequency_hz,
                phase,
            } => {
                let u = (frequency_hz * t + phase).rem_euclid(1.0);
                low_a + (high_a - low_a) * (1.0 - (2.0 * u - 1.0).abs())
            }
        }
    }

    /// Highest commanded current of the profile, A.
    pub fn max(&self) -> f64 {
        match self {
            CurrentProfile::Constant { current_a } => *current_a,
            CurrentProfile::Slow { high_a, .. } | CurrentProfile::Sweep { high_a, .. } => *high_a,
            CurrentProfile::Steps { levels_a, .. } => levels_a.iter().fold(0.0, |m, &l| m.max(l)),
        }
    }

    /// Whether the bench applies the safety clamp `min(I, I_safe(x(t)))` sample by sample
    /// (stepped and swept currents), rather than capping the test's deflection so that the
    /// highest current stays safe (constant and slow currents).
    pub fn clamped_per_sample(&self) -> bool {
        matches!(
            self,
            CurrentProfile::Steps { .. } | CurrentProfile::Sweep { .. }
        )
    }
}

/// Whether a test belongs to the training, validation or test part of `inverse.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// Training rows (the first rows of `inverse.csv`).
    Train,
    /// Validation rows: early stopping (after the training rows).
    Validation,
    /// Test rows: looked at once, at the end (the last rows of `inverse.csv`).
    Test,
}

/// What a test is: its deflection, current and noise (written to `campaign.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TestSpec {
    /// Test number (the `test_id` column).
    pub id: usize,
    /// `"harmonic"`, `"multisine"` or `"broadband"`.
    pub kind: String,
    /// The sines of the deflection (one for a harmonic test).
    pub sines: Vec<Sine>,
    /// Peak |deflection|, m: the amplitude of a harmonic test, the sampled peak of a multi-sine.
    pub peak_deflection_m: f64,
    /// The current.
    pub current: CurrentProfile,
    /// Number of samples (rows of `tests.csv`).
    pub samples: usize,
    /// Peak |F| of the noise-free force, N.
    pub force_amplitude_n: f64,
    /// Standard deviation of the force noise, N.
    pub noise_std_n: f64,
    /// Training, validation or test.
    pub role: Role,
}

/// One bench test: sampled signals, SI units. `velocity_mps` is `None` when the file had none.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchTest {
    /// Test identifier (the `test_id` column; any text in a user's file).
    pub id: String,
    /// Time, s.
    pub time_s: Vec<f64>,
    /// Deflection, m.
    pub displacement_m: Vec<f64>,
    /// Velocity, m/s, if measured.
    pub velocity_mps: Option<Vec<f64>>,
    /// Coil current, A.
    pub current_a: Vec<f64>,
    /// Measured force, N.
    pub force_n: Vec<f64>,
}

impl BenchTest {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// Whether the test has no samples.
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }
}

/// One row of the inverse-model data: inputs (x(t), x(t − Ts), v(t), F(t)) → output I(t).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct InverseSample {
    /// Deflection now, m.
    pub x_m: f64,
    /// Deflection one period earlier (same test), m.
    pub x_prev_m: f64,
    /// Velocity, m/s.
    pub v_mps: f64,
    /// Measured force, N.
    pub force_n: f64,
    /// Coil current, A.
    pub current_a: f64,
}

/// A generated campaign.
#[derive(Debug, Clone, PartialEq)]
pub struct Campaign {
    /// Seed it was made with.
    pub seed: u64,
    /// Settings it was made with.
    pub settings: CampaignSettings,
    /// Isolator parameters it was made with.
    pub params: IsolatorParams<f64>,
    /// What each test is.
    pub specs: Vec<TestSpec>,
    /// The tests, in id order.
    pub tests: Vec<BenchTest>,
    /// The inverse-model rows: `settings.train_rows` training rows, then the validation rows,
    /// then the test rows.
    pub inverse: Vec<InverseSample>,
    /// The test (`TestSpec::id`) each row of [`inverse`](Self::inverse) comes from.
    pub inverse_test_ids: Vec<usize>,
}

impl Campaign {
    /// The training rows of [`inverse`](Self::inverse).
    pub fn train(&self) -> &[InverseSample] {
        &self.inverse[..self.settings.train_rows]
    }

    /// The validation (early-stopping) rows of [`inverse`](Self::inverse).
    pub fn validation(&self) -> &[InverseSample] {
        let s = &self.settings;
        &self.inverse[s.train_rows..s.train_rows + s.validation_rows]
    }

    /// The test rows of [`inverse`](Self::inverse) (empty without a test set).
    pub fn test(&self) -> &[InverseSample] {
        let s = &self.settings;
        &self.inverse[s.train_rows + s.validation_rows..]
    }
}
