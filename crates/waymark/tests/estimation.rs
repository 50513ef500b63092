//! The estimation suite (`scenarios/estimation/`, issue #8) loads, and the wheel-scale states
//! learn a known common diameter error from the magnets.

use std::path::PathBuf;
use waymark::RunOptions;

fn suite() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/estimation")
}

#[test]
fn every_world_of_the_suite_loads() {
    let mut worlds: Vec<PathBuf> = std::fs::read_dir(suite())
        .expect("the suite's folder")
        .map(|e| e.expect("an entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    worlds.sort();
    // 3 routes × (the base and 34 factor values varied alone).
    assert_eq!(worlds.len(), 105);
    for path in worlds {
        waymark::load_file(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
    }
}

#[test]
fn a_one_percent_common_wheel_error_is_learnt_from_the_magnets() {
    // Both wheels 1 % larger than nominal on the 15 m straight, magnets every 1 m: the common
    // scale state ends within 0.1 % of the truth, and no crossing is rejected.
    for seed in 1..=5 {
        let path = suite().join("straight-common-p1.0pct.toml");
        let mut prepared = waymark::load_file(&path, &[]).expect("loads");
        prepared.scenario.seed = seed;
        let out = waymark::run(&prepared, RunOptions { trajectory: true, ..RunOptions::default() });
        let last = out.trajectory.last().expect("rows");
        assert!(
            (last.wheel_scale_common_est - 0.01).abs() < 0.001,
            "seed {seed}: k_c {}",
            last.wheel_scale_common_est
        );
        let m = &out.summary.magnets;
        assert_eq!(m.accepted, m.detected, "seed {seed}");
        assert!(m.detected >= 14, "seed {seed}: {m:?}");
        assert!(out.summary.reached_goal, "seed {seed}");
    }
}
