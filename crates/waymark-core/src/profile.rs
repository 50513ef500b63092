//! The speed profile along the route: accelerate, cruise, slow for arcs, brake to rest on the goal.
//!
//! Inputs: the route's segments (length m, curvature κ 1/m), cruise speed v_c (m/s), acceleration
//! a (m/s²), braking distance d (m), and the drive's limits (wheel speed v_w m/s, wheel base b m,
//! turn rate ω_max rad/s). Outputs: arc length s (m), speed v (m/s) and acceleration at time t
//! (s) since the start, and the inverse t(s).
//!
//! Equations:
//! - The braking rate is β = v_c²/(2d), so that on a route whose end allows cruise speed the
//!   reference brakes from d before the goal and comes to rest exactly on it (ERRATA 4.1: the
//!   paper's "−0.15 m/s² from 0.2 m before the goal" stops 0.067 m short; its 0.2 m braking
//!   distance is kept and the rate follows from it: 0.1 m/s² for the lab run).
//! - Each segment has a speed limit (the paper's profile ignores curvature): a wheel of a robot on
//!   an arc of radius r = 1/|κ| runs at v·(1 + b/(2r)), so v_lim = min(v_c, v_w/(1 + b|κ|/2),
//!   (1 − ρ)·ω_max/|κ|, √(a_lat/|κ|)), the last a lateral-acceleration limit v²/r ≤ a_lat (a
//!   load's, and the tracker's: at 1 m/s on r = 0.8 m, 1.25 m/s², the wheels cannot swing apart
//!   fast enough at the joints and the robot left its route by 0.24 m). On a line v_lim = v_c.
//!   ρ = [`TURN_RATE_RESERVE`] (½) is the turn rate an arc leaves to the tracker: its corrections,
//!   and the turn rate it must build up at a joint with the drive's finite wheel acceleration.
//!   An arc that used the whole limit (r = 0.3 m at 0.63 m/s with 120 °/s) left the tracker
//!   nothing: the robot saturated entering it, left it 16° off, and swung up to 0.8 m across its
//!   route at 1 m/s afterwards. The reserve binds only on arcs tighter than a_lat/((1 − ρ)ω_max)²
//!   (0.91 m for the paper's drive and a_lat = 1 m/s²), and only above their speed limit.
//! - Speeds at the joints: v_0 = v_N = 0 and v_k ≤ min(v_lim of both neighbours); a forward pass
//!   v_k ≤ √(v_{k−1}² + 2a·ℓ_{k−1}) and a backward pass v_k ≤ √(v_{k+1}² + 2β·ℓ_k) keep both
//!   limits across joins. Within a segment the speed rises at a from v_k, holds its limit, and
//!   falls at β to v_{k+1}; its peak is min(v_lim, √((2aβℓ + βv_k² + av_{k+1}²)/(a + β))).
//! - Every piece has constant acceleration, so its time is exact: τ = 2Δs/(v_start + v_end), and
//!   s(τ) = s_0 + v_0τ + ½aτ².
//!
//! Refused: any input not > 0; β > a; v_c²/(2a) + d > L (cruise speed never reached). Capacity:
//! three pieces a segment, stored inline (no allocation).

use crate::route::{Route, MAX_SEGMENTS};

/// The share of the turn-rate limit an arc's speed leaves to the tracker's corrections (module
/// docs).
pub const TURN_RATE_RESERVE: f64 = 0.5;

/// Why a profile cannot be built.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ProfileError {
    /// A speed, acceleration, distance or limit that is not a finite number > 0.
    NotPositive,
    /// The braking rate v_c²/(2d) exceeds the acceleration limit.
    BrakingAboveAccel {
        /// v_c²/(2d), m/s².
        braking_mps2: f64,
        /// The acceleration limit, m/s².
        accel_mps2: f64,
    },
    /// Accelerating and braking need more than the route's length.
    TooShort {
        /// v_c²/(2a) + d, m.
        needed_m: f64,
        /// The route's length, m.
        length_m: f64,
    },
}

impl core::fmt::Display for ProfileError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::NotPositive => write!(f, "speeds, accelerations and distances > 0"),
            Self::BrakingAboveAccel { braking_mps2, accel_mps2 } => write!(
                f,
                "a braking rate v²/(2·decel_distance_m) = {braking_mps2:.4} m/s² no greater than accel_mps2 = {accel_mps2}"
            ),
            Self::TooShort { needed_m, length_m } => write!(
                f,
                "a route long enough to reach cruise speed before braking: needs {needed_m:.4} m, is {length_m:.4} m"
            ),
        }
    }
}

impl core::error::Error for ProfileError {}

