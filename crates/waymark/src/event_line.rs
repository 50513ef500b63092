//! `events.jsonl`: one JSON object a line, from serde types (the schema is in
//! `docs/outputs.md`). Every line has `t_s` (the moment the event describes, exact to the
//! microsecond) and `event` (its snake_case name); the other fields depend on the event.
//! Magnets are named as in the scenario's map; figures are rounded to what they resolve:
//! positions and offsets to 0.1 mm, angles to 0.01°, d² to 3 significant digits.

use serde::Serialize;
use waymark_core::angle::rad_to_deg;
use waymark_core::events::{
    DropReason, Event, HeadingFixSkip, MagnetRejection, Sensor, SlowReason, StopReason,
};
use waymark_core::navigator::health::Fault;
use waymark_core::Stamp;

/// One line of `events.jsonl`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EventLine {
    /// Seconds from the run's start, exact (µs / 10⁶).
    pub t_s: f64,
    /// The event and its fields.
    #[serde(flatten)]
    pub event: EventBody,
}

/// Why a crossing was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RejectReason {
    OutsideGate,
    Ambiguous,
    Garbled,
    NoPoseAtCrossing,
    TooLong,
    Turning,
}

/// The events, tagged by `event`.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum EventBody {
    ReadingDropped {
        sensor: Sensor,
        reason: DropReason,
    },
    MagnetAccepted {
        magnet: Option<String>,
        offset_m: Option<f64>,
        mahalanobis2: Option<f64>,
        along_std_m: Option<f64>,
        lateral_std_m: Option<f64>,
    },
    MagnetRejected {
        reason: RejectReason,
        offset_m: Option<f64>,
        /// `outside_gate`: the nearest magnet scored; `ambiguous`: the best one.
        #[serde(skip_serializing_if = "Option::is_none")]
        nearest: Option<String>,
        /// `outside_gate`: the nearest magnet's d².
        #[serde(skip_serializing_if = "Option::is_none")]
        mahalanobis2: Option<f64>,
        /// `ambiguous`: the other magnet inside the gate.
        #[serde(skip_serializing_if = "Option::is_none")]
        second: Option<String>,
        /// `too_long`: the crossing's travel from first to last pattern, and the magnets'.
        #[serde(skip_serializing_if = "Option::is_none")]
        travel_m: Option<f64>,
        #[serde(skip_serializing_if = "Option::is_none")]
        extent_m: Option<f64>,
        /// `turning`: the heading change over the crossing, degrees (its travel is `travel_m`).
        #[serde(skip_serializing_if = "Option::is_none")]
        turn_deg: Option<f64>,
    },
    HeadingFixed {
        from: Option<String>,
        to: Option<String>,
        heading_deg: Option<f64>,
    },
    HeadingFixSkipped {
        from: Option<String>,
        to: Option<String>,
        reason: HeadingFixSkip,
    },
    GyroBiasCalibrated {
        bias_dps: Option<f64>,
    },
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
    Resumed {
        from: StopReason,
    },
    AvoidanceEntered,
    AvoidanceLeft,
    BackingUp,
    LookingRound,
    Replanned {
        length_m: Option<f64>,
    },
    RecoveryDone,
    GaveUp {
        reason: StopReason,
    },
    FaultDetected {
        fault: Fault,
        /// A range sensor's fault: its index.
        #[serde(skip_serializing_if = "Option::is_none")]
        sensor: Option<u8>,
    },
    FaultCleared {
        fault: Fault,
        #[serde(skip_serializing_if = "Option::is_none")]
        sensor: Option<u8>,
    },
    LocalisationLost {
        magnet: Option<String>,
        mahalanobis2: Option<f64>,
        rejections: u16,
    },
    Relocalised {
        x_m: Option<f64>,
        y_m: Option<f64>,
        heading_deg: Option<f64>,
    },
    RouteChanged,
    /// Written by the runner, not the navigator: the run is over (`sim_time_s` of the summary).
    RunEnded {
        outcome: crate::metrics::Outcome,
    },
    /// Written by `replay`: the log is over.
    ReplayEnded,
}

