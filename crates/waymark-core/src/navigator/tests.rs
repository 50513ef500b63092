use super::*;
use crate::events::{DropReason, Event, HeadingFixSkip, Sensor, SlowReason};
use crate::geometry::Pose;
use crate::hall::BarGeometry;
use crate::kinematics::DiffDrive;
use crate::route::SegmentSpec;

fn config(mode: EstimatorMode) -> NavigatorConfig {
    let defaults = NavigatorConfig::default();
    NavigatorConfig {
        drive: DiffDrive { wheel_base_m: 0.47, max_wheel_speed_mps: 1.0, max_turn_rate_radps: 2.0 },
        bar: BarGeometry { count: 16, pitch_m: 0.01, mount_forward_m: 0.0 },
        estimator: EstimatorConfig {
            mode,
            gyro_noise_density_radps_per_sqrt_hz: 2e-4,
            gyro_bias_walk_radps_per_sqrt_s: 1e-4,
            initial_heading_std_rad: 0.01,
            initial_gyro_bias_std_radps: 0.001,
            heading_fix_std_floor_rad: 0.003,
            heading_fix_max_turn_rad: 0.05,
            ..EstimatorConfig::default()
        },
        start_standstill_us: 0,
        ..defaults
    }
}

/// The lab's speeds on the test drive (0.2 m/s, 0.15 m/s², 0.2 m).
fn profile_spec() -> crate::profile::ProfileSpec {
    crate::profile::ProfileSpec {
        cruise_mps: 0.2,
        accel_mps2: 0.15,
        decel_distance_m: 0.2,
        max_wheel_speed_mps: 1.0,
        wheel_base_m: 0.47,
        max_turn_rate_radps: 2.0,
        max_lateral_accel_mps2: 1.0,
    }
}

fn straight() -> (Route, SpeedProfile) {
    let route = Route::new(Pose::new(0.0, 0.0, 0.0), &[SegmentSpec::Line { length_m: 3.0 }]).unwrap();
    let spec = profile_spec();
    let profile = SpeedProfile::new(&route, &spec).unwrap();
    (route, profile)
}

extern crate std;
use crate::events::MagnetRejection;
use std::vec::Vec;

/// The events of a test (tests may allocate; the navigator does not).
#[derive(Default)]
struct Log(Vec<(Stamp, Event)>);

impl EventSink for Log {
    fn emit(&mut self, stamp: Stamp, event: Event) {
        self.0.push((stamp, event));
    }
}

impl Log {
    fn any(&self, f: impl Fn(&Event) -> bool) -> bool {
        self.0.iter().any(|(_, e)| f(e))
    }
}

#[test]
fn a_nan_gyro_reading_is_dropped_and_changes_nothing() {
    let (route, profile) = straight();
    let mut nav = Navigator::new(config(EstimatorMode::EncoderImu), &route, profile, &[]);
    let mut log = Log::default();
    nav.handle(Reading::Encoders { stamp: 0, left_ticks: 0, right_ticks: 0 }, &mut log);
    let before = *nav.estimate();
    nav.handle(Reading::Gyro { stamp: 10_000, yaw_rate_radps: f64::NAN }, &mut log);
    assert_eq!(*nav.estimate(), before);
    assert_eq!(nav.counters().dropped_gyro, 1);
    assert!(log
        .any(|e| matches!(e, Event::ReadingDropped { sensor: Sensor::Gyro, reason: DropReason::NonFinite })));
    // The interval closes on the encoders' heading, not on the NaN.
    nav.handle(Reading::Encoders { stamp: 10_000, left_ticks: 100, right_ticks: 100 }, &mut log);
    assert!(nav.estimate().pose().is_finite());
    let travel = 100.0 * core::f64::consts::PI * 0.15 / 4096.0;
    assert!((nav.estimate().pose().x_m - travel).abs() < 1e-12);
}

