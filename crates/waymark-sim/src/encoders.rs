//! Wheel encoders: integer counts of each wheel's rotation, `ticks_per_rev` a turn, sampled at
//! `rate_hz`. They count rotation, not ground travel: a wheel of the wrong diameter or one that
//! slips fools them, as on a real robot.

use crate::schedule::Schedule;

/// An encoder reading: cumulative counts, left and right.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EncoderSample {
    pub stamp_us: u64,
    pub left_ticks: i64,
    pub right_ticks: i64,
}

#[derive(Clone, Debug)]
pub struct Encoders {
    ticks_per_rev: u32,
    schedule: Schedule,
}

impl Encoders {
    pub fn new(ticks_per_rev: u32, rate_hz: f64) -> Self {
        Self { ticks_per_rev, schedule: Schedule::new(rate_hz) }
    }

    /// Count of one wheel turned by `angle_rad` from its start.
    pub fn count(&self, angle_rad: f64) -> i64 {
        libm::floor(angle_rad / (2.0 * core::f64::consts::PI) * self.ticks_per_rev as f64) as i64
    }

    /// A reading if one is due at `now_us`.
    pub fn sample(&mut self, now_us: u64, wheel_angles_rad: [f64; 2]) -> Option<EncoderSample> {
        self.schedule.take_due(now_us).then(|| EncoderSample {
            stamp_us: now_us,
            left_ticks: self.count(wheel_angles_rad[0]),
            right_ticks: self.count(wheel_angles_rad[1]),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_by_hand() {
        let e = Encoders::new(4096, 100.0);
        assert_eq!(e.count(2.0 * core::f64::consts::PI), 4096);
        assert_eq!(e.count(core::f64::consts::PI / 2.0 + 1e-9), 1024);
        assert_eq!(e.count(-1e-9), -1);
    }
}
