//! Avoidance as a whole on hand-built grids: the protective stop's limits worked by hand, a −Inf
//! reading ahead, and a robot boxed in that stops, retries and gives up on time.

extern crate std;
use super::*;
use crate::route::SegmentSpec;
use guard::HELD_BEFORE_TURNING_AWAY_US;
use std::vec::Vec;

fn config() -> AvoidanceConfig {
    AvoidanceConfig { enabled: true, ..AvoidanceConfig::default() }
}

const AT: Point = Point { x_m: 0.05, y_m: 0.05 };

fn situation(now: Stamp, speed_mps: f64) -> Situation<'static> {
    Situation {
        now,
        magnets: &[],
        pose: Pose::new(AT.x_m, AT.y_m, 0.0),
        speed_mps,
        turn_rate_radps: 0.0,
        speed_ratio: 1.0,
    }
}

fn twist(v_mps: f64, omega_radps: f64) -> Twist {
    Twist { v_mps, omega_radps }
}

/// Sensor `i` reading −Inf at 10 Hz from 10 ms to `until` on a robot standing at `pose`, asked
/// each 10 ms to drive `ask` (the situation `lag_us` after the tick): the twists it gets.
fn asked_while_minus_inf(
    a: &mut Avoider,
    c: &AvoidanceConfig,
    pose: Pose,
    (i, until, lag_us): (u8, Stamp, Stamp),
    ask: Twist,
) -> Vec<Twist> {
    let mut out = Vec::new();
    for now in (10_000..=until).step_by(10_000) {
        if now % 100_000 == 10_000 {
            a.on_range(c, pose, now, i, f64::NEG_INFINITY, &mut |_: Stamp, _: Event| {});
        }
        out.push(a.protect(c, &situation(now + lag_us, 0.0), ask));
    }
    out
}

/// Readings that saw free every sample of sensor `i`'s cone near region on a robot at `pose`,
/// but not its whole band within the safety distance (from 0.08 m behind each sample, as
/// `seen_free_but` records them: the band's point 0.061 m out on the axis is 0.011 m beyond what
/// any of them sees). Explained by a cell out of the sweep, such a −Inf leaves the robot the
/// squeeze speed.
fn seen_free(a: &mut Avoider, c: &AvoidanceConfig, pose: Pose, i: usize) {
    seen_free_but(a, c, pose, i, |_| false);
}

/// Readings that saw free all of sensor `i`'s cone near region on a robot at `pose`, its band
/// within the safety distance too (no echo, from 1 m before each sample, looking at it), as a
/// robot that drove up to it from afar has.
fn seen_free_from_afar(a: &mut Avoider, c: &AvoidanceConfig, pose: Pose, i: usize) {
    let sensor = Avoider::sensor_pose(c, pose, i);
    for p in c.cone_samples(sensor) {
        a.free.record(Pose::new(p.x_m - 1.0, p.y_m, 0.0), crate::vfh::grid::Range::NoEcho, 4.0, 0);
    }
}

#[test]
fn the_protective_stop_brakes_for_one_thin_post_by_the_worked_limits() {
    let c = config();
    // A cell is a square: ρ = 0.3 + 0.03 + 0.1/√2 = 0.40071; margin 0.05; a = 0.5; reaction
    // 0.1 s at 0.5 m/s = 0.05 m.
    let rho = 0.33 + 0.1 * core::f64::consts::FRAC_1_SQRT_2;
    let limited = |ahead_cells: i32| {
        let mut a = Avoider::new(&c, AT);
        let robot = a.vfh.grid().cell_of(AT);
        a.vfh.grid_mut().set((robot.0 + ahead_cells, robot.1), c.vfh.blocking_certainty);
        let mut a = a;
        a.protect(&c, &situation(0, 0.5), twist(0.5, 0.2))
    };
    // 0.8 m ahead: contact after 0.399 m, room 0.299, limit √0.299 = 0.547 > 0.5: unchanged.
    assert_eq!(limited(8), twist(0.5, 0.2));
    // 0.6 m ahead: contact after 0.6 − ρ, room that less 0.1, limit √(2·0.5·room); ω follows v
    // down. (The arc the robot is on now, straight, meets the post first.)
    let t = limited(6);
    let v = (0.6 - rho - 0.1f64).sqrt();
    assert!((t.v_mps - v).abs() < 1e-9 && (t.omega_radps - 0.2 * v / 0.5).abs() < 1e-9, "{t:?} {v}");
    // 0.4 m ahead: within ρ already, no room: a stop, and no turn while still moving.
    assert_eq!(limited(4), twist(0.0, 0.0));
}