#[test]
fn readings_beyond_what_the_sensors_can_report_are_dropped() {
    // Found by the navigator fuzz target: counts of 9e18 and a gyro rate of 1e306 rad/s drove
    // the estimate to infinity.
    let (route, profile) = straight();
    let c = config(EstimatorMode::EncoderImu);
    let mut nav = Navigator::new(c, &route, profile, &[]);
    let mut log = Log::default();
    nav.handle(Reading::Encoders { stamp: 0, left_ticks: 0, right_ticks: 0 }, &mut log);
    let before = *nav.estimate();
    nav.handle(Reading::Gyro { stamp: 5_000, yaw_rate_radps: 1e306 }, &mut log);
    // 10 ms at 3× the 1 m/s limit is 30 mm, plus two counts of 0.115 mm (0.15 m wheel, 4096
    // counts a turn): 262 counts are plausible, 264 are not.
    let per = c.travel_per_tick_m();
    let limit = (c.estimator.encoder_speed_limit_ratio * 1.0 * 0.01 + 2.0 * per) / per;
    let over = limit.ceil() as i64 + 1;
    nav.handle(Reading::Encoders { stamp: 10_000, left_ticks: over, right_ticks: 0 }, &mut log);
    assert_eq!(*nav.estimate(), before);
    let out_of_range =
        |s: Sensor| log.any(|e| *e == Event::ReadingDropped { sensor: s, reason: DropReason::OutOfRange });
    assert!(out_of_range(Sensor::Gyro) && out_of_range(Sensor::Encoders));
    nav.handle(
        Reading::Encoders { stamp: 10_000, left_ticks: limit.floor() as i64 - 1, right_ticks: 0 },
        &mut log,
    );
    assert_ne!(nav.estimate().pose(), before.pose(), "a plausible interval is used");
}

#[test]
fn stale_encoders_stop_the_robot_and_say_why() {
    let (route, profile) = straight();
    let mut nav = Navigator::new(config(EstimatorMode::Encoder), &route, profile, &[]);
    let mut log = Log::default();
    nav.handle(Reading::Encoders { stamp: 0, left_ticks: 0, right_ticks: 0 }, &mut log);
    nav.control(0, &mut log);
    nav.handle(Reading::Encoders { stamp: 40_000, left_ticks: 0, right_ticks: 0 }, &mut log);
    let moving = nav.control(40_000, &mut log);
    assert!(moving.wheels.left_mps > 0.0 && moving.mode == Mode::Tracking);
    let stopped = nav.control(200_000, &mut log);
    assert_eq!(stopped.mode, Mode::Stopped(StopReason::EncodersStale));
    assert_eq!(stopped.wheels, WheelSpeeds::default());
    assert!(log.any(|e| *e == Event::Stopped { reason: StopReason::EncodersStale }));
}

/// A crossing of one `pattern` at stamp 0, ended by an empty one 10 ms later.
fn cross_once(nav: &mut Navigator<'_>, log: &mut Log, pattern: u32) {
    nav.handle(Reading::HallBar { stamp: 0, pattern }, log);
    nav.handle(Reading::HallBar { stamp: 10_000, pattern: 0 }, log);
}

#[test]
fn a_crossing_far_from_every_mapped_magnet_is_rejected() {
    let (route, profile) = straight();
    // The only magnet is 0.4 m beside the route: a crossing on the route cannot be it.
    let magnets = [Point::new(1.0, 0.4)];
    let mut nav = Navigator::new(config(EstimatorMode::EncoderImuHall), &route, profile, &magnets);
    let mut log = Log::default();
    let before = *nav.estimate();
    cross_once(&mut nav, &mut log, 0b1_1000_0000);
    assert_eq!(nav.counters().crossings_detected, 1);
    assert_eq!(nav.counters().magnets_rejected, 1);
    assert_eq!(*nav.estimate(), before);
    assert!(
        log.any(|e| matches!(e, Event::MagnetRejected { reason: MagnetRejection::OutsideGate { .. }, .. }))
    );
}

