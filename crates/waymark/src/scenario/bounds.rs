//! Bounds from physics: what a scenario may ask for and still run to a sane end in bounded time
//! and memory. Each is listed with its reason in `docs/scenarios.md` ("Bounds"); a value outside
//! is refused with the usual message (file, key, line:column, what was expected).

use super::{ObstacleSpec, Scenario, Segment};

type Check = Result<(), (String, String)>;

/// Ticks of one run, `max_time_s / dt_s`: a run is at most 10⁹ control steps.
pub const MAX_TICKS: f64 = 1e9;
/// Any position (start, goal, magnets, obstacles), m from the origin: a 20 km square.
pub const MAX_COORDINATE_M: f64 = 1e4;
/// An obstacle's radius, width or depth, m.
pub const MAX_OBSTACLE_SIZE_M: f64 = 1e3;
/// A segment's length and an arc's radius, m: from 1 mm to 10 km.
pub const SEGMENT_M: (f64, f64) = (1e-3, 1e4);
/// An arc's turn, degrees: ten full turns.
pub const MAX_TURN_DEG: f64 = 3600.0;
/// Magnets in the map (the navigator names a magnet by a 16-bit index), obstacles in the world.
pub const MAX_MAGNETS: usize = 65_536;
/// See [`MAX_MAGNETS`].
pub const MAX_OBSTACLES: usize = 100_000;
/// A scenario's and a magnet's name, characters.
pub const MAX_NAME_CHARS: usize = 64;
/// Range of an ultrasonic sensor, m (the physics of sound in air keeps them under ~10 m).
pub const MAX_SONAR_RANGE_M: f64 = 20.0;

fn at_most(key: &str, v: f64, max: f64, why: &str) -> Check {
    if v.abs() <= max {
        Ok(())
    } else {
        Err((key.into(), format!("at most {max} in magnitude ({why}), found {v}")))
    }
}

/// A name used as one path component of the outputs: letters, digits, `.`, `_`, `-`.
fn name_check(key: &str, name: &str, path_component: bool) -> Check {
    let chars = name.chars().count();
    if chars == 0 || chars > MAX_NAME_CHARS {
        return Err((key.into(), format!("a name of 1 to {MAX_NAME_CHARS} characters, found {chars}")));
    }
    let safe = name.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-'));
    if path_component && (!safe || name.starts_with('.')) {
        return Err((
            key.into(),
            format!("a name of letters, digits, `.`, `_` and `-`, not starting with `.` (it names the output folder), found `{name}`"),
        ));
    }
    Ok(())
}

