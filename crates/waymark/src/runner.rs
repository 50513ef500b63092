//! The closed-loop runner: the simulated robot and its sensors on one side, the navigator on
//! the other, joined tick by tick. Time is the integer tick count k; the stamp of tick k is
//! k·dt µs.
//!
//! One tick: the sensors due at this stamp sample the truth and their readings go to the
//! navigator; the navigator's control step gives wheel commands; metrics and rows are recorded;
//! the arrival rule is checked; the true robot moves for one period under the commands.

use crate::consistency::Consistency;
use crate::delivery::{Commands, Deliveries};
use crate::event_line::{EventBody, EventLine};
use crate::log::LogTick;
use crate::metrics::{Metrics, Summary};
use crate::record::{Recorder, TrajectoryRow};
use crate::report::frames::{Frame, LatestRanges};
use crate::scenario::Prepared;
use waymark_core::events::{Event, EventSink};
use waymark_core::geometry::Point;
use waymark_core::navigator::{Mode, Navigator, Reading};
use waymark_core::vfh::Steering;
use waymark_core::Stamp;
use waymark_sim::encoders::Encoders;
use waymark_sim::faults::{Channel, Delivery, FaultPlan};
use waymark_sim::hall_bar::HallBar;
use waymark_sim::imu::Gyro;
use waymark_sim::sonar::{SonarSample, Sonars};
use waymark_sim::TrueRobot;

/// What to keep besides the summary.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RunOptions {
    /// Keep one [`TrajectoryRow`] a tick.
    pub trajectory: bool,
    /// Keep the navigator's events.
    pub events: bool,
    /// Keep the VFH+ histograms of the first tick at or after this stamp (µs).
    pub histograms_at_us: Option<u64>,
    /// Hand every reading and a [`LogTick`] a tick to the sink (for `run --log`).
    pub log: bool,
    /// Hand the sink a [`Frame`] of the report's animation every so many µs.
    pub frames_every_us: Option<u64>,
}

/// The VFH+ histograms at one tick (the paper's Fig. 9).
#[derive(Clone, Debug, PartialEq)]
pub struct HistogramSnapshot {
    pub t_s: f64,
    pub sector_deg: f64,
    pub primary: Vec<f64>,
    pub binary: Vec<bool>,
    pub masked: Vec<bool>,
    pub threshold_low: f64,
    pub threshold_high: f64,
    /// The chosen direction (deg, world frame), `None` if no cycle ran or none was free.
    pub chosen_deg: Option<f64>,
    /// The target direction the cycle was given (deg, world frame), `None` if no cycle ran.
    pub target_deg: Option<f64>,
    pub heading_deg: f64,
    pub avoiding: bool,
    /// The estimated pose and commanded speed the cycle used.
    pub x_m: f64,
    pub y_m: f64,
    pub speed_mps: f64,
    /// Every non-empty grid cell: world cell index (i, j) and certainty.
    pub grid: Vec<(i32, i32, u8)>,
}

/// A finished run.
#[derive(Clone, Debug)]
pub struct RunOutput {
    pub summary: Summary,
    pub trajectory: Vec<TrajectoryRow>,
    pub events: Vec<EventLine>,
    pub histograms: Option<HistogramSnapshot>,
}

/// What a run hands over as it goes: one row a tick (if asked for) and each event as it
/// happens, so that a long run's memory does not grow with its length.
pub trait RunSink {
    /// One tick's row.
    fn row(&mut self, row: &TrajectoryRow);
    /// One event, in the order they happened.
    fn event(&mut self, event: EventLine);
    /// One reading as the navigator received it (with [`RunOptions::log`]).
    fn reading(&mut self, _reading: &Reading) {}
    /// One tick as a log records it, after the tick's row and events (with [`RunOptions::log`]).
    fn tick(&mut self, _tick: &LogTick) {}
    /// One frame of the report's animation (with [`RunOptions::frames_every_us`]).
    fn frame(&mut self, _frame: &Frame) {}
}

