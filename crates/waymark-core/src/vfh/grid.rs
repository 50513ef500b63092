//! VFH+ stage 1: the histogram grid (Borenstein & Koren's HIMM; ERRATA "Grid").
//!
//! Inputs: range readings with the sensor's world pose (m, rad). Output: a square grid of
//! `cells` × `cells` certainty values 0..=15 at `cell_m`, kept centred on the robot.
//!
//! Update per reading (HIMM): along the acoustic axis (every cell it crosses: the cells
//! Amanatides & Woo's traversal visits, found a column strip at a time, of which only the
//! non-empty ones are read), −1 on every cell before the echo and +3
//! on the cell at the measured range, clamped to 0..=15. +Inf (no echo) clears along the axis
//! to `max_range_m`; −Inf (closer than `min_range_m`) adds +3 at `min_range_m` on the axis (the
//! nearest place the sensor can vouch for). NaN never reaches the grid.
//!
//! The cone's free space (Waymark's addition, `docs/avoidance.md`): a sonar reports the
//! nearest echo anywhere in its cone, so nothing lies nearer than the range anywhere in it
//! (Moravec & Elfes 1985's empty region). With the beam's half-width given, −1 also goes along
//! `CONE_RAYS` − 1 more rays spread over the cone (its edges), each to `CONE_SHORT_CELLS` short
//! of the range and at most `CONE_CLEARS_TO_M`: an echo
//! from the cone's edge, which HIMM puts on the axis, is cleared by the next reading whose cone
//! holds it nearer than that reading's range; a cell echoed twice (`CONE_KEEPS_CERTAINTY`) is
//! left to the axes, as a small obstacle just outside a cone shares cells with its edge rays.
//! The cone's interior, where that holds for certain: every cell lying wholly within the cone
//! (all four corners within ±half-beam of the axis) and wholly nearer than the echo by
//! `INTERIOR_SHORT_CELLS` (every corner; out to `INTERIOR_TO_M`, or that far with no echo) is
//! set to 0, whatever its certainty: had any surface been in it, the nearest echo would have
//! come from it. This is what removes the phantoms HIMM's axis placement leaves, however many
//! readings built them; a cell that the cone's edge passes through keeps the edge rays' rule.
//! The cone is `beam_width_deg` as configured: on a real sonar, the width within which it
//! reliably echoes a thin post.
//! With the cone, −Inf changes nothing: its obstacle
//! is somewhere in the cone within the minimum range, and putting it on the axis would only
//! make a phantom (the protective stop handles −Inf, `navigator::avoidance::protective`).
//!
//! Scrolling: world cell (i, j) = (⌊x/cell⌋, ⌊y/cell⌋) is stored at (i mod n, j mod n); when
//! the robot's cell moves, only the rows and columns that enter the grid are cleared, so what the
//! grid holds survives the move.
//!
//! Scans: beside the cells the grid keeps one bit a cell for those that hold anything and for
//! those at the tracked certainty (`vfh/occupancy.rs`), kept true by the one store
//! function every write goes through; the window scans visit only the set bits, in world row
//! and column order (the order of a scan of every cell).

mod cone;

use super::occupancy::{Columns, RowBits};
use crate::geometry::{Point, Pose};
pub use cone::{CONE_RAYS, INTERIOR_TO_M};

/// ⌊x⌋ as an integer, without a call into `libm` (this runs for every cell a ray crosses).
fn floor_to_i32(x: f64) -> i32 {
    let truncated = x as i32;
    if (truncated as f64) > x {
        // Saturating: far beyond i32 (a position of ±2·10⁹ cells) stays at the end of the range.
        truncated.saturating_sub(1)
    } else {
        truncated
    }
}

/// The largest world cell index either way: 2²⁹ cells (54,000 km at 0.1 m), far beyond any
/// route, and small enough that index arithmetic stays inside i32.
pub const MAX_CELL_INDEX: i32 = 1 << 29;

/// The largest grid side, in cells.
pub const MAX_GRID_CELLS: usize = 129;

/// A range reading as REP-117 defines it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Range {
    /// An echo at this range, m.
    Echo(f64),
    /// +Inf: nothing within the maximum range.
    NoEcho,
    /// −Inf: something closer than the minimum range.
    TooClose,
}

impl Range {
    /// Classifies a reading; `None` for NaN.
    pub fn from_reading(range_m: f64) -> Option<Self> {
        match range_m {
            r if r.is_nan() => None,
            r if r == f64::INFINITY => Some(Range::NoEcho),
            r if r == f64::NEG_INFINITY => Some(Range::TooClose),
            r => Some(Range::Echo(r)),
        }
    }
}

