//! Thousands of randomly mutated scenarios (values, types, deleted and added
//! keys) go through the loader, the set-up and the check report: none may
//! panic, and every rejection must name a key or say where it failed.

use proptest::prelude::*;
use toml::{Table, Value};
use tsfuzzy::{Scenario, Setup};
use tsfuzzy_lab::check::Report;

/// A scenario with the newer parts: an expression plant with a measurement
/// map, a reference, shaped premises, discrete control.
const RICH: &str = r#"
name = "rich"
[simulation]
duration = 1.0
step = 0.001
control = "discrete"
sample_period = 0.002
estimator_integrator = "rk4"
[plant]
model = "expression"
coordinates = "physical"
states = ["q", "w"]
params = { g = 9.8, l = 1.0 }
derivatives = ["w", "(g/l)*sin(q) + u"]
measurement = ["q", "w"]
inverse = ["z1", "z2"]
z0 = [0.1, 0.0]
[deadzone]
m = 1.0
br = 0.2
bl = -0.2
bounds = { m_max = 1.5, br_max = 0.3, bl_min = -0.3 }
[fuzzy]
premises = [1, 2]
peaks = [[-1.0, 0.0, 1.0], [-2.0, 2.0]]
shapes = ["trapezoid", "bell"]
widths = [[0.1, 0.1, 0.1], [1.0, 1.0]]
slopes = [[], [2.0, 2.0]]
[controller]
poles = [[-2.0, 1.0], [-2.0, -1.0]]
Q = [[1.0, 0.0], [0.0, 1.0]]
inverse = "smooth"
smooth_width = 0.05
[estimator]
zhat0 = [0.1, 0.0]
b_hat0 = "linearized"
gamma_a = 1.0
gamma_b = 1.0
b_min = 0.1
"#;

fn paper_table() -> Table {
    tsfuzzy::scenario::PAPER_SCENARIO_TOML
        .parse::<Table>()
        .unwrap()
}

/// Every path into the table: keys, and array elements by index.
fn paths(v: &Value, prefix: &mut Vec<PathStep>, out: &mut Vec<Vec<PathStep>>) {
    match v {
        Value::Table(t) => {
            for (k, x) in t {
                prefix.push(PathStep::Key(k.clone()));
                out.push(prefix.clone());
                paths(x, prefix, out);
                prefix.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                prefix.push(PathStep::Index(i));
                out.push(prefix.clone());
                paths(x, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

#[derive(Clone, Debug)]
enum PathStep {
    Key(String),
    Index(usize),
}

fn get_mut<'a>(v: &'a mut Value, path: &[PathStep]) -> Option<&'a mut Value> {
    let mut cur = v;
    for s in path {
        cur = match (s, cur) {
            (PathStep::Key(k), Value::Table(t)) => t.get_mut(k)?,
            (PathStep::Index(i), Value::Array(a)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(cur)
}

#[derive(Clone, Debug)]
enum Mutation {
    Set(usize, Value),
    Delete(usize),
    Add(usize, String, Value),
}

fn scalar() -> impl Strategy<Value = Value> {
    prop_oneof![
        any::<i64>().prop_map(Value::Integer),
        (-3i64..12).prop_map(Value::Integer),
        any::<f64>().prop_map(Value::Float),
        (-1e3f64..1e3).prop_map(Value::Float),
        Just(Value::Float(f64::NAN)),
        Just(Value::Float(f64::INFINITY)),
        Just(Value::Float(-0.0)),
        Just(Value::Float(1e300)),
        any::<bool>().prop_map(Value::Boolean),
        "[a-z_-]{0,12}".prop_map(Value::String),
        prop::sample::select(vec![
            "linearized",
            "sampled",
            "physical",
            "smooth",
            "certainty-equivalence",
            "flexible-joint"
        ])
        .prop_map(|s| Value::String(s.into())),
    ]
}

fn value() -> impl Strategy<Value = Value> {
    scalar().prop_recursive(3, 24, 6, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..6).prop_map(Value::Array),
            prop::collection::btree_map("[a-zA-Z_]{1,8}", inner, 0..3)
                .prop_map(|m| Value::Table(m.into_iter().collect())),
        ]
    })
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<usize>(), value()).prop_map(|(i, v)| Mutation::Set(i, v)),
        2 => any::<usize>().prop_map(Mutation::Delete),
        1 => (any::<usize>(), "[a-z_]{1,10}", value()).prop_map(|(i, k, v)| Mutation::Add(i, k, v)),
    ]
}

fn apply(root: &mut Value, m: &Mutation) {
    let mut all = Vec::new();
    paths(root, &mut Vec::new(), &mut all);
    if all.is_empty() {
        return;
    }
    match m {
        Mutation::Set(i, v) => {
            if let Some(slot) = get_mut(root, &all[i % all.len()]) {
                *slot = v.clone();
            }
        }
        Mutation::Delete(i) => {
            let path = &all[i % all.len()];
            let (last, parent) = path.split_last().unwrap();
            match (get_mut(root, parent), last) {
                (Some(Value::Table(t)), PathStep::Key(k)) => {
                    t.remove(k);
                }
                (Some(Value::Array(a)), PathStep::Index(i)) if *i < a.len() => {
                    a.remove(*i);
                }
                _ => {}
            }
        }
        Mutation::Add(i, k, v) => {
            let path = &all[i % all.len()];
            if let Some(Value::Table(t)) = get_mut(root, path) {
                t.insert(k.clone(), v.clone());
            } else if let Value::Table(t) = root {
                t.insert(k.clone(), v.clone());
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_scenarios_never_panic(muts in prop::collection::vec(mutation(), 1..5)) {
        let mut root = Value::Table(paper_table());
        for m in &muts {
            apply(&mut root, m);
        }
        let Ok(text) = toml::to_string(&root) else { return Ok(()) };
        match Scenario::from_toml(&text) {
            Err(e) => {
                prop_assert!(!e.issues().is_empty());
                let report = Report::from_toml(&text);
                prop_assert!(!report.valid);
            }
            Ok(s) => {
                let report = Report::new(&s);
                match Setup::new(&s) {
                    Ok(_) => prop_assert!(report.valid),
                    Err(e) => {
                        prop_assert!(!report.valid);
                        prop_assert!(!e.issues().is_empty());
                        for i in e.issues() {
                            prop_assert!(!i.message.is_empty());
                        }
                    }
                }
                let _ = report.to_string();
            }
        }
    }

    #[test]
    fn mutated_rich_scenarios_never_panic(muts in prop::collection::vec(mutation(), 1..4)) {
        let mut root = Value::Table(RICH.parse::<Table>().unwrap());
        for m in &muts {
            apply(&mut root, m);
        }
        let Ok(text) = toml::to_string(&root) else { return Ok(()) };
        if let Ok(s) = Scenario::from_toml(&text) {
            let report = Report::new(&s);
            prop_assert_eq!(report.valid, Setup::new(&s).is_ok());
            let _ = report.to_string();
        }
    }

    #[test]
    fn random_text_never_panics(text in "[ -~\n]{0,200}") {
        let _ = Scenario::from_toml(&text);
        let _ = Report::from_toml(&text).to_string();
    }
}

#[test]
fn the_rich_scenario_is_valid_and_runs() {
    let s = Scenario::from_toml(RICH).unwrap();
    let setup = Setup::new(&s).unwrap_or_else(|e| panic!("{e}"));
    let summary = tsfuzzy::run(&setup, &mut tsfuzzy::output::NullSink).unwrap();
    assert!(summary.final_z.iter().all(|v| v.is_finite()));
}
