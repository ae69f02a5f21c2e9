//! Campaign settings, their presets (`article`, `wide`) and their checks.

use serde::{Deserialize, Serialize};

use super::{held_out_roles, Role};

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
#[non_exhaustive]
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
