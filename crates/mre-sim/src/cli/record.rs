//! `mre-sim record NAME`: a record's intensity (PGA, PGV, Arias, duration, dt) and its
//! 5 %-damped pseudo-acceleration spectrum (CSV + SVG), with the cabinet's periods marked.

use std::io::Write as _;
use std::path::PathBuf;

use anyhow::Context as _;

use crate::config::Config;
use crate::intensity::{intensity, log_periods, spectrum};
use crate::plots::{save_figure, Panel, Series};
use crate::scenario::Scenario;

/// `mre-sim record`.
#[derive(Debug, clap::Args)]
pub struct RecordArgs {
    /// A bundled record (`elcentro`, `corralitos-000`, …) or a path to a .AT2 / .csv file.
    pub name: String,
    /// Output folder for `spectrum.csv` and `spectrum.svg` (default `out/record-<name>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Configuration whose structure's periods are marked (default the reference cabinet).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Damping ratio of the spectrum (–).
    #[arg(long, default_value_t = 0.05, allow_negative_numbers = true)]
    pub damping: f64,
}

/// Runs `mre-sim record`.
pub fn run(args: &RecordArgs) -> anyhow::Result<()> {
    if !(args.damping.is_finite() && args.damping > 0.0 && args.damping < 1.0) {
        anyhow::bail!("--damping {} must be a ratio in (0, 1)", args.damping);
    }
    let mut cfg = match &args.config {
        Some(p) => Config::read(p)?,
        None => Config::default(),
    };
    cfg.record.name = args.name.clone();
    let sc = Scenario::new(cfg)?;
    let g = sc.record();
    let i = intensity(g);
    let out = args.out.clone().unwrap_or_else(|| {
        let stem = std::path::Path::new(&g.name)
            .file_name()
            .map_or_else(|| "record".into(), |s| s.to_string_lossy().into_owned());
        PathBuf::from("out").join(format!("record-{stem}"))
    });
    let _out_dir = super::prepare_out_dir(&out)?;
    let periods = log_periods(0.02, 5.0, 200);
    let psa = spectrum(g, &periods, args.damping);
    let csv_path = out.join("spectrum.csv");
    let mut w = std::io::BufWriter::new(
        std::fs::File::create(&csv_path)
            .with_context(|| format!("cannot write {}", csv_path.display()))?,
    );
    writeln!(w, "period_s,psa_mps2,psa_g")?;
    for (t, a) in periods.iter().zip(&psa) {
        writeln!(w, "{t:e},{a:e},{:e}", a / mre_model::G)?;
    }
    w.flush()
        .with_context(|| format!("cannot write {}", csv_path.display()))?;
    let fp = sc.first_periods()?;
    let top = psa.iter().fold(0.0_f64, |m, v| m.max(*v)) * 1.05;
    let marks = [
        ("fixed-base T1", fp.fixed_base_s),
        ("isolated T1 at 0 A", fp.isolated_0a_s),
        ("isolated T1 at i_max", fp.isolated_imax_s),
    ];
    let mark_x: Vec<[f64; 2]> = marks.iter().map(|(_, t)| [*t, *t]).collect();
    let mark_y = [0.0, top];
    let mut series = vec![Series {
        label: "PSA",
        x: &periods,
        y: &psa,
    }];
    for ((label, _), x) in marks.iter().zip(&mark_x) {
        series.push(Series {
            label,
            x,
            y: &mark_y,
        });
    }
    let svg = out.join("spectrum.svg");
    save_figure(
        &svg,
        &format!(
            "{}: {:.0} %-damped pseudo-acceleration spectrum",
            g.name,
            args.damping * 100.0
        ),
        &[Panel {
            title: g.source.clone(),
            x_label: "period T (s)".into(),
            y_label: "PSA (m/s²)".into(),
            series,
            log_x: true,
            log_y: false,
        }],
        1,
    )?;
    outln!("record {} ({})", g.name, g.source);
    outln!(
        "  PGA        {:.4} g ({:.3} m/s2)",
        i.pga_g,
        i.pga_g * mre_model::G
    );
    outln!("  PGV        {:.4} m/s", i.pgv_mps);
    outln!("  Arias      {:.4} m/s", i.arias_mps);
    outln!(
        "  duration   {:.3} s, dt {} s, {} points",
        i.duration_s,
        i.dt_s,
        i.points
    );
    outln!(
        "  periods    fixed base {:.3} s, isolated {:.3} s (0 A) / {:.3} s (i_max)",
        fp.fixed_base_s,
        fp.isolated_0a_s,
        fp.isolated_imax_s
    );
    outln!("wrote {} and {}", csv_path.display(), svg.display());
    Ok(())
}
