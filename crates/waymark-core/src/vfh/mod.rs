//! VFH+ obstacle avoidance (Ulrich & Borenstein, ICRA 1998; paper Sect. 3.2 with ERRATA), one
//! stage per module: [`grid`] (HIMM certainty grid), [`polar`] (active window, primary
//! histogram), [`binary`] (hysteresis), [`masked`] (turning circles), [`select`] (openings,
//! candidates, cost). [`Vfh`] holds their state and runs one cycle.
//!
//! Inputs of a cycle: the robot's pose (m, rad, world frame), its speed (m/s) and the direction
//! of its target (rad, world frame). Output: a [`Steering`]: the chosen sector (direction kα,
//! counter-clockwise from world +x), or no free direction. VFH+ gives a direction only; the
//! speed comes from the tracker and a clearance rule (ERRATA 3.2; see the navigator).
//!
//! The histograms of the last cycle stay readable ([`Vfh::primary`], [`Vfh::binary`],
//! [`Vfh::masked`]) for plots such as the paper's Fig. 9.

pub mod binary;
pub mod grid;
pub mod masked;
mod occupancy;
pub mod polar;
pub mod select;

pub use select::{CostWeights, Steering};

use crate::geometry::{Point, Pose};
use binary::BinaryHistogram;
use grid::{HistogramGrid, Range};
use masked::{masked_histogram, MaskedHistogram};
use polar::{primary_into, sector_of, PolarHistogram, WindowCells, WindowGeometry};

/// VFH+ parameters (defaults in `docs/scenarios.md`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VfhConfig {
    /// Cells along a side of the certainty grid (odd).
    pub grid_cells: usize,
    /// A cell's side, m.
    pub cell_m: f64,
    /// Cells along a side of the active window (odd).
    pub window_cells: usize,
    /// Sectors of the polar histogram.
    pub sectors: usize,
    /// s_max: sectors from which an opening is wide.
    pub wide_opening_sectors: usize,
    /// a: how many sectors inside a wide opening's border its candidates lie (VFH+: s_max/2;
    /// [`select`] module docs).
    pub wide_opening_aim_sectors: usize,
    /// μ1, μ2, μ3 of the cost (Eq. 34).
    pub weights: CostWeights,
    /// The robot's radius, m.
    pub robot_radius_m: f64,
    /// d_s: added to the radius for the enlargement, m.
    pub safety_distance_m: f64,
    /// τ_low of Eq. 26.
    pub threshold_low: f64,
    /// τ_high of Eq. 26.
    pub threshold_high: f64,
    /// Certainty from which a cell can block a side of the masked histogram.
    pub blocking_certainty: u8,
    /// Within this distance a cell of `blocking_certainty` blocks its enlarged sectors in the
    /// masked histogram whatever H^p says; beyond it, it counts in H^p alone, m.
    pub blocking_reach_m: f64,
    /// b of m = c²(a − b d²), 1/m²; a follows from a − b·d_max² = 1.
    pub b_per_m2: f64,
    /// Limit on |ω|, rad/s (for the turning circles).
    pub max_turn_rate_radps: f64,
}

impl Default for VfhConfig {
    /// The paper's grid, window and sectors (81 × 0.1 m, 33, 5°), s_max = 16, μ = (5, 2, 2), the
    /// robot's 0.3 m radius, a 0.1 m safety distance, and the thresholds tuned in
    /// `docs/design.md` (2000 / 7000).
    fn default() -> Self {
        Self {
            grid_cells: 81,
            cell_m: 0.1,
            window_cells: 33,
            sectors: 72,
            wide_opening_sectors: 16,
            wide_opening_aim_sectors: 8,
            weights: CostWeights { target: 5.0, current: 2.0, previous: 2.0 },
            robot_radius_m: 0.3,
            safety_distance_m: 0.1,
            threshold_low: 2000.0,
            threshold_high: 7000.0,
            blocking_certainty: 4,
            blocking_reach_m: 0.9,
            b_per_m2: 1.0,
            max_turn_rate_radps: 120f64.to_radians(),
        }
    }
}

impl VfhConfig {
    /// r of Eq. 23: robot radius plus safety distance.
    pub fn enlargement_radius_m(&self) -> f64 {
        self.robot_radius_m + self.safety_distance_m
    }
}

/// The state of VFH+ across cycles.
#[derive(Clone, Debug)]
pub struct Vfh {
    config: VfhConfig,
    window: WindowGeometry,
    grid: HistogramGrid,
    primary: PolarHistogram,
    binary: BinaryHistogram,
    masked: MaskedHistogram,
    /// The window's non-empty cells of the current cycle (a buffer reused across cycles).
    cells: WindowCells,
    previous: Option<usize>,
    last: Option<Steering>,
    /// The target direction of the last cycle, rad (world frame).
    last_target_rad: Option<f64>,
}

