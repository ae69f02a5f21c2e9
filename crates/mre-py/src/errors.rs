//! Rust errors as Python exceptions: `mre.MreError` (a `ValueError`: bad input) and
//! `mre.MreFileError` (an `OSError` and an `MreError`: a file that cannot be read), both
//! carrying the Rust message (the error and its causes). The typed errors of the Rust crates
//! say themselves which file failed ([`FileCause`]); nothing is downcast.

use std::path::{Path, PathBuf};

use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

pyo3::create_exception!(
    mre,
    MreError,
    PyValueError,
    "Bad input to the mre toolkit (a ValueError): the message names what is wrong and where."
);

static FILE_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();

/// `mre.MreFileError(OSError, MreError)`: created once, at module import.
pub fn file_error_type(py: Python<'_>) -> PyResult<&Bound<'_, PyType>> {
    FILE_ERROR
        .get_or_try_init(py, || {
            let builtins = py.import("builtins")?;
            let bases = PyTuple::new(
                py,
                [
                    py.get_type::<PyOSError>().into_any(),
                    py.get_type::<MreError>().into_any(),
                ],
            )?;
            let ns = PyDict::new(py);
            ns.set_item("__module__", "mre")?;
            ns.set_item(
                "__doc__",
                "A file the mre toolkit cannot read (an OSError and an MreError); \
                 `filename` holds the path.",
            )?;
            let ty = builtins
                .getattr("type")?
                .call1(("MreFileError", bases, ns))?
                .cast_into::<PyType>()?;
            Ok::<_, PyErr>(ty.unbind())
        })
        .map(|t| t.bind(py))
}

/// A bad-input error with a message.
pub fn value_error(msg: impl Into<String>) -> PyErr {
    MreError::new_err(msg.into())
}

/// A file error: `OSError(errno, message, path)`, so that `err.filename` is the path.
pub fn file_error(py: Python<'_>, errno: Option<i32>, msg: String, path: &Path) -> PyErr {
    match file_error_type(py) {
        Ok(ty) => PyErr::from_type(
            ty.clone(),
            (errno.unwrap_or(0), msg, path.display().to_string()),
        ),
        Err(e) => e,
    }
}

/// The file behind an error, when reading or writing a file is what failed: the path and
/// the operating system's error. Implemented by the typed errors of the Rust crates, so no
/// error chain is searched.
pub trait FileCause {
    /// The failed file, if any.
    fn file_cause(&self) -> Option<(&Path, &std::io::Error)>;
}

impl FileCause for mre_sim::Error {
    fn file_cause(&self) -> Option<(&Path, &std::io::Error)> {
        self.path().zip(self.io_error())
    }
}

impl FileCause for mre_sim::record::RecordError {
    fn file_cause(&self) -> Option<(&Path, &std::io::Error)> {
        match self {
            mre_sim::record::RecordError::Io { path, source } => Some((path, source)),
            _ => None,
        }
    }
}

impl FileCause for mre_fit::campaign::DataError {
    fn file_cause(&self) -> Option<(&Path, &std::io::Error)> {
        match self {
            mre_fit::campaign::DataError::Io { path, source } => Some((path, source)),
            _ => None,
        }
    }
}

impl FileCause for mre_fit::identify::BoundsFileError {
    fn file_cause(&self) -> Option<(&Path, &std::io::Error)> {
        match self {
            mre_fit::identify::BoundsFileError::Io { path, source } => Some((path, source)),
            _ => None,
        }
    }
}

impl FileCause for FileError {
    fn file_cause(&self) -> Option<(&Path, &std::io::Error)> {
        Some((&self.path, &self.source))
    }
}

/// Errors that are never about a file.
macro_rules! no_file {
    ($($t:ty),*) => {$(
        impl FileCause for $t {
            fn file_cause(&self) -> Option<(&Path, &std::io::Error)> {
                None
            }
        }
    )*};
}
no_file!(
    mre_model::ModelError,
    mre_fit::identify::IdentifyError,
    mre_fit::identify::BoundsError,
    mre_fit::campaign::CampaignError,
    serde_json::Error
);

impl FileCause for mre_fit::train::TrainError {
    fn file_cause(&self) -> Option<(&Path, &std::io::Error)> {
        match self {
            mre_fit::train::TrainError::File(d) => d.file_cause(),
            _ => None,
        }
    }
}

/// An error made while the GIL was released, ready to become a Python exception: its
/// message (the whole chain) and, when a file failed, the path and errno.
#[derive(Debug)]
pub struct Failure {
    msg: String,
    file: Option<(PathBuf, Option<i32>)>,
}

impl Failure {
    /// The failure of a typed error.
    pub fn of<E: std::error::Error + FileCause + 'static>(e: &E) -> Self {
        Self {
            msg: error_chain(e),
            file: e
                .file_cause()
                .map(|(p, io)| (p.to_path_buf(), io.raw_os_error())),
        }
    }

    /// The failure of a typed error, with where it happened in front of its message.
    pub fn context<E: std::error::Error + FileCause + 'static>(what: &str, e: &E) -> Self {
        let mut f = Self::of(e);
        f.msg = format!("{what}: {}", f.msg);
        f
    }

    /// The Python exception: `MreFileError` for a file, else `MreError`.
    pub fn to_py(&self, py: Python<'_>) -> PyErr {
        match &self.file {
            Some((path, errno)) => file_error(py, *errno, self.msg.clone(), path),
            None => value_error(self.msg.clone()),
        }
    }
}

impl<E: std::error::Error + FileCause + 'static> From<E> for Failure {
    fn from(e: E) -> Self {
        Self::of(&e)
    }
}

/// An error and its sources, joined by `: ` (as anyhow's `{:#}` prints them).
pub fn error_chain(err: &(dyn std::error::Error + 'static)) -> String {
    mre_sim::error::report(err)
}

/// A file this crate failed to read itself (a configuration or bounds file).
#[derive(Debug, thiserror::Error)]
#[error("cannot read {}", path.display())]
pub struct FileError {
    /// The path asked for.
    pub path: PathBuf,
    /// Why it failed.
    #[source]
    pub source: std::io::Error,
}

/// Converts with the interpreter at hand.
pub trait IntoPy<T> {
    /// The result with its error as a Python exception.
    fn py_err(self, py: Python<'_>) -> PyResult<T>;
}

impl<T, E: std::error::Error + FileCause + 'static> IntoPy<T> for Result<T, E> {
    fn py_err(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| Failure::of(&e).to_py(py))
    }
}

impl<T> IntoPy<T> for Result<T, Failure> {
    fn py_err(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| e.to_py(py))
    }
}
