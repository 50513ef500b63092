//! The Hall bar: pattern → lateral offset → crossing → measurement (paper Sect. 2.2, Eqs. 3-6
//! corrected by ERRATA).
//!
//! Inputs: the bar's nominal geometry (sensor count ≤ 32, pitch in m, mounting distance ahead of
//! the axle in m) and its stamped patterns (bit i set while sensor i sees a magnet). Outputs: the
//! lateral offset d of a magnet (m, positive when the magnet lies left of the bar's centre), the
//! crossings of magnets, and the measurement model the filter uses.
//!
//! Equations:
//! - Bit i lies at p_i = (i − (n−1)/2)·pitch to the left of the bar centre (bit 0 rightmost).
//!   The offset of one pattern is the centroid of its set bits, which interpolates below the
//!   pitch when two or three neighbours fire; a crossing's offset is the mean over its patterns.
//! - **The chord fit** (the crossing's offset where two or more sensors fired): the field is a
//!   disc of radius r round the magnet, so sensor i fires along a chord of length
//!   c_i = 2·√(r² − (p_i − a)²) of the bar's track, a the magnet's offset. Then
//!   (c_i/2)² + p_i² = (r² − a²) + 2·p_i·a is linear in the two unknowns (r² − a², a), and a
//!   weighted least-squares fit over the fired sensors gives a without knowing r. c_i is
//!   measured as v·(last − first firing) + v·T (each end quantised to one step v·T of the bar's
//!   period T), with var(c_i) = (v·T)²/6 and so var((c_i/2)²) = (c_i/2)²·(v·T)²/6. The
//!   centroid's mean over the crossing reads a magnet within a few millimetres of a sensor pair's
//!   middle as centred (a dead zone: about 0.4·a up to 3 mm for the paper's 10 mm pitch and a
//!   12 mm field), which made every fix say less than the error it saw; the chord fit has no
//!   such bias (a Monte Carlo of the bar: bias under 0.1 mm, σ 0.4-0.9 mm at 2 mm a sample,
//!   1.1-2.0 mm at 5 mm). With one sensor fired the centroid stays.
//! - A crossing starts with the first non-empty pattern and ends with the first empty one; the
//!   bar's centre line passed over the magnet halfway between the first and the last non-empty
//!   pattern (the field is symmetric along the track). A crossing far longer than the magnets'
//!   learnt extent is a merged or stray field ([`CrossingExtent`]).
//! - Measurement (ERRATA Eq. 5/6, used as a measurement with its own covariance, not an
//!   overwrite): with the bar centre B = (x + f cos θ, y + f sin θ) and the magnet M, the magnet
//!   in the bar's frame is along = cos θ (M−B)_x + sin θ (M−B)_y, lateral = −sin θ (M−B)_x +
//!   cos θ (M−B)_y. At the crossing the bar measures along = 0 and lateral = d; solving for the
//!   pose gives ERRATA's x = x_M + d sin θ − f cos θ, y = y_M − d cos θ − f sin θ.
//! - Heading from two consecutive crossings A, B on one straight (ERRATA Eqs. 3/4):
//!   δ = asin((d_A − d_B)/|AB|), θ = atan2(y_B − y_A, x_B − x_A) + δ.

use crate::geometry::{Point, Pose};
use crate::Stamp;

mod extent;
pub use extent::{CrossingExtent, EXTENT_MIN_CROSSINGS, EXTENT_TOLERANCE};

/// Fewest good patterns a crossing needs for its chord fit: a chord seen in one or two samples
/// says little of its length (a spurious pattern alone is a crossing of one).
pub const MIN_CHORD_PATTERNS: u32 = 3;

/// Most sensors a bar may have (a pattern is a `u32`).
pub const MAX_BAR_SENSORS: u8 = 32;

/// The bar's nominal geometry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BarGeometry {
    /// Sensors across the bar (at most [`MAX_BAR_SENSORS`]).
    pub count: u8,
    /// Distance between neighbouring sensors, m.
    pub pitch_m: f64,
    /// Bar centre ahead of the wheel axle's centre.
    pub mount_forward_m: f64,
}

impl Default for BarGeometry {
    /// The paper's bar: 16 sensors at 10 mm, centred on the axle.
    fn default() -> Self {
        Self { count: 16, pitch_m: 0.010, mount_forward_m: 0.0 }
    }
}

/// Why a pattern gives no offset.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PatternError {
    /// No sensor set.
    Empty,
    /// Set bits with a gap between them: two magnets, or a faulty sensor.
    Split,
    /// Bits set beyond the bar's sensor count.
    UnknownBits,
}

impl core::fmt::Display for PatternError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::Empty => "no sensor set",
            Self::Split => "set bits with a gap between them (two magnets, or a faulty sensor)",
            Self::UnknownBits => "bits set beyond the bar's sensor count",
        })
    }
}

impl core::error::Error for PatternError {}

