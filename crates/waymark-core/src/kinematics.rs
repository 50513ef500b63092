//! Differential-drive kinematics.
//!
//! Inputs: wheel ground speeds (m/s) or wheel travels (m); outputs: the body twist (v in m/s,
//! ω in rad/s) or the new pose. Frame: REP-103 body frame, ω counter-clockwise.
//!
//! Equations (paper Eq. 1, with ERRATA 2.1):
//! - v = (v_right + v_left)/2, ω = (v_right − v_left)/L (L the wheel base), and back:
//!   v_left = v − ωL/2, v_right = v + ωL/2. Equal wheel speeds drive straight; opposite ones turn
//!   on the spot; the turning radius is R = v/ω = (L/2)(v_right + v_left)/(v_right − v_left).
//! - Exact arc integration (ERRATA Eq. 2: the paper's Euler step is replaced): a travel Δs with
//!   heading change Δθ moves the pose along the chord of the arc,
//!   x' = x + Δs·sinc(Δθ/2)·cos(θ + Δθ/2), y' = y + Δs·sinc(Δθ/2)·sin(θ + Δθ/2), θ' = θ + Δθ.
//!   This is exact for constant curvature and reduces to the straight line at Δθ = 0.
//! - Limits keep the curvature: a command that exceeds a wheel's speed or the turn-rate limit is
//!   scaled down as a whole (v and ω by the same factor), so the robot slows on its intended arc
//!   instead of leaving it.

use crate::angle::sinc;
use crate::geometry::Pose;

/// The body twist: forward speed and yaw rate.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Twist {
    /// Forward speed, m/s.
    pub v_mps: f64,
    /// Yaw rate, rad/s, counter-clockwise.
    pub omega_radps: f64,
}

/// Ground speeds of the two wheels (the command a motor controller takes).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WheelSpeeds {
    /// Left wheel's ground speed, m/s (forward positive).
    pub left_mps: f64,
    /// Right wheel's ground speed, m/s (forward positive).
    pub right_mps: f64,
}

/// The drive's geometry and limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiffDrive {
    /// L: distance between the wheels' contact points, m.
    pub wheel_base_m: f64,
    /// Limit on each wheel's ground speed, and so on v.
    pub max_wheel_speed_mps: f64,
    /// Limit on |ω|, rad/s.
    pub max_turn_rate_radps: f64,
}

impl Default for DiffDrive {
    /// The paper's robot: 0.47 m wheel base, 1 m/s wheels, 120 °/s.
    fn default() -> Self {
        Self { wheel_base_m: 0.47, max_wheel_speed_mps: 1.0, max_turn_rate_radps: 120f64.to_radians() }
    }
}

impl DiffDrive {
    /// The wheel speeds of a twist: v ∓ ωL/2.
    pub fn wheels_from_twist(&self, twist: Twist) -> WheelSpeeds {
        let half = 0.5 * twist.omega_radps * self.wheel_base_m;
        WheelSpeeds { left_mps: twist.v_mps - half, right_mps: twist.v_mps + half }
    }

    /// The twist of two wheel speeds.
    pub fn twist_from_wheels(&self, wheels: WheelSpeeds) -> Twist {
        Twist {
            v_mps: 0.5 * (wheels.right_mps + wheels.left_mps),
            omega_radps: (wheels.right_mps - wheels.left_mps) / self.wheel_base_m,
        }
    }

    /// Scales `twist` by one factor in (0, 1] so that |ω| ≤ the turn-rate limit and both wheels
    /// stay within their speed limit: the curvature ω/v is kept.
    pub fn limit_keeping_curvature(&self, twist: Twist) -> Twist {
        let mut scale: f64 = 1.0;
        let omega = libm::fabs(twist.omega_radps);
        if omega > self.max_turn_rate_radps {
            scale = scale.min(self.max_turn_rate_radps / omega);
        }
        let wheels = self.wheels_from_twist(twist);
        let fastest = libm::fmax(libm::fabs(wheels.left_mps), libm::fabs(wheels.right_mps));
        if fastest > self.max_wheel_speed_mps {
            scale = scale.min(self.max_wheel_speed_mps / fastest);
        }
        Twist { v_mps: twist.v_mps * scale, omega_radps: twist.omega_radps * scale }
    }
}

