//! The navigator: one control step, from stamped sensor readings to wheel commands and events.
//!
//! Inputs: [`Reading`]s, each stamped with its own time (µs), at their own rates, possibly late
//! or missing, fed with [`Navigator::handle`]; and a call to [`Navigator::control`] at each
//! control tick. Outputs: [`ControlStep`] (wheel speed commands, m/s, the mode, and what led to
//! them) and [`Event`](crate::events::Event)s to an [`EventSink`]. Nothing here is simulated: the same code drives a
//! robot.
//!
//! Parts, each with one owner:
//! - the [`estimator`] (filter, encoder and gyro preprocessing, standstill calibration, magnet
//!   fixes and heading fixes, its counters): readings in, estimate and events out;
//! - the [`supervisor`]: the robot's one [`Mode`], changed only by its transition function,
//!   which emits every mode event with its reason;
//! - the [`clock`]: the reference clock (start, pause, re-time after a rejoin, degrade) and the
//!   rejoin that follows every re-time (applied in `retime.rs`, with the re-time after a magnet
//!   fix that moves the estimate along the track);
//! - the [`controller`]: tracker, settling on the goal, the drive's limits;
//! - avoidance (VFH+, the range sensors' health, recoveries), which raises its causes with the
//!   supervisor like every other part.
//!
//! One control step: health checks (encoders stale stop the robot; a stale gyro, or some faulty
//! range sensors, slow it; more faulty range sensors than allowed stop it; a non-finite estimate
//! stops it for good) → the start standstill → avoidance → the reference clock (running at 1,
//! at `degraded_speed_ratio` while slowed, paused otherwise, and slowed with the speed cap while
//! rejoining; re-timed when a transition asks, when the rejoin ends, and after a large fix) →
//! the reference → the controller for the mode → the drive's limits. The first `control` starts
//! the route clock; readings should be handed over before the `control` of their tick.
//!
//! # Embedding it
//!
//! - **Readings**: hand every reading over with [`Navigator::handle`] as it arrives, stamped
//!   with the robot's monotonic clock in µs ([`Stamp`]), then call [`Navigator::control`] once a
//!   control period with the present stamp and send the returned [`ControlStep::wheels`] to the
//!   motors. Readings of one sensor must come in stamp order (an older one is dropped, counted
//!   and reported); readings of different sensors may interleave freely. The first `control`
//!   starts the route's clock: the robot then stands `start_standstill_us` to calibrate its gyro
//!   and the reference begins.
//! - **Units and signs**: encoder counts are cumulative, and count up as the wheel turns
//!   forward; the gyro's rate is counter-clockwise positive (REP-103); a Hall pattern's bit i is
//!   sensor i, bit 0 the rightmost; a range reading's `sensor` is its index in
//!   [`RangeSensors::angles_rad`]. Magnets in events (`u16`) are indices into the slice of
//!   magnets given to [`Navigator::new`]; only its first 65,536 are used.
//! - **Memory**: a `Navigator` is a plain value of about 201 kB (`docs/design.md`; the VFH+
//!   grid, the local planner's working memory, the route's segments and the profile's pieces
//!   inline) and allocates nothing. Put it
//!   where the caller wants: [`Navigator::new_in`] builds it in storage the caller owns (a
//!   field, a `static` cell such as `static_cell::StaticCell<Option<Navigator>>`, or a `Box` on
//!   a host), so it never needs to fit on a small task's stack by value.
//! - **Calls beyond the readings**: [`relocalise`](Navigator::relocalise) (set the pose),
//!   [`pause`](Navigator::pause) and [`resume`](Navigator::resume),
//!   [`emergency_stop`](Navigator::emergency_stop), [`bumper`](Navigator::bumper),
//!   [`abort`](Navigator::abort), and [`set_route`](Navigator::set_route). Each goes through the
//!   supervisor and says what it did with an event.
//!
//! ```
//! use waymark_core::events::Event;
//! use waymark_core::geometry::{Point, Pose};
//! use waymark_core::kinematics::integrate_arc;
//! use waymark_core::navigator::{Mode, Navigator, NavigatorConfig, Reading};
//! use waymark_core::profile::{ProfileSpec, SpeedProfile};
//! use waymark_core::route::{Route, SegmentSpec};
//!
//! // A 2 m straight with one magnet, on the paper's robot (the defaults).
//! let config = NavigatorConfig { start_standstill_us: 500_000, ..NavigatorConfig::default() };
//! let route = Route::new(Pose::new(0.0, 0.0, 0.0), &[SegmentSpec::Line { length_m: 2.0 }]).unwrap();
//! let spec = ProfileSpec {
//!     cruise_mps: 0.2, accel_mps2: 0.15, decel_distance_m: 0.2,
//!     max_wheel_speed_mps: 1.0, wheel_base_m: 0.47, max_turn_rate_radps: 2.0,
//!     max_lateral_accel_mps2: 1.0,
//! };
//! let profile = SpeedProfile::new(&route, &spec).unwrap();
//! let magnets = [Point::new(1.0, 0.0)];
//! let mut slot = None;
//! let nav = Navigator::new_in(&mut slot, config, &route, profile, &magnets);
//!
//! // The robot: exact wheels and encoders, a gyro reading 0; 100 Hz everything.
//! let mut events = |_stamp: u64, event: Event| { let _ = event; };
//! let per_count = core::f64::consts::PI * 0.15 / 4096.0;
//! let (mut pose, mut left_m, mut right_m) = (Pose::new(0.0, 0.0, 0.0), 0.0f64, 0.0f64);
//! for tick in 0..5_000u64 {
//!     let stamp = tick * 10_000; // µs
//!     let yaw_rate_radps = 0.0;
//!     nav.handle(Reading::Gyro { stamp, yaw_rate_radps }, &mut events);
//!     let (left_ticks, right_ticks) = ((left_m / per_count) as i64, (right_m / per_count) as i64);
//!     nav.handle(Reading::Encoders { stamp, left_ticks, right_ticks }, &mut events);
//!     let step = nav.control(stamp, &mut events);
//!     if step.mode == Mode::Arrived {
//!         break;
//!     }
//!     let (l, r) = (step.wheels.left_mps * 0.01, step.wheels.right_mps * 0.01);
//!     (left_m, right_m) = (left_m + l, right_m + r);
//!     pose = integrate_arc(pose, 0.5 * (l + r), (r - l) / 0.47);
//! }
//! assert_eq!(nav.mode(), Mode::Arrived);
//! assert!((pose.x_m - 2.0).abs() < 0.002 && pose.y_m.abs() < 0.002);
//! ```