#[test]
fn a_front_sensor_too_close_to_range_brakes_a_moving_robot_and_lets_a_standing_one_turn() {
    let c = config();
    let mut a = Avoider::new(&c, AT);
    let pose = Pose::new(AT.x_m, AT.y_m, 0.0);
    let mut events = |_: Stamp, _: Event| {};
    // Sensor 5 looks 7.5° right of ahead: −Inf, with nothing remembered to explain it.
    a.on_range(&c, pose, 0, 5, f64::NEG_INFINITY, &mut events);
    assert_eq!(a.protect(&c, &situation(10_000, 0.3), twist(0.3, 0.0)), twist(0.0, 0.0));
    assert_eq!(a.protect(&c, &situation(10_000, 0.0), twist(0.2, 1.0)), twist(0.0, 1.0));
    // Its reading goes stale after `stale_after_us`: the brake is released, down to the squeeze
    // speed while the cone is within reach, for 2 s after the reading; then all of it.
    let later = c.stale_after_us + 1;
    assert!(later < 2_000_000);
    assert_eq!(a.protect(&c, &situation(later, 0.3), twist(0.3, 0.0)), twist(c.squeeze_speed_mps, 0.0));
    assert_eq!(a.protect(&c, &situation(2_000_001, 0.3), twist(0.3, 0.0)), twist(0.3, 0.0));
}

#[test]
fn held_by_a_side_sensor_too_close_to_range_the_robot_turns_away_from_it() {
    let c = config();
    let pose = Pose::new(AT.x_m, AT.y_m, 0.0);
    // Sensor 10 looks 67.5° left and reads −Inf every 100 ms (10 Hz), nothing remembered to
    // explain it. Its cone starts on the footprint's edge ahead of the axle, so any forward arc
    // sweeps it: the robot is held.
    let ahead = twist(0.2, 0.0);
    let held = 10_000 + HELD_BEFORE_TURNING_AWAY_US;
    let run =
        |sensor: u8| asked_while_minus_inf(&mut Avoider::new(&c, AT), &c, pose, (sensor, held, 0), ahead);
    let left = run(10);
    // Held, standing, until `HELD_BEFORE_TURNING_AWAY_US` has passed...
    assert!(left[..left.len() - 1].iter().all(|t| *t == twist(0.0, 0.0)), "{left:?}");
    // ...then a turn on the spot to the right, away from it.
    assert_eq!(left[left.len() - 1], twist(0.0, -recovery::SPIN_RADPS));
    // The same −Inf on the right (sensor 1, 67.5° right) turns it left.
    assert_eq!(*run(1).last().unwrap(), twist(0.0, recovery::SPIN_RADPS));
}

