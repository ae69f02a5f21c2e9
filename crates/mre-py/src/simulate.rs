//! Closed-loop runs from Python: `simulate` and `compare` over `mre_sim::scenario::Scenario`.
//! The integration runs with the GIL released; results come back as numpy arrays and the
//! `summary.json` text (the Python layer wraps them in `SimulationResult`).

use std::path::PathBuf;

use mre_control::registry::{FIXED_BASE, NAMES};
use mre_sim::compare::{table_markdown, table_rows, Entry};
use mre_sim::config::Config;
use mre_sim::record::GroundMotion;
use mre_sim::scenario::Scenario;
use mre_sim::sim::RunOutput;
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::args::{opt, type_error};
use crate::arrays::{options_to_array, rows_to_array};
use crate::config::{apply_settings, base_config};
use crate::errors::{value_error, IntoPy};
use crate::external::PyExternal;
use crate::interrupt;
use crate::record::PyRecord;

/// What the `record` argument names: the configuration's record, a name or path, or data.
pub enum RecordArg {
    /// Keep `[record] name` of the configuration (`elcentro` by default).
    FromConfig,
    /// `elcentro`, `elcentro-chopra` or a file path.
    Spec(String),
    /// A record given as data.
    Data(GroundMotion),
}

impl RecordArg {
    /// Reads the Python argument: `None`, a `str`, a path-like or an `mre.Record`.
    pub fn from_py(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let Some(obj) = obj.filter(|o| !o.is_none()) else {
            return Ok(Self::FromConfig);
        };
        if let Ok(r) = obj.cast::<PyRecord>() {
            return Ok(Self::Data(r.get().gm.clone()));
        }
        if let Ok(s) = obj.extract::<String>() {
            return Ok(Self::Spec(s));
        }
        if let Ok(p) = obj.extract::<PathBuf>() {
            return Ok(Self::Spec(p.display().to_string()));
        }
        Err(type_error(
            "record",
            "None, a bundled record's name (str), a file path or an mre.Record",
            obj,
        ))
    }
}

/// The scenario of a configuration and a record argument; every check of `Scenario::new`.
pub fn scenario(mut cfg: Config, rec: RecordArg) -> mre_sim::Result<Scenario> {
    match rec {
        RecordArg::FromConfig => Scenario::new(cfg),
        RecordArg::Spec(s) => {
            cfg.record.name = s;
            Scenario::new(cfg)
        }
        RecordArg::Data(gm) => {
            cfg.record.name = gm.name.clone();
            Scenario::with_record(cfg, gm)
        }
    }
}

/// What a run call's arguments make: its configuration and its record, checked; the scenario
/// itself is built off the GIL ([`ScenarioInputs::build`]).
pub struct ScenarioInputs {
    /// `config`, then `scale` and `duration`, then the keyword settings.
    pub config: Config,
    /// The `record` argument.
    pub record: RecordArg,
}

impl ScenarioInputs {
    /// The scenario: every check of `Scenario::new` (the record is read here).
    pub fn build(self) -> mre_sim::Result<Scenario> {
        scenario(self.config, self.record)
    }
}

/// The arguments every run call shares (`record`, `scale`, `duration`, `config`, keyword
/// `settings` for `controllers`): the record argument is read first, then the configuration
/// ([`call_config`]); errors name the argument.
pub fn scenario_from_args<'py>(
    py: Python<'py>,
    record: Option<&Bound<'py, PyAny>>,
    scale: Option<&Bound<'py, PyAny>>,
    duration: Option<&Bound<'py, PyAny>>,
    config: Option<&Bound<'py, PyAny>>,
    settings: Option<&Bound<'py, PyDict>>,
    controllers: &[&str],
) -> PyResult<ScenarioInputs> {
    let record = RecordArg::from_py(record)?;
    let config = call_config(py, config, scale, duration, settings, controllers)?;
    Ok(ScenarioInputs { config, record })
}

