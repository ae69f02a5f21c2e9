//! The synthetic bench-test campaign (DESIGN §5.2, §5.4): force–displacement tests of the
//! MRE mounts synthesised from the isolator model, for identification and for training the
//! neural-network inverse model.
//!
//! The bench drives the mounts alone (no ball transfer units), so the measured force is
//! `F_MRE(x, v, I)` of [`IsolatorParams::force`] plus Gaussian noise. Two presets
//! ([`CampaignSettings::preset`]):
//!
//! - `article` ([`CampaignSettings::article`], the [`Default`]; DESIGN §5.2): 94 tests,
//!   66,060 training + 7,540 validation = 73,600 rows, no test set. Every test has a
//!   deflection of one sine (harmonic) or a sum of sines (multi-sine), peak 0.5–5 mm,
//!   frequencies 0.5–10 Hz (log-uniform), and a current constant (a grid over 0–6 A) or
//!   slowly varying (a raised cosine between two levels in 0–6 A at 0.1–0.5 Hz).
//! - `wide` ([`CampaignSettings::wide`], `mre-sim campaign`'s default; issue 12): the strokes,
//!   velocities and currents the closed loop visits (El Centro ×1.0: up to 11.3 mm and
//!   0.29 m/s, 0–6 A). 120 tests of 3 s, 96 training + 12 validation (early stopping) + 12
//!   test = 57,600 + 7,200 + 7,200 = 72,000 rows. Peaks 0.5–15 mm (**beyond the 5 mm
//!   identification envelope: the model is extrapolated there**, and `campaign.json` says
//!   so), 0.3–10 Hz, peak velocity at most 0.35 m/s; besides the article's types,
//!   broadband deflections (24 sines, random phases, 1/f amplitudes) and stepped (random
//!   levels held 0.1–1 s) or swept (0–6 A triangle) currents; see [`TestMix::Wide`].
//!
//! Force noise: Gaussian, standard deviation `noise × max|F|` with `max|F|` the peak of the
//! test's noise-free force (so `noise = 0.015` is 1.5 % of the test's force amplitude).
//!
//! Validity rule (DESIGN §2): above about 3.5 A the cubic term is softening and a large stroke
//! would reach negative tangent stiffness. A test with a constant or slow current has its peak
//! deflection capped so that its highest current stays within the safety clamp
//! [`Isolator::safe_current`] at that deflection (tangent stiffness ≥ 0.5·k(0)); with the
//! article's parameters that is about 2.6 mm at 6 A and no cap below about 3.6 A. A stepped or
//! swept current is applied as `min(I, I_safe(x(t)))` sample by sample, as the loop does, so
//! the data show what the loop can ask for at large strokes.
//!
//! Test 0 is always the article's Figure 8 case: harmonic, 4 Hz, 2 mm, 0 A.
//!
//! The inverse-model data set (`inverse.csv`) is made of the same tests, one row per sample
//! after the first (so that `x(t − Ts)` exists), exactly `train_rows + validation_rows +
//! test_rows` rows, the last column `test_id` naming each row's test. Validation and test
//! sets are drawn from the same distribution: whole tests, spread evenly over the test list
//! (whose types and currents cycle) by [`held_out_roles`], are held out and placed after the
//! training rows (validation, then test). Each role's tests share its rows evenly.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use mre_model::{Isolator, IsolatorLimits, IsolatorParams};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Most tests of a campaign (`tests`).
pub const MAX_TESTS: usize = 100_000;
/// Most rows of `inverse.csv` (`train_rows + validation_rows`): 2·10⁷, about 2 GB as text.
pub const MAX_ROWS: usize = 20_000_000;
/// Most sines of a multi-sine deflection.
pub const MAX_MULTISINE: usize = 64;
/// Most sines of a broadband deflection.
pub const MAX_BROADBAND: usize = 256;
/// Most levels of the constant-current grid (`current_max_a / current_step_a`).
pub const MAX_CURRENT_LEVELS: f64 = 100_000.0;

/// Settings of a campaign; every field has a default (DESIGN §5.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CampaignSettings {
    /// Sampling period, s (the control period Ts = 5 ms, DESIGN §3).
    pub ts_s: f64,
    /// Force noise, relative to each test's noise-free force amplitude (1.5 %).
    pub noise: f64,
    /// Number of tests (94: 84 for training, 10 held out for validation).
    pub tests: usize,
    /// Rows of `inverse.csv` for training (article: 66,060).
    pub train_rows: usize,
    /// Rows of `inverse.csv` for validation (article: 7,540).
    pub validation_rows: usize,
    /// Smallest and largest peak deflection, m (0.5–5 mm).
    pub amplitude_m: [f64; 2],
    /// Lowest and highest excitation frequency, Hz (0.5–10 Hz).
    pub frequency_hz: [f64; 2],
    /// Constant-current grid: 0, `current_step_a`, … up to `current_max_a`, A.
    pub current_step_a: f64,
    /// Largest current, A (DESIGN §2: 6 A).
    pub current_max_a: f64,
    /// Frequency range of the slowly varying currents, Hz (0.1–0.5 Hz).
    pub slow_current_hz: [f64; 2],
    /// Number of sines in a multi-sine deflection (3).
    pub multisine_components: usize,
    /// Rows of `inverse.csv` for the test set (placed after the validation rows), looked at
    /// once, at the end (article: 0, no test set; `wide`: 7,200).
    pub test_rows: usize,
    /// Which test types the campaign cycles through (article: harmonic and multi-sine tests
    /// at constant or slowly varying current; `wide`: also broadband deflections and
    /// stepped or swept currents).
    pub mix: TestMix,
    /// Largest peak velocity, m/s: a test whose velocity would exceed it is scaled down
    /// (article: none; `wide`: 0.35 m/s, above the closed loop's peaks).
    pub velocity_max_mps: Option<f64>,
    /// Sines of a broadband deflection (random phases, log-spaced frequencies over
    /// `frequency_hz`, amplitudes ∝ 1/f so that the velocity spectrum is flat); `wide` only.
    pub broadband_components: usize,
    /// Shortest and longest hold of a stepped current, s (0.1–1 s); `wide` only.
    pub step_hold_s: [f64; 2],
    /// Draw each test's peak deflection log-uniformly over `amplitude_m` (more small strokes,
    /// where the loop spends most of its time) instead of uniformly; `wide` only.
    pub amplitude_log_uniform: bool,
}

/// The test types a campaign cycles through.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TestMix {
    /// The article-sized campaign's four types: harmonic/constant, multi-sine/constant,
    /// harmonic/slow, multi-sine/slow.
    #[default]
    Article,
    /// Seven types: harmonic/constant, multi-sine/constant, harmonic/slow, broadband/steps,
    /// broadband/constant, multi-sine/steps, broadband/sweep.
    Wide,
}