#[test]
fn a_crossing_of_a_mapped_magnet_corrects_the_position() {
    let (route, profile) = straight();
    // The robot believes it is at the origin; the bar sees the magnet at (0, 0) 10 mm to its
    // left, so the robot is 10 mm right of where it believes.
    let magnets = [Point::new(0.0, 0.0)];
    let mut nav = Navigator::new(config(EstimatorMode::EncoderImuHall), &route, profile, &magnets);
    let mut log = Log::default();
    // Bits 8 and 9: centroid at (8.5 − 7.5)·0.01 = 10 mm left of the bar centre.
    let pattern = 0b11 << 8;
    cross_once(&mut nav, &mut log, pattern);
    assert_eq!(nav.counters().magnets_accepted, 1);
    let y = nav.estimate().pose().y_m;
    // K = P/(P + R) on the lateral axis, with P = 25e-6 and R from the physics of one pattern:
    // pitch²/12 + floor² = 1e-4/12 + (0.2 mm)²: y moves by −0.01·K.
    let r = 1e-4 / 12.0 + 0.04e-6;
    assert!((y - (-0.01 * 25e-6 / (25e-6 + r))).abs() < 1e-9, "y {y}");
}

#[test]
fn a_magnet_fixed_and_crossed_again_without_travel_outside_the_gate_does_not_widen_the_filter() {
    let (route, profile) = straight();
    let magnets = [Point::new(0.0, 0.0)];
    let mut nav = Navigator::new(config(EstimatorMode::EncoderImuHall), &route, profile, &magnets);
    let mut log = Log::default();
    cross_once(&mut nav, &mut log, 0b11 << 8);
    assert_eq!(nav.counters().magnets_accepted, 1);
    let fixed = *nav.estimate();
    // The bar lingers at the field's edge of the same magnet, the robot not having moved: bit 11
    // alone says the magnet is (11 − 7.5)·0.01 = 35 mm left, 25 mm from where the fix put it,
    // outside the gate. Widened, the filter would take it (d² 13.7 once widened) and move the
    // pose by a centimetre and more.
    nav.handle(Reading::HallBar { stamp: 20_000, pattern: 1 << 11 }, &mut log);
    nav.handle(Reading::HallBar { stamp: 30_000, pattern: 0 }, &mut log);
    assert_eq!(nav.counters().magnets_accepted, 1, "the lingering crossing is not a fix");
    assert_eq!(*nav.estimate(), fixed, "and changes nothing");
    assert!(
        log.any(|e| matches!(e, Event::MagnetRejected { reason: MagnetRejection::OutsideGate { .. }, .. }))
    );
    assert!(!log.any(|e| matches!(e, Event::LocalisationLost { .. })));
}

#[test]
fn a_crossing_at_the_bars_outermost_sensor_is_a_weak_lateral_fix() {
    let (route, profile) = straight();
    // The magnet lies 80 mm left of where the robot believes it is, 5 mm beyond the bar's last
    // sensor (bit 15, 75 mm left): only that sensor fires, so the bar reads 75 mm. The robot
    // is 5 mm left of its belief; the fix moves y by +5 mm·K with K = P/(P + R), P = 25e-6 and
    // R one pitch squared (1e-4, `EDGE_LATERAL_STD_PITCHES`) instead of pitch²/12 + floor².
    let magnets = [Point::new(0.0, 0.08)];
    let mut nav = Navigator::new(config(EstimatorMode::EncoderImuHall), &route, profile, &magnets);
    let mut log = Log::default();
    cross_once(&mut nav, &mut log, 1 << 15);
    assert_eq!(nav.counters().magnets_accepted, 1);
    let y = nav.estimate().pose().y_m;
    assert!((y - 0.005 * 25e-6 / (25e-6 + 1e-4)).abs() < 1e-9, "y {y}");
}

