//! Ground-motion records: a uniformly sampled ground acceleration in m/s², read from PEER AT2
//! files or two-column CSV files with a stated unit, validated (DESIGN §4).
//!
//! The two bundled El Centro 1940 records (`data/elcentro/`, see `data/README.md`) are compiled
//! into the binary, so [`resolve`]`("elcentro")` works from any directory.

use std::path::{Path, PathBuf};

use mre_model::G;

/// Record name that selects the bundled PEER NGA-West2 RSN 6 El Centro record (the default).
pub const ELCENTRO: &str = "elcentro";
/// Record name that selects the bundled 0.02 s Chopra digitization of El Centro.
pub const ELCENTRO_CHOPRA: &str = "elcentro-chopra";
/// The default record specification for [`resolve`].
pub const DEFAULT_RECORD: &str = ELCENTRO;

/// The bundled PEER AT2 file, byte for byte (`data/elcentro/RSN6_IMPVALL.I_I-ELC180-hor1.AT2`).
pub const ELCENTRO_AT2: &str = crate::catalogue::BUNDLED[0].text;
/// The bundled Chopra CSV file, byte for byte (`data/elcentro/elcentro_chopra.csv`).
pub const ELCENTRO_CHOPRA_CSV: &str = crate::catalogue::BUNDLED[2].text;

/// Relative tolerance on the CSV time step: each step may differ from the mean step by this
/// fraction of it (absorbs the rounding of printed times).
pub const DT_REL_TOL: f64 = 1e-6;

/// Everything that can be wrong with a record. `file` is the path or the name given to the
/// string parser; `line` numbers are 1-based lines of the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RecordError {
    /// The file could not be read.
    #[error("cannot read record file {}", path.display())]
    Io {
        /// The path that was asked for.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file has no acceleration values.
    #[error("{file}: the record is empty (no acceleration values)")]
    Empty {
        /// File or record name.
        file: String,
    },
    /// A CSV record with a single row: no time step can be derived.
    #[error("{file}: only {found} sample(s); at least two rows are needed to know the time step")]
    TooFewSamples {
        /// File or record name.
        file: String,
        /// Number of samples found.
        found: usize,
    },
    /// A value parsed as NaN or ±infinity.
    #[error("{file}, line {line}: value `{value}` is not finite")]
    NonFinite {
        /// File or record name.
        file: String,
        /// Line of the value.
        line: usize,
        /// The text of the value.
        value: String,
    },
    /// A token that is not a number.
    #[error("{file}, line {line}: cannot parse `{token}` as a number")]
    Parse {
        /// File or record name.
        file: String,
        /// Line of the token.
        line: usize,
        /// The offending text.
        token: String,
    },
    /// The AT2 header is missing or malformed (no `NPTS=` / `DT=` line, bad NPTS).
    #[error("{file}, line {line}: {message}")]
    Header {
        /// File or record name.
        file: String,
        /// Line where the header was expected or found.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The time step is missing, not a number, zero or negative.
    #[error("{file}, line {line}: bad time step: {message}")]
    BadDt {
        /// File or record name.
        file: String,
        /// Line of the time step (AT2 header line, or the CSV row).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The AT2 header announces a number of points that differs from the values present.
    #[error(
        "{file}, line {line}: header says NPTS = {header} but the file holds {found} values \
         (truncated or padded file?)"
    )]
    NptsMismatch {
        /// File or record name.
        file: String,
        /// Line of the header.
        line: usize,
        /// NPTS from the header.
        header: usize,
        /// Values actually read.
        found: usize,
    },
    /// The CSV time column is not uniformly spaced.
    #[error(
        "{file}, line {line}: non-uniform time step: step {found:.6} s, expected {expected:.6} s \
         (the first step; tolerance {tol:e} relative)"
    )]
    NonUniformStep {
        /// File or record name.
        file: String,
        /// Line of the row whose step breaks uniformity.
        line: usize,
        /// The first step of the record (s).
        expected: f64,
        /// The step that ends on this row (s).
        found: f64,
        /// Relative tolerance applied.
        tol: f64,
    },
    /// The CSV acceleration header does not state a unit this reader knows.
    #[error(
        "{file}, line 1: acceleration column header `{header}` states no known unit; put the \
         unit in the header, e.g. `acc (g)`, `accel_mps2`, `a [m/s^2]` or `a (cm/s2)` \
         (known: g, m/s2, m/s^2, mps2, cm/s2, gal)"
    )]
    UnknownUnit {
        /// File or record name.
        file: String,
        /// The header text.
        header: String,
    },
    /// A malformed CSV row (wrong number of columns, bad quoting).
    #[error("{file}, line {line}: {message}")]
    Csv {
        /// File or record name.
        file: String,
        /// Line of the row.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The file extension names no supported format.
    #[error(
        "{}: unsupported record format; use a PEER `.AT2` file or a two-column `.csv` \
         (time, acceleration with unit), or a bundled record name (`elcentro`, `elcentro-270`, \
         `corralitos-000`, …; `mre-sim record --help`)",
        path.display()
    )]
    UnsupportedFormat {
        /// The path given.
        path: PathBuf,
    },
    /// A record built in memory ([`GroundMotion::new`]) with a bad step or bad samples.
    #[error("record `{name}`: {message}")]
    Invalid {
        /// Record name.
        name: String,
        /// What is wrong.
        message: String,
    },
    /// A scale factor that is not finite.
    #[error("record scale factor {factor} is not finite")]
    InvalidScale {
        /// The factor given.
        factor: f64,
    },
    /// A name that is neither a bundled record nor a file.
    #[error(
        "unknown record `{name}`: not a bundled record and no such file; bundled records: \
         {known} (or give a path to a .AT2 or .csv file)"
    )]
    UnknownName {
        /// The name given.
        name: String,
        /// The bundled names.
        known: String,
    },
    /// A truncation duration that is not finite and positive.
    #[error("record duration {duration_s} s must be finite and positive")]
    InvalidDuration {
        /// The duration given (s).
        duration_s: f64,
    },
}