/// Moves `pose` by a travel `ds_m` along an arc that turns by `dtheta_rad` (exact for constant
/// curvature; see the module docs).
pub fn integrate_arc(pose: Pose, ds_m: f64, dtheta_rad: f64) -> Pose {
    let chord = ds_m * sinc(0.5 * dtheta_rad);
    let along = libm::sincos(pose.heading_rad + 0.5 * dtheta_rad);
    arc_with(pose, chord, along, dtheta_rad)
}

/// [`integrate_arc`] from its parts, for a caller that has them already: the chord
/// Δs·sinc(Δθ/2) and (sin, cos) of the chord's heading θ + Δθ/2.
pub fn arc_with(pose: Pose, chord_m: f64, (sin, cos): (f64, f64), dtheta_rad: f64) -> Pose {
    Pose::new(pose.x_m + chord_m * cos, pose.y_m + chord_m * sin, pose.heading_rad + dtheta_rad)
}

/// Travel and heading change of the body from the two wheels' travels.
pub fn body_motion(wheel_base_m: f64, left_m: f64, right_m: f64) -> (f64, f64) {
    (0.5 * (left_m + right_m), (right_m - left_m) / wheel_base_m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;

    const DRIVE: DiffDrive =
        DiffDrive { wheel_base_m: 0.47, max_wheel_speed_mps: 1.0, max_turn_rate_radps: 2.0 };

    #[test]
    fn wheel_twist_round_trip_and_spin_on_the_spot() {
        let w = DRIVE.wheels_from_twist(Twist { v_mps: 0.2, omega_radps: 0.5 });
        assert!((w.left_mps - (0.2 - 0.5 * 0.235)).abs() < 1e-12);
        let t = DRIVE.twist_from_wheels(w);
        assert!((t.v_mps - 0.2).abs() < 1e-12 && (t.omega_radps - 0.5).abs() < 1e-12);
        let spin = DRIVE.twist_from_wheels(WheelSpeeds { left_mps: -0.1, right_mps: 0.1 });
        assert_eq!(spin.v_mps, 0.0);
        assert!((spin.omega_radps - 0.2 / 0.47).abs() < 1e-12);
    }

    #[test]
    fn quarter_circle_lands_on_closed_form_point() {
        // Radius 1 m, a quarter turn to the left from the origin facing +x ends at (1, 1), +y.
        let quarter = integrate_arc(Pose::new(0.0, 0.0, 0.0), PI / 2.0, PI / 2.0);
        assert!((quarter.x_m - 1.0).abs() < 1e-12 && (quarter.y_m - 1.0).abs() < 1e-12);
        assert!((quarter.heading_rad - PI / 2.0).abs() < 1e-12);
        // Many small steps of the same arc agree with one big one.
        let mut p = Pose::new(0.0, 0.0, 0.0);
        for _ in 0..1000 {
            p = integrate_arc(p, PI / 2000.0, PI / 2000.0);
        }
        assert!((p.x_m - 1.0).abs() < 1e-9 && (p.y_m - 1.0).abs() < 1e-9);
    }

    #[test]
    fn right_turn_of_radius_half_metre() {
        // Clockwise half circle of radius 0.5 m: from (0,0) facing +x to (0,−1) facing −x.
        let p = integrate_arc(Pose::new(0.0, 0.0, 0.0), 0.5 * PI, -PI);
        assert!(p.x_m.abs() < 1e-12 && (p.y_m + 1.0).abs() < 1e-12);
        assert!((p.heading_rad.abs() - PI).abs() < 1e-12);
    }

    #[test]
    fn limits_keep_curvature() {
        let cmd = Twist { v_mps: 1.5, omega_radps: 1.0 };
        let limited = DRIVE.limit_keeping_curvature(cmd);
        let w = DRIVE.wheels_from_twist(limited);
        assert!((w.right_mps - 1.0).abs() < 1e-12, "fastest wheel on its limit");
        assert!((limited.omega_radps / limited.v_mps - 1.0 / 1.5).abs() < 1e-12);
        let spin = DRIVE.limit_keeping_curvature(Twist { v_mps: 0.1, omega_radps: 4.0 });
        assert!((spin.omega_radps - 2.0).abs() < 1e-12 && (spin.v_mps - 0.05).abs() < 1e-12);
    }
}
