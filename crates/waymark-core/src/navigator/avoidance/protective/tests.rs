use super::*;

const FIELD: ProtectiveField = ProtectiveField { swept_radius_m: 0.3, margin_m: 0.05, decel_mps2: 0.5 };

fn ahead(v: f64, omega: f64) -> Twist {
    Twist { v_mps: v, omega_radps: omega }
}

#[test]
fn straight_sweeps_hit_what_lies_within_the_swept_radius() {
    let pose = Pose::new(1.0, 2.0, core::f64::consts::FRAC_PI_2); // facing +y
                                                                  // 1 m ahead, on the axis: contact after 1 − 0.3 = 0.7 m.
    let p = pose.transform_point(1.0, 0.0);
    assert!((FIELD.contact_distance(pose, ahead(0.5, 0.0), p).unwrap() - 0.7).abs() < 1e-12);
    // 1 m ahead, 0.18 m aside: 1 − √(0.09 − 0.0324) = 1 − 0.24 = 0.76 m.
    let p = pose.transform_point(1.0, -0.18);
    assert!((FIELD.contact_distance(pose, ahead(0.5, 0.0), p).unwrap() - 0.76).abs() < 1e-12);
    // 0.31 m aside: never.
    assert_eq!(FIELD.contact_distance(pose, ahead(0.5, 0.0), pose.transform_point(1.0, 0.31)), None);
    // Behind while driving forward: never; backing up: 0.7 m.
    let behind = pose.transform_point(-1.0, 0.0);
    assert_eq!(FIELD.contact_distance(pose, ahead(0.5, 0.0), behind), None);
    assert!((FIELD.contact_distance(pose, ahead(-0.05, 0.0), behind).unwrap() - 0.7).abs() < 1e-12);
    // Inside the disc, ahead of the centre: 0; beside and a little behind: moving away, none.
    assert_eq!(FIELD.contact_distance(pose, ahead(0.5, 0.0), pose.transform_point(0.1, 0.2)), Some(0.0));
    assert_eq!(FIELD.contact_distance(pose, ahead(0.5, 0.0), pose.transform_point(-0.1, 0.2)), None);
    // Turning on the spot sweeps nothing.
    assert_eq!(FIELD.contact_distance(pose, ahead(0.0, 1.0), pose.transform_point(0.1, 0.2)), None);
}

#[test]
fn arcs_hit_what_lies_within_the_swept_radius_of_the_circle() {
    let pose = Pose::new(0.0, 0.0, 0.0);
    // Left turn on R = 1 (v 0.5, ω 0.5): the centre runs on the circle about (0, 1). A point on
    // that circle a quarter turn on, (1, 1): contact when the arc angle reaches
    // π/2 − 2·asin(ρ/(2R)) (the chord to p is ρ), at s = R·that.
    let p = Point::new(1.0, 1.0);
    let expected = core::f64::consts::FRAC_PI_2 - 2.0 * libm::asin(0.3 / 2.0);
    let s = FIELD.contact_distance(pose, ahead(0.5, 0.5), p).unwrap();
    assert!((s - expected).abs() < 1e-12, "{s} vs {expected}");
    // The same turning right is the mirror image: (1, −1).
    let s = FIELD.contact_distance(pose, ahead(0.5, -0.5), Point::new(1.0, -1.0)).unwrap();
    assert!((s - expected).abs() < 1e-12);
    // Straight ahead 1 m is missed by a left turn of R = 1 (it passes 0.41 m from it: √2 − 1).
    assert_eq!(FIELD.contact_distance(pose, ahead(0.5, 0.5), Point::new(1.0, 0.0)), None);
    // …but hit by a gentle one of R = 10: between the straight sweep's 0.7 m and 1 m.
    let s = FIELD.contact_distance(pose, ahead(0.5, 0.05), Point::new(1.0, 0.0)).unwrap();
    assert!(s > 0.7 && s < 0.8, "{s}");
    // R = 0.1 < ρ: a point near the turning centre is within ρ of the whole circle; ahead of
    // the robot it stops it, beside and behind it does not.
    assert_eq!(FIELD.contact_distance(pose, ahead(0.1, 1.0), Point::new(0.05, 0.1)), Some(0.0));
    assert_eq!(FIELD.contact_distance(pose, ahead(0.1, 1.0), Point::new(-0.05, 0.1)), None);
}

