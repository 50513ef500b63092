//! The estimator: readings in, the filter's estimate and typed outcomes out.
//!
//! Inputs: stamped encoder counts, gyro rates and Hall patterns ([`Reading`](super::Reading)),
//! and whether the navigator last commanded the robot to stand. Outputs: the EKF
//! ([`crate::ekf`]) with the estimate, the measured forward speed, its [`Counters`], and events
//! (readings dropped, magnets accepted or rejected, heading fixes, the gyro bias calibrated).
//!
//! - Gyro readings are checked (finite, in order) and accumulate the interval's mean rate.
//! - An encoder reading closes the interval since the previous one: wheel travels from the
//!   count differences times πD/N, heading change from the gyro's mean rate minus the bias (or
//!   from the encoders in `encoder` mode, when no gyro sample came within the gyro's stale time,
//!   or while standing; a gyro sample counts in the interval its stamp falls in), and one
//!   prediction over the stamps' difference, with noise per metre driven and per second
//!   ([`crate::ekf`]).
//! - Standing: no count moved for [`STILL_INTERVALS_BEFORE_STANDING`] intervals while commanded
//!   still (a robot braking from a slow turn can show no count for a few intervals while it
//!   still turns). A standing robot holds its heading, and what the gyro reads is its bias: a
//!   bias-only zero-velocity update (σ² = N²/Δt, N the gyro's noise density) calibrates it.
//! - Hall patterns feed the crossing detector and the magnet fixes (the `magnets` module).

use super::config::{EstimatorConfig, NavigatorConfig};
use super::gyro_timeline::{GyroTimeline, Taken};
use super::health::{Fault, GyroCheck, GyroVerdict, HallWatch, HealthConfig};
use crate::ekf::{Ekf, HeadingSource, ProcessNoise};
use crate::events::{DropReason, Event, EventSink, Sensor};
use crate::geometry::{Point, Pose};
use crate::hall::BarGeometry;
use crate::route::Route;
use crate::Stamp;
use nalgebra::{Matrix1, Vector1};

/// Encoder intervals with no count moved, while commanded still, before the robot counts as
/// standing (heading held, gyro bias calibrated).
pub const STILL_INTERVALS_BEFORE_STANDING: u32 = 10;

/// Zero-velocity updates after which the calibrated bias is reported (once per standstill).
const STILL_SAMPLES_REPORTED: u32 = 100;

/// Counts of what the estimator did with its readings.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Encoder readings dropped (out of order).
    pub dropped_encoders: u32,
    /// Gyro readings dropped (non-finite or out of order).
    pub dropped_gyro: u32,
    /// Hall patterns dropped.
    pub dropped_hall: u32,
    /// Crossings the decoder reported.
    pub crossings_detected: u32,
    /// Crossings used for a magnet fix.
    pub magnets_accepted: u32,
    /// Crossings rejected.
    pub magnets_rejected: u32,
    /// Heading fixes made.
    pub heading_fixes: u32,
    /// Range readings dropped (counted by avoidance's sensor health).
    pub dropped_range: u32,
}

/// What the Hall bar watch needs of one encoder interval, computed once it has a magnet near.
#[derive(Clone, Copy, Debug)]
struct WatchFrames {
    before: Pose,
    after: Pose,
    /// A magnet this near the bar's centre line is expected to be seen, m.
    reach_m: f64,
    /// The travel within which it must be seen, m.
    allow_m: f64,
}

impl WatchFrames {
    fn of(ekf: &Ekf, before: Pose, after: Pose, half_span_m: f64, margin_m: f64) -> Self {
        let (sin, cos) = libm::sincos(after.heading_rad);
        let p = ekf.covariance();
        let along_var = cos * cos * p[(0, 0)] + 2.0 * sin * cos * p[(0, 1)] + sin * sin * p[(1, 1)];
        let lateral_var = sin * sin * p[(0, 0)] - 2.0 * sin * cos * p[(0, 1)] + cos * cos * p[(1, 1)];
        Self {
            before,
            after,
            reach_m: half_span_m - 3.0 * libm::sqrt(lateral_var.max(0.0)) - margin_m,
            allow_m: 3.0 * libm::sqrt(along_var.max(0.0)) + margin_m,
        }
    }
}

/// The most an estimate is moved from the last encoder reading's, s (the encoders'
/// stale limit is at most 0.25 s).
pub const MAX_POSE_EXTRAPOLATION_S: f64 = 0.25;

