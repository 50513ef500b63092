//! `summary.json`'s `consistency` against the same figures recomputed from `trajectory.csv`'s
//! columns (estimate, truth, the position covariance from its two standard deviations and its
//! x-y term, the true speeds): another implementation, from the written file.

use std::path::Path;
use std::process::Command;

#[test]
fn nees_in_the_summary_is_what_the_trajectory_columns_give() {
    let out = std::env::temp_dir().join(format!("waymark-consistency-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-lab.toml");
    let status = Command::new(env!("CARGO_BIN_EXE_waymark"))
        .args(["--quiet", "run", scenario.to_str().expect("path"), "--out", out.to_str().expect("path")])
        .status()
        .expect("waymark runs");
    assert!(status.success());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary"))
            .expect("JSON");
    let mut csv = csv::Reader::from_path(out.join("trajectory.csv")).expect("trajectory.csv");
    let headers = csv.headers().expect("header").clone();
    let col = |name: &str| headers.iter().position(|h| h == name).expect(name);
    let (mut position, mut heading, mut n) = (0.0, 0.0, 0u32);
    for record in csv.records() {
        let r = record.expect("row");
        let f = |name: &str| -> f64 { r[col(name)].parse().expect(name) };
        if f("true_v_mps").abs() < 0.01 && f("true_omega_dps").abs().to_radians() < 0.01 {
            continue;
        }
        let (ex, ey) = (f("est_x_m") - f("true_x_m"), f("est_y_m") - f("true_y_m"));
        let (sx, sy, pxy) = (f("est_x_std_m"), f("est_y_std_m"), f("est_xy_cov_m2"));
        let (pxx, pyy) = (sx * sx, sy * sy);
        let det = pxx * pyy - pxy * pxy;
        position += (pyy * ex * ex - 2.0 * pxy * ex * ey + pxx * ey * ey) / det;
        let eh = (f("est_heading_deg") - f("true_heading_deg") + 540.0).rem_euclid(360.0) - 180.0;
        heading += (eh / f("est_heading_std_deg")).powi(2);
        n += 1;
    }
    assert!(n > 1000, "{n} moving ticks");
    let c = &summary["consistency"];
    let reported = |k: &str| c[k].as_f64().unwrap_or_else(|| panic!("{k}: {c}"));
    // The columns are rounded to 1e-6 m and 1e-6°: a few per cent at millimetre errors.
    let (p, h) = (position / n as f64, heading / n as f64);
    assert!(
        (reported("nees_position_mean") / p - 1.0).abs() < 0.05,
        "{} vs {p}",
        reported("nees_position_mean")
    );
    assert!(
        (reported("nees_heading_mean") / h - 1.0).abs() < 0.05,
        "{} vs {h}",
        reported("nees_heading_mean")
    );
    // NIS: the mean d² of the accepted fixes in events.jsonl (3 significant digits there).
    let events = std::fs::read_to_string(out.join("events.jsonl")).expect("events");
    let d2: Vec<f64> = events
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).expect("a JSON line"))
        .filter(|e| e["event"] == "magnet_accepted")
        .map(|e| e["mahalanobis2"].as_f64().expect("d²"))
        .collect();
    assert_eq!(d2.len(), 8);
    let nis = d2.iter().sum::<f64>() / d2.len() as f64;
    assert!((reported("nis_mean") / nis - 1.0).abs() < 0.01, "{} vs {nis}", reported("nis_mean"));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_run_whose_noise_the_filter_knows_has_its_nees_inside_the_band() {
    // The paper-lab robot and sensors on the L base world of the estimation suite, and
    // `paper-lab` itself, seeds 1-20 (issue #8's measure): the filter's noise model is that
    // hardware's (slip, gyro, bias walk at or a little above the truth). Issue #8's band for
    // them: mean position NEES in [1, 3] (2 expected) and heading NEES in [0.3, 2] (1
    // expected); wider than a χ² band of independent samples, as a run's ticks are correlated.
    // The L world's bar samples on its own clock, its phase drawn per seed (the suite's
    // `random_clock_phase`); `paper-lab`'s on the ticks. Measured: l-base 1.23 and 0.46 (seeds
    // 21-40: 1.24 and 0.42; 41-60: 1.08 and 0.41), paper-lab 1.45 and 0.47 (21-40: 1.23 and
    // 0.38; 41-60: 1.24 and 0.40; before the chord fit's own lateral R and the 0.2 mm floors,
    // 0.90 and 0.26).
    for world in ["estimation/l-base.toml", "paper-lab.toml"] {
        let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios").join(world);
        let (mut position, mut heading) = (0.0, 0.0);
        for seed in 1..=20u64 {
            let o = [waymark::Override { key: "seed".into(), value: seed.to_string() }];
            let prepared = waymark::load_file(&path, &o).unwrap_or_else(|e| panic!("{e}"));
            let c = waymark::run(&prepared, waymark::RunOptions::default()).summary.consistency;
            position += c.nees_position_mean.expect("moving ticks") / 20.0;
            heading += c.nees_heading_mean.expect("moving ticks") / 20.0;
        }
        assert!((1.0..=3.0).contains(&position), "{world}: position NEES {position}");
        assert!((0.3..=2.0).contains(&heading), "{world}: heading NEES {heading}");
    }
}

