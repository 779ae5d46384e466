//! The fast path (`kernel/`) against the general right-hand side: on
//! every shipped scenario and on variants that exercise each branch the
//! kernel specializes, the whole simulated state and the row a recording
//! would show are equal bit for bit after every step.

use super::{count, is_neg_zero, ClosedLoop};
use crate::{Scenario, Setup};

fn scenario_table(file: &str) -> toml::Table {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/").to_string() + file;
    let text = std::fs::read_to_string(&path).unwrap();
    text.parse().unwrap()
}

/// `t[key] = v` for a dotted key, creating tables on the way.
fn set(t: &mut toml::Table, key: &str, v: toml::Value) {
    let mut parts: Vec<&str> = key.split('.').collect();
    let last = parts.pop().unwrap();
    let mut cur = t;
    for p in parts {
        cur = cur
            .entry(p)
            .or_insert_with(|| toml::Value::Table(Default::default()))
            .as_table_mut()
            .unwrap();
    }
    cur.insert(last.to_string(), v);
}

fn with(file: &str, edits: &[(&str, toml::Value)]) -> Scenario {
    let mut t = scenario_table(file);
    for (k, v) in edits {
        set(&mut t, k, v.clone());
    }
    Scenario::from_table(t).unwrap()
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Which kernel `sc` runs with ([`super::kernel::Step::describe`]).
fn kernel_of(sc: &Scenario) -> Option<(bool, usize)> {
    let setup = Setup::new(sc).unwrap();
    let cl = ClosedLoop::with_kernel(&setup, true).unwrap();
    cl.fast.as_ref().map(|k| k.describe(cl.state().len()))
}

/// Runs `sc` both ways to the end (or a divergence) and compares; returns
/// how many steps ran. The fast path runs twice: with its RK4 step
/// compiled for AVX2 where the CPU has it (the default) and without.
fn compare(name: &str, sc: &Scenario, expect_fast: bool) -> u64 {
    let setup = Setup::new(sc).unwrap();
    let mut fast = ClosedLoop::with_kernel(&setup, true).unwrap();
    let mut narrow = ClosedLoop::with_kernel(&setup, true).unwrap();
    if let Some(k) = &mut narrow.fast {
        k.set_wide(false);
    }
    let mut general = ClosedLoop::with_kernel(&setup, false).unwrap();
    assert_eq!(fast.fast.is_some(), expect_fast, "{name}: kernel selected");
    assert!(general.fast.is_none());
    let mut rows = [vec![0.0; 4096], vec![0.0; 4096], vec![0.0; 4096]];
    loop {
        let k = general.step_index();
        let bad = general.first_bad_component();
        let [row_f, row_n, row_g] = &mut rows;
        let ug = general.fill_row(row_g);
        for (way, cl, row) in [("fast", &mut fast, row_f), ("narrow", &mut narrow, row_n)] {
            assert_eq!(cl.step_index(), k);
            assert_eq!(
                bits(cl.state()),
                bits(general.state()),
                "{name} ({way}): step {k}"
            );
            assert_eq!(cl.first_bad_component(), bad, "{name} ({way}): step {k}");
            let u = cl.fill_row(row);
            assert_eq!(
                bits(&[u.0, u.1]),
                bits(&[ug.0, ug.1]),
                "{name} ({way}): u at step {k}"
            );
            assert_eq!(bits(row), bits(row_g), "{name} ({way}): row at step {k}");
        }
        if bad.is_some() || k == setup.steps() {
            return k;
        }
        fast.advance();
        narrow.advance();
        general.advance();
    }
}

fn f(v: f64) -> toml::Value {
    toml::Value::Float(v)
}

fn s(v: &str) -> toml::Value {
    toml::Value::String(v.into())
}

fn floats(v: &[f64]) -> toml::Value {
    toml::Value::Array(v.iter().map(|x| f(*x)).collect())
}

#[test]
fn shipped_scenarios_step_alike_both_ways() {
    for (file, fast) in [
        ("chen-yu.toml", true),
        ("inverted-pendulum.toml", true),
        ("duffing.toml", true),
        ("duffing-affine.toml", false),
        ("drift.toml", false),
        ("robust-joint.toml", false),
    ] {
        let steps = compare(file, &with(file, &[]), fast);
        assert!(steps > 0, "{file}");
    }
    // the paper layout's kernel with the constant state length
    assert_eq!(kernel_of(&with("chen-yu.toml", &[])), Some((true, 53)));
    assert_eq!(
        kernel_of(&with("inverted-pendulum.toml", &[])),
        Some((true, 31))
    );
}

#[test]
fn paper_variants_step_alike_both_ways() {
    let pi = std::f64::consts::PI;
    let paper = "chen-yu.toml";
    let cases: Vec<(&str, Vec<(&str, toml::Value)>)> = vec![
        (
            "physical coordinates",
            vec![("plant.coordinates", s("physical"))],
        ),
        (
            "certainty equivalence",
            vec![("controller.law", s("certainty-equivalence"))],
        ),
        (
            "sampled",
            vec![
                ("simulation.control", s("sampled")),
                ("simulation.sample_period", f(0.005)),
            ],
        ),
        // b_min high enough for the projection and the band to act
        ("projection", vec![("estimator.b_min", f(1.85))]),
        (
            "projection, sampled",
            vec![
                ("estimator.b_min", f(1.85)),
                ("simulation.control", s("sampled")),
                ("simulation.sample_period", f(0.005)),
            ],
        ),
        (
            "frozen",
            vec![("estimator.adapt", toml::Value::Boolean(false))],
        ),
        (
            "smooth inverse",
            vec![
                ("controller.inverse", s("smooth")),
                ("controller.smooth_width", f(0.05)),
            ],
        ),
        // on the peaks, and beyond the shoulders
        (
            "at the peaks",
            vec![("plant.z0", floats(&[pi, 0.0, 0.0, 0.0]))],
        ),
        ("at rest", vec![("plant.z0", floats(&[0.0; 4]))]),
        (
            "beyond the shoulders",
            vec![("plant.z0", floats(&[5.0, -4.0, 0.3, 0.0]))],
        ),
        // the paper's layout with other peaks, and nine rules on one
        // premise (the variable-count kernel)
        (
            "other peaks",
            vec![(
                "fuzzy.peaks",
                toml::Value::Array(vec![
                    floats(&[-2.0, 0.25, 3.5]),
                    floats(&[-1.5, -0.75, 2.0]),
                ]),
            )],
        ),
        (
            "nine sets on one premise",
            vec![
                ("fuzzy.premises", toml::Value::Array(vec![1.into()])),
                (
                    "fuzzy.peaks",
                    toml::Value::Array(vec![floats(&[
                        -4.0, -3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0, 4.0,
                    ])]),
                ),
            ],
        ),
        (
            "three premises",
            vec![
                (
                    "fuzzy.premises",
                    toml::Value::Array(vec![1.into(), 2.into(), 3.into()]),
                ),
                (
                    "fuzzy.peaks",
                    toml::Value::Array(vec![
                        floats(&[-pi, 0.0, pi]),
                        floats(&[-pi, -1.0, 0.0, 2.0, pi]),
                        floats(&[-10.0, 10.0]),
                    ]),
                ),
                ("estimator.b_hat0", f(1.9)),
                ("estimator.gamma_a", f(75.5)),
                ("estimator.gamma_b", f(1000.5)),
                ("estimator.b_min", f(0.0051)),
            ],
        ),
        (
            "four premises",
            vec![
                (
                    "fuzzy.premises",
                    toml::Value::Array(vec![1.into(), 2.into(), 3.into(), 4.into()]),
                ),
                (
                    "fuzzy.peaks",
                    toml::Value::Array(vec![
                        floats(&[-pi, pi]),
                        floats(&[-pi, pi]),
                        floats(&[-10.0, 10.0]),
                        floats(&[-50.0, 50.0]),
                    ]),
                ),
                ("estimator.b_hat0", f(1.9)),
                ("estimator.gamma_a", f(75.5)),
                ("estimator.gamma_b", f(1000.5)),
                ("estimator.b_min", f(0.0051)),
            ],
        ),
    ];
    for (name, edits) in cases {
        let sc = with(paper, &edits);
        let moved = count(&super::kernel::BAND_MOVES);
        compare(name, &sc, true);
        if name.starts_with("projection") {
            let now = count(&super::kernel::BAND_MOVES);
            assert!(now > moved, "{name}: the band never moved a b_hat_i");
        }
        // the paper layout's kernel, with the constant state length, for
        // two premises of three sets; the variable one for the others
        let exact = ![
            "nine sets on one premise",
            "three premises",
            "four premises",
        ]
        .contains(&name);
        let want = if exact { (true, 53) } else { (false, 0) };
        assert_eq!(kernel_of(&sc), Some(want), "{name}: the kernel");
    }
}

/// A plant of three states through `dyn Plant` whose equations use `t`,
/// tracking a reference with the certainty-equivalence law, continuous and
/// sampled.
#[test]
fn an_expression_plant_with_time_steps_alike_both_ways() {
    let three = [
        (
            "plant.states",
            toml::Value::Array(vec![s("x"), s("v"), s("w")]),
        ),
        (
            "plant.derivatives",
            toml::Value::Array(vec![
                s("v"),
                s("w"),
                s("-x - 2*v - w - x^3 + 0.2*sin(3*t) + u"),
            ]),
        ),
        ("plant.z0", floats(&[0.2, 0.0, 0.0])),
        ("estimator.zhat0", floats(&[0.0, 0.0, 0.0])),
        ("controller.poles", floats(&[-2.0, -2.0, -2.0])),
        ("simulation.duration", f(5.0)),
    ];
    compare(
        "expression, continuous",
        &with("duffing.toml", &three),
        true,
    );
    let mut sampled = three.to_vec();
    sampled.push(("simulation.control", s("sampled")));
    sampled.push(("simulation.sample_period", f(0.01)));
    compare("expression, sampled", &with("duffing.toml", &sampled), true);
}

#[test]
fn a_diverging_run_diverges_alike_both_ways() {
    let sc = with(
        "chen-yu.toml",
        &[("estimator.gamma_a", f(1e7)), ("estimator.gamma_b", f(1e7))],
    );
    let steps = compare("diverging", &sc, true);
    let setup = Setup::new(&sc).unwrap();
    assert!(steps < setup.steps(), "the run was meant to diverge");
    // with a limit far out the state overflows inside a step: inf and NaN
    let far = with(
        "chen-yu.toml",
        &[
            ("estimator.gamma_a", f(1e7)),
            ("estimator.gamma_b", f(1e7)),
            ("simulation.divergence_limit", f(1e300)),
        ],
    );
    let setup = Setup::new(&far).unwrap();
    let mut cl = ClosedLoop::new(&setup).unwrap();
    while cl.first_bad_component().is_none() && cl.step_index() < setup.steps() {
        cl.advance();
    }
    let bad = cl.first_bad_component().map(|c| cl.state()[c]);
    assert!(
        bad.is_some_and(|v| !v.is_finite()),
        "the run was meant to overflow: {bad:?}"
    );
    compare("overflowing", &far, true);
    // each rule's (a_d - a_hat_i) . z is inf - inf = NaN from the start
    let nan_rows = toml::Value::Array(vec![floats(&[1e308, -1e308, 0.0, 0.0]); 9]);
    let nan = with(
        "chen-yu.toml",
        &[
            ("estimator.a_hat0", nan_rows),
            ("plant.z0", floats(&[2.0, 2.0, 0.0, 0.0])),
            ("simulation.divergence_limit", f(1.7e308)),
        ],
    );
    compare("NaN sums", &nan, true);
    // a(z) is inf - inf in the first stage (z2^2 and z3 overflow); on
    // premises z3, z4, z4 is a NaN premise in the second stage: the
    // paper layout's written-out weights hand over to the general ones
    let nan_premise = with(
        "chen-yu.toml",
        &[
            ("plant.z0", floats(&[0.5, 1e200, 1e307, 0.0])),
            (
                "fuzzy.premises",
                toml::Value::Array(vec![3.into(), 4.into()]),
            ),
            (
                "fuzzy.peaks",
                toml::Value::Array(vec![floats(&[-3.0, 0.0, 3.0]); 2]),
            ),
            ("simulation.divergence_limit", f(1.7e308)),
        ],
    );
    assert_eq!(kernel_of(&nan_premise), Some((true, 53)));
    let before = count(&super::kernel::GENERAL_WEIGHTS);
    let steps = compare("NaN premise", &nan_premise, true);
    assert!(steps < 3, "the run was meant to blow up at once: {steps}");
    let after = count(&super::kernel::GENERAL_WEIGHTS);
    assert!(after > before, "no NaN premise reached the weights");
}

#[test]
fn the_features_the_kernel_leaves_out_take_the_general_path() {
    for (name, edits) in [
        (
            "discrete",
            vec![
                ("simulation.control", s("discrete")),
                ("simulation.sample_period", f(0.005)),
            ],
        ),
        ("saturation", vec![("deadzone.u_max", f(5.0))]),
        ("a gain of -0", vec![("estimator.gamma_a", f(-0.0))]),
        (
            "81 rules",
            vec![
                (
                    "fuzzy.premises",
                    toml::Value::Array(vec![1.into(), 2.into(), 3.into(), 4.into()]),
                ),
                (
                    "fuzzy.peaks",
                    toml::Value::Array(vec![floats(&[-4.0, 0.0, 4.0]); 4]),
                ),
                ("estimator.b_hat0", f(1.9)),
                ("estimator.gamma_a", f(75.5)),
                ("estimator.gamma_b", f(1000.5)),
                ("estimator.b_min", f(0.0051)),
            ],
        ),
        (
            "linear feedback",
            vec![("controller.kind", s("linear-feedback"))],
        ),
        (
            "sigma",
            vec![
                ("estimator.modification", s("sigma")),
                ("estimator.sigma", f(0.05)),
            ],
        ),
    ] {
        let sc = with("chen-yu.toml", &edits);
        compare(name, &sc, false);
    }
}

#[test]
fn the_compact_step_stands_for_the_full_one() {
    // the paper scenarios: nearly every step over the live rules' estimates
    // alone, a few taken again in full (a premise crossing a peak within
    // the step), and the paper's initial a_hat has estimates of -0 (the
    // linearization at the peaks), which the compact step keeps as the
    // full one does; `compare` checks every number of every step
    for file in ["chen-yu.toml", "inverted-pendulum.toml"] {
        let sc = with(file, &[]);
        let setup = Setup::new(&sc).unwrap();
        let cl = ClosedLoop::with_kernel(&setup, true).unwrap();
        let est = &cl.state()[2 * setup.n()..];
        let zeros = est.iter().filter(|&&v| is_neg_zero(v)).count();
        let (c0, b0, z0) = (
            count(&super::kernel::COMPACT_STEPS),
            count(&super::kernel::BROKEN_STEPS),
            count(&super::kernel::SIGNED_ZEROS),
        );
        let steps = compare(file, &sc, true) as usize;
        let (compact, broken, fixes) = (
            count(&super::kernel::COMPACT_STEPS) - c0,
            count(&super::kernel::BROKEN_STEPS) - b0,
            count(&super::kernel::SIGNED_ZEROS) - z0,
        );
        // the fast way and the narrow one each take every step
        assert!(
            compact > 2 * steps * 99 / 100,
            "{file}: {compact} of {steps} steps compact"
        );
        assert!(broken > 0, "{file}: no step left its live set");
        if file == "chen-yu.toml" {
            assert!(zeros > 0, "{file}: no -0 estimate");
            assert!(fixes > 0, "{file}: the -0 estimates were never visited");
        }
    }
}

#[test]
fn the_written_out_grades_are_the_partitions() {
    use tsfuzzy_core::membership::triangular_partition;
    for c in [[-1.0f64, 0.0, 1.0], [-0.3, 0.2, 2.5], [0.0, 1e-9, 3.0]] {
        let mut vs = vec![f64::NEG_INFINITY, f64::INFINITY, -0.0, 0.0];
        for &p in &c {
            vs.extend([p, p.next_up(), p.next_down()]);
        }
        vs.extend((-400..=400).map(|k| k as f64 / 97.0));
        for v in vs {
            let (j, g) = super::kernel::live_grades_3(&c, v);
            assert_eq!(j, (c[1] <= v) as usize, "{c:?} at {v}");
            for (set, gs) in [j, j + 1].into_iter().zip(g) {
                let want = triangular_partition(&c, set, v);
                assert_eq!(gs.to_bits(), want.to_bits(), "{c:?}, set {set} at {v}");
            }
        }
    }
}
