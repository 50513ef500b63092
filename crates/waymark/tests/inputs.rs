//! Inputs bounded by what is physical (issue #14): every case the issue lists is refused with a
//! message naming its key, or runs to a sane end; writes stay inside --out, whole; SIGINT leaves
//! a summary that says so.

mod common;

use common::{fresh, waymark};
use std::path::PathBuf;
use std::process::Command;
use waymark::scenario::PAPER_LAB_TOML;

fn refused(overrides: &[(&str, &str)], key: &str, words: &str) {
    let o: Vec<waymark::Override> = overrides
        .iter()
        .map(|(k, v)| waymark::Override { key: k.to_string(), value: v.to_string() })
        .collect();
    let e = waymark::load_str(PAPER_LAB_TOML, "lab.toml", &o)
        .expect_err(&format!("{overrides:?} must be refused"));
    assert_eq!(e.key, key, "{e}");
    assert!(e.expected.contains(words), "{e}");
    assert!(e.to_string().starts_with("--set "), "a value from a flag is reported at the flag: {e}");
}

#[test]
fn the_cases_that_panicked_hung_or_blew_up_are_refused_with_their_key() {
    refused(&[("route.segments.0.line_m", "1e-6")], "route.segments[0].line_m", "from 0.001");
    refused(&[("route.segments.1.arc_radius_m", "5e-324")], "route.segments[1].arc_radius_m", "denormals");
    refused(&[("sensors.encoders.rate_hz", "1e9")], "sensors.encoders.rate_hz", "control rate");
    refused(&[("sensors.imu.rate_hz", "1e300")], "sensors.imu.rate_hz", "at most 1e12");
    refused(&[("sensors.imu.rate_hz", "1e6")], "sensors.imu.rate_hz", "control rate");
    refused(&[("max_time_s", "1e12")], "max_time_s", "1e9 ticks");
    refused(&[("dt_s", "0.000001"), ("max_time_s", "1e4")], "max_time_s", "1e9 ticks");
    refused(&[("name", "../../x")], "name", "output folder");
    refused(&[("name", "/abs")], "name", "output folder");
    refused(&[("sensors.ultrasonic.max_range_m", "1e9")], "sensors.ultrasonic.max_range_m", "sound in air");
    refused(&[("robot.wheel_diameter_m", "1000")], "robot.wheel_diameter_m", "a wheel");
    refused(&[("route.start.x_m", "1e7")], "route.start.x_m", "20 km");
    refused(&[("sensors.encoders.slip_std", "1e6")], "sensors.encoders.slip_std", "grips");
    refused(&[("sensors.imu.gyro_bias_dps", "1e300")], "sensors.imu.gyro_bias_dps", "at most 1e12");
    refused(&[("sensors.imu.gyro_bias_dps", "1e6")], "sensors.imu.gyro_bias_dps", "a gyro");
    let long_name = "n".repeat(1_000_000);
    refused(&[("name", &format!("\"{long_name}\""))], "name", "1 to 64");
}

#[test]
fn a_speed_floor_above_cruise_is_refused_and_a_slow_route_runs() {
    let text = include_str!("../../../scenarios/paper-obstacles.toml");
    let set = |k: &str, v: &str| waymark::Override { key: k.into(), value: v.into() };
    let e = waymark::load_str(text, "obstacles.toml", &[set("avoidance.min_speed_mps", "0.3")]).unwrap_err();
    assert_eq!(e.key, "avoidance.min_speed_mps");
    // Far-apart obstacles (10 km) within the bounds: the index stays small and the run ends.
    let far =
        format!("{text}\n[[obstacles]]\ncircle = {{ x_m = 9999.0, y_m = -9999.0, radius_m = 500.0 }}\n");
    let prepared = waymark::load_str(&far, "far.toml", &[set("max_time_s", "20")]).unwrap();
    let out = waymark::run(&prepared, waymark::RunOptions::default());
    assert!(out.summary.sim_time_s > 0.0 && out.summary.final_position_error_m.is_finite());
}

