//! Where a run's excess detour comes from: `excess_trace SCENARIO TRAJECTORY_CSV` prints, for
//! every tick whose excess is within 2 cm of the run's maximum (and every 50th tick), the time,
//! the route point s, the signed cross-track distance, the envelope D there and the excess.
//! A diagnostic for tuning avoidance (`docs/avoidance.md`), not an output of the tool.

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let (Some(scenario), Some(csv_path)) = (args.next(), args.next()) else {
        anyhow::bail!("usage: excess_trace SCENARIO TRAJECTORY_CSV");
    };
    let prepared = waymark::load_file(std::path::Path::new(&scenario), &[])?;
    let excess = prepared.excess.as_ref().ok_or_else(|| anyhow::anyhow!("no obstacles"))?;
    let route = &prepared.route;
    let mut reader = csv::Reader::from_path(&csv_path)?;
    let headers = reader.headers()?.clone();
    let col = |name: &str| headers.iter().position(|h| h == name).ok_or_else(|| anyhow::anyhow!("no {name}"));
    let (t, x, y, mode) = (col("t_s")?, col("true_x_m")?, col("true_y_m")?, col("mode")?);
    let (heading, v) = (col("true_heading_deg")?, col("true_v_mps")?);
    let radius = prepared.navigator.avoidance.vfh.robot_radius_m;
    let mut least = (f64::INFINITY, String::new());
    let safety = prepared.navigator.avoidance.vfh.safety_distance_m;
    let mut fastest_near = 0.0f64;
    let mut rows = Vec::new();
    let mut last_s = 0.0;
    for record in reader.records() {
        let r = record?;
        let p = waymark_core::geometry::Point::new(r[x].parse()?, r[y].parse()?);
        let projection = route.project(p, (last_s - 0.5f64).max(0.0), last_s + 0.5);
        last_s = projection.s_m;
        let clearance = prepared.world.distance(p, 5.0) - radius;
        if clearance < safety {
            fastest_near = fastest_near.max(r[v].parse::<f64>()?.abs());
        }
        if clearance < least.0 {
            least = (
                clearance,
                format!(
                    "t={} {} x={} y={} heading={} v={}",
                    &r[t], &r[mode], &r[x], &r[y], &r[heading], &r[v]
                ),
            );
        }
        let c = projection.lateral_m;
        let bound = excess.bound(projection.s_m, c);
        rows.push((
            r[t].to_string(),
            r[mode].to_string(),
            projection.s_m,
            c,
            bound,
            excess.excess(projection.s_m, c),
        ));
    }
    let worst = rows.iter().filter_map(|r| r.5).fold(f64::NEG_INFINITY, f64::max);
    for (i, (t, mode, s, c, bound, e)) in rows.iter().enumerate() {
        if e.is_some_and(|e| e > worst - 0.02) || i % 50 == 0 {
            println!("{t} {mode} s={s:.3} c={c:.3} D={bound:.3} excess={e:?}");
        }
    }
    println!("max {worst:.3}");
    println!("least clearance {:.3} at {}", least.0, least.1);
    println!("fastest within the safety distance {fastest_near:.3} m/s");
    Ok(())
}
