//! PEER AT2 records: no panic, bounded allocation, and an accepted record is valid.
#![no_main]
use libfuzzer_sys::fuzz_target;
use mre_sim::record::GroundMotion;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(g) = GroundMotion::from_at2_str(text, "fuzz.AT2") {
        assert!(g.dt.is_finite() && g.dt > 0.0, "dt {}", g.dt);
        assert!(!g.accel.is_empty());
        assert!(g.accel.iter().all(|a| a.is_finite()));
        assert!(g.accel.len() <= mre_sim::limits::MAX_RECORD_SAMPLES);
    }
});