/// The certainty grid.
#[derive(Clone, Debug, PartialEq)]
pub struct HistogramGrid {
    cells: [u8; MAX_GRID_CELLS * MAX_GRID_CELLS],
    n: i32,
    cell_m: f64,
    /// World cell of the grid's centre.
    centre: (i32, i32),
    /// The cells of certainty > 0, and of certainty ≥ `certain_from`, one bit each (storage
    /// rows and columns), kept by [`Self::store`]: the window scans read only these.
    occupied: RowBits,
    certain: RowBits,
    certain_from: u8,
}

impl HistogramGrid {
    /// An empty grid of `cells` (odd, ≤ [`MAX_GRID_CELLS`]) centred on `at`.
    pub fn new(cells: usize, cell_m: f64, at: Point) -> Self {
        let n = cells.clamp(1, MAX_GRID_CELLS) as i32;
        let mut grid = Self {
            cells: [0; MAX_GRID_CELLS * MAX_GRID_CELLS],
            n,
            cell_m,
            centre: (0, 0),
            occupied: RowBits::new(),
            certain: RowBits::new(),
            certain_from: u8::MAX,
        };
        grid.centre = grid.cell_of(at);
        grid
    }

    /// Keeps the set of cells of certainty ≥ `from` (≥ 1) apart, so that the scans for them
    /// ([`Self::for_each_in_window_at_least`] with this threshold) skip every other cell.
    pub fn track_certain(&mut self, from: u8) {
        self.certain_from = from.max(1);
        self.certain.clear();
        for k in 0..(self.n * self.n) as usize {
            if self.cells[k] >= self.certain_from {
                let n = self.n as usize;
                self.certain.put(k / n, k % n, true);
            }
        }
    }

    /// Writes certainty `value` at storage index `k`, keeping the bit sets true.
    fn store(&mut self, k: usize, value: u8) {
        let old = self.cells[k];
        if old == value {
            return;
        }
        self.cells[k] = value;
        let (was_certain, is_certain) = (old >= self.certain_from, value >= self.certain_from);
        if (old > 0) != (value > 0) || was_certain != is_certain {
            let n = self.n as usize;
            let (row, column) = (k / n, k % n);
            self.occupied.put(row, column, value > 0);
            self.certain.put(row, column, is_certain);
        }
    }

    /// A cell's side, m.
    pub fn cell_m(&self) -> f64 {
        self.cell_m
    }

    /// Cells along a side.
    pub fn side(&self) -> usize {
        self.n as usize
    }

    /// The world cell index of the grid's centre.
    pub fn centre(&self) -> (i32, i32) {
        self.centre
    }

    /// The world cell holding `p`, its indices clamped to ±[`MAX_CELL_INDEX`] (so that the
    /// grid's sums and differences of indices never overflow, whatever the estimate).
    pub fn cell_of(&self, p: Point) -> (i32, i32) {
        let clamp = |k: i32| k.clamp(-MAX_CELL_INDEX, MAX_CELL_INDEX);
        (clamp(floor_to_i32(p.x_m / self.cell_m)), clamp(floor_to_i32(p.y_m / self.cell_m)))
    }

    /// The centre of world cell (i, j).
    pub fn cell_centre(&self, (i, j): (i32, i32)) -> Point {
        Point::new((i as f64 + 0.5) * self.cell_m, (j as f64 + 0.5) * self.cell_m)
    }

    fn contains(&self, (i, j): (i32, i32)) -> bool {
        let h = self.n / 2;
        (i - self.centre.0).abs() <= h && (j - self.centre.1).abs() <= h
    }

    fn index(&self, (i, j): (i32, i32)) -> usize {
        (i.rem_euclid(self.n) * self.n + j.rem_euclid(self.n)) as usize
    }

    /// Certainty of world cell (i, j); 0 outside the grid.
    pub fn get(&self, cell: (i32, i32)) -> u8 {
        if self.contains(cell) {
            self.cells[self.index(cell)]
        } else {
            0
        }
    }

    /// Calls `f(di, dj, certainty)` for every non-empty cell within `half` cells of `centre`
    /// (a square window), in world row then world column order (the set bits of the occupied
    /// cells: empty ones cost nothing).
    pub fn for_each_in_window(&self, centre: (i32, i32), half: i32, f: impl FnMut(i32, i32, u8)) {
        self.scan_window(&self.occupied, centre, half, f);
    }

    /// [`Self::for_each_in_window`] for the cells of certainty ≥ `threshold` only; fast when
    /// `threshold` is the one [`Self::track_certain`] was given.
    pub fn for_each_in_window_at_least(
        &self,
        centre: (i32, i32),
        half: i32,
        threshold: u8,
        mut f: impl FnMut(i32, i32, u8),
    ) {
        let bits = if threshold == self.certain_from { &self.certain } else { &self.occupied };
        self.scan_window(bits, centre, half, |di, dj, c| {
            if c >= threshold {
                f(di, dj, c)
            }
        });
    }

