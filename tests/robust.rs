//! Issue 13: imperfections off are today's runs bit for bit; every fault keeps the current
//! finite and clamped and appears in the summary; the Monte Carlo is reproducible and
//! independent of the thread count; bad imperfection settings are errors naming the key.

use mre_control::registry;
use mre_model::IsolatedPlant;
use mre_sim::config::Config;
use mre_sim::imperfect::Imperfect;
use mre_sim::report::write_timeseries;
use mre_sim::robust::{csv_text, run_robust, RobustSpec};
use mre_sim::scenario::Scenario;
use mre_sim::sim::{run_isolated, run_isolated_with};
use mre_tests::{run_cli, tmp};

const CONTROLLERS: [&str; 5] = [
    "mpc-nn",
    "mpc-analytic",
    "lqr-inverse",
    "sliding-mode",
    "clipped-optimal",
];

fn short(seconds: f64) -> Config {
    let mut c = Config::default();
    c.record.duration = Some(seconds);
    c
}

fn timeseries_text(out: &mre_sim::sim::RunOutput, name: &str) -> String {
    let p = tmp(&format!("ts-{name}"));
    std::fs::create_dir_all(&p).unwrap();
    let f = p.join("timeseries.csv");
    write_timeseries(&f, out).unwrap();
    std::fs::read_to_string(f).unwrap()
}

fn summary_text(mut s: mre_sim::report::Summary) -> String {
    s.wall_time_s = 0.0;
    serde_json::to_string_pretty(&s).unwrap()
}

#[test]
fn explicit_zero_imperfections_give_byte_identical_runs() {
    let cfg = short(6.0);
    let explicit = Config::from_toml(
        "[sensors]\nnoise_x_m = 0.0\nnoise_v_mps = 0.0\nnoise_ag_mps2 = 0.0\ndelay_periods = 0\n\
         quant_bits = 0\nbias_x_m = 0.0\nseed = 99\n[coil]\ntau_s = 0.0\nslew_a_per_s = 0.0\n\
         [record]\nduration = 6.0\n",
    )
    .unwrap();
    let sc = Scenario::new(cfg.clone()).unwrap();
    let sc0 = Scenario::new(explicit.clone()).unwrap();
    let b = cfg.building::<3>().unwrap();
    let iso = cfg.isolator().unwrap();
    let btu = cfg.btu(b.total_mass()).unwrap();
    let plant = IsolatedPlant {
        building: b,
        isolator: iso,
        btu,
    };
    for name in CONTROLLERS.iter().chain(&["passive", "on-off"]) {
        let (s_default, out_default) = sc.run(name).unwrap();
        let (s_zero, out_zero) = sc0.run(name).unwrap();
        assert_eq!(
            summary_text(s_default.clone()),
            summary_text(s_zero),
            "{name}"
        );
        let ts = timeseries_text(&out_default, name);
        assert_eq!(
            ts,
            timeseries_text(&out_zero, &format!("{name}-0")),
            "{name}"
        );
        // Forced through the imperfect loop with every setting zero: still the same bytes.
        let mut ctl =
            registry::build::<3, 6>(name, &cfg.controllers, iso, btu, b, cfg.sim.ts).unwrap();
        let mut imp = Imperfect::<3>::new(&explicit, iso.limits().i_max);
        let forced = run_isolated_with(
            &plant,
            &mut ctl,
            sc.record(),
            sc.duration(),
            &cfg.sim,
            Some(&mut imp),
        )
        .unwrap();
        assert_eq!(ts, timeseries_text(&forced, &format!("{name}-f")), "{name}");
        assert_eq!(forced.counters, out_default.counters, "{name}");
        let mut ctl =
            registry::build::<3, 6>(name, &cfg.controllers, iso, btu, b, cfg.sim.ts).unwrap();
        let plain = run_isolated(&plant, &mut ctl, sc.record(), sc.duration(), &cfg.sim).unwrap();
        assert_eq!(plain.trace, forced.trace, "{name}");
    }
}

