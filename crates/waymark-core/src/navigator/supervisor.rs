//! The supervisor: the robot's one mode, and the one function through which it changes.
//!
//! Inputs: [`Cause`]s, raised by the navigator's parts (health checks, the reference clock, the
//! controller's goal check, avoidance). Outputs: the next [`State`] and the mode event that
//! says so, with its reason. No other code changes the mode, and no other code emits a mode event
//! (`started`, `reference_finished`, `arrived`, `stopped`, `resumed`, `slowed`, `recovered`,
//! `avoidance_entered`, `avoidance_left`, `looking_round`, `backing_up`, `replanned`,
//! `recovery_done`, `gave_up`).
//!
//! Rules ([`transition`]; a cause that does not apply in a mode changes nothing and emits
//! nothing, so level-triggered causes may be raised every tick):
//! - `Calibrating` → `Tracking` when the start standstill is over;
//! - `Tracking` → `Settling` when the reference has finished; `Settling` → `Arrived` when the
//!   controller's stop rule holds;
//! - `Tracking`/`Settling` → `Avoiding(Steering)` when the corridor ahead is blocked;
//!   `Avoiding(_)` (or `Stopped(Blocked)`) → `Tracking` (re-timed) when the way back is clear
//!   or the route ends; `Avoiding(_)` →
//!   `Stopped(Blocked)` when no direction is free; `Stopped(Blocked)` → `Avoiding(Steering)` when
//!   one opens, or → `Avoiding(Spinning | BackingUp)` for a recovery, which ends in
//!   `Avoiding(Steering)`; `Avoiding(Steering)` or `Stopped(Blocked)` → `Avoiding(FollowingPlan)`
//!   when a local plan is found, which ends in `Avoiding(Steering)` at its end, or in
//!   `Stopped(Blocked)` when it is lost;
//! - avoiding or blocked, → `GaveUp(reason)` when the retries are over, and stopped for a sensor
//!   fault (encoders stale, range sensors faulty, estimate invalid) → `GaveUp(reason)` when it
//!   has held for the health checks' give-up time: the navigator has ended the run on its own;
//!   only a new route moves it again;
//! - a fault stops a robot in any mode but `Arrived`; a more severe fault replaces a less severe
//!   one (estimate invalid > encoders stale > range sensors faulty > blocked); a fault that
//!   clears resumes `Tracking`, re-timed, only from its own stop;
//! - the caller's stops (pause, bumper, emergency stop, abort) are faults of the highest
//!   severity; abort never clears;
//! - a new route from the caller: `Tracking` (re-timed to where the robot is on it), except while
//!   calibrating (which goes on) and after an abort;
//! - slow-downs are a set beside the mode: each is added and removed once, with its event.

use crate::events::{Event, EventSink, SlowReason, StopReason};
use crate::geometry::Point;
use crate::Stamp;

/// What the robot does while avoiding.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Manoeuvre {
    /// Steering round an obstacle with VFH+.
    Steering,
    /// Turning on the spot so that the range sensors look again, until the stamp.
    Spinning {
        /// When the spin ends, µs.
        until: Stamp,
        /// The turn rate, rad/s.
        omega_radps: f64,
    },
    /// Backing straight away from where it got stuck.
    BackingUp {
        /// Where it started backing.
        from: Point,
    },
    /// Following a local plan over the grid round what blocks every direction.
    FollowingPlan,
}

/// The robot's mode: one for the whole robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mode {
    /// Standing at the start to calibrate the gyro; the reference has not begun.
    Calibrating,
    /// Following the timed reference.
    Tracking,
    /// Off the route for an obstacle.
    Avoiding(Manoeuvre),
    /// The reference has ended; closing on the goal.
    Settling,
    /// At rest on the goal.
    Arrived,
    /// Standing still, for the reason.
    Stopped(StopReason),
    /// Standing still for good: the navigator has given up, for the reason.
    GaveUp(StopReason),
}

/// The slow-downs in force (a small set of [`SlowReason`]s).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Slowdowns(u8);

impl Slowdowns {
    fn bit(reason: SlowReason) -> u8 {
        match reason {
            SlowReason::GyroStale => 1,
            SlowReason::RangeSensorsDegraded => 2,
            SlowReason::GyroImplausible => 4,
            SlowReason::HallBarSilent => 8,
            SlowReason::LocalisationLost => 16,
        }
    }

    /// Whether `reason` is in force.
    pub fn contains(self, reason: SlowReason) -> bool {
        self.0 & Self::bit(reason) != 0
    }