/// A uniformly sampled ground acceleration; sample `i` is at `t = i·dt`, the first at t = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundMotion {
    /// Short name (e.g. `elcentro`, or the file stem).
    pub name: String,
    /// Time step (s).
    pub dt: f64,
    /// Ground acceleration samples (m/s²).
    pub accel: Vec<f64>,
    /// Where the record came from (path, or bundled file and its provenance).
    pub source: String,
}

impl GroundMotion {
    /// A validated record: `dt` finite and positive, at least one sample, every sample finite.
    pub fn new(
        name: impl Into<String>,
        dt: f64,
        accel: Vec<f64>,
        source: impl Into<String>,
    ) -> Result<Self, RecordError> {
        let name = name.into();
        let invalid = |message: String| RecordError::Invalid {
            name: name.clone(),
            message,
        };
        if !(dt.is_finite() && dt > 0.0) {
            return Err(invalid(format!(
                "time step {dt} s must be finite and positive"
            )));
        }
        if accel.is_empty() {
            return Err(invalid("no samples".into()));
        }
        if let Some(i) = accel.iter().position(|a| !a.is_finite()) {
            return Err(invalid(format!("sample {i} = {} is not finite", accel[i])));
        }
        Ok(Self {
            name,
            dt,
            accel,
            source: source.into(),
        })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.accel.len()
    }

    /// True when there are no samples (never for a record built by this module).
    pub fn is_empty(&self) -> bool {
        self.accel.is_empty()
    }

    /// Time of the last sample, (n − 1)·dt (s).
    pub fn duration(&self) -> f64 {
        self.accel.len().saturating_sub(1) as f64 * self.dt
    }

    /// Time of sample `i`, i·dt (s).
    pub fn time(&self, i: usize) -> f64 {
        i as f64 * self.dt
    }

    /// The sample times i·dt (s), one per sample.
    pub fn times(&self) -> Vec<f64> {
        (0..self.accel.len()).map(|i| self.time(i)).collect()
    }