/// Seconds of a stamp, exact: the division is correctly rounded, so the shortest decimal that
/// reads back as this number is the stamp's own µs decimal.
pub fn seconds(stamp: Stamp) -> f64 {
    stamp as f64 / 1e6
}

/// `x` rounded to `places` decimal places (−0 made 0), or `None` if it is not finite.
pub fn decimals(x: f64, places: i32) -> Option<f64> {
    let scale = 10f64.powi(places);
    x.is_finite().then(|| (x * scale).round() / scale + 0.0)
}

/// `x` to `digits` significant digits, or `None` if it is not finite.
pub fn significant(x: f64, digits: i32) -> Option<f64> {
    if !x.is_finite() {
        return None;
    }
    if x == 0.0 {
        return Some(0.0);
    }
    let places = digits - 1 - x.abs().log10().floor() as i32;
    let scale = 10f64.powi(places);
    Some((x * scale).round() / scale)
}

/// Metres to 0.1 mm.
fn metres(x: f64) -> Option<f64> {
    decimals(x, 4)
}

/// Radians as degrees to 0.01°.
fn degrees(x: f64) -> Option<f64> {
    decimals(rad_to_deg(x), 2)
}

/// Names magnets by their index in the map.
pub struct EventNamer<'a> {
    /// The map's magnet names, in map order.
    pub magnets: &'a [String],
}

impl EventNamer<'_> {
    fn magnet(&self, index: u16) -> Option<String> {
        self.magnets.get(index as usize).cloned()
    }

    /// The line for one navigator event.
    pub fn line(&self, stamp: Stamp, event: Event) -> EventLine {
        EventLine { t_s: seconds(stamp), event: self.body(event) }
    }

    fn body(&self, event: Event) -> EventBody {
        match event {
            Event::ReadingDropped { sensor, reason } => EventBody::ReadingDropped { sensor, reason },
            Event::MagnetAccepted { magnet, offset_m, mahalanobis2, along_std_m, lateral_std_m } => {
                EventBody::MagnetAccepted {
                    magnet: self.magnet(magnet),
                    offset_m: metres(offset_m),
                    mahalanobis2: significant(mahalanobis2, 3),
                    along_std_m: significant(along_std_m, 3),
                    lateral_std_m: significant(lateral_std_m, 3),
                }
            }
            Event::MagnetRejected { offset_m, reason } => self.rejected(offset_m, reason),
            Event::HeadingFixed { from, to, heading_rad } => EventBody::HeadingFixed {
                from: self.magnet(from),
                to: self.magnet(to),
                heading_deg: degrees(heading_rad),
            },
            Event::HeadingFixSkipped { from, to, reason } => {
                EventBody::HeadingFixSkipped { from: self.magnet(from), to: self.magnet(to), reason }
            }
            Event::GyroBiasCalibrated { bias_radps } => {
                EventBody::GyroBiasCalibrated { bias_dps: significant(rad_to_deg(bias_radps), 3) }
            }
            Event::Started => EventBody::Started,
            Event::ReferenceFinished => EventBody::ReferenceFinished,
            Event::Arrived => EventBody::Arrived,
            Event::Slowed { reason } => EventBody::Slowed { reason },
            Event::Recovered { reason } => EventBody::Recovered { reason },
            Event::Stopped { reason } => EventBody::Stopped { reason },
            Event::Resumed { from } => EventBody::Resumed { from },
            Event::AvoidanceEntered => EventBody::AvoidanceEntered,
            Event::AvoidanceLeft => EventBody::AvoidanceLeft,
            Event::BackingUp => EventBody::BackingUp,
            Event::LookingRound => EventBody::LookingRound,
            Event::Replanned { length_m } => EventBody::Replanned { length_m: metres(length_m) },
            Event::RecoveryDone => EventBody::RecoveryDone,
            Event::GaveUp { reason } => EventBody::GaveUp { reason },
            Event::LocalisationLost { magnet, mahalanobis2, rejections } => EventBody::LocalisationLost {
                magnet: self.magnet(magnet),
                mahalanobis2: significant(mahalanobis2, 3),
                rejections,
            },
            Event::Relocalised { x_m, y_m, heading_rad } => EventBody::Relocalised {
                x_m: metres(x_m),
                y_m: metres(y_m),
                heading_deg: degrees(heading_rad),
            },
            Event::FaultDetected { fault, sensor } => EventBody::FaultDetected { fault, sensor },
            Event::FaultCleared { fault, sensor } => EventBody::FaultCleared { fault, sensor },
            Event::RouteChanged => EventBody::RouteChanged,
        }
    }

    fn rejected(&self, offset_m: f64, reason: MagnetRejection) -> EventBody {
        let offset_m = metres(offset_m);
        let (mut lengths, mut turn_deg) = ((None, None), None);
        let (reason, nearest, mahalanobis2, second) = match reason {
            MagnetRejection::OutsideGate { nearest, mahalanobis2 } => (
                RejectReason::OutsideGate,
                nearest.and_then(|i| self.magnet(i)),
                significant(mahalanobis2, 3),
                None,
            ),
            MagnetRejection::Ambiguous { first, second } => {
                (RejectReason::Ambiguous, self.magnet(first), None, self.magnet(second))
            }
            MagnetRejection::Garbled => (RejectReason::Garbled, None, None, None),
            MagnetRejection::NoPoseAtCrossing => (RejectReason::NoPoseAtCrossing, None, None, None),
            MagnetRejection::TooLong { travel_m, extent_m } => {
                lengths = (metres(travel_m), metres(extent_m));
                (RejectReason::TooLong, None, None, None)
            }
            MagnetRejection::Turning { turn_rad, travel_m } => {
                lengths = (metres(travel_m), None);
                turn_deg = degrees(turn_rad);
                (RejectReason::Turning, None, None, None)
            }
        };
        let (travel_m, extent_m) = lengths;
        EventBody::MagnetRejected {
            reason,
            offset_m,
            nearest,
            mahalanobis2,
            second,
            travel_m,
            extent_m,
            turn_deg,
        }
    }
}

