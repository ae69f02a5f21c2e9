//! `mre-sim planar-figure`: on a record pair (default `elcentro-pair` at 0.2 g), θ(t) of the
//! top floor, the worst corner acceleration, the pad currents and the peak corner
//! acceleration per floor, for the best constant pair of pad currents by J1 corner and a pad
//! law (issue 24's figure; `make planar-figure` writes `docs/figures/planar_theta.svg`).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context as _;

use crate::cli::run::ScenarioArgs;
use crate::planar_compare::run_case;
use crate::planar_controllers::PlanarLaw;
use crate::planar_figure::{write_figure, PlanarFigureRun};
use crate::planar_job::{self, ArgNames};
use crate::planar_report::PlanarSummary;

/// The record pair drawn when `--record` is not given.
pub const DEFAULT_PAIR: &str = "elcentro-pair";
/// The level (g, larger component) when neither `--pga` nor `--scale` is given.
pub const DEFAULT_PGA_G: f64 = 0.2;

/// The command's names of the pad currents and the tied pads, for the messages.
const NAMES: ArgNames = ArgNames {
    current: "--passive",
    tie_pads: "--tie-pads",
};

/// `mre-sim planar-figure`.
#[derive(Debug, clap::Args)]
pub struct PlanarFigureArgs {
    /// Scenario options (record pair, --pga / --scale, duration, steps, configuration);
    /// default `--record elcentro-pair --pga 0.2`.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// The pad law drawn beside the best constant pair (a registry controller, one instance
    /// per pad).
    #[arg(long, default_value = "sliding-mode")]
    pub controller: String,
    /// One instance of the law for both pads, at their midpoint.
    #[arg(long)]
    pub tie_pads: bool,
    /// The constant pad currents drawn (A, `a,b`); default the best pair by J1 corner of the
    /// sweep of `compare --planar` (equal currents by 0.25 A and the 1 A grid).
    #[arg(long, allow_negative_numbers = true, value_delimiter = ',')]
    pub passive: Option<Vec<f64>>,
    /// The window of the time panels, `t0,t1` (s).
    #[arg(long, value_delimiter = ',', default_values_t = [0.0, 20.0])]
    pub window: Vec<f64>,
    /// The SVG written.
    #[arg(long, default_value = "out/planar-figure/planar_theta.svg")]
    pub out: PathBuf,
}

fn line(label: &str, s: &PlanarSummary, best: &PlanarSummary) -> String {
    let floors: Vec<String> = s
        .peak_corner_accel_per_floor_mps2
        .iter()
        .map(|a| format!("{a:.3}"))
        .collect();
    format!(
        "  {label:28} J1 corner {:.3} m/s2 ({:.3}x), peak theta {:.4} mrad ({:.3}x), \
         peak theta'' {:.3} rad/s2, per floor [{}] m/s2",
        s.peak_corner_accel_mps2,
        s.peak_corner_accel_mps2 / best.peak_corner_accel_mps2,
        s.peak_theta_rad * 1e3,
        s.peak_theta_rad / best.peak_theta_rad,
        s.peak_theta_ddot_radps2,
        floors.join(", ")
    )
}

