//! Direction choice: VFH+'s direction toward the target, within the dead-end bound.
//!
//! Inputs: the VFH+ state, the robot's pose and speed (m, rad, m/s), the target's direction and
//! the dead-end bound `max_detour_rad` (rad, world frame). Output: a [`Steering`].
//!
//! The rule (`docs/avoidance.md`): VFH+ chooses among every free sector of its masked
//! histogram. If its choice lies within `max_detour_rad` of the target's direction, it stands.
//! If not, the choice is made again among the free sectors within the bound only; there is no
//! way through (a dead end: the way round would leave the route behind) only when no free
//! sector lies within the bound.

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
}
