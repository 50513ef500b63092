//! The shared fixtures load unchanged, and the repository's copies are the same files.

use std::path::PathBuf;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn repository_scenarios_load() {
    for name in ["paper-lab.toml", "paper-obstacles.toml"] {
        let path = repo().join("scenarios").join(name);
        // Loading checks and builds: a built scenario builds again the same from its parts.
        let prepared = waymark::load_file(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
        waymark::Prepared::new(prepared.scenario).unwrap();
    }
}

#[test]
fn shared_fixtures_are_the_repository_copies() {
    let shared = repo().join("../shared/fixtures/scenarios");
    if !shared.exists() {
        eprintln!("no ../shared beside the repository: nothing to compare");
        return;
    }
    for name in ["paper-lab.toml", "paper-obstacles.toml"] {
        let theirs = std::fs::read(shared.join(name)).unwrap();
        let ours = std::fs::read(repo().join("scenarios").join(name)).unwrap();
        assert_eq!(theirs, ours, "{name} differs from the shared fixture");
        waymark::load_file(&shared.join(name), &[]).unwrap_or_else(|e| panic!("{e}"));
    }
}
