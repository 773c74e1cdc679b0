//! The experiment is deterministic whatever the thread count, and its
//! tables carry the source's published numbers beside ours.

use ftloc_sim::SimError;
use ftloc_sim::experiment::{ComparedMethod, ExperimentConfig, published, run};

#[test]
fn the_results_do_not_depend_on_the_thread_count() {
    let mut one = ExperimentConfig::smoke(5);
    one.threads = 1;
    let mut two = one.clone();
    two.threads = 2;
    let a = run(&one).unwrap();
    let mut b = run(&two).unwrap();
    b.config.threads = 1;
    assert_eq!(a, b);
    assert_eq!(a.table1.len(), one.table1_points);
    for (row, published) in a.table1.iter().zip(published::TABLE1_MM) {
        assert_eq!(row.published_mm, published);
        // Every method gives a point on a press with a 15° cone.
        assert!(row.error_mm.iter().all(Option::is_some), "{row:?}");
    }
    // The traditional method is biased by the wrong probe length: at least
    // the length error minus the ball's worst-case offset.
    let trad = a.table1_summary.mean_error_mm[ComparedMethod::Traditional.index()].unwrap();
    assert!(
        trad > 1e3 * one.nominal_length_error_m * 0.9,
        "traditional error {trad} mm"
    );
}

#[test]
fn a_bad_configuration_is_rejected() {
    let refused = |c: &ExperimentConfig| match run(c) {
        Err(SimError::InvalidSetting { field, .. }) => field,
        Err(e) => panic!("refused, but not as a setting: {e}"),
        Ok(_) => panic!("accepted"),
    };
    let mut c = ExperimentConfig::smoke(1);
    c.table2_points = 7;
    assert_eq!(refused(&c), "table2_points");
    let mut c = ExperimentConfig::smoke(1);
    c.threads = 0;
    assert_eq!(refused(&c), "threads");
    let mut c = ExperimentConfig::smoke(1);
    c.table1_points = 0;
    assert_eq!(refused(&c), "table1_points");
    let mut c = ExperimentConfig::smoke(1);
    c.rates_hz.clear();
    assert_eq!(refused(&c), "rates_hz");
}
