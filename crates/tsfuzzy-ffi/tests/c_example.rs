//! `examples/c/flexible_joint.c` is compiled with gcc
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

/// The C compiler, or `None` (and a note) when there is none.
fn compiler() -> Option<String> {
    let cc = std::env::var("CC").unwrap_or_else(|_| "gcc".into());
    if Command::new(&cc).arg("--version").output().is_err() {
        assert!(
            std::env::var_os("TSFUZZY_REQUIRE_CC").is_none(),
            "TSFUZZY_REQUIRE_CC is set but `{cc}` cannot be run"
        );
        eprintln!("skipping: no C compiler `{cc}` (set CC)");
        return None;
    }
    Some(cc)
}

/// Compiles `examples/c/<source>` against the static library into
/// `<target tmp>/<exe>`, with `include` on the include path.
fn compile(cc: &str, source: &str, exe: &str, include: &Path) -> PathBuf {
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(exe);
    let r = root();
    let status = Command::new(cc)
        .args([
            "-O2",
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
        ])
        .arg("-I")
        .arg(include)
        .arg("-I")
        .arg(r.join("crates/tsfuzzy-ffi/include"))
        .arg(r.join("examples/c").join(source))
        .arg(static_lib())
        .args(["-lm", "-lpthread", "-ldl", "-o"])
        .arg(&out)
        .status()
        .expect("run the C compiler");
    assert!(status.success(), "examples/c/{source} does not compile");
    out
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
    let Some(cc) = compiler() else { return };
    let exe = compile(&cc, "flexible_joint.c", "flexible_joint", &root());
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

/// `tsfuzzy export --lang c` gives a header from which the C API builds the
/// same controller as the simulator's: one step from the same `z` gives the
/// same `u`, `v` and `b_hat`, to the bit (C reads the shortest round-trip
/// decimals back exactly).
#[test]
fn an_exported_c_header_configures_the_same_controller() {
    let Some(cc) = compiler() else { return };
    // the paper, and the paper with every estimator extension (scheme §11, §12)
    let robust = Scenario::from_toml(&tsfuzzy::scenario::PAPER_SCENARIO_TOML.replacen(
        "[estimator]\n",
        "[estimator]\nmodification = \"sigma\"\nsigma = 0.05\nadapt_deadzone = 1e-6\na_hat_max = 500.0\nb_hat_max = 50.0\nconsequents = \"affine\"\ngamma_c = 2.0\n",
        1,
    ))
    .expect("robust paper");
    for (tag, sc) in [("paper", Scenario::paper()), ("robust", robust)] {
        exported_header_matches(&cc, tag, &sc);
    }
}

fn exported_header_matches(cc: &str, tag: &str, sc: &Scenario) {
    use tsfuzzy::core::discrete::{DiscreteController, Integrator};
    let cc = cc.to_string();
    let setup = Setup::new(sc).expect("valid");
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("export-{tag}"));
    std::fs::create_dir_all(&dir).unwrap();
    let header = tsfuzzy_lab::export::c_header(&setup, "chen_yu").expect("exportable");
    std::fs::write(dir.join("chen_yu.h"), header).unwrap();
    let exe = compile(&cc, "exported_config.c", "exported_config", &dir);
    let z = [0.3, -0.2, 0.5, 1.5];
    let args: Vec<String> = z.iter().map(|v| format!("{v:?}")).collect();
    let out = Command::new(&exe).args(&args).output().expect("run");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let nums: Vec<f64> = text
        .split_whitespace()
        .filter_map(|w| w.parse().ok())
        .collect();
    assert_eq!(nums.len(), 2 + setup.r(), "{text}");

    let dc = DiscreteController::new(setup.controller().unwrap(), Integrator::Euler);
    let mut theta = setup.theta0().to_vec();
    let (mut h, mut scratch) = (vec![0.0; setup.r()], vec![0.0; theta.len() + setup.r()]);
    let o = dc
        .step(&z, setup.step(), &mut theta, &mut h, &mut scratch)
        .unwrap();
    assert_eq!((nums[0], nums[1]), (o.u, o.v), "{tag}: {text}");
    assert_eq!(&nums[2..], &theta[setup.layout().b_hat()], "{tag}: {text}");
}
