//! Sweeps: a grid equals separate runs, shards merge to the unsharded
//! sweep, a killed sweep resumed equals an uninterrupted one, Monte Carlo
//! rows do not depend on the thread count, and invalid runs are rows.

use std::path::{Path, PathBuf};
use tsfuzzy::output::NullSink;
use tsfuzzy::{run, Scenario, Setup};
use tsfuzzy_lab::sweep::{merge, run_sweep, Sweep, SweepOptions};

/// One CSV line's fields (a CSV reader on the line).
fn split_csv_line(line: &str) -> Vec<String> {
    csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(line.as_bytes())
        .records()
        .next()
        .map(|r| r.unwrap().iter().map(String::from).collect())
        .unwrap_or_else(|| vec![String::new()])
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tsfuzzy-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A sweep over a 1 s version of the paper scenario, written into `dir`.
fn sweep_in(dir: &Path, body: &str) -> Sweep {
    let base = std::fs::read_to_string(root().join("scenarios/chen-yu.toml"))
        .unwrap()
        .replace("duration = 10.0", "duration = 1.0");
    std::fs::write(dir.join("base.toml"), base).unwrap();
    let text = format!("base = \"base.toml\"\n{body}");
    std::fs::write(dir.join("sweep.toml"), &text).unwrap();
    Sweep::load(&dir.join("sweep.toml")).unwrap_or_else(|e| panic!("{e}"))
}

/// Asserts that the sweep file `body` (on `dir`'s base) is refused when
/// loaded with an issue at `key` whose message holds `words`.
fn assert_refused(dir: &Path, body: &str, key: &str, words: &str) {
    std::fs::write(
        dir.join("bad.toml"),
        format!("base = \"base.toml\"\n{body}"),
    )
    .unwrap();
    let e = Sweep::load(&dir.join("bad.toml")).unwrap_err();
    assert!(
        e.issues()
            .iter()
            .any(|i| i.key == key && i.message.contains(words)),
        "expected {key}: {words} in {e}"
    );
}

/// `sweep` resumed into `dir` with `opts`.
fn resume(
    sweep: &Sweep,
    dir: &Path,
    opts: SweepOptions,
) -> Result<tsfuzzy_lab::sweep::SweepOutcome, tsfuzzy_lab::Error> {
    run_sweep(
        sweep,
        dir,
        SweepOptions {
            resume: true,
            ..opts
        },
        &|_, _| {},
    )
}

fn go(sweep: &Sweep, dir: &Path, opts: SweepOptions) {
    run_sweep(sweep, dir, opts, &|_, _| {}).unwrap();
}

fn csv(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("sweep.csv")).unwrap()
}

const GRID: &str = "[[axis]]\nkey = \"deadzone.br\"\nvalues = [0.5, 1.0]\n\n[[axis]]\nkey = \"plant.params.k\"\nvalues = [30.0, 40.0, 50.0]\n";

#[test]
fn a_2x3_grid_equals_six_separate_runs() {
    let dir = temp("grid");
    let sweep = sweep_in(&dir, GRID);
    assert_eq!(sweep.total, 6);
    go(&sweep, &dir.join("out"), SweepOptions::default());
    let text = csv(&dir.join("out"));
    let mut lines = text.lines();
    let header = split_csv_line(lines.next().unwrap());
    assert_eq!(&header[..3], ["run", "deadzone.br", "plant.params.k"]);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let rows: Vec<Vec<String>> = lines.map(split_csv_line).collect();
    assert_eq!(rows.len(), 6);
    let base = Scenario::from_path(&dir.join("base.toml")).unwrap();
    let mut i = 0;
    for br in [0.5, 1.0] {
        for k in [30.0, 40.0, 50.0] {
            let row = &rows[i];
            assert_eq!(row[col("run")], i.to_string());
            assert_eq!(row[col("deadzone.br")].parse::<f64>().unwrap(), br);
            assert_eq!(row[col("plant.params.k")].parse::<f64>().unwrap(), k);
            let mut s = base.clone();
            s.deadzone.br = br;
            s.plant.params.insert("k".into(), k);
            let summary = run(&Setup::new(&s).unwrap(), &mut NullSink).unwrap();
            assert_eq!(
                row[col("iae_z1")].parse::<f64>().unwrap(),
                summary.iae_z1,
                "run {i}"
            );
            assert_eq!(
                row[col("final_z_norm")].parse::<f64>().unwrap(),
                summary.final_z_norm
            );
            assert_eq!(
                row[col("final_z4")].parse::<f64>().unwrap(),
                summary.final_z[3]
            );
            assert_eq!(row[col("diverged")], summary.diverged.to_string());
            i += 1;
        }
    }
}

