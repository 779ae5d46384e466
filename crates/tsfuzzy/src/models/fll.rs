//! fuzzylite's FLL (the text format of `FllExporter` and `FllImporter`)
//! for Takagi-Sugeno engines, in the convention of [`crate::models`]:
//! input variables `z1..zn` then `u` (each with `lock-range: false`, so
//! that values beyond the range are not clipped), one output `dzn` with a
//! `Linear` term per rule (fuzzylite's order: one coefficient per input,
//! the constant last), `WeightedAverage` defuzzification, and a rule
//! block with `AlgebraicProduct` conjunction.
//!
//! Terms in fuzzylite's parameter orders: `Ramp start end` for a
//! partition's shoulders (decreasing when `start > end`), `Triangle a b
//! c`, `Trapezoid a b c d`, `Gaussian mean sd`, `Bell center width
//! slope`.

use super::partition::{from_mfs, to_mfs, Mf};
use super::{at, identifier, Consequent, ModelError, TsModel};
use std::fmt::Write as _;

fn nums(v: &[f64]) -> String {
    super::numbers(v, "inf")
}

fn term_text(m: &Mf) -> String {
    match *m {
        Mf::LeftShoulder { top_end, foot } => format!("Ramp {}", nums(&[foot, top_end])),
        Mf::RightShoulder { foot, top_start } => format!("Ramp {}", nums(&[foot, top_start])),
        Mf::Triangle { a, b, c } => format!("Triangle {}", nums(&[a, b, c])),
        Mf::Trapezoid { a, b, c, d } => format!("Trapezoid {}", nums(&[a, b, c, d])),
        Mf::Gaussian { sigma, c } => format!("Gaussian {}", nums(&[c, sigma])),
        Mf::Bell { a, b, c } => format!("Bell {}", nums(&[c, a, b])),
    }
}

/// The first line of every FLL that `tsfuzzy model export` writes (FLL
/// comments start with `#`).
pub const EXPORT_COMMENT: &str = "# Written by `tsfuzzy model export`";

impl TsModel {
    /// The model as an FLL engine.
    pub fn to_fll(&self) -> String {
        let n = self.n;
        let mut s = String::new();
        let _ = writeln!(s, "{EXPORT_COMMENT}: a T-S model, inputs z1..zn then u");
        let _ = writeln!(s, "Engine: {}", identifier(&self.name));
        let _ = writeln!(
            s,
            "  description: T-S model of z{n}' over z1..z{n} and u (tsfuzzy)"
        );
        for j in 0..=n {
            let part = self
                .premises
                .iter()
                .position(|p| *p == j)
                .map(|k| &self.partitions[k]);
            let name = if j == n {
                "u".to_string()
            } else {
                format!("z{}", j + 1)
            };
            let range = super::fis::range_of(part);
            let _ = writeln!(s, "InputVariable: {name}");
            let _ = writeln!(s, "  enabled: true");
            let _ = writeln!(s, "  range: {}", nums(&range));
            let _ = writeln!(s, "  lock-range: false");
            if let Some(p) = part {
                let mfs = to_mfs(p);
                for (k, m) in mfs.iter().enumerate() {
                    let _ = writeln!(
                        s,
                        "  term: {} {}",
                        TsModel::set_name(mfs.len(), k),
                        term_text(m)
                    );
                }
            }
        }
        let _ = writeln!(s, "OutputVariable: dzn");
        let _ = writeln!(s, "  enabled: true");
        let _ = writeln!(s, "  range: -1.0 1.0");
        let _ = writeln!(s, "  lock-range: false");
        let _ = writeln!(s, "  aggregation: none");
        let _ = writeln!(s, "  defuzzifier: WeightedAverage TakagiSugeno");
        let _ = writeln!(s, "  default: nan");
        let _ = writeln!(s, "  lock-previous: false");
        for (i, r) in self.rules.iter().enumerate() {
            let mut coef = r.a.clone();
            coef.push(r.b);
            coef.push(r.c);
            let _ = writeln!(s, "  term: r{} Linear {}", i + 1, nums(&coef));
        }
        let _ = writeln!(s, "RuleBlock: rules");
        let _ = writeln!(s, "  enabled: true");
        let _ = writeln!(s, "  conjunction: AlgebraicProduct");
        let _ = writeln!(s, "  disjunction: none");
        let _ = writeln!(s, "  implication: none");
        let _ = writeln!(s, "  activation: General");
        for i in 0..self.rules.len() {
            let sets = self.sets_of(i);
            let ante: Vec<String> = self
                .premises
                .iter()
                .zip(&sets)
                .zip(&self.partitions)
                .map(|((p, k), part)| {
                    format!("z{} is {}", p + 1, TsModel::set_name(part.peaks.len(), *k))
                })
                .collect();
            let _ = writeln!(
                s,
                "  rule: if {} then dzn is r{}",
                ante.join(" and "),
                i + 1
            );
        }
        s
    }

