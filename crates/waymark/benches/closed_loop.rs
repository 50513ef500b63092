//! Budgets: one closed-loop tick without obstacles ≤ 1 µs (issue #2); with 12 sonars, VFH+ and
//! obstacles ≥ 250,000 ticks/s (issue #3). A whole run is timed and reported per tick
//! (criterion's throughput, in elements = ticks).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use waymark::scenario::{PAPER_LAB, PAPER_LAB_TOML};
use waymark::{run, Prepared, RunOptions};

/// Times whole runs of `prepared`, reported per tick.
fn bench_run(c: &mut Criterion, what: &str, prepared: &Prepared) {
    let ticks = (run(prepared, RunOptions::default()).summary.sim_time_s / 0.01).round() as u64 + 1;
    let mut group = c.benchmark_group("closed loop");
    group.throughput(Throughput::Elements(ticks));
    group.bench_function(format!("{what}, {ticks} ticks"), |b| {
        b.iter(|| run(prepared, RunOptions::default()))
    });
    group.finish();
}

fn closed_loop(c: &mut Criterion) {
    let lab = waymark::load_str(PAPER_LAB_TOML, PAPER_LAB, &[]).expect("built-in scenario").scenario;
    bench_run(c, "paper-lab run, encoder+imu+hall", &Prepared::new(lab).expect("built-in scenario builds"));
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-obstacles.toml");
    let obstacles = waymark::load_file(&path, &[]).expect("fixture loads").scenario;
    bench_run(c, "paper-obstacles run, sonars + VFH+", &Prepared::new(obstacles).expect("fixture builds"));
}

/// Issue #11: the same paper-obstacles loop with events kept, and with a bag written as well
/// (`run --log`, to a temporary folder); the log may at most double the loop's time.
fn logged_loop(c: &mut Criterion) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-obstacles.toml");
    let prepared = waymark::load_file(&path, &[]).expect("fixture loads");
    let ticks = (run(&prepared, RunOptions::default()).summary.sim_time_s / 0.01).round() as u64 + 1;
    let bag = std::env::temp_dir().join(format!("waymark-bench-bag-{}", std::process::id()));
    let mut group = c.benchmark_group("logging");
    group.throughput(Throughput::Elements(ticks));
    let events = RunOptions { events: true, ..RunOptions::default() };
    group.bench_function("paper-obstacles, events kept", |b| b.iter(|| run(&prepared, events)));
    group.bench_function("paper-obstacles, events and a rosbag2 bag", |b| {
        b.iter(|| {
            waymark::log::run_logged(&prepared, waymark::log::LogFormat::Rosbag2, &bag).expect("bag written")
        })
    });
    group.finish();
    let _ = std::fs::remove_dir_all(&bag);
}

criterion_group!(benches, closed_loop, logged_loop);
criterion_main!(benches);
