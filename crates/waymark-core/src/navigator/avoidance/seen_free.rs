//! Free-space evidence: what the recent readings saw free, for the −Inf that a grid cell
//! "explains".
//!
//! Inputs: every accepted range reading that is not −Inf (REP-117: a finite echo, or +Inf as the
//! maximum range), with its sensor's world pose (m, rad) and stamp (µs); the cone's half-width
//! (rad). Output: for a −Inf reading, which of its cone's sample points
//! ([`super::health::cone_samples`]) no recent reading saw free (a bit mask, bit k for sample k).
//!
//! A sonar reports the nearest echo in its cone, so a reading of range r says that nothing lies
//! in its cone nearer than r (Moravec & Elfes 1985's empty region). A −Inf says that something
//! lies in the cone within the minimum range, and nothing says where. The protective stop
//! takes a certain grid cell in that region as the answer (`guard.rs`, "explained"), but a
//! cell may hold a post's far side or a neighbouring post, the grid having lost the near one to
//! the rays that passed its corners (`docs/avoidance.md`). So the protective stop also brakes
//! for every part of an explained −Inf's cone that no reading saw free: a sample point p counts
//! as seen free by a reading from a sensor at s with range r when, in that sensor's frame,
//! p lies ahead, |p| < r − `SEEN_FREE_MARGIN_M`, and its bearing is at least `INSIDE_CONE_RAD`
//! inside the cone's edge. Readings are kept for `MAX_AGE_US`, at most [`CAPACITY`] of them.
//! The test is a dot and a cross product a reading (no trigonometry), newest first. Measured on
//! BARN 150 × 3 (`docs/avoidance.md`): 512 readings kept, success 39.8 %; 1,024, 44.7 %; 2,048
//! (20 s), 46.0 %, each with no contact: the longer the robot remembers what it saw free, the
//! less of a cone it must assume may hold something.

use crate::geometry::{Point, Pose};
use crate::vfh::grid::Range;
use crate::Stamp;

/// Readings kept at most: 17 s of 12 sensors at 10 Hz (24 bytes each).
pub const CAPACITY: usize = 2048;
/// Readings older than this say nothing, µs.
pub const MAX_AGE_US: u64 = 20_000_000;
/// A reading sees a point free only this far short of its range, m (the sonars' noise is 0.01 m).
pub const SEEN_FREE_MARGIN_M: f64 = 0.05;
/// …and this far inside its cone's edge, rad.
pub const INSIDE_CONE_RAD: f64 = 0.03;

/// One reading as the evidence keeps it.
#[derive(Clone, Copy, Debug)]
struct Reading {
    /// The sensor's position, m, and heading's cosine and sine (single precision: 24 bytes a
    /// reading; at 1 km from the origin a position is still good to 0.1 mm).
    x_m: f32,
    y_m: f32,
    cos: f32,
    sin: f32,
    /// The range short of which it saw free, m.
    free_to_m: f32,
    /// When, ms (wrapping: an age is the wrapping difference, good for 49 days).
    stamp_ms: u32,
}

impl Reading {
    /// The reading in double precision, worked out once for the many points tested against it.
    fn frame(&self) -> Frame {
        let free_to_m = f64::from(self.free_to_m);
        Frame {
            x_m: f64::from(self.x_m),
            y_m: f64::from(self.y_m),
            cos: f64::from(self.cos),
            sin: f64::from(self.sin),
            free_to_m,
            free_to2_m2: free_to_m * free_to_m,
        }
    }

    /// Whether this reading saw `p` free, its cone's edge at `tan_half` (module docs).
    fn sees(&self, p: Point, tan_half: f64) -> bool {
        self.frame().sees(p, tan_half)
    }
}

/// A [`Reading`] in double precision.
struct Frame {
    x_m: f64,
    y_m: f64,
    cos: f64,
    sin: f64,
    free_to_m: f64,
    free_to2_m2: f64,
}

