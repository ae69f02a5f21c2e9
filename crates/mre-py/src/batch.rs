//! Many runs for `mre.sweep`: a batch of job descriptions in, one row of evaluation indices
//! (`mre_sim::indices::Indices`, J1–J12, as `mre-sim suite` computes them) per job out. The
//! Python layer spreads batches over threads or a Dask cluster; a batch runs in order, off
//! the GIL, and stops between runs on Ctrl-C. Also the writer of a run folder
//! (`summary.json`, `timeseries.csv`, as `mre-sim run --out` writes them).

use std::path::PathBuf;

use mre_sim::indices::{Indices, INDEX_NAMES};
use mre_sim::report::Summary;
use mre_sim::sim::{RunOutput, Trace};
use mre_sim::suite::csv_header;
use numpy::PyReadonlyArrayDyn;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::args::{arg, opt, or};
use crate::bound::{settings_from_args, start_controllers, BoundArgs};
use crate::errors::{value_error, Failure, IntoPy};
use crate::interrupt;
use crate::simulate::{call_config, result_dict, scenario, RecordArg};

/// Index columns and their definitions: `(column, definition, unit)` in J1 … J12 order; the
/// columns are those of `suite.csv`.
#[pyfunction]
#[pyo3(name = "_index_columns")]
pub fn index_columns() -> Vec<(String, &'static str, &'static str)> {
    let header = csv_header();
    let first = header
        .iter()
        .position(|h| h.starts_with("J1_"))
        .unwrap_or(0);
    header[first..first + INDEX_NAMES.len()]
        .iter()
        .zip(INDEX_NAMES)
        .map(|(h, (_, def, unit))| (h.clone(), def, unit))
        .collect()
}

struct Job {
    label: String,
    controller: String,
    /// A bound job: the clairvoyant schedule of these settings instead of a controller.
    bound: Option<mre_sim::bound::BoundSettings>,
    keep_trace: bool,
    config: mre_sim::config::Config,
    record: RecordArg,
}

fn job(py: Python<'_>, k: usize, d: &Bound<'_, PyDict>) -> PyResult<Job> {
    let get = |key: &str| d.get_item(key);
    let what = |key: &str| format!("jobs[{k}][{key:?}]");
    let bound = match get("bound")? {
        Some(b) if !b.is_none() => Some(bound_job(py, k, &b)?),
        _ => None,
    };
    let controller: String = match (&bound, get("controller")?) {
        (Some(_), Some(c)) if !c.is_none() => {
            return Err(value_error(format!(
                "jobs[{k}] has both \"bound\" and \"controller\" ({}): a job is a bound or a \
                 controller's run",
                c.repr()?
            )))
        }
        (Some(bs), _) => format!("clairvoyant-{}", bs.target.name()),
        (None, Some(c)) => arg(&what("controller"), &c)?,
        (None, None) => {
            return Err(value_error(format!(
                "jobs[{k}] has no \"controller\" (nor \"bound\")"
            )))
        }
    };
    // Keyword settings go to the controller, or to a bound's starting controllers.
    let takers: Vec<&str> = match &bound {
        Some(bs) => start_controllers(bs),
        None => vec![controller.as_str()],
    };
    let record = RecordArg::from_py(get("record")?.as_ref())?;
    let settings =
        match get("settings")? {
            Some(s) if !s.is_none() => Some(s.cast_into::<PyDict>().map_err(|e| {
                crate::args::type_error(&what("settings"), "a dict", &e.into_inner())
            })?),
            _ => None,
        };
    let config = get("config")?;
    let scale = get("scale")?;
    let duration = get("duration")?;
    let mut cfg = call_config(
        py,
        config.as_ref(),
        scale.as_ref(),
        duration.as_ref(),
        settings.as_ref(),
        &takers,
    )?;
    if let Some(level) = opt::<f64>(&what("level_g"), get("level_g")?.as_ref())? {
        cfg.record.pga_g = Some(level);
    }
    let label: String = or(&what("label"), get("label")?.as_ref(), controller.clone())?;
    let keep_trace: bool = or(&what("keep_trace"), get("keep_trace")?.as_ref(), false)?;
    Ok(Job {
        label,
        controller,
        bound,
        keep_trace,
        config: cfg,
        record,
    })
}

