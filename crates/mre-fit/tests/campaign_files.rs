//! The synthetic campaign: determinism, exact row counts and split, noise level, the
//! validity cap, and the CSV readers against real and broken files.
#![allow(clippy::needless_range_loop)]

use std::path::{Path, PathBuf};

use mre_fit::campaign::{
    generate, read_inverse_csv, read_inverse_csv_with_ids, read_params_file, read_tests_csv,
    CampaignSettings, CurrentProfile, DataError, Role,
};
use mre_model::{Isolator, IsolatorParams};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mre-campaign-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap()
}

#[test]
fn same_seed_same_files_other_seed_other_files() {
    let s = CampaignSettings::default();
    let p = IsolatorParams::default();
    let (a, b, c) = (tmp("det-a"), tmp("det-b"), tmp("det-c"));
    generate(&s, &p, 7).unwrap().write(&a).unwrap();
    generate(&s, &p, 7).unwrap().write(&b).unwrap();
    generate(&s, &p, 8).unwrap().write(&c).unwrap();
    for f in ["tests.csv", "inverse.csv", "campaign.json"] {
        assert_eq!(
            read(&a.join(f)),
            read(&b.join(f)),
            "{f} differs for the same seed"
        );
        assert_ne!(
            read(&a.join(f)),
            read(&c.join(f)),
            "{f} equal for another seed"
        );
    }
}

#[test]
fn exact_rows_split_and_columns_parse() {
    let s = CampaignSettings::default();
    let c = generate(&s, &IsolatorParams::default(), 1).unwrap();
    assert_eq!(c.inverse.len(), 73_600);
    assert_eq!(c.train().len(), 66_060);
    assert_eq!(c.validation().len(), 7_540);
    let dir = tmp("rows");
    c.write(&dir).unwrap();
    let inv = read_inverse_csv(&dir.join("inverse.csv")).unwrap();
    assert_eq!(inv, c.inverse, "inverse.csv must read back bit for bit");
    let tests = read_tests_csv(&dir.join("tests.csv")).unwrap();
    assert_eq!(tests, c.tests, "tests.csv must read back bit for bit");
    let text = std::fs::read_to_string(dir.join("inverse.csv")).unwrap();
    assert_eq!(
        text.lines().next().unwrap(),
        "x_m,x_prev_m,v_mps,force_n,current_a,test_id"
    );
    // The test_id column names each row's test; the reader without ids ignores it.
    let (rows, ids) = read_inverse_csv_with_ids(&dir.join("inverse.csv")).unwrap();
    assert_eq!(rows, c.inverse);
    let ids: Vec<usize> = ids.unwrap().iter().map(|i| i.parse().unwrap()).collect();
    assert_eq!(ids, c.inverse_test_ids);
    assert_eq!(text.lines().count(), 73_601);
    let text = std::fs::read_to_string(dir.join("tests.csv")).unwrap();
    assert_eq!(
        text.lines().next().unwrap(),
        "test_id,time_s,displacement_m,velocity_mps,current_a,force_n"
    );
    // Every test has one sample more than its inverse rows, sampled at Ts.
    let rows: usize = c.tests.iter().map(|t| t.len() - 1).sum();
    assert_eq!(rows, 73_600);
    for t in &c.tests {
        for w in t.time_s.windows(2) {
            assert!((w[1] - w[0] - 5e-3).abs() < 1e-12);
        }
    }
    // x_prev is the previous sample of the same test and the rows follow the tests.
    let first_val = c
        .specs
        .iter()
        .position(|s| s.role == Role::Validation)
        .unwrap();
    let v0 = &c.validation()[0];
    assert_eq!(v0.x_m, c.tests[first_val].displacement_m[1]);
    assert_eq!(v0.x_prev_m, c.tests[first_val].displacement_m[0]);
    for r in c.inverse.windows(2) {
        // Consecutive rows of one test chain x_prev to x (or start a new test).
        if r[1].x_prev_m != r[0].x_m {
            assert!(c
                .tests
                .iter()
                .any(|t| t.displacement_m[0] == r[1].x_prev_m && t.displacement_m[1] == r[1].x_m));
        }
    }
}