    fn scan_window(&self, bits: &RowBits, centre: (i32, i32), half: i32, mut f: impl FnMut(i32, i32, u8)) {
        let rows = (centre.0.saturating_sub(half), centre.0.saturating_add(half));
        let columns = (centre.1.saturating_sub(half), centre.1.saturating_add(half));
        self.scan_rectangle(bits, rows, columns, |i, j, c| f(i - centre.0, j - centre.1, c));
    }

    /// Calls `f(i, j, certainty)` for every cell of `bits` in world rows `rows` and columns
    /// `columns` (inclusive ranges) that lies in the grid, in world row then column order.
    fn scan_rectangle(
        &self,
        bits: &RowBits,
        rows: (i32, i32),
        columns: (i32, i32),
        mut f: impl FnMut(i32, i32, u8),
    ) {
        let n = self.n;
        let h = n / 2;
        // The part of the rectangle inside the grid, in world cells.
        let (i0, i1) = (rows.0.max(self.centre.0 - h), rows.1.min(self.centre.0 + h));
        let (j0, j1) = (columns.0.max(self.centre.1 - h), columns.1.min(self.centre.1 + h));
        if i0 > i1 || j0 > j1 {
            return;
        }
        // Rows i0..=i1 and columns j0..=j1 are contiguous in storage but for one wrap each.
        let split = |low: i32, high: i32| {
            let first = low.rem_euclid(n);
            let head = (high - low + 1).min(n - first);
            [(first, head, low), (0, high - low + 1 - head, low + head)]
        };
        let columns = split(j0, j1).map(|(start, len, j_start)| {
            (Columns::new(start as usize, (start + len) as usize), start, j_start)
        });
        for (row_start, rows, i_start) in split(i0, i1) {
            bits.for_each_row(row_start as usize, (row_start + rows) as usize, |row| {
                let i = i_start + (row as i32 - row_start);
                let base = row * n as usize;
                for (mask, start, j_start) in &columns {
                    bits.for_each_in(row, mask, |column| {
                        let j = j_start + (column as i32 - start);
                        f(i, j, self.cells[base + column]);
                    });
                }
            });
        }
    }

    /// Calls `f(cell, certainty)` for every cell whose certainty is at least `threshold` (≥ 1),
    /// in storage order. Scans eight cells at a time, skipping empty ones.
    pub fn for_each_at_least(&self, threshold: u8, mut f: impl FnMut((i32, i32), u8)) {
        let n = self.n;
        let low = (self.centre.0 - n / 2, self.centre.1 - n / 2);
        for si in 0..n {
            self.occupied.for_each(si as usize, 0, n as usize, |sj| {
                let c = self.cells[(si * n) as usize + sj];
                if c >= threshold.max(1) {
                    let i = low.0 + (si - low.0).rem_euclid(n);
                    let j = low.1 + (sj as i32 - low.1).rem_euclid(n);
                    f((i, j), c);
                }
            });
        }
    }

    /// Sets the certainty of world cell (i, j) (clamped to 15), e.g. to load a recorded grid.
    pub fn set(&mut self, cell: (i32, i32), certainty: u8) {
        if self.contains(cell) {
            let k = self.index(cell);
            self.store(k, certainty.min(15));
        }
    }

    fn add(&mut self, cell: (i32, i32), delta: i8) {
        if self.contains(cell) {
            let k = self.index(cell);
            self.store(k, (self.cells[k] as i16 + delta as i16).clamp(0, 15) as u8);
        }
    }

    /// Re-centres the grid on `at`, clearing only the cells that enter it.
    pub fn recentre(&mut self, at: Point) {
        let new = self.cell_of(at);
        let (di, dj) = (new.0 - self.centre.0, new.1 - self.centre.1);
        if di == 0 && dj == 0 {
            return;
        }
        let h = self.n / 2;
        if di.abs() >= self.n || dj.abs() >= self.n {
            self.cells = [0; MAX_GRID_CELLS * MAX_GRID_CELLS];
            self.occupied.clear();
            self.certain.clear();
            self.centre = new;
            return;
        }
        self.centre = new;
        // Columns (i) that entered: those beyond the old edge in the direction of motion.
        let entering_i =
            if di > 0 { (new.0 + h - di + 1)..=(new.0 + h) } else { (new.0 - h)..=(new.0 - h - di - 1) };
        for i in entering_i {
            for j in (new.1 - h)..=(new.1 + h) {
                let k = self.index((i, j));
                self.cells[k] = 0;
            }
            let row = i.rem_euclid(self.n) as usize;
            self.occupied.clear_row(row);
            self.certain.clear_row(row);
        }
        let entering_j =
            if dj > 0 { (new.1 + h - dj + 1)..=(new.1 + h) } else { (new.1 - h)..=(new.1 - h - dj - 1) };
        for j in entering_j {
            for i in (new.0 - h)..=(new.0 + h) {
                let k = self.index((i, j));
                self.cells[k] = 0;
            }
            let column = j.rem_euclid(self.n) as usize;
            self.occupied.clear_column(column);
            self.certain.clear_column(column);
        }
    }

