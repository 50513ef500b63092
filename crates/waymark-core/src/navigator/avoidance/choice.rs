//! Direction choice: VFH+'s direction toward the target, within the dead-end bound.
//!
//! Inputs: the VFH+ state, the robot's pose and speed (m, rad, m/s), the target's direction and
//! the dead-end bound `max_detour_rad` (rad, world frame), and the side of the route the detour
//! keeps to (+1 left, −1 right, or none). Output: a [`Steering`].
//!
//! The rule (`docs/avoidance.md`): VFH+ chooses among every free sector of its masked
//! histogram. If its choice lies within `max_detour_rad` of the target's direction, it stands.
//! If not, the choice is made again among the free sectors within the bound only; there is no
//! way through (a dead end: the way round would leave the route behind) only when no free
//! sector lies within the bound. With a side (`corridor::CertainCells::easier_side`, while the
//! robot is within `SIDE_UNTIL_OFF_M` of its route), a choice on the other side of the target's
//! direction is made again among the free sectors on that side, and stands only if one is free.

use crate::angle::wrap_angle;
use crate::geometry::Pose;
use crate::vfh::polar::MAX_SECTORS;
use crate::vfh::{Steering, Vfh};

/// `masked` with every sector further than `max_detour_rad` from `target_rad` closed; sector k
/// is the direction k·2π/n.
pub fn within_detour(masked: &[bool], target_rad: f64, max_detour_rad: f64) -> [bool; MAX_SECTORS] {
    let n = masked.len().min(MAX_SECTORS);
    let mut out = [true; MAX_SECTORS];
    let alpha = 2.0 * core::f64::consts::PI / n.max(1) as f64;
    for (k, slot) in out.iter_mut().enumerate().take(n) {
        let off = libm::fabs(wrap_angle(k as f64 * alpha - target_rad));
        *slot = masked[k] || off > max_detour_rad;
    }
    out
}

/// One VFH+ cycle with the dead-end rule (module docs).
pub fn choose(vfh: &mut Vfh, pose: Pose, speed_mps: f64, target_rad: f64, max_detour_rad: f64) -> Steering {
    let steering = vfh.cycle(pose, speed_mps, target_rad);
    let Steering::Direction { sector } = steering else { return steering };
    if libm::fabs(wrap_angle(vfh.sector_heading(sector) - target_rad)) <= max_detour_rad {
        return steering;
    }
    let n = vfh.sectors();
    let bounded = within_detour(vfh.masked().as_slice(), target_rad, max_detour_rad);
    vfh.select_among(&bounded[..n], pose, target_rad)
}

/// How much less offset one side must need than the other for the detour to keep to it, m.
pub(super) const SIDE_MARGIN_M: f64 = 0.05;

/// The side kept while the robot is less than this off its route, m: it sets the way the
/// detour leaves; once the robot is that far to one side, VFH+ goes on alone.
pub(super) const SIDE_UNTIL_OFF_M: f64 = 0.2;

/// `side` while the robot, `lateral_m` left of its route, has not yet left it by
/// `SIDE_UNTIL_OFF_M` to either side; `None` from then on.
pub(super) fn side_until_committed(side: Option<f64>, lateral_m: f64) -> Option<f64> {
    side.filter(|_| libm::fabs(lateral_m) < SIDE_UNTIL_OFF_M)
}

