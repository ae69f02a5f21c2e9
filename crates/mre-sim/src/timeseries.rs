//! `timeseries.csv`: its column layout and its one reader. [`report::write_timeseries`]
//! writes it (`mre-sim run --out`, `compare --out`, Python's `SimulationResult.save`);
//! [`read_timeseries`] reads it back, for Rust callers and for Python's `mre.load_result`
//! (through mre-py), so one file is accepted or refused the same way in both.
//!
//! Rules: the header is exactly [`header`] of the run's number of floors (the length of
//! `peak_abs_accel_mps2` in its `summary.json`); every row has that many cells; a cell is a
//! number as Rust parses it (surrounding spaces allowed; `NaN` and `inf`, which a diverging run
//! can write, are accepted); only `current_a`, `f_desired_n` and `f_isolator_n` may be empty
//! (a quantity that does not apply, e.g. the current on the fixed base). Errors name the file,
//! the line (the header is line 1) and the column.
//!
//! [`report::write_timeseries`]: crate::report::write_timeseries

use std::path::{Path, PathBuf};

use crate::sim::Trace;

/// The columns that may be empty (the last three).
pub const OPTIONAL_COLUMNS: [&str; 3] = ["current_a", "f_desired_n", "f_isolator_n"];

/// The header of a `floors`-floor `timeseries.csv`: `t_s, ag_mps2, x1_m.., v1_mps..,
/// a1_mps2.., current_a, f_desired_n, f_isolator_n` (SI units in the suffix).
pub fn header(floors: usize) -> Vec<String> {
    let mut h = vec!["t_s".to_string(), "ag_mps2".to_string()];
    h.extend((1..=floors).map(|i| format!("x{i}_m")));
    h.extend((1..=floors).map(|i| format!("v{i}_mps")));
    h.extend((1..=floors).map(|i| format!("a{i}_mps2")));
    h.extend(OPTIONAL_COLUMNS.map(String::from));
    h
}

/// Why a `timeseries.csv` cannot be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TimeseriesError {
    /// The file cannot be opened or read.
    #[error("cannot read {}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// The content does not follow the layout (names line and column).
    #[error("{}, line {line}: {message}", path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// 1-based line (the header is line 1).
        line: u64,
        /// What is wrong.
        message: String,
    },
}

