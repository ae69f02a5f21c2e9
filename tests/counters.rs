//! One counters schema (issue 20 §2): every field of `Counters` is a top-level key of
//! `summary.json` with the run's value, `Summary::read_json` gives the same counters back, and
//! a summary written before the rename (`nn_out_of_range_steps`) still reads.

use mre_sim::config::Config;
use mre_sim::report::Summary;
use mre_sim::scenario::Scenario;
use mre_sim::sim::Counters;
use mre_tests::tmp;

#[test]
fn every_counter_reaches_summary_json_and_reads_back() {
    let mut cfg = Config::default();
    cfg.record.duration = Some(4.0);
    let (summary, out) = Scenario::new(cfg).unwrap().run("mpc-nn").unwrap();
    assert!(out.counters.control_steps > 700 && out.counters.solver_iterations > 0);
    let dir = tmp("counters");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("summary.json");
    summary.write_json(&path).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let names = Counters::names();
    assert_eq!(names.len(), 17, "{names:?}");
    for (name, value) in out.counters.pairs() {
        assert_eq!(json[&name].as_u64(), Some(value), "{name}");
    }
    let back = Summary::read_json(&path).unwrap();
    assert_eq!(back.counters, out.counters);

    // The name of the inverse's counter before issue 20.
    let mut old = json.clone();
    let map = old.as_object_mut().unwrap();
    map.remove("inverse_out_of_range_steps");
    map.insert("nn_out_of_range_steps".into(), 12345.into());
    std::fs::write(&path, old.to_string()).unwrap();
    let back = Summary::read_json(&path).unwrap();
    assert_eq!(back.counters.inverse_out_of_range_steps, 12345);
}
