//! `mre-sim train` and `gen-weights` end to end, on small data made from the isolator model
//! (moved from the mre-fit library tests with the pipelines: they drive the CLI).

use clap::Parser;
use mre_control::nn::{NnInverse, NnWeights};
use mre_fit::train::InverseData;
use mre_model::Isolator;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const TS: f64 = 5e-3;

/// Harmonic tests at constant currents, sampled at Ts, forces from the isolator model with
/// 1 % noise: rows (x, x_prev, v, F) → I, `tests` tests of `per_test` rows each.
fn isolator_rows(tests: usize, per_test: usize, seed: u64) -> InverseData {
    let iso = Isolator::<f64>::default();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut d = InverseData::default();
    for _ in 0..tests {
        let amp: f64 = rng.random_range(1e-3..4e-3);
        let f_hz: f64 = rng.random_range(1.0..6.0);
        let w = std::f64::consts::TAU * f_hz;
        let current = rng.random_range(0.0..6.0f64).min(iso.safe_current(amp));
        for k in 1..=per_test {
            let t = k as f64 * TS;
            let (x, xp, v) = (
                amp * (w * t).sin(),
                amp * (w * (t - TS)).sin(),
                amp * w * (w * t).cos(),
            );
            let noise: f64 = rng.random_range(-1.0..1.0);
            let f = iso.force(x, v, current) * (1.0 + 0.01 * noise);
            d.push([x, xp, v, f], current);
        }
    }
    d
}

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
