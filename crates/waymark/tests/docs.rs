//! `docs/scenarios.md` against the one table of defaults: every default the page states is the
//! value a scenario that omits the key gets, and every optional key the loader knows is on it.

use serde_json::Value;
use std::collections::BTreeSet;
use std::path::PathBuf;

/// The (dotted key, stated default) pairs of the page's table that state a value.
fn stated_defaults(page: &str) -> Vec<(String, String)> {
    waymark::scenario::keys::documented_keys(page)
        .unwrap_or_else(|e| panic!("docs/scenarios.md: {e}"))
        .into_iter()
        .filter(|d| d.default != "required" && d.default != "none")
        .map(|d| (d.key, d.default))
        .collect()
}

fn at<'v>(tree: &'v Value, dotted: &str) -> Option<&'v Value> {
    dotted.split('.').try_fold(tree, |v, part| v.get(part))
}

fn same(stated: &Value, actual: &Value) -> bool {
    match (stated, actual) {
        (Value::Number(a), Value::Number(b)) => {
            let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            (a - b).abs() <= 1e-9 * a.abs().max(1.0)
        }
        (Value::Array(a), Value::Array(b)) => a.len() == b.len() && a.iter().zip(b).all(|(x, y)| same(x, y)),
        _ => stated == actual,
    }
}

/// Every leaf key of the defaults (arrays count as leaves).
fn leaves(tree: &Value, prefix: &str, out: &mut BTreeSet<String>) {
    match tree {
        Value::Object(map) => {
            for (k, v) in map {
                let path = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                leaves(v, &path, out);
            }
        }
        _ => {
            out.insert(prefix.to_string());
        }
    }
}

#[test]
fn the_scenario_page_states_every_default_the_loader_gives() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let page = std::fs::read_to_string(root.join("docs/scenarios.md")).unwrap();
    assert_eq!(page, waymark::scenario::keys::SCENARIO_DOCS, "the built-in copy is the page");
    let scenario = waymark::load_str(waymark::scenario::keys::STARTER_TOML, "starter", &[]).unwrap().scenario;
    let defaults = serde_json::to_value(&scenario).unwrap();
    let stated = stated_defaults(&page);
    assert!(stated.len() > 60, "{} defaults stated", stated.len());
    let mut covered = BTreeSet::new();
    for (key, text) in &stated {
        let value: toml::Value = toml::from_str(&format!("v = {text}"))
            .map(|t: toml::Table| t["v"].clone())
            .unwrap_or_else(|e| panic!("`{key}`: default `{text}` is not a TOML value: {e}"));
        let stated_json = serde_json::to_value(value).unwrap();
        if key == "map.magnets" {
            // The starter scenario maps its magnets: the default is the empty map's.
            let empty = serde_json::to_value(waymark::scenario::MapSpec::default()).unwrap();
            assert!(same(&stated_json, &empty["magnets"]), "`map.magnets`: the page says {text}");
            covered.insert(key.clone());
            continue;
        }
        let actual = at(&defaults, key).unwrap_or_else(|| panic!("`{key}` is not a scenario key"));
        assert!(same(&stated_json, actual), "`{key}`: the page says {text}, the loader gives {actual}");
        covered.insert(key.clone());
    }
    // Every key that has a default is on the page (the required ones and the route's are
    // listed by name above the defaults).
    let mut all = BTreeSet::new();
    leaves(&defaults, "", &mut all);
    let required = [
        "name",
        "seed",
        "dt_s",
        "max_time_s",
        "robot.wheel_base_m",
        "robot.wheel_diameter_m",
        "robot.max_speed_mps",
        "sensors.encoders.ticks_per_rev",
        "sensors.encoders.rate_hz",
        "sensors.imu.rate_hz",
        "sensors.hall_bar.rate_hz",
        "obstacles",
    ];
    let missing: Vec<&String> = all
        .iter()
        .filter(|k| !covered.contains(*k) && !required.contains(&k.as_str()) && !k.starts_with("route."))
        .collect();
    assert!(missing.is_empty(), "keys with a default that the page does not state: {missing:?}");
}
