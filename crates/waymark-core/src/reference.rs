//! The timed reference: where the robot should be, and how fast, at each time.
//!
//! Inputs: the [`Route`], its [`SpeedProfile`], and the time since the reference started
//! (seconds, computed from integer stamps). Output: the reference pose (x_r, y_r, θ_r), the
//! speeds v_r = v(t) and ω_r = v(t)·κ(s(t)), and whether the reference has finished.
//!
//! Re-timing (after an avoidance manoeuvre): the reference clock is shifted so that it reads
//! `profile.time_at(s)` at the arc length where the robot is, so it does not race to catch up.

use crate::geometry::Pose;
use crate::profile::SpeedProfile;
use crate::route::Route;

/// The reference at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceState {
    /// Where the robot should be.
    pub pose: Pose,
    /// Its arc length along the route, m.
    pub s_m: f64,
    /// v_r, m/s.
    pub v_mps: f64,
    /// ω_r = v_r·κ(s), rad/s.
    pub omega_radps: f64,
    /// The profile has come to rest on the goal.
    pub finished: bool,
}

/// The reference state `t_s` seconds into the profile.
pub fn reference_at(route: &Route, profile: &SpeedProfile, t_s: f64) -> ReferenceState {
    let state = profile.at(t_s);
    ReferenceState {
        pose: route.pose_at(state.s_m),
        s_m: state.s_m,
        v_mps: state.v_mps,
        omega_radps: state.v_mps * route.curvature_at(state.s_m),
        finished: t_s >= profile.duration_s(),
    }
}
