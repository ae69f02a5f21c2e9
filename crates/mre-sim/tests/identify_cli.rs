//! The `campaign` and `identify` subcommands end to end: files written, parameters
//! recovered, the same bytes for the same seeds, broken files named with line and column.

use std::path::PathBuf;

use clap::Parser;
use mre_fit::identify::IdentifiedParams;
use mre_sim::cli::{dispatch, Cli};

fn run(args: &[&str]) -> anyhow::Result<()> {
    let mut v = vec!["mre-sim"];
    v.extend_from_slice(args);
    dispatch(Cli::try_parse_from(v)?)
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mre-idcli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn campaign_then_identify_recovers_the_given_parameters() {
    let d = tmp("e2e");
    let truth = d.join("truth.toml");
    std::fs::write(
        &truth,
        "[isolator]\nk1 = 7.5e3\nk0 = 40.0e3\nsigma2 = -0.5\nsigma1 = 12.0\nsigma0 = 120.0\n\
         alpha2 = -0.10e9\nalpha1 = -0.11e9\nalpha0 = 2.1e9\n",
    )
    .unwrap();
    let dir = d.join("c");
    let (dir_s, truth_s) = (dir.to_str().unwrap(), truth.to_str().unwrap());
    run(&[
        "campaign", "--out", dir_s, "--seed", "5", "--params", truth_s, "--noise", "0",
    ])
    .unwrap();
    let data = dir.join("tests.csv");
    let out = d.join("params.json");
    let (data_s, out_s) = (data.to_str().unwrap(), out.to_str().unwrap());
    run(&[
        "identify",
        "--data",
        data_s,
        "--out",
        out_s,
        "--seed",
        "3",
        "--generations",
        "100",
    ])
    .unwrap();
    let text = std::fs::read_to_string(&out).unwrap();
    let id: IdentifiedParams = serde_json::from_str(&text).unwrap();
    let want = mre_fit::campaign::read_params_file(&truth)
        .unwrap()
        .to_array();
    let got = id.isolator_params().to_array();
    for k in 0..8 {
        assert!(
            ((got[k] - want[k]) / want[k]).abs() < 1e-6,
            "{k}: {} vs {}",
            got[k],
            want[k]
        );
    }
    // Same seed, same bytes.
    let out2 = d.join("params2.json");
    run(&[
        "identify",
        "--data",
        data_s,
        "--out",
        out2.to_str().unwrap(),
        "--seed",
        "3",
        "--generations",
        "100",
    ])
    .unwrap();
    assert_eq!(text, std::fs::read_to_string(&out2).unwrap());
    // The default method is linear least squares; `--method hga` runs the article's GA + LM,
    // which lands on the same parameters; params.json says which ran.
    assert_eq!(id.report.method.name(), "linear");
    let out3 = d.join("params-hga.json");
    run(&[
        "identify",
        "--data",
        data_s,
        "--out",
        out3.to_str().unwrap(),
        "--method",
        "hga",
        "--generations",
        "100",
    ])
    .unwrap();
    let hga: IdentifiedParams =
        serde_json::from_str(&std::fs::read_to_string(&out3).unwrap()).unwrap();
    assert_eq!(hga.report.method.name(), "hga");
    let h = hga.isolator_params().to_array();
    for k in 0..8 {
        assert!(
            ((h[k] - got[k]) / got[k]).abs() < 1e-6,
            "{k}: {} vs {}",
            h[k],
            got[k]
        );
    }
    let e = run(&[
        "identify", "--data", data_s, "--out", out_s, "--method", "simplex",
    ])
    .unwrap_err();
    assert!(format!("{e:#}").contains("simplex"), "{e:#}");
    // The run configuration takes the identified file as its isolator parameters.
    let mut cfg = mre_sim::config::Config::default();
    cfg.load_params_json(&out).unwrap();
    assert_eq!(cfg.isolator, id.isolator_params());
    // The identified file feeds the next campaign as its parameters.
    run(&[
        "campaign",
        "--out",
        d.join("c2").to_str().unwrap(),
        "--params",
        out_s,
    ])
    .unwrap();
}

#[test]
fn broken_files_are_named_with_line_and_column() {
    let d = tmp("bad");
    let bad = d.join("bad.csv");
    std::fs::write(
        &bad,
        "test_id,time_s,displacement_m,current_a,force_n\nA,0.0,0.001,1.0,10\nA,0.005,0.001,one,10\n",
    )
    .unwrap();
    let e = run(&[
        "identify",
        "--data",
        bad.to_str().unwrap(),
        "--out",
        d.join("p.json").to_str().unwrap(),
    ])
    .unwrap_err();
    let msg = format!("{e:#}");
    assert!(
        msg.contains("bad.csv") && msg.contains("line 3") && msg.contains("current_a"),
        "{msg}"
    );
    let bounds = d.join("b.toml");
    std::fs::write(&bounds, "sigma9 = [0.0, 1.0]\n").unwrap();
    let good = d.join("good.csv");
    std::fs::write(
        &good,
        "test_id,time_s,displacement_m,current_a,force_n\nA,0.0,0.001,1.0,10\n",
    )
    .unwrap();
    let e = run(&[
        "identify",
        "--data",
        good.to_str().unwrap(),
        "--out",
        d.join("p.json").to_str().unwrap(),
        "--bounds",
        bounds.to_str().unwrap(),
    ])
    .unwrap_err();
    let msg = format!("{e:#}");
    assert!(msg.contains("b.toml") && msg.contains("sigma9"), "{msg}");
}
