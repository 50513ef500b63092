//! The scenario keys as `docs/scenarios.md` documents them: key, stated default and meaning.
//! `waymark init` writes the meanings beside the defaults, and a test holds the stated defaults
//! to the loader's, so the page is the one place a key is explained.

/// `docs/scenarios.md`, built in.
pub const SCENARIO_DOCS: &str = include_str!("../../../../docs/scenarios.md");

/// A scenario with only the required keys, for a 5.07 m route (2 m, a 90° left arc of
/// r = 1 m, 1.5 m) with five magnets on the straights: what `waymark init` fills in from the
/// defaults, and what the test of this page loads to read them.
pub const STARTER_TOML: &str = r#"
name = "my-route"
seed = 1
dt_s = 0.01
max_time_s = 60.0
[robot]
wheel_base_m = 0.47
wheel_diameter_m = 0.15
max_speed_mps = 1.0
[route]
start = { x_m = 0.0, y_m = 0.0, heading_deg = 0.0 }
segments = [{ line_m = 2.0 }, { arc_radius_m = 1.0, turn_deg = 90.0 }, { line_m = 1.5 }]
goal = { x_m = 3.0, y_m = 2.5 }
cruise_speed_mps = 0.2
accel_mps2 = 0.15
decel_distance_m = 0.2
[map]
magnets = [
  { name = "A", x_m = 0.5, y_m = 0.0 },
  { name = "B", x_m = 1.0, y_m = 0.0 },
  { name = "C", x_m = 1.5, y_m = 0.0 },
  { name = "D", x_m = 3.0, y_m = 1.5 },
  { name = "E", x_m = 3.0, y_m = 2.0 },
]
[sensors.encoders]
ticks_per_rev = 4096
rate_hz = 100
[sensors.imu]
rate_hz = 100
[sensors.hall_bar]
rate_hz = 100
"#;

/// One documented key.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KeyDoc {
    /// The full dotted path (`estimator.hall_along_std_floor_m`; `route.*` for a group).
    pub key: String,
    /// The default as the page states it (a TOML value, `required` or `none`).
    pub default: String,
    /// What the key means.
    pub meaning: String,
}

/// Splits at the commas that are not inside brackets, braces or quotes.
fn split_top_level(text: &str) -> Vec<String> {
    let (mut parts, mut depth, mut quoted, mut current) = (Vec::new(), 0i32, false, String::new());
    for c in text.chars() {
        match c {
            '"' => quoted = !quoted,
            '[' | '{' if !quoted => depth += 1,
            ']' | '}' if !quoted => depth -= 1,
            ',' if depth == 0 && !quoted => {
                parts.push(current.trim().to_string());
                current.clear();
                continue;
            }
            _ => {}
        }
        current.push(c);
    }
    parts.push(current.trim().to_string());
    parts
}

/// Every key of the page's table. In a row the first key is a full dotted path and the keys
/// after it are in the same table; a row with one default per key gives each its own, a row
/// marked `required` or `none` gives that to all.
pub fn documented_keys(page: &str) -> Result<Vec<KeyDoc>, String> {
    let mut docs = Vec::new();
    for line in page.lines().filter(|l| l.starts_with("| `")) {
        let cells: Vec<&str> = line.trim_matches('|').split(" | ").map(str::trim).collect();
        let [keys, default, meaning] = cells[..] else {
            return Err(format!("a row of three cells: {line}"));
        };
        let keys: Vec<&str> = keys.split(", ").map(|k| k.trim_matches('`')).collect();
        let defaults = match default {
            "required" | "none" => vec![default.to_string(); keys.len()],
            _ => split_top_level(default),
        };
        if defaults.len() != keys.len() {
            return Err(format!("one default per key: {line}"));
        }
        let parent = keys[0].rsplit_once('.').map(|(p, _)| p);
        for (i, (key, default)) in keys.iter().zip(defaults).enumerate() {
            let key = match parent {
                Some(parent) if i > 0 => format!("{parent}.{key}"),
                _ => key.to_string(),
            };
            docs.push(KeyDoc { key, default, meaning: meaning.to_string() });
        }
    }
    Ok(docs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_split_into_keys_with_their_defaults() {
        let page = "| `a.b`, `c` | 1, [2, 3] | two keys |\n| `x` | required | |\n";
        let docs = documented_keys(page).unwrap();
        let keys: Vec<(&str, &str)> = docs.iter().map(|d| (d.key.as_str(), d.default.as_str())).collect();
        assert_eq!(keys, [("a.b", "1"), ("a.c", "[2, 3]"), ("x", "required")]);
        assert_eq!(docs[1].meaning, "two keys");
        assert!(documented_keys("| `a`, `b` | 1 | one short |").is_err());
    }
}
