//! The control suite (`scenarios/control/`, issue #7): the tracker holds at speed on r = 1 m
//! arcs, the profile slows for them where the wheels need it, and the robot stops where its
//! estimate says the goal is. Bounds are the issue's, over 50 seeds each.

use rayon::prelude::*;
use std::path::PathBuf;
use waymark::{run, Prepared, RunOptions, Summary};

const SEEDS: u64 = 50;

fn sweep(world: &str) -> Vec<Summary> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/control").join(world);
    let scenario = waymark::load_file(&path, &[]).unwrap_or_else(|e| panic!("{e}")).scenario;
    (1..=SEEDS)
        .into_par_iter()
        .map(|seed| {
            let mut s = scenario.clone();
            s.seed = seed;
            run(&Prepared::new(s).unwrap(), RunOptions::default()).summary
        })
        .collect()
}

/// numpy's default percentile (linear between order statistics).
fn percentile(values: &mut [f64], q: f64) -> f64 {
    values.sort_by(f64::total_cmp);
    let pos = (values.len() - 1) as f64 * q / 100.0;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    values[lo] + (values[hi] - values[lo]) * (pos - lo as f64)
}

#[test]
fn at_one_metre_a_second_the_tracker_holds_r_1_m_arcs() {
    // Wheels allowed 1.5 m/s (the profile keeps cruise speed: 1.235 m/s on the outer wheel),
    // and the paper's 1.0 m/s (the profile slows on the arcs to 1/1.235 = 0.81 m/s).
    for world in ["l-turn-v1.0-w1.5", "u-turn-v1.0-w1.5", "l-turn-v1.0-w1.0", "u-turn-v1.0-w1.0"] {
        let runs = sweep(&format!("{world}.toml"));
        assert!(runs.iter().all(|s| s.reached_goal), "{world}: every run reaches the goal");
        let mut rmse: Vec<f64> = runs.iter().map(|s| s.cross_track.rmse_m).collect();
        let p95 = percentile(&mut rmse, 95.0);
        let max = runs.iter().map(|s| s.cross_track.max_m).fold(0.0, f64::max);
        assert!(p95 <= 0.015, "{world}: cross-track RMSE p95 {p95}");
        assert!(max <= 0.040, "{world}: cross-track max {max}");
        let missed: u32 = runs.iter().map(|s| s.magnets.crossed - s.magnets.accepted).sum();
        assert_eq!(missed, 0, "{world}: every magnet crossed is accepted");
        // The gyro is healthy: no fix may move the wheel scales so far that the gyro check
        // finds it implausible (with the chord fit's own lateral R at 1 m/s, seed 14 of
        // `u-turn-v1.0-w1.5` did, and ended 39 mm off the route).
        let flagged: Vec<u64> = runs
            .iter()
            .filter(|s| {
                s.faults_detected
                    .iter()
                    .any(|f| f.kind == waymark_core::navigator::health::Fault::GyroImplausible)
            })
            .map(|s| s.seed)
            .collect();
        assert!(flagged.is_empty(), "{world}: a healthy gyro found implausible on seeds {flagged:?}");
    }
}

#[test]
fn the_robot_stops_where_its_estimate_says_the_goal_is() {
    for world in ["straight-v0.5-w1.0", "l-turn-v0.5-w1.0", "u-turn-v0.5-w1.0", "straight-v1.0-w1.5"] {
        let runs = sweep(&format!("{world}.toml"));
        let mut gap: Vec<f64> =
            runs.iter().map(|s| s.final_position_error_m - s.estimation.final_m).collect();
        let p50 = percentile(&mut gap, 50.0);
        assert!(p50 <= 0.001, "{world}: p50 of final − final estimation error {p50}");
    }
}

/// Every world of `folder` over seeds 1-10: each run reaches the goal, and the cross-track max
/// of every run stays within `max_m`.
fn every_run_arrives_within(folder: &str, count: usize, max_m: f64) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/control").join(folder);
    let mut worlds: Vec<PathBuf> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    worlds.sort();
    assert_eq!(worlds.len(), count);
    for path in worlds {
        let scenario = waymark::load_file(&path, &[]).unwrap_or_else(|e| panic!("{e}")).scenario;
        let runs: Vec<Summary> = (1..=10u64)
            .into_par_iter()
            .map(|seed| {
                let mut s = scenario.clone();
                s.seed = seed;
                run(&Prepared::new(s).unwrap(), RunOptions::default()).summary
            })
            .collect();
        let name = path.file_name().unwrap().to_string_lossy();
        assert!(runs.iter().all(|s| s.reached_goal), "{name}: every run reaches the goal");
        let max = runs.iter().map(|s| s.cross_track.max_m).fold(0.0, f64::max);
        assert!(max <= max_m, "{name}: cross-track max {max}");
    }
}

#[test]
fn on_sixty_random_routes_every_run_arrives_close_to_its_route() {
    // 27 mm is the worst seen (1 m/s on r = 0.5 m arcs; 45 mm before the turn-rate reserve);
    // 35 mm leaves room for noise.
    every_run_arrives_within("grid", 60, 0.035);
}

#[test]
fn on_tight_arcs_at_speed_the_robot_keeps_to_its_route() {
    // r = 0.25-0.5 m at up to 1.2 m/s: 27 mm is the worst seen; before the turn-rate reserve and
    // the cap at the profile's speed where the robot is, 0.83 m (tight-19, seed 1).
    every_run_arrives_within("tight", 24, 0.035);
}
