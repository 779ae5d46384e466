//! The report as a person sees it: `report.html` rendered by headless
//! Chromium (Debian's `chromium`; `.ci/run` installs it) gives a picture
//! that is not blank, and the page logs nothing to the console. Skipped
//! when no Chromium is at hand, unless `TSFUZZY_REQUIRE_CHROMIUM=1`.

use std::path::{Path, PathBuf};
use std::process::Command;
use tsfuzzy::{Scenario, Setup};

fn chromium() -> Option<String> {
    if let Ok(c) = std::env::var("TSFUZZY_CHROMIUM") {
        return Some(c);
    }
    ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|c| {
            Command::new(c)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        })
        .map(String::from)
}

fn required() -> bool {
    std::env::var("TSFUZZY_REQUIRE_CHROMIUM").is_ok_and(|v| !v.is_empty() && v != "0")
}

/// Renders `page` to a PNG; returns the picture's path and what the
/// browser logged.
fn render(browser: &str, page: &Path, out: &Path) -> (PathBuf, String) {
    let shot = out.join("report.png");
    let o = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--window-size=1200,2400",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!("--screenshot={}", shot.display()))
        .arg(format!("file://{}", page.display()))
        .output()
        .expect("chromium runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    (shot, String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn the_report_renders_in_a_real_browser_without_console_errors() {
    let Some(browser) = chromium() else {
        assert!(
            !required(),
            "TSFUZZY_REQUIRE_CHROMIUM is set but no chromium was found"
        );
        eprintln!("skipped: no chromium (apt-get install chromium)");
        return;
    };
    let dir = std::env::temp_dir().join(format!("tsfuzzy-browser-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut sc = Scenario::paper();
    sc.simulation.duration = 2.0;
    tsfuzzy_lab::run_to_dir(&Setup::new(&sc).unwrap(), &dir).unwrap();
    let page = tsfuzzy_lab::report_run(&dir).unwrap();
    let (shot, log) = render(&browser, &page.canonicalize().unwrap(), &dir);
    // the page logged nothing (a console message is a script error or worse)
    let console: Vec<&str> = log.lines().filter(|l| l.contains(":CONSOLE")).collect();
    assert!(console.is_empty(), "console: {console:?}");
    // the picture holds the page: many colours, a good share not white
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&shot).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let px = info.color_type.samples();
    let pixels: Vec<&[u8]> = buf[..info.buffer_size()].chunks(px).collect();
    let ink = pixels
        .iter()
        .filter(|p| p[..3].iter().any(|c| *c < 230))
        .count();
    let mut colours: Vec<[u8; 3]> = pixels.iter().map(|p| [p[0], p[1], p[2]]).collect();
    colours.sort_unstable();
    colours.dedup();
    assert!(
        (info.width, info.height) == (1200, 2400),
        "{}x{}",
        info.width,
        info.height
    );
    assert!(
        ink * 50 > pixels.len(),
        "only {ink} of {} pixels are not white",
        pixels.len()
    );
    assert!(colours.len() > 50, "{} colours", colours.len());
    // a page that does log is caught: the check above can fail
    let bad = dir.join("bad.html");
    std::fs::write(
        &bad,
        "<html><body><script>console.error('boom')</script></body></html>",
    )
    .unwrap();
    let (_, log) = render(&browser, &bad, &dir);
    assert!(log.lines().any(|l| l.contains(":CONSOLE")), "{log}");
    let _ = std::fs::remove_dir_all(&dir);
}
