//! `waymark replay`: a recorded log through the navigator. Readings are handed over at their
//! own stamps (time relative to the log's first stamp); the navigator's control step runs every
//! `dt_s` of the scenario, after every reading stamped at or before it, as in a run. It writes
//! what `run` writes (with the truth columns from the log's ground truth, empty without it),
//! and the commands the navigator would have sent beside the recorded ones.

use super::read::{Recorded, Recording};
use crate::event_line::{seconds, EventLine};
use crate::metrics::{ErrorStats, EstimationStats, Metrics};
use crate::record::{Recorder, TrajectoryRow};
use crate::runner::RunSink;
use crate::scenario::Prepared;
use serde::Serialize;
use waymark_core::events::{Event, EventSink};
use waymark_core::geometry::Pose;
use waymark_core::navigator::{Navigator, Reading};
use waymark_core::Stamp;

/// A line of `commands.csv`: the navigator's command at a tick beside the recorded one
/// (the latest recorded at or before the tick; empty where none was).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CommandRow {
    pub t_s: f64,
    pub t_us: u64,
    pub cmd_v_mps: f64,
    pub cmd_omega_radps: f64,
    pub recorded_v_mps: Option<f64>,
    pub recorded_omega_radps: Option<f64>,
}

/// The errors against the log's ground truth.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TruthErrors {
    pub final_position_error_m: f64,
    pub cross_track: ErrorStats,
    pub estimation: EstimationStats,
}

/// The commands against the recorded ones, over the ticks that had one.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CommandAgreement {
    pub compared: u64,
    pub v_rms_difference_mps: f64,
    pub omega_rms_difference_radps: f64,
    pub v_max_difference_mps: f64,
}

/// `summary.json` of a replay.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReplaySummary {
    pub scenario: String,
    pub estimator: String,
    pub log_format: &'static str,
    pub duration_s: f64,
    pub ticks: u64,
    /// Readings handed to the navigator; `unusable`: recorded values that could not be turned
    /// into a reading (a non-finite wheel angle), counted and left out.
    pub readings: u64,
    pub unusable: u64,
    /// The supervisor's mode at the end.
    pub final_mode: &'static str,
    pub magnets_detected: u32,
    pub magnets_accepted: u32,
    pub heading_fixes: u32,
    pub commands: Option<CommandAgreement>,
    pub truth: Option<TruthErrors>,
}

struct Events(Vec<(Stamp, Event)>);

impl EventSink for Events {
    fn emit(&mut self, stamp: Stamp, event: Event) {
        self.0.push((stamp, event));
    }
}

/// The readings of `rec`, relative to `t0`, with wheel angles as counts; and how many could
/// not be made readings.
fn readings(rec: &Recording, t0: Stamp, ticks_per_rev: u32) -> (Vec<Reading>, u64) {
    let per_tick = std::f64::consts::TAU / f64::from(ticks_per_rev.max(1));
    let mut unusable = 0;
    let mut out = Vec::with_capacity(rec.received.len());
    for r in &rec.received {
        let reading = match *r {
            Recorded::Reading(reading) => shifted(reading, t0),
            Recorded::WheelAngles { stamp, left_rad, right_rad } => {
                let counts = |rad: f64| {
                    let c = (rad / per_tick).round();
                    (c.is_finite() && c.abs() < 9e15).then_some(c as i64)
                };
                match (counts(left_rad), counts(right_rad)) {
                    (Some(left_ticks), Some(right_ticks)) => {
                        Reading::Encoders { stamp: stamp - t0, left_ticks, right_ticks }
                    }
                    _ => {
                        unusable += 1;
                        continue;
                    }
                }
            }
        };
        out.push(reading);
    }
    (out, unusable)
}

fn shifted(r: Reading, t0: Stamp) -> Reading {
    match r {
        Reading::Encoders { stamp, left_ticks, right_ticks } => {
            Reading::Encoders { stamp: stamp - t0, left_ticks, right_ticks }
        }
        Reading::Gyro { stamp, yaw_rate_radps } => Reading::Gyro { stamp: stamp - t0, yaw_rate_radps },
        Reading::HallBar { stamp, pattern } => Reading::HallBar { stamp: stamp - t0, pattern },
        Reading::Range { stamp, sensor, range_m } => Reading::Range { stamp: stamp - t0, sensor, range_m },
    }
}