    /// Reads an FLL engine's text; `warnings` as for [`TsModel::from_fis`].
    pub fn from_fll(text: &str, warnings: &mut Vec<String>) -> Result<TsModel, ModelError> {
        let mut inputs: Vec<Var> = Vec::new();
        let mut outputs: Vec<Var> = Vec::new();
        let mut blocks: Vec<Block> = Vec::new();
        let mut engine = String::new();
        let mut engine_line: Option<usize> = None;
        #[derive(PartialEq)]
        enum In {
            None,
            Input,
            Output,
            Block,
        }
        let mut cur = In::None;
        // the keys of the current engine, variable or rule block, each once
        // (`term` and `rule` repeat): a second `conjunction` or
        // `lock-range` would otherwise be taken or ignored without a word
        let mut seen: Vec<(String, usize)> = Vec::new();
        // a byte-order mark (Windows editors) is not part of the text
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        for (i, raw) in text.lines().enumerate() {
            let line = i + 1;
            let l = raw.trim();
            if l.is_empty() || l.starts_with('#') {
                continue;
            }
            let (key, value) = l
                .split_once(':')
                .map(|(k, v)| (k.trim(), v.trim()))
                .ok_or_else(|| at(line, format!("expected `key: value`, got `{l}`")))?;
            if matches!(
                key,
                "Engine" | "InputVariable" | "OutputVariable" | "RuleBlock"
            ) {
                seen.clear();
            } else if !matches!(key, "term" | "rule") {
                if let Some((_, first)) = seen.iter().find(|(k, _)| k == key) {
                    return Err(at(
                        line,
                        format!("a second `{key}` here (the first is at line {first}): each key is given once"),
                    ));
                }
                seen.push((key.to_string(), line));
            }
            match key {
                "Engine" => {
                    if let Some(first) = engine_line {
                        return Err(at(
                            line,
                            format!("a second `Engine` here (the first is at line {first}): a file holds one engine"),
                        ));
                    }
                    engine_line = Some(line);
                    engine = value.to_string();
                    cur = In::None;
                }
                "InputVariable" | "OutputVariable" => {
                    // rules name variables: two of one name would leave
                    // the second's terms unreachable
                    if let Some(v) = inputs.iter().chain(&outputs).find(|v| v.name == value) {
                        return Err(at(
                            line,
                            format!("a second variable `{value}` (the first is at line {}): each variable has its own name", v.line),
                        ));
                    }
                    if key == "InputVariable" {
                        inputs.push(Var::new(value, line));
                        cur = In::Input;
                    } else {
                        outputs.push(Var::new(value, line));
                        cur = In::Output;
                    }
                }
                "RuleBlock" => {
                    blocks.push(Block {
                        line,
                        conjunction: None,
                        rules: Vec::new(),
                    });
                    cur = In::Block;
                }
                "enabled" => {
                    if value != "true" {
                        return Err(at(line, "a disabled variable or rule block cannot be used"));
                    }
                }
                "range" => {
                    let nums: Vec<f64> = value
                        .split_whitespace()
                        .map(|x| parse_num(line, x))
                        .collect::<Result<_, _>>()?;
                    match nums.as_slice() {
                        [lo, hi] if lo <= hi => {}
                        [lo, hi] => {
                            return Err(at(
                                line,
                                format!("range: {lo} {hi}: the minimum is above the maximum"),
                            ))
                        }
                        _ => {
                            return Err(at(
                                line,
                                format!(
                                    "range: expected two numbers (minimum maximum), got `{value}`"
                                ),
                            ))
                        }
                    }
                }
                "lock-range" => match (value, &cur) {
                    ("false", _) => {}
                    ("true", In::Input | In::Output) => {
                        let (kind, name) = match cur {
                            In::Input => ("input", inputs.last().map(|v| v.name.clone())),
                            _ => ("output", outputs.last().map(|v| v.name.clone())),
                        };
                        warnings.push(format!(
                            "line {line}: {kind} {} has lock-range: true: fuzzylite clips it to its range, tsfuzzy does not, so the two agree only inside the range",
                            name.unwrap_or_default()
                        ));
                    }
                    ("true", _) => {}
                    (v, _) => {
                        return Err(at(
                            line,
                            format!("lock-range: expected true or false, got `{v}`"),
                        ))
                    }
                },
                "activation" => {
                    // fuzzylite activates every rule with General, and with
                    // none (it falls back to General); First, Highest N and
                    // the others drop rules, which the scheme never does
                    if !matches!(value, "General" | "none" | "") {
                        return Err(at(
                            line,
                            format!("activation: {value}: the scheme uses every rule (General); {value} leaves some out"),
                        ));
                    }
                }
                "description" | "lock-previous" | "default" | "aggregation" | "disjunction"
                | "implication" => {}
                "term" => {
                    let v = match cur {
                        In::Input => inputs.last_mut(),
                        In::Output => outputs.last_mut(),
                        _ => None,
                    }
                    .ok_or_else(|| at(line, "a term outside a variable"))?;
                    v.terms.push((line, value.to_string()));
                }
                "defuzzifier" => {
                    let v = outputs
                        .last_mut()
                        .filter(|_| cur == In::Output)
                        .ok_or_else(|| at(line, "a defuzzifier outside an output variable"))?;
                    v.defuzzifier = Some((line, value.to_string()));
                }
                "conjunction" => {
                    if let Some(b) = blocks.last_mut().filter(|_| cur == In::Block) {
                        b.conjunction = Some((line, value.to_string()));
                    }
                }
                "rule" => {
                    let b = blocks
                        .last_mut()
                        .filter(|_| cur == In::Block)
                        .ok_or_else(|| at(line, "a rule outside a rule block"))?;
                    b.rules.push((line, value.to_string()));
                }
                other => return Err(at(line, format!("unknown key `{other}`"))),
            }
        }
        if inputs.len() < 2 {
            return Err(at(
                0,
                "the inputs are z1..zn and u last, so at least two input variables",
            ));
        }
        let [out] = outputs.as_slice() else {
            return Err(at(
                0,
                format!(
                    "{} output variables: the model has one, z_n'",
                    outputs.len()
                ),
            ));
        };
        let [block] = blocks.as_slice() else {
            return Err(at(
                0,
                format!("{} rule blocks: the model has one", blocks.len()),
            ));
        };
        match &block.conjunction {
            Some((_, c)) if c == "AlgebraicProduct" => {}
            Some((l, c)) => {
                return Err(at(
                    *l,
                    format!("conjunction: {c}: the scheme's rule weights are products; use AlgebraicProduct"),
                ))
            }
            None => return Err(at(block.line, "the rule block has no conjunction (AlgebraicProduct)")),
        }
        match &out.defuzzifier {
            Some((_, d)) if d.starts_with("WeightedAverage") => {}
            Some((l, d)) => {
                return Err(at(
                    *l,
                    format!("defuzzifier: {d}: a Takagi-Sugeno engine uses WeightedAverage (a Mamdani one cannot be imported)"),
                ))
            }
            None => return Err(at(out.line, "the output has no defuzzifier (WeightedAverage)")),
        }
        let n_in = inputs.len();
        let n = n_in - 1;
        let mut premises = Vec::new();
        let mut partitions = Vec::new();
        let mut set_names: Vec<Option<Vec<(String, usize)>>> = Vec::new();
        for (j, v) in inputs.iter().enumerate() {
            if v.terms.is_empty() {
                set_names.push(None);
                continue;
            }
            if j == n {
                return Err(at(
                    v.line,
                    format!(
                        "the last input ({}) is the plant input u; it cannot have terms",
                        v.name
                    ),
                ));
            }
            let mut mfs = Vec::new();
            let mut names = Vec::new();
            for (line, t) in &v.terms {
                let (name, m) = parse_term(*line, t)?;
                if names.contains(&name) {
                    return Err(at(
                        *line,
                        format!("{} has a second term `{name}`: rules name terms, so each has its own name", v.name),
                    ));
                }
                names.push(name);
                mfs.push((*line, m));
            }
            let label = format!("input {} ({})", j + 1, v.name);
            let (part, position) = from_mfs(&label, &mfs, warnings)?;
            premises.push(j);
            partitions.push(part);
            set_names.push(Some(names.into_iter().zip(position).collect()));
        }
        let mut consequents = Vec::new();
        for (line, t) in &out.terms {
            let mut it = t.split_whitespace();
            let name = it.next().unwrap_or_default().to_string();
            let ty = it.next().unwrap_or_default();
            if ty != "Linear" {
                return Err(at(
                    *line,
                    format!("output term `{name}` is {ty}: the model's consequents must be Linear"),
                ));
            }
            let coef: Vec<f64> = it.map(|x| parse_num(*line, x)).collect::<Result<_, _>>()?;
            // fuzzylite: one coefficient per input, the constant optional
            let (a, b, c) = match coef.len() {
                k if k == n_in + 1 => (coef[..n].to_vec(), coef[n], coef[n + 1]),
                k if k == n_in => (coef[..n].to_vec(), coef[n], 0.0),
                k => {
                    return Err(at(
                        *line,
                        format!(
                        "a Linear term needs {n_in} coefficients and a constant, got {k} numbers"
                    ),
                    ))
                }
            };
            if a.iter().chain([&b, &c]).any(|x| !x.is_finite()) {
                return Err(at(*line, "a coefficient is not a finite number"));
            }
            if consequents.iter().any(|(n, _)| *n == name) {
                return Err(at(
                    *line,
                    format!(
                        "{} has a second term `{name}`: rules name terms, so each has its own name",
                        out.name
                    ),
                ));
            }
            consequents.push((name, Consequent { a, b, c }));
        }
        let mut model = TsModel {
            name: engine,
            n,
            premises,
            partitions,
            rules: Vec::new(),
        };
        let r = model.rule_count();
        let mut slots: Vec<Option<Consequent>> = vec![None; r];
        for (line, rule) in &block.rules {
            let (ante, out_term) = parse_rule(*line, rule, &inputs, &out.name)?;
            let mut sets = vec![usize::MAX; model.premises.len()];
            for (var, term) in ante {
                let Some(Some(names)) = set_names.get(var) else {
                    return Err(at(*line, format!("{} has no terms", inputs[var].name)));
                };
                let Some((_, pos)) = names.iter().find(|(n, _)| *n == term) else {
                    return Err(at(
                        *line,
                        format!("{} has no term `{term}`", inputs[var].name),
                    ));
                };
                let k = model.premises.iter().position(|p| *p == var).unwrap_or(0);
                if sets[k] != usize::MAX {
                    return Err(at(
                        *line,
                        format!("{} appears twice in the rule", inputs[var].name),
                    ));
                }
                sets[k] = *pos;
            }
            if let Some(k) = sets.iter().position(|s| *s == usize::MAX) {
                return Err(at(
                    *line,
                    format!(
                        "the rule skips premise {}: every rule must name one term of every premise",
                        inputs[model.premises[k]].name
                    ),
                ));
            }
            let (_, cons) = consequents
                .iter()
                .find(|(n, _)| *n == out_term)
                .ok_or_else(|| at(*line, format!("{} has no term `{out_term}`", out.name)))?;
            let i = model.rule_of(&sets);
            if slots[i].is_some() {
                return Err(at(*line, "this combination of terms has a rule already"));
            }
            slots[i] = Some(cons.clone());
        }
        if let Some(i) = slots.iter().position(Option::is_none) {
            return Err(at(
                block.line,
                format!(
                    "{} rules for {r} combinations of the premises' terms: rule {} (and maybe others) is missing",
                    block.rules.len(),
                    i + 1
                ),
            ));
        }
        model.rules = slots.into_iter().map(Option::unwrap_or_default).collect();
        model.validate()?;
        Ok(model)
    }
}