impl BarGeometry {
    /// Left offset of sensor `i` from the bar centre, metres.
    pub fn sensor_offset_m(&self, i: u8) -> f64 {
        (i as f64 - 0.5 * (self.count as f64 - 1.0)) * self.pitch_m
    }

    /// Half the distance between the outermost sensors, metres.
    pub fn half_span_m(&self) -> f64 {
        0.5 * (self.count as f64 - 1.0) * self.pitch_m
    }

    /// The centroid of the set bits of `pattern`, metres to the left of the bar centre.
    pub fn pattern_offset(&self, pattern: u32) -> Result<f64, PatternError> {
        if pattern == 0 {
            return Err(PatternError::Empty);
        }
        if self.count < MAX_BAR_SENSORS && pattern >> self.count != 0 {
            return Err(PatternError::UnknownBits);
        }
        let low = pattern.trailing_zeros();
        let run = pattern >> low;
        if run & run.wrapping_add(1) != 0 {
            return Err(PatternError::Split);
        }
        let high = 31 - pattern.leading_zeros();
        let centre = 0.5 * (low + high) as f64;
        Ok((centre - 0.5 * (self.count as f64 - 1.0)) * self.pitch_m)
    }
}

/// One finished crossing of a magnet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    /// Stamp of the crossing's first pattern with a bit set, µs.
    pub first_stamp: Stamp,
    /// Stamp of its last one, µs.
    pub last_stamp: Stamp,
    /// Mean lateral offset over the crossing's patterns (m, left positive).
    pub offset_m: f64,
    /// Patterns with a bit set during the crossing.
    pub patterns: u32,
    /// Patterns during the crossing that gave no offset (split or unknown bits).
    pub garbled: u32,
    /// When each sensor fired during the crossing, from its good patterns.
    pub spans: SensorSpans,
}

/// The first and last stamp at which each sensor fired during a crossing, µs after the
/// crossing's first pattern.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SensorSpans {
    /// Bit i set once sensor i has fired.
    pub fired: u32,
    /// First firing of each sensor, µs after the crossing's first stamp.
    pub first_us: [u32; MAX_BAR_SENSORS as usize],
    /// Last firing of each sensor, µs after the crossing's first stamp.
    pub last_us: [u32; MAX_BAR_SENSORS as usize],
}

impl SensorSpans {
    fn record(&mut self, since_first_us: u32, pattern: u32) {
        let mut bits = pattern;
        while bits != 0 {
            let i = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            if self.fired & (1 << i) == 0 {
                (self.first_us[i], self.last_us[i]) = (since_first_us, since_first_us);
                self.fired |= 1 << i;
            } else {
                self.first_us[i] = self.first_us[i].min(since_first_us);
                self.last_us[i] = self.last_us[i].max(since_first_us);
            }
        }
    }
}

/// A crossing's lateral offset fitted from its sensors' chords, with its variance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChordFit {
    /// Lateral offset of the magnet, m, left positive.
    pub offset_m: f64,
    /// Its variance from the chords' quantisation, m².
    pub variance_m2: f64,
}

impl Crossing {
    /// The lateral offset from the chords each sensor's field crossing cut (module docs), for a
    /// crossing driven at `speed_mps` by a bar sampled every `period_s`; `None` with fewer than
    /// two sensors fired, fewer than [`MIN_CHORD_PATTERNS`] good patterns, or no motion.
    pub fn chord_fit(&self, bar: &BarGeometry, speed_mps: f64, period_s: f64) -> Option<ChordFit> {
        let step_m = libm::fabs(speed_mps) * period_s;
        let good_patterns = self.patterns.saturating_sub(self.garbled);
        let moving = step_m.is_finite() && step_m > 0.0;
        if !moving || self.spans.fired.count_ones() < 2 || good_patterns < MIN_CHORD_PATTERNS {
            return None;
        }
        let (mut s0, mut s1, mut s2, mut t0, mut t1) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for i in 0..bar.count.min(MAX_BAR_SENSORS) {
            if self.spans.fired & (1 << i) == 0 {
                continue;
            }
            let k = usize::from(i);
            let fired_s = f64::from(self.spans.last_us[k].saturating_sub(self.spans.first_us[k])) * 1e-6;
            let chord_m = libm::fabs(speed_mps) * fired_s + step_m;
            let p = bar.sensor_offset_m(i);
            // (c/2)² + p² = (r² − a²) + 2·p·a; each chord end is quantised to a step.
            let y = 0.25 * chord_m * chord_m + p * p;
            let weight = 1.0 / (0.25 * chord_m * chord_m * step_m * step_m / 6.0);
            s0 += weight;
            s1 += weight * 2.0 * p;
            s2 += weight * 4.0 * p * p;
            t0 += weight * y;
            t1 += weight * 2.0 * p * y;
        }
        let det = s0 * s2 - s1 * s1;
        if det.is_nan() || det <= 0.0 {
            return None;
        }
        Some(ChordFit { offset_m: (s0 * t1 - s1 * t0) / det, variance_m2: s0 / det })
    }