/// The configuration of a call: `config`, then `scale` and `duration`, then the settings.
pub fn call_config<'py>(
    py: Python<'py>,
    config: Option<&Bound<'py, PyAny>>,
    scale: Option<&Bound<'py, PyAny>>,
    duration: Option<&Bound<'py, PyAny>>,
    settings: Option<&Bound<'py, PyDict>>,
    controllers: &[&str],
) -> PyResult<Config> {
    let scale: Option<f64> = opt("scale", scale)?;
    let duration: Option<f64> = opt("duration", duration)?;
    let mut cfg = base_config(py, config)?;
    if let Some(s) = scale {
        cfg.record.scale = s;
    }
    if let Some(d) = duration {
        cfg.record.duration = Some(d);
    }
    apply_settings(cfg, settings, controllers)
}

fn counters<'py>(py: Python<'py>, out: &RunOutput) -> PyResult<Bound<'py, PyDict>> {
    // The names are those of `summary.json` (serde's, one schema: `mre_sim::sim::Counters`).
    let d = PyDict::new(py);
    for (name, value) in out.counters.pairs() {
        d.set_item(name, value)?;
    }
    Ok(d)
}

/// The names of the run counters, as in `summary.json` and `SimulationResult.counters`.
#[pyfunction]
#[pyo3(name = "_counter_names")]
pub fn counter_names() -> Vec<String> {
    mre_sim::sim::Counters::names()
}

/// One run: the fixed base or a controller by name (see `controllers()`), with its time
/// histories as arrays and its summary as the `summary.json` text.
#[pyfunction]
#[pyo3(name = "_simulate", signature = (controller, record = None, scale = None, duration = None, config = None, settings = None))]
pub fn simulate_raw<'py>(
    py: Python<'py>,
    controller: &str,
    record: Option<&Bound<'py, PyAny>>,
    scale: Option<&Bound<'py, PyAny>>,
    duration: Option<&Bound<'py, PyAny>>,
    config: Option<&Bound<'py, PyAny>>,
    settings: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let inputs = scenario_from_args(py, record, scale, duration, config, settings, &[controller])?;
    let name = controller.to_string();
    let (summary, out) = interrupt::run(py, move |_| -> mre_sim::Result<_> {
        inputs.build()?.run(&name)
    })?
    .py_err(py)?;
    result_dict(py, controller, &summary, &out)
}

/// A run's arrays, counters and summary text, as `_simulate` returns them.
pub fn result_dict<'py>(
    py: Python<'py>,
    controller: &str,
    summary: &mre_sim::report::Summary,
    out: &RunOutput,
) -> PyResult<Bound<'py, PyDict>> {
    let tr = &out.trace;
    let d = PyDict::new(py);
    d.set_item("controller", controller)?;
    d.set_item("time", tr.t.clone().into_pyarray(py))?;
    d.set_item("ground_accel", tr.ag.clone().into_pyarray(py))?;
    d.set_item("displacement", rows_to_array(py, &tr.x, tr.floors))?;
    d.set_item("velocity", rows_to_array(py, &tr.v, tr.floors))?;
    d.set_item("acceleration", rows_to_array(py, &tr.a, tr.floors))?;
    d.set_item("current", options_to_array(py, &tr.current))?;
    d.set_item("force_desired", options_to_array(py, &tr.f_desired))?;
    d.set_item("force_isolator", options_to_array(py, &tr.f_isolator))?;
    d.set_item("counters", counters(py, out)?)?;
    d.set_item("diverged_at_s", out.diverged_at_s)?;
    let json = serde_json::to_string(summary).map_err(|e| value_error(e.to_string()))?;
    d.set_item("summary_json", json)?;
    Ok(d)
}

/// One run with a controller written in Python (see `simulate(controller=obj)`), through the
/// same loop, safety clamp, counters and summary as the built-in controllers.
#[pyfunction]
#[pyo3(name = "_simulate_external", signature = (controller, name, record = None, scale = None, duration = None, config = None, settings = None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate_external<'py>(
    py: Python<'py>,
    controller: Bound<'py, PyAny>,
    name: &str,
    record: Option<&Bound<'py, PyAny>>,
    scale: Option<&Bound<'py, PyAny>>,
    duration: Option<&Bound<'py, PyAny>>,
    config: Option<&Bound<'py, PyAny>>,
    settings: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    if !controller.hasattr("step")? {
        return Err(pyo3::exceptions::PyTypeError::new_err(
            "controller must be a name (str) or an object with a step(t, state, ground_accel) \
             -> current method",
        ));
    }
    let sc = scenario_from_args(py, record, scale, duration, config, settings, &[])?
        .build()
        .py_err(py)?;
    let mut ext = PyExternal::new(py, controller);
    let run = sc.run_external(name, &mut ext);
    if let Some(e) = ext.into_error(name) {
        return Err(e);
    }
    let (summary, out) = run.py_err(py)?;
    result_dict(py, name, &summary, &out)
}

