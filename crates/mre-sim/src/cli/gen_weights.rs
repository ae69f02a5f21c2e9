//! `mre-sim gen-weights`: writes the shipped network as Rust constants from its JSON file.

use std::path::PathBuf;

use anyhow::Context;
use mre_control::nn::NnWeights;
use sha2::{Digest, Sha256};

use mre_fit::train::codegen::default_weights_source;

/// Arguments of `mre-sim gen-weights`.
#[derive(Debug, clap::Args)]
pub struct GenWeightsArgs {
    /// Weights file (JSON) of a 4-50-1 network.
    #[arg(long, default_value = "data/nn_inverse.json")]
    pub weights: PathBuf,
    /// Rust file to write.
    #[arg(long, default_value = "crates/mre-control/src/nn/default_weights.rs")]
    pub out: PathBuf,
}

/// Runs `mre-sim gen-weights`.
pub fn run(args: &GenWeightsArgs) -> anyhow::Result<()> {
    let bytes = std::fs::read(&args.weights)
        .with_context(|| format!("cannot read {}", args.weights.display()))?;
    let text = std::str::from_utf8(&bytes)
        .with_context(|| format!("{} is not UTF-8 text", args.weights.display()))?;
    let w = NnWeights::from_json_str(text)
        .with_context(|| format!("cannot load {}", args.weights.display()))?;
    let src = default_weights_source(
        &w,
        &args.weights.display().to_string(),
        &format!("{:x}", Sha256::digest(&bytes)),
    )?;
    std::fs::write(&args.out, src)
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    outln!(
        "wrote {} from {}",
        args.out.display(),
        args.weights.display()
    );
    Ok(())
}