/// Keeps everything (what [`run`] returns).
#[derive(Default)]
struct Collect {
    rows: Vec<TrajectoryRow>,
    events: Vec<EventLine>,
}

impl RunSink for Collect {
    fn row(&mut self, row: &TrajectoryRow) {
        self.rows.push(*row);
    }
    fn event(&mut self, event: EventLine) {
        self.events.push(event);
    }
}

/// The navigator's events of one tick, handed to the run's sink after it.
struct TickEvents {
    keep: bool,
    events: Vec<(Stamp, Event)>,
    /// NEES a tick and the NIS of every accepted fix, kept whatever `keep` says.
    consistency: Consistency,
    /// Episodes and plans, counted whatever `keep` says.
    avoidance: crate::metrics::AvoidanceStats,
    /// The faults the health checks flagged, kept whatever `keep` says (at most
    /// [`MAX_FAULTS_LISTED`]).
    faults: Vec<crate::metrics::FaultDetected>,
    /// A magnet fix was accepted since the runner last looked.
    fixed: bool,
}

/// `faults_detected` lists at most this many, so that a fault flapping for hours keeps the
/// summary's memory bounded; `events.jsonl` has them all.
pub const MAX_FAULTS_LISTED: usize = 1000;

impl EventSink for TickEvents {
    fn emit(&mut self, stamp: Stamp, event: Event) {
        match event {
            Event::MagnetAccepted { mahalanobis2, .. } => {
                self.fixed = true;
                self.consistency.fix(mahalanobis2)
            }
            Event::AvoidanceEntered => self.avoidance.episodes += 1,
            Event::Replanned { .. } => self.avoidance.replans += 1,
            Event::FaultDetected { fault, sensor } if self.faults.len() < MAX_FAULTS_LISTED => {
                let t_s = crate::event_line::seconds(stamp);
                self.faults.push(crate::metrics::FaultDetected { kind: fault, t_s, sensor });
            }
            _ => {}
        }
        if self.keep {
            self.events.push((stamp, event));
        }
    }
}

/// The rule of CONTRACT.md: standing still is |v| < 0.01 m/s and |ω| < 0.01 rad/s.
const STILL_V_MPS: f64 = 0.01;
const STILL_OMEGA_RADPS: f64 = 0.01;
const STILL_FOR_US: u64 = 500_000;
const ARRIVED_WITHIN_M: f64 = 0.02;
/// Obstacles farther than this from the footprint are not searched for the least clearance
/// (the start's is measured whatever the distance), m.
const CLEARANCE_REACH_M: f64 = 1.0;
/// The clearance search reaches this much beyond the least clearance so far, so that the robot
/// may move this far before the next is needed, m.
const CLEARANCE_AHEAD_M: f64 = 0.1;
/// A clearance bound is trusted only this far above the least clearance (rounding), m.
const CLEARANCE_SLACK_M: f64 = 1e-9;

/// Runs `prepared` with its scenario's seed, keeping every row and event asked for.
pub fn run(prepared: &Prepared, options: RunOptions) -> RunOutput {
    let mut collect = Collect::default();
    let (summary, histograms) = run_into(prepared, options, &mut collect, None);
    RunOutput { summary, trajectory: collect.rows, events: collect.events, histograms }
}

