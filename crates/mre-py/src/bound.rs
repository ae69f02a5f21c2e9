//! The physical limit from Python (issue 22 §7): `_bound`, the clairvoyant current schedule
//! of `mre_sim::bound` (DESIGN §12) on one record, computed with the GIL released. It returns
//! what `_simulate` returns for the schedule replayed by the closed loop, plus the schedule
//! (commanded and applied, one current per control period) and what the starts reached; the
//! Python layer (`mre.bound`) wraps it in a `SimulationResult` with `.schedule` set.

use std::time::Duration;

use mre_sim::bound::{self, BoundSettings, SolverSettings, Target, BEST_CONSTANT};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::args::{arg, opt, or, type_error};
use crate::errors::{value_error, IntoPy};
use crate::interrupt;
use crate::simulate::{result_dict, scenario_from_args};

/// The starts argument: `None` (the best constant only) or a list of names.
fn starts_arg(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Vec<String>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(vec![BEST_CONSTANT.to_string()]);
    };
    let expected = "a list of start names (str): \"best-constant\" or controller names";
    if obj.is_instance_of::<PyString>() {
        return Err(type_error(name, expected, obj));
    }
    obj.extract::<Vec<String>>()
        .map_err(|_| type_error(name, expected, obj))
}

/// The coarse-to-fine levels argument: `None` (the default 16, 4, 1) or a sequence of
/// integers (periods per block); each item's error names it (`coarse_blocks[1]`).
fn coarse_blocks_arg(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<Vec<usize>>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    let expected = "a sequence of integers (control periods per block, e.g. [16, 4, 1])";
    if obj.is_instance_of::<PyString>() || obj.is_instance_of::<pyo3::types::PyBytes>() {
        return Err(type_error(name, expected, obj));
    }
    let items = obj
        .try_iter()
        .map_err(|_| type_error(name, expected, obj))?;
    let mut out = Vec::new();
    for (i, item) in items.enumerate() {
        out.push(arg::<usize>(&format!("{name}[{i}]"), &item?)?);
    }
    Ok(Some(out))
}

/// The objective of a name and optional weights (`mix` only).
fn target_of(objective: &str, weights: Option<Vec<f64>>) -> PyResult<Target> {
    let target = match objective {
        "j2" => Target::J2,
        "j1" => Target::J1,
        "mix" => {
            let w = weights.clone().unwrap_or_else(|| vec![1.0, 1.0]);
            if w.len() != 2 {
                return Err(value_error(format!(
                    "bound: weights must be two numbers (a, b) of J2 and J1, got {} value(s)",
                    w.len()
                )));
            }
            Target::Mix { a: w[0], b: w[1] }
        }
        o => {
            return Err(value_error(format!(
                "bound: objective `{o}` is unknown; expected \"j2\", \"j1\" or \"mix\""
            )))
        }
    };
    if weights.is_some() && !matches!(target, Target::Mix { .. }) {
        return Err(value_error(
            "bound: weights apply to objective=\"mix\" only",
        ));
    }
    Ok(target)
}

/// The optional bound arguments of `_bound` (and of a `"bound"` job of `_run_jobs`).
pub struct BoundArgs<'a, 'py> {
    /// `"j2"` (default), `"j1"` or `"mix"`.
    pub objective: Option<&'a Bound<'py, PyAny>>,
    /// `(a, b)` of the mix.
    pub weights: Option<&'a Bound<'py, PyAny>>,
    /// Weight of the current-variation penalty (default 0).
    pub rate_penalty: Option<&'a Bound<'py, PyAny>>,
    /// Wall time per start and stage (s, default 5).
    pub max_time_s: Option<&'a Bound<'py, PyAny>>,
    /// Iterations per start and stage (default 200).
    pub max_iter: Option<&'a Bound<'py, PyAny>>,
    /// Start names (default the best constant only).
    pub starts: Option<&'a Bound<'py, PyAny>>,
    /// Coarse-to-fine levels of the first stage (periods per block; default 16, 4, 1).
    pub coarse_blocks: Option<&'a Bound<'py, PyAny>>,
    /// L-BFGS memory of the solver (pairs; default 30).
    pub lbfgs_memory: Option<&'a Bound<'py, PyAny>>,
}

/// The bound settings of the arguments, checked; errors name the argument, prefixed with
/// `prefix` (e.g. `jobs[3]["bound"]`, empty for `_bound`'s own arguments).
pub fn settings_from_args(
    py: Python<'_>,
    a: &BoundArgs<'_, '_>,
    prefix: &str,
) -> PyResult<BoundSettings> {
    let name = |k: &str| {
        if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}[{k:?}]")
        }
    };
    let objective: String = or(&name("objective"), a.objective, "j2".to_string())?;
    let weights: Option<Vec<f64>> = opt(&name("weights"), a.weights)?;
    let rate_penalty: f64 = or(&name("rate_penalty"), a.rate_penalty, 0.0)?;
    let max_time_s: f64 = or(&name("max_time_s"), a.max_time_s, 5.0)?;
    let max_iter: usize = or(&name("max_iter"), a.max_iter, 200)?;
    let starts = starts_arg(a.starts, &name("starts"))?;
    let coarse_blocks = coarse_blocks_arg(a.coarse_blocks, &name("coarse_blocks"))?;
    let lbfgs_memory: Option<usize> = opt(&name("lbfgs_memory"), a.lbfgs_memory)?;
    let target = target_of(&objective, weights)?;
    if lbfgs_memory == Some(0) {
        return Err(value_error(format!(
            "bound: {} must be at least 1 (pairs), got 0",
            name("lbfgs_memory")
        )));
    }
    let defaults = BoundSettings::default();
    if !(max_time_s.is_finite() && max_time_s > 0.0) {
        return Err(value_error(format!(
            "bound: {} must be a positive number of seconds, got {max_time_s}",
            name("max_time_s")
        )));
    }
    let bs = BoundSettings {
        target,
        rate_penalty,
        solver: SolverSettings {
            max_iter,
            max_time: Duration::from_secs_f64(max_time_s),
            lbfgs_memory: lbfgs_memory.unwrap_or(defaults.solver.lbfgs_memory),
            ..defaults.solver
        },
        starts,
        coarse_blocks: coarse_blocks.unwrap_or_else(|| defaults.coarse_blocks.clone()),
        ..defaults
    };
    bs.validate().py_err(py)?;
    Ok(bs)
}

