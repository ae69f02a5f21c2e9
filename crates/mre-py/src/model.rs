//! The physics objects: `mre.Isolator` (the MRE mounts, vectorised over numpy arrays) and
//! `mre.Structure` (the shear building, 1 to 6 floors), thin wrappers over `mre_model`.

use mre_model::isolator::PARAM_NAMES;
use mre_model::{BaseCondition, Isolator, IsolatorLimits, IsolatorParams, ShearBuilding};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args::{opt, or};
use crate::arrays::{map1, map2, map2_pair, map3};
use crate::errors::{value_error, IntoPy};

/// The BTU-MRE isolator's mounts: `F = k(I)·x + c(I)·v + α(I)·x³` (DESIGN §2), SI units.
#[pyclass(module = "mre", name = "Isolator", frozen)]
#[derive(Debug, Clone)]
pub struct PyIsolator {
    pub(crate) iso: Isolator<f64>,
}

#[pymethods]
impl PyIsolator {
    /// The eight parameters in SI (defaults: the article's, Section 3) and the limits.
    #[new]
    #[pyo3(signature = (*, k1 = None, k0 = None, sigma2 = None, sigma1 = None, sigma0 = None,
        alpha2 = None, alpha1 = None, alpha0 = None, i_max = None, min_stiffness_ratio = None,
        envelope_m = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        k1: Option<&Bound<'_, PyAny>>,
        k0: Option<&Bound<'_, PyAny>>,
        sigma2: Option<&Bound<'_, PyAny>>,
        sigma1: Option<&Bound<'_, PyAny>>,
        sigma0: Option<&Bound<'_, PyAny>>,
        alpha2: Option<&Bound<'_, PyAny>>,
        alpha1: Option<&Bound<'_, PyAny>>,
        alpha0: Option<&Bound<'_, PyAny>>,
        i_max: Option<&Bound<'_, PyAny>>,
        min_stiffness_ratio: Option<&Bound<'_, PyAny>>,
        envelope_m: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        // Omitted values are the article's (Section 3), from `mre_model`.
        let (p, l) = (IsolatorParams::default(), IsolatorLimits::default());
        let params = IsolatorParams {
            k1: or("k1", k1, p.k1)?,
            k0: or("k0", k0, p.k0)?,
            sigma2: or("sigma2", sigma2, p.sigma2)?,
            sigma1: or("sigma1", sigma1, p.sigma1)?,
            sigma0: or("sigma0", sigma0, p.sigma0)?,
            alpha2: or("alpha2", alpha2, p.alpha2)?,
            alpha1: or("alpha1", alpha1, p.alpha1)?,
            alpha0: or("alpha0", alpha0, p.alpha0)?,
        };
        let limits = IsolatorLimits {
            i_max: or("i_max", i_max, l.i_max)?,
            min_stiffness_ratio: or(
                "min_stiffness_ratio",
                min_stiffness_ratio,
                l.min_stiffness_ratio,
            )?,
            envelope_m: or("envelope_m", envelope_m, l.envelope_m)?,
            // The clamp's parameter box and the stroke fail-safe keep their defaults.
            ..l
        };
        Ok(Self {
            iso: Isolator::new(params, limits).py_err(py)?,
        })
    }

    /// The eight parameters (SI) by name: k1 N/(m·A), k0 N/m, sigma2 N·s/(m·A²),
    /// sigma1 N·s/(m·A), sigma0 N·s/m, alpha2 N/(m³·A²), alpha1 N/(m³·A), alpha0 N/m³.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in PARAM_NAMES.iter().zip(self.iso.params().to_array()) {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    /// Pickling: the class called with the parameters and limits as keywords.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, ())> {
        let kw = self.params(py)?;
        for (k, v) in self.limits(py)?.iter() {
            kw.set_item(k, v)?;
        }
        let cls = py.get_type::<Self>();
        let f = py
            .import("functools")?
            .getattr("partial")?
            .call((cls,), Some(&kw))?;
        Ok((f, ()))
    }

    /// The limits: `i_max` (A), `min_stiffness_ratio` (–), `envelope_m` (m).
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let l = self.iso.limits();
        let d = PyDict::new(py);
        d.set_item("i_max", l.i_max)?;
        d.set_item("min_stiffness_ratio", l.min_stiffness_ratio)?;
        d.set_item("envelope_m", l.envelope_m)?;
        Ok(d)
    }

    /// MRE shear force (N) at deflection `x` (m), velocity `v` (m/s), current (A); broadcasts.
    fn force<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        current: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let iso = self.iso;
        // A current outside 0..i_max is outside the identified law (issue 21, class 13).
        let i_max = iso.limits().i_max;
        let currents: crate::args::Floats<'py> = crate::args::arg("current", current)?;
        if let Some(bad) = currents
            .as_array()
            .iter()
            .find(|i| !(0.0..=i_max).contains(*i))
        {
            return Err(value_error(format!(
                "current = {bad} A is outside 0 to i_max = {i_max} A"
            )));
        }
        map3(py, ("x", x), ("v", v), ("current", current), |x, v, i| {
            iso.force(x, v, i)
        })
    }

    /// Tangent stiffness `k(I) + 3·α(I)·x²` (N/m) at deflection `x` (m) and current (A).
    fn tangent_stiffness<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        current: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.map_x_current(py, x, current, Isolator::tangent_stiffness)
    }

    /// Achievable force band `(f_min, f_max)` (N) over the safe currents at (x m, v m/s).
    fn band<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let iso = self.iso;
        map2_pair(py, ("x", x), ("v", v), |x, v| iso.band(x, v))
    }

    /// Analytic inverse: the current (A) in `[0, safe_current(x)]` whose force at (x m, v m/s)
    /// is nearest `force` (N).
    fn inverse<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        force: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let iso = self.iso;
        map3(py, ("x", x), ("v", v), ("force", force), |x, v, f| {
            iso.inverse(x, v, f)
        })
    }

    /// Largest current (A) keeping the tangent stiffness ≥ `min_stiffness_ratio·k0` at `x` (m).
    fn safe_current<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let iso = self.iso;
        map1(py, ("x", x), |x| iso.safe_current(x))
    }

    /// A requested current (A) clamped into `[0, safe_current(x)]` at deflection `x` (m).
    fn clamp_current<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        current: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.map_x_current(py, x, current, Isolator::clamp_current)
    }

    fn __repr__(&self) -> String {
        let p: Vec<String> = PARAM_NAMES
            .iter()
            .zip(self.iso.params().to_array())
            .map(|(k, v)| format!("{k}={v:e}"))
            .collect();
        format!("Isolator({})", p.join(", "))
    }
}