struct Var {
    name: String,
    line: usize,
    terms: Vec<(usize, String)>,
    defuzzifier: Option<(usize, String)>,
}

impl Var {
    fn new(name: &str, line: usize) -> Var {
        Var {
            name: name.to_string(),
            line,
            terms: Vec::new(),
            defuzzifier: None,
        }
    }
}

struct Block {
    line: usize,
    conjunction: Option<(usize, String)>,
    rules: Vec<(usize, String)>,
}

fn parse_num(line: usize, t: &str) -> Result<f64, ModelError> {
    match t {
        "inf" | "+inf" => Ok(f64::INFINITY),
        "-inf" => Ok(f64::NEG_INFINITY),
        t => match t.parse::<f64>() {
            // `nan`, `NaN`, `-nan`: Rust reads them all
            Ok(x) if x.is_nan() => Err(at(line, format!("`{t}` is not a number (NaN)"))),
            Ok(x) => Ok(x),
            Err(_) => Err(at(line, format!("`{t}` is not a number"))),
        },
    }
}

fn parse_term(line: usize, t: &str) -> Result<(String, Mf), ModelError> {
    let mut it = t.split_whitespace();
    let name = it.next().unwrap_or_default().to_string();
    let ty = it.next().unwrap_or_default().to_string();
    let p: Vec<f64> = it.map(|x| parse_num(line, x)).collect::<Result<_, _>>()?;
    let need = |k: usize| -> Result<(), ModelError> {
        if p.len() == k {
            Ok(())
        } else {
            Err(at(
                line,
                format!("{ty} needs {k} parameters, got {}", p.len()),
            ))
        }
    };
    let m = match ty.as_str() {
        "Ramp" => {
            need(2)?;
            if p[0] > p[1] {
                Mf::LeftShoulder {
                    top_end: p[1],
                    foot: p[0],
                }
            } else if p[0] < p[1] {
                Mf::RightShoulder {
                    foot: p[0],
                    top_start: p[1],
                }
            } else {
                return Err(at(line, "a Ramp needs start != end"));
            }
        }
        "Triangle" => {
            need(3)?;
            Mf::Triangle {
                a: p[0],
                b: p[1],
                c: p[2],
            }
        }
        "Trapezoid" => {
            need(4)?;
            Mf::trapezoid(p[0], p[1], p[2], p[3])
        }
        "Gaussian" => {
            need(2)?;
            Mf::Gaussian { sigma: p[1], c: p[0] }
        }
        "Bell" => {
            need(3)?;
            Mf::Bell {
                a: p[1],
                b: p[2],
                c: p[0],
            }
        }
        other => {
            return Err(at(
                line,
                format!("term type {other} is not supported (Ramp, Triangle, Trapezoid, Gaussian, Bell are)"),
            ))
        }
    };
    Ok((name, m))
}

