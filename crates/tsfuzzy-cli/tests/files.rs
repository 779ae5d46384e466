//! Users' files: two writers into one folder, files tsfuzzy did not write,
//! `--force` that replaces only what the same command wrote, and a merge
//! or export that would replace something it should not. Each case
//! reproduces a defect of an earlier version first.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tsfuzzy"))
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tsfuzzy-files-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn paper() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/chen-yu.toml"
    ))
    .unwrap()
}

/// The paper scenario, run for `seconds` instead of 10.
fn paper_lasting(seconds: f64) -> String {
    paper().replace("duration = 10.0", &format!("duration = {seconds:?}"))
}

fn run_in(dir: &Path, args: &[&str]) -> Output {
    bin().args(args).current_dir(dir).output().unwrap()
}

fn code(o: &Output) -> Option<i32> {
    o.status.code()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs `args` in `dir`, then again with `--force`: both are refused (exit
/// 2, "was not written by tsfuzzy") and the user's `file` still holds
/// `text`.
fn left_alone_with_force_or_not(dir: &Path, args: &[&str], file: &str, text: &str) {
    for force in [false, true] {
        let mut args = args.to_vec();
        if force {
            args.push("--force");
        }
        let o = run_in(dir, &args);
        assert_eq!(code(&o), Some(2), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("was not written by tsfuzzy"),
            "{args:?}: {}",
            stderr(&o)
        );
        assert_eq!(std::fs::read_to_string(dir.join(file)).unwrap(), text);
    }
}

fn wait_for(path: &Path) {
    let start = Instant::now();
    while !path.exists() {
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "{} never appeared",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// A run of 2e7 steps, long enough to be busy while the test acts.
fn long_run(dir: &Path, out: &str) -> Child {
    let text = paper_lasting(20000.0).replace("record_every = 10", "record_every = 100000");
    std::fs::write(dir.join("long.toml"), text).unwrap();
    bin()
        .args(["run", "long.toml", "--out", out, "--quiet"])
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

#[test]
fn a_second_writer_into_a_busy_folder_stops_at_once_naming_the_first() {
    let dir = temp_dir("busy");
    let mut first = long_run(&dir, "r");
    wait_for(&dir.join(format!("r/.trajectory.csv.{}.partial", first.id())));
    let second = run_in(&dir, &["run", "--out", "r", "--quiet", "--force"]);
    assert_eq!(code(&second), Some(2), "{}", stderr(&second));
    assert!(
        stderr(&second).contains(&format!("r is in use by process {}", first.id())),
        "{}",
        stderr(&second)
    );
    // the second writer touched nothing: the first's run goes on alone
    assert!(!dir.join("r/summary.json").exists());
    // a sweep, a plot and a report into the busy folder are refused too
    std::fs::write(
        dir.join("s.toml"),
        "base = \"long.toml\"\n[[axis]]\nkey = \"deadzone.br\"\nvalues = [0.5]\n",
    )
    .unwrap();
    let sweep = run_in(&dir, &["sweep", "s.toml", "--out", "r", "--quiet"]);
    assert_eq!(code(&sweep), Some(2), "{}", stderr(&sweep));
    assert!(stderr(&sweep).contains("in use by process"));
    // and so are the readers of the run folder: they said "holds an
    // interrupted run" (exit 1), or drew the run being replaced
    for args in [
        &["plot", "r"][..],
        &["report", "r"],
        &["model", "export", "r", "--at", "end", "--out", "m.fis"],
    ] {
        let o = run_in(&dir, args);
        assert_eq!(code(&o), Some(2), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(&format!("r is in use by process {}", first.id())),
            "{args:?}: {}",
            stderr(&o)
        );
    }
    assert!(!dir.join("m.fis").exists());
    first.kill().unwrap();
    let _ = first.wait();
    // once the writer is gone the folder is free, and its leftovers go
    let after = run_in(&dir, &["run", "--out", "r", "--quiet"]);
    assert!(after.status.success(), "{}", stderr(&after));
    let leftovers: Vec<_> = std::fs::read_dir(dir.join("r"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".partial"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn a_resume_while_the_sweep_still_runs_is_refused() {
    let dir = temp_dir("resume-busy");
    let text = paper_lasting(2000.0).replace("record_every = 10", "record_every = 100000");
    std::fs::write(dir.join("long.toml"), text).unwrap();
    std::fs::write(
        dir.join("s.toml"),
        "base = \"long.toml\"\n[[axis]]\nkey = \"deadzone.br\"\nvalues = [0.5, 0.6, 0.7, 0.8]\n",
    )
    .unwrap();
    let mut first = bin()
        .args(["sweep", "s.toml", "--out", "k", "--quiet", "--threads", "1"])
        .current_dir(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    wait_for(&dir.join("k/sweep.json"));
    let second = run_in(&dir, &["sweep", "s.toml", "--out", "k", "--resume"]);
    first.kill().unwrap();
    let _ = first.wait();
    assert_eq!(code(&second), Some(2), "{}", stderr(&second));
    assert!(
        stderr(&second).contains(&format!("in use by process {}", first.id())),
        "{}",
        stderr(&second)
    );
    let json = std::fs::read_to_string(dir.join("k/sweep.json")).unwrap();
    assert!(
        json.contains("\"complete\": false"),
        "the refused resume marked the sweep complete: {json}"
    );
}

#[test]
fn run_never_replaces_a_users_files_force_or_not() {
    let dir = temp_dir("users");
    // the common `tsfuzzy run exp/scenario.toml --out exp`
    std::fs::create_dir_all(dir.join("exp")).unwrap();
    let mine = format!("# my notes, keep them\n{}", paper());
    std::fs::write(dir.join("exp/scenario.toml"), &mine).unwrap();
    for force in [false, true] {
        let mut args = vec!["run", "exp/scenario.toml", "--out", "exp", "--quiet"];
        if force {
            args.push("--force");
        }
        let o = run_in(&dir, &args);
        assert_eq!(code(&o), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("scenario.toml"), "{}", stderr(&o));
        assert_eq!(
            std::fs::read_to_string(dir.join("exp/scenario.toml")).unwrap(),
            mine
        );
        assert!(!dir.join("exp/summary.json").exists());
    }
    // a trajectory.csv of the user's is not replaced either
    std::fs::create_dir_all(dir.join("data")).unwrap();
    std::fs::write(dir.join("data/trajectory.csv"), "t,z1\n0,1\n").unwrap();
    left_alone_with_force_or_not(
        &dir,
        &["run", "--out", "data", "--quiet"],
        "data/trajectory.csv",
        "t,z1\n0,1\n",
    );
    // the scenario run from its own run folder: written over, never
    let ok = run_in(&dir, &["run", "--out", "r", "--quiet"]);
    assert!(ok.status.success());
    let own = run_in(
        &dir,
        &["run", "r/scenario.toml", "--out", "r", "--quiet", "--force"],
    );
    assert_eq!(code(&own), Some(2), "{}", stderr(&own));
    assert!(stderr(&own).contains("is the scenario being run"));
}

#[test]
fn sweep_force_deletes_only_what_a_sweep_wrote() {
    let dir = temp_dir("sweep-force");
    let base = paper_lasting(0.2);
    std::fs::write(dir.join("base.toml"), base).unwrap();
    std::fs::write(
        dir.join("s.toml"),
        "base = \"base.toml\"\nkeep = \"all\"\n[[axis]]\nkey = \"deadzone.br\"\nvalues = [0.5, 1.0]\n",
    )
    .unwrap();
    // a folder of `tsfuzzy run` results, with a `runs/` of the user's
    std::fs::create_dir_all(dir.join("results/runs")).unwrap();
    std::fs::write(dir.join("results/runs/notes.txt"), "mine").unwrap();
    let o = run_in(&dir, &["sweep", "s.toml", "--out", "results", "--force"]);
    assert_eq!(code(&o), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("runs"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(dir.join("results/runs/notes.txt")).unwrap(),
        "mine"
    );
    assert!(!dir.join("results/sweep.csv").exists());
    // a sweep's own folder is replaced with --force, its runs/ included
    let first = run_in(&dir, &["sweep", "s.toml", "--out", "sw", "--quiet"]);
    assert!(first.status.success(), "{}", stderr(&first));
    // a note of the user's in a kept run folder survives the --force
    std::fs::write(dir.join("sw/runs/000000/notes.txt"), "mine").unwrap();
    let before = std::fs::read_to_string(dir.join("sw/runs/000001/summary.json")).unwrap();
    let again = run_in(
        &dir,
        &["sweep", "s.toml", "--out", "sw", "--quiet", "--force"],
    );
    assert!(again.status.success(), "{}", stderr(&again));
    let after = std::fs::read_to_string(dir.join("sw/runs/000001/summary.json")).unwrap();
    assert_ne!(before, after, "the run folder was written again");
    assert_eq!(
        std::fs::read_to_string(dir.join("sw/runs/000000/notes.txt")).unwrap(),
        "mine"
    );
    // a folder of the user's inside the sweep's runs/ gets nothing of
    // tsfuzzy's when a --force sweep clears runs/ (it got a lock file and
    // an empty manifest)
    std::fs::create_dir_all(dir.join("sw/runs/mine")).unwrap();
    std::fs::write(dir.join("sw/runs/mine/notes.txt"), "mine").unwrap();
    let again = run_in(
        &dir,
        &["sweep", "s.toml", "--out", "sw", "--quiet", "--force"],
    );
    assert!(again.status.success(), "{}", stderr(&again));
    let names: Vec<String> = std::fs::read_dir(dir.join("sw/runs/mine"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["notes.txt"]);
    // a run folder a killed sweep left (its lock and a .partial, no
    // manifest yet) is cleared by the next --force, the user's stays
    std::fs::create_dir_all(dir.join("sw/runs/000005")).unwrap();
    std::fs::write(dir.join("sw/runs/000005/.tsfuzzy.lock"), "4242").unwrap();
    std::fs::write(
        dir.join("sw/runs/000005/.trajectory.csv.4242.partial"),
        "t\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("none.toml"),
        std::fs::read_to_string(dir.join("s.toml"))
            .unwrap()
            .replace("keep = \"all\"", "keep = \"none\""),
    )
    .unwrap();
    let again = run_in(
        &dir,
        &["sweep", "none.toml", "--out", "sw", "--quiet", "--force"],
    );
    assert!(again.status.success(), "{}", stderr(&again));
    assert!(!dir.join("sw/runs/000005").exists());
    // (000000 holds a note of the user's, so it stays with only that)
    assert!(!dir.join("sw/runs/000001").exists());
    assert!(dir.join("sw/runs/mine/notes.txt").exists());
}

#[test]
fn merge_never_replaces_a_sweep_or_writes_into_a_shard() {
    let dir = temp_dir("merge");
    let base = paper_lasting(0.2);
    std::fs::write(dir.join("base.toml"), base).unwrap();
    std::fs::write(
        dir.join("s.toml"),
        "base = \"base.toml\"\n[[axis]]\nkey = \"deadzone.br\"\nvalues = [0.5, 0.75, 1.0]\n",
    )
    .unwrap();
    for (k, out) in [("0/2", "a"), ("1/2", "b")] {
        let o = run_in(
            &dir,
            &["sweep", "s.toml", "--out", out, "--shard", k, "--quiet"],
        );
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let o = run_in(&dir, &["sweep", "s.toml", "--out", "big", "--quiet"]);
    assert!(o.status.success());
    let big = std::fs::read_to_string(dir.join("big/sweep.csv")).unwrap();
    // into a folder holding a sweep: refused without --force
    let o = run_in(&dir, &["sweep", "merge", "a", "b", "--out", "big"]);
    assert_eq!(code(&o), Some(2), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(dir.join("big/sweep.csv")).unwrap(),
        big
    );
    // into one of the shards: refused, --force or not
    let shard_a = std::fs::read_to_string(dir.join("a/sweep.csv")).unwrap();
    for extra in [None, Some("--force")] {
        let mut args = vec!["sweep", "merge", "a", "b", "--out", "a"];
        args.extend(extra);
        let o = run_in(&dir, &args);
        assert_ne!(code(&o), Some(0), "{}", stderr(&o));
        assert!(stderr(&o).contains("one of the shards"), "{}", stderr(&o));
        assert_eq!(
            std::fs::read_to_string(dir.join("a/sweep.csv")).unwrap(),
            shard_a
        );
    }
    // with --force into a sweep's folder: replaced by the merge
    let o = run_in(
        &dir,
        &["sweep", "merge", "a", "b", "--out", "big", "--force"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(dir.join("big/sweep.csv")).unwrap(),
        big
    );
    // a folder whose sweep.csv is the user's own: refused even with --force
    std::fs::create_dir_all(dir.join("mine")).unwrap();
    std::fs::write(dir.join("mine/sweep.csv"), "x\n1\n").unwrap();
    let o = run_in(
        &dir,
        &["sweep", "merge", "a", "b", "--out", "mine", "--force"],
    );
    assert_eq!(code(&o), Some(2), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(dir.join("mine/sweep.csv")).unwrap(),
        "x\n1\n"
    );
    // a folder that is not a shard's is named, exit 2 (it was exit 1, "I/O
    // error on mine/sweep.json")
    std::fs::create_dir_all(dir.join("notes")).unwrap();
    let o = run_in(&dir, &["sweep", "merge", "a", "notes", "--out", "m2"]);
    assert_eq!(code(&o), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("notes: not a sweep shard's folder (it has no sweep.json)"),
        "{}",
        stderr(&o)
    );
    // a picture of the user's with a sweep picture's name is refused before
    // the sweep runs (it was a warning after it, and no pictures)
    std::fs::create_dir_all(dir.join("pics")).unwrap();
    std::fs::write(dir.join("pics/sweep-iae_z1.svg"), "mine").unwrap();
    let o = run_in(&dir, &["sweep", "s.toml", "--out", "pics", "--quiet"]);
    assert_eq!(code(&o), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("sweep-iae_z1.svg"), "{}", stderr(&o));
    assert!(!dir.join("pics/sweep.csv").exists());
    assert_eq!(
        std::fs::read_to_string(dir.join("pics/sweep-iae_z1.svg")).unwrap(),
        "mine"
    );
}

#[test]
fn export_replaces_only_an_earlier_export_and_only_with_force() {
    let dir = temp_dir("export");
    std::fs::write(dir.join("controller.h"), "/* my own header */\n").unwrap();
    for extra in [None, Some("--force")] {
        let mut args = vec!["export", "--lang", "c", "--out", "controller.h"];
        args.extend(extra);
        let o = run_in(&dir, &args);
        assert_eq!(code(&o), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains("not written by tsfuzzy export"));
    }
    assert_eq!(
        std::fs::read_to_string(dir.join("controller.h")).unwrap(),
        "/* my own header */\n"
    );
    let o = run_in(&dir, &["export", "--lang", "c", "--out", "paper.h"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run_in(&dir, &["export", "--lang", "c", "--out", "paper.h"]);
    assert_eq!(code(&o), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--force"));
    let o = run_in(
        &dir,
        &["export", "--lang", "c", "--out", "paper.h", "--force"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn plot_draws_again_over_its_own_figures_but_not_over_a_users_file() {
    let dir = temp_dir("plot");
    assert!(run_in(&dir, &["run", "--out", "r", "--quiet", "--plot"])
        .status
        .success());
    // drawing again replaces the figures it drew
    let o = run_in(&dir, &["plot", "r"]);
    assert!(o.status.success(), "{}", stderr(&o));
    // a file of the user's with a figure's name is left alone
    std::fs::create_dir_all(dir.join("figs")).unwrap();
    std::fs::write(dir.join("figs/fig10-control-input.svg"), "mine").unwrap();
    let o = run_in(&dir, &["plot", "r", "--out", "figs"]);
    assert_eq!(code(&o), Some(2), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(dir.join("figs/fig10-control-input.svg")).unwrap(),
        "mine"
    );
    // `run --force --plot` and `compare --force --report` refuse such a
    // file before they run: they replaced the earlier run, then refused
    let summary = std::fs::read_to_string(dir.join("r/summary.json")).unwrap();
    std::fs::write(dir.join("r/figures/mine.png"), "mine").unwrap();
    let o = run_in(&dir, &["run", "--out", "r", "--quiet", "--force", "--plot"]);
    assert_eq!(code(&o), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("mine.png"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(dir.join("r/summary.json")).unwrap(),
        summary
    );
    std::fs::remove_file(dir.join("r/figures/mine.png")).unwrap();
    let o = run_in(&dir, &["run", "--out", "r", "--quiet", "--force", "--plot"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let short = paper_lasting(0.5);
    std::fs::write(dir.join("short.toml"), short).unwrap();
    assert!(run_in(&dir, &["compare", "short.toml", "--out", "c"])
        .status
        .success());
    std::fs::write(dir.join("c/adaptive/report.html"), "mine").unwrap();
    let table = std::fs::read_to_string(dir.join("c/compare.csv")).unwrap();
    let fixed = std::fs::read_to_string(dir.join("c/fixed-model/summary.json")).unwrap();
    std::fs::write(dir.join("short.toml"), paper_lasting(0.25)).unwrap();
    let o = run_in(
        &dir,
        &["compare", "short.toml", "--out", "c", "--force", "--report"],
    );
    assert_eq!(code(&o), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("adaptive/report.html"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("c/compare.csv")).unwrap(),
        table
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("c/fixed-model/summary.json")).unwrap(),
        fixed
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("c/adaptive/report.html")).unwrap(),
        "mine"
    );
}

#[test]
fn a_file_the_user_puts_in_the_folder_during_a_run_is_not_replaced() {
    let dir = temp_dir("during");
    let text = paper_lasting(4000.0).replace("record_every = 10", "record_every = 100000");
    std::fs::write(dir.join("mid.toml"), text).unwrap();
    let child = bin()
        .args(["run", "mid.toml", "--out", "r", "--quiet"])
        .current_dir(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_for(&dir.join(format!("r/.trajectory.csv.{}.partial", child.id())));
    std::fs::write(dir.join("r/trajectory.csv"), "mine\n").unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("not written by tsfuzzy"),
        "{}",
        stderr(&out)
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("r/trajectory.csv")).unwrap(),
        "mine\n"
    );
    assert!(!dir.join("r/summary.json").exists());
}

#[test]
fn compare_never_writes_over_the_scenario_it_compares() {
    let dir = temp_dir("compare-input");
    std::fs::write(dir.join("short.toml"), paper_lasting(0.2)).unwrap();
    let o = run_in(&dir, &["compare", "short.toml", "--out", "c"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let variant = std::fs::read_dir(dir.join("c"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .find(|p| p.join("scenario.toml").is_file())
        .unwrap();
    let input = variant.join("scenario.toml");
    let before = std::fs::read_to_string(&input).unwrap();
    let o = run_in(
        &dir,
        &["compare", input.to_str().unwrap(), "--out", "c", "--force"],
    );
    assert_eq!(code(&o), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("is the scenario being run"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read_to_string(&input).unwrap(), before);
}

#[test]
fn compare_force_leaves_a_users_compare_csv_alone() {
    let dir = temp_dir("compare-user-csv");
    std::fs::write(dir.join("short.toml"), paper_lasting(0.05)).unwrap();
    // a user's compare.csv in the folder: it was taken for an earlier
    // comparison's (written before manifests) and replaced under --force
    std::fs::create_dir_all(dir.join("c")).unwrap();
    let mine = "my,own,data\n1,2,3\n";
    std::fs::write(dir.join("c/compare.csv"), mine).unwrap();
    left_alone_with_force_or_not(
        &dir,
        &["compare", "short.toml", "--out", "c"],
        "c/compare.csv",
        mine,
    );
    // a comparison written before manifests (compare's header beside its
    // variants' finished runs) is still tsfuzzy's to replace with --force
    let o = run_in(&dir, &["compare", "short.toml", "--out", "old"]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::remove_file(dir.join("old/.tsfuzzy-manifest.json")).unwrap();
    let o = run_in(&dir, &["compare", "short.toml", "--out", "old"]);
    assert_eq!(code(&o), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("earlier `tsfuzzy compare`"),
        "{}",
        stderr(&o)
    );
    let o = run_in(&dir, &["compare", "short.toml", "--out", "old", "--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// Removes the manifests under `dir`, as a folder written before
/// manifests existed has none.
fn without_manifests(dir: &Path) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        if e.path().is_dir() {
            without_manifests(&e.path());
        } else if e.file_name() == ".tsfuzzy-manifest.json" {
            std::fs::remove_file(e.path()).unwrap();
        }
    }
}

#[test]
fn a_folder_from_before_manifests_is_adopted_only_when_it_reads_back_as_tsfuzzys() {
    let dir = temp_dir("adopt");
    let short = paper_lasting(0.2);
    std::fs::write(dir.join("short.toml"), &short).unwrap();
    assert!(
        run_in(&dir, &["run", "short.toml", "--out", "old", "--quiet"])
            .status
            .success()
    );
    without_manifests(&dir.join("old"));
    // a run folder that reads back as one run is an earlier run's
    let o = run_in(
        &dir,
        &["run", "short.toml", "--out", "old", "--quiet", "--force"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    // a summary.json copied beside the user's own data makes nothing ours
    std::fs::create_dir_all(dir.join("lab")).unwrap();
    std::fs::copy(dir.join("old/summary.json"), dir.join("lab/summary.json")).unwrap();
    std::fs::write(dir.join("lab/trajectory.csv"), "t,z1\n0,0.5\n").unwrap();
    left_alone_with_force_or_not(
        &dir,
        &["run", "short.toml", "--out", "lab", "--quiet"],
        "lab/trajectory.csv",
        "t,z1\n0,0.5\n",
    );
    // the same for a sweep: its sweep.json is adopted, a sweep.csv beside
    // it only with the sweep's header
    std::fs::write(
        dir.join("s.toml"),
        "base = \"short.toml\"\n[[axis]]\nkey = \"deadzone.br\"\nvalues = [0.5, 1.0]\n",
    )
    .unwrap();
    assert!(run_in(&dir, &["sweep", "s.toml", "--out", "sw", "--quiet"])
        .status
        .success());
    without_manifests(&dir.join("sw"));
    let o = run_in(
        &dir,
        &["sweep", "s.toml", "--out", "sw", "--quiet", "--force"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::create_dir_all(dir.join("tab")).unwrap();
    std::fs::copy(dir.join("sw/sweep.json"), dir.join("tab/sweep.json")).unwrap();
    std::fs::write(dir.join("tab/sweep.csv"), "trial,score\n1,0.5\n").unwrap();
    left_alone_with_force_or_not(
        &dir,
        &["sweep", "s.toml", "--out", "tab", "--quiet"],
        "tab/sweep.csv",
        "trial,score\n1,0.5\n",
    );
}

#[test]
fn a_sweep_whose_base_lies_in_the_runs_it_writes_is_refused() {
    let dir = temp_dir("base-in-runs");
    let short = paper_lasting(0.2);
    std::fs::write(dir.join("short.toml"), &short).unwrap();
    let sweep = "keep = \"all\"\n[[axis]]\nkey = \"deadzone.br\"\nvalues = [0.5, 1.0]\n";
    std::fs::write(
        dir.join("s.toml"),
        format!("base = \"short.toml\"\n{sweep}"),
    )
    .unwrap();
    assert!(run_in(&dir, &["sweep", "s.toml", "--out", "sj", "--quiet"])
        .status
        .success());
    let base = dir.join("sj/runs/000000/scenario.toml");
    let text = std::fs::read_to_string(&base).unwrap();
    std::fs::write(
        dir.join("again.toml"),
        format!(
            "base = \"sj/runs/000000/scenario.toml\"\n{}",
            sweep.replace("all", "none")
        ),
    )
    .unwrap();
    for extra in [&["--force"][..], &["--resume"], &[]] {
        let mut args = vec!["sweep", "again.toml", "--out", "sj", "--quiet"];
        args.extend(extra);
        let o = run_in(&dir, &args);
        assert_eq!(code(&o), Some(2), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("is the sweep's base scenario"),
            "{}",
            stderr(&o)
        );
        assert_eq!(std::fs::read_to_string(&base).unwrap(), text);
    }
}

#[test]
fn run_force_removes_the_figures_and_report_of_the_run_it_replaces() {
    let dir = temp_dir("derived");
    let short = paper_lasting(0.2);
    std::fs::write(dir.join("short.toml"), &short).unwrap();
    assert!(run_in(
        &dir,
        &["run", "short.toml", "--out", "r", "--quiet", "--plot"]
    )
    .status
    .success());
    assert!(run_in(&dir, &["report", "r"]).status.success());
    std::fs::write(dir.join("r/figures/notes.txt"), "mine").unwrap();
    let figures = || {
        std::fs::read_dir(dir.join("r/figures"))
            .unwrap()
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().ends_with(".svg"))
            .count()
    };
    assert!(figures() > 0);
    let o = run_in(
        &dir,
        &["run", "short.toml", "--out", "r", "--quiet", "--force"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!dir.join("r/report.html").exists());
    assert_eq!(figures(), 0);
    assert_eq!(
        std::fs::read_to_string(dir.join("r/figures/notes.txt")).unwrap(),
        "mine"
    );
    // a report.html the user wrote stays
    std::fs::write(dir.join("r/report.html"), "mine").unwrap();
    let o = run_in(
        &dir,
        &["run", "short.toml", "--out", "r", "--quiet", "--force"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(dir.join("r/report.html")).unwrap(),
        "mine"
    );
}

#[test]
fn a_compare_force_that_fails_midway_leaves_no_table_of_runs_that_are_gone() {
    let dir = temp_dir("compare-midway");
    let short = paper_lasting(0.2);
    std::fs::write(dir.join("short.toml"), short).unwrap();
    let long = paper_lasting(400.0).replace("record_every = 10", "record_every = 100000");
    std::fs::write(dir.join("long.toml"), long).unwrap();
    assert!(run_in(&dir, &["compare", "short.toml", "--out", "c"])
        .status
        .success());
    let table = std::fs::read_to_string(dir.join("c/compare.csv")).unwrap();
    // a folder put where a variant's summary.json goes, while the variants
    // run: that variant's commit fails
    let midway = |variant: &str| {
        let child = bin()
            .args(["compare", "long.toml", "--out", "c", "--force"])
            .current_dir(&dir)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        wait_for(&dir.join(format!(
            "c/{variant}/.trajectory.csv.{}.partial",
            child.id()
        )));
        let target = dir.join(format!("c/{variant}/summary.json"));
        std::fs::remove_file(&target).unwrap();
        std::fs::create_dir(&target).unwrap();
        let out = child.wait_with_output().unwrap();
        std::fs::remove_dir(&target).unwrap();
        out
    };
    // the first variant: nothing was replaced, and the table is back
    let out = midway("adaptive");
    assert_eq!(code(&out), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("is not a plain file"),
        "{}",
        stderr(&out)
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("c/compare.csv")).unwrap(),
        table
    );
    // a later one: the first variants hold new runs, so the old table goes
    // and the message says which
    let out = midway("fixed-model");
    assert_eq!(code(&out), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("unfinished comparison: adaptive holds the new runs"),
        "{}",
        stderr(&out)
    );
    assert!(!dir.join("c/compare.csv").exists());
    let names: Vec<String> = std::fs::read_dir(dir.join("c"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".partial"))
        .collect();
    assert!(names.is_empty(), "{names:?}");
    // and the next comparison writes over it as its own
    let o = run_in(&dir, &["compare", "short.toml", "--out", "c", "--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
}