#[test]
fn noise_delay_and_lag_change_the_run() {
    let base = Scenario::new(short(6.0)).unwrap();
    let (nominal, _) = base.run("mpc-nn").unwrap();
    for (key, value) in [
        ("sensors.noise_v_mps", toml_f(1e-3)),
        ("sensors.delay_periods", toml::Value::Integer(2)),
        ("coil.tau_s", toml_f(0.02)),
        ("plant.structure.masses", toml_v(&[45.0, 45.0, 45.0])),
        ("plant.isolator.k0", toml_f(0.8 * 46.82e3)),
    ] {
        let mut c = short(6.0);
        c.set(key, value).unwrap();
        let (s, _) = Scenario::new(c).unwrap().run("mpc-nn").unwrap();
        assert_ne!(s.rms_abs_accel_mps2, nominal.rms_abs_accel_mps2, "{key}");
    }
    // Seeded: the same noise twice, another seed another run.
    let noisy = |seed: i64| {
        let mut c = short(6.0);
        c.set("sensors.noise_x_m", 1e-4).unwrap();
        c.set("sensors.seed", seed).unwrap();
        Scenario::new(c)
            .unwrap()
            .run("mpc-analytic")
            .unwrap()
            .1
            .trace
    };
    assert_eq!(noisy(3), noisy(3));
    assert_ne!(noisy(3), noisy(4));
}

fn toml_f(v: f64) -> toml::Value {
    toml::Value::Float(v)
}

fn toml_v(v: &[f64]) -> toml::Value {
    toml::Value::Array(v.iter().map(|x| toml::Value::Float(*x)).collect())
}

#[test]
fn the_plant_differs_from_the_model_the_controller_keeps() {
    // A plant with +50 % payload under a nominal-model controller is not the same run as a
    // nominal 45 kg-per-floor structure (whose controller knows the payload).
    // `controller` with the payload on the plant only, and with it known to both.
    let both = |controller: &str| {
        let mut over = short(6.0);
        over.set("plant.structure.masses", toml_v(&[45.0, 45.0, 45.0]))
            .unwrap();
        let mut known = short(6.0);
        known
            .set("structure.masses", toml_v(&[45.0, 45.0, 45.0]))
            .unwrap();
        let a = Scenario::new(over).unwrap().run(controller).unwrap().1;
        let b = Scenario::new(known).unwrap().run(controller).unwrap().1;
        (a, b)
    };
    let (a, b) = both("lqr-inverse");
    assert_ne!(a.trace.current, b.trace.current);
    // The passive device does not depend on the model: same run either way.
    let (a, b) = both("passive");
    assert_eq!(a.trace, b.trace);
}

#[test]
fn every_fault_keeps_a_finite_clamped_current_and_is_reported() {
    let faults = [
        ("kind = \"coil-open\"\nt_s = 3.0", "coil-open"),
        ("kind = \"current-stuck\"\nt_s = 3.0", "current-stuck"),
        (
            "kind = \"i-max-derated\"\nt_s = 3.0\ni_max_a = 2.0",
            "i-max-derated",
        ),
        (
            "kind = \"sensor-lost\"\nt_s = 3.0\nduration_s = 1.0\nchannel = \"v\"",
            "sensor-lost",
        ),
        (
            "kind = \"sensor-lost\"\nt_s = 3.0\nchannel = \"x\"\nfloor = 1",
            "sensor-lost",
        ),
        (
            "kind = \"sensor-lost\"\nt_s = 3.0\nchannel = \"ag\"",
            "sensor-lost",
        ),
        (
            "kind = \"sensor-stuck\"\nt_s = 3.0\nduration_s = 2.0\nchannel = \"x\"",
            "sensor-stuck",
        ),
    ];
    for (fault, kind) in faults {
        let text = format!("[record]\nduration = 8.0\n[[faults]]\n{fault}\n");
        let sc = Scenario::new(Config::from_toml(&text).unwrap()).unwrap();
        let i_max = sc.config().limits.i_max;
        for name in CONTROLLERS {
            let (s, out) = sc.run(name).unwrap();
            let tr = &out.trace;
            // A current stuck high can drive the model past its stiffness limit (the safety
            // clamp no longer acts): divergence is then an outcome, not an error. An open coil
            // is the passive-off device and must not diverge.
            if kind == "coil-open" {
                assert!(out.diverged_at_s.is_none(), "{name} {fault}");
            }
            for (k, i) in tr.current.iter().enumerate() {
                let i = i.unwrap();
                assert!(
                    i.is_finite() && (0.0..=i_max).contains(&i),
                    "{name} {fault}: {i}"
                );
                if tr.t[k] >= 3.0 {
                    match kind {
                        "coil-open" => assert_eq!(i, 0.0, "{name}"),
                        "i-max-derated" => assert!(i <= 2.0, "{name}: {i}"),
                        _ => {}
                    }
                }
            }
            if kind == "current-stuck" {
                let after: Vec<f64> = (0..tr.len())
                    .filter(|&k| tr.t[k] >= 3.0)
                    .map(|k| tr.current[k].unwrap())
                    .collect();
                assert!(after.windows(2).all(|w| w[0] == w[1]), "{name}");
            }
            if kind == "sensor-lost" {
                assert!(out.counters.input_not_finite_steps > 0, "{name} {fault}");
            }
            let reports = s.faults.as_ref().expect("faults section");
            assert_eq!(reports.len(), 1);
            assert_eq!(reports[0].kind, kind);
            assert_eq!(reports[0].t_s, 3.0);
            assert!(reports[0].peak_accel_after_mps2 > 0.0);
            assert!(reports[0].rms_accel_after_mps2 > 0.0);
            let json = serde_json::to_value(&s).unwrap();
            assert_eq!(json["faults"][0]["kind"], kind, "{name}");
        }
    }
    // No faults: no `faults` key in summary.json (the contract of today's runs).
    let (s, _) = Scenario::new(short(2.0)).unwrap().run("mpc-nn").unwrap();
    assert!(serde_json::to_value(&s).unwrap().get("faults").is_none());
}

