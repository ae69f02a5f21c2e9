//! Isolator parameters for a campaign: `params.json` (as `mre-sim identify` writes it) or a
//! TOML file, read by the one reader every entry point uses,
//! [`mre_model::params_file`] (its rules are stated there).

use std::path::Path;

use mre_model::IsolatorParams;

use super::DataError;

pub use mre_model::params_file::REPORT_KEYS;

/// Reads isolator parameters (SI) from a JSON or TOML file by the rules of
/// [`mre_model::params_file`]: JSON holds all eight (plus `identify`'s `std_error` and
/// `report`, skipped); TOML is a configuration's `[isolator]` table (or its top level), whose
/// missing keys take the article's values; unknown keys, non-numbers and non-finite values are
/// refused, naming the key.
pub fn read_params_file(path: &Path) -> Result<IsolatorParams<f64>, DataError> {
    Ok(mre_model::params_file::read_params_file(path)?)
}

/// Parses isolator parameters from the text of a params file (see [`read_params_file`]);
/// `path` names it in errors, and its extension `.toml` selects TOML, else JSON.
pub fn parse_params_str(text: &str, path: &Path) -> Result<IsolatorParams<f64>, DataError> {
    Ok(mre_model::params_file::parse_params_str(text, path)?)
}
