//! The supervisor's table: every mode × every cause → the next mode and the event, written out
//! by hand from the rules in the module docs.

use super::*;

const SPIN: Manoeuvre = Manoeuvre::Spinning { until: 5, omega_radps: 0.6 };
const BACK: Manoeuvre = Manoeuvre::BackingUp { from: Point { x_m: 1.0, y_m: 2.0 } };
const STEER: Mode = Mode::Avoiding(Manoeuvre::Steering);
const PLAN: Mode = Mode::Avoiding(Manoeuvre::FollowingPlan);
const GAVE_UP: Mode = Mode::GaveUp(StopReason::Blocked);

fn modes() -> [Mode; 12] {
    [
        Mode::Calibrating,
        Mode::Tracking,
        STEER,
        Mode::Avoiding(SPIN),
        Mode::Avoiding(BACK),
        Mode::Settling,
        Mode::Arrived,
        Mode::Stopped(StopReason::Blocked),
        Mode::Stopped(StopReason::RangeSensorsFaulty),
        Mode::Stopped(StopReason::EncodersStale),
        PLAN,
        GAVE_UP,
    ]
}

fn causes() -> [Cause; 16] {
    [
        Cause::CalibrationDone,
        Cause::ReferenceFinished,
        Cause::GoalReached,
        Cause::PathBlocked,
        Cause::PathClear,
        Cause::NoWayThrough,
        Cause::WayFound,
        Cause::Recovery(SPIN),
        Cause::Recovery(BACK),
        Cause::ManoeuvreDone,
        Cause::Fault(StopReason::EncodersStale),
        Cause::FaultCleared(StopReason::EncodersStale),
        Cause::Fault(StopReason::RangeSensorsFaulty),
        Cause::PlanFound { length_m: 2.5 },
        Cause::GiveUp(StopReason::Blocked),
        Cause::GiveUp(StopReason::EncodersStale),
    ]
}

/// The expected (next mode, event, retime) of a mode change, by hand; `None`: nothing happens.
fn expected(mode: Mode, cause: Cause) -> Option<(Mode, Event, bool)> {
    use Cause as C;
    use Mode as M;
    let stale = StopReason::EncodersStale;
    let faulty = StopReason::RangeSensorsFaulty;
    let blocked = StopReason::Blocked;
    match (mode, cause) {
        // Given up: only a new route moves it (not among these causes).
        (GAVE_UP, _) => None,
        (M::Avoiding(_) | M::Stopped(StopReason::Blocked), C::GiveUp(reason)) => {
            Some((M::GaveUp(reason), Event::GaveUp { reason }, false))
        }
        // A sensor fault held to the give-up time ends the run from its own stop only.
        (M::Stopped(StopReason::EncodersStale), C::GiveUp(StopReason::EncodersStale)) => {
            Some((M::GaveUp(stale), Event::GaveUp { reason: stale }, false))
        }
        (STEER | M::Stopped(StopReason::Blocked), C::PlanFound { length_m }) => {
            Some((PLAN, Event::Replanned { length_m }, false))
        }
        (M::Calibrating, C::CalibrationDone) => Some((M::Tracking, Event::Started, false)),
        (M::Tracking, C::ReferenceFinished) => Some((M::Settling, Event::ReferenceFinished, false)),
        (M::Settling, C::GoalReached) => Some((M::Arrived, Event::Arrived, false)),
        (M::Tracking | M::Settling, C::PathBlocked) => Some((STEER, Event::AvoidanceEntered, false)),
        (M::Avoiding(_) | M::Stopped(StopReason::Blocked), C::PathClear) => {
            Some((M::Tracking, Event::AvoidanceLeft, true))
        }
        (M::Avoiding(_), C::NoWayThrough) => {
            Some((M::Stopped(blocked), Event::Stopped { reason: blocked }, false))
        }
        (M::Stopped(StopReason::Blocked), C::WayFound) => {
            Some((STEER, Event::Resumed { from: blocked }, false))
        }
        (M::Stopped(StopReason::Blocked), C::Recovery(SPIN)) => {
            Some((M::Avoiding(SPIN), Event::LookingRound, false))
        }
        (M::Stopped(StopReason::Blocked), C::Recovery(BACK)) => {
            Some((M::Avoiding(BACK), Event::BackingUp, false))
        }
        (M::Avoiding(SPIN) | M::Avoiding(BACK) | PLAN, C::ManoeuvreDone) => {
            Some((STEER, Event::RecoveryDone, false))
        }
        // Encoders stale outranks blocked and faulty range sensors, and stops every moving mode.
        (M::Arrived | M::Stopped(StopReason::EncodersStale), C::Fault(StopReason::EncodersStale)) => None,
        (_, C::Fault(StopReason::EncodersStale)) => {
            Some((M::Stopped(stale), Event::Stopped { reason: stale }, false))
        }
        (M::Stopped(StopReason::EncodersStale), C::FaultCleared(StopReason::EncodersStale)) => {
            Some((M::Tracking, Event::Resumed { from: stale }, true))
        }
        (
            M::Arrived | M::Stopped(StopReason::EncodersStale | StopReason::RangeSensorsFaulty),
            C::Fault(StopReason::RangeSensorsFaulty),
        ) => None,
        (_, C::Fault(StopReason::RangeSensorsFaulty)) => {
            Some((M::Stopped(faulty), Event::Stopped { reason: faulty }, false))
        }
        _ => None,
    }
}

