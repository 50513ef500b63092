//! Recovery: what the estimator does when crossings keep landing outside the gate. Part of the
//! [`Estimator`](super::Estimator).
//!
//! Inputs: each finished crossing's association (the mapped magnets near its estimated
//! position, the best one's fix scored against the filter). Outputs: `localisation_lost` and
//! `relocalised` events, a reset pose, and the `lost` flag the supervisor slows the robot on.
//!
//! Rule (the "reset" recovery of the best localisers: AMCL's and robot_localization's pose
//! reset, here on a map of point landmarks, where a crossing of an *isolated* magnet is
//! unambiguous whatever the filter believes):
//! - First, an isolated crossing outside the gate widens the filter (`magnets`: a fading-memory
//!   step that brings the crossing's d² to half the gate, then the crossing is associated
//!   again): when the same magnet is then accepted, nothing is counted. Only what widening
//!   cannot take (another magnet now also in the gate) counts below. `widen_on_rejection`.
//! - A crossing is *isolated* when the magnet nearest its estimated position lies within
//!   `relocalise_radius_m` of it and at most a quarter as far as the next nearest mapped magnet:
//!   at 1 m spacing, any estimate within 0.2 m names its magnet.
//! - An isolated crossing outside the gate counts a rejection; an accepted fix clears the count;
//!   other rejections (ambiguous, garbled) leave it as it is.
//! - At `relocalise_after_rejections` counted rejections in a row (0: never) the estimator is
//!   lost (`localisation_lost`, with the magnet, its d² and the count) and relocalises on that
//!   crossing at once: the pose is put where the bar reads the crossing over that magnet
//!   (ERRATA Eq. 5/6, [`crate::hall::pose_on_magnet`], heading kept); the position's covariance
//!   becomes the fix's R rotated into the world plus `relocalise_position_std_m`² on each axis;
//!   the heading's variance gains `relocalise_heading_std_rad`² and the bias's its P₀ (the
//!   errors that put the filter outside its gate are in them too); `relocalised` gives the new
//!   pose.
//! - The estimator stays lost, and the robot slowed (`degraded_speed_ratio`), until the next
//!   crossing is accepted through the normal gate: one fix that agrees confirms the reset.

use crate::ekf::Ekf;
use crate::geometry::{Point, Pose};

/// The recovery's settings (in [`EstimatorConfig`](super::EstimatorConfig)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecoveryConfig {
    /// Widen the filter on an isolated crossing outside the gate (`magnets`), before counting
    /// it as a rejection.
    pub widen_on_rejection: bool,
    /// Counted rejections in a row that make the estimator lost (0: never).
    pub relocalise_after_rejections: u16,
    /// The nearest magnet must lie this close to the crossing's estimated position, m.
    pub relocalise_radius_m: f64,
    /// Added to each position axis's std at a reset, m.
    pub relocalise_position_std_m: f64,
    /// Added to the heading's std at a reset, rad.
    pub relocalise_heading_std_rad: f64,
}

impl Default for RecoveryConfig {
    fn default() -> Self {
        Self {
            widen_on_rejection: true,
            relocalise_after_rejections: 2,
            relocalise_radius_m: 0.2,
            relocalise_position_std_m: 0.002,
            relocalise_heading_std_rad: 1f64.to_radians(),
        }
    }
}

/// The nearest magnet must be at most this fraction of the next nearest's distance.
pub const ISOLATION_RATIO: f64 = 0.25;

/// The recovery's state (module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Recovery {
    /// Counted rejections in a row.
    pub rejections: u16,
    /// Lost: relocalised and not yet confirmed by an accepted fix.
    pub lost: bool,
}

impl Recovery {
    /// An accepted fix: the count is cleared and a reset confirmed.
    pub fn accepted(&mut self) {
        *self = Self::default();
    }

    /// An isolated crossing outside the gate: whether the estimator is now lost.
    pub fn rejected(&mut self, config: &RecoveryConfig) -> bool {
        self.rejections = self.rejections.saturating_add(1);
        let lost =
            config.relocalise_after_rejections > 0 && self.rejections >= config.relocalise_after_rejections;
        if lost {
            self.rejections = 0;
            self.lost = true;
        }
        lost
    }
}

/// Whether the magnet at distance `nearest_m` from a crossing's estimated position is isolated,
/// the next nearest lying at `second_m` (module docs).
pub fn isolated(config: &RecoveryConfig, nearest_m: f64, second_m: f64) -> bool {
    nearest_m <= config.relocalise_radius_m && nearest_m <= ISOLATION_RATIO * second_m
}

