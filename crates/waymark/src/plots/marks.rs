//! What the time plots mark besides their curves: the intervals the robot spent avoiding, and
//! the magnet crossings (accepted fixes and rejections), gathered from every row and event of
//! a run as it streams.

use crate::event_line::{EventBody, EventLine};
use crate::record::TrajectoryRow;
use serde::Serialize;

/// Marks kept at the most of each kind (a very long run's marks beyond are dropped, counted).
const MAX_MARKS: usize = 20_000;

/// One magnet crossing the estimator judged.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Crossing {
    pub t_s: f64,
    pub accepted: bool,
    /// The magnet it was associated with (accepted), or the nearest one (rejected), if known.
    pub magnet: Option<String>,
}

/// The avoidance intervals and magnet crossings of a run.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Timeline {
    /// (start, end) of each stretch in an avoiding mode, s.
    pub avoiding: Vec<(f64, f64)>,
    pub crossings: Vec<Crossing>,
    /// Marks not kept (beyond [`MAX_MARKS`]).
    pub dropped: u64,
    #[serde(skip)]
    open_since: Option<f64>,
    #[serde(skip)]
    last_t_s: f64,
}

/// Whether a row's mode is one of avoidance's.
pub fn is_avoiding(row: &TrajectoryRow) -> bool {
    row.mode.starts_with("avoiding")
}

impl Timeline {
    pub fn observe_row(&mut self, row: &TrajectoryRow) {
        match (is_avoiding(row), self.open_since) {
            (true, None) => self.open_since = Some(row.t_s),
            (false, Some(start)) => self.close(start, row.t_s),
            _ => {}
        }
        self.last_t_s = row.t_s;
    }

    pub fn observe_event(&mut self, event: &EventLine) {
        let crossing = match &event.event {
            EventBody::MagnetAccepted { magnet, .. } => (true, magnet.clone()),
            EventBody::MagnetRejected { nearest, .. } => (false, nearest.clone()),
            _ => return,
        };
        if self.crossings.len() < MAX_MARKS {
            self.crossings.push(Crossing { t_s: event.t_s, accepted: crossing.0, magnet: crossing.1 });
        } else {
            self.dropped += 1;
        }
    }

    fn close(&mut self, start: f64, end: f64) {
        self.open_since = None;
        if self.avoiding.len() < MAX_MARKS {
            self.avoiding.push((start, end));
        } else {
            self.dropped += 1;
        }
    }

    /// The timeline with an interval still open at the end closed at the last row.
    pub fn finish(mut self) -> Self {
        if let Some(start) = self.open_since {
            let end = self.last_t_s;
            self.close(start, end);
        }
        self
    }

    /// The timeline of rows and events held in memory.
    pub fn of(rows: &[TrajectoryRow], events: &[EventLine]) -> Self {
        let mut timeline = Self::default();
        rows.iter().for_each(|r| timeline.observe_row(r));
        events.iter().for_each(|e| timeline.observe_event(e));
        timeline.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(t_s: f64, mode: &'static str) -> TrajectoryRow {
        TrajectoryRow { t_s, t_us: (t_s * 1e6) as u64, mode, ..Default::default() }
    }

    #[test]
    fn avoidance_intervals_open_and_close_with_the_mode() {
        let modes = ["tracking", "avoiding_steering", "avoiding_spinning", "tracking", "avoiding_steering"];
        let rows: Vec<_> = modes.iter().enumerate().map(|(k, m)| row(k as f64, m)).collect();
        let timeline = Timeline::of(&rows, &[]);
        assert_eq!(timeline.avoiding, vec![(1.0, 3.0), (4.0, 4.0)]);
    }

    #[test]
    fn crossings_are_kept_with_their_verdict() {
        let accepted = EventLine {
            t_s: 2.5,
            event: EventBody::MagnetAccepted {
                magnet: Some("A".into()),
                offset_m: None,
                mahalanobis2: None,
                along_std_m: None,
                lateral_std_m: None,
            },
        };
        let timeline = Timeline::of(&[], &[accepted]);
        assert_eq!(timeline.crossings, vec![Crossing { t_s: 2.5, accepted: true, magnet: Some("A".into()) }]);
    }
}