#[test]
fn a_side_minus_inf_is_explained_by_a_certain_cell_within_a_cell_diagonal_of_its_cone() {
    let c = config();
    let pose = Pose::new(AT.x_m, AT.y_m, 0.0);
    let mut events = |_: Stamp, _: Event| {};
    let sensor = Avoider::sensor_pose(&c, pose, 10);
    // A cell centre is explaining when it lies in the cone's near region, the cone widened by
    // atan(slack/d) at its distance d and the region's edge moved out by the slack. Worked
    // independently of the code: the angle of the cell's centre off the sensor's axis, against
    // the half-beam plus that widening, with slack = one cell diagonal (0.141 m) or half of it.
    let half = 0.5 * c.sensors.beam_width_rad;
    let inside = c.sensors.min_range_m * (1.0 + libm::sin(half));
    let off_axis_and_distance = |cell: Point| {
        let (dx, dy) = (cell.x_m - sensor.x_m, cell.y_m - sensor.y_m);
        let d = libm::hypot(dx, dy);
        (libm::fabs(crate::angle::wrap_angle(libm::atan2(dy, dx) - sensor.heading_rad)), d)
    };
    let within = |cell: Point, slack: f64| {
        let (off, d) = off_axis_and_distance(cell);
        let ahead = d * libm::cos(off);
        ahead > -slack && d <= inside + slack && off <= half + libm::atan2(slack, d.max(slack))
    };
    let diagonal = core::f64::consts::SQRT_2 * c.vfh.cell_m;
    // A certain cell beyond the cone's rear edge and out of the forward sweep (more than
    // ρ = 0.33 + 0.1/√2 = 0.401 m left of the robot's line), explaining with a diagonal's slack
    // but not with half of it: an obstacle larger than a cell, whose echoed face lies just
    // outside the cone that now reads −Inf.
    let rho = 0.33 + 0.5 * diagonal;
    let a = Avoider::new(&c, AT);
    let robot = a.vfh.grid().cell_of(AT);
    let cell = (-6..=6)
        .flat_map(|i| (-6..=6).map(move |j| (robot.0 + i, robot.1 + j)))
        .find(|&(i, j)| {
            let centre = Point::new((i as f64 + 0.5) * c.vfh.cell_m, (j as f64 + 0.5) * c.vfh.cell_m);
            let (_, left) = pose.to_body(centre);
            left > rho + 0.01 && within(centre, diagonal) && !within(centre, 0.5 * diagonal)
        })
        .expect("a cell between the two slacks");
    let mut with_cell = |reading: bool| {
        let mut a = Avoider::new(&c, AT);
        seen_free(&mut a, &c, pose, 10);
        a.vfh.grid_mut().set(cell, 15);
        let mut out = Vec::new();
        for now in (10_000..=1_000_000).step_by(10_000) {
            if reading && now % 100_000 == 10_000 {
                a.on_range(&c, pose, now, 10, f64::NEG_INFINITY, &mut events);
            }
            out.push(a.protect(&c, &situation(now, 0.0), twist(0.2, 0.0)));
        }
        out
    };
    // With no reading the command passes (the cell is out of the sweep and beyond the squeeze
    // reach r + d_s = 0.4 m). Explained, the −Inf holds nothing: the robot moves at the
    // squeeze speed, since what it cannot range may lie within the safety distance.
    let (explained, quiet) = (with_cell(true), with_cell(false));
    assert!(quiet.iter().all(|t| *t == twist(0.2, 0.0)), "{quiet:?}");
    assert!(explained.iter().all(|t| *t == twist(c.squeeze_speed_mps, 0.0)), "{explained:?}");
    // The same −Inf with no cell is not: held, then turned away from (the test above).
    let mut a = Avoider::new(&c, AT);
    seen_free(&mut a, &c, pose, 10);
    a.on_range(&c, pose, 10_000, 10, f64::NEG_INFINITY, &mut events);
    assert_eq!(a.protect(&c, &situation(20_000, 0.0), twist(0.2, 0.0)), twist(0.0, 0.0));
}