/// Names of the campaign presets (`mre-sim campaign --preset`).
pub const PRESETS: [&str; 2] = ["article", "wide"];

impl Default for CampaignSettings {
    fn default() -> Self {
        Self {
            ts_s: 5e-3,
            noise: 0.015,
            tests: 94,
            train_rows: 66_060,
            validation_rows: 7_540,
            amplitude_m: [0.5e-3, 5e-3],
            frequency_hz: [0.5, 10.0],
            current_step_a: 0.5,
            current_max_a: 6.0,
            slow_current_hz: [0.1, 0.5],
            multisine_components: 3,
            test_rows: 0,
            mix: TestMix::Article,
            velocity_max_mps: None,
            broadband_components: 24,
            step_hold_s: [0.1, 1.0],
            amplitude_log_uniform: false,
        }
    }
}

impl CampaignSettings {
    /// The article-sized campaign (DESIGN §5.2; the [`Default`]): 94 tests, 66,060 training
    /// and 7,540 validation rows, strokes 0.5–5 mm, no test set.
    pub fn article() -> Self {
        Self::default()
    }

    /// The campaign that covers where the closed loop goes (issue 12; `mre-sim campaign`'s
    /// default): 120 tests of 3 s (600 rows each), 96 training, 12 validation (early stopping)
    /// and 12 test tests = 57,600 + 7,200 + 7,200 = 72,000 rows. Strokes 0.5–15 mm (beyond
    /// the 5 mm identification envelope: the model is extrapolated there), 0.3–10 Hz, peak
    /// velocity at most 0.35 m/s, currents 0–6 A held constant, slowly varying, stepped
    /// (random levels held 0.1–1 s) or swept (triangle at 0.1–0.5 Hz), broadband deflections
    /// beside harmonic and multi-sine ones. Stepped and swept currents pass through the
    /// safety clamp `min(I, I_safe(x(t)))` sample by sample, as in the loop.
    pub fn wide() -> Self {
        Self {
            tests: 120,
            train_rows: 57_600,
            validation_rows: 7_200,
            test_rows: 7_200,
            amplitude_m: [0.5e-3, 15e-3],
            frequency_hz: [0.3, 10.0],
            mix: TestMix::Wide,
            velocity_max_mps: Some(0.35),
            ..Self::default()
        }
    }

    /// The preset called `name` (one of [`PRESETS`]).
    pub fn preset(name: &str) -> Option<Self> {
        match name {
            "article" => Some(Self::article()),
            "wide" => Some(Self::wide()),
            _ => None,
        }
    }
}

/// Why a campaign cannot be generated.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum CampaignError {
    /// A setting is out of its range.
    #[error("campaign setting `{name}` = {value}: {why}")]
    Setting {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What is required.
        why: &'static str,
    },
    /// The isolator parameters are invalid.
    #[error("isolator parameters")]
    Params(#[source] mre_model::ModelError),
}

impl CampaignSettings {
    /// Checks the settings.
    pub fn validate(&self) -> Result<(), CampaignError> {
        let bad = |name, value, why| Err(CampaignError::Setting { name, value, why });
        if !(self.ts_s.is_finite() && self.ts_s > 0.0) {
            return bad("ts_s", self.ts_s, "must be positive");
        }
        if !(self.noise.is_finite() && (0.0..1.0).contains(&self.noise)) {
            return bad("noise", self.noise, "must lie in [0, 1)");
        }
        if self.tests < 3 {
            return bad("tests", self.tests as f64, "at least 3 tests");
        }
        // Sizes bound the memory before anything is allocated.
        if self.tests > MAX_TESTS {
            return bad("tests", self.tests as f64, "at most 100000 tests");
        }
        match self
            .train_rows
            .checked_add(self.validation_rows)
            .and_then(|n| n.checked_add(self.test_rows))
        {
            Some(n) if n <= MAX_ROWS => {}
            _ => {
                return bad(
                    "train_rows",
                    self.train_rows as f64,
                    "train_rows + validation_rows + test_rows must be at most 20000000",
                )
            }
        }
        if self.broadband_components < 2 || self.broadband_components > MAX_BROADBAND {
            return bad(
                "broadband_components",
                self.broadband_components as f64,
                "must lie in 2..=256",
            );
        }
        let [h0, h1] = self.step_hold_s;
        if !(h0.is_finite() && h1.is_finite() && h0 > 0.0 && h1 >= h0) {
            return bad("step_hold_s", h0, "need 0 < min ≤ max");
        }
        if let Some(v) = self.velocity_max_mps {
            if !(v.is_finite() && v > 0.0) {
                return bad("velocity_max_mps", v, "must be positive");
            }
        }
        if self.multisine_components > MAX_MULTISINE {
            return bad(
                "multisine_components",
                self.multisine_components as f64,
                "at most 64",
            );
        }
        let n_val = self.validation_tests();
        let n_test = self.test_tests();
        if n_val == 0 || n_val + n_test >= self.tests {
            return bad(
                "validation_rows",
                self.validation_rows as f64,
                "must give at least one validation and one training test",
            );
        }
        let roles = held_out_roles(self.tests, n_val, n_test);
        let count = |r: Role| roles.iter().filter(|&&q| q == r).count();
        if count(Role::Validation) != n_val || count(Role::Test) != n_test {
            return bad(
                "tests",
                self.tests as f64,
                "too few tests to spread the validation and test tests among the training ones",
            );
        }
        if self.train_rows < 2 * (self.tests - n_val - n_test)
            || self.validation_rows < 2 * n_val
            || self.test_rows < 2 * n_test
        {
            return bad(
                "train_rows",
                self.train_rows as f64,
                "too few rows per test",
            );
        }
        let [a0, a1] = self.amplitude_m;
        if !(a0.is_finite() && a1.is_finite() && a0 > 0.0 && a1 >= a0) {
            return bad("amplitude_m", a0, "need 0 < min ≤ max");
        }
        let [f0, f1] = self.frequency_hz;
        if !(f0.is_finite() && f1.is_finite() && f0 > 0.0 && f1 >= f0) {
            return bad("frequency_hz", f0, "need 0 < min ≤ max");
        }
        if f1 * self.ts_s >= 0.5 {
            return bad("frequency_hz", f1, "must lie below the Nyquist frequency");
        }
        let [s0, s1] = self.slow_current_hz;
        if !(s0.is_finite() && s1.is_finite() && s0 > 0.0 && s1 >= s0) {
            return bad("slow_current_hz", s0, "need 0 < min ≤ max");
        }
        if !(self.current_max_a.is_finite() && self.current_max_a > 0.0) {
            return bad("current_max_a", self.current_max_a, "must be positive");
        }
        if !(self.current_step_a.is_finite()
            && self.current_step_a > 0.0
            && self.current_step_a <= self.current_max_a)
        {
            return bad(
                "current_step_a",
                self.current_step_a,
                "must lie in (0, current_max_a]",
            );
        }
        if self.current_max_a / self.current_step_a > MAX_CURRENT_LEVELS {
            return bad(
                "current_step_a",
                self.current_step_a,
                "gives more than 100000 current levels",
            );
        }
        if self.multisine_components < 2 {
            return bad(
                "multisine_components",
                self.multisine_components as f64,
                "at least 2",
            );
        }
        Ok(())
    }