#[test]
fn a_fix_that_moves_the_estimate_re_times_the_reference_to_it() {
    let (route, profile) = straight();
    // A magnet the robot crosses 5 mm later than its odometry says.
    let magnets = [Point::new(0.10, 0.0)];
    let mut nav = Navigator::new(config(EstimatorMode::EncoderImuHall), &route, profile, &magnets);
    let mut log = Log::default();
    let per_count = core::f64::consts::PI * 0.15 / 4096.0;
    let (mut travelled_m, mut k) = (0.0f64, 0u64);
    let mut step = nav.control(0, &mut log);
    // Exact straight wheels until the estimate reads x = 0.105 m; the bar then says 0.10.
    while nav.estimate().pose().x_m < 0.105 {
        k += 1;
        travelled_m += step.wheels.left_mps * 0.01;
        let ticks = (travelled_m / per_count).floor() as i64;
        nav.handle(Reading::Encoders { stamp: k * 10_000, left_ticks: ticks, right_ticks: ticks }, &mut log);
        nav.handle(Reading::Gyro { stamp: k * 10_000, yaw_rate_radps: 0.0 }, &mut log);
        step = nav.control(k * 10_000, &mut log);
    }
    assert_eq!(step.mode, Mode::Tracking);
    let x_before = nav.estimate().pose().x_m;
    // The bar crosses the magnet centred (bits 7 and 8): the estimate moves back toward 0.10.
    nav.handle(Reading::HallBar { stamp: k * 10_000 + 5_000, pattern: 0b11 << 7 }, &mut log);
    nav.handle(Reading::HallBar { stamp: k * 10_000 + 6_000, pattern: 0 }, &mut log);
    assert_eq!(nav.counters().magnets_accepted, 1);
    let x = nav.estimate().pose().x_m;
    assert!(x < x_before - 0.001, "x {x_before} -> {x}");
    // The next step's reference stands where the corrected estimate, carried to that step's
    // stamp, projects.
    let now = k * 10_000 + 10_000;
    let at_now = nav.estimate_at(now).pose().x_m;
    let after = nav.control(now, &mut log).reference.s_m;
    assert!((after - at_now).abs() < 1e-6, "reference {after}, estimate {at_now}");
}

#[test]
fn standing_at_the_start_calibrates_the_gyro_bias_and_holds_the_heading() {
    let (route, profile) = straight();
    let mut config = config(EstimatorMode::EncoderImu);
    config.start_standstill_us = 2_000_000;
    let mut nav = Navigator::new(config, &route, profile, &[]);
    let mut log = Log::default();
    // A gyro that reads a constant 0.0008 rad/s (its bias) while the wheels stand still.
    for k in 0..200u64 {
        let stamp = k * 10_000;
        nav.handle(Reading::Gyro { stamp, yaw_rate_radps: 0.0008 }, &mut log);
        nav.handle(Reading::Encoders { stamp, left_ticks: 0, right_ticks: 0 }, &mut log);
        let step = nav.control(stamp, &mut log);
        assert_eq!(step.wheels, WheelSpeeds::default(), "the robot stands during the calibration");
    }
    // n zero-velocity updates of R = (0.002 rad/s)² on a prior P₀ = (0.001 rad/s)² move the
    // bias to z·nP₀/(nP₀ + R) = z·n/(n + 4). Of the 199 intervals, the first 9 come before the
    // robot counts as standing and the 10th is the first update: n = 190, give or take the
    // bias random walk's small share of P.
    let bias = nav.estimate().gyro_bias_radps();
    let closed_form = 0.0008 * 190.0 / 194.0;
    assert!((bias - closed_form).abs() < 2e-6, "bias {bias} vs {closed_form}");
    // Standing, the heading does not integrate the gyro (before the 10 intervals after which
    // the robot counts as standing, it integrates at most 0.0008 rad/s for 0.1 s).
    assert!(nav.estimate().pose().heading_rad.abs() <= 0.0008 * 0.11);
    assert!(log.any(|e| matches!(e, Event::GyroBiasCalibrated { .. })));
}