#[test]
fn an_explained_minus_inf_is_braked_for_where_no_reading_saw_its_cone_free() {
    // Sensor 10 (67.5° left) reads −Inf, explained by a certain cell out of the forward sweep
    // (found as in the tests above, with the cone seen free). Without that evidence the cell
    // may be the far side of a post, or its neighbour, and what is near may lie anywhere in
    // the cone: the robot is held.
    let c = config();
    let pose = Pose::new(AT.x_m, AT.y_m, 0.0);
    let robot = Avoider::new(&c, AT).vfh.grid().cell_of(AT);
    let run = |cell: (i32, i32), evidence: bool| {
        let mut a = Avoider::new(&c, AT);
        if evidence {
            seen_free(&mut a, &c, pose, 10);
        }
        a.vfh.grid_mut().set(cell, 15);
        a.on_range(&c, pose, 10_000, 10, f64::NEG_INFINITY, &mut |_: Stamp, _: Event| {});
        a.protect(&c, &situation(20_000, 0.0), twist(0.2, 0.0))
    };
    let cell = (-6..=6)
        .flat_map(|i| (-6..=6).map(move |j| (robot.0 + i, robot.1 + j)))
        .find(|&cell| run(cell, true) == twist(c.squeeze_speed_mps, 0.0))
        .expect("a cell that explains the reading and is out of the sweep");
    assert_eq!(run(cell, false), twist(0.0, 0.0));
    // Held so for `HELD_BEFORE_TURNING_AWAY_US`, it turns on the spot away from that side (to
    // the right), as from a −Inf that nothing explains: braked for without a way out it would
    // stand until the retry time ran out.
    let mut a = Avoider::new(&c, AT);
    a.vfh.grid_mut().set(cell, 15);
    let until = 10_000 + HELD_BEFORE_TURNING_AWAY_US + 10_000;
    let twists = asked_while_minus_inf(&mut a, &c, pose, (10, until, 5_000), twist(0.2, 0.0));
    assert_eq!(twists.last(), Some(&twist(0.0, -recovery::SPIN_RADPS)));
    // Evidence for all but the samples nearest the rim (0.03 and 0.05 m out, on the axis and
    // the cone's edges) is not enough: the sweep reaches the one 0.03 m out on the axis at once
    // (67.5° left, 0.33 m from the centre: on the swept disc's rim, ρ = 0.33 m, and ahead of the
    // centre).
    // Each reading looks inward at its sample from 0.1 m outside it and echoes 0.16 m off, so
    // it sees free the sample and nothing 0.11 m or more inward.
    let mut a = Avoider::new(&c, AT);
    let sensor = Avoider::sensor_pose(&c, pose, 10);
    let near_rim = sensor.transform_point(c.min_gap_m, 0.0);
    let (ahead, left) = pose.to_body(near_rim);
    let angle = 67.5f64.to_radians();
    assert!((left - 0.33 * libm::sin(angle)).abs() < 1e-9 && left < 0.33 && ahead > 0.0);
    let inward = sensor.heading_rad + core::f64::consts::PI;
    for p in c.cone_samples(sensor).filter(|p| p.distance_to(near_rim) > 0.05) {
        let (s, co) = libm::sincos(sensor.heading_rad);
        let from = Pose::new(p.x_m + 0.1 * co, p.y_m + 0.1 * s, inward);
        a.free.record(from, crate::vfh::grid::Range::Echo(0.16), 4.0, 0);
    }
    a.vfh.grid_mut().set(cell, 15);
    a.on_range(&c, pose, 10_000, 10, f64::NEG_INFINITY, &mut |_: Stamp, _: Event| {});
    assert_eq!(a.unseen_too_close[10].count_ones(), 6, "{:b}", a.unseen_too_close[10]);
    assert_eq!(a.protect(&c, &situation(20_000, 0.0), twist(0.2, 0.0)), twist(0.0, 0.0));
}

/// Readings that saw free the samples of sensor `i`'s cone near region on a robot at `pose` but
/// those `skip` names: each from 0.08 m behind its sample, looking out along the sensor's
/// heading, echoing 0.135 m off, so that it sees free up to 0.085 m ahead: its sample, and not
/// the sample 0.02 m further out on the same ray (0.1 m ahead) nor any behind it.
fn seen_free_but(a: &mut Avoider, c: &AvoidanceConfig, pose: Pose, i: usize, skip: impl Fn(usize) -> bool) {
    let sensor = Avoider::sensor_pose(c, pose, i);
    let (s, co) = libm::sincos(sensor.heading_rad);
    for (_, p) in c.cone_samples(sensor).enumerate().filter(|(k, _)| !skip(*k)) {
        let from = Pose::new(p.x_m - 0.08 * co, p.y_m - 0.08 * s, sensor.heading_rad);
        a.free.record(from, crate::vfh::grid::Range::Echo(0.135), 4.0, 0);
    }
}

