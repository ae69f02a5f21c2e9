//! Step-by-step use from Python: `mre.Controller` (a registered controller, stepped once per
//! control period) and `mre.Plant` (the same RK4 plant the simulator integrates).

use mre_control::registry::{self, FIXED_BASE};
use mre_control::{Command, Controller, Measurement};
use mre_model::{Actuation, FixedBasePlant, IsolatedPlant, Plant, State};
use mre_model::{CABINET_FLOORS as FLOORS, CABINET_STATES as STATES};
use mre_sim::config::Config;
use nalgebra::SVector;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args::{arg, or};
use crate::errors::{value_error, IntoPy};
use crate::simulate::call_config;

/// Reads `[x1..xN, v1..vN]` (m, m/s) from a float64 array or any sequence of numbers.
fn read_state(obj: &Bound<'_, PyAny>) -> PyResult<State<f64, FLOORS>> {
    let mut z = [0.0; STATES];
    let expected = format!("{STATES} numbers [x1, x2, x3, v1, v2, v3] (m, m/s)");
    if obj.is_instance_of::<pyo3::types::PyString>() || obj.is_instance_of::<pyo3::types::PyBytes>()
    {
        return Err(crate::args::type_error("state", &expected, obj));
    }
    if let Ok(a) = obj.extract::<PyReadonlyArray1<'_, f64>>() {
        let v = a.as_array();
        if v.len() != STATES {
            return Err(state_len(v.len()));
        }
        for (o, x) in z.iter_mut().zip(v.iter()) {
            *o = *x;
        }
    } else {
        let v: Vec<f64> = obj
            .extract()
            .map_err(|_| crate::args::type_error("state", &expected, obj))?;
        if v.len() != STATES {
            return Err(state_len(v.len()));
        }
        z.copy_from_slice(&v);
    }
    Ok(State {
        x: SVector::from_column_slice(&z[..FLOORS]),
        v: SVector::from_column_slice(&z[FLOORS..]),
    })
}

fn state_len(n: usize) -> PyErr {
    value_error(format!(
        "state must have {STATES} entries [x1, x2, x3, v1, v2, v3] (m, m/s), got {n}"
    ))
}

fn state_array<'py>(py: Python<'py>, s: &State<f64, FLOORS>) -> Bound<'py, PyArray1<f64>> {
    let mut z = Vec::with_capacity(STATES);
    z.extend(s.x.iter().copied());
    z.extend(s.v.iter().copied());
    z.into_pyarray(py)
}

fn info<'py>(py: Python<'py>, c: &Command<f64>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("status", format!("{:?}", c.diag.status))?;
    d.set_item("iterations", c.diag.iterations)?;
    d.set_item("fallback", format!("{:?}", c.diag.fallback))?;
    d.set_item("input_not_finite", c.diag.input_not_finite)?;
    d.set_item("inverse_out_of_range", c.diag.inverse_out_of_range)?;
    d.set_item("clamped", c.diag.clamped)?;
    Ok(d)
}

/// A registered controller (see `mre.controllers()`), built from the configuration and
/// settings as `simulate` builds it, stepped from Python.
#[pyclass(module = "mre", name = "Controller", unsendable)]
pub struct PyController {
    name: String,
    ctl: Box<dyn Controller<f64, FLOORS>>,
    /// The configuration it was built from, as TOML (for pickling).
    config_toml: String,
    /// The keyword settings it was given, `key=value` (for the repr).
    settings_text: Vec<String>,
}

#[pymethods]
impl PyController {
    /// `Controller(name, config=None, **settings)`: settings as for `simulate`.
    #[new]
    #[pyo3(signature = (name, config = None, **settings))]
    fn new(
        py: Python<'_>,
        name: &Bound<'_, PyAny>,
        config: Option<&Bound<'_, PyAny>>,
        settings: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let name: String = arg("name", name)?;
        let name = name.as_str();
        if name == FIXED_BASE {
            return Err(value_error(format!(
                "`{FIXED_BASE}` is a plant, not a controller; known controllers: {}",
                registry::NAMES.join(", ")
            )));
        }
        let cfg = call_config(py, config, None, None, settings, &[name])?;
        let ctl = build(&cfg, name).py_err(py)?;
        let mut settings_text = Vec::new();
        if let Some(d) = settings {
            for (k, v) in d.iter() {
                settings_text.push(format!("{}={}", k.str()?, v.repr()?));
            }
        }
        Ok(Self {
            name: name.to_string(),
            ctl,
            config_toml: config_text(&cfg)?,
            settings_text,
        })
    }

