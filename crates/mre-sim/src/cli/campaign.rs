//! `mre-sim campaign`: synthesise the bench-test campaign (DESIGN §5.2) into a directory.

use std::path::PathBuf;

use anyhow::Context as _;
use mre_model::IsolatorParams;

use mre_fit::campaign::{generate, read_params_file, CampaignSettings, PRESETS};

/// Synthesise bench tests (tests.csv), the inverse-model data (inverse.csv) and campaign.json.
#[derive(Debug, clap::Args)]
pub struct CampaignArgs {
    /// Output directory (created if needed).
    #[arg(long)]
    pub out: PathBuf,
    /// Random seed (ChaCha8): same seed, same files.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Isolator parameters: params.json (from `identify`) or a TOML config with an
    /// `[isolator]` table. Default: the article's values.
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Force noise, relative to each test's force amplitude.
    #[arg(long, default_value_t = 0.015, allow_negative_numbers = true)]
    pub noise: f64,
    /// Campaign settings as TOML (fields of `CampaignSettings`); `--noise` overrides its noise.
    /// Fields the file leaves out take the `--preset`'s values, or the article preset's
    /// without `--preset` (so older settings files give the same campaign as before).
    #[arg(long)]
    pub settings: Option<PathBuf>,
    /// Preset: `wide` (the default: strokes to 15 mm, velocities to 0.35 m/s, stepped and
    /// swept currents, broadband tests, a test set; 120 tests, 72,000 rows) or `article`
    /// (DESIGN §5.2: 94 tests, 66,060 + 7,540 rows).
    #[arg(long)]
    pub preset: Option<String>,
}

/// The settings of `preset` with the fields of the TOML text `text` (from `path`) on top.
fn settings_from(
    preset: &CampaignSettings,
    text: &str,
    path: &std::path::Path,
) -> anyhow::Result<CampaignSettings> {
    let over: toml::Table =
        toml::from_str(text).with_context(|| format!("{}: campaign settings", path.display()))?;
    let mut base = toml::Table::try_from(preset).context("campaign preset as TOML")?;
    for (k, v) in over {
        base.insert(k, v);
    }
    toml::Value::Table(base)
        .try_into::<CampaignSettings>()
        .with_context(|| format!("{}: campaign settings", path.display()))
}

/// Runs the subcommand.
pub fn run(args: &CampaignArgs) -> anyhow::Result<()> {
    let preset_name = args
        .preset
        .as_deref()
        .unwrap_or(if args.settings.is_some() {
            "article"
        } else {
            "wide"
        });
    let preset = CampaignSettings::preset(preset_name).with_context(|| {
        format!(
            "unknown campaign preset `{preset_name}` (presets: {})",
            PRESETS.join(", ")
        )
    })?;
    let mut settings = match &args.settings {
        Some(p) => {
            let text = std::fs::read_to_string(p).with_context(|| format!("{}", p.display()))?;
            settings_from(&preset, &text, p)?
        }
        None => preset,
    };
    settings.noise = args.noise;
    let params = match &args.params {
        Some(p) => read_params_file(p)?,
        None => IsolatorParams::default(),
    };
    let t0 = std::time::Instant::now();
    let c = generate(&settings, &params, args.seed)?;
    c.write(&args.out)?;
    let samples: usize = c.tests.iter().map(|t| t.len()).sum();
    let sm = c.summary();
    outln!(
        "campaign ({preset_name}{}): {} tests ({} train, {} validation, {} test), {} samples -> {}/tests.csv; {} rows ({} train + {} validation + {} test) -> {}/inverse.csv; manifest campaign.json ({:.2} s)",
        if args.settings.is_some() { " + settings file" } else { "" },
        sm.tests[0],
        sm.tests[1],
        sm.tests[2],
        sm.tests[3],
        samples,
        args.out.display(),
        sm.rows[0],
        sm.rows[1],
        sm.rows[2],
        sm.rows[3],
        args.out.display(),
        t0.elapsed().as_secs_f64()
    );
    outln!(
        "ranges: |x| ≤ {:.2} mm, |v| ≤ {:.3} m/s, I in [{:.2}, {:.2}] A, |F| ≤ {:.0} N",
        1e3 * sm.max_abs_deflection_m,
        sm.max_abs_velocity_mps,
        sm.current_a[0],
        sm.current_a[1],
        sm.max_abs_force_n
    );
    for n in c.notes() {
        outln!("note: {n}");
    }
    Ok(())
}
