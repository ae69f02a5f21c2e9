//! Writers of `tests.csv`, `inverse.csv` and `campaign.json`, and the manifest's summary.

use std::fmt::Write as _;
use std::path::Path;

use mre_model::IsolatorParams;
use serde::{Deserialize, Serialize};

use super::{io_err, num, write_text, DataError};
use crate::campaign::*;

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
