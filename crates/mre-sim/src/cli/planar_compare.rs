//! `mre-sim compare --planar` and `suite --planar`: the pad laws on record pairs against the
//! fixed base and the per-index best constant pair (DESIGN §14); each writes `table.md` and
//! prints it.

use std::path::Path;

use crate::config::Config;
use crate::planar_compare::{default_laws, run_case, DEFAULT_CONTROLLERS};
use crate::record_pair::PAIRS;

fn names(given: &[String]) -> Vec<String> {
    if given.is_empty() {
        DEFAULT_CONTROLLERS.iter().map(|s| s.to_string()).collect()
    } else {
        given.to_vec()
    }
}

fn write(out: &Path, text: &str) -> anyhow::Result<()> {
    let path = out.join("table.md");
    std::fs::write(&path, text).map_err(|e| crate::error::Error::write(&path, e))?;
    outln!("wrote {}", path.display());
    Ok(())
}

/// `compare --planar`: one pair (the configuration's record, a pair name or a single record
/// along x) with every default pad law per pad and tied.
pub fn compare(cfg: &Config, out: &Path) -> anyhow::Result<()> {
    let laws = default_laws(&names(&[]))?;
    crate::planar_report::PlanarScenario::new(cfg.clone(), mre_model::planar::Plan::default())?;
    let _out_dir = super::prepare_out_dir(out)?;
    let case = run_case(cfg, None, &laws)?;
    let text = format!("# compare --planar\n\n{}", case.table());
    out!("{text}");
    write(out, &text)
}

/// `suite --planar`: the four bundled pairs (or `--records`, pair names) × the levels.
pub fn suite(
    cfg: &Config,
    records: &[String],
    levels_g: &[f64],
    controllers: &[String],
    out: &Path,
) -> anyhow::Result<()> {
    let pairs: Vec<String> = if records.is_empty() {
        PAIRS.iter().map(|p| p.name.to_string()).collect()
    } else {
        records.to_vec()
    };
    if let Some(bad) = pairs.iter().find(|p| crate::record_pair::find(p).is_none()) {
        anyhow::bail!(
            "suite --planar runs record pairs; `{bad}` is not one (known: {})",
            crate::record_pair::known_names()
        );
    }
    let laws = default_laws(&names(controllers))?;
    let _out_dir = super::prepare_out_dir(out)?;
    let cases = crate::planar_suite::run(cfg, &pairs, levels_g, &laws, |c| {
        eprintln!("suite --planar: {c}");
    })?;
    let text = crate::planar_suite::report(&cases, levels_g);
    out!("{}", crate::planar_suite::held_out_table(&cases, levels_g));
    write(out, &text)
}
