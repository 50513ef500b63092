//! Budget (issue #2): one closed-loop simulation tick without obstacles ≤ 1 µs. The whole
//! paper-lab run is timed and reported per tick (criterion's throughput, in elements = ticks).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use waymark::scenario::{PAPER_LAB, PAPER_LAB_TOML};
use waymark::{run, Prepared, RunOptions};

fn closed_loop(c: &mut Criterion) {
    let scenario = waymark::load_str(PAPER_LAB_TOML, PAPER_LAB, &[]).expect("built-in scenario");
    let prepared = Prepared::new(scenario).expect("built-in scenario builds");
    let ticks = (run(&prepared, RunOptions::default()).summary.sim_time_s / 0.01).round() as u64 + 1;
    let mut group = c.benchmark_group("closed loop");
    group.throughput(Throughput::Elements(ticks));
    group.bench_function(format!("paper-lab run, {ticks} ticks, encoder+imu+hall"), |b| {
        b.iter(|| run(&prepared, RunOptions::default()))
    });
    group.finish();
}

/// Budget (issue #3): one closed-loop tick with 12 sonars, VFH+ and obstacles ≥ 250,000 ticks/s.
fn closed_loop_obstacles(c: &mut Criterion) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-obstacles.toml");
    let scenario = waymark::load_file(&path, &[]).expect("fixture loads");
    let prepared = Prepared::new(scenario).expect("fixture builds");
    let ticks = (run(&prepared, RunOptions::default()).summary.sim_time_s / 0.01).round() as u64 + 1;
    let mut group = c.benchmark_group("closed loop");
    group.throughput(Throughput::Elements(ticks));
    group.bench_function(format!("paper-obstacles run, {ticks} ticks, sonars + VFH+"), |b| {
        b.iter(|| run(&prepared, RunOptions::default()))
    });
    group.finish();
}

criterion_group!(benches, closed_loop, closed_loop_obstacles);
criterion_main!(benches);