    /// Whether any slow-down is in force.
    pub fn any(self) -> bool {
        self.0 != 0
    }

    fn with(self, reason: SlowReason, on: bool) -> Self {
        if on {
            Self(self.0 | Self::bit(reason))
        } else {
            Self(self.0 & !Self::bit(reason))
        }
    }
}

/// The supervisor's whole state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// The robot's mode.
    pub mode: Mode,
    /// The slow-downs in force.
    pub slowed: Slowdowns,
}

/// What asks for a change of mode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Cause {
    /// The start standstill is over.
    CalibrationDone,
    /// The reference has come to rest on the goal.
    ReferenceFinished,
    /// The controller's stop rule holds on the goal.
    GoalReached,
    /// The corridor ahead is blocked.
    PathBlocked,
    /// Past the obstacle with the way back free (or at the route's end).
    PathClear,
    /// No admissible direction.
    NoWayThrough,
    /// A direction is free again.
    WayFound,
    /// Start a recovery manoeuvre (spin or back-up).
    Recovery(Manoeuvre),
    /// The recovery manoeuvre has ended.
    ManoeuvreDone,
    /// A local plan round the obstacle was found, this long (m).
    PlanFound {
        /// The plan's length, m.
        length_m: f64,
    },
    /// The retries are over: end the run on its own, for the reason.
    GiveUp(StopReason),
    /// A fault holds (raised every tick while it does).
    Fault(StopReason),
    /// The fault no longer holds.
    FaultCleared(StopReason),
    /// A slow-down condition holds.
    Slow(SlowReason),
    /// It no longer holds.
    SlowCleared(SlowReason),
    /// The caller gave the robot a new route.
    NewRoute,
}

/// The outcome of one cause.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transition {
    /// The state after the cause.
    pub next: State,
    /// The mode event, if the state changed.
    pub event: Option<Event>,
    /// The reference clock must be re-timed to where the robot is (it rejoins the route).
    pub retime: bool,
}

/// Severity of a stop: a more severe fault replaces a less severe one.
/// The caller's stops (pause, bumper, e-stop, abort) outrank the navigator's own, so that a
/// sensor fault that clears never releases them.
fn severity(reason: StopReason) -> u8 {
    match reason {
        StopReason::Blocked => 0,
        StopReason::RangeSensorsFaulty => 1,
        StopReason::EncodersStale => 2,
        StopReason::EstimateInvalid => 3,
        StopReason::Paused => 4,
        StopReason::Bumper => 5,
        StopReason::EmergencyStop => 6,
        StopReason::Aborted => 7,
    }
}

/// A stop for a sensor the navigator cannot do without (not the caller's, not an obstacle's):
/// held for the health checks' give-up time, it ends the run.
pub fn sensor_fault(reason: StopReason) -> bool {
    matches!(reason, StopReason::EncodersStale | StopReason::RangeSensorsFaulty | StopReason::EstimateInvalid)
}

