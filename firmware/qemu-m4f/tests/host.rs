//! The host twin of the firmware: the same no_std closed loop, built for the host.
//!
//! Without the `std` feature (the same `libm` as on the MCU) its summary, hash included, must
//! be the one committed in `expected-summary.txt`, which `make firmware` also requires of
//! the QEMU run: host and MCU then print the identical hash. With `std` (glibc's maths instead
//! of `libm`, so the last bits differ and the hash with them) every figure must agree with the
//! committed ones within a relative [`STD_TOLERANCE`].

use mre_fw_qemu::{controller, print_summary, run, NoProbe, ELCENTRO};

/// Relative agreement asked of the `std` build on every printed figure (peaks, RMS, stroke,
/// currents): f32 runs whose maths differ in the last bit drift apart by far less.
#[allow(dead_code)]
const STD_TOLERANCE: f64 = 1e-3;

fn summary() -> String {
    let mut ctrl = controller().expect("controller");
    let s = run(&mut ctrl, &ELCENTRO, &mut NoProbe);
    let mut text = String::new();
    print_summary(&mut text, &s).unwrap();
    text
}

fn expected() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/expected-summary.txt"))
        .expect("expected-summary.txt")
}

#[allow(dead_code)]
fn pairs(text: &str) -> Vec<(String, String)> {
    text.split_whitespace()
        .filter_map(|kv| kv.split_once('='))
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

#[cfg(not(feature = "std"))]
#[test]
fn no_std_host_build_prints_the_committed_summary_and_hash() {
    let got = summary();
    print!("{got}");
    assert_eq!(got, expected(), "host summary differs from expected-summary.txt");
}

#[cfg(feature = "std")]
#[test]
fn std_build_agrees_within_the_stated_tolerance() {
    let got = summary();
    print!("{got}");
    let (g, e) = (pairs(&got), pairs(&expected()));
    assert_eq!(g.len(), e.len());
    let mut worst = (0.0f64, String::new());
    for ((kg, vg), (ke, ve)) in g.iter().zip(&e) {
        assert_eq!(kg, ke);
        match (vg.parse::<f64>(), ve.parse::<f64>()) {
            (Ok(a), Ok(b)) if vg.contains('.') => {
                let rel = (a - b).abs() / b.abs().max(1e-12);
                if rel > worst.0 {
                    worst = (rel, kg.clone());
                }
                assert!(rel <= STD_TOLERANCE, "{kg}: std {a} vs no_std {b} (relative {rel:e})");
            }
            _ if kg == "hash" || kg.starts_with("max_iter") || kg == "at_step" => {}
            _ => assert!((vg.parse::<i64>().unwrap() - ve.parse::<i64>().unwrap()).abs() <= 2, "{kg}: {vg} vs {ve}"),
        }
    }
    println!("largest relative difference std vs no_std: {:.2e} ({})", worst.0, worst.1);
}
