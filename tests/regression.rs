//! The passive and fixed-base figures of the default record must not move when controller code
//! changes: they are compared with stored values (`data/regression_default.json`).
//!
//! To re-bless after a deliberate change of the plant or the record: `MRE_BLESS=1 cargo test -p mre-tests --test regression`,
//! and say why in the commit message.

use mre_sim::config::Config;
use mre_sim::report::Summary;
use mre_sim::scenario::Scenario;

const STORED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/regression_default.json");

fn figures(s: &Summary) -> Vec<f64> {
    let mut v = Vec::new();
    v.extend(&s.peak_abs_accel_mps2);
    v.extend(&s.rms_abs_accel_mps2);
    v.extend(&s.peak_rel_disp_m);
    v.extend(&s.peak_drift_m);
    v.extend(s.peak_isolator_stroke_m);
    v
}

fn current() -> serde_json::Value {
    let mut out = serde_json::Map::new();
    for (label, ctl, current) in [
        ("fixed-base", "fixed-base", 0.0),
        ("passive-0A", "passive", 0.0),
        ("passive-2A", "passive", 2.0),
    ] {
        let mut cfg = Config::default();
        cfg.controllers.passive.current_a = current;
        let (s, _) = Scenario::new(cfg).unwrap().run(ctl).unwrap();
        out.insert(label.into(), serde_json::json!(figures(&s)));
    }
    serde_json::Value::Object(out)
}

#[test]
fn passive_and_fixed_base_figures_are_unchanged() {
    let now = current();
    if std::env::var_os("MRE_BLESS").is_some() {
        std::fs::write(STORED, serde_json::to_string_pretty(&now).unwrap() + "\n").unwrap();
        return;
    }
    let stored: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(STORED).unwrap()).unwrap();
    for (label, vals) in stored.as_object().unwrap() {
        let a = vals.as_array().unwrap();
        let b = now[label].as_array().unwrap();
        assert_eq!(a.len(), b.len(), "{label}");
        for (k, (x, y)) in a.iter().zip(b).enumerate() {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!(
                (x - y).abs() <= 1e-9 * x.abs().max(1e-12),
                "{label} figure {k}: stored {x}, now {y}"
            );
        }
    }
}
