//! Adaptive noise: two process-noise intensities raised online when the fixes say the robot
//! wanders more than its configured model. Part of the [`Estimator`](super::Estimator).
//!
//! Inputs: normalised innovations squared r = ν²/S, one component at a time (1 degree of
//! freedom each; a crossing the gate rejected counts too, as the strongest evidence, when it is
//! unambiguous). Outputs: two variance scales λ ≥ 1, each with the rule below:
//! - **heading**, on the gyro-bias walk (σ_bw·√λ): fed by the lateral component of the magnet
//!   fixes, which a heading error drives (not by the heading fixes, which reuse those offsets:
//!   `magnets`);
//! - **travel**, on the wheels' travel noise (σ_w·√λ): fed by the along-track component of the
//!   magnet fixes, which slip and wheel size drive.
//!
//! Rule (innovation-based adaptive estimation, after Mehra, "Approaches to adaptive
//! filtering", IEEE TAC 1972, and Mohamed & Schwarz, "Adaptive Kalman filtering for INS/GPS",
//! J. Geodesy 1999, in the scaled-Q form):
//!
//! λ ← clamp(λ·exp(κ·(min(r, r_max) − 1)), 1, λ_max)
//!
//! - A consistent filter has E\[r\] = 1, so λ does not drift: κ·(r − 1) has mean zero, and the
//!   floor at 1 keeps the filter no more confident than its configured model.
//! - A bias that walks faster gives r > 1 fix after fix, and λ grows geometrically until the
//!   filter's heading uncertainty covers its errors; when the fixes agree again (r < 1), λ
//!   comes back down as slowly.
//! - r is clipped at r_max so that one wild fix cannot multiply λ by more than
//!   exp(κ·(r_max − 1)).
//! - The heading scale starts at λ₀ (`initial_heading_scale`, 30: a bias walk √30 ≈ 5.5 times
//!   the configured one, a poor MEMS part's), a prior on the intensity as the initial
//!   covariance is one on the state. The first fixes cannot show a fast walk: its heading error
//!   grows as t^(3/2) and a lateral fix reads only what has built up, so a scale starting at 1
//!   would be over-confident for the first third of such a run. On a nominal gyro the fixes
//!   bring λ down to 1 within nine magnets (κ = 0.4: by e^(−0.4) per fix with r ≈ 0). Without the
//!   Hall bar (`encoder+imu`) no fix will, and the scale starts at 1.
//!
//! Why these two: the bias walk is the intensity a gyro's data sheet leaves most open (it varies
//! with temperature and from part to part, by an order of magnitude), and the wheels' slip
//! depends on the floor. The defaults are a nominal robot's; the scales only ever widen them.

/// The adaptation's settings (in [`EstimatorConfig`](super::EstimatorConfig)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveNoise {
    /// Adapt at all.
    pub enabled: bool,
    /// κ: the log-step per unit of excess normalised innovation.
    pub gain: f64,
    /// r_max: a heading fix's r is clipped here.
    pub max_innovation_ratio: f64,
    /// λ_max: the most a variance is scaled by.
    pub max_scale: f64,
    /// λ₀: the heading scale a run starts from (module docs), in [1, λ_max].
    pub initial_heading_scale: f64,
}

impl Default for AdaptiveNoise {
    fn default() -> Self {
        Self {
            enabled: true,
            gain: 0.4,
            max_innovation_ratio: 9.0,
            max_scale: 100.0,
            initial_heading_scale: 30.0,
        }
    }
}

/// One adapted scale λ (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NoiseScale {
    scale: f64,
}

impl Default for NoiseScale {
    fn default() -> Self {
        Self { scale: 1.0 }
    }
}

impl NoiseScale {
    /// A scale starting at `initial` (clamped to [1, λ_max]; 1 when adapting is off or
    /// `initial` is not finite).
    pub fn starting_at(settings: &AdaptiveNoise, initial: f64) -> Self {
        if !settings.enabled || !initial.is_finite() {
            return Self::default();
        }
        Self { scale: initial.clamp(1.0, settings.max_scale.max(1.0)) }
    }

