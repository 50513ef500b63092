//! The BARN challenge's scoring (`../shared/benchmarks/barn/README.md`), from a run's true
//! positions tick by tick.
//!
//! - The clock starts when the true position is first ≥ `CLOCK_START_M` from the start.
//! - Success: the true position comes within `GOAL_WITHIN_M` of the goal, with no collision
//!   before, less than `TIME_LIMIT_S` after the clock started.
//! - Score of a run: success × OT / clip(T, 2·OT, 8·OT), T the time to success, OT the world's
//!   optimal time (`meta.csv`).

/// The clock starts this far from the start, m.
pub const CLOCK_START_M: f64 = 0.1;
/// Success within this of the goal, m.
pub const GOAL_WITHIN_M: f64 = 1.0;
/// The challenge's time limit after the clock starts, s.
pub const TIME_LIMIT_S: f64 = 100.0;

/// Follows one run's true positions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clock {
    start: (f64, f64),
    goal: (f64, f64),
    started_s: Option<f64>,
    reached_s: Option<f64>,
}

impl Clock {
    pub fn new(start: (f64, f64), goal: (f64, f64)) -> Self {
        Self { start, goal, started_s: None, reached_s: None }
    }

    /// One tick's true position at `t_s`.
    pub fn observe(&mut self, t_s: f64, x_m: f64, y_m: f64) {
        let from = |p: (f64, f64)| (x_m - p.0).hypot(y_m - p.1);
        if self.started_s.is_none() && from(self.start) >= CLOCK_START_M {
            self.started_s = Some(t_s);
        }
        if self.reached_s.is_none() && from(self.goal) <= GOAL_WITHIN_M {
            self.reached_s = Some(t_s);
        }
    }

    /// T, the time from the clock's start to success, if the run succeeded (`collided_at_s`: when
    /// it touched an obstacle, if it did).
    pub fn time_to_success_s(&self, collided_at_s: Option<f64>) -> Option<f64> {
        let (start, reached) = (self.started_s?, self.reached_s?);
        let before_contact = collided_at_s.is_none_or(|c| reached < c);
        (before_contact && reached - start < TIME_LIMIT_S).then_some(reached - start)
    }
}

/// The score of a run that succeeded after `t_s` in a world of optimal time `optimal_s`.
pub fn score(t_s: Option<f64>, optimal_s: f64) -> f64 {
    t_s.map_or(0.0, |t| optimal_s / t.clamp(2.0 * optimal_s, 8.0 * optimal_s))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_clock_starts_at_a_tenth_of_a_metre_and_stops_within_a_metre_of_the_goal() {
        let mut c = Clock::new((0.0, 0.0), (0.0, 10.0));
        // 0.5 m/s straight up from t = 2 s: 0.1 m at 2.2 s, 9 m at 20 s.
        for k in 0..3000 {
            let t = k as f64 * 0.01;
            c.observe(t, 0.0, (0.5 * (t - 2.0)).max(0.0));
        }
        let t = c.time_to_success_s(None).unwrap();
        assert!((t - 17.8).abs() < 0.011, "{t}");
        // A collision before success fails it; one after does not.
        assert_eq!(c.time_to_success_s(Some(15.0)), None);
        assert!(c.time_to_success_s(Some(25.0)).is_some());
        // Never within a metre: no success.
        let mut far = Clock::new((0.0, 0.0), (0.0, 10.0));
        far.observe(1.0, 0.0, 5.0);
        assert_eq!(far.time_to_success_s(None), None);
    }

    #[test]
    fn the_time_limit_and_the_score_clip_are_the_readme_s() {
        let mut c = Clock::new((0.0, 0.0), (0.0, 10.0));
        c.observe(1.0, 0.0, 0.2);
        c.observe(101.0, 0.0, 9.5); // exactly 100 s: not less than the limit
        assert_eq!(c.time_to_success_s(None), None);
        // OT = 6: T below 12 s scores 0.5, above 48 s scores 1/8, between OT/T.
        assert_eq!(score(Some(10.0), 6.0), 0.5);
        assert_eq!(score(Some(24.0), 6.0), 0.25);
        assert_eq!(score(Some(60.0), 6.0), 0.125);
        assert_eq!(score(None, 6.0), 0.0);
    }
}