#[test]
fn the_speed_limit_brakes_to_zero_at_the_margin_with_no_floor() {
    // Standing: v = √(2·0.5·(0.45 − 0.05)) = √0.4.
    assert!((FIELD.speed_limit(0.45, 0.0) - 0.4f64.sqrt()).abs() < 1e-12);
    assert_eq!(FIELD.speed_limit(0.05, 0.0), 0.0);
    assert_eq!(FIELD.speed_limit(0.01, 0.0), 0.0);
    // At 0.5 m/s the reaction eats 0.05 m: √(2·0.5·(0.45 − 0.05 − 0.05)) = √0.35.
    assert!((FIELD.speed_limit(0.45, 0.5) - 0.35f64.sqrt()).abs() < 1e-12);
    // A robot at that limit stops within the room it has: v·T + v²/2a = free − margin.
    let v = FIELD.speed_limit(0.8, 0.0);
    assert!((v * v / (2.0 * FIELD.decel_mps2) - 0.75).abs() < 1e-12);
    // Limiting keeps the arc while moving, and the turn only when standing.
    let t = limit_speed(ahead(0.4, 0.8), 0.1, 0.4);
    assert!((t.v_mps - 0.1).abs() < 1e-12 && (t.omega_radps - 0.2).abs() < 1e-12);
    assert_eq!(limit_speed(ahead(0.4, 0.8), 0.0, 0.4), ahead(0.0, 0.0));
    assert_eq!(limit_speed(ahead(0.4, 0.8), 0.0, 0.01), ahead(0.0, 0.8));
    assert_eq!(limit_speed(ahead(-0.05, 0.0), 0.1, 0.0), ahead(-0.05, 0.0));
    // Told to turn on the spot while still moving at 0.1 m/s with no room: brake straight.
    assert_eq!(limit_speed(ahead(0.0, 2.0), 0.0, 0.1), ahead(0.0, 0.0));
    // …with room for 0.05 m/s: ω follows the speed down, 2·0.05/0.1.
    let t = limit_speed(ahead(0.2, 2.0), 0.05, 0.1);
    assert!((t.v_mps - 0.05).abs() < 1e-12 && (t.omega_radps - 1.0).abs() < 1e-12);
    // Within the limit and not braking, the command stands.
    assert_eq!(limit_speed(ahead(0.2, 2.0), 0.3, 0.1), ahead(0.2, 2.0));
}

proptest::proptest! {
    /// The closed form against a disc stepped along the arc 1 mm at a time, for points that
    /// start outside the disc: the first arc length at which the point lies within ρ, or none in
    /// a full turn (the early rejection of far points included).
    #[test]
    fn an_arcs_contact_is_where_a_stepped_disc_first_reaches_the_point(
        radius in 0.05f64..3.0, left in proptest::bool::ANY,
        px in -3.0f64..3.0, py in -3.0f64..3.0,
    ) {
        let rho = FIELD.swept_radius_m;
        proptest::prop_assume!(libm::hypot(px, py) > rho + 0.002);
        let side = if left { 1.0 } else { -1.0 };
        let twist = ahead(0.5, side * 0.5 / radius);
        let got = FIELD.contact_distance(Pose::new(0.0, 0.0, 0.0), twist, Point::new(px, py));
        let full_turn = 2.0 * core::f64::consts::PI * radius;
        let steps = (full_turn / 0.001) as usize;
        let stepped = (0..=steps).map(|k| k as f64 * 0.001).find(|&s| {
            let a = s / radius;
            let (cx, cy) = (radius * libm::sin(a), side * radius * (1.0 - libm::cos(a)));
            libm::hypot(px - cx, py - cy) <= rho
        });
        match (got, stepped) {
            (Some(s), Some(t)) => proptest::prop_assert!((s - t).abs() <= 0.0015, "{s} vs {t}"),
            (None, None) => {}
            // Grazing within the step's reach of ρ either way.
            (a, b) => {
                let (cx, cy) = (0.0, side * radius);
                let graze = (libm::hypot(px - cx, py - cy) - radius).abs() - rho;
                proptest::prop_assert!(graze.abs() < 1e-3, "{a:?} vs {b:?}, graze {graze}");
            }
        }
    }
}
