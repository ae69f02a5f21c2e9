//! Rust errors as Python exceptions: `mre.MreError` (a `ValueError`: bad input) and
//! `mre.MreFileError` (an `OSError` and an `MreError`: a file that cannot be read), both
//! carrying the Rust message (the whole `anyhow` chain).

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

/// Converts an error chain: a record or configuration file that could not be read becomes
/// `MreFileError`, anything else `MreError`; the message is the whole chain.
pub fn to_py(py: Python<'_>, err: &anyhow::Error) -> PyErr {
    let msg = format!("{err:#}");
    for cause in err.chain() {
        if let Some(mre_sim::record::RecordError::Io { path, source }) = cause.downcast_ref() {
            return file_error(py, source.raw_os_error(), msg, path);
        }
        if let Some(mre_fit::campaign::DataError::Io { path, source }) = cause.downcast_ref() {
            return file_error(py, source.raw_os_error(), msg, path);
        }
        if let Some(FileError { path, source }) = cause.downcast_ref() {
            return file_error(py, source.raw_os_error(), msg, path);
        }
    }
    value_error(msg)
}

/// An error and its sources, joined by `: ` (as anyhow's `{:#}` prints them).
pub fn error_chain(err: &(dyn std::error::Error + 'static)) -> String {
    let mut msg = err.to_string();
    let mut cause = err.source();
    while let Some(c) = cause {
        msg.push_str(": ");
        msg.push_str(&c.to_string());
        cause = c.source();
    }
    msg
}

/// A file this crate failed to read itself (a configuration file).
#[derive(Debug)]
pub struct FileError {
    /// The path asked for.
    pub path: PathBuf,
    /// Why it failed.
    pub source: std::io::Error,
}

impl std::fmt::Display for FileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "cannot read {}: {}", self.path.display(), self.source)
    }
}

impl std::error::Error for FileError {}

/// Converts with the interpreter at hand.
pub trait IntoPy<T> {
    /// The result with its error as a Python exception.
    fn py_err(self, py: Python<'_>) -> PyResult<T>;
}

impl<T> IntoPy<T> for anyhow::Result<T> {
    fn py_err(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| to_py(py, &e))
    }
}

impl<T> IntoPy<T> for Result<T, mre_sim::record::RecordError> {
    fn py_err(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| sim_to_py(py, &mre_sim::Error::from(e)))
    }
}

impl<T> IntoPy<T> for Result<T, mre_sim::Error> {
    fn py_err(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| sim_to_py(py, &e))
    }
}

/// A library error as a Python exception: a file that cannot be read or written becomes
/// `MreFileError` (with errno and filename from the typed error), anything else `MreError`.
pub fn sim_to_py(py: Python<'_>, err: &mre_sim::Error) -> PyErr {
    let msg = mre_sim::error::report(err);
    match (err.path(), err.io_error()) {
        (Some(path), Some(io)) => file_error(py, io.raw_os_error(), msg, path),
        _ => value_error(msg),
    }
}

impl<T> IntoPy<T> for Result<T, mre_model::ModelError> {
    fn py_err(self, _py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| value_error(e.to_string()))
    }
}
