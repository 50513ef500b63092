//! VFH+ stage 2: the active window and the primary polar histogram (Ulrich & Borenstein 1998;
//! paper Eqs. 21-25 with ERRATA).
//!
//! Inputs: the grid, the robot's cell, the window side (cells), the sector count n = 360°/α, and
//! the enlargement radius r = robot radius + safety distance (m). Output: H^p, n sector values.
//!
//! For every window cell at offset (Δx, Δy) from the robot (measured from the centre of the
//! robot's cell, as VFH+ does, so the geometry of the window is computed once):
//! β = atan2(Δy, Δx) (from the robot to the cell; ERRATA Eq. 21), d = |(Δx, Δy)|,
//! m = c²·(a − b·d²) with a − b·d_max² = 1 (ERRATA Eq. 22; b = `b_per_m2`, d_max the distance to
//! the window's corner cell), γ = asin(r/d), clamped to π/2 when d ≤ r (Eq. 23), and
//! H^p_k = Σ m over the cells with kα ∈ [β − γ, β + γ] (Eqs. 24/25). Sector k is the direction kα,
//! counter-clockwise from the world's +x; all sector arithmetic is modulo n.

use super::grid::HistogramGrid;
use core::f64::consts::{FRAC_PI_2, PI};

/// The largest active window side, in cells.
pub const MAX_WINDOW_CELLS: usize = 41;
/// The most sectors a histogram holds.
pub const MAX_SECTORS: usize = 360;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct WindowCell {
    pub di: i16,
    pub dj: i16,
    first_sector: i16,
    sector_count: i16,
    pub beta_rad: f64,
    factor: f64,
}

impl WindowCell {
    /// Calls `f` with every sector of the cell's enlarged interval [β − γ, β + γ], modulo n.
    pub(super) fn for_each_sector(&self, sectors: usize, mut f: impl FnMut(usize)) {
        let mut k = (self.first_sector as i32).rem_euclid(sectors as i32) as usize;
        for _ in 0..self.sector_count {
            f(k);
            k += 1;
            if k == sectors {
                k = 0;
            }
        }
    }
}

/// The window's geometry, computed once for a configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct WindowGeometry {
    pub(super) cells: [WindowCell; MAX_WINDOW_CELLS * MAX_WINDOW_CELLS],
    pub(super) count: usize,
    pub(super) sectors: usize,
    pub(super) sector_rad: f64,
    pub(super) cell_m: f64,
    pub(super) half: i32,
}

/// Enlargement angle γ = asin(r/d), π/2 when d ≤ r (Eq. 23).
pub fn enlargement_angle(robot_and_safety_m: f64, distance_m: f64) -> f64 {
    if distance_m <= robot_and_safety_m {
        FRAC_PI_2
    } else {
        libm::asin(robot_and_safety_m / distance_m)
    }
}

/// The sector holding direction `angle_rad` (nearest kα), modulo n.
pub fn sector_of(angle_rad: f64, sectors: usize) -> usize {
    let alpha = 2.0 * PI / sectors as f64;
    (libm::round(angle_rad / alpha) as i64).rem_euclid(sectors as i64) as usize
}

impl WindowGeometry {
    /// The window's cells' β, distance factor and sector range, computed once.
    pub fn new(
        window_cells: usize,
        cell_m: f64,
        sectors: usize,
        robot_and_safety_m: f64,
        b_per_m2: f64,
    ) -> Self {
        let side = window_cells.clamp(1, MAX_WINDOW_CELLS) as i32;
        let sectors = sectors.clamp(1, MAX_SECTORS);
        let h = side / 2;
        let sector_rad = 2.0 * PI / sectors as f64;
        let d_max = libm::sqrt(2.0) * h as f64 * cell_m;
        let a = 1.0 + b_per_m2 * d_max * d_max;
        let mut cells = [WindowCell::default(); MAX_WINDOW_CELLS * MAX_WINDOW_CELLS];
        let mut count = 0;
        for di in -h..=h {
            for dj in -h..=h {
                if di == 0 && dj == 0 {
                    continue;
                }
                let (dx_m, dy_m) = (di as f64 * cell_m, dj as f64 * cell_m);
                let d = libm::hypot(dx_m, dy_m);
                let beta_rad = libm::atan2(dy_m, dx_m);
                let gamma = enlargement_angle(robot_and_safety_m, d);
                // The interval is closed: a sector on its edge (a tangent ray) counts, also when
                // rounding puts the edge a hair beyond the sector.
                let first = libm::ceil((beta_rad - gamma) / sector_rad - 1e-9) as i32;
                let last = libm::floor((beta_rad + gamma) / sector_rad + 1e-9) as i32;
                let sector_count = (last - first + 1).clamp(0, sectors as i32);
                cells[count] = WindowCell {
                    di: di as i16,
                    dj: dj as i16,
                    first_sector: first as i16,
                    sector_count: sector_count as i16,
                    beta_rad,
                    factor: a - b_per_m2 * d * d,
                };
                count += 1;
            }
        }
        Self { cells, count, sectors, sector_rad, cell_m, half: h }
    }

