//! Ground-motion readers against the bundled El Centro files (data/README.md) and broken inputs.

use std::path::{Path, PathBuf};

use mre_model::G;
use mre_sim::record::{resolve, GroundMotion, RecordError, ELCENTRO_AT2, ELCENTRO_CHOPRA_CSV};
use sha2::{Digest, Sha256};

fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/elcentro")
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The hash listed for `file` in data/README.md.
fn readme_hash(file: &str) -> String {
    let readme = std::fs::read_to_string(data_dir().join("../README.md")).expect("data/README.md");
    let line = readme
        .lines()
        .find(|l| l.trim_end().ends_with(&format!("  {file}")))
        .unwrap_or_else(|| panic!("no hash line for {file} in data/README.md"));
    line.split_whitespace().next().unwrap().to_string()
}

#[test]
fn bundled_files_match_readme_sha256() {
    for file in ["RSN6_IMPVALL.I_I-ELC180-hor1.AT2", "elcentro_chopra.csv"] {
        let file = &format!("elcentro/{file}");
        let bytes = std::fs::read(data_dir().join("..").join(file)).unwrap();
        let expected = readme_hash(file);
        assert_eq!(expected.len(), 64, "{file}: README hash malformed");
        assert_eq!(sha256_hex(&bytes), expected, "{file}");
    }
    // The compiled-in copies are the same bytes.
    assert_eq!(
        sha256_hex(ELCENTRO_AT2.as_bytes()),
        readme_hash("elcentro/RSN6_IMPVALL.I_I-ELC180-hor1.AT2")
    );
    assert_eq!(
        sha256_hex(ELCENTRO_CHOPRA_CSV.as_bytes()),
        readme_hash("elcentro/elcentro_chopra.csv")
    );
}

/// Every bundled record: the file under data/ and the compiled-in text are the bytes whose
/// sha256 data/README.md lists, and the parsed record has the dt, points and PGA listed there.
#[test]
fn every_bundled_record_matches_readme() {
    let readme = std::fs::read_to_string(data_dir().join("../README.md")).unwrap();
    for b in mre_sim::catalogue::BUNDLED {
        let on_disk = std::fs::read(data_dir().join("..").join(b.file)).unwrap();
        let expected = readme_hash(b.file);
        assert_eq!(sha256_hex(&on_disk), expected, "{}", b.file);
        assert_eq!(
            sha256_hex(b.text.as_bytes()),
            expected,
            "{} compiled in",
            b.file
        );
        let g = resolve(b.name).unwrap();
        assert_eq!(g.name, b.name);
        assert!(
            g.pga_g() > 0.05 && g.pga_g() < 1.5,
            "{}: {}",
            b.name,
            g.pga_g()
        );
        if let Some(row) = readme
            .lines()
            .find(|l| l.starts_with(&format!("| `{}` |", b.name)))
        {
            let cells: Vec<&str> = row.split('|').map(str::trim).collect();
            let dt: f64 = cells[5].parse().unwrap();
            let points: usize = cells[6].parse().unwrap();
            let pga: f64 = cells[7].parse().unwrap();
            assert_eq!(g.dt, dt, "{}", b.name);
            assert_eq!(g.len(), points, "{}", b.name);
            assert!(
                (g.pga_g() - pga).abs() < 5e-5,
                "{}: {} vs {pga}",
                b.name,
                g.pga_g()
            );
        }
    }
}

#[test]
fn unknown_record_names_list_the_bundled_ones() {
    let e = resolve("elcentro-90").unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("`elcentro-90`")
            && msg.contains("pacoima-254")
            && msg.contains("corralitos-000"),
        "{msg}"
    );
    // A path-like name is still read as a file.
    let e = resolve("no/such/record.AT2").unwrap_err();
    assert!(matches!(e, RecordError::Io { .. }), "{e}");
}