    /// Number of whole tests held out for validation: the validation share of the rows,
    /// rounded, at least one.
    pub fn validation_tests(&self) -> usize {
        let total = (self.train_rows + self.validation_rows + self.test_rows) as f64;
        let share = self.validation_rows as f64 / total.max(1.0);
        ((self.tests as f64 * share).round() as usize).max(1)
    }

    /// Number of whole tests in the test set: the test share of the rows, rounded, at least
    /// one if there are test rows, none otherwise.
    pub fn test_tests(&self) -> usize {
        if self.test_rows == 0 {
            return 0;
        }
        let total = (self.train_rows + self.validation_rows + self.test_rows) as f64;
        let share = self.test_rows as f64 / total.max(1.0);
        ((self.tests as f64 * share).round() as usize).max(1)
    }
}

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

/// The limits of a bench test: the device at its own parameters, so the deflection caps follow
/// the nominal clamp (`clamp_uncertainty = 0`). The parameter box of the control-side clamp
/// (issue 25) is a margin for a controller that does not know the device, not part of a test
/// bench; keeping the bench nominal also keeps the shipped campaigns and network reproducible.
pub fn bench_limits() -> IsolatorLimits<f64> {
    IsolatorLimits {
        clamp_uncertainty: 0.0,
        ..IsolatorLimits::default()
    }
}

