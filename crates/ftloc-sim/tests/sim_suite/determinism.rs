//! Same seed, same bytes; different seeds, different bytes.

use ftloc_sim::{Scenario, simulate, write_csv};

fn bytes(name: &str, seed: u64) -> (Vec<u8>, String) {
    let out = simulate(&Scenario::by_name(name).unwrap(), seed).unwrap();
    let csv = write_csv(Vec::new(), &out.samples, &out.truth).unwrap();
    (csv, serde_json::to_string(&out.truth).unwrap())
}

#[test]
fn every_scenario_gives_the_same_bytes_for_the_same_seed() {
    for name in Scenario::names() {
        let (a_csv, a_truth) = bytes(name, 11);
        let (b_csv, b_truth) = bytes(name, 11);
        assert!(a_csv == b_csv, "{name}: CSV differs between two runs");
        assert_eq!(a_truth, b_truth, "{name}: truth differs between two runs");
        let (c_csv, _) = bytes(name, 12);
        assert!(a_csv != c_csv, "{name}: seeds 11 and 12 gave the same log");
    }
}

/// A fingerprint of one log, fixed when the simulator was written: it
/// changes only if the simulator's arithmetic changes (it must not change
/// with a dependency update or across machines).
#[test]
fn the_press_log_of_seed_1_has_not_changed() {
    let (csv, _) = bytes("press", 1);
    let text = String::from_utf8(csv).unwrap();
    // The header, then one row per sample.
    let row = text.lines().nth(1 + 1500).unwrap();
    assert_eq!(row, PRESS_SEED1_ROW_1500);
}

const PRESS_SEED1_ROW_1500: &str = "1.5,-0.534118,-0.27762,-6.133284,-0.178145,-0.015363,0.033131";