#[test]
fn bundled_peer_record_has_documented_dt_points_pga() {
    let gm = resolve("elcentro").unwrap();
    assert_eq!(gm.name, "elcentro");
    assert_eq!(gm.dt, 0.01);
    assert_eq!(gm.len(), 5372);
    assert!((gm.duration() - 53.71).abs() < 1e-9);
    assert!((gm.pga_g() - 0.2808).abs() < 1e-4, "PGA {} g", gm.pga_g());
    assert!(
        (gm.peak_time() - 2.18).abs() < 1e-9,
        "t_peak {}",
        gm.peak_time()
    );
    // The peak is negative (−0.28080 g) and values are converted with g = 9.80665.
    let i = (gm.peak_time() / gm.dt).round() as usize;
    assert!((gm.accel[i] / G + 0.28080).abs() < 1e-5);
    // First value of the file, .9984852E-03 g.
    assert!((gm.accel[0] - 0.9984852e-3 * G).abs() < 1e-12);
    // Read from disk gives the same record.
    let disk = GroundMotion::read(&data_dir().join("RSN6_IMPVALL.I_I-ELC180-hor1.AT2")).unwrap();
    assert_eq!(disk.accel, gm.accel);
    assert_eq!(disk.dt, gm.dt);
}

#[test]
fn bundled_chopra_record_has_documented_dt_points_pga() {
    let gm = resolve("elcentro-chopra").unwrap();
    assert!((gm.dt - 0.02).abs() < 1e-12, "dt {}", gm.dt);
    assert_eq!(gm.len(), 1560);
    assert_eq!(gm.accel[0], 0.0);
    assert!((gm.duration() - 31.18).abs() < 1e-9);
    assert!((gm.pga_g() - 0.31882).abs() < 1e-4, "PGA {} g", gm.pga_g());
    assert!(
        (gm.peak_time() - 2.04).abs() < 1e-9,
        "t_peak {}",
        gm.peak_time()
    );
    let disk = GroundMotion::read(&data_dir().join("elcentro_chopra.csv")).unwrap();
    assert_eq!(disk.accel, gm.accel);
}

#[test]
fn old_peer_format_with_lf_and_blank_lines() {
    let gm = GroundMotion::read(&fixture("old_format.at2")).unwrap();
    assert_eq!(gm.dt, 0.02);
    assert_eq!(gm.len(), 6);
    assert!((gm.pga_g() - 0.3).abs() < 1e-12);
    assert!((gm.peak_time() - 0.06).abs() < 1e-12);
    // NGA-West1 header form "n dt NPTS, DT" and commas between values.
    let west1 = "title\ndate\nunits g\n    3    0.0050    NPTS, DT\n0.1, -0.2, 0.05\n";
    let gm = GroundMotion::from_at2_str(west1, "west1").unwrap();
    assert_eq!((gm.len(), gm.dt), (3, 0.005));
    assert!((gm.accel[1] + 0.2 * G).abs() < 1e-12);
}

fn err_text(e: &RecordError) -> String {
    e.to_string()
}

#[test]
fn truncated_at2_is_an_npts_mismatch() {
    let e = GroundMotion::read(&fixture("truncated.AT2")).unwrap_err();
    assert!(
        matches!(
            e,
            RecordError::NptsMismatch {
                header: 12,
                found: 8,
                line: 4,
                ..
            }
        ),
        "{e:?}"
    );
    let msg = err_text(&e);
    assert!(msg.contains("truncated.AT2") && msg.contains("NPTS = 12") && msg.contains("8"));
}

#[test]
fn at2_broken_headers_and_values() {
    let head = "PEER\nrecord\nUNITS OF G\n";
    // Missing NPTS line.
    let e = GroundMotion::from_at2_str("PEER\nrecord\nUNITS OF G\n0.1 0.2\n", "x").unwrap_err();
    assert!(matches!(e, RecordError::Header { .. }), "{e:?}");
    assert!(err_text(&e).contains("NPTS"));
    // Missing, zero or unparsable DT.
    for (dt_part, what) in [
        ("DT=  SEC", "no value"),
        ("DT= 0.0 SEC", "positive"),
        ("DT= abc", "no value"),
    ] {
        let text = format!("{head}NPTS= 2, {dt_part}\n0.1 0.2\n");
        let e = GroundMotion::from_at2_str(&text, "dt-test").unwrap_err();
        assert!(
            matches!(e, RecordError::BadDt { line: 4, .. }),
            "{dt_part}: {e:?}"
        );
        assert!(err_text(&e).contains(what), "{dt_part}: {e}");
    }
    // Unparsable value, with its line.
    let e = GroundMotion::from_at2_str(&format!("{head}NPTS= 3, DT= .01\n0.1 0.2\n0.x3\n"), "v")
        .unwrap_err();
    assert!(
        matches!(e, RecordError::Parse { line: 6, ref token, .. } if token == "0.x3"),
        "{e:?}"
    );
    // NaN and infinity, with their line.
    for bad in ["NaN", "inf", "-Infinity"] {
        let e =
            GroundMotion::from_at2_str(&format!("{head}NPTS= 3, DT= .01\n0.1\n0.2 {bad}\n"), "n")
                .unwrap_err();
        assert!(
            matches!(e, RecordError::NonFinite { line: 6, .. }),
            "{bad}: {e:?}"
        );
        assert!(err_text(&e).contains("not finite"));
    }
    // Header but no values.
    let e = GroundMotion::from_at2_str(&format!("{head}NPTS= 3, DT= .01\n\n"), "e").unwrap_err();
    assert!(matches!(e, RecordError::Empty { .. }), "{e:?}");
    // Empty text.
    let e = GroundMotion::from_at2_str("  \r\n", "blank").unwrap_err();
    assert!(matches!(e, RecordError::Empty { .. }), "{e:?}");
}

