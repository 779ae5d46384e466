//! `tsfuzzy compare`: every variant differs from the base exactly in what
//! its name says, reruns of a saved variant reproduce its row, the ideal
//! feedback-linearization design converges, and the table has a row per
//! variant.

use std::collections::BTreeSet;
use tsfuzzy::output::NullSink;
use tsfuzzy::{run, Scenario, Setup};
use tsfuzzy_lab::compare::{csv_header, left_out, markdown_table, run_compare, variants, VARIANTS};

/// The dotted paths of every leaf where two TOML values differ.
fn diff(a: &toml::Value, b: &toml::Value, path: &str, out: &mut BTreeSet<String>) {
    use toml::Value::Table;
    match (a, b) {
        (Table(x), Table(y)) => {
            let keys: BTreeSet<&String> = x.keys().chain(y.keys()).collect();
            for k in keys {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                match (x.get(k), y.get(k)) {
                    (Some(u), Some(v)) => diff(u, v, &p, out),
                    _ => {
                        out.insert(p);
                    }
                }
            }
        }
        _ if a != b => {
            out.insert(path.to_string());
        }
        _ => {}
    }
}

fn as_value(s: &Scenario) -> toml::Value {
    toml::Value::Table(s.to_toml().unwrap().parse::<toml::Table>().unwrap())
}

