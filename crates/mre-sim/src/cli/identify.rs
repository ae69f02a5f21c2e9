//! `mre-sim identify`: identification of the isolator parameters (DESIGN §5.4): bounded
//! linear least squares by default, the article's hybrid GA + LM with `--method hga`.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context as _;
use mre_model::isolator::PARAM_NAMES;
use mre_model::IsolatorParams;

use mre_fit::campaign::read_tests_csv;
use mre_fit::identify::{identify, Bounds, IdentifyMethod, IdentifySettings};

/// Identify the eight isolator parameters from bench tests (tests.csv format).
#[derive(Debug, clap::Args)]
pub struct IdentifyArgs {
    /// Test data: columns test_id, time_s, displacement_m, [velocity_mps], current_a, force_n.
    #[arg(long)]
    pub data: PathBuf,
    /// Output params.json (parameters, std_error, report).
    #[arg(long)]
    pub out: PathBuf,
    /// Method: `linear` (bounded linear least squares, exact) or `hga` (the article's hybrid
    /// genetic algorithm + Levenberg–Marquardt).
    #[arg(long, default_value_t = IdentifyMethod::default())]
    pub method: IdentifyMethod,
    /// GA seed (method hga).
    #[arg(long, default_value_t = mre_fit::identify::DEFAULT_SEED)]
    pub seed: u64,
    /// Parameter bounds as TOML, `name = [lo, hi]` (SI): the GA's box, the linear fit's
    /// constraint; default: see `identify::Bounds`.
    #[arg(long)]
    pub bounds: Option<PathBuf>,
    /// GA population (method hga).
    #[arg(long)]
    pub population: Option<usize>,
    /// GA generations (method hga).
    #[arg(long)]
    pub generations: Option<usize>,
    /// Estimate velocity from displacement for every test, ignoring a velocity column.
    #[arg(long)]
    pub estimate_velocity: bool,
    /// Half-window (samples) of the velocity estimate; default: chosen per test.
    #[arg(long)]
    pub velocity_window: Option<usize>,
}

/// Runs the subcommand.
pub fn run(args: &IdentifyArgs) -> anyhow::Result<()> {
    let t0 = std::time::Instant::now();
    let tests = read_tests_csv(&args.data)?;
    let t_read = t0.elapsed();
    let mut s = IdentifySettings {
        method: args.method,
        ..IdentifySettings::default()
    };
    if let Some(p) = &args.bounds {
        s.bounds = Bounds::read(p)?;
    }
    if let Some(n) = args.population {
        s.ga.population = n;
    }
    if let Some(n) = args.generations {
        s.ga.generations = n;
    }
    s.estimate_velocity = args.estimate_velocity;
    s.velocity.half_window = args.velocity_window;
    let t1 = std::time::Instant::now();
    let id = identify(&tests, &s, args.seed)
        .with_context(|| format!("identification from {}", args.data.display()))?;
    let t_fit = t1.elapsed();
    let r = &id.result;
    let json = serde_json::to_string_pretty(r)?;
    std::fs::write(&args.out, json + "\n").with_context(|| format!("{}", args.out.display()))?;

    // Written at the end in one go: a closed pipe is an error, not a panic.
    let mut out = String::new();
    let article = IsolatorParams::<f64>::default().to_array();
    let (p, se) = (r.params.to_array(), r.std_error.to_array());
    let _ = writeln!(
        out,
        "{:<8} {:>14} {:>12} {:>8} {:>14} {:>8}",
        "param", "value (SI)", "std error", "rel SE", "article", "ratio"
    );
    for k in 0..8 {
        let _ = writeln!(
            out,
            "{:<8} {:>14.6e} {:>12.3e} {:>7.2}% {:>14.6e} {:>8.4}",
            PARAM_NAMES[k],
            p[k],
            se[k],
            100.0 * se[k] / p[k].abs().max(f64::MIN_POSITIVE),
            article[k],
            p[k] / article[k]
        );
    }
    let rep = &r.report;
    match (&rep.hga, &rep.linear) {
        (Some(h), _) => {
            let _ = writeln!(
                out,
                "method hga: J = {:.4e} (GA alone {:.4e}, linear LS {:.4e}); LM {} iterations ({:?}); LM vs linear LS: {:.2e} relative",
                rep.j, h.j_ga, rep.j_linear, h.lm_iterations, h.lm_status, h.lm_vs_linear_rel
            );
            if !h.outside_bounds.is_empty() {
                let _ = writeln!(
                    out,
                    "warning: outside the GA box: {}",
                    h.outside_bounds.join(", ")
                );
            }
        }
        (None, Some(l)) => {
            let _ = writeln!(
                out,
                "method linear: J = {:.4e} (unconstrained {:.4e}); {} active-set iterations; at a bound: {}",
                rep.j,
                rep.j_linear,
                l.active_set_iterations,
                if l.at_bounds.is_empty() {
                    "none".to_string()
                } else {
                    l.at_bounds.join(", ")
                }
            );
        }
        (None, None) => {}
    }
    let _ = writeln!(
        out,
        "force error over {} samples: RMS {:.3} N, peak {:.3} N, worst test peak {:.2} %; residual σ {:.3} N",
        rep.samples,
        rep.rms_error_n,
        rep.peak_abs_error_n,
        100.0 * rep.peak_rel_error,
        rep.sigma_n
    );
    let _ = writeln!(
        out,
        "{:<10} {:>7} {:>11} {:>11} {:>9} {:>10}  velocity",
        "test", "samples", "peak F (N)", "peak e (N)", "peak e %", "RMS e (N)"
    );
    for t in &rep.tests {
        let _ = writeln!(
            out,
            "{:<10} {:>7} {:>11.2} {:>11.3} {:>8.2}% {:>10.3}  {:?}",
            t.id,
            t.samples,
            t.peak_force_n,
            t.peak_abs_error_n,
            100.0 * t.peak_rel_error,
            t.rms_error_n,
            t.velocity
        );
    }
    let _ = writeln!(
        out,
        "time: read {:.3} s, identify {:.3} s ({}), total {:.3} s -> {}",
        t_read.as_secs_f64(),
        t_fit.as_secs_f64(),
        rep.hga
            .as_ref()
            .map_or("linear least squares".to_string(), |h| format!(
                "GA {} evaluations",
                h.ga_evaluations
            )),
        t0.elapsed().as_secs_f64(),
        args.out.display()
    );
    super::stdout_write(format_args!("{out}"))?;
    Ok(())
}