#[test]
fn an_explained_minus_inf_is_braked_for_where_its_cone_was_not_seen_free_at_the_margins_edge() {
    // Sensor 9 (52.5° left) reads −Inf, explained by a certain cell out of the forward sweep
    // (found with every sample of the cone seen free: the squeeze speed). Seen free but for the
    // three samples at the protective margin (0.05 m out, the second of each ray's four), the
    // robot is held: the one on the axis lies 0.27 + 0.05 = 0.35 m from the centre at 52.5°,
    // ahead 0.2131 m and left 0.2777 m, and the swept disc (ρ = 0.33 m) going straight reaches
    // it after 0.2131 − √(0.33² − 0.2777²) = 0.0348 m, short of the 0.05 m margin. The
    // samples 0.03 m out, seen free, would not hold it: a post 0.04 m out between them and the
    // margin's edge is what the robot would otherwise creep up to (BARN world 4,
    // `docs/avoidance.md`).
    let c = config();
    let pose = Pose::new(AT.x_m, AT.y_m, 0.0);
    let robot = Avoider::new(&c, AT).vfh.grid().cell_of(AT);
    let run = |cell: (i32, i32), skip: &dyn Fn(usize) -> bool| {
        let mut a = Avoider::new(&c, AT);
        seen_free_but(&mut a, &c, pose, 9, skip);
        a.vfh.grid_mut().set(cell, 15);
        a.on_range(&c, pose, 10_000, 9, f64::NEG_INFINITY, &mut |_: Stamp, _: Event| {});
        (a.protect(&c, &situation(20_000, 0.0), twist(0.2, 0.0)), a.unseen_too_close[9])
    };
    let cell = (-6..=6)
        .flat_map(|i| (-6..=6).map(move |j| (robot.0 + i, robot.1 + j)))
        .find(|&cell| run(cell, &|_| false) == (twist(c.squeeze_speed_mps, 0.0), 0))
        .expect("a cell that explains the reading and is out of the sweep");
    let at_margin = |k: usize| k % 4 == 1;
    assert_eq!(run(cell, &at_margin), (twist(0.0, 0.0), 0b0010_0010_0010));
    // The margin's edge sampled by hand: 0.05 m out on the axis.
    let sensor = Avoider::sensor_pose(&c, pose, 9);
    let on_axis = c.cone_samples(sensor).nth(5).expect("twelve samples");
    let (ahead, left) = pose.to_body(on_axis);
    let angle = 52.5f64.to_radians();
    assert!((ahead - 0.35 * libm::cos(angle)).abs() < 1e-9 && (left - 0.35 * libm::sin(angle)).abs() < 1e-9);
}

#[test]
fn a_minus_inf_whose_band_within_the_safety_distance_was_seen_free_does_not_squeeze() {
    // Sensor 10 (67.5° left) reads −Inf, explained by a certain cell out of the forward sweep
    // and beyond the squeeze reach r + d_s = 0.4 m (found with the cone's samples seen free but
    // not its band: the squeeze speed). The band is 25 points of the cone nearer than
    // (d_s + 0.05)/cos 12.5° = 0.1536 m. Seen free from afar, as by a robot that drove up to
    // it, it puts the obstacle at least 0.1536·cos 12.5° = 0.15 m from the rim: the command
    // passes, and passes still once the reading has gone stale (the kept cone's points beyond
    // the band lie 0.3 + 0.1536 = 0.45 m from the centre, outside the reach; without the band,
    // those 0.03 m out lie 0.33 m from it, inside).
    let c = config();
    let depth = (c.vfh.safety_distance_m + 0.05) / libm::cos(0.5 * c.sensors.beam_width_rad);
    assert!((guard::band_depth_m(&c) - depth).abs() < 1e-12 && (depth - 0.15364).abs() < 1e-5);
    let pose = Pose::new(AT.x_m, AT.y_m, 0.0);
    let robot = Avoider::new(&c, AT).vfh.grid().cell_of(AT);
    let run = |cell: (i32, i32), afar: bool| {
        let mut a = Avoider::new(&c, AT);
        if afar {
            seen_free_from_afar(&mut a, &c, pose, 10);
        } else {
            seen_free(&mut a, &c, pose, 10);
        }
        a.vfh.grid_mut().set(cell, 15);
        a.on_range(&c, pose, 10_000, 10, f64::NEG_INFINITY, &mut |_: Stamp, _: Event| {});
        let fresh = a.protect(&c, &situation(20_000, 0.0), twist(0.2, 0.0));
        let stale = a.protect(&c, &situation(10_000 + c.stale_after_us + 10_000, 0.0), twist(0.2, 0.0));
        (fresh, stale)
    };
    let reach = c.vfh.enlargement_radius_m();
    // Out of the straight sweep: more than ρ = 0.33 + 0.1/√2 = 0.401 m left of the robot's line.
    let rho = 0.33 + 0.1 * core::f64::consts::FRAC_1_SQRT_2;
    let centre =
        |(i, j): (i32, i32)| Point::new((i as f64 + 0.5) * c.vfh.cell_m, (j as f64 + 0.5) * c.vfh.cell_m);
    let squeezed = twist(c.squeeze_speed_mps, 0.0);
    let cell = (-6..=6)
        .flat_map(|i| (-6..=6).map(move |j| (robot.0 + i, robot.1 + j)))
        .find(|&cell| {
            let (_, left) = pose.to_body(centre(cell));
            left > rho + 0.01
                && centre(cell).distance_to(AT) > reach + 0.01
                && run(cell, false) == (squeezed, squeezed)
        })
        .expect("a cell that explains the reading, out of the sweep and the squeeze reach");
    assert_eq!(run(cell, true), (twist(0.2, 0.0), twist(0.2, 0.0)));
}

