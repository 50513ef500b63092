//! Every refusal CONTRACT.md lists: the message names the file, the key, its line:column and
//! what was expected; the command exits with status 2 and writes nothing.

use std::path::Path;
use std::process::Command;
use waymark::scenario::PAPER_LAB_TOML;
use waymark::ScenarioError;

/// The lab scenario with `from` replaced by `to` (which must occur exactly once).
fn edited(from: &str, to: &str) -> String {
    assert_eq!(PAPER_LAB_TOML.matches(from).count(), 1, "`{from}` must occur once");
    PAPER_LAB_TOML.replace(from, to)
}

fn error_of(text: &str) -> ScenarioError {
    waymark::load_str(text, "lab.toml", &[]).expect_err("must be refused")
}

/// 1-based line and column of the first occurrence of `needle` in `text` at or after `from`.
fn position_after(text: &str, from: usize, needle: &str) -> (usize, usize) {
    let at = from + text[from..].find(needle).unwrap();
    let line = text[..at].matches('\n').count() + 1;
    let column = text[..at].rsplit('\n').next().unwrap().chars().count() + 1;
    (line, column)
}

fn check(from: &str, to: &str, key: &str, value: &str, expected_words: &str) {
    let text = edited(from, to);
    let e = error_of(&text);
    assert_eq!(e.file, "lab.toml");
    assert_eq!(e.key, key, "{e}");
    let (line, column) = position_after(&text, text.find(to).unwrap(), value);
    assert_eq!((e.line, e.column), (line, column), "{e}");
    assert!(e.expected.contains(expected_words), "{e}");
    assert!(e.to_string().starts_with(&format!("lab.toml:{line}:{column}: `{key}`:")), "{e}");
}

#[test]
fn non_positive_sizes_rates_gains() {
    check("wheel_base_m = 0.47", "wheel_base_m = 0", "robot.wheel_base_m", "0\n", "> 0");
    check(
        "rate_hz = 100\ndiameter_error",
        "rate_hz = -100\ndiameter_error",
        "sensors.encoders.rate_hz",
        "-100",
        "> 0",
    );
    check("k2 = 25.0", "k2 = 0.0", "controller.k2", "0.0", "> 0");
    check(
        "{ arc_radius_m = 1.0, turn_deg = 90.0 }",
        "{ arc_radius_m = -1.0, turn_deg = 90.0 }",
        "route.segments[1].arc_radius_m",
        "-1.0",
        "> 0",
    );
    check("pitch_m = 0.010", "pitch_m = -0.01", "sensors.hall_bar.pitch_m", "-0.01", "> 0");
    let placed = |line: &str| format!("radius_m = 0.30                 #\n{line}\n#");
    check(
        "radius_m = 0.30                 #",
        &placed("start_position_std_m = -0.01"),
        "robot.start_position_std_m",
        "-0.01",
        "≥ 0",
    );
}

#[test]
fn non_finite_anywhere() {
    check("gyro_bias_dps = 0.03", "gyro_bias_dps = nan", "sensors.imu.gyro_bias_dps", "nan", "finite");
    check(
        "{ name = \"C\", x_m = 1.5, y_m = 0.0 }",
        "{ name = \"C\", x_m = inf, y_m = 0.0 }",
        "map.magnets[2].x_m",
        "inf",
        "finite",
    );
}

#[test]
fn unknown_keys_wrong_types_missing_keys() {
    check("max_time_s = 90.0", "max_time_s = 90.0\nmax_tme_s = 3", "max_tme_s", "max_tme_s", "unknown field");
    check(
        "ticks_per_rev = 4096",
        "ticks_per_rev = \"many\"",
        "sensors.encoders.ticks_per_rev",
        "\"many\"",
        "invalid type",
    );
    let text = edited("wheel_diameter_m = 0.15\n", "");
    let e = error_of(&text);
    assert!(e.expected.contains("missing field `wheel_diameter_m`"), "{e}");
    assert_eq!(e.key, "robot", "{e}");
    assert_eq!(e.line, position_after(&text, 0, "[robot]").0, "{e}");
}

