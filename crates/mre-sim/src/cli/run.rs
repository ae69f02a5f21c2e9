//! `mre-sim run`: one scenario, one controller (or the fixed base); prints the peak-response
//! table and writes `summary.json` and `timeseries.csv`.

use std::path::PathBuf;

use crate::config::Config;
use crate::scenario::Scenario;

/// Options shared by `run` and `compare`: record, steps, configuration.
#[derive(Debug, Clone, clap::Args)]
pub struct ScenarioArgs {
    /// Ground motion: a bundled record (`elcentro`, `elcentro-270`, `elcentro-chopra`,
    /// `corralitos-000`, `corralitos-090`, `sylmar-090`, `sylmar-360`, `pacoima-164`,
    /// `pacoima-254`; see `mre-sim record`) or a path to a PEER .AT2 or a two-column .csv file.
    /// Overrides the config.
    #[arg(long)]
    pub record: Option<String>,
    /// Scale factor on the record's accelerations. Overrides the config (default 1.0).
    #[arg(long, allow_negative_numbers = true, conflicts_with = "pga")]
    pub scale: Option<f64>,
    /// Target peak ground acceleration (g): scale the record to it (instead of --scale).
    #[arg(long, allow_negative_numbers = true)]
    pub pga: Option<f64>,
    /// Duration to simulate (s); default the whole record.
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Plant integration step (s), default 0.001.
    #[arg(long, allow_negative_numbers = true)]
    pub dt: Option<f64>,
    /// Control period (s), a multiple of dt, default 0.005.
    #[arg(long, allow_negative_numbers = true)]
    pub ts: Option<f64>,
    /// TOML configuration (structure, isolator, limits, btu, record, sim, controllers).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Identified isolator parameters (`params.json` from `mre-sim identify`).
    #[arg(long)]
    pub params: Option<PathBuf>,
}

impl ScenarioArgs {
    /// The configuration: file (or defaults), then command-line overrides.
    pub fn config(&self) -> anyhow::Result<Config> {
        let mut cfg = match &self.config {
            Some(p) => Config::read(p)?,
            None => Config::default(),
        };
        if let Some(p) = &self.params {
            cfg.load_params_json(p)?;
        }
        if let Some(r) = &self.record {
            cfg.record.name = r.clone();
        }
        if let Some(s) = self.scale {
            cfg.record.scale = s;
            cfg.record.pga_g = None;
        }
        if let Some(p) = self.pga {
            cfg.record.pga_g = Some(p);
            cfg.record.scale = 1.0;
        }
        if let Some(d) = self.duration {
            cfg.record.duration = Some(d);
        }
        if let Some(dt) = self.dt {
            cfg.sim.dt = dt;
        }
        if let Some(ts) = self.ts {
            cfg.sim.ts = ts;
        }
        Ok(cfg)
    }
}

/// `mre-sim run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Scenario options.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// `fixed-base`, or a controller of the isolator: mpc-nn, mpc-analytic, nmpc, passive,
    /// on-off, lyapunov, clipped-optimal, lqr-inverse, sliding-mode.
    #[arg(long, default_value = "passive")]
    pub controller: String,
    /// Constant current (A) for `--controller passive`. Overrides the config (default 0).
    /// With `--planar`: one current for both pads, or one per pad (`--current 2,3`).
    #[arg(long, allow_negative_numbers = true, value_delimiter = ',')]
    pub current: Option<Vec<f64>>,
    /// The cabinet in plan on two pads under a record pair (`--record elcentro-pair`, …;
    /// DESIGN §14); a single record is the x component with the ground at rest along y.
    #[arg(long)]
    pub planar: bool,
    /// With `--planar` and a controller: one instance of the law for both pads, at the pads'
    /// midpoint (default: one instance per pad, each on its own pad).
    #[arg(long)]
    pub tie_pads: bool,
    /// With `--planar`: exchange the pair's components (the second along x).
    #[arg(long)]
    pub swap: bool,
    /// Output folder for summary.json and timeseries.csv (default `out/<controller>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Study only: hand nmpc the TRUE future ground acceleration over its horizon (no
    /// deployable controller has it; see `preview_oracle`). Refused for other controllers.
    #[arg(long)]
    pub preview_oracle: bool,
}

/// Runs `mre-sim run`.
pub fn run(args: &RunArgs) -> anyhow::Result<()> {
    if args.preview_oracle {
        if args.planar {
            anyhow::bail!("--preview-oracle is a study of the 1-D nmpc: drop --planar");
        }
        crate::preview_oracle::check_names([args.controller.as_str()])?;
    }
    if args.planar {
        let (current, out) = (args.current.as_deref(), args.out.clone());
        let cfg = args.scenario.config()?;
        let (tie, swap) = (args.tie_pads, args.swap);
        return super::planar_run::run(cfg, &args.controller, tie, current, swap, out);
    }
    if args.tie_pads {
        anyhow::bail!("--tie-pads ties the two pads of the planar model: it needs --planar");
    }
    if args.swap {
        anyhow::bail!("--swap exchanges the components of a record pair: it needs --planar");
    }
    let mut cfg = args.scenario.config()?;
    cfg.preview_oracle = args.preview_oracle;
    if let Some(v) = &args.current {
        let [i] = v[..] else {
            anyhow::bail!("--current takes one value (two, one per pad, only with --planar)")
        };
        if args.controller != mre_control::baselines::PASSIVE {
            anyhow::bail!(
                "--current {i} sets the constant current of `--controller passive`; \
                 controller `{}` computes its own current, so --current would be ignored \
                 (drop --current, or use --controller passive)",
                args.controller
            );
        }
        cfg.controllers.passive.current_a = i;
    }
    let scenario = Scenario::new(cfg)?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&args.controller));
    let _out_dir = super::prepare_out_dir(&dir)?;
    super::print_warnings(scenario.warnings());
    let (summary, output) = scenario.run_to_dir(&args.controller, &dir)?;
    // What the run itself found (an untrustworthy result), after the scenario's warnings.
    super::print_warnings(
        &summary.warnings[scenario.warnings().len().min(summary.warnings.len())..],
    );
    out!("{}", summary.table());
    let entry = crate::compare::Entry {
        label: args.controller.clone(),
        summary,
        output,
    };
    crate::html::jobs::run_report(&dir, scenario.config(), &entry)?;
    outln!(
        "wrote {}/summary.json, timeseries.csv, floor_spectra.csv and report.html",
        dir.display()
    );
    Ok(())
}