/// Every bound of the module docs.
pub fn check(s: &Scenario) -> Check {
    name_check("name", &s.name, true)?;
    let ticks = s.max_time_s / s.dt_s;
    if ticks > MAX_TICKS {
        return Err(("max_time_s".into(), format!("at most {MAX_TICKS:e} ticks of dt_s, found {ticks:e}")));
    }
    let tick_hz = 1.0 / s.dt_s;
    let e = &s.sensors;
    for (key, rate) in [
        ("sensors.encoders.rate_hz", e.encoders.rate_hz),
        ("sensors.imu.rate_hz", e.imu.rate_hz),
        ("sensors.hall_bar.rate_hz", e.hall_bar.rate_hz),
        ("sensors.ultrasonic.rate_hz", e.ultrasonic.rate_hz),
    ] {
        if rate > tick_hz * (1.0 + 1e-9) {
            return Err((
                key.into(),
                format!("a rate at most the control rate 1/dt_s = {tick_hz} Hz (the simulator samples once a tick), found {rate}"),
            ));
        }
    }
    geometry(s)?;
    hardware(s)?;
    let a = &s.avoidance;
    if a.min_speed_mps > s.route.cruise_speed_mps {
        return Err((
            "avoidance.min_speed_mps".into(),
            format!(
                "at most route.cruise_speed_mps = {}, found {}",
                s.route.cruise_speed_mps, a.min_speed_mps
            ),
        ));
    }
    for (key, v) in [
        ("avoidance.trigger_distance_m", a.trigger_distance_m),
        ("avoidance.lookahead_m", a.lookahead_m),
        ("avoidance.slow_clearance_m", a.slow_clearance_m),
        ("avoidance.progress_behind_m", a.progress_behind_m),
        ("avoidance.progress_ahead_m", a.progress_ahead_m),
        ("avoidance.end_of_route_m", a.end_of_route_m),
        ("avoidance.safety_distance_m", a.safety_distance_m),
        ("avoidance.protective_margin_m", a.protective_margin_m),
    ] {
        at_most(key, v, 100.0, "a distance the robot's sensors can judge")?;
    }
    // The protective field counts on a deceleration the drive can give: no more than its
    // wheels' acceleration limit, or the field would let the robot run into what it sees.
    if a.protective_decel_mps2 > s.robot.max_wheel_accel_mps2 {
        return Err((
            "avoidance.protective_decel_mps2".into(),
            format!(
                "at most robot.max_wheel_accel_mps2 = {} (the robot cannot brake harder), found {}",
                s.robot.max_wheel_accel_mps2, a.protective_decel_mps2
            ),
        ));
    }
    // The numeric squeeze rule: closer than the safety distance only at ≤ 0.1 m/s, never
    // under 0.03 m.
    if a.squeeze_speed_mps > 0.1 {
        return Err((
            "avoidance.squeeze_speed_mps".into(),
            format!(
                "at most 0.1 m/s (nearer an obstacle than the safety distance), found {}",
                a.squeeze_speed_mps
            ),
        ));
    }
    if !(0.03..=1.0).contains(&a.min_gap_m) {
        return Err((
            "avoidance.min_gap_m".into(),
            format!(
                "a gap of 0.03 to 1 m (the footprint never passes nearer an obstacle), found {}",
                a.min_gap_m
            ),
        ));
    }
    at_most("avoidance.blocked_retry_s", a.blocked_retry_s, 3600.0, "a retry time of at most an hour")?;
    if !(0.01..=1.0).contains(&a.cell_m) {
        return Err(("avoidance.cell_m".into(), format!("a cell of 0.01 to 1 m, found {}", a.cell_m)));
    }
    // The wheel-scale states are ratios of a wheel's travel: beyond these they are no tyre.
    at_most(
        "estimator.initial_wheel_scale_std",
        s.estimator.initial_wheel_scale_std,
        0.5,
        "a wheel-size uncertainty (a ratio) a real wheel can have",
    )?;
    at_most(
        "estimator.wheel_scale_walk_per_sqrt_m",
        s.estimator.wheel_scale_walk_per_sqrt_m,
        0.1,
        "a wheel-size drift per √m a real wheel can have",
    )?;
    let standstill = s.estimator.start_standstill_s;
    if standstill > s.max_time_s {
        return Err((
            "estimator.start_standstill_s".into(),
            format!("at most max_time_s = {}", s.max_time_s),
        ));
    }
    Ok(())
}

fn geometry(s: &Scenario) -> Check {
    let r = &s.route;
    for (key, v) in [("route.start.x_m", r.start.x_m), ("route.start.y_m", r.start.y_m)] {
        at_most(key, v, MAX_COORDINATE_M, "a site of 20 km square")?;
    }
    at_most("route.start.heading_deg", r.start.heading_deg, MAX_TURN_DEG, "ten turns")?;
    for (i, seg) in r.segments.iter().enumerate() {
        let key = |k: &str| format!("route.segments[{i}].{k}");
        let (k, v) = match *seg {
            Segment::Line { line_m } => ("line_m", line_m),
            Segment::Arc { arc_radius_m, turn_deg } => {
                at_most(&key("turn_deg"), turn_deg, MAX_TURN_DEG, "ten turns")?;
                ("arc_radius_m", arc_radius_m)
            }
        };
        // Values ≤ 0 are refused by the route's own check, with its message.
        if v > 0.0 && !(SEGMENT_M.0..=SEGMENT_M.1).contains(&v) {
            return Err((key(k), format!("from {} to {} m, found {v}", SEGMENT_M.0, SEGMENT_M.1)));
        }
    }
    at_most("route.accel_mps2", r.accel_mps2, 100.0, "10 g")?;
    at_most("route.max_lateral_accel_mps2", r.max_lateral_accel_mps2, 100.0, "10 g")?;
    if s.map.magnets.len() > MAX_MAGNETS {
        return Err((
            "map.magnets".into(),
            format!("at most {MAX_MAGNETS} magnets, found {}", s.map.magnets.len()),
        ));
    }
    let mut names = std::collections::BTreeSet::new();
    for (i, m) in s.map.magnets.iter().enumerate() {
        name_check(&format!("map.magnets[{i}].name"), &m.name, false)?;
        at_most(&format!("map.magnets[{i}].x_m"), m.x_m, MAX_COORDINATE_M, "a site of 20 km square")?;
        at_most(&format!("map.magnets[{i}].y_m"), m.y_m, MAX_COORDINATE_M, "a site of 20 km square")?;
        if !names.insert(m.name.as_str()) {
            let expected = format!("a unique magnet name, `{}` is used twice", m.name);
            return Err((format!("map.magnets[{i}].name"), expected));
        }
    }
    if s.obstacles.len() > MAX_OBSTACLES {
        return Err((
            "obstacles".into(),
            format!("at most {MAX_OBSTACLES} obstacles, found {}", s.obstacles.len()),
        ));
    }
    for (i, o) in s.obstacles.iter().enumerate() {
        let key = |k: &str| format!("obstacles[{i}].{k}");
        let (x, y, sizes) = match *o {
            ObstacleSpec::Circle(c) => (c.x_m, c.y_m, [c.radius_m, 0.0]),
            ObstacleSpec::Box(b) => (b.x_m, b.y_m, [b.width_m, b.depth_m]),
        };
        at_most(&key("x_m"), x, MAX_COORDINATE_M, "a site of 20 km square")?;
        at_most(&key("y_m"), y, MAX_COORDINATE_M, "a site of 20 km square")?;
        for size in sizes {
            at_most(&key("size"), size, MAX_OBSTACLE_SIZE_M, "an obstacle within a site")?;
        }
    }
    Ok(())
}