/// A line as JSON text, with its newline.
pub fn to_jsonl(line: &EventLine) -> String {
    // Plain structs of numbers, strings and options: serialising them cannot fail.
    let mut text = serde_json::to_string(line).unwrap_or_default();
    text.push('\n');
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_to_what_a_figure_resolves() {
        assert_eq!(decimals(0.123_456, 4), Some(0.1235));
        assert_eq!(decimals(-0.000_04, 4).map(f64::is_sign_negative), Some(false));
        assert_eq!(decimals(12.345_6, 2), Some(12.35));
        assert_eq!(decimals(f64::NAN, 2), None);
        assert_eq!(significant(13.837_891_598, 3), Some(13.8));
        assert_eq!(significant(0.000_123_456, 3), Some(0.000_123));
        assert_eq!(significant(-2345.0, 3), Some(-2350.0));
        assert_eq!(seconds(500), 0.0005);
        assert_eq!(format!("{}", seconds(36_880_000)), "36.88");
    }

    #[test]
    fn lines_are_snake_case_with_magnets_by_name() {
        let names = ["A".to_string(), "B".to_string()];
        let namer = EventNamer { magnets: &names };
        let reason = MagnetRejection::OutsideGate { nearest: Some(1), mahalanobis2: 13.837_891_598_475_121 };
        let line = namer.line(1_500, Event::MagnetRejected { offset_m: 0.012_345_6, reason });
        assert_eq!(
            to_jsonl(&line),
            "{\"t_s\":0.0015,\"event\":\"magnet_rejected\",\"reason\":\"outside_gate\",\"offset_m\":0.0123,\"nearest\":\"B\",\"mahalanobis2\":13.8}\n"
        );
        let line = namer.line(2, Event::Stopped { reason: StopReason::EncodersStale });
        assert_eq!(to_jsonl(&line), "{\"t_s\":2e-6,\"event\":\"stopped\",\"reason\":\"encoders_stale\"}\n");
        let drop =
            namer.line(0, Event::ReadingDropped { sensor: Sensor::HallBar, reason: DropReason::OutOfOrder });
        assert_eq!(
            to_jsonl(&drop),
            "{\"t_s\":0.0,\"event\":\"reading_dropped\",\"sensor\":\"hall_bar\",\"reason\":\"out_of_order\"}\n"
        );
    }
}
