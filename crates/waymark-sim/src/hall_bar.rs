//! The Hall bar as it truly is: `count` sensors at `pitch_m` across the robot, `mount_forward_m`
//! ahead of the axle; sensor i lies (i − (count−1)/2)·pitch to the left of the bar's centre and
//! fires while its horizontal distance to a magnet's centre is below `field_radius_m`.
//!
//! The bar samples on its own clock: at n·T + φ, with φ = 0 (on the ticks) or drawn per seed
//! uniform over [0, T) (`random_clock_phase`: a bar's clock is not the controller's). A sample
//! due between two ticks sees the pose interpolated between them (the robot moves a few
//! millimetres a tick) and is stamped when it was due. This matters because a robot keeping its
//! speed over evenly spaced magnets crosses each at the same sampling phase: seeds on the ticks
//! all share one, and the crossing's quantisation error is then one draw, not a distribution.
//!
//! It also counts, for the metrics, the true crossings: the times the bar's segment (its span
//! plus `field_radius_m` at each end) swept over a magnet, i.e. a magnet's along-track
//! coordinate in the bar frame changed sign while its lateral coordinate lay within that span.

use crate::noise::{Source, Stream};
use crate::schedule::Schedule;
use waymark_core::angle::angle_diff;
use waymark_core::geometry::{Point, Pose};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HallBarModel {
    pub rate_hz: f64,
    pub count: u8,
    pub pitch_m: f64,
    pub mount_forward_m: f64,
    pub field_radius_m: f64,
    /// The bar's own clock starts at a phase drawn per seed, uniform over its period, instead of
    /// on the simulation's ticks (module docs).
    pub random_clock_phase: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct HallSample {
    pub stamp_us: u64,
    pub pattern: u32,
}

/// The bar's frame at one pose: its centre and heading's sine and cosine, computed once for all
/// the magnets.
struct BarFrame {
    centre: Point,
    sin: f64,
    cos: f64,
}

impl BarFrame {
    fn of(model: &HallBarModel, pose: Pose) -> Self {
        let (sin, cos) = libm::sincos(pose.heading_rad);
        let f = model.mount_forward_m;
        Self { centre: Point::new(pose.x_m + f * cos, pose.y_m + f * sin), sin, cos }
    }

    /// `magnet` in the bar frame: (along, lateral), m.
    fn to_bar(&self, magnet: Point) -> (f64, f64) {
        let (dx, dy) = (magnet.x_m - self.centre.x_m, magnet.y_m - self.centre.y_m);
        (self.cos * dx + self.sin * dy, -self.sin * dx + self.cos * dy)
    }
}

#[derive(Clone, Debug)]
pub struct HallBar {
    model: HallBarModel,
    schedule: Schedule,
    magnets: Vec<Point>,
    /// Along-track coordinate of each magnet in the bar frame at the last check.
    last_along_m: Vec<f64>,
    /// Magnets that give no field (a fault): crossed, never seen.
    hidden: Vec<bool>,
    crossings: u32,
}

impl HallBar {
    pub fn new(model: HallBarModel, magnets: Vec<Point>, start: Pose, seed: u64) -> Self {
        let schedule = if model.random_clock_phase {
            const PARTS: u64 = 1_000_000;
            let fraction = Stream::new(seed, Source::HallClock).uniform();
            Schedule::with_phase(model.rate_hz, ((fraction * PARTS as f64) as u64) % PARTS, PARTS)
        } else {
            Schedule::new(model.rate_hz)
        };
        let mut bar = Self {
            model,
            schedule,
            last_along_m: Vec::new(),
            hidden: vec![false; magnets.len()],
            magnets,
            crossings: 0,
        };
        let frame = BarFrame::of(&model, start);
        bar.last_along_m = bar.magnets.iter().map(|&m| frame.to_bar(m).0).collect();
        bar
    }

    /// Whether magnet `index` gives no field (a fault); out-of-range indices are ignored.
    pub fn set_hidden(&mut self, index: usize, hidden: bool) {
        if let Some(h) = self.hidden.get_mut(index) {
            *h = hidden;
        }
    }

    /// The true crossings counted so far.
    pub fn crossings(&self) -> u32 {
        self.crossings
    }

    /// Counts the crossings of the motion that ended at `pose` (call once per tick).
    pub fn track_crossings(&mut self, pose: Pose) {
        let reach = 0.5 * (self.model.count as f64 - 1.0) * self.model.pitch_m + self.model.field_radius_m;
        let frame = BarFrame::of(&self.model, pose);
        for i in 0..self.magnets.len() {
            let (along, lateral) = frame.to_bar(self.magnets[i]);
            let before = self.last_along_m[i];
            if (before > 0.0) != (along > 0.0)
                && libm::fabs(lateral) <= reach
                && libm::fabs(before - along) < 0.5
            {
                self.crossings += 1;
            }
            self.last_along_m[i] = along;
        }
    }

    /// The pattern seen from `pose`.
    pub fn pattern(&self, pose: Pose) -> u32 {
        let r2 = self.model.field_radius_m * self.model.field_radius_m;
        let half = 0.5 * (self.model.count as f64 - 1.0);
        let mut pattern = 0u32;
        let frame = BarFrame::of(&self.model, pose);
        for (&magnet, _) in self.magnets.iter().zip(&self.hidden).filter(|(_, &hidden)| !hidden) {
            let (along, lateral) = frame.to_bar(magnet);
            if libm::fabs(along) > self.model.field_radius_m {
                continue;
            }
            for i in 0..self.model.count {
                let d = lateral - (i as f64 - half) * self.model.pitch_m;
                if along * along + d * d < r2 {
                    pattern |= 1 << i;
                }
            }
        }
        pattern
    }

    /// A reading if one fell due in the tick (`before_us`, `now_us`], the robot moving from
    /// `before` to `now`: stamped when it was due, seen from the pose interpolated to then.
    pub fn sample(&mut self, before_us: u64, before: Pose, now_us: u64, now: Pose) -> Option<HallSample> {
        let due_us = self.schedule.take_due_at(now_us)?;
        let pose = if due_us >= now_us || now_us <= before_us || due_us <= before_us {
            now
        } else {
            let f = (due_us - before_us) as f64 / (now_us - before_us) as f64;
            Pose::new(
                before.x_m + f * (now.x_m - before.x_m),
                before.y_m + f * (now.y_m - before.y_m),
                before.heading_rad + f * angle_diff(now.heading_rad, before.heading_rad),
            )
        };
        let stamp_us = if due_us <= before_us { now_us } else { due_us };
        Some(HallSample { stamp_us, pattern: self.pattern(pose) })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MODEL: HallBarModel = HallBarModel {
        rate_hz: 100.0,
        count: 16,
        pitch_m: 0.01,
        mount_forward_m: 0.1,
        field_radius_m: 0.012,
        random_clock_phase: false,
    };

    #[test]
    fn pattern_by_geometry() {
        let bar = HallBar::new(MODEL, vec![Point::new(1.0, 0.003)], Pose::default(), 1);
        // Bar centre at (1, 0): the magnet is 3 mm left; sensors at ±5 mm fire (8 and 2 mm away),
        // the one at +15 mm is exactly 12 mm away and does not.
        assert_eq!(bar.pattern(Pose::new(0.9, 0.0, 0.0)), 0b1_1000_0000);
        assert_eq!(bar.pattern(Pose::new(0.8, 0.0, 0.0)), 0);
    }

    #[test]
    fn a_sample_between_ticks_sees_the_pose_of_when_it_was_due() {
        // The bar's clock a quarter period (2.5 ms) after the 10 ms ticks; a magnet 3 mm left of
        // the bar's track at x = 1.1 (the bar 0.1 m ahead of the axle). From tick 0 at x = 0.985
        // to tick 10 ms at x = 0.995 the sample due at 2.5 ms sees the axle at 0.9875: the bar's
        // centre 12.5 mm short of the magnet, beyond its 12 mm field, so nothing; stamped 2.5 ms.
        let model = HallBarModel { random_clock_phase: true, ..MODEL };
        let mut bar = HallBar::new(model, vec![Point::new(1.1, 0.003)], Pose::new(0.985, 0.0, 0.0), 3);
        bar.schedule = Schedule::with_phase(100.0, 1, 4);
        assert_eq!(bar.sample(0, Pose::new(0.985, 0.0, 0.0), 0, Pose::new(0.985, 0.0, 0.0)), None);
        let s = bar.sample(0, Pose::new(0.985, 0.0, 0.0), 10_000, Pose::new(0.995, 0.0, 0.0));
        assert_eq!(s, Some(HallSample { stamp_us: 2_500, pattern: 0 }));
        // Due at 12.5 ms: the axle at 0.995 + 0.25·0.010 = 0.9975, the centre 2.5 mm short of the
        // magnet; the sensors at +5 and −5 mm are 2 and 8 mm across from it: both within the
        // field (√(2.5² + 8²) = 8.4 mm < 12), the one at +15 mm not (12.3 mm).
        let s = bar.sample(10_000, Pose::new(0.995, 0.0, 0.0), 20_000, Pose::new(1.005, 0.0, 0.0));
        assert_eq!(s.map(|s| s.stamp_us), Some(12_500));
        assert_eq!(s.map(|s| s.pattern), Some(0b1_1000_0000));
        // On the ticks (no phase) the sample is the tick's own, byte for byte.
        let mut on_ticks = HallBar::new(MODEL, vec![Point::new(1.1, 0.003)], Pose::new(0.985, 0.0, 0.0), 3);
        let (start, now) = (Pose::new(0.985, 0.0, 0.0), Pose::new(1.005, 0.0, 0.0));
        assert_eq!(on_ticks.sample(0, start, 0, start), Some(HallSample { stamp_us: 0, pattern: 0 }));
        let s = on_ticks.sample(0, start, 10_000, now);
        assert_eq!(s, Some(HallSample { stamp_us: 10_000, pattern: on_ticks.pattern(now) }));
    }

    #[test]
    fn a_random_clock_phase_is_drawn_per_seed_within_the_period() {
        let model = HallBarModel { random_clock_phase: true, ..MODEL };
        let first_due = |seed| {
            let mut bar = HallBar::new(model, vec![], Pose::default(), seed);
            (0..=10u64).find_map(|k| bar.schedule.take_due_at(k * 1_000))
        };
        let dues: Vec<u64> = (1..=50).map(|seed| first_due(seed).unwrap()).collect();
        assert!(dues.iter().all(|&d| d < 10_000));
        assert_eq!(first_due(7), first_due(7));
        // 50 draws of a uniform phase over 10 ms: some in each half.
        assert!(dues.iter().any(|&d| d < 5_000) && dues.iter().any(|&d| d >= 5_000), "{dues:?}");
    }

    #[test]
    fn crossings_counted_once_per_pass_and_only_within_reach() {
        let mut bar =
            HallBar::new(MODEL, vec![Point::new(1.0, 0.0), Point::new(2.0, 0.5)], Pose::default(), 1);
        for k in 0..300 {
            bar.track_crossings(Pose::new(k as f64 * 0.01, 0.0, 0.0));
        }
        assert_eq!(bar.crossings(), 1, "(2, 0.5) is beyond the bar's reach of 0.087 m");
        for k in (0..300).rev() {
            bar.track_crossings(Pose::new(k as f64 * 0.01, 0.0, 0.0));
        }
        assert_eq!(bar.crossings(), 2);
    }
}
