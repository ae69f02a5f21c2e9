//! The bad-input catalogue of the command line (`tests/bad_inputs/cli.cases`, one case a
//! line; the format is described at the top of that file), run against the real `mre-sim`
//! binary so that exit codes, aborts and panics are what a user sees. Also: a closed stdout
//! pipe ends quietly, a full disk is an error.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_mre-sim");

/// One line of the table.
struct Case {
    id: String,
    category: String,
    exit: i32,
    args: Vec<String>,
    files: Vec<(String, Vec<u8>)>,
    expect: Vec<String>,
}

fn catalogue_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/bad_inputs/cli.cases")
}

/// The repository's `data/` folder (`{data}` in a case).
fn data_dir() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data")
        .display()
        .to_string()
}

/// Content escapes: `\n`, `\r`, `\t`, `\\`, `\xHH`.
fn unescape(s: &str) -> Vec<u8> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'\\' && i + 1 < b.len() {
            match b[i + 1] {
                b'n' => out.push(b'\n'),
                b'r' => out.push(b'\r'),
                b't' => out.push(b'\t'),
                b'\\' => out.push(b'\\'),
                b'x' if i + 4 <= b.len() => {
                    let hex = std::str::from_utf8(&b[i + 2..i + 4]).expect("hex escape");
                    out.push(u8::from_str_radix(hex, 16).expect("hex escape"));
                    i += 2;
                }
                other => panic!("unknown escape \\{}", other as char),
            }
            i += 2;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    out
}

fn parse_cases(text: &str) -> Vec<Case> {
    let mut cases = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cols: Vec<&str> = line.splitn(6, " | ").collect();
        assert_eq!(
            cols.len(),
            6,
            "cli.cases line {}: six columns expected",
            n + 1
        );
        let files = if cols[4].trim() == "-" {
            Vec::new()
        } else {
            cols[4]
                .split(" ;; ")
                .map(|f| {
                    let (name, content) = f
                        .split_once('=')
                        .unwrap_or_else(|| panic!("line {}: file without `=`", n + 1));
                    (name.trim().to_string(), unescape(content))
                })
                .collect()
        };
        cases.push(Case {
            id: cols[0].trim().to_string(),
            category: cols[1].trim().to_string(),
            exit: cols[2].trim().parse().expect("exit code"),
            args: cols[3].split_whitespace().map(str::to_string).collect(),
            files,
            expect: cols[5]
                .split(" && ")
                .map(|s| s.trim().to_string())
                .filter(|s| !s.is_empty())
                .collect(),
        });
    }
    cases
}

/// Runs one case; returns what is wrong with its outcome, if anything.
fn check(case: &Case, root: &Path) -> Option<String> {
    let d = root.join(&case.id);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let data = data_dir();
    for (name, content) in &case.files {
        // `name=<{data}/file`: a byte copy of a file of the repository's `data/`.
        let bytes = match std::str::from_utf8(content)
            .ok()
            .and_then(|c| c.strip_prefix('<'))
        {
            Some(src) => std::fs::read(src.replace("{data}", &data)).expect("copied file"),
            None => content.clone(),
        };
        std::fs::write(d.join(name), bytes).unwrap();
    }
    let ds = d.display().to_string();
    let args: Vec<String> = case
        .args
        .iter()
        .map(|a| a.replace("{d}", &ds).replace("{data}", &data))
        .collect();
    let out = Command::new(BIN)
        .args(&args)
        .current_dir(&d)
        .env("RUST_BACKTRACE", "0")
        .stdin(Stdio::null())
        .output()
        .expect("spawn mre-sim");
    let stderr = String::from_utf8_lossy(&out.stderr);
    let code = out.status.code();
    let mut problems = Vec::new();
    if code != Some(case.exit) {
        problems.push(format!("exit {:?}, expected {}", code, case.exit));
    }
    if stderr.contains("panicked")
        || stderr.contains("backtrace")
        || stderr.contains("memory allocation")
    {
        problems.push("panicked or aborted".into());
    }
    if case.exit == 1 && !stderr.starts_with("error: ") {
        problems.push("a refusal must start with `error: `".into());
    }
    for e in &case.expect {
        let (negate, e) = match e.strip_prefix('!') {
            Some(rest) => (true, rest),
            None => (false, e.as_str()),
        };
        let (hay, what) = match e.strip_prefix('@') {
            Some(spec) => {
                let (file, text) = spec.split_once(':').expect("@file:text");
                // `!@file:` (empty text): neither the file nor a folder of that name may exist.
                if negate && text.is_empty() {
                    if d.join(file).exists() {
                        problems.push(format!("{file} must not be written"));
                    }
                    continue;
                }
                let content = std::fs::read_to_string(d.join(file)).ok();
                if content.is_none() && !negate {
                    problems.push(format!("{file} was not written"));
                    continue;
                }
                (content.unwrap_or_default(), text.to_string())
            }
            None => (stderr.to_string(), e.to_string()),
        };
        if hay.contains(&what) == negate {
            problems.push(format!(
                "{} `{what}`",
                if negate {
                    "must not contain"
                } else {
                    "must contain"
                }
            ));
        }
    }
    if problems.is_empty() {
        let _ = std::fs::remove_dir_all(&d);
        None
    } else {
        Some(format!(
            "[{}] {}: {}\n    args: {}\n    stderr: {}",
            case.category,
            case.id,
            problems.join("; "),
            args.join(" "),
            stderr.trim()
        ))
    }
}

