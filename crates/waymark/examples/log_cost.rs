//! Instruction counts of the paper-obstacles loop with and without its bag, for callgrind
//! (`valgrind --tool=callgrind target/release/examples/log_cost [bag|events]`): criterion's
//! times wander by ±20 % on a shared machine, instruction counts do not.

fn main() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-obstacles.toml");
    let prepared = match waymark::load_file(&path, &[]) {
        Ok(p) => p,
        Err(e) => return eprintln!("{e}"),
    };
    let bag = std::env::temp_dir().join(format!("waymark-log-cost-{}", std::process::id()));
    match std::env::args().nth(1).as_deref() {
        Some("bag") => {
            if let Err(e) = waymark::log::run_logged(&prepared, waymark::log::LogFormat::Rosbag2, &bag) {
                eprintln!("{e}");
            }
            let _ = std::fs::remove_dir_all(&bag);
        }
        _ => {
            let options = waymark::RunOptions { events: true, ..waymark::RunOptions::default() };
            let out = waymark::run(&prepared, options);
            println!("{}", out.summary.sim_time_s);
        }
    }
}
