//! TOML run configurations, through every check a scenario makes before running (floors,
//! structure, isolator, rolling supports, plausibility, RK4 stability, step bound): no panic,
//! bounded allocation. The run itself is not started.
#![no_main]
use libfuzzer_sys::fuzz_target;
use mre_sim::config::Config;
use mre_sim::record::GroundMotion;
use mre_sim::scenario::Scenario;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(cfg) = Config::from_toml_named(text, "fuzz.toml") else {
        return;
    };
    let record = match GroundMotion::new("fuzz", 0.01, vec![0.0, 0.5, -1.0, 0.25, 0.0], "fuzz") {
        Ok(r) => r,
        Err(e) => panic!("fixed record refused: {e}"),
    };
    if let Ok(sc) = Scenario::with_record(cfg, record) {
        assert!(sc.duration().is_finite() && sc.duration() > 0.0);
        assert!(mre_sim::sim::plant_steps(sc.duration(), &sc.config().sim).is_ok());
        let _ = sc.first_periods();
    }
});