    /// λ, the variance scale now.
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// The factor on σ_bw: √λ.
    pub fn std_factor(&self) -> f64 {
        libm::sqrt(self.scale)
    }

    /// One fix component with normalised innovation squared `ratio` (module docs). A non-finite
    /// ratio changes nothing.
    pub fn observe(&mut self, settings: &AdaptiveNoise, ratio: f64) {
        if !settings.enabled || !ratio.is_finite() || ratio < 0.0 {
            return;
        }
        let excess = ratio.min(settings.max_innovation_ratio) - 1.0;
        let next = self.scale * libm::exp(settings.gain * excess);
        self.scale = next.clamp(1.0, settings.max_scale.max(1.0));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn consistent_fixes_leave_the_scale_at_one() {
        let mut s = NoiseScale::default();
        for _ in 0..50 {
            s.observe(&AdaptiveNoise::default(), 1.0);
        }
        assert_eq!(s.scale(), 1.0);
        // Fixes that agree better than expected cannot make the filter more confident.
        s.observe(&AdaptiveNoise::default(), 0.0);
        assert_eq!(s.scale(), 1.0);
    }

    #[test]
    fn persistent_excess_grows_the_scale_geometrically_up_to_its_cap() {
        let settings = AdaptiveNoise { gain: 0.1, ..AdaptiveNoise::default() };
        let mut s = NoiseScale::default();
        s.observe(&settings, 3.0);
        // exp(0.1·2) by hand.
        assert!((s.scale() - 1.221_402_758).abs() < 1e-9);
        s.observe(&settings, 3.0);
        assert!((s.scale() - 1.491_824_698).abs() < 1e-9);
        // A wild fix counts as r_max = 9: exp(0.8) more.
        s.observe(&settings, 1e6);
        assert!((s.scale() - 1.491_824_698 * 0.8f64.exp()).abs() < 1e-9);
        for _ in 0..100 {
            s.observe(&settings, 9.0);
        }
        assert_eq!(s.scale(), 100.0);
        assert_eq!(s.std_factor(), 10.0);
        // And back down as fixes agree: exp(−0.1) each.
        s.observe(&settings, 0.0);
        assert!((s.scale() - 100.0 * (-0.1f64).exp()).abs() < 1e-9);
    }

    #[test]
    fn the_heading_scale_starts_at_its_prior_within_the_bounds_and_falls_on_quiet_fixes() {
        let settings = AdaptiveNoise::default();
        let mut s = NoiseScale::starting_at(&settings, settings.initial_heading_scale);
        assert_eq!(s.scale(), 30.0);
        // Five fixes with r = 0: 30·e^(−2) by hand (κ = 0.4); the ninth reaches the floor
        // (30·e^(−3.6) = 0.82).
        for _ in 0..5 {
            s.observe(&settings, 0.0);
        }
        assert!((s.scale() - 30.0 * (-2.0f64).exp()).abs() < 1e-9);
        for _ in 0..3 {
            s.observe(&settings, 0.0);
        }
        assert!(s.scale() > 1.0);
        s.observe(&settings, 0.0);
        assert_eq!(s.scale(), 1.0);
        // Clamped to [1, λ_max]; 1 when adapting is off or the prior is not finite.
        assert_eq!(NoiseScale::starting_at(&settings, 1e6).scale(), 100.0);
        assert_eq!(NoiseScale::starting_at(&settings, 0.2).scale(), 1.0);
        assert_eq!(NoiseScale::starting_at(&settings, f64::NAN).scale(), 1.0);
        let off = AdaptiveNoise { enabled: false, ..settings };
        assert_eq!(NoiseScale::starting_at(&off, 30.0).scale(), 1.0);
    }

    #[test]
    fn disabled_or_non_finite_changes_nothing() {
        let mut s = NoiseScale::default();
        s.observe(&AdaptiveNoise { enabled: false, ..AdaptiveNoise::default() }, 9.0);
        s.observe(&AdaptiveNoise::default(), f64::NAN);
        assert_eq!(s.scale(), 1.0);
    }
}
