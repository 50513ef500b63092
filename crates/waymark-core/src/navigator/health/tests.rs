//! Each check against its threshold and latency, worked by hand.

use super::*;

const MS: u64 = 1_000;

#[test]
fn frozen_encoders_are_found_after_the_threshold_and_cleared_by_a_count() {
    let c = HealthConfig::default();
    let mut w = FrozenWatch::default();
    // Commanded at 0.2 m/s from 0 with the counts last moving at 0: frozen at 200 ms, not before.
    assert!(!w.check(&c, 0, Some(0), 0.2));
    assert!(!w.check(&c, 10 * MS, Some(0), 0.2), "counts that moved at the command's start answer it");
    assert!(!w.check(&c, 209 * MS, Some(0), 0.2), "200 ms from the 10 ms restart is 210 ms");
    assert!(w.check(&c, 210 * MS, Some(0), 0.2));
    // Stopped by the fault (command 0), still frozen until a count moves.
    assert!(w.check(&c, 300 * MS, Some(0), 0.0));
    assert!(!w.check(&c, 310 * MS, Some(305 * MS), 0.0));
}

#[test]
fn counts_that_keep_moving_or_a_command_below_the_threshold_are_never_frozen() {
    let c = HealthConfig::default();
    let mut w = FrozenWatch::default();
    for k in 0..100u64 {
        assert!(!w.check(&c, k * 10 * MS, Some(k * 10 * MS), 0.5));
    }
    let mut w = FrozenWatch::default();
    for k in 0..100u64 {
        assert!(!w.check(&c, k * 10 * MS, None, 0.049), "under 0.05 m/s the wheels may not turn a count");
    }
}

#[test]
fn a_bias_step_is_flagged_when_its_heading_passes_the_budget_and_taken_back() {
    let c = HealthConfig::default();
    let mut g = GyroCheck::default();
    let step = 10f64.to_radians(); // 10 °/s: 2° after 0.2 s, i.e. on the 21st 10 ms interval.
    let mut flagged_at = None;
    for k in 1..=40u32 {
        if let GyroVerdict::FlaggedNow { heading_correction_rad } = g.interval(&c, 0.3 + step, 0.3, 10 * MS) {
            flagged_at = Some(k);
            let expected = -(step * 0.01 * k as f64);
            assert!(
                (heading_correction_rad - expected).abs() < 1e-12,
                "{heading_correction_rad} vs {expected}"
            );
            break;
        }
    }
    assert_eq!(flagged_at, Some(21), "20 intervals make exactly 2°, not beyond it");
    assert!(g.implausible());
    assert_eq!(g.interval(&c, 0.3 + step, 0.3, 10 * MS), GyroVerdict::Flagged);
}

#[test]
fn a_step_under_the_budget_over_the_window_is_not_flagged() {
    let c = HealthConfig::default();
    let mut g = GyroCheck::default();
    // 1.9 °/s: 1.9° over any 1 s window, under the 2° budget, for a minute.
    for _ in 0..6000 {
        assert_eq!(g.interval(&c, 1.9f64.to_radians(), 0.0, 10 * MS), GyroVerdict::Use);
    }
}

#[test]
fn a_spike_interval_takes_the_encoders_and_leaves_the_window_alone() {
    let c = HealthConfig::default();
    let mut g = GyroCheck::default();
    assert_eq!(g.interval(&c, 500f64.to_radians(), 0.0, 10 * MS), GyroVerdict::Spike);
    assert_eq!(
        g.interval(&c, 29f64.to_radians(), 0.0, 10 * MS),
        GyroVerdict::Use,
        "29 °/s is under the 30 °/s spike limit"
    );
    assert!(!g.implausible(), "a spike puts nothing in the heading, so it does not count");
}

#[test]
fn a_flagged_gyro_is_trusted_again_only_after_agreeing_through_turns() {
    let c = HealthConfig::default();
    let mut g = GyroCheck::default();
    while !g.implausible() {
        g.interval(&c, 0.5, 0.0, 10 * MS);
    }
    // Straight and agreeing for a minute: still flagged (a stuck gyro agrees on a straight).
    for _ in 0..6000 {
        assert_eq!(g.interval(&c, 0.0, 0.0, 10 * MS), GyroVerdict::Flagged);
    }
    // Turning at 20 °/s and agreeing: trusted after the 1 s window has filled with turning
    // sub-blocks plus the 2 s of agreement, i.e. within 3.1 s, not before 2 s.
    let turn = 20f64.to_radians();
    let mut trusted_after = None;
    for k in 1..=400u32 {
        if g.interval(&c, turn, turn, 10 * MS) == GyroVerdict::Use {
            trusted_after = Some(k);
            break;
        }
    }
    let k = trusted_after.expect("trusted again");
    assert!((200..=310).contains(&k), "after {k} intervals");
}

#[test]
fn a_missed_magnet_is_reported_once_and_two_in_a_row_make_the_bar_silent() {
    let c = HealthConfig::default();
    let mut h = HallWatch::default();
    h.expect(0.02);
    assert!(!h.travelled(0.015));
    assert!(h.travelled(0.006), "0.021 m driven of the 0.02 m allowed");
    assert!(!h.travelled(1.0), "reported once");
    assert!(!h.silent(&c));
    h.expect(0.02);
    assert!(h.travelled(0.03));
    assert!(h.silent(&c));
    h.detected();
    assert!(!h.silent(&c), "a detection clears it");
}

#[test]
fn a_detection_just_before_the_expected_crossing_answers_it() {
    let mut h = HallWatch::default();
    h.detected();
    assert!(!h.travelled(0.01));
    h.expect(0.02);
    assert!(!h.travelled(1.0), "seen 0.01 m before, within the 0.02 m allowed");
}

#[test]
fn each_fault_is_reported_once_when_it_begins_and_once_when_it_ends() {
    let mut set = FaultSet::default();
    let f = Fault::GyroImplausible;
    assert_eq!(set.set(f, true), Some(crate::events::Event::FaultDetected { fault: f, sensor: None }));
    assert_eq!(set.set(f, true), None);
    assert!(set.contains(f) && !set.contains(Fault::EncodersFrozen));
    assert_eq!(set.set(f, false), Some(crate::events::Event::FaultCleared { fault: f, sensor: None }));
    assert_eq!(set.set(f, false), None);
}

#[test]
fn the_sighting_lead_of_the_last_crossing_counts_as_seen() {
    // The bar first sees a magnet half a crossing (12 mm of a 24 mm one) before its centre line
    // reaches it: an expectation 15 mm after the sighting, allowed 5 mm, is within 5 + 12 = 17.
    let mut watch = HallWatch::default();
    watch.crossed(0.024);
    watch.detected();
    assert!(!watch.travelled(0.015));
    watch.expect(0.005);
    assert!(!watch.travelled(1.0), "seen");
    // Without the lead the same expectation is pending, and missed 5 mm on.
    let mut bare = HallWatch::default();
    bare.detected();
    assert!(!bare.travelled(0.015));
    bare.expect(0.005);
    assert!(!bare.travelled(0.004));
    assert!(bare.travelled(0.002), "missed");
}
