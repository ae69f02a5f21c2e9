//! The run configuration from Python: a TOML file path or a dict with the same layout
//! (`{"isolator": {"k0": 5e4}, "sim": {"ts": 0.01}}`), then keyword settings. Everything is
//! parsed by `mre_sim::config::Config` (unknown keys are errors naming the key).

use std::path::PathBuf;

use mre_sim::config::Config;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use toml::{Table, Value};

use crate::errors::{value_error, IntoPy};

/// Keyword settings that go to the `[sim]` table.
pub const SIM_KEYS: [&str; 4] = ["dt", "ts", "stop_stroke_m", "max_steps"];

/// A Python value as TOML (`None` → absent). Dict keys must be strings.
fn to_toml(path: &str, obj: &Bound<'_, PyAny>) -> PyResult<Option<Value>> {
    if obj.is_none() {
        return Ok(None);
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(Some(Value::Boolean(obj.extract()?)));
    }
    if obj.is_instance_of::<PyInt>() {
        // An integer beyond i64 is a bad value (ValueError naming the key), not an
        // OverflowError.
        let n: i64 = obj.extract().map_err(|_| {
            value_error(format!(
                "{path}: integer {obj} is out of range (at most {})",
                i64::MAX
            ))
        })?;
        return Ok(Some(Value::Integer(n)));
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(Some(Value::Float(obj.extract()?)));
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(Some(Value::String(obj.extract()?)));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        return Ok(Some(Value::Table(dict_to_table(path, d)?)));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut out = Vec::new();
        for (i, item) in obj.try_iter()?.enumerate() {
            let item = item?;
            match to_toml(&format!("{path}[{i}]"), &item)? {
                Some(v) => out.push(v),
                None => return Err(value_error(format!("{path}[{i}] is None"))),
            }
        }
        return Ok(Some(Value::Array(out)));
    }
    // numpy scalars and arrays, pathlib paths.
    if let Ok(p) = obj.extract::<PathBuf>() {
        return Ok(Some(Value::String(p.display().to_string())));
    }
    if let Ok(v) = obj.extract::<f64>() {
        return Ok(Some(Value::Float(v)));
    }
    if let Ok(v) = obj.extract::<Vec<f64>>() {
        return Ok(Some(Value::Array(
            v.into_iter().map(Value::Float).collect(),
        )));
    }
    Err(value_error(format!(
        "config value {path} = {} ({}) has no TOML equivalent",
        obj.repr()?,
        obj.get_type().name()?
    )))
}

/// A dict as a TOML table (keys must be strings; `None` values are dropped).
pub fn dict_to_table(path: &str, d: &Bound<'_, PyDict>) -> PyResult<Table> {
    let mut t = Table::new();
    for (k, v) in d.iter() {
        let key: String = k.extract().map_err(|_| {
            value_error(format!("config keys must be strings, got {} in {path}", k))
        })?;
        let sub = if path.is_empty() {
            key.clone()
        } else {
            format!("{path}.{key}")
        };
        if let Some(val) = to_toml(&sub, &v)? {
            t.insert(key, val);
        }
    }
    Ok(t)
}

/// The dotted key a dict's deserialisation error is about (`sim.dt`), if it can be found:
/// the table is written as TOML text only to locate the error's span in it, and the key on
/// that line (under the last table header above it) is named; the text itself is never shown.
fn key_of_error(table: &Table) -> Option<String> {
    let text = toml::to_string(table).ok()?;
    let err = toml::from_str::<Config>(&text).err()?;
    let start = err.span()?.start;
    let before = text.get(..start)?;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let line = text[line_start..].lines().next()?.trim();
    let header = before[..line_start]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('[') && l.ends_with(']'))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    let key = line
        .split_once('=')
        .map(|(k, _)| k.trim().trim_matches('"').to_string());
    match (header, key) {
        (Some(h), Some(k)) => Some(format!("{h}.{k}")),
        (None, Some(k)) => Some(k),
        (Some(h), None) => Some(h),
        (None, None) => None,
    }
}

/// Reads the `config` argument: `None` (the DESIGN defaults), a TOML path, or a dict.
pub fn base_config(py: Python<'_>, config: Option<&Bound<'_, PyAny>>) -> PyResult<Config> {
    let Some(obj) = config.filter(|o| !o.is_none()) else {
        return Ok(Config::default());
    };
    if let Ok(d) = obj.cast::<PyDict>() {
        let table = dict_to_table("", d)?;
        // Deserialised from the value itself: errors name the key, never a line of text the
        // user did not write.
        return Value::Table(table.clone())
            .try_into::<Config>()
            .map_err(|e| {
                let at = key_of_error(&table).map_or(String::new(), |k| format!("{k}: "));
                value_error(format!("config dict: {at}{}", e.message().trim()))
            });
    }
    let path: PathBuf = obj.extract().map_err(|_| {
        crate::args::type_error("config", "None, a path to a TOML file, or a dict", obj)
    })?;
    Config::read(&path).py_err(py)
}