    /// Index of the largest |a| (the first one if several are equal).
    fn peak_index(&self) -> usize {
        let mut best = 0;
        for (i, a) in self.accel.iter().enumerate() {
            if a.abs() > self.accel[best].abs() {
                best = i;
            }
        }
        best
    }

    /// Peak ground acceleration max |a| (m/s²).
    pub fn pga(&self) -> f64 {
        self.accel.get(self.peak_index()).map_or(0.0, |a| a.abs())
    }

    /// Peak ground acceleration in g (g = 9.80665 m/s²).
    pub fn pga_g(&self) -> f64 {
        self.pga() / G
    }

    /// Time of the peak |a| (s).
    pub fn peak_time(&self) -> f64 {
        self.time(self.peak_index())
    }

    /// Ground acceleration at time `t` (m/s²), linearly interpolated between samples.
    /// Before t = 0, after the last sample and for a non-finite `t` it is 0: the ground is at
    /// rest outside the record.
    pub fn accel_at(&self, t: f64) -> f64 {
        let n = self.accel.len();
        // Beyond the last sample (with rounding slack) the ground is at rest; this also keeps
        // the index below from overflowing for huge t.
        if !t.is_finite() || t < 0.0 || n == 0 || t / self.dt > (n - 1) as f64 + 1e-9 {
            return 0.0;
        }
        let s = t / self.dt;
        let i = s.floor() as usize;
        if i + 1 < n {
            let frac = s - i as f64;
            self.accel[i] + frac * (self.accel[i + 1] - self.accel[i])
        } else {
            // On the last sample (within rounding of t / dt).
            self.accel[n - 1]
        }
    }

    /// The record multiplied by `factor` (dimensionless); an error if it is not finite.
    pub fn scaled(&self, factor: f64) -> Result<Self, RecordError> {
        if !factor.is_finite() {
            return Err(RecordError::InvalidScale { factor });
        }
        let accel: Vec<f64> = self.accel.iter().map(|a| a * factor).collect();
        if let Some(i) = accel.iter().position(|a| !a.is_finite()) {
            return Err(RecordError::Invalid {
                name: self.name.clone(),
                message: format!(
                    "scaled by {factor:e}, sample {i} ({:e} m/s²) is not finite",
                    self.accel[i]
                ),
            });
        }
        Ok(Self {
            accel,
            ..self.clone()
        })
    }

    /// The first `duration_s` seconds: samples with t ≤ duration_s (one sample of rounding
    /// slack, 1e-9·dt). A duration beyond the record returns it whole.
    pub fn truncated(&self, duration_s: f64) -> Result<Self, RecordError> {
        if !(duration_s.is_finite() && duration_s > 0.0) {
            return Err(RecordError::InvalidDuration { duration_s });
        }
        let keep = ((duration_s / self.dt + 1e-9).floor() as usize).saturating_add(1);
        Ok(Self {
            accel: self.accel.iter().take(keep).copied().collect(),
            ..self.clone()
        })
    }

    /// Parses a PEER AT2 record (values in g) from text; `name` names it in errors.
    pub fn from_at2_str(text: &str, name: &str) -> Result<Self, RecordError> {
        parse_at2(text, name, name)
    }

    /// Reads a PEER AT2 file.
    pub fn read_at2(path: &Path) -> Result<Self, RecordError> {
        let text = read_text(path)?;
        parse_at2(&text, &path.display().to_string(), &stem(path))
    }

    /// Parses a two-column CSV: a header row, then time (s) and acceleration in the unit the
    /// second header states (`g`, `m/s2`, `m/s^2`, `mps2`, `cm/s2`, `gal`, `mm/s2`, e.g.
    /// `acc (g)`). Times are in seconds, or milliseconds if the first header says `ms`. The
    /// time step must be uniform; the first row is taken as t = 0.
    pub fn from_csv_str(text: &str, name: &str) -> Result<Self, RecordError> {
        parse_csv(text, name, name)
    }

    /// Reads a two-column CSV file.
    pub fn read_csv(path: &Path) -> Result<Self, RecordError> {
        let text = read_text(path)?;
        parse_csv(&text, &path.display().to_string(), &stem(path))
    }

