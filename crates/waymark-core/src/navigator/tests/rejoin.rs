//! The re-time after a detour and the rejoin that follows it: where the reference is put back
//! on the route, and the speed the robot comes back at.

use super::*;

/// A U: 2 m east, a half turn left of radius 0.4 m, 2 m back west 0.8 m north of the first
/// leg, with the lab's speeds.
fn u_route() -> (Route, SpeedProfile) {
    let segments = [
        SegmentSpec::Line { length_m: 2.0 },
        SegmentSpec::Arc { radius_m: 0.4, turn_rad: core::f64::consts::PI },
        SegmentSpec::Line { length_m: 2.0 },
    ];
    let route = Route::new(Pose::new(0.0, 0.0, 0.0), &segments).unwrap();
    let profile = SpeedProfile::new(&route, &profile_spec()).unwrap();
    (route, profile)
}

/// Relocalises `nav` at x = 1 m on the U's first leg; then the wheels turn the robot 90° left
/// on the spot and drive it 0.45 m north, whatever the navigator asks (the sonars, if any, see
/// nothing: +Inf); then a pause and a resume. Returns the reference's arc length on the first
/// step and on the step after the resume, m.
fn paused_north_of_the_first_leg(nav: &mut Navigator<'_>, log: &mut Log) -> (f64, f64) {
    nav.relocalise(0, Pose::new(1.0, 0.0, 0.0), 0.002, 0.01, log);
    let quarter = 0.5 * core::f64::consts::FRAC_PI_2 * 0.47;
    let mut first_s_m = f64::NAN;
    for k in 0..=200u64 {
        let stamp = 10_000 + k * 10_000;
        let f = |k: u64, n: u64| (k.min(n) as f64) / n as f64;
        let (turn, ahead) = (quarter * f(k, 100), 0.45 * f(k.saturating_sub(100), 100));
        feed_encoders(nav, log, stamp, (ahead - turn, ahead + turn));
        if k % 10 == 0 {
            for sensor in 0..12u8 {
                nav.handle(Reading::Range { stamp, sensor, range_m: f64::INFINITY }, log);
            }
        }
        let step = nav.control(stamp, log);
        if k == 0 {
            first_s_m = step.reference.s_m;
        }
    }
    let p = nav.estimate().pose();
    assert!((p.x_m - 1.0).abs() < 0.01 && (p.y_m - 0.45).abs() < 0.01, "{p:?}");
    nav.pause(2_020_000, log);
    nav.resume(2_030_000, log);
    (first_s_m, nav.control(2_030_000, log).reference.s_m)
}

/// A robot 0.45 m north of the U's first leg at x = 1 m (as a detour leaves it) is 0.35 m from
/// the second leg: re-timed on the whole route it would skip the turn and most of the route
/// (s = 2 + 0.4·π + 1 = 4.257 m). The avoider tracked its progress on the first leg (s = 1 m),
/// and a re-time (here a pause and a resume) searches about that.
#[test]
fn a_re_time_after_a_detour_keeps_to_the_stretch_of_the_route_the_robot_was_passing() {
    let (route, profile) = u_route();
    let mut config = config(EstimatorMode::Encoder);
    config.avoidance.enabled = true;
    let mut nav = Navigator::new(config, &route, profile, &[]);
    let (_, resumed_s_m) = paused_north_of_the_first_leg(&mut nav, &mut Log::default());
    assert!((resumed_s_m - 1.0).abs() < 0.01, "reference at s = {resumed_s_m}");
}

