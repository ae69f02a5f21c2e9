//! Planar runs from Python (DESIGN §14): `_simulate_planar`, the cabinet in plan on two pads
//! under a record pair, through the same loop, controllers, refusals and summary as
//! `mre-sim run --planar` (`mre_sim::planar_job` reads the arguments for both).

use mre_model::planar::{Plan, PADS};
use mre_sim::planar_job::{self, ArgNames};
use mre_sim::planar_report::PlanarScenario;
use mre_sim::planar_sim::PlanarRunOutput;
use mre_sim::record_pair::GroundPair;
use numpy::ndarray::{Array2, Array3};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::args::{opt, type_error};
use crate::errors::{value_error, IntoPy};
use crate::interrupt;
use crate::record::PyRecord;
use crate::simulate::call_config;

/// The Python argument names, for the messages.
const NAMES: ArgNames = ArgNames {
    current: "currents",
    tie_pads: "tie_pads",
};

/// What the planar `record` argument names.
enum PairArg {
    /// A bundled pair (`elcentro-pair`, …) or a single record's name or path (along x).
    Spec(String),
    /// Two records as data, along x then y.
    Data(GroundPair),
}

fn pair_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<PairArg> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(PairArg::Spec("elcentro-pair".into()));
    };
    if let Ok(s) = obj.extract::<String>() {
        return Ok(PairArg::Spec(s));
    }
    if let Ok(t) = obj.cast::<PyTuple>() {
        if let Ok((x, y)) = t.extract::<(Bound<'_, PyRecord>, Bound<'_, PyRecord>)>() {
            let (x, y) = (x.get().gm.clone(), y.get().gm.clone());
            let name = format!("{}+{}", x.name, y.name);
            return GroundPair::new(name, x, y)
                .map(PairArg::Data)
                .py_err(obj.py());
        }
    }
    if let Ok(p) = obj.extract::<std::path::PathBuf>() {
        return Ok(PairArg::Spec(p.display().to_string()));
    }
    Err(type_error(
        "record",
        "None, a record pair's name (str, e.g. \"elcentro-pair\"), a single record's name or \
         path (along x), or a tuple (mre.Record along x, mre.Record along y)",
        obj,
    ))
}

/// `currents`: absent, one number (both pads) or a sequence of one or two.
fn currents_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Vec<f64>>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    if let Ok(Some(i)) = opt::<f64>("currents", Some(obj)) {
        return Ok(Some(vec![i]));
    }
    opt::<Vec<f64>>("currents", Some(obj)).map_err(|_| {
        type_error(
            "currents",
            "a number (both pads) or a sequence of two numbers (A, pad 1 first)",
            obj,
        )
    })
}

fn rows3(tr_rows: &[[f64; 3]], n: usize, floors: usize) -> Array3<f64> {
    let flat: Vec<f64> = tr_rows.iter().flatten().copied().collect();
    Array3::from_shape_vec((n, floors, 3), flat).unwrap_or_else(|_| Array3::zeros((0, floors, 3)))
}

fn rows2(flat: Vec<f64>, n: usize, cols: usize) -> Array2<f64> {
    Array2::from_shape_vec((n, cols), flat).unwrap_or_else(|_| Array2::zeros((0, cols)))
}

/// The arrays, counters and summary of a planar run, as `_simulate_planar` returns them.
fn result_dict<'py>(
    py: Python<'py>,
    summary_json: String,
    out: &PlanarRunOutput,
) -> PyResult<Bound<'py, PyDict>> {
    let tr = &out.trace;
    let (n, f) = (tr.len(), tr.floors);
    let d = PyDict::new(py);
    d.set_item("time", tr.t.clone().into_pyarray(py))?;
    let ag: Vec<f64> = tr.ag.iter().flatten().copied().collect();
    d.set_item("ground_accel", rows2(ag, n, 2).into_pyarray(py))?;
    d.set_item("displacement", rows3(&tr.q, n, f).into_pyarray(py))?;
    d.set_item("velocity", rows3(&tr.v, n, f).into_pyarray(py))?;
    d.set_item("acceleration", rows3(&tr.a, n, f).into_pyarray(py))?;
    d.set_item(
        "corner_accel",
        rows2(tr.corner.clone(), n, f).into_pyarray(py),
    )?;
    let cur: Vec<f64> = tr.current.iter().flatten().copied().collect();
    d.set_item("current", rows2(cur, n, PADS).into_pyarray(py))?;
    let stroke: Vec<f64> = tr.stroke.iter().flatten().copied().collect();
    d.set_item("stroke", rows2(stroke, n, PADS).into_pyarray(py))?;
    d.set_item("control", tr.control.clone().into_pyarray(py))?;
    d.set_item("clamped_steps", out.clamped_steps.to_vec())?;
    d.set_item("control_steps", out.control_steps)?;
    d.set_item("diverged_at_s", out.diverged_at_s)?;
    d.set_item("summary_json", summary_json)?;
    Ok(d)
}

