//! Two-column CSV records: no panic, bounded allocation, and an accepted record is valid.
#![no_main]
use libfuzzer_sys::fuzz_target;
use mre_sim::record::GroundMotion;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(g) = GroundMotion::from_csv_str(text, "fuzz.csv") {
        assert!(g.dt.is_finite() && g.dt > 0.0, "dt {}", g.dt);
        assert!(g.accel.len() >= 2);
        assert!(g.accel.iter().all(|a| a.is_finite()));
    }
});