/// Largest peak deflection (m, at most `cap`) at which `current` (A) stays within the safety
/// clamp, found by bisection on [`Isolator::safe_current`].
fn deflection_cap(iso: &Isolator<f64>, current: f64, cap: f64) -> f64 {
    if iso.safe_current(cap) >= current {
        return cap;
    }
    let (mut lo, mut hi) = (0.0, cap);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if iso.safe_current(mid) >= current {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Standard normal deviate (Box–Muller; the second deviate is discarded for simplicity).
fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

fn log_uniform(rng: &mut ChaCha8Rng, [lo, hi]: [f64; 2]) -> f64 {
    (lo.ln() + (hi.ln() - lo.ln()) * rng.random::<f64>()).exp()
}

fn uniform(rng: &mut ChaCha8Rng, [lo, hi]: [f64; 2]) -> f64 {
    lo + (hi - lo) * rng.random::<f64>()
}

/// Sample counts per test: training, validation and test tests share `train_rows`,
/// `validation_rows` and `test_rows`, each as evenly as possible; one extra sample gives
/// `x(t − Ts)`. Roles from [`held_out_roles`].
fn roles_and_rows(s: &CampaignSettings) -> Vec<(Role, usize)> {
    let n_val = s.validation_tests();
    let n_test = s.test_tests();
    let roles = held_out_roles(s.tests, n_val, n_test);
    let n_train = s.tests - n_val - n_test;
    let share = |total: usize, n: usize, j: usize| total / n + usize::from(j < total % n);
    let (mut jt, mut jv, mut je) = (0, 0, 0);
    roles
        .into_iter()
        .map(|r| {
            let rows = match r {
                Role::Train => {
                    jt += 1;
                    share(s.train_rows, n_train, jt - 1)
                }
                Role::Validation => {
                    jv += 1;
                    share(s.validation_rows, n_val, jv - 1)
                }
                Role::Test => {
                    je += 1;
                    share(s.test_rows, n_test, je - 1)
                }
            };
            (r, rows)
        })
        .collect()
}

/// The deflection and current types of a test.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Harmonic,
    Multisine,
    Broadband,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Drive {
    Constant,
    Slow,
    Steps,
    Sweep,
}

/// The type of test `id`: the article's cycle of four, or the wide cycle of seven (a length
/// prime to the spacing of the held-out tests, so validation and test sets see every type).
fn test_type(mix: TestMix, id: usize) -> (Kind, Drive) {
    use Drive::*;
    use Kind::*;
    if id == 0 {
        return (Harmonic, Constant);
    }
    match mix {
        TestMix::Article => match id % 4 {
            0 => (Harmonic, Constant),
            1 => (Multisine, Constant),
            2 => (Harmonic, Slow),
            _ => (Multisine, Slow),
        },
        TestMix::Wide => match id % 7 {
            0 => (Harmonic, Constant),
            1 => (Multisine, Constant),
            2 => (Harmonic, Slow),
            3 => (Broadband, Steps),
            4 => (Broadband, Constant),
            5 => (Multisine, Steps),
            _ => (Broadband, Sweep),
        },
    }
}

/// Deflection and velocity of a sum of sines at `t`.
fn shape(sines: &[Sine], t: f64) -> (f64, f64) {
    sines.iter().fold((0.0, 0.0), |(x, v), q| {
        let w = std::f64::consts::TAU * q.frequency_hz;
        let ph = w * t + q.phase_rad;
        (
            x + q.amplitude_m * ph.sin(),
            v + q.amplitude_m * w * ph.cos(),
        )
    })
}

/// Generates the campaign for `params` and `seed` (deterministic: ChaCha8).
///
/// Test types cycle as in [`TestMix`]; constant currents cycle through the grid 0, step, …,
/// max. A constant or slow current caps the test's deflection so that its highest current is
/// safe; a stepped or swept current is clamped sample by sample to `I_safe(x(t))`.
pub fn generate(
    settings: &CampaignSettings,
    params: &IsolatorParams<f64>,
    seed: u64,
) -> Result<Campaign, CampaignError> {
    settings.validate()?;
    let iso = Isolator::new(*params, bench_limits()).map_err(CampaignError::Params)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let s = settings;
    let tau = std::f64::consts::TAU;
    let grid: Vec<f64> = {
        let n = (s.current_max_a / s.current_step_a + 1e-9).floor() as usize;
        (0..=n)
            .map(|k| (k as f64 * s.current_step_a).min(s.current_max_a))
            .collect()
    };
    let layout = roles_and_rows(s);
    let mut specs = Vec::with_capacity(s.tests);
    let mut tests = Vec::with_capacity(s.tests);
    let mut n_constant = 0usize;
    for (id, &(role, rows)) in layout.iter().enumerate() {
        let samples = rows + 1;
        let duration = rows as f64 * s.ts_s;
        let (kind, drive) = test_type(s.mix, id);
        let current = match drive {
            _ if id == 0 => CurrentProfile::Constant { current_a: 0.0 },
            Drive::Constant => {
                n_constant += 1;
                CurrentProfile::Constant {
                    current_a: grid[n_constant % grid.len()],
                }
            }
            Drive::Slow => {
                let a = uniform(&mut rng, [0.0, s.current_max_a]);
                let b = uniform(&mut rng, [0.0, s.current_max_a]);
                CurrentProfile::Slow {
                    low_a: a.min(b),
                    high_a: a.max(b),
                    frequency_hz: log_uniform(&mut rng, s.slow_current_hz),
                    phase_rad: uniform(&mut rng, [0.0, tau]),
                }
            }
            Drive::Steps => {
                let (mut start_s, mut levels_a) = (Vec::new(), Vec::new());
                let mut t = 0.0;
                while t <= duration && start_s.len() < samples {
                    start_s.push(t);
                    levels_a.push(uniform(&mut rng, [0.0, s.current_max_a]));
                    t += uniform(&mut rng, s.step_hold_s);
                }
                CurrentProfile::Steps { start_s, levels_a }
            }
            Drive::Sweep => CurrentProfile::Sweep {
                low_a: 0.0,
                high_a: s.current_max_a,
                frequency_hz: log_uniform(&mut rng, s.slow_current_hz),
                phase: uniform(&mut rng, [0.0, 1.0]),
            },
        };
        let target = if id == 0 {
            2e-3
        } else if s.amplitude_log_uniform && s.mix == TestMix::Wide {
            log_uniform(&mut rng, s.amplitude_m)
        } else {
            uniform(&mut rng, s.amplitude_m)
        };
        let peak_target = if current.clamped_per_sample() {
            target
        } else {
            deflection_cap(&iso, current.max(), target)
        };
        let mut sines: Vec<Sine> = if id == 0 {
            vec![Sine {
                frequency_hz: 4.0,
                amplitude_m: 1.0,
                phase_rad: 0.0,
            }]
        } else if kind == Kind::Broadband {
            // Log-spaced frequencies, amplitudes ∝ 1/f (flat velocity spectrum), random phases.
            let m = s.broadband_components;
            let [f0, f1] = s.frequency_hz;
            (0..m)
                .map(|k| {
                    let f = f0 * (f1 / f0).powf(k as f64 / (m - 1) as f64);
                    Sine {
                        frequency_hz: f,
                        amplitude_m: 1.0 / f,
                        phase_rad: uniform(&mut rng, [0.0, tau]),
                    }
                })
                .collect()
        } else {
            let n = if kind == Kind::Multisine {
                s.multisine_components
            } else {
                1
            };
            (0..n)
                .map(|_| Sine {
                    frequency_hz: log_uniform(&mut rng, s.frequency_hz),
                    amplitude_m: uniform(&mut rng, [0.3, 1.0]),
                    phase_rad: if n == 1 {
                        0.0
                    } else {
                        uniform(&mut rng, [0.0, tau])
                    },
                })
                .collect()
        };
        let time: Vec<f64> = (0..samples).map(|k| k as f64 * s.ts_s).collect();
        // Scale so the sampled peak |x| equals the target (for a harmonic test: the amplitude).
        let raw_peak = if sines.len() == 1 {
            sines[0].amplitude_m
        } else {
            time.iter()
                .map(|&t| shape(&sines, t).0.abs())
                .fold(0.0, f64::max)
        };
        let mut scale = peak_target / raw_peak;
        let mut peak = peak_target;
        if let Some(v_max) = s.velocity_max_mps {
            // Then scale down, if need be, so the sampled peak |v| stays within v_max.
            let v_peak = scale
                * if sines.len() == 1 {
                    sines[0].amplitude_m * tau * sines[0].frequency_hz
                } else {
                    time.iter()
                        .map(|&t| shape(&sines, t).1.abs())
                        .fold(0.0, f64::max)
                };
            if v_peak > v_max {
                scale *= v_max / v_peak;
                peak *= v_max / v_peak;
            }
        }
        for q in &mut sines {
            q.amplitude_m *= scale;
        }
        let (mut x, mut v, mut cur, mut f) = (
            Vec::with_capacity(samples),
            Vec::with_capacity(samples),
            Vec::with_capacity(samples),
            Vec::with_capacity(samples),
        );
        let clamp = current.clamped_per_sample();
        for &t in &time {
            let (xi, vi) = shape(&sines, t);
            let mut ii = current.at(t);
            if clamp {
                ii = ii.min(iso.safe_current(xi));
            }
            x.push(xi);
            v.push(vi);
            cur.push(ii);
            f.push(params.force(xi, vi, ii));
        }
        let force_amplitude_n = f.iter().fold(0.0_f64, |m, y| m.max(y.abs()));
        let noise_std_n = s.noise * force_amplitude_n;
        if noise_std_n > 0.0 {
            for y in &mut f {
                *y += noise_std_n * gaussian(&mut rng);
            }
        }
        specs.push(TestSpec {
            id,
            kind: match kind {
                _ if sines.len() == 1 => "harmonic",
                Kind::Broadband => "broadband",
                _ => "multisine",
            }
            .to_string(),
            sines,
            peak_deflection_m: peak,
            current,
            samples,
            force_amplitude_n,
            noise_std_n,
            role,
        });
        tests.push(BenchTest {
            id: id.to_string(),
            time_s: time,
            displacement_m: x,
            velocity_mps: Some(v),
            current_a: cur,
            force_n: f,
        });
    }
    let total = s.train_rows + s.validation_rows + s.test_rows;
    let mut inverse = Vec::with_capacity(total);
    let mut inverse_test_ids = Vec::with_capacity(total);
    for want in [Role::Train, Role::Validation, Role::Test] {
        for (spec, test) in specs.iter().zip(&tests) {
            if spec.role != want {
                continue;
            }
            let v = test.velocity_mps.as_deref().unwrap_or(&[]);
            let x = &test.displacement_m;
            for ((xw, &vk), (&fk, &ik)) in x
                .windows(2)
                .zip(v.iter().skip(1))
                .zip(test.force_n.iter().zip(&test.current_a).skip(1))
            {
                inverse.push(InverseSample {
                    x_m: xw[1],
                    x_prev_m: xw[0],
                    v_mps: vk,
                    force_n: fk,
                    current_a: ik,
                });
                inverse_test_ids.push(spec.id);
            }
        }
    }
    Ok(Campaign {
        seed,
        settings: settings.clone(),
        params: *params,
        specs,
        tests,
        inverse,
        inverse_test_ids,
    })
}

/// Why a data file could not be read or written. Line numbers are 1-based and count the header.
///
/// Convention: the message names the file (and the line where there is one); an underlying
/// error (I/O, JSON) is the [`source`](std::error::Error::source), not repeated in the message.
#[derive(Debug, thiserror::Error)]
pub enum DataError {
    /// The file could not be opened, read or written.
    #[error("{path}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The CSV structure is broken (e.g. a row with the wrong number of fields).
    #[error("{path}, line {line}: {msg}")]
    Csv {
        /// The file.
        path: PathBuf,
        /// Line.
        line: u64,
        /// The CSV reader's message.
        msg: String,
    },
    /// A required column is missing from the header.
    #[error("{path}: missing column `{column}` (header: {header})")]
    MissingColumn {
        /// The file.
        path: PathBuf,
        /// The column.
        column: &'static str,
        /// The header found.
        header: String,
    },
    /// A cell is not a finite number.
    #[error("{path}, line {line}, column `{column}`: `{value}` is not a finite number")]
    BadValue {
        /// The file.
        path: PathBuf,
        /// Line.
        line: u64,
        /// Column.
        column: String,
        /// The cell.
        value: String,
    },
    /// The file has no data rows.
    #[error("{path}: no data rows")]
    Empty {
        /// The file.
        path: PathBuf,
    },
    /// Something wrong with the data as a whole (time not increasing, a test split in two…).
    #[error("{path}, line {line}: {msg}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Line.
        line: u64,
        /// What is wrong.
        msg: String,
    },
    /// A parameters file (JSON or TOML) does not parse.
    #[error("{path}, line {line}, column {column}: {msg}")]
    Syntax {
        /// The file.
        path: PathBuf,
        /// Line (1-based).
        line: usize,
        /// Column (1-based).
        column: usize,
        /// The parser's message.
        msg: String,
    },
    /// A parameters file parses but does not hold isolator parameters (an unknown key, a
    /// value of the wrong type).
    #[error("{path}: isolator parameters: {msg}")]
    Params {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        msg: String,
    },
    /// A JSON file could not be produced.
    #[error("{path}: cannot serialise")]
    Serialize {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: serde_json::Error,
    },
}

/// 1-based (line, column) of byte `offset` in `text` (the whole text if `offset` is past
/// its end or inside a character).
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// A JSON error's message without serde_json's " at line L column C" suffix.
fn json_msg(e: &serde_json::Error) -> String {
    let m = e.to_string();
    let suffix = format!(" at line {} column {}", e.line(), e.column());
    m.strip_suffix(&suffix).map_or(m.clone(), str::to_string)
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> DataError + '_ {
    move |source| DataError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Shortest decimal text that reads back as the same `f64` (deterministic).
fn num(out: &mut String, x: f64) {
    let _ = write!(out, "{x:?}");
}

fn write_text(path: &Path, text: &str) -> Result<(), DataError> {
    let mut f = std::fs::File::create(path).map_err(io_err(path))?;
    f.write_all(text.as_bytes()).map_err(io_err(path))
}

/// Header of `tests.csv`.
pub const TESTS_HEADER: [&str; 6] = [
    "test_id",
    "time_s",
    "displacement_m",
    "velocity_mps",
    "current_a",
    "force_n",
];

/// Header of `inverse.csv`.
pub const INVERSE_HEADER: [&str; 5] = ["x_m", "x_prev_m", "v_mps", "force_n", "current_a"];

/// Writes tests in the `tests.csv` format; a test without velocity gets empty velocity cells.
pub fn write_tests_csv(path: &Path, tests: &[BenchTest]) -> Result<(), DataError> {
    let mut out = String::with_capacity(64 * tests.iter().map(BenchTest::len).sum::<usize>());
    out.push_str(&TESTS_HEADER.join(","));
    out.push('\n');
    for t in tests {
        for k in 0..t.len() {
            out.push_str(&t.id);
            out.push(',');
            num(&mut out, t.time_s[k]);
            out.push(',');
            num(&mut out, t.displacement_m[k]);
            out.push(',');
            if let Some(v) = &t.velocity_mps {
                num(&mut out, v[k]);
            }
            out.push(',');
            num(&mut out, t.current_a[k]);
            out.push(',');
            num(&mut out, t.force_n[k]);
            out.push('\n');
        }
    }
    write_text(path, &out)
}

/// Name of the optional last column of `inverse.csv`: the test each row comes from.
pub const INVERSE_TEST_ID: &str = "test_id";

/// Writes the inverse-model rows in the `inverse.csv` format, without a `test_id` column.
pub fn write_inverse_csv(path: &Path, rows: &[InverseSample]) -> Result<(), DataError> {
    write_inverse_rows(path, rows, None)
}

/// Writes the inverse-model rows in the `inverse.csv` format with the `test_id` of each row
/// as the last column (`test_ids` has one entry per row; missing entries are refused).
pub fn write_inverse_csv_with_ids(
    path: &Path,
    rows: &[InverseSample],
    test_ids: &[usize],
) -> Result<(), DataError> {
    if test_ids.len() != rows.len() {
        return Err(DataError::Invalid {
            path: path.to_path_buf(),
            line: 0,
            msg: format!(
                "{} test ids for {} rows: cannot write the test_id column",
                test_ids.len(),
                rows.len()
            ),
        });
    }
    write_inverse_rows(path, rows, Some(test_ids))
}

fn write_inverse_rows(
    path: &Path,
    rows: &[InverseSample],
    ids: Option<&[usize]>,
) -> Result<(), DataError> {
    let mut out = String::with_capacity(110 * rows.len());
    out.push_str(&INVERSE_HEADER.join(","));
    if ids.is_some() {
        out.push(',');
        out.push_str(INVERSE_TEST_ID);
    }
    out.push('\n');
    for (k, r) in rows.iter().enumerate() {
        for (j, x) in [r.x_m, r.x_prev_m, r.v_mps, r.force_n, r.current_a]
            .into_iter()
            .enumerate()
        {
            if j > 0 {
                out.push(',');
            }
            num(&mut out, x);
        }
        if let Some(id) = ids.and_then(|ids| ids.get(k)) {
            let _ = write!(out, ",{id}");
        }
        out.push('\n');
    }
    write_text(path, &out)
}

/// The `campaign.json` manifest: how the campaign was made and what each test is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Seed.
    pub seed: u64,
    /// Force noise (relative to each test's force amplitude).
    pub noise: f64,
    /// Isolator parameters used (SI).
    pub params: IsolatorParams<f64>,
    /// All settings.
    pub settings: CampaignSettings,
    /// Rows of `inverse.csv` for training (first) and validation (last).
    pub train_rows: usize,
    /// Validation rows.
    pub validation_rows: usize,
    /// Test rows (after the validation rows; 0 without a test set).
    #[serde(default)]
    pub test_rows: usize,
    /// Size and ranges of the campaign, as generated.
    #[serde(default)]
    pub summary: Summary,
    /// What the data do and do not cover (e.g. strokes beyond the identification envelope).
    #[serde(default)]
    pub notes: Vec<String>,
    /// The tests.
    pub tests: Vec<TestSpec>,
}

/// Size and ranges of a generated campaign (written to `campaign.json`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct Summary {
    /// Tests: all, training, validation, test.
    pub tests: [usize; 4],
    /// Rows of `inverse.csv`: all, training, validation, test.
    pub rows: [usize; 4],
    /// Largest |deflection|, m.
    pub max_abs_deflection_m: f64,
    /// Largest |velocity|, m/s.
    pub max_abs_velocity_mps: f64,
    /// Lowest and highest applied current, A.
    pub current_a: [f64; 2],
    /// Largest |measured force|, N.
    pub max_abs_force_n: f64,
    /// Fraction of `inverse.csv` rows with |x| beyond the identification envelope (5 mm).
    pub beyond_envelope_fraction: f64,
    /// Tests by type, `"<deflection>/<current>"`, in first-appearance order.
    pub types: Vec<(String, usize)>,
}

