//! The Hall bar as it truly is: `count` sensors at `pitch_m` across the robot, `mount_forward_m`
//! ahead of the axle; sensor i lies (i − (count−1)/2)·pitch to the left of the bar's centre and
//! fires while its horizontal distance to a magnet's centre is below `field_radius_m`.
//!
//! It also counts, for the metrics, the true crossings: the times the bar's segment (its span
//! plus `field_radius_m` at each end) swept over a magnet, i.e. a magnet's along-track
//! coordinate in the bar frame changed sign while its lateral coordinate lay within that span.

use crate::schedule::Schedule;
use waymark_core::geometry::{Point, Pose};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HallBarModel {
    pub rate_hz: f64,
    pub count: u8,
    pub pitch_m: f64,
    pub mount_forward_m: f64,
    pub field_radius_m: f64,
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
    pub fn new(model: HallBarModel, magnets: Vec<Point>, start: Pose) -> Self {
        let mut bar = Self {
            model,
            schedule: Schedule::new(model.rate_hz),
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

    /// A reading if one is due at `now_us`.
    pub fn sample(&mut self, now_us: u64, pose: Pose) -> Option<HallSample> {
        self.schedule.take_due(now_us).then(|| HallSample { stamp_us: now_us, pattern: self.pattern(pose) })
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
    };

    #[test]
    fn pattern_by_geometry() {
        let bar = HallBar::new(MODEL, vec![Point::new(1.0, 0.003)], Pose::default());
        // Bar centre at (1, 0): the magnet is 3 mm left; sensors at ±5 mm fire (8 and 2 mm away),
        // the one at +15 mm is exactly 12 mm away and does not.
        assert_eq!(bar.pattern(Pose::new(0.9, 0.0, 0.0)), 0b1_1000_0000);
        assert_eq!(bar.pattern(Pose::new(0.8, 0.0, 0.0)), 0);
    }

    #[test]
    fn crossings_counted_once_per_pass_and_only_within_reach() {
        let mut bar = HallBar::new(MODEL, vec![Point::new(1.0, 0.0), Point::new(2.0, 0.5)], Pose::default());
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