    /// Reads a file by its extension: `.at2` (any case) → AT2, `.csv` → CSV.
    pub fn read(path: &Path) -> Result<Self, RecordError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("at2") => Self::read_at2(path),
            Some("csv") => Self::read_csv(path),
            _ => Err(RecordError::UnsupportedFormat {
                path: path.to_path_buf(),
            }),
        }
    }
}

/// A bundled record, parsed (m/s²), named by its short name.
pub fn load_bundled(b: &crate::catalogue::Bundled) -> Result<GroundMotion, RecordError> {
    use crate::catalogue::Format;
    let label = format!("bundled {} (data/{})", b.name, b.file);
    let mut gm = match b.format {
        Format::At2 => parse_at2(b.text, &label, b.name)?,
        Format::Csv => parse_csv(b.text, &label, b.name)?,
    };
    gm.source = format!("bundled data/{} ({})", b.file, b.description);
    Ok(gm)
}

/// Resolves a record specification: a bundled record by its short name (see
/// [`catalogue::BUNDLED`](crate::catalogue::BUNDLED): `elcentro`, the default, `elcentro-270`,
/// `corralitos-000`, …), else a file path (see [`GroundMotion::read`]). A bare word that is
/// neither is an error listing the bundled names.
pub fn resolve(spec: &str) -> Result<GroundMotion, RecordError> {
    if let Some(b) = crate::catalogue::find(spec) {
        return load_bundled(b);
    }
    let path = Path::new(spec);
    if path.extension().is_none() && path.components().count() == 1 && !path.exists() {
        return Err(RecordError::UnknownName {
            name: spec.into(),
            known: crate::catalogue::known_names(),
        });
    }
    GroundMotion::read(path)
}

fn read_text(path: &Path) -> Result<String, RecordError> {
    std::fs::read_to_string(path).map_err(|source| RecordError::Io {
        path: path.to_path_buf(),
        source,
    })
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string())
}

/// Parses one number token; Fortran `D` exponents are accepted.
fn number(token: &str, file: &str, line: usize) -> Result<f64, RecordError> {
    let t = token.trim();
    let v: f64 = match t.parse() {
        Ok(v) => v,
        Err(_) => t
            .replace(['D', 'd'], "E")
            .parse()
            .map_err(|_| RecordError::Parse {
                file: file.into(),
                line,
                token: t.into(),
            })?,
    };
    if !v.is_finite() {
        return Err(RecordError::NonFinite {
            file: file.into(),
            line,
            value: t.into(),
        });
    }
    Ok(v)
}

/// How many leading lines are searched for the AT2 `NPTS`/`DT` line.
const AT2_HEADER_SEARCH: usize = 10;

/// The AT2 header line: `NPTS= n, DT= dt SEC` (NGA-West2 and old PEER, any spacing), or the
/// NGA-West1 form `n dt NPTS, DT`. Returns (npts, dt).
fn parse_npts_dt(line: &str, file: &str, lineno: usize) -> Result<(usize, f64), RecordError> {
    let upper = line.to_ascii_uppercase();
    let value_after = |key: &str| -> Option<String> {
        let at = upper.find(key)? + key.len();
        let rest = upper[at..].trim_start_matches([' ', '\t', '=']);
        let end = rest
            .find(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'E' | 'D')))
            .unwrap_or(rest.len());
        Some(rest[..end].to_string())
    };
    let (npts_txt, dt_txt) = if upper.contains("NPTS=") || upper.contains("NPTS =") {
        (value_after("NPTS"), value_after("DT"))
    } else {
        // NGA-West1: "  2688    0.0100    NPTS, DT"
        let nums: Vec<&str> = upper
            .split(|c: char| c.is_whitespace() || c == ',')
            .filter(|s| !s.is_empty())
            .take(2)
            .collect();
        (
            nums.first().map(|s| s.to_string()),
            nums.get(1).map(|s| s.to_string()),
        )
    };
    let npts_txt = npts_txt
        .filter(|s| !s.is_empty())
        .ok_or_else(|| RecordError::Header {
            file: file.into(),
            line: lineno,
            message: "no number after NPTS".into(),
        })?;
    let npts: usize = npts_txt.parse().map_err(|_| RecordError::Header {
        file: file.into(),
        line: lineno,
        message: format!("NPTS `{npts_txt}` is not a whole number"),
    })?;
    let dt_txt = dt_txt
        .filter(|s| !s.is_empty())
        .ok_or_else(|| RecordError::BadDt {
            file: file.into(),
            line: lineno,
            message: "no value after DT=".into(),
        })?;
    let dt: f64 = dt_txt.parse().map_err(|_| RecordError::BadDt {
        file: file.into(),
        line: lineno,
        message: format!("`{dt_txt}` is not a number"),
    })?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(RecordError::BadDt {
            file: file.into(),
            line: lineno,
            message: format!("DT = {dt} s must be finite and positive"),
        });
    }
    Ok((npts, dt))
}

