//! Settings that would switch a safety function off are refused, each with its reason (listed
//! in `docs/scenarios.md`, "Settings that keep the safety functions on"). A value outside is
//! refused with the usual message (file, key, line:column, what was expected).

use super::Scenario;

type Check = Result<(), (String, String)>;

/// Slowest encoders the navigator accepts, Hz: its stop on stale encoders must come within
/// [`MAX_STOP_LATENCY_S`], and a reading can be no fresher than the encoders' own period.
pub const MIN_ENCODER_RATE_HZ: f64 = 20.0;
/// Slowest gyro fused, Hz (the same reason).
pub const MIN_GYRO_RATE_HZ: f64 = 20.0;
/// Longest staleness limit of the encoders and the gyro, s: stale encoders stop the robot
/// within 0.5 s with room for the detection.
pub const MAX_STOP_LATENCY_S: f64 = 0.25;
/// Longest staleness limit of a range sensor, s: a sonar silent for longer is blind.
pub const MAX_SONAR_STALE_S: f64 = 1.0;
/// Longest time frozen encoders may go unnoticed, s.
pub const MAX_FROZEN_AFTER_S: f64 = 0.5;
/// Widest heading budget of the gyro check, degrees.
pub const MAX_GYRO_BUDGET_DEG: f64 = 10.0;
/// Most magnets missed in a row before the bar counts as silent.
pub const MAX_MISSED_BEFORE_SILENT: u32 = 10;
/// Most equal readings before a range sensor counts as stuck.
pub const MAX_STUCK_READINGS: u32 = 50;
/// Longest a lasting sensor fault holds the robot before the run ends, s.
pub const MAX_GIVE_UP_S: f64 = 3600.0;
/// Highest wheel command under which frozen encoders may go unnoticed, m/s.
pub const MAX_FROZEN_SPEED_MPS: f64 = 0.2;
/// Longest window of the gyro check, s.
pub const MAX_GYRO_WINDOW_S: f64 = 10.0;
/// Largest jump and axis motion of the range sensors' checks, m, and turn, degrees.
pub const MAX_RANGE_CHECK_M: f64 = 1.0;
/// See [`MAX_RANGE_CHECK_M`].
pub const MAX_RANGE_CHECK_TURN_DEG: f64 = 90.0;

fn refuse(key: &str, expected: String) -> Check {
    Err((key.into(), expected))
}

/// Every rule of the module docs.
pub fn check(s: &Scenario) -> Check {
    let enc = &s.sensors.encoders;
    if enc.rate_hz < MIN_ENCODER_RATE_HZ {
        return refuse(
            "sensors.encoders.rate_hz",
            format!("at least {MIN_ENCODER_RATE_HZ} Hz (slower encoders cannot be told stale in time to stop within 0.5 s), found {}", enc.rate_hz),
        );
    }
    if s.estimator.mode.uses_gyro() && s.sensors.imu.rate_hz < MIN_GYRO_RATE_HZ {
        return refuse(
            "sensors.imu.rate_hz",
            format!(
                "at least {MIN_GYRO_RATE_HZ} Hz in a mode that fuses the gyro, found {}",
                s.sensors.imu.rate_hz
            ),
        );
    }
    let e = &s.estimator;
    for (key, v, period) in [
        ("estimator.encoder_stale_after_s", e.encoder_stale_after_s, 1.0 / enc.rate_hz),
        ("estimator.gyro_stale_after_s", e.gyro_stale_after_s, 1.0 / s.sensors.imu.rate_hz),
    ] {
        if v > MAX_STOP_LATENCY_S {
            return refuse(
                key,
                format!("at most {MAX_STOP_LATENCY_S} s (a longer limit hides a lost sensor), found {v}"),
            );
        }
        if v < period * (1.0 - 1e-9) {
            return refuse(
                key,
                format!("at least the sensor's period {period} s (every reading would be stale), found {v}"),
            );
        }
    }
    let a = &s.avoidance;
    let u = &s.sensors.ultrasonic;
    if a.enabled {
        let count = u.angles_deg.len() as u32;
        if a.max_faulty_sensors >= count.div_ceil(2) {
            return refuse(
                "avoidance.max_faulty_sensors",
                format!(
                    "fewer than half of the {count} range sensors, at most {} (with half the ring blind the robot cannot see what it drives into), found {}",
                    count.div_ceil(2).saturating_sub(1),
                    a.max_faulty_sensors
                ),
            );
        }
        let period = 1.0 / u.rate_hz;
        if a.sonar_stale_after_s > MAX_SONAR_STALE_S {
            return refuse(
                "avoidance.sonar_stale_after_s",
                format!(
                    "at most {MAX_SONAR_STALE_S} s (a sonar silent longer is blind), found {}",
                    a.sonar_stale_after_s
                ),
            );
        }
        if a.sonar_stale_after_s < period * (1.0 - 1e-9) {
            return refuse(
                "avoidance.sonar_stale_after_s",
                format!(
                    "at least the sonars' period {period} s (every sensor would be stale), found {}",
                    a.sonar_stale_after_s
                ),
            );
        }
    }
    let h = &s.health;
    let limits = [
        (
            "health.frozen_after_s",
            h.frozen_after_s,
            MAX_FROZEN_AFTER_S,
            "frozen encoders must stop the robot within 0.5 s",
        ),
        (
            "health.gyro_heading_budget_deg",
            h.gyro_heading_budget_deg,
            MAX_GYRO_BUDGET_DEG,
            "a wider budget trusts a gyro that has turned the estimate that far",
        ),
        ("health.give_up_after_s", h.give_up_after_s, MAX_GIVE_UP_S, "a run must end"),
        (
            "health.hall_missed_before_silent",
            f64::from(h.hall_missed_before_silent),
            f64::from(MAX_MISSED_BEFORE_SILENT),
            "a dead bar must be noticed",
        ),
        (
            "health.range_stuck_readings",
            f64::from(h.range_stuck_readings),
            f64::from(MAX_STUCK_READINGS),
            "a stuck sensor must be noticed",
        ),
        (
            "health.frozen_speed_mps",
            h.frozen_speed_mps,
            MAX_FROZEN_SPEED_MPS,
            "frozen encoders must be noticed at a crawl",
        ),
        ("health.gyro_window_s", h.gyro_window_s, MAX_GYRO_WINDOW_S, "a disagreement must be found in time"),
        ("health.range_jump_m", h.range_jump_m, MAX_RANGE_CHECK_M, "an erratic sensor must be noticed"),
        (
            "health.range_stuck_axis_m",
            h.range_stuck_axis_m,
            MAX_RANGE_CHECK_M,
            "a stuck sensor must be noticed",
        ),
        (
            "health.range_stuck_turn_deg",
            h.range_stuck_turn_deg,
            MAX_RANGE_CHECK_TURN_DEG,
            "a stuck sensor must be noticed",
        ),
    ];
    for (key, v, max, why) in limits {
        if v > max {
            return refuse(key, format!("at most {max} ({why}), found {v}"));
        }
    }
    let bar = &s.sensors.hall_bar;
    let half_span = 0.5 * (f64::from(bar.count) - 1.0) * bar.pitch_m;
    if h.hall_margin_m >= half_span {
        return refuse(
            "health.hall_margin_m",
            format!(
                "less than half the bar's span, {half_span} m (no magnet would be expected), found {}",
                h.hall_margin_m
            ),
        );
    }
    Ok(())
}