    /// Sectors of the histogram.
    pub fn sectors(&self) -> usize {
        self.sectors
    }

    /// A sector's width α, rad.
    pub fn sector_rad(&self) -> f64 {
        self.sector_rad
    }

    /// A cell's side, m.
    pub fn cell_m(&self) -> f64 {
        self.cell_m
    }

    /// The index of the window cell at offset (di, dj) from the robot's cell, if inside it.
    fn index(&self, di: i32, dj: i32) -> Option<usize> {
        let h = self.half;
        if di.abs() > h || dj.abs() > h || (di == 0 && dj == 0) {
            return None;
        }
        // Cells are stored row by row (di, then dj), skipping the centre.
        let side = 2 * h + 1;
        let index = (di + h) * side + (dj + h);
        Some(if index > h * side + h { index - 1 } else { index } as usize)
    }
}

/// A polar histogram: one value a sector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolarHistogram {
    /// The value of each sector (the first `sectors` entries).
    pub values: [f64; MAX_SECTORS],
    /// How many sectors.
    pub sectors: usize,
}

impl PolarHistogram {
    /// All `sectors` at 0.
    pub fn zero(sectors: usize) -> Self {
        Self { values: [0.0; MAX_SECTORS], sectors }
    }

    /// The sectors in use.
    pub fn as_slice(&self) -> &[f64] {
        &self.values[..self.sectors]
    }
}

/// The non-empty cells of the active window, read from the grid once per cycle and shared by
/// the primary and the masked histogram.
#[derive(Clone, Debug)]
pub struct WindowCells {
    cells: [(u16, u8); MAX_WINDOW_CELLS * MAX_WINDOW_CELLS],
    count: usize,
}

impl WindowCells {
    /// The window's non-empty cells around the robot's cell.
    pub fn read(grid: &HistogramGrid, robot_cell: (i32, i32), window: &WindowGeometry) -> Self {
        let mut out = Self::empty();
        out.fill(grid, robot_cell, window);
        out
    }

    /// No cell.
    pub fn empty() -> Self {
        Self { cells: [(0, 0); MAX_WINDOW_CELLS * MAX_WINDOW_CELLS], count: 0 }
    }

    /// Reads the window's non-empty cells again, reusing this buffer.
    pub fn fill(&mut self, grid: &HistogramGrid, robot_cell: (i32, i32), window: &WindowGeometry) {
        self.count = 0;
        grid.for_each_in_window(robot_cell, window.half, |di, dj, c| {
            if let Some(index) = window.index(di, dj) {
                self.cells[self.count] = (index as u16, c);
                self.count += 1;
            }
        });
    }

    /// Each non-empty cell's geometry and certainty.
    pub(super) fn iter<'w>(
        &'w self,
        window: &'w WindowGeometry,
    ) -> impl Iterator<Item = (&'w WindowCell, u8)> + 'w {
        self.cells[..self.count].iter().map(move |&(index, c)| (&window.cells[index as usize], c))
    }
}

/// H^p of the window around the robot's cell `robot_cell`.
pub fn primary_histogram(
    grid: &HistogramGrid,
    robot_cell: (i32, i32),
    window: &WindowGeometry,
) -> PolarHistogram {
    primary_from(&WindowCells::read(grid, robot_cell, window), window)
}

/// H^p from the window's non-empty cells.
pub fn primary_from(cells: &WindowCells, window: &WindowGeometry) -> PolarHistogram {
    let mut h = PolarHistogram::zero(window.sectors);
    primary_into(&mut h, cells, window);
    h
}

/// [`primary_from`] into `h`, reused: only the window's sectors are cleared and summed (the
/// cycle's histogram is 360 sectors long and copying it cost more than filling it).
pub fn primary_into(h: &mut PolarHistogram, cells: &WindowCells, window: &WindowGeometry) {
    let used = h.sectors.max(window.sectors).min(MAX_SECTORS);
    h.values[..used].fill(0.0);
    h.sectors = window.sectors;
    for (cell, c) in cells.iter(window) {
        let m = (c as f64) * (c as f64) * cell.factor;
        // The sectors first..first + count, modulo n: one division, then a wrap at most once.
        cell.for_each_sector(window.sectors, |k| h.values[k] += m);
    }
}
