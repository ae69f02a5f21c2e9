//! The objective keys `[controllers.nmpc]` and `[controllers.planar_nmpc]` share
//! (`mre_control::nmpc::objective`): the same TOML keys in both sections, each section's own
//! defaults kept when a table sets some keys, errors naming the section's key, and the scaled
//! weights equal to their formulas.

use mre_control::nmpc::{NmpcSettings, ObjectiveSettings};
use mre_control::planar::PlanarNmpcSettings;
use mre_control::registry::ControllersConfig;

/// The shared keys, as TOML names.
const SHARED: [&str; 17] = [
    "ts",
    "substeps",
    "accel_ref",
    "weight_accel",
    "rate_ref_a",
    "weight_rate",
    "current_ref_a",
    "weight_current",
    "stroke_soft_m",
    "stroke_ref_m",
    "weight_stroke",
    "du_max_a",
    "preview",
    "preview_tau_s",
    "max_iter",
    "weight_peak",
    "peak_power",
];

fn keys<S: serde::Serialize>(s: &S) -> Vec<String> {
    match serde_json::to_value(s).unwrap() {
        serde_json::Value::Object(m) => m.keys().cloned().collect(),
        v => panic!("not a table: {v}"),
    }
}

/// Both sections serialise every shared key, and the planar one nothing but those and
/// `weight_yaw` (the 1-D terminal/hardening keys are not planar keys).
#[test]
fn both_sections_have_the_shared_keys() {
    let one_d = keys(&NmpcSettings::default());
    let mut planar = keys(&PlanarNmpcSettings::default());
    for k in SHARED {
        assert!(one_d.iter().any(|x| x == k), "nmpc lacks {k}");
    }
    planar.sort();
    let mut want: Vec<String> = SHARED.iter().map(|k| k.to_string()).collect();
    want.push("weight_yaw".into());
    want.sort();
    assert_eq!(planar, want);
}

/// The shared defaults are the 1-D nmpc's in both sections but for the planar `weight_peak`
/// (2), and that default holds when the table sets other keys (it would not with the shared
/// struct under `#[serde(flatten)]`, whose own default would apply).
#[test]
fn each_section_keeps_its_defaults_when_some_keys_are_set() {
    let d1 = NmpcSettings::default().objective();
    let dp = PlanarNmpcSettings::default().objective();
    assert_eq!(d1, ObjectiveSettings::default());
    assert_eq!(
        dp,
        ObjectiveSettings {
            weight_peak: 2.0,
            ..ObjectiveSettings::default()
        }
    );
    let text = "[nmpc]\nweight_rate = 3\npreview = \"zero\"\n\
                [planar_nmpc]\nweight_rate = 4\nweight_yaw = 0.5\n";
    let cfg: ControllersConfig = toml::from_str(text).unwrap();
    assert_eq!(cfg.nmpc.weight_rate, 3.0);
    assert_eq!(cfg.nmpc.preview, mre_control::nmpc::NmpcPreview::Zero);
    assert_eq!(cfg.nmpc.weight_peak, 0.0);
    assert_eq!(cfg.planar_nmpc.weight_rate, 4.0);
    assert_eq!(cfg.planar_nmpc.weight_yaw, 0.5);
    assert_eq!(cfg.planar_nmpc.weight_peak, 2.0);
    assert_eq!(cfg.planar_nmpc.substeps, 5);
}

/// An unknown key is refused in both sections, at its own line, with the expected keys
/// listed (`deny_unknown_fields` on the flat struct).
#[test]
fn unknown_keys_are_refused_at_their_line() {
    for (table, own) in [("nmpc", "weight_terminal"), ("planar_nmpc", "weight_yaw")] {
        let text = format!("[{table}]\nweight_rate = 1.0\nbogus = 1\n");
        let e = toml::from_str::<ControllersConfig>(&text)
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 3"), "{e}");
        assert!(e.contains("unknown field `bogus`"), "{e}");
        assert!(e.contains(own) && e.contains("weight_rate"), "{e}");
    }
}

/// Every shared key out of its range is refused in both sections, the error naming the
/// section's key (and not the other section's).
#[test]
fn a_bad_shared_key_is_named_with_its_section() {
    let bad = [
        ("ts", "0.0"),
        ("substeps", "0"),
        ("accel_ref", "-1.0"),
        ("weight_accel", "-1.0"),
        ("rate_ref_a", "nan"),
        ("weight_rate", "-2.0"),
        ("current_ref_a", "0.0"),
        ("weight_current", "0.0"),
        ("stroke_soft_m", "-1e-3"),
        ("stroke_ref_m", "inf"),
        ("weight_stroke", "-10.0"),
        ("du_max_a", "0.0"),
        ("preview_tau_s", "0.0"),
        ("weight_peak", "nan"),
        ("peak_power", "3"),
    ];
    for (key, value) in bad {
        let text = format!("[nmpc]\n{key} = {value}\n[planar_nmpc]\n{key} = {value}\n");
        let cfg: ControllersConfig = toml::from_str(&text).unwrap();
        let e1 = cfg.nmpc.validate().unwrap_err().to_string();
        let ep = cfg.planar_nmpc.validate().unwrap_err().to_string();
        assert!(e1.contains(&format!("nmpc {key}")), "{e1}");
        assert!(!e1.contains("planar_nmpc"), "{e1}");
        assert!(ep.contains(&format!("planar_nmpc {key}")), "{ep}");
    }
    // The substeps' ranges are each prediction's own.
    let mut planar = PlanarNmpcSettings {
        substeps: 21,
        ..Default::default()
    };
    let e = planar.validate().unwrap_err().to_string();
    assert!(e.contains("planar_nmpc substeps (1 to 20)"), "{e}");
    planar.substeps = 20;
    planar.validate().unwrap();
    let mut one_d = NmpcSettings {
        substeps: 21,
        ..Default::default()
    };
    one_d.validate().unwrap();
    one_d.substeps = 51;
    let e = one_d.validate().unwrap_err().to_string();
    assert!(e.contains("nmpc substeps (1 to 50)"), "{e}");
}

/// The scaled weights are the weights over their references squared.
#[test]
fn the_scaled_weights_are_their_formulas() {
    let o = ObjectiveSettings {
        weight_rate: 3.0,
        rate_ref_a: 0.5,
        weight_current: 0.2,
        current_ref_a: 4.0,
        weight_stroke: 7.0,
        stroke_ref_m: 2e-3,
        stroke_soft_m: 4e-3,
        du_max_a: 1.5,
        weight_peak: 2.5,
        ..ObjectiveSettings::default()
    };
    let w = o.scaled::<f64>();
    assert_eq!(w.rate, 12.0);
    assert_eq!(w.cur, 0.2 / 16.0);
    assert!((w.stroke - 7.0 / 4e-6).abs() <= 1e-9 * w.stroke);
    assert_eq!((w.stroke_soft, w.du_max, w.peak), (4e-3, 1.5, 2.5));
    let w32 = o.scaled::<f32>();
    assert_eq!(w32.rate, 12.0f32);
    assert_eq!(w32.cur, (0.2f64 / 16.0) as f32);
}
