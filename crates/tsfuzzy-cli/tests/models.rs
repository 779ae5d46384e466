//! `tsfuzzy model export | import | identify` and `[fuzzy] from` from the
//! command line: export then import runs bit for bit as the original, the
//! adapted model comes from a run folder, a recorded run identifies a
//! model whose loop converges, and a bad file exits 2 naming its line.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tsfuzzy"))
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tsfuzzy-models-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn paper_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/chen-yu.toml")
}

fn run_in(dir: &Path, args: &[&str]) -> Output {
    bin().args(args).current_dir(dir).output().unwrap()
}

fn ok(dir: &Path, args: &[&str]) -> Output {
    let o = run_in(dir, args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// `tsfuzzy model import NAME --scenario SCENARIO --out x.toml` in `dir`.
fn import(dir: &Path, name: &str, scenario: &str) -> Output {
    run_in(
        dir,
        &[
            "model",
            "import",
            name,
            "--scenario",
            scenario,
            "--out",
            "x.toml",
        ],
    )
}

fn read(p: PathBuf) -> String {
    std::fs::read_to_string(p).unwrap()
}

#[test]
fn export_then_import_runs_bit_for_bit_like_the_original() {
    let dir = temp_dir("roundtrip");
    let paper = paper_path();
    let paper = paper.to_str().unwrap();
    ok(&dir, &["run", paper, "--out", "orig", "--quiet"]);
    for ext in ["fis", "fll"] {
        let model = format!("m.{ext}");
        ok(&dir, &["model", "export", paper, "--out", &model]);
        let s2 = format!("s-{ext}.toml");
        ok(
            &dir,
            &["model", "import", &model, "--scenario", paper, "--out", &s2],
        );
        let out = format!("r-{ext}");
        ok(&dir, &["run", &s2, "--out", &out, "--quiet"]);
        assert!(
            read(dir.join(&out).join("trajectory.csv")) == read(dir.join("orig/trajectory.csv")),
            "{ext}: the imported scenario's run differs"
        );
    }
    // and a scenario that names the file in [fuzzy] from
    let text = read(paper_path().to_path_buf());
    let start = text.find("[fuzzy]").unwrap();
    let end = text[start..].find("[controller]").unwrap() + start;
    let mut from = format!(
        "{}[fuzzy]\nfrom = \"m.fll\"\n\n{}",
        &text[..start],
        &text[end..]
    );
    from = from
        .lines()
        .filter(|l| !l.starts_with("a_hat0") && !l.starts_with("b_hat0"))
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(dir.join("from.toml"), from).unwrap();
    ok(&dir, &["run", "from.toml", "--out", "r-from", "--quiet"]);
    assert!(read(dir.join("r-from/trajectory.csv")) == read(dir.join("orig/trajectory.csv")));
    // the run folder's scenario.toml holds the rule base written out
    assert!(read(dir.join("r-from/scenario.toml")).contains("peaks = [["));
    // an earlier export is replaced with --force (and only with it)
    for ext in ["fis", "fll"] {
        let model = format!("m.{ext}");
        let o = run_in(&dir, &["model", "export", paper, "--out", &model]);
        assert_eq!(o.status.code(), Some(2));
        ok(
            &dir,
            &["model", "export", paper, "--out", &model, "--force"],
        );
        // but not once a coefficient was tuned by hand (an FLL was taken
        // as an export by its comment line alone): in an FLL any edit (its
        // checksum), in a .fis one that leaves tsfuzzy's number form
        let edit = if ext == "fll" { "120.5" } else { "1.205e2" };
        let tuned = read(dir.join(&model)).replacen("150.65197799455322", edit, 1);
        assert_ne!(
            tuned,
            read(dir.join(&model)),
            "{ext}: the coefficient is there"
        );
        std::fs::write(dir.join(&model), &tuned).unwrap();
        let o = run_in(
            &dir,
            &["model", "export", paper, "--out", &model, "--force"],
        );
        assert_eq!(o.status.code(), Some(2), "{ext}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains("was not written by"),
            "{ext}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert_eq!(read(dir.join(&model)), tuned, "{ext}");
        std::fs::remove_file(dir.join(&model)).unwrap();
        ok(&dir, &["model", "export", paper, "--out", &model]);
    }
    // an FLL without the checksum (standard output redirected) is not told
    // from one edited by hand in tsfuzzy's number form: the user's
    let o = ok(&dir, &["model", "export", paper, "--format", "fll"]);
    std::fs::write(dir.join("plain.fll"), &o.stdout).unwrap();
    let o = run_in(
        &dir,
        &["model", "export", paper, "--out", "plain.fll", "--force"],
    );
    assert_eq!(o.status.code(), Some(2));
    // the export went to stdout without --out, and with `--out -` (which
    // wrote a file named `-`)
    let o = ok(&dir, &["model", "export", paper, "--format", "fll"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("defuzzifier: WeightedAverage"));
    let o = ok(
        &dir,
        &["model", "export", paper, "--format", "fis", "--out", "-"],
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("[System]"));
    let o = ok(&dir, &["export", paper, "--lang", "c", "--out", "-"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("Generated by `tsfuzzy export"));
    assert!(!dir.join("-").exists());
    // a --format that the --out's extension contradicts is refused (FLL
    // text in a .fis that nothing reads back)
    for (format, file) in [("fll", "x.fis"), ("fis", "x.fll")] {
        let o = run_in(
            &dir,
            &["model", "export", paper, "--format", format, "--out", file],
        );
        assert_eq!(o.status.code(), Some(2), "{format} {file}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(&format!("--format {format}")), "{err}");
        assert!(!dir.join(file).exists());
    }
}

#[test]
fn the_adapted_model_comes_from_a_run_folder() {
    let dir = temp_dir("adapted");
    let paper = paper_path();
    ok(
        &dir,
        &["run", paper.to_str().unwrap(), "--out", "r", "--quiet"],
    );
    let o = ok(
        &dir,
        &["model", "export", "r", "--at", "end", "--format", "fis"],
    );
    let fis = String::from_utf8_lossy(&o.stdout).into_owned();
    // the last row's b_hat_1 is rule 1's b in the FIS
    let csv = read(dir.join("r/trajectory.csv"));
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let last: Vec<&str> = csv.lines().last().unwrap().split(',').collect();
    let col = |n: &str| last[header.iter().position(|h| *h == n).unwrap()];
    // every rule's numbers are the last row's (rule 5 adapts the most; the
    // row count, 1001, is not the column count, 70)
    assert_eq!(csv.lines().count(), 1002);
    let mut moved = false;
    for i in 1..=9 {
        let line = fis
            .lines()
            .find(|l| l.starts_with(&format!("MF{i}='r{i}'")))
            .unwrap();
        let nums: Vec<f64> = line
            .split('[')
            .nth(1)
            .unwrap()
            .trim_end_matches(']')
            .split_whitespace()
            .map(|x| x.parse().unwrap())
            .collect();
        for j in 1..=4 {
            assert_eq!(
                nums[j - 1],
                col(&format!("a_hat_{i}_{j}")).parse::<f64>().unwrap()
            );
        }
        assert_eq!(nums[4], col(&format!("b_hat_{i}")).parse::<f64>().unwrap());
        moved |= nums[4] != [1.9, 1.9, 2.9, 1.9, 1.9, 1.9, 1.9, 1.9, 2.9][i - 1];
    }
    assert!(moved, "the estimates adapted during the run");
    // a run of fewer rows than columns (3 rows here) exports too
    let short = read(paper.clone()).replace("record_every = 10", "record_every = 5000");
    std::fs::write(dir.join("short.toml"), short).unwrap();
    ok(&dir, &["run", "short.toml", "--out", "short", "--quiet"]);
    assert_eq!(read(dir.join("short/trajectory.csv")).lines().count(), 4);
    ok(
        &dir,
        &["model", "export", "short", "--at", "end", "--format", "fll"],
    );
    // the end of a run that diverged exports with a warning that says so
    let diverging = read(paper.clone())
        .replace("divergence_limit = 1e6", "divergence_limit = 0.7")
        .replace("duration = 10.0", "duration = 1.0");
    std::fs::write(dir.join("diverging.toml"), diverging).unwrap();
    let o = run_in(&dir, &["run", "diverging.toml", "--out", "div", "--quiet"]);
    assert_eq!(
        o.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let o = ok(
        &dir,
        &["model", "export", "div", "--at", "end", "--format", "fll"],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("warning: div: the run diverged at t = "),
        "{err}"
    );
    // a trajectory cut short after the run is refused (its last row was
    // exported as the run's end), and so is a folder that is not a run
    let text = read(dir.join("r/trajectory.csv"));
    let cut: Vec<&str> = text.lines().take(500).collect();
    std::fs::write(dir.join("r/trajectory.csv"), cut.join("\n") + "\n").unwrap();
    std::fs::create_dir_all(dir.join("empty")).unwrap();
    for (folder, words) in [
        (
            "r",
            "has 499 rows, but summary.json says the run recorded 1001",
        ),
        ("empty", "is not a run folder (no trajectory.csv)"),
    ] {
        for command in [
            &["model", "export", folder, "--at", "end", "--format", "fll"][..],
            &["report", folder][..],
        ] {
            let o = run_in(&dir, command);
            let err = String::from_utf8_lossy(&o.stderr);
            assert_ne!(o.status.code(), Some(0), "{command:?}");
            assert!(err.contains(words), "{command:?}: {err}");
        }
    }
    // --at end of a scenario file is refused
    let o = run_in(
        &dir,
        &[
            "model",
            "export",
            paper.to_str().unwrap(),
            "--at",
            "end",
            "--format",
            "fis",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--at"));
}

#[test]
fn a_recorded_run_identifies_a_model_whose_loop_converges() {
    let dir = temp_dir("identify");
    let paper = paper_path();
    // 20 s of tracking a sine, every step recorded
    let rec = read(paper.clone())
        .replace("record_every = 10", "record_every = 1")
        .replace("duration = 10.0", "duration = 20.0")
        + "\n[reference]\nkind = \"sine\"\namplitude = 1.5\nfrequency = 1.0\n";
    std::fs::write(dir.join("rec.toml"), rec).unwrap();
    ok(&dir, &["run", "rec.toml", "--out", "rec", "--quiet"]);
    let o = ok(
        &dir,
        &[
            "model",
            "identify",
            "rec/trajectory.csv",
            "--scenario",
            paper.to_str().unwrap(),
            "--out",
            "fitted.toml",
            "--u-column",
            "phi",
        ],
    );
    let report = String::from_utf8_lossy(&o.stdout);
    assert!(
        report.contains("RMS residual") && report.contains("rank"),
        "{report}"
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("central differences"));
    assert!(read(dir.join("fitted.toml")).starts_with("# Written by `tsfuzzy model identify`"));
    let o = ok(&dir, &["run", "fitted.toml", "--out", "fitted"]);
    let summary: serde_json::Value =
        serde_json::from_str(&read(dir.join("fitted/summary.json"))).unwrap();
    assert_eq!(
        summary["diverged"],
        false,
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert!(summary["final_z_norm"].as_f64().unwrap() < 1e-2);
    // the controller of it exports to C
    ok(
        &dir,
        &["export", "fitted.toml", "--lang", "c", "--out", "fitted.h"],
    );
    // a second identify into the same file needs --force; the input never
    let args = [
        "model",
        "identify",
        "rec/trajectory.csv",
        "--scenario",
        "fitted.toml",
        "--out",
        "fitted.toml",
        "--u-column",
        "phi",
    ];
    let o = run_in(&dir, &args);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("is the file being read"));
    // a data file that cannot be read is exit 1, as a scenario's (it was
    // exit 2, "invalid scenario"); an empty --u-column names the flag; a
    // header with spaces after its commas is read by its names
    let identify = |data: &str, u: &str| {
        run_in(
            &dir,
            &[
                "model",
                "identify",
                data,
                "--scenario",
                paper.to_str().unwrap(),
                "--out",
                "again.toml",
                "--u-column",
                u,
            ],
        )
    };
    for (data, u, code, words) in [
        ("nowhere.csv", "phi", 1, "nowhere.csv"),
        ("rec", "phi", 1, "is a folder, not a CSV file"),
        (
            "rec/trajectory.csv",
            "",
            2,
            "--u-column: `` has an empty column name",
        ),
        (
            "rec/trajectory.csv",
            "phi+",
            2,
            "--u-column: `phi+` has an empty column name",
        ),
    ] {
        let o = identify(data, u);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(code), "{data} {u}: {err}");
        assert!(err.contains(words), "{data} {u}: {err}");
    }
    let text = read(dir.join("rec/trajectory.csv"));
    let (head, rest) = text.split_once('\n').unwrap();
    std::fs::write(
        dir.join("spaced.csv"),
        format!("{}\n{rest}", head.replace(',', ", ")),
    )
    .unwrap();
    let o = identify("spaced.csv", "phi");
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // a number that is not finite is named by its own line and column (the
    // fit's own check counted samples, one off once central differences
    // drop the first row); a column the fit reads given twice is refused
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut fields: Vec<&str> = lines[3].split(',').collect();
    fields[2] = "NaN";
    lines[3] = fields.join(",");
    std::fs::write(dir.join("nan.csv"), lines.join("\n") + "\n").unwrap();
    // CRLF line ends count one line each (the reader's own position was
    // one line short there)
    std::fs::write(dir.join("crlf.csv"), lines.join("\r\n") + "\r\n").unwrap();
    // a blank line (which the reader skips) still counts as a line, one
    // two lines before the bad row and one just before it
    lines.insert(2, String::new());
    std::fs::write(dir.join("blank.csv"), lines.join("\n") + "\n").unwrap();
    lines.insert(4, String::new());
    std::fs::write(dir.join("blanks.csv"), lines.join("\n") + "\n").unwrap();
    let twice: String = text
        .lines()
        .enumerate()
        .map(|(k, l)| format!("{l},{}\n", if k == 0 { "z1" } else { "0" }))
        .collect();
    std::fs::write(dir.join("twice.csv"), twice).unwrap();
    let last = head.split(',').count() + 1;
    for (data, words) in [
        (
            "nan.csv",
            "nan.csv line 4: column z2 is `NaN`, not a finite number".to_string(),
        ),
        (
            "crlf.csv",
            "crlf.csv line 4: column z2 is `NaN`, not a finite number".to_string(),
        ),
        (
            "blank.csv",
            "blank.csv line 5: column z2 is `NaN`, not a finite number".to_string(),
        ),
        (
            "blanks.csv",
            "blanks.csv line 6: column z2 is `NaN`, not a finite number".to_string(),
        ),
        (
            "twice.csv",
            format!("the header has column z1 2 times (columns 2, {last})"),
        ),
    ] {
        let o = identify(data, "phi");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{data}: {err}");
        assert!(err.contains(&words), "{data}: {err}");
    }
}

#[test]
fn a_bad_model_file_exits_2_naming_the_file_and_line() {
    let dir = temp_dir("bad");
    let paper = paper_path();
    let paper = paper.to_str().unwrap();
    ok(&dir, &["model", "export", paper, "--out", "m.fis"]);
    let good = read(dir.join("m.fis"));
    let cases = [
        (
            "mamdani.fis",
            good.replace("Type='sugeno'", "Type='mamdani'"),
            "line 3",
            "Mamdani",
        ),
        (
            "min.fis",
            good.replace("AndMethod='prod'", "AndMethod='min'"),
            "line 8",
            "'prod'",
        ),
        (
            "or.fis",
            good.replace("1 1 0 0 0, 1 (1) : 1", "1 1 0 0 0, 1 (1) : 2"),
            "line",
            "OR rule",
        ),
        (
            "truncated.fis",
            good.lines().take(40).collect::<Vec<_>>().join("\n"),
            "line",
            "",
        ),
        ("unknown.txt", good.clone(), "", ".fis (MATLAB) or .fll"),
    ];
    for (name, text, line, words) in cases {
        std::fs::write(dir.join(name), text).unwrap();
        let o = import(&dir, name, paper);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(
            err.contains(name) && err.contains(line) && err.contains(words),
            "{name}: {err}"
        );
        assert!(!dir.join("x.toml").exists());
    }
    // a model file that cannot be read is an I/O error (exit 1), as a
    // scenario's; a [fuzzy] from that names no model file is not read
    std::fs::create_dir_all(dir.join("folder.fis")).unwrap();
    for (name, words) in [
        ("missing.fis", "No such file"),
        ("folder.fis", "is a folder, not a model file"),
    ] {
        let o = import(&dir, name, paper);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{name}: {err}");
        assert!(err.contains(name) && err.contains(words), "{name}: {err}");
    }
    let from: Vec<String> = read(paper_path())
        .replace(
            "premises = [1, 2]\npeaks = [[-3.141592653589793, 0.0, 3.141592653589793],\n         [-3.141592653589793, 0.0, 3.141592653589793]]",
            "from = \"\"",
        )
        .lines()
        .filter(|l| !l.starts_with("a_hat0") && !l.starts_with("b_hat0"))
        .map(str::to_string)
        .collect();
    std::fs::write(dir.join("from.toml"), from.join("\n")).unwrap();
    let o = run_in(&dir, &["check", "from.toml"]);
    let out = String::from_utf8_lossy(&o.stdout) + String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{out}");
    assert!(
        out.contains("fuzzy.from") && out.contains("extension must be .fis"),
        "{out}"
    );
    // an --out that is the user's own file is left alone
    std::fs::write(dir.join("mine.fis"), "[System]\nName='mine'\n").unwrap();
    let o = run_in(
        &dir,
        &["model", "export", paper, "--out", "mine.fis", "--force"],
    );
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(read(dir.join("mine.fis")), "[System]\nName='mine'\n");
}

#[test]
fn premises_in_any_order_keep_their_rules_through_export_and_import() {
    let dir = temp_dir("order");
    // z2 before z1: rule i's gains follow that order
    let text = read(paper_path())
        .replace("premises = [1, 2]", "premises = [2, 1]")
        .replace(
            "gamma_b = [1000.5, 1000.5, 1000.5, 1000.5, 1000.5, 1000.5, 1000.5, 1000.5, 1000.5]",
            "gamma_b = [900.0, 1000.0, 1100.0, 1200.0, 1300.0, 1400.0, 1500.0, 1600.0, 1700.0]",
        );
    assert!(text.contains("premises = [2, 1]") && text.contains("gamma_b = [900.0"));
    std::fs::write(dir.join("swapped.toml"), text).unwrap();
    ok(&dir, &["run", "swapped.toml", "--out", "a", "--quiet"]);
    for ext in ["fis", "fll"] {
        let model = format!("m.{ext}");
        ok(&dir, &["model", "export", "swapped.toml", "--out", &model]);
        let s2 = format!("s2-{ext}.toml");
        ok(
            &dir,
            &[
                "model",
                "import",
                &model,
                "--scenario",
                "swapped.toml",
                "--out",
                &s2,
            ],
        );
        assert!(read(dir.join(&s2)).contains("premises = [2, 1]"));
        let out = format!("b-{ext}");
        ok(&dir, &["run", &s2, "--out", &out, "--quiet"]);
        assert!(
            read(dir.join(&out).join("trajectory.csv")) == read(dir.join("a/trajectory.csv")),
            "{ext}: the rules lost their gains"
        );
    }
}
