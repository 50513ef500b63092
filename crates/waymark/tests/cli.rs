//! The command line as a user types it (issue #13): init → check → run arrives; each command
//! owns its default folder and leaves no stale file; --json, --quiet, --help; bad flags exit 2.

mod common;

use common::{fresh, waymark};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn files(dir: &Path) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.insert(p.strip_prefix(dir).unwrap().to_string_lossy().to_string());
            }
        }
    }
    out
}

#[test]
fn init_then_check_then_run_arrives() {
    let dir = fresh("init");
    assert!(waymark(&dir, &["init", "x.toml"]).status.success());
    let text = std::fs::read_to_string(dir.join("x.toml")).unwrap();
    assert!(text.contains("# the least speed while settling on the goal"), "keys are explained");
    assert!(text.contains("stop_tolerance_m = 0.001"), "defaults are written");
    assert_eq!(waymark(&dir, &["init", "x.toml"]).status.code(), Some(2), "never overwrites");
    let check = waymark(&dir, &["check", "x.toml"]);
    assert!(check.status.success(), "{}", String::from_utf8_lossy(&check.stderr));
    let run = waymark(&dir, &["--json", "run", "x.toml"]);
    assert!(run.status.success());
    let summary: serde_json::Value =
        serde_json::from_slice(&run.stdout).expect("--json prints the summary alone");
    assert_eq!(summary["outcome"], "arrived");
    assert_eq!(summary["reached_goal"], true);
    assert!(dir.join("out/my-route/run/summary.json").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn each_command_owns_its_folder_and_leaves_no_stale_file() {
    let dir = fresh("folders");
    let lab = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-obstacles.toml");
    let lab = lab.to_str().unwrap();
    assert!(waymark(&dir, &["--quiet", "run", lab, "--histograms-at", "6"]).status.success());
    let root = dir.join("out/paper-obstacles");
    assert!(root.join("run/histograms.png").exists());
    assert!(waymark(&dir, &["--quiet", "compare", lab]).status.success());
    assert!(waymark(&dir, &["--quiet", "sweep", lab, "--runs", "2"]).status.success());
    let run = files(&root.join("run"));
    let compare = files(&root.join("compare"));
    let sweep = files(&root.join("sweep"));
    assert!(run.contains("summary.json") && compare.contains("encoder/summary.json"));
    assert!(sweep.contains("sweep.json") && sweep.contains("runs.csv"));
    assert!(!run.iter().any(|f| f.starts_with("compare") || f.contains("sweep")), "{run:?}");
    assert!(!compare.contains("sweep.json") && !sweep.contains("summary.json"));
    // A second run without the histograms removes them, and only them; a file of the user's stays.
    std::fs::write(root.join("run/notes.txt"), "mine").unwrap();
    assert!(waymark(&dir, &["--quiet", "run", lab]).status.success());
    let again = files(&root.join("run"));
    let gone: Vec<&String> = run.difference(&again).collect();
    assert_eq!(gone, ["histograms.png", "histograms.svg"]);
    assert!(again.contains("notes.txt"));
    // --out naming a file is bad input, and nothing is written.
    std::fs::write(dir.join("afile"), "x").unwrap();
    let out = waymark(&dir, &["run", "--out", "afile"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("expected a folder"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn help_states_defaults_and_choices_and_bad_flags_exit_2() {
    let dir = fresh("help");
    let run = String::from_utf8(waymark(&dir, &["run", "--help"]).stdout).unwrap();
    assert!(
        run.contains("encoder+imu+hall") && run.contains("[default: the scenario's estimator.mode]"),
        "{run}"
    );
    assert!(run.contains("[default: out/<scenario name>/<command>]"));
    let sweep = String::from_utf8(waymark(&dir, &["sweep", "--help"]).stdout).unwrap();
    assert!(sweep.contains("one of --runs and --seeds is required"), "{sweep}");
    for bad in [
        vec!["sweep", "x.toml"],
        vec!["sweep", "x.toml", "--runs", "0"],
        vec!["sweep", "x.toml", "--runs", "2", "--jobs", "0"],
        vec!["run", "--set", "controller.k1=0,1"],
        vec!["run", "--histograms-at", "nan"],
        vec!["run", "--estimator", "imu"],
    ] {
        let out = waymark(&dir, &bad);
        assert_eq!(out.status.code(), Some(2), "{bad:?}: {}", String::from_utf8_lossy(&out.stderr));
    }
    let list = waymark(&dir, &["run", "--set", "controller.k1=0,1"]);
    assert!(String::from_utf8_lossy(&list.stderr).contains("belong to `waymark sweep`"));
    let word = waymark(&dir, &["run", "--set", "controller.k1=abc", "--out", "o"]);
    assert!(String::from_utf8_lossy(&word.stderr).contains("expected a number"));
    assert!(!dir.join("o").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
