//! The batched runs (`lanes/`) against the scalar ones: every row and
//! every summary equal, bit for bit, for a mix of runs that share the
//! batch's structure (differing in parameters, initial states, step sizes
//! and lengths, one diverging) and runs it leaves to the scalar loop.

use super::lanes::{
    run_batch_on, Isa, BROKEN_STEPS, COMPACT_STEPS, NAN_NUMERATORS, NAN_PREMISE_STAGES,
    NEG_ZERO_VISITS, STOPS_LIVE, STOPS_NOT_FINITE,
};
use super::{count, run, runs_in_lockstep};
use crate::output::{MemorySink, RowSink};
use crate::{Scenario, Setup};

fn scenario(file: &str, edits: &str) -> Scenario {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/").to_string() + file;
    let mut t: toml::Table = std::fs::read_to_string(path).unwrap().parse().unwrap();
    let e: toml::Table = edits.parse().unwrap();
    for (section, v) in e {
        let dst = t
            .entry(section)
            .or_insert_with(|| toml::Value::Table(Default::default()));
        for (k, v) in v.as_table().unwrap() {
            dst.as_table_mut().unwrap().insert(k.clone(), v.clone());
        }
    }
    Scenario::from_table(t).unwrap()
}

fn bits(rows: &[Vec<f64>]) -> Vec<Vec<u64>> {
    rows.iter()
        .map(|r| r.iter().map(|v| v.to_bits()).collect())
        .collect()
}