/// Runs `prepared`, handing rows and events to `sink` as they happen; stops at the next tick
/// once `interrupt` is set (the outcome is then `interrupted`).
pub fn run_into(
    prepared: &Prepared,
    options: RunOptions,
    sink: &mut dyn RunSink,
    interrupt: Option<&std::sync::atomic::AtomicBool>,
) -> (Summary, Option<HistogramSnapshot>) {
    let s = &prepared.scenario;
    let seed = s.seed;
    // The navigator starts from the route's start; the true robot where it was placed.
    let start = prepared.placement.start(prepared.route.start_pose(), seed);
    let mut robot = TrueRobot::new(prepared.motors, start, seed);
    let mut encoders = Encoders::new(s.sensors.encoders.ticks_per_rev, s.sensors.encoders.rate_hz);
    let mut gyro = Gyro::new(prepared.gyro, seed);
    let mut hall = HallBar::new(prepared.hall, prepared.magnets.clone(), start, seed);
    // The truth at the previous tick, for the sensors that sample between ticks.
    let mut previous = (0, start);
    let mut sonars = Sonars::new(prepared.sonar.clone(), seed);
    let use_sonars = prepared.navigator.avoidance.enabled;
    let mut sonar_buffer: Vec<SonarSample> = Vec::with_capacity(16);
    let mut latest_ranges = LatestRanges::new(prepared.sonar.angles_rad.len());
    let mut next_frame_us = 0;
    let world = &prepared.world;
    let radius = s.robot.radius_m;
    let mut min_clearance = world.distance(start.position(), f64::INFINITY) - radius;
    let mut collided = min_clearance <= 0.0;
    // Where the clearance was last searched, and a bound it was at least there.
    let mut clearance_seen = None;
    let mut histograms = None;
    let mut navigator =
        Navigator::new(prepared.navigator, &prepared.route, prepared.profile, &prepared.magnets);
    let mut metrics = Metrics::new(prepared);
    let recorder = Recorder::new(prepared);
    let mut tick_events = TickEvents {
        keep: options.events,
        events: Vec::new(),
        consistency: Consistency::default(),
        avoidance: Default::default(),
        faults: Vec::new(),
        fixed: false,
    };
    let mut last_fix_driven_m = 0.0;
    let mut faults = FaultPlan::new(prepared.faults.clone(), prepared.sonar.angles_rad.len(), seed);
    let mut deliveries = Deliveries::default();
    let mut commands = Commands::default();
    let (sonar_min_m, sonar_max_m) = (prepared.sonar.min_range_m, prepared.sonar.max_range_m);
    let mut avoiding_ticks = 0u64;
    let mut gave_up = None;
    let mut interrupted = false;
    let mut last_yaw_rate = 0.0;
    let dt_us = prepared.dt_us;
    let dt_s = dt_us as f64 * 1e-6;
    let last_tick = (s.max_time_s * 1e6 / dt_us as f64).floor() as u64;
    let goal = prepared.route.end_pose().position();
    let mut still_since: Option<Stamp> = None;
    let mut arrived = false;
    let mut end_stamp = 0;
    for tick in 0..=last_tick {
        let now = tick * dt_us;
        end_stamp = now;
        if interrupt.is_some_and(|flag| flag.load(std::sync::atomic::Ordering::Relaxed)) {
            interrupted = true;
            break;
        }
        let truth = robot.pose();
        let (before_us, before) = std::mem::replace(&mut previous, (now, truth));
        deliveries.start_tick(now);
        if !faults.is_empty() {
            robot.set_slip_override(faults.slip_std(now));
            // Shown first, then hidden where any of its faults holds.
            for (magnet, _) in faults.magnet_faults(now) {
                hall.set_hidden(magnet, false);
            }
            for (magnet, _) in faults.magnet_faults(now).filter(|(_, holds)| *holds) {
                hall.set_hidden(magnet, true);
            }
        }
        let mut offer = |channel: Channel, reading: Reading, faults: &mut FaultPlan| {
            let how = if faults.is_empty() { Delivery::Now } else { faults.delivery(now, channel) };
            deliveries.offer(now, channel, reading, how);
        };
        if let Some(g) = gyro.sample(now, robot.twist().1) {
            let yaw_rate_radps =
                if faults.is_empty() { g.yaw_rate_radps } else { faults.gyro(now, g.yaw_rate_radps) };
            last_yaw_rate = yaw_rate_radps;
            offer(Channel::Gyro, Reading::Gyro { stamp: g.stamp_us, yaw_rate_radps }, &mut faults);
        }
        if let Some(e) = encoders.sample(now, robot.wheel_angles_rad()) {
            let counts = (e.left_ticks, e.right_ticks);
            let counts = if faults.is_empty() { Some(counts) } else { faults.encoders(now, counts) };
            if let Some((left_ticks, right_ticks)) = counts {
                let reading = Reading::Encoders { stamp: e.stamp_us, left_ticks, right_ticks };
                offer(Channel::Encoders, reading, &mut faults);
            }
        }
        if let Some(h) = hall.sample(before_us, before, now, truth) {
            let pattern = if faults.is_empty() { h.pattern } else { faults.hall(now, h.pattern) };
            offer(Channel::HallBar, Reading::HallBar { stamp: h.stamp_us, pattern }, &mut faults);
        }
        if use_sonars {
            sonar_buffer.clear();
            sonars.sample(now, truth, world, &mut sonar_buffer);
            if !faults.is_empty() {
                faults.sonar(now, &mut sonar_buffer, sonar_min_m, sonar_max_m);
            }
            latest_ranges.update(&sonar_buffer);
            for r in &sonar_buffer {
                let reading = Reading::Range { stamp: r.stamp_us, sensor: r.sensor, range_m: r.range_m };
                offer(Channel::Ultrasonic, reading, &mut faults);
            }
        }
        let events = &mut tick_events;
        for reading in deliveries.ready() {
            if options.log {
                sink.reading(reading);
            }
            navigator.handle(*reading, &mut *events);
        }
        let step = navigator.control(now, events);
        if histograms.is_none() && options.histograms_at_us.is_some_and(|at| now >= at) {
            histograms = snapshot(&navigator, now);
        }
        let estimate = navigator.estimate_at(now);
        metrics.observe(truth, estimate.pose());
        tick_events.consistency.observe(truth, robot.twist(), &estimate);
        if std::mem::take(&mut tick_events.fixed) {
            last_fix_driven_m = robot.driven_m();
        }
        if options.trajectory {
            sink.row(&recorder.row(now, truth, robot.twist(), &estimate, &step, &metrics));
        }
        for (stamp, event) in tick_events.events.drain(..) {
            sink.event(recorder.event(stamp, event));
        }
        if let Some(every) = options.frames_every_us.filter(|_| now >= next_frame_us) {
            next_frame_us = now.saturating_add(every.max(1));
            sink.frame(&Frame::of(now, truth, &navigator, &step, &latest_ranges));
        }
        if options.log {
            sink.tick(&log_tick(now, &navigator, truth, robot.twist(), &step, last_yaw_rate));
        }

        if navigator.is_avoiding() {
            avoiding_ticks += 1;
        }
        if let Mode::GaveUp(reason) = step.mode {
            // The navigator has ended the run on its own.
            gave_up = Some(reason);
            break;
        }
        let (v, omega) = robot.twist();
        let still = v.abs() < STILL_V_MPS && omega.abs() < STILL_OMEGA_RADPS;
        still_since = if still { still_since.or(Some(now)) } else { None };
        let stood = still_since.is_some_and(|since| now - since >= STILL_FOR_US);
        if step.reference.finished
            && stood
            && estimate.pose().position().distance_to(goal) <= ARRIVED_WITHIN_M
        {
            arrived = true;
            break;
        }
        if collided {
            break;
        }
        if tick < last_tick {
            robot.step(commands.send(now, step.wheels, faults.command_delay_us(now)), dt_s);
            hall.track_crossings(robot.pose());
            let here = robot.pose().position();
            // The clearance moves by at most the distance the robot moved: while what was found
            // last, less that, stays above the least clearance so far, neither it nor a touch
            // can change and the world is not searched.
            let unchanged = clearance_seen.is_some_and(|(at, bound): (Point, f64)| {
                bound - at.distance_to(here) > min_clearance + CLEARANCE_SLACK_M
            });
            if !world.is_empty() && !unchanged {
                // Only an obstacle nearer than the least clearance so far can lower it (or
                // touch): the search reaches no farther (the world's buckets under a 2.5 m box
                // each tick cost 13 % of a run), but for `CLEARANCE_AHEAD_M`, which spares the
                // searches of the next ticks.
                let reach_m = radius + min_clearance.clamp(0.0, CLEARANCE_REACH_M) + CLEARANCE_AHEAD_M;
                let clearance = world.distance(here, reach_m) - radius;
                clearance_seen = Some((here, clearance.min(reach_m - radius)));
                min_clearance = min_clearance.min(clearance);
                if clearance <= 0.0 {
                    // The bumper: the robot stops at once, and the run ends on the next tick.
                    collided = true;
                    robot.halt();
                }
            }
        }
    }
    let counters = navigator.counters();
    let mut summary = metrics.summary(prepared, arrived, end_stamp, &robot, hall.crossings(), counters);
    summary.collided = collided;
    summary.consistency = tick_events.consistency.stats();
    summary.estimation.driven_since_last_fix_m = crate::metrics::round(robot.driven_m() - last_fix_driven_m);
    summary.faults_detected = tick_events.faults;
    summary.avoidance = crate::metrics::AvoidanceStats {
        time_s: crate::metrics::round(avoiding_ticks as f64 * dt_s),
        max_excess_deviation_m: metrics.max_excess_m(),
        ..tick_events.avoidance
    };
    if let Some(reason) = gave_up {
        summary.outcome = crate::metrics::Outcome::Stopped;
        summary.stop_reason = Some(reason);
    }
    if collided {
        summary.outcome = crate::metrics::Outcome::Collided;
    }
    summary.reached_goal &= !collided;
    summary.arrived &= !collided;
    summary.min_clearance_m = (!world.is_empty()).then(|| crate::metrics::round(min_clearance.max(0.0)));
    if interrupted {
        summary.outcome = crate::metrics::Outcome::Interrupted;
    }
    if options.events {
        let outcome = summary.outcome;
        sink.event(EventLine {
            t_s: crate::event_line::seconds(end_stamp),
            event: EventBody::RunEnded { outcome },
        });
    }
    (summary, histograms)
}

