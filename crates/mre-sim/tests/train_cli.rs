//! `mre-sim train` and `gen-weights` end to end, on small data made from the isolator model
//! (moved from the mre-fit library tests with the pipelines: they drive the CLI).

use clap::Parser;
use mre_control::nn::{NnInverse, NnWeights};
use mre_model::Isolator;

/// The training tests' helpers of `mre-fit` (`isolator_rows`).
#[path = "../../mre-fit/tests/support/mod.rs"]
mod support;

use support::{isolator_rows, TS};

#[test]
fn train_subcommand_writes_a_loadable_file() {
    let dir = std::env::temp_dir().join(format!("mre-train-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("inverse.csv");
    let data = isolator_rows(8, 75, 4);
    data.write_csv(std::fs::File::create(&csv).unwrap())
        .unwrap();
    let out = dir.join("w.json");
    let args = mre_sim::cli::train::TrainArgs {
        data: csv.clone(),
        out: out.clone(),
        seed: 2,
        max_epochs: 3,
        max_fail: 6,
        time_limit_s: None,
        train_rows: Some(500),
        threads: 2,
        sample_period_s: TS,
        quiet: true,
        log_epochs: false,
        seeds: None,
        report: None,
        validation_share: 0.1,
        test_share: 0.1,
    };
    mre_sim::cli::train::run(&args).unwrap();
    let w = NnWeights::load(&out).unwrap();
    assert_eq!(w.training.seed, 2);
    assert_eq!(w.training.data.file, "inverse.csv");
    assert_eq!(
        w.training.data.bytes,
        std::fs::metadata(&csv).unwrap().len()
    );
    assert_eq!(
        (w.training.train_samples, w.training.val_samples),
        (500, 100)
    );
    assert!(NnInverse::<f32>::load(&out, Isolator::default()).is_ok());
    // gen-weights writes constants from it.
    let rs = dir.join("dw.rs");
    mre_sim::cli::gen_weights::run(&mre_sim::cli::gen_weights::GenWeightsArgs {
        weights: out.clone(),
        out: rs.clone(),
    })
    .unwrap();
    let src = std::fs::read_to_string(&rs).unwrap();
    assert!(src.contains("pub const PARAMS: MlpParams<4, 50>"));
    let e = mre_sim::cli::train::run(&mre_sim::cli::train::TrainArgs {
        data: dir.join("missing.csv"),
        ..args
    })
    .unwrap_err();
    assert!(format!("{e:#}").contains("missing.csv"), "{e:#}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn train_subcommand_default_split_is_the_library_default() {
    // 600 rows, fewer than the article's 66,060 training rows: without --train-rows the CLI
    // takes `TrainSplit::default()` (90 % here), the split `mre.train_inverse` uses too.
    let dir = std::env::temp_dir().join(format!("mre-train-split-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("inverse.csv");
    let data = isolator_rows(8, 75, 5);
    data.write_csv(std::fs::File::create(&csv).unwrap())
        .unwrap();
    let out = dir.join("w.json");
    let cli = mre_sim::cli::Cli::try_parse_from([
        "mre-sim",
        "train",
        "--data",
        csv.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--max-epochs",
        "2",
        "--quiet",
    ])
    .unwrap();
    mre_sim::cli::dispatch(cli).unwrap();
    let w = NnWeights::load(&out).unwrap();
    let want = mre_fit::train::TrainSplit::default().train_rows(600);
    assert_eq!(want, 540);
    assert_eq!(
        (w.training.train_samples, w.training.val_samples),
        (want, 600 - want)
    );
    // Every other default is the library's too.
    let lm = mre_fit::train::LmSettings::default();
    assert_eq!(w.training.seed, lm.seed);
    std::fs::remove_dir_all(&dir).ok();
}

fn run_cli(args: &[&str]) -> anyhow::Result<()> {
    let mut v = vec!["mre-sim"];
    v.extend_from_slice(args);
    mre_sim::cli::dispatch(mre_sim::cli::Cli::try_parse_from(v)?)
}

#[test]
fn train_seeds_report_is_reproducible_and_stores_the_early_stop_choice() {
    let dir = std::env::temp_dir().join(format!("mre-train-seeds-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = |name: &str| dir.join(name).to_str().unwrap().to_string();
    // A tiny wide campaign: 21 tests (15 training, 3 validation, 3 test) of 40 rows.
    std::fs::write(
        dir.join("tiny.toml"),
        "tests = 21\ntrain_rows = 600\nvalidation_rows = 120\ntest_rows = 120\n",
    )
    .unwrap();
    run_cli(&[
        "campaign",
        "--preset",
        "wide",
        "--settings",
        &p("tiny.toml"),
        "--out",
        &p("c"),
        "--seed",
        "2",
    ])
    .unwrap();
    let csv = format!("{}/inverse.csv", p("c"));
    for (out, rep) in [("a.json", "ra"), ("b.json", "rb")] {
        run_cli(&[
            "train",
            "--data",
            &csv,
            "--out",
            &p(out),
            "--seeds",
            "1..3",
            "--max-epochs",
            "3",
            "--validation-share",
            "0.15",
            "--test-share",
            "0.15",
            "--report",
            &p(rep),
            "--quiet",
        ])
        .unwrap();
    }
    let read = |f: &str| std::fs::read(dir.join(f)).unwrap();
    assert_eq!(read("ra/seeds.csv"), read("rb/seeds.csv"));
    assert_eq!(read("ra/seeds.md"), read("rb/seeds.md"));
    assert_eq!(read("a.json"), read("b.json"));
    let w = NnWeights::load(dir.join("a.json")).unwrap();
    let sel = w.training.selection.unwrap();
    assert_eq!(sel.seeds.len(), 3);
    let best = sel
        .seeds
        .iter()
        .min_by(|x, y| x.val_mse_a2.total_cmp(&y.val_mse_a2))
        .unwrap();
    assert_eq!((sel.chosen_seed, w.training.seed), (best.seed, best.seed));
    let text = String::from_utf8(read("ra/seeds.csv")).unwrap();
    assert_eq!(text.lines().count(), 4);
    assert!(text.starts_with("seed,epochs,best_epoch,stop_reason,val_mse_a2"));
    // The chosen row is flagged.
    let flagged: Vec<&str> = text.lines().skip(1).filter(|l| l.ends_with(",1")).collect();
    assert_eq!(flagged.len(), 1);
    assert!(flagged[0].starts_with(&format!("{},", best.seed)));
    // Without test ids the whole-test split is refused, naming the column.
    let plain = isolator_rows(8, 75, 5);
    plain
        .write_csv(std::fs::File::create(dir.join("plain.csv")).unwrap())
        .unwrap();
    let e = run_cli(&[
        "train",
        "--data",
        &p("plain.csv"),
        "--out",
        &p("x.json"),
        "--seeds",
        "1,2",
        "--quiet",
    ])
    .unwrap_err();
    assert!(format!("{e:#}").contains("test_id"), "{e:#}");
    // A bad seed list is refused before training.
    let e = run_cli(&[
        "train",
        "--data",
        &csv,
        "--out",
        &p("x.json"),
        "--seeds",
        "3..1",
    ])
    .unwrap_err();
    assert!(format!("{e:#}").contains("seeds"), "{e:#}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn shipped_network_and_its_table_match_data_readme() {
    use sha2::{Digest, Sha256};
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data");
    let readme = std::fs::read_to_string(data.join("README.md")).unwrap();
    for file in [
        "nn_inverse.json",
        "nn_training/seeds.csv",
        "nn_training/seeds.md",
        "nn_inverse_wide.json",
        "nn_training_wide/seeds.csv",
        "nn_training_wide/seeds.md",
    ] {
        let line = readme
            .lines()
            .find(|l| l.trim_end().ends_with(&format!("  {file}")))
            .unwrap_or_else(|| panic!("no hash line for {file} in data/README.md"));
        let want = line.split_whitespace().next().unwrap();
        let got = format!(
            "{:x}",
            Sha256::digest(std::fs::read(data.join(file)).unwrap())
        );
        assert_eq!(got, want, "{file}: sha256 differs from data/README.md");
    }
    // Both networks record their test set and the seeds they were chosen from.
    for file in ["nn_inverse.json", "nn_inverse_wide.json"] {
        let w = NnWeights::load(data.join(file)).unwrap();
        let sel = w.training.selection.expect("selection metadata");
        assert_eq!(sel.seeds.len(), 10, "{file}");
        assert_eq!(sel.chosen_seed, w.training.seed, "{file}");
        assert!(w.training.test.is_some(), "{file}");
    }
}
