//! The frames of the report's animation: at a fixed period, the true and estimated pose, the
//! mode, the latest range of every sonar, VFH+'s certainty grid and its target and chosen
//! directions. Values are rounded for the page (0.1 mm, 0.01°, 1 mm of range), as in
//! `events.jsonl`.

use crate::event_line::decimals;
use crate::record::mode_name;
use serde::{Serialize, Serializer};
use waymark_core::angle::rad_to_deg;
use waymark_core::geometry::Pose;
use waymark_core::navigator::{ControlStep, Navigator};
use waymark_core::vfh::Steering;
use waymark_sim::sonar::SonarSample;

/// The last range each sonar reported (NaN before its first reading).
#[derive(Clone, Debug)]
pub struct LatestRanges(Vec<f64>);

impl LatestRanges {
    pub fn new(sensors: usize) -> Self {
        Self(vec![f64::NAN; sensors])
    }

    pub fn update(&mut self, samples: &[SonarSample]) {
        for s in samples {
            if let Some(slot) = self.0.get_mut(s.sensor as usize) {
                *slot = s.range_m;
            }
        }
    }
}

/// A range as the page reads it: metres, `"inf"` (no echo), `"-inf"` (closer than the minimum
/// range, REP-117) or `null` (no reading, or NaN).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PageRange(pub f64);

impl Serialize for PageRange {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.0 {
            r if r == f64::INFINITY => s.serialize_str("inf"),
            r if r == f64::NEG_INFINITY => s.serialize_str("-inf"),
            r => decimals(r, 3).serialize(s),
        }
    }
}

/// A pose as the page reads it: [x m, y m, heading deg].
fn page_pose(p: Pose) -> [Option<f64>; 3] {
    [decimals(p.x_m, 4), decimals(p.y_m, 4), decimals(rad_to_deg(p.heading_rad), 2)]
}

/// One frame of the animation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Frame {
    pub t_us: u64,
    pub truth: [Option<f64>; 3],
    pub estimate: [Option<f64>; 3],
    /// The estimate's 1-σ in x and y, m.
    pub std_m: [Option<f64>; 2],
    pub mode: &'static str,
    pub ranges_m: Vec<PageRange>,
    /// VFH+'s chosen and target directions, deg (world frame), when a cycle ran.
    pub chosen_deg: Option<f64>,
    pub target_deg: Option<f64>,
    /// The certainty grid's non-empty cells, flat: i, j, certainty, i, j, certainty, …
    pub grid: Vec<i32>,
}

impl Frame {
    pub fn of(
        now: u64,
        truth: Pose,
        navigator: &Navigator,
        step: &ControlStep,
        ranges: &LatestRanges,
    ) -> Self {
        let ekf = navigator.estimate();
        let (sx, sy, _) = ekf.pose_std();
        let vfh = navigator.vfh();
        let chosen = vfh.and_then(|v| match v.last_steering() {
            Some(Steering::Direction { sector }) => Some(v.sector_heading(sector)),
            _ => None,
        });
        let mut grid = Vec::new();
        if let Some(v) = vfh {
            v.grid().for_each_at_least(1, |(i, j), c| grid.extend([i, j, i32::from(c)]));
        }
        Self {
            t_us: now,
            truth: page_pose(truth),
            estimate: page_pose(ekf.pose()),
            std_m: [decimals(sx, 5), decimals(sy, 5)],
            mode: mode_name(step.mode),
            ranges_m: ranges.0.iter().map(|&r| PageRange(r)).collect(),
            chosen_deg: chosen.and_then(|a| decimals(rad_to_deg(a), 2)),
            target_deg: vfh.and_then(|v| v.last_target_rad()).and_then(|a| decimals(rad_to_deg(a), 2)),
            grid,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::PageRange;

    #[test]
    fn ranges_follow_rep_117_on_the_page() {
        let json = serde_json::to_string(&[
            PageRange(f64::INFINITY),
            PageRange(f64::NEG_INFINITY),
            PageRange(f64::NAN),
            PageRange(1.23456),
        ])
        .expect("serialises");
        assert_eq!(json, r#"["inf","-inf",null,1.235]"#);
    }
}
