//! Readers of `tests.csv` and `inverse.csv` (columns by name, CRLF accepted, errors with
//! file, line and column).

use std::path::{Path, PathBuf};

use super::{io_err, DataError};
use crate::campaign::*;

/// A CSV file opened with a header, its column positions looked up by name.
struct Table<R> {
    path: PathBuf,
    reader: csv::Reader<CrlfToLf<R>>,
    header: Vec<String>,
}

/// Reads `inner` with each `\r\n` turned into `\n`: the csv crate counts the lines of CRLF
/// text one short, so errors would name the line above the bad one. A lone `\r` is kept.
struct CrlfToLf<R> {
    inner: std::io::BufReader<R>,
    held_cr: bool,
}

impl<R: std::io::Read> CrlfToLf<R> {
    fn new(inner: R) -> Self {
        Self {
            inner: std::io::BufReader::new(inner),
            held_cr: false,
        }
    }
}

impl<R: std::io::Read> std::io::Read for CrlfToLf<R> {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        use std::io::BufRead as _;
        let mut w = 0;
        while w < out.len() {
            let buf = self.inner.fill_buf()?;
            if buf.is_empty() {
                if self.held_cr {
                    self.held_cr = false;
                    out[w] = b'\r';
                    w += 1;
                }
                break;
            }
            let mut used = 0;
            for &b in buf {
                if w == out.len() {
                    break;
                }
                if self.held_cr {
                    self.held_cr = false;
                    if b != b'\n' {
                        out[w] = b'\r';
                        w += 1;
                        if w == out.len() {
                            break;
                        }
                    }
                }
                used += 1;
                if b == b'\r' {
                    self.held_cr = true;
                } else {
                    out[w] = b;
                    w += 1;
                }
            }
            self.inner.consume(used);
            if w > 0 {
                break;
            }
        }
        Ok(w)
    }
}

impl Table<std::fs::File> {
    fn open(path: &Path) -> Result<Self, DataError> {
        let file = std::fs::File::open(path).map_err(io_err(path))?;
        Table::from_reader(file, path)
    }
}

impl<R: std::io::Read> Table<R> {
    /// Reads the header of CSV text from `rdr`; `path` names the source in errors.
    fn from_reader(rdr: R, path: &Path) -> Result<Self, DataError> {
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .from_reader(CrlfToLf::new(rdr));
        let header = reader
            .headers()
            .map_err(|e| csv_err(path, &e))?
            .iter()
            .map(str::to_string)
            .collect();
        Ok(Self {
            path: path.to_path_buf(),
            reader,
            header,
        })
    }

    fn column(&self, name: &'static str) -> Result<usize, DataError> {
        self.optional(name).ok_or_else(|| DataError::MissingColumn {
            path: self.path.clone(),
            column: name,
            header: self.header.join(","),
        })
    }

    fn optional(&self, name: &str) -> Option<usize> {
        self.header
            .iter()
            .position(|h| h.eq_ignore_ascii_case(name))
    }
}

fn csv_err(path: &Path, e: &csv::Error) -> DataError {
    let line = e.position().map_or(0, csv::Position::line);
    DataError::Csv {
        path: path.to_path_buf(),
        line,
        msg: e.to_string(),
    }
}

fn parse_cell(path: &Path, line: u64, column: &str, cell: &str) -> Result<f64, DataError> {
    match cell.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(DataError::BadValue {
            path: path.to_path_buf(),
            line,
            column: column.to_string(),
            value: cell.to_string(),
        }),
    }
}

/// Reads a file in the `tests.csv` format (any source, not only ours).
///
/// Columns are found by name (any order, case-insensitive; extra columns ignored; `#` starts
/// a comment line). `velocity_mps` may be absent, or empty in some cells: a test with any
/// empty velocity cell gets `velocity_mps = None` (to be estimated from the displacement).
/// Rows of one test must be contiguous with strictly increasing time.
pub fn read_tests_csv(path: &Path) -> Result<Vec<BenchTest>, DataError> {
    tests_rows(Table::open(path)?)
}

/// Parses CSV text in the `tests.csv` format (see [`read_tests_csv`]) from `rdr`; `source`
/// names it in errors.
pub fn parse_tests_csv<R: std::io::Read>(
    rdr: R,
    source: &Path,
) -> Result<Vec<BenchTest>, DataError> {
    tests_rows(Table::from_reader(rdr, source)?)
}