/// [`choose`], kept to the `side` of the target's direction (+1 left, −1 right) the obstacle
/// is passed on with less offset (`corridor::CertainCells::easier_side`): a choice on the other
/// side is made again among the free sectors on this one, within the dead-end bound; VFH+'s
/// own choice stands when none is free there.
pub fn choose_on_side(
    vfh: &mut Vfh,
    pose: Pose,
    speed_mps: f64,
    target_rad: f64,
    max_detour_rad: f64,
    side: Option<f64>,
) -> Steering {
    let steering = choose(vfh, pose, speed_mps, target_rad, max_detour_rad);
    let (Some(side), Steering::Direction { sector }) = (side, steering) else { return steering };
    if wrap_angle(vfh.sector_heading(sector) - target_rad) * side >= 0.0 {
        return steering;
    }
    let n = vfh.sectors();
    let alpha = 2.0 * core::f64::consts::PI / n.max(1) as f64;
    let mut kept = within_detour(vfh.masked().as_slice(), target_rad, max_detour_rad);
    for (k, closed) in kept.iter_mut().enumerate().take(n) {
        *closed |= wrap_angle(k as f64 * alpha - target_rad) * side < 0.0;
    }
    if kept[..n].iter().all(|&closed| closed) {
        return steering;
    }
    match vfh.select_among(&kept[..n], pose, target_rad) {
        Steering::NoFreeDirection => steering,
        on_side => on_side,
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::geometry::Point;
    use crate::vfh::VfhConfig;
    use std::{vec, vec::Vec};

    #[test]
    fn sectors_beyond_the_bound_are_closed_and_the_rest_kept() {
        let mut masked = [false; 72];
        masked[10] = true;
        // Target 90° (sector 18), bound 30°: sectors 12..=24 stay as they were; 10 stays closed.
        let out = within_detour(&masked, core::f64::consts::FRAC_PI_2, 30f64.to_radians() + 1e-9);
        for (k, closed) in out.iter().enumerate().take(72) {
            assert_eq!(*closed, !(12..=24).contains(&k), "sector {k}");
        }
        // Across the seam: target 0, bound 10°: 70, 71, 0, 1, 2 open.
        let out = within_detour(&[false; 72], 0.0, 10f64.to_radians() + 1e-9);
        let open: Vec<usize> = (0..72).filter(|&k| !out[k]).collect();
        assert_eq!(open, vec![0, 1, 2, 70, 71]);
    }

    #[test]
    fn a_free_sector_within_the_bound_is_chosen_when_vfh_plus_would_take_one_beyond_it() {
        // A ring of certain cells 1.2 m out, open from 40° to 180°. With r = 0.4 each cell
        // blocks ±asin(0.4/1.2) = ±19.5°: one wide opening (more than s_max = 16 sectors). The
        // ring lies within a blocking reach of 1.6 m (the default's 1.0 m would leave it to the
        // primary histogram).
        let at = Point::new(0.05, 0.05);
        let mut vfh = Vfh::new(VfhConfig { blocking_reach_m: 1.6, ..VfhConfig::default() }, at);
        let robot = vfh.grid().cell_of(at);
        for step in 0..720 {
            let deg = step as f64 * 0.5;
            if (40.0..=180.0).contains(&deg) {
                continue;
            }
            let (s, c) = libm::sincos(deg.to_radians());
            vfh.grid_mut()
                .set((robot.0 + (12.0 * c).round() as i32, robot.1 + (12.0 * s).round() as i32), 15);
        }
        let pose = Pose::new(0.05, 0.05, core::f64::consts::FRAC_PI_2);
        let Steering::Direction { sector } = vfh.cycle(pose, 0.0, 0.0) else { panic!("open") };
        // The ring's cells are rounded to the grid: its left edge cell is (9, 8), β = 41.6°,
        // d = 1.204 m, γ = 19.4°, so 60° is blocked and the free sectors are 65°..160°
        // (13..=32): 20 sectors, wide, with candidates 13 + 8 = 21 (105°) and 32 − 8 = 24.
        let free: Vec<usize> = (0..72).filter(|&k| !vfh.masked().blocked[k]).collect();
        assert_eq!(free, (13..=32).collect::<Vec<usize>>());
        assert_eq!(sector, 21, "VFH+ alone: 105°");
        // Target 0°, bound 90°: 105° is beyond it; 65°..90° is free within it: a narrow opening
        // of 6 sectors, whose midpoint is 13 + (6 − 1)/2 = 15 (75°).
        let bound = 90f64.to_radians() + 1e-9;
        let Steering::Direction { sector } = choose(&mut vfh, pose, 0.0, 0.0, bound) else {
            panic!("65°..90° is free within the bound")
        };
        assert!((vfh.sector_heading(sector).to_degrees() - 75.0).abs() < 1e-9);
        // Bound 50°: no free sector within it, a dead end.
        assert_eq!(choose(&mut vfh, pose, 0.0, 0.0, 50f64.to_radians()), Steering::NoFreeDirection);
    }

    #[test]
    fn a_choice_is_kept_to_the_easier_side_when_that_side_is_free_and_left_alone_when_not() {
        // A ring of certain cells 1.2 m out with two openings, 40°..100° and 250°..320°
        // (−110°..−40°), each narrower than s_max after enlargement; the target straight
        // ahead (0°) is closed. Heading 0°.
        let at = Point::new(0.05, 0.05);
        let mut vfh = Vfh::new(VfhConfig { blocking_reach_m: 1.6, ..VfhConfig::default() }, at);
        let robot = vfh.grid().cell_of(at);
        let open = |deg: f64| (40.0..=100.0).contains(&deg) || (250.0..=320.0).contains(&deg);
        for step in 0..720 {
            let deg = step as f64 * 0.5;
            if open(deg) {
                continue;
            }
            let (s, c) = libm::sincos(deg.to_radians());
            vfh.grid_mut()
                .set((robot.0 + (12.0 * c).round() as i32, robot.1 + (12.0 * s).round() as i32), 15);
        }
        let pose = Pose::new(0.05, 0.05, 0.0);
        let bound = 150f64.to_radians();
        let side_of = |vfh: &Vfh, steering: Steering| match steering {
            Steering::Direction { sector } => libm::copysign(1.0, wrap_angle(vfh.sector_heading(sector))),
            Steering::NoFreeDirection => panic!("both openings are free"),
        };
        for side in [1.0, -1.0] {
            let steering = choose_on_side(&mut vfh, pose, 0.0, 0.0, bound, Some(side));
            assert_eq!(side_of(&vfh, steering), side, "kept to side {side}");
        }
        // Close the right opening: the right side has nothing free, so VFH+'s left choice stands.
        for step in 500..=640 {
            let (s, c) = libm::sincos((step as f64 * 0.5).to_radians());
            vfh.grid_mut()
                .set((robot.0 + (12.0 * c).round() as i32, robot.1 + (12.0 * s).round() as i32), 15);
        }
        let steering = choose_on_side(&mut vfh, pose, 0.0, 0.0, bound, Some(-1.0));
        assert_eq!(side_of(&vfh, steering), 1.0, "the only free side");
        // Off the route by 0.2 m or more the side is dropped.
        assert_eq!(side_until_committed(Some(-1.0), 0.19), Some(-1.0));
        assert_eq!(side_until_committed(Some(-1.0), -0.2), None);
    }
}
