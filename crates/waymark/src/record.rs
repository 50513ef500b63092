//! Per-tick rows (`trajectory.csv`) and stamped events (`events.jsonl`).

use crate::metrics::Metrics;
use crate::scenario::Prepared;
use serde_json::{json, Value};
use waymark_core::angle::rad_to_deg;
use waymark_core::ekf::Ekf;
use waymark_core::events::Event;
use waymark_core::navigator::ControlStep;
use waymark_core::Stamp;
use waymark_sim::TrueRobot;

/// One tick of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrajectoryRow {
    pub t_s: f64,
    pub true_x_m: f64,
    pub true_y_m: f64,
    pub true_heading_rad: f64,
    pub est_x_m: f64,
    pub est_y_m: f64,
    pub est_heading_rad: f64,
    pub est_x_std_m: f64,
    pub est_y_std_m: f64,
    pub est_heading_std_rad: f64,
    pub gyro_bias_est_radps: f64,
    pub ref_x_m: f64,
    pub ref_y_m: f64,
    pub ref_heading_rad: f64,
    pub ref_v_mps: f64,
    pub ref_omega_radps: f64,
    pub cmd_v_mps: f64,
    pub cmd_omega_radps: f64,
    pub cmd_left_mps: f64,
    pub cmd_right_mps: f64,
    pub true_v_mps: f64,
    pub true_omega_radps: f64,
    pub err_along_m: f64,
    pub err_lateral_m: f64,
    pub err_heading_rad: f64,
    pub cross_track_m: f64,
    pub estimation_error_m: f64,
}

/// One event, stamped, ready for `events.jsonl`.
#[derive(Clone, Debug, PartialEq)]
pub struct EventRecord {
    pub t_s: f64,
    pub json: Value,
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
        robot: &TrueRobot,
        ekf: &Ekf,
        step: &ControlStep,
        metrics: &Metrics,
    ) -> TrajectoryRow {
        let truth = robot.pose();
        let est = ekf.pose();
        let (sx, sy, sth) = ekf.pose_std();
        let (v, omega) = robot.twist();
        TrajectoryRow {
            t_s: now as f64 * 1e-6,
            true_x_m: truth.x_m,
            true_y_m: truth.y_m,
            true_heading_rad: truth.heading_rad,
            est_x_m: est.x_m,
            est_y_m: est.y_m,
            est_heading_rad: est.heading_rad,
            est_x_std_m: sx,
            est_y_std_m: sy,
            est_heading_std_rad: sth,
            gyro_bias_est_radps: ekf.gyro_bias_radps(),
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
        }
    }

    fn magnet(&self, index: u16) -> Value {
        self.magnet_names.get(index as usize).map_or(Value::Null, |n| Value::from(n.as_str()))
    }

    /// One event as a JSON object.
    pub fn event(&self, stamp: Stamp, event: Event) -> EventRecord {
        EventRecord { t_s: stamp as f64 * 1e-6, json: self.event_json(stamp, event) }
    }

    fn event_json(&self, stamp: Stamp, event: Event) -> Value {
        let t_s = crate::metrics::round(stamp as f64 * 1e-6);
        let body = match event {
            Event::ReadingDropped { sensor, reason } => {
                json!({"event": "reading_dropped", "sensor": format!("{sensor:?}"), "reason": format!("{reason:?}")})
            }
            Event::MagnetAccepted { magnet, offset_m, mahalanobis2 } => json!({
                "event": "magnet_accepted", "magnet": self.magnet(magnet),
                "offset_m": round_or_null(offset_m), "mahalanobis2": round_or_null(mahalanobis2)
            }),
            Event::MagnetRejected { offset_m, reason } => {
                json!({"event": "magnet_rejected", "offset_m": round_or_null(offset_m), "reason": format!("{reason:?}")})
            }
            Event::HeadingFixed { from, to, heading_rad } => json!({
                "event": "heading_fixed", "from": self.magnet(from), "to": self.magnet(to),
                "heading_deg": round_or_null(rad_to_deg(heading_rad))
            }),
            Event::HeadingFixSkipped { from, to, reason } => json!({
                "event": "heading_fix_skipped", "from": self.magnet(from), "to": self.magnet(to), "reason": format!("{reason:?}")
            }),
            Event::GyroBiasCalibrated { bias_radps } => {
                json!({"event": "gyro_bias_calibrated", "bias_dps": round_or_null(rad_to_deg(bias_radps))})
            }
            Event::ReferenceFinished => json!({"event": "reference_finished"}),
            Event::Arrived => json!({"event": "arrived"}),
            Event::Slowed { reason } => json!({"event": "slowed", "reason": format!("{reason:?}")}),
            Event::Recovered { reason } => {
                json!({"event": "recovered", "reason": format!("{reason:?}")})
            }
            Event::Stopped { reason } => {
                json!({"event": "stopped", "reason": format!("{reason:?}")})
            }
            Event::Resumed { from } => json!({"event": "resumed", "from": format!("{from:?}")}),
            Event::Started => json!({"event": "started"}),
            Event::RecoveryDone => json!({"event": "recovery_done"}),
            Event::Relocalised { x_m, y_m, heading_rad } => json!({
                "event": "relocalised", "x_m": round_or_null(x_m), "y_m": round_or_null(y_m),
                "heading_deg": round_or_null(rad_to_deg(heading_rad))
            }),
            Event::RouteChanged => json!({"event": "route_changed"}),
            Event::AvoidanceEntered => json!({"event": "avoidance_entered"}),
            Event::AvoidanceLeft => json!({"event": "avoidance_left"}),
            Event::BackingUp => json!({"event": "backing_up"}),
            Event::LookingRound => json!({"event": "looking_round"}),
        };
        let mut out = json!({ "t_s": t_s });
        if let (Some(o), Value::Object(b)) = (out.as_object_mut(), body) {
            o.extend(b);
        }
        out
    }
}

fn round_or_null(x: f64) -> Value {
    if x.is_finite() {
        Value::from(crate::metrics::round(x))
    } else {
        Value::Null
    }
}
