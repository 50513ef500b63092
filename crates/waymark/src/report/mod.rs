//! `report.html`: one self-contained page for a run, a compare or a sweep. It holds the
//! summaries, the plots (the SVGs inline) and, for a run, an animation of the run with a time
//! slider: footprint and heading, sonar cones with their ranges, VFH+'s grid, target and chosen
//! direction, the magnets and their fixes, the route, truth and estimate.
//!
//! The page loads nothing: its Content-Security-Policy forbids every fetch, and the data, the
//! style and the script are in the file. `report.html#t=12.3` shows the frame nearest 12.3 s
//! (the script's `#state` element holds that frame's figures), so a headless browser can be
//! pointed at a moment. Frames are taken every [`frame_period_us`], so the page stays small
//! however long the run (paper-obstacles: about 1 MB).

pub mod frames;

use crate::plots::marks::Crossing;
use crate::scenario::Prepared;
use frames::Frame;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;
use waymark_core::angle::rad_to_deg;

const STYLE: &str = include_str!("page/report.css");
const SCRIPT: &str = include_str!("page/report.js");

/// Frames in an animation at the most.
pub const MAX_FRAMES: u64 = 3_000;

/// The animation's frame period for a run of at most `max_time_s`: 0.1 s, or longer so that
/// there are no more than [`MAX_FRAMES`].
pub fn frame_period_us(max_time_s: f64) -> u64 {
    let duration_us = (max_time_s * 1e6).max(0.0) as u64;
    duration_us.div_ceil(MAX_FRAMES).max(100_000)
}

/// A plot shown on the page.
pub struct Plot {
    pub caption: String,
    pub svg: String,
}

/// What the animation draws besides the frames.
#[derive(Clone, Debug, Serialize)]
pub struct PageScene {
    pub route: Vec<[f64; 2]>,
    pub magnets: Vec<PageMagnet>,
    pub obstacles: Vec<Vec<[f64; 2]>>,
    pub robot_radius_m: f64,
    pub sonar_angles_deg: Vec<f64>,
    pub sonar_mount_radius_m: f64,
    pub beam_width_deg: f64,
    pub min_range_m: f64,
    pub max_range_m: f64,
    pub cell_m: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct PageMagnet {
    pub name: String,
    pub x_m: f64,
    pub y_m: f64,
}

impl PageScene {
    pub fn of(prepared: &Prepared) -> Self {
        let route = crate::plots::route_points(&prepared.route).into_iter().map(|(x, y)| [x, y]).collect();
        let scene = crate::plots::Scene::of(prepared);
        let magnets =
            scene.magnets.into_iter().map(|(name, p)| PageMagnet { name, x_m: p.x_m, y_m: p.y_m }).collect();
        let obstacles =
            scene.obstacles.into_iter().map(|o| o.into_iter().map(|(x, y)| [x, y]).collect()).collect();
        let sonar = &prepared.sonar;
        Self {
            route,
            magnets,
            obstacles,
            robot_radius_m: prepared.scenario.robot.radius_m,
            sonar_angles_deg: sonar.angles_rad.iter().map(|&a| rad_to_deg(a)).collect(),
            sonar_mount_radius_m: sonar.mount_radius_m,
            beam_width_deg: rad_to_deg(sonar.beam_width_rad),
            min_range_m: sonar.min_range_m,
            max_range_m: sonar.max_range_m,
            cell_m: prepared.navigator.avoidance.vfh.cell_m,
        }
    }
}

/// A run's animation.
#[derive(Clone, Debug, Serialize)]
pub struct Animation {
    pub scene: PageScene,
    pub frame_period_s: f64,
    pub frames: Vec<Frame>,
}

/// One page.
pub struct Report {
    pub title: String,
    pub subtitle: String,
    /// (heading, summary.json or sweep.json as a value), one a run or combination.
    pub summaries: Vec<(String, serde_json::Value)>,
    pub plots: Vec<Plot>,
    pub animation: Option<Animation>,
    pub crossings: Vec<Crossing>,
}

/// The plots `dir` holds among `stems` ((file stem, caption)), in that order.
pub fn plots_in(dir: &Path, stems: &[(&str, &str)]) -> Vec<Plot> {
    stems
        .iter()
        .filter_map(|(stem, caption)| {
            let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).ok()?;
            Some(Plot { caption: (*caption).to_string(), svg: strip_prolog(&svg).to_string() })
        })
        .collect()
}