#[test]
fn validation_is_a_mix_of_test_types() {
    let c = generate(&CampaignSettings::default(), &IsolatorParams::default(), 3).unwrap();
    let val: Vec<_> = c
        .specs
        .iter()
        .filter(|s| s.role == Role::Validation)
        .collect();
    assert_eq!(val.len(), 10);
    let harmonic = val.iter().filter(|s| s.kind == "harmonic").count();
    let constant = val
        .iter()
        .filter(|s| matches!(s.current, CurrentProfile::Constant { .. }))
        .count();
    assert!((2..=8).contains(&harmonic), "{harmonic} harmonic of 10");
    assert!(
        (2..=8).contains(&constant),
        "{constant} constant-current of 10"
    );
    // The current range of validation resembles training's.
    let range = |rows: &[mre_fit::campaign::InverseSample]| {
        let m = rows.iter().map(|r| r.current_a).sum::<f64>() / rows.len() as f64;
        let hi = rows.iter().map(|r| r.current_a).fold(0.0, f64::max);
        (m, hi)
    };
    let (mt, _) = range(c.train());
    let (mv, hv) = range(c.validation());
    assert!(
        (mt - mv).abs() < 1.0,
        "mean current train {mt}, validation {mv}"
    );
    assert!(hv > 4.0, "validation reaches high currents: {hv}");
}

#[test]
fn noise_level_is_as_requested_and_ranges_hold() {
    let s = CampaignSettings::default();
    let p = IsolatorParams::default();
    let c = generate(&s, &p, 11).unwrap();
    let iso = Isolator::new(IsolatorParams::default(), mre_fit::campaign::bench_limits()).unwrap();
    let mut sum_rel2 = 0.0;
    let mut n = 0usize;
    let mut has_fig8 = false;
    for (spec, t) in c.specs.iter().zip(&c.tests) {
        let v = t.velocity_mps.as_ref().unwrap();
        let amp = (0..t.len())
            .map(|k| p.force(t.displacement_m[k], v[k], t.current_a[k]).abs())
            .fold(0.0, f64::max);
        assert!((amp - spec.force_amplitude_n).abs() < 1e-9 * amp);
        for k in 0..t.len() {
            let clean = p.force(t.displacement_m[k], v[k], t.current_a[k]);
            sum_rel2 += ((t.force_n[k] - clean) / amp).powi(2);
            n += 1;
            let i = t.current_a[k];
            assert!((0.0..=6.0).contains(&i));
            // The validity rule: the current never exceeds the safety clamp.
            assert!(i <= iso.safe_current(t.displacement_m[k]) + 1e-9);
        }
        assert!(spec.peak_deflection_m <= 5e-3 + 1e-12);
        assert!(spec.peak_deflection_m >= 0.5e-3 * 0.99 || spec.current.max() > 3.5);
        for q in &spec.sines {
            assert!((0.5..=10.0).contains(&q.frequency_hz));
        }
        if spec.kind == "harmonic"
            && spec.sines[0].frequency_hz == 4.0
            && spec.current == (CurrentProfile::Constant { current_a: 0.0 })
            && (spec.peak_deflection_m - 2e-3).abs() < 1e-9
        {
            has_fig8 = true;
        }
    }
    let measured = (sum_rel2 / n as f64).sqrt();
    assert!(
        (measured - 0.015).abs() < 0.015 * 0.03,
        "measured relative noise {measured}"
    );
    assert!(has_fig8, "the 4 Hz / 0 A / 2 mm test is missing");
    // Noise off gives the model force exactly.
    let s0 = CampaignSettings { noise: 0.0, ..s };
    let c0 = generate(&s0, &p, 11).unwrap();
    let t = &c0.tests[5];
    let v = t.velocity_mps.as_ref().unwrap();
    for k in 0..t.len() {
        assert_eq!(
            t.force_n[k],
            p.force(t.displacement_m[k], v[k], t.current_a[k])
        );
    }
}

