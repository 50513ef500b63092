//! VFH+ against values computed by hand and by a brute-force reference written here.

use super::binary::BinaryHistogram;
use super::grid::{HistogramGrid, Range};
use super::masked::{masked_histogram, turning_centres};
use super::polar::{enlargement_angle, primary_histogram, sector_of, WindowCells, WindowGeometry};
use super::select::{candidates, openings, sector_distance, select, CostWeights, Steering};
use crate::angle::deg_to_rad;
use crate::geometry::{Point, Pose};
use core::f64::consts::{FRAC_PI_2, PI};

extern crate std;
use std::vec::Vec;

const R_ENLARGE: f64 = 0.4;

fn window() -> WindowGeometry {
    WindowGeometry::new(33, 0.1, 72, R_ENLARGE, 1.0)
}

#[test]
fn sectors_across_the_seam() {
    assert_eq!(sector_of(PI, 72), 36);
    assert_eq!(sector_of(-PI, 72), 36);
    assert_eq!(sector_of(deg_to_rad(-5.0), 72), 71);
    assert_eq!(sector_of(deg_to_rad(355.0), 72), 71);
    assert_eq!(sector_of(deg_to_rad(-2.4), 72), 0);
    assert_eq!(sector_of(deg_to_rad(2.6), 72), 1);
    assert_eq!(sector_distance(71, 1, 72), 2);
    assert_eq!(sector_distance(0, 36, 72), 36);
    assert_eq!(sector_distance(10, 70, 72), 12);
}

#[test]
fn enlargement_angle_by_hand() {
    assert!((enlargement_angle(0.4, 0.8) - PI / 6.0).abs() < 1e-12);
    assert_eq!(enlargement_angle(0.4, 0.3), FRAC_PI_2);
    assert_eq!(enlargement_angle(0.4, 0.4), FRAC_PI_2);
}

#[test]
fn one_cell_ahead_by_hand() {
    let mut grid = HistogramGrid::new(81, 0.1, Point::new(0.05, 0.05));
    let robot = grid.cell_of(Point::new(0.05, 0.05));
    grid.set((robot.0 + 5, robot.1), 15);
    let h = primary_histogram(&grid, robot, &window());
    // d = 0.5 m, β = 0, γ = asin(0.4/0.5) = 53.13°: sectors −10..=10 (−50°..50°).
    // a = 1 + b·d_max² with d_max = √2·16·0.1: m = 15²·(a − 0.25).
    let a = 1.0 + 2.0 * 1.6 * 1.6;
    let m = 225.0 * (a - 0.25);
    for k in 0..72 {
        let expected = if k <= 10 || k >= 62 { m } else { 0.0 };
        assert!((h.values[k] - expected).abs() < 1e-9, "sector {k}: {}", h.values[k]);
    }
}

/// Brute force Eqs. 21-25: every window cell, every sector, angles compared directly.
fn brute_primary(grid: &HistogramGrid, robot: (i32, i32)) -> Vec<f64> {
    let (h, cell, n) = (16, 0.1, 72);
    let d_max = (2.0f64).sqrt() * h as f64 * cell;
    let a = 1.0 + d_max * d_max;
    let mut out = std::vec![0.0; n];
    for di in -h..=h {
        for dj in -h..=h {
            let c = grid.get((robot.0 + di, robot.1 + dj)) as f64;
            if c == 0.0 || (di == 0 && dj == 0) {
                continue;
            }
            let (dx, dy) = (di as f64 * cell, dj as f64 * cell);
            let d = (dx * dx + dy * dy).sqrt();
            let beta = dy.atan2(dx);
            let gamma = if d <= R_ENLARGE { FRAC_PI_2 } else { (R_ENLARGE / d).asin() };
            for (k, v) in out.iter_mut().enumerate() {
                let angle = k as f64 * 5.0f64.to_radians();
                // Is kα within [β − γ, β + γ], modulo 2π?
                let off = crate::angle::wrap_angle(angle - beta).abs();
                if off <= gamma + 1e-12 {
                    *v += c * c * (a - d * d);
                }
            }
        }
    }
    out
}