/// Reads the `timeseries.csv` of a `floors`-floor run (see the [module](self) for the rules).
pub fn read_timeseries(path: &Path, floors: usize) -> Result<Trace, TimeseriesError> {
    let file = std::fs::File::open(path).map_err(|source| TimeseriesError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_timeseries(std::io::BufReader::new(file), path, floors)
}

/// As [`read_timeseries`], from any reader; `path` names the source in errors.
pub fn parse_timeseries<R: std::io::Read>(
    rdr: R,
    path: &Path,
    floors: usize,
) -> Result<Trace, TimeseriesError> {
    let format = |line: u64, message: String| TimeseriesError::Format {
        path: path.to_path_buf(),
        line,
        message,
    };
    // Line by line (the writer never quotes a cell): exact line numbers with LF or CRLF.
    let mut lines = std::io::BufRead::split(std::io::BufReader::new(rdr), b'\n');
    let mut line_no = 0u64;
    let mut next_line = || -> Option<Result<String, TimeseriesError>> {
        let bytes = lines.next()?;
        line_no += 1;
        let line = line_no;
        Some(match bytes {
            Err(source) => Err(TimeseriesError::Io {
                path: path.to_path_buf(),
                source,
            }),
            Ok(mut b) => {
                if b.last() == Some(&b'\r') {
                    b.pop();
                }
                String::from_utf8(b).map_err(|_| format(line, "not UTF-8 text".to_string()))
            }
        })
    };
    let want = header(floors);
    let got = next_line().transpose()?.unwrap_or_default();
    if got.split(',').ne(want.iter().map(String::as_str)) {
        return Err(format(
            1,
            format!(
                "header `{got}` is not the {floors}-floor layout `{}`",
                want.join(",")
            ),
        ));
    }
    let n = floors;
    let mut tr = Trace {
        floors: n,
        ..Trace::default()
    };
    let optional_from = want.len() - OPTIONAL_COLUMNS.len();
    let mut row = vec![0.0; want.len()];
    let mut given = [false; OPTIONAL_COLUMNS.len()];
    let mut line = 1;
    while let Some(text) = next_line().transpose()? {
        line += 1;
        let cells = text.split(',').count();
        if cells != want.len() {
            return Err(format(
                line,
                format!("{cells} cells, expected {}", want.len()),
            ));
        }
        for (j, cell) in text.split(',').enumerate() {
            let cell = cell.trim();
            if j >= optional_from {
                given[j - optional_from] = !cell.is_empty();
            }
            row[j] = if cell.is_empty() {
                if j < optional_from {
                    return Err(format(
                        line,
                        format!(
                            "column `{}`: empty cell (only {} may be empty)",
                            want[j],
                            OPTIONAL_COLUMNS.join(", ")
                        ),
                    ));
                }
                f64::NAN
            } else {
                cell.parse::<f64>().map_err(|_| {
                    format(
                        line,
                        format!("column `{}`: `{cell}` is not a number", want[j]),
                    )
                })?
            };
        }
        let opt = |k: usize| given[k].then_some(row[optional_from + k]);
        tr.t.push(row[0]);
        tr.ag.push(row[1]);
        tr.x.extend_from_slice(&row[2..2 + n]);
        tr.v.extend_from_slice(&row[2 + n..2 + 2 * n]);
        tr.a.extend_from_slice(&row[2 + 2 * n..2 + 3 * n]);
        tr.current.push(opt(0));
        tr.f_desired.push(opt(1));
        tr.f_isolator.push(opt(2));
    }
    Ok(tr)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str, floors: usize) -> Result<Trace, TimeseriesError> {
        parse_timeseries(text.as_bytes(), Path::new("ts.csv"), floors)
    }

    const ONE: &str = "t_s,ag_mps2,x1_m,v1_mps,a1_mps2,current_a,f_desired_n,f_isolator_n\n";

    #[test]
    fn reads_numbers_and_empty_optional_cells() {
        let t = parse(
            &format!("{ONE}0,1e-1,2,3,4,,,\n0.001, 5 ,6,7,8,1.5,NaN,-inf\n"),
            1,
        )
        .unwrap();
        assert_eq!(t.t, [0.0, 0.001]);
        assert_eq!(t.ag, [0.1, 5.0]);
        assert_eq!(
            (t.x.clone(), t.v.clone(), t.a.clone()),
            (vec![2.0, 6.0], vec![3.0, 7.0], vec![4.0, 8.0])
        );
        assert_eq!(t.current, [None, Some(1.5)]);
        assert!(t.f_desired[1].unwrap().is_nan());
        assert_eq!(t.f_isolator, [None, Some(f64::NEG_INFINITY)]);
    }

    #[test]
    fn refusals_name_the_file_line_and_column() {
        let msg = |text: &str, n| parse(text, n).unwrap_err().to_string();
        let e = msg(ONE, 2);
        assert!(
            e.starts_with("ts.csv, line 1: header `t_s,ag_mps2,x1_m,"),
            "{e}"
        );
        assert!(
            e.contains("is not the 2-floor layout `t_s,ag_mps2,x1_m,x2_m,"),
            "{e}"
        );
        let e = msg("", 1);
        assert!(e.starts_with("ts.csv, line 1: header ``"), "{e}");
        let e = msg(&format!("{ONE}0,0,0,0,0,,,\n0.001,abc,0,0,0,,,\n"), 1);
        assert_eq!(e, "ts.csv, line 3: column `ag_mps2`: `abc` is not a number");
        let e = msg(&format!("{ONE}0,0,0,0,0,,\n"), 1);
        assert_eq!(e, "ts.csv, line 2: 7 cells, expected 8");
        let e = msg(&format!("{ONE}0,0,,0,0,,,\n"), 1);
        assert!(
            e.starts_with("ts.csv, line 2: column `x1_m`: empty cell"),
            "{e}"
        );
        let e = msg(&format!("{ONE}0,0,0,0,0,,,\r\n1,\u{0}x,0,0,0,,,\r\n"), 1);
        assert!(e.starts_with("ts.csv, line 3: column `ag_mps2`"), "{e}");
        let mut bytes = ONE.as_bytes().to_vec();
        bytes.extend_from_slice(b"0,0,0,0,0,,,\n0,\xff,0,0,0,,,\n");
        let e = parse_timeseries(&bytes[..], Path::new("ts.csv"), 1)
            .unwrap_err()
            .to_string();
        assert_eq!(e, "ts.csv, line 3: not UTF-8 text");
    }

    #[test]
    fn a_missing_file_is_an_io_error() {
        let e = read_timeseries(Path::new("/no/such/timeseries.csv"), 1).unwrap_err();
        assert!(matches!(e, TimeseriesError::Io { .. }));
        assert_eq!(e.to_string(), "cannot read /no/such/timeseries.csv");
    }
}
