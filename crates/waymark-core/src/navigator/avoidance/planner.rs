//! Local re-planning: A* over the inflated certainty grid (Hart, Nilsson & Raphael 1968), the
//! look-ahead that VFH* adds to VFH+ (Ulrich & Borenstein, ICRA 2000) done as a grid search, as
//! Nav2's and move_base's global planners do over their costmaps.
//!
//! Inputs: the certainty grid, the certainty from which a cell is an obstacle, two inflation
//! radii (m), the robot's position and goal points (world frame, m). Output: a path of grid
//! cell centres from the robot to the goal cell it reaches most cheaply, or none.
//!
//! - The search covers a square of `PLAN_SIDE` cells centred on the robot's cell (the VFH+ grid
//!   when it is that size or smaller); outside it nothing is known.
//! - Inflation: a cell is closed when an obstacle cell's centre lies within `hard_m` of its centre
//!   (the robot's radius plus the least gap it may keep); it costs `SOFT_COST` more to enter when
//!   one lies within `soft_m` (radius plus the safety distance), so that a plan keeps to the
//!   middle of a passage when it can and squeezes only where it must. Unknown cells are free
//!   (an optimistic local planner, as Nav2's with `allow_unknown`).
//! - Cells within one cell of the robot stay open: a robot already closer to an obstacle than
//!   `hard_m` must be able to move off.
//! - Eight neighbours, step costs 10 and 14 (√2 to 1 %), per 0.1 m of a 0.1 m cell. Each goal
//!   has a cost of its own (how far it lies from where the caller would rather end); the plan
//!   ends at the goal whose path cost plus own cost is least. With several goals the search is
//!   Dijkstra's (A* with a zero heuristic), run until no cheaper total can come; with one, the
//!   octile distance is the heuristic (admissible and consistent, so the first expansion of the
//!   goal is optimal).
//! - Memory is fixed: the heap holds `HEAP_CAPACITY` entries; a search that would need more
//!   fails (no path) rather than allocate.

use crate::geometry::Point;
use crate::vfh::grid::HistogramGrid;
use heapless::binary_heap::{BinaryHeap, Min};

/// Cells along a side of the planning window.
pub const PLAN_SIDE: usize = 81;
const CELLS: usize = PLAN_SIDE * PLAN_SIDE;
const HALF: i32 = (PLAN_SIDE / 2) as i32;
/// Entries the open list can hold.
pub const HEAP_CAPACITY: usize = 8192;
/// The longest path kept, in cells (the part nearest the robot is kept).
pub const MAX_PATH: usize = 512;
/// Step costs: straight and diagonal.
const STRAIGHT: u32 = 10;
const DIAGONAL: u32 = 14;
/// Extra cost of entering a cell within the soft inflation.
const SOFT_COST: u32 = 20;
const UNSEEN: u32 = u32::MAX;
const NOT_A_GOAL: u16 = u16::MAX;
const INDEX_BITS: u32 = 13;
const NO_PARENT: u8 = 8;
const NEIGHBOURS: [(i32, i32); 8] = [(1, 0), (0, 1), (-1, 0), (0, -1), (1, 1), (-1, 1), (-1, -1), (1, -1)];

/// What closes a cell and what makes it dear (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inflation {
    /// A cell of at least this certainty is an obstacle.
    pub certainty: u8,
    /// Cells whose centre lies within this of an obstacle cell's are closed, m.
    pub hard_m: f64,
    /// …and within this, dearer, m.
    pub soft_m: f64,
}

/// A planned path: grid cell centres from the robot's cell to the goal's.
#[derive(Clone, Debug)]
pub struct Path {
    points: [Point; MAX_PATH],
    len: usize,
    /// Its length, m.
    pub length_m: f64,
}

impl Path {
    /// The path's points, from the robot.
    pub fn points(&self) -> &[Point] {
        &self.points[..self.len]
    }

    /// The point `ahead_m` along the path beyond the path point nearest `p`.
    pub fn carrot(&self, p: Point, ahead_m: f64) -> Point {
        let points = self.points();
        let Some(last) = points.last() else { return p };
        let nearest = (0..points.len())
            .min_by(|&a, &b| points[a].distance_to(p).total_cmp(&points[b].distance_to(p)))
            .unwrap_or(0);
        let mut left = ahead_m;
        for pair in points[nearest..].windows(2) {
            let step = pair[0].distance_to(pair[1]);
            if step >= left {
                let t = left / step;
                return Point::new(
                    pair[0].x_m + t * (pair[1].x_m - pair[0].x_m),
                    pair[0].y_m + t * (pair[1].y_m - pair[0].y_m),
                );
            }
            left -= step;
        }
        *last
    }

