//! `mre-sim bound-figure`: one record's J2-best constant current, a causal controller and the
//! clairvoyant schedules, currents and floor accelerations in one SVG (issue 22's figure;
//! `make bound-figure` writes `docs/figures/bound_elcentro.svg`).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context as _;

use crate::bound::{self, BoundSettings, Target};
use crate::bound_figure::{check_window, write_figure, FigureRun};
use crate::cli::bound_solver::{BoundSolverArgs, ForFigure};
use crate::cli::run::ScenarioArgs;
use crate::scenario::Scenario;

/// `mre-sim bound-figure`.
#[derive(Debug, clap::Args)]
pub struct BoundFigureArgs {
    /// Scenario options (record, --pga / --scale, duration, steps, configuration).
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// The causal controller drawn beside the best constant and the bounds.
    #[arg(long, default_value = "sliding-mode")]
    pub controller: String,
    /// The clairvoyant schedules drawn, comma-separated: `j2`, `j1` (each one bound).
    #[arg(long, value_delimiter = ',', default_value = "j2,j1")]
    pub objectives: Vec<String>,
    /// The solver of each bound (as `bound`'s, with two starts by default).
    #[command(flatten)]
    pub solver: BoundSolverArgs<ForFigure>,
    /// The window of the lower panels, `t0,t1` (s).
    #[arg(long, value_delimiter = ',', default_values_t = [1.5, 6.0])]
    pub window: Vec<f64>,
    /// The floor drawn (1 = lowest); default the top floor.
    #[arg(long)]
    pub floor: Option<usize>,
    /// The SVG written.
    #[arg(long, default_value = "out/bound-figure/bound_figure.svg")]
    pub out: PathBuf,
}

/// The bound settings of one objective of the figure.
pub(crate) fn settings_of(
    args: &BoundFigureArgs,
    objective: &str,
) -> anyhow::Result<BoundSettings> {
    let target = match objective {
        "j2" => Target::J2,
        "j1" => Target::J1,
        o => anyhow::bail!("--objectives: `{o}` is not one of j2, j1"),
    };
    args.solver.apply(BoundSettings {
        target,
        ..BoundSettings::default()
    })
}

/// Runs `mre-sim bound-figure`.
pub fn run(args: &BoundFigureArgs) -> anyhow::Result<()> {
    // Every argument is checked before the first (long) bound.
    if args.objectives.is_empty() {
        anyhow::bail!("--objectives: needs at least one of j2, j1");
    }
    let settings: Vec<BoundSettings> = args
        .objectives
        .iter()
        .map(|o| settings_of(args, o))
        .collect::<anyhow::Result<_>>()?;
    let window = match args.window[..] {
        [t0, t1] => (t0, t1),
        _ => anyhow::bail!(
            "--window: expected two times `t0,t1` (s), got {} value(s)",
            args.window.len()
        ),
    };
    check_window(window)?;
    if args.out.extension().and_then(|e| e.to_str()) != Some("svg") {
        anyhow::bail!(
            "--out {}: the figure is an SVG file (*.svg)",
            args.out.display()
        );
    }
    let sc = Scenario::new(args.scenario.config()?)?;
    super::print_warnings(sc.warnings());
    let floors = sc.floors();
    let floor = args.floor.unwrap_or(floors);
    if !(1..=floors).contains(&floor) {
        anyhow::bail!("--floor {floor}: the structure has floors 1..={floors}");
    }
    let (ctl_s, ctl) = sc.run(&args.controller)?;

    let mut bounds = Vec::with_capacity(settings.len());
    for s in &settings {
        let res = bound::bound(&sc, s, None, &mut |_, _| {})?;
        bounds.push(res);
    }
    // The references come from the bounds' own sweep (the same for every objective).
    let (b1, b2) = (bounds[0].best_j1, bounds[0].best_j2);
    let (_, passive) = sc.with_passive_current(b2.current_a).run("passive")?;
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    let ratios = |s: &crate::report::Summary| {
        (
            max(&s.peak_abs_accel_mps2) / b1.j1,
            max(&s.rms_abs_accel_mps2) / b2.j2,
        )
    };
    let (c1, c2) = ratios(&ctl_s);
    let f = floor - 1;
    let mut runs = vec![
        FigureRun::of_trace(
            format!("best constant for J2, {:.2} A", b2.current_a),
            &passive.trace,
            f,
        )?,
        FigureRun::of_trace(
            format!("{} (J2 {c2:.3}×, J1 {c1:.3}×)", args.controller),
            &ctl.trace,
            f,
        )?,
    ];
    let mut report = String::new();
    let _ = writeln!(
        report,
        "{} ({} periods): J2-best constant {:.2} A (J2 {:.4} m/s2), J1-best {:.2} A (J1 {:.4} m/s2)",
        bounds[0].summary.record,
        bounds[0].commanded.len(),
        b2.current_a,
        b2.j2,
        b1.current_a,
        b1.j1
    );
    let _ = writeln!(report, "  {:16} J2 {c2:.3}x  J1 {c1:.3}x", args.controller);
    for res in &bounds {
        let (r1, r2) = (res.j1() / b1.j1, res.j2() / b2.j2);
        let name = format!("clairvoyant-{}", res.target.name());
        let kept = &res.starts[res.best_start];
        let _ = writeln!(
            report,
            "  {name:16} J2 {r2:.3}x  J1 {r1:.3}x  (kept start {}, stop {:?}, pg {:.1e} A, {:.1} s)",
            kept.start, kept.stop, kept.pg_norm, res.wall_time_s
        );
        runs.push(FigureRun::of_trace(
            format!("{name} (J2 {r2:.3}×, J1 {r1:.3}×)"),
            &res.run.trace,
            f,
        )?);
    }
    let title = format!(
        "{}: the physical limit (bound budget {} start(s) × {} s per stage, ≤ {} iterations)",
        bounds[0].summary.record,
        args.solver.starts.len(),
        args.solver.max_time,
        args.solver.max_iter
    );
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    write_figure(&args.out, &title, &format!("floor {floor}"), &runs, window)?;
    out!("{report}");
    outln!("wrote {}", args.out.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use clap::Parser as _;

    #[test]
    fn the_command_draws_every_run_it_names() {
        let dir = std::env::temp_dir().join(format!("mre-bound-figure-cli-{}", std::process::id()));
        let out = dir.join("f.svg");
        let cli = crate::cli::Cli::try_parse_from([
            "mre-sim",
            "bound-figure",
            "--duration",
            "1.0",
            "--objectives",
            "j2",
            "--starts",
            "best-constant",
            "--max-iter",
            "3",
            "--window",
            "0.2,0.8",
            "--out",
            out.to_str().unwrap(),
        ])
        .unwrap();
        crate::cli::dispatch(cli).unwrap();
        let svg = std::fs::read_to_string(&out).unwrap();
        for s in [
            "best constant for J2",
            "sliding-mode (J2",
            "clairvoyant-j2 (J2",
            "floor 3 acceleration, 0.2–0.8 s",
        ] {
            assert!(svg.contains(s), "{s}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
