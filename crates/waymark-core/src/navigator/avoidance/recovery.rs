//! Recovery: what the robot does when no direction is admissible and no plan leads round, and
//! when it stops trying.
//!
//! Inputs: the robot's pose, the target's direction (rad), whether the way behind is clear, the
//! robot's progress along its route (m) and the time (µs). Outputs: the next recovery manoeuvre,
//! if any is left, and whether the retries are over.
//!
//! - As Nav2's recovery behaviours: first turn on the spot for `SPIN_US` at `SPIN_RADPS`
//!   (safe for a round footprint; the forward-looking sonars look again and clear what they no
//!   longer see), toward the target, or the other way on alternate tries when facing it
//!   already, at most `MAX_SPINS` times; then back up `BACK_UP_M` at `BACK_UP_MPS` when the grid
//!   shows nothing behind, at most `MAX_BACK_UPS` times per obstacle.
//! - The retry clock starts when avoidance begins, and restarts whenever the robot's progress
//!   along the route has grown by `PROGRESS_M` since (entering avoidance again does not restart
//!   it: a robot held in place that enters and leaves avoidance over and over still gives up). When it has run `blocked_retry_us` (no
//!   way through, or a way round that leads nowhere), the navigator gives up (`gave_up`, reason
//!   `blocked`): it never stands, or wanders, silently until a caller's time limit.

use crate::angle::wrap_angle;
use crate::geometry::Pose;
use crate::navigator::supervisor::Manoeuvre;
use crate::Stamp;

/// How long a look-round spin lasts and how fast it turns.
pub const SPIN_US: u64 = 2_500_000;
/// The spin's turn rate, rad/s.
pub const SPIN_RADPS: f64 = 0.6;
/// Spins per obstacle.
pub const MAX_SPINS: u32 = 3;
/// How far and how fast a back-up goes.
pub const BACK_UP_M: f64 = 0.3;
/// The back-up's speed, m/s.
pub const BACK_UP_MPS: f64 = 0.05;
/// Back-ups per obstacle.
pub const MAX_BACK_UPS: u32 = 3;
/// A target within this of the heading counts as ahead: the first spin turns left, rad.
const FACING_TARGET_RAD: f64 = 0.2;
/// Progress along the route that restarts the retry clock, m.
pub const PROGRESS_M: f64 = 0.5;

/// The recoveries used on the present obstacle and the retry clock.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Recovery {
    spins: u32,
    back_ups: u32,
    /// Since when, and from what progress along the route, there has been no way through.
    stuck: Option<(Stamp, f64)>,
}

impl Recovery {
    /// Progress made: every recovery is available again and the retry clock stops.
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// A new obstacle: the spins and back-ups are available again; the retry clock keeps
    /// running (only progress along the route stops it).
    pub fn new_obstacle(&mut self) {
        self.spins = 0;
        self.back_ups = 0;
    }

    /// Avoiding at `now` with progress `progress_s_m`: starts the retry clock if it is not
    /// running.
    pub fn watch(&mut self, now: Stamp, progress_s_m: f64) {
        self.stuck.get_or_insert((now, progress_s_m));
    }

    /// Whether the retries are over at `now` (module docs), restarting the clock on progress.
    pub fn exhausted(&mut self, now: Stamp, progress_s_m: f64, retry_us: u64) -> bool {
        match self.stuck {
            Some((_, from)) if progress_s_m >= from + PROGRESS_M => {
                self.reset();
                self.watch(now, progress_s_m);
                false
            }
            Some((since, _)) => now.saturating_sub(since) >= retry_us,
            None => false,
        }
    }

    /// The next manoeuvre, if one is left: a spin, then a back-up if `rear_clear`.
    pub fn next(&mut self, pose: Pose, now: Stamp, target_rad: f64, rear_clear: bool) -> Option<Manoeuvre> {
        if self.spins < MAX_SPINS {
            self.spins += 1;
            let error = wrap_angle(target_rad - pose.heading_rad);
            let toward = if libm::fabs(error) > FACING_TARGET_RAD { error } else { 1.0 };
            let sign = if self.spins % 2 == 0 { -1.0 } else { 1.0 };
            let omega_radps = libm::copysign(SPIN_RADPS, toward) * sign;
            return Some(Manoeuvre::Spinning { until: now + SPIN_US, omega_radps });
        }
        if self.back_ups < MAX_BACK_UPS && rear_clear {
            self.back_ups += 1;
            return Some(Manoeuvre::BackingUp { from: pose.position() });
        }
        None
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::{vec, vec::Vec};

    #[test]
    fn spins_then_back_ups_then_nothing() {
        let mut r = Recovery::default();
        let pose = Pose::new(0.0, 0.0, 0.0);
        // Target 90° left: the first spin turns left, the second right, the third left.
        let omegas: Vec<f64> = (0..3)
            .map(|_| match r.next(pose, 0, core::f64::consts::FRAC_PI_2, true) {
                Some(Manoeuvre::Spinning { until, omega_radps }) => {
                    assert_eq!(until, SPIN_US);
                    omega_radps
                }
                other => panic!("a spin, got {other:?}"),
            })
            .collect();
        assert_eq!(omegas, vec![SPIN_RADPS, -SPIN_RADPS, SPIN_RADPS]);
        // No back-up while the rear is blocked; then three, then none.
        assert_eq!(r.next(pose, 0, 0.0, false), None);
        for _ in 0..MAX_BACK_UPS {
            assert!(matches!(r.next(pose, 0, 0.0, true), Some(Manoeuvre::BackingUp { .. })));
        }
        assert_eq!(r.next(pose, 0, 0.0, true), None);
        r.reset();
        assert!(matches!(r.next(pose, 0, 0.0, true), Some(Manoeuvre::Spinning { .. })));
        // A new obstacle renews the manoeuvres but not the clock.
        r.watch(0, 0.0);
        r.new_obstacle();
        assert!(matches!(r.next(pose, 0, 0.0, true), Some(Manoeuvre::Spinning { .. })));
        assert!(r.exhausted(30_000_000, 0.0, 30_000_000));
    }

    #[test]
    fn the_retry_clock_runs_from_the_first_dead_end_and_restarts_on_progress() {
        let mut r = Recovery::default();
        let retry = 30_000_000;
        assert!(!r.exhausted(100_000_000, 0.0, retry), "no clock before a dead end");
        r.watch(1_000_000, 2.0);
        r.watch(5_000_000, 2.0); // already running: unchanged
        assert!(!r.exhausted(30_999_999, 2.4, retry));
        assert!(r.exhausted(31_000_000, 2.4, retry));
        // Progress of 0.5 m restarts it at once (and the recoveries).
        assert!(!r.exhausted(31_000_000, 2.5, retry));
        r.watch(40_000_000, 2.5); // running: unchanged
        assert!(!r.exhausted(60_999_999, 2.5, retry) && r.exhausted(61_000_000, 2.5, retry));
    }
}