    /// The farthest of the carrots `ahead_m`, `ahead_m − step_m`, … (those at least half a step
    /// on) for which `reachable` holds (a straight way to it is clear); the carrot one step
    /// ahead when none is.
    pub fn reachable_carrot(
        &self,
        p: Point,
        ahead_m: f64,
        step_m: f64,
        reachable: impl Fn(Point) -> bool,
    ) -> Point {
        let steps = if step_m > 0.0 { libm::ceil(ahead_m / step_m) as usize } else { 0 };
        (0..steps)
            .map(|k| ahead_m - k as f64 * step_m)
            .take_while(|&a| a >= 0.5 * step_m)
            .map(|a| self.carrot(p, a))
            .find(|&carrot| reachable(carrot))
            .unwrap_or_else(|| self.carrot(p, step_m))
    }

    /// The path's last point.
    pub fn end(&self) -> Option<Point> {
        self.points().last().copied()
    }
}

/// The planner's working memory, reused by every search (about 70 kB).
pub struct Planner {
    cost: [u32; CELLS],
    parent: [u8; CELLS],
    hard: [bool; CELLS],
    soft: [bool; CELLS],
    goal: [u16; CELLS],
    heap: BinaryHeap<u32, Min, HEAP_CAPACITY>,
    path: Path,
    /// The world cell at window index (0, 0).
    corner: (i32, i32),
}

impl Default for Planner {
    fn default() -> Self {
        Self::new()
    }
}

impl Planner {
    /// An empty planner.
    pub const fn new() -> Self {
        Self {
            cost: [UNSEEN; CELLS],
            parent: [NO_PARENT; CELLS],
            hard: [false; CELLS],
            soft: [false; CELLS],
            goal: [NOT_A_GOAL; CELLS],
            heap: BinaryHeap::new(),
            path: Path { points: [Point { x_m: 0.0, y_m: 0.0 }; MAX_PATH], len: 0, length_m: 0.0 },
            corner: (0, 0),
        }
    }

    /// The last plan (empty when the last search failed).
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn local(&self, (i, j): (i32, i32)) -> Option<usize> {
        let (u, v) = (i - self.corner.0, j - self.corner.1);
        let inside = (0..PLAN_SIDE as i32).contains(&u) && (0..PLAN_SIDE as i32).contains(&v);
        inside.then(|| u as usize * PLAN_SIDE + v as usize)
    }

    fn world(&self, index: usize) -> (i32, i32) {
        (self.corner.0 + (index / PLAN_SIDE) as i32, self.corner.1 + (index % PLAN_SIDE) as i32)
    }

    /// Marks the closed and the costly cells around every obstacle cell of the window.
    fn inflate(&mut self, grid: &HistogramGrid, certainty: u8, hard_m: f64, soft_m: f64) {
        self.hard = [false; CELLS];
        self.soft = [false; CELLS];
        let cell = grid.cell_m();
        let reach = libm::ceil(soft_m / cell) as i32;
        let centre = (self.corner.0 + HALF, self.corner.1 + HALF);
        let (hard2, soft2) = (hard_m * hard_m, soft_m * soft_m);
        let (mut hard, mut soft) = (self.hard, self.soft);
        grid.for_each_in_window_at_least(centre, HALF + reach, certainty, |di, dj, _| {
            let obstacle = (centre.0 + di, centre.1 + dj);
            for u in -reach..=reach {
                for v in -reach..=reach {
                    let d2 = ((u * u + v * v) as f64) * cell * cell;
                    if d2 > soft2 {
                        continue;
                    }
                    if let Some(k) = self.local((obstacle.0 + u, obstacle.1 + v)) {
                        soft[k] = true;
                        hard[k] |= d2 <= hard2;
                    }
                }
            }
        });
        (self.hard, self.soft) = (hard, soft);
    }

