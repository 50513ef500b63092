//! The offset path's way back and the evidence it asks for (`detour.rs`, `return_seen_free`).

use super::*;
use crate::vfh::grid::Range;

#[test]
fn the_way_back_needs_three_readings_that_saw_it_free_from_the_last_20_s() {
    let c = config();
    let route = Route::new(Pose::new(AT.x_m, AT.y_m, 0.0), &[SegmentSpec::Line { length_m: 6.0 }]).unwrap();
    // A robot 0.5 m right of the route at s = 2 m: the half of its footprint toward the route
    // (its centre, points half way out and on the rim plus the least gap, 0.33 m) spans 2 ± 0.33 m
    // along and 0.17-0.5 m right of the route. One reading that saw all of it free: no echo
    // (free to 4 − 0.05 m) from 2.5 m behind, 0.335 m right, looking along the route; the
    // points lie 2.17-2.83 m ahead of it and at most 0.165 m off its axis, inside
    // 2.17·tan(12.5° − 0.03 rad) = 0.41 m.
    let (s_m, lateral_m) = (2.0, -0.5);
    let sensor = Pose::new(AT.x_m + s_m - 2.5, AT.y_m - 0.335, 0.0);
    let seen_by = |readings: usize, at: Stamp| {
        let mut a = Avoider::new(&c, AT);
        for _ in 0..readings {
            a.free.record(sensor, Range::NoEcho, c.sensors.max_range_m, 0);
        }
        a.return_seen_free(&c, &route, (s_m, lateral_m), at)
    };
    // Two readings are not enough (over 20 s two phantoms, which read long, may cross a point);
    // three are.
    assert!(!seen_by(2, 1_000_000));
    assert!(seen_by(3, 1_000_000));
    // They count for the 20 s that the evidence keeps: 10 s on (a robot slowed beside an
    // obstacle saw its way back on its approach), not past 20 s.
    assert!(seen_by(3, 10_000_000));
    assert!(seen_by(3, seen_free::MAX_AGE_US));
    assert!(!seen_by(3, seen_free::MAX_AGE_US + 1_000));
    // Off the reading's cone (a robot 0.9 m right: its centre lies 2.5 m ahead of the reading
    // and 0.565 m off its axis, beyond 2.5·tan(12.5° − 0.03 rad) = 0.48 m), it is not seen.
    let mut a = Avoider::new(&c, AT);
    (0..3).for_each(|_| a.free.record(sensor, Range::NoEcho, c.sensors.max_range_m, 0));
    assert!(!a.return_seen_free(&c, &route, (s_m, -0.9), 1_000_000));
}
