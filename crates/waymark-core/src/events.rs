//! The navigator's typed events: what it did and why, for logs and for whoever drives the robot.
//! No text, no simulator types: a front end turns these into its own log lines.

use crate::Stamp;

/// The kind of sensor a reading came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize), serde(rename_all = "snake_case"))]
pub enum Sensor {
    /// The wheel encoders.
    Encoders,
    /// The gyro (yaw rate).
    Gyro,
    /// The Hall bar.
    HallBar,
    /// A range sensor (ultrasonic).
    Range,
}

/// Why a reading was not used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize), serde(rename_all = "snake_case"))]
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
    /// A value beyond what the sensor can report (a gyro rate past its full scale, encoder
    /// counts implying a wheel speed far past the drive's limit).
    OutOfRange,
    /// A range sensor found stuck (one value while the robot moved): its readings are not used
    /// until the value changes.
    Stuck,
    /// A range sensor found erratic (most of its recent readings jumped): its readings are not
    /// used until it calms.
    Erratic,
}

/// Why a magnet crossing was not used.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MagnetRejection {
    /// No mapped magnet within the gate; `nearest` and its Mahalanobis distance² if any.
    OutsideGate {
        /// The nearest mapped magnet's index, if any was scored.
        nearest: Option<u16>,
        /// Its Mahalanobis distance².
        mahalanobis2: f64,
    },
    /// Two mapped magnets within the gate.
    Ambiguous {
        /// The best magnet's index.
        first: u16,
        /// The other one inside the gate.
        second: u16,
    },
    /// No pattern of the crossing gave an offset (all split or unknown bits).
    Garbled,
    /// The crossing could not be placed in time (no estimate recorded at its start).
    NoPoseAtCrossing,
    /// The crossing was far longer than the magnets' ([`crate::hall::CrossingExtent`]): a
    /// merged or stray field.
    TooLong {
        /// Its travel from first to last pattern, m.
        travel_m: f64,
        /// The magnets' learnt extent, m.
        extent_m: f64,
    },
    /// The robot turned too sharply while the bar crossed the magnet (turning on the spot over
    /// it): the bar swept the field rather than passing over it, which the crossing's model
    /// does not describe.
    Turning {
        /// The heading change from first to last pattern, rad.
        turn_rad: f64,
        /// The travel from first to last pattern, m.
        travel_m: f64,
    },
}

/// Why a heading fix from two crossings was not made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize), serde(rename_all = "snake_case"))]
pub enum HeadingFixSkip {
    /// The robot turned (or detoured) between the two magnets.
    NotStraight,
    /// |d_A − d_B| > |AB|, or the pair failed the filter's gate.
    Inconsistent,
}

/// Why the robot stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize), serde(rename_all = "snake_case"))]
pub enum StopReason {
    /// The encoders' readings went stale: the robot cannot know where it is.
    EncodersStale,
    /// No free direction around an obstacle.
    Blocked,
    /// The range sensors are stale or faulty beyond the limit.
    RangeSensorsFaulty,
    /// The estimate became non-finite (until [`relocalise`](crate::navigator::Navigator::relocalise)).
    EstimateInvalid,
    /// Paused by the caller (until `resume`).
    Paused,
    /// The bumper was pressed (until `resume`).
    Bumper,
    /// The emergency stop is engaged (until it is released and `resume` is called).
    EmergencyStop,
    /// Aborted by the caller: the run is over.
    Aborted,
}

/// Why the robot slows down.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize), serde(rename_all = "snake_case"))]
pub enum SlowReason {
    /// The gyro went stale in a mode that uses it: heading from the encoders meanwhile.
    GyroStale,
    /// Some range sensors are stale or faulty.
    RangeSensorsDegraded,
    /// The gyro disagrees with the encoders: heading from the encoders meanwhile.
    GyroImplausible,
    /// The Hall bar has missed magnets in a row: on odometry alone meanwhile.
    HallBarSilent,
    /// The estimator reset its pose on a magnet, not yet confirmed by an accepted fix.
    LocalisationLost,
}