#[test]
fn batched_runs_equal_the_scalar_runs() {
    let paper = "chen-yu.toml";
    let mut scenarios = vec![];
    for (i, br) in [0.5, 0.65, 0.8, 0.95, 0.75].iter().enumerate() {
        let k = 39.0 + 0.4 * i as f64;
        scenarios.push(scenario(
            paper,
            &format!("deadzone = {{ m = 1.0, br = {br}, bl = -0.75 }}\nplant = {{ model = \"flexible-joint\", coordinates = \"normal-form\", params = {{ MgL = 5.0, I = 1.0, J = 1.0, k = {k} }}, z0 = [0.6, {}, 0.1, 0.0] }}", 0.1 * i as f64),
        ));
    }
    // other lengths and step sizes, a diverging run, the other shapes
    scenarios.push(scenario(
        paper,
        "simulation = { duration = 3.0, step = 0.002, record_every = 7 }",
    ));
    scenarios.push(scenario(paper, "estimator = { gamma_a = 1e7, gamma_b = 1e7, b_hat0 = 1.9, b_min = 0.0051, zhat0 = [1.0, 1.0, 1.0, 0.0] }"));
    scenarios.push(scenario(paper, "simulation = { duration = 2.0, step = 0.001 }\nplant = { model = \"flexible-joint\", coordinates = \"physical\", params = { MgL = 5.0, I = 1.0, J = 1.0, k = 40.0 }, z0 = [0.6, 0.6, 0.6, 0.0] }"));
    scenarios.push(scenario(paper, "controller = { law = \"paper\", poles = [-5.0, -5.0, -5.0, -5.0], Q = 0.01, inverse = \"smooth\", smooth_width = 0.05 }"));
    scenarios.push(scenario(paper, "estimator = { adapt = false, b_hat0 = 1.9, gamma_a = 1.0, gamma_b = 1.0, b_min = 0.0051, zhat0 = [1.0, 1.0, 1.0, 0.0] }"));
    scenarios.push(scenario(paper, "plant = { model = \"flexible-joint\", coordinates = \"normal-form\", params = { MgL = 5.0, I = 1.0, J = 1.0, k = 40.0 }, z0 = [0.0, 0.0, 0.0, 0.0] }"));
    // overflowing inside a step (inf, then NaN premises: every rule's
    // quotient), and NaN law sums from the start
    scenarios.push(scenario(paper, "estimator = { gamma_a = 1e7, gamma_b = 1e7, b_hat0 = 1.9, b_min = 0.0051, zhat0 = [1.0, 1.0, 1.0, 0.0] }\nsimulation = { duration = 10.0, step = 0.001, divergence_limit = 1e300 }"));
    scenarios.push(scenario(paper, "estimator = { a_hat0 = [[1e308, -1e308, 0.0, 0.0], [1e308, -1e308, 0.0, 0.0], [1e308, -1e308, 0.0, 0.0], [1e308, -1e308, 0.0, 0.0], [1e308, -1e308, 0.0, 0.0], [1e308, -1e308, 0.0, 0.0], [1e308, -1e308, 0.0, 0.0], [1e308, -1e308, 0.0, 0.0], [1e308, -1e308, 0.0, 0.0]], b_hat0 = 1.9, gamma_a = 75.5, gamma_b = 1000.5, b_min = 0.0051, zhat0 = [1.0, 1.0, 1.0, 0.0] }\nsimulation = { duration = 1.0, step = 0.001, divergence_limit = 1.7e308 }\nplant = { model = \"flexible-joint\", coordinates = \"normal-form\", params = { MgL = 5.0, I = 1.0, J = 1.0, k = 40.0 }, z0 = [2.0, 2.0, 0.0, 0.0] }"));
    // a plant whose a(z) is inf - inf in the first stage (z2^2 and z3
    // overflow), on premises z3, z4: z4 is NaN in the second stage (a NaN
    // premise: every rule's quotient; the estimator's s is NaN then too, so
    // every derivative is NaN either way)
    scenarios.push(scenario(paper, "simulation = { duration = 1.0, step = 0.001, divergence_limit = 1.7e308 }\nplant = { model = \"flexible-joint\", coordinates = \"normal-form\", params = { MgL = 5.0, I = 1.0, J = 1.0, k = 40.0 }, z0 = [0.5, 1e200, 1e307, 0.0] }\nfuzzy = { premises = [3, 4], peaks = [[-3.0, 0.0, 3.0], [-3.0, 0.0, 3.0]] }"));
    // a gain of -0 (the scalar run takes the general path: the fast path's
    // idle-rule zero would carry the wrong sign)
    scenarios.push(scenario(paper, "estimator = { gamma_a = -0.0, gamma_b = 1000.5, b_hat0 = 1.9, b_min = 0.0051, zhat0 = [1.0, 1.0, 1.0, 0.0] }\nsimulation = { duration = 1.0, step = 0.001 }"));
    // more runs of the first structure than lanes: lanes take new runs
    for br in [0.55, 0.6, 0.7] {
        scenarios.push(scenario(
            paper,
            &format!("deadzone = {{ m = 1.1, br = {br}, bl = -0.7 }}\nsimulation = {{ duration = 4.0, step = 0.001 }}"),
        ));
    }
    // not batched: tracking, discrete control
    scenarios.push(scenario(
        "inverted-pendulum.toml",
        "simulation = { duration = 2.0 }",
    ));
    scenarios.push(scenario(
        paper,
        "simulation = { duration = 2.0, control = \"discrete\", sample_period = 0.005 }",
    ));
    let setups: Vec<Setup> = scenarios.iter().map(|s| Setup::new(s).unwrap()).collect();
    let refs: Vec<&Setup> = setups.iter().collect();
    let isas = Isa::available();
    let before = (count(&NAN_PREMISE_STAGES), count(&NAN_NUMERATORS));
    let not_finite = || count(&STOPS_NOT_FINITE);
    let not_finite_before = not_finite();
    for &isa in &isas {
        compare_with_scalar(&setups, isa, true);
    }
    // a compact step met an overflow and was taken in full (on every
    // instruction set)
    assert!(
        not_finite() >= not_finite_before + isas.len(),
        "no compact step stopped at a number not finite"
    );
    // the NaN branches were taken (on every instruction set)
    assert!(
        count(&NAN_PREMISE_STAGES) >= before.0 + isas.len(),
        "no NaN premise"
    );
    assert!(
        count(&NAN_NUMERATORS) >= before.1 + isas.len(),
        "no NaN numerator"
    );
    // and the batch did run them: all but the last two share its structure
    let shared = refs
        .iter()
        .filter(|s| super::lanes::shape_of(s).is_some())
        .count();
    assert_eq!(shared, refs.len() - 2);
    // tsfuzzy_core::dot's sum starts from -0, as the estimator's last row
    // here does
    let dot: f64 = tsfuzzy_core::dot(&[-1.0], &[0.0]);
    assert!(dot == 0.0 && dot.is_sign_negative());
    assert!(isas.contains(&Isa::detect()), "{isas:?}");
    let lockstep = refs.iter().filter(|s| runs_in_lockstep(s)).count();
    assert_eq!(lockstep, if isas.len() > 1 { shared } else { 0 });
}

