//! Ground-motion records: `mre.Record`, `mre.load_record`, `mre.el_centro` over
//! `mre_sim::record` (PEER AT2 and CSV readers, the bundled El Centro).

use std::path::PathBuf;

use mre_sim::record::{self, GroundMotion};
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::args::{arg, opt, or, Floats};
use crate::arrays::map1;
use crate::errors::{value_error, IntoPy};

/// Two float64 arrays (periods and values of a spectrum).
type ArrayPair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// A uniformly sampled ground acceleration: sample `i` at `t = i·dt` (s), in m/s².
#[pyclass(module = "mre", name = "Record", frozen)]
#[derive(Debug, Clone)]
pub struct PyRecord {
    pub(crate) gm: GroundMotion,
}

#[pymethods]
impl PyRecord {
    /// A record from samples (m/s²) at a uniform step `dt` (s); NaN/inf, an empty array or a
    /// non-positive `dt` raise `MreError`.
    #[new]
    #[pyo3(signature = (accel, dt, name = None))]
    fn new(
        py: Python<'_>,
        accel: &Bound<'_, PyAny>,
        dt: &Bound<'_, PyAny>,
        name: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let accel: Floats<'_> = arg("accel", accel)?;
        let dt: f64 = arg("dt", dt)?;
        let name: String = or("name", name, "custom".to_string())?;
        let a = accel.as_array();
        if a.ndim() != 1 {
            return Err(value_error(format!(
                "accel must be one-dimensional, got shape {:?}",
                a.shape()
            )));
        }
        let gm =
            GroundMotion::new(&name, dt, a.iter().copied().collect(), "from Python").py_err(py)?;
        Ok(Self { gm })
    }

    /// Short name (`elcentro`, `elcentro-chopra`, or the file stem).
    #[getter]
    fn name(&self) -> &str {
        &self.gm.name
    }

    /// Sample step (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.gm.dt
    }

    /// Ground acceleration samples (m/s²), a new float64 array.
    #[getter]
    fn accel<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.gm.accel.clone().into_pyarray(py)
    }

    /// Sample times `i·dt` (s), a new float64 array.
    #[getter]
    fn time<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        (0..self.gm.len())
            .map(|i| self.gm.time(i))
            .collect::<Vec<_>>()
            .into_pyarray(py)
    }

    /// Peak ground acceleration (g, with g = 9.80665 m/s²).
    #[getter]
    fn pga_g(&self) -> f64 {
        self.gm.pga_g()
    }

    /// Peak ground acceleration (m/s²).
    #[getter]
    fn pga(&self) -> f64 {
        self.gm.pga()
    }

    /// Time of the last sample, (n − 1)·dt (s).
    #[getter]
    fn duration(&self) -> f64 {
        self.gm.duration()
    }

    /// Where the record came from (path, or the bundled file and its provenance).
    #[getter]
    fn source(&self) -> &str {
        &self.gm.source
    }

    /// Pickling: the samples, step, name and source, rebuilt by `mre._mre._record`.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, (Vec<f64>, f64, String, String))> {
        let f = py.import("mre._mre")?.getattr("_record")?;
        Ok((
            f,
            (
                self.gm.accel.clone(),
                self.gm.dt,
                self.gm.name.clone(),
                self.gm.source.clone(),
            ),
        ))
    }

    /// The record with every sample multiplied by `factor` (–), named `<name> x<factor>` so
    /// that a run on it says what it ran.
    fn scaled(&self, py: Python<'_>, factor: &Bound<'_, PyAny>) -> PyResult<Self> {
        let factor: f64 = arg("factor", factor)?;
        let mut gm = self.gm.scaled(factor).py_err(py)?;
        gm.name = format!("{} x{factor}", self.gm.name);
        Ok(Self { gm })
    }

    /// The record scaled to a peak ground acceleration of `pga_g` (g), named
    /// `<name> @<pga_g>g`. Errors for a target that is not positive and finite, or a record
    /// whose PGA is zero.
    fn scaled_to_pga(&self, py: Python<'_>, pga_g: &Bound<'_, PyAny>) -> PyResult<Self> {
        let pga_g: f64 = arg("pga_g", pga_g)?;
        let f = mre_sim::intensity::factor_for_pga(&self.gm, pga_g).py_err(py)?;
        let mut gm = self.gm.scaled(f).py_err(py)?;
        gm.name = format!("{} @{pga_g}g", self.gm.name);
        Ok(Self { gm })
    }

    /// The samples with `t ≤ duration` (s).
    fn truncated(&self, py: Python<'_>, duration: &Bound<'_, PyAny>) -> PyResult<Self> {
        let duration: f64 = arg("duration", duration)?;
        Ok(Self {
            gm: self.gm.truncated(duration).py_err(py)?,
        })
    }

    /// Ground acceleration (m/s²) at times `t` (s), interpolated exactly as the simulator does
    /// (linear between samples, 0 outside the record).
    fn accel_at<'py>(&self, py: Python<'py>, t: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let g = &self.gm;
        map1(py, ("t", t), |t| g.accel_at(t))
    }

    /// The 5 %-damped (or `zeta`) pseudo-acceleration response spectrum, as `mre-sim record`
    /// prints it: `(periods s, psa m/s²)` at `periods` (default 200 periods log-spaced from
    /// 0.02 to 5 s, as `mre-sim record`), exact for linear interpolation between samples (Nigam–Jennings).
    #[pyo3(signature = (periods = None, zeta = None))]
    fn spectrum<'py>(
        &self,
        py: Python<'py>,
        periods: Option<&Bound<'py, PyAny>>,
        zeta: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<ArrayPair<'py>> {
        let zeta: f64 = or("zeta", zeta, 0.05)?;
        if !(zeta.is_finite() && (0.0..1.0).contains(&zeta)) {
            return Err(value_error(format!(
                "zeta must be a damping ratio in [0, 1), got {zeta}"
            )));
        }
        let periods: Vec<f64> = match opt::<Vec<f64>>("periods", periods)? {
            Some(p) => p,
            None => mre_sim::intensity::log_periods(0.02, 5.0, 200),
        };
        // Each period costs a pass over the record: bound the work, not only the memory.
        const MAX_PERIODS: usize = 10_000;
        if periods.len() > MAX_PERIODS {
            return Err(value_error(format!(
                "periods has {} entries; at most {MAX_PERIODS} (each is a pass over the record)",
                periods.len()
            )));
        }
        if let Some((i, t)) = periods
            .iter()
            .enumerate()
            .find(|(_, t)| !(t.is_finite() && **t > 0.0))
        {
            return Err(value_error(format!(
                "periods[{i}] must be a positive period (s), got {t}"
            )));
        }
        let gm = self.gm.clone();
        let p2 = periods.clone();
        let psa = py.detach(move || mre_sim::intensity::spectrum(&gm, &p2, zeta));
        Ok((periods.into_pyarray(py), psa.into_pyarray(py)))
    }

    fn __len__(&self) -> usize {
        self.gm.len()
    }

    /// The notebook view: a table (name, source, dt, duration, PGA) and the acceleration as
    /// a small inline SVG (drawn by `mre._views.record_html`).
    fn _repr_html_(slf: &Bound<'_, Self>) -> PyResult<String> {
        let py = slf.py();
        py.import("mre._views")?
            .call_method1("record_html", (slf,))?
            .extract()
    }

    fn __repr__(&self) -> String {
        format!(
            "Record(name={:?}, dt={} s, n={}, duration={:.2} s, pga={:.4} g)",
            self.gm.name,
            self.gm.dt,
            self.gm.len(),
            self.gm.duration(),
            self.gm.pga_g()
        )
    }
}

