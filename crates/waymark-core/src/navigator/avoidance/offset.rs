//! The offset path: the route moved sideways by no more than the obstacle needs.
//!
//! Inputs: the grid's certain cells, the route, a side σ (+1 left, −1 right), a stretch of
//! arc length [from, to] (m), the clearance radius R (m: the robot's radius, the safety
//! distance and a margin, from a cell's centre) and the slope k of the way off and back
//! (1: 45°). Output: an [`OffsetPath`], the offset D(s) ≥ 0 to side σ at every `STEP_M` of the
//! stretch, or none where no offset up to `MAX_OFFSET_M` clears.
//!
//! - d*(s): the least d ≥ 0 such that a disc of radius R centred at P(s) + σ·d·n(s) (n the
//!   route's left normal) is at least R from every certain cell's centre. A cell at (a, c)
//!   in the frame of P(s) (a along the route, c across, to side σ) forbids the offsets
//!   (c − w, c + w), w = √(R² − a²), where |a| < R; d* is the least d ≥ 0 in none of them.
//! - D(s) = max over s′ of (d*(s′) − k·|s − s′|): the same offset approached and left at the
//!   slope k at most (two passes, forward and back, give it exactly). This is the excess
//!   detour's envelope of the avoidance issue (#10) with the grid's cells for the obstacles,
//!   so that a robot on it has no excess beyond what its grid adds.
//!
//! The robot steers for a carrot on the path ([`OffsetPath::carrot`]), as a pure pursuit would
//! (Coulter 1992); VFH+ chooses only when the way to the carrot is not free (`mod.rs`).

use super::corridor::CertainCells;
use crate::geometry::Point;
use crate::route::Route;

/// The offset is sampled every this much arc length, m.
pub const STEP_M: f64 = 0.05;
/// Samples of one path, at most (3.2 m of route).
pub const SAMPLES: usize = 64;
/// No offset beyond this is taken: the way round is then VFH+'s and the planner's, m.
pub const MAX_OFFSET_M: f64 = 1.2;
/// A magnet is kept while the path is no more than this off the route at it (the Hall bar's
/// half-length is 0.08 m), m.
pub const MAGNET_KEPT_M: f64 = 0.03;
/// The way back is checked against what was seen free this far ahead of the robot, m (the
/// robot steers for a point `OFFSET_CARROT_M` on; the path is made again every check).
pub const HOLD_CHECKED_M: f64 = 0.4;
/// An offset curve's length per unit of s, at least (near an arc's centre it tends to 0).
const MIN_ALONG: f64 = 0.1;
/// Certain cells considered for one path, at most; more (clutter) and there is no path.
const CELLS: usize = 160;

/// D(s) over a stretch of route (module docs).
#[derive(Clone, Debug)]
pub struct OffsetPath {
    /// +1 left of the route, −1 right.
    pub side: f64,
    from_s_m: f64,
    count: usize,
    /// D at `from_s_m + i·STEP_M`; +∞ where no offset clears.
    offsets_m: [f64; SAMPLES],
    /// d* at the same samples.
    clear_m: [f64; SAMPLES],
}

/// `offsets` raised to max over j of (offsets[j] − fall·|i − j|), in two passes.
fn envelope(offsets: &mut [f64], fall: f64) {
    for i in 1..offsets.len() {
        offsets[i] = offsets[i].max(offsets[i - 1] - fall);
    }
    for i in (0..offsets.len().saturating_sub(1)).rev() {
        offsets[i] = offsets[i].max(offsets[i + 1] - fall);
    }
}

