//! Health checks beyond NaN and staleness: readings judged against each other and against what
//! the robot was told to do. Each check has one documented threshold and latency
//! (`docs/reliability.md`, "Health checks"); each raises a [`Fault`] that the navigator reports
//! once when it begins ([`crate::events::Event::FaultDetected`]) and once when it ends ([`crate::events::Event::FaultCleared`]).
//!
//! - **Encoders frozen** ([`FrozenWatch`]): counts that stand still while the wheels were
//!   commanded at ≥ `frozen_speed_mps` for `frozen_after_us` (a wheel at 0.05 m/s turns a
//!   4096-count encoder some 90 counts in 0.2 s). The robot stops as for stale encoders.
//! - **Gyro implausible** ([`GyroCheck`]): d = (ω_gyro − b̂) − ω_enc per encoder interval, with
//!   ω_enc = (Δr − Δl)/(L·Δt) from the scale-corrected travels. An interval with
//!   |d| > `gyro_spike_radps` takes its heading from the encoders (a spike). The heading the
//!   gyro and the encoders disagree on over the last `gyro_window_us`, |∫d dt|, beyond
//!   `gyro_heading_budget_rad` flags the gyro (a bias step, a value stuck while turning): that
//!   disagreement is taken back from the estimated heading, the heading comes from the encoders
//!   and the robot is slowed, until the gyro has agreed within half the budget over windows in
//!   which the robot turned at ≥ `gyro_recover_turn_radps` for `gyro_recover_us` (a stuck gyro
//!   agrees on every straight; only a turn shows it works again). Wheel slip makes ω_enc noisy:
//!   one interval's Δθ has σ ≈ √2·σ_slip·v·Δt/L, so over 1 s of 100 Hz intervals the window's
//!   σ is 0.5° at slip 0.03 and 1 m/s (the worst of the suites) and 0.04° at slip 0.005 and
//!   0.5 m/s; the 2° budget is four of the worst σ. A bias step of b is flagged after
//!   2°/b (0.4 s at 5 °/s); a step under 2 °/s is not, and is left to the filter's bias state.
//! - **Hall bar silent** ([`HallWatch`]): a mapped magnet the estimated bar swept, well inside
//!   its span (|lateral| ≤ half-span − 3σ_lat − `hall_margin_m`), with no crossing detected
//!   within 3σ_along + `hall_margin_m` of travel after it, is missed
//!   ([`Fault::MagnetMissed`]); `hall_missed_before_silent` misses in a row with no detection
//!   between mean the bar is silent: the robot goes on by odometry, slowed, until the bar
//!   detects a crossing again.
//!
//! References: the gyro/odometry cross-check is gyrodometry's (Borenstein & Feng, ICRA 1996);
//! a safety function's latency and threshold as IEC 61508 asks them to be stated.

use crate::Stamp;

/// What a health check found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize), serde(rename_all = "snake_case"))]
pub enum Fault {
    /// No encoder reading for `encoder_stale_after_us`.
    EncodersStale,
    /// Counts standing still while the wheels were commanded to turn.
    EncodersFrozen,
    /// No gyro reading for `gyro_stale_after_us`.
    GyroStale,
    /// The gyro disagrees with the encoders.
    GyroImplausible,
    /// A gyro interval far from the encoders' turn (taken from the encoders instead).
    GyroSpike,
    /// The Hall bar has missed magnets in a row.
    HallBarSilent,
    /// One mapped magnet was passed with no crossing detected.
    MagnetMissed,
    /// A range sensor with no good reading for its stale time (silent or NaN).
    RangeSensorStale,
    /// A range sensor reading one value while the robot moved.
    RangeSensorStuck,
    /// A range sensor whose readings keep jumping.
    RangeSensorErratic,
    /// The estimate became non-finite.
    EstimateInvalid,
}

/// Thresholds of the checks (module docs), in the one table of defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HealthConfig {
    /// Commanded wheel speed above which the encoders must count, m/s.
    pub frozen_speed_mps: f64,
    /// How long they may stand still meanwhile, µs.
    pub frozen_after_us: u64,
    /// One interval's |d| beyond this is a spike: that interval's heading from the encoders, rad/s.
    pub gyro_spike_radps: f64,
    /// A disagreement on the heading beyond this over the window flags the gyro, rad.
    pub gyro_heading_budget_rad: f64,
    /// The window, µs (kept in [`GYRO_SUB_BLOCKS`] sub-blocks: the test spans the one under way
    /// and the nine before it, so 0.9 to 1 of this).
    pub gyro_window_us: u64,
    /// Agreement for this long clears the flag, µs…
    pub gyro_recover_us: u64,
    /// …counted over blocks turning at least this fast, rad/s.
    pub gyro_recover_turn_radps: f64,
    /// Margin inside the bar's span, and beyond the crossing, for a magnet to be expected, m.
    pub hall_margin_m: f64,
    /// Misses in a row that make the bar silent.
    pub hall_missed_before_silent: u32,
    /// A sensor fault that stops the robot and holds this long ends the run (`gave_up`), µs.
    pub give_up_after_us: u64,
}

