//! The host twin of the firmware: the same no_std closed loop, built for the host.
//!
//! Without the `std` feature (the same `libm` as on the MCU) its summary, hash included, must
//! be the one committed in `expected-summary.txt`, which `make firmware` also requires of
//! the QEMU run: host and MCU then print the identical hash. With `std` (the platform's maths
//! instead of `libm`: the last bits differ, and the hash with them) every printed figure must
//! agree with the committed ones within a relative `STD_TOLERANCE`.

use mre_fw_qemu::{controller, print_summary, run, NoProbe, ELCENTRO};

/// Relative agreement asked of the `std` build on every printed figure (peaks, RMS, stroke,
/// currents); the counts may differ by `STD_COUNT_SLACK`.
#[cfg(feature = "std")]
const STD_TOLERANCE: f64 = 1e-3;
#[cfg(feature = "std")]
const STD_COUNT_SLACK: i64 = 3;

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

#[cfg(not(feature = "std"))]
#[test]
fn no_std_host_build_prints_the_committed_summary_and_hash() {
    let got = summary();
    print!("{got}");
    assert_eq!(
        got,
        expected(),
        "host summary differs from expected-summary.txt"
    );
}

#[cfg(feature = "std")]
#[test]
fn std_build_agrees_within_the_stated_tolerance() {
    fn pairs(text: &str) -> Vec<(String, String)> {
        text.split_whitespace()
            .filter_map(|kv| kv.split_once('='))
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect()
    }
    let got = summary();
    print!("{got}");
    let (g, e) = (pairs(&got), pairs(&expected()));
    assert_eq!(g.len(), e.len());
    let mut worst = (0.0f64, String::new());
    for ((kg, vg), (ke, ve)) in g.iter().zip(&e) {
        assert_eq!(kg, ke);
        if kg == "hash" || kg == "record" || kg == "controller" || kg == "at_step" {
            continue;
        }
        if vg.contains('.') {
            let (a, b): (f64, f64) = (vg.parse().unwrap(), ve.parse().unwrap());
            let rel = (a - b).abs() / b.abs().max(1e-12);
            if rel > worst.0 {
                worst = (rel, kg.clone());
            }
            assert!(
                rel <= STD_TOLERANCE,
                "{kg}: std {a} vs no_std {b} (relative {rel:e})"
            );
        } else {
            let (a, b): (i64, i64) = (vg.parse().unwrap(), ve.parse().unwrap());
            assert!(
                (a - b).abs() <= STD_COUNT_SLACK,
                "{kg}: std {a} vs no_std {b}"
            );
        }
    }
    println!(
        "std vs no_std: largest relative difference {:.2e} ({})",
        worst.0, worst.1
    );
}
