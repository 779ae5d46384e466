//! Merge and resume read `sweep.csv` back with a CSV reader: a row with a
//! quoted newline is one row, a duplicated or malformed row is named with
//! its line, every gap is reported with its run numbers, and a missing
//! shard is named as a shard.

use std::path::{Path, PathBuf};
use tsfuzzy_lab::sweep::{merge, run_sweep, Sweep, SweepOptions};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tsfuzzy-mr-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A sweep of `axis` over a 0.2 s paper scenario, written into `dir`.
fn sweep_in(dir: &Path, axis: &str) -> Sweep {
    let base = std::fs::read_to_string(root().join("scenarios/chen-yu.toml"))
        .unwrap()
        .replace("duration = 10.0", "duration = 0.2");
    std::fs::write(dir.join("base.toml"), base).unwrap();
    std::fs::write(
        dir.join("sweep.toml"),
        format!("base = \"base.toml\"\n{axis}"),
    )
    .unwrap();
    Sweep::load(&dir.join("sweep.toml")).unwrap_or_else(|e| panic!("{e}"))
}

const SIX: &str = "[[axis]]\nkey = \"deadzone.br\"\nvalues = [0.5, 0.6, 0.7, 0.8, 0.9, 1.0]\n";

fn go(sweep: &Sweep, dir: &Path, shard: (u64, u64)) {
    let opts = SweepOptions {
        shard,
        ..Default::default()
    };
    run_sweep(sweep, dir, opts, &|_, _| {}).unwrap();
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap()
}

/// `sweep.csv`'s lines (the test rows hold no quoted newline).
fn edit_rows(dir: &Path, f: impl FnOnce(&mut Vec<String>)) {
    let p = dir.join("sweep.csv");
    let mut lines: Vec<String> = read(&p).lines().map(String::from).collect();
    f(&mut lines);
    std::fs::write(&p, lines.join("\n") + "\n").unwrap();
}

fn merge_err(dirs: &[PathBuf], out: &Path) -> String {
    let e = merge(dirs, out, false).unwrap_err().to_string();
    assert!(!out.join("sweep.csv").exists(), "a failed merge wrote {e}");
    e
}

