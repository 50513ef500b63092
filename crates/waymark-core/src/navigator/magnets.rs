//! Magnet fixes: a finished crossing → the mapped magnet it was → an EKF update, and a heading
//! fix from two consecutive crossings on one straight.
//!
//! Association: the crossing is placed at its mid-stamp by interpolating the estimates recorded
//! at its first and last pattern; every mapped magnet within 1 m is scored by the Mahalanobis
//! distance² of the bar measurement (along = 0, lateral = d) against the prediction from that
//! pose; the best within `magnet_gate_chi2` is accepted unless a second one is also inside the
//! gate (ambiguous). The innovation, formed at the crossing's pose, corrects the current state:
//! the few centimetres driven since the crossing are a rigid shift to first order (the
//! small-lag approximation of a delayed measurement).
//!
//! Heading fix (ERRATA Eqs. 3/4): after two consecutive accepted crossings A, B with no
//! rejected one between, a travel of at most 1.02·|AB| + 0.02 m and a heading change of at most
//! `heading_fix_max_turn_rad`, θ = θ_AB + asin((d_A − d_B)/|AB|) updates θ with
//! σ² = 2σ_lat²/|AB|² + σ_floor². It reuses d_B, already used by B's position fix; the floor
//! keeps that double use from making the filter overconfident.

use super::{Counters, EstimatorConfig, NavigatorConfig};
use crate::angle::{angle_diff, wrap_angle};
use crate::ekf::{Ekf, UpdateRejection};
use crate::events::{Event, EventSink, HeadingFixSkip, MagnetRejection};
use crate::geometry::{Point, Pose};
use crate::hall::{bar_measurement, heading_from_pair, Crossing, CrossingDetector, CrossingStep};
use crate::Stamp;
use nalgebra::{Matrix1, Matrix2, RowVector4, SMatrix, Vector1, Vector2};

#[derive(Clone, Copy, Debug)]
struct AcceptedFix {
    magnet: u16,
    offset_m: f64,
}

/// Crossing detection and the fixes it leads to.
pub(super) struct MagnetFixer<'a> {
    magnets: &'a [Point],
    detector: CrossingDetector,
    first_pose: Option<Pose>,
    last_pose: Option<Pose>,
    previous: Option<AcceptedFix>,
    travel_since_m: f64,
    turn_since_rad: f64,
}

struct Candidate {
    magnet: u16,
    mahalanobis2: f64,
    innovation: Vector2<f64>,
    h: SMatrix<f64, 2, 4>,
}

impl<'a> MagnetFixer<'a> {
    pub(super) fn new(magnets: &'a [Point]) -> Self {
        Self {
            magnets,
            detector: CrossingDetector::default(),
            first_pose: None,
            last_pose: None,
            previous: None,
            travel_since_m: 0.0,
            turn_since_rad: 0.0,
        }
    }

    /// Accumulates the travel and turn since the last fix (for the "one straight" test).
    pub(super) fn on_motion(&mut self, before: Pose, after: Pose) {
        self.travel_since_m += before.position().distance_to(after.position());
        self.turn_since_rad += libm::fabs(angle_diff(after.heading_rad, before.heading_rad));
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) fn on_pattern(
        &mut self,
        config: &NavigatorConfig,
        ekf: &mut Ekf,
        counters: &mut Counters,
        pose: Pose,
        stamp: Stamp,
        pattern: u32,
        events: &mut impl EventSink,
    ) {
        match self.detector.step(&config.bar, stamp, pattern) {
            CrossingStep::Idle => {}
            CrossingStep::Entered => {
                self.first_pose = Some(pose);
                self.last_pose = Some(pose);
            }
            CrossingStep::Over => self.last_pose = Some(pose),
            CrossingStep::Exited(crossing) => {
                counters.crossings_detected += 1;
                if config.estimator.mode.uses_hall() {
                    self.fix(config, ekf, counters, stamp, crossing, events);
                }
            }
        }
    }

    fn fix(
        &mut self,
        config: &NavigatorConfig,
        ekf: &mut Ekf,
        counters: &mut Counters,
        stamp: Stamp,
        crossing: Crossing,
        events: &mut impl EventSink,
    ) {
        let offset_m = crossing.offset_m;
        let outcome = match (self.first_pose.take(), self.last_pose.take()) {
            _ if !offset_m.is_finite() => Err(MagnetRejection::Garbled),
            (Some(first), Some(last)) => self.associate(config, ekf, midpoint(first, last), offset_m),
            _ => Err(MagnetRejection::NoPoseAtCrossing),
        };
        let candidate = match outcome {
            Ok(c) => c,
            Err(reason) => return self.reject(counters, stamp, offset_m, reason, events),
        };
        let e = &config.estimator;
        let r = fix_noise(e);
        match ekf.update(&candidate.innovation, &candidate.h, &r, e.magnet_gate_chi2) {
            Ok(_) => {
                counters.magnets_accepted += 1;
                events.emit(
                    stamp,
                    Event::MagnetAccepted {
                        magnet: candidate.magnet,
                        offset_m,
                        mahalanobis2: candidate.mahalanobis2,
                    },
                );
                self.heading_fix(config, ekf, counters, stamp, candidate.magnet, offset_m, events);
            }
            Err(rejection) => {
                let mahalanobis2 = match rejection {
                    UpdateRejection::OutsideGate { mahalanobis2 } => mahalanobis2,
                    _ => f64::NAN,
                };
                let reason = MagnetRejection::OutsideGate { nearest: Some(candidate.magnet), mahalanobis2 };
                self.reject(counters, stamp, offset_m, reason, events);
            }
        }
    }