#[test]
#[allow(clippy::needless_range_loop)] // two arrays compared index by index
fn primary_histogram_matches_brute_force() {
    let mut grid = HistogramGrid::new(81, 0.1, Point::new(1.03, -0.47));
    let robot = grid.cell_of(Point::new(1.03, -0.47));
    for k in 0..60i32 {
        let cell = (robot.0 + (k * 7 % 31) - 15, robot.1 + (k * 11 % 29) - 14);
        grid.set(cell, (k % 15 + 1) as u8);
    }
    let fast = primary_histogram(&grid, robot, &window());
    let slow = brute_primary(&grid, robot);
    for k in 0..72 {
        assert!(
            (fast.values[k] - slow[k]).abs() < 1e-6 * slow[k].max(1.0),
            "sector {k}: {} vs {}",
            fast.values[k],
            slow[k]
        );
    }
}

#[test]
fn turning_circles_block_each_side_per_the_corrected_equations() {
    // Heading 0, R = 1 m: right centre (0, −1), left centre (0, 1) (ERRATA Eq. 27).
    let ((xr, yr), (xl, yl)) = turning_centres(0.0, 1.0);
    assert!(xr.abs() < 1e-12 && (yr + 1.0).abs() < 1e-12 && xl.abs() < 1e-12 && (yl - 1.0).abs() < 1e-12);
    let at = Point::new(0.05, 0.05);
    let mut grid = HistogramGrid::new(81, 0.1, at);
    let robot = grid.cell_of(at);
    // (0.5, −0.5): 0.71 m from the right centre < R + r = 1.4: blocks right at β = −45°.
    grid.set((robot.0 + 5, robot.1 - 5), 15);
    // (1.5, 1.5): 1.58 m from the left centre > 1.4: does not block.
    grid.set((robot.0 + 15, robot.1 + 15), 15);
    // Heading 0, R = 1 m, r = 0.4, blocking certainty 3, every sector free in the binary histogram.
    let free = BinaryHistogram::free(72);
    let mask = |g: &HistogramGrid| {
        masked_histogram(
            &free,
            &WindowCells::read(g, robot, &window()),
            &window(),
            0.0,
            1.0,
            R_ENLARGE,
            (3, 1.0),
        )
    };
    let m = mask(&grid);
    assert!((m.right_limit_rad + PI / 4.0).abs() < 1e-12);
    assert_eq!(m.left_limit_rad, PI);
    // Sectors right of −45° are masked by the turning circle; the cell itself, certain, blocks
    // its enlarged interval −45° ± asin(0.4/0.707) = [−79.4°, −10.6°] (sectors 57-69); −10° and
    // everything to the left stay free.
    assert!(m.blocked[56] && m.blocked[63] && m.blocked[69]);
    assert!(!m.blocked[70] && !m.blocked[0] && !m.blocked[30]);
    // (0.3, 0.6): 0.5 m from the left centre: blocks left at atan2(0.6, 0.3).
    grid.set((robot.0 + 3, robot.1 + 6), 15);
    let m = mask(&grid);
    assert!((m.left_limit_rad - 0.6f64.atan2(0.3)).abs() < 1e-12);
    // Below the blocking certainty a cell blocks nothing.
    let mut faint = HistogramGrid::new(81, 0.1, at);
    faint.set((robot.0 + 5, robot.1 - 5), 2);
    let m = mask(&faint);
    assert_eq!((m.right_limit_rad, m.left_limit_rad), (-PI, PI));
}

#[test]
fn one_certain_cell_blocks_its_enlarged_interval_as_a_wall_would() {
    // A thin post: one cell 1 m ahead (β = 0), certainty 3, far below τ_low in H^p
    // (m = 9·(a − b) ≈ 9·(1 + 2.56)), and a binary histogram that is all free.
    let at = Point::new(0.05, 0.05);
    let mut grid = HistogramGrid::new(81, 0.1, at);
    let robot = grid.cell_of(at);
    grid.set((robot.0 + 10, robot.1), 3);
    let free = BinaryHistogram::free(72);
    let mask = |g: &HistogramGrid| {
        masked_histogram(
            &free,
            &WindowCells::read(g, robot, &window()),
            &window(),
            0.0,
            0.0,
            R_ENLARGE,
            (3, 1.0),
        )
    };
    // R = 0: no turning circle reaches the cell; γ = asin(0.4 / 1.0) = 23.58°: −20°..20° blocked.
    let m = mask(&grid);
    for k in [68, 69, 70, 71, 0, 1, 2, 3, 4] {
        assert!(m.blocked[k], "sector {k} must be blocked");
    }
    assert!(!m.blocked[5] && !m.blocked[67], "25° and −25° stay free");
    // Below the blocking certainty the cell is only evidence in H^p.
    grid.set((robot.0 + 10, robot.1), 2);
    let m = mask(&grid);
    assert!(m.as_slice().iter().all(|b| !b));
}

