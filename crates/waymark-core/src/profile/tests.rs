use super::*;
use crate::geometry::Pose;
use crate::route::SegmentSpec;
use core::f64::consts::PI;

const LAB_LENGTH: f64 = 3.5 + PI;

/// The paper's drive: 1 m/s wheels, 0.47 m base, 120 °/s.
fn spec(cruise_mps: f64, accel_mps2: f64, decel_distance_m: f64) -> ProfileSpec {
    ProfileSpec {
        cruise_mps,
        accel_mps2,
        decel_distance_m,
        max_wheel_speed_mps: 1.0,
        wheel_base_m: 0.47,
        max_turn_rate_radps: 120f64.to_radians(),
        max_lateral_accel_mps2: 10.0,
    }
}

fn line(length_m: f64) -> Route {
    Route::new(Pose::new(0.0, 0.0, 0.0), &[SegmentSpec::Line { length_m }]).unwrap()
}

fn lab() -> Route {
    let specs = [
        SegmentSpec::Line { length_m: 2.0 },
        SegmentSpec::Arc { radius_m: 1.0, turn_rad: PI / 2.0 },
        SegmentSpec::Line { length_m: 1.0 },
        SegmentSpec::Arc { radius_m: 1.0, turn_rad: -PI / 2.0 },
        SegmentSpec::Line { length_m: 0.5 },
    ];
    Route::new(Pose::new(0.0, 0.0, 0.0), &specs).unwrap()
}

fn l_route() -> Route {
    let specs = [
        SegmentSpec::Line { length_m: 3.0 },
        SegmentSpec::Arc { radius_m: 1.0, turn_rad: PI / 2.0 },
        SegmentSpec::Line { length_m: 3.0 },
    ];
    Route::new(Pose::new(0.0, 0.0, 0.0), &specs).unwrap()
}

/// Integrates v(t) on a fine grid: the area (m) and the largest |dv/dt| (m/s²).
fn area_and_max_accel(p: &SpeedProfile) -> (f64, f64) {
    let n = 400_000;
    let dt = p.duration_s() / n as f64;
    let (mut area, mut max_accel) = (0.0, 0.0f64);
    let mut prev = p.at(0.0);
    for i in 1..=n {
        let cur = p.at(i as f64 * dt);
        area += 0.5 * (prev.v_mps + cur.v_mps) * dt;
        max_accel = max_accel.max(((cur.v_mps - prev.v_mps) / dt).abs());
        prev = cur;
    }
    (area, max_accel)
}

#[test]
fn the_lab_profile_is_the_paper_trapezoid_where_arcs_allow_cruise() {
    // At 0.2 m/s no wheel of the lab robot nears its limit on r = 1 m: v(1 + 0.235) = 0.247.
    let p = SpeedProfile::new(&lab(), &spec(0.2, 0.15, 0.2)).unwrap();
    // Closed form: t_a = 4/3 s, t_b = 2 s, cruise (L − 0.4/3 − 0.2)/0.2.
    let expected = 4.0 / 3.0 + (LAB_LENGTH - 0.04 / 0.3 - 0.2) / 0.2 + 2.0;
    assert!((p.duration_s() - expected).abs() < 1e-9, "{} vs {expected}", p.duration_s());
    let (area, max_accel) = area_and_max_accel(&p);
    assert!((area - LAB_LENGTH).abs() < 1e-6, "area {area}");
    assert!(max_accel <= 0.15 + 1e-6);
    let end = p.at(p.duration_s() + 5.0);
    assert_eq!(end.v_mps, 0.0);
    assert!((end.s_m - LAB_LENGTH).abs() < 1e-12);
    assert!((p.braking_mps2() - 0.1).abs() < 1e-12);
}