fn parse_at2(text: &str, file: &str, name: &str) -> Result<GroundMotion, RecordError> {
    if text.trim().is_empty() {
        return Err(RecordError::Empty { file: file.into() });
    }
    let lines: Vec<&str> = text.lines().collect();
    let header_idx = lines
        .iter()
        .take(AT2_HEADER_SEARCH)
        .position(|l| {
            let u = l.to_ascii_uppercase();
            u.contains("NPTS") && u.contains("DT")
        })
        .ok_or_else(|| RecordError::Header {
            file: file.into(),
            line: lines.len().min(4),
            message: format!(
                "no `NPTS=..., DT=...` line in the first {AT2_HEADER_SEARCH} lines \
                 (PEER AT2 puts it on line 4)"
            ),
        })?;
    let header_line = header_idx + 1;
    let (npts, dt) = parse_npts_dt(lines[header_idx], file, header_line)?;
    if npts > crate::limits::MAX_RECORD_SAMPLES {
        return Err(RecordError::Header {
            file: file.into(),
            line: header_line,
            message: format!(
                "NPTS = {npts} is more than the {} samples a record may hold",
                crate::limits::MAX_RECORD_SAMPLES
            ),
        });
    }
    // Never trust the header for the allocation: the values present bound it too.
    let mut accel = Vec::with_capacity(npts.min(text.len() / 2 + 1));
    for (k, line) in lines.iter().enumerate().skip(header_idx + 1) {
        for token in line.split(|c: char| c.is_whitespace() || c == ',') {
            if !token.is_empty() {
                let a = number(token, file, k + 1)? * G;
                if !a.is_finite() {
                    // Finite in g, but beyond f64 in m/s² (|a| > 1.8e307 g).
                    return Err(RecordError::NonFinite {
                        file: file.into(),
                        line: k + 1,
                        value: format!("{} (in m/s²)", token.trim()),
                    });
                }
                accel.push(a);
            }
        }
    }
    if accel.is_empty() {
        return Err(RecordError::Empty { file: file.into() });
    }
    if accel.len() != npts {
        return Err(RecordError::NptsMismatch {
            file: file.into(),
            line: header_line,
            header: npts,
            found: accel.len(),
        });
    }
    Ok(GroundMotion {
        name: name.into(),
        dt,
        accel,
        source: file.into(),
    })
}

/// The words of a header, lower case, `²` as `2`, `^` and spaces removed, split at anything
/// but letters, digits and `/`.
fn header_tokens(header: &str) -> Vec<String> {
    header
        .to_lowercase()
        .replace('²', "2")
        .replace(['^', ' '], "")
        .replace("**", "")
        .split(|c: char| !(c.is_ascii_alphanumeric() || c == '/'))
        .filter(|s| !s.is_empty())
        .map(str::to_string)
        .collect()
}

/// Unit of the CSV time column as its factor to s: `ms` if the header says so, else seconds.
fn time_unit_factor(header: &str) -> f64 {
    if header_tokens(header).iter().any(|t| t == "ms") {
        1e-3
    } else {
        1.0
    }
}