/// A job array wider than the sweep (eight shards of six runs): the
/// shards past the last run are empty, and the merge of all eight, or of
/// the six that hold runs, is the unsharded sweep.
#[test]
fn more_shards_than_runs_merge() {
    let dir = temp("wide");
    let sweep = sweep_in(&dir, SIX);
    go(&sweep, &dir.join("whole"), (0, 1));
    for k in 0..8 {
        go(&sweep, &dir.join(format!("s{k}")), (k, 8));
    }
    let all: Vec<PathBuf> = (0..8).map(|k| dir.join(format!("s{k}"))).collect();
    let rows = merge(&all, &dir.join("m8"), false).unwrap();
    assert_eq!(rows, 6);
    let whole = read(&dir.join("whole").join("sweep.csv"));
    assert_eq!(read(&dir.join("m8").join("sweep.csv")), whole);
    let rows = merge(&all[..6], &dir.join("m6"), false).unwrap();
    assert_eq!(rows, 6);
    assert_eq!(read(&dir.join("m6").join("sweep.csv")), whole);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn merge_names_duplicates_gaps_shards_and_bad_rows() {
    let dir = temp("merge");
    let sweep = sweep_in(&dir, SIX);
    for k in 0..3 {
        go(&sweep, &dir.join(format!("s{k}")), (k, 3));
    }
    let all: Vec<PathBuf> = (0..3).map(|k| dir.join(format!("s{k}"))).collect();
    let n = merge(&all, &dir.join("ok"), false).unwrap();
    assert_eq!(n, 6);
    // a missing shard is named as one, not by its first gap
    let e = merge_err(&all[..2], &dir.join("m1"));
    assert!(e.contains("shard 2/3 of the sweep is missing"), "{e}");
    // a row duplicated inside one shard (was: "runs 11 to 9 are missing")
    let dup = dir.join("dup");
    copy_dir(&all[1], &dup);
    edit_rows(&dup, |l| {
        let row = l[1].clone();
        l.insert(2, row);
    });
    let e = merge_err(
        &[all[0].clone(), dup.clone(), all[2].clone()],
        &dir.join("m2"),
    );
    assert!(
        e.contains("line 3: run 1 appears twice in this shard"),
        "{e}"
    );
    // every gap is reported, each by its run numbers
    let gaps = dir.join("gaps");
    copy_dir(&all[0], &gaps);
    edit_rows(&gaps, |l| {
        l.remove(2); // run 3
        l.remove(1); // run 0
    });
    let e = merge_err(
        &[gaps.clone(), all[1].clone(), all[2].clone()],
        &dir.join("m3"),
    );
    assert!(e.contains("missing from every shard: run 0, run 3"), "{e}");
    // a row with an extra field is refused, naming the line
    let extra = dir.join("extra");
    copy_dir(&all[2], &extra);
    edit_rows(&extra, |l| l[1].push_str(",1"));
    let e = merge_err(
        &[all[0].clone(), all[1].clone(), extra.clone()],
        &dir.join("m4"),
    );
    assert!(e.contains("line 2: "), "{e}");
    assert!(
        e.contains("fields where the header has") && e.contains("--resume"),
        "{e}"
    );
    let short = dir.join("short");
    copy_dir(&all[2], &short);
    edit_rows(&short, |l| {
        let cut = l[1].rfind(',').unwrap();
        l[1].truncate(cut);
    });
    let e = merge_err(&[all[0].clone(), all[1].clone(), short], &dir.join("m5"));
    assert!(e.contains("fields where the header has"), "{e}");
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for name in ["sweep.csv", "sweep.json"] {
        std::fs::copy(from.join(name), to.join(name)).unwrap();
    }
}

fn mark_incomplete(dir: &Path) {
    let p = dir.join("sweep.json");
    std::fs::write(
        &p,
        read(&p).replace("\"complete\": true", "\"complete\": false"),
    )
    .unwrap();
}

#[test]
fn resume_keeps_a_quoted_newline_and_reruns_an_overwritten_row() {
    let dir = temp("resume");
    // a `name` axis whose values hold a newline and a comma
    let sweep = sweep_in(
        &dir,
        "[[axis]]\nkey = \"name\"\nvalues = [\"two\\nlines\", \"a, b\", \"plain\"]\n",
    );
    let whole = dir.join("whole");
    go(&sweep, &whole, (0, 1));
    let text = read(&whole.join("sweep.csv"));
    assert!(
        text.contains("\"two\nlines-0\"") || text.contains("\"two\nlines\""),
        "{text}"
    );
    // resuming a finished sweep reruns nothing (was: cut at the newline)
    let resume = SweepOptions {
        resume: true,
        ..Default::default()
    };
    mark_incomplete(&whole);
    let out = run_sweep(&sweep, &whole, resume, &|_, _| {}).unwrap();
    assert_eq!(out.ran, 0);
    assert_eq!(read(&whole.join("sweep.csv")), text);
    // a row overwritten mid-line that still starts with a number is cut
    // and run again (was: kept)
    let hurt = dir.join("hurt");
    go(&sweep, &hurt, (0, 1));
    let p = hurt.join("sweep.csv");
    let last_start = text.trim_end_matches('\n').rfind('\n').unwrap() + 1;
    let mut bytes = text.clone().into_bytes();
    for b in &mut bytes[last_start + 3..last_start + 12] {
        *b = b'#';
    }
    std::fs::write(&p, &bytes).unwrap();
    mark_incomplete(&hurt);
    let out = run_sweep(&sweep, &hurt, resume, &|_, _| {}).unwrap();
    assert_eq!(out.ran, 1);
    assert_eq!(read(&p), text);
    // a last row without its newline is run again too
    std::fs::write(&p, text.trim_end_matches('\n')).unwrap();
    mark_incomplete(&hurt);
    let out = run_sweep(&sweep, &hurt, resume, &|_, _| {}).unwrap();
    assert_eq!(out.ran, 1);
    assert_eq!(read(&p), text);
}

/// A `--force` sweep that cannot write its `sweep.json` (here a folder
/// holds the temporary name it writes through) leaves the earlier sweep
/// whole: it cut `sweep.csv` to its header first, beside a `sweep.json`
/// that still said complete.
#[test]
fn a_force_that_cannot_mark_the_sweep_unfinished_changes_nothing() {
    let dir = temp("force-fails");
    let sweep = sweep_in(&dir, SIX);
    let out = dir.join("out");
    go(&sweep, &out, (0, 1));
    let (csv, json) = (read(&out.join("sweep.csv")), read(&out.join("sweep.json")));
    let blocker = out.join(format!(".sweep.json.{}.partial", std::process::id()));
    std::fs::create_dir(&blocker).unwrap();
    let opts = SweepOptions {
        force: true,
        ..Default::default()
    };
    assert!(run_sweep(&sweep, &out, opts, &|_, _| {}).is_err());
    assert_eq!(read(&out.join("sweep.csv")), csv);
    assert_eq!(read(&out.join("sweep.json")), json);
    std::fs::remove_dir(&blocker).unwrap();
}

/// A `--force` of a changed sweep that stops after marking the folder
/// unfinished (a run folder in use) leaves nothing a `--resume` of the
/// new sweep takes for its own: the old rows beside a sweep.json with the
/// new sweep's fingerprint were resumed and marked complete.
#[test]
fn a_stopped_force_leaves_nothing_the_new_sweep_resumes() {
    let dir = temp("force-stopped");
    let out = dir.join("out");
    let old = sweep_in(&dir, &format!("keep = \"all\"\n{SIX}"));
    go(&old, &out, (0, 1));
    let changed = sweep_in(
        &dir,
        "keep = \"all\"\n[[axis]]\nkey = \"deadzone.br\"\nvalues = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]\n",
    );
    let busy = tsfuzzy_lab::outdir::OutDir::lock(&out.join("runs/000002")).unwrap();
    let force = SweepOptions {
        force: true,
        ..Default::default()
    };
    let e = run_sweep(&changed, &out, force, &|_, _| {}).unwrap_err();
    assert!(e.to_string().contains("in use"), "{e}");
    drop(busy);
    let resume = SweepOptions {
        resume: true,
        ..Default::default()
    };
    let e = run_sweep(&changed, &out, resume, &|_, _| {}).unwrap_err();
    assert!(
        e.to_string().contains("changed since this sweep started"),
        "{e}"
    );
}

/// A sweep written by an earlier tsfuzzy (fewer metric columns: here
/// without `saturated_share`) is refused on resume and merge with the
/// columns named and the version said, not just "not this sweep's".
#[test]
fn a_sweep_of_another_version_is_named_as_such() {
    let dir = temp("version");
    let sweep = sweep_in(&dir, SIX);
    let (old, new) = (dir.join("old"), dir.join("new"));
    go(&sweep, &old, (0, 2));
    go(&sweep, &new, (1, 2));
    // drop the column as an earlier version wrote the file
    let header = read(&old.join("sweep.csv"));
    let col = header
        .lines()
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == "saturated_share")
        .unwrap();
    edit_rows(&old, |lines| {
        for l in lines.iter_mut() {
            let mut f: Vec<&str> = l.split(',').collect();
            f.remove(col);
            *l = f.join(",");
        }
    });
    mark_incomplete(&old);
    let resume = SweepOptions {
        shard: (0, 2),
        resume: true,
        ..Default::default()
    };
    let e = run_sweep(&sweep, &old, resume, &|_, _| {})
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("its header is not this sweep's (it lacks saturated_share: written by another version of tsfuzzy"),
        "{e}"
    );
    // finished, as it was before the resume was asked
    let p = old.join("sweep.json");
    std::fs::write(
        &p,
        read(&p).replace("\"complete\": false", "\"complete\": true"),
    )
    .unwrap();
    let e = merge_err(&[new.clone(), old.clone()], &dir.join("merged"));
    assert!(
        e.contains("its columns differ from the first shard's (it has saturated_share besides: written by another version"),
        "{e}"
    );
}
