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

criterion_group!(benches, closed_loop);
criterion_main!(benches);