impl Vfh {
    /// A fresh VFH+ with its grid centred on `at`.
    pub fn new(config: VfhConfig, at: Point) -> Self {
        let window = WindowGeometry::new(
            config.window_cells,
            config.cell_m,
            config.sectors,
            config.enlargement_radius_m(),
            config.b_per_m2,
        );
        let n = window.sectors();
        let mut grid = HistogramGrid::new(config.grid_cells, config.cell_m, at);
        grid.track_certain(config.blocking_certainty);
        Self {
            grid,
            primary: PolarHistogram::zero(n),
            binary: BinaryHistogram::free(n),
            masked: MaskedHistogram {
                blocked: [false; polar::MAX_SECTORS],
                sectors: n,
                right_limit_rad: 0.0,
                left_limit_rad: 0.0,
            },
            cells: WindowCells::empty(),
            previous: None,
            last: None,
            last_target_rad: None,
            window,
            config,
        }
    }

    /// Its parameters.
    pub fn config(&self) -> &VfhConfig {
        &self.config
    }

    /// The certainty grid.
    pub fn grid(&self) -> &HistogramGrid {
        &self.grid
    }

    /// The grid, to load a recorded one (benchmarks, replays).
    pub fn grid_mut(&mut self) -> &mut HistogramGrid {
        &mut self.grid
    }

    /// The last cycle's primary histogram (Eq. 25).
    pub fn primary(&self) -> &PolarHistogram {
        &self.primary
    }

    /// The last cycle's binary histogram (Eq. 26).
    pub fn binary(&self) -> &BinaryHistogram {
        &self.binary
    }

    /// The last cycle's masked histogram (Eq. 31).
    pub fn masked(&self) -> &MaskedHistogram {
        &self.masked
    }

    /// The outcome of the last cycle, if any ran.
    pub fn last_steering(&self) -> Option<Steering> {
        self.last
    }

    /// The target direction the last cycle was given, rad (world frame), if any ran.
    pub fn last_target_rad(&self) -> Option<f64> {
        self.last_target_rad
    }

    /// Sectors of the polar histogram.
    pub fn sectors(&self) -> usize {
        self.window.sectors()
    }

    /// The direction of sector `k`, rad in (−π, π].
    pub fn sector_heading(&self, k: usize) -> f64 {
        crate::angle::wrap_angle(k as f64 * self.window.sector_rad())
    }

    /// Takes one range reading from a sensor at `sensor` whose cone is ±`half_beam_rad` wide
    /// (0: the acoustic axis alone), its echo `echo_bearing_rad` from the axis, the grid kept
    /// centred on `robot`.
    pub fn integrate(
        &mut self,
        robot: Point,
        sensor: Pose,
        range: Range,
        limits_m: (f64, f64),
        (half_beam_rad, echo_bearing_rad): (f64, f64),
    ) {
        self.grid.recentre(robot);
        self.grid.update_cone(sensor, range, limits_m, half_beam_rad, echo_bearing_rad);
    }

    /// One VFH+ cycle (module docs).
    pub fn cycle(&mut self, pose: Pose, speed_mps: f64, target_rad: f64) -> Steering {
        let c = self.config;
        self.grid.recentre(pose.position());
        let robot_cell = self.grid.cell_of(pose.position());
        self.cells.fill(&self.grid, robot_cell, &self.window);
        primary_into(&mut self.primary, &self.cells, &self.window);
        self.binary.update(&self.primary, c.threshold_low, c.threshold_high);
        let turn_radius = libm::fabs(speed_mps) / c.max_turn_rate_radps;
        self.masked = masked_histogram(
            &self.binary,
            &self.cells,
            &self.window,
            pose.heading_rad,
            turn_radius,
            c.enlargement_radius_m(),
            (c.blocking_certainty, c.blocking_reach_m),
        );
        let masked = self.masked.blocked;
        self.select_among(&masked[..self.sectors()], pose, target_rad)
    }

    /// The selection stage (Eqs. 32-35) again on `blocked` (the last masked histogram with more
    /// sectors closed, as a caller's rule such as a dead-end bound asks), from `pose` toward
    /// `target_rad`; it counts as the cycle's outcome.
    pub fn select_among(&mut self, blocked: &[bool], pose: Pose, target_rad: f64) -> Steering {
        let c = self.config;
        let n = self.sectors();
        let target = sector_of(target_rad, n);
        let current = sector_of(pose.heading_rad, n);
        let steering = select::select(
            blocked,
            (c.wide_opening_sectors, c.wide_opening_aim_sectors),
            target,
            current,
            self.previous,
            &c.weights,
        );
        if let Steering::Direction { sector } = steering {
            self.previous = Some(sector);
        }
        self.last = Some(steering);
        self.last_target_rad = Some(target_rad);
        steering
    }
}

#[cfg(test)]
mod tests;