fn hardware(s: &Scenario) -> Check {
    let r = &s.robot;
    for (key, v, max, why) in [
        ("robot.wheel_base_m", r.wheel_base_m, 10.0, "a vehicle"),
        ("robot.wheel_diameter_m", r.wheel_diameter_m, 5.0, "a wheel"),
        ("robot.max_speed_mps", r.max_speed_mps, 20.0, "an AGV"),
        ("robot.max_turn_rate_dps", r.max_turn_rate_dps, 3600.0, "ten turns a second"),
        ("robot.max_wheel_accel_mps2", r.max_wheel_accel_mps2, 100.0, "10 g"),
        ("robot.motor_time_constant_s", r.motor_time_constant_s, 10.0, "a motor"),
        ("robot.radius_m", r.radius_m, 10.0, "a vehicle"),
        ("robot.start_position_std_m", r.start_position_std_m, 0.5, "a robot placed on its route"),
        ("robot.start_heading_std_deg", r.start_heading_std_deg, 10.0, "a robot placed on its route"),
        ("sensors.encoders.slip_std", s.sensors.encoders.slip_std, 0.5, "a wheel that still grips"),
        (
            "sensors.encoders.diameter_error[0]",
            s.sensors.encoders.diameter_error[0],
            0.5,
            "a ratio of the wheel",
        ),
        (
            "sensors.encoders.diameter_error[1]",
            s.sensors.encoders.diameter_error[1],
            0.5,
            "a ratio of the wheel",
        ),
        ("sensors.imu.gyro_noise_std_dps", s.sensors.imu.gyro_noise_std_dps, 100.0, "a gyro"),
        ("sensors.imu.gyro_bias_dps", s.sensors.imu.gyro_bias_dps, 100.0, "a gyro"),
        (
            "sensors.imu.gyro_bias_walk_dps_per_sqrt_s",
            s.sensors.imu.gyro_bias_walk_dps_per_sqrt_s,
            10.0,
            "a gyro",
        ),
        ("sensors.hall_bar.pitch_m", s.sensors.hall_bar.pitch_m, 0.1, "a Hall bar"),
        ("sensors.hall_bar.field_radius_m", s.sensors.hall_bar.field_radius_m, 0.1, "a floor magnet"),
        ("sensors.hall_bar.mount_forward_m", s.sensors.hall_bar.mount_forward_m, 10.0, "a vehicle"),
        ("sensors.ultrasonic.mount_radius_m", s.sensors.ultrasonic.mount_radius_m, 10.0, "a vehicle"),
        (
            "sensors.ultrasonic.max_range_m",
            s.sensors.ultrasonic.max_range_m,
            MAX_SONAR_RANGE_M,
            "sound in air",
        ),
        ("sensors.ultrasonic.noise_std_m", s.sensors.ultrasonic.noise_std_m, 1.0, "a sonar"),
    ] {
        at_most(key, v, max, why)?;
    }
    Ok(())
}
