//! `mre-sim peak-figure`: one record's peak window (stroke, isolator force, current, floor-1
//! acceleration) for mpc-nn before the current floor (`[controllers.mpc]
//! current_floor_share = 0`), mpc-nn as configured, nmpc and the clairvoyant J1 schedule (a
//! bound computed here, or `--bound-schedule` a `schedule.csv` of `mre-sim bound`), as an SVG
//! and a CSV of the samples drawn (issue 26's figure; `make peak-figure` writes
//! `docs/figures/peak_window_elcentro.svg`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context as _;

use crate::bound::{self, BoundSettings, ConstantBest, Target};
use crate::cli::bound_solver::{BoundSolverArgs, ForPeak};
use crate::cli::run::ScenarioArgs;
use crate::peak_figure::{
    check_window, peak_time, window_around, write_csv, write_figure, WindowRun,
    DEFAULT_HALF_WINDOW_S,
};
use crate::report::Summary;
use crate::scenario::Scenario;
use crate::sim::RunOutput;

/// `mre-sim peak-figure`.
#[derive(Debug, clap::Args)]
pub struct PeakFigureArgs {
    /// Scenario options (record, --pga / --scale, duration, steps, configuration).
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// The window drawn, `t0,t1` (s); default ±0.75 s around the largest floor-1
    /// acceleration of mpc-nn before the current floor.
    #[arg(long, value_delimiter = ',')]
    pub window: Option<Vec<f64>>,
    /// The clairvoyant J1 schedule from a file (`schedule.csv` of `mre-sim bound --objective
    /// j1` on the same scenario) instead of computing the bound here.
    #[arg(long, conflicts_with_all = SOLVER_IDS)]
    pub bound_schedule: Option<PathBuf>,
    /// The solver of the J1 bound computed here (as `bound`'s, with a `bound-` prefix:
    /// `--bound-starts`, `--bound-max-time`, …; two starts by default; it has 3 stages).
    #[command(flatten)]
    pub solver: BoundSolverArgs<ForPeak>,
    /// The SVG written.
    #[arg(long, default_value = "out/peak-figure/peak_window.svg")]
    pub out: PathBuf,
    /// The CSV of the samples drawn (default: the SVG's path with `.csv`).
    #[arg(long)]
    pub csv: Option<PathBuf>,
}

/// The clap ids of [`BoundSolverArgs`]'s flags (its field names), which a schedule file
/// excludes.
const SOLVER_IDS: [&str; 6] = [
    "starts",
    "max_iter",
    "max_time",
    "pg_tol",
    "coarse_blocks",
    "lbfgs_memory",
];

/// The J1 bound's settings, checked before any run.
pub(crate) fn bound_settings(args: &PeakFigureArgs) -> anyhow::Result<BoundSettings> {
    args.solver.apply(BoundSettings {
        target: Target::J1,
        ..BoundSettings::default()
    })
}

/// Every solver setting of `s`, as `peak-figure` prints it beside the bound's result.
fn solver_text(s: &BoundSettings) -> String {
    let blocks: Vec<String> = s.coarse_blocks.iter().map(usize::to_string).collect();
    format!(
        "starts {}, ≤ {} s and ≤ {} iterations per start and stage, pg-tol {:e} A, coarse \
         blocks {}, L-BFGS memory {}",
        s.starts.join(","),
        s.solver.max_time.as_secs_f64(),
        s.solver.max_iter,
        s.solver.pg_tol,
        blocks.join(","),
        s.solver.lbfgs_memory
    )
}

/// `path` must end in `.ext`.
fn check_ext(flag: &str, path: &Path, ext: &str, what: &str) -> anyhow::Result<()> {
    if path.extension().and_then(|e| e.to_str()) != Some(ext) {
        anyhow::bail!("{flag} {}: {what} (*.{ext})", path.display());
    }
    Ok(())
}

/// One drawn run: key, label stem, summary and run.
struct Drawn {
    key: &'static str,
    name: String,
    summary: Summary,
    run: RunOutput,
}

/// J1 and J2 of a summary (the largest over floors, m/s²).
fn indices(s: &Summary) -> (f64, f64) {
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    (max(&s.peak_abs_accel_mps2), max(&s.rms_abs_accel_mps2))
}