fn strip_prolog(svg: &str) -> &str {
    svg.find("<svg").map_or(svg, |i| &svg[i..])
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// The rows of a summary table: every leaf of `value`, its key path joined with dots.
fn leaves(prefix: &str, value: &serde_json::Value, out: &mut Vec<(String, String)>) {
    match value {
        serde_json::Value::Object(map) => {
            for (k, v) in map {
                let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                leaves(&key, v, out);
            }
        }
        serde_json::Value::Array(items) if items.iter().all(|i| !i.is_object()) => {
            out.push((prefix.to_string(), value.to_string()))
        }
        serde_json::Value::Array(items) => {
            for (k, v) in items.iter().enumerate() {
                leaves(&format!("{prefix}[{k}]"), v, out);
            }
        }
        serde_json::Value::String(s) => out.push((prefix.to_string(), s.clone())),
        other => out.push((prefix.to_string(), other.to_string())),
    }
}

/// One summary as a two-column table; several side by side, a column each (the keys of all,
/// in the order they first appear), so that a compare or a sweep reads across.
fn summary_tables(report: &Report) -> String {
    let tables: Vec<(String, Vec<(String, String)>)> = report
        .summaries
        .iter()
        .map(|(heading, value)| {
            let mut rows = Vec::new();
            leaves("", value, &mut rows);
            (heading.clone(), rows)
        })
        .collect();
    let mut html = String::new();
    if let [(heading, rows)] = tables.as_slice() {
        let _ = write!(html, "<h3>{}</h3><div class=\"columns\"><table class=\"summary\">", escape(heading));
        for (k, v) in rows {
            let _ = write!(html, "<tr><td>{}</td><td class=\"v\">{}</td></tr>", escape(k), escape(v));
        }
        html.push_str("</table></div>");
        return html;
    }
    // A key one table lacks goes after the key it follows in the table that has it.
    let mut keys: Vec<&str> = Vec::new();
    for (_, rows) in &tables {
        let mut at = 0;
        for (k, _) in rows {
            match keys.iter().position(|known| known == k) {
                Some(i) => at = i + 1,
                None => {
                    keys.insert(at, k);
                    at += 1;
                }
            }
        }
    }
    html.push_str("<div class=\"wide\"><table class=\"summary\"><tr><th></th>");
    for (heading, _) in &tables {
        let _ = write!(html, "<th>{}</th>", escape(heading));
    }
    html.push_str("</tr>");
    for key in keys {
        let _ = write!(html, "<tr><td>{}</td>", escape(key));
        for (_, rows) in &tables {
            let value = rows.iter().find(|(k, _)| k == key).map_or("", |(_, v)| v.as_str());
            let _ = write!(html, "<td class=\"v\">{}</td>", escape(value));
        }
        html.push_str("</tr>");
    }
    html.push_str("</table></div>");
    html
}

const ANIMATION: &str = r#"<h2>Animation</h2>
<p class="legend"><span><i class="swatch" style="background:#0072b2"></i>truth, footprint, chosen direction</span><span><i class="swatch" style="background:#d55e00"></i>estimate (dashed)</span><span><i class="swatch" style="background:#cc79a7"></i>VFH+ grid, target (dashed)</span><span><i class="swatch" style="background:#56b4e9"></i>sonar cones to their ranges</span><span><i class="swatch" style="background:#e69f00"></i>magnets (ringed once fixed)</span></p>
<div id="animation"><canvas id="scene" width="1000" height="640"></canvas>
<div id="controls"><button id="play" type="button">play</button><input id="time" type="range" min="0" value="0" step="1"><span id="time-label"></span></div>
<output id="state"></output></div>"#;

/// The page as HTML text.
pub fn html(report: &Report) -> String {
    #[derive(Serialize)]
    struct Data<'a> {
        animation: &'a Option<Animation>,
        crossings: &'a [Crossing],
    }
    let data = Data { animation: &report.animation, crossings: &report.crossings };
    // Inside <script>, "</" would end the element: JSON allows "<\/" for it.
    let json = serde_json::to_string(&data).unwrap_or_else(|_| "{}".into()).replace("</", "<\\/");
    let mut html = String::with_capacity(json.len() + 200_000);
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:\">\
         <title>{title}</title><style>{STYLE}</style></head><body>\n<h1>{title}</h1><p class=\"sub\">{sub}</p>\n",
        title = escape(&report.title),
        sub = escape(&report.subtitle)
    );
    if report.animation.is_some() {
        html.push_str(ANIMATION);
    }
    html.push_str("\n<h2>Summary</h2>");
    html.push_str(&summary_tables(report));
    if !report.plots.is_empty() {
        html.push_str("\n<h2>Plots</h2>");
    }
    for plot in &report.plots {
        let _ =
            write!(html, "\n<figure>{}<figcaption>{}</figcaption></figure>", plot.svg, escape(&plot.caption));
    }
    let _ = write!(
        html,
        "\n<script type=\"application/json\" id=\"waymark-data\">{json}</script>\n<script>{SCRIPT}</script>\n</body></html>\n"
    );
    html
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_page_escapes_text_and_cannot_end_its_data_early() {
        let report = Report {
            title: "a <b> & c".into(),
            subtitle: String::new(),
            summaries: vec![("run".into(), serde_json::json!({"name": "</script><p>", "n": 1}))],
            plots: Vec::new(),
            animation: None,
            crossings: vec![Crossing { t_s: 1.0, accepted: true, magnet: Some("</script>".into()) }],
        };
        let page = html(&report);
        assert!(page.contains("<title>a &lt;b&gt; &amp; c</title>"));
        assert_eq!(page.matches("</script>").count(), 2, "only the two elements' own ends");
        assert!(page.contains("default-src 'none'"));
    }

    #[test]
    fn several_summaries_read_across_a_column_each() {
        let report = Report {
            title: "t".into(),
            subtitle: String::new(),
            summaries: vec![
                ("a".into(), serde_json::json!({"x": 1, "y": {"z": 2}})),
                ("b".into(), serde_json::json!({"x": 3, "v": 5, "w": 4})),
            ],
            plots: Vec::new(),
            animation: None,
            crossings: Vec::new(),
        };
        let page = html(&report);
        assert!(page.contains("<tr><th></th><th>a</th><th>b</th></tr>"));
        assert!(page.contains("<tr><td>x</td><td class=\"v\">1</td><td class=\"v\">3</td></tr>"));
        assert!(page.contains("<tr><td>y.z</td><td class=\"v\">2</td><td class=\"v\"></td></tr>"));
        assert!(page.contains("<tr><td>w</td><td class=\"v\"></td><td class=\"v\">4</td></tr>"));
        // b's keys (in serde_json's sorted order v, w, x) missing from a go before the x they
        // precede in b; a's y.z stays after x.
        let at = |k: &str| page.find(&format!("<tr><td>{k}</td>")).expect(k);
        assert!(at("v") < at("w") && at("w") < at("x") && at("x") < at("y.z"), "{page}");
    }

    #[test]
    fn long_runs_get_longer_frame_periods_and_never_more_than_the_cap() {
        assert_eq!(frame_period_us(60.0), 100_000);
        assert_eq!(frame_period_us(3600.0), 1_200_000);
        assert!(3600e6 / frame_period_us(3600.0) as f64 <= MAX_FRAMES as f64);
    }
}
