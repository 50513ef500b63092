//! The navigator: one control step, from stamped sensor readings to wheel commands and events.
//!
//! Inputs: [`Reading`]s, each stamped with its own time (µs), at their own rates, possibly late
//! or missing, fed with [`Navigator::handle`]; and a call to [`Navigator::control`] at each
//! control tick. Outputs: [`ControlStep`] (wheel speed commands, m/s, and what led to them) and
//! [`Event`]s to an [`EventSink`]. Nothing here is simulated: the same code drives a robot.
//!
//! Data flow of one step:
//! 1. gyro readings accumulate a mean yaw rate; an encoder reading closes the interval since the
//!    previous one and predicts the filter (travel from the counts, heading from the gyro or the
//!    encoders; [`ekf`](crate::ekf)); a standing robot calibrates the gyro bias;
//! 2. Hall bar patterns feed the crossing detector; a finished crossing is associated with a
//!    mapped magnet and corrects the filter ([`magnets`]);
//! 3. `control` checks the readings' freshness, evaluates the timed reference at the stamp,
//!    runs the Lyapunov tracker on the estimate, and scales the command to the drive's limits
//!    keeping its curvature. After the reference ends the robot closes on the goal and stops
//!    within `goal_tolerance_m` of it (the tracker cannot remove a lateral error at v_r = 0).
//!
//! Stale or non-finite readings are never used silently: they are dropped and counted, and the
//! robot slows (gyro stale: heading from the encoders) or stops (encoders stale) with an event.

mod avoidance;
mod config;
mod magnets;

pub use avoidance::{AvoidanceConfig, RangeSensors, MAX_RANGE_SENSORS};
pub use config::{EstimatorConfig, EstimatorMode, NavigatorConfig};

use crate::ekf::{Ekf, HeadingSource};
use crate::events::{DropReason, Event, EventSink, Sensor, SlowReason, StopReason};
use crate::geometry::{Point, Pose};
use crate::kinematics::{Twist, WheelSpeeds};
use crate::profile::SpeedProfile;
use crate::reference::{reference_at, ReferenceState};
use crate::route::Route;
use crate::tracker::{track, TrackingError};
use crate::Stamp;
use avoidance::{Avoider, Decision};
use magnets::MagnetFixer;
use nalgebra::{Matrix1, RowVector4, Vector1};

/// One stamped sensor reading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reading {
    /// Cumulative encoder counts of the left and right wheel.
    Encoders { stamp: Stamp, left_ticks: i64, right_ticks: i64 },
    /// Yaw rate, rad/s, counter-clockwise.
    Gyro { stamp: Stamp, yaw_rate_radps: f64 },
    /// The Hall bar's pattern: bit i set while sensor i sees a magnet.
    HallBar { stamp: Stamp, pattern: u32 },
    /// A range sensor's reading, REP-117: metres, +Inf no echo, −Inf closer than the minimum,
    /// NaN erroneous.
    Range { stamp: Stamp, sensor: u8, range_m: f64 },
}

/// Where the navigator is in its run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Tracking,
    /// The reference has ended; closing on the goal.
    Settling,
    Arrived,
    Stopped(StopReason),
}

/// What one control step commanded, and from what.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlStep {
    pub wheels: WheelSpeeds,
    pub twist: Twist,
    pub reference: ReferenceState,
    pub error: TrackingError,
    pub phase: Phase,
}

/// Counts of what the navigator did with its readings.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    pub dropped_encoders: u32,
    pub dropped_gyro: u32,
    pub dropped_hall: u32,
    pub crossings_detected: u32,
    pub magnets_accepted: u32,
    pub magnets_rejected: u32,
    pub heading_fixes: u32,
    pub dropped_range: u32,
}

#[derive(Clone, Copy, Debug, Default)]
struct GyroWindow {
    rate_sum_radps: f64,
    samples: u32,
    last_stamp: Option<Stamp>,
}

/// The navigation stack of one robot on one route.
pub struct Navigator<'a> {
    config: NavigatorConfig,
    route: &'a Route,
    profile: SpeedProfile,
    ekf: Ekf,
    start: Option<Stamp>,
    /// Microseconds the reference clock lags the robot's (re-timing, slowing down).
    reference_delay_us: i64,
    last_control: Option<Stamp>,
    last_encoders: Option<(Stamp, i64, i64)>,
    gyro: GyroWindow,
    gyro_degraded: bool,
    fixer: MagnetFixer<'a>,
    phase: Phase,
    counters: Counters,
    /// Consecutive zero-velocity bias updates.
    still_samples: u32,
    avoider: Option<Avoider>,
    last_speed_mps: f64,
    /// The last command was to stand still (arrived, stopped, or waiting for a way through).
    commanded_still: bool,
    /// Consecutive encoder intervals with no count moved while commanded to stand.
    still_intervals: u32,
}