/// The same U without avoidance: a robot paused 0.45 m north of the first leg at x = 1 m is
/// nearer the second leg (0.35 m), but its reference stood with it at the pause, about s = 1.3
/// m; the resume's re-time searches within 0.5 m of that, and finds the first leg (s = 1 m),
/// where the whole route would give s = 4.257 m.
#[test]
fn a_resume_without_avoidance_re_times_about_the_reference_that_stood_with_the_robot() {
    let (route, profile) = u_route();
    let mut nav = Navigator::new(config(EstimatorMode::Encoder), &route, profile, &[]);
    let (relocalised_s_m, resumed_s_m) = paused_north_of_the_first_leg(&mut nav, &mut Log::default());
    // Relocalised at x = 1 m: that re-time searches the whole route (s = 1 m).
    assert!((relocalised_s_m - 1.0).abs() < 0.01, "relocalised at s = {relocalised_s_m}");
    assert!((resumed_s_m - 1.0).abs() < 0.01, "reference at s = {resumed_s_m}");
}

/// A robot put 0.5 m beside the straight, heading 45° toward it, the reference re-timed to its
/// projection: Kanayama's v = v_r·cos e3 + k1·e1 would ask 0.2·cos 45° + 1·0.354 = 0.495 m/s
/// (e1 = 0.5·sin 45°). The rejoin caps it at the cruise speed and runs the reference slower by
/// the same ratio, and the robot still arrives.
#[test]
fn a_rejoin_from_beside_the_route_never_exceeds_the_cruise_speed() {
    let (route, profile) = straight();
    let mut nav = Navigator::new(config(EstimatorMode::Encoder), &route, profile, &[]);
    let mut log = Log::default();
    tick(&mut nav, &mut log, 0);
    let mut pose = Pose::new(1.0, 0.5, -core::f64::consts::FRAC_PI_4);
    nav.relocalise(10_000, pose, 0.002, 0.01, &mut log);
    let (mut left_m, mut right_m) = (0.0f64, 0.0f64);
    let (mut max_v, mut max_off_route_v, mut first_v) = (0.0f64, 0.0f64, None);
    let mut early_s = (0.0f64, 0.0f64);
    for k in 1..6_000u64 {
        let stamp = k * 10_000;
        feed_encoders(&mut nav, &mut log, stamp, (left_m, right_m));
        let step = nav.control(stamp, &mut log);
        if step.mode == Mode::Arrived {
            // Capped while off the route; after it, the tracker's own k1·e1 (issue #10: 5 %).
            assert!(max_off_route_v <= 0.2 + 1e-12, "max v off the route {max_off_route_v}");
            assert!(max_v <= 1.05 * 0.2, "max v {max_v}");
            // The reference over the first 0.5 s: 0.1 m at its own 0.2 m/s; the cap's ratio is
            // 0.2 / 0.495 = 0.40 at first and rises as e1 shrinks (0.045 m measured).
            let first_half_second = early_s.1 - early_s.0;
            assert!(first_half_second < 0.6 * 0.1, "{first_half_second} m in the first 0.5 s");
            let first: f64 = first_v.unwrap_or(0.0);
            assert!((first - 0.2).abs() < 1e-9, "the cap binds at once: {first}");
            // Settling accepts an estimate within 2·goal_tolerance_m of the goal (the tracker's
            // lateral convergence with these gains is over-damped: 0.5 m → 0.02 m over 2 m).
            let reach = 2.0 * ControllerConfig::default().goal_tolerance_m;
            let off = libm::hypot(pose.x_m - 3.0, pose.y_m);
            assert!(off <= reach + 0.002, "{pose:?}");
            return;
        }
        first_v.get_or_insert(step.twist.v_mps);
        if k == 1 {
            early_s.0 = step.reference.s_m;
        }
        if k == 51 {
            early_s.1 = step.reference.s_m;
        }
        max_v = max_v.max(step.twist.v_mps.abs());
        if pose.y_m.abs() > 0.02 {
            max_off_route_v = max_off_route_v.max(step.twist.v_mps.abs());
        }
        let (l, r) = (step.wheels.left_mps * 0.01, step.wheels.right_mps * 0.01);
        left_m += l;
        right_m += r;
        pose = crate::kinematics::integrate_arc(pose, 0.5 * (l + r), (r - l) / 0.47);
    }
    panic!("no arrival; mode {:?}", nav.mode());
}