impl PyIsolator {
    /// `f(isolator, x, current)` over broadcast arrays of deflection `x` (m) and current (A).
    fn map_x_current<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        current: &Bound<'py, PyAny>,
        f: fn(&Isolator<f64>, f64, f64) -> f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let iso = self.iso;
        map2(py, ("x", x), ("current", current), |x, i| f(&iso, x, i))
    }
}

/// A shear building of 1 to 6 floors (the Rust type is const-generic: one arm per size).
#[derive(Debug, Clone, Copy)]
enum Building {
    F1(ShearBuilding<f64, 1>),
    F2(ShearBuilding<f64, 2>),
    F3(ShearBuilding<f64, 3>),
    F4(ShearBuilding<f64, 4>),
    F5(ShearBuilding<f64, 5>),
    F6(ShearBuilding<f64, 6>),
}

/// Runs `$body` with `$b` bound to the building of whichever size.
macro_rules! with_building {
    ($self:expr, $b:ident => $body:expr) => {
        match $self {
            Building::F1($b) => $body,
            Building::F2($b) => $body,
            Building::F3($b) => $body,
            Building::F4($b) => $body,
            Building::F5($b) => $body,
            Building::F6($b) => $body,
        }
    };
}

/// Largest number of floors `mre.Structure` supports.
pub const MAX_FLOORS: usize = 6;

fn build<const N: usize>(m: &[f64], k: &[f64], c: &[f64]) -> Result<ShearBuilding<f64, N>, PyErr> {
    let arr = |v: &[f64]| <[f64; N]>::try_from(v).map_err(|_| value_error("length mismatch"));
    ShearBuilding::new(arr(m)?, arr(k)?, arr(c)?).map_err(|e| value_error(e.to_string()))
}

/// The shear building: floor masses (kg), storey stiffnesses (N/m), storey dampings (N·s/m);
/// index 0 is floor/storey 1 (storey 1 ties floor 1 to the ground on a fixed base).
#[pyclass(module = "mre", name = "Structure", frozen)]
#[derive(Debug, Clone)]
pub struct PyStructure {
    b: Building,
}

#[pymethods]
impl PyStructure {
    /// Defaults: the reference rack cabinet (DESIGN §3), 3 × 30 kg, 2.15e5 N/m, 228 N·s/m.
    #[new]
    #[pyo3(signature = (masses = None, stiffness = None, damping = None))]
    fn new(
        masses: Option<&Bound<'_, PyAny>>,
        stiffness: Option<&Bound<'_, PyAny>>,
        damping: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let masses: Vec<f64> = or("masses", masses, vec![30.0; 3])?;
        let stiffness: Vec<f64> = or("stiffness", stiffness, vec![2.15e5; 3])?;
        let damping: Vec<f64> = or("damping", damping, vec![228.0; 3])?;
        let n = masses.len();
        if stiffness.len() != n || damping.len() != n {
            return Err(value_error(format!(
                "masses ({n}), stiffness ({}) and damping ({}) must have the same length",
                stiffness.len(),
                damping.len()
            )));
        }
        let (m, k, c) = (&masses[..], &stiffness[..], &damping[..]);
        let b = match n {
            1 => Building::F1(build(m, k, c)?),
            2 => Building::F2(build(m, k, c)?),
            3 => Building::F3(build(m, k, c)?),
            4 => Building::F4(build(m, k, c)?),
            5 => Building::F5(build(m, k, c)?),
            6 => Building::F6(build(m, k, c)?),
            _ => {
                return Err(value_error(format!(
                    "mre.Structure supports 1 to {MAX_FLOORS} floors, got {n}"
                )))
            }
        };
        Ok(Self { b })
    }