/// The identification envelope of the article's tests, m (DESIGN §2): beyond it the model
/// is extrapolated.
pub const ENVELOPE_M: f64 = 5e-3;

impl Campaign {
    /// The manifest of this campaign.
    pub fn manifest(&self) -> Manifest {
        Manifest {
            seed: self.seed,
            noise: self.settings.noise,
            params: self.params,
            settings: self.settings.clone(),
            train_rows: self.settings.train_rows,
            validation_rows: self.settings.validation_rows,
            test_rows: self.settings.test_rows,
            summary: self.summary(),
            notes: self.notes(),
            tests: self.specs.clone(),
        }
    }

    /// Size and ranges of this campaign.
    pub fn summary(&self) -> Summary {
        let count = |r: Role| self.specs.iter().filter(|s| s.role == r).count();
        let mut sm = Summary {
            tests: [
                self.specs.len(),
                count(Role::Train),
                count(Role::Validation),
                count(Role::Test),
            ],
            rows: [
                self.inverse.len(),
                self.train().len(),
                self.validation().len(),
                self.test().len(),
            ],
            current_a: [f64::INFINITY, f64::NEG_INFINITY],
            ..Summary::default()
        };
        for r in &self.inverse {
            sm.max_abs_deflection_m = sm.max_abs_deflection_m.max(r.x_m.abs());
            sm.max_abs_velocity_mps = sm.max_abs_velocity_mps.max(r.v_mps.abs());
            sm.max_abs_force_n = sm.max_abs_force_n.max(r.force_n.abs());
            sm.current_a = [
                sm.current_a[0].min(r.current_a),
                sm.current_a[1].max(r.current_a),
            ];
        }
        let beyond = self
            .inverse
            .iter()
            .filter(|r| r.x_m.abs() > ENVELOPE_M)
            .count();
        sm.beyond_envelope_fraction = beyond as f64 / self.inverse.len().max(1) as f64;
        for spec in &self.specs {
            let drive = match spec.current {
                CurrentProfile::Constant { .. } => "constant",
                CurrentProfile::Slow { .. } => "slow",
                CurrentProfile::Steps { .. } => "steps",
                CurrentProfile::Sweep { .. } => "sweep",
            };
            let name = format!("{}/{drive}", spec.kind);
            match sm.types.iter_mut().find(|(n, _)| *n == name) {
                Some((_, c)) => *c += 1,
                None => sm.types.push((name, 1)),
            }
        }
        sm
    }