impl Frame {
    /// `p` in this sensor's frame: (ahead, left), m.
    fn local(&self, p: Point) -> (f64, f64) {
        let (dx, dy) = (p.x_m - self.x_m, p.y_m - self.y_m);
        (dx * self.cos + dy * self.sin, dy * self.cos - dx * self.sin)
    }

    /// Whether the reading saw `p` free, its cone's edge at `tan_half` (module docs).
    fn sees(&self, p: Point, tan_half: f64) -> bool {
        let (ahead, left) = self.local(p);
        ahead > 0.0 && ahead * ahead + left * left < self.free_to2_m2 && libm::fabs(left) <= ahead * tan_half
    }
}

/// The tangent of a cone's half-width less `INSIDE_CONE_RAD`.
fn tan_inside(half_beam_rad: f64) -> f64 {
    libm::tan((half_beam_rad - INSIDE_CONE_RAD).max(0.0))
}

/// The recent readings (module docs).
#[derive(Clone, Debug, Default)]
pub struct FreeEvidence {
    readings: heapless::Deque<Reading, CAPACITY>,
}

impl FreeEvidence {
    /// Keeps a reading of `range` from a sensor at `sensor` at `stamp` (nothing for −Inf).
    pub fn record(&mut self, sensor: Pose, range: Range, max_range_m: f64, stamp: Stamp) {
        let range_m = match range {
            Range::Echo(r) => r,
            Range::NoEcho => max_range_m,
            Range::TooClose => return,
        };
        if self.readings.is_full() {
            self.readings.pop_front();
        }
        let (sin, cos) = libm::sincos(sensor.heading_rad);
        let free_to_m = range_m - SEEN_FREE_MARGIN_M;
        let _ = self.readings.push_back(Reading {
            x_m: sensor.x_m as f32,
            y_m: sensor.y_m as f32,
            cos: cos as f32,
            sin: sin as f32,
            free_to_m: free_to_m as f32,
            stamp_ms: millis(stamp),
        });
    }