#[derive(Clone, Copy, Debug)]
struct EncoderSample {
    stamp: Stamp,
    left_ticks: i64,
    right_ticks: i64,
}

/// The estimator (module docs).
pub struct Estimator<'a> {
    pub(super) config: EstimatorConfig,
    pub(super) bar: BarGeometry,
    pub(super) magnets: &'a [Point],
    /// The route, for which magnets lie on one straight.
    pub(super) route: &'a Route,
    pub(super) ekf: Ekf,
    pub(super) counters: Counters,
    pub(super) crossing: super::magnets::CrossingTrack,
    process: ProcessNoise,
    wheel_base_m: f64,
    max_wheel_speed_mps: f64,
    travel_per_count_m: f64,
    last_encoders: Option<EncoderSample>,
    last_gyro: Option<Stamp>,
    gyro: GyroTimeline,
    commanded_still: bool,
    still_intervals: u32,
    still_samples: u32,
    speed_mps: f64,
    turn_rate_radps: f64,
    /// The last encoder reading whose counts changed.
    moved_at: Option<Stamp>,
    health: HealthConfig,
    gyro_stale_after_us: u64,
    gyro_check: GyroCheck,
    /// The last interval's gyro rate was a spike.
    gyro_spiking: bool,
    pub(super) hall_watch: HallWatch,
    /// λ on the bias walk (`adaptive`).
    pub(super) heading_noise: super::adaptive::NoiseScale,
    /// λ on the wheels' travel noise (`adaptive`).
    pub(super) travel_noise: super::adaptive::NoiseScale,
    /// Consecutive unambiguous crossings outside the gate, and whether the estimator is lost
    /// (`magnets`).
    pub(super) recovery: super::recovery::Recovery,
}

impl<'a> Estimator<'a> {
    /// An estimator at the route's start, with the magnets it knows of.
    pub fn new(config: &NavigatorConfig, route: &'a Route, magnets: &'a [Point]) -> Self {
        let start = route.start_pose();
        let e = config.estimator;
        let travel_per_count_m = config.travel_per_tick_m();
        Self {
            config: e,
            route,
            bar: config.bar,
            magnets,
            ekf: Ekf::new(
                start,
                e.initial_position_std_m,
                e.initial_heading_std_rad,
                e.initial_gyro_bias_std_radps,
                e.initial_wheel_scale_std,
            ),
            counters: Counters::default(),
            crossing: super::magnets::CrossingTrack::default(),
            process: ProcessNoise {
                wheel_travel_std_per_sqrt_m: e.wheel_travel_std_per_sqrt_m,
                gyro_noise_density_radps_per_sqrt_hz: e.gyro_noise_density_radps_per_sqrt_hz,
                gyro_bias_walk_radps_per_sqrt_s: e.gyro_bias_walk_radps_per_sqrt_s,
                wheel_scale_walk_per_sqrt_m: e.wheel_scale_walk_per_sqrt_m,
            },
            wheel_base_m: config.drive.wheel_base_m,
            max_wheel_speed_mps: config.drive.max_wheel_speed_mps,
            travel_per_count_m,
            last_encoders: None,
            last_gyro: None,
            gyro: GyroTimeline::default(),
            commanded_still: false,
            still_intervals: 0,
            still_samples: 0,
            speed_mps: 0.0,
            turn_rate_radps: 0.0,
            moved_at: None,
            health: config.health,
            gyro_stale_after_us: config.gyro_stale_after_us,
            gyro_check: GyroCheck::default(),
            gyro_spiking: false,
            hall_watch: HallWatch::default(),
            // The prior on the walk is for the fixes to bring down: without a bar, none will.
            heading_noise: super::adaptive::NoiseScale::starting_at(
                &config.estimator.adaptive,
                if e.mode.uses_hall() { e.adaptive.initial_heading_scale } else { 1.0 },
            ),
            travel_noise: super::adaptive::NoiseScale::default(),
            recovery: super::recovery::Recovery::default(),
        }
    }

    /// The filter.
    pub fn ekf(&self) -> &Ekf {
        &self.ekf
    }

    /// The estimated pose.
    pub fn pose(&self) -> Pose {
        self.ekf.pose()
    }

