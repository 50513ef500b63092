//! The controller: from the estimate and the reference to a twist the drive can follow.
//!
//! Inputs: the estimated pose, the reference (pose, v_r, s_r), the route, the reference clock's
//! rate, the goal. Output: the twist (v m/s, ω rad/s), limited keeping its curvature, and the
//! tracking errors it acted on.
//!
//! - **Tracking**: the Lyapunov tracker ([`crate::tracker`], Eq. 20) with k3 raised for damping
//!   at speed ([`TrackerGains::damped`]), and a curvature feed-forward that looks ahead:
//!   ω_r = v_r·κ(s_r + v_r·T_p). A differential drive cannot change its wheel speeds at once, so
//!   at a joint between a line and an arc (a step in κ) the robot turns late by about its drive's
//!   response time; starting the turn T_p earlier splits the error on both sides of the joint
//!   instead of leaving it all after (the preview of a path-following controller's look-ahead).
//!   Both are `ControllerConfig` keys, 0 and 0 giving the plain tracker.
//! - **Settling**, after the reference has come to rest on the goal: the robot closes along the
//!   goal's heading, v = sign(e1)·max(k1|e1|, v_settle), ω = k3·e3, and the stop rule holds when
//!   |e1| ≤ `stop_tolerance_m` with the estimate within 2·`goal_tolerance_m` of the goal. The
//!   tracker alone (v = k1 e1) would take ever longer to close the last millimetres, and a
//!   robot stopped on a distance rule stops on that circle's edge: past the goal by the distance
//!   it overshot while braking (the drive's lag times the braking rate over k1; 9-10 mm at
//!   0.5 m/s on the paper's robot). Beyond 2·`goal_tolerance_m` (a lateral error the tracker
//!   cannot remove at v_r = 0) the final approach turns toward the goal point (or away, to back
//!   onto it when it lies behind) and drives, v = k1·d·cos(e), ω = k3·e, e the bearing error.
//! - **The rejoin** after a detour (or any re-time, [`super::clock::Rejoin`]): |v| is capped at
//!   the route's cruise speed (× the degraded ratio while slowed), ω scaled with it to keep the
//!   curvature ([`cap_speed`]). Kanayama's v = v_r·cos e3 + k1·e1 would otherwise close a
//!   lateral gap at k1 times its along-heading part: 0.75 m/s at a 0.2 m/s cruise. Settling is
//!   capped so too (its approach, v = k1·d, can begin well off the goal after a detour).
//! - **The route's speed where the robot is**, while tracking (not rejoining): |v| is capped at
//!   (1 + [`CATCH_UP_ALLOWANCE`]) times the higher of v_r and the profile's speed at the robot's
//!   own place on the route (the reference's arc length less e1), ω scaled with it. A robot
//!   behind its reference gets v = v_r·cos e3 + k1·e1 from the tracker, and k1·e1 took it into
//!   the next arc at the straight's speed: 1 m/s into an r = 0.4 m U whose limit is 0.63 m/s,
//!   0.25 m behind, the turn rate saturated and the robot weaved ±0.4 m for the rest of the
//!   route. The profile's speed where the robot is brakes it for the arc ahead as the reference
//!   was braked; the allowance still closes a lag on a straight.
//! - **Limits**: v and ω are scaled together so that |ω| ≤ ω_max and no wheel exceeds its speed
//!   ([`DiffDrive::limit_keeping_curvature`]).

use crate::angle::wrap_angle;
use crate::geometry::{Point, Pose};
use crate::kinematics::{DiffDrive, Twist};
use crate::reference::ReferenceState;
use crate::route::Route;
use crate::tracker::{track, TrackerGains, TrackingError};

/// The controller's gains and tolerances.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerConfig {
    /// Eq. 20's gains.
    pub gains: TrackerGains,
    /// ζ_min: k3 is raised where the fixed gains give the lateral loop less damping than this.
    pub min_damping_ratio: f64,
    /// T_p: the curvature feed-forward looks this far ahead in time, s.
    pub curvature_preview_s: f64,
    /// Settling accepts an estimate within 2× this of the goal; beyond it, the final approach.
    pub goal_tolerance_m: f64,
    /// The stop rule: along the goal's heading, the estimate within this of the goal, m.
    pub stop_tolerance_m: f64,
    /// v_settle: the least speed while settling, m/s.
    pub settle_speed_mps: f64,
    /// The rejoin after a detour ends once the robot is this near the route, m
    /// ([`super::clock::Rejoin`]).
    pub rejoin_tolerance_m: f64,
    /// …and its heading this near the route's, rad.
    pub rejoin_heading_tolerance_rad: f64,
}

