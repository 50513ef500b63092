//! How the navigator re-times the reference beyond the transitions that ask for it
//! ([`super::clock`] module docs): during the rejoin that follows every re-time, and after a
//! magnet fix that moves the estimate along the track.
//!
//! Inputs: the estimated pose, the route, the profile, the reference clock, the controller's
//! tolerances. Output: the clock re-timed; the rejoin ended once the robot is back.

use super::{clock, controller, Mode, Navigator};
use crate::angle::wrap_angle;
use crate::geometry::Pose;
use crate::Stamp;

impl Navigator<'_> {
    /// The re-times of this control step at `now`, the robot estimated at `pose`: a transition's
    /// (to the robot's projection, beginning a rejoin), the rejoin's own, and a magnet fix's.
    /// A transition's projection is searched about the avoider's progress when there is one
    /// (a detour may end nearer another stretch of the route: the other leg of a U; the avoider
    /// is moved to a new route or a relocalised pose first); without avoidance, on the whole
    /// route after a new route or a relocalisation, else within `REJOIN_SEARCH_M` of the
    /// reference, which stood with the robot (a resume: on a route that crosses itself the
    /// nearest point may be another pass).
    pub(super) fn retime(&mut self, now: Stamp, pose: Pose) {
        let anywhere = core::mem::take(&mut self.retime_anywhere);
        if self.supervisor.take_retime() {
            let (from, to) = match self.avoider.as_ref() {
                Some(avoider) => avoider.progress_window(&self.config.avoidance),
                None if anywhere => (0.0, self.route.length_m()),
                None => {
                    let reference_s_m = self.profile.at(self.clock.t_s(now)).s_m;
                    (reference_s_m - clock::REJOIN_SEARCH_M, reference_s_m + clock::REJOIN_SEARCH_M)
                }
            };
            let here = self.route.project(pose.position(), from, to);
            self.clock.retime(now, self.profile.time_at(here.s_m));
            self.rejoin.begin(here.s_m);
        }
        let fix_shift_m = core::mem::take(&mut self.fix_shift_m);
        match (self.rejoin.s_m(), self.supervisor.mode()) {
            (Some(s_m), Mode::Tracking) => self.follow_route(now, pose, s_m),
            (None, Mode::Tracking) if libm::fabs(fix_shift_m) > self.fix_retime_m() => {
                self.absorb_fix(now, pose)
            }
            _ => {}
        }
    }

    /// The rejoin (`clock` module docs): whether the robot, which projected near `s_m`, is back
    /// on the route; once it is, the reference is re-timed to its projection.
    fn follow_route(&mut self, now: Stamp, pose: Pose, s_m: f64) {
        let search = clock::REJOIN_SEARCH_M;
        let here = self.route.project(pose.position(), s_m - search, s_m + search);
        let c = &self.config.controller;
        let heading_error = wrap_angle(pose.heading_rad - self.route.pose_at(here.s_m).heading_rad);
        let on_route = here.distance_m <= c.rejoin_tolerance_m
            && libm::fabs(heading_error) <= c.rejoin_heading_tolerance_rad;
        // Where the profile is at rest (the route's ends) the reference would hold the robot.
        let back = on_route || self.profile.speed_at(here.s_m) < clock::REJOIN_MIN_SPEED_MPS;
        self.rejoin.follow(here.s_m, back);
        if back {
            self.clock.retime(now, self.profile.time_at(here.s_m));
        }
    }

    /// A magnet fix moved the estimate along the track by more than [`Self::fix_retime_m`]: the
    /// reference is re-timed to where the corrected estimate projects near it, so that it
    /// absorbs the correction instead of the tracker chasing it (a 17 mm fix at 0.2 m/s would
    /// ask 9 % above the reference's speed).
    fn absorb_fix(&mut self, now: Stamp, pose: Pose) {
        let reference_s_m = self.profile.at(self.clock.t_s(now)).s_m;
        let search = clock::REJOIN_SEARCH_M;
        let here = self.route.project(pose.position(), reference_s_m - search, reference_s_m + search);
        self.clock.retime(now, self.profile.time_at(here.s_m));
    }

    /// The along-track fix beyond which the tracker's k1·Δ would exceed the cruise speed by
    /// `controller::FIX_SPEED_EXCESS`, m (1 cm for the paper's robot).
    fn fix_retime_m(&self) -> f64 {
        controller::FIX_SPEED_EXCESS * self.profile.cruise_mps() / self.config.controller.gains.k1_per_s
    }
}