#[test]
fn only_certain_cells_within_the_blocking_reach_block_directly() {
    // A reach of 1 m (the default), in a window of 33 cells of 0.1 m.
    let at = Point::new(0.05, 0.05);
    let free = BinaryHistogram::free(72);
    let mask_with = |cell: (i32, i32)| {
        let mut grid = HistogramGrid::new(81, 0.1, at);
        let robot = grid.cell_of(at);
        grid.set((robot.0 + cell.0, robot.1 + cell.1), 3);
        let cells = WindowCells::read(&grid, robot, &window());
        masked_histogram(&free, &cells, &window(), 0.0, 0.0, R_ENLARGE, (3, 1.0))
    };
    // 10 cells along +x (1.0 m): within; γ = asin(0.4 / 1.0) = 23.6°, so ±20° are blocked.
    let m = mask_with((10, 0));
    assert!(m.blocked[0] && m.blocked[4] && m.blocked[68], "1.0 m ahead blocks");
    // 8 cells along each axis (45°, 1.13 m): beyond the reach, only evidence in H^p.
    let m = mask_with((8, 8));
    assert!(m.as_slice().iter().all(|b| !b), "1.13 m away does not block");
    // 7 and 7 (0.99 m): within again; β = 45° = sector 9 blocked.
    let m = mask_with((7, 7));
    assert!(m.blocked[9], "0.99 m at 45° blocks");
}

fn collect_openings(blocked: &[bool]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    openings(blocked, |k, w| out.push((k, w)));
    out
}

#[test]
fn narrow_and_wide_openings_and_their_candidates() {
    let mut blocked = [true; 72];
    blocked[10..=14].iter_mut().for_each(|b| *b = false);
    blocked[30..=59].iter_mut().for_each(|b| *b = false);
    assert_eq!(collect_openings(&blocked), std::vec![(10, 5), (30, 30)]);
    let mut narrow = Vec::new();
    candidates(10, 5, (72, 16, 8), 0, |c| narrow.push(c));
    assert_eq!(narrow, std::vec![12]);
    let mut wide = Vec::new();
    // VFH+'s aim, s_max/2 = 8 sectors inside each border (30 and 59).
    candidates(30, 30, (72, 16, 8), 45, |c| wide.push(c));
    assert_eq!(wide, std::vec![38, 51, 45]);
    // Waymark's aim of 5 sectors: 30 + 5 and 59 − 5; an aim beyond s_max/2 is held to it.
    let mut tight = Vec::new();
    candidates(30, 30, (72, 16, 5), 45, |c| tight.push(c));
    assert_eq!(tight, std::vec![35, 54, 45]);
    let mut held = Vec::new();
    candidates(30, 30, (72, 16, 12), 45, |c| held.push(c));
    assert_eq!(held, std::vec![38, 51, 45]);
    let mut wide_target_outside = Vec::new();
    candidates(30, 30, (72, 16, 8), 20, |c| wide_target_outside.push(c));
    assert_eq!(wide_target_outside, std::vec![38, 51]);
    // An opening across the seam (68..=71, 0..=3) is one opening; its midpoint is 71.
    let mut seam = [true; 72];
    for k in [68, 69, 70, 71, 0, 1, 2, 3] {
        seam[k] = false;
    }
    assert_eq!(collect_openings(&seam), std::vec![(68, 8)]);
    let mut mid = Vec::new();
    candidates(68, 8, (72, 16, 8), 0, |c| mid.push(c));
    assert_eq!(mid, std::vec![71]);
}