    /// The estimate moved on (or back) to `stamp` at the last encoder interval's speed and turn
    /// rate: the filter moves at each encoder reading, while the bar, the range sensors and the
    /// control tick come between them, each wanting the pose at its own stamp (at 0.5 m/s a
    /// 10 ms-old estimate is 5 mm behind). At most
    /// [`MAX_POSE_EXTRAPOLATION_S`] either way.
    pub fn pose_at(&self, stamp: Stamp) -> Pose {
        let pose = self.ekf.pose();
        let Some(encoders) = self.last_encoders() else { return pose };
        let dt_s = crate::seconds_between(encoders, stamp)
            .clamp(-MAX_POSE_EXTRAPOLATION_S, MAX_POSE_EXTRAPOLATION_S);
        crate::kinematics::integrate_arc(pose, self.speed_mps() * dt_s, self.turn_rate_radps() * dt_s)
    }

    /// The filter with its pose brought to `stamp` ([`Self::pose_at`]).
    pub fn ekf_at(&self, stamp: Stamp) -> Ekf {
        self.ekf.with_pose(self.pose_at(stamp))
    }

    /// What the estimator did with its readings.
    pub fn counters(&self) -> Counters {
        self.counters
    }

    /// Forward speed over the last encoder interval, m/s.
    pub fn speed_mps(&self) -> f64 {
        self.speed_mps
    }

    /// Turn rate over the last encoder interval, from the wheels, rad/s.
    pub fn turn_rate_radps(&self) -> f64 {
        self.turn_rate_radps
    }

    /// Stamp of the last encoder reading used.
    pub fn last_encoders(&self) -> Option<Stamp> {
        self.last_encoders.map(|e| e.stamp)
    }

    /// Stamp of the last encoder reading whose counts changed.
    pub fn last_moved(&self) -> Option<Stamp> {
        self.moved_at
    }

    /// The scales λ the fixes have put on the variances of the gyro-bias walk and of the
    /// wheels' travel noise (`adaptive`).
    pub fn noise_scales(&self) -> (f64, f64) {
        (self.heading_noise.scale(), self.travel_noise.scale())
    }

    /// Whether the estimator is lost: crossings kept landing outside the gate, and no fix has
    /// been accepted since it relocalised (`magnets`).
    pub fn localisation_lost(&self) -> bool {
        self.recovery.lost
    }

    /// Whether the gyro disagrees with the encoders (`health`): heading from the encoders.
    pub fn gyro_implausible(&self) -> bool {
        self.gyro_check.implausible()
    }

    /// Whether the last interval's gyro rate was a spike (`health`).
    pub fn gyro_spiking(&self) -> bool {
        self.gyro_spiking
    }

    /// Whether the Hall bar has missed magnets in a row (`health`).
    pub fn hall_silent(&self) -> bool {
        self.config.mode.uses_hall() && self.hall_watch.silent(&self.health)
    }

    /// The decoder saw a magnet: the bar works.
    pub(super) fn hall_detected(&mut self) {
        self.hall_watch.detected();
    }

    /// Stamp of the last gyro reading used.
    pub fn last_gyro(&self) -> Option<Stamp> {
        self.last_gyro
    }

    /// Sets the pose (module docs of [`Ekf::reset_pose`]); a pending heading-fix pair is
    /// dropped, as the path between its magnets is no longer known.
    pub fn relocalise(&mut self, pose: Pose, position_std_m: f64, heading_std_rad: f64) {
        self.ekf.reset_pose(pose, position_std_m, heading_std_rad);
        self.crossing = super::magnets::CrossingTrack::default();
    }

    /// Tells the estimator whether the robot has been commanded to stand (the condition of a
    /// zero-velocity update).
    pub fn set_commanded_still(&mut self, still: bool) {
        self.commanded_still = still;
    }

    /// A gyro reading.
    pub fn on_gyro(&mut self, stamp: Stamp, rate: f64, events: &mut impl EventSink) {
        let reason = if !self.config.mode.uses_gyro() {
            return;
        } else if !rate.is_finite() {
            DropReason::NonFinite
        } else if rate.abs() > self.config.gyro_range_radps {
            DropReason::OutOfRange
        } else if self.last_gyro.is_some_and(|last| stamp < last) {
            DropReason::OutOfOrder
        } else {
            self.gyro.push(stamp, rate);
            self.last_gyro = Some(stamp);
            return;
        };
        self.counters.dropped_gyro += 1;
        events.emit(stamp, Event::ReadingDropped { sensor: Sensor::Gyro, reason });
    }

