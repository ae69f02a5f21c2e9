//! The whole-test three-way split and the per-seed report (issue 12): disjoint sets of the
//! stated sizes, a clear error without test ids, a reproducible report, and a choice made on
//! early-stopping figures only.

use mre_control::nn::weights::{DataInfo, ForceErrorMeta, SeedFigures};
use mre_control::nn::NnWeights;
use mre_fit::campaign::{generate, CampaignSettings, Role};
use mre_fit::train::inverse::{
    choose_seed, parse_seeds, seeds_csv, seeds_md, train_seeds, InverseTrainOptions,
};
use mre_fit::train::{InverseData, LmSettings, TestSplit, TrainError};
use mre_model::IsolatorParams;

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("mre-seeds-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn whole_test_split_of_the_wide_campaign_is_its_manifest() {
    let c = generate(&CampaignSettings::wide(), &IsolatorParams::default(), 1).unwrap();
    let dir = tmp("wide");
    c.write(&dir).unwrap();
    let data = InverseData::read_csv(&dir.join("inverse.csv")).unwrap();
    assert_eq!(data.test_ids.len(), 72_000);
    let split = data.split_by_tests(TestSplit::default()).unwrap();
    assert_eq!(
        [split.train.len(), split.validation.len(), split.test.len()],
        [57_600, 7_200, 7_200]
    );
    assert_eq!(split.ids.each_ref().map(Vec::len), [96, 12, 12]);
    // No test id in two sets, every row's id in its own set.
    let mut all: Vec<&String> = split.ids.iter().flatten().collect();
    all.sort();
    all.dedup();
    assert_eq!(all.len(), 120, "an id appears in two sets");
    for (set, ids) in [&split.train, &split.validation, &split.test]
        .into_iter()
        .zip(&split.ids)
    {
        assert!(set.test_ids.iter().all(|id| ids.contains(id)));
    }
    // The same roles as campaign.json.
    for (ids, role) in split
        .ids
        .iter()
        .zip([Role::Train, Role::Validation, Role::Test])
    {
        for id in ids {
            assert_eq!(
                c.specs[id.parse::<usize>().unwrap()].role,
                role,
                "test {id}"
            );
        }
    }
}

#[test]
fn split_by_tests_needs_ids_and_enough_tests() {
    let mut d = InverseData::default();
    for k in 0..50 {
        d.push([k as f64, 0.0, 0.0, 1.0], 0.5);
    }
    let e = d.split_by_tests(TestSplit::default()).unwrap_err();
    assert!(matches!(e, TrainError::NoTestIds));
    assert!(e.to_string().contains("test_id"), "{e}");
    let mut d = InverseData::default();
    for k in 0..50 {
        d.push_with_id(
            [k as f64, 0.0, 0.0, 1.0],
            0.5,
            if k < 25 { "a" } else { "b" },
        );
    }
    let e = d.split_by_tests(TestSplit::default()).unwrap_err();
    assert!(matches!(e, TrainError::TooFewTests { tests: 2, .. }), "{e}");
    let bad = TestSplit {
        validation: 0.6,
        test: 0.5,
    };
    assert!(matches!(
        d.split_by_tests(bad),
        Err(TrainError::Setting { .. })
    ));
    // Text ids keep their order of first appearance.
    let mut d = InverseData::default();
    for (k, id) in ["z", "y", "x", "w", "v"].iter().enumerate() {
        for j in 0..4 {
            d.push_with_id([k as f64, j as f64, 0.0, 1.0], k as f64, id);
        }
    }
    let s = d
        .split_by_tests(TestSplit {
            validation: 0.2,
            test: 0.2,
        })
        .unwrap();
    assert_eq!(s.ids[1].len() + s.ids[2].len(), 2);
    assert_eq!(s.train.len() + s.validation.len() + s.test.len(), 20);
}

fn figures(seed: u64, val: f64, test: f64) -> SeedFigures {
    SeedFigures {
        seed,
        val_mse_a2: val,
        test_mse_a2: test,
        test_force_error: ForceErrorMeta {
            nn_rms_n: test,
            ..ForceErrorMeta::default()
        },
        ..SeedFigures::default()
    }
}

