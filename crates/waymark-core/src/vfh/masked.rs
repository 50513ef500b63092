//! VFH+ stage 4: the masked polar histogram (paper Eqs. 27-31 with ERRATA).
//!
//! Inputs: the binary histogram, the grid around the robot, its heading θ, the turning radius
//! R = |v|/ω_max (from the current speed and the turn-rate limit), and r = robot radius +
//! safety distance. Output: H^m (blocked or free per sector) and the limit angles φ_r, φ_l.
//!
//! Turning circles (ERRATA Eq. 27): right centre (R sin θ, −R cos θ), left (−R sin θ, R cos θ)
//! relative to the robot. A cell with certainty ≥ `blocking_certainty` (its own threshold,
//! ERRATA Eq. 31) at offset (Δx, Δy) and direction β blocks the right side if β is right of θ
//! and left of φ_r and (Δx − x_r)² + (Δy − y_r)² < (R + r)² (condition 1; squared distances),
//! and the left side likewise with the left centre (condition 2); φ_r or φ_l then moves to β.
//! Both start at θ + π. H^m_k is free only if H^b_k is free and kα lies between φ_r and φ_l
//! through θ.
//!
//! Evidence that does not depend on an obstacle's size (Waymark's addition, `docs/avoidance.md`):
//! H^p sums m over the cells of a sector, so a wall of many cells crosses τ_high where a thin
//! post of one cell (m ≤ c²·a) may not. VFH+ enlarges every cell by γ = asin(r/d) so that the
//! robot may be treated as a point (Ulrich & Borenstein 1998, Sect. 2.1); here a cell of
//! certainty ≥ `blocking_certainty` also blocks its whole enlarged interval [β − γ, β + γ] in
//! H^m, whatever the sum: one certain cell blocks the directions that would bring the
//! robot within r of it, as a wall does. Only cells within `blocking_reach_m` (default 0.9 m;
//! 1.6 m, the inscribed circle of the paper's window, at first) do so; farther ones count in H^p, as in VFH+,
//! where the distance weighting (a − b·d²) already makes them matter less: a certain cell
//! anywhere in the square window (up to 2.26 m in its corners) closed all but a few sectors in
//! BARN's clutter (`docs/avoidance.md`).

use super::binary::BinaryHistogram;
use super::polar::{WindowCells, WindowGeometry, MAX_SECTORS};
use crate::angle::wrap_angle;
use core::f64::consts::PI;

#[derive(Clone, Copy, Debug, PartialEq)]
/// Eq. 31: the binary histogram with the sectors the robot cannot turn into masked.
pub struct MaskedHistogram {
    /// Blocked per sector (the first `sectors` entries).
    pub blocked: [bool; MAX_SECTORS],
    /// How many sectors.
    pub sectors: usize,
    /// φ_r and φ_l relative to θ: the free arc is [right, left] (rad, right ≤ 0 ≤ left).
    pub right_limit_rad: f64,
    /// The left limit angle φ_l, rad (world frame).
    pub left_limit_rad: f64,
}

impl MaskedHistogram {
    /// The sectors in use.
    pub fn as_slice(&self) -> &[bool] {
        &self.blocked[..self.sectors]
    }
}

/// Whether an obstacle cell at (dx, dy) from the robot lies within R + r of the turning
/// centre (cx, cy): conditions 1 and 2 of Eqs. 29/30.
pub fn blocks(dx: f64, dy: f64, cx: f64, cy: f64, turn_radius_m: f64, r_m: f64) -> bool {
    let (ex, ey) = (dx - cx, dy - cy);
    ex * ex + ey * ey < (turn_radius_m + r_m) * (turn_radius_m + r_m)
}

/// The turning centres (right, left) relative to the robot (ERRATA Eq. 27).
pub fn turning_centres(heading_rad: f64, turn_radius_m: f64) -> ((f64, f64), (f64, f64)) {
    let (s, c) = libm::sincos(heading_rad);
    ((turn_radius_m * s, -turn_radius_m * c), (-turn_radius_m * s, turn_radius_m * c))
}

#[allow(clippy::too_many_arguments)]
/// Eq. 31: masks the sectors that the turning circles at the robot's speed block.
pub fn masked_histogram(
    binary: &BinaryHistogram,
    cells: &WindowCells,
    window: &WindowGeometry,
    heading_rad: f64,
    turn_radius_m: f64,
    r_m: f64,
    (blocking_certainty, blocking_reach_m): (u8, f64),
) -> MaskedHistogram {
    let ((xr, yr), (xl, yl)) = turning_centres(heading_rad, turn_radius_m);
    let (mut right, mut left) = (-PI, PI);
    let n = binary.sectors;
    let mut blocked = [false; MAX_SECTORS];
    for (cell, c) in cells.iter(window) {
        if c < blocking_certainty {
            continue;
        }
        let (dx, dy) = (cell.di as f64 * window.cell_m(), cell.dj as f64 * window.cell_m());
        if dx * dx + dy * dy <= blocking_reach_m * blocking_reach_m {
            cell.for_each_sector(n, |k| blocked[k] = true);
        }
        let relative = wrap_angle(cell.beta_rad - heading_rad);
        if relative < 0.0 && relative > right && blocks(dx, dy, xr, yr, turn_radius_m, r_m) {
            right = relative;
        } else if relative > 0.0 && relative < left && blocks(dx, dy, xl, yl, turn_radius_m, r_m) {
            left = relative;
        }
    }
    for (k, b) in blocked.iter_mut().enumerate().take(n) {
        // kα ∈ [0, 2π) and θ ∈ (−π, π]: one or two turns bring the difference into (−π, π].
        let mut relative = k as f64 * window.sector_rad - heading_rad;
        if relative > PI {
            relative -= 2.0 * PI;
        }
        if relative <= -PI {
            relative += 2.0 * PI;
        }
        *b |= binary.blocked[k] || relative < right || relative > left;
    }
    for b in blocked.iter_mut().skip(n) {
        *b = true;
    }
    MaskedHistogram { blocked, sectors: n, right_limit_rad: right, left_limit_rad: left }
}
