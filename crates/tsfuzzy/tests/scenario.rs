//! Scenario loading: the paper file, defaults, round trips, and errors that
//! name their key.

use std::f64::consts::PI;
use tsfuzzy::scenario::{Gains, Pole};
use tsfuzzy::{Scenario, ScenarioError, Setup};

fn paper_text() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/chen-yu.toml"
    ))
    .unwrap()
}

/// The issues of a scenario text that must fail, as "key: message" lines.
fn errors_of(text: &str) -> Vec<String> {
    let err = match Scenario::from_toml(text) {
        Err(e) => e,
        Ok(s) => match Setup::new(&s) {
            Err(e) => e,
            Ok(_) => panic!("scenario unexpectedly valid"),
        },
    };
    err.issues().iter().map(|i| i.to_string()).collect()
}

fn assert_error(text: &str, key: &str, words: &str) {
    let errs = errors_of(text);
    assert!(
        errs.iter()
            .any(|e| e.starts_with(&format!("{key}:")) && e.contains(words)),
        "expected an error for `{key}` mentioning `{words}`, got {errs:#?}"
    );
}

#[test]
fn the_paper_file_is_the_spec_scenario() {
    let s = Scenario::from_toml(&paper_text()).unwrap();
    assert_eq!(s, Scenario::paper());
    assert_eq!(s.plant.z0, vec![PI / 5.0, PI / 5.0, PI / 5.0, 0.0]);
    assert_eq!(s.estimator.zhat0, vec![PI / 3.0, PI / 3.0, PI / 3.0, 0.0]);
    assert_eq!(s.simulation.record_every, 10);
    let setup = Setup::new(&s).unwrap();
    assert_eq!((setup.n(), setup.r()), (4, 9));
    assert_eq!(setup.design().a_d, vec![-625.0, -500.0, -150.0, -20.0]);
    assert_eq!(setup.steps(), 10_000);
    // linearized a_hat(0): rule 5 sits at the origin
    assert!(
        (setup.a_hat0()[16] + 200.0).abs() < 1e-12 && (setup.a_hat0()[18] + 85.0).abs() < 1e-12
    );
}

#[test]
fn written_scenario_reads_back_identically_with_defaults_filled() {
    // a minimal file: every optional key left out
    let text = paper_text()
        .lines()
        .filter(|l| {
            ![
                "record_every",
                "control",
                "divergence_limit",
                "coordinates",
                "law",
                "inverse",
                "deadzone =",
                "adapt",
                "a_hat0",
                "description",
            ]
            .iter()
            .any(|k| l.trim_start().starts_with(k))
        })
        .collect::<Vec<_>>()
        .join("\n");
    let s = Scenario::from_toml(&text).unwrap();
    assert_eq!(s.simulation.record_every, 1);
    assert_eq!(s.simulation.divergence_limit, 1e6);
    let setup = Setup::new(&s).unwrap();
    assert_eq!(
        setup.scenario().controller.deadzone,
        Some(s.deadzone.model())
    );
    let back = Scenario::from_toml(&setup.scenario().to_toml().unwrap()).unwrap();
    assert_eq!(&back, setup.scenario());
    // the smooth inverse's width is filled in too
    let mut sm = s.clone();
    sm.controller.inverse = tsfuzzy::scenario::InverseSpec::Smooth;
    let st = Setup::new(&sm).unwrap();
    assert_eq!(st.scenario().controller.smooth_width, Some(0.01));
}