    /// Pickling: the name and the configuration; the unpickled controller starts afresh
    /// (its internal state, e.g. the last plan, is not carried).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String, String))> {
        let f = py.import("mre._mre")?.getattr("_controller")?;
        Ok((f, (self.name.clone(), self.config_toml.clone())))
    }

    /// The controller's name.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// One control step: state [x1, x2, x3, v1, v2, v3] (m, m/s, relative to the ground),
    /// ground acceleration (m/s²), time `t` (s). Returns `(current A, force_desired N or None,
    /// info)`. A non-finite measurement gives the safe command (0 A) with
    /// `info["input_not_finite"]` set, as on the firmware.
    #[pyo3(signature = (state, ground_accel, t = None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        ground_accel: &Bound<'py, PyAny>,
        t: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(f64, Option<f64>, Bound<'py, PyDict>)> {
        let ground_accel: f64 = arg("ground_accel", ground_accel)?;
        let t: f64 = or("t", t, 0.0)?;
        let state = read_state(state)?;
        let c = self.ctl.step(&Measurement {
            t,
            state,
            ag: ground_accel,
        });
        Ok((c.current, c.force_desired, info(py, &c)?))
    }

    /// Forgets the internal state (previous plan, previous deflection, …).
    fn reset(&mut self) {
        self.ctl.reset();
    }

    /// `Controller("passive", current_a=2.0)`: the name and the settings it was given.
    fn __repr__(&self) -> String {
        let mut parts = vec![format!("'{}'", self.name)];
        parts.extend(self.settings_text.iter().cloned());
        format!("Controller({})", parts.join(", "))
    }
}

#[derive(Debug, Clone, Copy)]
// One plant per Python object, built once: the size gap (the isolator carries its clamp's
// parameter corner since issue 25) costs a few hundred bytes, not a copy per step.
#[allow(clippy::large_enum_variant)]
enum PlantKind {
    Isolated(IsolatedPlant<f64, FLOORS>),
    Fixed(FixedBasePlant<f64, FLOORS>),
}

/// The plant the simulator integrates (isolated, or the fixed base), for a user's own loop.
#[pyclass(module = "mre", name = "Plant", frozen)]
pub struct PyPlant {
    plant: PlantKind,
    base: String,
    config_toml: String,
}

/// A registered controller for the reference cabinet, from the configuration.
fn build(cfg: &Config, name: &str) -> mre_sim::Result<Box<dyn Controller<f64, FLOORS>>> {
    let building = cfg.building::<FLOORS>()?;
    let isolator = cfg.isolator()?;
    let btu = cfg.btu(building.total_mass())?;
    let c = registry::build::<FLOORS, STATES>(
        name,
        &cfg.controllers,
        isolator,
        btu,
        building,
        cfg.sim.ts,
    )?;
    Ok(Box::new(c))
}

fn plant_of(cfg: &Config, base: &str) -> Result<PlantKind, crate::errors::Failure> {
    let building = cfg.building::<FLOORS>()?;
    match base {
        "isolated" => Ok(PlantKind::Isolated(IsolatedPlant {
            building,
            isolator: cfg.isolator()?,
            btu: cfg.btu(building.total_mass())?,
        })),
        "fixed" => Ok(PlantKind::Fixed(FixedBasePlant { building })),
        other => Err(mre_sim::Error::config(
            "base",
            format!("must be \"isolated\" or \"fixed\", got {other:?}"),
        )
        .into()),
    }
}

impl PyPlant {
    fn act(&self, current: f64) -> Actuation<f64> {
        match self.plant {
            PlantKind::Isolated(_) => Actuation::Current(current),
            PlantKind::Fixed(_) => Actuation::Force(0.0),
        }
    }
}

#[pymethods]
impl PyPlant {
    /// `Plant(config=None, base="isolated")`: the cabinet of the configuration on the
    /// isolator, or on its storey 1 (`base="fixed"`).
    #[new]
    #[pyo3(signature = (config = None, base = None))]
    fn new(
        py: Python<'_>,
        config: Option<&Bound<'_, PyAny>>,
        base: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let base: String = or("base", base, "isolated".to_string())?;
        let base = base.as_str();
        let cfg = call_config(py, config, None, None, None, &[])?;
        Ok(Self {
            plant: plant_of(&cfg, base).py_err(py)?,
            base: base.to_string(),
            config_toml: config_text(&cfg)?,
        })
    }