fn tests_rows<R: std::io::Read>(mut table: Table<R>) -> Result<Vec<BenchTest>, DataError> {
    let c_id = table.column("test_id")?;
    let c_t = table.column("time_s")?;
    let c_x = table.column("displacement_m")?;
    let c_v = table.optional("velocity_mps");
    let c_i = table.column("current_a")?;
    let c_f = table.column("force_n")?;
    let mut tests: Vec<BenchTest> = Vec::new();
    let mut has_v: Vec<bool> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    let path = table.path.clone();
    for rec in table.reader.records() {
        let rec = rec.map_err(|e| csv_err(&path, &e))?;
        let line = rec.position().map_or(0, csv::Position::line);
        let cell = |c: usize| rec.get(c).unwrap_or("");
        let get = |c: usize, name: &str| parse_cell(&path, line, name, cell(c));
        let id = cell(c_id);
        if id.is_empty() {
            return Err(DataError::BadValue {
                path,
                line,
                column: "test_id".into(),
                value: String::new(),
            });
        }
        let t = get(c_t, "time_s")?;
        let x = get(c_x, "displacement_m")?;
        let i = get(c_i, "current_a")?;
        let f = get(c_f, "force_n")?;
        let v = match c_v.map(&cell) {
            None | Some("") => None,
            Some(s) => Some(parse_cell(&path, line, "velocity_mps", s)?),
        };
        let new_test = tests.last().is_none_or(|last| last.id != id);
        if new_test {
            if !seen.insert(id.to_string()) {
                return Err(DataError::Invalid {
                    path,
                    line,
                    msg: format!("rows of test `{id}` are not contiguous"),
                });
            }
            tests.push(BenchTest {
                id: id.to_string(),
                time_s: Vec::new(),
                displacement_m: Vec::new(),
                velocity_mps: Some(Vec::new()),
                current_a: Vec::new(),
                force_n: Vec::new(),
            });
            has_v.push(true);
        }
        let (test, hv) = match (tests.last_mut(), has_v.last_mut()) {
            (Some(a), Some(b)) => (a, b),
            _ => unreachable!("a test was pushed above"),
        };
        if let Some(&t_prev) = test.time_s.last() {
            if t <= t_prev {
                return Err(DataError::Invalid {
                    path,
                    line,
                    msg: format!(
                        "time {t} s does not increase in test `{id}` (previous {t_prev} s)"
                    ),
                });
            }
        }
        test.time_s.push(t);
        test.displacement_m.push(x);
        test.current_a.push(i);
        test.force_n.push(f);
        match (v, test.velocity_mps.as_mut()) {
            (Some(v), Some(vs)) => vs.push(v),
            _ => *hv = false,
        }
        if !*hv {
            test.velocity_mps = None;
        }
    }
    if tests.is_empty() {
        return Err(DataError::Empty { path });
    }
    Ok(tests)
}

/// Reads a file in the `inverse.csv` format (columns by name, any order; a `test_id`
/// column, if any, is ignored: see [`read_inverse_csv_with_ids`]).
pub fn read_inverse_csv(path: &Path) -> Result<Vec<InverseSample>, DataError> {
    Ok(inverse_rows(Table::open(path)?)?.0)
}

/// Parses CSV text in the `inverse.csv` format from `rdr`; `source` names it in errors.
pub fn parse_inverse_csv<R: std::io::Read>(
    rdr: R,
    source: &Path,
) -> Result<Vec<InverseSample>, DataError> {
    Ok(inverse_rows(Table::from_reader(rdr, source)?)?.0)
}

/// The rows of an `inverse.csv` file and, if it has a `test_id` column, the test of each
/// row (any non-empty text; an empty cell is an error naming its line). Files without the
/// column (older campaigns, other sources) give `None`.
pub type InverseRows = (Vec<InverseSample>, Option<Vec<String>>);

/// Reads a file in the `inverse.csv` format with its optional `test_id` column.
pub fn read_inverse_csv_with_ids(path: &Path) -> Result<InverseRows, DataError> {
    inverse_rows(Table::open(path)?)
}

/// Parses CSV text in the `inverse.csv` format with its optional `test_id` column.
pub fn parse_inverse_csv_with_ids<R: std::io::Read>(
    rdr: R,
    source: &Path,
) -> Result<InverseRows, DataError> {
    inverse_rows(Table::from_reader(rdr, source)?)
}

fn inverse_rows<R: std::io::Read>(mut table: Table<R>) -> Result<InverseRows, DataError> {
    let c_id = table.optional(INVERSE_TEST_ID);
    let mut ids = c_id.map(|_| Vec::new());
    let cols = [
        table.column("x_m")?,
        table.column("x_prev_m")?,
        table.column("v_mps")?,
        table.column("force_n")?,
        table.column("current_a")?,
    ];
    let path = table.path.clone();
    let mut rows = Vec::new();
    for rec in table.reader.records() {
        let rec = rec.map_err(|e| csv_err(&path, &e))?;
        let line = rec.position().map_or(0, csv::Position::line);
        let mut v = [0.0; 5];
        for (j, &c) in cols.iter().enumerate() {
            v[j] = parse_cell(&path, line, INVERSE_HEADER[j], rec.get(c).unwrap_or(""))?;
        }
        if let (Some(c), Some(ids)) = (c_id, ids.as_mut()) {
            let id = rec.get(c).unwrap_or("");
            if id.is_empty() {
                return Err(DataError::Invalid {
                    path,
                    line,
                    msg: "empty `test_id` cell (every row needs the test it comes from)".into(),
                });
            }
            ids.push(id.to_string());
        }
        rows.push(InverseSample {
            x_m: v[0],
            x_prev_m: v[1],
            v_mps: v[2],
            force_n: v[3],
            current_a: v[4],
        });
    }
    if rows.is_empty() {
        return Err(DataError::Empty { path });
    }
    Ok((rows, ids))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crlf_becomes_lf_across_any_buffer_split() {
        use std::io::Read as _;
        let text = b"a\r\nb\rc\r\n\r\nd\r";
        for cap in 1..=text.len() {
            let mut r = CrlfToLf {
                inner: std::io::BufReader::with_capacity(cap, &text[..]),
                held_cr: false,
            };
            let mut out = Vec::new();
            // Read through a 1-byte window, the worst split.
            let mut byte = [0u8; 1];
            while r.read(&mut byte).unwrap() == 1 {
                out.push(byte[0]);
            }
            assert_eq!(out, b"a\nb\rc\n\nd\r", "capacity {cap}");
        }
    }

    #[test]
    fn crlf_line_numbers_are_right() {
        let text =
            "time_s,displacement_m,current_a,force_n,test\r\n0,0,0,0,t1\r\n0.005,x,0,0,t1\r\n";
        let mut t = Table::from_reader(text.as_bytes(), Path::new("crlf.csv")).unwrap();
        let rec = t.reader.records().nth(1).unwrap().unwrap();
        assert_eq!(rec.position().unwrap().line(), 3);
    }
}