/// What the profile is asked for: the route's speeds and the drive's limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProfileSpec {
    /// v_c, m/s.
    pub cruise_mps: f64,
    /// a, m/s².
    pub accel_mps2: f64,
    /// d: braking starts this far before the goal at cruise speed, m.
    pub decel_distance_m: f64,
    /// v_w: each wheel's ground-speed limit, m/s.
    pub max_wheel_speed_mps: f64,
    /// b, m.
    pub wheel_base_m: f64,
    /// ω_max, rad/s.
    pub max_turn_rate_radps: f64,
    /// a_lat: the most lateral acceleration v²/r on an arc, m/s².
    pub max_lateral_accel_mps2: f64,
}

/// The default a_lat, m/s²: an AGV's usual limit for its load, and what the tracker follows
/// through a line-to-arc joint (`docs/paper-notes.md`).
pub const DEFAULT_MAX_LATERAL_ACCEL_MPS2: f64 = 1.0;

/// Arc length, speed and acceleration of the reference at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProfileState {
    /// Arc length from the route's start, m.
    pub s_m: f64,
    /// Speed, m/s.
    pub v_mps: f64,
    /// Acceleration, m/s².
    pub accel_mps2: f64,
}

/// One stretch of constant acceleration.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Piece {
    start_s_m: f64,
    start_t_s: f64,
    start_v_mps: f64,
    accel_mps2: f64,
    length_m: f64,
    duration_s: f64,
}

impl Piece {
    fn at(&self, tau_s: f64) -> ProfileState {
        let tau = tau_s.clamp(0.0, self.duration_s);
        let travelled =
            (self.start_v_mps * tau + 0.5 * self.accel_mps2 * tau * tau).clamp(0.0, self.length_m);
        let v_mps = (self.start_v_mps + self.accel_mps2 * tau).max(0.0);
        ProfileState { s_m: self.start_s_m + travelled, v_mps, accel_mps2: self.accel_mps2 }
    }

    fn time_at(&self, s_m: f64) -> f64 {
        let ds = (s_m - self.start_s_m).clamp(0.0, self.length_m);
        let v_end = libm::sqrt((self.start_v_mps * self.start_v_mps + 2.0 * self.accel_mps2 * ds).max(0.0));
        let v_sum = self.start_v_mps + v_end;
        self.start_t_s + if v_sum > 0.0 { 2.0 * ds / v_sum } else { 0.0 }
    }
}

const MAX_PIECES: usize = 3 * MAX_SEGMENTS;

/// A speed profile along a route (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedProfile {
    pieces: [Piece; MAX_PIECES],
    count: usize,
    length_m: f64,
    duration_s: f64,
    braking_mps2: f64,
    cruise_mps: f64,
}

