//! Magnet fixes: a finished crossing → the mapped magnet it was → an EKF update, and a heading
//! fix from two consecutive crossings on one straight. Part of the [`Estimator`].
//!
//! Association: the crossing is placed at its mid-stamp by interpolating the estimates recorded
//! at its first and last pattern; every mapped magnet within `magnet_search_radius_m` is scored
//! by the Mahalanobis distance² of the bar measurement (along = 0, lateral = d) against the
//! prediction from that pose ([`Ekf::score`]: S and S⁻¹ are computed once, and the accepted
//! candidate's are the ones the update uses); the best within `magnet_gate_chi2` is accepted
//! unless a second one is also inside the gate (ambiguous). The innovation, formed at the
//! crossing's pose, corrects the current state: the few centimetres driven since the crossing
//! are a rigid shift to first order (the small-lag approximation of a delayed measurement).
//! A crossing is rejected before association when it is far longer than the magnets'
//! (`too_long`), or when the heading turned more over it than [`CROSSING_MAX_TURN_PER_M`] times
//! its travel plus [`CROSSING_TURN_SLACK_RAD`] (`turning`: the bar swept the magnet turning on
//! the spot; the crossing's model is a bar passing over it).
//!
//! R of a fix (diagonal, m²): along-track (v·T)²/24 + floor², the bar's sampling at speed v and
//! period T; lateral the chord fit's variance + floor² where the crossing has a fit that agrees
//! with the centroid, else the centroid's pitch²/(12·n) over its n patterns + floor². Where the
//! bar steps more than [`FIT_OWN_R_MAX_STEP_PITCHES`] a sample, and while the gyro is found
//! implausible (the heading is the encoders', the filter's consistency in doubt), the lateral R
//! is at least the centroid's. A crossing that reached the bar's outermost sensor has its
//! lateral σ at least [`EDGE_LATERAL_STD_PITCHES`] pitches: its magnet may lie beyond the bar,
//! where no sensor sees how far. Measured against the truth, the fit's
//! variance is what the offsets' errors show (`docs/estimation.md`); the floors stand for what
//! the model leaves out (field asymmetry, mounting, the map's survey).
//!
//! Heading fix (ERRATA Eqs. 3/4): after two consecutive accepted crossings A, B with no
//! rejected one and no detour between (the navigator calls [`Estimator::detoured`] while it
//! avoids), where A and B lie on one straight segment of the route (a fact of map and route,
//! [`crate::route::Route::on_one_straight`], within half the bar's span of its line), with a travel of at most
//! [`STRAIGHT_TRAVEL_RATIO`]·|AB| + [`STRAIGHT_TRAVEL_SLACK_M`] and a net heading change of at
//! most `heading_fix_max_turn_rad`, θ = θ_AB + asin((d_A − d_B)/|AB|) updates θ with
//! σ² = 2σ_lat²/|AB|² + σ_floor². It reuses d_B, already used by B's position fix; the floor
//! keeps that double use from making the filter overconfident. The net change (heading at B
//! less heading at A) is not fooled by wheel jitter, where a sum of every interval's |Δθ| grows
//! with slip and spacing and skipped straights whose net turn was under 0.3°.

use super::estimator::Estimator;
use crate::angle::{angle_diff, wrap_angle};
use crate::ekf::Scored;
use crate::events::{Event, EventSink, HeadingFixSkip, MagnetRejection};
use crate::geometry::Pose;

use crate::hall::{bar_measurement, heading_from_pair, ChordFit, Crossing, CrossingExtent, CrossingStep};
use crate::Stamp;
use nalgebra::{Matrix1, Matrix2, Vector1, Vector2};

/// A crossing's chord fit has its own R only where the bar steps at most this many pitches a
/// sample (its chords then span several samples, and their quantisation is small against them).
const FIT_OWN_R_MAX_STEP_PITCHES: f64 = 0.75;
/// A crossing's chord fit is used only where it agrees with the centroid within this many
/// pitches (the centroid's error is bounded by half a pitch; a spurious or missing firing moves
/// a chord, not the centroid).
pub const CHORD_FIT_AGREEMENT_PITCHES: f64 = 0.5;

