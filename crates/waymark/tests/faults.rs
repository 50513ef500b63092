//! Faults the robot notices (issue #15): each health check fires at its documented threshold
//! and latency on a run with the fault injected, the robot ends safely with its reason, and the
//! settings that would switch a safety function off are refused. The latencies are worked from
//! the thresholds (`docs/reliability.md`, "Health checks"), not read off a run.

use waymark::event_line::EventBody;
use waymark::metrics::Outcome;
use waymark::scenario::{PAPER_LAB, PAPER_LAB_TOML};
use waymark::{load_str, run, Override, RunOptions, RunOutput};
use waymark_core::events::StopReason;
use waymark_core::navigator::health::Fault;

const OBSTACLES: &str = include_str!("../../../scenarios/paper-obstacles.toml");

fn run_with(base: &str, faults: &str, overrides: &[(&str, &str)]) -> RunOutput {
    let text = format!("{base}\n{faults}\n");
    let o: Vec<Override> =
        overrides.iter().map(|(k, v)| Override { key: k.to_string(), value: v.to_string() }).collect();
    let prepared = load_str(&text, PAPER_LAB, &o).unwrap_or_else(|e| panic!("{e}"));
    run(&prepared, RunOptions { events: true, trajectory: true, ..RunOptions::default() })
}

/// When `fault` was first detected, s.
fn detected(out: &RunOutput, fault: Fault) -> Option<f64> {
    out.summary.faults_detected.iter().find(|f| f.kind == fault).map(|f| f.t_s)
}

fn first_event(out: &RunOutput, pick: impl Fn(&EventBody) -> bool) -> Option<f64> {
    out.events.iter().find(|e| pick(&e.event)).map(|e| e.t_s)
}

#[test]
fn stale_encoders_stop_the_robot_at_once_and_the_run_ends_stopped_after_the_give_up_time() {
    let out = run_with(PAPER_LAB_TOML, "[[faults]]\nkind = \"encoders_stale\"\nstart_s = 10.0", &[]);
    // The last reading is at 9.99 s; stale past 0.05 s, i.e. at the first tick after 10.04 s.
    let t = detected(&out, Fault::EncodersStale).expect("detected");
    assert!((t - 10.05).abs() < 1e-9, "detected at {t}");
    let stopped =
        first_event(&out, |e| matches!(e, EventBody::Stopped { reason: StopReason::EncodersStale }));
    assert_eq!(stopped, Some(t), "the stop comes with the detection, within 0.5 s");
    // At rest within the drive's braking: 0.2 m/s at 1 m/s² takes 0.2 s plus the motors' lag.
    let at_rest = out.trajectory.iter().find(|r| r.t_s > t + 0.4).expect("rows");
    assert!(at_rest.true_v_mps.abs() < 1e-3, "{}", at_rest.true_v_mps);
    assert_eq!(out.summary.outcome, Outcome::Stopped);
    assert_eq!(out.summary.stop_reason, Some(StopReason::EncodersStale));
    assert!((out.summary.sim_time_s - (t + 10.0)).abs() < 0.011, "gave up at {}", out.summary.sim_time_s);
}

#[test]
fn frozen_encoders_are_found_after_their_threshold_and_stop_the_robot() {
    let out = run_with(PAPER_LAB_TOML, "[[faults]]\nkind = \"encoders_frozen\"\nstart_s = 10.0", &[]);
    // Counts move every tick at 0.2 m/s (0.2 m/s·10 ms = 4.3 counts), so the last moving
    // reading is at 9.99 s and the check fires 0.2 s later, at the next tick.
    let t = detected(&out, Fault::EncodersFrozen).expect("detected");
    assert!((10.19..=10.21).contains(&t), "detected at {t}");
    assert_eq!(out.summary.stop_reason, Some(StopReason::EncodersStale));
    assert!(!out.summary.collided);
}

#[test]
fn a_gyro_bias_step_is_flagged_when_its_heading_reaches_the_budget() {
    let faults = "[[faults]]\nkind = \"gyro_bias_step\"\nstart_s = 10.0\nbias_dps = 10.0";
    let out = run_with(PAPER_LAB_TOML, faults, &[]);
    // 2° at 10 °/s is 0.2 s; the window holds up to 1 s of the wheels' own noise (well under
    // 0.1° on this robot), and the check runs on each 10 ms encoder interval.
    let t = detected(&out, Fault::GyroImplausible).expect("detected");
    assert!((10.18..=10.23).contains(&t), "detected at {t}");
    assert!(out.summary.reached_goal, "heading from the encoders and the magnets: {:?}", out.summary);
    let slowed = first_event(&out, |e| matches!(e, EventBody::Slowed { .. }));
    assert_eq!(slowed, Some(t));
}

#[test]
fn a_dead_hall_bar_is_noticed_at_its_second_missed_magnet_and_the_robot_goes_on_slowed() {
    let out = run_with(PAPER_LAB_TOML, "[[faults]]\nkind = \"hall_bar_dead\"\nstart_s = 5.0", &[]);
    let missed: Vec<f64> =
        out.summary.faults_detected.iter().filter(|f| f.kind == Fault::MagnetMissed).map(|f| f.t_s).collect();
    let silent = detected(&out, Fault::HallBarSilent).expect("silent");
    assert!(missed.len() >= 2);
    assert_eq!(silent, missed[1], "the second miss in a row makes the bar silent");
    assert_eq!(out.summary.magnets.detected, 0);
    assert!(out.summary.arrived, "on odometry to the goal");
    assert!(out.summary.final_position_error_m < 0.05, "{}", out.summary.final_position_error_m);
}

