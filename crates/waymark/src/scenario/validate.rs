//! The checks a scenario must pass before anything runs (CONTRACT.md, "Refused before anything
//! runs"). Each failure names the key's dotted path and what was expected.

use super::{ObstacleSpec, Scenario, Segment};
use waymark_core::hall::MAX_BAR_SENSORS;
use waymark_core::navigator::MAX_RANGE_SENSORS;
use waymark_core::vfh::grid::MAX_GRID_CELLS;
use waymark_core::vfh::polar::MAX_WINDOW_CELLS;

type Check = Result<(), (String, String)>;

fn positive(key: &str, v: f64) -> Check {
    if v > 0.0 {
        Ok(())
    } else {
        Err((key.into(), format!("a number > 0, found {v}")))
    }
}

fn non_negative(key: &str, v: f64) -> Check {
    if v >= 0.0 {
        Ok(())
    } else {
        Err((key.into(), format!("a number ≥ 0, found {v}")))
    }
}

fn probability(key: &str, v: f64) -> Check {
    if (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err((key.into(), format!("a probability in [0, 1], found {v}")))
    }
}

fn fail(key: impl Into<String>, expected: impl Into<String>) -> Check {
    Err((key.into(), expected.into()))
}

pub fn validate(s: &Scenario) -> Check {
    positive("dt_s", s.dt_s)?;
    positive("max_time_s", s.max_time_s)?;
    if s.dt_s < 1e-6 || (s.dt_s * 1e6 - (s.dt_s * 1e6).round()).abs() > 1e-6 {
        return fail("dt_s", format!("a whole number of microseconds, found {}", s.dt_s));
    }
    robot(s)?;
    sensors(s)?;
    // The bounds come before anything is built from the values (the route, its profile).
    super::bounds::check(s)?;
    route(s)?;
    estimator(s)?;
    let c = &s.controller;
    positive("controller.k1", c.k1)?;
    positive("controller.k2", c.k2)?;
    positive("controller.k3", c.k3)?;
    non_negative("controller.min_damping_ratio", c.min_damping_ratio)?;
    non_negative("controller.curvature_preview_s", c.curvature_preview_s)?;
    positive("controller.stop_tolerance_m", c.stop_tolerance_m)?;
    positive("controller.settle_speed_mps", c.settle_speed_mps)?;
    positive("controller.rejoin_tolerance_m", c.rejoin_tolerance_m)?;
    let heading = c.rejoin_heading_tolerance_deg;
    if !(heading.is_finite() && heading > 0.0 && heading <= 180.0) {
        return fail("controller.rejoin_heading_tolerance_deg", "an angle in (0, 180] degrees");
    }
    avoidance(s)?;
    health(s)?;
    super::safety::check(s)?;
    let names: Vec<String> = s.map.magnets.iter().map(|m| m.name.clone()).collect();
    super::faults::validate(&s.faults, &names, s.sensors.ultrasonic.angles_deg.len() as u32)?;
    obstacles(s)
}

fn robot(s: &Scenario) -> Check {
    let r = &s.robot;
    positive("robot.wheel_base_m", r.wheel_base_m)?;
    positive("robot.wheel_diameter_m", r.wheel_diameter_m)?;
    positive("robot.max_speed_mps", r.max_speed_mps)?;
    positive("robot.max_turn_rate_dps", r.max_turn_rate_dps)?;
    positive("robot.max_wheel_accel_mps2", r.max_wheel_accel_mps2)?;
    positive("robot.motor_time_constant_s", r.motor_time_constant_s)?;
    positive("robot.radius_m", r.radius_m)?;
    non_negative("robot.start_position_std_m", r.start_position_std_m)?;
    non_negative("robot.start_heading_std_deg", r.start_heading_std_deg)
}