    /// A search from `from` to the cheapest (path plus own cost, in step units) of `goals` that
    /// lie in the window outside the hard inflation (module docs); `None` when none does, or no
    /// way leads there.
    pub fn plan(
        &mut self,
        grid: &HistogramGrid,
        inflation: &Inflation,
        from: Point,
        goals: impl IntoIterator<Item = (Point, u16)>,
    ) -> Option<&Path> {
        self.path.len = 0;
        self.path.length_m = 0.0;
        let start_cell = grid.cell_of(from);
        self.corner = (start_cell.0 - HALF, start_cell.1 - HALF);
        self.inflate(grid, inflation.certainty, inflation.hard_m, inflation.soft_m);
        for (u, v) in [(0, 0)].into_iter().chain(NEIGHBOURS) {
            if let Some(k) = self.local((start_cell.0 + u, start_cell.1 + v)) {
                self.hard[k] = false;
            }
        }
        let start = self.local(start_cell)?;
        self.goal = [NOT_A_GOAL; CELLS];
        let (mut count, mut only) = (0, start);
        for (goal, own_cost) in goals {
            if let Some(k) = self.local(grid.cell_of(goal)).filter(|&k| !self.hard[k]) {
                if self.goal[k] == NOT_A_GOAL {
                    (count, only) = (count + 1, k);
                }
                self.goal[k] = self.goal[k].min(own_cost.min(NOT_A_GOAL - 1));
            }
        }
        let aim = (count == 1).then_some(only);
        let reached = self.search(start, aim, count > 0)?;
        self.trace(grid, start, reached);
        Some(&self.path)
    }

    /// The octile distance to the single goal, 0 with several (module docs).
    fn heuristic(&self, a: usize, aim: Option<usize>) -> u32 {
        let Some(b) = aim else { return 0 };
        let ((ai, aj), (bi, bj)) = (self.world(a), self.world(b));
        let (dx, dy) = (ai.abs_diff(bi), aj.abs_diff(bj));
        STRAIGHT * dx.max(dy) + (DIAGONAL - STRAIGHT) * dx.min(dy)
    }

    /// Runs the search; the goal cell of least total cost, if any is reached.
    fn search(&mut self, start: usize, aim: Option<usize>, any_goal: bool) -> Option<usize> {
        if !any_goal {
            return None;
        }
        self.cost = [UNSEEN; CELLS];
        self.parent = [NO_PARENT; CELLS];
        self.heap.clear();
        self.cost[start] = 0;
        // An entry is f·2¹³ + the cell's index (< 6561 < 2¹³); f < 2¹⁹ as no path is longer
        // than every cell at the dearest step.
        let entry = |f: u32, k: usize| (f << INDEX_BITS) | k as u32;
        self.heap.push(entry(self.heuristic(start, aim), start)).ok()?;
        let mut best: Option<(u32, usize)> = None;
        while let Some(top) = self.heap.pop() {
            let k = (top & ((1 << INDEX_BITS) - 1)) as usize;
            let f = top >> INDEX_BITS;
            if best.is_some_and(|(total, _)| f >= total) {
                break; // nothing cheaper can come
            }
            if self.goal[k] != NOT_A_GOAL && f <= self.cost[k].saturating_add(self.heuristic(k, aim)) {
                let total = self.cost[k] + u32::from(self.goal[k]);
                if best.is_none_or(|(b, _)| total < b) {
                    best = Some((total, k));
                }
            }
            if f > self.cost[k].saturating_add(self.heuristic(k, aim)) {
                continue; // a stale entry: this cell was reached more cheaply since
            }
            let here = self.world(k);
            for (n, &(di, dj)) in NEIGHBOURS.iter().enumerate() {
                let Some(m) = self.local((here.0 + di, here.1 + dj)) else { continue };
                if self.hard[m] {
                    continue;
                }
                let step = if n < 4 { STRAIGHT } else { DIAGONAL };
                let g = self.cost[k] + step + if self.soft[m] { SOFT_COST } else { 0 };
                if g < self.cost[m] {
                    self.cost[m] = g;
                    self.parent[m] = n as u8;
                    if self.heap.push(entry(g + self.heuristic(m, aim), m)).is_err() {
                        return best.map(|(_, k)| k); // out of memory: the best so far, or none
                    }
                }
            }
        }
        best.map(|(_, k)| k)
    }

    /// The cell `k` was reached from.
    fn parent_of(&self, k: usize, start: usize) -> usize {
        let Some(&(di, dj)) = NEIGHBOURS.get(self.parent[k] as usize) else { return start };
        let (i, j) = self.world(k);
        self.local((i - di, j - dj)).unwrap_or(start)
    }

    /// Writes the path from `start` to `target` by the parents (the part nearest the robot when
    /// longer than `MAX_PATH`).
    fn trace(&mut self, grid: &HistogramGrid, start: usize, target: usize) {
        let mut len = 1;
        let mut k = target;
        while k != start {
            k = self.parent_of(k, start);
            len += 1;
        }
        let keep = len.min(MAX_PATH);
        let mut k = target;
        for position in (0..len).rev() {
            if position < keep {
                self.path.points[position] = grid.cell_centre(self.world(k));
            }
            k = self.parent_of(k, start);
        }
        self.path.len = keep;
        self.path.length_m = self.path.points()[..keep].windows(2).map(|w| w[0].distance_to(w[1])).sum();
    }
}

#[cfg(test)]
mod tests;