    /// The readings no older than `MAX_AGE_US` at `now`, newest first.
    fn young(&self, now: Stamp) -> impl Iterator<Item = &Reading> + '_ {
        self.younger_than(now, MAX_AGE_US)
    }

    /// The readings no older than `max_age_us` at `now`, newest first.
    fn younger_than(&self, now: Stamp, max_age_us: u64) -> impl Iterator<Item = &Reading> + '_ {
        let now_ms = millis(now);
        let young = move |r: &&Reading| u64::from(now_ms.wrapping_sub(r.stamp_ms)) * 1_000 <= max_age_us;
        self.readings.iter().rev().take_while(young)
    }

    /// Whether a reading no older than `MAX_AGE_US` at `now`, from a cone of half-width
    /// `half_beam_rad`, saw `p` free (module docs).
    pub fn seen_free(&self, p: Point, half_beam_rad: f64, now: Stamp) -> bool {
        let tan_half = tan_inside(half_beam_rad);
        self.young(now).any(|r| r.sees(p, tan_half))
    }

    /// Whether recent readings saw free every one of `samples` (at most 32; the same test as
    /// [`Self::seen_free`], 16 at a time, stopping at the first group with one unseen).
    pub fn all_seen(&self, samples: impl Iterator<Item = Point>, half_beam_rad: f64, now: Stamp) -> bool {
        let mut points = [Point::new(0.0, 0.0); 32];
        let mut count = 0;
        for p in samples.take(32) {
            points[count] = p;
            count += 1;
        }
        points[..count]
            .chunks(16)
            .all(|group| self.unseen_of(group, (1, MAX_AGE_US), half_beam_rad, now) == 0)
    }

    /// Whether at least `evidence.0` readings no older than `evidence.1` µs each saw free
    /// every one of `samples` (at most 16): evidence that one spurious long reading (a
    /// phantom, a specular reflection) cannot give alone.
    pub fn all_seen_by(
        &self,
        samples: impl Iterator<Item = Point>,
        evidence: (u8, u64),
        half_beam_rad: f64,
        now: Stamp,
    ) -> bool {
        self.unseen_by(samples, evidence, half_beam_rad, now) == 0
    }

    /// Bit k set for each of `samples` (at most 16) that fewer than `readings` readings no
    /// older than `max_age_us` saw free (the test of [`Self::seen_free`], in one pass over the
    /// readings).
    pub fn unseen_by(
        &self,
        samples: impl Iterator<Item = Point>,
        (readings, max_age_us): (u8, u64),
        half_beam_rad: f64,
        now: Stamp,
    ) -> u16 {
        let (points, count) = first_sixteen(samples);
        self.unseen_of(&points[..count], (readings, max_age_us), half_beam_rad, now)
    }

    /// [`Self::unseen_by`] of at most 16 points: each reading is first tested against the
    /// points' bounding circle (one whose cone cannot reach the circle is skipped), then against
    /// the points still short of `readings`; the scan stops once none is.
    fn unseen_of(
        &self,
        points: &[Point],
        (readings, max_age_us): (u8, u64),
        half_beam_rad: f64,
        now: Stamp,
    ) -> u16 {
        let count = points.len().min(16);
        let points = &points[..count];
        let n = count.max(1) as f64;
        let centre = Point::new(
            points.iter().map(|p| p.x_m).sum::<f64>() / n,
            points.iter().map(|p| p.y_m).sum::<f64>() / n,
        );
        let radius = points.iter().map(|p| p.distance_to(centre)).fold(0.0, f64::max);
        let tan_half = tan_inside(half_beam_rad);
        let mut mask: u16 = if count == 16 { u16::MAX } else { (1u16 << count) - 1 };
        let mut seen = [0u8; 16];
        for r in self.younger_than(now, max_age_us) {
            if mask == 0 {
                break;
            }
            let frame = r.frame();
            let (ahead, left) = frame.local(centre);
            let reach = frame.free_to_m + radius;
            if ahead + radius <= 0.0
                || ahead * ahead + left * left >= reach * reach
                || libm::fabs(left) - radius > (ahead + radius) * tan_half
            {
                continue;
            }
            // The points still short of `readings`, lowest first.
            let mut left_to_see = mask;
            while left_to_see != 0 {
                let k = left_to_see.trailing_zeros() as usize;
                left_to_see &= left_to_see - 1;
                if frame.sees(points[k], tan_half) {
                    seen[k] += 1;
                    if seen[k] >= readings {
                        mask &= !(1 << k);
                    }
                }
            }
        }
        mask
    }
}

/// The first 16 of `samples`, and how many there were.
fn first_sixteen(samples: impl Iterator<Item = Point>) -> ([Point; 16], usize) {
    let mut points = [Point::new(0.0, 0.0); 16];
    let mut count = 0;
    for p in samples.take(16) {
        points[count] = p;
        count += 1;
    }
    (points, count)
}

