//! The offset path's way back and the evidence it asks for (`detour.rs`, `return_seen_free`).

use super::*;
use crate::vfh::grid::Range;

#[test]
fn the_way_back_needs_two_readings_that_saw_it_free_from_the_last_5_s() {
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
    // One reading is not enough (a phantom reads long); two are.
    assert!(!seen_by(1, 1_000_000));
    assert!(seen_by(2, 1_000_000));
    // They count for 5 s, not after (the readings taken beside the obstacle are the recent ones;
    // the evidence itself keeps 20 s, where phantoms may have crossed any point).
    assert!(seen_by(2, 5_000_000));
    assert!(!seen_by(2, 5_001_000));
    // Off the reading's cone (a robot 0.9 m right: its centre lies 2.5 m ahead of the reading
    // and 0.565 m off its axis, beyond 2.5·tan(12.5° − 0.03 rad) = 0.48 m), it is not seen.
    let mut a = Avoider::new(&c, AT);
    (0..2).for_each(|_| a.free.record(sensor, Range::NoEcho, c.sensors.max_range_m, 0));
    assert!(!a.return_seen_free(&c, &route, (s_m, -0.9), 1_000_000));
}
