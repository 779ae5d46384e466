//! T-S models in and out (`docs/models.md`): hand-written `.fis` files in
//! MATLAB's format import and evaluate as MATLAB's formulas say (an
//! independent evaluation written here from the format's description),
//! exports read back to the same model, bad files name their line, and
//! identification recovers a known model.

use tsfuzzy::core::membership::Shape;
use tsfuzzy::models::identify::{identify, Data, Method};
use tsfuzzy::models::{Consequent, Partition, TsModel};

fn fixture(name: &str) -> String {
    std::fs::read_to_string(format!(
        "{}/tests/fixtures/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

/// MATLAB's membership functions, from the toolbox's definitions.
#[derive(Clone, Copy)]
enum MatlabMf {
    Tri(f64, f64, f64),
    Trap(f64, f64, f64, f64),
    Gauss(f64, f64),
    Bell(f64, f64, f64),
}

fn mu(m: MatlabMf, x: f64) -> f64 {
    match m {
        MatlabMf::Tri(a, b, c) => mu(MatlabMf::Trap(a, b, b, c), x),
        MatlabMf::Trap(a, b, c, d) => {
            let up = if x >= b {
                1.0
            } else if x < a {
                0.0
            } else {
                (x - a) / (b - a)
            };
            let down = if x <= c {
                1.0
            } else if x > d {
                0.0
            } else {
                (d - x) / (d - c)
            };
            up.min(down)
        }
        MatlabMf::Gauss(sigma, c) => (-(x - c) * (x - c) / (2.0 * sigma * sigma)).exp(),
        MatlabMf::Bell(a, b, c) => 1.0 / (1.0 + ((x - c) / a).abs().powf(2.0 * b)),
    }
}

/// A Sugeno FIS with prod and wtaver: `rules[k] = (mf index per input or
/// None, output coefficients [per input.., constant])`.
struct Fis {
    mfs: Vec<Vec<MatlabMf>>,
    rules: Vec<(Vec<Option<usize>>, Vec<f64>)>,
}

impl Fis {
    /// The output, and the sum of |w_r f_r| / sum w_r (the scale of the
    /// terms, for a relative comparison).
    fn eval(&self, x: &[f64]) -> (f64, f64) {
        let (mut num, mut den, mut scale) = (0.0, 0.0, 0.0);
        for (ante, coef) in &self.rules {
            let w: f64 = ante
                .iter()
                .enumerate()
                .map(|(j, a)| a.map_or(1.0, |k| mu(self.mfs[j][k], x[j])))
                .product();
            let f: f64 = coef[..x.len()]
                .iter()
                .zip(x)
                .map(|(c, v)| c * v)
                .sum::<f64>()
                + coef[x.len()];
            num += w * f;
            den += w;
            scale += (w * f).abs();
        }
        (num / den, scale / den)
    }
}

/// Deterministic points in `[lo, hi]` (a small LCG).
struct Points(u64);
impl Points {
    fn next(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

fn compare(model: &TsModel, fis: &Fis, ranges: &[(f64, f64)]) {
    let mut p = Points(7);
    for _ in 0..1000 {
        let x: Vec<f64> = ranges.iter().map(|(lo, hi)| p.next(*lo, *hi)).collect();
        let (want, scale) = fis.eval(&x);
        let n = model.n;
        let got = model.predict(&x[..n], x[n]).unwrap();
        assert!(
            (got - want).abs() <= 1e-12 * scale.max(f64::MIN_POSITIVE),
            "at {x:?}: tsfuzzy {got}, MATLAB's formulas {want}"
        );
    }
}

#[test]
fn a_hand_written_partition_fis_evaluates_as_matlab_does() {
    let mut warnings = Vec::new();
    let m = TsModel::from_fis(&fixture("partition.fis"), &mut warnings).unwrap();
    assert_eq!((m.n, m.premises.clone(), m.rules.len()), (2, vec![0, 1], 6));
    assert_eq!(m.partitions[0].peaks, vec![-2.0, 0.0, 2.0]);
    assert_eq!(m.partitions[1].peaks, vec![-1.0, 1.0]);
    // the rate's end sets stop at +-5; tsfuzzy's saturate: said, by line
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    assert!(
        warnings[0].contains("line 26") && warnings[0].contains("below"),
        "{warnings:?}"
    );
    let inf = f64::INFINITY;
    let fis = Fis {
        mfs: vec![
            vec![
                MatlabMf::Trap(0.0, 2.0, inf, inf),
                MatlabMf::Trap(-inf, -inf, -2.0, 0.0),
                MatlabMf::Tri(-2.0, 0.0, 2.0),
            ],
            vec![
                MatlabMf::Trap(-5.0, -5.0, -1.0, 1.0),
                MatlabMf::Trap(-1.0, 1.0, 5.0, 5.0),
            ],
            vec![],
        ],
        rules: vec![
            (vec![Some(1), Some(0), None], vec![1.5, -0.5, 2.0, 0.25]),
            (vec![Some(1), Some(1), None], vec![-2.0, 1.0, 1.0, -0.75]),
            (vec![Some(2), Some(0), None], vec![0.5, 0.5, 3.0, 0.0]),
            (vec![Some(0), Some(1), None], vec![0.0, 2.0, 1.5, -1.0]),
            (vec![Some(2), Some(1), None], vec![4.0, -1.0, 0.5, 1.0]),
            (vec![Some(0), Some(0), None], vec![-1.0, -3.0, 2.5, 0.5]),
        ],
    };
    // the angle beyond its range too (shoulders to infinity); the rate
    // inside +-5, where the two agree
    compare(&m, &fis, &[(-3.0, 3.0), (-5.0, 5.0), (-10.0, 10.0)]);
}

#[test]
fn trapezoids_gaussians_and_bells_evaluate_as_matlab_does() {
    let mut w = Vec::new();
    let m = TsModel::from_fis(&fixture("trapezoid.fis"), &mut w).unwrap();
    assert!(w.is_empty(), "{w:?}");
    assert_eq!(m.partitions[0].shape, Shape::Trapezoid);
    let inf = f64::INFINITY;
    let fis = Fis {
        mfs: vec![
            vec![
                MatlabMf::Trap(-inf, -inf, -3.0, -2.0),
                MatlabMf::Trap(-3.0, -2.0, 0.0, 1.0),
                MatlabMf::Trap(0.0, 1.0, inf, inf),
            ],
            vec![],
        ],
        rules: vec![
            (vec![Some(0), None], vec![2.0, 1.0, 0.0]),
            (vec![Some(1), None], vec![-1.0, 3.0, 0.5]),
            (vec![Some(2), None], vec![0.5, 2.0, -1.0]),
        ],
    };
    compare(&m, &fis, &[(-4.0, 2.0), (-1.0, 1.0)]);

    let m = TsModel::from_fis(&fixture("smooth.fis"), &mut w).unwrap();
    assert_eq!(m.partitions[0].shape, Shape::Gaussian);
    assert_eq!(m.partitions[1].shape, Shape::Bell);
    let fis = Fis {
        mfs: vec![
            vec![MatlabMf::Gauss(0.8, -1.0), MatlabMf::Gauss(1.2, 1.0)],
            vec![
                MatlabMf::Bell(1.5, 2.0, -1.5),
                MatlabMf::Bell(1.0, 3.0, 1.5),
            ],
            vec![],
        ],
        rules: vec![
            (vec![Some(0), Some(0), None], vec![1.0, 2.0, 3.0, 0.1]),
            (vec![Some(0), Some(1), None], vec![-1.0, 0.5, 2.0, -0.2]),
            (vec![Some(1), Some(0), None], vec![0.3, -2.0, 1.0, 0.0]),
            (vec![Some(1), Some(1), None], vec![2.0, 1.0, 0.5, 0.4]),
        ],
    };
    compare(&m, &fis, &[(-2.4, 2.4), (-3.6, 3.6), (-1.0, 1.0)]);
}

/// A model of every shape with constant terms.
fn mixed() -> TsModel {
    let partitions = vec![
        Partition {
            shape: Shape::Gaussian,
            peaks: vec![-1.0, 0.5, 2.0],
            widths: vec![0.7, 0.9, 1.1],
            slopes: vec![],
        },
        Partition {
            shape: Shape::Bell,
            peaks: vec![-2.0, 2.0],
            widths: vec![1.5, 2.5],
            slopes: vec![2.0, 1.5],
        },
        Partition {
            shape: Shape::Trapezoid,
            peaks: vec![-1.0, 0.25, 1.5],
            widths: vec![0.0, 0.5, 0.0],
            slopes: vec![],
        },
        Partition {
            shape: Shape::Triangle,
            peaks: vec![-0.3, 0.1, 0.4, 0.9],
            widths: vec![],
            slopes: vec![],
        },
    ];
    let r = 3 * 2 * 3 * 4;
    let mut p = Points(3);
    let rules = (0..r)
        .map(|_| Consequent {
            a: (0..4).map(|_| p.next(-5.0, 5.0)).collect(),
            b: p.next(0.5, 3.0),
            c: p.next(-1.0, 1.0),
        })
        .collect();
    TsModel {
        name: "mixed".into(),
        n: 4,
        premises: vec![0, 1, 2, 3],
        partitions,
        rules,
    }
}

#[test]
fn exports_read_back_to_the_same_model() {
    let m = mixed();
    m.validate().unwrap();
    let mut w = Vec::new();
    let fis = TsModel::from_fis(&m.to_fis(), &mut w).unwrap();
    let fll = TsModel::from_fll(&m.to_fll(), &mut w).unwrap();
    assert!(w.is_empty(), "{w:?}");
    for back in [&fis, &fll] {
        assert_eq!(back.partitions, m.partitions);
        assert_eq!(back.rules, m.rules);
        assert_eq!(back.premises, m.premises);
    }
}

/// `text` with line `line` (1-based) replaced.
fn with_line(text: &str, line: usize, new: &str) -> String {
    let mut l: Vec<&str> = text.lines().collect();
    l[line - 1] = new;
    l.join("\n") + "\n"
}

#[test]
fn what_the_scheme_cannot_use_is_refused_naming_the_line() {
    let good = fixture("partition.fis");
    let line_of = |needle: &str| good.lines().position(|l| l.starts_with(needle)).unwrap() + 1;
    let cases: Vec<(String, usize, &str)> = vec![
        (with_line(&good, 3, "Type='mamdani'"), 3, "Mamdani"),
        (with_line(&good, 8, "AndMethod='min'"), 8, "'prod'"),
        (
            with_line(&good, line_of("2 1 0,"), "2 1 0, 1 (1) : 2"),
            line_of("2 1 0,"),
            "OR rule",
        ),
        (
            with_line(&good, line_of("2 1 0,"), "0 1 0, 1 (1) : 1"),
            line_of("2 1 0,"),
            "skips premise",
        ),
        (
            with_line(&good, line_of("2 1 0,"), "2 1 0, 1 (0.5) : 1"),
            line_of("2 1 0,"),
            "weight 0.5",
        ),
        (
            with_line(&good, line_of("MF1='r1'"), "MF1='r1':'constant',[3]"),
            line_of("MF1='r1'"),
            "must be 'linear'",
        ),
        (
            with_line(&good, line_of("MF2='r2'"), "MF2='r2':'linear',[1 NaN 2 3]"),
            line_of("MF2='r2'"),
            "not a finite number",
        ),
        (
            with_line(&good, line_of("MF3='Z'"), "MF3='Z':'sigmf',[2 0]"),
            line_of("MF3='Z'"),
            "'sigmf' is not supported",
        ),
        (
            with_line(&good, line_of("NumMFs=2"), "NumMFs=3"),
            line_of("NumMFs=2"),
            "has no MF3",
        ),
        (
            good.lines()
                .take(good.lines().count() - 2)
                .collect::<Vec<_>>()
                .join("\n"),
            line_of("NumRules"),
            "has 4 rules",
        ),
    ];
    for (text, line, words) in cases {
        let e = TsModel::from_fis(&text, &mut Vec::new()).unwrap_err();
        assert_eq!(e.line, line, "{words}: {e}");
        assert!(e.to_string().contains(words), "{words}: {e}");
    }
}

#[test]
fn broken_or_repeated_entries_are_refused_and_a_byte_order_mark_is_read() {
    let good = fixture("partition.fis");
    let line_of = |needle: &str| good.lines().position(|l| l.starts_with(needle)).unwrap() + 1;
    let range = line_of("Range=[-2 2]");
    let defuzz = line_of("DefuzzMethod");
    let fis_cases: Vec<(String, usize, String)> = vec![
        (
            with_line(&good, range, "Range=[a b]"),
            range,
            "Range: `a` is not a number".into(),
        ),
        (
            with_line(&good, range, "Range=[1]"),
            range,
            "expected two numbers [MIN MAX], got 1".into(),
        ),
        (
            with_line(&good, range, "Range=[3 -3]"),
            range,
            "the minimum must be below the maximum".into(),
        ),
        (
            with_line(&good, range, "Range=-2 2"),
            range,
            "expected [MIN MAX]".into(),
        ),
        // a second key or section was ignored (the first won) or taken
        (
            good.replace(
                "DefuzzMethod='wtaver'",
                "DefuzzMethod='wtaver'\nDefuzzMethod='wtsum'",
            ),
            defuzz + 1,
            format!("a second DefuzzMethod in [System] (the first is at line {defuzz})"),
        ),
        (
            good.replace("[Input3]", "[Input3]\nName='again'"),
            line_of("[Input3]") + 2,
            "a second Name in [Input3]".into(),
        ),
        (
            format!("{good}\n[Input3]\nName='u'\nNumMFs=0\n"),
            good.lines().count() + 2,
            format!(
                "a second [Input3] (the first is at line {})",
                line_of("[Input3]")
            ),
        ),
    ];
    for (text, line, words) in fis_cases {
        let e = TsModel::from_fis(&text, &mut Vec::new()).unwrap_err();
        assert_eq!(e.line, line, "{words}: {e}");
        assert!(e.to_string().contains(&words), "{words}: {e}");
    }
    let plain = TsModel::from_fis(&good, &mut Vec::new()).unwrap();
    let bom = TsModel::from_fis(&format!("\u{feff}{good}"), &mut Vec::new()).unwrap();
    assert_eq!(bom, plain);

    let fll = mixed().to_fll();
    let fll_line =
        |text: &str, needle: &str| text.lines().position(|l| l.contains(needle)).unwrap() + 1;
    let first_range = fll
        .lines()
        .find(|l| l.trim_start().starts_with("range:"))
        .unwrap()
        .to_string();
    let first_term = fll
        .lines()
        .find(|l| l.trim_start().starts_with("term:"))
        .unwrap()
        .to_string();
    let first_linear = fll
        .lines()
        .find(|l| l.contains(" Linear "))
        .unwrap()
        .to_string();
    let fll_cases: Vec<(String, &str, &str)> = vec![
        (
            fll.replacen(&first_range, "  range: NaN 1", 1),
            "range: NaN 1",
            "`NaN` is not a number (NaN)",
        ),
        (
            format!("{fll}Engine: another\n"),
            "Engine: another",
            "a second `Engine` here (the first is at line 2)",
        ),
        (
            format!("{fll}InputVariable: dzn\n"),
            "InputVariable: dzn",
            "a second variable `dzn`",
        ),
        (
            fll.replacen(
                &first_term,
                &format!("{first_term}\n{}", first_term.replace("term:", "term: ")),
                1,
            ),
            "term:  ",
            "has a second term",
        ),
        (
            fll.replacen(
                &first_linear,
                &format!(
                    "{first_linear}\n{}",
                    first_linear.replace("term:", "term: ")
                ),
                1,
            ),
            "term:  r1",
            "dzn has a second term `r1`",
        ),
        (
            fll.replace("activation: General", "activation: First"),
            "activation: First",
            "activation: First: the scheme uses every rule",
        ),
        (
            fll.replace("activation: General", "activation: Highest 2"),
            "activation: Highest",
            "Highest 2 leaves some out",
        ),
        (
            fll.replacen(
                "conjunction: AlgebraicProduct",
                "conjunction: AlgebraicProduct\n  conjunction: Minimum",
                1,
            ),
            "conjunction: Minimum",
            "a second `conjunction` here",
        ),
        (
            fll.replacen(
                "lock-range: false",
                "lock-range: false\n  lock-range: true",
                1,
            ),
            "lock-range: true",
            "a second `lock-range` here",
        ),
        (
            fll.replacen(&first_range, "  range: a b", 1),
            "range: a b",
            "`a` is not a number",
        ),
        (
            fll.replacen(&first_range, "  range: 3 -3", 1),
            "range: 3 -3",
            "the minimum is above the maximum",
        ),
        (
            fll.replacen(&first_range, "  range: 1", 1),
            "range: 1",
            "expected two numbers",
        ),
        (
            fll.replacen("lock-range: false", "lock-range: maybe", 1),
            "lock-range: maybe",
            "expected true or false",
        ),
    ];
    for (text, needle, words) in fll_cases {
        let e = TsModel::from_fll(&text, &mut Vec::new()).unwrap_err();
        assert_eq!(e.line, fll_line(&text, needle), "{words}: {e}");
        assert!(e.to_string().contains(words), "{words}: {e}");
    }
    // fuzzylite clips an input with lock-range: true to its range: read,
    // with a warning that the two agree inside the range only
    let mut w = Vec::new();
    let locked = TsModel::from_fll(
        &fll.replacen("lock-range: false", "lock-range: true", 1),
        &mut w,
    )
    .unwrap();
    assert_eq!(locked, mixed());
    assert!(
        w.len() == 1 && w[0].contains("lock-range: true: fuzzylite clips it"),
        "{w:?}"
    );
    for ok in ["activation: none", "activation: General"] {
        TsModel::from_fll(&fll.replace("activation: General", ok), &mut Vec::new()).unwrap();
    }
    let bom = TsModel::from_fll(&format!("\u{feff}{fll}"), &mut Vec::new()).unwrap();
    assert_eq!(bom, mixed());
}

#[test]
fn identification_recovers_a_known_model() {
    let truth = mixed();
    let mut p = Points(11);
    let mut data = Data::default();
    for _ in 0..4000 {
        let z: Vec<f64> = vec![
            p.next(-2.5, 3.5),
            p.next(-4.0, 4.0),
            p.next(-2.0, 2.5),
            p.next(-0.6, 1.2),
        ];
        let u = p.next(-2.0, 2.0);
        data.y.push(truth.predict(&z, u).unwrap());
        data.z.push(z);
        data.u.push(u);
    }
    let fit = identify(&truth, &data, Method::Global, true).unwrap();
    for (got, want) in fit.model.rules.iter().zip(&truth.rules) {
        for (g, w) in got
            .a
            .iter()
            .chain([&got.b, &got.c])
            .zip(want.a.iter().chain([&want.b, &want.c]))
        {
            assert!((g - w).abs() <= 1e-9 * w.abs().max(1.0), "{g} vs {w}");
        }
    }
    assert!(fit.rms < 1e-10, "{}", fit.rms);
    assert!(fit.condition.is_finite());
    // the same consequent in every rule: the local fit finds it too
    let same = TsModel {
        rules: vec![truth.rules[0].clone(); truth.rules.len()],
        ..truth.clone()
    };
    let y: Vec<f64> = data
        .z
        .iter()
        .zip(&data.u)
        .map(|(z, u)| same.predict(z, *u).unwrap())
        .collect();
    let local = identify(&same, &Data { y, ..data.clone() }, Method::Local, true).unwrap();
    for r in &local.model.rules {
        for (g, w) in r.a.iter().zip(&truth.rules[0].a) {
            assert!((g - w).abs() <= 1e-9 * w.abs().max(1.0), "{g} vs {w}");
        }
    }
    // a rule without data is refused, by name
    let mut narrow = data.clone();
    narrow
        .z
        .iter_mut()
        .for_each(|z| z[0] = z[0].clamp(-0.2, 0.2));
    let gauss_far = TsModel {
        partitions: vec![Partition {
            shape: Shape::Triangle,
            peaks: vec![-1.0, 0.0, 1.0, 5.0],
            widths: vec![],
            slopes: vec![],
        }],
        premises: vec![0],
        rules: vec![truth.rules[0].clone(); 4],
        ..truth.clone()
    };
    let e = identify(&gauss_far, &narrow, Method::Global, false).unwrap_err();
    assert!(e.contains("rule 4"), "{e}");
}

#[test]
fn fuzzy_from_refuses_a_file_that_differs_from_tsfuzzys_model() {
    // partition.fis's rate sets stop at +-5: `model import` warns, `from`
    // cannot, so it refuses and says where to look
    let dir = std::env::temp_dir().join(format!("tsfuzzy-from-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("p.fis"), fixture("partition.fis")).unwrap();
    let duffing = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/duffing.toml"
    ))
    .unwrap();
    let start = duffing.find("[fuzzy]").unwrap();
    let end = duffing.find("[controller]").unwrap();
    let text = format!(
        "{}[fuzzy]\nfrom = \"p.fis\"\n{}",
        &duffing[..start],
        &duffing[end..]
    )
    .replace("a_hat0 = \"linearized\"\n", "")
    .replace("b_hat0 = \"linearized\"\n", "");
    std::fs::write(dir.join("s.toml"), text).unwrap();
    let e = tsfuzzy::Scenario::from_path(&dir.join("s.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("fuzzy.from") && e.contains("line 26") && e.contains("model import"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
