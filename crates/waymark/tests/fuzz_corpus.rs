//! Replays every committed fuzz input (`fuzz/corpus/<target>/`, the minimised corpora, and
//! `fuzz/regressions/<target>/`, each crash found, kept after its fix) through the targets'
//! bodies in `waymark::fuzz`: no fuzzing toolchain needed, and a fixed crash stays fixed.

use std::path::PathBuf;

fn inputs(target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fuzz");
    let mut out = Vec::new();
    for folder in ["corpus", "regressions"] {
        let Ok(entries) = std::fs::read_dir(root.join(folder).join(target)) else { continue };
        let mut paths: Vec<PathBuf> = entries.map(|e| e.unwrap().path()).collect();
        paths.sort();
        out.extend(paths.into_iter().map(|p| {
            let bytes = std::fs::read(&p).unwrap();
            (p, bytes)
        }));
    }
    out
}

fn replay(target: &str, body: fn(&[u8])) {
    let inputs = inputs(target);
    assert!(!inputs.is_empty(), "no committed inputs for {target}");
    for (path, bytes) in &inputs {
        let result = std::panic::catch_unwind(|| body(bytes));
        assert!(result.is_ok(), "{target}: {} fails", path.display());
    }
    println!("{target}: {} inputs replayed", inputs.len());
}

#[test]
fn loader_corpus() {
    replay("loader", waymark::fuzz::loader);
}

#[test]
fn hall_decoder_corpus() {
    replay("hall_decoder", waymark::fuzz::hall_decoder);
}

#[test]
fn navigator_corpus() {
    replay("navigator", waymark::fuzz::navigator);
}

#[test]
fn log_reader_corpus() {
    replay("log_reader", waymark::fuzz::log_reader);
}