/// The compact steps ([`super::lanes`]'s `Batch::step`) give the full
/// steps' numbers (every row and summary against the scalar runs), and
/// they are what runs: nearly every step of a Monte Carlo batch is one,
/// some are taken again in full (a premise crossing its middle peak
/// inside a step), and rules are visited for their -0 estimates alone.
#[test]
fn the_compact_steps_stand_for_the_full_ones() {
    let counts = || {
        (
            count(&COMPACT_STEPS),
            count(&BROKEN_STEPS),
            count(&NEG_ZERO_VISITS),
            count(&STOPS_LIVE),
        )
    };
    // a Monte Carlo batch of the paper's scenario, as a sweep makes
    let monte_carlo: Vec<Setup> = (0..8)
        .map(|i| {
            let (br, k) = (0.5 + 0.05 * i as f64, 39.0 + 0.25 * i as f64);
            Setup::new(&scenario(
                "chen-yu.toml",
                &format!("deadzone = {{ m = 1.0, br = {br}, bl = -0.75 }}\nplant = {{ model = \"flexible-joint\", coordinates = \"normal-form\", params = {{ MgL = 5.0, I = 1.0, J = 1.0, k = {k} }}, z0 = [0.6, 0.0, 0.0, 0.0] }}"),
            ))
            .unwrap()
        })
        .collect();
    // runs of different lengths, so that lanes take new runs while the
    // others go on: each new run brings the paper's -0 estimates (rules 2
    // and 4), which the compact steps then visit
    let refills: Vec<Setup> = (0..20)
        .map(|i| {
            Setup::new(&scenario(
                "chen-yu.toml",
                &format!(
                    "simulation = {{ duration = {}, step = 0.001 }}",
                    0.3 + 0.1 * i as f64
                ),
            ))
            .unwrap()
        })
        .collect();
    for isa in Isa::available() {
        let before = counts();
        compare_with_scalar(&monte_carlo, isa, false);
        let after = counts();
        let (compact, broken) = (after.0 - before.0, after.1 - before.1);
        let live_stops = after.3 - before.3;
        // two batches (with rows, and summaries only) of 10,000 steps, each
        // step taken in `parts` parts; the first step of each is a full one
        let parts = isa.parts();
        assert!(
            compact + broken == parts * 2 * 9_999,
            "{isa:?}: {compact} + {broken}"
        );
        assert!(
            compact > parts * 2 * 9_900,
            "{isa:?}: {compact} compact steps"
        );
        assert!(broken > 0, "{isa:?}: no step was taken again in full");
        assert!(
            live_stops > 0,
            "{isa:?}: no stage found a rule left out live"
        );
        compare_with_scalar(&refills, isa, false);
        let neg_zero = count(&NEG_ZERO_VISITS) - after.2;
        assert!(neg_zero > 0, "{isa:?}: no rule was visited for a -0");
    }
}

/// Runs `setups` batched on `isa` (with rows, and summaries only) and one
/// by one, and compares every row and summary.
fn compare_with_scalar(setups: &[Setup], isa: Isa, diverging: bool) -> usize {
    let refs: Vec<&Setup> = setups.iter().collect();
    let mut ours: Vec<MemorySink> = setups.iter().map(|_| MemorySink::default()).collect();
    let mut sinks: Vec<&mut dyn RowSink> = ours.iter_mut().map(|s| s as &mut dyn RowSink).collect();
    let batched = run_batch_on(&refs, &mut sinks, isa, 1);
    let summaries_only = run_batch_on(&refs, &mut [], isa, 1);
    let mut diverged = 0;
    for (i, setup) in setups.iter().enumerate() {
        let mut theirs = MemorySink::default();
        let mut scalar = run(setup, &mut theirs).unwrap();
        for mut b in [
            batched[i].as_ref().unwrap().clone(),
            summaries_only[i].as_ref().unwrap().clone(),
        ] {
            b.wall_time_s = 0.0;
            scalar.wall_time_s = 0.0;
            let (a, s) = (
                serde_json::to_string(&b).unwrap(),
                serde_json::to_string(&scalar).unwrap(),
            );
            assert_eq!(a, s, "run {i} ({isa:?}): summary");
        }
        assert_eq!(ours[i].columns, theirs.columns, "run {i}: columns");
        assert_eq!(
            bits(&ours[i].rows),
            bits(&theirs.rows),
            "run {i} ({isa:?}): rows"
        );
        diverged += scalar.diverged as usize;
    }
    assert!(diverged >= 1 || !diverging, "a run was meant to diverge");
    diverged
}