fn route(s: &Scenario) -> Check {
    let r = &s.route;
    if r.segments.is_empty() {
        return fail("route.segments", "at least one segment");
    }
    for (i, seg) in r.segments.iter().enumerate() {
        let key = |k: &str| format!("route.segments[{i}].{k}");
        match *seg {
            Segment::Line { line_m } => positive(&key("line_m"), line_m)?,
            Segment::Arc { arc_radius_m, turn_deg } => {
                positive(&key("arc_radius_m"), arc_radius_m)?;
                if turn_deg == 0.0 {
                    return fail(key("turn_deg"), "a turn ≠ 0 (positive = left)");
                }
            }
        }
    }
    positive("route.cruise_speed_mps", r.cruise_speed_mps)?;
    positive("route.accel_mps2", r.accel_mps2)?;
    positive("route.decel_distance_m", r.decel_distance_m)?;
    positive("route.max_lateral_accel_mps2", r.max_lateral_accel_mps2)?;
    if r.cruise_speed_mps > s.robot.max_speed_mps {
        return fail(
            "route.cruise_speed_mps",
            format!("at most robot.max_speed_mps = {}", s.robot.max_speed_mps),
        );
    }
    // The route's own checks (the goal at its end, the profile) come when it is built, once,
    // in `Prepared::new`.
    Ok(())
}

fn sensors(s: &Scenario) -> Check {
    let e = &s.sensors.encoders;
    if e.ticks_per_rev == 0 {
        return fail("sensors.encoders.ticks_per_rev", "a count > 0");
    }
    positive("sensors.encoders.rate_hz", e.rate_hz)?;
    non_negative("sensors.encoders.slip_std", e.slip_std)?;
    for (i, d) in e.diameter_error.iter().enumerate() {
        if *d <= -1.0 {
            return fail(format!("sensors.encoders.diameter_error[{i}]"), "a ratio > −1");
        }
    }
    let imu = &s.sensors.imu;
    positive("sensors.imu.rate_hz", imu.rate_hz)?;
    non_negative("sensors.imu.gyro_noise_std_dps", imu.gyro_noise_std_dps)?;
    non_negative("sensors.imu.gyro_bias_walk_dps_per_sqrt_s", imu.gyro_bias_walk_dps_per_sqrt_s)?;
    let h = &s.sensors.hall_bar;
    positive("sensors.hall_bar.rate_hz", h.rate_hz)?;
    if h.count == 0 || h.count > MAX_BAR_SENSORS as u32 {
        return fail(
            "sensors.hall_bar.count",
            format!("a count in 1..={MAX_BAR_SENSORS}, found {}", h.count),
        );
    }
    positive("sensors.hall_bar.pitch_m", h.pitch_m)?;
    positive("sensors.hall_bar.field_radius_m", h.field_radius_m)?;
    let u = &s.sensors.ultrasonic;
    if u.count == 0 {
        return fail("sensors.ultrasonic.count", "a count > 0");
    }
    if u.count as usize > MAX_RANGE_SENSORS {
        return fail(
            "sensors.ultrasonic.count",
            format!("at most {MAX_RANGE_SENSORS} sensors, found {}", u.count),
        );
    }
    if u.count as usize != u.angles_deg.len() {
        return fail(
            "sensors.ultrasonic.count",
            format!("the number of angles_deg ({}), found {}", u.angles_deg.len(), u.count),
        );
    }
    positive("sensors.ultrasonic.mount_radius_m", u.mount_radius_m)?;
    positive("sensors.ultrasonic.min_range_m", u.min_range_m)?;
    if u.max_range_m <= u.min_range_m {
        return fail("sensors.ultrasonic.max_range_m", format!("a range > min_range_m = {}", u.min_range_m));
    }
    positive("sensors.ultrasonic.beam_width_deg", u.beam_width_deg)?;
    positive("sensors.ultrasonic.rate_hz", u.rate_hz)?;
    non_negative("sensors.ultrasonic.noise_std_m", u.noise_std_m)?;
    probability("sensors.ultrasonic.nan_probability", u.nan_probability)?;
    probability("sensors.ultrasonic.dropout_probability", u.dropout_probability)?;
    probability("sensors.ultrasonic.phantom_probability", u.phantom_probability)
}