/// Encoder intervals with no count moved, while commanded still, before the robot counts as
/// standing (heading held, gyro bias calibrated).
const STILL_INTERVALS_BEFORE_STANDING: u32 = 10;

/// Zero-velocity updates after which the calibrated bias is reported.
const STILL_SAMPLES_REPORTED: u32 = 100;

impl<'a> Navigator<'a> {
    /// A navigator at the route's start, with the magnets it knows of.
    pub fn new(
        config: NavigatorConfig,
        route: &'a Route,
        profile: SpeedProfile,
        magnets: &'a [Point],
    ) -> Self {
        let e = &config.estimator;
        let ekf = Ekf::new(
            route.start_pose(),
            e.initial_position_std_m,
            e.initial_heading_std_rad,
            e.initial_gyro_bias_std_radps,
        );
        Self {
            config,
            route,
            profile,
            ekf,
            start: None,
            // The reference waits while the robot stands to calibrate its gyro at the start.
            reference_delay_us: config.start_standstill_us as i64,
            last_control: None,
            last_encoders: None,
            gyro: GyroWindow::default(),
            gyro_degraded: false,
            fixer: MagnetFixer::new(magnets),
            phase: Phase::Tracking,
            counters: Counters::default(),
            still_samples: 0,
            avoider: config
                .avoidance
                .enabled
                .then(|| Avoider::new(&config.avoidance, route.start_pose().position())),
            last_speed_mps: 0.0,
            commanded_still: false,
            still_intervals: 0,
        }
    }

    pub fn estimate(&self) -> &Ekf {
        &self.ekf
    }

