fn main() {
    let text = waymark::scenario::PAPER_LAB_TOML;
    let s = waymark::load_str(text, "lab", &[]).unwrap();
    for mode in waymark_core::navigator::EstimatorMode::ALL {
        let p = waymark::Prepared::new(s.clone()).unwrap().with_mode(mode);
        let out = waymark::run(&p, waymark::RunOptions { trajectory: true, events: true });
        print!("{}", waymark::output::summary_json(&out.summary));
        if mode.uses_hall() {
            std::fs::write("/tmp/traj.csv", waymark::output::trajectory_csv(&out.trajectory)).unwrap();
            std::fs::write("/tmp/events.jsonl", waymark::output::events_jsonl(&out.events)).unwrap();
        }
    }
}