#[test]
fn silent_range_sensors_stop_the_robot_and_the_step_reports_that_mode() {
    let (route, profile) = straight();
    let mut config = config(EstimatorMode::Encoder);
    config.avoidance.enabled = true;
    let mut nav = Navigator::new(config, &route, profile, &[]);
    let mut log = Log::default();
    let mut last = None;
    // Encoders fresh every 10 ms and counting (the wheels turn as commanded), no range reading
    // ever: after stale_after (0.5 s) all 12 are faulty, more than max_faulty_sensors (4).
    for k in 0..80u64 {
        let stamp = k * 10_000;
        let ticks = k as i64;
        nav.handle(Reading::Encoders { stamp, left_ticks: ticks, right_ticks: ticks }, &mut log);
        last = Some(nav.control(stamp, &mut log));
        if k == 40 {
            assert_eq!(nav.mode(), Mode::Tracking, "fresh for 0.4 s");
        }
    }
    let step = last.unwrap();
    assert_eq!(step.mode, Mode::Stopped(StopReason::RangeSensorsFaulty));
    assert_eq!(step.wheels, WheelSpeeds::default());
    let stops = log.0.iter().filter(|(_, e)| matches!(e, Event::Stopped { .. })).count();
    assert_eq!(stops, 1, "one stop event, raised once");
    let (stamp, _) = log.0.iter().find(|(_, e)| matches!(e, Event::Stopped { .. })).unwrap();
    assert_eq!(*stamp, 510_000, "first tick past 0.5 s");
    assert!(log.any(|e| *e == Event::Slowed { reason: SlowReason::RangeSensorsDegraded }));
}

#[test]
fn resumed_says_which_stop_ended() {
    let (route, profile) = straight();
    let mut nav = Navigator::new(config(EstimatorMode::Encoder), &route, profile, &[]);
    let mut log = Log::default();
    nav.handle(Reading::Encoders { stamp: 0, left_ticks: 0, right_ticks: 0 }, &mut log);
    nav.control(0, &mut log);
    nav.control(200_000, &mut log);
    nav.handle(Reading::Encoders { stamp: 210_000, left_ticks: 0, right_ticks: 0 }, &mut log);
    let step = nav.control(210_000, &mut log);
    assert_eq!(step.mode, Mode::Tracking);
    assert!(log.any(|e| *e == Event::Resumed { from: StopReason::EncodersStale }));
}

/// The test wheels' travel per encoder count (0.15 m wheels, 4,096 counts a turn), m.
const PER_COUNT_M: f64 = core::f64::consts::PI * 0.15 / 4096.0;

/// Encoder readings at `stamp` of wheels that have travelled `left_m` and `right_m`.
fn feed_encoders(nav: &mut Navigator<'_>, log: &mut Log, stamp: Stamp, (left_m, right_m): (f64, f64)) {
    let counts = |m: f64| (m / PER_COUNT_M).floor() as i64;
    nav.handle(Reading::Encoders { stamp, left_ticks: counts(left_m), right_ticks: counts(right_m) }, log);
}

/// Closed loop on perfect kinematics: wheels do what they are told, encoders count exactly.
fn drive_to_rest(mut nav: Navigator<'_>, max_s: u64) -> (Pose, Log) {
    let mut log = Log::default();
    let mut pose = Pose::new(0.0, 0.0, 0.0);
    let (mut left_m, mut right_m) = (0.0f64, 0.0f64);
    let dt_us = 10_000u64;
    for k in 0..(max_s * 100) {
        let stamp = k * dt_us;
        feed_encoders(&mut nav, &mut log, stamp, (left_m, right_m));
        let step = nav.control(stamp, &mut log);
        if step.mode == Mode::Arrived {
            return (pose, log);
        }
        let dt = dt_us as f64 * 1e-6;
        let (l, r) = (step.wheels.left_mps * dt, step.wheels.right_mps * dt);
        left_m += l;
        right_m += r;
        pose = crate::kinematics::integrate_arc(pose, 0.5 * (l + r), (r - l) / 0.47);
    }
    panic!("no arrival in {max_s} s; mode {:?}", nav.mode());
}

#[test]
fn the_robot_comes_to_rest_on_the_goal_its_estimate_gives() {
    let (route, profile) = straight();
    let nav = Navigator::new(config(EstimatorMode::Encoder), &route, profile, &[]);
    let (pose, log) = drive_to_rest(nav, 60);
    // The stop rule: along the goal's heading within stop_tolerance_m (1 mm) of (3, 0); with
    // exact odometry the truth is there too, to a count (0.115 mm).
    assert!((pose.x_m - 3.0).abs() <= 0.001 + 1.2e-4, "x {}", pose.x_m);
    assert!(pose.y_m.abs() < 1e-3, "y {}", pose.y_m);
    let order: Vec<&Event> = log
        .0
        .iter()
        .map(|(_, e)| e)
        .filter(|e| matches!(e, Event::ReferenceFinished | Event::Arrived))
        .collect();
    assert_eq!(order, [&Event::ReferenceFinished, &Event::Arrived]);
}

