//! Per-tick rows (`trajectory.csv`) and stamped events (`events.jsonl`).
//!
//! [`TrajectoryRow`] is the one type of `trajectory.csv`: the file's header is its serde names,
//! with units in every name. It keeps radians in memory; the file has degrees (REP-103 angles
//! are radians inside, degrees in files). Numbers are rounded to 10⁻⁶ of their unit and written
//! as the shortest decimal that reads back as that number; `t_s` is exact at any `dt_s`, and
//! `t_us` is the integer stamp beside it.

use crate::event_line::{seconds, EventLine, EventNamer};
use crate::metrics::Metrics;
use crate::scenario::Prepared;
use serde::{Serialize, Serializer};
use waymark_core::angle::rad_to_deg;
use waymark_core::ekf::Ekf;
use waymark_core::events::{Event, StopReason};
use waymark_core::geometry::Pose;
use waymark_core::navigator::{ControlStep, Manoeuvre, Mode};
use waymark_core::Stamp;

/// A number rounded to 10⁻⁶, empty if not finite (no NaN in any output).
fn micro<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    crate::event_line::decimals(*x, 6).serialize(s)
}

/// To 6 significant digits (a covariance term, far below a micrometre).
fn six_digits<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    crate::event_line::significant(*x, 6).serialize(s)
}

/// Radians as degrees, rounded to 10⁻⁶ °.
fn deg<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    micro(&rad_to_deg(*x), s)
}

/// The supervisor's mode as one snake_case word (`avoiding_steering`, `stopped`, …).
pub fn mode_name(mode: Mode) -> &'static str {
    match mode {
        Mode::Calibrating => "calibrating",
        Mode::Tracking => "tracking",
        Mode::Avoiding(Manoeuvre::Steering) => "avoiding_steering",
        Mode::Avoiding(Manoeuvre::Spinning { .. }) => "avoiding_spinning",
        Mode::Avoiding(Manoeuvre::BackingUp { .. }) => "avoiding_backing_up",
        Mode::Avoiding(Manoeuvre::FollowingPlan) => "avoiding_following_plan",
        Mode::Settling => "settling",
        Mode::Arrived => "arrived",
        Mode::Stopped(_) => "stopped",
        Mode::GaveUp(_) => "gave_up",
    }
}

/// One tick of a run: a line of `trajectory.csv`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct TrajectoryRow {
    /// Seconds from the start, exact (`t_us` / 10⁶).
    pub t_s: f64,
    /// The tick's stamp, µs.
    pub t_us: u64,
    /// The supervisor's mode after this tick's control step ([`mode_name`]).
    pub mode: &'static str,
    /// For `stopped`, why (snake_case); else empty.
    pub stop_reason: Option<StopReason>,
    #[serde(serialize_with = "micro")]
    pub true_x_m: f64,
    #[serde(serialize_with = "micro")]
    pub true_y_m: f64,
    #[serde(rename = "true_heading_deg", serialize_with = "deg")]
    pub true_heading_rad: f64,
    #[serde(serialize_with = "micro")]
    pub est_x_m: f64,
    #[serde(serialize_with = "micro")]
    pub est_y_m: f64,
    #[serde(rename = "est_heading_deg", serialize_with = "deg")]
    pub est_heading_rad: f64,
    #[serde(serialize_with = "micro")]
    pub est_x_std_m: f64,
    #[serde(serialize_with = "micro")]
    pub est_y_std_m: f64,
    /// The x-y term of the position covariance, m² (6 significant digits), so that the full 2×2
    /// position covariance can be rebuilt with the two standard deviations.
    #[serde(serialize_with = "six_digits")]
    pub est_xy_cov_m2: f64,
    #[serde(rename = "est_heading_std_deg", serialize_with = "deg")]
    pub est_heading_std_rad: f64,
    #[serde(rename = "gyro_bias_est_dps", serialize_with = "deg")]
    pub gyro_bias_est_radps: f64,
    /// The estimated common and differential wheel-scale errors (ratios, 10⁻⁶).
    #[serde(serialize_with = "micro")]
    pub wheel_scale_common_est: f64,
    #[serde(serialize_with = "micro")]
    pub wheel_scale_differential_est: f64,
    #[serde(serialize_with = "micro")]
    pub ref_x_m: f64,
    #[serde(serialize_with = "micro")]
    pub ref_y_m: f64,
    #[serde(rename = "ref_heading_deg", serialize_with = "deg")]
    pub ref_heading_rad: f64,
    #[serde(serialize_with = "micro")]
    pub ref_v_mps: f64,
    #[serde(rename = "ref_omega_dps", serialize_with = "deg")]
    pub ref_omega_radps: f64,
    #[serde(serialize_with = "micro")]
    pub cmd_v_mps: f64,
    #[serde(rename = "cmd_omega_dps", serialize_with = "deg")]
    pub cmd_omega_radps: f64,
    #[serde(serialize_with = "micro")]
    pub cmd_left_mps: f64,
    #[serde(serialize_with = "micro")]
    pub cmd_right_mps: f64,
    #[serde(serialize_with = "micro")]
    pub true_v_mps: f64,
    #[serde(rename = "true_omega_dps", serialize_with = "deg")]
    pub true_omega_radps: f64,
    #[serde(serialize_with = "micro")]
    pub err_along_m: f64,
    #[serde(serialize_with = "micro")]
    pub err_lateral_m: f64,
    #[serde(rename = "err_heading_deg", serialize_with = "deg")]
    pub err_heading_rad: f64,
    #[serde(serialize_with = "micro")]
    pub cross_track_m: f64,
    #[serde(serialize_with = "micro")]
    pub estimation_error_m: f64,
    /// The route point the cross-track metric projects the truth on (not a CSV column: the
    /// plots measure tracking errors against it while the reference is paused for avoidance).
    #[serde(skip)]
    pub route_x_m: f64,
    #[serde(skip)]
    pub route_y_m: f64,
}