    /// An encoder reading: closes the interval since the previous one (module docs).
    pub fn on_encoders(&mut self, stamp: Stamp, left: i64, right: i64, events: &mut impl EventSink) {
        let sample = EncoderSample { stamp, left_ticks: left, right_ticks: right };
        let Some(last) = self.last_encoders else {
            self.last_encoders = Some(sample);
            self.gyro.take_until(stamp, stamp);
            self.gyro.restart(stamp);
            return;
        };
        if stamp <= last.stamp {
            self.counters.dropped_encoders += 1;
            let reason = DropReason::OutOfOrder;
            return events.emit(stamp, Event::ReadingDropped { sensor: Sensor::Encoders, reason });
        }
        let dt_s = crate::seconds_between(last.stamp, stamp);
        let per_count = self.travel_per_count_m;
        let left_m = left.wrapping_sub(last.left_ticks) as f64 * per_count;
        let right_m = right.wrapping_sub(last.right_ticks) as f64 * per_count;
        // Beyond this the counts are a glitch or a reset, not motion: dropped, and the interval
        // stays open from the last plausible reading (a counter that truly jumped leaves the
        // encoders stale, and the robot stops saying so).
        let plausible_m =
            self.config.encoder_speed_limit_ratio * self.max_wheel_speed_mps * dt_s + 2.0 * per_count;
        if left_m.abs() > plausible_m || right_m.abs() > plausible_m {
            self.counters.dropped_encoders += 1;
            let reason = DropReason::OutOfRange;
            return events.emit(stamp, Event::ReadingDropped { sensor: Sensor::Encoders, reason });
        }
        self.last_encoders = Some(sample);
        self.speed_mps = 0.5 * (left_m + right_m) / dt_s;
        self.turn_rate_radps = (right_m - left_m) / (self.wheel_base_m * dt_s);
        let Taken { mean_radps: mean_rate, samples } = self.gyro.take_until(last.stamp, stamp);
        let moved = left != last.left_ticks || right != last.right_ticks;
        let still = !moved && self.commanded_still;
        self.still_intervals = if still { self.still_intervals.saturating_add(1) } else { 0 };
        let standing = self.still_intervals >= STILL_INTERVALS_BEFORE_STANDING;
        if moved {
            self.moved_at = Some(stamp);
        }
        // No sample in the interval (a slower or late gyro): the last one holds while fresh.
        let held =
            self.gyro.last_taken().filter(|(at, _)| stamp.saturating_sub(*at) <= self.gyro_stale_after_us);
        let gyro_rate = match samples {
            0 => held.map(|(_, rate)| rate),
            _ => Some(mean_rate),
        };
        // Only a sample is checked against the encoders: a held rate is not a reading of this
        // interval (a slower gyro holds its last one while the robot's rate changes).
        let (verdict, disagreement_radps) = match gyro_rate {
            Some(rate) if !standing && samples > 0 => {
                let encoders_radps = self.scaled_turn_rate(left_m, right_m, dt_s);
                let gyro_radps = rate - self.ekf.gyro_bias_radps();
                let verdict =
                    self.gyro_check.interval(&self.health, gyro_radps, encoders_radps, stamp - last.stamp);
                (verdict, gyro_radps - encoders_radps)
            }
            _ => (GyroVerdict::Use, 0.0),
        };
        self.gyro_spiking = verdict == GyroVerdict::Spike;
        if let GyroVerdict::FlaggedNow { heading_correction_rad } = verdict {
            // What the faulty gyro put in over the window is taken back, with its uncertainty.
            let var = heading_correction_rad * heading_correction_rad;
            self.ekf.rotate_heading(heading_correction_rad, var);
            self.crossing.on_path_unknown();
        }
        let heading = match gyro_rate {
            Some(rate) if !standing && verdict == GyroVerdict::Use => {
                HeadingSource::Gyro { mean_rate_radps: self.gyro.commit(stamp, rate, dt_s) }
            }
            _ => {
                self.gyro.restart(stamp);
                HeadingSource::Encoders
            }
        };
        if moved && matches!(heading, HeadingSource::Encoders) {
            self.crossing.on_path_unknown();
        }
        let before = self.ekf.pose();
        let process = ProcessNoise {
            gyro_bias_walk_radps_per_sqrt_s: self.process.gyro_bias_walk_radps_per_sqrt_s
                * self.heading_noise.std_factor(),
            wheel_travel_std_per_sqrt_m: self.process.wheel_travel_std_per_sqrt_m
                * self.travel_noise.std_factor(),
            ..self.process
        };
        self.ekf.predict(&process, self.wheel_base_m, left_m, right_m, heading, dt_s);
        let drive_turn_limit_radps = 2.0 * self.max_wheel_speed_mps / self.wheel_base_m;
        let gyro_possible = gyro_rate.is_some_and(|rate| libm::fabs(rate) <= drive_turn_limit_radps);
        if verdict == GyroVerdict::Spike && gyro_possible {
            // The encoders' heading stands in for a gyro that disagrees with them by a spike's
            // worth: one of the two is wrong by that much (slip, or the spike), so the interval
            // carries the disagreement as heading variance, not the encoders' modelled noise
            // alone (else a slip burst's heading error is explained by the wheel scales). A
            // rate the drive cannot turn at (both wheels at their limit, opposite) is the gyro's
            // fault alone, and the encoders' noise stands.
            let turn_rad = disagreement_radps * dt_s;
            self.ekf.rotate_heading(0.0, turn_rad * turn_rad);
        }
        self.crossing.on_motion(before, self.ekf.pose());
        if self.config.mode.uses_hall() {
            self.watch_magnets(stamp, before, events);
        }
        match gyro_rate {
            Some(rate)
                if self.config.zero_velocity_bias
                    && standing
                    && samples > 0
                    && !self.gyro_check.implausible() =>
            {
                self.calibrate_bias(stamp, rate, dt_s, events)
            }
            _ => self.still_samples = 0,
        }
    }