#[test]
fn cost_wraps_around_and_no_free_direction_is_explicit() {
    let w = CostWeights { target: 5.0, current: 2.0, previous: 2.0 };
    let mut blocked = [true; 72];
    for k in [70, 71, 0, 1] {
        blocked[k] = false;
    }
    blocked[30] = false;
    // Target and heading at sector 2: the seam opening's midpoint 71 is 3 sectors away across
    // the seam; sector 30 is 28 away.
    assert_eq!(select(&blocked, (16, 8), 2, 2, None, &w), Steering::Direction { sector: 71 });
    assert_eq!(select(&[true; 72], (16, 8), 0, 0, None, &w), Steering::NoFreeDirection);
    assert_eq!(select(&[false; 72], (16, 8), 40, 0, None, &w), Steering::Direction { sector: 40 });
}

#[test]
fn himm_updates_and_scrolling_keep_what_the_grid_holds() {
    let mut grid = HistogramGrid::new(81, 0.1, Point::new(0.05, 0.05));
    let sensor = Pose::new(0.05, 0.05, 0.0);
    grid.update(sensor, Range::Echo(1.0), 0.3, 4.0);
    let hit = grid.cell_of(Point::new(1.05, 0.05));
    assert_eq!(grid.get(hit), 3);
    grid.update(sensor, Range::Echo(1.0), 0.3, 4.0);
    assert_eq!(grid.get(hit), 6);
    // A no-echo reading along the same axis clears the cell by one.
    grid.update(sensor, Range::NoEcho, 0.3, 4.0);
    assert_eq!(grid.get(hit), 5);
    // −Inf: +3 at the minimum range on the axis.
    grid.update(sensor, Range::TooClose, 0.3, 4.0);
    assert_eq!(grid.get(grid.cell_of(Point::new(0.35, 0.05))), 3);
    // Moving 2 m keeps the cell (still within 4 m), moving 10 m loses it.
    grid.recentre(Point::new(2.05, 0.05));
    assert_eq!(grid.get(hit), 5);
    grid.recentre(Point::new(0.05, 0.05));
    assert_eq!(grid.get(hit), 5);
    grid.recentre(Point::new(5.55, 0.05));
    assert_eq!(grid.get(hit), 0, "1.05 m is 4.5 m behind: out of the grid");
    grid.recentre(Point::new(0.05, 0.05));
    assert_eq!(grid.get(hit), 0, "what left the grid does not come back");
    assert_eq!(Range::from_reading(f64::NAN), None);
}

#[test]
fn occupied_cells_are_found_in_world_coordinates_after_scrolling() {
    let mut grid = HistogramGrid::new(21, 0.1, Point::new(0.05, 0.05));
    grid.recentre(Point::new(-0.73, 0.42));
    let c = grid.centre();
    let cells = [(c.0 - 10, c.1 + 3), (c.0 + 10, c.1 - 10), (c.0, c.1)];
    for (k, cell) in cells.iter().enumerate() {
        grid.set(*cell, 4 + k as u8);
    }
    grid.set((c.0 + 1, c.1), 2);
    let mut found = Vec::new();
    grid.for_each_at_least(3, |cell, v| found.push((cell, v)));
    found.sort();
    let mut expected: Vec<((i32, i32), u8)> =
        cells.iter().enumerate().map(|(k, c)| (*c, 4 + k as u8)).collect();
    expected.sort();
    assert_eq!(found, expected);
}

#[test]
fn rays_clear_exactly_the_cells_they_cross() {
    // Brute force: sample the ray finely and collect the cells it passes through.
    for (k, heading) in [0.3f64, 1.2, 2.9, -0.7, -2.2, 0.0, FRAC_PI_2].into_iter().enumerate() {
        let origin = Point::new(0.013 + 0.01 * k as f64, -0.027);
        let mut grid = HistogramGrid::new(81, 0.1, origin);
        let sensor = Pose::new(origin.x_m, origin.y_m, heading);
        let mut expected = Vec::new();
        for n in 0..=25_000 {
            let t = n as f64 * 1e-4;
            let p = sensor.transform_point(t.min(2.4999), 0.0);
            let c = grid.cell_of(p);
            if !expected.contains(&c) {
                expected.push(c);
            }
        }
        for c in &expected {
            grid.set(*c, 5);
        }
        grid.update(sensor, Range::NoEcho, 0.3, 2.5);
        let mut lowered = Vec::new();
        grid.for_each_at_least(1, |cell, v| {
            if v == 4 {
                lowered.push(cell)
            }
        });
        let mut untouched = 0;
        grid.for_each_at_least(5, |_, _| untouched += 1);
        assert_eq!(untouched, 0, "heading {heading}: a crossed cell was not cleared");
        assert_eq!(lowered.len(), expected.len(), "heading {heading}");
    }
}

