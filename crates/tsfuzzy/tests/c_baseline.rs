//! The hand-written C loop (`benchmarks/c_baseline.c`, issue #17's
//! comparison) must give our trajectory *bit for bit*: it does the same
//! operations in the same order, so `benchmarks/c_baseline.py` and
//! `benchmarks/compare.py` time the same work. This test writes the C
//! program's parameter file from our own [`Setup`], builds the C with
//! `-ffp-contract=off` (without it GCC fuses `a * b + c` into FMAs, which
//! round once instead of twice), runs it and compares every number of every
//! row with our rows, and the summary's metrics. It needs a C compiler
//! (`$CC`, else `cc`): skipped with a note where there is none, unless
//! `TSFUZZY_REQUIRE_CC=1` (CI sets it).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use tsfuzzy::output::MemorySink;
use tsfuzzy::{run, Scenario, Setup};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn compiler() -> Option<String> {
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    if Command::new(&cc).arg("--version").output().is_err() {
        assert!(
            std::env::var_os("TSFUZZY_REQUIRE_CC").is_none(),
            "TSFUZZY_REQUIRE_CC is set but `{cc}` cannot be run"
        );
        eprintln!("note: no C compiler `{cc}` (set CC); the C baseline check is skipped");
        return None;
    }
    Some(cc)
}

/// The parameter file of `benchmarks/c_baseline.c` (its header lists the
/// 108 numbers) for `setup`, every number in Rust's shortest round-trip
/// form, so that the C reads back exactly our values.
fn params(sc: &Scenario, setup: &Setup) -> String {
    let mut out = String::new();
    let mut put = |what: &str, vals: &[f64]| {
        let nums: Vec<String> = vals.iter().map(|v| format!("{v:?}")).collect();
        writeln!(out, "{} # {what}", nums.join(" ")).unwrap();
    };
    let q = &sc.plant.params;
    put("MgL I J k", &[q["MgL"], q["I"], q["J"], q["k"]]);
    let (t, m) = (setup.truth(), setup.model());
    put("true dead-zone", &[t.m, t.br, t.bl]);
    put("model dead-zone", &[m.m, m.br, m.bl]);
    put("a_d", &setup.design().a_d);
    put("p1", &setup.design().p1);
    put("peaks", setup.peaks());
    put("gamma_a", setup.gamma_a());
    put("gamma_b", setup.gamma_b());
    put("b_min", setup.b_min());
    put(
        "h N record_every",
        &[
            setup.step(),
            setup.steps() as f64,
            setup.record_every() as f64,
        ],
    );
    let y0: Vec<f64> = [setup.x0(), setup.zhat0(), setup.a_hat0(), setup.b_hat0()].concat();
    put("y0", &y0);
    put("divergence limit", &[setup.divergence_limit()]);
    out
}

/// Builds the C once per test process.
fn build(cc: &str, dir: &Path) -> PathBuf {
    let exe = dir.join("c_baseline");
    let out = Command::new(cc)
        .args(["-O2", "-std=c99", "-ffp-contract=off", "-o"])
        .arg(&exe)
        .arg(root().join("benchmarks/c_baseline.c"))
        .arg("-lm")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    exe
}

/// `key=value` of the C program's `summary` line.
fn summary_value(line: &str, key: &str) -> f64 {
    line.split_whitespace()
        .find_map(|kv| kv.strip_prefix(key)?.strip_prefix('='))
        .unwrap_or_else(|| panic!("no {key} in {line}"))
        .parse()
        .unwrap()
}

/// Runs `sc` both ways and compares; returns whether the run diverged.
fn compare(exe: &Path, dir: &Path, name: &str, sc: &Scenario) -> bool {
    let setup = Setup::new(sc).unwrap();
    let file = dir.join(format!("{name}.params"));
    std::fs::write(&file, params(sc, &setup)).unwrap();
    let csv = dir.join(format!("{name}.csv"));
    let out = Command::new(exe).arg(&file).arg(&csv).output().unwrap();
    assert!(
        out.status.success(),
        "{name}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut ours = MemorySink::default();
    let summary = run(&setup, &mut ours).unwrap();
    let theirs = std::fs::read_to_string(&csv).unwrap();
    let mut lines = theirs.lines();
    assert_eq!(
        lines.next(),
        Some(&*ours.columns.join(",")),
        "{name}: header"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), ours.rows.len(), "{name}: row count");
    for (r, (c, us)) in rows.iter().zip(&ours.rows).enumerate() {
        for (j, (x, y)) in c.iter().zip(us).enumerate() {
            // the same bits; any NaN matches any NaN (the C prints "nan")
            let same = x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan());
            assert!(
                same,
                "{name}: row {r}, {}: C {x:e} vs ours {y:e}",
                ours.columns[j]
            );
        }
    }
    let line = String::from_utf8_lossy(&out.stdout);
    let line = line.lines().find(|l| l.starts_with("summary")).unwrap();
    assert_eq!(summary_value(line, "steps"), summary.steps as f64, "{name}");
    assert_eq!(
        summary_value(line, "diverged"),
        f64::from(u8::from(summary.diverged))
    );
    for (key, ours) in [
        ("max_abs_u", summary.max_abs_u),
        ("iae_z1", summary.iae_z1),
        ("ise_z1", summary.ise_z1),
        ("total_variation_u", summary.total_variation_u),
    ] {
        let c = summary_value(line, key);
        // as in the rows: the same bits, or NaN on both sides
        let same = c.to_bits() == ours.to_bits() || (c.is_nan() && ours.is_nan());
        assert!(same, "{name}: {key}: C {c:e} vs ours {ours:e}");
    }
    summary.diverged
}

/// The paper scenario with `edits` (TOML text merged over its sections).
fn paper_with(edits: &str) -> Scenario {
    let mut t: toml::Table = toml::to_string(&Scenario::paper())
        .unwrap()
        .parse()
        .unwrap();
    let e: toml::Table = edits.parse().unwrap();
    for (section, v) in e {
        let (Some(dst), toml::Value::Table(src)) =
            (t.get_mut(&section).and_then(|s| s.as_table_mut()), v)
        else {
            panic!("{section}");
        };
        dst.extend(src);
    }
    Scenario::from_toml(&toml::to_string(&t).unwrap()).unwrap()
}

#[test]
fn the_hand_written_c_loop_gives_our_trajectory_bit_for_bit() {
    let Some(cc) = compiler() else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("tsfuzzy-c-baseline-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let exe = build(&cc, &dir);
    assert!(!compare(&exe, &dir, "paper", &Scenario::paper()));
    let variants = [
        // another actuator and model, length, step and recording
        (
            "other numbers",
            "[deadzone]\nm = 1.1\nbr = 0.6\nbl = -0.9\n\
             [simulation]\nduration = 3.7\nstep = 0.0005\nrecord_every = 7",
        ),
        // b_min high enough for the projection and the band to act
        ("projection", "[estimator]\nb_min = 1.85"),
        // a run that diverges mid-way
        (
            "diverging",
            "[estimator]\ngamma_a = 1e7\ngamma_b = 1e7\n\
             [simulation]\nduration = 2.0",
        ),
    ];
    for (name, edits) in variants {
        let diverged = compare(&exe, &dir, name, &paper_with(edits));
        assert_eq!(diverged, name == "diverging", "{name}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
