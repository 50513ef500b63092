//! The Lyapunov trajectory tracker (Kanayama et al., ICRA 1990; paper Eqs. 11-20 corrected).
//!
//! Inputs: the estimated pose (x, y, θ), the reference pose (x_r, y_r, θ_r) with its speeds
//! (v_r m/s, ω_r rad/s), gains k1 (1/s), k2 (1/m²), k3 (1/s). Output: the commanded twist (v, ω)
//! and the errors e in the robot's frame.
//!
//! Equations:
//! - Eq. 11: e1 = cos θ (x_r − x) + sin θ (y_r − y) (ahead), e2 = −sin θ (x_r − x) + cos θ (y_r − y)
//!   (left), e3 = wrap(θ_r − θ).
//! - Eq. 20: v = v_r cos e3 + k1 e1, ω = ω_r + k2 v_r sinc(e3) e2 + k3 e3 (ERRATA 18: sinc,
//!   finite at e3 = 0; e3 wrapped so a reference across ±π does not spin the robot round).
//! - Lyapunov function (ERRATA 15): V = k2 (e1² + e2²)/2 + e3²/2, whose derivative along the
//!   error dynamics is V̇ = −k1 k2 e1² − k3 e3² ≤ 0 (ERRATA 19: only semi-definite).
//!
//! - Damping at speed (Kanayama's linearisation about e = 0): e2'' + k3 e2' + k2 v_r² e2 = 0, so
//!   the lateral loop's natural frequency is ω_n = |v_r|√k2 and its damping ζ = k3/(2ω_n). With
//!   fixed gains ζ falls as the speed rises (k2 = 25, k3 = 3: ζ = 1.5 at 0.2 m/s, 0.3 at 1 m/s,
//!   where the robot oscillates). [`TrackerGains::damped`] raises k3 to 2ζ_min·|v_r|√k2 where the
//!   fixed k3 gives less than ζ_min (Kanayama et al. choose k3 = 2√k2 per unit speed for critical
//!   damping); at the paper's speeds the gains are unchanged.
//!
//! While v_r = 0 (before the start and after the stop), the e2 term vanishes: the tracker still
//! drives e1 and e3 to zero (v = k1 e1, ω = ω_r + k3 e3) but cannot remove a lateral error, as a
//! differential drive cannot move sideways. The navigator therefore judges arrival by its goal
//! tolerance, not by e2. Saturation is the caller's: the twist is scaled keeping its curvature
//! ([`DiffDrive::limit_keeping_curvature`](crate::kinematics::DiffDrive::limit_keeping_curvature)).

use crate::angle::{angle_diff, sinc};
use crate::geometry::Pose;
use crate::kinematics::Twist;

/// The gains of Eq. 20.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackerGains {
    /// k1: along-track gain, 1/s.
    pub k1_per_s: f64,
    /// k2: lateral gain, 1/m².
    pub k2_per_m2: f64,
    /// k3: heading gain, 1/s.
    pub k3_per_s: f64,
}

impl Default for TrackerGains {
    /// The fixture's gains (the paper gives none): k1 = 1, k2 = 25, k3 = 3.
    fn default() -> Self {
        Self { k1_per_s: 1.0, k2_per_m2: 25.0, k3_per_s: 3.0 }
    }
}

impl TrackerGains {
    /// The gains with k3 raised, if needed, so that the lateral loop's damping at speed `v_r_mps`
    /// is at least `min_damping_ratio` (module docs).
    pub fn damped(self, v_r_mps: f64, min_damping_ratio: f64) -> Self {
        let needed = 2.0 * min_damping_ratio * libm::fabs(v_r_mps) * libm::sqrt(self.k2_per_m2);
        Self { k3_per_s: self.k3_per_s.max(needed), ..self }
    }
}

/// Tracking errors in the robot's frame (Eq. 11): ahead, left (m) and heading (rad).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrackingError {
    /// e1: the reference ahead of the robot, m.
    pub along_m: f64,
    /// e2: the reference to the robot's left, m.
    pub lateral_m: f64,
    /// e3: the reference heading less the robot's, rad, wrapped.
    pub heading_rad: f64,
}