/// Reads a record file: PEER `.AT2` (values in g) or a two-column `.csv` whose header states
/// the unit. A missing file raises `MreFileError` (an `OSError`) with the path; a malformed one
/// `MreError` (a `ValueError`) naming the line.
#[pyfunction]
pub fn load_record(py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<PyRecord> {
    let path: PathBuf = arg("path", path)?;
    // A bundled record's short name (`sylmar-090`, …) or a file path, as `--record` takes.
    let spec = path.to_string_lossy().into_owned();
    let gm = py.detach(|| record::resolve(&spec)).py_err(py)?;
    Ok(PyRecord { gm })
}

/// The bundled 1940 El Centro N–S record: `"peer"` (PEER NGA-West2 RSN 6, dt = 0.01 s,
/// PGA 0.2808 g) or `"chopra"` (the 0.02 s digitization, PGA 0.3188 g).
#[pyfunction]
#[pyo3(signature = (version = None))]
pub fn el_centro(py: Python<'_>, version: Option<&Bound<'_, PyAny>>) -> PyResult<PyRecord> {
    let version: String = or("version", version, "peer".to_string())?;
    let spec = match version.as_str() {
        "peer" => record::ELCENTRO,
        "chopra" => record::ELCENTRO_CHOPRA,
        other => {
            return Err(value_error(format!(
                "unknown El Centro version `{other}`; known: peer, chopra"
            )))
        }
    };
    Ok(PyRecord {
        gm: record::resolve(spec).py_err(py)?,
    })
}

/// Rebuilds a pickled record (samples in m/s², step in s, name, source).
#[pyfunction]
#[pyo3(name = "_record")]
pub fn record_from_parts(
    py: Python<'_>,
    accel: Vec<f64>,
    dt: f64,
    name: String,
    source: String,
) -> PyResult<PyRecord> {
    Ok(PyRecord {
        gm: GroundMotion::new(name, dt, accel, source).py_err(py)?,
    })
}
