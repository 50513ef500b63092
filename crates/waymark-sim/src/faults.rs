//! Faults in time: what goes wrong with the hardware, from when to when. Ground truth, like the
//! sensors' error keys: the navigator never reads it, it only sees what the faults do to its
//! readings.
//!
//! Each [`ScheduledFault`] holds over [start, end) µs of simulated time. What each kind does:
//! - encoders **frozen**: the readings keep coming with the counts they had at the start;
//!   **stale**: no reading comes;
//! - a **slip burst**: each wheel's slip std is `slip_std` meanwhile;
//! - the gyro: a **bias step** adds `bias_radps` to every reading, a **spike** adds `rate_radps`
//!   (a step that lasts only as long as its window), **stuck** repeats the last reading before
//!   the start;
//! - the Hall bar **dead**: every pattern reads 0; a **missed magnet**: magnet `magnet` of the
//!   world gives no field (demagnetised, covered); a **spurious pattern**: `pattern` is OR-ed into
//!   every pattern (a steel plate, a cable);
//! - a sonar (one, or every one when `sensor` is `None`) reads **NaN**, is **lost** (its
//!   readings never come), gives **phantom** echoes (each reading, with `probability`, a uniform
//!   range in [min, max], from its own seeded stream), is **stuck** (repeats the last reading
//!   before the start), or hears **cross-talk** from `from` (it reads the nearer of its own echo
//!   and `from`'s last);
//! - a **command delay**: the motors get each wheel command `delay_us` late;
//! - readings of one kind arrive **late** by `delay_us` (stamped when taken), or **out of
//!   order** (each second one after its successor): the runner's delivery queue does these.

use crate::noise::{Source, Stream};
use crate::sonar::SonarSample;

/// Which readings a delivery fault delays.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channel {
    Encoders,
    Gyro,
    HallBar,
    Ultrasonic,
}

/// What goes wrong (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FaultKind {
    EncodersFrozen,
    EncodersStale,
    SlipBurst { slip_std: f64 },
    GyroBiasStep { bias_radps: f64 },
    GyroSpike { rate_radps: f64 },
    GyroStuck,
    HallBarDead,
    MagnetMissed { magnet: usize },
    SpuriousPattern { pattern: u32 },
    SonarNan { sensor: Option<u8> },
    SonarLost { sensor: Option<u8> },
    SonarPhantom { sensor: Option<u8>, probability: f64 },
    SonarStuck { sensor: Option<u8> },
    SonarCrosstalk { sensor: u8, from: u8 },
    CommandDelay { delay_us: u64 },
    LateReadings { channel: Channel, delay_us: u64 },
    OutOfOrder { channel: Channel },
}

/// One fault and when it holds, µs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScheduledFault {
    pub kind: FaultKind,
    pub start_us: u64,
    pub end_us: u64,
}

impl ScheduledFault {
    fn holds(&self, now_us: u64) -> bool {
        (self.start_us..self.end_us).contains(&now_us)
    }
}

/// How a delivery fault treats one reading.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Delivery {
    /// On time.
    Now,
    /// This much later, µs.
    Late(u64),
    /// After the next reading of its kind.
    AfterNext,
}

/// The run's faults and what they remember (held values, the phantom stream).
#[derive(Clone, Debug)]
pub struct FaultPlan {
    faults: Vec<ScheduledFault>,
    /// The last encoder counts delivered, and the last gyro rate.
    last_counts: Option<(i64, i64)>,
    last_gyro: Option<f64>,
    /// Each sonar's last reading delivered (for stuck and cross-talk).
    last_range: Vec<Option<f64>>,
    phantom: Stream,
    out_of_order_toggle: [bool; 4],
}

impl FaultPlan {
    pub fn new(faults: Vec<ScheduledFault>, sonars: usize, seed: u64) -> Self {
        Self {
            faults,
            last_counts: None,
            last_gyro: None,
            last_range: vec![None; sonars],
            phantom: Stream::new(seed, Source::Faults),
            out_of_order_toggle: [false; 4],
        }
    }

    /// No fault at all (the runner's fast path).
    pub fn is_empty(&self) -> bool {
        self.faults.is_empty()
    }