#[test]
fn the_choice_reads_early_stopping_figures_only() {
    // Seed 2 is best on the test set, seed 3 on validation: seed 3 is chosen.
    let f = [
        figures(1, 0.9, 0.5),
        figures(2, 0.8, 0.1),
        figures(3, 0.7, 0.9),
    ];
    assert_eq!(choose_seed(&f), Some(2));
    // Changing only test figures never changes the choice.
    let mut g = f.clone();
    for (k, x) in g.iter_mut().enumerate() {
        x.test_mse_a2 = k as f64;
        x.test_force_error.nn_rms_n = 100.0 - k as f64;
    }
    assert_eq!(choose_seed(&g), Some(2));
    // Ties go to the earlier seed; NaN never wins; nothing finite, no choice.
    assert_eq!(
        choose_seed(&[figures(4, 0.5, 0.0), figures(5, 0.5, 0.0)]),
        Some(0)
    );
    assert_eq!(
        choose_seed(&[figures(4, f64::NAN, 0.0), figures(5, 0.5, 0.0)]),
        Some(1)
    );
    assert_eq!(choose_seed(&[figures(4, f64::NAN, 0.0)]), None);
}

#[test]
fn seed_lists_parse_and_bad_ones_are_refused() {
    assert_eq!(parse_seeds("1..10").unwrap(), (1..=10).collect::<Vec<_>>());
    assert_eq!(parse_seeds("3,5,7").unwrap(), vec![3, 5, 7]);
    assert_eq!(parse_seeds("4").unwrap(), vec![4]);
    assert_eq!(parse_seeds("2..=3").unwrap(), vec![2, 3]);
    for bad in ["", "a", "5..2", "1,1", "1..5000", "-1", "1,,2"] {
        let e = parse_seeds(bad).unwrap_err();
        assert!(e.contains("seeds"), "{bad}: {e}");
    }
}

/// A tiny wide campaign: 21 tests of 60 rows (15 training, 3 validation, 3 test).
fn tiny() -> InverseData {
    let s = CampaignSettings {
        tests: 21,
        train_rows: 900,
        validation_rows: 180,
        test_rows: 180,
        ..CampaignSettings::wide()
    };
    let c = generate(&s, &IsolatorParams::default(), 3).unwrap();
    let dir = tmp("tiny");
    c.write(&dir).unwrap();
    InverseData::read_csv(&dir.join("inverse.csv")).unwrap()
}

#[test]
fn the_report_is_reproducible_and_records_every_seed() {
    let data = tiny();
    let opts = InverseTrainOptions {
        lm: LmSettings {
            max_epochs: 4,
            threads: 1,
            ..LmSettings::default()
        },
        ..InverseTrainOptions::default()
    };
    let shares = TestSplit {
        validation: 0.15,
        test: 0.15,
    };
    let seeds = [1, 2, 3];
    let run = |threads: usize| {
        let o = InverseTrainOptions {
            lm: LmSettings {
                threads,
                ..opts.lm.clone()
            },
            ..opts.clone()
        };
        train_seeds::<8>(&data, DataInfo::default(), &o, shares, &seeds, |_, _| {}).unwrap()
    };
    let a = run(1);
    let b = run(2);
    assert_eq!(seeds_csv(&a), seeds_csv(&b), "seeds.csv depends on the run");
    assert_eq!(seeds_md(&a), seeds_md(&b));
    assert_eq!(a.weights, b.weights);
    assert_eq!(a.rows, [900, 180, 180]);
    assert_eq!(seeds_csv(&a).lines().count(), 4);
    // The stored seed is the lowest early-stopping error, recorded with every seed.
    let sel = a.weights.training.selection.as_ref().unwrap();
    assert_eq!(sel.seeds.len(), 3);
    let best = sel
        .seeds
        .iter()
        .min_by(|x, y| x.val_mse_a2.total_cmp(&y.val_mse_a2))
        .unwrap();
    assert_eq!(sel.chosen_seed, best.seed);
    assert_eq!(a.weights.training.seed, best.seed);
    let t = a.weights.training.test.as_ref().unwrap();
    assert_eq!(t.samples, 180);
    assert_eq!(t.test_tests.len(), 3);
    // The new metadata round-trips, and a file without it (older format) still loads.
    let text = a.weights.to_json_string();
    // (serde_json may read a float back one ulp off: compare what matters.)
    let back = NnWeights::from_json_str(&text).unwrap();
    let bs = back.training.selection.as_ref().unwrap();
    assert_eq!(bs.chosen_seed, sel.chosen_seed);
    assert_eq!(bs.seeds.len(), 3);
    assert_eq!(
        back.training.test.as_ref().unwrap().test_tests,
        t.test_tests
    );
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let tr = v["training"].as_object_mut().unwrap();
    tr.remove("test");
    tr.remove("selection");
    let old = NnWeights::from_json_str(&v.to_string()).unwrap();
    assert!(old.training.selection.is_none() && old.training.test.is_none());
}