    /// Calls `f(grid, cell, storage index)` for every non-empty cell of the grid that the segment
    /// from `from` along its heading, `length_m` long, crosses: the cells Amanatides & Woo's
    /// traversal would visit, found a column strip at a time. The segment is clipped to the
    /// grid's square first (nothing outside it is stored); in each strip of one cell index i it
    /// crosses the cells j from where it enters the strip to where it leaves, and the strip's
    /// non-empty cells among those are read off the occupied bits. Empty cells, most of what a
    /// ray crosses, cost nothing. No input loops: there are at most `n` strips.
    fn for_each_occupied_on_ray(
        &mut self,
        from: Pose,
        length_m: f64,
        f: &mut impl FnMut(&mut Self, (i32, i32), usize),
    ) {
        let finite = from.x_m.is_finite() && from.y_m.is_finite() && from.heading_rad.is_finite();
        if !finite || length_m.is_nan() || length_m <= 0.0 {
            return;
        }
        let (sin, cos) = libm::sincos(from.heading_rad);
        let (cell, h) = (self.cell_m, self.n / 2);
        let per_cell = 1.0 / cell;
        let low = |c: i32| (c - h) as f64 * cell;
        let high = |c: i32| (c + h + 1) as f64 * cell;
        // Liang & Barsky: the part of the segment inside the grid's square.
        let (mut t0, mut t1) = (0.0f64, length_m);
        for (origin, d, lo, hi) in [
            (from.x_m, cos, low(self.centre.0), high(self.centre.0)),
            (from.y_m, sin, low(self.centre.1), high(self.centre.1)),
        ] {
            if d == 0.0 {
                if origin < lo || origin >= hi {
                    return;
                }
                continue;
            }
            let (a, b) = ((lo - origin) / d, (hi - origin) / d);
            t0 = t0.max(a.min(b));
            t1 = t1.min(a.max(b));
        }
        if t0 >= t1 {
            return;
        }
        let (x0, x1) = (from.x_m + cos * t0, from.x_m + cos * t1);
        let slope = if cos == 0.0 { 0.0 } else { sin / cos };
        let y_at = |x: f64| from.y_m + (x - from.x_m) * slope;
        let (j_low, j_high) = (self.centre.1 - h, self.centre.1 + h);
        let (i_first, i_last) = (floor_to_i32(x0.min(x1) / cell), floor_to_i32(x0.max(x1) / cell));
        let (i_first, i_last) = (i_first.max(self.centre.0 - h), i_last.min(self.centre.0 + h));
        let (y0, y1) = (from.y_m + sin * t0, from.y_m + sin * t1);
        let n = self.n as usize;
        let mut row = i_first.rem_euclid(self.n) as usize;
        let low_column = j_low.rem_euclid(self.n) as usize;
        for i in i_first..=i_last {
            let this_row = row;
            row = if row + 1 == n { 0 } else { row + 1 };
            if !self.occupied.row_any(this_row) {
                continue;
            }
            // The segment's ends within this strip, and the cells j between them.
            let (ya, yb) = if cos == 0.0 {
                (y0, y1)
            } else {
                let strip = (i as f64 * cell, (i + 1) as f64 * cell);
                let (xa, xb) = (x0.min(x1).max(strip.0), x0.max(x1).min(strip.1));
                (y_at(xa), y_at(xb))
            };
            let j_from = floor_to_i32(ya.min(yb) * per_cell).max(j_low);
            let j_to = floor_to_i32(ya.max(yb) * per_cell).min(j_high);
            // The storage column of j_from, from that of j_low (0 ≤ j_from − j_low < n).
            let offset = low_column + (j_from - j_low) as usize;
            let mut column = if offset >= n { offset - n } else { offset };
            for j in j_from..=j_to {
                if self.occupied.get(this_row, column) {
                    f(self, (i, j), this_row * n + column);
                }
                column = if column + 1 == n { 0 } else { column + 1 };
            }
        }
    }

    /// The occupied cells the strip traversal visits (tests).
    #[cfg(test)]
    pub(crate) fn occupied_on_ray(&mut self, from: Pose, length_m: f64) -> heapless::Vec<(i32, i32), 1024> {
        let mut out = heapless::Vec::new();
        self.for_each_occupied_on_ray(from, length_m, &mut |_, c, _| {
            let _ = out.push(c);
        });
        out
    }
}