#[test]
fn shards_merged_equal_the_unsharded_sweep() {
    let dir = temp("shards");
    let sweep = sweep_in(&dir, &format!("seed = 3\nsamples = 2\n{GRID}\n[[axis]]\nkey = \"plant.z0[0]\"\nnormal = [0.6, 0.1, 0.3, 0.9]\n"));
    assert_eq!(sweep.total, 12);
    go(&sweep, &dir.join("all"), SweepOptions::default());
    for k in 0..2 {
        go(
            &sweep,
            &dir.join(format!("s{k}")),
            SweepOptions {
                shard: (k, 2),
                ..Default::default()
            },
        );
    }
    let rows = merge(
        &[dir.join("s1"), dir.join("s0")],
        &dir.join("merged"),
        false,
    )
    .unwrap();
    assert_eq!(rows, 12);
    assert_eq!(csv(&dir.join("merged")), csv(&dir.join("all")));
    // a missing shard, or the same shard twice, fails loudly
    let e = merge(&[dir.join("s0")], &dir.join("m2"), false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing"), "{e}");
    let e = merge(
        &[dir.join("s0"), dir.join("s0"), dir.join("s1")],
        &dir.join("m3"),
        false,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("are both shard 0/2"), "{e}");
    assert!(!dir.join("m3/sweep.csv").exists());
}

#[test]
fn a_killed_sweep_resumed_equals_an_uninterrupted_one() {
    let dir = temp("resume");
    let sweep = sweep_in(&dir, &format!("seed = 11\nsamples = 4\n{GRID}\n[[axis]]\nkey = \"estimator.gamma_b\"\nlog_uniform = [100.0, 5000.0]\n"));
    let small = SweepOptions {
        chunk: 5,
        ..Default::default()
    };
    go(&sweep, &dir.join("whole"), small);
    let whole = csv(&dir.join("whole"));
    // the state a kill leaves: some complete rows, a torn line, an
    // incomplete manifest
    go(&sweep, &dir.join("cut"), small);
    let keep: usize = whole.lines().take(9).map(|l| l.len() + 1).sum();
    let torn = &whole[..keep + 17];
    std::fs::write(dir.join("cut/sweep.csv"), torn).unwrap();
    let manifest = std::fs::read_to_string(dir.join("cut/sweep.json"))
        .unwrap()
        .replace("\"complete\": true", "\"complete\": false");
    std::fs::write(dir.join("cut/sweep.json"), manifest).unwrap();
    // without --resume the sweep refuses to touch it
    assert!(run_sweep(&sweep, &dir.join("cut"), small, &|_, _| {}).is_err());
    let out = resume(&sweep, &dir.join("cut"), small).unwrap();
    assert_eq!(out.ran, 24 - 8);
    assert_eq!(csv(&dir.join("cut")), whole);
    // resuming a finished sweep does nothing and writes no row twice
    let again = resume(&sweep, &dir.join("cut"), small).unwrap();
    assert_eq!(again.ran, 0);
    assert_eq!(csv(&dir.join("cut")), whole);
    // a blank line after the last row is no row, and is cut
    std::fs::write(dir.join("cut/sweep.csv"), format!("{whole}\n")).unwrap();
    let blank = resume(&sweep, &dir.join("cut"), small).unwrap();
    assert_eq!(blank.ran, 0);
    assert_eq!(csv(&dir.join("cut")), whole);
    // a sweep that changed since is refused as the user's input, the rows
    // left as they are
    let other = sweep_in(&dir, &format!("seed = 12\nsamples = 4\n{GRID}\n[[axis]]\nkey = \"estimator.gamma_b\"\nlog_uniform = [100.0, 5000.0]\n"));
    let e = resume(&other, &dir.join("cut"), small).unwrap_err();
    assert!(e.is_invalid_input(), "{e}");
    assert!(
        e.to_string().contains("changed since this sweep started"),
        "{e}"
    );
    assert_eq!(csv(&dir.join("cut")), whole);
    // a row changed in the middle: not a kill's torn last line, so refused
    // (cutting there would drop the rows after it)
    let mut lines: Vec<String> = whole.lines().map(str::to_string).collect();
    lines[5] = lines[5].replacen(',', ";", 1);
    let edited = lines.join("\n") + "\n";
    std::fs::write(dir.join("cut/sweep.csv"), &edited).unwrap();
    let e = resume(&sweep, &dir.join("cut"), small).unwrap_err();
    assert!(e.is_invalid_input(), "{e}");
    assert!(e.to_string().contains("line 6 is not the next row"), "{e}");
    assert_eq!(csv(&dir.join("cut")), edited);
    // and so is a file with another header
    std::fs::write(dir.join("cut/sweep.csv"), "run,x\n0,1\n").unwrap();
    let e = resume(&sweep, &dir.join("cut"), small).unwrap_err();
    assert!(e.is_invalid_input(), "{e}");
    assert!(
        e.to_string().contains("its header is not this sweep's"),
        "{e}"
    );
}

#[test]
fn monte_carlo_rows_do_not_depend_on_the_thread_count() {
    let dir = temp("threads");
    let sweep = sweep_in(
        &dir,
        "seed = 42\nsamples = 16\n[[axis]]\nkey = \"plant.params.k\"\nuniform = [30.0, 50.0]\n\n[[axis]]\nkey = \"deadzone.bl\"\nnormal = [-0.75, 0.2, -1.5, 0.0]\n",
    );
    for t in [1, 2] {
        go(
            &sweep,
            &dir.join(format!("t{t}")),
            SweepOptions {
                threads: Some(t),
                chunk: 7,
                ..Default::default()
            },
        );
    }
    assert_eq!(csv(&dir.join("t1")), csv(&dir.join("t2")));
    // the draws lie in their bounds and vary
    let text = csv(&dir.join("t1"));
    let mut lines = text.lines();
    let head = split_csv_line(lines.next().unwrap());
    let kcol = head.iter().position(|h| h == "plant.params.k").unwrap();
    let ks: Vec<f64> = lines
        .map(|l| split_csv_line(l)[kcol].parse().unwrap())
        .collect();
    assert!(ks.iter().all(|k| (30.0..50.0).contains(k)));
    assert!(ks.windows(2).any(|w| w[0] != w[1]));
    // another seed gives other draws
    let other = sweep_in(
        &temp("threads2"),
        "seed = 43\nsamples = 16\n[[axis]]\nkey = \"plant.params.k\"\nuniform = [30.0, 50.0]\n",
    );
    assert_ne!(other.params(0), sweep.params(0)[..1].to_vec());
}

#[test]
fn invalid_runs_are_counted_not_fatal_and_bad_axes_are_refused() {
    let dir = temp("invalid");
    let sweep = sweep_in(
        &dir,
        "[[axis]]\nkey = \"deadzone.br\"\nvalues = [0.5, -0.5, 1.0]\n",
    );
    let out = run_sweep(
        &sweep,
        &dir.join("out"),
        SweepOptions::default(),
        &|_, _| {},
    )
    .unwrap();
    assert_eq!((out.shard_runs, out.invalid), (3, 1));
    let text = csv(&dir.join("out"));
    let bad = text.lines().nth(2).unwrap();
    assert!(
        bad.contains("\"invalid scenario: deadzone.br: must be >= 0"),
        "{bad}"
    );
    // a sweep whose every run is invalid draws nothing, and says why
    let all_bad = sweep_in(
        &temp("all-invalid"),
        "[[axis]]\nkey = \"deadzone.br\"\nvalues = [-0.5, -1.0]\n",
    );
    let d = temp("all-invalid-out");
    run_sweep(&all_bad, &d, SweepOptions::default(), &|_, _| {}).unwrap();
    let (files, notes) = tsfuzzy_lab::sweep::draw_plots_noting(&d).unwrap();
    assert!(files.is_empty(), "{files:?}");
    assert!(
        notes
            .iter()
            .any(|n| n.contains("every one of the 2 runs was invalid")),
        "{notes:?}"
    );
    // a typo in an axis key is refused when the sweep is loaded
    std::fs::write(
        dir.join("typo.toml"),
        "base = \"base.toml\"\n[[axis]]\nkey = \"deadzone.brr\"\nvalues = [1.0]\n",
    )
    .unwrap();
    let e = Sweep::load(&dir.join("typo.toml")).unwrap_err().to_string();
    assert!(
        e.contains("axis[0].key") && e.contains("not a scenario key"),
        "{e}"
    );
    std::fs::write(dir.join("two.toml"), "base = \"base.toml\"\n[[axis]]\nkey = \"deadzone.br\"\nvalues = [1.0]\nuniform = [0.0, 1.0]\n").unwrap();
    assert!(Sweep::load(&dir.join("two.toml"))
        .unwrap_err()
        .to_string()
        .contains("exactly one"));
}

#[test]
fn distributions_take_exactly_their_numbers_and_axes_only_values_their_key_holds() {
    let dir = temp("axis-values");
    let _ = sweep_in(&dir, GRID);
    for (body, key, words) in [
        // serde's arrays would take the first two and drop the rest
        (
            "[[axis]]\nkey = \"deadzone.br\"\nuniform = [0.1, 0.5, 0.9]\n",
            "axis[0].uniform",
            "invalid length 3, expected an array of 2 numbers",
        ),
        (
            "[[axis]]\nkey = \"deadzone.br\"\nlog_uniform = [0.1]\n",
            "axis[0].log_uniform",
            "invalid length 1, expected an array of 2 numbers",
        ),
        (
            "[[axis]]\nkey = \"deadzone.br\"\nnormal = [0.5, 0.1, 0.1, 0.9, 7.0]\n",
            "axis[0].normal",
            "invalid length 5, expected an array of 4 numbers",
        ),
        (
            "[[axis]]\nkey = \"deadzone.br\"\nuniform = [0.1, \"junk\"]\n",
            "axis[0].uniform[1]",
            "invalid type",
        ),
        // a normal with hardly any probability in its bounds would clamp
        // every draw to a bound
        (
            "[[axis]]\nkey = \"deadzone.br\"\nnormal = [0.0, 1e-3, 100.0, 101.0]\n",
            "axis[0].normal",
            "with probability 0.000e0",
        ),
        // a key that cannot hold the value: refused, not an error per row
        (
            "[[axis]]\nkey = \"controller.law\"\nuniform = [0.0, 1.0]\n",
            "axis[0].uniform",
            "`controller.law` cannot be 0.0",
        ),
        (
            "[[axis]]\nkey = \"deadzone.br\"\nvalues = [0.5, \"wide\"]\n",
            "axis[0].values[1]",
            "`deadzone.br` cannot be \"wide\"",
        ),
        // an integer key takes whole numbers, written as floats too, but
        // not a fraction (it was rounded, and sweep.csv recorded 2.5 for a
        // run of 3) nor a number past i64's range
        (
            "[[axis]]\nkey = \"simulation.record_every\"\nvalues = [2.0, 2.5]\n",
            "axis[0].values[1]",
            "`simulation.record_every` cannot be 2.5: invalid type: floating point `2.5`, expected a whole number >= 1 (1 records every step)",
        ),
        (
            "[[axis]]\nkey = \"simulation.record_every\"\nvalues = [2, 1e30]\n",
            "axis[0].values[1]",
            "cannot be 1000000000000000000000000000000.0: invalid type: floating point",
        ),
    ] {
        assert_refused(&dir, body, key, words);
    }
    // a drawn number for an integer key is rounded, and the row records
    // the number the run used
    let sw = sweep_in(
        &dir,
        "seed = 3\nsamples = 4\n[[axis]]\nkey = \"simulation.record_every\"\nuniform = [0.5, 20.5]\n",
    );
    for i in 0..4 {
        let v = &sw.params(i)[0];
        let toml::Value::Integer(k) = v else {
            panic!("run {i}: {v:?} is not an integer");
        };
        assert_eq!(sw.scenario(i).unwrap().simulation.record_every, *k as u64);
    }
    // whether a key is an integer comes from the scenario's types, not from
    // how the base wrote it: `k = 40` is still a float key (its draws were
    // rounded to whole numbers), and a seed the base leaves out is an
    // integer key (its draws were floats, and refused)
    let base = std::fs::read_to_string(root().join("scenarios/chen-yu.toml"))
        .unwrap()
        .replace("duration = 10.0", "duration = 1.0")
        .replace("k = 40.0", "k = 40")
        .replace("\n[simulation]", "\n[noise]\nstd = 0.001\n\n[simulation]");
    std::fs::write(dir.join("int-base.toml"), base).unwrap();
    std::fs::write(
        dir.join("int.toml"),
        "base = \"int-base.toml\"\nseed = 3\nsamples = 4\n\
         [[axis]]\nkey = \"plant.params.k\"\nuniform = [30.0, 50.0]\n\
         [[axis]]\nkey = \"noise.seed\"\nuniform = [0.0, 1000.0]\n\
         [[axis]]\nkey = \"simulation.record_every\"\nvalues = [5.0]\n",
    )
    .unwrap();
    let sw = Sweep::load(&dir.join("int.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(sw.integer, [false, true, true]);
    for i in 0..4 {
        let p = sw.params(i);
        let (toml::Value::Float(k), toml::Value::Integer(seed)) = (&p[0], &p[1]) else {
            panic!("run {i}: {p:?}");
        };
        assert!(k.fract() != 0.0, "run {i}: k = {k} was rounded");
        let sc = sw.scenario(i).unwrap();
        assert_eq!(sc.plant.params["k"], *k);
        assert_eq!(sc.noise.as_ref().unwrap().seed, *seed as u64);
        assert_eq!(sc.simulation.record_every, 5);
    }
    // values of the right type load, whatever the set-up makes of them,
    // and so do axes that build a table the base lacks between them (each
    // alone leaves the table's other fields missing)
    for body in [
        "[[axis]]\nkey = \"deadzone.br\"\nvalues = [0.5, -0.5]\n",
        "[[axis]]\nkey = \"reference.kind\"\nvalues = [\"constant\", \"step\"]\n\
         [[axis]]\nkey = \"reference.value\"\nvalues = [0.1, 0.2]\n",
    ] {
        std::fs::write(
            dir.join("good.toml"),
            format!("base = \"base.toml\"\n{body}"),
        )
        .unwrap();
        if let Err(e) = Sweep::load(&dir.join("good.toml")) {
            panic!("{body}: {e}");
        }
    }
    // a word that is no kind is refused, after a good one
    assert_refused(
        &dir,
        "[[axis]]\nkey = \"reference.kind\"\nvalues = [\"constant\", \"stair\"]\n\
         [[axis]]\nkey = \"reference.value\"\nvalues = [0.1]\n",
        "axis[0].values[1]",
        "`reference.kind` cannot be \"stair\": unknown variant",
    );
}

#[test]
fn huge_sweeps_and_unknown_metrics_are_refused_when_loaded() {
    let dir = temp("limits");
    let _ = sweep_in(&dir, GRID);
    for (body, key, words) in [
        (
            "samples = 1000000000\n[[axis]]\nkey = \"plant.params.k\"\nuniform = [30.0, 50.0]\n",
            "samples",
            "at most",
        ),
        (
            "metrics = [\"iae_z\"]\n[[axis]]\nkey = \"deadzone.br\"\nvalues = [0.5]\n",
            "metrics[0]",
            "did you mean `iae_z1`",
        ),
        (
            "samples = 3\n[[axis]]\nkey = \"deadzone.br\"\nvalues = [0.5]\n",
            "samples",
            "identical runs",
        ),
    ] {
        assert_refused(&dir, body, key, words);
    }
}

#[test]
fn overlapping_axes_are_refused() {
    let dir = temp("overlap");
    let _ = sweep_in(&dir, GRID);
    for body in [
        "[[axis]]\nkey = \"deadzone.br\"\nvalues = [0.5]\n[[axis]]\nkey = \"deadzone.br\"\nvalues = [1.0]\n",
        "[[axis]]\nkey = \"plant.z0\"\nvalues = [[0.1, 0.0, 0.0, 0.0]]\n[[axis]]\nkey = \"plant.z0[0]\"\nvalues = [0.2]\n",
    ] {
        assert_refused(&dir, body, "axis[1].key", "overlaps");
    }
}

#[test]
fn keep_all_and_keep_failed_save_the_right_run_folders() {
    let dir = temp("keep");
    // gamma_b = 1e4 diverges within a second on the paper scenario, 100 does not
    let body = "[[axis]]\nkey = \"estimator.gamma_b\"\nvalues = [100.0, 10000.0]\n";
    let all = sweep_in(&dir, &format!("keep = \"all\"\n{body}"));
    go(&all, &dir.join("all"), SweepOptions::default());
    for i in 0..2 {
        assert!(
            dir.join(format!("all/runs/{i:06}/summary.json")).is_file(),
            "run {i}"
        );
    }
    let failed = sweep_in(&dir, &format!("keep = \"failed\"\n{body}"));
    let out = run_sweep(
        &failed,
        &dir.join("failed"),
        SweepOptions::default(),
        &|_, _| {},
    )
    .unwrap();
    assert_eq!(out.diverged, 1);
    assert!(!dir.join("failed/runs/000000").exists());
    assert!(dir.join("failed/runs/000001/summary.json").is_file());
    let none = sweep_in(&dir, body);
    go(&none, &dir.join("none"), SweepOptions::default());
    assert!(!dir.join("none/runs").exists());
}

/// The distinct fill colours of the heat map's cells in an SVG (the
/// `rect`s inside the plotting area, legend ramp left out by its width).
fn cell_fills(svg: &str) -> std::collections::BTreeSet<String> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| n.tag_name().name() == "rect")
        .filter(|n| {
            n.attribute("width")
                .and_then(|w| w.parse::<f64>().ok())
                .is_some_and(|w| w > 40.0)
                && n.attribute("height")
                    .and_then(|h| h.parse::<f64>().ok())
                    .is_some_and(|h| h < 500.0)
        })
        .filter_map(|n| n.attribute("fill").map(str::to_string))
        .filter(|f| f != "#FFFFFF")
        .collect()
}

#[test]
fn heat_maps_draw_boolean_and_list_axes() {
    let dir = temp("categorical");
    let sweep = sweep_in(
        &dir,
        "metrics = [\"iae_z1\"]\n[[axis]]\nkey = \"plant.params.k\"\nvalues = [30.0, 50.0]\n\n[[axis]]\nkey = \"estimator.adapt\"\nvalues = [true, false]\n",
    );
    let out = dir.join("out");
    go(&sweep, &out, SweepOptions::default());
    let files = tsfuzzy_lab::sweep::draw_plots(&out).unwrap();
    let svg = files
        .iter()
        .find(|f| f.extension().is_some_and(|e| e == "svg"))
        .unwrap();
    let text = std::fs::read_to_string(svg).unwrap();
    // four runs with four different IAE values: four cell colours, labelled
    let csv_text = csv(&out);
    let mut lines = csv_text.lines();
    let head = split_csv_line(lines.next().unwrap());
    let j = head.iter().position(|h| h == "iae_z1").unwrap();
    let mut values: Vec<String> = lines.map(|l| split_csv_line(l)[j].clone()).collect();
    values.sort();
    values.dedup();
    assert_eq!(values.len(), 4, "{values:?}");
    let fills = cell_fills(&text);
    assert!(fills.len() >= 4, "{fills:?}");
    let doc = roxmltree::Document::parse(&text).unwrap();
    let labels: Vec<&str> = doc
        .descendants()
        .filter(|n| n.is_text())
        .filter_map(|n| n.text())
        .map(str::trim)
        .collect();
    assert!(
        labels.contains(&"true") && labels.contains(&"false"),
        "axis labels missing: {labels:?}"
    );
    // a list-valued axis too
    let dir2 = temp("list-axis");
    let sweep = sweep_in(
        &dir2,
        "metrics = [\"iae_z1\"]\n[[axis]]\nkey = \"plant.params.k\"\nvalues = [30.0, 50.0]\n\n[[axis]]\nkey = \"controller.poles\"\nvalues = [[-5.0, -5.0, -5.0, -5.0], [-4.0, -4.0, -4.0, -4.0]]\n",
    );
    let out2 = dir2.join("out");
    go(&sweep, &out2, SweepOptions::default());
    let files = tsfuzzy_lab::sweep::draw_plots(&out2).unwrap();
    let svg = files
        .iter()
        .find(|f| f.extension().is_some_and(|e| e == "svg"))
        .unwrap();
    assert!(cell_fills(&std::fs::read_to_string(svg).unwrap()).len() >= 4);
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&dir2);
}

