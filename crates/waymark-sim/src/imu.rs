//! The gyro: true yaw rate plus a constant bias, a bias random walk and white noise, sampled at
//! `rate_hz`. Sample n reads ω_true + b₀ + w_n + ν_n with ν_n ~ N(0, σ), and the walk
//! w_n = w_(n−1) + σ_w·√T·N(0, 1), T the sample period.

use crate::noise::{Source, Stream};
use crate::schedule::Schedule;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GyroModel {
    pub rate_hz: f64,
    pub noise_std_radps: f64,
    pub bias_radps: f64,
    pub bias_walk_radps_per_sqrt_s: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GyroSample {
    pub stamp_us: u64,
    pub yaw_rate_radps: f64,
}

#[derive(Clone, Debug)]
pub struct Gyro {
    model: GyroModel,
    schedule: Schedule,
    walk_radps: f64,
    noise: Stream,
    walk: Stream,
}

impl Gyro {
    pub fn new(model: GyroModel, seed: u64) -> Self {
        Self {
            model,
            schedule: Schedule::new(model.rate_hz),
            walk_radps: 0.0,
            noise: Stream::new(seed, Source::Gyro),
            walk: Stream::new(seed, Source::GyroBiasWalk),
        }
    }

    /// The gyro's bias now (constant part plus walk), rad/s.
    pub fn bias_radps(&self) -> f64 {
        self.model.bias_radps + self.walk_radps
    }

    /// A reading if one is due at `now_us`, of the true yaw rate `true_rate_radps`.
    pub fn sample(&mut self, now_us: u64, true_rate_radps: f64) -> Option<GyroSample> {
        if !self.schedule.take_due(now_us) {
            return None;
        }
        let m = self.model;
        self.walk_radps +=
            self.walk.gaussian(m.bias_walk_radps_per_sqrt_s * libm::sqrt(self.schedule.period_s()));
        let yaw_rate_radps = true_rate_radps + self.bias_radps() + self.noise.gaussian(m.noise_std_radps);
        Some(GyroSample { stamp_us: now_us, yaw_rate_radps })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_reading_is_rate_plus_bias() {
        let model = GyroModel {
            rate_hz: 100.0,
            noise_std_radps: 0.01,
            bias_radps: 0.002,
            bias_walk_radps_per_sqrt_s: 0.0,
        };
        let mut gyro = Gyro::new(model, 3);
        let n = 40_000u64;
        let sum: f64 = (0..n).filter_map(|k| gyro.sample(k * 10_000, 0.5)).map(|s| s.yaw_rate_radps).sum();
        // Standard error 0.01/√40000 = 5e-5.
        assert!((sum / n as f64 - 0.502).abs() < 2.5e-4);
    }
}