/// Named summaries (`summary.json` text), the table rows (JSON text, if any) and the table as
/// Markdown (as `mre-sim compare` prints it).
type Runs = (Vec<(String, String)>, Option<(String, String)>);

/// What `_compare` returns: `[(label, summary.json text)]` and the table (rows as JSON text,
/// Markdown) when the fixed base ran.
type Compared<'py> = (Bound<'py, PyList>, Option<(String, String)>);

/// One column of a comparison: a label, the controller it runs, and its own configuration.
struct Variant {
    label: String,
    controller: String,
    config: Config,
}

/// Reads `(label, controller, settings or None)` triples; the settings of a variant go on top
/// of the call's configuration (`dt`, `ts`, … to `[sim]`, the rest to the controller).
fn variants<'py>(
    py: Python<'py>,
    list: &Bound<'py, PyAny>,
    base: &Config,
) -> PyResult<Vec<Variant>> {
    let list = list
        .cast::<PyList>()
        .map_err(|_| type_error("variants", "a list of (label, controller, settings)", list))?;
    let mut out: Vec<Variant> = Vec::with_capacity(list.len());
    for (k, item) in list.iter().enumerate() {
        let (label, controller, settings): (String, String, Option<Bound<'py, PyDict>>) =
            item.extract().map_err(|_| {
                type_error(
                    &format!("variants[{k}]"),
                    "(label, controller, settings)",
                    &item,
                )
            })?;
        if out.iter().any(|v| v.label == label) {
            return Err(value_error(format!(
                "compare: the label `{label}` is given twice; every configuration needs its own"
            )));
        }
        let config = apply_settings(base.clone(), settings.as_ref(), &[controller.as_str()])
            .map_err(|e| {
                let msg = format!("compare variant `{label}`: {}", e.value(py));
                if e.is_instance_of::<pyo3::exceptions::PyTypeError>(py) {
                    pyo3::exceptions::PyTypeError::new_err(msg)
                } else {
                    value_error(msg)
                }
            })?;
        out.push(Variant {
            label,
            controller,
            config,
        });
    }
    Ok(out)
}

/// Several runs on one record: `([(label, summary.json text)], (table.csv rows as JSON text,
/// table.md text) or None)` in the order given (default: the fixed base, then every
/// registered controller). `variants` is a list of `(label, controller, settings or None)`.
/// The rows (peaks and reductions against the fixed base, `mre_sim::compare::TableRow`)
/// exist when the fixed base is among the runs. Ctrl-C stops it between runs.
#[pyfunction]
#[pyo3(name = "_compare", signature = (variants = None, record = None, scale = None, duration = None, config = None, settings = None))]
pub fn compare_raw<'py>(
    py: Python<'py>,
    variants: Option<&Bound<'py, PyAny>>,
    record: Option<&Bound<'py, PyAny>>,
    scale: Option<&Bound<'py, PyAny>>,
    duration: Option<&Bound<'py, PyAny>>,
    config: Option<&Bound<'py, PyAny>>,
    settings: Option<&Bound<'py, PyDict>>,
) -> PyResult<Compared<'py>> {
    let default: Vec<(String, String, Option<Bound<'py, PyDict>>)> = std::iter::once(FIXED_BASE)
        .chain(NAMES.iter().copied())
        .map(|n| (n.to_string(), n.to_string(), None))
        .collect();
    let list = match variants.filter(|v| !v.is_none()) {
        Some(v) => v.clone(),
        None => PyList::new(py, default)?.into_any(),
    };
    // Keyword settings apply to every listed controller that has them.
    let names: Vec<String> = list
        .try_iter()?
        .map(|item| item?.get_item(1)?.extract::<String>())
        .collect::<PyResult<_>>()
        .unwrap_or_default();
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let ScenarioInputs {
        config: cfg,
        record: rec,
    } = scenario_from_args(py, record, scale, duration, config, settings, &refs)?;
    let vs = self::variants(py, &list, &cfg)?;
    if vs.is_empty() {
        return Err(value_error("compare needs at least one controller"));
    }
    let runs = interrupt::run(py, move |cancel| run_variants(vs, &rec, &cancel))?.py_err(py)?;
    Ok((PyList::new(py, runs.0)?, runs.1))
}

