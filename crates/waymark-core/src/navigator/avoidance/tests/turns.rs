//! Turning beside a −Inf: a turn toward one straightened (eased on the offset path), the turn
//! away once held and the straight run after it, and the hold's handling of commands that
//! alternate; held long on the offset path, VFH+ steers.

use super::*;

#[test]
fn asked_alternately_into_a_side_minus_inf_and_away_while_standing_the_robot_still_turns_away() {
    let c = config();
    let pose = Pose::new(AT.x_m, AT.y_m, 0.0);
    // Sensor 10 (67.5° left) reads −Inf as above. Each other tick the command is one the field
    // holds (straight on) and one it lets by (backing off slowly); the
    // robot, whose wheels cannot follow such a command, stands (measured speed 0). The hold
    // lasts through the ticks let by: after `HELD_BEFORE_TURNING_AWAY_US` the robot turns away.
    let mut a = Avoider::new(&c, AT);
    let (ahead, away) = (twist(0.2, 0.0), twist(-0.05, 0.0));
    let mut turned_away_at = None;
    for now in (10_000..=10_000 + 2 * HELD_BEFORE_TURNING_AWAY_US).step_by(10_000) {
        if now % 100_000 == 10_000 {
            a.on_range(&c, pose, now, 10, f64::NEG_INFINITY, &mut |_: Stamp, _: Event| {});
        }
        let ask = if (now / 10_000) % 2 == 0 { ahead } else { away };
        let got = a.protect(&c, &situation(now, 0.0), ask);
        if ask == away && turned_away_at.is_none() {
            assert_eq!(got, away, "let by at {now}");
        }
        if got == twist(0.0, -recovery::SPIN_RADPS) {
            turned_away_at = turned_away_at.or(Some(now));
        }
    }
    let at = turned_away_at.expect("turned away");
    let soon_after = 10_000 + HELD_BEFORE_TURNING_AWAY_US..=40_000 + HELD_BEFORE_TURNING_AWAY_US;
    assert!(soon_after.contains(&at), "{at}");
}

#[test]
fn driving_on_the_robot_does_not_turn_into_a_cone_beside_it_that_reads_minus_inf() {
    let c = config();
    let pose = Pose::new(AT.x_m, AT.y_m, 0.0);
    // As above: sensor 8 (37.5° left) reads −Inf, explained by a certain cell out of the
    // forward sweep, so that going straight passes at the squeeze speed.
    let robot = Avoider::new(&c, AT).vfh.grid().cell_of(AT);
    let explained = |cell: (i32, i32)| {
        let mut a = Avoider::new(&c, AT);
        seen_free(&mut a, &c, pose, 8);
        a.vfh.grid_mut().set(cell, 15);
        a.on_range(&c, pose, 10_000, 8, f64::NEG_INFINITY, &mut |_: Stamp, _: Event| {});
        a
    };
    let cell = (-6..=6)
        .flat_map(|i| (-6..=6).map(move |j| (robot.0 + i, robot.1 + j)))
        .find(|&cell| {
            explained(cell).protect(&c, &situation(20_000, 0.0), twist(0.2, 0.0))
                == twist(c.squeeze_speed_mps, 0.0)
        })
        .expect("a cell that explains the reading and is out of the sweep");
    let v = c.squeeze_speed_mps;
    // Turning left, toward the cone, at 1 rad/s on a 0.1 m/s arc (radius 0.1 m): the footprint
    // would sweep the cone's near region within 0.2 m, sooner than straight: straightened (a
    // VFH+ direction)...
    let mut a = explained(cell);
    assert_eq!(a.protect(&c, &situation(20_000, 0.0), twist(v, 1.0)), twist(v, 0.0));
    // ...and, following the offset path, eased to a share of the turn (half, a quarter, …,
    // straight at worst), the sharpest that does not. So the eased turn asked for is given as
    // asked, and twice it is eased again to it.
    a.following_offset = true;
    let eased = a.protect(&c, &situation(20_000, 0.0), twist(v, 1.0));
    assert_eq!(eased.v_mps, v);
    assert!(eased.omega_radps < 1.0 && eased.omega_radps > 0.0, "eased, not straightened: {eased:?}");
    let share_of_a_halving = (1..5).any(|k| eased.omega_radps == 1.0 / f64::from(1 << k));
    assert!(share_of_a_halving, "{eased:?}");
    assert_eq!(a.protect(&c, &situation(20_000, 0.0), eased), eased);
    let twice = twist(v, 2.0 * eased.omega_radps);
    assert_eq!(a.protect(&c, &situation(20_000, 0.0), twice), eased);
    // Turning right, away from it: as commanded.
    assert_eq!(a.protect(&c, &situation(20_000, 0.0), twist(v, -1.0)), twist(v, -1.0));
    // Standing (no forward command), it may turn toward it on the spot.
    assert_eq!(a.protect(&c, &situation(20_000, 0.0), twist(0.0, 1.0)), twist(0.0, 1.0));
    // A wide turn (radius 10 m) reaches the near region no sooner than straight: as commanded.
    assert_eq!(a.protect(&c, &situation(20_000, 0.0), twist(v, v / 10.0)), twist(v, v / 10.0));
}

