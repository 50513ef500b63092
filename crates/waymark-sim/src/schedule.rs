//! Integer sampling schedules: sample n of a sensor at `rate_hz` with `phase` is due at
//! floor((n + phase_num/phase_den)·10⁶/rate_hz) µs, computed from integers each time, never
//! accumulated.

/// When the samples of one sensor are due.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Schedule {
    rate_hz: f64,
    /// Offset of the first sample as a fraction of the period: `phase_num / phase_den`.
    phase_num: u64,
    phase_den: u64,
    next: u64,
    /// When sample `next` is due, µs (computed once per sample, not once per tick).
    next_due_us: u64,
}

impl Schedule {
    pub fn new(rate_hz: f64) -> Self {
        Self::with_phase(rate_hz, 0, 1)
    }

    pub fn with_phase(rate_hz: f64, phase_num: u64, phase_den: u64) -> Self {
        let mut schedule = Self { rate_hz, phase_num, phase_den: phase_den.max(1), next: 0, next_due_us: 0 };
        schedule.next_due_us = schedule.due_us(0);
        schedule
    }

    fn due_us(&self, n: u64) -> u64 {
        let periods = n as f64 + self.phase_num as f64 / self.phase_den as f64;
        libm::floor(periods * 1e6 / self.rate_hz) as u64
    }

    /// True (once per sample) when a sample is due at or before `now_us`. Samples that fell due
    /// more than once since the last call are taken as one: a sensor cannot sample faster than
    /// the simulation ticks.
    pub fn take_due(&mut self, now_us: u64) -> bool {
        self.take_due_at(now_us).is_some()
    }

    /// As [`Self::take_due`], with when the sample taken was due, µs: the latest due time at or
    /// before `now_us`.
    pub fn take_due_at(&mut self, now_us: u64) -> Option<u64> {
        if self.next_due_us > now_us {
            return None;
        }
        let mut due = self.next_due_us;
        while self.next_due_us <= now_us {
            due = self.next_due_us;
            self.next += 1;
            self.next_due_us = self.due_us(self.next);
        }
        Some(due)
    }

    pub fn period_s(&self) -> f64 {
        1.0 / self.rate_hz
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_phase_puts_the_samples_between_the_ticks_and_says_when() {
        // 100 Hz a quarter period late: due at 2.5, 12.5, 22.5 ms; on 10 ms ticks each is taken
        // at the tick after it, and said to be due when it was.
        let mut s = Schedule::with_phase(100.0, 1, 4);
        assert_eq!(s.take_due_at(0), None);
        assert_eq!(s.take_due_at(10_000), Some(2_500));
        assert_eq!(s.take_due_at(20_000), Some(12_500));
        // Two due since the last call: one sample, the later.
        assert_eq!(s.take_due_at(40_000), Some(32_500));
    }

    #[test]
    fn hundred_hz_on_a_hundred_hz_tick_samples_every_tick() {
        let mut s = Schedule::new(100.0);
        let taken = (0..1000u64).filter(|k| s.take_due(k * 10_000)).count();
        assert_eq!(taken, 1000);
    }

    #[test]
    fn ten_hz_with_phase_samples_every_tenth_tick_shifted() {
        // Sensor 3 of 12 at 10 Hz: due at (n + 3/12)·100 ms = 25 ms, 125 ms, ...
        let mut s = Schedule::with_phase(10.0, 3, 12);
        let ticks: Vec<u64> = (0..40u64).filter(|k| s.take_due(k * 10_000)).collect();
        assert_eq!(ticks, vec![3, 13, 23, 33]);
    }
}