#[test]
fn bad_settings_and_params_rejected() {
    let s = CampaignSettings {
        noise: -0.1,
        ..Default::default()
    };
    assert!(generate(&s, &IsolatorParams::default(), 1).is_err());
    let s = CampaignSettings {
        frequency_hz: [0.5, 150.0],
        ..Default::default()
    };
    let e = generate(&s, &IsolatorParams::default(), 1).unwrap_err();
    assert!(e.to_string().contains("Nyquist"), "{e}");
    let p = IsolatorParams {
        k0: f64::NAN,
        ..Default::default()
    };
    assert!(generate(&CampaignSettings::default(), &p, 1).is_err());
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn tests_reader_accepts_other_layouts_and_rejects_broken_files() {
    let d = tmp("reader");
    // Other column order, no velocity column, string ids, comments.
    let p = write(
        &d,
        "a.csv",
        "# bench 2026\nforce_n,test_id,current_a,time_s,displacement_m\n1.0,T1,0,0.0,0.001\n2.0,T1,0,0.01,0.002\n3.0,T2,1.5,0.0,0.0\n",
    );
    let t = read_tests_csv(&p).unwrap();
    assert_eq!(t.len(), 2);
    assert_eq!(t[0].id, "T1");
    assert_eq!(t[0].force_n, vec![1.0, 2.0]);
    assert!(t[0].velocity_mps.is_none());
    assert_eq!(t[1].current_a, vec![1.5]);
    // Empty velocity cells: that test has no velocity, the other keeps its own.
    let p = write(
        &d,
        "b.csv",
        "test_id,time_s,displacement_m,velocity_mps,current_a,force_n\n1,0,0,0.1,0,0\n1,0.005,0,,0,0\n2,0,0,0.2,0,0\n",
    );
    let t = read_tests_csv(&p).unwrap();
    assert!(t[0].velocity_mps.is_none());
    assert_eq!(t[1].velocity_mps, Some(vec![0.2]));

    let h = "test_id,time_s,displacement_m,velocity_mps,current_a,force_n\n";
    let cases: &[(&str, &str, &[&str])] = &[
        ("empty.csv", h, &["no data rows"]),
        (
            "nan.csv",
            &format!("{h}1,0,0,0,0,NaN\n"),
            &["line 2", "force_n", "NaN"],
        ),
        (
            "text.csv",
            &format!("{h}1,0,0,0,0,1\n1,0.005,abc,0,0,1\n"),
            &["line 3", "displacement_m", "abc"],
        ),
        (
            "time.csv",
            &format!("{h}1,0.01,0,0,0,1\n1,0.005,0,0,0,1\n"),
            &["line 3", "does not increase"],
        ),
        (
            "split.csv",
            &format!("{h}1,0,0,0,0,1\n2,0,0,0,0,1\n1,0.005,0,0,0,1\n"),
            &["line 4", "not contiguous"],
        ),
        ("fields.csv", &format!("{h}1,0,0,0,0\n"), &["line 2"]),
        (
            "nocol.csv",
            "test_id,time_s,displacement_m,current_a\n1,0,0,0\n",
            &["missing column `force_n`"],
        ),
    ];
    for (name, text, needles) in cases {
        let p = write(&d, name, text);
        let e = read_tests_csv(&p).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains(name), "{name}: {msg}");
        for n in *needles {
            assert!(msg.contains(n), "{name}: `{msg}` lacks `{n}`");
        }
    }
    let e = read_tests_csv(&d.join("absent.csv")).unwrap_err();
    assert!(matches!(e, DataError::Io { .. }));
    let p = write(&d, "inv.csv", "x_m,x_prev_m,v_mps,force_n\n0,0,0,0\n");
    let e = read_inverse_csv(&p).unwrap_err().to_string();
    assert!(e.contains("current_a"), "{e}");
}