#[test]
fn an_echo_placed_off_the_axis_goes_where_its_bearing_points_and_its_ray_is_cleared() {
    let mut grid = HistogramGrid::new(41, 0.1, Point::new(0.05, 0.05));
    for _ in 0..2 {
        grid.update(Pose::new(0.05, 0.05, 0.0), Range::Echo(1.0), 0.3, 4.0);
    }
    // Two axis echoes at 1.0 m: +3 twice on the cell ahead, (10, 0).
    assert_eq!(grid.get((10, 0)), 6);
    // Echoes from the same sensor placed 10° to the left (the overlap rule's answer): the cell
    // at 1.0 m along 10°, (0.05 + cos 10°, 0.05 + sin 10°) = (1.035, 0.224), is (10, 2); the ray
    // along 10° clears the axis cell no more, and the cone's edge rays (±12.5° of the axis)
    // stop two cells short of the range.
    let sensor = Pose::new(0.05, 0.05, 0.0);
    grid.update_cone(sensor, Range::Echo(1.0), (0.3, 4.0), deg_to_rad(12.5), deg_to_rad(10.0));
    assert_eq!(grid.get((10, 2)), 3);
    assert_eq!(grid.get((10, 0)), 6);
    // A cell on the 10° ray before the echo, at 0.5 m: (0.54, 0.14) is (5, 1). An echo there
    // makes it 3; the next reading, its echo at 1.0 m along 10°, takes 1 off along that ray and
    // 1 along the cone's left edge (12.5°, through (0.54, 0.16), the same cell): 1.
    grid.update(Pose::new(0.05, 0.05, deg_to_rad(10.0)), Range::Echo(0.5), 0.3, 4.0);
    assert_eq!(grid.get((5, 1)), 3);
    grid.update_cone(sensor, Range::Echo(1.0), (0.3, 4.0), deg_to_rad(12.5), deg_to_rad(10.0));
    assert_eq!(grid.get((5, 1)), 1);
}

/// Every non-empty cell within `half` of `centre`, by reading each one with `get`: the
/// reference the bit-set scans must agree with, in their order (world row, then world column,
/// ascending).
fn window_by_get(grid: &HistogramGrid, centre: (i32, i32), half: i32, at_least: u8) -> Vec<(i32, i32, u8)> {
    let mut out = Vec::new();
    for i in centre.0 - half..=centre.0 + half {
        for j in centre.1 - half..=centre.1 + half {
            let c = grid.get((i, j));
            if c >= at_least.max(1) {
                out.push((i - centre.0, j - centre.1, c));
            }
        }
    }
    out
}

proptest::proptest! {
    #[test]
    fn the_window_scans_find_exactly_the_cells_get_reads_after_any_updates_and_moves(
        moves in proptest::collection::vec(
            (-4.0f64..4.0, -4.0f64..4.0, -3.2f64..3.2, 0.0f64..4.5, 0u8..5), 1..40),
        centre in (-45i32..45, -45i32..45),
        half in 0i32..45,
    ) {
        let mut grid = HistogramGrid::new(81, 0.1, Point::new(0.0, 0.0));
        grid.track_certain(3);
        let mut robot = Point::new(0.0, 0.0);
        for (dx, dy, heading, range, kind) in moves {
            // Walk the robot (the grid scrolls), then read: an echo, no echo, a cell set, or one
            // cell set again and again (certainty rising and falling across the tracked
            // threshold without passing through 0).
            robot = Point::new(robot.x_m + 0.1 * dx, robot.y_m + 0.1 * dy);
            grid.recentre(robot);
            let sensor = Pose::new(robot.x_m, robot.y_m, heading);
            match kind {
                0 => grid.update_cone(sensor, Range::Echo(range.max(0.2)), (0.2, 4.0), 0.26, 0.1),
                1 => grid.update_cone(sensor, Range::NoEcho, (0.2, 4.0), 0.26, 0.0),
                2 => grid.update(sensor, Range::Echo(range.max(0.2)), 0.2, 4.0),
                3 => grid.set(grid.cell_of(sensor.transform_point(range, 0.0)), (range * 3.0) as u8),
                _ => grid.set((2, 3), 1 + (range * 1.5) as u8),
            }
        }
        let at = (grid.centre().0 + centre.0, grid.centre().1 + centre.1);
        for at_least in [0u8, 3, 5] {
            let mut scanned = Vec::new();
            if at_least == 0 {
                grid.for_each_in_window(at, half, |di, dj, c| scanned.push((di, dj, c)));
            } else {
                grid.for_each_in_window_at_least(at, half, at_least, |di, dj, c| scanned.push((di, dj, c)));
            }
            proptest::prop_assert_eq!(&scanned, &window_by_get(&grid, at, half, at_least));
        }
        let mut all = Vec::new();
        grid.for_each_at_least(2, |cell, c| all.push((cell, c)));
        let whole = window_by_get(&grid, grid.centre(), 40, 2);
        proptest::prop_assert_eq!(all.len(), whole.len());
    }
}

