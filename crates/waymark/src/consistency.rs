//! The filter's consistency over a run, as CONTRACT.md's `summary.json` `consistency` reports
//! it (Bar-Shalom, Li and Kirubarajan, "Estimation with Applications to Tracking and
//! Navigation", 2001, §5.4).
//!
//! - Position NEES: eᵀ P⁻¹ e with e = estimate − truth (x, y) and P the estimate's full 2×2
//!   position covariance; 2 degrees of freedom, so its mean is 2 for a consistent filter.
//! - Heading NEES: e_θ² / P_θθ with e_θ wrapped to (−π, π]; 1 degree of freedom.
//! - NIS of the accepted magnet fixes: their Mahalanobis distance² (the fix's innovation against
//!   its own covariance S); 2 degrees of freedom.
//!
//! NEES is averaged over the ticks while the true robot moves (|v| ≥ 0.01 m/s or
//! |ω| ≥ 0.01 rad/s), so that standing at the start or the goal does not dilute it. A mean with
//! nothing to average is null.

use crate::metrics::round;
use serde::Serialize;
use waymark_core::angle::angle_diff;
use waymark_core::ekf::Ekf;
use waymark_core::geometry::Pose;

/// The moving rule: |v| ≥ this, m/s, or |ω| ≥ [`MOVING_OMEGA_RADPS`].
pub const MOVING_V_MPS: f64 = 0.01;
pub const MOVING_OMEGA_RADPS: f64 = 0.01;

/// `summary.json`'s `consistency`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ConsistencyStats {
    pub nees_position_mean: Option<f64>,
    pub nees_heading_mean: Option<f64>,
    pub nis_mean: Option<f64>,
}

/// A running mean.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Mean {
    sum: f64,
    n: u64,
}

impl Mean {
    fn add(&mut self, x: f64) {
        if x.is_finite() {
            self.sum += x;
            self.n += 1;
        }
    }
    fn value(&self) -> Option<f64> {
        (self.n > 0).then(|| round(self.sum / self.n as f64))
    }
}

/// NEES and NIS as a run goes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Consistency {
    position: Mean,
    heading: Mean,
    fixes: Mean,
}

/// eᵀ P⁻¹ e for a 2-vector and a symmetric 2×2 covariance [[pxx, pxy], [pxy, pyy]]; `None`
/// where P is not positive definite.
pub fn nees_2d((ex, ey): (f64, f64), pxx: f64, pxy: f64, pyy: f64) -> Option<f64> {
    let det = pxx * pyy - pxy * pxy;
    (pxx > 0.0 && det > 0.0).then(|| (pyy * ex * ex - 2.0 * pxy * ex * ey + pxx * ey * ey) / det)
}

impl Consistency {
    /// One tick: the truth, its twist (v, ω) and the filter.
    pub fn observe(&mut self, truth: Pose, (v, omega): (f64, f64), ekf: &Ekf) {
        if v.abs() < MOVING_V_MPS && omega.abs() < MOVING_OMEGA_RADPS {
            return;
        }
        let estimate = ekf.pose();
        let p = ekf.covariance();
        let e = (estimate.x_m - truth.x_m, estimate.y_m - truth.y_m);
        if let Some(nees) = nees_2d(e, p[(0, 0)], p[(0, 1)], p[(1, 1)]) {
            self.position.add(nees);
        }
        let p_heading = p[(2, 2)];
        if p_heading > 0.0 {
            let e_heading = angle_diff(estimate.heading_rad, truth.heading_rad);
            self.heading.add(e_heading * e_heading / p_heading);
        }
    }

    /// One accepted magnet fix, with its Mahalanobis distance².
    pub fn fix(&mut self, mahalanobis2: f64) {
        self.fixes.add(mahalanobis2);
    }

    pub fn stats(&self) -> ConsistencyStats {
        ConsistencyStats {
            nees_position_mean: self.position.value(),
            nees_heading_mean: self.heading.value(),
            nis_mean: self.fixes.value(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nees_by_hand() {
        // Diagonal: (0.1² / 0.01) + (0.2² / 0.04) = 1 + 1.
        assert!((nees_2d((0.1, 0.2), 0.01, 0.0, 0.04).expect("PD") - 2.0).abs() < 1e-12);
        // Correlated: P = [[2, 1], [1, 2]], P⁻¹ = [[2, −1], [−1, 2]] / 3; e = (1, 1): 2/3.
        assert!((nees_2d((1.0, 1.0), 2.0, 1.0, 2.0).expect("PD") - 2.0 / 3.0).abs() < 1e-12);
        // e along the long axis of a thin ellipse is cheap, across it dear.
        let along = nees_2d((1.0, 1.0), 1.0, 0.99, 1.0).expect("PD");
        let across = nees_2d((1.0, -1.0), 1.0, 0.99, 1.0).expect("PD");
        assert!(across > 100.0 * along, "{along} {across}");
        assert_eq!(nees_2d((1.0, 0.0), 1.0, 1.0, 1.0), None, "singular");
    }

    #[test]
    fn means_with_nothing_to_average_are_null() {
        let mut c = Consistency::default();
        assert_eq!(c.stats(), ConsistencyStats::default());
        c.fix(1.0);
        c.fix(3.0);
        c.fix(f64::NAN);
        assert_eq!(c.stats().nis_mean, Some(2.0));
    }
}
