//! Issue 7 point 4: `examples/c/flexible_joint.c` is compiled with gcc
//! against this crate's static library, run for 10 s of the paper
//! scenario, and its final plant state compared with the Rust simulator's
//! `control = "discrete"` run of the same scenario.
//!
//! Needs `gcc` (or `$CC`). Without one the test says so and passes, unless
//! `TSFUZZY_REQUIRE_CC=1` (CI sets it), where a missing compiler fails.

use std::path::{Path, PathBuf};
use std::process::Command;
use tsfuzzy::output::NullSink;
use tsfuzzy::scenario::{ControlMode, Coordinates, IntegratorSpec, Precision};
use tsfuzzy::{run, Scenario, Setup};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The static library built alongside this test (same profile, same
/// sources): `target/<profile>/deps/libtsfuzzy_ffi.a`.
fn static_lib() -> PathBuf {
    let exe = std::env::current_exe().expect("test path");
    let deps = exe.parent().expect("deps dir");
    for dir in [deps, deps.parent().unwrap_or(deps)] {
        let lib = dir.join("libtsfuzzy_ffi.a");
        if lib.exists() {
            return lib;
        }
    }
    panic!("libtsfuzzy_ffi.a not found next to {}", exe.display());
}

/// Compiles the C example once per test process; `None` without a compiler.
fn build() -> Option<PathBuf> {
    let cc = std::env::var("CC").unwrap_or_else(|_| "gcc".into());
    if Command::new(&cc).arg("--version").output().is_err() {
        assert!(
            std::env::var_os("TSFUZZY_REQUIRE_CC").is_none(),
            "TSFUZZY_REQUIRE_CC is set but `{cc}` cannot be run"
        );
        eprintln!("skipping: no C compiler `{cc}` (set CC)");
        return None;
    }
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("flexible_joint");
    let r = root();
    let status = Command::new(&cc)
        .args([
            "-O2",
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
        ])
        .arg("-I")
        .arg(r.join("crates/tsfuzzy-ffi/include"))
        .arg(r.join("examples/c/flexible_joint.c"))
        .arg(static_lib())
        .args(["-lm", "-lpthread", "-ldl", "-o"])
        .arg(&out)
        .status()
        .expect("run the C compiler");
    assert!(status.success(), "the C example does not compile");
    Some(out)
}

/// The `final` line of the C program: `[t, x1..x4, z1..z4]`.
fn run_c(exe: &Path, args: &[&str]) -> Vec<f64> {
    let out = Command::new(exe)
        .args(args)
        .output()
        .expect("run the C example");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "C example {args:?} failed: {}{}",
        stdout,
        String::from_utf8_lossy(&out.stderr)
    );
    let last = stdout.lines().last().expect("output");
    let mut words = last.split_whitespace();
    assert_eq!(words.next(), Some("final"), "{stdout}");
    words.map(|w| w.parse().expect("number")).collect()
}

fn rust_final_z(sample_every: u32, integrator: IntegratorSpec, precision: Precision) -> Vec<f64> {
    let mut sc = Scenario::paper();
    sc.plant.coordinates = Coordinates::Physical;
    sc.simulation.control = ControlMode::Discrete;
    sc.simulation.sample_period = Some(f64::from(sample_every) * sc.simulation.step);
    sc.simulation.estimator_integrator = Some(integrator);
    sc.simulation.controller_precision = Some(precision);
    let setup = Setup::new(&sc).expect("scenario");
    let s = run(&setup, &mut NullSink).expect("run");
    assert!(!s.diverged);
    s.final_z
}

#[test]
fn the_c_loop_ends_where_the_rust_discrete_run_ends() {
    let Some(exe) = build() else { return };
    for (every, integ, prec, args) in [
        (
            1,
            IntegratorSpec::Euler,
            Precision::F64,
            ["1", "euler", "f64"],
        ),
        (2, IntegratorSpec::Rk4, Precision::F64, ["2", "rk4", "f64"]),
        (
            1,
            IntegratorSpec::Euler,
            Precision::F32,
            ["1", "euler", "f32"],
        ),
    ] {
        let c = run_c(&exe, &args);
        assert_eq!(c.len(), 9);
        assert!((c[0] - 10.0).abs() < 1e-12, "t = {}", c[0]);
        let z = rust_final_z(every, integ, prec);
        let gap = c[5..]
            .iter()
            .zip(&z)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "{args:?}: C z(10) = {:?}, Rust z(10) = {z:?}, max gap {gap:e}",
            &c[5..]
        );
        // the same controller code; the plants differ only in how C and
        // Rust round the same formulas
        assert!(gap < 1e-9, "{args:?}: max |z_C - z_Rust| = {gap:e}");
        // and the loop did converge (the paper's regulation)
        assert!(z.iter().map(|v| v * v).sum::<f64>().sqrt() < 1e-2);
    }
}