/// Runs `mre-sim planar-figure`.
pub fn run(args: &PlanarFigureArgs) -> anyhow::Result<()> {
    let window = match args.window[..] {
        [t0, t1] => (t0, t1),
        _ => anyhow::bail!(
            "--window: expected two times `t0,t1` (s), got {} value(s)",
            args.window.len()
        ),
    };
    let (t0, t1) = window;
    if !(t0.is_finite() && t1.is_finite() && t0 >= 0.0 && t0 < t1) {
        anyhow::bail!("--window `{t0},{t1}`: expected two times t0,t1 in s with 0 <= t0 < t1");
    }
    if args.out.extension().and_then(|e| e.to_str()) != Some("svg") {
        anyhow::bail!(
            "--out {}: the figure is an SVG file (*.svg)",
            args.out.display()
        );
    }
    let law = planar_job::law(&args.controller, args.tie_pads, None, NAMES)?;
    if !matches!(law, PlanarLaw::PerPad(_) | PlanarLaw::Tied(_)) {
        anyhow::bail!(
            "--controller {}: the figure draws a pad law against the best constant pair; \
             name a controller that computes its currents (e.g. sliding-mode)",
            args.controller
        );
    }
    let passive = match args.passive.as_deref() {
        None => None,
        Some(v @ [_, _]) => Some(planar_job::pad_currents(Some(v), NAMES)?),
        Some(v) => anyhow::bail!(
            "--passive: expected two pad currents `a,b` (A), got {} value(s)",
            v.len()
        ),
    };
    let mut cfg = args.scenario.config()?;
    if args.scenario.record.is_none() {
        cfg.record.name = DEFAULT_PAIR.into();
    }
    if args.scenario.pga.is_none() && args.scenario.scale.is_none() {
        cfg.record.pga_g = Some(DEFAULT_PGA_G);
    }
    let sc = planar_job::scenario(cfg.clone(), Default::default(), false)?;
    let pair = match passive {
        Some(c) => {
            let p = PlanarLaw::Passive(c);
            planar_job::check_currents(&p, cfg.limits.i_max, NAMES)?;
            c
        }
        None => run_case(&cfg, None, std::slice::from_ref(&law))?.best[0].currents,
    };
    let (best_s, best_out) = sc.run_law(&PlanarLaw::Passive(pair))?;
    let (law_s, law_out) = sc.run_law(&law)?;
    let ratio = |s: &PlanarSummary| {
        (
            s.peak_corner_accel_mps2 / best_s.peak_corner_accel_mps2,
            s.peak_theta_rad / best_s.peak_theta_rad,
        )
    };
    let (c, th) = ratio(&law_s);
    let passive_label = format!("constant {}, {} A", pair[0], pair[1]);
    let runs = [
        PlanarFigureRun::of_output(&passive_label, &best_out),
        PlanarFigureRun::of_output(
            format!("{} (J1 corner {c:.3}×, peak θ {th:.3}×)", law.label()),
            &law_out,
        ),
    ];
    let how = if args.passive.is_some() {
        "given"
    } else {
        "best by J1 corner"
    };
    let title = format!(
        "{} at PGA {:.3} g: yaw and corner accelerations, constant pad currents ({how}) vs {}",
        sc.ground.name,
        sc.ground.pga_g(),
        law.label()
    );
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    write_figure(&args.out, &title, &runs, window)?;
    let mut report = String::new();
    let _ = writeln!(
        report,
        "{} ({} along x, {} along y), PGA {:.3} g, {:.1} s; constant pair {how}: {} A, {} A",
        sc.ground.name,
        sc.ground.x.name,
        sc.ground.y.name,
        sc.ground.pga_g(),
        sc.duration,
        pair[0],
        pair[1]
    );
    let _ = writeln!(report, "{}", line(&passive_label, &best_s, &best_s));
    let _ = writeln!(report, "{}", line(&law.label(), &law_s, &best_s));
    for (k, p) in law_s.pads.iter().enumerate() {
        let _ = writeln!(
            report,
            "  {} pad {}: peak |u| {:.3} mm, peak current {:.3} A, clamped steps {}",
            law.label(),
            k + 1,
            p.peak_stroke_m * 1e3,
            p.peak_current_a,
            p.clamped_steps
        );
    }
    out!("{report}");
    outln!("wrote {}", args.out.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use clap::Parser as _;

    #[test]
    fn the_command_draws_both_runs_and_refuses_a_law_without_currents() {
        let dir =
            std::env::temp_dir().join(format!("mre-planar-figure-cli-{}", std::process::id()));
        let out = dir.join("f.svg");
        let parse = |extra: &[&str]| {
            let mut v = vec!["mre-sim", "planar-figure", "--duration", "2.0", "--out"];
            v.push(out.to_str().unwrap());
            v.extend_from_slice(extra);
            crate::cli::Cli::try_parse_from(v).unwrap()
        };
        crate::cli::dispatch(parse(&["--passive", "1,2", "--window", "0,2"])).unwrap();
        let svg = std::fs::read_to_string(&out).unwrap();
        for s in [
            "constant 1, 2 A",
            "sliding-mode (J1 corner",
            "elcentro-pair",
        ] {
            assert!(svg.contains(s), "{s}");
        }
        for (extra, want) in [
            (&["--controller", "passive"][..], "computes its currents"),
            (&["--passive", "1"][..], "two pad currents"),
            (&["--passive", "1,9"][..], "--passive: pad 2 current 9 A"),
            (&["--window", "3,1"][..], "--window `3,1`"),
        ] {
            let e = crate::cli::dispatch(parse(extra)).unwrap_err().to_string();
            assert!(e.contains(want), "{extra:?}: {e}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
