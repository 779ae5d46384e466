//! The robust adaptive laws and affine consequents (scheme §11, §12) in the
//! simulator: defaults change nothing (bit for bit), each device does what
//! its equation says, the Taylor constants have their closed form, and bad
//! values are named by key.

use std::path::Path;
use tsfuzzy::output::{CsvSink, MemorySink};
use tsfuzzy::{run, Scenario, Setup, Summary};

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

fn text(name: &str) -> String {
    std::fs::read_to_string(root().join("scenarios").join(name)).unwrap()
}

fn simulate(text: &str) -> (Summary, MemorySink) {
    let sc = Scenario::from_toml(text).unwrap_or_else(|e| panic!("{e}"));
    let setup = Setup::new(&sc).unwrap_or_else(|e| panic!("{e}"));
    let mut rows = MemorySink::default();
    let s = run(&setup, &mut rows).unwrap();
    (s, rows)
}

fn with_estimator(text: &str, extra: &str) -> String {
    text.replacen("[estimator]\n", &format!("[estimator]\n{extra}"), 1)
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// With every default the trajectories are bit for bit those of the
/// version before the extensions: the hashes and sizes of `trajectory.csv`
/// written by that version (commit aaec9d4) for the shipped scenarios.
#[test]
fn defaults_reproduce_the_shipped_scenarios_bit_for_bit() {
    for (file, hash, len) in [
        ("chen-yu.toml", 0xcbea_23a9_c963_c543u64, 1_147_760usize),
        ("inverted-pendulum.toml", 0x399f_343e_46b0_c3ad, 1_731_129),
    ] {
        let sc = Scenario::from_toml(&text(file)).unwrap();
        let setup = Setup::new(&sc).unwrap();
        let mut sink = CsvSink::new(Vec::new());
        run(&setup, &mut sink).unwrap();
        let csv = sink.into_inner();
        assert_eq!((fnv1a(&csv), csv.len()), (hash, len), "{file}");
        // spelling the defaults out changes nothing either
        let explicit = with_estimator(
            &text(file),
            "modification = \"none\"\nadapt_deadzone = 0.0\nconsequents = \"linear\"\n",
        );
        let setup = Setup::new(&Scenario::from_toml(&explicit).unwrap()).unwrap();
        let mut sink = CsvSink::new(Vec::new());
        run(&setup, &mut sink).unwrap();
        assert_eq!(
            fnv1a(&sink.into_inner()),
            hash,
            "{file}, defaults spelled out"
        );
    }
}

/// The drift scenario: the paper's pure laws burst within 200 s under noise
/// and a load; sigma-modification keeps the estimates bounded, near
/// theta(0), for the whole run.
#[test]
fn sigma_modification_keeps_the_estimates_bounded_where_the_pure_laws_burst() {
    let base = text("drift.toml").replace("duration = 200.0", "duration = 120.0");
    let (pure, _) = simulate(&base);
    assert!(pure.diverged, "the pure laws were expected to burst");
    let (sig, rows) = simulate(&with_estimator(
        &base,
        "modification = \"sigma\"\nsigma = 0.05\n",
    ));
    assert!(!sig.diverged);
    let cols: Vec<Vec<f64>> = rows
        .columns
        .iter()
        .filter(|c| c.starts_with("a_hat_") || c.starts_with("b_hat_"))
        .map(|c| rows.column(c).unwrap())
        .collect();
    let drift = |k: usize| {
        cols.iter()
            .map(|c| (c[k] - c[0]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let last = rows.rows.len() - 1;
    let worst = (0..=last).map(drift).fold(0.0, f64::max);
    assert!(worst < 2.0, "max |theta - theta(0)| = {worst}");
    // and settles back: the late drift is far below the early transient's
    let late = (last / 2..=last).map(drift).fold(0.0, f64::max);
    assert!(late < 0.05 * worst, "late drift {late} against {worst}");
}

#[test]
fn the_adaptation_dead_zone_freezes_the_estimates_while_s_is_small() {
    // a dead-zone above every |s| of the run: nothing adapts, z_hat still runs
    let (_, frozen) = simulate(&with_estimator(
        &text("chen-yu.toml"),
        "adapt_deadzone = 1e6\n",
    ));
    for c in frozen
        .columns
        .iter()
        .filter(|c| c.starts_with("a_hat_") || c.starts_with("b_hat_"))
    {
        let v = frozen.column(c).unwrap();
        assert!(v.iter().all(|x| *x == v[0]), "{c} moved");
    }
    let zhat = frozen.column("zhat1").unwrap();
    assert!(zhat.iter().any(|x| *x != zhat[0]));
    // the same as adapt = false
    let (_, off) = simulate(&text("chen-yu.toml").replace("adapt = true", "adapt = false"));
    assert_eq!(frozen.column("z1"), off.column("z1"));
}

#[test]
fn bounds_hold_on_every_recorded_estimate() {
    let base = text("drift.toml").replace("duration = 200.0", "duration = 30.0");
    let (_, rows) = simulate(&with_estimator(
        &base,
        "a_hat_max = 200.05\nb_hat_max = 3.5\n",
    ));
    for c in &rows.columns {
        let bound = if c.starts_with("a_hat_") {
            200.05
        } else if c.starts_with("b_hat_") {
            3.5
        } else {
            continue;
        };
        let worst = rows
            .column(c)
            .unwrap()
            .iter()
            .map(|x| x.abs())
            .fold(0.0, f64::max);
        assert!(worst <= bound, "{c}: {worst} > {bound}");
    }
    // without them the same run goes past both
    let (_, free) = simulate(&base);
    let past = |p: &str, b: f64| {
        free.columns
            .iter()
            .filter(|c| c.starts_with(p))
            .any(|c| free.column(c).unwrap().iter().any(|x| x.abs() > b))
    };
    assert!(past("a_hat_", 200.05) && past("b_hat_", 3.5));
}

/// Duffing `x'' = -x - x^3 - 0.2 x' + u` tracking `sin t`: the tangent
/// models through the origin miss the cubic's offset; affine consequents
/// carry it, `c_i(0) = a(z_c) - grad a(z_c) . z_c = 2 x_c^3`.
const DUFFING: &str = r#"
name = "duffing"
[simulation]
duration = 30.0
step = 0.001
record_every = 10
[plant]
model = "expression"
states = ["x", "v"]
derivatives = ["v", "-x - x^3 - 0.2*v + u"]
z0 = [0.0, 0.0]
[deadzone]
m = 1.0
br = 0.0
bl = 0.0
[fuzzy]
premises = [1]
peaks = [[-2.0, -1.0, 0.0, 1.0, 2.0]]
[controller]
law = "certainty-equivalence"
poles = [-2.0, -2.0]
Q = 1.0
[estimator]
zhat0 = [0.0, 0.0]
a_hat0 = "linearized"
b_hat0 = "linearized"
gamma_a = 5.0
gamma_b = 1.0
b_min = 0.1
[reference]
kind = "sine"
amplitude = 1.0
frequency = 1.0
"#;

#[test]
fn affine_consequents_carry_the_taylor_constant_and_cut_the_tracking_error() {
    let affine = with_estimator(DUFFING, "consequents = \"affine\"\ngamma_c = 5.0\n");
    let setup = Setup::new(&Scenario::from_toml(&affine).unwrap()).unwrap();
    for (c, x) in setup.c_hat0().iter().zip([-2.0f64, -1.0, 0.0, 1.0, 2.0]) {
        assert!(
            (c - 2.0 * x.powi(3)).abs() < 1e-12,
            "{c} vs {}",
            2.0 * x.powi(3)
        );
    }
    let (lin, _) = simulate(DUFFING);
    let (aff, rows) = simulate(&affine);
    let (e_lin, e_aff) = (lin.rms_ey_last_half.unwrap(), aff.rms_ey_last_half.unwrap());
    assert!(e_aff < 0.5 * e_lin, "affine {e_aff} against linear {e_lin}");
    // the columns: c_hat_<i> right after b_hat_<i>
    let b5 = rows.columns.iter().position(|c| c == "b_hat_5").unwrap();
    assert_eq!(rows.columns[b5 + 1], "c_hat_1");
    assert_eq!(rows.columns[b5 + 5], "c_hat_5");
    // frozen, the affine model alone does most of the work
    let frozen = |t: &str| {
        t.replace("gamma_a = 5.0", "gamma_a = 0.0")
            .replace("gamma_b = 1.0", "gamma_b = 0.0")
    };
    let (fl, _) = simulate(&frozen(DUFFING));
    let (fa, _) = simulate(&frozen(&affine).replace("gamma_c = 5.0", "gamma_c = 0.0"));
    assert!(fa.rms_ey_last_half.unwrap() < 0.1 * fl.rms_ey_last_half.unwrap());
}

#[test]
fn bad_values_name_their_keys() {
    let paper = text("chen-yu.toml");
    for (extra, key) in [
        (
            "modification = \"sigma\"\nsigma = -1.0\n",
            "estimator.sigma",
        ),
        ("modification = \"sigma\"\n", "estimator.sigma"),
        ("sigma = 0.1\n", "estimator.sigma"),
        ("modification = \"e\"\nnu = 0.0\n", "estimator.nu"),
        ("nu = 0.1\n", "estimator.nu"),
        ("adapt_deadzone = -1e-3\n", "estimator.adapt_deadzone"),
        ("a_hat_max = 10.0\n", "estimator.a_hat_max"),
        ("b_hat_max = 0.001\n", "estimator.b_hat_max[0]"),
        ("b_hat_max = 2.0\n", "estimator.b_hat_max[2]"),
        ("consequents = \"affine\"\n", "estimator.gamma_c"),
        (
            "consequents = \"affine\"\ngamma_c = -1.0\n",
            "estimator.gamma_c[0]",
        ),
        (
            "consequents = \"affine\"\ngamma_c = 1.0\nc_hat0 = [1.0, 2.0]\n",
            "estimator.c_hat0",
        ),
        ("gamma_c = 1.0\n", "estimator.gamma_c"),
    ] {
        let sc = Scenario::from_toml(&with_estimator(&paper, extra)).unwrap();
        let keys: Vec<String> = match Setup::new(&sc) {
            Ok(_) => Vec::new(),
            Err(e) => e.issues().iter().map(|i| i.key.clone()).collect(),
        };
        assert!(keys.iter().any(|k| k == key), "{extra}: {keys:?}");
    }
}

/// The discrete controller (f64 and f32) runs the same laws: with every
/// extension on, the f32 run stays on the f64 one, and both differ from the
/// pure laws.
#[test]
fn discrete_control_runs_the_robust_laws_in_f64_and_f32() {
    let base = text("chen-yu.toml").replace(
        "control = \"continuous\"",
        "control = \"discrete\"\nsample_period = 0.001",
    );
    let ext = "modification = \"e\"\nnu = 0.5\nadapt_deadzone = 1e-7\na_hat_max = 500.0\nb_hat_max = 50.0\nconsequents = \"affine\"\ngamma_c = 2.0\n";
    let (pure, pure_rows) = simulate(&base);
    let (d64, rows64) = simulate(&with_estimator(&base, ext));
    let f32_text = with_estimator(&base, ext).replace(
        "sample_period = 0.001",
        "sample_period = 0.001\ncontroller_precision = \"f32\"",
    );
    let (d32, rows32) = simulate(&f32_text);
    assert!(!pure.diverged && !d64.diverged && !d32.diverged);
    assert_ne!(pure_rows.column("z1"), rows64.column("z1"));
    let (a, b) = (rows64.column("z1").unwrap(), rows32.column("z1").unwrap());
    let peak = a.iter().map(|x| x.abs()).fold(0.0, f64::max);
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-4 * peak, "f32 drift {worst} against peak {peak}");
    assert!(rows64.columns.iter().any(|c| c == "c_hat_9"));
}
