//! The one reader of isolator parameters: `params.json` (as `mre-sim identify` writes it)
//! or a TOML file.

use std::path::Path;

use mre_model::IsolatorParams;

use super::{io_err, json_msg, line_col, DataError};

/// Keys of an identification result (`params.json`) that are not isolator parameters.
pub const REPORT_KEYS: [&str; 2] = ["std_error", "report"];

/// Reads isolator parameters (SI) from a JSON file (the top level, as written by
/// `mre-sim identify`, whose `std_error` and `report` keys are skipped) or a TOML file
/// (its `[isolator]` table, or the top level if there is none). Missing keys take the
/// article's values; unknown keys are an error.
pub fn read_params_file(path: &Path) -> Result<IsolatorParams<f64>, DataError> {
    let text = std::fs::read_to_string(path).map_err(io_err(path))?;
    parse_params_str(&text, path)
}

/// Parses isolator parameters from the text of a params file (see [`read_params_file`]);
/// `path` names it in errors, and its extension `.toml` selects TOML, else JSON.
pub fn parse_params_str(text: &str, path: &Path) -> Result<IsolatorParams<f64>, DataError> {
    let text = text.to_string();
    let params = |msg: String| DataError::Params {
        path: path.to_path_buf(),
        msg,
    };
    let is_toml = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    if is_toml {
        let mut v: toml::Table = toml::from_str(&text).map_err(|e: toml::de::Error| {
            let (line, column) = e.span().map_or((0, 0), |s| line_col(&text, s.start));
            DataError::Syntax {
                path: path.to_path_buf(),
                line,
                column,
                msg: e.message().to_string(),
            }
        })?;
        let t = match v.remove("isolator") {
            Some(toml::Value::Table(t)) => t,
            Some(_) => return Err(params("`isolator` is not a table".into())),
            None => v,
        };
        toml::Value::Table(t)
            .try_into()
            .map_err(|e: toml::de::Error| params(e.message().to_string()))
    } else {
        let mut v: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| DataError::Syntax {
                path: path.to_path_buf(),
                line: e.line(),
                column: e.column(),
                msg: json_msg(&e),
            })?;
        let obj = v
            .as_object_mut()
            .ok_or_else(|| params("expected a JSON object of isolator parameters".into()))?;
        for k in REPORT_KEYS {
            obj.remove(k);
        }
        serde_json::from_value(v).map_err(|e| params(json_msg(&e)))
    }
}