#[test]
fn csv_units_are_read_from_the_header() {
    let body = "0,0\n0.5,1.0\n1.0,-2.0\n";
    for (header, factor) in [
        ("time,acc (g)", G),
        ("t_s,accel_mps2", 1.0),
        ("t [s],a [m/s^2]", 1.0),
        ("time,\"a (m/s²)\"", 1.0),
        ("time,acc_m/s2", 1.0),
        ("time (s),a (cm/s2)", 0.01),
        ("time,ACC [Gal]", 0.01),
    ] {
        let gm = GroundMotion::from_csv_str(&format!("{header}\n{body}"), header).unwrap();
        assert_eq!(gm.dt, 0.5, "{header}");
        assert_eq!(gm.len(), 3);
        assert!(
            (gm.pga() - 2.0 * factor).abs() < 1e-12,
            "{header}: {}",
            gm.pga()
        );
    }
}

#[test]
fn csv_without_unit_says_how_to_state_it() {
    let e = GroundMotion::read(&fixture("no_unit.csv")).unwrap_err();
    assert!(matches!(e, RecordError::UnknownUnit { ref header, .. } if header == "acceleration"));
    let msg = err_text(&e);
    assert!(msg.contains("no_unit.csv") && msg.contains("acc (g)") && msg.contains("m/s^2"));
    // A word that merely contains a unit's letters is not a unit.
    let e = GroundMotion::from_csv_str("time,ag\n0,0\n1,1\n", "ag").unwrap_err();
    assert!(matches!(e, RecordError::UnknownUnit { .. }), "{e:?}");
}

#[test]
fn csv_nan_names_the_line() {
    let e = GroundMotion::read(&fixture("nan.csv")).unwrap_err();
    assert!(matches!(e, RecordError::NonFinite { line: 4, .. }), "{e:?}");
    assert!(err_text(&e).contains("nan.csv, line 4"));
}

#[test]
fn csv_non_uniform_step_names_the_row() {
    let e = GroundMotion::read(&fixture("nonuniform.csv")).unwrap_err();
    match &e {
        RecordError::NonUniformStep {
            line,
            expected,
            found,
            ..
        } => {
            assert_eq!(*line, 5);
            assert!((expected - 0.01).abs() < 1e-12);
            assert!((found - 0.015).abs() < 1e-12);
        }
        other => panic!("{other:?}"),
    }
    assert!(err_text(&e).contains("non-uniform time step"));
    // Time running backwards.
    let e = GroundMotion::from_csv_str("t,a (g)\n1,0\n0.5,0\n0,0\n", "back").unwrap_err();
    assert!(matches!(e, RecordError::BadDt { .. }), "{e:?}");
    // Small rounding noise in printed times is accepted.
    let gm = GroundMotion::from_csv_str("t,a (g)\n0,0\n0.0100000001,1\n0.02,0\n", "r").unwrap();
    assert!((gm.dt - 0.01).abs() < 1e-12);
}

