extern crate std;
use std::vec::Vec;

use super::*;

const CELL: f64 = 0.1;

fn inflation(certainty: u8) -> Inflation {
    Inflation { certainty, hard_m: 0.3, soft_m: 0.4 }
}

fn grid_at(at: Point) -> HistogramGrid {
    HistogramGrid::new(81, CELL, at)
}

/// A wall of certain cells at world column `i`, rows `j0..=j1`, leaving out `gap`.
fn wall(grid: &mut HistogramGrid, i: i32, j0: i32, j1: i32, gap: core::ops::RangeInclusive<i32>) {
    for j in j0..=j1 {
        if !gap.contains(&j) {
            grid.set((i, j), 15);
        }
    }
}

#[test]
fn on_an_empty_grid_the_plan_is_the_straight_line() {
    let from = Point::new(0.05, 0.05);
    let grid = grid_at(from);
    let mut planner = Planner::new();
    let path = planner.plan(&grid, &inflation(3), from, [(Point::new(2.05, 0.05), 0)]).expect("a path");
    // 20 straight steps of one cell: 21 centres, 2.0 m.
    assert_eq!(path.points().len(), 21);
    assert!((path.length_m - 2.0).abs() < 1e-9, "{}", path.length_m);
    assert!(path.points().iter().all(|p| (p.y_m - 0.05).abs() < 1e-9));
    // A diagonal goal: 10 diagonal steps, 10·0.1·√2 m.
    let path = planner.plan(&grid, &inflation(3), from, [(Point::new(1.05, 1.05), 0)]).expect("a path");
    assert!((path.length_m - 1.0 * 2f64.sqrt()).abs() < 1e-9, "{}", path.length_m);
}

#[test]
fn a_wall_with_one_gap_is_passed_through_the_gap_and_keeps_its_distance() {
    let from = Point::new(0.05, 0.05);
    let mut grid = grid_at(from);
    // A wall at x = 1.05 from y = −1.95 to 1.95 with a gap of rows 8..=16 (y 0.85..1.65): the gap's
    // free cells are 0.9 m wide between the wall cells' centres (rows 7 and 17).
    wall(&mut grid, 10, -20, 20, 8..=16);
    let mut planner = Planner::new();
    let hard = 0.3;
    let goal = Point::new(2.05, 0.05);
    let path = planner.plan(&grid, &inflation(3), from, [(goal, 0)]).expect("a path through the gap");
    let wall_cells: Vec<Point> =
        (-20..=20).filter(|j| !(8..=16).contains(j)).map(|j| grid.cell_centre((10, j))).collect();
    for p in path.points() {
        for w in &wall_cells {
            assert!(p.distance_to(*w) > hard, "{p:?} within {hard} m of {w:?}");
        }
    }
    // It crosses x = 1.05 inside the gap, at the middle row 12 (y 1.25): 0.4 m from rows 8 and 16's
    // neighbours, the only row outside every soft inflation (0.4 m) of rows 7 and 17.
    let crossing = path.points().iter().find(|p| (p.x_m - 1.05).abs() < 1e-9).expect("crosses");
    assert!((crossing.y_m - 1.25).abs() < 1e-9, "crossed at {crossing:?}");
    // No shorter than start → crossing → goal in straight lines.
    let bound = from.distance_to(*crossing) + crossing.distance_to(goal);
    assert!(path.length_m >= bound - 1e-9, "{} < {bound}", path.length_m);
    assert_eq!(path.end(), Some(grid.cell_centre(grid.cell_of(goal))));
}

