//! The paper's laboratory run (Sect. 4.1) end to end, against the figures issue #2 asks for.

use waymark::scenario::{PAPER_LAB, PAPER_LAB_TOML};
use waymark::{output, run, Override, Prepared, RunOptions, Summary};
use waymark_core::navigator::EstimatorMode;

fn lab(seed: u64, mode: EstimatorMode) -> Prepared {
    let seed = Override { key: "seed".into(), value: seed.to_string() };
    let scenario = waymark::load_str(PAPER_LAB_TOML, PAPER_LAB, &[seed]).unwrap().scenario;
    Prepared::new(scenario).unwrap().with_mode(mode)
}

fn summary(seed: u64, mode: EstimatorMode) -> Summary {
    run(&lab(seed, mode), RunOptions::default()).summary
}

#[test]
fn every_mode_arrives_and_the_hall_mode_meets_its_figures() {
    for mode in EstimatorMode::ALL {
        let s = summary(1, mode);
        assert!(s.arrived, "{mode:?} did not arrive: {s:?}");
        // The route is 2 + π/2 + 1 + π/2 + 0.5 m long, and the robot drove about that far.
        assert!((s.route_length_m - (3.5 + std::f64::consts::PI)).abs() < 1e-6);
        assert!((s.driven_length_m - s.route_length_m).abs() < 0.1, "{mode:?} drove {}", s.driven_length_m);
    }
    let s = summary(1, EstimatorMode::EncoderImuHall);
    assert!(s.reached_goal);
    assert!(s.final_position_error_m <= 0.010, "final {}", s.final_position_error_m);
    assert!(s.cross_track.rmse_m <= 0.010, "cross-track {}", s.cross_track.rmse_m);
    assert!(s.estimation.rmse_m <= 0.010, "estimation {}", s.estimation.rmse_m);
    assert_eq!((s.magnets.crossed, s.magnets.detected, s.magnets.accepted), (8, 8, 8));
    // The profile lasts 4/3 + (L − 0.4/3 − 0.2)/0.2 + 2 s; arrival needs it finished and the
    // robot standing for 0.5 s (which may begin while the reference creeps below 0.01 m/s).
    // Before it the robot stands to calibrate its gyro (`estimator.start_standstill_s`).
    let standstill = lab(1, EstimatorMode::EncoderImuHall).navigator.start_standstill_us as f64 * 1e-6;
    assert_eq!(standstill, 2.0);
    let duration = standstill + 4.0 / 3.0 + (s.route_length_m - 0.04 / 0.3 - 0.2) / 0.2 + 2.0;
    assert!(s.sim_time_s >= duration && s.sim_time_s < duration + 2.0, "t {}", s.sim_time_s);
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    if n % 2 == 1 {
        xs[n / 2]
    } else {
        0.5 * (xs[n / 2 - 1] + xs[n / 2])
    }
}

#[test]
fn medians_over_twenty_seeds_order_the_three_configurations() {
    let mut finals = Vec::new();
    let mut cross = Vec::new();
    for mode in EstimatorMode::ALL {
        let runs: Vec<Summary> = (1..=20).map(|seed| summary(seed, mode)).collect();
        assert!(runs.iter().all(|s| s.arrived), "{mode:?}: not every seed arrived");
        finals.push(median(runs.iter().map(|s| s.final_position_error_m).collect()));
        cross.push(median(runs.iter().map(|s| s.cross_track.rmse_m).collect()));
    }
    assert!(finals[0] > finals[1] && finals[1] > finals[2], "final medians {finals:?}");
    assert!(cross[0] > cross[1] && cross[1] > cross[2], "cross-track medians {cross:?}");
    assert!(finals[0] >= 5.0 * finals[2] && cross[0] >= 5.0 * cross[2], "{finals:?} {cross:?}");
}

#[test]
fn same_seed_same_bytes() {
    let options = RunOptions {
        trajectory: true,
        events: true,
        histograms_at_us: None,
        log: false,
        frames_every_us: None,
    };
    let a = run(&lab(7, EstimatorMode::EncoderImuHall), options);
    let b = run(&lab(7, EstimatorMode::EncoderImuHall), options);
    assert_eq!(output::summary_json(&a.summary), output::summary_json(&b.summary));
    assert_eq!(output::trajectory_csv(&a.trajectory), output::trajectory_csv(&b.trajectory));
    assert_eq!(output::events_jsonl(&a.events), output::events_jsonl(&b.events));
    let c = run(&lab(8, EstimatorMode::EncoderImuHall), options);
    assert_ne!(
        output::trajectory_csv(&a.trajectory),
        output::trajectory_csv(&c.trajectory),
        "the seed must matter"
    );
}

#[test]
fn trajectory_rows_are_consistent_with_the_summary() {
    let out = run(
        &lab(1, EstimatorMode::EncoderImuHall),
        RunOptions {
            trajectory: true,
            events: true,
            histograms_at_us: None,
            log: false,
            frames_every_us: None,
        },
    );
    let rows = &out.trajectory;
    // One row a tick from t = 0 to the end of the run, 10 ms apart.
    assert_eq!(rows.len() as f64, (out.summary.sim_time_s / 0.01).round() + 1.0);
    let rmse =
        (rows.iter().map(|r| r.cross_track_m * r.cross_track_m).sum::<f64>() / rows.len() as f64).sqrt();
    assert!((rmse - out.summary.cross_track.rmse_m).abs() < 2e-6);
    let names: Vec<&str> = out
        .events
        .iter()
        .filter_map(|e| match &e.event {
            waymark::event_line::EventBody::MagnetAccepted { magnet, .. } => magnet.as_deref(),
            _ => None,
        })
        .collect();
    assert_eq!(names.len() as u32, out.summary.magnets.accepted);
    assert_eq!(names, ["A", "B", "C", "D", "E", "F", "G", "H"]);
}
