//! Python arguments to Rust values, in one place (issue 14).
//!
//! pyo3's own conversion errors do not say which argument was wrong (pyo3 0.30 only adds a
//! note), and an integer beyond the Rust type raises `OverflowError`. Every public function of
//! the extension therefore takes its scalar and array arguments as Python objects and converts
//! them here: a value of the wrong type raises `TypeError` naming the argument and what it
//! must be; an integer out of range raises `MreError` (a `ValueError`) naming the argument and
//! the range.

use std::path::PathBuf;

use numpy::{AllowTypeChange, PyArrayLikeDyn};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyInt, PyString};

use crate::errors::value_error;

/// Any array-like of floats (numbers, lists, arrays of any numeric dtype), as an argument.
pub type Floats<'py> = PyArrayLikeDyn<'py, f64, AllowTypeChange>;

/// `repr(obj)` shortened for a message.
fn shown(obj: &Bound<'_, PyAny>) -> String {
    let r = obj
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "<unprintable>".into());
    if r.chars().count() > 60 {
        let head: String = r.chars().take(57).collect();
        format!("{head}...")
    } else {
        r
    }
}

/// The `TypeError` of argument `name`: what it must be and what it got.
pub fn type_error(name: &str, expected: &str, obj: &Bound<'_, PyAny>) -> PyErr {
    let ty = obj
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into());
    PyTypeError::new_err(format!(
        "{name} must be {expected}, got {ty} {}",
        shown(obj)
    ))
}

/// A Python value that converts to a Rust one, with what it must be for messages.
pub trait FromArg<'py>: Sized {
    /// What the argument must be (`a number`, `an integer`, …), for the `TypeError`.
    const EXPECTED: &'static str;
    /// The conversion; `Ok(None)` when the type is wrong (the caller raises the `TypeError`),
    /// `Err` for a right type with a bad value (an integer out of range).
    fn from_arg(name: &str, obj: &Bound<'py, PyAny>) -> PyResult<Option<Self>>;
}

impl<'py> FromArg<'py> for f64 {
    const EXPECTED: &'static str = "a number";
    fn from_arg(_: &str, obj: &Bound<'py, PyAny>) -> PyResult<Option<Self>> {
        // A str would not convert anyway; a bool is a number to Python but never meant as one.
        if obj.is_instance_of::<PyString>() || obj.is_instance_of::<PyBool>() {
            return Ok(None);
        }
        Ok(obj.extract::<f64>().ok())
    }
}

/// An integer of a Rust type: the wrong type is `None`, out of range an error with the range.
fn int_arg<'py, T>(name: &str, obj: &Bound<'py, PyAny>, min: i128, max: i128) -> PyResult<Option<T>>
where
    T: TryFrom<i128>,
{
    if obj.is_instance_of::<PyBool>() {
        return Ok(None);
    }
    // Python ints and integer-valued objects with __index__ (numpy integers).
    let Ok(index) = obj.call_method0("__index__") else {
        return Ok(None);
    };
    let Ok(int) = index.cast::<PyInt>() else {
        return Ok(None);
    };
    let out_of_range = || {
        value_error(format!(
            "{name}: integer {} is out of range ({min} to {max})",
            shown(int.as_any())
        ))
    };
    let v: i128 = int.extract().map_err(|_| out_of_range())?;
    if v < min || v > max {
        return Err(out_of_range());
    }
    T::try_from(v).map(Some).map_err(|_| out_of_range())
}

macro_rules! int_from_arg {
    ($($t:ty),*) => {$(
        impl<'py> FromArg<'py> for $t {
            const EXPECTED: &'static str = "an integer";
            fn from_arg(name: &str, obj: &Bound<'py, PyAny>) -> PyResult<Option<Self>> {
                int_arg(name, obj, <$t>::MIN as i128, <$t>::MAX as i128)
            }
        }
    )*};
}
int_from_arg!(u32, u64, usize, i64);

impl<'py> FromArg<'py> for bool {
    const EXPECTED: &'static str = "True or False";
    fn from_arg(_: &str, obj: &Bound<'py, PyAny>) -> PyResult<Option<Self>> {
        Ok(obj.cast::<PyBool>().ok().map(|b| b.is_true()))
    }
}

impl<'py> FromArg<'py> for String {
    const EXPECTED: &'static str = "a str";
    fn from_arg(_: &str, obj: &Bound<'py, PyAny>) -> PyResult<Option<Self>> {
        if !obj.is_instance_of::<PyString>() {
            return Ok(None);
        }
        Ok(obj.extract::<String>().ok())
    }
}

impl<'py> FromArg<'py> for PathBuf {
    const EXPECTED: &'static str = "a path (str or os.PathLike)";
    fn from_arg(_: &str, obj: &Bound<'py, PyAny>) -> PyResult<Option<Self>> {
        Ok(obj.extract::<PathBuf>().ok())
    }
}

impl<'py> FromArg<'py> for Vec<f64> {
    const EXPECTED: &'static str = "a sequence of numbers";
    fn from_arg(_: &str, obj: &Bound<'py, PyAny>) -> PyResult<Option<Self>> {
        if obj.is_instance_of::<PyString>() {
            return Ok(None);
        }
        Ok(obj.extract::<Vec<f64>>().ok())
    }
}

impl<'py> FromArg<'py> for Floats<'py> {
    const EXPECTED: &'static str = "a number or an array of numbers";
    fn from_arg(_: &str, obj: &Bound<'py, PyAny>) -> PyResult<Option<Self>> {
        // numpy would read a str as a 0-d string array and fail with its own ValueError.
        if obj.is_instance_of::<PyString>() || obj.is_instance_of::<pyo3::types::PyBytes>() {
            return Ok(None);
        }
        Ok(obj.extract::<Floats<'py>>().ok())
    }
}

/// Argument `name` as a `T`, or the `TypeError` / range error naming it.
pub fn arg<'py, T: FromArg<'py>>(name: &str, obj: &Bound<'py, PyAny>) -> PyResult<T> {
    match T::from_arg(name, obj)? {
        Some(v) => Ok(v),
        None => Err(type_error(name, T::EXPECTED, obj)),
    }
}

/// An optional argument: absent or `None` is `None`.
pub fn opt<'py, T: FromArg<'py>>(
    name: &str,
    obj: Option<&Bound<'py, PyAny>>,
) -> PyResult<Option<T>> {
    match obj {
        None => Ok(None),
        Some(o) if o.is_none() => Ok(None),
        Some(o) => arg(name, o).map(Some),
    }
}

/// An optional argument with a default.
pub fn or<'py, T: FromArg<'py>>(
    name: &str,
    obj: Option<&Bound<'py, PyAny>>,
    default: T,
) -> PyResult<T> {
    Ok(opt(name, obj)?.unwrap_or(default))
}