/// The runs of a comparison, in order, and its table when the fixed base is among them;
/// stops between runs once `cancel` is set (the caller has raised KeyboardInterrupt then).
fn run_variants(
    vs: Vec<Variant>,
    rec: &RecordArg,
    cancel: &interrupt::Cancel,
) -> mre_sim::Result<Runs> {
    let mut out = Vec::with_capacity(vs.len());
    let mut entries = Vec::with_capacity(vs.len());
    let json = |e: serde_json::Error| mre_sim::Error::Compare(e.to_string());
    let with_fixed = vs.iter().any(|v| v.controller == FIXED_BASE);
    for v in vs {
        if cancel.is_set() {
            return Ok((out, None));
        }
        let sc = scenario(v.config, clone_record(rec))?;
        let (mut summary, output) = sc.run(&v.controller)?;
        summary.controller = v.label.clone();
        out.push((
            v.label.clone(),
            serde_json::to_string(&summary).map_err(json)?,
        ));
        entries.push(Entry {
            label: v.label,
            summary,
            output,
        });
    }
    let table = if with_fixed {
        let rows = table_rows(&entries)?;
        let s = &entries[0].summary;
        let title = format!("{} x{} ({:.2} s)", s.record, s.scale, s.duration_s);
        Some((
            serde_json::to_string(&rows).map_err(json)?,
            table_markdown(&rows, &title),
        ))
    } else {
        None
    };
    Ok((out, table))
}

/// The main job, as `mre-sim compare` runs it: the variants of
/// `mre_sim::compare::default_variants` (fixed base, passive 0 A and the highest safe constant
/// current, every controller, the MPC band options) on the record; returns as `_compare`.
#[pyfunction]
#[pyo3(name = "_compare_main", signature = (record = None, scale = None, duration = None, config = None))]
pub fn compare_main<'py>(
    py: Python<'py>,
    record: Option<&Bound<'py, PyAny>>,
    scale: Option<&Bound<'py, PyAny>>,
    duration: Option<&Bound<'py, PyAny>>,
    config: Option<&Bound<'py, PyAny>>,
) -> PyResult<Compared<'py>> {
    let rec = RecordArg::from_py(record)?;
    let cfg = call_config(py, config, scale, duration, None, &[])?;
    // The variants too are made off the GIL: the highest safe constant current is a search
    // over runs (seconds).
    let runs = interrupt::run(py, move |cancel| {
        let vs: Vec<Variant> = mre_sim::compare::default_variants(&cfg)?
            .into_iter()
            .map(|v| {
                let mut config = cfg.clone();
                (v.tweak)(&mut config);
                Variant {
                    label: v.label,
                    controller: v.controller,
                    config,
                }
            })
            .collect();
        if cancel.is_set() {
            return Ok((Vec::new(), None));
        }
        run_variants(vs, &rec, &cancel)
    })?
    .py_err(py)?;
    Ok((PyList::new(py, runs.0)?, runs.1))
}

fn clone_record(r: &RecordArg) -> RecordArg {
    match r {
        RecordArg::FromConfig => RecordArg::FromConfig,
        RecordArg::Spec(s) => RecordArg::Spec(s.clone()),
        RecordArg::Data(g) => RecordArg::Data(g.clone()),
    }
}

/// The names `simulate` accepts: the fixed base, then the registered controllers.
#[pyfunction]
pub fn controllers() -> Vec<&'static str> {
    std::iter::once(FIXED_BASE)
        .chain(NAMES.iter().copied())
        .collect()
}