#[test]
fn a_gyro_walking_ten_times_the_model_is_not_over_confident_thanks_to_the_walk_prior() {
    // `u-walk-0.02`: a bias walk of 0.02 °/s/√s where the filter's model says 0.003. Its first
    // fixes cannot show the walk (the heading error it leaves grows as t^(3/2)), so a heading
    // scale starting at 1 leaves the filter over-confident for the first third of the run; the
    // prior λ₀ = 30 (`adaptive`) covers it until the fixes have spoken. Issue #8's bound on
    // every world: heading NEES ≤ 2 (1 expected). Measured over seeds 1-10: 1.66 with the
    // prior, 6.20 without (before the chord fit's own lateral R; now 1.50 and 4.97).
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/estimation/u-walk-0.02.toml");
    let heading_nees = |initial: &str| {
        let mut heading = 0.0;
        for seed in 1..=10u64 {
            let o = [
                waymark::Override { key: "seed".into(), value: seed.to_string() },
                waymark::Override {
                    key: "estimator.adaptive_initial_heading_scale".into(),
                    value: initial.into(),
                },
            ];
            let prepared = waymark::load_file(&path, &o).unwrap_or_else(|e| panic!("{e}"));
            let c = waymark::run(&prepared, waymark::RunOptions::default()).summary.consistency;
            heading += c.nees_heading_mean.expect("moving ticks") / 10.0;
        }
        heading
    };
    let with_prior = heading_nees("30");
    let without = heading_nees("1");
    assert!(with_prior <= 2.0, "heading NEES {with_prior} with the prior");
    assert!(without > 2.0, "heading NEES {without} without: the test would not see the prior");
}

/// Mean err²/R of the accepted fixes' lateral offsets over seeds 1-10 of `world`: err the
/// offset less the magnet's true lateral place in the bar's frame (from the true pose of the
/// tick nearest the crossing; the bar on the axle, across the travel), R the fix's (`lateral_std_m`)².
fn lateral_ratio(world: &str) -> (f64, usize) {
    use waymark::event_line::EventBody;
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios").join(world);
    let (mut sum, mut n) = (0.0, 0);
    for seed in 1..=10u64 {
        let o = [waymark::Override { key: "seed".into(), value: seed.to_string() }];
        let prepared = waymark::load_file(&path, &o).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(prepared.scenario.sensors.hall_bar.mount_forward_m, 0.0);
        let options = waymark::RunOptions { trajectory: true, events: true, ..Default::default() };
        let out = waymark::run(&prepared, options);
        for e in &out.events {
            let EventBody::MagnetAccepted {
                magnet: Some(name),
                offset_m: Some(offset),
                lateral_std_m: Some(std),
                ..
            } = &e.event
            else {
                continue;
            };
            let m = prepared.scenario.map.magnets.iter().find(|m| &m.name == name).expect("mapped");
            // The tick nearest the crossing's stamp (the bar's clock is its own).
            let row = out
                .trajectory
                .iter()
                .min_by(|a, b| (a.t_s - e.t_s).abs().total_cmp(&(b.t_s - e.t_s).abs()))
                .expect("ticks");
            let heading = row.true_heading_rad;
            let (dx, dy) = (m.x_m - row.true_x_m, m.y_m - row.true_y_m);
            let lateral = -heading.sin() * dx + heading.cos() * dy;
            sum += ((offset - lateral) / std).powi(2);
            n += 1;
        }
    }
    (sum / n as f64, n)
}

#[test]
fn a_magnet_fixs_lateral_noise_is_what_its_true_errors_show() {
    // The lateral R is the chord fit's own variance (plus a 0.2 mm floor) while the gyro is
    // plausible. Against the truth, err²/R averages 1 for a right R. Measured: 0.85 on
    // `paper-lab` (0.2 m/s, a fit of many samples) and 0.90 on `straight-base` (0.5 m/s), over
    // seeds 1-10; with the centroid's pitch²/(12·n) as a floor under it and 0.5 mm floors, as
    // before 2026-12-22, 0.42 and 0.67: the filter under-confident. The band leaves room for
    // ten seeds of 8 and 15 fixes each.
    for world in ["paper-lab.toml", "estimation/straight-base.toml"] {
        let (ratio, n) = lateral_ratio(world);
        assert!(n >= 80, "{world}: {n} fixes");
        assert!((0.7..=1.4).contains(&ratio), "{world}: mean err²/R {ratio} over {n} fixes");
    }
}