#[test]
fn every_cli_case_of_the_catalogue() {
    let text = std::fs::read_to_string(catalogue_path()).unwrap();
    let cases = parse_cases(&text);
    let mut ids: Vec<&str> = cases.iter().map(|c| c.id.as_str()).collect();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), cases.len(), "case ids must be unique");
    assert!(cases.len() >= 80, "{} cases", cases.len());
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("bad_inputs");
    let failures: Vec<String> = cases.iter().filter_map(|c| check(c, &root)).collect();
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

/// Every key of `[controllers.nmpc]` has a catalogue case that sets it in a configuration
/// file (a key added to `NmpcSettings` without one fails here).
#[test]
fn every_nmpc_key_has_a_catalogue_case() {
    let text = std::fs::read_to_string(catalogue_path()).unwrap();
    let cases = parse_cases(&text);
    let settings = serde_json::to_value(mre_control::nmpc::NmpcSettings::default()).unwrap();
    let keys: Vec<&String> = settings.as_object().unwrap().keys().collect();
    assert!(keys.len() >= 20, "{keys:?}");
    let missing: Vec<&&String> = keys
        .iter()
        .filter(|k| {
            let set = format!("[controllers.nmpc]\n{k} =");
            !cases.iter().any(|c| {
                c.files
                    .iter()
                    .any(|(_, f)| String::from_utf8_lossy(f).contains(&set))
            })
        })
        .collect();
    assert!(missing.is_empty(), "nmpc keys without a case: {missing:?}");
}

#[test]
fn the_case_parser_reads_escapes_and_columns() {
    let cases = parse_cases(
        "a | x | 1 | run --record {d}/r.csv | r.csv=a\\r\\n\\xff ;; s=1 | one && !two\n",
    );
    assert_eq!(cases.len(), 1);
    assert_eq!(cases[0].files[0].1, b"a\r\n\xff");
    assert_eq!(cases[0].files[1], ("s".to_string(), b"1".to_vec()));
    assert_eq!(cases[0].expect, ["one", "!two"]);
}

/// `mre-sim run | head -1` with the reader gone before the table is printed: no message, no
/// panic, the shell's SIGPIPE status (141), and the run's files are written.
#[test]
fn a_closed_stdout_pipe_ends_quietly() {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("pipe");
    let _ = std::fs::remove_dir_all(&d);
    let mut child = Command::new(BIN)
        .args(["run", "--duration", "0.2", "--out"])
        .arg(&d)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away at once
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(141), "stderr: {stderr}");
    assert!(stderr.trim().is_empty(), "stderr: {stderr}");
    assert!(d.join("summary.json").exists());
}

/// `mre-sim run > /dev/full`: an error naming standard output, exit 1, no panic.
#[test]
fn a_full_disk_on_stdout_is_an_error() {
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
        eprintln!("no /dev/full here: skipped");
        return;
    };
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("full");
    let out = Command::new(BIN)
        .args(["run", "--duration", "0.2", "--out"])
        .arg(&d)
        .stdout(full)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "stderr: {stderr}");
    assert!(
        stderr.starts_with("error: cannot write to standard output: No space left on device"),
        "stderr: {stderr}"
    );
    assert!(!stderr.contains("panicked"), "stderr: {stderr}");
}

/// A one-run `robust` study (lqr-inverse, Sylmar 090 at 0.1 g, no plots), its `--out` folder
/// to follow: what the output-failure tests drive.
const TINY_ROBUST: [&str; 12] = [
    "robust",
    "--n",
    "1",
    "--controllers",
    "lqr-inverse",
    "--records",
    "sylmar-090",
    "--levels",
    "0.1",
    "--quiet",
    "--no-plots",
    "--out",
];

/// Issue 21, class 8: `robust` to `/dev/full` is an error (exit 1), not a panic; so is any
/// subcommand whose stderr is full (a warning or the error itself cannot be written: the exit
/// status still says what happened, and nothing panics with exit 101).
#[test]
fn full_stdout_and_full_stderr_never_panic() {
    let open_full = || std::fs::OpenOptions::new().write(true).open("/dev/full");
    if open_full().is_err() {
        eprintln!("no /dev/full here: skipped");
        return;
    }
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("full21");
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let out = Command::new(BIN)
        .args(TINY_ROBUST)
        .arg(d.join("r"))
        .stdout(open_full().unwrap())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "stderr: {stderr}");
    assert!(stderr.contains("No space left on device"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    // A warning (implausible plant mass) written to a full stderr: the run still succeeds.
    std::fs::write(
        d.join("c.toml"),
        "[plant.structure]\nmasses = [0.05, 30.0, 30.0]\n",
    )
    .unwrap();
    let st = Command::new(BIN)
        .args(["run", "--duration", "0.05", "--dt", "0.0001", "--config"])
        .arg(d.join("c.toml"))
        .arg("--out")
        .arg(d.join("w"))
        .stdout(Stdio::null())
        .stderr(open_full().unwrap())
        .status()
        .unwrap();
    assert_eq!(st.code(), Some(0));
    // An error written to a full stderr: exit 1, not 101.
    let st = Command::new(BIN)
        .args(["run", "--config", "/no/such.toml"])
        .stderr(open_full().unwrap())
        .status()
        .unwrap();
    assert_eq!(st.code(), Some(1));
}

/// Issue 21, class 8: `robust | head -0` (the reader gone at once) ends with the shell's
/// SIGPIPE status, quietly, and its files are written.
#[test]
fn robust_on_a_closed_pipe_ends_quietly() {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("pipe21");
    let _ = std::fs::remove_dir_all(&d);
    let mut child = Command::new(BIN)
        .args(TINY_ROBUST)
        .arg(&d)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(141), "stderr: {stderr}");
    assert!(stderr.trim().is_empty(), "stderr: {stderr}");
    assert!(d.join("robust.csv").exists());
}
