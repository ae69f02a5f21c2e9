//! `mre-sim campaign`: synthesise the bench-test campaign (DESIGN §5.2) into a directory.

use std::path::PathBuf;

use anyhow::Context as _;
use mre_model::IsolatorParams;

use mre_fit::campaign::{generate, read_params_file, CampaignSettings};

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
    #[arg(long)]
    pub settings: Option<PathBuf>,
}

/// Runs the subcommand.
pub fn run(args: &CampaignArgs) -> anyhow::Result<()> {
    let mut settings = match &args.settings {
        Some(p) => {
            let text = std::fs::read_to_string(p).with_context(|| format!("{}", p.display()))?;
            toml::from_str::<CampaignSettings>(&text)
                .with_context(|| format!("{}: campaign settings", p.display()))?
        }
        None => CampaignSettings::default(),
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
    outln!(
        "campaign: {} tests, {} samples -> {}/tests.csv; {} rows ({} train + {} validation) -> {}/inverse.csv; manifest campaign.json ({:.2} s)",
        c.tests.len(),
        samples,
        args.out.display(),
        c.inverse.len(),
        c.train().len(),
        c.validation().len(),
        args.out.display(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