#[test]
fn complex_pole_pairs_and_q_matrices() {
    let mut s = Scenario::paper();
    s.controller.poles = Some(vec![
        Pole::Complex([-2.0, 1.0]),
        Pole::Complex([-2.0, -1.0]),
        Pole::Real(-5.0),
        Pole::Real(-5.0),
    ]);
    let setup = Setup::new(&s).unwrap();
    // (s^2 + 4 s + 5)(s^2 + 10 s + 25) = s^4 + 14 s^3 + 70 s^2 + 150 s + 125
    assert_eq!(setup.design().a_d, vec![-125.0, -150.0, -70.0, -14.0]);
    let text = paper_text().replace(
        "poles = [-5.0, -5.0, -5.0, -5.0]",
        "poles = [[-2, 1], [-2, -1], -5, -5]",
    );
    let s2 = Scenario::from_toml(&text).unwrap();
    assert_eq!(Setup::new(&s2).unwrap().design().a_d, setup.design().a_d);
    let text = paper_text().replace(
        "Q = 0.01",
        "Q = [[0.01, 0, 0, 0], [0, 0.01, 0, 0], [0, 0, 0.01, 0], [0, 0, 0, 0.01]]",
    );
    let s3 = Scenario::from_toml(&text).unwrap();
    assert_eq!(
        Setup::new(&s3).unwrap().design().p,
        Setup::new(&Scenario::paper()).unwrap().design().p
    );
}

#[test]
fn the_printed_a_d_is_refused_with_its_eigenvalues() {
    let text = paper_text().replace(
        "poles = [-5.0, -5.0, -5.0, -5.0]",
        "a_d = [-15.5, -15.5, -15.5, -15.5]",
    );
    let errs = errors_of(&text);
    let e = errs
        .iter()
        .find(|e| e.starts_with("controller.a_d:"))
        .expect("an a_d error");
    assert!(e.contains("not Hurwitz"), "{e}");
    for ev in ["-14.4996493", "-1.0358288", "0.0177391", "1.0157267"] {
        assert!(e.contains(ev), "{e} lacks {ev}");
    }
}

/// Poles all in the left half plane whose polynomial the Routh-Hurwitz
/// test cannot take in floating point are not called "not Hurwitz" (with
/// eigenvalues of rounding in the right half plane): the error says what
/// is out of reach, and a spread it can take is Hurwitz and named by the
/// Lyapunov solve instead.
#[test]
fn poles_out_of_floating_points_reach_are_not_called_unstable() {
    let with = |poles: &str| {
        paper_text().replace(
            "poles = [-5.0, -5.0, -5.0, -5.0]",
            &format!("poles = {poles}"),
        )
    };
    for huge in ["-1e200", "-1e300"] {
        let errs = errors_of(&with(&format!("[{huge}, -5.0, -5.0, -5.0]")));
        let e = errs
            .iter()
            .find(|e| e.starts_with("controller.poles:"))
            .expect("a poles error");
        assert!(!e.contains("not Hurwitz"), "{e}");
        assert!(
            e.contains("every pole has a negative real part")
                && e.contains("within a few decades of one another (here 5e0 to 1e")
                && e.contains("smaller moduli"),
            "{e}"
        );
    }
    // all alike but huge: the moduli, not their spread, are at fault
    let errs = errors_of(&with("[-1e70, -1e70, -1e70, -1e70]"));
    let e = errs
        .iter()
        .find(|e| e.starts_with("controller.poles:"))
        .expect("a poles error");
    assert!(
        e.contains("smaller moduli (they reach 1e70") && !e.contains("a few decades"),
        "{e}"
    );
    assert_error(
        &with("[-1e100, -5.0, -5.0, -5.0]"),
        "controller.poles",
        "A_s is Hurwitz, but",
    );
}