#[test]
fn a_sonar_stuck_facing_the_box_is_flagged_and_phantoms_everywhere_stop_the_robot() {
    let faults = "[[faults]]\nkind = \"sonar_stuck\"\nstart_s = 2.5\nsensor = 6";
    let out = run_with(OBSTACLES, faults, &[]);
    let stuck = out.summary.faults_detected.iter().find(|f| f.kind == Fault::RangeSensorStuck);
    // Five equal readings at 10 Hz take 0.4 s after the first, and the first is the sensor's
    // last true reading before 2.5 s (the fault repeats it), in (2.4, 2.5]; the robot must also
    // have moved 0.2 m along the sensor's axis or turned 20° (it turns as it starts avoiding,
    // at 2.25 s), so no sooner than 2.8 s.
    let stuck = stuck.expect("stuck detected");
    assert_eq!(stuck.sensor, Some(6));
    assert!(stuck.t_s > 2.8, "{}", stuck.t_s);
    assert!(!out.summary.collided);
    let out = run_with(OBSTACLES, "[[faults]]\nkind = \"sonar_phantom\"\nprobability = 1.0", &[]);
    assert!(!out.summary.collided, "it collided every run before the erratic check");
    assert_eq!(out.summary.stop_reason, Some(StopReason::RangeSensorsFaulty));
    assert!(detected(&out, Fault::RangeSensorErratic).is_some());
}

#[test]
fn a_fault_window_ends_and_a_spike_changes_nothing() {
    let faults = "[[faults]]\nkind = \"gyro_spike\"\nstart_s = 10.0\nend_s = 10.05\nrate_dps = 500.0";
    let spiked = run_with(PAPER_LAB_TOML, faults, &[]);
    let clean = run_with(PAPER_LAB_TOML, "", &[]);
    assert_eq!(detected(&spiked, Fault::GyroSpike), Some(10.0));
    // The five spiked intervals take their heading from the encoders: the run ends within a
    // millimetre of the clean one.
    let d = (spiked.summary.final_position_error_m - clean.summary.final_position_error_m).abs();
    assert!(d < 0.001, "{d}");
}

fn refused(text: &str, overrides: &[(&str, &str)], key: &str, words: &str) {
    let o: Vec<Override> =
        overrides.iter().map(|(k, v)| Override { key: k.to_string(), value: v.to_string() }).collect();
    let e = load_str(text, "lab.toml", &o).expect_err(&format!("{overrides:?} must be refused"));
    assert_eq!(e.key, key, "{e}");
    assert!(e.expected.contains(words), "{e}");
}

#[test]
fn settings_that_switch_a_safety_function_off_are_refused_with_the_reason() {
    let obstacles = OBSTACLES;
    refused(obstacles, &[("avoidance.max_faulty_sensors", "12")], "avoidance.max_faulty_sensors", "half");
    refused(obstacles, &[("avoidance.max_faulty_sensors", "6")], "avoidance.max_faulty_sensors", "at most 5");
    refused(obstacles, &[("avoidance.sonar_stale_after_s", "1e6")], "avoidance.sonar_stale_after_s", "blind");
    refused(
        obstacles,
        &[("avoidance.sonar_stale_after_s", "0.05")],
        "avoidance.sonar_stale_after_s",
        "period",
    );
    refused(PAPER_LAB_TOML, &[("sensors.encoders.rate_hz", "0.1")], "sensors.encoders.rate_hz", "20 Hz");
    refused(
        PAPER_LAB_TOML,
        &[("estimator.encoder_stale_after_s", "1.0")],
        "estimator.encoder_stale_after_s",
        "0.25",
    );
    refused(
        PAPER_LAB_TOML,
        &[("estimator.encoder_stale_after_s", "0.005")],
        "estimator.encoder_stale_after_s",
        "period",
    );
    refused(PAPER_LAB_TOML, &[("health.frozen_after_s", "2")], "health.frozen_after_s", "0.5");
    refused(PAPER_LAB_TOML, &[("health.give_up_after_s", "1e9")], "health.give_up_after_s", "must end");
    // The encoder-only robot needs no gyro rate.
    let slow_gyro = [("sensors.imu.rate_hz", "5"), ("estimator.gyro_stale_after_s", "0.2")];
    refused(PAPER_LAB_TOML, &slow_gyro, "sensors.imu.rate_hz", "20 Hz");
    let mut encoder_only = slow_gyro.to_vec();
    encoder_only.push(("estimator.mode", "\"encoder\""));
    let o: Vec<Override> =
        encoder_only.iter().map(|(k, v)| Override { key: k.to_string(), value: v.to_string() }).collect();
    assert!(load_str(PAPER_LAB_TOML, "lab.toml", &o).is_ok());
}

#[test]
fn a_fault_takes_its_kind_s_keys_and_no_others() {
    let with = |f: &str| format!("{PAPER_LAB_TOML}\n[[faults]]\n{f}\n");
    refused(&with("kind = \"gyro_bias_step\""), &[], "faults[0].kind", "`bias_dps`");
    refused(&with("kind = \"encoders_stale\"\nbias_dps = 1.0"), &[], "faults[0].bias_dps", "no `bias_dps`");
    refused(&with("kind = \"magnet_missed\"\nmagnet = \"Z\""), &[], "faults[0].magnet", "[map]");
    refused(&with("kind = \"sonar_nan\"\nsensor = 12"), &[], "faults[0].sensor", "below the 12");
    refused(
        &with("kind = \"encoders_stale\"\nstart_s = 5.0\nend_s = 4.0"),
        &[],
        "faults[0].end_s",
        "> start_s",
    );
    refused(&with("kind = \"sonar_phantom\"\nprobability = 1.5"), &[], "faults[0].probability", "[0, 1]");
    refused(&with("kind = \"command_delay\"\ndelay_s = 60.0"), &[], "faults[0].delay_s", "(0, 10]");
}