/// The occupied cells a segment crosses, from geometry: every non-empty cell whose square the
/// segment from `from` along its heading, `length_m` long, meets (the slab test of Kay & Kajiya).
fn occupied_cells_met_by(grid: &HistogramGrid, from: Pose, length_m: f64) -> Vec<(i32, i32)> {
    let (d_x, d_y) = (from.heading_rad.cos(), from.heading_rad.sin());
    let c = grid.cell_m();
    let mut met = Vec::new();
    grid.for_each_at_least(1, |(i, j), _| {
        let (mut t0, mut t1) = (0.0f64, length_m);
        for (o, d, lo) in [(from.x_m, d_x, i as f64 * c), (from.y_m, d_y, j as f64 * c)] {
            if d == 0.0 {
                if o < lo || o > lo + c {
                    t0 = f64::INFINITY;
                }
            } else {
                let (a, b) = ((lo - o) / d, (lo + c - o) / d);
                t0 = t0.max(a.min(b));
                t1 = t1.min(a.max(b));
            }
        }
        if t0 <= t1 {
            met.push((i, j));
        }
    });
    met.sort();
    met
}

proptest::proptest! {
    #[test]
    fn a_ray_visits_exactly_the_non_empty_cells_its_segment_meets(
        cells in proptest::collection::vec((-40i32..=40, -40i32..=40, 1u8..16), 0..400),
        robot in (-3.0f64..3.0, -3.0f64..3.0),
        from in (-4.5f64..4.5, -4.5f64..4.5, -3.2f64..3.2),
        length_m in 0.0f64..13.0,
    ) {
        // A grid centred off the origin (its storage wraps), filled at random; rays from inside
        // and outside it, long enough to leave it.
        let mut grid = HistogramGrid::new(81, 0.1, Point::new(robot.0, robot.1));
        let centre = grid.centre();
        for (i, j, c) in cells {
            grid.set((centre.0 + i, centre.1 + j), c);
        }
        let ray = Pose::new(from.0, from.1, from.2);
        let mut visited: Vec<(i32, i32)> = grid.occupied_on_ray(ray, length_m).into_iter().collect();
        let count = visited.len();
        visited.sort();
        visited.dedup();
        proptest::prop_assert_eq!(visited.len(), count, "a cell visited twice");
        proptest::prop_assert_eq!(visited, occupied_cells_met_by(&grid, ray, length_m));
    }
}

#[test]
fn a_ray_along_a_row_visits_the_cells_it_crosses_and_none_past_its_end() {
    // From (0.05, 0.05) along +x, 0.33 m: it crosses cells (0,0) to (3,0) and ends inside (3,0).
    let mut grid = HistogramGrid::new(21, 0.1, Point::new(0.0, 0.0));
    for i in -2..=6 {
        for j in -1..=1 {
            grid.set((i, j), 1);
        }
    }
    let cells: Vec<_> = grid.occupied_on_ray(Pose::new(0.05, 0.05, 0.0), 0.33).into_iter().collect();
    assert_eq!(cells, [(0, 0), (1, 0), (2, 0), (3, 0)]);
    // At 45° from the same point, 0.2 m (0.141 m along each axis, to (0.191, 0.191)): it passes
    // exactly through the corner (0.1, 0.1) of four cells, which meets (0,0), (1,0), (0,1), (1,1).
    let mut diagonal: Vec<_> =
        grid.occupied_on_ray(Pose::new(0.05, 0.05, core::f64::consts::FRAC_PI_4), 0.2).into_iter().collect();
    diagonal.sort();
    assert!(diagonal.contains(&(0, 0)) && diagonal.contains(&(1, 1)), "{diagonal:?}");
    assert!(diagonal.iter().all(|&(i, j)| (0..=1).contains(&i) && (0..=1).contains(&j)));
}