    fn reject(
        &mut self,
        counters: &mut Counters,
        stamp: Stamp,
        offset_m: f64,
        reason: MagnetRejection,
        events: &mut impl EventSink,
    ) {
        counters.magnets_rejected += 1;
        self.previous = None;
        events.emit(stamp, Event::MagnetRejected { offset_m, reason });
    }

    fn associate(
        &self,
        config: &NavigatorConfig,
        ekf: &Ekf,
        pose: Pose,
        offset_m: f64,
    ) -> Result<Candidate, MagnetRejection> {
        let e = &config.estimator;
        let r = fix_noise(e);
        let mut best: Option<Candidate> = None;
        let mut second: Option<u16> = None;
        for (index, &magnet) in self.magnets.iter().enumerate() {
            if pose.position().distance_to(magnet) > 1.0 {
                continue;
            }
            let ([along, lateral], j) = bar_measurement(pose, config.bar.mount_forward_m, magnet);
            let innovation = Vector2::new(0.0 - along, offset_m - lateral);
            let h = SMatrix::<f64, 2, 4>::new(j[0][0], j[0][1], j[0][2], 0.0, j[1][0], j[1][1], j[1][2], 0.0);
            let s = h * ekf.covariance() * h.transpose() + r;
            let Some(s_inv) = s.try_inverse() else {
                continue;
            };
            let mahalanobis2 = (innovation.transpose() * s_inv * innovation)[(0, 0)];
            let candidate = Candidate { magnet: index as u16, mahalanobis2, innovation, h };
            match &best {
                Some(b) if b.mahalanobis2 <= mahalanobis2 => {
                    if mahalanobis2 <= e.magnet_gate_chi2 && second.is_none() {
                        second = Some(index as u16);
                    }
                }
                _ => {
                    if best.as_ref().is_some_and(|b| b.mahalanobis2 <= e.magnet_gate_chi2) {
                        second = best.as_ref().map(|b| b.magnet);
                    }
                    best = Some(candidate);
                }
            }
        }
        match (best, second) {
            (Some(b), Some(other)) if b.mahalanobis2 <= e.magnet_gate_chi2 => {
                Err(MagnetRejection::Ambiguous { first: b.magnet, second: other })
            }
            (Some(b), _) if b.mahalanobis2 <= e.magnet_gate_chi2 => Ok(b),
            (b, _) => Err(MagnetRejection::OutsideGate {
                nearest: b.as_ref().map(|c| c.magnet),
                mahalanobis2: b.map_or(f64::INFINITY, |c| c.mahalanobis2),
            }),
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn heading_fix(
        &mut self,
        config: &NavigatorConfig,
        ekf: &mut Ekf,
        counters: &mut Counters,
        stamp: Stamp,
        magnet: u16,
        offset_m: f64,
        events: &mut impl EventSink,
    ) {
        let travel = core::mem::take(&mut self.travel_since_m);
        let turn = core::mem::take(&mut self.turn_since_rad);
        let previous = self.previous.replace(AcceptedFix { magnet, offset_m });
        let Some(from) = previous.filter(|p| p.magnet != magnet) else {
            return;
        };
        let (a, b) = (self.magnets[from.magnet as usize], self.magnets[magnet as usize]);
        let length = a.distance_to(b);
        let e = &config.estimator;
        if travel > 1.02 * length + 0.02 || turn > e.heading_fix_max_turn_rad {
            let reason = HeadingFixSkip::NotStraight;
            return events.emit(stamp, Event::HeadingFixSkipped { from: from.magnet, to: magnet, reason });
        }
        let skipped =
            Event::HeadingFixSkipped { from: from.magnet, to: magnet, reason: HeadingFixSkip::Inconsistent };
        let Some(heading) = heading_from_pair(a, from.offset_m, b, offset_m) else {
            return events.emit(stamp, skipped);
        };
        let var = 2.0 * sq(e.hall_lateral_std_m / length) + sq(e.heading_fix_std_floor_rad);
        let innovation = Vector1::new(wrap_angle(heading - ekf.pose().heading_rad));
        let h = RowVector4::new(0.0, 0.0, 1.0, 0.0);
        match ekf.update(&innovation, &h, &Matrix1::new(var), e.heading_gate_chi2) {
            Ok(_) => {
                counters.heading_fixes += 1;
                events
                    .emit(stamp, Event::HeadingFixed { from: from.magnet, to: magnet, heading_rad: heading });
            }
            Err(_) => events.emit(stamp, skipped),
        }
    }
}

/// The pose halfway between two estimates (heading through the short way round).
fn midpoint(a: Pose, b: Pose) -> Pose {
    Pose::new(
        0.5 * (a.x_m + b.x_m),
        0.5 * (a.y_m + b.y_m),
        a.heading_rad + 0.5 * angle_diff(b.heading_rad, a.heading_rad),
    )
}

fn sq(x: f64) -> f64 {
    x * x
}

/// R of a magnet fix: along-track and lateral variances.
fn fix_noise(e: &EstimatorConfig) -> Matrix2<f64> {
    Matrix2::from_diagonal(&Vector2::new(sq(e.hall_along_std_m), sq(e.hall_lateral_std_m)))
}