#[test]
fn each_variant_differs_from_the_base_exactly_in_its_name() {
    let base = Scenario::paper();
    let expected: [(&str, &[&str]); 10] = [
        ("adaptive", &[]),
        ("fixed-model", &["estimator.adapt"]),
        (
            "no-compensation",
            &["controller.deadzone.br", "controller.deadzone.bl"],
        ),
        (
            "smooth-inverse",
            &["controller.inverse", "controller.smooth_width"],
        ),
        ("certainty-equivalence", &["controller.law"]),
        ("linear-feedback", &["controller.kind"]),
        // the paper's model already equals the actuator: only the kind moves
        ("feedback-linearization", &["controller.kind"]),
        ("dead-zone-mismatch", &["deadzone.br", "deadzone.bl"]),
        (
            "sigma-modification",
            &["estimator.modification", "estimator.sigma"],
        ),
        ("affine", &["estimator.consequents", "estimator.gamma_c"]),
    ];
    let vs = variants(&base);
    assert_eq!(
        vs.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>(),
        VARIANTS.to_vec()
    );
    for ((name, scenario), (want_name, keys)) in vs.iter().zip(expected) {
        assert_eq!(name, want_name);
        let mut d = BTreeSet::new();
        diff(&as_value(&base), &as_value(scenario), "", &mut d);
        assert!(d.remove("name"), "{name}: the name should say the variant");
        let want: BTreeSet<String> = keys.iter().map(|k| k.to_string()).collect();
        assert_eq!(d, want, "{name}");
        Setup::new(scenario).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    // the numbers of the edits
    let m = &vs[7].1;
    assert_eq!((m.deadzone.br, m.deadzone.bl), (1.125, -1.125));
    assert_eq!(
        vs[2].1.controller.deadzone.map(|d| (d.m, d.br, d.bl)),
        Some((1.0, 0.0, 0.0))
    );
    assert_eq!(vs[3].1.controller.smooth_width, Some(0.01));
    assert_eq!(
        vs[8].1.estimator.sigma,
        Some(tsfuzzy_lab::compare::DEFAULT_SIGMA)
    );
    // the affine variant adapts c_hat as fast as a_hat
    assert_eq!(
        vs[9].1.estimator.gamma_c.as_ref(),
        Some(&base.estimator.gamma_a)
    );
}

#[test]
fn the_table_says_which_laws_each_variant_used() {
    let vs = variants(&Scenario::paper());
    let laws: Vec<String> = vs
        .iter()
        .map(|(_, s)| tsfuzzy_lab::compare::laws(s))
        .collect();
    assert_eq!(laws[0], "paper law, exact inverse, pure gradient, linear");
    assert_eq!(laws[1], "paper law, exact inverse, frozen, linear");
    assert_eq!(
        laws[2],
        "paper law, no inverse (identity model), pure gradient, linear"
    );
    assert_eq!(laws[8], "paper law, exact inverse, sigma 0.05, linear");
    assert_eq!(laws[9], "paper law, exact inverse, pure gradient, affine");
    assert!(laws[5].starts_with("linear feedback"));
    // a scenario that already uses sigma is compared with the pure laws
    let mut sig = Scenario::paper();
    sig.estimator.modification = tsfuzzy::scenario::ModificationSpec::Sigma;
    sig.estimator.sigma = Some(0.2);
    let names: Vec<String> = variants(&sig).into_iter().map(|(n, _)| n).collect();
    assert!(names.contains(&"pure-laws".to_string()), "{names:?}");
}

#[test]
fn feedback_linearization_is_the_ideal_and_converges() {
    let (_, fl) = variants(&Scenario::paper()).remove(6);
    let s = run(&Setup::new(&fl).unwrap(), &mut NullSink).unwrap();
    assert!(s.final_z_norm < 1e-6, "|z(10 s)| = {}", s.final_z_norm);
}

#[test]
fn compare_writes_reproducible_rows() {
    let dir = std::env::temp_dir().join(format!("tsfuzzy-compare-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut base = Scenario::paper();
    base.simulation.duration = 3.0;
    let rows = run_compare(&base, &dir, false, None).unwrap().rows;
    assert_eq!(rows.len(), VARIANTS.len());
    let table = markdown_table(&rows);
    assert_eq!(table.lines().count(), 2 + VARIANTS.len());
    for v in VARIANTS {
        assert!(
            table.contains(&format!("| {v} |")),
            "{v} missing from\n{table}"
        );
    }
    let csv = std::fs::read_to_string(dir.join("compare.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next().unwrap(), csv_header(4).join(","));
    assert_eq!(lines.count(), VARIANTS.len());
    // each variant's saved scenario reproduces its row
    let mut lockstep = 0;
    for row in &rows {
        let saved = Scenario::from_path(&dir.join(&row.variant).join("scenario.toml")).unwrap();
        let again = run(&Setup::new(&saved).unwrap(), &mut NullSink).unwrap();
        let mut a = again.clone();
        a.wall_time_s = 0.0;
        let mut b = row.summary.clone();
        b.wall_time_s = 0.0;
        assert_eq!(a, b, "{}", row.variant);
        // and its trajectory is the one its own run writes, byte for byte
        // (compare runs the variants through tsfuzzy::sim::run_batch_into)
        let alone = dir.join("alone").join(&row.variant);
        let setup = Setup::new(&saved).unwrap();
        tsfuzzy_lab::run_to_dir(&setup, &alone).unwrap();
        let file = "trajectory.csv";
        let (ours, theirs) = (
            std::fs::read(dir.join(&row.variant).join(file)).unwrap(),
            std::fs::read(alone.join(file)).unwrap(),
        );
        assert!(ours == theirs, "{}: {file} differs", row.variant);
        lockstep += tsfuzzy::sim::runs_in_lockstep(&setup) as usize;
    }
    // three share the paper's structure (too few for a batch to pay: they
    // run one by one, through the same call)
    if tsfuzzy::sim::runs_in_lockstep(&Setup::new(&base).unwrap()) {
        assert!(
            lockstep >= 3,
            "only {lockstep} variants share the structure"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `b_hat0` of mixed signs are fine for the paper's law but not for the
/// certainty-equivalence law: that variant is left out and every other one
/// still sets up.
#[test]
fn mixed_sign_gains_leave_out_the_certainty_equivalence_variant() {
    let mut base = Scenario::paper();
    let text = base
        .to_toml()
        .unwrap()
        .replace("b_hat0 = [1.9,", "b_hat0 = [-1.9,");
    base = Scenario::from_toml(&text).unwrap();
    let vs = variants(&base);
    let names: Vec<&str> = vs.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(vs.len(), VARIANTS.len() - 1, "{names:?}");
    assert!(!names.contains(&"certainty-equivalence"));
    for (name, sc) in &vs {
        assert!(Setup::new(sc).is_ok(), "{name}");
    }
    assert_eq!(variants(&Scenario::paper()).len(), VARIANTS.len());
    // and says why, as the CLI prints under its table
    let left = left_out(&base);
    assert_eq!(left.len(), 1, "{left:?}");
    assert_eq!(left[0].0, "certainty-equivalence");
    assert!(left[0].1.contains("mixed signs"), "{}", left[0].1);
    assert!(left_out(&Scenario::paper()).is_empty());
    // discrete control leaves out the two conventional designs, and says so
    let mut discrete = Scenario::paper();
    discrete.simulation.control = tsfuzzy::scenario::ControlMode::Discrete;
    discrete.simulation.sample_period = Some(0.01);
    let names: Vec<String> = left_out(&discrete).into_iter().map(|(n, _)| n).collect();
    assert_eq!(names, ["linear-feedback", "feedback-linearization"]);
}

/// The paper scenario cut to 0.2 s, and the same with `b_hat0` of mixed
/// signs (whose comparison leaves out the certainty-equivalence variant).
fn short_and_mixed() -> (Scenario, Scenario) {
    let mut base = Scenario::paper();
    base.simulation.duration = 0.2;
    let text = base.to_toml().unwrap();
    assert!(text.contains("b_hat0 = [1.9,"));
    let mixed = Scenario::from_toml(&text.replace("b_hat0 = [1.9,", "b_hat0 = [-1.9,")).unwrap();
    (base, mixed)
}

/// A comparison written again with `force` over an earlier one that had a
/// variant this one leaves out: that variant's run goes (a user's note in
/// its folder stays), and so does the earlier comparison's report, so that
/// the folder holds this comparison only.
#[test]
fn a_comparison_replaced_keeps_nothing_of_the_variants_it_left_out() {
    let dir = std::env::temp_dir().join(format!("tsfuzzy-compare-stale-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (base, mixed) = short_and_mixed();
    let mut first = run_compare(&base, &dir, false, None).unwrap();
    tsfuzzy_lab::write_owned(&mut first.dir, "compare", "report.html", "<html></html>").unwrap();
    drop(first);
    let ce = dir.join("certainty-equivalence");
    assert!(ce.join("summary.json").is_file());
    std::fs::write(ce.join("notes.txt"), "mine").unwrap();
    let rows = run_compare(&mixed, &dir, true, None).unwrap().rows;
    assert!(rows.iter().all(|r| r.variant != "certainty-equivalence"));
    for f in ["summary.json", "trajectory.csv", "scenario.toml"] {
        assert!(
            !ce.join(f).exists(),
            "{f} of the variant left out is still there"
        );
    }
    assert_eq!(
        std::fs::read_to_string(ce.join("notes.txt")).unwrap(),
        "mine"
    );
    assert!(!dir.join("report.html").exists());
    // the variants it ran are in place, and a third comparison with the
    // variant again writes it (the user's note still beside it)
    assert!(dir.join("adaptive").join("summary.json").is_file());
    run_compare(&base, &dir, true, None).unwrap();
    assert!(ce.join("summary.json").is_file() && ce.join("notes.txt").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

/// What a replaced comparison keeps of a variant it leaves out: a run the
/// user put in its folder since (their own scenario), and whatever a link
/// in its place leads to.
#[cfg(unix)]
#[test]
fn a_comparison_replaced_leaves_a_users_run_and_a_link_alone() {
    let dir = std::env::temp_dir().join(format!("tsfuzzy-compare-keep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (base, mixed) = short_and_mixed();
    let files = ["summary.json", "trajectory.csv", "scenario.toml"];
    // a run of the user's own in the variant's folder
    run_compare(&base, &dir, false, None).unwrap();
    let ce = dir.join("certainty-equivalence");
    let mut mine = base.clone();
    mine.name = "mine".into();
    let opts = tsfuzzy_lab::RunDirOptions {
        force: true,
        input: None,
    };
    tsfuzzy_lab::run_to_dir_with(&Setup::new(&mine).unwrap(), &ce, &opts, &mut |_, _| {}).unwrap();
    run_compare(&mixed, &dir, true, None).unwrap();
    for f in files {
        assert!(ce.join(f).is_file(), "the user's {f} is gone");
    }
    // the variant's folder a link to a run elsewhere
    let elsewhere = dir.join("elsewhere");
    let _ = std::fs::remove_dir_all(&dir);
    run_compare(&base, &dir, false, None).unwrap();
    std::fs::rename(&ce, &elsewhere).unwrap();
    std::os::unix::fs::symlink(&elsewhere, &ce).unwrap();
    run_compare(&mixed, &dir, true, None).unwrap();
    for f in files {
        assert!(elsewhere.join(f).is_file(), "{f} behind the link is gone");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn tracking_overlays_show_the_reference_and_the_error_on_a_log_scale() {
    let dir = std::env::temp_dir().join(format!("tsfuzzy-compare-track-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/inverted-pendulum.toml"
    ))
    .unwrap()
    .replace("duration = 20.0", "duration = 2.0");
    let base = Scenario::from_toml(&text).unwrap();
    let rows = run_compare(&base, &dir, false, None).unwrap().rows;
    // the table leads with the tracking error
    let table = markdown_table(&rows);
    assert!(
        table
            .lines()
            .next()
            .unwrap()
            .starts_with("| variant | diverged | RMS ey"),
        "{table}"
    );
    let figs = tsfuzzy_lab::compare::overlay_figures(&dir, &rows);
    let z1 = figs.iter().find(|f| f.file == "compare-z1").unwrap();
    let names: Vec<&str> = z1.series.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names.last(), Some(&"y_d (reference)"), "{names:?}");
    // the scheme itself is drawn on top of the other variants
    assert_eq!(names[names.len() - 2], "adaptive", "{names:?}");
    let err = figs.iter().find(|f| f.file == "compare-ey-log").unwrap();
    assert_eq!(err.series.len(), rows.len());
    let _ = std::fs::remove_dir_all(&dir);
}