impl SpeedProfile {
    /// The profile of `route` under `spec`.
    pub fn new(route: &Route, spec: &ProfileSpec) -> Result<Self, ProfileError> {
        let length_m = route.length_m();
        let all = [
            length_m,
            spec.cruise_mps,
            spec.accel_mps2,
            spec.decel_distance_m,
            spec.max_wheel_speed_mps,
            spec.wheel_base_m,
            spec.max_turn_rate_radps,
            spec.max_lateral_accel_mps2,
        ];
        if all.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
            return Err(ProfileError::NotPositive);
        }
        let (v_c, a) = (spec.cruise_mps, spec.accel_mps2);
        let braking_mps2 = v_c * v_c / (2.0 * spec.decel_distance_m);
        if braking_mps2 > a * (1.0 + 1e-12) {
            return Err(ProfileError::BrakingAboveAccel { braking_mps2, accel_mps2: a });
        }
        let needed_m = v_c * v_c / (2.0 * a) + spec.decel_distance_m;
        if needed_m > length_m {
            return Err(ProfileError::TooShort { needed_m, length_m });
        }
        let mut lengths = [0.0; MAX_SEGMENTS];
        let mut limits = [0.0; MAX_SEGMENTS];
        let mut n = 0;
        for (length, curvature) in route.spans() {
            lengths[n] = length;
            limits[n] = segment_limit(spec, curvature);
            n += 1;
        }
        let joints = joint_speeds(&lengths[..n], &limits[..n], a, braking_mps2);
        let mut profile = Self {
            pieces: [Piece::default(); MAX_PIECES],
            count: 0,
            length_m,
            duration_s: 0.0,
            braking_mps2,
            cruise_mps: v_c,
        };
        let mut s = 0.0;
        for k in 0..n {
            profile.push_segment(s, lengths[k], limits[k], joints[k], joints[k + 1], a);
            s += lengths[k];
        }
        Ok(profile)
    }

    /// Appends a segment's rise, hold and fall (each skipped where it has no length).
    fn push_segment(&mut self, start_s: f64, length: f64, limit: f64, v_in: f64, v_out: f64, a: f64) {
        let b = self.braking_mps2;
        let peak2 = (2.0 * a * b * length + b * v_in * v_in + a * v_out * v_out) / (a + b);
        let peak = libm::sqrt(peak2).min(limit).max(v_in.max(v_out));
        let rise = ((peak * peak - v_in * v_in) / (2.0 * a)).clamp(0.0, length);
        let fall = ((peak * peak - v_out * v_out) / (2.0 * b)).clamp(0.0, length - rise);
        let hold = (length - rise - fall).max(0.0);
        let end = start_s + length;
        self.push(start_s, v_in, a, rise);
        self.push(start_s + rise, peak, 0.0, hold);
        // The fall ends exactly at the segment's end, whatever rounding the rise and hold left.
        self.push(end - fall, peak, -b, fall);
    }

    fn push(&mut self, start_s_m: f64, start_v_mps: f64, accel_mps2: f64, length_m: f64) {
        if length_m <= 0.0 || self.count == MAX_PIECES {
            return;
        }
        let v_end = libm::sqrt((start_v_mps * start_v_mps + 2.0 * accel_mps2 * length_m).max(0.0));
        let v_sum = start_v_mps + v_end;
        if v_sum <= 0.0 {
            return;
        }
        let duration_s = 2.0 * length_m / v_sum;
        let start_t_s = self.duration_s;
        self.pieces[self.count] =
            Piece { start_s_m, start_t_s, start_v_mps, accel_mps2, length_m, duration_s };
        self.count += 1;
        self.duration_s += duration_s;
    }

    fn pieces(&self) -> &[Piece] {
        &self.pieces[..self.count]
    }

    /// Time from the start until the reference rests on the goal, seconds.
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// β = v_c²/(2d), m/s².
    pub fn braking_mps2(&self) -> f64 {
        self.braking_mps2
    }

    /// v_c: the cruise speed, m/s.
    pub fn cruise_mps(&self) -> f64 {
        self.cruise_mps
    }

    /// The route's length, m.
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// The reference's state `t_s` seconds after the start (clamped to [0, duration]).
    pub fn at(&self, t_s: f64) -> ProfileState {
        let pieces = self.pieces();
        let t = t_s.clamp(0.0, self.duration_s);
        let index = pieces.partition_point(|p| p.start_t_s <= t).saturating_sub(1);
        match pieces.get(index) {
            Some(piece) if t < self.duration_s => piece.at(t - piece.start_t_s),
            _ => ProfileState { s_m: self.length_m, v_mps: 0.0, accel_mps2: 0.0 },
        }
    }

    /// The first time at which the reference reaches arc length `s_m` (inverse of [`Self::at`]).
    pub fn time_at(&self, s_m: f64) -> f64 {
        let pieces = self.pieces();
        let s = s_m.clamp(0.0, self.length_m);
        let index = pieces.partition_point(|p| p.start_s_m <= s).saturating_sub(1);
        pieces.get(index).map_or(0.0, |piece| piece.time_at(s))
    }

    /// The speed limit at arc length `s_m` that the profile respects there, m/s.
    pub fn speed_at(&self, s_m: f64) -> f64 {
        self.at(self.time_at(s_m)).v_mps
    }
}

/// v_lim of a segment of curvature `curvature` (module docs).
fn segment_limit(spec: &ProfileSpec, curvature: f64) -> f64 {
    let k = libm::fabs(curvature);
    if k == 0.0 {
        return spec.cruise_mps;
    }
    let wheels = spec.max_wheel_speed_mps / (1.0 + 0.5 * spec.wheel_base_m * k);
    let lateral = libm::sqrt(spec.max_lateral_accel_mps2 / k);
    let turn = (1.0 - TURN_RATE_RESERVE) * spec.max_turn_rate_radps / k;
    spec.cruise_mps.min(wheels).min(turn).min(lateral)
}

/// Speeds at the n + 1 joints: at rest at both ends, within both neighbours' limits, reachable
/// forward at `a` and backward at `b`.
fn joint_speeds(lengths: &[f64], limits: &[f64], a: f64, b: f64) -> [f64; MAX_SEGMENTS + 1] {
    let n = lengths.len();
    let mut v = [0.0; MAX_SEGMENTS + 1];
    for k in 1..n {
        v[k] = limits[k - 1].min(limits[k]);
    }
    for k in 1..=n {
        v[k] = v[k].min(libm::sqrt(v[k - 1] * v[k - 1] + 2.0 * a * lengths[k - 1]));
    }
    v[n] = 0.0;
    for k in (0..n).rev() {
        v[k] = v[k].min(libm::sqrt(v[k + 1] * v[k + 1] + 2.0 * b * lengths[k]));
    }
    v
}

#[cfg(test)]
mod tests;
