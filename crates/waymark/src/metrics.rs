//! Metrics of one run, and `summary.json` exactly as CONTRACT.md specifies it.
//!
//! Cross-track error: the true position's distance to the route's centre line, at the nearest
//! route point within ±0.5 m of arc length around the previous tick's projection (so a route
//! that passes close to itself does not snap to the wrong part). Estimation error: estimate
//! against truth, every tick. RMSEs are over every tick of the run.

use crate::scenario::Prepared;
use serde::Serialize;
use waymark_core::angle::{angle_diff, rad_to_deg};
use waymark_core::geometry::{Point, Pose};
use waymark_core::navigator::Counters;
use waymark_sim::TrueRobot;

/// How far around the last projection the cross-track search looks, m of arc length.
const PROGRESS_WINDOW_M: f64 = 0.5;

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ErrorStats {
    pub rmse_m: f64,
    pub max_m: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EstimationStats {
    pub rmse_m: f64,
    pub max_m: f64,
    /// Estimate against truth at the run's last tick, m.
    pub final_m: f64,
    pub heading_rmse_deg: f64,
    /// The true distance driven since the last accepted magnet fix (the whole run's without
    /// one), m: what the final estimation error is judged against.
    pub driven_since_last_fix_m: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct MagnetStats {
    pub crossed: u32,
    pub detected: u32,
    pub accepted: u32,
    pub heading_fixes: u32,
}

/// How a run ended (CONTRACT.md `outcome`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// The arrival rule held.
    Arrived,
    /// The navigator ended the run on its own.
    Stopped,
    /// The footprint touched an obstacle.
    Collided,
    /// `max_time_s` reached while still trying.
    TimedOut,
    /// Interrupted (SIGINT).
    Interrupted,
}

impl Outcome {
    /// The name in `summary.json`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Arrived => "arrived",
            Self::Stopped => "stopped",
            Self::Collided => "collided",
            Self::TimedOut => "timed_out",
            Self::Interrupted => "interrupted",
        }
    }
}

/// `summary.json`, field for field in the contract's order.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub scenario: String,
    pub seed: u64,
    pub estimator: String,
    pub outcome: Outcome,
    /// For `stopped`, the reason in snake_case; else null.
    pub stop_reason: Option<waymark_core::events::StopReason>,
    /// The faults the navigator's health checks flagged, in order.
    pub faults_detected: Vec<FaultDetected>,
    pub arrived: bool,
    pub reached_goal: bool,
    pub collided: bool,
    pub sim_time_s: f64,
    pub final_position_error_m: f64,
    pub cross_track: ErrorStats,
    pub estimation: EstimationStats,
    pub magnets: MagnetStats,
    pub min_clearance_m: Option<f64>,
    pub route_length_m: f64,
    pub driven_length_m: f64,
    /// NEES and NIS ([`crate::consistency`]).
    pub consistency: crate::consistency::ConsistencyStats,
    /// Detours round obstacles.
    pub avoidance: AvoidanceStats,
}

/// One entry of `summary.json` `faults_detected`: a fault a health check flagged, and when.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FaultDetected {
    pub kind: waymark_core::navigator::health::Fault,
    pub t_s: f64,
    /// A range sensor's fault: its index.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensor: Option<u8>,
}

/// `summary.json` `avoidance` (CONTRACT.md).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct AvoidanceStats {
    /// Times the robot left its route for an obstacle (`avoidance_entered`).
    pub episodes: u32,
    /// Time spent avoiding or blocked, s.
    pub time_s: f64,
    /// The excess detour (`crate::excess`): null without obstacles.
    pub max_excess_deviation_m: Option<f64>,
    /// Local plans made when no direction was admissible (`replanned`).
    pub replans: u32,
}

/// Accumulates the per-tick errors.
#[derive(Clone, Debug)]
pub struct Metrics {
    route_s_m: f64,
    ticks: u64,
    cross_sq: f64,
    cross_max: f64,
    est_sq: f64,
    est_max: f64,
    heading_sq: f64,
    last_cross_track_m: f64,
    last_estimation_m: f64,
    route: waymark_core::route::Route,
    /// The excess detour's bounds (`crate::excess`), with obstacles.
    excess: Option<crate::excess::ExcessDetour>,
    max_excess_m: Option<f64>,
}