/// A bad `[deadzone]` without a `[controller.deadzone]` is named once,
/// under its own key: the model it stands for is not blamed as well.
#[test]
fn a_bad_actuator_is_not_blamed_on_the_model_it_stands_for() {
    let model = "deadzone = { m = 1.0, br = 0.75, bl = -0.75 }\n";
    let t = paper_text();
    assert!(t.contains(model));
    let t = t.replace(model, "");
    for (from, to, key) in [
        ("m = 1.0", "m = -1.0", "deadzone.m"),
        ("br = 0.75", "br = -0.75", "deadzone.br"),
    ] {
        let errs = errors_of(&t.replacen(from, to, 1));
        assert!(
            errs.iter().any(|e| e.starts_with(&format!("{key}:"))),
            "{errs:?}"
        );
        assert!(
            !errs.iter().any(|e| e.starts_with("controller.deadzone")),
            "{errs:?}"
        );
    }
    // a model given is checked under its own key
    let errs = errors_of(&paper_text().replace(model, &model.replace("m = 1.0", "m = -2.0")));
    assert!(
        errs.iter().any(|e| e.starts_with("controller.deadzone.m:")),
        "{errs:?}"
    );
}

/// A negative count is refused with the limit the check then asks, not
/// the type's `>= 0` (which 0 would then fail).
#[test]
fn counts_from_one_say_so_when_negative() {
    let t = paper_text();
    assert!(t.contains("record_every = 10") && t.contains("premises = [1, 2]"));
    assert_error(
        &t.replace("record_every = 10", "record_every = -5"),
        "simulation.record_every",
        "expected a whole number >= 1",
    );
    assert_error(
        &t.replace("premises = [1, 2]", "premises = [-1, 2]"),
        "fuzzy.premises[0]",
        "a whole number from 1",
    );
}

#[test]
fn syntax_unknown_keys_and_types_name_the_key() {
    let errs = errors_of("name = \"x\"\n[simulation\nduration = 1");
    assert!(errs[0].contains("line 2"), "{errs:?}");
    assert_error(
        &paper_text().replace("record_every = 10", "recordevery = 10"),
        "simulation.recordevery",
        "did you mean `record_every`?",
    );
    let errs = errors_of(&paper_text().replace("record_every = 10", "recordevery = 10"));
    assert!(errs[0].contains("line 11"), "{errs:?}");
    assert_error(
        &paper_text().replace("duration = 10.0", "duration = \"ten\""),
        "simulation.duration",
        "invalid type",
    );
    assert_error(
        &paper_text().replace("Q = 0.01", "Q = \"big\""),
        "controller.Q",
        "a number (times the identity)",
    );
    assert_error(
        &paper_text().replace("a_hat0 = \"linearized\"", "a_hat0 = \"linearised\""),
        "estimator.a_hat0",
        "\"linearized\"",
    );
    assert_error(
        &paper_text().replace("control = \"continuous\"", "control = \"continous\""),
        "simulation.control",
        "did you mean `continuous`?",
    );
    assert_error(
        &paper_text().replace("step = 0.001\n", ""),
        "simulation",
        "missing field `step`",
    );
}

