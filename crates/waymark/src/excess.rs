//! The excess detour (CONTRACT.md, `summary.json` `avoidance.max_excess_deviation_m`): how much
//! further from its route the robot went than the obstacles made it go. Measured on the truth
//! (the true obstacles and the true position), so it judges the navigator from outside.
//!
//! For route arc length s and side σ = ±1 (left, right of the route):
//! - d*_σ(s) is the least d ≥ 0, in 1 mm steps, at which a disc of radius `radius_m` +
//!   `safety_distance_m` centred at P(s) + σ·d·n(s) (n the route's left normal) clears every
//!   obstacle; +∞ if none up to 2 m; on the inside of an arc, d goes no further than the arc's
//!   radius.
//! - D_σ(s) = max over the s′ where d*_σ is finite of d*_σ(s′) − |s − s′| (the same deviation
//!   approached and left at no more than 45°), +∞ where d*_σ(s) itself is.
//! - At each tick, with c the signed cross-track distance at the route point s the cross-track
//!   metric uses, excess = |c| − D_σ(s) for the side σ that c lies on; the maximum over the
//!   ticks where D is finite, null without obstacles or where no tick had a finite D.
//!
//! s is sampled every 5 mm. The search for d* steps by the disc's overlap, rounded down to the
//! millimetre: moving the centre by δ changes its distance to any obstacle by at most δ, so no
//! millimetre that clears is skipped. D is a distance transform with slope 1, computed by one
//! pass each way.

use waymark_core::geometry::Point;
use waymark_core::route::Route;
use waymark_sim::world::World;

/// Samples of s, m.
pub const S_STEP_M: f64 = 0.005;
/// Steps of d, m.
pub const D_STEP_M: f64 = 0.001;
/// Farthest offset searched, m.
pub const MAX_OFFSET_M: f64 = 2.0;

/// D_σ(s) on the samples of s, for σ = +1 (left) and −1 (right).
#[derive(Clone, Debug, PartialEq)]
pub struct ExcessDetour {
    left: Vec<f64>,
    right: Vec<f64>,
}

/// d*_σ(s) (module docs).
pub fn least_clear_offset(route: &Route, world: &World, s_m: f64, side: f64, radius_m: f64) -> f64 {
    let pose = route.pose_at(s_m);
    let (sin, cos) = pose.heading_rad.sin_cos();
    let normal = (-sin * side, cos * side);
    let kappa = route.curvature_at(s_m);
    // The inside of an arc is the side it turns to.
    let limit = if kappa * side > 0.0 { (1.0 / kappa.abs()).min(MAX_OFFSET_M) } else { MAX_OFFSET_M };
    let mut k = 0u32;
    loop {
        let d = f64::from(k) * D_STEP_M;
        if d > limit + 1e-12 {
            return f64::INFINITY;
        }
        let centre = Point::new(pose.x_m + d * normal.0, pose.y_m + d * normal.1);
        let overlap = radius_m - world.distance(centre, radius_m + 1.0);
        if overlap <= 0.0 {
            return d;
        }
        // No millimetre before the overlap's can clear.
        k += ((overlap / D_STEP_M).floor() as u32).max(1);
    }
}

/// The distance transform D(s) = max over finite d*(s′) of d*(s′) − |s − s′|, +∞ where d* is.
fn spread(d: &[f64], step_m: f64) -> Vec<f64> {
    let mut out: Vec<f64> = d.iter().map(|&x| if x.is_finite() { x } else { f64::NEG_INFINITY }).collect();
    for i in 1..out.len() {
        out[i] = out[i].max(out[i - 1] - step_m);
    }
    for i in (0..out.len().saturating_sub(1)).rev() {
        out[i] = out[i].max(out[i + 1] - step_m);
    }
    out.iter().zip(d).map(|(&o, &x)| if x.is_finite() { o } else { f64::INFINITY }).collect()
}

impl ExcessDetour {
    /// The bounds of a route among `world`'s obstacles; `None` without obstacles.
    pub fn new(route: &Route, world: &World, radius_m: f64) -> Option<Self> {
        if world.is_empty() {
            return None;
        }
        let n = (route.length_m() / S_STEP_M).floor() as usize + 1;
        let side = |sigma: f64| -> Vec<f64> {
            let d: Vec<f64> = (0..n)
                .map(|i| least_clear_offset(route, world, i as f64 * S_STEP_M, sigma, radius_m))
                .collect();
            spread(&d, S_STEP_M)
        };
        Some(Self { left: side(1.0), right: side(-1.0) })
    }

    /// D_σ at the sample nearest `s_m` for the side of `signed_cross_m` (left positive).
    pub fn bound(&self, s_m: f64, signed_cross_m: f64) -> f64 {
        let side = if signed_cross_m >= 0.0 { &self.left } else { &self.right };
        let i = ((s_m / S_STEP_M).round().max(0.0) as usize).min(side.len().saturating_sub(1));
        side.get(i).copied().unwrap_or(f64::INFINITY)
    }

