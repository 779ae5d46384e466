//! The `tsfuzzy` binary as a user runs it.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tsfuzzy"))
}

/// The text of the shipped scenario `scenarios/NAME.toml`.
fn shipped(name: &str) -> String {
    let path = format!("{}/../../scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// A fresh, empty folder under the system temp dir.
fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tsfuzzy-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run_in(dir: &Path, args: &[&str]) -> Output {
    bin()
        .args(args)
        .current_dir(dir)
        .output()
        .expect("tsfuzzy runs")
}

fn expected_header() -> String {
    let mut c = vec!["t".to_string()];
    for p in ["z", "zhat", "e"] {
        c.extend((1..=4).map(|j| format!("{p}{j}")));
    }
    c.extend(["u", "phi", "v"].map(String::from));
    for i in 1..=9 {
        c.extend((1..=4).map(|j| format!("a_hat_{i}_{j}")));
    }
    c.extend((1..=9).map(|i| format!("b_hat_{i}")));
    c.extend((1..=9).map(|i| format!("h_{i}")));
    c.join(",")
}

#[test]
fn run_without_arguments_writes_the_paper_run() {
    let dir = temp_dir("default");
    let out = run_in(&dir, &["run"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("final |z|") && stdout.contains("max |u|") && stdout.contains("settling"),
        "{stdout}"
    );
    let run = dir.join("runs/chen-yu");
    for f in ["trajectory.csv", "summary.json", "scenario.toml"] {
        assert!(run.join(f).is_file(), "{f} missing");
    }
    // no temporary files left behind: the three files, the folder's lock
    // and the manifest of what tsfuzzy wrote
    let mut names: Vec<_> = std::fs::read_dir(&run)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            ".tsfuzzy-manifest.json",
            ".tsfuzzy.lock",
            "scenario.toml",
            "summary.json",
            "trajectory.csv"
        ],
        "{names:?}"
    );
    let csv = std::fs::read_to_string(run.join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next().unwrap(), expected_header());
    assert_eq!(lines.count(), 1001);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    for key in [
        "name",
        "diverged",
        "diverged_at",
        "final_z",
        "final_e",
        "max_abs_u",
        "iae_z1",
        "ise_z1",
        "total_variation_u",
        "settling_time_z1",
        "p1",
        "a_s_eigenvalues",
        "wall_time_s",
    ] {
        assert!(summary.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(summary["name"], "chen-yu");
    assert_eq!(summary["diverged"], false);
    assert!(summary["diverged_at"].is_null());
    // the written scenario reproduces the run exactly
    let again = dir.join("again");
    let out2 = run_in(
        &dir,
        &[
            "run",
            "runs/chen-yu/scenario.toml",
            "--out",
            again.to_str().unwrap(),
            "--quiet",
        ],
    );
    assert!(
        out2.status.success(),
        "{}",
        String::from_utf8_lossy(&out2.stderr)
    );
    assert!(out2.stdout.is_empty());
    assert_eq!(
        std::fs::read_to_string(again.join("trajectory.csv")).unwrap(),
        csv
    );
}

#[test]
fn invalid_scenarios_exit_2_naming_the_key() {
    let dir = temp_dir("invalid");
    let text = shipped("chen-yu").replace(
        "poles = [-5.0, -5.0, -5.0, -5.0]",
        "a_d = [-15.5, -15.5, -15.5, -15.5]",
    );
    std::fs::write(dir.join("bad.toml"), text).unwrap();
    let out = run_in(&dir, &["run", "bad.toml"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("controller.a_d") && err.contains("not Hurwitz"),
        "{err}"
    );
    assert!(
        !dir.join("runs").exists(),
        "an invalid scenario must write nothing"
    );
    // a missing file is exit 1 (not the scenario's fault), a bad flag exit 2
    assert_eq!(
        run_in(&dir, &["run", "missing.toml"]).status.code(),
        Some(1)
    );
    assert_eq!(run_in(&dir, &["run", "--bogus"]).status.code(), Some(2));
}

#[test]
fn a_diverged_run_exits_3_and_keeps_its_rows() {
    let dir = temp_dir("diverged");
    let text = shipped("chen-yu").replace("divergence_limit = 1e6", "divergence_limit = 5.0");
    std::fs::write(dir.join("div.toml"), text).unwrap();
    let out = run_in(&dir, &["run", "div.toml", "--out", "d"]);
    assert_eq!(
        out.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("d/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["diverged"], true);
    let component = summary["diverged_component"].as_str().unwrap();
    assert!(String::from_utf8_lossy(&out.stdout)
        .contains(&format!("{component} left the allowed range")));
    let at = summary["diverged_at"].as_f64().unwrap();
    let csv = std::fs::read_to_string(dir.join("d/trajectory.csv")).unwrap();
    let last_t: f64 = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(last_t, at);
    // quiet prints nothing but errors, and the divergence is one
    let out = run_in(&dir, &["run", "div.toml", "--out", "q", "--quiet"]);
    assert_eq!(out.status.code(), Some(3));
    assert!(out.stdout.is_empty());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!(
            "diverged at t = {at} s ({component} left the allowed range (|value| <= 5)); the rows up to it are in q"
        )),
        "{err}"
    );
}

#[test]
fn run_says_what_check_warns_of_unless_quiet() {
    let dir = temp_dir("warnings");
    let text = shipped("duffing").replace("- 0.2*v + u", "- 0.2*v + u + 1/(x - x)");
    std::fs::write(dir.join("inf.toml"), text).unwrap();
    let out = run_in(&dir, &["run", "inf.toml", "--out", "a"]);
    assert_eq!(out.status.code(), Some(3));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("warning: plant.derivatives[1]: v' is inf at the initial state"),
        "{err}"
    );
    let out = run_in(&dir, &["run", "inf.toml", "--out", "b", "--quiet"]);
    assert_eq!(out.status.code(), Some(3));
    assert!(!String::from_utf8_lossy(&out.stderr).contains("warning"));
}

#[test]
fn plot_and_report_from_the_command_line() {
    let dir = temp_dir("plot");
    let out = run_in(&dir, &["run", "--out", "r", "--plot", "--quiet"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.join("r/figures/fig10-control-input.svg").is_file());
    assert!(dir.join("r/figures/fig14-z4.png").is_file());
    let out = run_in(&dir, &["plot", "r", "--out", "figs"]);
    assert!(out.status.success());
    // the paper's Figs. 2-14, rule activation, dead-zone, model quality,
    // 2 after-transient details and 2 model-error maps, SVG and PNG
    let visible = std::fs::read_dir(dir.join("figs"))
        .unwrap()
        .filter(|e| {
            !e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with('.')
        })
        .count();
    assert_eq!(visible, 40);
    let out = run_in(&dir, &["report", "r"]);
    assert!(out.status.success());
    assert!(std::fs::read_to_string(dir.join("r/report.html"))
        .unwrap()
        .contains("<svg"));
    // a folder that holds no run is an error, not a panic
    let out = run_in(&dir, &["plot", "nowhere"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("trajectory.csv"));
}

#[test]
fn no_progress_bar_when_stderr_is_not_a_terminal() {
    let dir = temp_dir("progress");
    let text = shipped("chen-yu")
        .replace("duration = 10.0", "duration = 3000.0")
        .replace("record_every = 10", "record_every = 100000");
    std::fs::write(dir.join("long.toml"), text).unwrap();
    let out = run_in(&dir, &["run", "long.toml", "--out", "l"]);
    assert!(out.status.success());
    assert!(
        out.stderr.is_empty(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn compare_from_the_command_line() {
    let dir = temp_dir("compare");
    let text = shipped("chen-yu").replace("duration = 10.0", "duration = 2.0");
    std::fs::write(dir.join("s.toml"), text).unwrap();
    let out = run_in(&dir, &["compare", "s.toml", "--out", "c", "--report"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        stdout
            .lines()
            .filter(|l| l.starts_with("| ") && !l.starts_with("| variant"))
            .count(),
        10
    );
    for f in [
        "compare.csv",
        "compare-z1.svg",
        "compare-u.png",
        "compare-drift.svg",
        "compare-z1-log.svg",
        "report.html",
        "adaptive/report.html",
    ] {
        assert!(dir.join("c").join(f).is_file(), "{f} missing");
    }
    // the report says what every variant faced and what its columns mean
    let html = std::fs::read_to_string(dir.join("c/report.html")).unwrap();
    for words in [
        "id=\"world\"",
        "[plant.params]",
        "k = 40.0",
        "duration = 2.0",
        "RMS z1, 2nd half: the RMS of z1",
    ] {
        assert!(html.contains(words), "{words} not in the report");
    }
    let rj = shipped("robust-joint")
        .replace("duration = 10.0", "duration = 0.5")
        .replace("t = 5.0", "t = 0.25");
    std::fs::write(dir.join("rj.toml"), rj).unwrap();
    let out = run_in(&dir, &["compare", "rj.toml", "--out", "rjc", "--report"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let html = std::fs::read_to_string(dir.join("rjc/report.html")).unwrap();
    for words in [
        "designed for k = 40",
        "[model.params]",
        "[disturbance]",
        "[noise]",
        "u_max = 400.0",
        "changes",
    ] {
        assert!(
            html.contains(words),
            "{words} not in the uncertain world's report"
        );
    }
    // a second time needs --force
    assert_eq!(
        run_in(&dir, &["compare", "s.toml", "--out", "c"])
            .status
            .code(),
        Some(2)
    );
    assert!(
        run_in(&dir, &["compare", "s.toml", "--out", "c", "--force"])
            .status
            .success()
    );
    // sampled control: the eight fuzzy variants, and a word on the two
    // conventional designs (which run with continuous control only)
    let text = std::fs::read_to_string(dir.join("s.toml"))
        .unwrap()
        .replace("duration = 2.0", "duration = 0.5")
        .replace(
            "control = \"continuous\"",
            "control = \"discrete\"\nsample_period = 0.001",
        );
    std::fs::write(dir.join("d.toml"), text).unwrap();
    let out = run_in(&dir, &["compare", "d.toml", "--out", "d"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| variant"))
        .collect();
    assert_eq!(rows.len(), 8, "{stdout}");
    assert!(
        !rows.iter().any(|r| r.contains("linear-feedback")),
        "{stdout}"
    );
    assert!(
        stdout.contains("linear-feedback and feedback-linearization are left out"),
        "{stdout}"
    );
}

#[test]
fn sweep_shards_merge_and_resume_from_the_command_line() {
    let dir = temp_dir("sweep");
    let base = shipped("chen-yu").replace("duration = 10.0", "duration = 0.5");
    std::fs::write(dir.join("base.toml"), base).unwrap();
    std::fs::write(
        dir.join("s.toml"),
        "base = \"base.toml\"\nseed = 5\nsamples = 3\n[[axis]]\nkey = \"deadzone.br\"\nvalues = [0.5, 1.0]\n[[axis]]\nkey = \"plant.params.k\"\nuniform = [30.0, 50.0]\n",
    )
    .unwrap();
    let ok = |args: &[&str]| {
        let out = run_in(&dir, args);
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        out
    };
    ok(&["sweep", "s.toml", "--out", "all", "--threads", "1"]);
    ok(&["sweep", "s.toml", "--out", "a", "--shard", "0/2", "--quiet"]);
    ok(&["sweep", "s.toml", "--out", "b", "--shard", "1/2", "--quiet"]);
    let merged = ok(&["sweep", "merge", "a", "b", "--out", "m"]);
    assert!(String::from_utf8_lossy(&merged.stdout).contains("merged 6 runs"));
    let all = std::fs::read_to_string(dir.join("all/sweep.csv")).unwrap();
    assert_eq!(
        std::fs::read_to_string(dir.join("m/sweep.csv")).unwrap(),
        all
    );
    // a second sweep into the same folder needs --resume or --force
    assert_eq!(
        run_in(&dir, &["sweep", "s.toml", "--out", "all"])
            .status
            .code(),
        Some(2)
    );
    ok(&["sweep", "s.toml", "--out", "all", "--resume"]);
    assert_eq!(
        std::fs::read_to_string(dir.join("all/sweep.csv")).unwrap(),
        all
    );
    // bad flags
    assert_eq!(
        run_in(&dir, &["sweep", "s.toml", "--shard", "2/2"])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(
        run_in(&dir, &["sweep", "merge", "a", "--out", "m2"])
            .status
            .code(),
        Some(2)
    );
}

#[test]
fn a_killed_sweep_resumes_to_the_same_rows() {
    let dir = temp_dir("sweepkill");
    let base = shipped("chen-yu");
    std::fs::write(dir.join("base.toml"), base).unwrap();
    // 600 paper runs: long enough (about a second per chunk) to be killed midway
    std::fs::write(
        dir.join("s.toml"),
        "base = \"base.toml\"\nseed = 9\nsamples = 300\n[[axis]]\nkey = \"deadzone.br\"\nvalues = [0.5, 1.0]\n[[axis]]\nkey = \"plant.params.k\"\nuniform = [35.0, 45.0]\n",
    )
    .unwrap();
    let mut child = bin()
        .args(["sweep", "s.toml", "--out", "k", "--quiet"])
        .current_dir(&dir)
        .spawn()
        .unwrap();
    // wait for the first chunk's rows, then kill
    let csv = dir.join("k/sweep.csv");
    let start = std::time::Instant::now();
    while std::fs::read_to_string(&csv).map_or(0, |t| t.lines().count()) < 2 {
        assert!(start.elapsed().as_secs() < 60, "no rows appeared");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    let status = child.wait().unwrap();
    let partial = std::fs::read_to_string(&csv).unwrap().lines().count() - 1;
    assert!(
        !status.success() && partial < 600,
        "killed too late ({partial} rows)"
    );
    let out = run_in(
        &dir,
        &["sweep", "s.toml", "--out", "k", "--resume", "--quiet"],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let resumed = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(resumed.lines().count(), 601);
    let out = run_in(&dir, &["sweep", "s.toml", "--out", "whole", "--quiet"]);
    assert!(out.status.success());
    assert_eq!(
        std::fs::read_to_string(dir.join("whole/sweep.csv")).unwrap(),
        resumed
    );
}

#[test]
fn export_writes_rust_and_c_and_refuses_what_the_target_lacks() {
    let dir = temp_dir("export");
    let rust = run_in(&dir, &["export", "--lang", "rust"]);
    assert!(rust.status.success(), "{rust:?}");
    let text = String::from_utf8(rust.stdout).unwrap();
    assert!(text.contains("pub const P1: [f64; 4] ="), "{text}");
    assert!(text.contains("pub const LAW: tsfuzzy_core::Law = tsfuzzy_core::Law::Paper;"));

    let c = run_in(&dir, &["export", "--lang", "c", "--out", "paper.h"]);
    assert!(c.status.success(), "{c:?}");
    let header = std::fs::read_to_string(dir.join("paper.h")).unwrap();
    assert!(header.contains("static inline TsfuzzyConfig chen_yu_config(void)"));
    assert!(header.contains("#define CHEN_YU_R 9"));
    let named = run_in(&dir, &["export", "--lang", "c", "--prefix", "arm"]);
    assert!(String::from_utf8_lossy(&named.stdout).contains("arm_config(void)"));

    // not a C identifier: exit 2, the flag named, the old file kept
    let bad = run_in(
        &dir,
        &[
            "export", "--lang", "c", "--prefix", "9x", "--out", "paper.h",
        ],
    );
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--prefix"));
    assert_eq!(
        std::fs::read_to_string(dir.join("paper.h")).unwrap(),
        header
    );

    // Gaussian sets have no C API: exit 2 naming the key
    let paper = shipped("chen-yu");
    let gauss = paper.replace(
        "premises = [1, 2]",
        "premises = [1, 2]\nshapes = [\"gaussian\", \"gaussian\"]\nwidths = [[1.0, 1.0, 1.0], [1.0, 1.0, 1.0]]",
    );
    std::fs::write(dir.join("gauss.toml"), gauss).unwrap();
    let g = run_in(&dir, &["export", "gauss.toml", "--lang", "c"]);
    assert_eq!(g.status.code(), Some(2), "{g:?}");
    assert!(String::from_utf8_lossy(&g.stderr).contains("fuzzy.shapes"));
    let g = run_in(&dir, &["export", "gauss.toml", "--lang", "rust"]);
    assert!(g.status.success());

    // an invalid scenario: exit 2; an unwritable output: exit 1
    std::fs::write(
        dir.join("bad.toml"),
        paper.replace("b_min = [0.0051,", "b_min = [0.0,"),
    )
    .unwrap();
    let b = run_in(&dir, &["export", "bad.toml", "--lang", "rust"]);
    assert_eq!(b.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&b.stderr).contains("estimator.b_min"));
    let w = run_in(
        &dir,
        &["export", "--lang", "rust", "--out", "no/such/dir/p.rs"],
    );
    assert_eq!(w.status.code(), Some(1));
    // --prefix is for C only; a tracking scenario cannot be exported
    let p = run_in(&dir, &["export", "--lang", "rust", "--prefix", "x"]);
    assert_eq!(p.status.code(), Some(2));
    let pend = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/inverted-pendulum.toml"
    );
    let t = run_in(&dir, &["export", pend, "--lang", "c"]);
    assert_eq!(t.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&t.stderr).contains("reference"));
    // nothing but the outputs is left behind
    let mut left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(left, ["bad.toml", "gauss.toml", "paper.h"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_reader_that_goes_away_is_not_a_panic() {
    // `tsfuzzy export --lang c | head -1`: stdout closes before the header is out
    for args in [&["export", "--lang", "c"][..], &["check"][..]] {
        let mut child = bin()
            .args(args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("tsfuzzy runs");
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
    }
}

#[test]
fn a_tracking_run_leads_with_its_tracking_error() {
    let dir = temp_dir("tracking");
    let scenario = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/inverted-pendulum.toml"
    );
    let out = run_in(&dir, &["run", scenario, "--out", "ip"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    let second = stdout.lines().nth(1).unwrap_or_default();
    assert!(
        second.contains("tracking") && second.contains("RMS ey"),
        "{stdout}"
    );
    assert!(!stdout.contains("settling"), "{stdout}");
    // and a sweep accepts the tracking metrics
    std::fs::write(
        dir.join("s.toml"),
        format!(
            "base = \"{scenario}\"\nmetrics = [\"rms_ey_last_half\", \"max_abs_ey\"]\n[[axis]]\nkey = \"estimator.gamma_a\"\nvalues = [5.0, 10.0]\n"
        ),
    )
    .unwrap();
    let out = run_in(&dir, &["sweep", "s.toml", "--out", "sw", "--quiet"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = std::fs::read_to_string(dir.join("sw/sweep.csv")).unwrap();
    assert!(csv.lines().next().unwrap().contains("rms_ey"), "{csv}");
}

#[test]
fn plot_views_a_window_on_a_log_scale_and_refuses_a_backward_one() {
    let dir = temp_dir("plot-view");
    assert!(run_in(&dir, &["run", "--out", "r", "--quiet"])
        .status
        .success());
    let out = run_in(
        &dir,
        &[
            "plot", "r", "--out", "v", "--from", "2", "--to", "8", "--log",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svg = std::fs::read_to_string(dir.join("v/fig11-z1.svg")).unwrap();
    assert!(svg.contains("log10 |z1, zhat1"), "no log label");
    // the tick labels: the window's ends, nothing outside it
    let texts: Vec<&str> = svg
        .split('<')
        .filter_map(|part| part.split_once('>').map(|(_, t)| t.trim()))
        .filter(|t| !t.is_empty())
        .collect();
    assert!(
        texts.contains(&"2.0") && texts.contains(&"8.0"),
        "{texts:?}"
    );
    assert!(
        !texts.contains(&"9.0") && !texts.contains(&"1.0"),
        "{texts:?}"
    );
    let bad = run_in(&dir, &["plot", "r", "--from", "8", "--to", "2"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--from"));
    // a window past the run's end (10 s) is refused, and the figures drawn
    // before stay as they were (not replaced by empty ones)
    let before = std::fs::read(dir.join("v/fig11-z1.svg")).unwrap();
    for (args, flag) in [
        (&["--from", "100"][..], "--from:"),
        (&["--to=-1"][..], "--to:"),
        (&["--from", "3.0001", "--to", "3.0009"][..], "--from/--to:"),
    ] {
        let mut all = vec!["plot", "r", "--out", "v"];
        all.extend_from_slice(args);
        let bad = run_in(&dir, &all);
        let err = String::from_utf8_lossy(&bad.stderr);
        assert_eq!(bad.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(flag) && err.contains("from t = 0 to 10 s"),
            "{args:?}: {err}"
        );
    }
    assert_eq!(std::fs::read(dir.join("v/fig11-z1.svg")).unwrap(), before);
}