#[test]
fn the_navigator_is_the_size_the_docs_state() {
    // docs/design.md states the footprint; the grid (129² cells) and the window tables dominate.
    let size = core::mem::size_of::<Navigator>();
    std::println!("size_of::<Navigator>() = {size}");
    let grid = crate::vfh::grid::MAX_GRID_CELLS * crate::vfh::grid::MAX_GRID_CELLS;
    assert!(size > grid, "the grid is held inline");
    assert!(size < 300_000, "{size} bytes");
}

/// Ticks with fresh encoders (standing still) and returns the last step's mode.
fn tick(nav: &mut Navigator<'_>, log: &mut Log, stamp: Stamp) -> Mode {
    nav.handle(Reading::Encoders { stamp, left_ticks: 0, right_ticks: 0 }, log);
    nav.control(stamp, log).mode
}

#[test]
fn pause_resume_emergency_stop_and_abort_go_through_the_supervisor() {
    let (route, profile) = straight();
    let mut nav = Navigator::new(config(EstimatorMode::Encoder), &route, profile, &[]);
    let mut log = Log::default();
    assert_eq!(tick(&mut nav, &mut log, 0), Mode::Tracking);
    nav.pause(10_000, &mut log);
    assert_eq!(tick(&mut nav, &mut log, 10_000), Mode::Stopped(StopReason::Paused));
    nav.resume(20_000, &mut log);
    assert_eq!(tick(&mut nav, &mut log, 20_000), Mode::Tracking);
    assert!(log.any(|e| *e == Event::Resumed { from: StopReason::Paused }));
    // The e-stop: resume is refused while it is engaged, accepted once it is released.
    nav.emergency_stop(30_000, true, &mut log);
    nav.resume(30_000, &mut log);
    assert_eq!(tick(&mut nav, &mut log, 30_000), Mode::Stopped(StopReason::EmergencyStop));
    nav.emergency_stop(40_000, false, &mut log);
    assert_eq!(tick(&mut nav, &mut log, 40_000), Mode::Stopped(StopReason::EmergencyStop), "latched");
    nav.resume(50_000, &mut log);
    assert_eq!(tick(&mut nav, &mut log, 50_000), Mode::Tracking);
    // The bumper latches too; an abort is final, and a new route is refused after it.
    nav.bumper(60_000, true, &mut log);
    assert_eq!(tick(&mut nav, &mut log, 60_000), Mode::Stopped(StopReason::Bumper));
    nav.abort(70_000, &mut log);
    nav.resume(70_000, &mut log);
    nav.set_route(70_000, &route, profile, &mut log);
    assert_eq!(tick(&mut nav, &mut log, 80_000), Mode::Stopped(StopReason::Aborted));
    assert!(!log.any(|e| *e == Event::RouteChanged));
}

