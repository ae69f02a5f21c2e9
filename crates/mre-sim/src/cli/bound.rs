//! `mre-sim bound`: the clairvoyant current schedule of one record (DESIGN §12); writes
//! `summary.json` and `timeseries.csv` as `run` does, plus `schedule.csv`, `convergence.csv`,
//! `bound.json` and `report.html` (with `bound.csv`, `starts.csv`, `floor_spectra.csv`), and prints its true J1/J2 against the per-index best constant current.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use crate::bound::{self, BoundResult, BoundSettings, Target};
use crate::cli::bound_solver::{BoundSolverArgs, ForBound};
use crate::cli::run::ScenarioArgs;
use crate::scenario::{write_run, Scenario};

/// `mre-sim bound`.
#[derive(Debug, clap::Args)]
pub struct BoundArgs {
    /// Scenario options (record, --pga / --scale, duration, steps, configuration).
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// The index minimised: `j2` (RMS floor acceleration), `j1` (peak), or `mix`.
    #[arg(long, default_value = "j2")]
    pub objective: String,
    /// Weights `a,b` of the mix `a·J2/J2_best + b·J1/J1_best` (default 1,1).
    #[arg(long, value_delimiter = ',')]
    pub weights: Option<Vec<f64>>,
    /// Weight of the mean squared period-to-period current change (objective units per A²).
    #[arg(long, default_value_t = 0.0)]
    pub rate_penalty: f64,
    /// The solver: starts, limits per start and stage, coarse-to-fine levels, L-BFGS memory.
    #[command(flatten)]
    pub solver: BoundSolverArgs<ForBound>,
    /// Output folder (default `out/bound-<objective>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// The bound settings of the command line.
pub fn settings_of(args: &BoundArgs) -> anyhow::Result<BoundSettings> {
    let target = match args.objective.as_str() {
        "j2" => Target::J2,
        "j1" => Target::J1,
        "mix" => {
            let w = args.weights.clone().unwrap_or_else(|| vec![1.0, 1.0]);
            if w.len() != 2 {
                anyhow::bail!(
                    "--weights: expected two weights `a,b` (of J2 and J1), got {} value(s)",
                    w.len()
                );
            }
            Target::Mix { a: w[0], b: w[1] }
        }
        o => anyhow::bail!("--objective {o}: expected j2, j1 or mix"),
    };
    if args.weights.is_some() && !matches!(target, Target::Mix { .. }) {
        anyhow::bail!("--weights applies to --objective mix only");
    }
    args.solver.apply(BoundSettings {
        target,
        rate_penalty: args.rate_penalty,
        ..BoundSettings::default()
    })
}

/// Runs `mre-sim bound`.
pub fn run(args: &BoundArgs) -> anyhow::Result<()> {
    let settings = settings_of(args)?;
    let sc = Scenario::new(args.scenario.config()?)?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(format!("bound-{}", args.objective)));
    let _out_dir = super::prepare_out_dir(&dir)?;
    super::print_warnings(sc.warnings());
    let stop = Arc::new(AtomicBool::new(false));
    {
        let s = stop.clone();
        // A second handler cannot be installed (e.g. a second bound in one process): then
        // Ctrl-C simply ends the process.
        let _ = ctrlc::set_handler(move || s.store(true, Ordering::Relaxed));
    }
    let bar = if args.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new_spinner()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} [{elapsed}] {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
    );
    let res = bound::bound(&sc, &settings, Some(&*stop), &mut |start, rec| {
        if rec.iteration % 10 == 0 {
            bar.set_message(format!(
                "start {start}: evaluation {} objective {:.6} projected gradient {:.2e} (Ctrl-C keeps the best)",
                rec.iteration, rec.objective, rec.pg_norm
            ));
            bar.tick();
        }
    })?;
    bar.finish_and_clear();
    write_outputs(&dir, &res)?;
    crate::html::bound::bound_report(&dir, &sc, &settings, &res)?;
    out!("{}", report_text(&res));
    outln!(
        "wrote {}/summary.json, timeseries.csv, schedule.csv, convergence.csv, bound.json, \
         bound.csv, starts.csv, floor_spectra.csv and report.html",
        dir.display()
    );
    Ok(())
}