pub mod adaptive;
pub mod avoidance;
pub mod clock;
mod config;
pub mod controller;
pub mod estimator;
pub mod gyro_timeline;
pub mod health;
mod magnets;
pub mod recovery;
mod retime;
pub mod supervisor;

pub use config::{
    AdaptiveNoise, AvoidanceConfig, ControllerConfig, ErraticRule, EstimatorConfig, EstimatorMode,
    HealthConfig, NavigatorConfig, RangeSensors, RecoveryConfig, StuckRule, MAX_RANGE_SENSORS,
};
pub use estimator::Counters;
pub use supervisor::{Manoeuvre, Mode, Slowdowns};

use crate::events::{EventSink, SlowReason, StopReason};
use crate::geometry::Point;
use crate::kinematics::{Twist, WheelSpeeds};
use crate::profile::SpeedProfile;
use crate::reference::{reference_at, ReferenceState};
use crate::route::Route;
use crate::tracker::TrackingError;
use crate::Stamp;
use avoidance::{Avoider, Decision, Situation};
use clock::{ReferenceClock, Rejoin};
use controller::Settle;
use estimator::Estimator;
use health::Fault;
use supervisor::{Cause, Supervisor};

/// One stamped sensor reading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reading {
    /// Cumulative encoder counts of the left and right wheel (forward counts up).
    Encoders {
        /// When the counts were read, µs.
        stamp: Stamp,
        /// Left wheel's count.
        left_ticks: i64,
        /// Right wheel's count.
        right_ticks: i64,
    },
    /// Yaw rate, rad/s, counter-clockwise.
    Gyro {
        /// When it was read, µs.
        stamp: Stamp,
        /// The rate, rad/s.
        yaw_rate_radps: f64,
    },
    /// The Hall bar's pattern: bit i set while sensor i sees a magnet (bit 0 rightmost).
    HallBar {
        /// When it was read, µs.
        stamp: Stamp,
        /// The pattern.
        pattern: u32,
    },
    /// A range sensor's reading, REP-117: metres, +Inf no echo, −Inf closer than the minimum,
    /// NaN erroneous.
    Range {
        /// When it was read, µs.
        stamp: Stamp,
        /// The sensor's index in [`RangeSensors`].
        sensor: u8,
        /// The range, m.
        range_m: f64,
    },
}