#[test]
fn every_mode_and_cause_gives_the_tabled_mode_and_event() {
    let mut changes = 0;
    for mode in modes() {
        for cause in causes() {
            let state = State { mode, slowed: Slowdowns::default() };
            let t = transition(state, cause);
            match expected(mode, cause) {
                Some((next, event, retime)) => {
                    changes += 1;
                    assert_eq!(t.next.mode, next, "{mode:?} × {cause:?}");
                    assert_eq!(t.event, Some(event), "{mode:?} × {cause:?}");
                    assert_eq!(t.retime, retime, "{mode:?} × {cause:?}");
                }
                None => {
                    assert_eq!(t.next, state, "{mode:?} × {cause:?} must change nothing");
                    assert_eq!(t.event, None, "{mode:?} × {cause:?} must emit nothing");
                }
            }
        }
    }
    // Counted by hand from the table above: 1 + 1 + 1 + 2 + 4 + 3 + 1 + 1 + 1 + 2 + 8 + 1 + 7
    // for the first ten modes and thirteen causes; following a plan adds 5 (path clear, no way
    // through, manoeuvre done, two faults); a plan found 2 (steering, blocked); giving up 5
    // (four manoeuvres, blocked) for each of its two reasons, and one more for encoders stale
    // from its own stop; given up none.
    assert_eq!(changes, 51);
}

#[test]
fn slow_downs_are_added_and_removed_once_each_with_their_event() {
    let mut state = State { mode: Mode::Tracking, slowed: Slowdowns::default() };
    let gyro = SlowReason::GyroStale;
    let range = SlowReason::RangeSensorsDegraded;
    let t = transition(state, Cause::Slow(gyro));
    assert_eq!(t.event, Some(Event::Slowed { reason: gyro }));
    state = t.next;
    assert!(state.slowed.contains(gyro) && !state.slowed.contains(range));
    // Raised again while it holds: nothing.
    assert_eq!(transition(state, Cause::Slow(gyro)).event, None);
    state = transition(state, Cause::Slow(range)).next;
    let t = transition(state, Cause::SlowCleared(gyro));
    assert_eq!(t.event, Some(Event::Recovered { reason: gyro }));
    assert!(!t.next.slowed.contains(gyro) && t.next.slowed.contains(range) && t.next.slowed.any());
    assert_eq!(t.next.mode, Mode::Tracking);
    assert_eq!(transition(t.next, Cause::SlowCleared(gyro)).event, None);
}

#[test]
fn an_invalid_estimate_outranks_every_stop_and_never_clears_by_another_reason() {
    let invalid = StopReason::EstimateInvalid;
    let state = State { mode: Mode::Stopped(StopReason::EncodersStale), slowed: Slowdowns::default() };
    let t = transition(state, Cause::Fault(invalid));
    assert_eq!(t.next.mode, Mode::Stopped(invalid));
    for cause in causes() {
        if cause != Cause::Fault(invalid) {
            assert_eq!(transition(t.next, cause).next.mode, Mode::Stopped(invalid), "{cause:?}");
        }
    }
}

#[test]
fn the_supervisor_records_when_a_mode_was_entered_and_the_retime() {
    let mut sup = Supervisor::new(true);
    let mut events = 0;
    let mut sink = |_: Stamp, _: Event| events += 1;
    assert!(sup.apply(100, Cause::CalibrationDone, &mut sink));
    assert!(!sup.apply(200, Cause::CalibrationDone, &mut sink));
    assert_eq!((sup.mode(), sup.entered_us()), (Mode::Tracking, 100));
    sup.apply(300, Cause::PathBlocked, &mut sink);
    assert!(!sup.take_retime());
    sup.apply(400, Cause::PathClear, &mut sink);
    assert!(sup.take_retime() && !sup.take_retime());
    assert_eq!(events, 3);
}

#[test]
fn the_callers_stops_outrank_the_navigators_and_a_new_route_restarts_tracking() {
    let state = |mode| State { mode, slowed: Slowdowns::default() };
    // A pause holds through a sensor fault that comes and goes.
    let paused = transition(state(Mode::Tracking), Cause::Fault(StopReason::Paused)).next;
    assert_eq!(paused.mode, Mode::Stopped(StopReason::Paused));
    assert_eq!(transition(paused, Cause::Fault(StopReason::EncodersStale)).next, paused);
    assert_eq!(transition(paused, Cause::FaultCleared(StopReason::EncodersStale)).next, paused);
    // The e-stop outranks the pause, and abort outranks everything and never clears.
    let estop = transition(paused, Cause::Fault(StopReason::EmergencyStop)).next;
    assert_eq!(estop.mode, Mode::Stopped(StopReason::EmergencyStop));
    let aborted = transition(estop, Cause::Fault(StopReason::Aborted)).next;
    for cause in [Cause::FaultCleared(StopReason::Aborted), Cause::NewRoute, Cause::WayFound] {
        assert_eq!(transition(aborted, cause).next, aborted, "{cause:?}");
    }
    // A new route: tracking, re-timed, from any mode but an abort; calibration goes on.
    for mode in modes() {
        let t = transition(state(mode), Cause::NewRoute);
        assert_eq!(t.event, Some(Event::RouteChanged));
        let expected = if mode == Mode::Calibrating { Mode::Calibrating } else { Mode::Tracking };
        assert_eq!((t.next.mode, t.retime), (expected, mode != Mode::Calibrating), "{mode:?}");
    }
}