#[test]
fn relocalising_sets_the_pose_and_a_new_route_starts_from_where_the_robot_is() {
    let (route, profile) = straight();
    let mut nav = Navigator::new(config(EstimatorMode::Encoder), &route, profile, &[]);
    let mut log = Log::default();
    tick(&mut nav, &mut log, 0);
    nav.relocalise(10_000, Pose::new(1.5, 0.01, 0.02), 0.002, 0.01, &mut log);
    let p = nav.estimate().pose();
    assert_eq!((p.x_m, p.y_m, p.heading_rad), (1.5, 0.01, 0.02));
    assert!((nav.estimate().pose_std().0 - 0.002).abs() < 1e-15);
    // The reference is re-timed to s = 1.5 m: the next step's reference stands there.
    let step = nav.control(10_000, &mut log);
    assert!((step.reference.s_m - 1.5).abs() < 1e-3, "reference at {}", step.reference.s_m);
    // A new route from (1.5, 0): 1 m to the left of the robot's heading... the robot is at its
    // start, so the reference starts at s = 0.
    let turn = Route::new(Pose::new(1.5, 0.0, 0.0), &[SegmentSpec::Line { length_m: 2.0 }]).unwrap();
    let spec = profile_spec();
    nav.set_route(20_000, &turn, SpeedProfile::new(&turn, &spec).unwrap(), &mut log);
    let step = nav.control(20_000, &mut log);
    assert_eq!(step.mode, Mode::Tracking);
    assert!(step.reference.s_m < 1e-3 && (step.reference.pose.x_m - 1.5).abs() < 1e-3);
    assert!(log.any(|e| *e == Event::RouteChanged));
    assert!(log.any(|e| matches!(e, Event::Relocalised { .. })));
}

/// Drives the estimator 0.2 m/s straight along +x with the gyro reading a wobble of ±`wobble`
/// rad/s every 10 ms (no net turn), and the bar crossing each magnet of `magnets_x` centred.
fn wobbling_drive(route: &Route, magnets: &[Point], wobble_radps: f64) -> Log {
    let mut nav = Navigator::new(config(EstimatorMode::EncoderImuHall), route, straight().1, magnets);
    let mut log = Log::default();
    let per_count = core::f64::consts::PI * 0.15 / 4096.0;
    let mut travelled = 0.0f64;
    for k in 0..400u64 {
        let stamp = k * 10_000;
        let rate = if k % 2 == 0 { wobble_radps } else { -wobble_radps };
        nav.handle(Reading::Gyro { stamp, yaw_rate_radps: rate }, &mut log);
        let counts = (travelled / per_count).floor() as i64;
        nav.handle(Reading::Encoders { stamp, left_ticks: counts, right_ticks: counts }, &mut log);
        let over = magnets.iter().any(|m| (m.x_m - travelled).abs() < 0.001);
        nav.handle(Reading::HallBar { stamp, pattern: if over { 0b11 << 7 } else { 0 } }, &mut log);
        travelled += 0.002;
    }
    log
}

#[test]
fn a_wobble_with_no_net_turn_keeps_the_heading_fix_of_a_straight_pair() {
    let (route, _) = straight();
    let magnets = [Point::new(0.2, 0.0), Point::new(0.6, 0.0)];
    // ±0.05 rad/s for 2 s: the intervals' |Δθ| add up to 0.1 rad, twice the 0.05 rad limit,
    // while the net turn is nothing. A fix, not a skip.
    let log = wobbling_drive(&route, &magnets, 0.05);
    assert_eq!(log.0.iter().filter(|(_, e)| matches!(e, Event::MagnetAccepted { .. })).count(), 2);
    assert!(log.any(|e| matches!(e, Event::HeadingFixed { from: 0, to: 1, .. })), "{:?}", log.0);
}

#[test]
fn magnets_on_two_straights_give_no_heading_fix() {
    // The same drive, but the route turns between the magnets' straights: the map says they
    // are no pair, whatever the robot's own heading did.
    let specs = [
        SegmentSpec::Line { length_m: 0.4 },
        SegmentSpec::Arc { radius_m: 1.0, turn_rad: 0.5 },
        SegmentSpec::Line { length_m: 1.0 },
    ];
    let route = Route::new(Pose::new(0.0, 0.0, 0.0), &specs).unwrap();
    let magnets = [Point::new(0.2, 0.0), Point::new(0.6, 0.0)];
    let log = wobbling_drive(&route, &magnets, 0.0);
    assert!(!log.any(|e| matches!(e, Event::HeadingFixed { .. })));
    assert!(log.any(|e| matches!(e, Event::HeadingFixSkipped { reason: HeadingFixSkip::NotStraight, .. })));
}

