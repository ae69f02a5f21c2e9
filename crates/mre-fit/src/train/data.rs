//! The training data of the inverse model: `inverse.csv` with the columns
//! `x_m, x_prev_m, v_mps, force_n, current_a` (any order, found by header name), read by
//! the one `inverse.csv` parser in [`crate::campaign`].
//!
//! The article's split: the first 66,060 rows train, the rest (7,540 of 73,600) validate;
//! [`TrainSplit`] is the one rule every entry point (CLI, Python, benches) takes its default
//! from.

use std::path::Path;

use mre_control::nn::weights::{DataInfo, INPUT_NAMES, OUTPUT_NAME};

use super::TrainError;
use crate::campaign::{parse_inverse_csv, read_inverse_csv, InverseSample};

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
            current: self.current[r].to_vec(),
        };
        Ok((part(0..n_train), part(n_train..self.len())))
    }

    /// Parses CSV text in the `inverse.csv` format (the parser of
    /// [`crate::campaign::parse_inverse_csv`]); `source` names it in errors.
    pub fn from_csv_reader<R: std::io::Read>(rdr: R, source: &str) -> Result<Self, TrainError> {
        let rows = parse_inverse_csv(rdr, Path::new(source))?;
        Ok(Self::from(&rows[..]))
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
        Ok(Self::from(&read_inverse_csv(path)?[..]))
    }

    /// Writes the rows as CSV with the standard header.
    pub fn write_csv<W: std::io::Write>(&self, w: W) -> Result<(), TrainError> {
        let mut wtr = csv::Writer::from_writer(w);
        let io = TrainError::WriteCsv;
        wtr.write_record(INPUT_NAMES.iter().chain([OUTPUT_NAME].iter()))
            .map_err(io)?;
        for (x, i) in self.inputs.iter().zip(&self.current) {
            let rec = [x[0], x[1], x[2], x[3], *i].map(|v| format!("{v:?}"));
            wtr.write_record(&rec).map_err(io)?;
        }
        wtr.flush().map_err(|e| TrainError::WriteCsv(e.into()))?;
        Ok(())
    }
}
