//! `waymark sweep` (issue #4): its files, checked against `runs.csv` recomputed here, its layout
//! for modes and swept keys, and its determinism whatever the number of threads.

use std::path::{Path, PathBuf};
use std::process::Command;

fn waymark(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_waymark")).args(args).output().unwrap()
}

fn lab() -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-lab.toml").display().to_string()
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("waymark-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Linear interpolation between order statistics, written out step by step (numpy's default).
fn numpy_percentile(values: &[f64], p: f64) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let rank = p / 100.0 * (v.len() as f64 - 1.0);
    let below = rank.floor();
    let fraction = rank - below;
    let i = below as usize;
    if i + 1 < v.len() {
        v[i] * (1.0 - fraction) + v[i + 1] * fraction
    } else {
        v[i]
    }
}

fn column(csv: &str, name: &str) -> Vec<String> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name}"));
    lines.map(|l| l.split(',').nth(k).unwrap().to_string()).collect()
}

fn numbers(csv: &str, name: &str) -> Vec<f64> {
    column(csv, name).iter().map(|v| v.parse().unwrap()).collect()
}

fn close(a: f64, b: &serde_json::Value) {
    let b = b.as_f64().unwrap();
    assert!((a - b).abs() <= 1e-6, "{a} vs {b}");
}

#[test]
fn sweep_json_agrees_with_runs_csv_and_does_not_depend_on_jobs() {
    let (one, two) = (temp("one"), temp("two"));
    let a = waymark(&["sweep", &lab(), "--runs", "12", "--jobs", "1", "--out", one.to_str().unwrap()]);
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    let b = waymark(&["sweep", &lab(), "--seeds", "1..12", "--jobs", "2", "--out", two.to_str().unwrap()]);
    assert!(b.status.success());
    let read = |d: &Path, f: &str| std::fs::read_to_string(d.join(f)).unwrap();
    assert_eq!(read(&one, "sweep.json"), read(&two, "sweep.json"), "--jobs changed sweep.json");
    assert_eq!(read(&one, "runs.csv"), read(&two, "runs.csv"));
    assert!(one.join("distribution.png").exists() && one.join("distribution.svg").exists());

    let csv = read(&one, "runs.csv");
    let json: serde_json::Value = serde_json::from_str(&read(&one, "sweep.json")).unwrap();
    let seeds: Vec<u64> = column(&csv, "seed").iter().map(|s| s.parse().unwrap()).collect();
    assert_eq!(seeds, (1..=12).collect::<Vec<_>>());
    assert_eq!(json["runs"], 12);
    let rate = |col: &str| column(&csv, col).iter().filter(|v| *v == "true").count() as f64 / 12.0;
    close(rate("arrived"), &json["arrived_rate"]);
    close(rate("reached_goal"), &json["reached_goal_rate"]);
    assert_eq!(json["collisions"], column(&csv, "collided").iter().filter(|v| *v == "true").count());
    for (col, key) in [
        ("final_position_error_m", "final_position_error_m"),
        ("cross_track_rmse_m", "cross_track_rmse_m"),
        ("estimation_rmse_m", "estimation_rmse_m"),
    ] {
        let v = numbers(&csv, col);
        let stats = &json[key];
        close(v.iter().sum::<f64>() / v.len() as f64, &stats["mean"]);
        close(numpy_percentile(&v, 50.0), &stats["p50"]);
        close(numpy_percentile(&v, 95.0), &stats["p95"]);
        close(v.iter().cloned().fold(f64::MIN, f64::max), &stats["max"]);
    }
    // No obstacles: every clearance is null, and so is its figure.
    assert!(column(&csv, "min_clearance_m").iter().all(|v| v.is_empty()));
    assert!(json["min_clearance_m"].is_null());
    let _ = std::fs::remove_dir_all(&one);
    let _ = std::fs::remove_dir_all(&two);
}

#[test]
fn modes_and_swept_keys_make_one_sweep_each() {
    let dir = temp("grid");
    let out = waymark(&[
        "sweep",
        &lab(),
        "--runs",
        "3",
        "--all-modes",
        "--set",
        "sensors.imu.gyro_bias_dps=0,0.1",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for mode in ["encoder", "encoder+imu", "encoder+imu+hall"] {
        for value in ["0", "0.1"] {
            let path = dir.join(mode).join(format!("sensors.imu.gyro_bias_dps={value}")).join("sweep.json");
            let json: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
            assert_eq!(json["estimator"], mode);
            assert_eq!(json["runs"], 3);
        }
    }
    let csv = std::fs::read_to_string(dir.join("runs.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 3 * 2 * 3);
    assert_eq!(column(&csv, "sensors.imu.gyro_bias_dps").iter().filter(|v| *v == "0.1").count(), 9);
    assert_eq!(column(&csv, "mode").iter().filter(|v| *v == "encoder").count(), 6);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_sweep_flags_exit_2() {
    assert_eq!(waymark(&["sweep", &lab(), "--runs", "3", "--seeds", "1..3"]).status.code(), Some(2));
    assert_eq!(waymark(&["sweep", &lab()]).status.code(), Some(2));
    assert_eq!(waymark(&["sweep", &lab(), "--seeds", "5..2"]).status.code(), Some(2));
    assert_eq!(
        waymark(&["sweep", &lab(), "--runs", "2", "--set", "robot.radius_m=0.3,-1"]).status.code(),
        Some(2)
    );
}