/// Replays `rec` through the navigator of `prepared`; rows and events go to `sink`, command
/// rows to `commands`.
pub fn replay(
    prepared: &Prepared,
    rec: &Recording,
    sink: &mut dyn RunSink,
    commands: &mut dyn FnMut(&CommandRow),
) -> ReplaySummary {
    let t0 = rec.first_stamp().unwrap_or(0);
    let end = rec.last_stamp().unwrap_or(0) - t0;
    let (readings, unusable) = readings(rec, t0, prepared.scenario.sensors.encoders.ticks_per_rev);
    let mut navigator =
        Navigator::new(prepared.navigator, &prepared.route, prepared.profile, &prepared.magnets);
    let recorder = Recorder::new(prepared);
    let mut metrics = Metrics::new(prepared);
    let mut events = Events(Vec::new());
    let (mut next_reading, mut next_cmd, mut next_truth) = (0, 0, 0);
    let (mut recorded, mut truth) = (None, None);
    let (mut compared, mut dv2, mut dw2, mut dv_max) = (0u64, 0.0, 0.0, 0.0f64);
    let dt = prepared.dt_us.max(1);
    let ticks = end / dt + 1;
    let mut mode = navigator.mode();
    for tick in 0..ticks {
        let now = tick * dt;
        while let Some(r) = readings.get(next_reading).filter(|r| r.stamp() <= now) {
            navigator.handle(*r, &mut events);
            next_reading += 1;
        }
        while let Some(c) = rec.commands.get(next_cmd).filter(|c| c.stamp - t0 <= now) {
            recorded = Some(*c);
            next_cmd += 1;
        }
        while let Some(s) = rec.truth.get(next_truth).filter(|s| s.stamp - t0 <= now) {
            truth = Some(*s);
            next_truth += 1;
        }
        let step = navigator.control(now, &mut events);
        mode = step.mode;
        let estimate = navigator.estimate();
        let (true_pose, true_twist) = match truth {
            Some(s) => (s.pose, (s.v_mps, s.omega_radps)),
            None => (Pose::new(f64::NAN, f64::NAN, f64::NAN), (f64::NAN, f64::NAN)),
        };
        if truth.is_some() {
            metrics.observe(true_pose, estimate.pose());
        }
        let row: TrajectoryRow = recorder.row(now, true_pose, true_twist, estimate, &step, &metrics);
        sink.row(&row);
        for (stamp, event) in events.0.drain(..) {
            sink.event(recorder.event(stamp, event));
        }
        let (v, w) = (step.twist.v_mps, step.twist.omega_radps);
        if let Some(c) = recorded {
            compared += 1;
            dv2 += (v - c.v_mps).powi(2);
            dw2 += (w - c.omega_radps).powi(2);
            dv_max = dv_max.max((v - c.v_mps).abs());
        }
        commands(&CommandRow {
            t_s: seconds(now),
            t_us: now,
            cmd_v_mps: v,
            cmd_omega_radps: w,
            recorded_v_mps: recorded.map(|c| c.v_mps),
            recorded_omega_radps: recorded.map(|c| c.omega_radps),
        });
    }
    sink.event(EventLine { t_s: seconds(end), event: crate::event_line::EventBody::ReplayEnded });
    let counters = navigator.counters();
    let round = crate::metrics::round;
    let n = compared.max(1) as f64;
    ReplaySummary {
        scenario: prepared.scenario.name.clone(),
        estimator: prepared.mode.name().to_string(),
        log_format: match rec.format {
            super::LogFormat::Rosbag2 => "rosbag2",
            super::LogFormat::Csv => "csv",
        },
        duration_s: seconds(end),
        ticks,
        readings: readings.len() as u64,
        unusable,
        final_mode: crate::record::mode_name(mode),
        magnets_detected: counters.crossings_detected,
        magnets_accepted: counters.magnets_accepted,
        heading_fixes: counters.heading_fixes,
        commands: (compared > 0).then(|| CommandAgreement {
            compared,
            v_rms_difference_mps: round((dv2 / n).sqrt()),
            omega_rms_difference_radps: round((dw2 / n).sqrt()),
            v_max_difference_mps: round(dv_max),
        }),
        truth: truth.map(|last| TruthErrors {
            final_position_error_m: round(
                last.pose.position().distance_to(prepared.route.end_pose().position()),
            ),
            cross_track: metrics.cross_track(),
            estimation: metrics.estimation(),
        }),
    }
}
