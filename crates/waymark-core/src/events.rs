//! The navigator's typed events: what it did and why, for logs and for whoever drives the robot.
//! No text, no simulator types: a front end turns these into its own log lines.

use crate::Stamp;

/// The kind of sensor a reading came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Sensor {
    Encoders,
    Gyro,
    HallBar,
    Range,
}

/// Why a reading was not used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DropReason {
    /// NaN or ±Inf where a finite number is required.
    NonFinite,
    /// Stamped before the previous reading of the same sensor.
    OutOfOrder,
    /// A gap since the previous reading longer than the sensor's staleness limit.
    Gap,
    /// The reading is of no use in this estimator mode (e.g. the gyro in `encoder`).
    NotUsedInMode,
    /// A range reading from a sensor index beyond the configured count.
    UnknownSensor,
}

/// Why a magnet crossing was not used.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MagnetRejection {
    /// No mapped magnet within the gate; `nearest` and its Mahalanobis distance² if any.
    OutsideGate { nearest: Option<u16>, mahalanobis2: f64 },
    /// Two mapped magnets within the gate.
    Ambiguous { first: u16, second: u16 },
    /// No pattern of the crossing gave an offset (all split or unknown bits).
    Garbled,
    /// The crossing could not be placed in time (no estimate recorded at its start).
    NoPoseAtCrossing,
}

/// Why a heading fix from two crossings was not made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HeadingFixSkip {
    /// The robot turned (or detoured) between the two magnets.
    NotStraight,
    /// |d_A − d_B| > |AB|, or the pair failed the filter's gate.
    Inconsistent,
}

/// Why the robot stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// The encoders' readings went stale: the robot cannot know where it is.
    EncodersStale,
    /// No free direction around an obstacle.
    Blocked,
    /// The range sensors are stale or faulty beyond the limit.
    RangeSensorsFaulty,
    /// The estimate became non-finite.
    EstimateInvalid,
}

/// Why the robot slows down.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SlowReason {
    /// The gyro went stale in a mode that uses it: heading from the encoders meanwhile.
    GyroStale,
    /// Some range sensors are stale or faulty.
    RangeSensorsDegraded,
}

/// One event of the navigator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Event {
    ReadingDropped {
        sensor: Sensor,
        reason: DropReason,
    },
    MagnetAccepted {
        magnet: u16,
        offset_m: f64,
        mahalanobis2: f64,
    },
    MagnetRejected {
        offset_m: f64,
        reason: MagnetRejection,
    },
    HeadingFixed {
        from: u16,
        to: u16,
        heading_rad: f64,
    },
    HeadingFixSkipped {
        from: u16,
        to: u16,
        reason: HeadingFixSkip,
    },
    GyroBiasCalibrated {
        bias_radps: f64,
    },
    /// The start standstill is over: the reference has begun.
    Started,
    ReferenceFinished,
    Arrived,
    Slowed {
        reason: SlowReason,
    },
    Recovered {
        reason: SlowReason,
    },
    Stopped {
        reason: StopReason,
    },
    /// Moving again after the stop for `from`.
    Resumed {
        from: StopReason,
    },
    AvoidanceEntered,
    AvoidanceLeft,
    /// No way forward for a while: backing up a little to look again.
    BackingUp,
    /// No way forward for a while: turning on the spot to look again.
    LookingRound,
    /// A look-round spin or a back-up has ended: looking for a way again.
    RecoveryDone,
}

/// Where the navigator puts its events.
pub trait EventSink {
    fn emit(&mut self, stamp: Stamp, event: Event);
}

impl<F: FnMut(Stamp, Event)> EventSink for F {
    fn emit(&mut self, stamp: Stamp, event: Event) {
        self(stamp, event)
    }
}