impl Metrics {
    pub fn new(prepared: &Prepared) -> Self {
        Self {
            route_s_m: 0.0,
            ticks: 0,
            cross_sq: 0.0,
            cross_max: 0.0,
            est_sq: 0.0,
            est_max: 0.0,
            heading_sq: 0.0,
            last_cross_track_m: 0.0,
            last_estimation_m: 0.0,
            route: prepared.route.clone(),
            excess: prepared.excess.clone(),
            max_excess_m: None,
        }
    }

    /// Signed cross-track error of the last tick (left of the route positive), m.
    pub fn cross_track_m(&self) -> f64 {
        self.last_cross_track_m
    }

    /// The route point the last tick's truth projected on.
    pub fn route_point(&self) -> Point {
        self.route.pose_at(self.route_s_m).position()
    }

    pub fn estimation_error_m(&self) -> f64 {
        self.last_estimation_m
    }

    pub fn observe(&mut self, truth: Pose, estimate: Pose) {
        let p = truth.position();
        let projection =
            self.route.project(p, self.route_s_m - PROGRESS_WINDOW_M, self.route_s_m + PROGRESS_WINDOW_M);
        self.route_s_m = projection.s_m;
        let cross = projection.distance_m;
        self.last_cross_track_m = cross.copysign(projection.lateral_m);
        if let Some(excess) =
            self.excess.as_ref().and_then(|e| e.excess(self.route_s_m, self.last_cross_track_m))
        {
            self.max_excess_m = Some(self.max_excess_m.map_or(excess, |m| m.max(excess)));
        }
        let est = p.distance_to(estimate.position());
        self.last_estimation_m = est;
        let heading = angle_diff(estimate.heading_rad, truth.heading_rad);
        self.ticks += 1;
        self.cross_sq += cross * cross;
        self.cross_max = self.cross_max.max(cross);
        self.est_sq += est * est;
        self.est_max = self.est_max.max(est);
        self.heading_sq += heading * heading;
    }

    /// The largest excess detour so far (`crate::excess`), m; `None` without obstacles or a
    /// tick with a finite bound.
    pub fn max_excess_m(&self) -> Option<f64> {
        self.max_excess_m.map(round)
    }

    /// Cross-track error over the ticks observed.
    pub fn cross_track(&self) -> ErrorStats {
        let n = self.ticks.max(1) as f64;
        ErrorStats { rmse_m: round((self.cross_sq / n).sqrt()), max_m: round(self.cross_max) }
    }

    /// Estimation error over the ticks observed.
    pub fn estimation(&self) -> EstimationStats {
        let n = self.ticks.max(1) as f64;
        EstimationStats {
            rmse_m: round((self.est_sq / n).sqrt()),
            max_m: round(self.est_max),
            final_m: round(self.last_estimation_m),
            heading_rmse_deg: round(rad_to_deg((self.heading_sq / n).sqrt())),
            driven_since_last_fix_m: 0.0,
        }
    }

    pub fn summary(
        &self,
        prepared: &Prepared,
        arrived: bool,
        end_us: u64,
        robot: &TrueRobot,
        crossed: u32,
        counters: Counters,
    ) -> Summary {
        let goal = prepared.route.end_pose().position();
        let final_error = robot.pose().position().distance_to(goal);
        Summary {
            scenario: prepared.scenario.name.clone(),
            seed: prepared.scenario.seed,
            estimator: prepared.mode.name().to_string(),
            outcome: if arrived { Outcome::Arrived } else { Outcome::TimedOut },
            stop_reason: None,
            faults_detected: Vec::new(),
            arrived,
            reached_goal: arrived && final_error <= 0.05,
            collided: false,
            sim_time_s: round(end_us as f64 * 1e-6),
            final_position_error_m: round(final_error),
            cross_track: self.cross_track(),
            estimation: self.estimation(),
            magnets: MagnetStats {
                crossed,
                detected: counters.crossings_detected,
                accepted: counters.magnets_accepted,
                heading_fixes: counters.heading_fixes,
            },
            min_clearance_m: None,
            route_length_m: round(prepared.route.length_m()),
            driven_length_m: round(robot.driven_m()),
            consistency: Default::default(),
            avoidance: AvoidanceStats::default(),
        }
    }
}

/// Rounds to 1e-6 (a micrometre, a microsecond): enough for any metric, and short to read.
pub fn round(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}