#[test]
fn a_robot_behind_its_reference_is_held_to_the_profile_speed_where_it_is() {
    // The wheels turn at half the cruise speed, 0.1 m/s, for 3 s while the reference runs on
    // (0.15 m/s² to 0.2 m/s in 1.333 s): 0.5·0.15·1.333² + 0.2·(3 − 1.333) = 0.467 m against the
    // robot's 0.30 m. The tracker alone asks v_r + k1·e1 = 0.2 + 0.167 m/s; where the robot is the
    // profile's speed is the cruise, so the cap is it and 10 % to catch up on: 0.22 m/s.
    let (route, profile) = straight();
    let mut nav = Navigator::new(config(EstimatorMode::Encoder), &route, profile, &[]);
    let mut log = Log::default();
    let per_count = core::f64::consts::PI * 0.15 / 4096.0;
    let mut last = None;
    for k in 0..=300u64 {
        let stamp = k * 10_000;
        let ticks = (0.1 * stamp as f64 * 1e-6 / per_count).floor() as i64;
        nav.handle(Reading::Encoders { stamp, left_ticks: ticks, right_ticks: ticks }, &mut log);
        last = Some(nav.control(stamp, &mut log));
    }
    let step = last.unwrap();
    assert_eq!(step.mode, Mode::Tracking);
    assert!((step.error.along_m - 0.1667).abs() < 0.005, "the reference is ahead: {}", step.error.along_m);
    let cap = (1.0 + controller::CATCH_UP_ALLOWANCE) * 0.2;
    assert!((step.twist.v_mps - cap).abs() < 1e-9, "v {} against the cap {cap}", step.twist.v_mps);
}

mod gyro;
mod rejoin;

/// A robot turning on the spot at `rate_radps` over `magnets` (one at the origin): gyro, encoders
/// (wheels ±rate·b/2) and the bar's pattern 10 mm left of its centre for the first 30 ms.
fn spin_over_a_magnet<'a>(route: &'a Route, magnets: &'a [Point], rate_radps: f64) -> (Navigator<'a>, Log) {
    let mut nav = Navigator::new(config(EstimatorMode::EncoderImuHall), route, straight().1, magnets);
    let mut log = Log::default();
    let per_count = core::f64::consts::PI * 0.15 / 4096.0;
    for k in 0..6u64 {
        let stamp = k * 10_000;
        nav.handle(Reading::Gyro { stamp, yaw_rate_radps: rate_radps }, &mut log);
        let wheel_m = rate_radps * 0.5 * 0.47 * k as f64 * 0.01;
        let counts = (wheel_m / per_count).round() as i64;
        nav.handle(Reading::Encoders { stamp, left_ticks: -counts, right_ticks: counts }, &mut log);
        nav.handle(Reading::HallBar { stamp, pattern: if k < 4 { 0b11 << 8 } else { 0 } }, &mut log);
    }
    (nav, log)
}

#[test]
fn a_magnet_crossed_while_turning_on_the_spot_is_rejected() {
    // First to last pattern is 30 ms with no travel: at 1.6 rad/s (the spin that crossed M7 in
    // `faults-45-straight` on the way to the magnet hold) the heading turns 0.048 rad there,
    // over `CROSSING_TURN_SLACK_RAD` (0.02); at 0.5 rad/s, 0.015 rad, under it.
    let (route, magnets) = (straight().0, [Point::new(0.0, 0.0)]);
    let (spun, log) = spin_over_a_magnet(&route, &magnets, 1.6);
    assert_eq!((spun.counters().magnets_accepted, spun.counters().magnets_rejected), (0, 1));
    let turning = log.0.iter().find_map(|(_, e)| match e {
        Event::MagnetRejected { reason: MagnetRejection::Turning { turn_rad, travel_m }, .. } => {
            Some((*turn_rad, *travel_m))
        }
        _ => None,
    });
    let (turn_rad, travel_m) = turning.expect("rejected as turning");
    assert!((turn_rad - 0.048).abs() < 0.005 && travel_m < 0.001, "{turn_rad} {travel_m}");
    let (slow, _) = spin_over_a_magnet(&route, &magnets, 0.5);
    assert_eq!((slow.counters().magnets_accepted, slow.counters().magnets_rejected), (1, 0));
}
