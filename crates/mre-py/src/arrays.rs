//! numpy helpers: element-wise maps over broadcast arrays, finiteness checks, and conversions
//! of traces to arrays.

use numpy::ndarray::{ArrayD, ArrayViewD, Dimension, IxDyn, Zip};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyFloat;

use crate::args::{arg, Floats};
use crate::errors::value_error;

/// The numpy broadcast shape of several shapes, or an error naming them.
pub fn broadcast_shape(named: &[(&str, &[usize])]) -> PyResult<Vec<usize>> {
    let ndim = named.iter().map(|(_, s)| s.len()).max().unwrap_or(0);
    let mut out = vec![1usize; ndim];
    for (_, shape) in named {
        let off = ndim - shape.len();
        for (k, &d) in shape.iter().enumerate() {
            let o = &mut out[off + k];
            if *o == 1 {
                *o = d;
            } else if d != 1 && d != *o {
                let desc: Vec<String> = named.iter().map(|(n, s)| format!("{n} {s:?}")).collect();
                return Err(value_error(format!(
                    "shapes do not broadcast: {}",
                    desc.join(", ")
                )));
            }
        }
    }
    Ok(out)
}

/// Fails with the argument name and the index of the first NaN or infinite element.
pub fn check_finite(name: &str, a: &ArrayViewD<'_, f64>) -> PyResult<()> {
    if let Some((idx, v)) = a.indexed_iter().find(|(_, v)| !v.is_finite()) {
        let idx: Vec<usize> = idx.slice().to_vec();
        let at = if idx.is_empty() {
            String::new()
        } else {
            format!(" at index {idx:?}")
        };
        return Err(value_error(format!("{name} must be finite: found {v}{at}")));
    }
    Ok(())
}

/// The inputs broadcast to one shape, checked finite.
pub fn broadcast<'a>(
    inputs: &'a [(&str, ArrayViewD<'a, f64>)],
) -> PyResult<(Vec<usize>, Vec<ArrayViewD<'a, f64>>)> {
    for (n, a) in inputs {
        check_finite(n, a)?;
    }
    let named: Vec<(&str, &[usize])> = inputs.iter().map(|(n, a)| (*n, a.shape())).collect();
    let shape = broadcast_shape(&named)?;
    let views = inputs
        .iter()
        .map(|(n, a)| {
            a.broadcast(IxDyn(&shape))
                .ok_or_else(|| value_error(format!("{n} cannot broadcast to {shape:?}")))
        })
        .collect::<PyResult<Vec<_>>>()?;
    Ok((shape, views))
}

/// A result array as Python: a float for a 0-d result (all inputs scalars), else an ndarray.
pub fn to_python<'py>(py: Python<'py>, a: ArrayD<f64>) -> Bound<'py, PyAny> {
    if a.ndim() == 0 {
        let v = a.iter().next().copied().unwrap_or(f64::NAN);
        PyFloat::new(py, v).into_any()
    } else {
        a.into_pyarray(py).into_any()
    }
}

/// `f` over one broadcast input (any array-like of numbers; the name is for errors).
pub fn map1<'py>(
    py: Python<'py>,
    a: (&str, &Bound<'py, PyAny>),
    f: impl Fn(f64) -> f64,
) -> PyResult<Bound<'py, PyAny>> {
    let fa: Floats<'py> = arg(a.0, a.1)?;
    let inputs = [(a.0, fa.as_array())];
    let (_, v) = broadcast(&inputs)?;
    Ok(to_python(py, v[0].mapv(f)))
}

/// `f` over two broadcast inputs.
pub fn map2<'py>(
    py: Python<'py>,
    a: (&str, &Bound<'py, PyAny>),
    b: (&str, &Bound<'py, PyAny>),
    f: impl Fn(f64, f64) -> f64,
) -> PyResult<Bound<'py, PyAny>> {
    let (fa, fb): (Floats<'py>, Floats<'py>) = (arg(a.0, a.1)?, arg(b.0, b.1)?);
    let inputs = [(a.0, fa.as_array()), (b.0, fb.as_array())];
    let (shape, v) = broadcast(&inputs)?;
    let mut out = ArrayD::<f64>::zeros(IxDyn(&shape));
    Zip::from(&mut out)
        .and(&v[0])
        .and(&v[1])
        .for_each(|o, &x, &y| *o = f(x, y));
    Ok(to_python(py, out))
}

/// `f` over three broadcast inputs.
pub fn map3<'py>(
    py: Python<'py>,
    a: (&str, &Bound<'py, PyAny>),
    b: (&str, &Bound<'py, PyAny>),
    c: (&str, &Bound<'py, PyAny>),
    f: impl Fn(f64, f64, f64) -> f64,
) -> PyResult<Bound<'py, PyAny>> {
    let (fa, fb, fc): (Floats<'py>, Floats<'py>, Floats<'py>) =
        (arg(a.0, a.1)?, arg(b.0, b.1)?, arg(c.0, c.1)?);
    let inputs = [
        (a.0, fa.as_array()),
        (b.0, fb.as_array()),
        (c.0, fc.as_array()),
    ];
    let (shape, v) = broadcast(&inputs)?;
    let mut out = ArrayD::<f64>::zeros(IxDyn(&shape));
    Zip::from(&mut out)
        .and(&v[0])
        .and(&v[1])
        .and(&v[2])
        .for_each(|o, &x, &y, &z| *o = f(x, y, z));
    Ok(to_python(py, out))
}

/// `f` giving a pair over two broadcast inputs: two results of the broadcast shape.
pub fn map2_pair<'py>(
    py: Python<'py>,
    a: (&str, &Bound<'py, PyAny>),
    b: (&str, &Bound<'py, PyAny>),
    f: impl Fn(f64, f64) -> (f64, f64),
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let (fa, fb): (Floats<'py>, Floats<'py>) = (arg(a.0, a.1)?, arg(b.0, b.1)?);
    let inputs = [(a.0, fa.as_array()), (b.0, fb.as_array())];
    let (shape, v) = broadcast(&inputs)?;
    let mut lo = ArrayD::<f64>::zeros(IxDyn(&shape));
    let mut hi = ArrayD::<f64>::zeros(IxDyn(&shape));
    Zip::from(&mut lo)
        .and(&mut hi)
        .and(&v[0])
        .and(&v[1])
        .for_each(|l, h, &x, &y| (*l, *h) = f(x, y));
    Ok((to_python(py, lo), to_python(py, hi)))
}

/// A list of fixed-size rows as a C-contiguous `(n, N)` float64 array.
pub fn rows_to_array<'py>(py: Python<'py>, flat: &[f64], cols: usize) -> Bound<'py, PyAny> {
    let rows = flat.len().checked_div(cols).unwrap_or(0);
    let arr = numpy::ndarray::Array2::from_shape_vec((rows, cols), flat.to_vec())
        .unwrap_or_else(|_| numpy::ndarray::Array2::zeros((0, cols)));
    arr.into_pyarray(py).into_any()
}

/// Optional values as a float64 array, NaN where absent.
pub fn options_to_array<'py>(py: Python<'py>, v: &[Option<f64>]) -> Bound<'py, PyAny> {
    let flat: Vec<f64> = v.iter().map(|o| o.unwrap_or(f64::NAN)).collect();
    flat.into_pyarray(py).into_any()
}
