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