/// Unit of a CSV acceleration column, as its conversion factor to m/s².
fn unit_factor(header: &str) -> Option<f64> {
    // The unit is usually last (`acc (g)`, `accel_mps2`); search from the end.
    header_tokens(header)
        .iter()
        .rev()
        .find_map(|t| match t.as_str() {
            "g" => Some(G),
            "m/s2" | "mps2" | "m/s/s" => Some(1.0),
            "cm/s2" | "cmps2" | "cm/s/s" | "gal" => Some(0.01),
            "mm/s2" | "mmps2" => Some(0.001),
            _ => None,
        })
}

fn parse_csv(text: &str, file: &str, name: &str) -> Result<GroundMotion, RecordError> {
    if text.trim().is_empty() {
        return Err(RecordError::Empty { file: file.into() });
    }
    // The csv crate counts the lines of CRLF text one short: hand it LF text.
    let text: std::borrow::Cow<'_, str> = if text.contains("\r\n") {
        text.replace("\r\n", "\n").into()
    } else {
        text.into()
    };
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let headers = reader.headers().map_err(|e| RecordError::Csv {
        file: file.into(),
        line: 1,
        message: format!("cannot read the header row: {e}"),
    })?;
    if headers.len() != 2 {
        return Err(RecordError::Csv {
            file: file.into(),
            line: 1,
            message: format!(
                "header has {} column(s); expected two: time (s), acceleration with unit",
                headers.len()
            ),
        });
    }
    let time_header = headers.get(0).unwrap_or_default().to_string();
    let time_factor = time_unit_factor(&time_header);
    let acc_header = headers.get(1).unwrap_or_default().to_string();
    let factor = unit_factor(&acc_header).ok_or_else(|| RecordError::UnknownUnit {
        file: file.into(),
        header: acc_header.clone(),
    })?;
    let mut times = Vec::new();
    let mut lines = Vec::new();
    let mut accel = Vec::new();
    for row in reader.records() {
        let row = row.map_err(|e| RecordError::Csv {
            file: file.into(),
            line: e.position().map_or(0, |p| p.line() as usize),
            message: format!("malformed row: {e}"),
        })?;
        let line = row.position().map_or(0, |p| p.line() as usize);
        let t = number(row.get(0).unwrap_or_default(), file, line)? * time_factor;
        let a = number(row.get(1).unwrap_or_default(), file, line)?;
        if !(a * factor).is_finite() {
            return Err(RecordError::NonFinite {
                file: file.into(),
                line,
                value: format!("{} (in m/s²)", row.get(1).unwrap_or_default()),
            });
        }
        if accel.len() >= crate::limits::MAX_RECORD_SAMPLES {
            return Err(RecordError::Csv {
                file: file.into(),
                line,
                message: format!(
                    "more than the {} samples a record may hold",
                    crate::limits::MAX_RECORD_SAMPLES
                ),
            });
        }
        times.push(t);
        lines.push(line);
        accel.push(a * factor);
    }
    match accel.len() {
        0 => return Err(RecordError::Empty { file: file.into() }),
        1 => {
            return Err(RecordError::TooFewSamples {
                file: file.into(),
                found: 1,
            })
        }
        _ => {}
    }
    let n = times.len();
    let dt = (times[n - 1] - times[0]) / (n - 1) as f64;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(RecordError::BadDt {
            file: file.into(),
            line: lines[n - 1],
            message: format!(
                "time runs from {} s to {} s: it must increase",
                times[0],
                times[n - 1]
            ),
        });
    }
    // Each step is checked against the first one, so the error names the row where the
    // spacing changes; the record's dt is then the mean step (least rounding).
    let first = times[1] - times[0];
    for i in 1..n {
        let step = times[i] - times[i - 1];
        if (step - first).abs() > DT_REL_TOL * first.abs() || step <= 0.0 {
            return Err(RecordError::NonUniformStep {
                file: file.into(),
                line: lines[i],
                expected: first,
                found: step,
                tol: DT_REL_TOL,
            });
        }
    }
    Ok(GroundMotion {
        name: name.into(),
        dt,
        accel,
        source: file.into(),
    })
}