impl Reading {
    /// When the reading was taken, µs.
    pub fn stamp(&self) -> Stamp {
        match *self {
            Reading::Encoders { stamp, .. }
            | Reading::Gyro { stamp, .. }
            | Reading::HallBar { stamp, .. }
            | Reading::Range { stamp, .. } => stamp,
        }
    }
}

/// What one control step commanded, and from what.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlStep {
    /// The wheel speed commands, m/s.
    pub wheels: WheelSpeeds,
    /// The same as a body twist.
    pub twist: Twist,
    /// The reference the step read.
    pub reference: ReferenceState,
    /// The tracking errors against it.
    pub error: TrackingError,
    /// The mode the robot is in after this step.
    pub mode: Mode,
}

/// The navigation stack of one robot on one route.
pub struct Navigator<'a> {
    config: NavigatorConfig,
    route: &'a Route,
    profile: SpeedProfile,
    estimator: Estimator<'a>,
    supervisor: Supervisor,
    clock: ReferenceClock,
    rejoin: Rejoin,
    /// How far magnet fixes have moved the estimate along its heading since the last control
    /// step, m.
    fix_shift_m: f64,
    /// The next re-time searches the whole route (a new route, a relocalisation): the robot may
    /// be anywhere on it.
    retime_anywhere: bool,
    avoider: Option<Avoider>,
    estop_engaged: bool,
    /// The faults in force, each reported once when it begins and ends.
    faults: health::FaultSet,
    frozen: health::FrozenWatch,
    /// The larger wheel command of the last step, m/s (for the frozen-encoder check).
    last_wheel_command_mps: f64,
}

impl<'a> Navigator<'a> {
    /// A navigator at the route's start, with the magnets it knows of.
    pub fn new(
        config: NavigatorConfig,
        route: &'a Route,
        profile: SpeedProfile,
        magnets: &'a [Point],
    ) -> Self {
        let start = route.start_pose();
        Self {
            config,
            route,
            profile,
            estimator: Estimator::new(&config, route, magnets),
            supervisor: Supervisor::new(config.start_standstill_us > 0),
            clock: ReferenceClock::default(),
            rejoin: Rejoin::default(),
            fix_shift_m: 0.0,
            retime_anywhere: false,
            avoider: config.avoidance.enabled.then(|| Avoider::new(&config.avoidance, start.position())),
            estop_engaged: false,
            faults: health::FaultSet::default(),
            frozen: health::FrozenWatch::default(),
            last_wheel_command_mps: 0.0,
        }
    }