    /// The encoders' turn rate with the estimated wheel scales, rad/s.
    fn scaled_turn_rate(&self, left_m: f64, right_m: f64, dt_s: f64) -> f64 {
        let (scale_l, scale_r) = self.ekf.wheel_scale_factors();
        let (l, r) = (scale_l * left_m, scale_r * right_m);
        (r - l) / (self.wheel_base_m * dt_s)
    }

    /// The Hall bar watch (`health`): a magnet the estimated bar swept well inside its span is
    /// expected; one not detected in time is reported missed.
    fn watch_magnets(&mut self, stamp: Stamp, before: Pose, events: &mut impl EventSink) {
        let after = self.ekf.pose();
        let travel = before.position().distance_to(after.position());
        if self.hall_watch.travelled(travel) {
            let fault = Fault::MagnetMissed;
            events.emit(stamp, Event::FaultDetected { fault, sensor: None });
        }
        if travel == 0.0 {
            return;
        }
        let forward = self.bar.mount_forward_m;
        let half_span = 0.5 * (f64::from(self.bar.count) - 1.0) * self.bar.pitch_m;
        let near = travel + half_span + libm::fabs(forward) + 0.1;
        let mut frames: Option<WatchFrames> = None;
        for &magnet in self.magnets.iter().take(super::magnets::MAX_MAGNETS) {
            let (dx, dy) = (magnet.x_m - after.x_m, magnet.y_m - after.y_m);
            if dx * dx + dy * dy > near * near {
                continue;
            }
            let f = *frames.get_or_insert_with(|| {
                WatchFrames::of(&self.ekf, before, after, half_span, self.health.hall_margin_m)
            });
            // Along-track in the bar's frame: the body frame less the bar's mount.
            let (a0, _) = f.before.to_body(magnet);
            let (a1, lateral) = f.after.to_body(magnet);
            let (a0, a1) = (a0 - forward, a1 - forward);
            if (a0 > 0.0) != (a1 > 0.0) && libm::fabs(lateral) <= f.reach_m {
                self.hall_watch.expect(f.allow_m);
            }
        }
    }

    /// Zero-velocity update: only the bias is corrected, so a standing robot's pose does not move.
    fn calibrate_bias(&mut self, stamp: Stamp, mean_rate: f64, dt_s: f64, events: &mut impl EventSink) {
        // The mean of a rate with noise density N over Δt has variance N²/Δt.
        let density = self.config.gyro_noise_density_radps_per_sqrt_hz;
        let r = Matrix1::new(density * density / dt_s);
        let h = crate::ekf::component_jacobian(3);
        let innovation = Vector1::new(mean_rate - self.ekf.gyro_bias_radps());
        let gate = self.config.heading_gate_chi2;
        let applied = self
            .ekf
            .update_masked(&innovation, &h, &r, gate, [false, false, false, true, false, false])
            .is_ok();
        self.still_samples = if applied { self.still_samples + 1 } else { 0 };
        if self.still_samples == STILL_SAMPLES_REPORTED {
            events.emit(stamp, Event::GyroBiasCalibrated { bias_radps: self.ekf.gyro_bias_radps() });
        }
    }
}