/// The printed report: true J1/J2 against the per-index best constant, every start.
pub fn report_text(res: &BoundResult) -> String {
    let mut s = String::new();
    let (j1, j2) = (res.j1(), res.j2());
    let _ = writeln!(
        s,
        "clairvoyant-{} on {} ({} periods of {} s), {:.1} s",
        res.target.name(),
        res.summary.record,
        res.commanded.len(),
        res.ts,
        res.wall_time_s
    );
    if res.coil_tau_s > 0.0 {
        let _ = writeln!(
            s,
            "  through the coil's lag tau = {} s (the schedule is the command)",
            res.coil_tau_s
        );
    }
    let _ = writeln!(
        s,
        "  J2 {:.4} m/s2 = {:.3} x the J2-best constant ({:.2} A: {:.4})",
        j2,
        j2 / res.best_j2.j2,
        res.best_j2.current_a,
        res.best_j2.j2
    );
    let _ = writeln!(
        s,
        "  J1 {:.4} m/s2 = {:.3} x the J1-best constant ({:.2} A: {:.4})",
        j1,
        j1 / res.best_j1.j1,
        res.best_j1.current_a,
        res.best_j1.j1
    );
    let _ = writeln!(s, "  start            objective: start -> reached   J1      J2     evals  stop        pg      time");
    for (i, r) in res.starts.iter().enumerate() {
        let _ = writeln!(
            s,
            "{} {:16} {:>12.5} -> {:<10.5} {:7.4} {:7.4} {:6} {:11} {:.1e} {:5.1} s",
            if i == res.best_start { "*" } else { " " },
            r.start,
            r.objective_start,
            r.objective,
            r.j1,
            r.j2,
            r.simulations,
            format!("{:?}", r.stop).to_lowercase(),
            r.pg_norm,
            r.wall_time_s
        );
    }
    s
}

/// Writes the run files, `schedule.csv`, `convergence.csv` (every start's) and `bound.json`
/// (with every setting) into `dir`.
pub fn write_outputs(dir: &Path, res: &BoundResult) -> anyhow::Result<()> {
    write_run(dir, &res.summary, &res.run)?;
    let mut sched = String::from("t_s,commanded_a,applied_a\n");
    for (j, (c, a)) in res.commanded.iter().zip(&res.applied).enumerate() {
        let _ = writeln!(sched, "{},{c},{a}", j as f64 * res.ts);
    }
    let p = dir.join("schedule.csv");
    std::fs::write(&p, sched).with_context(|| format!("writing {}", p.display()))?;
    // Every start's convergence, one after the other (iterations numbered per start).
    let mut conv = String::from("start,iteration,objective,projected_gradient_norm\n");
    for (r, h) in res.starts.iter().zip(&res.histories) {
        for e in h {
            let _ = writeln!(
                conv,
                "{},{},{},{}",
                r.start, e.iteration, e.objective, e.pg_norm
            );
        }
    }
    let p = dir.join("convergence.csv");
    std::fs::write(&p, conv).with_context(|| format!("writing {}", p.display()))?;
    let json = serde_json::json!({
        "objective": res.target.name(),
        "j1_mps2": res.j1(),
        "j2_mps2": res.j2(),
        "j1_vs_j1_best_constant": res.j1() / res.best_j1.j1,
        "j2_vs_j2_best_constant": res.j2() / res.best_j2.j2,
        "best_constant_j1": res.best_j1,
        "best_constant_j2": res.best_j2,
        "starts": res.starts,
        "kept_start": res.starts[res.best_start].start,
        "wall_time_s": res.wall_time_s,
        "coil_tau_s": res.coil_tau_s,
        "settings": res.settings.to_json(),
    });
    let p = dir.join("bound.json");
    std::fs::write(&p, serde_json::to_string_pretty(&json)?)
        .with_context(|| format!("writing {}", p.display()))?;
    Ok(())
}
