//! Seeded noise: one independent ChaCha8 stream per noise source, all from the run's seed.
//!
//! A stream is `ChaCha8Rng::seed_from_u64(seed)` with its own stream number, so adding a noise
//! source never shifts the numbers another one draws. Normal deviates use the Box–Muller
//! transform on two uniform draws in (0, 1].

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The noise sources, each with its own stream number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u64)]
pub enum Source {
    SlipLeft = 1,
    SlipRight = 2,
    Gyro = 3,
    GyroBiasWalk = 4,
    Sonar = 5,
    SonarFaults = 6,
    Hall = 7,
    Faults = 8,
    Placement = 9,
    HallClock = 10,
}

/// One independent stream of random numbers.
#[derive(Clone, Debug)]
pub struct Stream {
    rng: ChaCha8Rng,
}

impl Stream {
    pub fn new(seed: u64, source: Source) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(source as u64);
        Self { rng }
    }

    /// Uniform in (0, 1].
    pub fn uniform(&mut self) -> f64 {
        ((self.rng.next_u64() >> 11) as f64 + 1.0) * (1.0 / (1u64 << 53) as f64)
    }

    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform();
        let u2 = self.uniform();
        libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(2.0 * core::f64::consts::PI * u2)
    }

    /// Normal with standard deviation `std`; exactly 0 when `std` is 0 (no draw is wasted
    /// either way: the stream advances the same).
    pub fn gaussian(&mut self, std: f64) -> f64 {
        let n = self.normal();
        if std == 0.0 {
            0.0
        } else {
            std * n
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_reproducible_and_independent() {
        let a: Vec<f64> = (0..5)
            .map({
                let mut s = Stream::new(7, Source::Gyro);
                move |_| s.normal()
            })
            .collect();
        let b: Vec<f64> = (0..5)
            .map({
                let mut s = Stream::new(7, Source::Gyro);
                move |_| s.normal()
            })
            .collect();
        let c: Vec<f64> = (0..5)
            .map({
                let mut s = Stream::new(7, Source::Sonar);
                move |_| s.normal()
            })
            .collect();
        assert_eq!(a, b);
        assert_ne!(a, c);
    }

    #[test]
    fn normal_moments() {
        let mut s = Stream::new(1, Source::SlipLeft);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| s.normal()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n as f64;
        // Standard errors: 1/√n ≈ 0.0022 for the mean, √(2/n) ≈ 0.0032 for the variance.
        assert!(mean.abs() < 0.01 && (var - 1.0).abs() < 0.015, "mean {mean} var {var}");
    }
}