/// The tick as a log records it; the estimated yaw rate is the last gyro reading less the
/// estimated bias.
fn log_tick(
    now: Stamp,
    navigator: &Navigator,
    truth: waymark_core::geometry::Pose,
    (true_v_mps, true_omega_radps): (f64, f64),
    step: &waymark_core::navigator::ControlStep,
    last_yaw_rate: f64,
) -> LogTick {
    let ekf = navigator.estimate_at(now);
    let p = ekf.covariance();
    LogTick {
        stamp: now,
        estimate: ekf.pose(),
        covariance: core::array::from_fn(|i| core::array::from_fn(|j| p[(i, j)])),
        est_v_mps: navigator.speed_mps(),
        est_omega_radps: last_yaw_rate - ekf.gyro_bias_radps(),
        truth,
        true_v_mps,
        true_omega_radps,
        cmd_v_mps: step.twist.v_mps,
        cmd_omega_radps: step.twist.omega_radps,
    }
}

fn snapshot(navigator: &Navigator, now: Stamp) -> Option<HistogramSnapshot> {
    let vfh = navigator.vfh()?;
    let n = vfh.sectors();
    let c = vfh.config();
    let deg = waymark_core::angle::rad_to_deg;
    Some(HistogramSnapshot {
        t_s: now as f64 * 1e-6,
        sector_deg: 360.0 / n as f64,
        primary: vfh.primary().as_slice().to_vec(),
        binary: vfh.binary().as_slice().to_vec(),
        masked: vfh.masked().as_slice().to_vec(),
        threshold_low: c.threshold_low,
        threshold_high: c.threshold_high,
        chosen_deg: match vfh.last_steering() {
            Some(Steering::Direction { sector }) => Some(deg(vfh.sector_heading(sector))),
            _ => None,
        },
        target_deg: vfh.last_target_rad().map(deg),
        heading_deg: deg(navigator.estimate().pose().heading_rad),
        avoiding: navigator.is_avoiding(),
        x_m: navigator.estimate().pose().x_m,
        y_m: navigator.estimate().pose().y_m,
        speed_mps: navigator.speed_mps(),
        grid: {
            let mut cells = Vec::new();
            vfh.grid().for_each_at_least(1, |(i, j), c| cells.push((i, j, c)));
            cells.sort_unstable();
            cells
        },
    })
}
