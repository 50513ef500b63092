//! Logs (issue #11): a run's bag read by the official Python readers and by rosbags, and
//! `waymark replay` of a bag and of a CSV log reproducing the run's estimate byte for byte.

mod common;

use common::{fresh, waymark};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn obstacles() -> String {
    root().join("scenarios/paper-obstacles.toml").display().to_string()
}

/// The named columns of a CSV file, as text, row by row.
fn columns(path: &Path, names: &[&str]) -> Vec<Vec<String>> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header = reader.headers().unwrap().clone();
    let index: Vec<usize> = names
        .iter()
        .map(|n| header.iter().position(|h| h == *n).unwrap_or_else(|| panic!("no column {n}")))
        .collect();
    reader.records().map(|r| index.iter().map(|&i| r.as_ref().unwrap()[i].to_string()).collect()).collect()
}

const ESTIMATE: &[&str] = &[
    "t_us",
    "mode",
    "est_x_m",
    "est_y_m",
    "est_heading_deg",
    "est_x_std_m",
    "est_y_std_m",
    "est_heading_std_deg",
    "gyro_bias_est_dps",
    "cmd_v_mps",
    "cmd_omega_dps",
];

fn ok(out: &std::process::Output) {
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn replaying_a_bag_and_a_csv_log_reproduces_the_run_byte_for_byte() {
    let dir = fresh("replay");
    let run = waymark(&dir, &["run", &obstacles(), "--out", "run", "--log", "bag", "--quiet"]);
    ok(&run);
    let csv = waymark(
        &dir,
        &["run", &obstacles(), "--out", "run2", "--log", "log.csv", "--log-format", "csv", "--quiet"],
    );
    ok(&csv);
    // The same run gives the same bytes.
    ok(&waymark(&dir, &["run", &obstacles(), "--out", "run3", "--log", "bag3", "--quiet"]));
    for name in ["metadata.yaml", "waymark_0.mcap"] {
        assert!(
            std::fs::read(dir.join("bag").join(name)).unwrap()
                == std::fs::read(dir.join("bag3").join(name)).unwrap()
        );
    }
    // The bag carries its scenario; the CSV log needs one.
    ok(&waymark(&dir, &["replay", "bag", "--out", "from-bag", "--quiet"]));
    ok(&waymark(&dir, &["replay", "log.csv", "--scenario", &obstacles(), "--out", "from-csv", "--quiet"]));
    let original = columns(&dir.join("run/trajectory.csv"), ESTIMATE);
    // The whole run (about 43 s at 100 Hz) with its detours.
    assert!(original.len() > 4000 && original.iter().any(|r| r[1] == "avoiding_steering"));
    assert_eq!(columns(&dir.join("from-bag/trajectory.csv"), ESTIMATE), original);
    assert_eq!(columns(&dir.join("from-csv/trajectory.csv"), ESTIMATE), original);
    // The commands it would have sent are the ones recorded, and the truth errors are the run's.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("from-bag/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["commands"]["v_rms_difference_mps"], 0.0);
    let run_summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["truth"]["estimation"]["rmse_m"], run_summary["estimation"]["rmse_m"]);
    assert_eq!(summary["truth"]["cross_track"]["rmse_m"], run_summary["cross_track"]["rmse_m"]);
    // With another navigator setting the replay differs: it is the navigator, not a copy.
    ok(&waymark(
        &dir,
        &["replay", "bag", "--out", "other", "--set", "estimator.mode=\"encoder\"", "--quiet"],
    ));
    assert_ne!(columns(&dir.join("other/trajectory.csv"), ESTIMATE), original);
}

#[test]
fn logs_that_cannot_be_read_are_bad_input() {
    let dir = fresh("bad-logs");
    std::fs::write(dir.join("junk.csv"), "stamp_us,kind\nnot a number,gyro\n").unwrap();
    std::fs::write(dir.join("junk.mcap"), b"\x89MCAP0\r\n garbage").unwrap();
    std::fs::create_dir_all(dir.join("empty-bag")).unwrap();
    // Two readings 30,000 years apart: refused, not replayed for 10^17 control periods.
    let far = "stamp_us,kind,sensor,left_ticks,right_ticks,yaw_rate_radps,pattern,range_m,x_m,y_m,heading_rad,v_mps,omega_radps\n\
               0,gyro,,,,0.0,,,,,,,\n1000000000000000000,gyro,,,,0.0,,,,,,,\n";
    std::fs::write(dir.join("far.csv"), far).unwrap();
    for log in ["junk.csv", "junk.mcap", "empty-bag", "missing", "far.csv"] {
        let out = waymark(&dir, &["replay", log, "--scenario", &obstacles(), "--out", "o"]);
        assert_eq!(out.status.code(), Some(2), "{log}: {}", String::from_utf8_lossy(&out.stderr));
        assert!(String::from_utf8_lossy(&out.stderr).contains(log), "{log}: the message names the log");
    }
    assert!(!dir.join("o").exists(), "no output for bad input");
    // A bag folder that holds other files is refused before anything runs.
    std::fs::create_dir_all(dir.join("taken")).unwrap();
    std::fs::write(dir.join("taken/notes.txt"), "mine").unwrap();
    let out = waymark(&dir, &["run", "--out", "r", "--log", "taken"]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(dir.join("taken/notes.txt")).unwrap(), "mine");
}