    /// `Plant(base='isolated', n_floors=3)`.
    fn __repr__(&self) -> String {
        format!("Plant(base='{}', n_floors={})", self.base, self.n_floors())
    }

    /// Pickling: the configuration and the base condition.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String, String))> {
        let f = py.import("mre._mre")?.getattr("_plant")?;
        Ok((f, (self.config_toml.clone(), self.base.clone())))
    }

    /// Number of floors.
    #[getter]
    fn n_floors(&self) -> usize {
        FLOORS
    }

    /// One RK4 step of `dt` (s) from `state` with the ground acceleration at `t`, `t + dt/2`
    /// and `t + dt` (m/s², three numbers) and the coil current held (A; ignored on a fixed
    /// base). Returns the new state [x1, x2, x3, v1, v2, v3].
    #[pyo3(signature = (state, dt, ground_accel, current = None))]
    fn step<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        dt: &Bound<'py, PyAny>,
        ground_accel: &Bound<'py, PyAny>,
        current: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let dt: f64 = arg("dt", dt)?;
        let ag: Vec<f64> = arg("ground_accel", ground_accel)?;
        let ground_accel: [f64; 3] = ag.try_into().map_err(|v: Vec<f64>| {
            value_error(format!(
                "ground_accel must be 3 numbers (at t, t + dt/2, t + dt; m/s²), got {}",
                v.len()
            ))
        })?;
        let current: f64 = or("current", current, 0.0)?;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(value_error(format!(
                "dt must be a positive time step (s), got {dt}"
            )));
        }
        let s = read_state(state)?;
        let act = self.act(current);
        let next = match &self.plant {
            PlantKind::Isolated(p) => p.rk4_step(&s, dt, ground_accel, act),
            PlantKind::Fixed(p) => p.rk4_step(&s, dt, ground_accel, act),
        };
        Ok(state_array(py, &next))
    }

    /// Absolute floor accelerations (m/s²) at a state, ground acceleration (m/s²) and current (A).
    #[pyo3(signature = (state, ground_accel, current = None))]
    fn absolute_accel<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        ground_accel: &Bound<'py, PyAny>,
        current: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let ground_accel: f64 = arg("ground_accel", ground_accel)?;
        let current: f64 = or("current", current, 0.0)?;
        let s = read_state(state)?;
        let act = self.act(current);
        let a = match &self.plant {
            PlantKind::Isolated(p) => p.absolute_accel(&s, ground_accel, act),
            PlantKind::Fixed(p) => p.absolute_accel(&s, ground_accel, act),
        };
        Ok(a.iter().copied().collect::<Vec<_>>().into_pyarray(py))
    }

    /// Isolator force on floor 1 (N): MRE mounts plus rolling resistance; 0 on a fixed base.
    #[pyo3(signature = (state, current = None))]
    fn isolator_force(
        &self,
        state: &Bound<'_, PyAny>,
        current: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<f64> {
        let current: f64 = or("current", current, 0.0)?;
        let s = read_state(state)?;
        let act = self.act(current);
        Ok(match &self.plant {
            PlantKind::Isolated(p) => p.isolator_force(&s, act),
            PlantKind::Fixed(p) => p.isolator_force(&s, act),
        })
    }
}

fn config_text(cfg: &Config) -> PyResult<String> {
    toml::to_string(cfg).map_err(|e| value_error(format!("config: {e}")))
}

fn config_of(py: Python<'_>, text: &str) -> PyResult<Config> {
    Config::from_toml_named(text, "pickled configuration").py_err(py)
}

/// Rebuilds a pickled controller from its name and configuration (TOML).
#[pyfunction]
#[pyo3(name = "_controller")]
pub fn controller_from_parts(py: Python<'_>, name: &str, config: &str) -> PyResult<PyController> {
    let cfg = config_of(py, config)?;
    Ok(PyController {
        name: name.to_string(),
        ctl: build(&cfg, name).py_err(py)?,
        config_toml: config.to_string(),
        // The settings live on in the configuration; the repr shows the name only.
        settings_text: Vec::new(),
    })
}

/// Rebuilds a pickled plant from its configuration (TOML) and base condition.
#[pyfunction]
#[pyo3(name = "_plant")]
pub fn plant_from_parts(py: Python<'_>, config: &str, base: &str) -> PyResult<PyPlant> {
    let cfg = config_of(py, config)?;
    Ok(PyPlant {
        plant: plant_of(&cfg, base).py_err(py)?,
        base: base.to_string(),
        config_toml: config.to_string(),
    })
}