    pub fn counters(&self) -> Counters {
        self.counters
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Takes one reading into the estimator.
    pub fn handle(&mut self, reading: Reading, events: &mut impl EventSink) {
        match reading {
            Reading::Encoders { stamp, left_ticks, right_ticks } => {
                self.on_encoders(stamp, left_ticks, right_ticks, events)
            }
            Reading::Gyro { stamp, yaw_rate_radps } => self.on_gyro(stamp, yaw_rate_radps, events),
            Reading::HallBar { stamp, pattern } => {
                let pose = self.ekf.pose();
                self.fixer.on_pattern(
                    &self.config,
                    &mut self.ekf,
                    &mut self.counters,
                    pose,
                    stamp,
                    pattern,
                    events,
                )
            }
            Reading::Range { stamp, sensor, range_m } => {
                let pose = self.ekf.pose();
                if let Some(avoider) = self.avoider.as_mut() {
                    avoider.on_range(&self.config.avoidance, pose, stamp, sensor, range_m, events);
                    self.counters.dropped_range = avoider.dropped;
                }
            }
        }
    }

    fn on_gyro(&mut self, stamp: Stamp, rate: f64, events: &mut impl EventSink) {
        let reason = if !rate.is_finite() {
            Some(DropReason::NonFinite)
        } else if self.gyro.last_stamp.is_some_and(|last| stamp < last) {
            Some(DropReason::OutOfOrder)
        } else if !self.config.estimator.mode.uses_gyro() {
            Some(DropReason::NotUsedInMode)
        } else {
            None
        };
        match reason {
            Some(DropReason::NotUsedInMode) => {}
            Some(reason) => {
                self.counters.dropped_gyro += 1;
                events.emit(stamp, Event::ReadingDropped { sensor: Sensor::Gyro, reason });
            }
            None => {
                self.gyro.rate_sum_radps += rate;
                self.gyro.samples += 1;
                self.gyro.last_stamp = Some(stamp);
            }
        }
    }

    fn on_encoders(&mut self, stamp: Stamp, left: i64, right: i64, events: &mut impl EventSink) {
        let Some((last_stamp, last_left, last_right)) = self.last_encoders else {
            self.last_encoders = Some((stamp, left, right));
            self.gyro = GyroWindow { last_stamp: self.gyro.last_stamp, ..GyroWindow::default() };
            return;
        };
        if stamp <= last_stamp {
            self.counters.dropped_encoders += 1;
            events.emit(
                stamp,
                Event::ReadingDropped { sensor: Sensor::Encoders, reason: DropReason::OutOfOrder },
            );
            return;
        }
        self.last_encoders = Some((stamp, left, right));
        let dt_s = crate::seconds_between(last_stamp, stamp);
        let per_tick = self.config.travel_per_tick_m();
        let (left_m, right_m) =
            ((left - last_left) as f64 * per_tick, (right - last_right) as f64 * per_tick);
        let window = core::mem::take(&mut self.gyro);
        self.gyro.last_stamp = window.last_stamp;
        // Standing: no count moved, and the robot was commanded to stand (a slow creep can
        // leave the counts unchanged over one interval while it turns).
        let still = left == last_left && right == last_right && self.commanded_still;
        self.still_intervals = if still { self.still_intervals.saturating_add(1) } else { 0 };
        // Only after a while: a robot braking from a slow turn can show no count for a few
        // intervals while it still turns.
        let standing = self.still_intervals >= STILL_INTERVALS_BEFORE_STANDING;
        let gyro_rate = (window.samples > 0).then(|| window.rate_sum_radps / window.samples as f64);
        // A standing robot does not turn: its heading holds (zero angular rate), and what the
        // gyro reads is its bias.
        let heading = match gyro_rate {
            Some(mean_rate_radps) if !standing => HeadingSource::Gyro { mean_rate_radps },
            _ => HeadingSource::Encoders,
        };
        let e = &self.config.estimator;
        let before = self.ekf.pose();
        self.ekf.predict(&e.process, self.config.drive.wheel_base_m, left_m, right_m, heading, dt_s);
        self.fixer.on_motion(before, self.ekf.pose());
        match gyro_rate {
            Some(rate) if e.zero_velocity_bias && standing => {
                self.calibrate_bias(stamp, rate, window.samples, events)
            }
            _ => self.still_samples = 0,
        }
    }

    /// Zero-velocity update: standing still, the gyro reads its own bias. Only the bias is
    /// corrected, so the estimate of a standing robot does not move.
    fn calibrate_bias(&mut self, stamp: Stamp, mean_rate: f64, samples: u32, events: &mut impl EventSink) {
        let std = self.config.estimator.process.gyro_rate_std_radps;
        let r = Matrix1::new(std * std / samples as f64);
        let h = RowVector4::new(0.0, 0.0, 0.0, 1.0);
        let innovation = Vector1::new(mean_rate - self.ekf.gyro_bias_radps());
        let gate = self.config.estimator.heading_gate_chi2;
        let applied = self.ekf.update_masked(&innovation, &h, &r, gate, [false, false, false, true]).is_ok();
        // Reported once per standstill, after a second of it, not at every sample.
        self.still_samples = if applied { self.still_samples + 1 } else { 0 };
        if self.still_samples == STILL_SAMPLES_REPORTED {
            events.emit(stamp, Event::GyroBiasCalibrated { bias_radps: self.ekf.gyro_bias_radps() });
        }
    }

    /// One control tick at `now`.
    pub fn control(&mut self, now: Stamp, events: &mut impl EventSink) -> ControlStep {
        let start = *self.start.get_or_insert(now);
        self.check_freshness(now, events);
        let pose = self.ekf.pose();
        let decision = match self.avoider.as_mut() {
            // Not while standing to calibrate at the start: the reference has not begun.
            Some(avoider)
                if matches!(self.phase, Phase::Tracking | Phase::Settling)
                    && now.saturating_sub(start) >= self.config.start_standstill_us =>
            {
                avoider.decide(
                    &self.config.avoidance,
                    self.route,
                    now,
                    start,
                    pose,
                    self.last_speed_mps,
                    events,
                )
            }
            _ => Decision::Track { degraded: false },
        };
        if let Decision::Rejoin = decision {
            self.retime(now);
            if self.phase == Phase::Settling {
                self.phase = Phase::Tracking;
            }
        }
        let degraded = self.gyro_degraded || matches!(decision, Decision::Track { degraded: true });
        // The reference clock runs slower while degraded, and waits while the robot steers round
        // an obstacle (it is re-timed on rejoining): it falls behind by the difference.
        let clock_rate = match decision {
            Decision::Steer(_) | Decision::Stop => 0.0,
            _ if degraded => self.config.degraded_speed_ratio,
            _ => 1.0,
        };
        if let Some(previous) = self.last_control.replace(now) {
            let lost = now.saturating_sub(previous) as f64 * (1.0 - clock_rate);
            self.reference_delay_us += lost as i64;
        }
        let t_s = (now as i64 - start as i64 - self.reference_delay_us) as f64 * 1e-6;
        let reference = reference_at(self.route, &self.profile, t_s);
        let feedforward =
            Twist { v_mps: reference.v_mps * clock_rate, omega_radps: reference.omega_radps * clock_rate };
        let (tracked, error) = track(&self.config.gains, pose, reference.pose, feedforward);
        let standing_to_calibrate = now.saturating_sub(start) < self.config.start_standstill_us;
        let twist = match decision {
            _ if standing_to_calibrate => Twist::default(),
            Decision::Steer(twist) => twist,
            Decision::Stop => Twist::default(),
            Decision::Track { .. } | Decision::Rejoin => tracked,
        };
        let tracking = matches!(decision, Decision::Track { .. } | Decision::Rejoin);
        let twist = self.govern(now, pose, reference, twist, tracking, events);
        let twist = self.config.drive.limit_keeping_curvature(twist);
        self.last_speed_mps = twist.v_mps;
        self.commanded_still = twist == Twist::default();
        ControlStep {
            wheels: self.config.drive.wheels_from_twist(twist),
            twist,
            reference,
            error,
            phase: self.phase,
        }
    }

    /// The VFH+ state, when avoidance is enabled (its grid and last histograms).
    pub fn vfh(&self) -> Option<&crate::vfh::Vfh> {
        self.avoider.as_ref().map(|a| &a.vfh)
    }

    /// The forward speed of the last command, m/s.
    pub fn last_speed_mps(&self) -> f64 {
        self.last_speed_mps
    }

    /// Whether the robot is steering around an obstacle (or waiting for a way through).
    pub fn is_avoiding(&self) -> bool {
        self.avoider.as_ref().is_some_and(|a| a.is_avoiding())
    }

    fn check_freshness(&mut self, now: Stamp, events: &mut impl EventSink) {
        let limit = self.config.encoder_stale_after_us;
        let fresh = |last: Option<Stamp>, start: Stamp| now.saturating_sub(last.unwrap_or(start)) <= limit;
        let start = self.start.unwrap_or(now);
        let encoders_fresh = fresh(self.last_encoders.map(|e| e.0), start);
        match self.phase {
            Phase::Stopped(StopReason::EncodersStale) if encoders_fresh => {
                self.phase = Phase::Tracking;
                self.retime(now);
                events.emit(now, Event::Resumed);
            }
            Phase::Tracking | Phase::Settling if !encoders_fresh => {
                self.phase = Phase::Stopped(StopReason::EncodersStale);
                events.emit(now, Event::Stopped { reason: StopReason::EncodersStale });
            }
            _ => {}
        }
        if !self.ekf.pose().is_finite() && !matches!(self.phase, Phase::Stopped(_)) {
            self.phase = Phase::Stopped(StopReason::EstimateInvalid);
            events.emit(now, Event::Stopped { reason: StopReason::EstimateInvalid });
        }
        if self.config.estimator.mode.uses_gyro() {
            let gyro_limit = self.config.gyro_stale_after_us;
            let gyro_fresh = now.saturating_sub(self.gyro.last_stamp.unwrap_or(start)) <= gyro_limit;
            if gyro_fresh == self.gyro_degraded {
                self.gyro_degraded = !gyro_fresh;
                let reason = SlowReason::GyroStale;
                events.emit(
                    now,
                    if gyro_fresh { Event::Recovered { reason } } else { Event::Slowed { reason } },
                );
            }
        }
    }

    /// Re-times the reference so that it reads, now, the arc length where the robot is.
    fn retime(&mut self, now: Stamp) {
        let start = self.start.unwrap_or(now);
        let here = self.route.project(self.ekf.pose().position(), 0.0, self.route.length_m());
        let elapsed_us = now as i64 - start as i64;
        self.reference_delay_us = elapsed_us - (self.profile.time_at(here.s_m) * 1e6) as i64;
    }

    /// Applies the phase to the tracker's command: settling, arrival, stops, slowing.
    fn govern(
        &mut self,
        now: Stamp,
        pose: Pose,
        reference: ReferenceState,
        twist: Twist,
        tracking: bool,
        events: &mut impl EventSink,
    ) -> Twist {
        if self.phase == Phase::Tracking && reference.finished {
            self.phase = Phase::Settling;
            events.emit(now, Event::ReferenceFinished);
        }
        let goal = self.route.end_pose().position();
        let distance = pose.position().distance_to(goal);
        if self.phase == Phase::Settling && distance <= self.config.goal_tolerance_m {
            self.phase = Phase::Arrived;
            events.emit(now, Event::Arrived);
        }
        match self.phase {
            Phase::Arrived | Phase::Stopped(_) => Twist::default(),
            // Beyond the tracker's reach (a lateral error at v_r = 0): close on the goal point.
            Phase::Settling if tracking && distance > 2.0 * self.config.goal_tolerance_m => {
                self.approach(pose, goal)
            }
            _ => twist,
        }
    }

    /// The final approach to the goal point: turn toward it (or away, to back onto it when it
    /// lies behind) and drive, v = k1·d·cos(e), ω = k3·e, e the heading error.
    fn approach(&self, pose: Pose, goal: Point) -> Twist {
        let (ahead, left) = pose.to_body(goal);
        let distance = libm::hypot(ahead, left);
        let backwards = ahead < 0.0;
        let bearing = libm::atan2(left, ahead);
        let error =
            if backwards { crate::angle::wrap_angle(bearing + core::f64::consts::PI) } else { bearing };
        let g = &self.config.gains;
        let v = g.k1_per_s * distance * libm::cos(error) * if backwards { -1.0 } else { 1.0 };
        Twist { v_mps: v, omega_radps: g.k3_per_s * error }
    }
}

#[cfg(test)]
mod tests;
