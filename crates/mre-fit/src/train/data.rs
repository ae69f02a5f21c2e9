//! The training data of the inverse model: `inverse.csv` with the columns
//! `x_m, x_prev_m, v_mps, force_n, current_a` (any order, found by header name), read by
//! the one `inverse.csv` parser in [`crate::campaign`].
//!
//! The article's split: the first 66,060 rows train, the rest (7,540 of 73,600) validate;
//! [`TrainSplit`] is the one rule every entry point (CLI, Python, benches) takes its default
//! from.
//!
//! The three-way split by whole tests ([`InverseData::split_by_tests`], issue 12): with a
//! `test_id` column, the distinct tests (in numeric order if every id is an integer, else in
//! order of first appearance) are assigned training, validation (early stopping) and test
//! roles by [`held_out_roles`], the campaign's own rule, so a campaign generated with a test
//! set (`wide`) is split exactly as its `campaign.json` says. A file without `test_id` cannot
//! be split by tests: that is an error asking for the column, not a silent fallback to
//! contiguous blocks (a block boundary can cut a test in two and leak it into both sets).

use std::path::Path;

use mre_control::nn::weights::{DataInfo, INPUT_NAMES, OUTPUT_NAME};

use super::TrainError;
use crate::campaign::{held_out_roles, parse_inverse_csv_with_ids, InverseSample, Role};

/// Training rows in the article's split (DESIGN §5.2).
pub const ARTICLE_TRAIN_ROWS: usize = 66_060;
/// Validation rows in the article's split (DESIGN §5.2).
pub const ARTICLE_VAL_ROWS: usize = 7_540;

/// How the rows are split: the first rows train, the rest validate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TrainSplit {
    /// The article's split (the default): the first 66,060 rows train when the data have
    /// more, otherwise the first 90 % (rounded down), so small data sets train too.
    #[default]
    Article,
    /// The first `n` rows train.
    Rows(usize),
}

impl TrainSplit {
    /// Training rows out of `total` (the split may still be refused by
    /// [`InverseData::split`] when it leaves no training or no validation row).
    pub fn train_rows(self, total: usize) -> usize {
        match self {
            TrainSplit::Article if total > ARTICLE_TRAIN_ROWS => ARTICLE_TRAIN_ROWS,
            TrainSplit::Article => total * 9 / 10,
            TrainSplit::Rows(n) => n,
        }
    }

    /// `Rows(n)` for `Some(n)`, the default for `None` (a command-line or Python option).
    pub fn from_option(rows: Option<usize>) -> Self {
        rows.map_or_else(Self::default, TrainSplit::Rows)
    }
}

/// Rows of the inverse-model data in physical units.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct InverseData {
    /// Inputs per row: x (m), x(t − Ts) (m), v (m/s), MRE force (N).
    pub inputs: Vec<[f64; 4]>,
    /// Coil current of each row (A).
    pub current: Vec<f64>,
    /// The test each row comes from (the `test_id` column), one per row; empty when the data
    /// have no test ids.
    pub test_ids: Vec<String>,
}

/// Shares of the whole tests held out by [`InverseData::split_by_tests`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TestSplit {
    /// Share of the tests for validation (early stopping), rounded, at least one test.
    pub validation: f64,
    /// Share of the tests for the test set, rounded, at least one test.
    pub test: f64,
}

impl Default for TestSplit {
    /// 10 % and 10 %: the `wide` campaign's 12 and 12 of 120 tests.
    fn default() -> Self {
        Self {
            validation: 0.1,
            test: 0.1,
        }
    }
}

/// The three sets of a whole-test split, with the test ids of each.
#[derive(Debug, Clone, PartialEq)]
pub struct ThreeWay {
    /// Training rows.
    pub train: InverseData,
    /// Validation (early-stopping) rows.
    pub validation: InverseData,
    /// Test rows, looked at once, at the end.
    pub test: InverseData,
    /// Distinct test ids of each set (training, validation, test), in the split's order.
    pub ids: [Vec<String>; 3],
}

impl From<&[InverseSample]> for InverseData {
    fn from(rows: &[InverseSample]) -> Self {
        let mut data = InverseData::default();
        for r in rows {
            data.push([r.x_m, r.x_prev_m, r.v_mps, r.force_n], r.current_a);
        }
        data
    }
}