#[test]
fn params_files_json_and_toml() {
    let d = tmp("params");
    let p = write(
        &d,
        "p.json",
        r#"{"k1":1.0,"k0":2.0,"sigma2":3.0,"sigma1":4.0,"sigma0":5.0,"alpha2":6.0,"alpha1":7.0,"alpha0":8.0,"std_error":{"k1":0.1},"report":{"j":0.1}}"#,
    );
    let q = read_params_file(&p).unwrap();
    assert_eq!(q.to_array(), [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]);
    let p = write(
        &d,
        "c.toml",
        "[run]\nx = 1\n[isolator]\nk0 = 5.0e4\nalpha0 = 2.0e9\n",
    );
    let q = read_params_file(&p).unwrap();
    assert_eq!(q.k0, 5.0e4);
    assert_eq!(q.alpha0, 2.0e9);
    assert_eq!(q.k1, IsolatorParams::<f64>::default().k1);
    let p = write(&d, "bad.json", r#"{"k1":1.0,"kk0":2.0}"#);
    let e = read_params_file(&p).unwrap_err().to_string();
    assert!(e.contains("kk0") && e.contains("bad.json"), "{e}");
}

#[test]
fn wide_preset_covers_the_loop_and_keeps_the_clamp() {
    let s = CampaignSettings::preset("wide").unwrap();
    let p = IsolatorParams::default();
    let c = generate(&s, &p, 1).unwrap();
    let sm = c.summary();
    // The sizes the README and campaign.json state.
    assert_eq!(sm.tests, [120, 96, 12, 12]);
    assert_eq!(sm.rows, [72_000, 57_600, 7_200, 7_200]);
    assert_eq!(c.inverse_test_ids.len(), 72_000);
    // Strokes well beyond the 5 mm envelope (and said so), velocities to the loop's peaks.
    assert!(sm.max_abs_deflection_m > 12e-3 && sm.max_abs_deflection_m <= 15e-3 + 1e-12);
    assert!(sm.beyond_envelope_fraction > 0.05);
    assert!(c.notes().iter().any(|n| n.contains("extrapolation")));
    assert!(sm.max_abs_velocity_mps > 0.3 && sm.max_abs_velocity_mps <= 0.35 + 1e-12);
    assert_eq!(sm.current_a, [0.0, 6.0]);
    let iso = Isolator::new(IsolatorParams::default(), mre_fit::campaign::bench_limits()).unwrap();
    let (mut steps, mut sweeps, mut broadband, mut clamped) = (0, 0, 0, 0usize);
    for (spec, t) in c.specs.iter().zip(&c.tests) {
        steps += usize::from(matches!(spec.current, CurrentProfile::Steps { .. }));
        sweeps += usize::from(matches!(spec.current, CurrentProfile::Sweep { .. }));
        broadband += usize::from(spec.kind == "broadband");
        if let CurrentProfile::Steps { start_s, .. } = &spec.current {
            for w in start_s.windows(2) {
                assert!((0.1..=1.0 + 1e-12).contains(&(w[1] - w[0])), "{w:?}");
            }
        }
        for k in 0..t.len() {
            let (x, i) = (t.displacement_m[k], t.current_a[k]);
            assert!((0.0..=6.0).contains(&i));
            assert!(
                i <= iso.safe_current(x) + 1e-9,
                "test {} sample {k}",
                spec.id
            );
            if i < spec.current.at(t.time_s[k]) - 1e-12 {
                assert!(spec.current.clamped_per_sample());
                clamped += 1;
            }
        }
    }
    assert!(
        steps >= 30 && sweeps >= 15 && broadband >= 45,
        "{steps} {sweeps} {broadband}"
    );
    assert!(clamped > 0, "the per-sample clamp never acted");
    // Every held-out set sees stepped currents and broadband deflections.
    for role in [Role::Validation, Role::Test] {
        let held: Vec<_> = c.specs.iter().filter(|s| s.role == role).collect();
        assert!(held.iter().any(|s| s.kind == "broadband"));
        assert!(held
            .iter()
            .any(|s| matches!(s.current, CurrentProfile::Steps { .. })));
    }
    // The rows: training, then validation, then test, each a set of whole tests.
    let role_of = |id: usize| c.specs[id].role;
    let n = [57_600, 7_200, 7_200];
    for (k, &id) in c.inverse_test_ids.iter().enumerate() {
        let want = if k < n[0] {
            Role::Train
        } else if k < n[0] + n[1] {
            Role::Validation
        } else {
            Role::Test
        };
        assert_eq!(role_of(id), want, "row {k}");
    }
}

#[test]
fn article_preset_is_the_default_and_has_no_test_set() {
    let a = CampaignSettings::preset("article").unwrap();
    assert_eq!(a, CampaignSettings::default());
    let c = generate(&a, &IsolatorParams::default(), 1).unwrap();
    assert_eq!(c.summary().tests, [94, 84, 10, 0]);
    assert!(c.test().is_empty());
    assert!(CampaignSettings::preset("nope").is_none());
}