#[test]
fn on_an_arc_the_outer_wheel_is_held_to_its_limit() {
    // 1.0 m/s cruise with 1.0 m/s wheels on r = 1 m: v_arc = 1/(1 + 0.47/2) = 0.80972 m/s.
    let route = l_route();
    let p = SpeedProfile::new(&route, &spec(1.0, 0.5, 1.0)).unwrap();
    let v_arc = 1.0 / (1.0 + 0.235);
    let arc_start = 3.0;
    let arc_end = 3.0 + PI / 2.0;
    for s in [arc_start, arc_start + 0.3, 0.5 * (arc_start + arc_end), arc_end] {
        assert!((p.speed_at(s) - v_arc).abs() < 1e-9, "v({s}) = {}", p.speed_at(s));
    }
    // Full speed on the first straight, braking at β = 0.5 m/s² to reach v_arc on the arc's
    // start: braking begins (1 − v_arc²)/(2β) = 0.34433 m before it.
    let brake_from = arc_start - (1.0 - v_arc * v_arc) / (2.0 * 0.5);
    assert!((p.speed_at(brake_from - 0.01) - 1.0).abs() < 1e-9);
    assert!(p.speed_at(brake_from + 0.01) < 1.0);
    // Every tick along the way, the outer wheel stays within its limit.
    let mut t = 0.0;
    while t < p.duration_s() {
        let state = p.at(t);
        let outer = state.v_mps * (1.0 + 0.235 * route.curvature_at(state.s_m).abs());
        assert!(outer <= 1.0 + 1e-9, "outer wheel {outer} at s = {}", state.s_m);
        t += 0.005;
    }
    let (area, max_accel) = area_and_max_accel(&p);
    assert!((area - route.length_m()).abs() < 1e-6, "area {area}");
    assert!(max_accel <= 0.5 + 1e-6, "accel {max_accel}");
}

#[test]
fn the_turn_rate_limit_bounds_tight_arcs() {
    // r = 0.2 m: wheels allow 1/(1 + 1.175) = 0.4598 m/s, 120 °/s less the tracker's reserve
    // allows 0.2·2.0944·(1 − 0.5) = 0.2094.
    let specs = [
        SegmentSpec::Line { length_m: 2.0 },
        SegmentSpec::Arc { radius_m: 0.2, turn_rad: PI },
        SegmentSpec::Line { length_m: 2.0 },
    ];
    let route = Route::new(Pose::new(0.0, 0.0, 0.0), &specs).unwrap();
    let p = SpeedProfile::new(&route, &spec(0.8, 0.5, 0.8)).unwrap();
    let v = p.speed_at(2.0 + 0.1 * PI);
    assert!((v - 0.2 * 120f64.to_radians() * (1.0 - TURN_RATE_RESERVE)).abs() < 1e-9, "v {v}");
    assert!((TURN_RATE_RESERVE - 0.5).abs() < 1e-12, "the comment's figures");
}

#[test]
fn the_lateral_acceleration_limit_bounds_fast_arcs() {
    // r = 0.8 m with wheels of 1.5 m/s: the wheels allow 1.5/1.29375 = 1.159 m/s, the turn rate
    // (120 °/s, half kept back) 0.8·2.0944/2 = 0.838 m/s, a_lat = 0.5 m/s² √0.4 = 0.632 m/s.
    let specs = [
        SegmentSpec::Line { length_m: 3.0 },
        SegmentSpec::Arc { radius_m: 0.8, turn_rad: PI / 2.0 },
        SegmentSpec::Line { length_m: 3.0 },
    ];
    let route = Route::new(Pose::new(0.0, 0.0, 0.0), &specs).unwrap();
    let s = ProfileSpec { max_wheel_speed_mps: 1.5, max_lateral_accel_mps2: 0.5, ..spec(1.0, 0.5, 1.0) };
    let p = SpeedProfile::new(&route, &s).unwrap();
    assert!((p.speed_at(3.0 + 0.2 * PI) - libm::sqrt(0.4)).abs() < 1e-9);
    assert!((p.speed_at(1.0) - 1.0).abs() < 1e-9, "full speed on the line");
}

#[test]
fn time_at_inverts_at() {
    for (route, s) in [(lab(), spec(0.2, 0.15, 0.2)), (l_route(), spec(1.0, 0.5, 1.0))] {
        let p = SpeedProfile::new(&route, &s).unwrap();
        let mut t = 0.05;
        while t < p.duration_s() - 0.01 {
            let at = p.at(t).s_m;
            assert!((p.time_at(at) - t).abs() < 1e-6, "t {t}: s {at}, back {}", p.time_at(at));
            t += 0.37;
        }
    }
}

#[test]
fn refused_profiles() {
    assert!(matches!(
        SpeedProfile::new(&line(5.0), &spec(0.2, 0.05, 0.2)),
        Err(ProfileError::BrakingAboveAccel { .. })
    ));
    assert!(matches!(
        SpeedProfile::new(&line(0.25), &spec(0.2, 0.15, 0.2)),
        Err(ProfileError::TooShort { .. })
    ));
    assert_eq!(SpeedProfile::new(&line(5.0), &spec(0.0, 0.1, 0.2)), Err(ProfileError::NotPositive));
}