#[test]
fn values_are_checked_against_the_scheme() {
    let t = paper_text();
    assert_error(
        &t.replace(
            "poles = [-5.0, -5.0, -5.0, -5.0]",
            "poles = [-5.0, -5.0, -5.0, -5.0]\na_d = [-1.0, -1.0, -1.0, -1.0]",
        ),
        "controller",
        "not both",
    );
    assert_error(
        &t.replace("poles = [-5.0, -5.0, -5.0, -5.0]", ""),
        "controller",
        "give poles",
    );
    assert_error(
        &t.replace(
            "poles = [-5.0, -5.0, -5.0, -5.0]",
            "poles = [-5.0, -5.0, 1.0, -5.0]",
        ),
        "controller.poles[2]",
        "left half plane",
    );
    assert_error(
        &t.replace(
            "poles = [-5.0, -5.0, -5.0, -5.0]",
            "poles = [[-1, 2], [-1, 2], -5.0, -5.0]",
        ),
        "controller.poles",
        "conjugate pairs",
    );
    assert_error(
        &t.replace(
            "poles = [-5.0, -5.0, -5.0, -5.0]",
            "poles = [-5.0, -5.0, -5.0]",
        ),
        "controller.poles",
        "must have 4 poles",
    );
    assert_error(
        &t.replace(
            "Q = 0.01",
            "Q = [[1, 2, 0, 0], [2, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]",
        ),
        "controller.Q",
        "positive definite",
    );
    assert_error(
        &t.replace(
            "Q = 0.01",
            "Q = [[1, 0.5, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]",
        ),
        "controller.Q",
        "symmetric",
    );
    assert_error(
        &t.replace("Q = 0.01", "Q = [[1, 0], [0, 1]]"),
        "controller.Q",
        "must have 4 rows",
    );
    assert_error(
        &t.replace("Q = 0.01", "Q = -1.0"),
        "controller.Q",
        "must be > 0",
    );
    // Hurwitz poles, a Q whose P overflows: Q is named, not the poles
    assert_error(
        &t.replace("Q = 0.01", "Q = 1e308"),
        "controller.Q",
        "out of floating-point range",
    );
    assert_error(
        &t.replace("gamma_b = [1000.5, 1000.5,", "gamma_b = [1000.5,"),
        "estimator.gamma_b",
        "list of 9 numbers",
    );
    assert_error(
        &t.replace("gamma_a = [75.5,", "gamma_a = [-75.5,"),
        "estimator.gamma_a[0]",
        "must be >= 0",
    );
    assert_error(
        &t.replace("b_hat0 = [1.9,", "b_hat0 = [0.001,"),
        "estimator.b_hat0[0]",
        "below b_min",
    );
    // the certainty-equivalence law divides by sum_i h_i b_hat_i: mixed signs refused
    let ce = t.replace("law = \"paper\"", "law = \"certainty-equivalence\"");
    assert_error(
        &ce.replace("b_hat0 = [1.9,", "b_hat0 = [-1.9,"),
        "estimator.b_hat0",
        "same sign",
    );
    // (the paper's law divides by each b_hat_i on its own: mixed signs are fine)
    let mixed = Scenario::from_toml(&t.replace("b_hat0 = [1.9,", "b_hat0 = [-1.9,")).unwrap();
    assert!(Setup::new(&mixed).is_ok());
    assert_error(
        &t.replace("b_min = [0.0051,", "b_min = [0.0,"),
        "estimator.b_min[0]",
        "must be > 0",
    );
    assert_error(
        &t.replace("premises = [1, 2]", "premises = [1, 1]"),
        "fuzzy.premises[1]",
        "already a premise",
    );
    assert_error(
        &t.replace("premises = [1, 2]", "premises = [1, 5]"),
        "fuzzy.premises[1]",
        "between 1 and 4",
    );
    assert_error(
        &t.replace(
            "peaks = [[-3.141592653589793, 0.0,",
            "peaks = [[-3.141592653589793, -4.0,",
        ),
        "fuzzy.peaks[0][1]",
        "strictly increasing",
    );
    assert_error(
        &t.replace(
            "peaks = [[-3.141592653589793, 0.0, 3.141592653589793],",
            "peaks = [[0.0],",
        ),
        "fuzzy.peaks[0]",
        "at least 2 peaks",
    );
    assert_error(
        &t.replace("m = 1.0\nbr", "m = 0.0\nbr"),
        "deadzone.m",
        "must be > 0",
    );
    assert_error(
        &t.replace("bl = -0.75", "bl = 0.5"),
        "deadzone.bl",
        "must be <= 0",
    );
    assert_error(
        &t.replace("br = 0.75\n", "br = -0.1\n"),
        "deadzone.br",
        "must be >= 0",
    );
    assert_error(
        &t.replace(
            "deadzone = { m = 1.0, br = 0.75, bl = -0.75 }",
            "deadzone = { m = -1.0, br = 0.75, bl = -0.75 }",
        ),
        "controller.deadzone.m",
        "must be > 0",
    );
    assert_error(
        &t.replace("duration = 10.0", "duration = -1.0"),
        "simulation.duration",
        "must be > 0",
    );
    assert_error(
        &t.replace("duration = 10.0", "duration = nan"),
        "simulation.duration",
        "finite",
    );
    assert_error(
        &t.replace("step = 0.001", "step = 20.0"),
        "simulation.step",
        "<= simulation.duration",
    );
    assert_error(
        &t.replace("record_every = 10", "record_every = 0"),
        "simulation.record_every",
        ">= 1",
    );
    assert_error(
        &t.replace(
            "control = \"continuous\"",
            "control = \"sampled\"\nsample_period = 0.0015",
        ),
        "simulation.sample_period",
        "integer multiple",
    );
    assert_error(
        &t.replace("control = \"continuous\"", "control = \"sampled\""),
        "simulation.sample_period",
        "missing",
    );
    assert_error(
        &t.replace(
            "z0 = [0.6283185307179586, 0.6283185307179586,",
            "z0 = [0.6283185307179586,",
        ),
        "plant.z0",
        "must have 4 entries",
    );
    assert_error(
        &t.replace("zhat0 = [1.0471975511965976,", "zhat0 = [inf,"),
        "estimator.zhat0[0]",
        "finite",
    );
    assert_error(
        &t.replace("model = \"flexible-joint\"", "model = \"flexible-jiont\""),
        "plant.model",
        "did you mean \"flexible-joint\"?",
    );
    assert_error(&t.replace("MgL = 5.0, ", ""), "plant.params.MgL", "missing");
    assert_error(
        &t.replace("MgL = 5.0", "MgL = -5.0"),
        "plant.params.MgL",
        "must be > 0",
    );
    assert_error(
        &t.replace("MgL = 5.0", "Mgl = 5.0"),
        "plant.params.Mgl",
        "did you mean `MgL`?",
    );
    assert_error(
        &t.replace("a_hat0 = \"linearized\"", "a_hat0 = [[1, 2, 3, 4]]"),
        "estimator.a_hat0",
        "9 rows",
    );
}