/// A crossing to reset on: the estimated pose `at` the crossing, the magnet it was and the bar's
/// lateral offset of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossed {
    /// The estimate at the crossing's mid-stamp.
    pub at: Pose,
    /// The magnet.
    pub magnet: Point,
    /// The decoded lateral offset, m.
    pub offset_m: f64,
}

/// Resets `ekf` on a crossing (module docs) with fix noise (along, lateral) variances
/// `fix_var_m2`, adding `bias_var` to the bias's variance; returns the new pose. The robot has
/// moved on since the crossing: that motion, as estimated, is kept (the reset moves the
/// estimate at the crossing onto the magnet and the present one with it, rigidly).
pub fn reset_on_magnet(
    ekf: &mut Ekf,
    config: &RecoveryConfig,
    crossed: Crossed,
    fix_var_m2: [f64; 2],
    mount_forward_m: f64,
    bias_var: f64,
) -> Pose {
    let now = ekf.pose();
    let heading = now.heading_rad;
    let at = crossed.at;
    let on = crate::hall::pose_on_magnet(crossed.magnet, crossed.offset_m, at.heading_rad, mount_forward_m);
    let pose = Pose::new(on.x_m + now.x_m - at.x_m, on.y_m + now.y_m - at.y_m, heading);
    let (s, c) = libm::sincos(heading);
    let floor = config.relocalise_position_std_m * config.relocalise_position_std_m;
    // R rotated from the bar's (along, lateral) axes into the world's.
    let [along, lateral] = fix_var_m2;
    let xx = c * c * along + s * s * lateral + floor;
    let yy = s * s * along + c * c * lateral + floor;
    let xy = s * c * (along - lateral);
    let heading_var =
        ekf.covariance()[(2, 2)] + config.relocalise_heading_std_rad * config.relocalise_heading_std_rad;
    ekf.reset_pose_with(pose, [[xx, xy], [xy, yy]], heading_var, bias_var);
    pose
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_isolated_rejections_in_a_row_make_it_lost_and_an_acceptance_confirms() {
        let config = RecoveryConfig::default();
        let mut r = Recovery::default();
        assert!(!r.rejected(&config));
        assert!(r.rejected(&config));
        assert!(r.lost);
        r.accepted();
        assert!(!r.lost && r.rejections == 0);
        // An acceptance between two rejections starts the count again.
        assert!(!r.rejected(&config));
        r.accepted();
        assert!(!r.rejected(&config));
        let never = RecoveryConfig { relocalise_after_rejections: 0, ..config };
        assert!(!(0..10).any(|_| r.rejected(&never)));
    }

    #[test]
    fn isolation_by_hand() {
        let config = RecoveryConfig::default();
        // 1 m spacing, 5 cm off the magnet: the next one is 0.95 m away.
        assert!(isolated(&config, 0.05, 0.95));
        // Halfway between two magnets: neither names itself.
        assert!(!isolated(&config, 0.5, 0.5));
        // A spurious magnet 0.3 m from a mapped one: too far to reset on.
        assert!(!isolated(&config, 0.3, 0.7));
        // 0.15 m off with the next at 0.5 m (0.5 m spacing): 0.15 > 0.125.
        assert!(!isolated(&config, 0.15, 0.5));
    }

    #[test]
    fn a_reset_puts_the_bar_over_the_magnet_with_the_fix_covariance() {
        let mut ekf = Ekf::new(Pose::new(1.0, 0.1, 0.0), 0.001, 0.001, 0.0001, 0.01);
        let config = RecoveryConfig { relocalise_position_std_m: 0.0, ..RecoveryConfig::default() };
        let magnet = Point::new(1.05, 0.0);
        // Heading 0, bar 0.2 m ahead, the magnet 3 mm left of the bar's centre: the axle is at
        // x = 1.05 − 0.2, y = −0.003.
        // The crossing was 1 cm back (x = 0.99 estimated): the reset keeps that 1 cm.
        let crossed = Crossed { at: Pose::new(0.99, 0.1, 0.0), magnet, offset_m: 0.003 };
        let pose = reset_on_magnet(&mut ekf, &config, crossed, [4e-6, 1e-6], 0.2, 2e-8);
        assert!((pose.x_m - 0.86).abs() < 1e-12 && (pose.y_m + 0.003).abs() < 1e-12);
        let p = ekf.covariance();
        assert!((p[(0, 0)] - 4e-6).abs() < 1e-18 && (p[(1, 1)] - 1e-6).abs() < 1e-18);
        assert!(p[(0, 1)].abs() < 1e-18);
        let heading_var = 1e-6 + 1f64.to_radians().powi(2);
        assert!((p[(2, 2)] - heading_var).abs() < 1e-15);
        assert!((p[(3, 3)] - (1e-8 + 2e-8)).abs() < 1e-18);
    }
}
