//! The one reader of isolator-parameter files (feature `params-file`): `params.json` as
//! `mre-sim identify` writes it, or a TOML configuration. `mre-sim campaign --params`,
//! `mre-sim run --params` and the library calls behind them all read through
//! [`read_params_file`], so one file is accepted or refused the same way everywhere.
//!
//! Rules (the format is chosen by the extension: `.toml`, any case, is TOML, anything else
//! JSON):
//! - **JSON** (`params.json`): a top-level object holding all eight parameters
//!   ([`PARAM_NAMES`], SI units); `std_error` and `report` (what `identify` writes besides
//!   them, [`REPORT_KEYS`]) are skipped. A missing parameter, any other key, a value that is not
//!   a number and a non-finite value are refused, naming the key.
//! - **TOML**: the `[isolator]` table of a configuration (or the top level when there is no
//!   such table), read as `--config` reads that section: a parameter it leaves out takes the
//!   article's value ([`IsolatorParams::default`]); unknown keys, values that are not numbers
//!   and non-finite values (`nan`, `inf`) are refused, naming the key. `std_error` and `report`
//!   are skipped there too.
//!
//! Integers are accepted as the number they are (`k0 = 46820`). Whether the values make a
//! valid isolator (positive stiffness, …) is checked where the isolator is built
//! ([`crate::Isolator::new`]), not here.

use std::path::{Path, PathBuf};

use crate::isolator::PARAM_NAMES;
use crate::IsolatorParams;

/// Keys of an identification result (`params.json`) that are not isolator parameters.
pub const REPORT_KEYS: [&str; 2] = ["std_error", "report"];

/// Why a parameters file cannot be used. Every message names the file.
#[derive(Debug)]
#[non_exhaustive]
pub enum ParamsFileError {
    /// The file could not be read.
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The text does not parse as JSON or TOML.
    Syntax {
        /// The file.
        path: PathBuf,
        /// Line (1-based).
        line: usize,
        /// Column (1-based).
        column: usize,
        /// The parser's message (without a location of its own).
        message: String,
    },
    /// The text parses but does not hold isolator parameters (names the key).
    Params {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

impl core::fmt::Display for ParamsFileError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ParamsFileError::Io { path, .. } => write!(f, "cannot read {}", path.display()),
            ParamsFileError::Syntax {
                path,
                line,
                column,
                message,
            } => write!(
                f,
                "{}, line {line}, column {column}: {message}",
                path.display()
            ),
            ParamsFileError::Params { path, message } => {
                write!(f, "{}: isolator parameters: {message}", path.display())
            }
        }
    }
}

impl std::error::Error for ParamsFileError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ParamsFileError::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

impl ParamsFileError {
    /// The file the error is about.
    pub fn path(&self) -> &Path {
        match self {
            ParamsFileError::Io { path, .. }
            | ParamsFileError::Syntax { path, .. }
            | ParamsFileError::Params { path, .. } => path,
        }
    }
}