    /// What the campaign's data do and do not cover.
    pub fn notes(&self) -> Vec<String> {
        let sm = self.summary();
        let mut notes = Vec::new();
        if sm.max_abs_deflection_m > ENVELOPE_M {
            notes.push(format!(
                "strokes reach {:.1} mm, beyond the {:.0} mm identification envelope of the article's \
                 bench tests (DESIGN §2): {:.1} % of the inverse.csv rows are an extrapolation of the \
                 isolator model, not measured behaviour",
                1e3 * sm.max_abs_deflection_m,
                1e3 * ENVELOPE_M,
                100.0 * sm.beyond_envelope_fraction
            ));
        }
        if self.specs.iter().any(|s| s.current.clamped_per_sample()) {
            notes.push(
                "stepped and swept currents are applied as min(I, I_safe(x(t))), sample by \
                 sample, as the closed loop's safety clamp does"
                    .into(),
            );
        }
        if self.settings.test_rows == 0 {
            notes.push("no test set: training and validation (early-stopping) rows only".into());
        }
        notes
    }

    /// Writes `tests.csv`, `inverse.csv` and `campaign.json` into `dir` (created if needed).
    pub fn write(&self, dir: &Path) -> Result<(), DataError> {
        std::fs::create_dir_all(dir).map_err(io_err(dir))?;
        write_tests_csv(&dir.join("tests.csv"), &self.tests)?;
        write_inverse_csv_with_ids(
            &dir.join("inverse.csv"),
            &self.inverse,
            &self.inverse_test_ids,
        )?;
        let path = dir.join("campaign.json");
        let json = serde_json::to_string_pretty(&self.manifest()).map_err(|source| {
            DataError::Serialize {
                path: path.clone(),
                source,
            }
        })?;
        write_text(&path, &(json + "\n"))
    }
}

/// A CSV file opened with a header, its column positions looked up by name.
struct Table<R> {
    path: PathBuf,
    reader: csv::Reader<CrlfToLf<R>>,
    header: Vec<String>,
}

/// Reads `inner` with each `\r\n` turned into `\n`: the csv crate counts the lines of CRLF
/// text one short, so errors would name the line above the bad one. A lone `\r` is kept.
struct CrlfToLf<R> {
    inner: std::io::BufReader<R>,
    held_cr: bool,
}

impl<R: std::io::Read> CrlfToLf<R> {
    fn new(inner: R) -> Self {
        Self {
            inner: std::io::BufReader::new(inner),
            held_cr: false,
        }
    }
}