/// A crossing is used only where the heading turned by at most this much per metre of its
/// travel, plus [`CROSSING_TURN_SLACK_RAD`], 1/m: a turning radius of 0.05 m, half that of the
/// spin found (40 rad/m); VFH+'s sharpest turns during a detour, up to about 12 rad/m, give good
/// fixes (`docs/estimation.md`). Turning on the spot over a magnet, the bar sweeps the
/// field round its centre instead of passing over it, and the fix it gives moves the heading
/// and the wheel scales (`docs/estimation.md`, "Crossings made while turning on the spot").
pub const CROSSING_MAX_TURN_PER_M: f64 = 20.0;
/// …and the heading may change by this much over any crossing (the gyro's noise and the
/// wheels' jitter over a few samples), rad.
pub const CROSSING_TURN_SLACK_RAD: f64 = 0.02;

/// The heading change over a crossing from `first` to `last` pattern, when it is more than its
/// `travel_m` allows (a sharp turn over the magnet); `None` when the crossing may be used.
fn turned_while_crossing(first: Pose, last: Pose, travel_m: f64) -> Option<f64> {
    let turn_rad = libm::fabs(angle_diff(last.heading_rad, first.heading_rad));
    (turn_rad > CROSSING_MAX_TURN_PER_M * travel_m + CROSSING_TURN_SLACK_RAD).then_some(turn_rad)
}

/// A crossing that reached the bar's outermost sensor has its lateral standard deviation at
/// least this many pitches: its magnet may lie beyond the bar by up to the field's reach.
pub const EDGE_LATERAL_STD_PITCHES: f64 = 1.0;

/// A widened filter puts an isolated crossing's d² at this fraction of the gate.
const WIDENED_TARGET: f64 = 0.5;

/// Most mapped magnets the estimator uses: events name a magnet by a `u16` index, so those
/// beyond the first 65,536 of the slice are never associated.
pub const MAX_MAGNETS: usize = u16::MAX as usize + 1;

/// A straight's travel between two magnets may exceed their distance by this ratio (the path
/// between them is not exactly the chord: lateral wander and wheel noise)…
pub const STRAIGHT_TRAVEL_RATIO: f64 = 1.02;
/// …plus this, m.
pub const STRAIGHT_TRAVEL_SLACK_M: f64 = 0.02;

#[derive(Clone, Copy, Debug)]
struct AcceptedFix {
    magnet: u16,
    offset_m: f64,
    /// σ² of the offset, m².
    offset_var_m2: f64,
    /// The estimated heading at the fix, rad.
    heading_rad: f64,
    /// Its variance once the fix (and any heading fix it made) was applied, rad².
    heading_var: f64,
}

/// The crossing under way and what happened since the last fix.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct CrossingTrack {
    detector: crate::hall::CrossingDetector,
    first_pose: Option<Pose>,
    last_pose: Option<Pose>,
    previous: Option<AcceptedFix>,
    /// The magnet of the last accepted fix, detour or not.
    last_fixed: Option<u16>,
    travel_since_m: f64,
    /// The path since the last fix, dead-reckoned from the predictions alone in that fix's
    /// heading frame: the shape of the drive, which a heading error does not change.
    path_since: RelativePath,
    /// The accepted crossings' extent along the track.
    extent: CrossingExtent,
}

/// A drive's shape in the frame of its start: the displacement and the turn, m and rad.
#[derive(Clone, Copy, Debug, Default)]
struct RelativePath {
    forward_m: f64,
    left_m: f64,
    turn_rad: f64,
    /// Some prediction on it was taken back (a gyro found faulty) or made from the encoders'
    /// heading: its shape is not known.
    unknown: bool,
}

impl RelativePath {
    /// The heading at the path's end less its chord's, rad; `None` for a path of no length or
    /// of unknown shape.
    fn end_heading_off_chord(&self) -> Option<f64> {
        let chord_m = libm::hypot(self.forward_m, self.left_m);
        (chord_m > 0.0 && !self.unknown)
            .then(|| wrap_angle(self.turn_rad - libm::atan2(self.left_m, self.forward_m)))
    }
}

