use super::*;
use crate::geometry::Pose;
use crate::route::SegmentSpec;
use crate::vfh::grid::HistogramGrid;

fn straight() -> Route {
    Route::new(Pose::new(0.0, 0.0, 0.0), &[SegmentSpec::Line { length_m: 6.0 }]).unwrap()
}

fn certain(grid: &HistogramGrid) -> CertainCells<'_> {
    CertainCells { grid, certainty: 3 }
}

/// A box face across the straight at x = 2.05: cells centred y = −0.15 … 0.25.
fn box_face() -> HistogramGrid {
    let mut grid = HistogramGrid::new(81, 0.1, Point::new(0.0, 0.0));
    for j in -2..=2 {
        grid.set((20, j), 9);
    }
    grid
}

const R: f64 = 0.45;

#[test]
fn beside_a_box_face_the_offset_is_the_outermost_cell_plus_the_radius_and_falls_at_45_degrees() {
    let grid = box_face();
    let route = straight();
    let right = OffsetPath::build(&certain(&grid), &route, -1.0, (0.0, 3.0), R, 1.0).unwrap();
    let left = OffsetPath::build(&certain(&grid), &route, 1.0, (0.0, 3.0), R, 1.0).unwrap();
    // Abreast of the face (a = 0): right 0.15 + 0.45, left 0.25 + 0.45.
    assert!((right.offset_at(2.05).unwrap() - 0.60).abs() < 1e-9);
    assert!((left.offset_at(2.05).unwrap() - 0.70).abs() < 1e-9);
    // Away from it, the envelope of slope 1 over d*(s′) = 0.15 + √(R² − (s′ − 2.05)²), whose
    // continuous maximum is 0.15 + √2·R − |s − 2.05| (tangent at |a| = R/√2); the samples are
    // 0.05 m apart, so the sampled envelope lies at most the arc's sag over half a step below.
    for s in [1.3, 1.5, 1.6, 2.5, 2.7] {
        let closed = (0.15 + core::f64::consts::SQRT_2 * R - libm::fabs(s - 2.05)).max(0.0);
        let d = right.offset_at(s).unwrap();
        assert!(d <= closed + 1e-9 && d >= closed - 0.002, "s {s}: {d} against {closed}");
    }
    // Far enough before it, the route itself: 2.05 − (0.15 + √2·0.45) = 1.264 m.
    assert_eq!(right.offset_at(1.2), Some(0.0));
    // The greatest offset up to 3 m, and the heading on the way off (45° to the right).
    assert!((right.peak_m(0.0, 3.0) - 0.60).abs() < 1e-9);
    let heading = right.heading_at(&route, 1.5).unwrap();
    assert!((heading + core::f64::consts::FRAC_PI_4).abs() < 1e-6, "{heading}");
}

#[test]
fn a_gap_that_fits_the_disc_is_used_and_one_that_does_not_is_jumped_or_refused() {
    let route = straight();
    let mut grid = HistogramGrid::new(81, 0.1, Point::new(0.0, 0.0));
    // A post on the route at (2.05, 0.05) and a wall cell at (2.05, 1.05): on the left the
    // intervals are (−0.40, 0.50) and (0.60, 1.50); the disc fits between at 0.50.
    grid.set((20, 0), 9);
    grid.set((20, 10), 9);
    let left = OffsetPath::build(&certain(&grid), &route, 1.0, (1.5, 2.5), R, 1.0).unwrap();
    assert!((left.offset_at(2.05).unwrap() - 0.50).abs() < 1e-9);
    // The wall at 0.85 instead (0.40, 1.30): no gap; the next free offset, 1.30 m, is beyond
    // `MAX_OFFSET_M` (1.2 m): no offset clears there, and none is given.
    grid.set((20, 10), 0);
    grid.set((20, 8), 9);
    let left = OffsetPath::build(&certain(&grid), &route, 1.0, (1.5, 2.5), R, 1.0).unwrap();
    assert_eq!(left.offset_at(2.05), None);
    assert!(left.peak_m(1.5, 2.5).is_infinite());
    // The right side is free of the wall: 0.05 + 0.45 = 0.50 after the post's 0.05 m.
    let right = OffsetPath::build(&certain(&grid), &route, -1.0, (1.5, 2.5), R, 1.0).unwrap();
    assert!((right.offset_at(2.05).unwrap() - 0.40).abs() < 1e-9);
}

#[test]
fn a_magnet_before_the_obstacle_is_kept_by_a_steep_way_off_and_one_after_it_is_not() {
    let grid = box_face();
    let route = straight();
    let build = || OffsetPath::build(&certain(&grid), &route, -1.0, (0.0, 3.0), R, 1.0).unwrap();
    // At s = 1.5 the 45° way off is at 0.786 − 0.55 = 0.236 m: the magnet would be left.
    // d* is nil before it, and after it d*(s) ≤ 2.75·(s − 1.5) (at the face, 0.60 ≤ 1.51):
    // kept, the way off leaving at 70° from the magnet.
    let mut kept = build();
    kept.keep_magnets(&[1.5], 2.75);
    assert_eq!(kept.offset_at(1.5), Some(0.0));
    assert!((kept.offset_at(1.6).unwrap() - 0.275).abs() < 1e-9);
    assert!((kept.offset_at(2.05).unwrap() - 0.60).abs() < 1e-9, "still clear abreast of the face");
    // At 1.9 no way off at 70° clears the face 0.15 m on (0.60 > 2.75·0.15): left as it was.
    let mut late = build();
    late.keep_magnets(&[1.9], 2.75);
    assert_eq!(late.offset_at(1.9), build().offset_at(1.9));
    // After the face (2.5): the way back is not dived for.
    let mut after = build();
    after.keep_magnets(&[2.5], 2.75);
    assert_eq!(after.offset_at(2.5), build().offset_at(2.5));
}

#[test]
fn the_way_back_is_held_from_the_first_sample_not_seen_free() {
    let grid = box_face();
    let route = straight();
    let full = OffsetPath::build(&certain(&grid), &route, -1.0, (2.0, 3.0), R, 1.0).unwrap();
    // Everything after s = 2.3 unseen: the offset there stays at the sample before it.
    let mut held = full.clone();
    held.hold_unseen_return(0.0, |s, _| s < 2.3 - 1e-9);
    let before = full.offset_at(2.25).unwrap();
    assert!(before < 0.6 && before > 0.0, "2.25 is on the way back: {before}");
    for s in [2.3, 2.5, 2.9] {
        assert!((held.offset_at(s).unwrap() - before).abs() < 1e-9, "held at {s}");
    }
    assert_eq!(held.offset_at(2.2), full.offset_at(2.2), "before it, as it was");
    // A robot abreast of the face (the path from 2.05 m, on its way back from the first
    // sample on) with the first sample unseen: held where the robot is, if further out.
    let abreast = OffsetPath::build(&certain(&grid), &route, -1.0, (2.05, 3.0), R, 1.0).unwrap();
    let mut at_robot = abreast.clone();
    at_robot.hold_unseen_return(0.9, |_, _| false);
    assert_eq!(at_robot.offset_at(2.5), Some(0.9));
    let mut nearer = abreast.clone();
    nearer.hold_unseen_return(0.3, |_, _| false);
    assert!((nearer.offset_at(2.5).unwrap() - 0.6).abs() < 1e-9, "the path's own 0.6 m");
    // All seen free: unchanged.
    let mut free = full.clone();
    free.hold_unseen_return(0.9, |_, _| true);
    assert_eq!(free.offset_at(2.5), full.offset_at(2.5));
}