    /// When the bar's centre line passed over the magnet.
    pub fn mid_stamp(&self) -> Stamp {
        self.first_stamp + self.last_stamp.saturating_sub(self.first_stamp) / 2
    }
}

/// What one pattern did to the crossing detector.
// `Exited` carries the crossing's sensor spans (about 270 bytes) by value: there is no heap in
// this crate, and one copy per bar pattern is cheap next to the filter update it feeds.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CrossingStep {
    /// No magnet under the bar, and none before.
    Idle,
    /// A magnet came under the bar.
    Entered,
    /// Still over it.
    Over,
    /// The magnet has left the bar: the finished crossing.
    Exited(Crossing),
}

/// Detects the entry and exit of a magnet under the bar.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CrossingDetector {
    active: Option<Crossing>,
    offset_sum_m: f64,
}

impl CrossingDetector {
    /// Whether a crossing is under way.
    pub fn is_over_magnet(&self) -> bool {
        self.active.is_some()
    }

    /// Feeds one stamped pattern.
    pub fn step(&mut self, bar: &BarGeometry, stamp: Stamp, pattern: u32) -> CrossingStep {
        let offset = bar.pattern_offset(pattern);
        match (self.active.as_mut(), offset) {
            (None, Err(PatternError::Empty)) => CrossingStep::Idle,
            (Some(_), Err(PatternError::Empty)) => {
                let offset_sum_m = core::mem::take(&mut self.offset_sum_m);
                match self.active.take() {
                    Some(mut crossing) => {
                        let good = crossing.patterns - crossing.garbled;
                        crossing.offset_m = if good > 0 { offset_sum_m / good as f64 } else { f64::NAN };
                        CrossingStep::Exited(crossing)
                    }
                    None => CrossingStep::Idle,
                }
            }
            (active, offset) => {
                let entered = active.is_none();
                let crossing = self.active.get_or_insert(Crossing {
                    first_stamp: stamp,
                    last_stamp: stamp,
                    offset_m: 0.0,
                    patterns: 0,
                    garbled: 0,
                    spans: SensorSpans::default(),
                });
                // A pattern stamped before the crossing's last one (out of order) never moves
                // its end back: the crossing's stamps stay in order.
                crossing.last_stamp = crossing.last_stamp.max(stamp);
                crossing.patterns = crossing.patterns.saturating_add(1);
                match offset {
                    Ok(d) => {
                        self.offset_sum_m += d;
                        let since_first_us = stamp.saturating_sub(crossing.first_stamp);
                        crossing.spans.record(u32::try_from(since_first_us).unwrap_or(u32::MAX), pattern);
                    }
                    Err(_) => crossing.garbled = crossing.garbled.saturating_add(1),
                }
                if entered {
                    CrossingStep::Entered
                } else {
                    CrossingStep::Over
                }
            }
        }
    }
}

/// The magnet's (along, lateral) position in the bar frame seen from `pose`, and the Jacobian
/// of both with respect to (x, y, θ) (see the module docs).
pub fn bar_measurement(pose: Pose, mount_forward_m: f64, magnet: Point) -> ([f64; 2], [[f64; 3]; 2]) {
    let (s, c) = libm::sincos(pose.heading_rad);
    let dx = magnet.x_m - (pose.x_m + mount_forward_m * c);
    let dy = magnet.y_m - (pose.y_m + mount_forward_m * s);
    let along = c * dx + s * dy;
    let lateral = -s * dx + c * dy;
    let jacobian = [[-c, -s, lateral], [s, -c, -along - mount_forward_m]];
    ([along, lateral], jacobian)
}

/// The robot's pose when the bar's centre is over `magnet` with offset `offset_m`, for a known
/// heading (ERRATA Eq. 5/6).
pub fn pose_on_magnet(magnet: Point, offset_m: f64, heading_rad: f64, mount_forward_m: f64) -> Pose {
    let (s, c) = libm::sincos(heading_rad);
    Pose::new(
        magnet.x_m + offset_m * s - mount_forward_m * c,
        magnet.y_m - offset_m * c - mount_forward_m * s,
        heading_rad,
    )
}

/// Heading of a straight drive from magnet `a` (offset `d_a`) to magnet `b` (offset `d_b`);
/// `None` when |d_a − d_b| exceeds |AB| or the magnets coincide.
pub fn heading_from_pair(a: Point, d_a_m: f64, b: Point, d_b_m: f64) -> Option<f64> {
    let length = a.distance_to(b);
    let ratio = (d_a_m - d_b_m) / length;
    if length <= 0.0 || !ratio.is_finite() || libm::fabs(ratio) > 1.0 {
        return None;
    }
    let theta_ab = a.bearing_to(b);
    Some(crate::angle::wrap_angle(theta_ab + libm::asin(ratio)))
}

#[cfg(test)]
mod tests;