impl InverseData {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.current.len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.current.is_empty()
    }

    /// Appends a row.
    pub fn push(&mut self, input: [f64; 4], current: f64) {
        self.inputs.push(input);
        self.current.push(current);
    }

    /// Splits by `split` (see [`TrainSplit`]).
    pub fn split_by(&self, split: TrainSplit) -> Result<(InverseData, InverseData), TrainError> {
        self.split(split.train_rows(self.len()))
    }

    /// Splits by whole tests into training, validation and test sets (see the module
    /// documentation); needs the `test_id` column and at least three tests; deterministic.
    pub fn split_by_tests(&self, shares: TestSplit) -> Result<ThreeWay, TrainError> {
        if self.test_ids.is_empty() {
            return Err(TrainError::NoTestIds);
        }
        if self.test_ids.len() != self.len() {
            return Err(TrainError::Shape {
                numbers: self.test_ids.len(),
                rows: self.len(),
                inputs: 1,
            });
        }
        let ok = |f: f64| f.is_finite() && f > 0.0 && f < 1.0;
        if !(ok(shares.validation) && ok(shares.test) && shares.validation + shares.test < 1.0) {
            return Err(TrainError::Setting {
                name: "test split",
                why: "the validation and test shares must be positive and add up to less than 1",
            });
        }
        // Distinct ids: numeric order if all are integers, else first appearance.
        let mut distinct: Vec<&str> = Vec::new();
        let mut seen = std::collections::HashSet::new();
        for id in &self.test_ids {
            if seen.insert(id.as_str()) {
                distinct.push(id);
            }
        }
        let numeric: Option<Vec<u64>> = distinct.iter().map(|d| d.parse::<u64>().ok()).collect();
        if let Some(nums) = numeric {
            let mut order: Vec<usize> = (0..distinct.len()).collect();
            order.sort_by_key(|&k| nums[k]);
            distinct = order.into_iter().map(|k| distinct[k]).collect();
        }
        let n = distinct.len();
        let count = |f: f64| ((n as f64 * f).round() as usize).max(1);
        let (n_val, n_test) = (count(shares.validation), count(shares.test));
        let roles = held_out_roles(n, n_val, n_test);
        let got = |r: Role| roles.iter().filter(|&&q| q == r).count();
        if n < 3
            || got(Role::Validation) != n_val
            || got(Role::Test) != n_test
            || got(Role::Train) == 0
        {
            return Err(TrainError::TooFewTests {
                tests: n,
                validation: n_val,
                test: n_test,
            });
        }
        let role_of: std::collections::HashMap<&str, Role> = distinct
            .iter()
            .copied()
            .zip(roles.iter().copied())
            .collect();
        let mut sets: [InverseData; 3] = Default::default();
        for k in 0..self.len() {
            let id = self.test_ids[k].as_str();
            let j = match role_of.get(id) {
                Some(Role::Train) | None => 0,
                Some(Role::Validation) => 1,
                Some(Role::Test) => 2,
            };
            sets[j].push_with_id(self.inputs[k], self.current[k], id);
        }
        let mut ids: [Vec<String>; 3] = Default::default();
        for (d, r) in distinct.iter().zip(&roles) {
            let j = match r {
                Role::Train => 0,
                Role::Validation => 1,
                Role::Test => 2,
            };
            ids[j].push(d.to_string());
        }
        let [train, validation, test] = sets;
        Ok(ThreeWay {
            train,
            validation,
            test,
            ids,
        })
    }

    /// Appends a row with the test it comes from.
    pub fn push_with_id(&mut self, input: [f64; 4], current: f64, test_id: &str) {
        self.push(input, current);
        self.test_ids.push(test_id.to_string());
    }

    /// Splits into the first `n_train` rows and the rest.
    pub fn split(&self, n_train: usize) -> Result<(InverseData, InverseData), TrainError> {
        if n_train == 0 || n_train >= self.len() {
            return Err(TrainError::Split {
                rows: self.len(),
                train_rows: n_train,
            });
        }
        let part = |r: std::ops::Range<usize>| InverseData {
            inputs: self.inputs[r.clone()].to_vec(),
            current: self.current[r.clone()].to_vec(),
            test_ids: self
                .test_ids
                .get(r)
                .map(<[String]>::to_vec)
                .unwrap_or_default(),
        };
        Ok((part(0..n_train), part(n_train..self.len())))
    }

    /// Parses CSV text in the `inverse.csv` format (the parser of
    /// [`crate::campaign::parse_inverse_csv`]); `source` names it in errors.
    pub fn from_csv_reader<R: std::io::Read>(rdr: R, source: &str) -> Result<Self, TrainError> {
        let (rows, ids) = parse_inverse_csv_with_ids(rdr, Path::new(source))?;
        let mut data = Self::from(&rows[..]);
        data.test_ids = ids.unwrap_or_default();
        Ok(data)
    }

    /// Reads an `inverse.csv` file with its provenance (file name, size, sha256), as the
    /// weights file records it: the one loader of the CLI and Python.
    pub fn read_with_info(path: &Path) -> Result<(Self, DataInfo), TrainError> {
        use sha2::{Digest, Sha256};
        let bytes = std::fs::read(path).map_err(|source| crate::campaign::DataError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let data = Self::from_csv_reader(&bytes[..], &path.display().to_string())?;
        let info = DataInfo {
            file: path
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default(),
            bytes: bytes.len() as u64,
            sha256: format!("{:x}", Sha256::digest(&bytes)),
        };
        Ok((data, info))
    }

    /// Reads an `inverse.csv` file.
    pub fn read_csv(path: &Path) -> Result<Self, TrainError> {
        let bytes = std::fs::read(path).map_err(|source| crate::campaign::DataError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_csv_reader(&bytes[..], &path.display().to_string())
    }

    /// Writes the rows as CSV with the standard header (and the `test_id` column when the
    /// rows have test ids).
    pub fn write_csv<W: std::io::Write>(&self, w: W) -> Result<(), TrainError> {
        let mut wtr = csv::Writer::from_writer(w);
        let io = TrainError::WriteCsv;
        let ids = self.test_ids.len() == self.len() && !self.is_empty();
        let id_col = ids.then_some(crate::campaign::INVERSE_TEST_ID);
        wtr.write_record(
            INPUT_NAMES
                .iter()
                .copied()
                .chain([OUTPUT_NAME])
                .chain(id_col),
        )
        .map_err(io)?;
        for (k, (x, i)) in self.inputs.iter().zip(&self.current).enumerate() {
            let mut rec: Vec<String> = [x[0], x[1], x[2], x[3], *i]
                .iter()
                .map(|v| format!("{v:?}"))
                .collect();
            if ids {
                rec.push(self.test_ids[k].clone());
            }
            wtr.write_record(&rec).map_err(io)?;
        }
        wtr.flush().map_err(|e| TrainError::WriteCsv(e.into()))?;
        Ok(())
    }
}