#[test]
fn writes_stay_inside_out_whole_and_never_through_a_symlink() {
    let dir = fresh("writes");
    let lab = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-lab.toml");
    let lab = lab.to_str().unwrap();
    // A swept value holding `/..` stays one folder name inside --out.
    let out =
        waymark(&dir, &["--quiet", "sweep", lab, "--runs", "1", "--set", "name=\"a/../../b\"", "--out", "o"]);
    assert_eq!(out.status.code(), Some(2), "a name with `/` is refused");
    let out = waymark(
        &dir,
        &["--quiet", "sweep", lab, "--runs", "1", "--set", "controller.k1=1,1/../../x", "--out", "o"],
    );
    assert_ne!(out.status.code(), Some(0));
    assert!(!dir.join("x").exists() && !dir.parent().unwrap().join("x").exists());
    // A symlink in the output folder is replaced, its target untouched.
    let o = dir.join("run");
    std::fs::create_dir_all(&o).unwrap();
    std::fs::write(dir.join("victim"), "precious").unwrap();
    for name in ["summary.json", "trajectory.csv", "trajectory.png"] {
        std::os::unix::fs::symlink(dir.join("victim"), o.join(name)).unwrap();
    }
    assert!(waymark(&dir, &["--quiet", "run", "--out", "run"]).status.success());
    assert_eq!(std::fs::read_to_string(dir.join("victim")).unwrap(), "precious");
    assert!(!std::fs::symlink_metadata(o.join("summary.json")).unwrap().file_type().is_symlink());
    let leftovers: Vec<_> = std::fs::read_dir(&o)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("partial"))
        .collect();
    assert!(leftovers.is_empty(), "no temporary file is left");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sigint_leaves_no_summary_or_one_that_says_interrupted() {
    let dir = fresh("sigint");
    // A 3.5 km route at a 1 ms step: seconds of work, interrupted after a moment.
    let text = r#"
name = "long"
seed = 1
dt_s = 0.001
max_time_s = 3700.0
[robot]
wheel_base_m = 0.47
wheel_diameter_m = 0.15
max_speed_mps = 1.0
[route]
start = { x_m = 0.0, y_m = 0.0 }
segments = [{ line_m = 3500.0 }]
goal = { x_m = 3500.0, y_m = 0.0 }
cruise_speed_mps = 1.0
accel_mps2 = 0.5
decel_distance_m = 1.0
[sensors.encoders]
ticks_per_rev = 4096
rate_hz = 1000
[sensors.imu]
rate_hz = 1000
[sensors.hall_bar]
rate_hz = 1000
"#;
    std::fs::write(dir.join("long.toml"), text).unwrap();
    for wait_ms in [50u64, 600] {
        let child = Command::new(env!("CARGO_BIN_EXE_waymark"))
            .current_dir(&dir)
            .args(["--quiet", "run", "long.toml", "--out", "o"])
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(wait_ms));
        Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
        let status = child.wait_with_output().unwrap().status;
        let summary = dir.join("o/summary.json");
        if summary.exists() {
            let text = std::fs::read_to_string(&summary).unwrap();
            let json: serde_json::Value = serde_json::from_str(&text).unwrap();
            assert_eq!(json["outcome"], "interrupted", "after {wait_ms} ms");
            assert_eq!(status.code(), Some(130));
        }
        let _ = std::fs::remove_dir_all(dir.join("o"));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn magnets_beyond_the_sixteen_bit_index_are_refused_and_far_ones_change_nothing() {
    let with = |n: usize| {
        let extra: String = (0..n)
            .map(|k| format!("  {{ name = \"Z{k}\", x_m = {:.2}, y_m = 5.0 }},\n", 10.0 + k as f64 * 0.01))
            .collect();
        PAPER_LAB_TOML.replacen("magnets = [\n", &format!("magnets = [\n{extra}"), 1)
    };
    let e = waymark::load_str(&with(65_530), "many.toml", &[]).unwrap_err();
    assert_eq!(e.key, "map.magnets", "{e}");
    // 20,000 mapped magnets far from the route, listed first: the paper's A..H keep their
    // fixes (once, the indices wrapped past 65,535 and heading fixes used the wrong pair).
    let far = waymark::run(
        &waymark::load_str(&with(20_000), "far.toml", &[]).unwrap(),
        waymark::RunOptions::default(),
    );
    let lab = waymark::run(
        &waymark::load_str(PAPER_LAB_TOML, "lab.toml", &[]).unwrap(),
        waymark::RunOptions::default(),
    );
    assert_eq!(far.summary.final_position_error_m, lab.summary.final_position_error_m);
    assert_eq!(far.summary.magnets, lab.summary.magnets);
}