#[test]
fn the_bag_opens_in_the_official_readers_and_rosbags() {
    let dir = fresh("python-readers");
    ok(&waymark(&dir, &["run", &obstacles(), "--out", "run", "--log", "bag", "--quiet"]));
    let script = root().join("ci/read_bag.py");
    let result = std::process::Command::new("python3")
        .arg(&script)
        .arg(dir.join("bag"))
        .arg(dir.join("run/trajectory.csv"))
        .output();
    let mandatory = std::env::var_os("CI").is_some();
    let out = match result {
        Ok(out) => out,
        Err(e) if !mandatory => {
            println!("skipped: python3 cannot be started ({e}); .ci/run installs it");
            return;
        }
        Err(e) => panic!("python3 cannot be started under CI: {e}"),
    };
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    if out.status.code() == Some(3) && !mandatory {
        println!("skipped: {}", text.trim());
        return;
    }
    assert!(out.status.success(), "{text}");
    assert!(text.starts_with("ok: "), "{text}");
}

#[test]
fn a_sweep_logs_its_worst_runs() {
    let dir = fresh("log-worst");
    let lab = root().join("scenarios/paper-lab.toml").display().to_string();
    ok(&waymark(&dir, &["sweep", &lab, "--runs", "4", "--log-worst", "2", "--out", "sweep", "--quiet"]));
    let sweep: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sweep/sweep.json")).unwrap()).unwrap();
    for rank in 0..2 {
        let worst = &sweep["worst"][rank];
        let bag = format!("sweep/logs/seed-{}", worst["seed"]);
        ok(&waymark(&dir, &["replay", &bag, "--out", &format!("replay{rank}"), "--quiet"]));
        let replay: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join(format!("replay{rank}/summary.json"))).unwrap(),
        )
        .unwrap();
        // The final error of the logged run (from its ground truth) is the sweep's figure.
        assert_eq!(replay["truth"]["final_position_error_m"], worst["final_position_error_m"]);
    }
    assert!(!dir.join(format!("sweep/logs/seed-{}", sweep["worst"][2]["seed"])).exists());
}

#[test]
fn the_foxglove_layout_reads_only_topics_the_bag_has() {
    let text = std::fs::read_to_string(root().join("docs/foxglove-layout.json")).unwrap();
    let layout: serde_json::Value = serde_json::from_str(&text).unwrap();
    let topics: Vec<String> = waymark::log::topics::all(12).into_iter().map(|t| t.name).collect();
    let mut referenced = Vec::new();
    fn walk(v: &serde_json::Value, key: &str, out: &mut Vec<String>) {
        match v {
            serde_json::Value::Object(m) => m.iter().for_each(|(k, v)| {
                if k.starts_with('/') {
                    out.push(k.clone());
                }
                walk(v, k, out)
            }),
            serde_json::Value::Array(a) => a.iter().for_each(|v| walk(v, key, out)),
            serde_json::Value::String(s) if (key == "value" || key == "topicToRender") => {
                out.push(s.split('.').next().unwrap().to_string())
            }
            _ => {}
        }
    }
    walk(&layout, "", &mut referenced);
    assert!(referenced.len() > 10);
    for t in referenced {
        assert!(topics.contains(&t), "the layout reads {t}, which no bag has");
    }
}

#[test]
fn trajectory_time_is_exact_at_any_control_period() {
    let overrides = [
        waymark::Override { key: "dt_s".into(), value: "0.0005".into() },
        waymark::Override { key: "max_time_s".into(), value: "0.05".into() },
        waymark::Override { key: "estimator.start_standstill_s".into(), value: "0.05".into() },
    ];
    let prepared = waymark::load_file(&root().join("scenarios/paper-lab.toml"), &overrides).unwrap();
    let options = waymark::RunOptions { trajectory: true, ..waymark::RunOptions::default() };
    let csv = waymark::output::trajectory_csv(&waymark::run(&prepared, options).trajectory);
    let mut reader = csv::Reader::from_reader(csv.as_bytes());
    let header = reader.headers().unwrap().clone();
    assert_eq!(header.iter().take(3).collect::<Vec<_>>(), ["t_s", "t_us", "mode"]);
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 101);
    for (k, r) in rows.iter().enumerate() {
        // Row k is at k·500 µs: its t_s reads back as exactly that decimal.
        assert_eq!(r[1].parse::<u64>().unwrap(), 500 * k as u64);
        assert_eq!(r[0].parse::<f64>().unwrap(), (500 * k) as f64 / 1e6, "row {k}: {}", &r[0]);
        assert_eq!(&r[2], if k < 100 { "calibrating" } else { "tracking" }, "row {k}");
    }
    assert_eq!(&rows[1][0], "0.0005");
}

#[test]
fn the_attached_scenario_is_the_one_that_ran() {
    // --estimator, --seed and --set reach the attachment, so the replay needs nothing else.
    let dir = fresh("attached");
    let args = [
        "run",
        "--estimator",
        "encoder",
        "--seed",
        "7",
        "--set",
        "controller.k1=2.0",
        "--out",
        "run",
        "--log",
        "bag",
        "--quiet",
    ];
    ok(&waymark(&dir, &args));
    ok(&waymark(&dir, &["replay", "bag", "--out", "replay", "--quiet"]));
    assert_eq!(
        columns(&dir.join("replay/trajectory.csv"), ESTIMATE),
        columns(&dir.join("run/trajectory.csv"), ESTIMATE)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("replay/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["estimator"], "encoder");
}
