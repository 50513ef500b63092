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
//!
//! **The rejoin** ([`Rejoin`]). A re-time puts the reference where the robot projects on the
//! route, but a robot that leaves a detour 0.5-1 m beside its route is still far from it, and
//! the tracker's v = v_r·cos e3 + k1·e1 would close that gap fast (0.7 m/s at a 0.2 m/s
//! cruise). Until the robot is back (within `rejoin_tolerance_m` of the route, its heading
//! within `rejoin_heading_tolerance_rad` of the route's, its projection s searched within
//! [s_prev − w, s_prev + w], w = `REJOIN_SEARCH_M`), the controller caps the speed at the route's
//! cruise speed, scaling ω with v so the curvature is kept, and the reference runs slower by the
//! ratio c the cap applied on the last step. The robot's twist is then c times the uncapped
//! tracker's for the same errors, and the reference moves at c times its speed: the uncapped
//! closed loop with time running c times slower, so the robot drives the path the uncapped
//! rejoin would (up to the drive's lag), at most at cruise speed. (Tried first: the reference held within 0.2 m ahead of the robot's projection at its
//! own rate. The robot then turned onto the route's direction long before reaching it, and an
//! L route's second straight lost 1.5 of its 7 magnets a run.) Once back, the reference is
//! re-timed to the robot's projection, so the tracker takes over with e1 ≈ 0. The rejoin also
//! ends where the profile's speed at s is below `REJOIN_MIN_SPEED_MPS` (the route's first and
//! last millimetres), where a reference at rest would hold a robot beside it.

/// The rejoin's projection search, either side of the last projection, m.
pub const REJOIN_SEARCH_M: f64 = 0.5;
/// Below this profile speed at the robot's projection the rejoin ends, m/s (module docs).
pub const REJOIN_MIN_SPEED_MPS: f64 = 0.01;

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

/// The rejoin after a re-time (module docs): where the robot last projected on the route,
/// while it lasts.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rejoin {
    s_m: Option<f64>,
    time_scale: f64,
}

impl Rejoin {
    /// Begins a rejoin from arc length `s_m`.
    pub fn begin(&mut self, s_m: f64) {
        *self = Self { s_m: Some(s_m), time_scale: 1.0 };
    }

    /// The rate the reference runs at, relative to its own, while rejoining: the ratio by which
    /// the last step's speed cap slowed the robot (1 otherwise).
    pub fn time_scale(&self) -> f64 {
        if self.s_m.is_some() {
            self.time_scale
        } else {
            1.0
        }
    }

    /// Records the cap's ratio: the speed it let through against the speed asked for.
    pub fn set_time_scale(&mut self, capped_mps: f64, asked_mps: f64) {
        let asked = libm::fabs(asked_mps);
        self.time_scale = if asked > libm::fabs(capped_mps) { libm::fabs(capped_mps) / asked } else { 1.0 };
    }

    /// The last projection's arc length while rejoining, m; `None` once back on the route.
    pub fn s_m(&self) -> Option<f64> {
        self.s_m
    }

    /// Records the robot's projection at `s_m`; the rejoin ends when `back` on the route.
    pub fn follow(&mut self, s_m: f64, back: bool) {
        self.s_m = (!back).then_some(s_m);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rejoin_follows_until_back() {
        let mut rejoin = Rejoin::default();
        assert_eq!(rejoin.s_m(), None);
        rejoin.begin(1.5);
        assert_eq!(rejoin.s_m(), Some(1.5));
        rejoin.follow(1.6, false);
        assert_eq!(rejoin.s_m(), Some(1.6));
        // The cap let 0.2 m/s through of 0.5 asked: the reference runs at 0.4 of its rate.
        rejoin.set_time_scale(0.2, 0.5);
        assert!((rejoin.time_scale() - 0.4).abs() < 1e-15);
        rejoin.set_time_scale(-0.2, -0.25);
        assert!((rejoin.time_scale() - 0.8).abs() < 1e-15);
        rejoin.set_time_scale(0.1, 0.1);
        assert_eq!(rejoin.time_scale(), 1.0);
        rejoin.set_time_scale(0.2, 0.5);
        rejoin.follow(1.7, true);
        assert_eq!(rejoin.s_m(), None);
        assert_eq!(rejoin.time_scale(), 1.0, "back on the route: the reference's own rate");
    }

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