fn estimator(s: &Scenario) -> Check {
    let e = &s.estimator;
    for (key, v) in [
        ("wheel_travel_std_per_sqrt_m", e.wheel_travel_std_per_sqrt_m),
        ("gyro_noise_density_dps_per_sqrt_hz", e.gyro_noise_density_dps_per_sqrt_hz),
        ("gyro_bias_walk_dps_per_sqrt_s", e.gyro_bias_walk_dps_per_sqrt_s),
        ("initial_position_std_m", e.initial_position_std_m),
        ("initial_heading_std_deg", e.initial_heading_std_deg),
        ("initial_gyro_bias_std_dps", e.initial_gyro_bias_std_dps),
        ("initial_wheel_scale_std", e.initial_wheel_scale_std),
        ("wheel_scale_walk_per_sqrt_m", e.wheel_scale_walk_per_sqrt_m),
        ("heading_fix_std_floor_deg", e.heading_fix_std_floor_deg),
        ("relocalise_position_std_m", e.relocalise_position_std_m),
        ("relocalise_heading_std_deg", e.relocalise_heading_std_deg),
        ("start_standstill_s", e.start_standstill_s),
    ] {
        non_negative(&format!("estimator.{key}"), v)?;
    }
    for (key, v) in [
        ("hall_along_std_floor_m", e.hall_along_std_floor_m),
        ("hall_lateral_std_floor_m", e.hall_lateral_std_floor_m),
        ("magnet_gate_chi2", e.magnet_gate_chi2),
        ("heading_gate_chi2", e.heading_gate_chi2),
        ("heading_fix_max_turn_deg", e.heading_fix_max_turn_deg),
        ("magnet_search_radius_m", e.magnet_search_radius_m),
        ("relocalise_radius_m", e.relocalise_radius_m),
        ("goal_tolerance_m", e.goal_tolerance_m),
        ("encoder_stale_after_s", e.encoder_stale_after_s),
        ("gyro_stale_after_s", e.gyro_stale_after_s),
        ("degraded_speed_ratio", e.degraded_speed_ratio),
    ] {
        positive(&format!("estimator.{key}"), v)?;
    }
    non_negative("estimator.adaptive_gain", e.adaptive_gain)?;
    // ≥ 0 and not NaN already (`non_negative`).
    if e.adaptive_gain > 1.0 {
        return fail("estimator.adaptive_gain", "a log-step in [0, 1]");
    }
    if !(e.adaptive_max_innovation_ratio >= 1.0 && e.adaptive_max_innovation_ratio <= 100.0) {
        return fail("estimator.adaptive_max_innovation_ratio", "a ratio in [1, 100]");
    }
    if !(e.adaptive_max_scale >= 1.0 && e.adaptive_max_scale <= 1e4) {
        return fail("estimator.adaptive_max_scale", "a variance scale in [1, 10000]");
    }
    // The run starts from min(λ₀, λ_max) (`core::navigator::adaptive`).
    let initial = e.adaptive_initial_heading_scale;
    if !(1.0..=1e4).contains(&initial) {
        return fail("estimator.adaptive_initial_heading_scale", "a variance scale in [1, 10000]");
    }
    if e.degraded_speed_ratio > 1.0 {
        return fail("estimator.degraded_speed_ratio", "a ratio in (0, 1]");
    }
    // Limits below the robot's own would drop the readings of its normal motion.
    if e.gyro_range_dps < s.robot.max_turn_rate_dps {
        let expected = format!(
            "a range ≥ robot.max_turn_rate_dps = {} (below it, turns are dropped)",
            s.robot.max_turn_rate_dps
        );
        return fail("estimator.gyro_range_dps", expected);
    }
    if e.encoder_speed_limit_ratio < 1.0 {
        return fail(
            "estimator.encoder_speed_limit_ratio",
            "a ratio ≥ 1 (below it, driving at the speed limit is dropped)",
        );
    }
    Ok(())
}

