//! The estimation suite (`scenarios/estimation/`, issue #8) loads, and the wheel-scale states
//! learn a known common diameter error from the magnets.

use std::path::PathBuf;
use waymark::RunOptions;

fn suite() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/estimation")
}

#[test]
fn every_world_of_the_suite_loads() {
    let mut worlds: Vec<PathBuf> = std::fs::read_dir(suite())
        .expect("the suite's folder")
        .map(|e| e.expect("an entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    worlds.sort();
    // 3 routes × (the base, 34 factor values varied alone, and the gyro at 25 and 50 Hz).
    assert_eq!(worlds.len(), 111);
    for path in worlds {
        waymark::load_file(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
    }
}

#[test]
fn a_one_percent_common_wheel_error_is_learnt_from_the_magnets() {
    // Both wheels 1 % larger than nominal on the 15 m straight, magnets every 1 m: the common
    // scale state is within 0.1 % of the truth after 5 fixes and at the end, and no crossing is
    // rejected.
    for seed in 1..=5 {
        let path = suite().join("straight-common-p1.0pct.toml");
        let mut prepared = waymark::load_file(&path, &[]).expect("loads");
        prepared.scenario.seed = seed;
        let options = RunOptions { trajectory: true, events: true, ..RunOptions::default() };
        let out = waymark::run(&prepared, options);
        let fifth = out
            .events
            .iter()
            .filter(|e| matches!(e.event, waymark::event_line::EventBody::MagnetAccepted { .. }))
            .nth(4)
            .expect("five fixes")
            .t_s;
        let after = out.trajectory.iter().find(|r| r.t_s > fifth).expect("a row after the fifth fix");
        assert!(
            (after.wheel_scale_common_est - 0.01).abs() < 0.001,
            "seed {seed}: k_c {} after 5 fixes",
            after.wheel_scale_common_est
        );
        let last = out.trajectory.last().expect("rows");
        assert!(
            (last.wheel_scale_common_est - 0.01).abs() < 0.001,
            "seed {seed}: k_c {}",
            last.wheel_scale_common_est
        );
        let m = &out.summary.magnets;
        assert_eq!(m.accepted, m.detected, "seed {seed}");
        assert!(m.detected >= 14, "seed {seed}: {m:?}");
        assert!(out.summary.reached_goal, "seed {seed}");
    }
}

/// The straight base world with heavy slip (σ 0.5 over 2 mm: about 20 mm of travel on each
/// wheel a second) from 5 s to `burst_end_s`. With `trust_gyro` the gyro's spike limit is out
/// of reach, so its samples are used throughout: it follows the heading the slip turned, and the
/// slip goes into the along-track position, which no noise model covers.
fn kidnapped(relocalise_after: &str, widen: bool, burst_end_s: f64, trust_gyro: bool) -> waymark::RunOutput {
    let base = std::fs::read_to_string(suite().join("straight-base.toml")).expect("the world");
    let text = format!(
        "{base}\n[[faults]]\nkind = \"slip_burst\"\nstart_s = 5.0\nend_s = {burst_end_s:.1}\nslip_std = 0.5\n"
    );
    let mut o = vec![
        waymark::Override {
            key: "estimator.relocalise_after_rejections".into(),
            value: relocalise_after.into(),
        },
        waymark::Override { key: "estimator.widen_on_rejection".into(), value: widen.to_string() },
    ];
    if trust_gyro {
        o.push(waymark::Override { key: "health.gyro_spike_dps".into(), value: "1000".into() });
    }
    let prepared = waymark::load_str(&text, "kidnapped", &o).unwrap_or_else(|e| panic!("{e}"));
    waymark::run(&prepared, RunOptions { events: true, ..RunOptions::default() })
}

#[test]
fn recovery_re_acquires_the_magnets_after_forced_rejections() {
    use waymark::event_line::EventBody;
    // Five seconds of slip with the gyro trusted: without recovery the filter never comes
    // back, and the goal is missed by decimetres.
    let lost = kidnapped("0", false, 10.0, true);
    assert!(!lost.summary.reached_goal);
    assert!(lost.summary.magnets.accepted <= 4, "{:?}", lost.summary.magnets);
    // With the reset alone (2 rejections): lost at the second isolated rejection, reset at
    // once, slowed, and every crossing after accepted; the goal within the 10 mm.
    let out = kidnapped("2", false, 10.0, true);
    let names: Vec<(f64, &str)> = out
        .events
        .iter()
        .filter_map(|e| {
            let name = match &e.event {
                EventBody::MagnetRejected { .. } => "rejected",
                EventBody::LocalisationLost { rejections: 2, .. } => "lost",
                EventBody::Relocalised { .. } => "relocalised",
                EventBody::MagnetAccepted { .. } => "accepted",
                _ => return None,
            };
            Some((e.t_s, name))
        })
        .collect();
    let lost_at = names.iter().position(|(_, n)| *n == "lost").expect("localisation_lost");
    assert_eq!(names[lost_at - 1].1, "rejected");
    assert_eq!(names[lost_at - 2].1, "rejected");
    assert_eq!(names[lost_at + 1].1, "relocalised");
    assert_eq!(names[lost_at].0, names[lost_at + 1].0, "the reset comes with the loss");
    assert!(names[lost_at + 2..].iter().all(|(_, n)| *n == "accepted"), "{names:?}");
    let slowed = out.events.iter().any(|e| {
        matches!(e.event, EventBody::Slowed { reason: waymark_core::events::SlowReason::LocalisationLost })
    });
    assert!(slowed);
    assert!(out.summary.reached_goal);
    assert!(out.summary.final_position_error_m <= 0.010, "{}", out.summary.final_position_error_m);
}

#[test]
fn widening_takes_the_crossings_a_fast_walking_bias_put_outside_the_gate() {
    use waymark::event_line::EventBody;
    // A gyro bias walking at 0.02 °/s/√s, 7× the filter's model (`u-walk-0.02`, seed 12):
    // without widening some crossings fall outside the gate; with the defaults each widens the
    // filter and is accepted: no crossing is rejected, the estimator is never lost, and the
    // goal is within the 10 mm.
    let run = |widen: bool| {
        let o = [
            waymark::Override { key: "seed".into(), value: "12".into() },
            waymark::Override { key: "estimator.widen_on_rejection".into(), value: widen.to_string() },
        ];
        let prepared =
            waymark::load_file(&suite().join("u-walk-0.02.toml"), &o).unwrap_or_else(|e| panic!("{e}"));
        waymark::run(&prepared, RunOptions { events: true, ..RunOptions::default() })
    };
    let rejected = |out: &waymark::RunOutput| {
        out.events.iter().filter(|e| matches!(e.event, EventBody::MagnetRejected { .. })).count()
    };
    assert!(rejected(&run(false)) > 0, "without widening some crossing is outside the gate");
    let out = run(true);
    let lost = out.events.iter().any(|e| matches!(e.event, EventBody::LocalisationLost { .. }));
    assert_eq!(rejected(&out), 0);
    assert!(!lost);
    let m = out.summary.magnets;
    assert_eq!(m.accepted, m.detected, "{m:?}");
    assert!(out.summary.reached_goal);
    assert!(out.summary.final_position_error_m <= 0.010, "{}", out.summary.final_position_error_m);
}
