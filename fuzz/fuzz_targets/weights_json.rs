//! Neural-network weights JSON: no panic, bounded allocation; an accepted file builds the
//! 4-50-1 inverse and evaluates to a finite current.
#![no_main]
use libfuzzer_sys::fuzz_target;
use mre_control::nn::NnWeights;
use mre_model::Isolator;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(w) = NnWeights::from_json_str(text) else {
        return;
    };
    if let Ok(inv) = w.to_inverse::<f64, 50>(Isolator::default()) {
        let out = inv.evaluate(1e-3, 0.9e-3, 0.02, 50.0);
        assert!(out.current.is_finite(), "current {}", out.current);
    }
});