    /// The excess at one tick, or `None` where D is +∞.
    pub fn excess(&self, s_m: f64, signed_cross_m: f64) -> Option<f64> {
        let bound = self.bound(s_m, signed_cross_m);
        bound.is_finite().then(|| signed_cross_m.abs() - bound)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use waymark_core::geometry::Pose;
    use waymark_core::route::SegmentSpec;
    use waymark_sim::world::Obstacle;

    #[test]
    fn a_box_straddling_a_straight_sets_the_offset_by_its_far_edge() {
        // A 10 m straight along x; a box 0.4 m long (x 4.8-5.2), from y = −0.1 to 0.3; disc 0.4.
        let route = Route::new(Pose::new(0.0, 0.0, 0.0), &[SegmentSpec::Line { length_m: 10.0 }]).unwrap();
        let world =
            World::new(vec![Obstacle::Box { pose: Pose::new(5.0, 0.1, 0.0), width_m: 0.4, depth_m: 0.4 }]);
        let r = 0.4;
        // Beside the box (s = 5): left needs 0.3 + 0.4 = 0.7 m, right 0.1 + 0.4 = 0.5 m.
        assert!((least_clear_offset(&route, &world, 5.0, 1.0, r) - 0.7).abs() < 1.5e-3);
        assert!((least_clear_offset(&route, &world, 5.0, -1.0, r) - 0.5).abs() < 1.5e-3);
        // 0.5 m before the box's near face (s = 4.3) the disc already clears at d = 0.
        assert_eq!(least_clear_offset(&route, &world, 4.3, 1.0, r), 0.0);
        let e = ExcessDetour::new(&route, &world, r).unwrap();
        // D at s = 5 is d* there. 0.3 m beyond the box's end (s = 5.5), d* is set by the corner
        // (5.2, 0.3): 0.3 + √(0.4² − 0.3²) = 0.5646; the 45° spread from s′ = 5.2 + u gives
        // √(0.16 − u²) + u, largest at u = √0.08: D = 2√0.08 = 0.5657.
        assert!((e.bound(5.0, 0.1) - 0.7).abs() < 1.5e-3);
        assert!((least_clear_offset(&route, &world, 5.5, 1.0, r) - (0.3 + 0.07f64.sqrt())).abs() < 1.5e-3);
        assert!((e.bound(5.5, 0.1) - 2.0 * 0.08f64.sqrt()).abs() < 2e-3, "{}", e.bound(5.5, 0.1));
        // Far from it nothing is needed: at s = 8 the bound is 0, so any offset is excess.
        assert_eq!(e.bound(8.0, 0.1), 0.0);
        assert_eq!(e.excess(8.0, -0.25), Some(0.25));
        // Half a metre left of the route beside the box is within what it demands (0.7).
        assert!((e.excess(5.0, 0.5).unwrap() + 0.2).abs() < 1.5e-3);
    }

    #[test]
    fn a_circle_beside_an_arc_is_measured_along_the_normal_and_capped_inside() {
        // A quarter arc of r = 1 m turning left from (0, 0) heading +x: centre (0, 1). A circle
        // of radius 0.1 m centred on the arc at 45°: (sin 45°, 1 − cos 45°).
        let route = Route::new(
            Pose::new(0.0, 0.0, 0.0),
            &[SegmentSpec::Arc { radius_m: 1.0, turn_rad: core::f64::consts::FRAC_PI_2 }],
        )
        .unwrap();
        let a = core::f64::consts::FRAC_PI_4;
        let world =
            World::new(vec![Obstacle::Circle { centre: Point::new(a.sin(), 1.0 - a.cos()), radius_m: 0.1 }]);
        let s = a; // arc length at 45° on r = 1
        let r = 0.3;
        // Outside (right): the disc's centre moves away from the arc's centre; it clears once its
        // distance to the circle's centre reaches 0.1 + 0.3: d = 0.4.
        assert!((least_clear_offset(&route, &world, s, -1.0, r) - 0.4).abs() < 1.5e-3);
        // Inside (left): the same 0.4 m toward the arc's centre.
        assert!((least_clear_offset(&route, &world, s, 1.0, r) - 0.4).abs() < 1.5e-3);
        // A disc too large to clear inside within the arc's radius: +∞ there.
        assert_eq!(least_clear_offset(&route, &world, s, 1.0, 1.2), f64::INFINITY);
        let e = ExcessDetour::new(&route, &world, 1.2).unwrap();
        assert_eq!(e.excess(s, 0.1), None, "D is +∞ where d* is");
    }

    #[test]
    fn no_obstacles_no_measure() {
        let route = Route::new(Pose::new(0.0, 0.0, 0.0), &[SegmentSpec::Line { length_m: 1.0 }]).unwrap();
        assert_eq!(ExcessDetour::new(&route, &World::new(vec![]), 0.4), None);
    }
}