impl Default for HealthConfig {
    fn default() -> Self {
        Self {
            frozen_speed_mps: 0.05,
            frozen_after_us: 200_000,
            gyro_spike_radps: 30f64.to_radians(),
            gyro_heading_budget_rad: 2f64.to_radians(),
            gyro_window_us: 1_000_000,
            gyro_recover_us: 2_000_000,
            gyro_recover_turn_radps: 10f64.to_radians(),
            hall_margin_m: 0.01,
            hall_missed_before_silent: 2,
            give_up_after_us: 10_000_000,
        }
    }
}

/// Encoder counts against the wheel commands.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrozenWatch {
    /// Since when the wheels have been commanded above the threshold with no count moving.
    commanded_since: Option<Stamp>,
    /// When the encoders were found frozen (until a count moves after it).
    frozen_at: Option<Stamp>,
}

impl FrozenWatch {
    /// One control step: `moved_at` is the last reading whose counts changed, `commanded_mps`
    /// the larger wheel command of the previous step. Returns whether the encoders are frozen.
    pub fn check(
        &mut self,
        c: &HealthConfig,
        now: Stamp,
        moved_at: Option<Stamp>,
        commanded_mps: f64,
    ) -> bool {
        let moved_since = |t: Stamp| moved_at.is_some_and(|m| m >= t);
        self.commanded_since = match self.commanded_since {
            _ if commanded_mps < c.frozen_speed_mps => None,
            Some(since) if !moved_since(since) => Some(since),
            _ => Some(now),
        };
        if self.frozen_at.is_some_and(moved_since) {
            self.frozen_at = None;
        }
        if self.commanded_since.is_some_and(|s| now.saturating_sub(s) >= c.frozen_after_us) {
            self.frozen_at = self.frozen_at.or(Some(now));
        }
        self.frozen_at.is_some()
    }
}

/// Sub-blocks the gyro check's window is kept in.
pub const GYRO_SUB_BLOCKS: usize = 10;

/// The gyro against the encoders (module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GyroCheck {
    /// ∫d dt and the encoders' turn over each finished sub-block, rad.
    sub_discrepancy_rad: [f64; GYRO_SUB_BLOCKS],
    sub_turn_rad: [f64; GYRO_SUB_BLOCKS],
    /// Their sums, kept as sub-blocks are replaced.
    sum_discrepancy_rad: f64,
    sum_turn_rad: f64,
    next: usize,
    /// The sub-block under way.
    open_discrepancy_rad: f64,
    open_turn_rad: f64,
    open_us: u64,
    agreeing_us: u64,
    implausible: bool,
}

/// What one interval's gyro rate is good for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GyroVerdict {
    /// Use it.
    Use,
    /// A spike: take this interval's heading from the encoders.
    Spike,
    /// The gyro is flagged: heading from the encoders.
    Flagged,
    /// The gyro was flagged just now: heading from the encoders, and the heading the gyro put
    /// in over the window taken back by this much, rad.
    FlaggedNow {
        /// The correction to the estimated heading, rad.
        heading_correction_rad: f64,
    },
}

impl GyroCheck {
    /// One encoder interval of `dt_us` with the gyro's bias-corrected mean rate and the
    /// encoders' turn rate, rad/s.
    pub fn interval(
        &mut self,
        c: &HealthConfig,
        gyro_radps: f64,
        encoders_radps: f64,
        dt_us: u64,
    ) -> GyroVerdict {
        let d = gyro_radps - encoders_radps;
        let dt_s = crate::seconds_between(0, dt_us);
        let spike = libm::fabs(d) > c.gyro_spike_radps;
        if !spike || self.implausible {
            self.open_discrepancy_rad += d * dt_s;
        }
        self.open_turn_rad += encoders_radps * dt_s;
        self.open_us = self.open_us.saturating_add(dt_us);
        let sub_us = c.gyro_window_us / GYRO_SUB_BLOCKS as u64;
        // The window: the sub-block under way and the nine before it (0.9 to 1 window long).
        let oldest = self.sub_discrepancy_rad[self.next];
        let window = self.sum_discrepancy_rad - oldest + self.open_discrepancy_rad;
        if !self.implausible && libm::fabs(window) > c.gyro_heading_budget_rad {
            self.implausible = true;
            self.agreeing_us = 0;
            self.clear_window();
            return GyroVerdict::FlaggedNow { heading_correction_rad: -window };
        }
        if self.open_us >= sub_us {
            self.close_sub_block(c);
        }
        match (self.implausible, spike) {
            (true, _) => GyroVerdict::Flagged,
            (false, true) => GyroVerdict::Spike,
            (false, false) => GyroVerdict::Use,
        }
    }