    /// [`Navigator::new`] built in `slot`, storage the caller owns (see the module docs).
    pub fn new_in<'s>(
        slot: &'s mut Option<Self>,
        config: NavigatorConfig,
        route: &'a Route,
        profile: SpeedProfile,
        magnets: &'a [Point],
    ) -> &'s mut Self {
        slot.insert(Self::new(config, route, profile, magnets))
    }

    /// The filter, with the estimate as of the last encoder reading.
    pub fn estimate(&self) -> &crate::ekf::Ekf {
        self.estimator.ekf()
    }

    /// The filter with its pose brought forward to `now` at the last interval's speed and turn
    /// rate: the estimate the control tick at `now` uses.
    pub fn estimate_at(&self, now: Stamp) -> crate::ekf::Ekf {
        self.estimator.ekf_at(now)
    }

    /// What was done with the readings.
    pub fn counters(&self) -> Counters {
        let dropped_range = self.avoider.as_ref().map_or(0, |a| a.dropped());
        Counters { dropped_range, ..self.estimator.counters() }
    }

    /// The robot's mode.
    pub fn mode(&self) -> Mode {
        self.supervisor.mode()
    }

    /// The slow-downs in force.
    pub fn slowed(&self) -> Slowdowns {
        self.supervisor.slowed()
    }

    /// Takes one reading.
    pub fn handle(&mut self, reading: Reading, events: &mut impl EventSink) {
        match reading {
            Reading::Encoders { stamp, left_ticks, right_ticks } => {
                self.estimator.on_encoders(stamp, left_ticks, right_ticks, events)
            }
            Reading::Gyro { stamp, yaw_rate_radps } => self.estimator.on_gyro(stamp, yaw_rate_radps, events),
            Reading::HallBar { stamp, pattern } => {
                let before = self.estimator.pose().position();
                self.estimator.on_hall(stamp, pattern, events);
                let after = self.estimator.pose();
                let (dx, dy) = (after.x_m - before.x_m, after.y_m - before.y_m);
                if dx != 0.0 || dy != 0.0 {
                    let (sin, cos) = libm::sincos(after.heading_rad);
                    self.fix_shift_m += dx * cos + dy * sin;
                }
            }
            Reading::Range { stamp, sensor, range_m } => {
                let pose = self.estimator.pose_at(stamp);
                if let Some(avoider) = self.avoider.as_mut() {
                    avoider.on_range(&self.config.avoidance, pose, stamp, sensor, range_m, events);
                }
            }
        }
    }

    /// One control tick at `now` (module docs).
    pub fn control(&mut self, now: Stamp, events: &mut impl EventSink) -> ControlStep {
        let start = self.clock.start(now);
        self.check_health(now, start, events);
        if self.clock.since_start_us(now) >= self.config.start_standstill_us {
            self.supervisor.apply(now, Cause::CalibrationDone, events);
        }
        let speed_ratio = if self.supervisor.slowed().any() { self.config.degraded_speed_ratio } else { 1.0 };
        let pose = self.estimator.pose_at(now);
        if matches!(self.supervisor.mode(), Mode::Avoiding(_)) {
            // Off the route: the magnets before and after a detour are no straight pair.
            self.estimator.detoured();
        }
        let at = Situation {
            now,
            magnets: self.estimator.magnets,
            pose,
            speed_mps: self.estimator.speed_mps(),
            turn_rate_radps: self.estimator.turn_rate_radps(),
            speed_ratio,
        };
        let decision = match self.avoider.as_mut() {
            Some(avoider) if Avoider::acts_in(self.supervisor.mode()) => {
                avoider.decide(&self.config.avoidance, self.route, &at, &mut self.supervisor, events)
            }
            _ => Decision::Track,
        };
        self.retime(now, pose);
        let rate = match self.supervisor.mode() {
            Mode::Tracking | Mode::Settling => speed_ratio,
            _ => 0.0,
        };
        // While the rejoin's cap slows the robot, the reference runs slower by the same ratio.
        self.clock.advance(now, rate * self.rejoin.time_scale());
        let reference = reference_at(self.route, &self.profile, self.clock.t_s(now));
        if reference.finished {
            self.supervisor.apply(now, Cause::ReferenceFinished, events);
        }
        let (tracked, error) =
            controller::track_reference(&self.config.controller, self.route, pose, &reference, rate);
        let twist = match (self.supervisor.mode(), decision) {
            // The rejoin has its own cap, and slows the reference by it (below).
            (Mode::Tracking, _) if self.rejoin.s_m().is_none() => {
                self.within_route_speed(&reference, &error, tracked, rate)
            }
            (Mode::Tracking, _) => tracked,
            (Mode::Settling, _) => self.settle(now, events),
            (Mode::Avoiding(_), Decision::Steer(twist)) => twist,
            _ => Twist::default(),
        };
        // The rejoin's cap; settling (its final approach can start well off the goal after a
        // detour) never exceeds the cruise speed either.
        let twist = match (self.supervisor.mode(), self.rejoin.s_m()) {
            (Mode::Tracking, Some(_)) | (Mode::Settling, _) => {
                let capped = controller::cap_speed(twist, self.profile.cruise_mps() * speed_ratio);
                self.rejoin.set_time_scale(capped.v_mps, twist.v_mps);
                capped
            }
            _ => twist,
        };
        let twist = match self.avoider.as_mut() {
            Some(avoider) => avoider.protect(&self.config.avoidance, &at, twist),
            None => twist,
        };
        let twist = controller::limit(&self.config.drive, twist);
        self.estimator.set_commanded_still(twist == Twist::default());
        let wheels = self.config.drive.wheels_from_twist(twist);
        self.last_wheel_command_mps = libm::fmax(libm::fabs(wheels.left_mps), libm::fabs(wheels.right_mps));
        ControlStep { wheels, twist, reference, error, mode: self.supervisor.mode() }
    }

    /// The tracker's twist capped at the profile's speed where the robot is (`controller` module
    /// docs, "The route's speed where the robot is"). The robot's place is the reference's less
    /// the along-track error (the reference ahead by e1), which the tracker has computed already.
    fn within_route_speed(
        &self,
        reference: &ReferenceState,
        error: &TrackingError,
        tracked: Twist,
        rate: f64,
    ) -> Twist {
        let here_s_m = (reference.s_m - error.along_m).clamp(0.0, self.route.length_m());
        let allowed = (reference.v_mps * rate).max(self.profile.speed_at(here_s_m) * rate);
        controller::cap_speed(tracked, (1.0 + controller::CATCH_UP_ALLOWANCE) * allowed)
    }

    /// Settling on the goal: the controller's twist, or the stop rule raised with the supervisor.
    /// A robot on the goal but faster than twice the settling speed (one that reaches it
    /// straight from a rejoin) brakes there first: it could not stop within the tolerance.
    fn settle(&mut self, now: Stamp, events: &mut impl EventSink) -> Twist {
        let goal = self.route.end_pose();
        let c = &self.config.controller;
        let slow = libm::fabs(self.estimator.speed_mps()) <= 2.0 * c.settle_speed_mps;
        match controller::settle(c, self.estimator.pose_at(now), goal) {
            Settle::Drive(twist) => twist,
            Settle::AtGoal if !slow => Twist::default(),
            Settle::AtGoal => {
                self.supervisor.apply(now, Cause::GoalReached, events);
                Twist::default()
            }
        }
    }

    /// Raises every health condition with the supervisor (level-triggered: each transition
    /// happens once) and reports each fault once when it begins and ends (`health`).
    fn check_health(&mut self, now: Stamp, start: Stamp, events: &mut impl EventSink) {
        let age = |last: Option<Stamp>| now.saturating_sub(last.unwrap_or(start));
        let encoders_stale = age(self.estimator.last_encoders()) > self.config.encoder_stale_after_us;
        let frozen = self.frozen.check(
            &self.config.health,
            now,
            self.estimator.last_moved(),
            self.last_wheel_command_mps,
        );
        let invalid = !self.estimator.pose().is_finite();
        let uses_gyro = self.config.estimator.mode.uses_gyro();
        let gyro_stale = uses_gyro && age(self.estimator.last_gyro()) > self.config.gyro_stale_after_us;
        let gyro_implausible = uses_gyro && self.estimator.gyro_implausible();
        let hall_silent = self.estimator.hall_silent();
        for (fault, holds) in [
            (Fault::EncodersStale, encoders_stale),
            (Fault::EncodersFrozen, frozen),
            (Fault::EstimateInvalid, invalid),
            (Fault::GyroStale, gyro_stale),
            (Fault::GyroImplausible, gyro_implausible),
            (Fault::GyroSpike, uses_gyro && self.estimator.gyro_spiking()),
            (Fault::HallBarSilent, hall_silent),
        ] {
            if let Some(event) = self.faults.set(fault, holds) {
                events.emit(now, event);
            }
        }
        let sup = &mut self.supervisor;
        let stale = StopReason::EncodersStale;
        let stop = encoders_stale || frozen;
        sup.apply(now, if stop { Cause::Fault(stale) } else { Cause::FaultCleared(stale) }, events);
        if self.estop_engaged {
            sup.apply(now, Cause::Fault(StopReason::EmergencyStop), events);
        }
        if invalid {
            sup.apply(now, Cause::Fault(StopReason::EstimateInvalid), events);
        }
        for (reason, holds) in [
            (SlowReason::GyroStale, gyro_stale),
            (SlowReason::GyroImplausible, gyro_implausible),
            (SlowReason::HallBarSilent, hall_silent),
            (SlowReason::LocalisationLost, self.estimator.localisation_lost()),
        ] {
            // Only a change is a transition: the set already says which hold.
            if holds != sup.slowed().contains(reason) {
                sup.apply(now, if holds { Cause::Slow(reason) } else { Cause::SlowCleared(reason) }, events);
            }
        }
        if let Some(avoider) = self.avoider.as_mut() {
            let a = &self.config.avoidance;
            let faulty = avoider.faulty_sensors(a, now, start, events);
            let degraded = SlowReason::RangeSensorsDegraded;
            sup.apply(
                now,
                if faulty > 0 { Cause::Slow(degraded) } else { Cause::SlowCleared(degraded) },
                events,
            );
            let reason = StopReason::RangeSensorsFaulty;
            let stop = faulty > a.max_faulty_sensors;
            sup.apply(now, if stop { Cause::Fault(reason) } else { Cause::FaultCleared(reason) }, events);
        }
        // A sensor the robot cannot do without, lost for the give-up time: the run ends.
        if let Mode::Stopped(reason) = sup.mode() {
            let held = now.saturating_sub(sup.entered_us());
            if supervisor::sensor_fault(reason) && held >= self.config.health.give_up_after_us {
                sup.apply(now, Cause::GiveUp(reason), events);
            }
        }
    }

    /// Sets the estimated pose (an operator's or a docking station's), with its standard
    /// deviations; the gyro bias is kept. A robot stopped for an invalid estimate resumes; a
    /// tracking one has its reference re-timed to where it now is.
    pub fn relocalise(
        &mut self,
        now: Stamp,
        pose: crate::geometry::Pose,
        position_std_m: f64,
        heading_std_rad: f64,
        events: &mut impl EventSink,
    ) {
        self.estimator.relocalise(pose, position_std_m, heading_std_rad);
        self.retime_anywhere = true;
        if let Some(avoider) = self.avoider.as_mut() {
            avoider.relocate(self.route, pose.position());
        }
        let (x_m, y_m, heading_rad) = (pose.x_m, pose.y_m, pose.heading_rad);
        events.emit(now, crate::events::Event::Relocalised { x_m, y_m, heading_rad });
        self.supervisor.apply(now, Cause::FaultCleared(StopReason::EstimateInvalid), events);
        self.supervisor.request_retime();
    }

    /// Stops the robot until [`Self::resume`].
    pub fn pause(&mut self, now: Stamp, events: &mut impl EventSink) {
        self.supervisor.apply(now, Cause::Fault(StopReason::Paused), events);
    }

    /// Resumes a robot stopped by [`Self::pause`], [`Self::bumper`] or a released
    /// [`Self::emergency_stop`]; the reference is re-timed to where it is.
    pub fn resume(&mut self, now: Stamp, events: &mut impl EventSink) {
        let resumable = match self.supervisor.mode() {
            Mode::Stopped(StopReason::EmergencyStop) => !self.estop_engaged,
            Mode::Stopped(StopReason::Paused | StopReason::Bumper) => true,
            _ => false,
        };
        if let (true, Mode::Stopped(reason)) = (resumable, self.supervisor.mode()) {
            self.supervisor.apply(now, Cause::FaultCleared(reason), events);
        }
    }

    /// The emergency-stop input: engaged stops the robot at once; once released, the robot
    /// stays stopped until [`Self::resume`].
    pub fn emergency_stop(&mut self, now: Stamp, engaged: bool, events: &mut impl EventSink) {
        self.estop_engaged = engaged;
        if engaged {
            self.supervisor.apply(now, Cause::Fault(StopReason::EmergencyStop), events);
        }
    }

    /// The bumper input: pressed stops the robot until [`Self::resume`].
    pub fn bumper(&mut self, now: Stamp, pressed: bool, events: &mut impl EventSink) {
        if pressed {
            self.supervisor.apply(now, Cause::Fault(StopReason::Bumper), events);
        }
    }

    /// Ends the run: the robot stops and stays stopped (a new route is refused too).
    pub fn abort(&mut self, now: Stamp, events: &mut impl EventSink) {
        self.supervisor.apply(now, Cause::Fault(StopReason::Aborted), events);
    }

    /// A new route (and its profile) from where the robot is: the reference is re-timed to the
    /// robot's place on it. Magnets stay those given to [`Self::new`].
    pub fn set_route(
        &mut self,
        now: Stamp,
        route: &'a Route,
        profile: SpeedProfile,
        events: &mut impl EventSink,
    ) {
        if self.supervisor.mode() == Mode::Stopped(StopReason::Aborted) {
            return;
        }
        self.route = route;
        self.profile = profile;
        self.retime_anywhere = true;
        if let Some(avoider) = self.avoider.as_mut() {
            avoider.relocate(route, self.estimator.pose().position());
        }
        self.supervisor.apply(now, Cause::NewRoute, events);
    }

    /// The VFH+ state, when avoidance is enabled (its grid and last histograms).
    pub fn vfh(&self) -> Option<&crate::vfh::Vfh> {
        self.avoider.as_ref().map(|a| &a.vfh)
    }

    /// The last local plan round an obstacle, while one is held (avoidance's [`planner`]).
    ///
    /// [`planner`]: avoidance::planner
    pub fn plan(&self) -> Option<&avoidance::planner::Path> {
        self.avoider.as_ref().and_then(|a| a.plan())
    }

    /// The measured forward speed, m/s (what VFH+ uses for its turning circles).
    pub fn speed_mps(&self) -> f64 {
        self.estimator.speed_mps()
    }

    /// Whether the robot is steering around an obstacle (or waiting for a way through).
    pub fn is_avoiding(&self) -> bool {
        matches!(self.mode(), Mode::Avoiding(_) | Mode::Stopped(StopReason::Blocked))
    }
}

#[cfg(test)]
mod tests;