impl OffsetPath {
    /// The path to `side` over [from, to] (at most `SAMPLES` samples from `from`), with
    /// clearance radius `radius_m` and slope `slope`; none when the cells near it are more
    /// than `CELLS`.
    pub fn build(
        certain: &CertainCells<'_>,
        route: &Route,
        side: f64,
        (from, to): (f64, f64),
        radius_m: f64,
        slope: f64,
    ) -> Option<Self> {
        let from = from.max(0.0);
        let to = to.min(route.length_m()).max(from);
        let count = (libm::floor((to - from) / STEP_M) as usize + 1).min(SAMPLES);
        let end = from + (count - 1) as f64 * STEP_M;
        let cells = cells_near(certain, route, (from, end), radius_m)?;
        let mut offsets_m = [f64::INFINITY; SAMPLES];
        for (i, slot) in offsets_m.iter_mut().enumerate().take(count) {
            *slot = least_clear_offset(route, &cells, from + i as f64 * STEP_M, side, radius_m);
        }
        let clear_m = offsets_m;
        envelope(&mut offsets_m[..count], slope * STEP_M);
        Some(Self { side, from_s_m: from, count, offsets_m, clear_m })
    }

    /// Keeps on the route the magnets at arc lengths `magnets_s_m` that the path would leave
    /// before an obstacle, if a way off after the magnet at `steep_slope` clears: where d* is
    /// nil up to the magnet and d*(s) ≤ k_s·(s − s_m) after it, D(s) becomes
    /// min(D(s), k_s·|s − s_m|), which stays at least d*(s) (module docs). A magnet after an
    /// obstacle is not dived for: what lies behind an obstacle's far side has rarely been seen
    /// (it is in the obstacle's shadow, and within the sonars' minimum range once beside it).
    pub fn keep_magnets(&mut self, magnets_s_m: &[f64], steep_slope: f64) {
        let count = self.count;
        for &magnet_s in magnets_s_m {
            let at = |i: usize| libm::fabs(self.from_s_m + i as f64 * STEP_M - magnet_s);
            let left = self.offset_at(magnet_s).is_some_and(|d| d > MAGNET_KEPT_M);
            let before = |i: usize| self.from_s_m + i as f64 * STEP_M <= magnet_s;
            let keepable = (0..count).all(|i| {
                let bound = if before(i) { MAGNET_KEPT_M } else { MAGNET_KEPT_M + steep_slope * at(i) };
                self.clear_m[i] <= bound
            });
            if left && keepable {
                for i in 0..count {
                    let steep = (steep_slope * at(i)).max(self.clear_m[i]);
                    self.offsets_m[i] = self.offsets_m[i].min(steep);
                }
            }
        }
    }

    /// Holds the path's offset where it would come back toward the route into what
    /// `seen_free(s, D)` says recent readings have not seen free (the far side of an obstacle
    /// whose far end no reading has found), looked for within `HOLD_CHECKED_M` of the path's
    /// start (the path is made again as the robot goes): from the first such sample on, D is at least the
    /// sample's before it, or the robot's own offset `robot_m` (to this side) if that sample
    /// is the first.
    pub fn hold_unseen_return(&mut self, robot_m: f64, mut seen_free: impl FnMut(f64, f64) -> bool) {
        let checked = (libm::ceil(HOLD_CHECKED_M / STEP_M) as usize + 1).min(self.count);
        for i in 1..checked {
            let (before, here) = (self.offsets_m[i - 1], self.offsets_m[i]);
            if here < before && !seen_free(self.from_s_m + i as f64 * STEP_M, here) {
                // Next to the robot, it holds where the robot is, if that is further out.
                let before = if i == 1 { before.max(robot_m) } else { before };
                for d in self.offsets_m[i..self.count].iter_mut() {
                    *d = d.max(before);
                }
                return;
            }
        }
    }

    /// The arc length the path ends at, m.
    pub fn end_s_m(&self) -> f64 {
        self.from_s_m + (self.count - 1) as f64 * STEP_M
    }

    /// D at arc length `s_m`, interpolated between samples; none outside the stretch or where
    /// no offset clears.
    pub fn offset_at(&self, s_m: f64) -> Option<f64> {
        let x = (s_m - self.from_s_m) / STEP_M;
        if x.is_nan() || x < 0.0 || x > (self.count - 1) as f64 {
            return None;
        }
        let i = (libm::floor(x) as usize).min(self.count - 1);
        let j = (i + 1).min(self.count - 1);
        let t = x - i as f64;
        let (a, b) = (self.offsets_m[i], self.offsets_m[j]);
        let d = a + t * (b - a);
        d.is_finite().then_some(d)
    }