    /// Number of floors.
    #[getter]
    fn n_floors(&self) -> usize {
        with_building!(&self.b, b => b.masses().len())
    }

    /// Pickling: the class called with the masses, stiffnesses and dampings.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> (
        Bound<'py, pyo3::types::PyType>,
        (Vec<f64>, Vec<f64>, Vec<f64>),
    ) {
        let (m, k, c) = with_building!(&self.b, b => (
            b.masses().to_vec(),
            b.stiffnesses().to_vec(),
            b.dampings().to_vec()
        ));
        (py.get_type::<Self>(), (m, k, c))
    }

    /// Floor masses (kg).
    #[getter]
    fn masses<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        with_building!(&self.b, b => b.masses().to_vec()).into_pyarray(py)
    }

    /// Storey stiffnesses (N/m).
    #[getter]
    fn stiffness<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        with_building!(&self.b, b => b.stiffnesses().to_vec()).into_pyarray(py)
    }

    /// Storey dampings (N·s/m).
    #[getter]
    fn damping<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        with_building!(&self.b, b => b.dampings().to_vec()).into_pyarray(py)
    }

    /// Total mass (kg).
    #[getter]
    fn total_mass(&self) -> f64 {
        with_building!(&self.b, b => b.total_mass())
    }

    /// Undamped natural frequencies (Hz), ascending. Fixed base by default (storey 1 to the
    /// ground); `base_stiffness` (N/m) replaces storey 1's spring, 0 gives the free structure.
    #[pyo3(signature = (base_stiffness = None))]
    fn modal_frequencies<'py>(
        &self,
        py: Python<'py>,
        base_stiffness: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let base_stiffness: Option<f64> = opt("base_stiffness", base_stiffness)?;
        if let Some(k) = base_stiffness {
            if !(k.is_finite() && k >= 0.0) {
                return Err(value_error(format!(
                    "base_stiffness must be a finite stiffness >= 0 N/m, got {k}"
                )));
            }
        }
        let f = with_building!(&self.b, b => match base_stiffness {
            None => b.modal_frequencies_hz().to_vec(),
            Some(k) => b.modal_frequencies_with_base_hz(k).to_vec(),
        });
        Ok(f.into_pyarray(py))
    }

    /// Mass matrix (kg), n × n.
    fn mass_matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows = with_building!(&self.b, b => matrix_rows(&b.mass_matrix()));
        rows_matrix(py, rows)
    }

    /// Stiffness matrix (N/m), n × n, for `base` = "fixed" (default) or "isolated" (storey 1
    /// removed).
    #[pyo3(signature = (base = None))]
    fn stiffness_matrix<'py>(
        &self,
        py: Python<'py>,
        base: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let base: String = crate::args::or("base", base, "fixed".to_string())?;
        let bc = base_condition(&base)?;
        let rows = with_building!(&self.b, b => matrix_rows(&b.stiffness_matrix(bc)));
        rows_matrix(py, rows)
    }

    /// Damping matrix (N·s/m), n × n, for `base` = "fixed" (default) or "isolated".
    #[pyo3(signature = (base = None))]
    fn damping_matrix<'py>(
        &self,
        py: Python<'py>,
        base: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let base: String = crate::args::or("base", base, "fixed".to_string())?;
        let bc = base_condition(&base)?;
        let rows = with_building!(&self.b, b => matrix_rows(&b.damping_matrix(bc)));
        rows_matrix(py, rows)
    }

    fn __repr__(&self) -> String {
        with_building!(&self.b, b => format!(
            "Structure(masses={:?}, stiffness={:?}, damping={:?})",
            b.masses(), b.stiffnesses(), b.dampings()
        ))
    }
}

fn base_condition(base: &str) -> PyResult<BaseCondition> {
    match base {
        "fixed" => Ok(BaseCondition::Fixed),
        "isolated" => Ok(BaseCondition::Isolated),
        other => Err(value_error(format!(
            "base must be \"fixed\" or \"isolated\", got {other:?}"
        ))),
    }
}

fn matrix_rows<const N: usize>(m: &nalgebra::SMatrix<f64, N, N>) -> Vec<Vec<f64>> {
    (0..N)
        .map(|i| (0..N).map(|j| m[(i, j)]).collect())
        .collect()
}

fn rows_matrix(py: Python<'_>, rows: Vec<Vec<f64>>) -> PyResult<Bound<'_, PyArray2<f64>>> {
    PyArray2::from_vec2(py, &rows).map_err(|e| value_error(e.to_string()))
}
