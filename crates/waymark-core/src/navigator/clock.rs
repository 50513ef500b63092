//! The reference clock: what time the timed reference reads, and the only place that changes it.
//!
//! Inputs: control stamps (µs), the rate at which the reference should run (1 tracking; the
//! degraded ratio while slowed; 0 while the robot stands, calibrates or avoids), and re-timing
//! requests. Output: the reference time t (s) since the route started.
//!
//! Equations: the clock starts at the first control stamp t₀ with the reference at 0; between two
//! control stamps it advances by rate·Δt; a re-time sets it to the profile's time at the arc
//! length where the robot is (so that after a rejoin the reference neither races ahead nor
//! waits behind). It is kept as an integer lag δ (µs) behind the robot's clock:
//! t = (now − t₀ − δ)·10⁻⁶, and δ grows by (1 − rate)·Δt.

use crate::Stamp;

/// The reference clock (module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReferenceClock {
    origin: Option<Stamp>,
    lag_us: i64,
    last: Option<Stamp>,
}

impl ReferenceClock {
    /// Starts the clock at `now` if it has not started; returns the start stamp.
    pub fn start(&mut self, now: Stamp) -> Stamp {
        *self.origin.get_or_insert(now)
    }

    /// Stamps since the clock started (0 before it has).
    pub fn since_start_us(&self, now: Stamp) -> u64 {
        self.origin.map_or(0, |o| now.saturating_sub(o))
    }

    /// Advances the clock to `now`, the reference running at `rate` (in [0, 1]) since the last
    /// call.
    pub fn advance(&mut self, now: Stamp, rate: f64) {
        if let Some(previous) = self.last.replace(now) {
            let lost = now.saturating_sub(previous) as f64 * (1.0 - rate.clamp(0.0, 1.0));
            self.lag_us = self.lag_us.saturating_add(lost as i64);
        }
    }

    /// Sets the reference time at `now` to `t_s`.
    pub fn retime(&mut self, now: Stamp, t_s: f64) {
        let origin = self.start(now);
        let elapsed_us = now.saturating_sub(origin) as i64;
        self.lag_us = elapsed_us - (t_s * 1e6) as i64;
    }

    /// The reference time at `now`, seconds.
    pub fn t_s(&self, now: Stamp) -> f64 {
        let elapsed_us = self.since_start_us(now) as i64;
        (elapsed_us - self.lag_us) as f64 * 1e-6
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pause_holds_the_reference_and_a_slow_down_scales_it() {
        let mut clock = ReferenceClock::default();
        clock.start(1_000_000);
        clock.advance(1_000_000, 1.0);
        clock.advance(2_000_000, 1.0);
        assert_eq!(clock.t_s(2_000_000), 1.0);
        // Paused for 0.5 s: the reference still reads 1.0 s.
        clock.advance(2_500_000, 0.0);
        assert_eq!(clock.t_s(2_500_000), 1.0);
        // At half rate for 1 s: 0.5 s more.
        clock.advance(3_500_000, 0.5);
        assert_eq!(clock.t_s(3_500_000), 1.5);
    }

    #[test]
    fn a_retime_reads_the_given_time_and_runs_on_from_it() {
        let mut clock = ReferenceClock::default();
        clock.start(0);
        clock.advance(0, 1.0);
        clock.advance(4_000_000, 0.0);
        clock.retime(4_000_000, 2.75);
        assert_eq!(clock.t_s(4_000_000), 2.75);
        clock.advance(5_000_000, 1.0);
        assert_eq!(clock.t_s(5_000_000), 3.75);
    }

    #[test]
    fn the_first_stamp_starts_it() {
        let mut clock = ReferenceClock::default();
        assert_eq!(clock.since_start_us(7), 0);
        assert_eq!(clock.start(10), 10);
        assert_eq!(clock.start(20), 10);
        assert_eq!(clock.since_start_us(30), 20);
    }
}