#[test]
fn boxed_in_the_robot_stops_retries_and_gives_up_when_the_retry_time_is_over() {
    let c = config();
    let route = Route::new(Pose::new(AT.x_m, AT.y_m, 0.0), &[SegmentSpec::Line { length_m: 6.0 }]).unwrap();
    let mut a = Avoider::new(&c, AT);
    let robot = a.vfh.grid().cell_of(AT);
    // A closed ring of certain cells 0.8 m out: no direction, no plan.
    for step in 0..720 {
        let (s, co) = libm::sincos((step as f64 * 0.5).to_radians());
        let cell = (robot.0 + libm::round(8.0 * co) as i32, robot.1 + libm::round(8.0 * s) as i32);
        a.vfh.grid_mut().set(cell, 15);
    }
    let mut supervisor = Supervisor::new(false);
    let mut log: Vec<(Stamp, Event)> = Vec::new();
    let mut events = |t: Stamp, e: Event| log.push((t, e));
    let mut now = 0;
    while now <= 40_000_000 && !matches!(supervisor.mode(), Mode::GaveUp(_)) {
        a.decide(&c, &route, &situation(now, 0.0), &mut supervisor, &mut events);
        now += 10_000;
    }
    let entered = log.iter().find(|(_, e)| *e == Event::AvoidanceEntered).map(|(t, _)| *t).unwrap();
    let gave_up = log.iter().find(|(_, e)| matches!(e, Event::GaveUp { .. })).map(|(t, _)| *t).unwrap();
    assert_eq!(gave_up - entered, c.blocked_retry_us, "gives up when the retry time is over, not before");
    assert!(log.iter().any(|(_, e)| *e == Event::Stopped { reason: StopReason::Blocked }));
    assert!(log.iter().any(|(_, e)| *e == Event::LookingRound), "it retried");
    assert!(!log.iter().any(|(_, e)| matches!(e, Event::Replanned { .. })), "no plan leads out");
    assert_eq!(supervisor.mode(), Mode::GaveUp(StopReason::Blocked));
    // Given up, it stays so and commands nothing.
    assert!(!Avoider::acts_in(supervisor.mode()));
}

#[test]
fn held_in_place_the_robot_enters_avoidance_and_does_not_leave_it_by_creeping() {
    let c = config();
    let route = Route::new(Pose::new(AT.x_m, AT.y_m, 0.0), &[SegmentSpec::Line { length_m: 6.0 }]).unwrap();
    let mut a = Avoider::new(&c, AT);
    let mut supervisor = Supervisor::new(false);
    let mut log: Vec<(Stamp, Event)> = Vec::new();
    let mut events = |t: Stamp, e: Event| log.push((t, e));
    // Nothing in the grid blocks the corridor, but the protective stop has held the robot 1 s.
    a.held_since = Some(0);
    let at = |now: Stamp, x_m: f64| Situation { pose: Pose::new(x_m, AT.y_m, 0.0), ..situation(now, 0.0) };
    a.decide(&c, &route, &at(HELD_BEFORE_AVOIDING_US, AT.x_m), &mut supervisor, &mut events);
    assert!(matches!(supervisor.mode(), Mode::Avoiding(_)), "{:?}", supervisor.mode());
    // Creeping a millimetre a check is no passing of what held it: still avoiding.
    for k in 1..=20u64 {
        let now = HELD_BEFORE_AVOIDING_US + k * CHECK_PERIOD_US;
        a.decide(&c, &route, &at(now, AT.x_m + 0.001 * k as f64), &mut supervisor, &mut events);
        assert!(matches!(supervisor.mode(), Mode::Avoiding(_)), "left at check {k}");
    }
    // An enlarged radius (0.4 m) on, with the corridor clear, it rejoins.
    let later = HELD_BEFORE_AVOIDING_US + 30 * CHECK_PERIOD_US;
    a.decide(
        &c,
        &route,
        &at(later, AT.x_m + c.vfh.enlargement_radius_m() + 0.01),
        &mut supervisor,
        &mut events,
    );
    assert_eq!(supervisor.mode(), Mode::Tracking);
    assert_eq!(log.iter().filter(|(_, e)| *e == Event::AvoidanceEntered).count(), 1);
}