pub struct Recorder {
    magnet_names: Vec<String>,
}

impl Recorder {
    pub fn new(prepared: &Prepared) -> Self {
        let magnet_names = prepared.scenario.map.magnets.iter().map(|m| m.name.clone()).collect();
        Self { magnet_names }
    }

    /// This tick's row.
    pub fn row(
        &self,
        now: Stamp,
        truth: Pose,
        (v, omega): (f64, f64),
        ekf: &Ekf,
        step: &ControlStep,
        metrics: &Metrics,
    ) -> TrajectoryRow {
        let est = ekf.pose();
        let (sx, sy, sth) = ekf.pose_std();
        TrajectoryRow {
            t_s: seconds(now),
            t_us: now,
            mode: mode_name(step.mode),
            stop_reason: match step.mode {
                Mode::Stopped(reason) | Mode::GaveUp(reason) => Some(reason),
                _ => None,
            },
            true_x_m: truth.x_m,
            true_y_m: truth.y_m,
            true_heading_rad: truth.heading_rad,
            est_x_m: est.x_m,
            est_y_m: est.y_m,
            est_heading_rad: est.heading_rad,
            est_x_std_m: sx,
            est_y_std_m: sy,
            est_xy_cov_m2: ekf.covariance()[(0, 1)],
            est_heading_std_rad: sth,
            gyro_bias_est_radps: ekf.gyro_bias_radps(),
            wheel_scale_common_est: ekf.wheel_scale().0,
            wheel_scale_differential_est: ekf.wheel_scale().1,
            ref_x_m: step.reference.pose.x_m,
            ref_y_m: step.reference.pose.y_m,
            ref_heading_rad: step.reference.pose.heading_rad,
            ref_v_mps: step.reference.v_mps,
            ref_omega_radps: step.reference.omega_radps,
            cmd_v_mps: step.twist.v_mps,
            cmd_omega_radps: step.twist.omega_radps,
            cmd_left_mps: step.wheels.left_mps,
            cmd_right_mps: step.wheels.right_mps,
            true_v_mps: v,
            true_omega_radps: omega,
            err_along_m: step.error.along_m,
            err_lateral_m: step.error.lateral_m,
            err_heading_rad: step.error.heading_rad,
            cross_track_m: metrics.cross_track_m(),
            estimation_error_m: metrics.estimation_error_m(),
            route_x_m: metrics.route_point().x_m,
            route_y_m: metrics.route_point().y_m,
        }
    }

    /// One event as a line of `events.jsonl`.
    pub fn event(&self, stamp: Stamp, event: Event) -> EventLine {
        EventNamer { magnets: &self.magnet_names }.line(stamp, event)
    }
}