    /// Ends the sub-block under way; a flagged gyro that has agreed while turning for
    /// `gyro_recover_us` is trusted again.
    fn close_sub_block(&mut self, c: &HealthConfig) {
        let k = self.next;
        self.sum_discrepancy_rad += self.open_discrepancy_rad - self.sub_discrepancy_rad[k];
        self.sum_turn_rad += self.open_turn_rad - self.sub_turn_rad[k];
        self.sub_discrepancy_rad[k] = self.open_discrepancy_rad;
        self.sub_turn_rad[k] = self.open_turn_rad;
        self.next = (k + 1) % GYRO_SUB_BLOCKS;
        let sub_us = self.open_us;
        (self.open_discrepancy_rad, self.open_turn_rad, self.open_us) = (0.0, 0.0, 0);
        if !self.implausible {
            return;
        }
        let window_s = crate::seconds_between(0, c.gyro_window_us.max(1));
        let turn = libm::fabs(self.sum_turn_rad);
        let discrepancy = libm::fabs(self.sum_discrepancy_rad);
        if discrepancy > 0.5 * c.gyro_heading_budget_rad {
            self.agreeing_us = 0;
        } else if turn >= c.gyro_recover_turn_radps * window_s {
            // A straight says nothing of a flagged gyro (a stuck one agrees there): only turns count.
            self.agreeing_us = self.agreeing_us.saturating_add(sub_us);
            if self.agreeing_us >= c.gyro_recover_us {
                self.implausible = false;
                self.clear_window();
            }
        }
    }

    fn clear_window(&mut self) {
        self.sub_discrepancy_rad = [0.0; GYRO_SUB_BLOCKS];
        self.sub_turn_rad = [0.0; GYRO_SUB_BLOCKS];
        (self.sum_discrepancy_rad, self.sum_turn_rad) = (0.0, 0.0);
        (self.open_discrepancy_rad, self.open_turn_rad, self.open_us) = (0.0, 0.0, 0);
    }

    /// Whether the gyro is flagged.
    pub fn implausible(&self) -> bool {
        self.implausible
    }
}

/// The most a sighting's lead counts, m (a floor magnet's field reaches a few centimetres).
pub const MAX_SIGHTING_LEAD_M: f64 = 0.05;

/// Expected magnets against detected crossings (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HallWatch {
    /// Travel left before the expected crossing counts as missed, m.
    pending_m: Option<f64>,
    /// Travel since the decoder last saw a magnet, m.
    since_detected_m: f64,
    missed_in_a_row: u32,
    /// How far before the bar's centre line reaches a magnet the bar first sees it: half the
    /// last crossing's travel, m (the field's reach, which the nominal geometry does not give).
    lead_m: f64,
}

impl Default for HallWatch {
    fn default() -> Self {
        Self { pending_m: None, since_detected_m: f64::INFINITY, missed_in_a_row: 0, lead_m: 0.0 }
    }
}

impl HallWatch {
    /// The estimated bar swept a magnet well inside its span; its crossing must be seen within
    /// `allow_m` of travel either side (a detection that close before counts).
    pub fn expect(&mut self, allow_m: f64) {
        if self.pending_m.is_none() && self.since_detected_m > allow_m + self.lead_m {
            self.pending_m = Some(allow_m);
        }
    }

    /// A crossing ended after `travel_m` from its first pattern to its last: the sighting's
    /// lead is half of it, at most [`MAX_SIGHTING_LEAD_M`].
    pub fn crossed(&mut self, travel_m: f64) {
        if travel_m.is_finite() {
            self.lead_m = (0.5 * travel_m).clamp(0.0, MAX_SIGHTING_LEAD_M);
        }
    }

    /// The decoder saw a magnet: the bar works.
    pub fn detected(&mut self) {
        self.pending_m = None;
        self.since_detected_m = 0.0;
        self.missed_in_a_row = 0;
    }

    /// `travel_m` driven: returns true once when a pending magnet is missed.
    pub fn travelled(&mut self, travel_m: f64) -> bool {
        let travel_m = libm::fabs(travel_m);
        self.since_detected_m += travel_m;
        let Some(left) = self.pending_m else { return false };
        let left = left - travel_m;
        if left > 0.0 {
            self.pending_m = Some(left);
            return false;
        }
        self.pending_m = None;
        self.missed_in_a_row = self.missed_in_a_row.saturating_add(1);
        true
    }

    /// Whether the bar is silent.
    pub fn silent(&self, c: &HealthConfig) -> bool {
        self.missed_in_a_row >= c.hall_missed_before_silent
    }
}

/// The faults in force, as a set, to report each once when it begins and ends.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FaultSet(u16);

impl FaultSet {
    fn bit(fault: Fault) -> u16 {
        1 << (fault as u16)
    }

    /// Whether `fault` is in force.
    pub fn contains(self, fault: Fault) -> bool {
        self.0 & Self::bit(fault) != 0
    }

    /// Sets whether `fault` holds; returns the event of the change, if any.
    pub fn set(&mut self, fault: Fault, holds: bool) -> Option<crate::events::Event> {
        use crate::events::Event;
        match (self.contains(fault), holds) {
            (false, true) => {
                self.0 |= Self::bit(fault);
                Some(Event::FaultDetected { fault, sensor: None })
            }
            (true, false) => {
                self.0 &= !Self::bit(fault);
                Some(Event::FaultCleared { fault, sensor: None })
            }
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests;