#[test]
fn a_fresh_reading_too_close_to_range_keeps_the_robot_avoiding_until_it_goes_stale() {
    let c = config();
    let route = Route::new(Pose::new(AT.x_m, AT.y_m, 0.0), &[SegmentSpec::Line { length_m: 6.0 }]).unwrap();
    let mut events = |_: Stamp, _: Event| {};
    // As in the test above: held 1 s, avoiding, then an enlarged radius on with the corridor
    // clear, where it would rejoin. Sensor 10 (67.5° left) read −Inf just before: something
    // within its minimum range beside the robot, which the grid does not hold.
    let passed_x_m = AT.x_m + c.vfh.enlargement_radius_m() + 0.01;
    let pose = Pose::new(passed_x_m, AT.y_m, 0.0);
    let at = |now: Stamp| Situation { pose, ..situation(now, 0.0) };
    let check = HELD_BEFORE_AVOIDING_US + 30 * CHECK_PERIOD_US;
    let mut mode_after = |reading_at: Option<Stamp>, now: Stamp| {
        let mut a = Avoider::new(&c, AT);
        let mut supervisor = Supervisor::new(false);
        a.held_since = Some(0);
        a.decide(&c, &route, &situation(HELD_BEFORE_AVOIDING_US, 0.0), &mut supervisor, &mut events);
        if let Some(t) = reading_at {
            a.on_range(&c, pose, t, 10, f64::NEG_INFINITY, &mut events);
        }
        a.decide(&c, &route, &at(now), &mut supervisor, &mut events);
        supervisor.mode()
    };
    assert_eq!(mode_after(None, check), Mode::Tracking, "with no reading it rejoins");
    assert!(matches!(mode_after(Some(check - 10_000), check), Mode::Avoiding(_)), "held in avoidance");
    // The same reading older than `stale_after_us` no longer holds it.
    let stale = check - c.stale_after_us - 10_000;
    assert_eq!(mode_after(Some(stale), check), Mode::Tracking);
}