/// One planar run: the fixed base, `passive` at `currents` (A, one for both pads or one per
/// pad) or a registry controller per pad (or one for both pads with `tie_pads`), on a record
/// pair (default `elcentro-pair`; `swap` puts the second component along x), scaled by
/// `scale` or to `pga_g` (g, the larger component). Returns the arrays and the `summary.json`
/// text.
#[pyfunction]
#[pyo3(name = "_simulate_planar", signature = (controller, record = None, scale = None, pga_g = None, duration = None, config = None, settings = None, tie_pads = None, currents = None, swap = None, eccentricity = None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate_planar_raw<'py>(
    py: Python<'py>,
    controller: &str,
    record: Option<&Bound<'py, PyAny>>,
    scale: Option<&Bound<'py, PyAny>>,
    pga_g: Option<&Bound<'py, PyAny>>,
    duration: Option<&Bound<'py, PyAny>>,
    config: Option<&Bound<'py, PyAny>>,
    settings: Option<&Bound<'py, PyDict>>,
    tie_pads: Option<&Bound<'py, PyAny>>,
    currents: Option<&Bound<'py, PyAny>>,
    swap: Option<&Bound<'py, PyAny>>,
    eccentricity: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let pair = pair_arg(record)?;
    let pga: Option<f64> = opt("pga_g", pga_g)?;
    let tie = opt::<bool>("tie_pads", tie_pads)?.unwrap_or(false);
    let swap = opt::<bool>("swap", swap)?.unwrap_or(false);
    let currents = currents_arg(currents)?;
    let plan = match opt::<Vec<f64>>("eccentricity", eccentricity)?.as_deref() {
        None => Plan::default(),
        Some([ex, ey]) => Plan::with_eccentricity(*ex, *ey),
        Some(v) => {
            return Err(value_error(format!(
                "eccentricity must be two numbers (e_x, e_y) in m, got {} values",
                v.len()
            )))
        }
    };
    if pga.is_some() && scale.is_some_and(|s| !s.is_none()) {
        return Err(value_error(
            "give either scale (a factor) or pga_g (a target PGA, g), not both",
        ));
    }
    let mut cfg = call_config(py, config, scale, duration, settings, &[controller])?;
    if let Some(p) = pga {
        cfg.record.pga_g = Some(p);
        cfg.record.scale = 1.0;
    }
    let law = planar_job::law(controller, tie, currents.as_deref(), NAMES).py_err(py)?;
    planar_job::check_currents(&law, cfg.limits.i_max, NAMES).py_err(py)?;
    let (json, out) = interrupt::run(py, move |_| -> mre_sim::Result<_> {
        let sc = match pair {
            PairArg::Spec(name) => {
                cfg.record.name = name;
                planar_job::scenario(cfg, plan, swap)?
            }
            PairArg::Data(g) => {
                cfg.record.name = g.name.clone();
                let g = if swap { g.swapped() } else { g };
                PlanarScenario::with_pair(cfg, plan, g)?
            }
        };
        let (summary, out) = sc.run_law(&law)?;
        let json = serde_json::to_string(&summary)
            .map_err(|e| mre_sim::Error::config("summary", e.to_string()))?;
        Ok((json, out))
    })?
    .py_err(py)?;
    result_dict(py, json, &out)
}