#[test]
fn per_rule_lists_may_be_one_number() {
    let t = paper_text().replace(
        "gamma_b = [1000.5, 1000.5, 1000.5, 1000.5, 1000.5, 1000.5, 1000.5, 1000.5, 1000.5]",
        "gamma_b = 1000.5",
    );
    let s = Scenario::from_toml(&t).unwrap();
    assert_eq!(s.estimator.gamma_b, Gains::All(1000.5));
    let a = Setup::new(&s).unwrap();
    assert_eq!(a.gamma_b(), vec![1000.5; 9]);
    assert_eq!(
        a.gamma_b(),
        Setup::new(&Scenario::paper()).unwrap().gamma_b()
    );
}

#[test]
fn per_rule_lists_are_not_blamed_for_a_rule_base_that_has_no_count() {
    let paper = paper_text();
    let row = "peaks = [[-3.141592653589793, 0.0, 3.141592653589793],\n         [-3.141592653589793, 0.0, 3.141592653589793]]";
    assert!(paper.contains(row));
    let a_rows = "a_hat0 = [[0.0, 0.0, 0.0, 0.0]]";
    for broken in [
        // one list of peaks for two premises
        "peaks = [[-3.141592653589793, 0.0, 3.141592653589793]]",
        // a premise with a single peak
        "peaks = [[0.0], [-3.141592653589793, 0.0, 3.141592653589793]]",
    ] {
        for text in [
            paper.replace(row, broken),
            paper
                .replace(row, broken)
                .replace("a_hat0 = \"linearized\"", a_rows),
        ] {
            let errs = errors_of(&text);
            assert!(
                errs.iter().all(|e| e.starts_with("fuzzy.peaks")),
                "only the rule base is at fault: {errs:#?}"
            );
        }
    }
    // no premises at all: no count either (it was 1, and the lists were
    // blamed against "fuzzy.peaks has  sets")
    let none = paper
        .replace("premises = [1, 2]", "premises = []")
        .replace(row, "peaks = []");
    let errs = errors_of(&none);
    assert!(
        !errs.is_empty() && errs.iter().all(|e| e.starts_with("fuzzy.")),
        "only the rule base is at fault: {errs:#?}"
    );
    // a gain's own value is still checked without a count
    let broken = paper.replace(row, "peaks = [[0.0]]");
    for (line, key, words) in [
        (
            "gamma_a = -1.0",
            "estimator.gamma_a[0]",
            "must be >= 0, got -1",
        ),
        ("b_min = 0.0", "estimator.b_min[0]", "must be > 0, got 0"),
        (
            "gamma_b = [1.0, -2.0]",
            "estimator.gamma_b[1]",
            "must be >= 0, got -2",
        ),
    ] {
        let (name, _) = line.split_once(" = ").unwrap();
        let old_line = paper
            .lines()
            .find(|l| l.starts_with(&format!("{name} = ")))
            .unwrap();
        assert_error(&broken.replace(old_line, line), key, words);
    }
    // with a count, a list of the wrong length is an error, and the message
    // says where the count comes from
    let four = paper.replace(
        row,
        "peaks = [[-3.0, 0.0, 1.0, 3.0], [-3.141592653589793, 0.0, 3.141592653589793]]",
    );
    assert_error(
        &four,
        "estimator.gamma_a",
        "12 numbers (one per rule: fuzzy.peaks has 4 x 3 sets), got 9",
    );
    assert_error(
        &four.replace("a_hat0 = \"linearized\"", a_rows),
        "estimator.a_hat0",
        "12 rows (one per rule: fuzzy.peaks has 4 x 3 sets) of 4 numbers, got 1",
    );
}

