//! The errors of the library, one enum that keeps the path, the line, the key and the cause.
//!
//! Convention: an error's `Display` says what went wrong and where; its cause, when it has one,
//! is its [`source`](std::error::Error::source) and is not repeated in the text. [`report`]
//! joins the whole chain into one line (the CLI prints the same through `anyhow`).

use std::path::PathBuf;

use mre_control::registry::RegistryError;
use mre_model::ModelError;

use crate::record::RecordError;

/// Anything the library can refuse or fail at.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read.
    #[error("cannot read {}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// A file or folder could not be written or created.
    #[error("cannot write {}", path.display())]
    Write {
        /// The file or folder.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// A ground-motion record could not be read or used.
    #[error(transparent)]
    Record(#[from] RecordError),
    /// A configuration file that is not valid TOML, has a wrong type or an unknown key.
    #[error("{}{}: {message}", path.display(), at(*line, *column))]
    ConfigFile {
        /// The file (or the name given to the text).
        path: PathBuf,
        /// 1-based line of the problem, when known.
        line: Option<usize>,
        /// 1-based column of the problem, when known.
        column: Option<usize>,
        /// What is wrong (names the key).
        message: String,
    },
    /// A configuration value that is refused.
    #[error("{key}: {message}")]
    Config {
        /// The key, e.g. `structure.masses` or `record.duration`.
        key: String,
        /// What is wrong with its value.
        message: String,
    },
    /// A parameter file (`params.json`) that cannot be used.
    #[error("{}: {message}", path.display())]
    Params {
        /// The file.
        path: PathBuf,
        /// What is wrong (names the key).
        message: String,
    },
    /// A model (structure, isolator, rolling supports) that cannot be built.
    #[error("{section}")]
    Model {
        /// The configuration section, e.g. `structure` or `isolator`.
        section: &'static str,
        /// Why.
        #[source]
        source: ModelError,
    },
    /// A controller that cannot be built by name.
    #[error(transparent)]
    Controller(#[from] RegistryError),
    /// The run's settings or ground motion are unusable.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A `summary.json` (or another JSON output) that cannot be read back.
    #[error("{}{}: {message}", path.display(), at(*line, *column))]
    Json {
        /// The file.
        path: PathBuf,
        /// 1-based line, when known.
        line: Option<usize>,
        /// 1-based column, when known.
        column: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// A QP export that cannot be made or a QP line that does not fit.
    #[error("export: {0}")]
    Export(String),
    /// A comparison that cannot be made as asked (e.g. without its fixed-base reference).
    #[error("compare: {0}")]
    Compare(String),
    /// A figure could not be drawn or written.
    #[cfg(feature = "plots")]
    #[error(transparent)]
    Plot(#[from] crate::plots::PlotError),
    /// A spectrum could not be computed.
    #[error(transparent)]
    Spectrum(#[from] crate::spectrum::SpectrumError),
}

fn at(line: Option<usize>, column: Option<usize>) -> String {
    match (line, column) {
        (Some(l), Some(c)) => format!(", line {l}, column {c}"),
        (Some(l), None) => format!(", line {l}"),
        _ => String::new(),
    }
}

impl Error {
    /// A read error of `path`.
    pub(crate) fn read(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Read {
            path: path.into(),
            source,
        }
    }

    /// A write error of `path`.
    pub(crate) fn write(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Write {
            path: path.into(),
            source,
        }
    }

    /// A refused configuration value.
    pub fn config(key: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Config {
            key: key.into(),
            message: message.into(),
        }
    }

    /// The file this error is about, if it is about one.
    pub fn path(&self) -> Option<&std::path::Path> {
        match self {
            Error::Read { path, .. }
            | Error::Write { path, .. }
            | Error::ConfigFile { path, .. }
            | Error::Params { path, .. }
            | Error::Json { path, .. } => Some(path),
            Error::Record(RecordError::Io { path, .. }) => Some(path),
            _ => None,
        }
    }

    /// The operating system's error behind a failed read or write, if that is the cause.
    pub fn io_error(&self) -> Option<&std::io::Error> {
        match self {
            Error::Read { source, .. } | Error::Write { source, .. } => Some(source),
            Error::Record(RecordError::Io { source, .. }) => Some(source),
            _ => None,
        }
    }
}

/// The error and its causes as one line, `what: cause: cause`.
pub fn report(e: &(dyn std::error::Error + 'static)) -> String {
    let mut s = e.to_string();
    let mut cur = e.source();
    while let Some(c) = cur {
        let t = c.to_string();
        if !s.ends_with(&t) {
            s.push_str(": ");
            s.push_str(&t);
        }
        cur = c.source();
    }
    s
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// A TOML error of the text of `path` as [`Error::ConfigFile`], with its line and column.
pub(crate) fn toml_error(path: &std::path::Path, text: &str, e: &toml::de::Error) -> Error {
    let (line, column) = match e.span() {
        Some(span) => {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
            (Some(line), Some(column))
        }
        None => (None, None),
    };
    Error::ConfigFile {
        path: path.to_path_buf(),
        line,
        column,
        message: e.message().trim().to_string(),
    }
}

/// Errors in the settings of a run.
#[derive(Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum SimError {
    /// A step size or duration that is not a positive finite number.
    #[error("{what} must be a positive finite number, got {value}")]
    NotPositive {
        /// Which setting.
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// The control period is not a whole number of plant steps.
    #[error("control period ts = {ts} s must be a whole multiple of the plant step dt = {dt} s")]
    PeriodNotMultiple {
        /// Control period (s).
        ts: f64,
        /// Plant step (s).
        dt: f64,
    },
    /// The ground motion is empty or has a bad time step.
    #[error("ground motion: {0}")]
    Ground(String),
    /// The run would take more plant steps than `sim.max_steps` allows.
    #[error(
        "the run needs {steps} plant steps (duration {duration_s} s / dt {dt_s} s), more than \
         sim.max_steps = {max}; shorten it (--duration), lengthen dt, or raise sim.max_steps \
         (up to {ceiling})",
        ceiling = crate::limits::MAX_STEPS_CEILING
    )]
    TooManySteps {
        /// Steps asked for (duration / dt), rounded.
        steps: f64,
        /// Duration (s).
        duration_s: f64,
        /// Plant step (s).
        dt_s: f64,
        /// The limit.
        max: u64,
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn report_joins_causes_once() {
        let e = Error::read(
            "missing.toml",
            std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
        );
        assert_eq!(report(&e), "cannot read missing.toml: no such file");
        assert_eq!(e.path().unwrap(), std::path::Path::new("missing.toml"));
    }
}