/// Runs `mre-sim peak-figure`.
pub fn run(args: &PeakFigureArgs) -> anyhow::Result<()> {
    // Every argument is checked before the first (long) run.
    let settings = match &args.bound_schedule {
        Some(_) => None,
        None => Some(bound_settings(args)?),
    };
    let window = match args.window.as_deref() {
        None => None,
        Some(&[t0, t1]) => {
            check_window((t0, t1))?;
            Some((t0, t1))
        }
        Some(w) => anyhow::bail!(
            "--window: expected two times `t0,t1` (s), got {} value(s)",
            w.len()
        ),
    };
    check_ext("--out", &args.out, "svg", "the figure is an SVG file")?;
    let csv = args
        .csv
        .clone()
        .unwrap_or_else(|| args.out.with_extension("csv"));
    check_ext("--csv", &csv, "csv", "the samples are a CSV file")?;
    let cfg = args.scenario.config()?;
    let mut before = cfg.clone();
    before.controllers.mpc.current_floor_share = 0.0;
    let sc = Scenario::new(cfg)?;
    super::print_warnings(sc.warnings());
    crate::schedule_replay::check_ideal_loop(&sc)?;
    // A schedule file is read (and refused) before any run.
    let schedule = match &args.bound_schedule {
        Some(p) => Some(crate::schedule_replay::read_for(&sc, p)?),
        None => None,
    };
    let sc_before = Scenario::new(before)?;
    if let Some(w) = window {
        if w.0 >= sc.duration() {
            anyhow::bail!(
                "--window {},{}: starts after the run's end ({} s)",
                w.0,
                w.1,
                sc.duration()
            );
        }
    }
    let mpc = &sc.config().controllers.mpc;
    let after_name = if mpc.current_floor_share > 0.0 {
        format!(
            "mpc-nn after (floor {}×I_safe beyond {} mm)",
            mpc.current_floor_share,
            mpc.current_floor_stroke_m * 1e3
        )
    } else {
        "mpc-nn as configured (no current floor)".to_string()
    };
    let mut drawn = Vec::new();
    for (key, name, s, ctl) in [
        (
            "mpc-nn-before",
            "mpc-nn before (stroke guard only)".to_string(),
            &sc_before,
            "mpc-nn",
        ),
        ("mpc-nn-after", after_name, &sc, "mpc-nn"),
        ("nmpc", "nmpc".to_string(), &sc, "nmpc"),
    ] {
        let (summary, run) = s.run(ctl)?;
        drawn.push(Drawn {
            key,
            name,
            summary,
            run,
        });
    }

    // The clairvoyant J1 schedule and the per-index best constants of the same plant.
    let (summary, run, b1, b2, budget) = match (schedule, &settings) {
        (Some(commanded), _) => {
            let r = crate::schedule_replay::replay(&sc, commanded, "clairvoyant-j1")?;
            let budget = format!(
                "J1 schedule read from {}",
                args.bound_schedule
                    .as_deref()
                    .unwrap_or(Path::new("?"))
                    .display()
            );
            (r.summary, r.run, r.best_j1, r.best_j2, budget)
        }
        (None, Some(s)) => {
            let res = bound::bound(&sc, s, None, &mut |_, _| {})?;
            let kept = &res.starts[res.best_start];
            let budget = format!(
                "J1 bound computed here: {}; kept start {}, stop {:?}, pg {:.1e} A, {:.1} s wall",
                solver_text(s),
                kept.start,
                kept.stop,
                kept.pg_norm,
                res.wall_time_s
            );
            (res.summary, res.run, res.best_j1, res.best_j2, budget)
        }
        (None, None) => unreachable!("bound settings are made when no schedule file is given"),
    };
    drawn.push(Drawn {
        key: "clairvoyant-j1",
        name: "clairvoyant-j1".to_string(),
        summary,
        run,
    });

    let duration = sc.duration();
    let window = match window {
        Some(w) => (w.0, w.1.min(duration)),
        None => {
            let tp = peak_time(&drawn[0].run.trace, 0).context("mpc-nn before has no samples")?;
            window_around(tp, DEFAULT_HALF_WINDOW_S, duration)
        }
    };
    let (runs, report) = window_runs(&drawn, window, &b1, &b2)?;
    let rec = &drawn[0].summary;
    let title = format!(
        "{} ×{:.2}: the peak window, {:.2}–{:.2} s",
        rec.record, rec.scale, window.0, window.1
    );
    for p in [&args.out, &csv] {
        if let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
    }
    let w = format!("{:.2}–{:.2} s", window.0, window.1);
    write_figure(&args.out, &title, &runs, &w)?;
    write_csv(&csv, &runs)?;
    outln!(
        "{} ×{:.2} ({} s): J1-best constant {:.2} A (J1 {:.4} m/s2), J2-best {:.2} A (J2 {:.4} m/s2)",
        rec.record,
        rec.scale,
        duration,
        b1.current_a,
        b1.j1,
        b2.current_a,
        b2.j2
    );
    outln!("clairvoyant: {budget}");
    out!("{report}");
    outln!("wrote {} and {}", args.out.display(), csv.display());
    Ok(())
}

