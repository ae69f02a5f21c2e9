//! The campaign's files: the error type of every reader and writer, and shared helpers.
//! Writers ([`write`]): `tests.csv`, `inverse.csv`, `campaign.json`; readers ([`read`]):
//! `tests.csv`, `inverse.csv`; isolator parameters ([`params`]): `params.json` or TOML.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

pub mod params;
pub mod read;
pub mod write;

/// Why a data file could not be read or written. Line numbers are 1-based and count the header.
///
/// Convention: the message names the file (and the line where there is one); an underlying
/// error (I/O, JSON) is the [`source`](std::error::Error::source), not repeated in the message.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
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
    /// A parameters file (`params.json` or TOML) that cannot be used: unreadable, not
    /// parsing, or not holding isolator parameters (the message names the key).
    #[error(transparent)]
    ParamsFile(#[from] mre_model::params_file::ParamsFileError),
    /// A JSON file could not be produced.
    #[error("{path}: cannot serialise")]
    Serialize {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: serde_json::Error,
    },
}

pub(crate) use mre_model::params_file::line_col;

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