impl Default for ControllerConfig {
    fn default() -> Self {
        Self {
            gains: TrackerGains::default(),
            min_damping_ratio: 0.7,
            curvature_preview_s: 0.1,
            goal_tolerance_m: 0.01,
            stop_tolerance_m: 0.001,
            settle_speed_mps: 0.01,
            rejoin_tolerance_m: 0.02,
            rejoin_heading_tolerance_rad: 5f64.to_radians(),
        }
    }
}

/// What settling commands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Settle {
    /// Drive this twist.
    Drive(Twist),
    /// The stop rule holds: stand.
    AtGoal,
}

/// Tracking: the twist for the reference running at `rate` (module docs) and the errors.
pub fn track_reference(
    config: &ControllerConfig,
    route: &Route,
    pose: Pose,
    reference: &ReferenceState,
    rate: f64,
) -> (Twist, TrackingError) {
    let v_r = reference.v_mps * rate;
    let ahead_s = reference.s_m + reference.v_mps * config.curvature_preview_s;
    let feedforward = Twist { v_mps: v_r, omega_radps: v_r * route.curvature_at(ahead_s) };
    let gains = config.gains.damped(v_r, config.min_damping_ratio);
    track(&gains, pose, reference.pose, feedforward)
}

/// Settling on the goal pose (module docs).
pub fn settle(config: &ControllerConfig, pose: Pose, goal: Pose) -> Settle {
    let distance = pose.position().distance_to(goal.position());
    let reach = 2.0 * config.goal_tolerance_m;
    if distance > reach {
        return Settle::Drive(approach(&config.gains, pose, goal.position()));
    }
    let e = TrackingError::between(pose, goal);
    if libm::fabs(e.along_m) <= config.stop_tolerance_m {
        return Settle::AtGoal;
    }
    let speed = (config.gains.k1_per_s * libm::fabs(e.along_m)).max(config.settle_speed_mps);
    let v_mps = libm::copysign(speed, e.along_m);
    Settle::Drive(Twist { v_mps, omega_radps: config.gains.k3_per_s * e.heading_rad })
}

/// The final approach to `goal`: turn toward it (or away, backing onto it when it lies behind).
fn approach(gains: &TrackerGains, pose: Pose, goal: Point) -> Twist {
    let (ahead, left) = pose.to_body(goal);
    let distance = libm::hypot(ahead, left);
    let backwards = ahead < 0.0;
    let bearing = libm::atan2(left, ahead);
    let error = if backwards { wrap_angle(bearing + core::f64::consts::PI) } else { bearing };
    let v = gains.k1_per_s * distance * libm::cos(error) * if backwards { -1.0 } else { 1.0 };
    Twist { v_mps: v, omega_radps: gains.k3_per_s * error }
}

/// Tracking, the robot may drive this much faster than the profile's speed where it is (or the
/// reference's, if higher), a ratio: enough to close a lag, never enough to enter an arc at the
/// straight's speed (module docs).
pub const CATCH_UP_ALLOWANCE: f64 = 0.1;

/// A magnet fix that would make the tracker ask this much above the cruise speed (k1·Δ over
/// v_c) re-times the reference instead (`navigator` module docs).
pub const FIX_SPEED_EXCESS: f64 = 0.025;

/// The twist slowed to at most `max_speed_mps`, keeping its curvature (a turn on the spot,
/// v = 0, is left as it is).
pub fn cap_speed(twist: Twist, max_speed_mps: f64) -> Twist {
    let speed = libm::fabs(twist.v_mps);
    if speed <= max_speed_mps {
        return twist;
    }
    let scale = max_speed_mps.max(0.0) / speed;
    Twist { v_mps: twist.v_mps * scale, omega_radps: twist.omega_radps * scale }
}