/// The runs cut to `window` with their labels, and the printed table: J1, J2 against the
/// per-index best constants, and the state at each run's floor-1 peak inside the window.
fn window_runs(
    drawn: &[Drawn],
    window: (f64, f64),
    b1: &ConstantBest,
    b2: &ConstantBest,
) -> anyhow::Result<(Vec<WindowRun>, String)> {
    let mut report = format!(
        "window {:.3}-{:.3} s; at each run's largest |a1| in it: t, a1, x1, F, I; then max |x1|\n",
        window.0, window.1
    );
    let _ = writeln!(
        report,
        "  {:15} {:>7} {:>7} {:>7} {:>7}  {:>7} {:>7} {:>7} {:>6} {:>6}  {:>7}",
        "run", "J1", "J1/best", "J2", "J2/best", "t s", "a1", "x1 mm", "F N", "I A", "|x1| mm"
    );
    let mut runs = Vec::with_capacity(drawn.len());
    for d in drawn {
        let (j1, j2) = indices(&d.summary);
        let (r1, r2) = (j1 / b1.j1, j2 / b2.j2);
        let label = format!("{} (J1 {r1:.2}×, J2 {r2:.2}×)", d.name);
        let r = WindowRun::of_trace(d.key, label, &d.run.trace, window)?;
        let p = r.peak();
        let _ = writeln!(
            report,
            "  {:15} {j1:7.3} {r1:7.3} {j2:7.4} {r2:7.3}  {:7.3} {:7.2} {:7.2} {:6.0} {:6.2}  {:7.2}",
            d.key,
            p.t_s,
            p.accel_mps2,
            p.stroke_m * 1e3,
            p.force_n,
            p.current_a,
            p.max_stroke_m * 1e3
        );
        runs.push(r);
    }
    Ok((runs, report))
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;
    use std::path::Path;

    use clap::Parser as _;

    use crate::peak_figure::CSV_HEADER;
    use crate::timeseries::read_timeseries;

    /// The line printed beside a bound computed here names every solver setting it ran with.
    #[test]
    fn the_printed_budget_names_every_solver_setting() {
        let cli = crate::cli::Cli::try_parse_from([
            "mre-sim",
            "peak-figure",
            "--bound-starts",
            "lqr-inverse",
            "--bound-max-time",
            "1.5",
            "--bound-max-iter",
            "7",
            "--bound-pg-tol",
            "1e-5",
            "--bound-coarse-blocks",
            "8,2,1",
            "--bound-lbfgs-memory",
            "3",
        ])
        .unwrap();
        let crate::cli::Command::PeakFigure(args) = cli.command else {
            panic!("peak-figure")
        };
        let s = super::bound_settings(&args).unwrap();
        assert_eq!(
            super::solver_text(&s),
            "starts lqr-inverse, ≤ 1.5 s and ≤ 7 iterations per start and stage, pg-tol 1e-5 A, \
             coarse blocks 8,2,1, L-BFGS memory 3"
        );
    }

    fn mre_sim(args: &[&str]) {
        let cli =
            crate::cli::Cli::try_parse_from(std::iter::once("mre-sim").chain(args.iter().copied()))
                .unwrap();
        crate::cli::dispatch(cli).unwrap();
    }

    /// The CSV's rows per run key: `[t, x1, f_isolator, current, a1]`.
    fn csv_rows(path: &Path) -> BTreeMap<String, Vec<[f64; 5]>> {
        let text = std::fs::read_to_string(path).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some(CSV_HEADER));
        let mut m: BTreeMap<String, Vec<[f64; 5]>> = BTreeMap::new();
        for l in lines {
            let c: Vec<&str> = l.split(',').collect();
            let v: Vec<f64> = c[1..].iter().map(|s| s.parse().unwrap()).collect();
            m.entry(c[0].to_string())
                .or_default()
                .push(v.try_into().unwrap());
        }
        m
    }

    /// The same columns of a `timeseries.csv` of `run` (or `bound`) inside `[t0, t1]`.
    fn timeseries_rows(dir: &Path, (t0, t1): (f64, f64)) -> Vec<[f64; 5]> {
        let tr = read_timeseries(&dir.join("timeseries.csv"), 3).unwrap();
        (0..tr.len())
            .filter(|&k| tr.t[k] >= t0 - 1e-9 && tr.t[k] <= t1 + 1e-9)
            .map(|k| {
                [
                    tr.t[k],
                    tr.x_row(k)[0],
                    tr.f_isolator[k].unwrap(),
                    tr.current[k].unwrap(),
                    tr.a_row(k)[0],
                ]
            })
            .collect()
    }

    /// Every series of the figure's CSV equals the `timeseries.csv` of `run` for the same
    /// configuration (mpc-nn with the current floor off and on, nmpc), and the clairvoyant
    /// rows, replayed from a bound's `schedule.csv`, equal that bound's own `timeseries.csv`.
    #[test]
    fn the_csv_series_are_the_runs_timeseries() {
        let dir = std::env::temp_dir().join(format!("mre-peak-figure-cli-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let d = |p: &str| dir.join(p).to_str().unwrap().to_string();
        let before = dir.join("before.toml");
        std::fs::write(&before, "[controllers.mpc]\ncurrent_floor_share = 0\n").unwrap();
        let dur = ["--duration", "2.6"];
        let b = d("b");
        mre_sim(
            &[
                &[
                    "bound",
                    "--objective",
                    "j1",
                    "--starts",
                    "best-constant",
                    "--max-iter",
                    "3",
                    "--quiet",
                    "--out",
                    &b,
                ],
                &dur[..],
            ]
            .concat(),
        );
        for (ctl, out, cfg) in [
            ("mpc-nn", "before", Some(before.to_str().unwrap())),
            ("mpc-nn", "after", None),
            ("nmpc", "nmpc", None),
        ] {
            let o = d(out);
            let mut a = vec!["run", "--controller", ctl, "--out", &o, dur[0], dur[1]];
            if let Some(c) = cfg {
                a.extend(["--config", c]);
            }
            mre_sim(&a);
        }
        let svg = d("p/peak.svg");
        let sched = d("b/schedule.csv");
        mre_sim(
            &[
                &[
                    "peak-figure",
                    "--bound-schedule",
                    &sched,
                    "--window",
                    "2.0,2.6",
                    "--out",
                    &svg,
                ],
                &dur[..],
            ]
            .concat(),
        );
        let rows = csv_rows(&dir.join("p/peak.csv"));
        let w = (2.0, 2.6);
        for (key, run_dir) in [
            ("mpc-nn-before", "before"),
            ("mpc-nn-after", "after"),
            ("nmpc", "nmpc"),
            ("clairvoyant-j1", "b"),
        ] {
            let want = timeseries_rows(&dir.join(run_dir), w);
            let got = &rows[key];
            assert_eq!(got.len(), want.len(), "{key}");
            assert!(got.len() > 500, "{key}: {} rows", got.len());
            for (g, e) in got.iter().zip(&want) {
                assert!((g[0] - e[0]).abs() < 1e-9, "{key}: t {} vs {}", g[0], e[0]);
                assert_eq!(g[1..], e[1..], "{key} at t = {}", e[0]);
            }
        }
        // The current floor changes mpc-nn in this window (else "before/after" shows nothing).
        assert_ne!(rows["mpc-nn-before"], rows["mpc-nn-after"]);
        let text = std::fs::read_to_string(&svg).unwrap();
        for s in [
            "mpc-nn before",
            "mpc-nn after",
            "nmpc (J1",
            "clairvoyant-j1 (J1",
            "isolator force",
        ] {
            assert!(text.contains(s), "{s}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
