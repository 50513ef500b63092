//! Following a local plan ([`super::planner`]): its goals across the route beyond the target,
//! the plan made and made again, and the carrot on it the robot steers for (module docs of
//! [`super`]).

use super::planner::Inflation;
use super::{half_diagonal, AvoidanceConfig, Avoider, Decision, Situation, CLEARANCE_SLACK_M};
use crate::events::EventSink;
use crate::geometry::{Point, Pose};
use crate::navigator::supervisor::{Cause, Supervisor};
use crate::route::Route;
use crate::Stamp;

/// While following a plan, it is made again from where the robot is this often, µs.
const PLAN_REFRESH_US: u64 = 500_000;
/// The plan follower heads for the path point this far on, m.
const PLAN_CARROT_M: f64 = 0.5;
/// Following a plan directly ends after this much travel, and VFH+ steers again, m.
const PLAN_FOLLOW_M: f64 = 1.0;
/// Within this of the plan's end, the plan is done, m.
const PLAN_REACHED_M: f64 = 0.2;
/// Goals of a plan: points of a band `PLAN_GOAL_HALF_WIDTH_M` either side of the route, over
/// `PLAN_GOAL_SPAN_M` from the target on, every `PLAN_GOAL_STEP_M` along and across; a goal
/// off the route costs `PLAN_GOAL_OFFSET_COST` planner steps (10 per cell) per cell of offset,
/// so that the plan ends on the route unless that costs three times the offset in path.
const PLAN_GOAL_STEP_M: f64 = 0.1;
const PLAN_GOAL_SPAN_M: f64 = 1.0;
const PLAN_GOAL_HALF_WIDTH_M: f64 = 0.6;
const PLAN_GOAL_OFFSET_COST: u16 = 30;
/// A plan longer than this many times the straight distance to its goal leaves the route
/// behind (the planner's dead-end rule: such a way round goes through space the sensors have
/// not seen, such as the far side of a wall): it is not taken.
const PLAN_MAX_DETOUR_RATIO: f64 = 3.0;

impl Avoider {
    /// The goals of a plan: a band across the route from the target on (module docs).
    fn plan_goals<'r>(&self, route: &'r Route) -> impl Iterator<Item = (Point, u16)> + 'r {
        let (target, end) = (self.target_s_m, route.length_m());
        let along = libm::round(PLAN_GOAL_SPAN_M / PLAN_GOAL_STEP_M) as i32;
        let across = libm::round(PLAN_GOAL_HALF_WIDTH_M / PLAN_GOAL_STEP_M) as i32;
        (0..=along).flat_map(move |i| {
            let pose = route.pose_at((target + i as f64 * PLAN_GOAL_STEP_M).min(end));
            (-across..=across).map(move |j| {
                let cost = PLAN_GOAL_OFFSET_COST.saturating_mul(j.unsigned_abs() as u16);
                (pose.transform_point(0.0, j as f64 * PLAN_GOAL_STEP_M), cost)
            })
        })
    }

    /// A plan from `pose` to the first reachable goal (module docs); its length if found.
    fn make_plan(&mut self, config: &AvoidanceConfig, route: &Route, pose: Pose, now: Stamp) -> Option<f64> {
        self.last_plan = Some(now);
        self.planned = false;
        let inflation = Self::inflation(config);
        let goals = self.plan_goals(route);
        let from = pose.position();
        let length = self
            .planner
            .plan(self.vfh.grid(), &inflation, from, goals)
            .filter(|path| {
                path.end().is_some_and(|end| path.length_m <= PLAN_MAX_DETOUR_RATIO * end.distance_to(from))
            })
            .map(|path| path.length_m);
        self.planned = length.is_some();
        length
    }

    /// Makes the plan again when `period_us` has passed since the last; whether one is held.
    pub(super) fn refresh_plan(
        &mut self,
        config: &AvoidanceConfig,
        route: &Route,
        pose: Pose,
        now: Stamp,
        period_us: u64,
    ) -> bool {
        if self.last_plan.is_none_or(|last| now.saturating_sub(last) >= period_us) {
            self.make_plan(config, route, pose, now);
        }
        self.planned
    }

    pub(super) fn follow_plan(
        &mut self,
        config: &AvoidanceConfig,
        route: &Route,
        at: &Situation<'_>,
        supervisor: &mut Supervisor,
        events: &mut impl EventSink,
    ) -> Decision {
        let (now, pose) = (at.now, at.pose);
        if !self.refresh_plan(config, route, pose, now, PLAN_REFRESH_US) {
            supervisor.apply(now, Cause::NoWayThrough, events);
            return Decision::Stop;
        }
        let path = self.planner.path();
        let done = path.end().is_none_or(|end| end.distance_to(pose.position()) < PLAN_REACHED_M)
            || pose.position().distance_to(self.following_from) >= PLAN_FOLLOW_M;
        if done {
            supervisor.apply(now, Cause::ManoeuvreDone, events);
            return Decision::Stop;
        }
        let heading = pose.position().bearing_to(self.clear_carrot(config, pose.position()));
        Decision::Steer(self.drive_toward(config, at, heading))
    }

    /// The carrot on the plan: the farthest point up to `PLAN_CARROT_M` along it that the robot
    /// reaches in a straight line with the plan's hard clearance (or no nearer to a certain cell
    /// than it already is), so that it does not cut a bend of the path where the protective
    /// field would hold it; the path's next cell when none is.
    fn clear_carrot(&self, config: &AvoidanceConfig, from: Point) -> Point {
        let certain = self.certain(config);
        let hard_m = Self::inflation(config).hard_m;
        let reach_m = certain.nearest(from, hard_m).map_or(hard_m, |d| d.min(hard_m) - CLEARANCE_SLACK_M);
        let reachable = |carrot: Point| certain.segment_clear(from, carrot, reach_m);
        self.planner.path().reachable_carrot(from, PLAN_CARROT_M, config.vfh.cell_m, reachable)
    }

    /// The planner's inflation (module docs of [`planner`]): a cell's centre lies within half its
    /// diagonal of what echoed in it.
    fn inflation(config: &AvoidanceConfig) -> Inflation {
        let half_diagonal = half_diagonal(config);
        let r = config.vfh.robot_radius_m;
        Inflation {
            certainty: config.vfh.blocking_certainty,
            hard_m: r + config.min_gap_m + half_diagonal,
            soft_m: r + config.vfh.safety_distance_m + half_diagonal,
        }
    }
}