/// The settings of a job's `"bound"` dict: the keyword arguments of `mre.bound` (`objective`,
/// `weights`, `rate_penalty`, `max_time_s`, `max_iter`, `starts`, `coarse_blocks`,
/// `lbfgs_memory`); another key is refused.
fn bound_job(
    py: Python<'_>,
    k: usize,
    b: &Bound<'_, PyAny>,
) -> PyResult<mre_sim::bound::BoundSettings> {
    let prefix = format!("jobs[{k}][\"bound\"]");
    let d = b
        .cast::<PyDict>()
        .map_err(|_| crate::args::type_error(&prefix, "a dict of bound settings", b))?;
    const KEYS: [&str; 8] = [
        "objective",
        "weights",
        "rate_penalty",
        "max_time_s",
        "max_iter",
        "starts",
        "coarse_blocks",
        "lbfgs_memory",
    ];
    for key in d.keys() {
        let key: String = arg(&format!("{prefix} key"), &key)?;
        if !KEYS.contains(&key.as_str()) {
            return Err(value_error(format!(
                "{prefix}: unknown setting `{key}`; known: {}",
                KEYS.join(", ")
            )));
        }
    }
    let get = |key: &str| d.get_item(key);
    let (objective, weights, rate_penalty) =
        (get("objective")?, get("weights")?, get("rate_penalty")?);
    let (max_time_s, max_iter, starts) = (get("max_time_s")?, get("max_iter")?, get("starts")?);
    let (coarse_blocks, lbfgs_memory) = (get("coarse_blocks")?, get("lbfgs_memory")?);
    settings_from_args(
        py,
        &BoundArgs {
            objective: objective.as_ref(),
            weights: weights.as_ref(),
            rate_penalty: rate_penalty.as_ref(),
            max_time_s: max_time_s.as_ref(),
            max_iter: max_iter.as_ref(),
            starts: starts.as_ref(),
            coarse_blocks: coarse_blocks.as_ref(),
            lbfgs_memory: lbfgs_memory.as_ref(),
        },
        &prefix,
    )
}

struct Done {
    summary: Summary,
    out: Option<RunOutput>,
    indices: [f64; 12],
    scale: f64,
}

/// Runs a batch of jobs, in order. Each job is a dict: `controller` (a name of
/// `controllers()`) or `bound` (a dict of `mre.bound`'s settings: the clairvoyant schedule,
/// run as `clairvoyant-<objective>`), and optionally `record`, `level_g` (a target PGA, g) or `scale`,
/// `duration` (s), `config`, `settings` (as for `simulate`), `label` (for errors) and
/// `keep_trace`. Returns one dict per job: `indices` (J1 … J12 in the units of
/// `_index_columns()`), `scale`, `summary_json`, and the time histories as `_simulate` gives
/// them under `trace` when `keep_trace` is true.
#[pyfunction]
#[pyo3(name = "_run_jobs")]
pub fn run_jobs<'py>(py: Python<'py>, jobs: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyList>> {
    let list = jobs
        .cast::<PyList>()
        .map_err(|_| crate::args::type_error("jobs", "a list of dicts", jobs))?;
    let mut parsed = Vec::with_capacity(list.len());
    for (k, item) in list.iter().enumerate() {
        let d = item
            .cast::<PyDict>()
            .map_err(|_| crate::args::type_error(&format!("jobs[{k}]"), "a dict", &item))?;
        parsed.push(job(py, k, d)?);
    }
    let done = interrupt::run(py, move |cancel| -> Result<Vec<Done>, Failure> {
        let mut out = Vec::with_capacity(parsed.len());
        for j in parsed {
            if cancel.is_set() {
                break;
            }
            let what = format!("run `{}`", j.label);
            let sc = scenario(j.config, j.record).map_err(|e| Failure::context(&what, &e))?;
            let ran = match &j.bound {
                Some(bs) => mre_sim::bound::bound(&sc, bs, Some(&*cancel.shared()), &mut |_, _| {})
                    .map(|b| (b.summary, b.run)),
                None => sc.run(&j.controller),
            };
            let (summary, run) = ran.map_err(|e| Failure::context(&what, &e))?;
            let indices = Indices::of(&summary, &run.trace).values();
            out.push(Done {
                summary,
                out: j.keep_trace.then_some(run),
                indices,
                scale: sc.scale(),
            });
        }
        Ok(out)
    })?
    .py_err(py)?;
    let rows = PyList::empty(py);
    for d in done {
        let row = PyDict::new(py);
        row.set_item("indices", d.indices.to_vec())?;
        row.set_item("scale", d.scale)?;
        let json = serde_json::to_string(&d.summary).map_err(|e| value_error(e.to_string()))?;
        row.set_item("summary_json", json)?;
        if let Some(out) = &d.out {
            row.set_item(
                "trace",
                result_dict(py, &d.summary.controller, &d.summary, out)?,
            )?;
        }
        rows.append(row)?;
    }
    Ok(rows)
}