impl<R: std::io::Read> std::io::Read for CrlfToLf<R> {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        use std::io::BufRead as _;
        let mut w = 0;
        while w < out.len() {
            let buf = self.inner.fill_buf()?;
            if buf.is_empty() {
                if self.held_cr {
                    self.held_cr = false;
                    out[w] = b'\r';
                    w += 1;
                }
                break;
            }
            let mut used = 0;
            for &b in buf {
                if w == out.len() {
                    break;
                }
                if self.held_cr {
                    self.held_cr = false;
                    if b != b'\n' {
                        out[w] = b'\r';
                        w += 1;
                        if w == out.len() {
                            break;
                        }
                    }
                }
                used += 1;
                if b == b'\r' {
                    self.held_cr = true;
                } else {
                    out[w] = b;
                    w += 1;
                }
            }
            self.inner.consume(used);
            if w > 0 {
                break;
            }
        }
        Ok(w)
    }
}

impl Table<std::fs::File> {
    fn open(path: &Path) -> Result<Self, DataError> {
        let file = std::fs::File::open(path).map_err(io_err(path))?;
        Table::from_reader(file, path)
    }
}

impl<R: std::io::Read> Table<R> {
    /// Reads the header of CSV text from `rdr`; `path` names the source in errors.
    fn from_reader(rdr: R, path: &Path) -> Result<Self, DataError> {
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .from_reader(CrlfToLf::new(rdr));
        let header = reader
            .headers()
            .map_err(|e| csv_err(path, &e))?
            .iter()
            .map(str::to_string)
            .collect();
        Ok(Self {
            path: path.to_path_buf(),
            reader,
            header,
        })
    }

    fn column(&self, name: &'static str) -> Result<usize, DataError> {
        self.optional(name).ok_or_else(|| DataError::MissingColumn {
            path: self.path.clone(),
            column: name,
            header: self.header.join(","),
        })
    }

    fn optional(&self, name: &str) -> Option<usize> {
        self.header
            .iter()
            .position(|h| h.eq_ignore_ascii_case(name))
    }
}

fn csv_err(path: &Path, e: &csv::Error) -> DataError {
    let line = e.position().map_or(0, csv::Position::line);
    DataError::Csv {
        path: path.to_path_buf(),
        line,
        msg: e.to_string(),
    }
}

fn parse_cell(path: &Path, line: u64, column: &str, cell: &str) -> Result<f64, DataError> {
    match cell.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(DataError::BadValue {
            path: path.to_path_buf(),
            line,
            column: column.to_string(),
            value: cell.to_string(),
        }),
    }
}

/// Reads a file in the `tests.csv` format (any source, not only ours).
///
/// Columns are found by name (any order, case-insensitive; extra columns ignored; `#` starts
/// a comment line). `velocity_mps` may be absent, or empty in some cells: a test with any
/// empty velocity cell gets `velocity_mps = None` (to be estimated from the displacement).
/// Rows of one test must be contiguous with strictly increasing time.
pub fn read_tests_csv(path: &Path) -> Result<Vec<BenchTest>, DataError> {
    tests_rows(Table::open(path)?)
}

/// Parses CSV text in the `tests.csv` format (see [`read_tests_csv`]) from `rdr`; `source`
/// names it in errors.
pub fn parse_tests_csv<R: std::io::Read>(
    rdr: R,
    source: &Path,
) -> Result<Vec<BenchTest>, DataError> {
    tests_rows(Table::from_reader(rdr, source)?)
}

fn tests_rows<R: std::io::Read>(mut table: Table<R>) -> Result<Vec<BenchTest>, DataError> {
    let c_id = table.column("test_id")?;
    let c_t = table.column("time_s")?;
    let c_x = table.column("displacement_m")?;
    let c_v = table.optional("velocity_mps");
    let c_i = table.column("current_a")?;
    let c_f = table.column("force_n")?;
    let mut tests: Vec<BenchTest> = Vec::new();
    let mut has_v: Vec<bool> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    let path = table.path.clone();
    for rec in table.reader.records() {
        let rec = rec.map_err(|e| csv_err(&path, &e))?;
        let line = rec.position().map_or(0, csv::Position::line);
        let cell = |c: usize| rec.get(c).unwrap_or("");
        let get = |c: usize, name: &str| parse_cell(&path, line, name, cell(c));
        let id = cell(c_id);
        if id.is_empty() {
            return Err(DataError::BadValue {
                path,
                line,
                column: "test_id".into(),
                value: String::new(),
            });
        }
        let t = get(c_t, "time_s")?;
        let x = get(c_x, "displacement_m")?;
        let i = get(c_i, "current_a")?;
        let f = get(c_f, "force_n")?;
        let v = match c_v.map(&cell) {
            None | Some("") => None,
            Some(s) => Some(parse_cell(&path, line, "velocity_mps", s)?),
        };
        let new_test = tests.last().is_none_or(|last| last.id != id);
        if new_test {
            if !seen.insert(id.to_string()) {
                return Err(DataError::Invalid {
                    path,
                    line,
                    msg: format!("rows of test `{id}` are not contiguous"),
                });
            }
            tests.push(BenchTest {
                id: id.to_string(),
                time_s: Vec::new(),
                displacement_m: Vec::new(),
                velocity_mps: Some(Vec::new()),
                current_a: Vec::new(),
                force_n: Vec::new(),
            });
            has_v.push(true);
        }
        let (test, hv) = match (tests.last_mut(), has_v.last_mut()) {
            (Some(a), Some(b)) => (a, b),
            _ => unreachable!("a test was pushed above"),
        };
        if let Some(&t_prev) = test.time_s.last() {
            if t <= t_prev {
                return Err(DataError::Invalid {
                    path,
                    line,
                    msg: format!(
                        "time {t} s does not increase in test `{id}` (previous {t_prev} s)"
                    ),
                });
            }
        }
        test.time_s.push(t);
        test.displacement_m.push(x);
        test.current_a.push(i);
        test.force_n.push(f);
        match (v, test.velocity_mps.as_mut()) {
            (Some(v), Some(vs)) => vs.push(v),
            _ => *hv = false,
        }
        if !*hv {
            test.velocity_mps = None;
        }
    }
    if tests.is_empty() {
        return Err(DataError::Empty { path });
    }
    Ok(tests)
}

/// Reads a file in the `inverse.csv` format (columns by name, any order; a `test_id`
/// column, if any, is ignored: see [`read_inverse_csv_with_ids`]).
pub fn read_inverse_csv(path: &Path) -> Result<Vec<InverseSample>, DataError> {
    Ok(inverse_rows(Table::open(path)?)?.0)
}

/// Parses CSV text in the `inverse.csv` format from `rdr`; `source` names it in errors.
pub fn parse_inverse_csv<R: std::io::Read>(
    rdr: R,
    source: &Path,
) -> Result<Vec<InverseSample>, DataError> {
    Ok(inverse_rows(Table::from_reader(rdr, source)?)?.0)
}

