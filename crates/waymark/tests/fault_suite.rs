//! The fault suite `scenarios/faults/` (issue #15) on seeds 1-3: no world collides, each fault
//! above its check's threshold is reported by its own kind, and the faults no check should see
//! (good readings, only late, reordered or slipping) raise no false alarm. `measure.py` runs
//! the same worlds over 100 seeds for `docs/reliability.md`.

use std::path::PathBuf;
use waymark::metrics::Outcome;
use waymark::{load_file, run, Override, RunOptions};
use waymark_core::navigator::health::Fault;

fn suite() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/faults");
    let mut worlds: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    worlds.sort();
    worlds
}

/// What a world's fault must be reported as; `Some(None)`: nothing may be reported.
fn expected(name: &str) -> Option<Option<Fault>> {
    let table = [
        ("encoders-stale", Some(Fault::EncodersStale)),
        ("encoders-frozen", Some(Fault::EncodersFrozen)),
        ("gyro-step-10", Some(Fault::GyroImplausible)),
        ("gyro-spike", Some(Fault::GyroSpike)),
        ("gyro-stuck", Some(Fault::GyroImplausible)),
        ("hall-dead", Some(Fault::HallBarSilent)),
        ("magnet-missed", Some(Fault::MagnetMissed)),
        ("spurious-pattern", Some(Fault::MagnetMissed)),
        ("sonar-nan", Some(Fault::RangeSensorStale)),
        ("sonar-lost", Some(Fault::RangeSensorStale)),
        ("sonar-stuck-one", Some(Fault::RangeSensorStuck)),
        ("late-", None),
        ("out-of-order-", None),
        ("command-delay", None),
        ("slip-burst", None),
        ("sonar-crosstalk", None),
    ];
    table.iter().find(|(prefix, _)| name.starts_with(prefix)).map(|(_, f)| *f)
}

#[test]
fn every_fault_world_ends_without_contact_and_reports_its_fault() {
    let worlds = suite();
    assert!(worlds.len() >= 30, "{} worlds", worlds.len());
    for world in &worlds {
        let name = world.file_stem().unwrap().to_string_lossy().to_string();
        for seed in 1..=3u64 {
            let o = [Override { key: "seed".into(), value: seed.to_string() }];
            let prepared = load_file(world, &o).unwrap_or_else(|e| panic!("{e}"));
            let s = run(&prepared, RunOptions::default()).summary;
            assert!(!s.collided, "{name} seed {seed} collided");
            assert_ne!(s.outcome, Outcome::Collided);
            let kinds: Vec<Fault> = s.faults_detected.iter().map(|f| f.kind).collect();
            match expected(&name) {
                Some(Some(fault)) => assert!(kinds.contains(&fault), "{name} seed {seed}: {kinds:?}"),
                Some(None) => assert!(kinds.is_empty(), "{name} seed {seed}: a false alarm {kinds:?}"),
                None => {}
            }
        }
    }
}

#[test]
fn a_steel_plate_merged_with_a_magnet_is_rejected_as_too_long_and_costs_nothing_else() {
    use waymark::event_line::{EventBody, RejectReason};
    // `spurious-pattern-lab`: sensors 5-6 read a field from 10.0 s to 10.3 s while magnet C
    // passes under the bar at 0.2 m/s. The merged crossing runs from the plate's first pattern
    // to its last, 0.29 s: 58 mm by hand, against the 22 mm of a magnet's (the longest chord of
    // a 12 mm field over sensors 5 mm off its centre: 2·√(12² − 5²) = 21.8 mm, less a step).
    let world = suite().into_iter().find(|w| w.ends_with("spurious-pattern-lab.toml")).unwrap();
    for seed in 1..=3u64 {
        let o = [Override { key: "seed".into(), value: seed.to_string() }];
        let prepared = load_file(&world, &o).unwrap_or_else(|e| panic!("{e}"));
        let out = run(&prepared, RunOptions { events: true, ..RunOptions::default() });
        let rejected: Vec<(RejectReason, Option<f64>, Option<f64>)> = out
            .events
            .iter()
            .filter_map(|e| match e.event {
                EventBody::MagnetRejected { reason, travel_m, extent_m, .. } => {
                    Some((reason, travel_m, extent_m))
                }
                _ => None,
            })
            .collect();
        assert_eq!(rejected.len(), 1, "seed {seed}: {rejected:?}");
        let (reason, travel_m, extent_m) = rejected[0];
        assert_eq!(reason, RejectReason::TooLong);
        let (travel_m, extent_m) = (travel_m.unwrap(), extent_m.unwrap());
        assert!((travel_m - 0.058).abs() <= 0.004, "seed {seed}: travel {travel_m}");
        assert!((extent_m - 0.021).abs() <= 0.003, "seed {seed}: extent {extent_m}");
        // Every other magnet is accepted, and the goal is reached within the 10 mm.
        let s = out.summary;
        assert_eq!(s.magnets.accepted, 7, "seed {seed}: {:?}", s.magnets);
        assert!(
            s.reached_goal && s.final_position_error_m <= 0.010,
            "seed {seed}: {}",
            s.final_position_error_m
        );
    }
}

#[test]
fn a_crossing_at_the_bars_edge_does_not_teach_the_extent_that_rejects_a_whole_one() {
    use waymark::event_line::{EventBody, RejectReason};
    // `paper-obstacles`, seed 649: the first two crossings accepted, A and D, both during
    // detours, fire the bar's outermost sensor (D's lateral σ is the edge's 10 mm), whose chord
    // is shorter than a magnet's. Learnt from them, the extent (9.8 mm) rejected H's whole
    // crossing (19.8 mm) as too long, and the run ended on dead reckoning 64 mm off. No plate
    // lies in that world: every too-long rejection there is a false one.
    let world = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-obstacles.toml");
    let o = [Override { key: "seed".into(), value: "649".into() }];
    let prepared = load_file(&world, &o).unwrap_or_else(|e| panic!("{e}"));
    let out = run(&prepared, RunOptions { events: true, ..RunOptions::default() });
    let too_long = out
        .events
        .iter()
        .filter(|e| matches!(e.event, EventBody::MagnetRejected { reason: RejectReason::TooLong, .. }))
        .count();
    assert_eq!(too_long, 0);
    let s = out.summary;
    assert!(s.reached_goal && s.final_position_error_m <= 0.020, "{}", s.final_position_error_m);
}