#[test]
fn a_closed_wall_or_a_goal_inside_the_inflation_gives_no_plan() {
    let from = Point::new(0.05, 0.05);
    let mut grid = grid_at(from);
    // A closed box around the robot, 1 m out on every side.
    for k in -10..=10 {
        for cell in [(10, k), (-10, k), (k, 10), (k, -10)] {
            grid.set(cell, 15);
        }
    }
    let mut planner = Planner::new();
    assert!(planner.plan(&grid, &inflation(3), from, [(Point::new(2.05, 0.05), 0)]).is_none());
    // Below the obstacle certainty the box is no obstacle.
    assert!(planner.plan(&grid, &inflation(16), from, [(Point::new(2.05, 0.05), 0)]).is_some());
    // A goal 0.2 m from a wall cell lies in the hard inflation.
    assert!(planner.plan(&grid, &inflation(3), from, [(Point::new(0.85, 0.05), 0)]).is_none());
    // Outside the 81-cell window (4 m each way) nothing is known: no plan.
    assert!(planner.plan(&grid_at(from), &inflation(3), from, [(Point::new(4.5, 0.05), 0)]).is_none());
}

#[test]
fn among_goals_the_least_path_plus_own_cost_wins() {
    let from = Point::new(0.05, 0.05);
    let grid = grid_at(from);
    let mut planner = Planner::new();
    let near = Point::new(1.05, 0.05); // 10 steps: cost 100
    let far = Point::new(2.05, 0.05); // 20 steps: cost 200
    let path = planner.plan(&grid, &inflation(3), from, [(near, 0), (far, 0)]).expect("a path");
    assert_eq!(path.end(), Some(grid.cell_centre(grid.cell_of(near))));
    // The near goal costing 101 more than the far one's 0: 201 > 200, the far one wins…
    let path = planner.plan(&grid, &inflation(3), from, [(near, 101), (far, 0)]).expect("a path");
    assert_eq!(path.end(), Some(grid.cell_centre(grid.cell_of(far))));
    // …and costing 99 more, the near one.
    let path = planner.plan(&grid, &inflation(3), from, [(near, 99), (far, 0)]).expect("a path");
    assert_eq!(path.end(), Some(grid.cell_centre(grid.cell_of(near))));
}

/// The plan on an empty grid from (0.05, 0.05) to (2.05, 0.05): a straight row of cell centres.
fn straight_path() -> Path {
    let from = Point::new(0.05, 0.05);
    let grid = grid_at(from);
    let mut planner = Planner::new();
    planner.plan(&grid, &inflation(3), from, [(Point::new(2.05, 0.05), 0)]).expect("a path").clone()
}

#[test]
fn the_carrot_lies_ahead_on_the_path_from_the_nearest_point() {
    let path = straight_path();
    let carrot = path.carrot(Point::new(0.52, 0.3), 0.5);
    // Nearest path point (0.55, 0.05); 0.5 m on: (1.05, 0.05).
    assert!(carrot.distance_to(Point::new(1.05, 0.05)) < 1e-9, "{carrot:?}");
    assert!(path.carrot(Point::new(1.9, 0.0), 1.0).distance_to(Point::new(2.05, 0.05)) < 1e-9);
}

#[test]
fn the_reachable_carrot_is_the_farthest_one_a_straight_way_reaches() {
    let (from, path) = (Point::new(0.05, 0.05), straight_path());
    // Carrots 0.5, 0.4, 0.3, 0.2, 0.1 m on from (0.05, 0.05): x = 0.55 … 0.15. Reachable up
    // to x = 0.3: the one 0.2 m on, x = 0.25.
    let carrot = path.reachable_carrot(from, 0.5, 0.1, |c| c.x_m <= 0.3);
    assert!(carrot.distance_to(Point::new(0.25, 0.05)) < 1e-9, "{carrot:?}");
    // All reachable: the full 0.5 m.
    let carrot = path.reachable_carrot(from, 0.5, 0.1, |_| true);
    assert!(carrot.distance_to(Point::new(0.55, 0.05)) < 1e-9, "{carrot:?}");
    // None: one step on.
    let carrot = path.reachable_carrot(from, 0.5, 0.1, |_| false);
    assert!(carrot.distance_to(Point::new(0.15, 0.05)) < 1e-9, "{carrot:?}");
}