/// The transition function (module docs): the next state and its event.
pub fn transition(state: State, cause: Cause) -> Transition {
    let same = Transition { next: state, event: None, retime: false };
    let to = |mode: Mode, event: Event, retime: bool| Transition {
        next: State { mode, ..state },
        event: Some(event),
        retime,
    };
    match (state.mode, cause) {
        (Mode::Calibrating, Cause::CalibrationDone) => to(Mode::Tracking, Event::Started, false),
        (Mode::Tracking, Cause::ReferenceFinished) => to(Mode::Settling, Event::ReferenceFinished, false),
        (Mode::Settling, Cause::GoalReached) => to(Mode::Arrived, Event::Arrived, false),
        (Mode::Tracking | Mode::Settling, Cause::PathBlocked) => {
            to(Mode::Avoiding(Manoeuvre::Steering), Event::AvoidanceEntered, false)
        }
        (Mode::Avoiding(_) | Mode::Stopped(StopReason::Blocked), Cause::PathClear) => {
            to(Mode::Tracking, Event::AvoidanceLeft, true)
        }
        (Mode::Avoiding(_), Cause::NoWayThrough) => {
            let reason = StopReason::Blocked;
            to(Mode::Stopped(reason), Event::Stopped { reason }, false)
        }
        (Mode::Stopped(StopReason::Blocked), Cause::WayFound) => {
            to(Mode::Avoiding(Manoeuvre::Steering), Event::Resumed { from: StopReason::Blocked }, false)
        }
        (Mode::Stopped(StopReason::Blocked), Cause::Recovery(m @ Manoeuvre::Spinning { .. })) => {
            to(Mode::Avoiding(m), Event::LookingRound, false)
        }
        (Mode::Stopped(StopReason::Blocked), Cause::Recovery(m @ Manoeuvre::BackingUp { .. })) => {
            to(Mode::Avoiding(m), Event::BackingUp, false)
        }
        (
            Mode::Avoiding(
                Manoeuvre::Spinning { .. } | Manoeuvre::BackingUp { .. } | Manoeuvre::FollowingPlan,
            ),
            Cause::ManoeuvreDone,
        ) => to(Mode::Avoiding(Manoeuvre::Steering), Event::RecoveryDone, false),
        (
            Mode::Avoiding(Manoeuvre::Steering) | Mode::Stopped(StopReason::Blocked),
            Cause::PlanFound { length_m },
        ) => to(Mode::Avoiding(Manoeuvre::FollowingPlan), Event::Replanned { length_m }, false),
        (Mode::Avoiding(_) | Mode::Stopped(StopReason::Blocked), Cause::GiveUp(reason)) => {
            to(Mode::GaveUp(reason), Event::GaveUp { reason }, false)
        }
        (Mode::Stopped(current), Cause::GiveUp(reason)) if current == reason && sensor_fault(reason) => {
            to(Mode::GaveUp(reason), Event::GaveUp { reason }, false)
        }
        (Mode::GaveUp(_), Cause::NewRoute) => to(Mode::Tracking, Event::RouteChanged, true),
        (Mode::GaveUp(_), _) => same,
        (Mode::Stopped(StopReason::Aborted), Cause::NewRoute) => same,
        (Mode::Calibrating, Cause::NewRoute) => to(Mode::Calibrating, Event::RouteChanged, false),
        (_, Cause::NewRoute) => to(Mode::Tracking, Event::RouteChanged, true),
        (Mode::Arrived, Cause::Fault(_)) => same,
        (Mode::Stopped(current), Cause::Fault(reason)) if severity(reason) <= severity(current) => same,
        (_, Cause::Fault(reason)) => to(Mode::Stopped(reason), Event::Stopped { reason }, false),
        (Mode::Stopped(StopReason::Aborted), _) => same,
        (Mode::Stopped(current), Cause::FaultCleared(reason)) if current == reason => {
            to(Mode::Tracking, Event::Resumed { from: reason }, true)
        }
        (_, Cause::Slow(reason)) if !state.slowed.contains(reason) => Transition {
            next: State { slowed: state.slowed.with(reason, true), ..state },
            event: Some(Event::Slowed { reason }),
            retime: false,
        },
        (_, Cause::SlowCleared(reason)) if state.slowed.contains(reason) => Transition {
            next: State { slowed: state.slowed.with(reason, false), ..state },
            event: Some(Event::Recovered { reason }),
            retime: false,
        },
        _ => same,
    }
}

/// The supervisor: the state, when its mode was entered, and a pending re-time of the clock.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Supervisor {
    state: State,
    entered_us: Stamp,
    retime_pending: bool,
}

impl Supervisor {
    /// A robot about to calibrate at its start (or to track at once, with no standstill).
    pub fn new(calibrate_first: bool) -> Self {
        let mode = if calibrate_first { Mode::Calibrating } else { Mode::Tracking };
        Self { state: State { mode, slowed: Slowdowns::default() }, entered_us: 0, retime_pending: false }
    }

    /// The mode the robot is in.
    pub fn mode(&self) -> Mode {
        self.state.mode
    }

    /// The slow-downs in force.
    pub fn slowed(&self) -> Slowdowns {
        self.state.slowed
    }

    /// When the present mode was entered, µs.
    pub fn entered_us(&self) -> Stamp {
        self.entered_us
    }

    /// Applies `cause` at `now`, emitting the mode event if the state changes. Returns whether
    /// the mode changed.
    pub fn apply(&mut self, now: Stamp, cause: Cause, events: &mut impl EventSink) -> bool {
        let t = transition(self.state, cause);
        let mode_changed = t.next.mode != self.state.mode;
        if mode_changed {
            self.entered_us = now;
        }
        self.state = t.next;
        self.retime_pending |= t.retime;
        if let Some(event) = t.event {
            events.emit(now, event);
        }
        mode_changed
    }

    /// Asks for the reference to be re-timed to where the robot is (its pose was reset), without
    /// changing the mode.
    pub fn request_retime(&mut self) {
        self.retime_pending = true;
    }

    /// Whether a transition asked for the reference to be re-timed since the last call.
    pub fn take_retime(&mut self) -> bool {
        core::mem::take(&mut self.retime_pending)
    }
}

#[cfg(test)]
mod tests;