pub(crate) fn column(
    name: &str,
    a: &PyReadonlyArrayDyn<'_, f64>,
    n: usize,
    cols: usize,
) -> PyResult<Vec<f64>> {
    let v = a.as_array();
    let ok = match v.ndim() {
        1 => cols == 1 && v.len() == n,
        2 => v.shape() == [n, cols],
        _ => false,
    };
    if !ok {
        return Err(value_error(format!(
            "{name} has shape {:?}; expected ({n}, {cols})",
            v.shape()
        )));
    }
    Ok(v.iter().copied().collect())
}

fn optional(v: Vec<f64>) -> Vec<Option<f64>> {
    v.into_iter().map(|x| x.is_finite().then_some(x)).collect()
}

/// Writes a run folder: `summary.json` (from its JSON text) and `timeseries.csv` (from the
/// arrays: time `(n,)`, ground acceleration `(n,)`, displacement, velocity, acceleration
/// `(n, floors)`, current and forces `(n,)` with NaN where a value does not apply), exactly
/// as `mre-sim run --out` writes them.
#[pyfunction]
#[pyo3(name = "_save_run")]
#[allow(clippy::too_many_arguments)]
pub fn save_run(
    py: Python<'_>,
    dir: &Bound<'_, PyAny>,
    summary_json: &str,
    time: PyReadonlyArrayDyn<'_, f64>,
    ground_accel: PyReadonlyArrayDyn<'_, f64>,
    displacement: PyReadonlyArrayDyn<'_, f64>,
    velocity: PyReadonlyArrayDyn<'_, f64>,
    acceleration: PyReadonlyArrayDyn<'_, f64>,
    current: PyReadonlyArrayDyn<'_, f64>,
    force_desired: PyReadonlyArrayDyn<'_, f64>,
    force_isolator: PyReadonlyArrayDyn<'_, f64>,
) -> PyResult<()> {
    let dir: PathBuf = arg("dir", dir)?;
    let summary: Summary =
        serde_json::from_str(summary_json).map_err(|e| value_error(format!("summary: {e}")))?;
    let n = time.as_array().len();
    let floors = summary.peak_abs_accel_mps2.len();
    let trace = Trace {
        floors,
        t: column("time", &time, n, 1)?,
        ag: column("ground_accel", &ground_accel, n, 1)?,
        x: column("displacement", &displacement, n, floors)?,
        v: column("velocity", &velocity, n, floors)?,
        a: column("acceleration", &acceleration, n, floors)?,
        current: optional(column("current", &current, n, 1)?),
        f_desired: optional(column("force_desired", &force_desired, n, 1)?),
        f_isolator: optional(column("force_isolator", &force_isolator, n, 1)?),
    };
    let out = RunOutput {
        trace,
        counters: Default::default(),
        diverged_at_s: summary.diverged_at_s,
        wall_time_s: summary.wall_time_s,
    };
    py.detach(|| mre_sim::scenario::write_run(&dir, &summary, &out))
        .py_err(py)
}