#[test]
fn a_cell_wholly_inside_the_cone_and_nearer_than_the_echo_is_emptied_at_once() {
    // A sensor at (0.05, 0.05) looking along +x, a 25° cone (±12.5°), an echo at 2.0 m.
    let sensor = Pose::new(0.05, 0.05, 0.0);
    let fresh = || {
        let mut grid = HistogramGrid::new(81, 0.1, Point::new(0.05, 0.05));
        for cell in [(7, 0), (10, 2), (18, 0), (19, 0), (24, 0), (26, 0)] {
            grid.set(cell, 15);
        }
        grid
    };
    let mut grid = fresh();
    grid.update_cone(sensor, Range::Echo(2.0), (0.3, 4.0), deg_to_rad(12.5), 0.0);
    // (7, 0): corners 0.65-0.75 m ahead, ±0.05 m aside: at most atan(0.05/0.65) = 4.4° off the
    // axis and 0.752 m away, inside the cone and nearer than 2.0 − 0.1 m: empty.
    assert_eq!(grid.get((7, 0)), 0);
    // (18, 0): its far corners at hypot(1.85, 0.05) = 1.851 m < 1.9 m: empty.
    assert_eq!(grid.get((18, 0)), 0);
    // (19, 0): its far corners at 1.95 m, within a cell of the echo: HIMM's −1 of the axis only.
    assert_eq!(grid.get((19, 0)), 14);
    // (10, 2): its far-left corner (1.05, 0.25) from the sensor is atan(0.25/0.95) = 14.7° off
    // the axis, partly outside the cone (a post there need not have echoed): kept, and the
    // edge ray leaves a cell this certain alone.
    assert_eq!(grid.get((10, 2)), 15);
    // The echo's cell, (20, 0).
    assert_eq!(grid.get((20, 0)), 3);
    // No echo within 4 m: emptied out to 2.5 m (24, 0: 2.35-2.45 m), not beyond (26, 0: 2.55 m,
    // the axis's −1).
    let mut grid = fresh();
    grid.update_cone(sensor, Range::NoEcho, (0.3, 4.0), deg_to_rad(12.5), 0.0);
    assert_eq!((grid.get((24, 0)), grid.get((26, 0))), (0, 14));
    // Without a cone (HIMM alone), nothing but the axis changes.
    let mut grid = fresh();
    grid.update(sensor, Range::Echo(2.0), 0.3, 4.0);
    assert_eq!((grid.get((7, 0)), grid.get((18, 0)), grid.get((10, 2))), (14, 14, 15));
}

proptest::proptest! {
    #[test]
    fn the_box_round_a_cone_holds_every_point_of_the_cone(
        x in -3.0f64..3.0, y in -3.0f64..3.0, heading in -7.0f64..7.0,
        reach in 0.05f64..2.5, half in 0.01f64..1.5,
    ) {
        let grid = HistogramGrid::new(81, 0.1, Point::new(0.0, 0.0));
        let sensor = Pose::new(x, y, heading);
        let (rows, columns) =
            grid.sector_cells(sensor, libm::sincos(heading), reach, libm::sincos(half));
        // Points of the sector on a polar lattice, its arc and its edges included.
        for a in 0..=20 {
            let bearing = -half + 2.0 * half * a as f64 / 20.0;
            for k in 0..=10 {
                let r = reach * k as f64 / 10.0;
                let p = sensor.transform_point(r * bearing.cos(), r * bearing.sin());
                let (i, j) = grid.cell_of(p);
                proptest::prop_assert!(rows.0 <= i && i <= rows.1, "row {i} outside {rows:?}");
                proptest::prop_assert!(columns.0 <= j && j <= columns.1, "column {j} outside {columns:?}");
            }
        }
    }
}