/// The drive's limits, keeping the curvature.
pub fn limit(drive: &DiffDrive, twist: Twist) -> Twist {
    drive.limit_keeping_curvature(twist)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::integrate_arc;

    #[test]
    fn a_speed_cap_keeps_the_curvature() {
        let capped = cap_speed(Twist { v_mps: 0.5, omega_radps: 1.0 }, 0.2);
        assert_eq!((capped.v_mps, capped.omega_radps), (0.2, 0.4));
        let backwards = cap_speed(Twist { v_mps: -0.5, omega_radps: 1.0 }, 0.2);
        assert_eq!((backwards.v_mps, backwards.omega_radps), (-0.2, 0.4));
        let slow = Twist { v_mps: 0.1, omega_radps: 1.0 };
        assert_eq!(cap_speed(slow, 0.2), slow);
        let spin = Twist { v_mps: 0.0, omega_radps: 3.0 };
        assert_eq!(cap_speed(spin, 0.2), spin);
    }

    #[test]
    fn settling_closes_along_the_heading_and_stops_within_the_stop_tolerance() {
        let config = ControllerConfig::default();
        let goal = Pose::new(8.0, 0.0, 0.0);
        // 12 mm past the goal, 2 mm to its left: backs up at k1·e1 = 0.012 m/s.
        let mut pose = Pose::new(8.012, 0.002, 0.0);
        let Settle::Drive(first) = settle(&config, pose, goal) else { panic!("must drive") };
        assert!((first.v_mps + 0.012).abs() < 1e-12 && first.omega_radps == 0.0);
        let dt = 0.01;
        let mut ticks = 0;
        while let Settle::Drive(t) = settle(&config, pose, goal) {
            pose = integrate_arc(pose, t.v_mps * dt, t.omega_radps * dt);
            ticks += 1;
            assert!(ticks < 1000, "settling must end");
        }
        // Stopped within 1 mm along, never past it on the other side by more than a tick's travel.
        assert!((pose.x_m - 8.0).abs() <= 0.001 + 1e-12, "x {}", pose.x_m);
        assert!(pose.x_m >= 8.0 - 1e-12, "closing from behind stops before crossing");
        // Below k1·e1 = 0.01 m/s the settle speed floors it: 12 → 10 mm at k1 e1, then 9 mm at
        // 1 cm/s (0.9 s): about 0.2 s + 0.9 s.
        assert!((90..=130).contains(&ticks), "{ticks} ticks");
    }

    #[test]
    fn far_from_the_goal_settling_approaches_it() {
        let config = ControllerConfig::default();
        let goal = Pose::new(0.0, 0.0, 0.0);
        // 5 cm to the right of the goal, facing +x: turn left toward it.
        let Settle::Drive(t) = settle(&config, Pose::new(0.0, -0.05, 0.0), goal) else { panic!() };
        assert!(t.omega_radps > 0.0);
        // Behind: drive forward; ahead of it: back up.
        let Settle::Drive(t) = settle(&config, Pose::new(-0.05, 0.0, 0.0), goal) else { panic!() };
        assert!((t.v_mps - 0.05).abs() < 1e-12 && t.omega_radps.abs() < 1e-12);
        let Settle::Drive(t) = settle(&config, Pose::new(0.05, 0.0, 0.0), goal) else { panic!() };
        assert!((t.v_mps + 0.05).abs() < 1e-12);
    }

    #[test]
    fn the_preview_turns_before_the_joint() {
        use crate::route::SegmentSpec;
        let specs = [SegmentSpec::Line { length_m: 1.0 }, SegmentSpec::Arc { radius_m: 1.0, turn_rad: 1.0 }];
        let route = Route::new(Pose::new(0.0, 0.0, 0.0), &specs).unwrap();
        let config = ControllerConfig::default();
        // 5 cm before the joint at 1 m/s: 0.1 s of preview reaches into the arc (κ = 1).
        let at = |s: f64| ReferenceState {
            pose: route.pose_at(s),
            s_m: s,
            v_mps: 1.0,
            omega_radps: 0.0,
            finished: false,
        };
        let (t, _) = track_reference(&config, &route, route.pose_at(0.95), &at(0.95), 1.0);
        assert!((t.omega_radps - 1.0).abs() < 1e-12);
        let (t, _) = track_reference(&config, &route, route.pose_at(0.85), &at(0.85), 1.0);
        assert!(t.omega_radps.abs() < 1e-12);
    }
}
