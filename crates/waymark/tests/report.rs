//! `report.html` in headless Chromium, with the network off: pointed at two moments
//! (`#t=`), the state it draws equals `trajectory.csv` at the frame it shows. Without Chromium
//! the test prints why it skips; with `CI` set it is mandatory (`.ci/run` installs Debian's
//! `chromium`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn chromium() -> Option<PathBuf> {
    let candidates = [std::env::var("WAYMARK_CHROMIUM").ok(), Some("/usr/bin/chromium".into())];
    candidates.into_iter().flatten().map(PathBuf::from).find(|p| p.exists())
}

/// The page's DOM after its scripts ran, from Chromium with every network path closed.
fn dump_dom(browser: &Path, url: &str, profile: &Path) -> String {
    let mut child = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--host-resolver-rules=MAP * ~NOTFOUND",
            "--proxy-server=127.0.0.1:9",
            &format!("--user-data-dir={}", profile.display()),
            "--dump-dom",
            url,
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("chromium starts");
    // Read as it comes: the DOM is larger than a pipe holds.
    let mut stdout = child.stdout.take().expect("stdout");
    let reader = std::thread::spawn(move || {
        let mut dom = String::new();
        std::io::Read::read_to_string(&mut stdout, &mut dom).map(|_| dom)
    });
    let deadline = Instant::now() + Duration::from_secs(90);
    while child.try_wait().expect("waits").is_none() {
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("chromium did not finish within 90 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    reader.join().expect("reader").expect("UTF-8 DOM")
}

/// The `data-*` attributes of the element with id `state`.
fn state_of(dom: &str) -> BTreeMap<String, String> {
    let start = dom.find("<output id=\"state\"").expect("the page has its #state");
    let tag = &dom[start..start + dom[start..].find('>').expect("tag ends")];
    let mut attributes = BTreeMap::new();
    let mut rest = tag;
    while let Some(i) = rest.find(" data-") {
        rest = &rest[i + 6..];
        let eq = rest.find("=\"").expect("attribute value");
        let name = rest[..eq].to_string();
        let end = rest[eq + 2..].find('"').expect("value ends");
        attributes.insert(name, rest[eq + 2..eq + 2 + end].to_string());
        rest = &rest[eq + 2 + end..];
    }
    attributes
}

#[test]
fn the_report_shows_the_run_at_the_moment_its_url_names() {
    let Some(browser) = chromium() else {
        assert!(std::env::var_os("CI").is_none(), "CI is set, and Chromium is missing (.ci/run installs it)");
        eprintln!("skipped: no Chromium (/usr/bin/chromium or WAYMARK_CHROMIUM); `apt-get install chromium` to run it");
        return;
    };
    let tmp = std::env::temp_dir().join(format!("waymark-report-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    let out = tmp.join("run");
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-obstacles.toml");
    let status = Command::new(env!("CARGO_BIN_EXE_waymark"))
        .args(["run", scenario.to_str().expect("path"), "--out", out.to_str().expect("path"), "--quiet"])
        .status()
        .expect("waymark runs");
    assert!(status.success());
    let page = std::fs::read_to_string(out.join("report.html")).expect("report.html");
    assert!(page.len() < 5_000_000, "report.html is {} bytes", page.len());
    assert!(page.contains("default-src 'none'"), "the page forbids every fetch");
    for (i, _) in page.match_indices("://") {
        let i = page[..i].rfind(|c: char| !c.is_ascii_alphanumeric()).map_or(0, |k| k + 1);
        let near = &page[i..(i + 40).min(page.len())];
        assert!(near.starts_with("http://www.w3.org/"), "only XML namespaces, not a URL to load: {near}");
    }

    let mut csv = csv::Reader::from_path(out.join("trajectory.csv")).expect("trajectory.csv");
    let headers = csv.headers().expect("header").clone();
    let column = |name: &str| headers.iter().position(|h| h == name).expect(name);
    let rows: BTreeMap<u64, csv::StringRecord> = csv
        .records()
        .map(|r| r.expect("row"))
        .map(|r| (r[column("t_us")].parse().expect("t_us"), r))
        .collect();
    let number = |r: &csv::StringRecord, name: &str| -> f64 { r[column(name)].parse().expect(name) };

    for t in [12.3, 40.05] {
        let url = format!("file://{}#t={t}", out.join("report.html").display());
        let state = state_of(&dump_dom(&browser, &url, &tmp.join(format!("profile-{t}"))));
        let shown_s: f64 = state["t"].parse().expect("data-t");
        // Frames every 0.1 s: the nearest is within half of that.
        assert!((shown_s - t).abs() <= 0.05 + 1e-9, "asked {t} s, shown {shown_s} s");
        let row = &rows[&((shown_s * 1e6).round() as u64)];
        let value =
            |k: &str| -> f64 { state[k].parse().unwrap_or_else(|_| panic!("data-{k} = {}", state[k])) };
        for (attribute, column_name, tolerance) in [
            ("truth-x", "true_x_m", 0.6e-4),
            ("truth-y", "true_y_m", 0.6e-4),
            ("est-x", "est_x_m", 0.6e-4),
            ("est-y", "est_y_m", 0.6e-4),
        ] {
            let expected = number(row, column_name);
            assert!(
                (value(attribute) - expected).abs() <= tolerance,
                "t = {shown_s}: {attribute} {} vs {expected}",
                state[attribute]
            );
        }
        let heading_deg = number(row, "true_heading_deg");
        let difference = (value("truth-heading") - heading_deg + 540.0).rem_euclid(360.0) - 180.0;
        assert!(
            difference.abs() <= 0.006,
            "t = {shown_s}: heading {} vs {heading_deg}",
            state["truth-heading"]
        );
        assert_eq!(state["mode"], &row[column("mode")], "t = {shown_s}");
        assert_eq!(state["ranges"].split(' ').count(), 12, "one range a sonar");
    }
    let _ = std::fs::remove_dir_all(&tmp);
}