/// `if A is X and B is Y then OUT is T [with W]` as the (input index,
/// term) pairs and the output term.
fn parse_rule(
    line: usize,
    rule: &str,
    inputs: &[Var],
    output: &str,
) -> Result<(Vec<(usize, String)>, String), ModelError> {
    let bad = |m: String| at(line, m);
    let body = rule
        .strip_prefix("if ")
        .ok_or_else(|| bad(format!("a rule starts with `if`, got `{rule}`")))?;
    let (ante, cons) = body
        .split_once(" then ")
        .ok_or_else(|| bad("a rule needs `then`".into()))?;
    let (cons, weight) = match cons.split_once(" with ") {
        Some((c, w)) => (c, Some(w.trim())),
        None => (cons, None),
    };
    if let Some(w) = weight {
        if w.parse::<f64>().ok() != Some(1.0) {
            return Err(bad(format!(
                "rule weight {w}: the scheme's rules all have weight 1"
            )));
        }
    }
    let words: Vec<&str> = ante.split_whitespace().collect();
    if words.contains(&"or") {
        return Err(bad(
            "an `or` rule is not a T-S rule of the scheme; use `and`".into(),
        ));
    }
    let mut pairs = Vec::new();
    for clause in ante.split(" and ") {
        let w: Vec<&str> = clause.split_whitespace().collect();
        match w.as_slice() {
            [var, "is", term] => {
                let j = inputs
                    .iter()
                    .position(|v| v.name == *var)
                    .ok_or_else(|| bad(format!("no input variable `{var}`")))?;
                pairs.push((j, (*term).to_string()));
            }
            _ => {
                return Err(bad(format!(
                    "`{}`: only `VARIABLE is TERM` (no hedges such as `not` or `very`) can be used",
                    clause.trim()
                )))
            }
        }
    }
    let w: Vec<&str> = cons.split_whitespace().collect();
    match w.as_slice() {
        [var, "is", term] if *var == output => Ok((pairs, (*term).to_string())),
        _ => Err(bad(format!("the consequent must be `{output} is TERM`"))),
    }
}