impl CrossingTrack {
    /// The path since the last fix no longer tells the drive's shape: a faulty gyro's turn was
    /// taken back from the estimate, or an interval's heading came from the encoders (slip).
    pub(super) fn on_path_unknown(&mut self) {
        self.path_since.unknown = true;
    }

    /// Accumulates the travel and the path since the last fix (for the "one straight" test and
    /// the heading fix).
    pub(super) fn on_motion(&mut self, before: Pose, after: Pose) {
        let step_m = before.position().distance_to(after.position());
        let turn_rad = angle_diff(after.heading_rad, before.heading_rad);
        let path = &mut self.path_since;
        let (sin, cos) = libm::sincos(path.turn_rad + 0.5 * turn_rad);
        path.forward_m += step_m * cos;
        path.left_m += step_m * sin;
        path.turn_rad += turn_rad;
        self.travel_since_m += step_m;
    }
}

struct Candidate {
    magnet: u16,
    scored: Scored<2>,
}

/// A crossing's association: the outcome, and the best candidate when the crossing was outside
/// the gate but isolated (`recovery`).
struct Association {
    outcome: Result<Candidate, MagnetRejection>,
    isolated: Option<Candidate>,
    /// The estimated pose at the crossing.
    at: Option<Pose>,
}

impl Estimator<'_> {
    /// A Hall pattern: feeds the crossing detector; a finished crossing becomes a fix.
    pub fn on_hall(&mut self, stamp: Stamp, pattern: u32, events: &mut impl EventSink) {
        let pose = self.pose_at(stamp);
        match self.crossing.detector.step(&self.bar, stamp, pattern) {
            CrossingStep::Idle => {}
            CrossingStep::Entered => {
                self.hall_detected();
                self.crossing.first_pose = Some(pose);
                self.crossing.last_pose = Some(pose);
            }
            CrossingStep::Over => self.crossing.last_pose = Some(pose),
            CrossingStep::Exited(crossing) => {
                self.counters.crossings_detected += 1;
                if let (Some(first), Some(last)) = (self.crossing.first_pose, self.crossing.last_pose) {
                    self.hall_watch.crossed(first.position().distance_to(last.position()));
                }
                if self.config.mode.uses_hall() {
                    self.fix(stamp, crossing, events);
                }
            }
        }
    }

    fn fix(&mut self, stamp: Stamp, crossing: Crossing, events: &mut impl EventSink) {
        // The pattern that ended the crossing came one bar period after its last one.
        let period_s = crate::seconds_between(crossing.last_stamp, stamp);
        let mut noise = self.crossing_noise(&crossing, period_s);
        let mut offset_m = crossing.offset_m;
        // The chord fit where it says more than one pitch's quantisation, pitch²/12 (a step of
        // about half the pitch or less), and agrees with the centroid, with its own R where its
        // chords span several samples (a step of at most half a pitch); with coarser steps, and
        // while the gyro is found implausible (the heading is the encoders', the filter's
        // consistency in doubt), R is kept at least at the centroid's.
        let pitch_m = self.bar.pitch_m;
        let agrees = |fit: &ChordFit| {
            fit.variance_m2 < sq(pitch_m) / 12.0
                && libm::fabs(fit.offset_m - offset_m) <= CHORD_FIT_AGREEMENT_PITCHES * pitch_m
        };
        if let Some(fit) = crossing.chord_fit(&self.bar, self.speed_mps(), period_s).filter(agrees) {
            offset_m = fit.offset_m;
            let fit_var = fit.variance_m2 + sq(self.config.hall_lateral_std_floor_m);
            let fine_steps = libm::fabs(self.speed_mps()) * period_s <= FIT_OWN_R_MAX_STEP_PITCHES * pitch_m;
            let own_r = fine_steps && !self.gyro_implausible();
            noise[(1, 1)] = if own_r { fit_var } else { noise[(1, 1)].max(fit_var) };
        }
        // A crossing whose patterns reach the bar's outermost sensor may have had its magnet
        // beyond it: the offset is then a bound, not a measurement.
        let edge_bits = 1 | (1u32 << self.bar.count.saturating_sub(1).min(31));
        let at_edge = crossing.spans.fired & edge_bits != 0;
        if at_edge {
            noise[(1, 1)] = noise[(1, 1)].max(sq(EDGE_LATERAL_STD_PITCHES * pitch_m));
        }
        let rejected = |reason| Association { outcome: Err(reason), isolated: None, at: None };
        let (first, last) = (self.crossing.first_pose.take(), self.crossing.last_pose.take());
        let travel_m = match (first, last) {
            (Some(first), Some(last)) => first.position().distance_to(last.position()),
            _ => f64::NAN,
        };
        let step_m = libm::fabs(self.speed_mps()) * period_s;
        let extent = self.crossing.extent;
        let association = match (first, last) {
            _ if !offset_m.is_finite() => rejected(MagnetRejection::Garbled),
            (Some(_), Some(_)) if !extent.plausible(travel_m, step_m) => {
                let extent_m = extent.mean_m().unwrap_or(f64::NAN);
                rejected(MagnetRejection::TooLong { travel_m, extent_m })
            }
            (Some(first), Some(last)) => match turned_while_crossing(first, last, travel_m) {
                Some(turn_rad) => rejected(MagnetRejection::Turning { turn_rad, travel_m }),
                None => self.associate(midpoint(first, last), offset_m, &noise),
            },
            _ => rejected(MagnetRejection::NoPoseAtCrossing),
        };
        // The gate refusing a crossing of the magnet last fixed, within the bar's span of travel
        // since, says the bar lingered at the field's edge (a robot standing or creeping over
        // it), not that the filter was more uncertain than it believed: no widening, no count
        // toward relocalising, and nothing for the adaptive noise.
        let bar_span_m = f64::from(self.bar.count) * pitch_m;
        let last_fixed = self.crossing.last_fixed;
        let lingering = association.outcome.is_err()
            && association.isolated.as_ref().is_some_and(|c| Some(c.magnet) == last_fixed)
            && self.crossing.travel_since_m < bar_span_m;
        let association = if lingering { Association { isolated: None, ..association } } else { association };
        if let Some(scored) = association.outcome.as_ref().ok().or(association.isolated.as_ref()) {
            self.adapt(&scored.scored);
        }
        // Widening answers a process noise larger than modelled, not a fault: never while the
        // gyro is found implausible or spiking (its heading is the encoders' then).
        let healthy =
            self.config.recovery.widen_on_rejection && !self.gyro_implausible() && !self.gyro_spiking();
        let association = match (&association.outcome, &association.isolated, association.at) {
            (Err(_), Some(isolated), Some(at)) if healthy => {
                self.widened(isolated, at, offset_m, &noise).unwrap_or(association)
            }
            _ => association,
        };
        match association.outcome {
            Ok(candidate) => {
                self.recovery.accepted();
                let mahalanobis2 = self.ekf.apply(&candidate.scored, [true; crate::ekf::N]).mahalanobis2;
                self.counters.magnets_accepted += 1;
                self.crossing.last_fixed = Some(candidate.magnet);
                // An edge crossing's longest chord may be the outermost sensor's, off its
                // magnet: shorter than a magnet makes, it is not learnt as one's extent.
                if !at_edge {
                    self.crossing.extent.learn(travel_m);
                }
                let magnet = candidate.magnet;
                let (along_std_m, lateral_std_m) = (libm::sqrt(noise[(0, 0)]), libm::sqrt(noise[(1, 1)]));
                let accepted =
                    Event::MagnetAccepted { magnet, offset_m, mahalanobis2, along_std_m, lateral_std_m };
                events.emit(stamp, accepted);
                self.heading_fix(stamp, magnet, offset_m, noise[(1, 1)], events);
            }
            Err(reason) => {
                self.counters.magnets_rejected += 1;
                self.crossing.previous = None;
                events.emit(stamp, Event::MagnetRejected { offset_m, reason });
                if let (Some(isolated), Some(at)) = (association.isolated, association.at) {
                    if self.recovery.rejected(&self.config.recovery) {
                        self.relocalise_on(stamp, &isolated, at, offset_m, &noise, events);
                    }
                }
            }
        }
    }

    /// An isolated crossing outside the gate: the filter was more uncertain than it believed.
    /// Its pose and bias covariance is widened by the factor that brings the crossing's d² to
    /// `WIDENED_TARGET` of the gate, and the crossing associated again; the widened
    /// association if the same magnet is then accepted, else the filter as it was and `None`.
    fn widened(
        &mut self,
        isolated: &Candidate,
        at: Pose,
        offset_m: f64,
        noise: &Matrix2<f64>,
    ) -> Option<Association> {
        let gate = self.config.magnet_gate_chi2;
        let factor = isolated.scored.mahalanobis2 / (WIDENED_TARGET * gate);
        let before = self.ekf;
        self.ekf.inflate_pose_and_bias(factor);
        let again = self.associate(at, offset_m, noise);
        match &again.outcome {
            Ok(c) if c.magnet == isolated.magnet => Some(again),
            _ => {
                self.ekf = before;
                None
            }
        }
    }

    /// The adaptive noise (`adaptive`): the along-track component of a fix feeds the travel
    /// scale, the lateral one the heading scale.
    fn adapt(&mut self, scored: &Scored<2>) {
        let ratio = |i: usize| sq(scored.innovation[i]) / scored.s[(i, i)];
        let adaptive = self.config.adaptive;
        self.travel_noise.observe(&adaptive, ratio(0));
        self.heading_noise.observe(&adaptive, ratio(1));
    }

    /// Lost: the reset on an isolated crossing (`recovery`).
    fn relocalise_on(
        &mut self,
        stamp: Stamp,
        isolated: &Candidate,
        at: Pose,
        offset_m: f64,
        noise: &Matrix2<f64>,
        events: &mut impl EventSink,
    ) {
        let (magnet, mahalanobis2) = (isolated.magnet, isolated.scored.mahalanobis2);
        let rejections = self.config.recovery.relocalise_after_rejections;
        events.emit(stamp, Event::LocalisationLost { magnet, mahalanobis2, rejections });
        let bias_var = sq(self.config.initial_gyro_bias_std_radps);
        let pose = super::recovery::reset_on_magnet(
            &mut self.ekf,
            &self.config.recovery,
            super::recovery::Crossed { at, magnet: self.magnets[magnet as usize], offset_m },
            [noise[(0, 0)], noise[(1, 1)]],
            self.bar.mount_forward_m,
            bias_var,
        );
        let (x_m, y_m, heading_rad) = (pose.x_m, pose.y_m, pose.heading_rad);
        events.emit(stamp, Event::Relocalised { x_m, y_m, heading_rad });
    }

    /// R of a crossing (module docs): along-track (v·T)²/24 + floor², lateral
    /// pitch²/(12·n) + floor², with v the speed, T the bar's sample period and n the patterns
    /// that gave an offset; the lateral term is the chord fit's variance + floor² where the
    /// crossing has one ([`Crossing::chord_fit`]).
    fn crossing_noise(&self, crossing: &Crossing, period_s: f64) -> Matrix2<f64> {
        let e = &self.config;
        let step_m = libm::fabs(self.speed_mps()) * period_s;
        let along = sq(step_m) / 24.0 + sq(e.hall_along_std_floor_m);
        let patterns = f64::from(crossing.patterns.saturating_sub(crossing.garbled).max(1));
        let lateral = sq(self.bar.pitch_m) / (12.0 * patterns) + sq(e.hall_lateral_std_floor_m);
        Matrix2::from_diagonal(&Vector2::new(along, lateral))
    }

    /// The mapped magnet the crossing at `pose` with lateral offset `offset_m` and noise `r` was
    /// (module docs).
    fn associate(&self, pose: Pose, offset_m: f64, r: &Matrix2<f64>) -> Association {
        let e = &self.config;
        let mut best: Option<Candidate> = None;
        let mut second_in_gate: Option<u16> = None;
        // The nearest magnet (index, distance) and the next nearest's distance, for isolation.
        let mut nearest: Option<(u16, f64)> = None;
        let mut second_m = f64::INFINITY;
        for (index, &magnet) in self.magnets.iter().enumerate().take(MAX_MAGNETS) {
            let distance = pose.position().distance_to(magnet);
            match nearest {
                Some((_, d)) if d <= distance => second_m = second_m.min(distance),
                _ => {
                    second_m = nearest.map_or(second_m, |(_, d)| d);
                    nearest = Some((index as u16, distance));
                }
            }
            if distance > e.magnet_search_radius_m {
                continue;
            }
            let ([along, lateral], j) = bar_measurement(pose, self.bar.mount_forward_m, magnet);
            let innovation = Vector2::new(0.0 - along, offset_m - lateral);
            let h = crate::ekf::pose_jacobian(j);
            let Ok(scored) = self.ekf.score(&innovation, &h, r) else { continue };
            let candidate = Candidate { magnet: index as u16, scored };
            let in_gate = |c: &Candidate| c.scored.mahalanobis2 <= e.magnet_gate_chi2;
            match &best {
                Some(b) if b.scored.mahalanobis2 <= candidate.scored.mahalanobis2 => {
                    if in_gate(&candidate) && second_in_gate.is_none() {
                        second_in_gate = Some(candidate.magnet);
                    }
                }
                _ => {
                    if let Some(b) = best.as_ref().filter(|b| in_gate(b)) {
                        second_in_gate = Some(b.magnet);
                    }
                    best = Some(candidate);
                }
            }
        }
        let at = Some(pose);
        let outcome = |reason| Association { outcome: Err(reason), isolated: None, at };
        match best {
            Some(b) if b.scored.mahalanobis2 <= e.magnet_gate_chi2 => match second_in_gate {
                Some(second) => outcome(MagnetRejection::Ambiguous { first: b.magnet, second }),
                None => Association { outcome: Ok(b), isolated: None, at },
            },
            b => {
                let reason = MagnetRejection::OutsideGate {
                    nearest: b.as_ref().map(|c| c.magnet),
                    mahalanobis2: b.as_ref().map_or(f64::INFINITY, |c| c.scored.mahalanobis2),
                };
                let isolated = b.filter(|c| {
                    nearest.is_some_and(|(index, d)| {
                        index == c.magnet && super::recovery::isolated(&e.recovery, d, second_m)
                    })
                });
                Association { outcome: Err(reason), isolated, at }
            }
        }
    }

    /// The robot left its route (an avoidance manoeuvre): the next crossing starts a new pair.
    pub fn detoured(&mut self) {
        self.crossing.previous = None;
    }

    fn heading_fix(
        &mut self,
        stamp: Stamp,
        magnet: u16,
        offset_m: f64,
        offset_var_m2: f64,
        events: &mut impl EventSink,
    ) {
        let travel = core::mem::take(&mut self.crossing.travel_since_m);
        let path = core::mem::take(&mut self.crossing.path_since);
        let heading_rad = self.ekf.pose().heading_rad;
        let heading_var = self.ekf.covariance()[(2, 2)];
        let fix = AcceptedFix { magnet, offset_m, offset_var_m2, heading_rad, heading_var };
        let previous = self.crossing.previous.replace(fix);
        let Some(from) = previous.filter(|p| p.magnet != magnet) else {
            return;
        };
        self.pair_heading_fix(stamp, from, fix, (travel, path), events);
        if let Some(this) = self.crossing.previous.as_mut() {
            this.heading_var = self.ekf.covariance()[(2, 2)];
        }
    }

    /// The heading fix of a pair (module docs).
    fn pair_heading_fix(
        &mut self,
        stamp: Stamp,
        from: AcceptedFix,
        to: AcceptedFix,
        (travel, path): (f64, RelativePath),
        events: &mut impl EventSink,
    ) {
        let (magnet, offset_m, offset_var_m2, heading_rad) =
            (to.magnet, to.offset_m, to.offset_var_m2, to.heading_rad);
        let (a, b) = (self.magnets[from.magnet as usize], self.magnets[magnet as usize]);
        let length = a.distance_to(b);
        let e = &self.config;
        let skip = |reason| Event::HeadingFixSkipped { from: from.magnet, to: magnet, reason };
        let turn = libm::fabs(angle_diff(heading_rad, from.heading_rad));
        let on_route_m = 0.5 * f64::from(self.bar.count) * self.bar.pitch_m;
        if !self.route.on_one_straight(a, b, on_route_m)
            || travel > STRAIGHT_TRAVEL_RATIO * length + STRAIGHT_TRAVEL_SLACK_M
            || turn > e.heading_fix_max_turn_rad
        {
            return events.emit(stamp, skip(HeadingFixSkip::NotStraight));
        }
        let Some(chord) = heading_from_pair(a, from.offset_m, b, offset_m) else {
            return events.emit(stamp, skip(HeadingFixSkip::Inconsistent));
        };
        // The heading at B is the chord's plus the angle between the drive's chord and its end,
        // which the predictions alone give (the drive's shape: a heading error rotates it, it
        // does not change it); on a path of constant curvature that is half the turn. The
        // uncertainty the drive between added counts a quarter of its growth.
        let estimated_turn = angle_diff(heading_rad, from.heading_rad);
        let off_chord = path.end_heading_off_chord().unwrap_or(0.5 * estimated_turn);
        let heading = wrap_angle(chord + off_chord);
        let turn_var = (self.ekf.covariance()[(2, 2)] - from.heading_var).max(0.0);
        let var = (from.offset_var_m2 + offset_var_m2) / sq(length)
            + sq(e.heading_fix_std_floor_rad)
            + 0.25 * turn_var;
        let innovation = Vector1::new(wrap_angle(heading - self.ekf.pose().heading_rad));
        let h = crate::ekf::component_jacobian(2);
        // A heading fix does not feed the adaptive heading scale: it reuses the offsets of two
        // position fixes that already did, and its σ, from their variances, ignores that the
        // two offsets' errors are alike (the robot passes both at nearly the same offset), so
        // its ratio sits below 1 and would pull the scale down whatever the bias does.
        let update = self.ekf.update(&innovation, &h, &Matrix1::new(var), e.heading_gate_chi2);
        match update {
            Ok(_) => {
                self.counters.heading_fixes += 1;
                events
                    .emit(stamp, Event::HeadingFixed { from: from.magnet, to: magnet, heading_rad: heading });
            }
            Err(_) => events.emit(stamp, skip(HeadingFixSkip::Inconsistent)),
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Drives `track` along arcs of radius `radius_m`, each turning its angle (rad, left
    /// positive), in steps of 1 mm.
    fn drive(track: &mut CrossingTrack, radius_m: f64, turns_rad: &[f64]) {
        let mut pose = Pose::new(0.0, 0.0, 0.0);
        for &turn in turns_rad {
            let steps = (radius_m * turn.abs() / 0.001).round() as usize;
            let step_turn = turn / steps as f64;
            for _ in 0..steps {
                let (s, c) = libm::sincos(pose.heading_rad + 0.5 * step_turn);
                let chord = 2.0 * radius_m * libm::sin(0.5 * step_turn.abs());
                let next =
                    Pose::new(pose.x_m + chord * c, pose.y_m + chord * s, pose.heading_rad + step_turn);
                track.on_motion(pose, next);
                pose = next;
            }
        }
    }

    #[test]
    fn the_heading_at_a_drives_end_against_its_chord_by_hand() {
        // One arc turning φ: the chord's bearing is φ/2, so the end heading is φ/2 off it (the
        // "half the turn" of a constant curvature).
        let phi = 0.02;
        let mut arc = CrossingTrack::default();
        drive(&mut arc, 25.0, &[phi]);
        let off = arc.path_since.end_heading_off_chord().expect("a path");
        assert!((off - 0.5 * phi).abs() < 1e-6, "{off}");
        // An S of two equal arcs, +φ then −φ: the end heading is the start's, and the chord's
        // bearing is atan(2R(1 − cos φ)/(2R sin φ)) = φ/2, so the end is φ/2 to the right of its
        // chord, where "half the turn" (0) says on it.
        let mut s_curve = CrossingTrack::default();
        drive(&mut s_curve, 25.0, &[phi, -phi]);
        let off = s_curve.path_since.end_heading_off_chord().expect("a path");
        assert!((off + 0.5 * phi).abs() < 1e-6, "{off}");
        // A path of unknown shape, or of no length, says nothing.
        s_curve.on_path_unknown();
        assert_eq!(s_curve.path_since.end_heading_off_chord(), None);
        assert_eq!(CrossingTrack::default().path_since.end_heading_off_chord(), None);
    }
}