/// A stamp in wrapping milliseconds.
fn millis(stamp: Stamp) -> u32 {
    (stamp / 1_000) as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    const HALF: f64 = 0.2181661564992912; // 12.5°

    #[test]
    fn all_of_more_than_sixteen_points_are_seen_only_when_each_is() {
        let mut e = FreeEvidence::default();
        e.record(Pose::new(0.0, 0.0, 0.0), Range::Echo(1.0), 4.0, 0);
        // 25 points on the axis, 0.02 m apart from 0.02 m: all short of 0.95 m but the last.
        let points = |n: usize| (1..=n).map(|k| Point::new(0.02 * k as f64 + 0.4, 0.0));
        assert!(e.all_seen(points(25), HALF, 0), "0.42-0.90 m: all seen");
        let far = |n: usize| (1..=n).map(|k| Point::new(0.02 * k as f64 + 0.46, 0.0));
        // 0.48 … 0.96 m: the 25th (0.96 m) is within the margin, in the second group of 16.
        assert!(!e.all_seen(far(25), HALF, 0));
        assert!(e.all_seen(far(24), HALF, 0));
    }

    #[test]
    fn asked_for_two_readings_a_point_seen_by_one_stays_unseen() {
        let mut e = FreeEvidence::default();
        let points = || [Point::new(0.5, 0.0), Point::new(1.5, 0.0)].into_iter();
        // One reading of 1.0 m along +x sees (0.5, 0) free (short of 0.95 m), not (1.5, 0).
        e.record(Pose::new(0.0, 0.0, 0.0), Range::Echo(1.0), 4.0, 0);
        assert_eq!(e.unseen_by(points(), (1, MAX_AGE_US), HALF, 0), 0b10);
        assert_eq!(e.unseen_by(points(), (2, MAX_AGE_US), HALF, 0), 0b11);
        assert!(!e.all_seen_by(points().take(1), (2, MAX_AGE_US), HALF, 0));
        // A second, from 0.2 m back, of 2.0 m: both seen by it; (0.5, 0) now by two.
        e.record(Pose::new(-0.2, 0.0, 0.0), Range::Echo(2.0), 4.0, 1_000);
        assert_eq!(e.unseen_by(points(), (2, MAX_AGE_US), HALF, 1_000), 0b10);
        assert!(e.all_seen_by(points().take(1), (2, MAX_AGE_US), HALF, 1_000));
        // Asked for readings no older than 0.5 ms at 1 ms, only the second counts.
        assert_eq!(e.unseen_by(points(), (1, 500), HALF, 1_000), 0);
        assert_eq!(e.unseen_by(points(), (2, 500), HALF, 1_000), 0b11);
    }

    #[test]
    fn a_reading_sees_free_what_its_cone_holds_short_of_its_range() {
        let mut e = FreeEvidence::default();
        e.record(Pose::new(0.0, 0.0, 0.0), Range::Echo(1.0), 4.0, 0);
        // On the axis at 0.9 m: 0.9 < 1.0 − 0.05. At 0.96 m: within the margin.
        assert!(e.seen_free(Point::new(0.9, 0.0), HALF, 0));
        assert!(!e.seen_free(Point::new(0.96, 0.0), HALF, 0));
        // 0.5 m out at 10° off the axis: inside 12.5° − 1.7°; at 11.5°: not.
        let at = |deg: f64| Point::new(0.5 * deg.to_radians().cos(), 0.5 * deg.to_radians().sin());
        assert!(e.seen_free(at(10.0), HALF, 0));
        assert!(!e.seen_free(at(11.5), HALF, 0));
        // Behind the sensor: never.
        assert!(!e.seen_free(Point::new(-0.1, 0.0), HALF, 0));
    }

    #[test]
    fn no_echo_sees_to_the_maximum_range_and_minus_inf_sees_nothing() {
        let mut e = FreeEvidence::default();
        e.record(Pose::new(1.0, 1.0, core::f64::consts::FRAC_PI_2), Range::TooClose, 4.0, 0);
        assert!(!e.seen_free(Point::new(1.0, 1.2), HALF, 0));
        e.record(Pose::new(1.0, 1.0, core::f64::consts::FRAC_PI_2), Range::NoEcho, 4.0, 0);
        // Straight "up" from the sensor, 3.9 m: within 4.0 − 0.05.
        assert!(e.seen_free(Point::new(1.0, 4.9), HALF, 0));
        assert!(!e.seen_free(Point::new(1.0, 4.99), HALF, 0));
    }

    #[test]
    fn old_readings_say_nothing_and_the_mask_marks_what_is_unseen() {
        let mut e = FreeEvidence::default();
        e.record(Pose::new(0.0, 0.0, 0.0), Range::Echo(2.0), 4.0, 0);
        assert!(e.seen_free(Point::new(1.0, 0.0), HALF, MAX_AGE_US));
        assert!(!e.seen_free(Point::new(1.0, 0.0), HALF, MAX_AGE_US + 1_000));
        let samples =
            [Point::new(1.0, 0.0), Point::new(3.0, 0.0), Point::new(0.5, 0.0), Point::new(1.0, 1.0)];
        assert_eq!(e.unseen_by(samples.into_iter(), (1, MAX_AGE_US), HALF, 0), 0b1010);
    }
}