    fn active(&self, now_us: u64) -> impl Iterator<Item = FaultKind> + '_ {
        self.faults.iter().filter(move |f| f.holds(now_us)).map(|f| f.kind)
    }

    /// Encoder counts as delivered: `None` when stale; frozen at their last value.
    pub fn encoders(&mut self, now_us: u64, counts: (i64, i64)) -> Option<(i64, i64)> {
        let mut out = Some(counts);
        for kind in self.active(now_us) {
            match kind {
                FaultKind::EncodersStale => out = None,
                FaultKind::EncodersFrozen => out = out.map(|c| self.last_counts.unwrap_or(c)),
                _ => {}
            }
        }
        if let Some(c) = out {
            self.last_counts = Some(c);
        }
        out
    }

    /// The slip std in force, if a burst overrides the robot's own.
    pub fn slip_std(&self, now_us: u64) -> Option<f64> {
        self.active(now_us).find_map(|k| match k {
            FaultKind::SlipBurst { slip_std } => Some(slip_std),
            _ => None,
        })
    }

    /// A gyro rate as delivered.
    pub fn gyro(&mut self, now_us: u64, rate_radps: f64) -> f64 {
        let mut out = rate_radps;
        for kind in self.active(now_us) {
            match kind {
                FaultKind::GyroBiasStep { bias_radps } => out += bias_radps,
                FaultKind::GyroSpike { rate_radps } => out += rate_radps,
                FaultKind::GyroStuck => out = self.last_gyro.unwrap_or(out),
                _ => {}
            }
        }
        self.last_gyro = Some(out);
        out
    }

    /// A Hall pattern as delivered.
    pub fn hall(&self, now_us: u64, pattern: u32) -> u32 {
        self.active(now_us).fold(pattern, |p, kind| match kind {
            FaultKind::HallBarDead => 0,
            FaultKind::SpuriousPattern { pattern } => p | pattern,
            _ => p,
        })
    }

    /// Whether world magnet `index` gives no field at `now_us`.
    pub fn magnet_missing(&self, now_us: u64, index: usize) -> bool {
        self.active(now_us).any(|k| k == FaultKind::MagnetMissed { magnet: index })
    }

    /// Each magnet fault: its magnet and whether that fault holds at `now_us` (a magnet with
    /// several faults is listed once for each; it is missing if any holds).
    pub fn magnet_faults(&self, now_us: u64) -> impl Iterator<Item = (usize, bool)> + '_ {
        self.faults.iter().filter_map(move |f| match f.kind {
            FaultKind::MagnetMissed { magnet } => Some((magnet, f.holds(now_us))),
            _ => None,
        })
    }

    /// The sonar readings of one tick as delivered: some lost, some changed.
    pub fn sonar(&mut self, now_us: u64, readings: &mut Vec<SonarSample>, min_m: f64, max_m: f64) {
        // Disjoint fields: the schedule is read while the stream and the last ranges change.
        let (faults, phantom, last_range) = (&self.faults, &mut self.phantom, &mut self.last_range);
        let applies = |s: Option<u8>, i: u8| s.is_none_or(|s| s == i);
        readings.retain_mut(|r| {
            let i = r.sensor;
            let mut range = r.range_m;
            let mut keep = true;
            for kind in faults.iter().filter(|f| f.holds(now_us)).map(|f| f.kind) {
                match kind {
                    FaultKind::SonarNan { sensor } if applies(sensor, i) => range = f64::NAN,
                    FaultKind::SonarLost { sensor } if applies(sensor, i) => keep = false,
                    FaultKind::SonarPhantom { sensor, probability } if applies(sensor, i) => {
                        let (u, v) = (phantom.uniform(), phantom.uniform());
                        if u <= probability {
                            range = (min_m + v * (max_m - min_m)) as f32 as f64;
                        }
                    }
                    FaultKind::SonarStuck { sensor } if applies(sensor, i) => {
                        range = last_range.get(i as usize).copied().flatten().unwrap_or(range);
                    }
                    FaultKind::SonarCrosstalk { sensor, from } if sensor == i => {
                        if let Some(heard) = last_range.get(from as usize).copied().flatten() {
                            // The other sensor's echo is heard when it is the nearer (or this one
                            // has none).
                            let nearer = range.is_nan() || range > heard;
                            range = if heard.is_finite() && nearer { heard } else { range };
                        }
                    }
                    _ => {}
                }
            }
            if keep {
                r.range_m = range;
                if let Some(slot) = last_range.get_mut(i as usize) {
                    *slot = Some(range);
                }
            }
            keep
        });
    }

    /// The wheel-command delay in force, µs.
    pub fn command_delay_us(&self, now_us: u64) -> u64 {
        self.active(now_us)
            .filter_map(|k| match k {
                FaultKind::CommandDelay { delay_us } => Some(delay_us),
                _ => None,
            })
            .max()
            .unwrap_or(0)
    }

    /// How one reading of `channel` taken at `now_us` is delivered.
    pub fn delivery(&mut self, now_us: u64, channel: Channel) -> Delivery {
        let mut out = Delivery::Now;
        let (faults, toggles) = (&self.faults, &mut self.out_of_order_toggle);
        for kind in faults.iter().filter(|f| f.holds(now_us)).map(|f| f.kind) {
            match kind {
                FaultKind::LateReadings { channel: c, delay_us } if c == channel => {
                    out = Delivery::Late(delay_us)
                }
                FaultKind::OutOfOrder { channel: c } if c == channel => {
                    let toggle = &mut toggles[channel as usize];
                    *toggle = !*toggle;
                    if *toggle {
                        out = Delivery::AfterNext;
                    }
                }
                _ => {}
            }
        }
        out
    }
}

#[cfg(test)]
mod tests;