/// One event of the navigator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Event {
    /// A reading was not used.
    ReadingDropped {
        /// Which kind of sensor.
        sensor: Sensor,
        /// Why.
        reason: DropReason,
    },
    /// A crossing corrected the estimate.
    MagnetAccepted {
        /// The mapped magnet: its index in the map the navigator was given.
        magnet: u16,
        /// The decoded lateral offset, m (positive: magnet left of the bar's centre).
        offset_m: f64,
        /// Mahalanobis distance² of the fix (2 degrees of freedom).
        mahalanobis2: f64,
        /// σ of the fix's along-track measurement noise (√R), m.
        along_std_m: f64,
        /// σ of the fix's lateral measurement noise (√R), m.
        lateral_std_m: f64,
    },
    /// A crossing was not used.
    MagnetRejected {
        /// The decoded lateral offset, m (NaN if none).
        offset_m: f64,
        /// Why.
        reason: MagnetRejection,
    },
    /// Two consecutive magnets on one straight corrected the heading.
    HeadingFixed {
        /// The first magnet's index in the map.
        from: u16,
        /// The second magnet's index in the map.
        to: u16,
        /// The heading the pair gave, rad.
        heading_rad: f64,
    },
    /// A pair of crossings gave no heading fix.
    HeadingFixSkipped {
        /// The first magnet's index in the map.
        from: u16,
        /// The second magnet's index in the map.
        to: u16,
        /// Why.
        reason: HeadingFixSkip,
    },
    /// Standing still, the gyro's bias was calibrated (reported once per standstill).
    GyroBiasCalibrated {
        /// The bias estimate, rad/s.
        bias_radps: f64,
    },
    /// The start standstill is over: the reference has begun.
    Started,
    /// The reference has come to rest on the goal.
    ReferenceFinished,
    /// The robot stands on the goal.
    Arrived,
    /// A slow-down began.
    Slowed {
        /// Why.
        reason: SlowReason,
    },
    /// A slow-down ended.
    Recovered {
        /// Which.
        reason: SlowReason,
    },
    /// The robot stopped.
    Stopped {
        /// Why.
        reason: StopReason,
    },
    /// Moving again after the stop for `from`.
    Resumed {
        /// The stop that ended.
        from: StopReason,
    },
    /// The robot left its route for an obstacle.
    AvoidanceEntered,
    /// The robot rejoined its route.
    AvoidanceLeft,
    /// No way forward for a while: backing up a little to look again.
    BackingUp,
    /// No way forward for a while: turning on the spot to look again.
    LookingRound,
    /// No direction was admissible: a local plan round the obstacle was made.
    Replanned {
        /// Its length, m.
        length_m: f64,
    },
    /// A look-round spin, a back-up or a local plan has ended: looking for a way again.
    RecoveryDone,
    /// The retries are over: the navigator ends the run on its own and stands, for the reason.
    GaveUp {
        /// Why.
        reason: StopReason,
    },
    /// A health check found a fault (`navigator::health`).
    FaultDetected {
        /// What.
        fault: crate::navigator::health::Fault,
        /// The range sensor's index, for a range sensor's fault.
        sensor: Option<u8>,
    },
    /// The fault no longer holds.
    FaultCleared {
        /// What.
        fault: crate::navigator::health::Fault,
        /// The range sensor's index, for a range sensor's fault.
        sensor: Option<u8>,
    },
    /// Crossings kept landing outside the gate: the estimator resets on this one (`recovery`).
    LocalisationLost {
        /// The isolated magnet it resets on: its index in the map.
        magnet: u16,
        /// That crossing's d² against the filter before the reset.
        mahalanobis2: f64,
        /// Isolated crossings outside the gate in a row.
        rejections: u16,
    },
    /// The caller set the pose (relocalised the robot), or the estimator reset it on a magnet
    /// after `LocalisationLost`.
    Relocalised {
        /// The new estimate's x, m.
        x_m: f64,
        /// Its y, m.
        y_m: f64,
        /// Its heading, rad.
        heading_rad: f64,
    },
    /// The caller gave the robot a new route.
    RouteChanged,
}

/// Where the navigator puts its events.
pub trait EventSink {
    /// Takes one event, stamped with the moment it describes (µs).
    fn emit(&mut self, stamp: Stamp, event: Event);
}

impl<F: FnMut(Stamp, Event)> EventSink for F {
    fn emit(&mut self, stamp: Stamp, event: Event) {
        self(stamp, event)
    }
}