/// The controllers whose keyword settings a bound takes: its starts other than the best
/// constant.
pub fn start_controllers(bs: &BoundSettings) -> Vec<&str> {
    bs.starts
        .iter()
        .map(String::as_str)
        .filter(|s| *s != BEST_CONSTANT)
        .collect()
}

/// The clairvoyant schedule of one record for `objective` (`j2`, `j1` or `mix`), replayed by
/// the closed loop: the `_simulate` dict plus `schedule_t` (s, start of each period),
/// `commanded` and `applied` (A, one per period), `ts` (s), `objective`, `best_j1` and
/// `best_j2` (the constant currents best for each index: `current_a`, `j1`, `j2`), `starts`
/// (JSON text: what each start reached), `best_start` and `bound_wall_time_s` (s).
/// `max_time_s` and `max_iter` bound each start and stage of the solver; `coarse_blocks` and
/// `lbfgs_memory` set its coarse-to-fine levels and L-BFGS memory. Also `settings_json` (JSON
/// text: every setting the bound ran with) and `convergence` (one dict a start, in order:
/// `start`, and `iteration`, `objective`, `pg_norm` arrays).
#[pyfunction]
#[pyo3(name = "_bound", signature = (record = None, objective = None, scale = None, duration = None, config = None, settings = None, weights = None, rate_penalty = None, max_time_s = None, max_iter = None, starts = None, coarse_blocks = None, lbfgs_memory = None))]
#[allow(clippy::too_many_arguments)]
pub fn bound_raw<'py>(
    py: Python<'py>,
    record: Option<&Bound<'py, PyAny>>,
    objective: Option<&Bound<'py, PyAny>>,
    scale: Option<&Bound<'py, PyAny>>,
    duration: Option<&Bound<'py, PyAny>>,
    config: Option<&Bound<'py, PyAny>>,
    settings: Option<&Bound<'py, PyDict>>,
    weights: Option<&Bound<'py, PyAny>>,
    rate_penalty: Option<&Bound<'py, PyAny>>,
    max_time_s: Option<&Bound<'py, PyAny>>,
    max_iter: Option<&Bound<'py, PyAny>>,
    starts: Option<&Bound<'py, PyAny>>,
    coarse_blocks: Option<&Bound<'py, PyAny>>,
    lbfgs_memory: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let bs = settings_from_args(
        py,
        &BoundArgs {
            objective,
            weights,
            rate_penalty,
            max_time_s,
            max_iter,
            starts,
            coarse_blocks,
            lbfgs_memory,
        },
        "",
    )?;
    // Keyword settings: `[sim]` keys, or settings of the controllers named as starts.
    let ctl = start_controllers(&bs);
    let inputs = scenario_from_args(py, record, scale, duration, config, settings, &ctl)?;
    let res = interrupt::run(py, move |cancel| -> mre_sim::Result<_> {
        let sc = inputs.build()?;
        let stop = cancel.shared();
        bound::bound(&sc, &bs, Some(&*stop), &mut |_, _| {})
    })?
    .py_err(py)?;
    let label = res.summary.controller.clone();
    let d = result_dict(py, &label, &res.summary, &res.run)?;
    let t: Vec<f64> = (0..res.commanded.len())
        .map(|j| j as f64 * res.ts)
        .collect();
    d.set_item("schedule_t", t.into_pyarray(py))?;
    d.set_item("commanded", res.commanded.clone().into_pyarray(py))?;
    d.set_item("applied", res.applied.clone().into_pyarray(py))?;
    d.set_item("ts", res.ts)?;
    d.set_item("objective", res.target.name())?;
    for (key, b) in [("best_j1", &res.best_j1), ("best_j2", &res.best_j2)] {
        let c = PyDict::new(py);
        c.set_item("current_a", b.current_a)?;
        c.set_item("j1", b.j1)?;
        c.set_item("j2", b.j2)?;
        d.set_item(key, c)?;
    }
    let json = serde_json::to_string(&res.starts).map_err(|e| value_error(e.to_string()))?;
    d.set_item("starts_json", json)?;
    d.set_item("best_start", res.starts[res.best_start].start.clone())?;
    d.set_item("bound_wall_time_s", res.wall_time_s)?;
    d.set_item("settings_json", res.settings.to_json().to_string())?;
    let conv = pyo3::types::PyList::empty(py);
    for (r, h) in res.starts.iter().zip(&res.histories) {
        let c = PyDict::new(py);
        c.set_item("start", r.start.clone())?;
        let col = |f: fn(&bound::IterRecord) -> f64| -> Vec<f64> { h.iter().map(f).collect() };
        c.set_item("iteration", col(|e| e.iteration as f64).into_pyarray(py))?;
        c.set_item("objective", col(|e| e.objective).into_pyarray(py))?;
        c.set_item("pg_norm", col(|e| e.pg_norm).into_pyarray(py))?;
        conv.append(c)?;
    }
    d.set_item("convergence", conv)?;
    Ok(d)
}