#[test]
fn diverged_cells_are_marked_not_averaged() {
    let dir = temp("diverged-cells");
    // gamma_b = 1e5 diverges for every br; 100 and 1000 do not
    let sweep = sweep_in(
        &dir,
        "metrics = [\"final_z_norm\", \"diverged\"]\n[[axis]]\nkey = \"deadzone.br\"\nvalues = [0.25, 0.75]\n\n[[axis]]\nkey = \"estimator.gamma_b\"\nvalues = [100.0, 1000.0, 100000.0]\n",
    );
    let out = dir.join("out");
    go(&sweep, &out, SweepOptions::default());
    let csv_text = csv(&out);
    let mut lines = csv_text.lines();
    let head = split_csv_line(lines.next().unwrap());
    let (g, d) = (
        head.iter().position(|h| h == "estimator.gamma_b").unwrap(),
        head.iter().position(|h| h == "diverged").unwrap(),
    );
    let rows: Vec<Vec<String>> = lines.map(split_csv_line).collect();
    assert!(rows
        .iter()
        .filter(|r| r[g] == "100000.0")
        .all(|r| r[d] == "true"));
    assert!(rows
        .iter()
        .filter(|r| r[g] != "100000.0")
        .all(|r| r[d] == "false"));
    let (files, _) = tsfuzzy_lab::sweep::draw_plots_noting(&out).unwrap();
    let read = |stem: &str| {
        std::fs::read_to_string(
            files
                .iter()
                .find(|f| f.ends_with(format!("{stem}.svg")))
                .unwrap(),
        )
        .unwrap()
    };
    let (r, gr, b) = tsfuzzy_lab::plot::DIVERGED_COLOUR;
    let red = format!("#{r:02X}{gr:02X}{b:02X}");
    let fills = cell_fills(&read("sweep-final_z_norm"));
    assert!(fills.contains(&red), "{fills:?}");
    // the four surviving cells have their own colours, none of them the mark
    assert!(
        fills.iter().filter(|f| **f != red).count() >= 4,
        "{fills:?}"
    );
    // the share of diverged runs is a number, not a mark
    assert!(!cell_fills(&read("sweep-diverged")).contains(&red));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn one_value_axis_with_draws_shows_the_median_and_spread_and_skips_are_said() {
    let dir = temp("spread");
    let sweep = sweep_in(
        &dir,
        "seed = 5\nsamples = 6\nmetrics = [\"iae_z1\"]\n[[axis]]\nkey = \"deadzone.br\"\nvalues = [0.5, 1.0]\n\n[[axis]]\nkey = \"plant.params.k\"\nuniform = [30.0, 50.0]\n",
    );
    let out = dir.join("out");
    go(&sweep, &out, SweepOptions::default());
    let pics = tsfuzzy_lab::sweep::sweep_figures(
        &out,
        &["deadzone.br".to_string(), "plant.params.k".to_string()],
        &[true, false],
        &["iae_z1".to_string(), "no_such_metric".to_string()],
    )
    .unwrap();
    assert_eq!(pics.figures.len(), 1);
    let names: Vec<&str> = pics.figures[0]
        .series
        .iter()
        .map(|s| s.name.as_str())
        .collect();
    assert_eq!(names.len(), 3, "{names:?}");
    let (med, lo, hi) = (
        &pics.figures[0].series[0].y,
        &pics.figures[0].series[1].y,
        &pics.figures[0].series[2].y,
    );
    for k in 0..2 {
        assert!(lo[k] <= med[k] && med[k] <= hi[k] && lo[k] < hi[k]);
    }
    assert!(
        pics.notes.iter().any(|n| n.contains("no_such_metric")),
        "{:?}",
        pics.notes
    );
    // a metric empty in every run (no [reference], no u_max, nothing
    // diverged): no blank picture, a note instead
    let empty = ["rms_ey", "saturated_share", "diverged_at"].map(String::from);
    let pics = tsfuzzy_lab::sweep::sweep_figures(
        &out,
        &["deadzone.br".to_string(), "plant.params.k".to_string()],
        &[true, false],
        &empty,
    )
    .unwrap();
    assert!(pics.figures.is_empty(), "{:?}", pics.figures.len());
    for m in &empty {
        assert!(
            pics.notes
                .iter()
                .any(|n| n.starts_with(&format!("{m} has no value in any run"))),
            "{m}: {:?}",
            pics.notes
        );
    }
    // three value axes: nothing drawn, and it says why
    let pics = tsfuzzy_lab::sweep::sweep_figures(
        &out,
        &[
            "deadzone.br".to_string(),
            "plant.params.k".to_string(),
            "run".to_string(),
        ],
        &[true, true, true],
        &["iae_z1".to_string()],
    )
    .unwrap();
    assert!(pics.figures.is_empty() && pics.heat_maps.is_empty());
    assert!(
        pics.notes.iter().any(|n| n.contains("3 value axes")),
        "{:?}",
        pics.notes
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_sweep_in_lockstep_batches_equals_the_run_by_run_sweep_byte_for_byte() {
    let dir = temp("batch");
    // 2 x 2 x 2 x 2 x 5 = 80 runs of mixed structures: the certainty-
    // equivalence law takes the scalar loop, the coordinates and the frozen
    // estimates make four batch structures, m = -1 is an invalid row, and
    // the gains differ per run
    let body = "seed = 7\nsamples = 5\n\
        [[axis]]\nkey = \"controller.law\"\nvalues = [\"paper\", \"certainty-equivalence\"]\n\
        [[axis]]\nkey = \"deadzone.m\"\nvalues = [1.0, -1.0]\n\
        [[axis]]\nkey = \"plant.coordinates\"\nvalues = [\"normal-form\", \"physical\"]\n\
        [[axis]]\nkey = \"estimator.adapt\"\nvalues = [true, false]\n\
        [[axis]]\nkey = \"plant.params.k\"\nuniform = [30.0, 50.0]\n";
    let sweep = sweep_in(&dir, body);
    assert_eq!(sweep.total, 80);
    // where the CPU can, half of the valid runs go in lockstep: five of each
    // of the four structures, enough for a batch
    let lockstep = (0..80)
        .filter(|&i| {
            let setup = Setup::new(&sweep.scenario(i).unwrap());
            setup.is_ok_and(|s| tsfuzzy::sim::runs_in_lockstep(&s))
        })
        .count();
    if tsfuzzy::sim::runs_in_lockstep(&Setup::new(&Scenario::paper()).unwrap()) {
        assert_eq!(lockstep, 20);
    }
    let mut texts = vec![];
    // one chunk (the structures' runs batched), and chunks of 30 (some
    // groups too small for a batch)
    for (name, batch, threads, chunk) in [
        ("one", false, 1, 256),
        ("batched", true, 2, 256),
        ("batched1", true, 1, 256),
        ("chunks", true, 2, 30),
    ] {
        let out = dir.join(name);
        let opts = SweepOptions {
            batch,
            threads: Some(threads),
            chunk,
            ..Default::default()
        };
        let outcome = run_sweep(&sweep, &out, opts, &|_, _| {}).unwrap();
        assert_eq!(outcome.ran, 80);
        texts.push((csv(&out), outcome));
    }
    assert_eq!(texts[0].0, texts[1].0, "batched on 2 threads");
    assert_eq!(texts[0].0, texts[2].0, "batched on 1 thread");
    assert_eq!(texts[0].0, texts[3].0, "batched in chunks of 30");
    assert_eq!(texts[0].1, texts[1].1);
    let o = &texts[0].1;
    assert_eq!(o.invalid, 40, "{o:?}");
}

/// `paired = true`: draw `j` of every grid point is the same (common
/// random numbers), so two designs meet the same seeds and loads; without
/// it every run draws its own. A `paired` with nothing drawn is refused.
#[test]
fn paired_draws_are_the_same_at_every_grid_point() {
    let dir = temp("paired");
    let body = "seed = 5\nsamples = 4\n[[axis]]\nkey = \"estimator.adapt\"\nvalues = [true, false]\n\n[[axis]]\nkey = \"noise.seed\"\nuniform = [0.0, 1e6]\n\n[[axis]]\nkey = \"plant.params.k\"\nuniform = [30.0, 50.0]\n\n[[axis]]\nkey = \"noise.std\"\nvalues = [[1e-3, 0.0, 0.0, 0.0]]\n";
    let unpaired = sweep_in(&dir, body);
    let paired = sweep_in(&dir, &format!("paired = true\n{body}"));
    assert_eq!(paired.total, 8);
    for j in 0..4 {
        let (a, b) = (paired.params(j), paired.params(4 + j));
        assert_eq!(a[0], toml::Value::Boolean(true));
        assert_eq!(b[0], toml::Value::Boolean(false));
        assert_eq!(a[1..3], b[1..3], "draw {j}");
        // the first grid point's draws are the unpaired sweep's
        assert_eq!(a, unpaired.params(j));
        assert_ne!(unpaired.params(j)[1..3], unpaired.params(4 + j)[1..3]);
    }
    assert_ne!(paired.params(0)[1..3], paired.params(1)[1..3]);
    // and the runs see them: the same seed in both arms' rows
    go(&paired, &dir.join("out"), SweepOptions::default());
    let text = csv(&dir.join("out"));
    let mut lines = text.lines();
    let head = split_csv_line(lines.next().unwrap());
    let col = head.iter().position(|h| h == "noise.seed").unwrap();
    let rows: Vec<Vec<String>> = lines.map(split_csv_line).collect();
    assert!(rows.iter().all(|r| r.last().unwrap().is_empty()), "{text}");
    let seeds: Vec<&String> = rows.iter().map(|r| &r[col]).collect();
    assert_eq!(seeds[..4], seeds[4..]);
    assert_ne!(paired.fingerprint, unpaired.fingerprint);
    assert_refused(
        &dir,
        "paired = true\n[[axis]]\nkey = \"deadzone.br\"\nvalues = [0.5, 1.0]\n",
        "paired",
        "no axis has one",
    );
}

/// A value axis that holds one value (a key fixed for the whole sweep) is
/// no dimension of the pictures: two varying axes beside it still give
/// heat maps (it made three value axes, and no pictures).
#[test]
fn a_value_axis_of_one_value_is_not_a_picture_axis() {
    let dir = temp("fixed-axis");
    let sweep = sweep_in(
        &dir,
        "metrics = [\"iae_z1\"]\n[[axis]]\nkey = \"simulation.duration\"\nvalues = [0.5]\n\n[[axis]]\nkey = \"deadzone.br\"\nvalues = [0.5, 1.0]\n\n[[axis]]\nkey = \"plant.params.k\"\nvalues = [30.0, 40.0]\n",
    );
    let out = dir.join("out");
    go(&sweep, &out, SweepOptions::default());
    let (files, notes) = tsfuzzy_lab::sweep::draw_plots_noting(&out).unwrap();
    assert!(
        files.iter().any(|f| f.ends_with("sweep-iae_z1.svg")),
        "{files:?} {notes:?}"
    );
}