    /// The greatest D over [from, to], +∞ if any of it has no offset that clears.
    pub fn peak_m(&self, from_s_m: f64, to_s_m: f64) -> f64 {
        (0..self.count)
            .filter(|&i| (from_s_m..=to_s_m).contains(&(self.from_s_m + i as f64 * STEP_M)))
            .map(|i| self.offsets_m[i])
            .fold(0.0, f64::max)
    }

    /// The point of the path at `s_m`, if it has one there.
    pub fn point_at(&self, route: &Route, s_m: f64) -> Option<Point> {
        let d = self.offset_at(s_m)?;
        Some(route.pose_at(s_m).transform_point(0.0, self.side * d))
    }

    /// The direction of the path at `s_m` (world frame, rad): the route's heading turned by
    /// atan2(σ·dD/ds, 1 − κ·σ·D), κ the route's curvature (an offset curve's own length per
    /// unit of s is 1 − κ·σ·D), the slope taken over one sample ahead.
    pub fn heading_at(&self, route: &Route, s_m: f64) -> Option<f64> {
        let (a, b) = (self.offset_at(s_m)?, self.offset_at(s_m + STEP_M).or(self.offset_at(s_m))?);
        let along = (1.0 - route.curvature_at(s_m) * self.side * a).max(MIN_ALONG);
        Some(route.pose_at(s_m).heading_rad + libm::atan2(self.side * (b - a) / STEP_M, along))
    }

    /// The carrot for a robot whose progress is `s_m`: the path's point `lookahead_m` on (the
    /// path's end if that is nearer), if every sample between has an offset that clears.
    pub fn carrot(&self, route: &Route, s_m: f64, lookahead_m: f64) -> Option<Point> {
        let to = (s_m + lookahead_m).min(self.end_s_m());
        let mut s = s_m;
        while s < to {
            self.offset_at(s)?;
            s += STEP_M;
        }
        self.point_at(route, to)
    }
}

/// The certain cells that can bear on a disc of radius `radius_m` up to `MAX_OFFSET_M` off the
/// route over [from, to]; none if more than `CELLS`.
fn cells_near(
    certain: &CertainCells<'_>,
    route: &Route,
    (from, to): (f64, f64),
    radius_m: f64,
) -> Option<heapless::Vec<Point, CELLS>> {
    let reach = MAX_OFFSET_M + radius_m;
    let middle = route.chord_middle(from, to);
    let mut cells = heapless::Vec::new();
    let mut overflow = false;
    certain.near(middle, 0.5 * (to - from) + reach, |centre| {
        let projection = route.project(centre, from - radius_m, to + radius_m);
        if projection.distance_m <= reach && cells.push(centre).is_err() {
            overflow = true;
        }
    });
    (!overflow).then_some(cells)
}

/// d* at `s_m` (module docs): +∞ when no offset up to `MAX_OFFSET_M` clears.
fn least_clear_offset(route: &Route, cells: &[Point], s_m: f64, side: f64, radius_m: f64) -> f64 {
    let pose = route.pose_at(s_m);
    let mut forbidden: heapless::Vec<(f64, f64), CELLS> = heapless::Vec::new();
    for &cell in cells {
        let (along, across) = pose.to_body(cell);
        let half = radius_m * radius_m - along * along;
        if half > 0.0 {
            let (c, w) = (side * across, libm::sqrt(half));
            // At most CELLS cells, so there is room for each one's interval.
            let _ = forbidden.push((c - w, c + w));
        }
    }
    forbidden.sort_unstable_by(|p, q| p.0.total_cmp(&q.0));
    let mut d: f64 = 0.0;
    for &(lo, hi) in forbidden.iter() {
        if lo >= d {
            break;
        }
        d = d.max(hi);
    }
    if d <= MAX_OFFSET_M {
        d
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests;
