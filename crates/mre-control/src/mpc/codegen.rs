//! Source of [`super::default_setup`]: the MPC's setup for the default settings and the
//! reference cabinet, condensed and inverted on the host in `f64`, written as `f32` constants
//! (shortest round-trip decimals) for firmware. Run by
//! `cargo run -p mre-control --example gen-mpc-setup`; the test `mpc_default_setup` checks
//! that the committed file is what this writes.

use std::fmt::Write as _;

use mre_model::{BaseCondition, ShearBuilding};
use nalgebra::SMatrix;

use super::prediction::{OutputWeights, Prediction};
use super::settings::{MpcError, MpcSettings};

/// Horizon of the generated setup.
pub const HORIZON: usize = 20;

fn mat<const R: usize, const C: usize>(o: &mut String, m: &SMatrix<f64, R, C>, indent: &str) {
    o.push_str("SMatrix::from_array_storage(ArrayStorage([\n");
    for j in 0..C {
        let _ = write!(o, "{indent}    [");
        for i in 0..R {
            let sep = if i + 1 < R { ", " } else { "" };
            let _ = write!(o, "{:?}{sep}", m[(i, j)] as f32);
        }
        o.push_str("],\n");
    }
    let _ = write!(o, "{indent}]))");
}

/// The generated module's text.
pub fn default_setup_source() -> Result<String, MpcError> {
    let settings = MpcSettings::default();
    let building = ShearBuilding::<f64, 3>::cabinet();
    let ss = building.state_space::<6>(BaseCondition::Isolated)?;
    let model = mre_model::zoh(&ss, settings.ts)?;
    let pred =
        Prediction::<f64, 3, 6, HORIZON>::new(model, OutputWeights::from_settings(&settings));
    let minv = nalgebra::Cholesky::new(pred.h)
        .ok_or(MpcError::NotPositiveDefinite)?
        .inverse();
    let w = OutputWeights::<f32>::from_settings(&settings);
    let m = &pred.model;
    let mut o = String::new();
    o.push_str(
        "//! The MPC's setup for the default settings (`MpcSettings::default()`, N = 20) and the\n\
         //! reference cabinet (`ShearBuilding::cabinet()`, isolated), as `f32` constants for\n\
         //! firmware: the condensed prediction and the inverse Hessian, computed on the host in\n\
         //! `f64` and rounded once. GENERATED, do not edit: run\n\
         //! `cargo run -p mre-control --example gen-mpc-setup > crates/mre-control/src/mpc/default_setup.rs`\n\
         //! (test `mpc_default_setup` checks it is current).\n\
         //!\n\
         //! With these in flash, [`StaticFixedMpc`](super::StaticFixedMpc) is built by\n\
         //! [`Mpc::from_parts`](super::Mpc::from_parts) without condensing or factorising anything.\n\
         #![allow(clippy::excessive_precision, clippy::unreadable_literal)]\n\n\
         use nalgebra::{ArrayStorage, SMatrix};\n\n\
         use super::prediction::{OutputWeights, Prediction};\n\
         use mre_model::Discrete;\n\n",
    );
    o.push_str("/// The condensed prediction (f32, N = 20).\n#[rustfmt::skip]\npub static PREDICTION_F32: Prediction<f32, 3, 6, 20> = Prediction {\n");
    o.push_str("    model: Discrete {\n");
    let _ = writeln!(o, "        ts: {:?},", m.ts as f32);
    for (name, v) in [("ad", None), ("bd", Some(&m.bd)), ("ed", Some(&m.ed))] {
        let _ = write!(o, "        {name}: ");
        match v {
            None => mat(&mut o, &m.ad, "        "),
            Some(v) => mat(&mut o, v, "        "),
        }
        o.push_str(",\n");
    }
    o.push_str("        ca: ");
    mat(&mut o, &m.ca, "        ");
    o.push_str(",\n        da: ");
    mat(&mut o, &m.da, "        ");
    o.push_str(",\n    },\n");
    let _ = writeln!(
        o,
        "    weights: OutputWeights {{ deflection: {:?}, drift: {:?}, velocity: {:?}, accel: {:?}, force: {:?}, rate: {:?} }},",
        w.deflection, w.drift, w.velocity, w.accel, w.force, w.rate
    );
    o.push_str("    h: ");
    mat(&mut o, &pred.h, "    ");
    o.push_str(",\n    fz: ");
    mat(&mut o, &pred.fz, "    ");
    o.push_str(",\n    fw: ");
    mat(&mut o, &pred.fw, "    ");
    let _ = writeln!(o, ",\n    fu0: {:?},\n}};\n", pred.fu0 as f32);
    o.push_str("/// The inverse Hessian `H⁻¹` (f32, N = 20), for `FixedQp::from_inverse`.\n#[rustfmt::skip]\npub static HESSIAN_INV_F32: SMatrix<f32, 20, 20> = ");
    mat(&mut o, &minv, "");
    o.push_str(";\n");
    Ok(o)
}
