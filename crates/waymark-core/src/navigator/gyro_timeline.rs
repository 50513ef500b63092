//! The gyro's samples against the encoder intervals: which interval each belongs to, and how far
//! the robot turned through each interval.
//!
//! Inputs: gyro samples (stamp µs, rate rad/s) in stamp order, at their own rate, possibly late;
//! the encoder intervals' ends (µs). Outputs, per interval: the mean and count of the samples
//! stamped in it (for the gyro's checks and the zero-velocity update), and the turn through it
//! (rad, for the prediction), as a rate over the interval.
//!
//! A sample reads the mean rate over its own period (a MEMS gyro's decimation filter averages
//! over it): from the previous sample's stamp to its own. The heading is integrated from the
//! samples up to the last one taken, and extrapolated at its rate to the interval's end; when
//! later samples come, they replace that extrapolation with what they read. Over an interval
//! (T′, T]:
//!
//! Δθ = Σⱼ sⱼ·(tⱼ − tⱼ₋₁) + sₙ·(T − tₙ) − s′·(T′ − t′),
//!
//! with t₀ = t′ and s′ the last sample taken before the interval, tₙ, sₙ the last one taken in
//! it (samples older than t′ add nothing). With one sample an interval stamped at its end (a gyro
//! at the encoders' rate), Δθ = s·(T − T′) exactly. A gyro slower than the encoders holds its
//! last rate over the intervals with no sample and corrects them at the next one; a late gyro
//! extrapolates across its delay and corrects it as its samples come. Without this, a 25 Hz gyro
//! on 100 Hz encoders lagged the heading by 30 ms times every change of rate (15 mrad through a
//! turn at 0.5 rad/s), and a gyro 30 ms late lagged it by 30 ms all the time
//! (`docs/estimation.md`). An interval whose heading came from elsewhere (the encoders, or a
//! standing robot) restarts the integration at its end. What the extrapolation put in the
//! position before the correction (speed × heading error × delay, 0.6 mm at 0.8 m/s with 30 ms)
//! is left there.

use crate::Stamp;

/// Gyro samples waiting for the encoder interval their stamps fall in.
pub const GYRO_PENDING: usize = 32;

/// What an encoder interval took from the gyro.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Taken {
    /// The mean rate of the samples taken at the interval (stamped at or before its end: a late
    /// one may belong to an earlier interval), rad/s (0 with none).
    pub mean_radps: f64,
    /// How many there were.
    pub samples: u32,
}

/// The gyro samples by stamp, and where the integration of the heading from them stands.
#[derive(Clone, Debug, Default)]
pub struct GyroTimeline {
    /// Samples beyond the buffer's room, oldest first, folded together.
    early_sum_radps: f64,
    early_samples: u32,
    pending: heapless::Deque<(Stamp, f64), GYRO_PENDING>,
    /// The last sample taken into an interval.
    last_taken: Option<(Stamp, f64)>,
    /// The heading is integrated from samples up to here (t′), and extrapolated at the last
    /// rate from here to `extrapolated_to` (T′); `None` before the first interval.
    exact_to: Option<Stamp>,
    extrapolated_to: Stamp,
    /// This interval's turn from the samples, before it is committed: (Δθ rad, new t′).
    staged: Option<(f64, Stamp)>,
}

impl GyroTimeline {
    /// A sample, in stamp order (the caller drops those out of order).
    pub fn push(&mut self, stamp: Stamp, rate: f64) {
        if let Err(sample) = self.pending.push_back((stamp, rate)) {
            if let Some((_, oldest)) = self.pending.pop_front() {
                self.early_sum_radps += oldest;
                self.early_samples += 1;
            }
            let _ = self.pending.push_back(sample);
        }
    }

    /// The last sample taken into an interval (stamp, rate).
    pub fn last_taken(&self) -> Option<(Stamp, f64)> {
        self.last_taken
    }

    /// Takes out the samples stamped at or before `until`, the end of the interval that began
    /// at `from`, and stages the interval's turn (module docs).
    pub fn take_until(&mut self, from: Stamp, until: Stamp) -> Taken {
        let (mut sum, mut n) = (self.early_sum_radps, self.early_samples);
        (self.early_sum_radps, self.early_samples) = (0.0, 0);
        let start = self.exact_to.unwrap_or(from);
        let before = self.last_taken.map(|(_, rate)| rate);
        let (mut exact_rad, mut covered_to) = (0.0, start);
        while let Some(&(stamp, rate)) = self.pending.front().filter(|(stamp, _)| *stamp <= until) {
            sum += rate;
            n += 1;
            let to = stamp.max(covered_to);
            exact_rad += rate * crate::seconds_between(covered_to, to);
            covered_to = to;
            self.last_taken = Some((stamp, rate));
            self.pending.pop_front();
        }
        self.staged = self.last_taken.map(|(_, last)| {
            let extrapolated =
                before.map_or(0.0, |s| s * crate::seconds_between(start, self.extrapolated_to.max(start)));
            (exact_rad + last * crate::seconds_between(covered_to, until) - extrapolated, covered_to)
        });
        Taken { mean_radps: if n > 0 { sum / n as f64 } else { 0.0 }, samples: n }
    }

    /// The interval ending at `until` turned by the gyro: the rate, rad/s, that turns through its
    /// staged Δθ over `dt_s`, given `rate_radps` (the samples' mean, or the rate held); the
    /// integration moves on.
    pub fn commit(&mut self, until: Stamp, rate_radps: f64, dt_s: f64) -> f64 {
        let Some((turn_rad, covered_to)) = self.staged.take() else {
            self.restart(until);
            return rate_radps;
        };
        (self.exact_to, self.extrapolated_to) = (Some(covered_to), until);
        // Written as the rate plus what differs from it, so that a gyro at the encoders' rate
        // (one sample an interval, at its end: no difference) reads exactly its sample.
        let correction_rad = turn_rad - rate_radps * dt_s;
        if correction_rad == 0.0 || dt_s <= 0.0 || !correction_rad.is_finite() {
            rate_radps
        } else {
            rate_radps + correction_rad / dt_s
        }
    }

    /// The interval ending at `until` turned by something else: the integration restarts there.
    pub fn restart(&mut self, until: Stamp) {
        self.staged = None;
        (self.exact_to, self.extrapolated_to) = (Some(until), until);
    }
}