fn avoidance(s: &Scenario) -> Check {
    let a = &s.avoidance;
    if a.grid_cells == 0 || a.grid_cells % 2 == 0 || a.grid_cells as usize > MAX_GRID_CELLS {
        return fail(
            "avoidance.grid_cells",
            format!("an odd count in 1..={MAX_GRID_CELLS}, found {}", a.grid_cells),
        );
    }
    let most_window = MAX_WINDOW_CELLS.min(a.grid_cells as usize);
    if a.window_cells == 0 || a.window_cells % 2 == 0 || a.window_cells as usize > most_window {
        return fail(
            "avoidance.window_cells",
            format!("an odd count ≤ grid_cells and ≤ {MAX_WINDOW_CELLS}, found {}", a.window_cells),
        );
    }
    positive("avoidance.cell_m", a.cell_m)?;
    positive("avoidance.sector_deg", a.sector_deg)?;
    let sectors = 360.0 / a.sector_deg;
    if (sectors - sectors.round()).abs() > 1e-9 || sectors.round() > 360.0 {
        return fail(
            "avoidance.sector_deg",
            format!("a sector that divides 360 into at most 360, found {}", a.sector_deg),
        );
    }
    if a.wide_opening_sectors == 0 {
        return fail("avoidance.wide_opening_sectors", "a count > 0");
    }
    if !(a.wide_opening_aim_deg.is_finite() && (0.0..=180.0).contains(&a.wide_opening_aim_deg)) {
        return fail("avoidance.wide_opening_aim_deg", "an angle in [0, 180] degrees");
    }
    positive("avoidance.weights.target", a.weights.target)?;
    positive("avoidance.weights.current", a.weights.current)?;
    positive("avoidance.weights.previous", a.weights.previous)?;
    non_negative("avoidance.safety_distance_m", a.safety_distance_m)?;
    positive("avoidance.threshold_low", a.threshold_low)?;
    if a.threshold_high < a.threshold_low {
        return fail(
            "avoidance.threshold_high",
            format!("a threshold ≥ threshold_low = {}", a.threshold_low),
        );
    }
    positive("avoidance.blocking_reach_m", a.blocking_reach_m)?;
    if a.blocking_certainty == 0 || a.blocking_certainty > 15 {
        return fail("avoidance.blocking_certainty", "a certainty in 1..=15");
    }
    positive("avoidance.lookahead_m", a.lookahead_m)?;
    positive("avoidance.trigger_distance_m", a.trigger_distance_m)?;
    positive("avoidance.slow_clearance_m", a.slow_clearance_m)?;
    positive("avoidance.min_speed_mps", a.min_speed_mps)?;
    positive("avoidance.sonar_stale_after_s", a.sonar_stale_after_s)?;
    positive("avoidance.heading_gain_per_s", a.heading_gain_per_s)?;
    positive("avoidance.max_detour_deg", a.max_detour_deg)?;
    positive("avoidance.b_per_m2", a.b_per_m2)?;
    non_negative("avoidance.progress_behind_m", a.progress_behind_m)?;
    positive("avoidance.progress_ahead_m", a.progress_ahead_m)?;
    non_negative("avoidance.end_of_route_m", a.end_of_route_m)?;
    positive("avoidance.protective_margin_m", a.protective_margin_m)?;
    positive("avoidance.protective_decel_mps2", a.protective_decel_mps2)?;
    positive("avoidance.min_gap_m", a.min_gap_m)?;
    positive("avoidance.squeeze_speed_mps", a.squeeze_speed_mps)?;
    positive("avoidance.blocked_retry_s", a.blocked_retry_s)?;
    Ok(())
}

fn health(s: &Scenario) -> Check {
    let h = &s.health;
    for (key, v) in [
        ("frozen_speed_mps", h.frozen_speed_mps),
        ("frozen_after_s", h.frozen_after_s),
        ("gyro_spike_dps", h.gyro_spike_dps),
        ("gyro_heading_budget_deg", h.gyro_heading_budget_deg),
        ("gyro_window_s", h.gyro_window_s),
        ("gyro_recover_s", h.gyro_recover_s),
        ("gyro_recover_turn_dps", h.gyro_recover_turn_dps),
        ("hall_margin_m", h.hall_margin_m),
        ("give_up_after_s", h.give_up_after_s),
        ("range_stuck_axis_m", h.range_stuck_axis_m),
        ("range_stuck_turn_deg", h.range_stuck_turn_deg),
        ("range_jump_m", h.range_jump_m),
    ] {
        positive(&format!("health.{key}"), v)?;
    }
    if h.hall_missed_before_silent == 0 {
        return fail("health.hall_missed_before_silent", "a count ≥ 1");
    }
    if !(2..=32).contains(&h.range_erratic_of_32) {
        return fail("health.range_erratic_of_32", "a count of jumps in 2..=32 (of the last 32 readings)");
    }
    if h.range_stuck_readings < 2 {
        return fail("health.range_stuck_readings", "a count ≥ 2 (one reading repeats nothing)");
    }
    Ok(())
}

fn obstacles(s: &Scenario) -> Check {
    for (i, o) in s.obstacles.iter().enumerate() {
        let key = |k: &str| format!("obstacles[{i}].{k}");
        match *o {
            ObstacleSpec::Circle(c) => positive(&key("circle.radius_m"), c.radius_m)?,
            ObstacleSpec::Box(b) => {
                positive(&key("box.width_m"), b.width_m)?;
                positive(&key("box.depth_m"), b.depth_m)?;
            }
        }
    }
    Ok(())
}