/// Reads isolator parameters (SI) from the file `path` under the rules of the
/// [module](self).
pub fn read_params_file(path: &Path) -> Result<IsolatorParams<f64>, ParamsFileError> {
    let text = std::fs::read_to_string(path).map_err(|source| ParamsFileError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_params_str(&text, path)
}

/// As [`read_params_file`], from the file's text; `path` names it in errors and its extension
/// chooses the format.
pub fn parse_params_str(text: &str, path: &Path) -> Result<IsolatorParams<f64>, ParamsFileError> {
    let is_toml = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    let params = |message: String| ParamsFileError::Params {
        path: path.to_path_buf(),
        message,
    };
    let entries: Vec<(String, Value)> = if is_toml {
        let mut table: toml::Table = toml::from_str(text).map_err(|e: toml::de::Error| {
            let (line, column) = e.span().map_or((0, 0), |s| line_col(text, s.start));
            ParamsFileError::Syntax {
                path: path.to_path_buf(),
                line,
                column,
                message: e.message().trim().to_string(),
            }
        })?;
        let table = match table.remove("isolator") {
            Some(toml::Value::Table(t)) => t,
            Some(_) => return Err(params("`isolator` is not a table".into())),
            None => table,
        };
        table
            .into_iter()
            .map(|(k, v)| {
                let v = match v {
                    toml::Value::Float(x) => Value::Number(x),
                    toml::Value::Integer(n) => Value::Number(n as f64),
                    other => Value::Other(other.to_string()),
                };
                (k, v)
            })
            .collect()
    } else {
        let v: serde_json::Value =
            serde_json::from_str(text).map_err(|e| ParamsFileError::Syntax {
                path: path.to_path_buf(),
                line: e.line(),
                column: e.column(),
                message: json_message(&e),
            })?;
        let serde_json::Value::Object(obj) = v else {
            return Err(params(
                "expected a JSON object of the eight isolator parameters".into(),
            ));
        };
        obj.into_iter()
            .map(|(k, v)| {
                let v = match v.as_f64() {
                    Some(x) if v.is_number() => Value::Number(x),
                    _ => Value::Other(v.to_string()),
                };
                (k, v)
            })
            .collect()
    };
    from_entries(entries, !is_toml).map_err(params)
}

/// A value as the file gave it: a number, or the text of anything else.
enum Value {
    Number(f64),
    Other(String),
}

/// The rules of the [module](self) on `(key, value)` pairs; `all_required` is the JSON rule.
fn from_entries(
    entries: Vec<(String, Value)>,
    all_required: bool,
) -> Result<IsolatorParams<f64>, String> {
    let (format, kind) = if all_required {
        ("params.json", "a JSON number")
    } else {
        ("TOML", "a number")
    };
    let mut values = IsolatorParams::<f64>::default().to_array();
    let mut given = [false; 8];
    for (key, value) in entries {
        if REPORT_KEYS.contains(&key.as_str()) {
            continue;
        }
        let Some(i) = PARAM_NAMES.iter().position(|n| *n == key) else {
            return Err(format!(
                "unknown key `{key}` (a {format} holds the eight parameters {}{})",
                PARAM_NAMES.join(", "),
                if all_required {
                    ", and optionally std_error and report"
                } else {
                    ""
                }
            ));
        };
        match value {
            Value::Number(x) if x.is_finite() => values[i] = x,
            Value::Number(x) => return Err(format!("`{key}` = {x} is not a finite number")),
            Value::Other(text) => return Err(format!("`{key}` must be {kind}, got {text}")),
        }
        given[i] = true;
    }
    if all_required {
        if let Some(i) = given.iter().position(|g| !g) {
            return Err(format!(
                "missing number `{}` (a params.json gives all eight parameters: {})",
                PARAM_NAMES[i],
                PARAM_NAMES.join(", ")
            ));
        }
    }
    Ok(IsolatorParams::from_array(values))
}

/// A JSON error's message without serde_json's " at line L column C" suffix (the error
/// carries the location once).
fn json_message(e: &serde_json::Error) -> String {
    let m = e.to_string();
    let suffix = format!(" at line {} column {}", e.line(), e.column());
    m.strip_suffix(&suffix).map_or(m.clone(), str::to_string)
}

/// 1-based (line, column) of byte `offset` in `text` (the whole text if `offset` is past its
/// end or inside a character).
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    const FULL: &str = r#"{"k1":1.0,"k0":2.0,"sigma2":3.0,"sigma1":4.0,"sigma0":5.0,"alpha2":6.0,"alpha1":7.0,"alpha0":8}"#;

    fn json(text: &str) -> Result<IsolatorParams<f64>, ParamsFileError> {
        parse_params_str(text, Path::new("p.json"))
    }

    fn message(e: ParamsFileError) -> String {
        e.to_string()
    }

    #[test]
    fn json_takes_all_eight_and_skips_the_report() {
        let p = json(FULL).unwrap();
        assert_eq!(p.to_array(), [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]);
        let with_report = FULL.replace('}', r#","std_error":{"k1":0.1},"report":{"j":1}}"#);
        assert_eq!(json(&with_report).unwrap(), p);
    }

    #[test]
    fn json_refusals_name_the_key() {
        let e = message(json(r#"{"k0": 1.0}"#).unwrap_err());
        assert!(
            e.starts_with("p.json: isolator parameters: missing number `k1`"),
            "{e}"
        );
        let e = message(json(&FULL.replace("\"k0\"", "\"kk0\"")).unwrap_err());
        assert!(e.contains("unknown key `kk0`"), "{e}");
        let e = message(json(&FULL.replace("2.0", "\"2\"")).unwrap_err());
        assert!(e.contains("`k0` must be a JSON number, got \"2\""), "{e}");
        let e = message(json(&FULL.replace("2.0", "null")).unwrap_err());
        assert!(e.contains("`k0` must be a JSON number, got null"), "{e}");
        let e = message(json("[1, 2]").unwrap_err());
        assert!(e.contains("expected a JSON object"), "{e}");
        let e = json(&FULL.replace("2.0", "1e999")).unwrap_err();
        assert!(matches!(e, ParamsFileError::Syntax { line: 1, .. }), "{e}");
        let e = message(json(r#"{ "k0":"#).unwrap_err());
        assert!(e.starts_with("p.json, line 1, column "), "{e}");
        assert!(!e.contains("at line"), "{e}");
    }

    #[test]
    fn toml_fills_defaults_and_refuses_the_rest() {
        let toml = |t: &str| parse_params_str(t, Path::new("c.TOML"));
        let p = toml("[run]\nx = 1\n[isolator]\nk0 = 5.0e4\nalpha0 = 2000000000\n").unwrap();
        let d = IsolatorParams::<f64>::default();
        assert_eq!((p.k0, p.alpha0, p.k1), (5.0e4, 2.0e9, d.k1));
        assert_eq!(toml("k1 = 1.5\n").unwrap().k1, 1.5);
        let e = message(toml("[isolator]\nk0 = nan\n").unwrap_err());
        assert!(e.contains("`k0` = NaN is not a finite number"), "{e}");
        let e = message(toml("[isolator]\nk0 = -inf\n").unwrap_err());
        assert!(e.contains("`k0` = -inf is not a finite number"), "{e}");
        let e = message(toml("[isolator]\nk9 = 1.0\n").unwrap_err());
        assert!(e.contains("unknown key `k9`"), "{e}");
        let e = message(toml("[isolator]\nk0 = \"x\"\n").unwrap_err());
        assert!(e.contains("`k0` must be a number"), "{e}");
        let e = message(toml("isolator = 3\n").unwrap_err());
        assert!(e.contains("`isolator` is not a table"), "{e}");
        let e = toml("k0 = \n").unwrap_err();
        assert!(matches!(e, ParamsFileError::Syntax { line: 1, .. }), "{e}");
    }

    #[test]
    fn a_written_params_json_reads_back() {
        let p = IsolatorParams::<f64> {
            k1: 6440.123456789,
            k0: 46820.5,
            sigma2: -0.41,
            sigma1: 14.000000001,
            sigma0: 100.4,
            alpha2: -1.2e8,
            alpha1: -9e7,
            alpha0: 1.8e9,
        };
        let text = serde_json::to_string_pretty(&p).unwrap();
        let q = json(&text).unwrap();
        // serde_json's float parser is within one ulp of the shortest representation.
        for (a, b) in p.to_array().iter().zip(q.to_array()) {
            assert!((a - b).abs() <= 1e-15 * a.abs(), "{a} vs {b}");
        }
        let t = toml::to_string(&p).unwrap();
        let r = parse_params_str(&t, Path::new("p.toml")).unwrap();
        assert_eq!(r, p);
    }

    #[test]
    fn a_missing_file_is_an_io_error_naming_it() {
        let e = read_params_file(Path::new("/no/such/params.json")).unwrap_err();
        assert!(matches!(e, ParamsFileError::Io { .. }));
        assert_eq!(e.to_string(), "cannot read /no/such/params.json");
        assert_eq!(e.path(), Path::new("/no/such/params.json"));
    }
}