#[test]
fn bad_imperfection_settings_name_the_key() {
    for (toml, key) in [
        ("[sensors]\nnoise_x_m = -1e-3\n", "sensors.noise_x_m"),
        ("[sensors]\nnoise_ag_mps2 = -0.1\n", "sensors.noise_ag_mps2"),
        ("[sensors]\ndelay_periods = -1\n", "sensors.delay_periods"),
        ("[coil]\ntau_s = -0.02\n", "coil.tau_s"),
        ("[coil]\nslew_a_per_s = -5.0\n", "coil.slew_a_per_s"),
        (
            "[record]\nduration = 10.0\n[[faults]]\nkind = \"coil-open\"\nt_s = 12.0\n",
            "faults[0].t_s",
        ),
        (
            "[[faults]]\nkind = \"coil-open\"\nt_s = -1.0\n",
            "faults[0].t_s",
        ),
        (
            "[[faults]]\nkind = \"sensor-lost\"\nt_s = 1.0\n",
            "faults[0].channel",
        ),
        (
            "[[faults]]\nkind = \"i-max-derated\"\nt_s = 1.0\n",
            "faults[0].i_max_a",
        ),
        (
            "[plant.structure]\nmasses = [30.0, -3.0, 30.0]\n",
            "plant.structure.masses",
        ),
        (
            "[plant.structure]\nstiffness = [2e5, 0.0, 2e5]\n",
            "plant.structure.stiffness",
        ),
        ("[robust]\nmass = 1.5\n", "robust.mass"),
        ("[robust]\nstiffness = 1.0\n", "robust.stiffness"),
    ] {
        let c = Config::from_toml(toml).unwrap();
        let e = Scenario::new(c).unwrap_err();
        assert!(e.to_string().starts_with(key), "{toml}: {e}");
    }
}

