//! The obstacle suite (`scenarios/suite/`, issue #3) and the paper's obstacle run (Sect. 4.2).

use rayon::prelude::*;
use std::path::PathBuf;
use waymark::event_line::EventBody;
use waymark::{run, Prepared, RunOptions, RunOutput};
use waymark_core::events::{Sensor, StopReason};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn run_file(path: &std::path::Path) -> RunOutput {
    run_with(path, &[])
}

/// The scenario at `path` with `overrides` (key, value), as `waymark run --set` would.
fn run_with(path: &std::path::Path, overrides: &[(&str, String)]) -> RunOutput {
    let overrides: Vec<waymark::Override> = overrides
        .iter()
        .map(|(key, value)| waymark::Override { key: (*key).into(), value: value.clone() })
        .collect();
    let scenario = waymark::load_file(path, &overrides).unwrap_or_else(|e| panic!("{e}")).scenario;
    run(
        &Prepared::new(scenario).unwrap(),
        RunOptions {
            trajectory: false,
            events: true,
            histograms_at_us: None,
            log: false,
            frames_every_us: None,
        },
    )
}

#[test]
fn the_paper_obstacle_run_reaches_the_goal_with_room_to_spare() {
    let out = run_file(&root().join("scenarios/paper-obstacles.toml"));
    let s = &out.summary;
    assert!(s.reached_goal && !s.collided, "{s:?}");
    let clearance = s.min_clearance_m.unwrap();
    assert!(clearance >= 0.05, "min clearance {clearance}");
    // Within the goal rule's 0.05 m. (It was ≤ 0.02 m while the detours crossed magnets A and H;
    // the wider detours of issue #9's size-independent evidence cross none, and the final error
    // is then the odometry's over the route: 0.031 m on seed 1, p50 0.015 m over 1,000 seeds.
    // Detours that keep the magnets are issue #10's.)
    assert!(s.final_position_error_m <= 0.05, "final error {}", s.final_position_error_m);
    assert!(out.events.iter().any(|e| e.event == EventBody::AvoidanceEntered));
    assert!(out.events.iter().any(|e| e.event == EventBody::AvoidanceLeft));
}

#[test]
fn every_suite_world_is_collision_free_and_every_passable_one_reaches_its_goal() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("scenarios/suite"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 50, "the suite holds {} worlds", files.len());
    let kinds = ["on-route", "beside", "clutter", "corridor", "dead-end", "faults"];
    for kind in kinds {
        assert!(
            files.iter().any(|f| f.file_name().unwrap().to_string_lossy().starts_with(kind)),
            "no {kind} world"
        );
    }
    let results: Vec<(String, RunOutput)> = files
        .par_iter()
        .map(|f| (f.file_stem().unwrap().to_string_lossy().into_owned(), run_file(f)))
        .collect();
    let mut failures = Vec::new();
    for (name, out) in &results {
        let s = &out.summary;
        if s.collided {
            failures.push(format!("{name}: collided"));
        } else if name.starts_with("dead-end") {
            // No way through: the robot must stop short of the wall and say why.
            let blocked =
                out.events.iter().any(|e| e.event == EventBody::Stopped { reason: StopReason::Blocked });
            if s.arrived || !blocked || s.min_clearance_m.unwrap_or(0.0) <= 0.0 {
                failures.push(format!("{name}: did not stop safely ({s:?})"));
            }
            // …and end the run itself, within the retry time, not stand until max_time_s.
            let gave_up =
                out.events.iter().find(|e| e.event == EventBody::GaveUp { reason: StopReason::Blocked });
            let entered = out.events.iter().find(|e| e.event == EventBody::AvoidanceEntered);
            let retry_s = waymark_core::navigator::AvoidanceConfig::default().blocked_retry_us as f64 * 1e-6;
            let on_time = matches!((entered, gave_up), (Some(a), Some(g)) if g.t_s - a.t_s <= retry_s + 1e-6);
            if s.outcome != waymark::metrics::Outcome::Stopped
                || s.stop_reason != Some(StopReason::Blocked)
                || !on_time
            {
                failures.push(format!("{name}: did not end stopped/blocked within the retry time ({s:?})"));
            }
        } else if !s.reached_goal {
            failures.push(format!("{name}: missed the goal by {} m", s.final_position_error_m));
        }
        if name.starts_with("faults") {
            // NaN readings are dropped and said so, never used.
            let path = root().join("scenarios/suite").join(format!("{name}.toml"));
            let nan = waymark::load_file(&path, &[]).unwrap().scenario.sensors.ultrasonic.nan_probability;
            let dropped = out
                .events
                .iter()
                .filter(|e| matches!(e.event, EventBody::ReadingDropped { sensor: Sensor::Range, .. }))
                .count();
            if nan > 0.0 && dropped == 0 {
                failures.push(format!("{name}: NaN readings were not reported dropped"));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// An off-suite world: the suite's generator with another random seed (13) makes a
/// `clutter-32-u-turn` with a post 0.95 m beside the route's first obstacle. Seeds 2, 5, 7 and 8
/// of 10 touched that post in the build before the turn rule: coming back round it toward the
/// route at the squeeze speed, turning into it, the side sensors' −Inf explained by cells that
/// held its far side (`docs/avoidance.md`).
#[test]
fn off_the_suite_a_turn_into_a_post_the_sonars_cannot_range_is_straightened() {
    let path = root().join("crates/waymark/tests/worlds/clutter-32-u-turn-rng13.toml");
    let outputs: Vec<RunOutput> =
        [2u64, 5, 7, 8].par_iter().map(|seed| run_with(&path, &[("seed", seed.to_string())])).collect();
    for out in &outputs {
        let s = &out.summary;
        assert!(!s.collided && s.reached_goal, "{s:?}");
    }
}

/// `clutter-31-s-curve` at a route cruise of 1.0 m/s (the suite's worlds run at 0.2): seeds 13
/// and 18 touched the post at (4.30, 1.34) in the build before the −Inf hold, creeping in at
/// the squeeze speed a few centimetres at a time as the −Inf of the sensor 37.5°-52.5° right,
/// braked for, came to be explained and was not again (`docs/avoidance.md`).
#[test]
fn at_five_times_the_suites_cruise_a_creep_into_a_post_beside_the_robot_is_held() {
    let path = root().join("scenarios/suite/clutter-31-s-curve.toml");
    let outputs: Vec<RunOutput> = [13u64, 18]
        .par_iter()
        .map(|seed| {
            let faster = [
                ("seed", seed.to_string()),
                ("route.cruise_speed_mps", "1.0".into()),
                ("route.accel_mps2", "0.5".into()),
                ("route.decel_distance_m", "1.0".into()),
            ];
            run_with(&path, &faster)
        })
        .collect();
    for out in &outputs {
        let s = &out.summary;
        assert!(!s.collided && s.min_clearance_m.is_some_and(|c| c > 0.0), "{s:?}");
    }
}