impl TrackingError {
    /// Eq. 11: the errors of `pose` against `reference`.
    pub fn between(pose: Pose, reference: Pose) -> Self {
        let (along_m, lateral_m) = pose.to_body(reference.position());
        Self { along_m, lateral_m, heading_rad: angle_diff(reference.heading_rad, pose.heading_rad) }
    }

    /// V = k2 (e1² + e2²)/2 + e3²/2.
    pub fn lyapunov(&self, gains: &TrackerGains) -> f64 {
        0.5 * gains.k2_per_m2 * (self.along_m * self.along_m + self.lateral_m * self.lateral_m)
            + 0.5 * self.heading_rad * self.heading_rad
    }
}

/// Eq. 20: the commanded twist and the errors it acted on.
pub fn track(
    gains: &TrackerGains,
    pose: Pose,
    reference: Pose,
    reference_twist: Twist,
) -> (Twist, TrackingError) {
    let e = TrackingError::between(pose, reference);
    let v_r = reference_twist.v_mps;
    let v_mps = v_r * libm::cos(e.heading_rad) + gains.k1_per_s * e.along_m;
    let omega_radps = reference_twist.omega_radps
        + gains.k2_per_m2 * v_r * sinc(e.heading_rad) * e.lateral_m
        + gains.k3_per_s * e.heading_rad;
    (Twist { v_mps, omega_radps }, e)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::integrate_arc;

    const GAINS: TrackerGains = TrackerGains { k1_per_s: 1.0, k2_per_m2: 25.0, k3_per_s: 3.0 };

    #[test]
    fn errors_by_hand() {
        // Robot at origin facing +y; reference 0.1 m ahead (+y) and 0.2 m to its right (+x).
        let pose = Pose::new(0.0, 0.0, core::f64::consts::FRAC_PI_2);
        let reference = Pose::new(0.2, 0.1, 0.0);
        let e = TrackingError::between(pose, reference);
        assert!((e.along_m - 0.1).abs() < 1e-12 && (e.lateral_m + 0.2).abs() < 1e-12);
        assert!((e.heading_rad + core::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let (cmd, _) = track(&GAINS, pose, reference, Twist { v_mps: 0.2, omega_radps: 0.0 });
        let s = libm::sin(-core::f64::consts::FRAC_PI_2) / -core::f64::consts::FRAC_PI_2;
        assert!((cmd.v_mps - (0.0 + 0.1)).abs() < 1e-12);
        let omega = 25.0 * 0.2 * s * -0.2 + 3.0 * -core::f64::consts::FRAC_PI_2;
        assert!((cmd.omega_radps - omega).abs() < 1e-12);
    }

    /// Closed loop on perfect kinematics along a straight reference at 0.2 m/s.
    fn converge_from(offset: Pose) -> (f64, f64) {
        let dt = 0.01;
        let mut pose = offset;
        let mut v_max: f64 = 0.0;
        let mut lyapunov_rises = 0.0f64;
        let mut prev_v = f64::INFINITY;
        for k in 0..3000 {
            let t = k as f64 * dt;
            let reference = Pose::new(0.2 * t, 0.0, 0.0);
            let (cmd, e) = track(&GAINS, pose, reference, Twist { v_mps: 0.2, omega_radps: 0.0 });
            let v_l = e.lyapunov(&GAINS);
            if v_l > prev_v {
                lyapunov_rises = lyapunov_rises.max(v_l - prev_v);
            }
            prev_v = v_l;
            v_max = v_max.max(cmd.v_mps.abs());
            pose = integrate_arc(pose, cmd.v_mps * dt, cmd.omega_radps * dt);
        }
        let e = TrackingError::between(pose, Pose::new(0.2 * 30.0, 0.0, 0.0));
        (libm::hypot(e.along_m, e.lateral_m) + e.heading_rad.abs(), lyapunov_rises)
    }

    #[test]
    fn converges_from_position_and_heading_offsets() {
        for &(x, y, th) in &[(-0.1, 0.05, 0.0), (0.05, -0.1, 0.3), (0.0, 0.0, -0.5), (-0.2, 0.2, 0.8)] {
            let (err, rises) = converge_from(Pose::new(x, y, th));
            assert!(err < 1e-4, "from ({x},{y},{th}) residual {err}");
            // V decreases along the trajectory up to the O(dt²) of the discrete step.
            assert!(rises < 1e-3, "V rose by {rises}");
        }
    }

    #[test]
    fn at_rest_the_lateral_error_is_left_alone() {
        // v_r = 0: ω depends only on e3, v only on e1 (module docs).
        let pose = Pose::new(0.0, 0.0, 0.1);
        let with_lateral = track(&GAINS, pose, Pose::new(0.0, 0.05, 0.0), Twist::default()).0;
        let without = track(&GAINS, pose, Pose::new(0.0, 0.0, 0.0), Twist::default()).0;
        assert!((with_lateral.omega_radps - without.omega_radps).abs() < 1e-12);
        assert!((with_lateral.omega_radps - 3.0 * -0.1).abs() < 1e-12);
        assert!((with_lateral.v_mps - 0.05 * libm::sin(0.1)).abs() < 1e-12);
    }

    #[test]
    fn damping_raises_k3_only_at_speed() {
        // ζ = k3/(2|v|√k2): 1.5 at 0.2 m/s (kept), 0.3 at 1 m/s (raised to 0.7: k3 = 7).
        assert_eq!(GAINS.damped(0.2, 0.7), GAINS);
        let fast = GAINS.damped(-1.0, 0.7);
        assert!((fast.k3_per_s - 7.0).abs() < 1e-12 && fast.k2_per_m2 == 25.0);
    }

    /// The linearised lateral loop at v_r = 1 m/s settles without overshooting far when damped.
    #[test]
    fn converges_at_speed_on_an_arc_when_damped() {
        // Reference: r = 1 m circle at 1 m/s (ω_r = 1 rad/s); robot starts 5 cm outside it.
        let dt = 0.001;
        let mut overshoots = [0.0; 2];
        for (i, gains) in [GAINS.damped(1.0, 0.7), GAINS].into_iter().enumerate() {
            let mut pose = Pose::new(0.0, -0.05, 0.0);
            let mut worst_after_overshoot: f64 = 0.0;
            let mut crossed = false;
            for k in 0..8000 {
                let t = k as f64 * dt;
                let reference = Pose::new(libm::sin(t), 1.0 - libm::cos(t), t);
                let (cmd, e) = track(&gains, pose, reference, Twist { v_mps: 1.0, omega_radps: 1.0 });
                if e.lateral_m < 0.0 {
                    crossed = true;
                }
                if crossed {
                    worst_after_overshoot = worst_after_overshoot.max(-e.lateral_m);
                }
                pose = integrate_arc(pose, cmd.v_mps * dt, cmd.omega_radps * dt);
            }
            let reference = Pose::new(libm::sin(8.0), 1.0 - libm::cos(8.0), 8.0);
            let e = TrackingError::between(pose, reference);
            assert!(libm::hypot(e.along_m, e.lateral_m) < 1e-4, "residual {e:?}");
            overshoots[i] = worst_after_overshoot / 0.05;
        }
        // Overshoot past the reference as a share of the 5 cm start. The linearised loop's closed
        // form exp(−πζ/√(1 − ζ²)) gives 4.6 % at ζ = 0.7 and 37 % at the fixed gains' ζ = 0.3;
        // the full loop (e1 and e3 coupled) measured 9.6 % and 38 %.
        assert!(overshoots[0] < 0.12, "damped overshoot {}", overshoots[0]);
        assert!(overshoots[1] > 0.30, "undamped overshoot {}", overshoots[1]);
    }

    #[test]
    fn heading_error_wraps() {
        let pose = Pose::new(0.0, 0.0, 3.1);
        let reference = Pose::new(0.0, 0.0, -3.1);
        let e = TrackingError::between(pose, reference);
        assert!((e.heading_rad - (2.0 * core::f64::consts::PI - 6.2)).abs() < 1e-12);
    }
}