#[test]
fn turned_away_from_a_side_minus_inf_the_robot_goes_straight_on_before_it_steers_again() {
    let c = config();
    let pose = Pose::new(AT.x_m, AT.y_m, 0.0);
    let mut a = Avoider::new(&c, AT);
    // The avoiding command: forward, turning left, back toward what held it (VFH+ does not see
    // a −Inf). Sensor 10 (67.5° left) reads −Inf, nothing explains it: held, then turned away.
    let ask = twist(0.2, 0.5);
    let until = 10_000 + HELD_BEFORE_TURNING_AWAY_US + 10_000;
    let twists = asked_while_minus_inf(&mut a, &c, pose, (10, until, 5_000), ask);
    assert_eq!(twists.last(), Some(&twist(0.0, -recovery::SPIN_RADPS)));
    // Turned 0.6 rad right, the cone's near region (read from the old pose) lies behind the
    // straight sweep: the robot goes straight at the squeeze speed, not where it is asked.
    let at =
        |x_m: f64, y_m: f64| Situation { pose: Pose::new(x_m, y_m, -0.6), ..situation(until + 20_000, 0.0) };
    assert_eq!(a.protect(&c, &at(AT.x_m, AT.y_m), ask), twist(c.squeeze_speed_mps, 0.0));
    let (s, co) = libm::sincos(-0.6);
    assert_eq!(a.protect(&c, &at(AT.x_m + 0.1 * co, AT.y_m + 0.1 * s), ask), twist(c.squeeze_speed_mps, 0.0));
    // 0.15 m on, the escape is over and the command steers again.
    a.protect(&c, &at(AT.x_m + 0.16 * co, AT.y_m + 0.16 * s), ask);
    assert!(a.escaping.is_none());
    // Asked to stand, it ends at once too.
    a.escaping = Some(guard::Escape::new(1.0, until));
    assert_eq!(a.protect(&c, &at(AT.x_m, AT.y_m), twist(0.0, 0.3)).v_mps, 0.0);
    assert!(a.escaping.is_none());
}

#[test]
fn held_long_on_the_offset_path_the_robot_steers_by_vfh_until_it_has_moved_off() {
    let c = config();
    let route = Route::new(Pose::new(AT.x_m, AT.y_m, 0.0), &[SegmentSpec::Line { length_m: 6.0 }]).unwrap();
    let mut a = Avoider::new(&c, AT);
    // An empty grid: the offset path is the route itself, and its way is clear.
    let certain = CertainCells { grid: a.vfh.grid(), certainty: c.vfh.blocking_certainty };
    a.offset = OffsetPath::build(&certain, &route, 1.0, (0.0, 2.0), 0.43, 1.0);
    let heading = a.offset_steering(&c, &route, AT, 0).expect("the path's heading");
    assert!(heading.abs() < 1e-9, "along the route: {heading}");
    // Held since 0, not yet for `HELD_BEFORE_TURNING_AWAY_US`: still the path's.
    a.held_since = Some(0);
    assert!(a.offset_steering(&c, &route, AT, HELD_BEFORE_TURNING_AWAY_US - 1).is_some());
    // Held that long: VFH+'s (none), and so while within 0.1 m of there, held or not.
    assert!(a.offset_steering(&c, &route, AT, HELD_BEFORE_TURNING_AWAY_US).is_none());
    a.held_since = None;
    let near = Point::new(AT.x_m + 0.09, AT.y_m);
    assert!(a.offset_steering(&c, &route, near, HELD_BEFORE_TURNING_AWAY_US + 1).is_none());
    // 0.1 m on: the path's again.
    let off = Point::new(AT.x_m + 0.1, AT.y_m);
    assert!(a.offset_steering(&c, &route, off, HELD_BEFORE_TURNING_AWAY_US + 2).is_some());
}