#[test]
fn a_minus_inf_once_braked_for_stays_braked_for_while_it_lasts_however_it_comes_to_be_explained() {
    let c = config();
    let pose = Pose::new(AT.x_m, AT.y_m, 0.0);
    let mut events = |_: Stamp, _: Event| {};
    let ahead = twist(0.2, 0.0);
    // Sensor 8 looks 37.5° left: beside the heading (more than `AHEAD_RAD`), within
    // `STICKY_RAD`. A certain cell that explains its −Inf and lies outside the forward sweep:
    // with it, a fresh −Inf lets the robot on at the squeeze speed.
    let robot = Avoider::new(&c, AT).vfh.grid().cell_of(AT);
    let with_cell = |cell: (i32, i32), a: &mut Avoider, now: Stamp| {
        seen_free(a, &c, pose, 8);
        a.vfh.grid_mut().set(cell, 15);
        a.on_range(&c, pose, now, 8, f64::NEG_INFINITY, &mut |_: Stamp, _: Event| {});
        a.protect(&c, &situation(now + 10_000, 0.0), ahead)
    };
    let cell = (-6..=6)
        .flat_map(|i| (-6..=6).map(move |j| (robot.0 + i, robot.1 + j)))
        .find(|&cell| with_cell(cell, &mut Avoider::new(&c, AT), 10_000) == twist(c.squeeze_speed_mps, 0.0))
        .expect("a cell that explains the reading and is out of the sweep");
    let mut a = Avoider::new(&c, AT);
    seen_free(&mut a, &c, pose, 8);
    // No cell yet: nothing explains it, the robot is held.
    a.on_range(&c, pose, 10_000, 8, f64::NEG_INFINITY, &mut events);
    assert_eq!(a.protect(&c, &situation(20_000, 0.0), ahead), twist(0.0, 0.0));
    // The cell comes (the grid changes as the robot turns a little): the −Inf that was braked
    // for stays braked for, reading after reading, until `STICKY_US` has passed (held, the
    // robot turns away on the spot after `HELD_BEFORE_TURNING_AWAY_US`, to its right)...
    a.vfh.grid_mut().set(cell, 15);
    let held_until = 20_000 + guard::STICKY_US;
    for now in (110_000..held_until - 10_000).step_by(100_000) {
        a.on_range(&c, pose, now, 8, f64::NEG_INFINITY, &mut events);
        let t = a.protect(&c, &situation(now + 10_000, 0.0), ahead);
        assert!(t.v_mps == 0.0 && t.omega_radps <= 0.0, "at {now}: {t:?}");
    }
    // ...then the explanation counts again.
    a.on_range(&c, pose, held_until + 10_000, 8, f64::NEG_INFINITY, &mut events);
    assert_eq!(a.protect(&c, &situation(held_until + 20_000, 0.0), ahead), twist(c.squeeze_speed_mps, 0.0));
    // A finite reading ends the −Inf at once: braked for again, the next −Inf starts afresh.
    let mut b = Avoider::new(&c, AT);
    seen_free(&mut b, &c, pose, 8);
    b.on_range(&c, pose, 10_000, 8, f64::NEG_INFINITY, &mut events);
    assert_eq!(b.protect(&c, &situation(20_000, 0.0), ahead), twist(0.0, 0.0));
    b.vfh.grid_mut().set(cell, 15);
    b.on_range(&c, pose, 110_000, 8, 2.5, &mut events);
    b.protect(&c, &situation(120_000, 0.0), ahead);
    b.on_range(&c, pose, 210_000, 8, f64::NEG_INFINITY, &mut events);
    assert_eq!(b.protect(&c, &situation(220_000, 0.0), ahead), twist(c.squeeze_speed_mps, 0.0));
}

#[test]
fn the_squeeze_rule_outlasts_a_minus_inf_while_its_cone_is_within_reach() {
    // Sensor 11 (82.5° left) read −Inf, then 2 m: the −Inf has ended, nothing is in the grid.
    // What it was near may be beside the robot still, behind the sensors: within r + d_s = 0.4 m
    // of a sample of that cone the robot keeps to the squeeze speed, for `TOO_CLOSE_SQUEEZE_US`.
    let c = config();
    let pose = Pose::new(AT.x_m, AT.y_m, 0.0);
    let mut a = Avoider::new(&c, AT);
    let mut events = |_: Stamp, _: Event| {};
    a.on_range(&c, pose, 10_000, 11, f64::NEG_INFINITY, &mut events);
    a.on_range(&c, pose, 110_000, 11, 2.0, &mut events);
    let ask = twist(0.2, 0.0);
    let at = |now: Stamp, x_m: f64| Situation { pose: Pose::new(x_m, AT.y_m, 0.0), ..situation(now, 0.0) };
    assert_eq!(a.protect(&c, &at(120_000, AT.x_m), ask), twist(c.squeeze_speed_mps, 0.0));
    // 0.2 m on, the cone's sample 0.03 m out on its rear edge (95° left) is √(0.2² + 0.33²)
    // < 0.4 m away; 0.3 m on, every sample is further than 0.4 m: free.
    let rear =
        Avoider::sensor_pose(&c, pose, 11).transform_point(0.03 * libm::cos(0.218), 0.03 * libm::sin(0.218));
    assert!(rear.distance_to(Point::new(AT.x_m + 0.2, AT.y_m)) < 0.4);
    assert_eq!(a.protect(&c, &at(120_000, AT.x_m + 0.2), ask), twist(c.squeeze_speed_mps, 0.0));
    assert_eq!(a.protect(&c, &at(120_000, AT.x_m + 0.3), ask), ask);
    // Over 2 s after the −Inf, it no longer holds the speed down.
    assert_eq!(a.protect(&c, &at(10_000 + 2_000_001, AT.x_m), ask), ask);
}

mod turns;
mod way_back;