/// The table name of a controller's settings: `[controllers.<name>]` (dashes also read as
/// underscores), else the table of the name's first dash-separated word (`mpc` for `mpc-nn`).
fn controller_table<'t>(controllers: &'t Table, name: &str) -> Option<&'t str> {
    let alt = name.replace('-', "_");
    let head = name.split('-').next().unwrap_or(name);
    controllers
        .keys()
        .find(|k| k.as_str() == name || **k == alt)
        .or_else(|| controllers.keys().find(|k| k.as_str() == head))
        .map(String::as_str)
}

/// The sub-table `name` of a table, if it is one.
fn table_of<'t>(root: &'t Table, name: &str) -> Option<&'t Table> {
    match root.get(name) {
        Some(Value::Table(t)) => Some(t),
        _ => None,
    }
}

/// A keyword setting of the wrong kind for the key it sets (a str for a number, …) is a
/// `TypeError` naming the keyword (issue 21, class 13): `current` is the key's value in the
/// configuration (its default), `val` the setting as TOML, `obj` as given.
fn check_kind(
    key: &str,
    current: Option<&Value>,
    val: &Value,
    obj: &Bound<'_, PyAny>,
) -> PyResult<()> {
    let Some(current) = current else {
        return Ok(());
    };
    let (fits, expected) = match current {
        Value::Float(_) | Value::Integer(_) => (
            matches!(val, Value::Float(_) | Value::Integer(_)),
            "a number",
        ),
        Value::Boolean(_) => (matches!(val, Value::Boolean(_)), "True or False"),
        Value::String(_) => (matches!(val, Value::String(_)), "a str"),
        Value::Array(_) => (matches!(val, Value::Array(_)), "a sequence"),
        Value::Table(_) => (matches!(val, Value::Table(_)), "a dict"),
        Value::Datetime(_) => return Ok(()),
    };
    if fits {
        Ok(())
    } else {
        Err(crate::args::type_error(key, expected, obj))
    }
}

/// Applies keyword settings: `dt`, `ts`, `stop_stroke_m` to `[sim]`, any other key to the
/// settings table of each of `controllers` that has it. A key nobody takes is an error
/// listing the keys that exist.
pub fn apply_settings(
    mut cfg: Config,
    settings: Option<&Bound<'_, PyDict>>,
    controllers: &[&str],
) -> PyResult<Config> {
    let Some(settings) = settings.filter(|s| !s.is_empty()) else {
        return Ok(cfg);
    };
    // The tables that exist, to find which controller takes a key.
    let root = Table::try_from(&cfg).map_err(|e| value_error(format!("config: {e}")))?;
    let ctl = match root.get("controllers") {
        Some(Value::Table(t)) => t.clone(),
        _ => Table::new(),
    };
    let py_err = |e: mre_sim::Error| value_error(mre_sim::error::report(&e));
    for (k, v) in settings.iter() {
        let key: String = k.extract()?;
        let Some(val) = to_toml(&key, &v)? else {
            continue;
        };
        if SIM_KEYS.contains(&key.as_str()) {
            // Every `[sim]` keyword is a number, also those whose default is absent.
            let number = Value::Float(0.0);
            let current = table_of(&root, "sim").and_then(|t| t.get(&key));
            check_kind(&key, current.or(Some(&number)), &val, &v)?;
            cfg.set(&format!("sim.{key}"), val).map_err(py_err)?;
            continue;
        }
        let mut taken = false;
        let mut known: Vec<String> = SIM_KEYS.iter().map(|s| s.to_string()).collect();
        for name in controllers {
            let Some(tname) = controller_table(&ctl, name) else {
                continue;
            };
            if let Some(Value::Table(t)) = ctl.get(tname) {
                if t.contains_key(&key) {
                    check_kind(&key, t.get(&key), &val, &v)?;
                    cfg.set(&format!("controllers.{tname}.{key}"), val.clone())
                        .map_err(py_err)?;
                    taken = true;
                } else {
                    known.extend(t.keys().map(|k| format!("{k} ({name})")));
                }
            }
        }
        if !taken {
            return Err(value_error(format!(
                "unknown setting `{key}` for controller(s) {}; known settings: {}",
                controllers.join(", "),
                known.join(", ")
            )));
        }
    }
    Ok(cfg)
}

/// The whole configuration of the `config` argument (`None`, a TOML path or a dict) as JSON
/// text, every key present: the Python layer merges `Structure` and `Isolator` objects into
/// it.
#[pyfunction]
#[pyo3(name = "_config_json", signature = (config = None))]
pub fn config_json(py: Python<'_>, config: Option<&Bound<'_, PyAny>>) -> PyResult<String> {
    let cfg = base_config(py, config)?;
    serde_json::to_string(&cfg).map_err(|e| value_error(format!("config: {e}")))
}
