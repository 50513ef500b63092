//! The gyro: true yaw rate plus a constant bias, a bias random walk and white noise, sampled at
//! `rate_hz`. Sample n reads ω̄_true + b₀ + w_n + ν_n with ν_n ~ N(0, σ), and the walk
//! w_n = w_(n−1) + σ_w·√T·N(0, 1), T the sample period. ω̄_true is the mean true rate over the
//! ticks since the previous sample, as a MEMS gyro's decimation filter averages its rate over
//! its output period: a gyro slower than the simulation's tick does not alias the rate's
//! tick-to-tick variation into heading error.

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
    /// The true rates since the last sample: their sum and count.
    rate_sum_radps: f64,
    rates: u32,
    noise: Stream,
    walk: Stream,
}

impl Gyro {
    pub fn new(model: GyroModel, seed: u64) -> Self {
        Self {
            model,
            schedule: Schedule::new(model.rate_hz),
            walk_radps: 0.0,
            rate_sum_radps: 0.0,
            rates: 0,
            noise: Stream::new(seed, Source::Gyro),
            walk: Stream::new(seed, Source::GyroBiasWalk),
        }
    }

    /// The gyro's bias now (constant part plus walk), rad/s.
    pub fn bias_radps(&self) -> f64 {
        self.model.bias_radps + self.walk_radps
    }

    /// Called every tick with the true yaw rate over that tick: a reading if one is due at
    /// `now_us`, of the mean true rate since the last one.
    pub fn sample(&mut self, now_us: u64, tick_rate_radps: f64) -> Option<GyroSample> {
        self.rate_sum_radps += tick_rate_radps;
        self.rates += 1;
        if !self.schedule.take_due(now_us) {
            return None;
        }
        let true_rate_radps = self.rate_sum_radps / f64::from(self.rates);
        (self.rate_sum_radps, self.rates) = (0.0, 0);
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

    /// A 100 Hz gyro with white noise and a constant bias, no walk.
    fn model(noise_std_radps: f64, bias_radps: f64) -> GyroModel {
        GyroModel { rate_hz: 100.0, noise_std_radps, bias_radps, bias_walk_radps_per_sqrt_s: 0.0 }
    }

    #[test]
    fn mean_reading_is_rate_plus_bias() {
        let mut gyro = Gyro::new(model(0.01, 0.002), 3);
        let n = 40_000u64;
        let sum: f64 = (0..n).filter_map(|k| gyro.sample(k * 10_000, 0.5)).map(|s| s.yaw_rate_radps).sum();
        // Standard error 0.01/√40000 = 5e-5.
        assert!((sum / n as f64 - 0.502).abs() < 2.5e-4);
    }

    #[test]
    fn a_slow_gyro_reads_the_mean_rate_of_the_ticks_since_its_last_sample() {
        let mut gyro = Gyro::new(model(0.0, 0.0), 1);
        // Ticks of 5 ms, the rate alternating 0.1 and 0.3 rad/s: each 10 ms sample reads 0.2.
        let readings: Vec<f64> = (0..40u64)
            .filter_map(|k| gyro.sample(k * 5_000, if k % 2 == 0 { 0.1 } else { 0.3 }))
            .map(|s| s.yaw_rate_radps)
            .collect();
        assert!(readings.len() >= 19);
        for r in &readings[1..] {
            assert!((r - 0.2).abs() < 1e-12, "{r}");
        }
    }
}