/// The rows of an `inverse.csv` file and, if it has a `test_id` column, the test of each
/// row (any non-empty text; an empty cell is an error naming its line). Files without the
/// column (older campaigns, other sources) give `None`.
pub type InverseRows = (Vec<InverseSample>, Option<Vec<String>>);

/// Reads a file in the `inverse.csv` format with its optional `test_id` column.
pub fn read_inverse_csv_with_ids(path: &Path) -> Result<InverseRows, DataError> {
    inverse_rows(Table::open(path)?)
}

/// Parses CSV text in the `inverse.csv` format with its optional `test_id` column.
pub fn parse_inverse_csv_with_ids<R: std::io::Read>(
    rdr: R,
    source: &Path,
) -> Result<InverseRows, DataError> {
    inverse_rows(Table::from_reader(rdr, source)?)
}

fn inverse_rows<R: std::io::Read>(mut table: Table<R>) -> Result<InverseRows, DataError> {
    let c_id = table.optional(INVERSE_TEST_ID);
    let mut ids = c_id.map(|_| Vec::new());
    let cols = [
        table.column("x_m")?,
        table.column("x_prev_m")?,
        table.column("v_mps")?,
        table.column("force_n")?,
        table.column("current_a")?,
    ];
    let path = table.path.clone();
    let mut rows = Vec::new();
    for rec in table.reader.records() {
        let rec = rec.map_err(|e| csv_err(&path, &e))?;
        let line = rec.position().map_or(0, csv::Position::line);
        let mut v = [0.0; 5];
        for (j, &c) in cols.iter().enumerate() {
            v[j] = parse_cell(&path, line, INVERSE_HEADER[j], rec.get(c).unwrap_or(""))?;
        }
        if let (Some(c), Some(ids)) = (c_id, ids.as_mut()) {
            let id = rec.get(c).unwrap_or("");
            if id.is_empty() {
                return Err(DataError::Invalid {
                    path,
                    line,
                    msg: "empty `test_id` cell (every row needs the test it comes from)".into(),
                });
            }
            ids.push(id.to_string());
        }
        rows.push(InverseSample {
            x_m: v[0],
            x_prev_m: v[1],
            v_mps: v[2],
            force_n: v[3],
            current_a: v[4],
        });
    }
    if rows.is_empty() {
        return Err(DataError::Empty { path });
    }
    Ok((rows, ids))
}

/// Keys of an identification result (`params.json`) that are not isolator parameters.
pub const REPORT_KEYS: [&str; 2] = ["std_error", "report"];

/// Reads isolator parameters (SI) from a JSON file (the top level, as written by
/// `mre-sim identify`, whose `std_error` and `report` keys are skipped) or a TOML file
/// (its `[isolator]` table, or the top level if there is none). Missing keys take the
/// article's values; unknown keys are an error.
pub fn read_params_file(path: &Path) -> Result<IsolatorParams<f64>, DataError> {
    let text = std::fs::read_to_string(path).map_err(io_err(path))?;
    parse_params_str(&text, path)
}

/// Parses isolator parameters from the text of a params file (see [`read_params_file`]);
/// `path` names it in errors, and its extension `.toml` selects TOML, else JSON.
pub fn parse_params_str(text: &str, path: &Path) -> Result<IsolatorParams<f64>, DataError> {
    let text = text.to_string();
    let params = |msg: String| DataError::Params {
        path: path.to_path_buf(),
        msg,
    };
    let is_toml = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    if is_toml {
        let mut v: toml::Table = toml::from_str(&text).map_err(|e: toml::de::Error| {
            let (line, column) = e.span().map_or((0, 0), |s| line_col(&text, s.start));
            DataError::Syntax {
                path: path.to_path_buf(),
                line,
                column,
                msg: e.message().to_string(),
            }
        })?;
        let t = match v.remove("isolator") {
            Some(toml::Value::Table(t)) => t,
            Some(_) => return Err(params("`isolator` is not a table".into())),
            None => v,
        };
        toml::Value::Table(t)
            .try_into()
            .map_err(|e: toml::de::Error| params(e.message().to_string()))
    } else {
        let mut v: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| DataError::Syntax {
                path: path.to_path_buf(),
                line: e.line(),
                column: e.column(),
                msg: json_msg(&e),
            })?;
        let obj = v
            .as_object_mut()
            .ok_or_else(|| params("expected a JSON object of isolator parameters".into()))?;
        for k in REPORT_KEYS {
            obj.remove(k);
        }
        serde_json::from_value(v).map_err(|e| params(json_msg(&e)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crlf_becomes_lf_across_any_buffer_split() {
        use std::io::Read as _;
        let text = b"a\r\nb\rc\r\n\r\nd\r";
        for cap in 1..=text.len() {
            let mut r = CrlfToLf {
                inner: std::io::BufReader::with_capacity(cap, &text[..]),
                held_cr: false,
            };
            let mut out = Vec::new();
            // Read through a 1-byte window, the worst split.
            let mut byte = [0u8; 1];
            while r.read(&mut byte).unwrap() == 1 {
                out.push(byte[0]);
            }
            assert_eq!(out, b"a\nb\rc\n\nd\r", "capacity {cap}");
        }
    }

    #[test]
    fn crlf_line_numbers_are_right() {
        let text =
            "time_s,displacement_m,current_a,force_n,test\r\n0,0,0,0,t1\r\n0.005,x,0,0,t1\r\n";
        let mut t = Table::from_reader(text.as_bytes(), Path::new("crlf.csv")).unwrap();
        let rec = t.reader.records().nth(1).unwrap().unwrap();
        assert_eq!(rec.position().unwrap().line(), 3);
    }

    #[test]
    fn cap_matches_safety_clamp_at_six_amps() {
        let iso = Isolator::new(IsolatorParams::default(), bench_limits()).unwrap();
        let x = deflection_cap(&iso, 6.0, 5e-3);
        assert!(x > 2.0e-3 && x < 3.05e-3, "{x}");
        assert!((iso.safe_current(x) - 6.0).abs() < 1e-6);
        assert_eq!(deflection_cap(&iso, 0.0, 5e-3), 5e-3);
    }

    #[test]
    fn layout_rows_add_up() {
        let s = CampaignSettings::default();
        let l = roles_and_rows(&s);
        let tr: usize = l.iter().filter(|r| r.0 == Role::Train).map(|r| r.1).sum();
        let va: usize = l
            .iter()
            .filter(|r| r.0 == Role::Validation)
            .map(|r| r.1)
            .sum();
        assert_eq!((tr, va), (66_060, 7_540));
        assert_eq!(l[0].0, Role::Train);
        assert_eq!(l.iter().filter(|r| r.0 == Role::Validation).count(), 10);
    }
}