#[test]
fn overlapping_trapezoid_tops_are_named_at_their_width() {
    let t = paper_text().replace(
        "premises = [1, 2]\n",
        "premises = [1, 2]\nshapes = [\"trapezoid\", \"triangle\"]\nwidths = [[0.5, 0.5, 3.0], []]\n",
    );
    // 0 + 0.5 < pi - 3: no slope between the second and the third set
    let errs = errors_of(&t);
    assert_eq!(errs.len(), 1, "{errs:#?}");
    assert!(
        errs[0].starts_with("fuzzy.widths[0][1]: the tops of sets 1 and 2 leave no slope"),
        "{errs:#?}"
    );
    // touching tops are refused too, as the core refuses them
    let touching = t.replace("[0.5, 0.5, 3.0]", "[0.5, 1.0, 2.141592653589793]");
    assert_error(&touching, "fuzzy.widths[0][1]", "leave no slope");
    let fine = t.replace("[0.5, 0.5, 3.0]", "[0.5, 0.5, 2.0]");
    Setup::new(&Scenario::from_toml(&fine).unwrap()).unwrap();
}

#[test]
fn q_problems_show_even_when_a_s_fails_too() {
    let t = paper_text()
        .replace(
            "poles = [-5.0, -5.0, -5.0, -5.0]",
            "a_d = [-15.5, -15.5, -15.5, -15.5]",
        )
        .replace(
            "Q = 0.01",
            "Q = [[1, 2, 0, 0], [2, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]",
        );
    let errs = errors_of(&t);
    assert!(
        errs.iter().any(|e| e.starts_with("controller.a_d:")),
        "{errs:?}"
    );
    assert!(
        errs.iter()
            .any(|e| e.starts_with("controller.Q:") && e.contains("positive definite")),
        "{errs:?}"
    );
}

#[test]
fn every_problem_is_reported_at_once() {
    let t = paper_text()
        .replace("duration = 10.0", "duration = -1.0")
        .replace("bl = -0.75", "bl = 0.5");
    let errs = errors_of(&t);
    assert!(errs.len() >= 2, "{errs:?}");
    assert!(matches!(
        Setup::new(&Scenario::from_toml(&t).unwrap()),
        Err(ScenarioError::Invalid { .. })
    ));
}