#[test]
fn route_goal_mode_counts_sectors_profiles() {
    check(
        "goal = { x_m = 4.5, y_m = 3.0 }",
        "goal = { x_m = 4.5, y_m = 3.002 }",
        "route.goal",
        "{ x_m = 4.5",
        "within 1 mm",
    );
    check("mode = \"encoder+imu+hall\"", "mode = \"lidar\"", "estimator.mode", "\"lidar\"", "one of");
    check("count = 12", "count = 11", "sensors.ultrasonic.count", "11", "number of angles_deg (12)");
    check("sector_deg = 5.0", "sector_deg = 7.0", "avoidance.sector_deg", "7.0", "divides 360");
    // Braking at 0.2²/(2·0.1) = 0.2 m/s² exceeds the 0.15 m/s² limit.
    check(
        "decel_distance_m = 0.2 ",
        "decel_distance_m = 0.1 ",
        "route.decel_distance_m",
        "0.1 ",
        "braking rate",
    );
    // Accelerating to 0.2 m/s takes 0.133 m and braking 0.2 m: a 0.3 m route is too short.
    let text = edited("  { line_m = 2.0 },\n  { arc_radius_m = 1.0, turn_deg = 90.0 },\n  { line_m = 1.0 },\n  { arc_radius_m = 1.0, turn_deg = -90.0 },\n  { line_m = 0.5 },", "  { line_m = 0.3 },")
        .replace("goal = { x_m = 4.5, y_m = 3.0 }", "goal = { x_m = 0.3, y_m = 0.0 }");
    let e = error_of(&text);
    assert!(e.key == "route.segments" && e.expected.contains("long enough"), "{e}");
}

#[test]
fn a_whole_number_is_a_decimal() {
    let text = edited("{ line_m = 2.0 }", "{ line_m = 2 }");
    assert!(waymark::load_str(&text, "lab.toml", &[]).is_ok());
}

#[test]
fn set_overrides_are_checked_like_the_file() {
    let set = |k: &str, v: &str| waymark::Override { key: k.into(), value: v.into() };
    let s =
        waymark::load_str(PAPER_LAB_TOML, "lab.toml", &[set("sensors.imu.gyro_bias_dps", "0.1")]).unwrap();
    assert_eq!(s.scenario.sensors.imu.gyro_bias_dps, 0.1);
    let e = waymark::load_str(PAPER_LAB_TOML, "lab.toml", &[set("robot.radius_m", "-1")]).unwrap_err();
    assert_eq!(e.key, "robot.radius_m");
}

#[test]
fn plausibility_limits_below_the_robots_own_are_refused() {
    // The paper's robot turns at 120 °/s and drives at its speed limit: a gyro range or an
    // encoder limit below that would drop the readings of its normal motion.
    let set = |k: &str, v: &str| waymark::Override { key: k.into(), value: v.into() };
    for (key, value, words) in [
        ("estimator.gyro_range_dps", "100", "robot.max_turn_rate_dps = 120"),
        ("estimator.encoder_speed_limit_ratio", "0.9", "a ratio ≥ 1"),
    ] {
        let e = waymark::load_str(PAPER_LAB_TOML, "lab.toml", &[set(key, value)]).unwrap_err();
        assert!(e.key == key && e.expected.contains(words), "{e}");
    }
    assert!(waymark::load_str(PAPER_LAB_TOML, "lab.toml", &[set("estimator.gyro_range_dps", "120")]).is_ok());
}

#[test]
fn the_command_exits_2_and_writes_nothing() {
    let dir = std::env::temp_dir().join(format!("waymark-bad-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, edited("k1 = 1.0 ", "k1 = -1.0 ")).unwrap();
    let out_dir = dir.join("out");
    let output = Command::new(env!("CARGO_BIN_EXE_waymark"))
        .args(["run", bad.to_str().unwrap(), "--out", out_dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("bad.toml:") && stderr.contains("`controller.k1`"), "{stderr}");
    assert!(!out_dir.exists(), "nothing may be written");
    let flags = Command::new(env!("CARGO_BIN_EXE_waymark")).args(["run", "--bogus"]).output().unwrap();
    assert_eq!(flags.status.code(), Some(2));
    let mode = Command::new(env!("CARGO_BIN_EXE_waymark"))
        .args(["run", "--estimator", "sonar", "--out", out_dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(mode.status.code(), Some(2));
    assert!(!Path::new(&out_dir).exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_adaptive_noise_and_the_recovery_keys_outside_their_ranges() {
    let mode = "mode = \"encoder+imu+hall\"";
    let with = |line: &str| format!("{mode}\n{line}");
    check(mode, &with("adaptive_gain = 2.0"), "estimator.adaptive_gain", "2.0", "[0, 1]");
    check(mode, &with("adaptive_max_scale = 0.5"), "estimator.adaptive_max_scale", "0.5", "[1, 10000]");
    check(
        mode,
        &with("adaptive_initial_heading_scale = 0.9"),
        "estimator.adaptive_initial_heading_scale",
        "0.9",
        "[1, 10000]",
    );
    check(
        mode,
        &with("adaptive_max_innovation_ratio = 1000.0"),
        "estimator.adaptive_max_innovation_ratio",
        "1000.0",
        "[1, 100]",
    );
    check(mode, &with("relocalise_radius_m = -0.2"), "estimator.relocalise_radius_m", "-0.2", "> 0");
}