#[test]
fn csv_empty_short_and_malformed() {
    let e = GroundMotion::read(&fixture("empty.csv")).unwrap_err();
    assert!(matches!(e, RecordError::Empty { .. }), "{e:?}");
    assert!(err_text(&e).contains("empty.csv"));
    let e = GroundMotion::from_csv_str("time,acc (g)\n", "header-only").unwrap_err();
    assert!(matches!(e, RecordError::Empty { .. }), "{e:?}");
    let e = GroundMotion::from_csv_str("time,acc (g)\n0,0.1\n", "one").unwrap_err();
    assert!(
        matches!(e, RecordError::TooFewSamples { found: 1, .. }),
        "{e:?}"
    );
    let e = GroundMotion::from_csv_str("time,acc (g)\n0,0.1\n0.01,0.2,9\n", "cols").unwrap_err();
    assert!(matches!(e, RecordError::Csv { line: 3, .. }), "{e:?}");
    let e = GroundMotion::from_csv_str("time,acc (g),x\n0,0.1,1\n", "hdr").unwrap_err();
    assert!(matches!(e, RecordError::Csv { line: 1, .. }), "{e:?}");
    let e = GroundMotion::from_csv_str("time,acc (g)\n0,0.1\n0.01,abc\n", "p").unwrap_err();
    assert!(matches!(e, RecordError::Parse { line: 3, .. }), "{e:?}");
}

#[test]
fn missing_file_and_unknown_extension() {
    let missing = fixture("does_not_exist.AT2");
    let e = GroundMotion::read(&missing).unwrap_err();
    assert!(matches!(e, RecordError::Io { .. }), "{e:?}");
    assert!(err_text(&e).contains("does_not_exist.AT2"));
    let e = resolve("/nonexistent/dir/rec.csv").unwrap_err();
    assert!(matches!(e, RecordError::Io { .. }), "{e:?}");
    let e = resolve("record.txt").unwrap_err();
    assert!(matches!(e, RecordError::UnsupportedFormat { .. }), "{e:?}");
    let msg = err_text(&e);
    assert!(msg.contains("record.txt") && msg.contains(".AT2") && msg.contains(".csv"));
}

#[test]
fn accel_at_interpolates_a_ramp_exactly() {
    // a(t) = 3 t − 1 sampled at dt = 0.25 s on [0, 2].
    let dt = 0.25;
    let accel: Vec<f64> = (0..9).map(|i| 3.0 * i as f64 * dt - 1.0).collect();
    let gm = GroundMotion::new("ramp", dt, accel, "test").unwrap();
    for k in 0..=200 {
        let t = k as f64 * 0.01;
        assert!((gm.accel_at(t) - (3.0 * t - 1.0)).abs() < 1e-12, "t = {t}");
    }
    assert_eq!(gm.accel_at(2.0), 5.0);
    assert_eq!(gm.accel_at(-0.01), 0.0);
    assert_eq!(gm.accel_at(2.0001), 0.0);
    assert_eq!(gm.accel_at(f64::NAN), 0.0);
    assert_eq!(gm.accel_at(1e300), 0.0);
    assert_eq!(gm.accel_at(f64::INFINITY), 0.0);
    assert_eq!(gm.times().len(), 9);
    assert_eq!(gm.times()[8], 2.0);
    assert_eq!(gm.time(4), 1.0);
    assert_eq!(gm.duration(), 2.0);
}

#[test]
fn scaled_and_truncated() {
    let gm = resolve("elcentro").unwrap();
    let s = gm.scaled(0.5).unwrap();
    assert!((s.pga() - 0.5 * gm.pga()).abs() < 1e-12);
    assert_eq!(s.dt, gm.dt);
    assert!(matches!(
        gm.scaled(f64::NAN),
        Err(RecordError::InvalidScale { .. })
    ));
    assert!(gm.scaled(f64::INFINITY).is_err());
    let t = gm.truncated(10.0).unwrap();
    assert_eq!(t.len(), 1001);
    assert!((t.duration() - 10.0).abs() < 1e-9);
    assert_eq!(&t.accel[..], &gm.accel[..1001]);
    assert_eq!(gm.truncated(1000.0).unwrap().len(), gm.len());
    for bad in [0.0, -1.0, f64::NAN] {
        assert!(matches!(
            gm.truncated(bad),
            Err(RecordError::InvalidDuration { .. })
        ));
    }
    // Validation in the constructor.
    for (dt, accel, what) in [
        (0.0, vec![1.0], "time step"),
        (f64::NAN, vec![1.0], "time step"),
        (0.01, vec![], "no samples"),
        (0.01, vec![1.0, f64::NAN], "sample 1"),
    ] {
        let e = GroundMotion::new("x", dt, accel, "t").unwrap_err();
        assert!(matches!(e, RecordError::Invalid { .. }), "{e:?}");
        assert!(e.to_string().contains(what), "{e}");
    }
}