fn mc(threads: usize, seed: u64) -> String {
    let cfg = short(3.0);
    let spec = RobustSpec {
        n: 4,
        seed,
        controllers: vec!["mpc-nn".into(), "lqr-inverse".into()],
        records: vec!["elcentro".into()],
        levels_g: vec![0.3],
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let res = pool.install(|| run_robust(&cfg, &spec, &|_| {})).unwrap();
    csv_text(&res)
}

#[test]
fn seeded_monte_carlo_is_reproducible_and_thread_count_independent() {
    let one = mc(1, 5);
    let two = mc(2, 5);
    assert_eq!(one, two);
    // 4 runs × (the J1- and J2-best constants + 2 controllers), plus the header.
    assert_eq!(one.lines().count(), 1 + 4 * 4);
    assert_ne!(one, mc(2, 6));
}

#[test]
fn robust_command_writes_its_files() {
    let dir = tmp("robust-cli");
    let d = dir.to_str().unwrap();
    run_cli(&[
        "robust",
        "--n",
        "3",
        "--seed",
        "2",
        "--controllers",
        "mpc-analytic",
        "--duration",
        "2",
        "--out",
        d,
        "--quiet",
    ])
    .unwrap();
    for f in [
        "robust.csv",
        "summary.md",
        "box_elcentro_0.3g.svg",
        "peak_accel_elcentro_0.3g.svg",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let md = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    assert!(md.contains("| mpc-analytic | 3 |"), "{md}");
    assert!(md.contains("| best-constant-j1 | 3 |"), "{md}");
    assert!(md.contains("| best-constant-j2 | 3 |"), "{md}");
    assert!(run_cli(&["robust", "--n", "0", "--out", d, "--quiet"]).is_err());
}

/// Each index is judged against the constant current best FOR IT (DESIGN §9): on a case where
/// the nominal plant's J1-best and J2-best constants differ (found here by a sweep of our own),
/// every perturbed row's J1 ratio divides by best-constant-j1's J1 and its J2 ratio by
/// best-constant-j2's J2 on the same perturbed plant; J2 against the J1-chosen constant is a
/// different number, kept in its own column.
#[test]
fn robust_judges_each_index_against_the_constant_best_for_it() {
    use mre_sim::robust::{BEST_CONSTANT_J1, BEST_CONSTANT_J2};
    let cfg = short(3.0);
    let (record, level) = ("elcentro", 0.2);
    // The nominal plant's per-index best constants, from the sweep the suite uses.
    let case = &mre_sim::suite::cases(&cfg, &[record.to_string()], &[level]).unwrap()[0];
    let mut j1 = (f64::INFINITY, f64::NAN);
    let mut j2 = (f64::INFINITY, f64::NAN);
    for i in mre_sim::suite::sweep_currents(cfg.limits.i_max) {
        let (s, _) = case
            .scenario
            .with_passive_current(i)
            .run("passive")
            .unwrap();
        if s.diverged_at_s.is_some() {
            continue;
        }
        // J1, J2: the largest floor's peak and RMS absolute acceleration.
        let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let (p, r) = (max(&s.peak_abs_accel_mps2), max(&s.rms_abs_accel_mps2));
        if p < j1.0 {
            j1 = (p, i);
        }
        if r < j2.0 {
            j2 = (r, i);
        }
    }
    assert_ne!(
        j1.1, j2.1,
        "the case must have different J1- and J2-best currents"
    );
    let spec = RobustSpec {
        n: 3,
        seed: 7,
        controllers: vec!["lqr-inverse".into()],
        records: vec![record.into()],
        levels_g: vec![level],
    };
    let res = run_robust(&cfg, &spec, &|_| {}).unwrap();
    assert_eq!(res.nominal[0].best_current_a, [j1.1, j2.1]);
    let mut differs = 0;
    for run in 0..spec.n {
        let of = |name: &str| {
            res.rows
                .iter()
                .find(|r| r.run == run && r.configuration == name)
                .unwrap()
        };
        let (b1, b2, c) = (
            of(BEST_CONSTANT_J1),
            of(BEST_CONSTANT_J2),
            of("lqr-inverse"),
        );
        assert_eq!(c.vs_best[0], c.j.peak_accel / b1.j.peak_accel);
        assert_eq!(c.vs_best[1], c.j.rms_accel / b2.j.rms_accel);
        assert_eq!(c.j2_vs_j1_best, c.j.rms_accel / b1.j.rms_accel);
        assert_eq!(b2.vs_best[1], 1.0);
        assert_eq!(b1.vs_best[0], 1.0);
        if c.vs_best[1] != c.j2_vs_j1_best {
            differs += 1;
        }
    }
    assert!(
        differs > 0,
        "J2 against the J1-best constant would give other ratios"
    );
    let csv = csv_text(&res);
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for h in [
        "J1_vs_best_constant_for_J1",
        "J2_vs_best_constant_for_J2",
        "J2_vs_J1_best_constant",
        "best_constant_for_J1_a",
        "best_constant_for_J2_a",
    ] {
        assert!(header.contains(&h), "{h}");
    }
    let md = mre_sim::robust::summary_markdown(&res, &spec, &cfg.robust);
    assert!(
        md.contains(&format!("{:.2} A for J1, {:.2} A for J2", j1.1, j2.1)),
        "{md}"
    );
}
