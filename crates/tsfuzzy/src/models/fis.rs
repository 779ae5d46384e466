//! MATLAB Fuzzy Logic Toolbox `.fis` files (the text format of `writeFIS`
//! and `readfis`) for Sugeno systems, in the convention of
//! [`crate::models`]: `Type='sugeno'`, `AndMethod='prod'`,
//! `DefuzzMethod='wtaver'`, inputs `z1..zn` then `u`, one output with a
//! `linear` function per rule, `[a_i1 .. a_in b_i c_i]` (MATLAB's order:
//! the coefficients in input order, the constant last).
//!
//! Membership functions in MATLAB's parameter orders: `trimf [a b c]`,
//! `trapmf [a b c d]` (a partition's end sets are written as shoulders,
//! `trapmf [-Inf -Inf c d]` and `trapmf [a b Inf Inf]`; `linzmf [a b]` and
//! `linsmf [a b]` are read as the same), `gaussmf [sigma c]`, `gbellmf [a
//! b c]`.

use super::partition::{from_mfs, to_mfs, Mf};
use super::{at, identifier, Consequent, ModelError, TsModel};
use std::fmt::Write as _;

fn nums(v: &[f64]) -> String {
    super::numbers(v, "Inf")
}

fn mf_text(m: &Mf) -> String {
    match *m {
        Mf::LeftShoulder { top_end, foot } => format!(
            "'trapmf',[{}]",
            nums(&[f64::NEG_INFINITY, f64::NEG_INFINITY, top_end, foot])
        ),
        Mf::RightShoulder { foot, top_start } => format!(
            "'trapmf',[{}]",
            nums(&[foot, top_start, f64::INFINITY, f64::INFINITY])
        ),
        Mf::Triangle { a, b, c } => format!("'trimf',[{}]", nums(&[a, b, c])),
        Mf::Trapezoid { a, b, c, d } => format!("'trapmf',[{}]", nums(&[a, b, c, d])),
        Mf::Gaussian { sigma, c } => format!("'gaussmf',[{}]", nums(&[sigma, c])),
        Mf::Bell { a, b, c } => format!("'gbellmf',[{}]", nums(&[a, b, c])),
    }
}

/// The range written for a premise: its outer centres (widened by three
/// widths for Gaussians and bells), or `[-1 1]` for inputs without sets.
pub(crate) fn range_of(p: Option<&super::Partition>) -> [f64; 2] {
    use tsfuzzy_core::membership::Shape;
    match p {
        None => [-1.0, 1.0],
        Some(p) => {
            let (first, last) = (p.peaks[0], p.peaks[p.peaks.len() - 1]);
            match p.shape {
                Shape::Gaussian | Shape::Bell => [
                    first - 3.0 * p.widths[0],
                    last + 3.0 * p.widths[p.widths.len() - 1],
                ],
                _ => [first, last],
            }
        }
    }
}

impl TsModel {
    /// The model as a `.fis` file.
    pub fn to_fis(&self) -> String {
        let n = self.n;
        let mut s = String::new();
        let r = self.rules.len();
        let _ = writeln!(s, "[System]");
        let _ = writeln!(s, "Name='{}'", identifier(&self.name));
        let _ = writeln!(s, "Type='sugeno'");
        let _ = writeln!(s, "Version=2.0");
        let _ = writeln!(s, "NumInputs={}", n + 1);
        let _ = writeln!(s, "NumOutputs=1");
        let _ = writeln!(s, "NumRules={r}");
        let _ = writeln!(s, "AndMethod='prod'");
        let _ = writeln!(s, "OrMethod='probor'");
        let _ = writeln!(s, "ImpMethod='prod'");
        let _ = writeln!(s, "AggMethod='sum'");
        let _ = writeln!(s, "DefuzzMethod='wtaver'");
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
            let range = range_of(part);
            let _ = writeln!(s, "\n[Input{}]", j + 1);
            let _ = writeln!(s, "Name='{name}'");
            let _ = writeln!(s, "Range=[{}]", nums(&range));
            match part {
                None => {
                    let _ = writeln!(s, "NumMFs=0");
                }
                Some(p) => {
                    let mfs = to_mfs(p);
                    let _ = writeln!(s, "NumMFs={}", mfs.len());
                    for (k, m) in mfs.iter().enumerate() {
                        let _ = writeln!(
                            s,
                            "MF{}='{}':{}",
                            k + 1,
                            TsModel::set_name(mfs.len(), k),
                            mf_text(m)
                        );
                    }
                }
            }
        }
        let _ = writeln!(s, "\n[Output1]");
        let _ = writeln!(s, "Name='dzn'");
        let _ = writeln!(s, "Range=[-1 1]");
        let _ = writeln!(s, "NumMFs={r}");
        for (i, rule) in self.rules.iter().enumerate() {
            let mut coef = rule.a.clone();
            coef.push(rule.b);
            coef.push(rule.c);
            let _ = writeln!(s, "MF{}='r{}':'linear',[{}]", i + 1, i + 1, nums(&coef));
        }
        let _ = writeln!(s, "\n[Rules]");
        for i in 0..r {
            let sets = self.sets_of(i);
            let ante: Vec<String> = (0..=n)
                .map(|j| match self.premises.iter().position(|p| *p == j) {
                    Some(k) => (sets[k] + 1).to_string(),
                    None => "0".to_string(),
                })
                .collect();
            let _ = writeln!(s, "{}, {} (1) : 1", ante.join(" "), i + 1);
        }
        s
    }

    /// Reads a `.fis` file's text; `warnings` gets what is read but differs
    /// from tsfuzzy's model somewhere (an end set that does not saturate).
    pub fn from_fis(text: &str, warnings: &mut Vec<String>) -> Result<TsModel, ModelError> {
        let sections = sections(text)?;
        let system = sections
            .iter()
            .find(|s| s.name == "System")
            .ok_or_else(|| at(0, "no [System] section (is this a .fis file?)"))?;
        let get = |s: &Section, key: &str| -> Result<(usize, String), ModelError> {
            s.keys
                .iter()
                .find(|(k, _, _)| k == key)
                .map(|(_, v, l)| (*l, v.clone()))
                .ok_or_else(|| at(s.line, format!("[{}] has no {key}", s.name)))
        };
        let quoted = |v: &str| v.trim().trim_matches('\'').to_string();
        let count = |s: &Section, key: &str| -> Result<(usize, usize), ModelError> {
            let (l, v) = get(s, key)?;
            v.trim().parse().map(|n| (l, n)).map_err(|_| {
                at(
                    l,
                    format!("{key} must be a whole number, got `{}`", v.trim()),
                )
            })
        };
        let (l, ty) = get(system, "Type")?;
        if quoted(&ty).to_lowercase() != "sugeno" {
            return Err(at(
                l,
                format!(
                    "Type='{}': only Sugeno (Takagi-Sugeno) systems can be imported; a Mamdani system has no linear consequents",
                    quoted(&ty)
                ),
            ));
        }
        if let Ok((l, and)) = get(system, "AndMethod") {
            if quoted(&and) != "prod" {
                return Err(at(
                    l,
                    format!(
                        "AndMethod='{}': the scheme's rule weights are products of the grades; use 'prod'",
                        quoted(&and)
                    ),
                ));
            }
        }
        if let Ok((l, d)) = get(system, "DefuzzMethod") {
            if quoted(&d) != "wtaver" {
                return Err(at(
                    l,
                    format!(
                        "DefuzzMethod='{}': the scheme normalizes the rule weights; use 'wtaver'",
                        quoted(&d)
                    ),
                ));
            }
        }
        let (l_in, n_in) = count(system, "NumInputs")?;
        let (l_out, n_out) = count(system, "NumOutputs")?;
        let (l_rules, n_rules) = count(system, "NumRules")?;
        if n_in < 2 {
            return Err(at(
                l_in,
                "NumInputs: the inputs are z1..zn and u last, so at least 2",
            ));
        }
        if n_out != 1 {
            return Err(at(
                l_out,
                format!("NumOutputs={n_out}: the model has one output, z_n'"),
            ));
        }
        let n = n_in - 1;
        let mut premises = Vec::new();
        let mut partitions = Vec::new();
        // per input: the map from the file's MF index (1-based) to the set
        let mut set_maps: Vec<Option<Vec<usize>>> = Vec::new();
        for j in 1..=n_in {
            let sec = sections
                .iter()
                .find(|s| s.name == format!("Input{j}"))
                .ok_or_else(|| {
                    at(
                        l_in,
                        format!("NumInputs={n_in} but there is no [Input{j}] section"),
                    )
                })?;
            let (l_mfs, k) = count(sec, "NumMFs")?;
            let name = get(sec, "Name")
                .map(|(_, v)| quoted(&v))
                .unwrap_or_default();
            let mut mfs = Vec::new();
            for m in 1..=k {
                let (line, v) = get(sec, &format!("MF{m}"))
                    .map_err(|_| at(l_mfs, format!("NumMFs={k} but [Input{j}] has no MF{m}")))?;
                mfs.push((line, parse_mf(line, &v)?));
            }
            if let Some((line, _, _)) = sec
                .keys
                .iter()
                .find(|(key, _, _)| mf_index(key).is_some_and(|m| m > k))
                .map(|(key, v, l)| (*l, key, v))
            {
                return Err(at(line, format!("more MFs than NumMFs={k}")));
            }
            if k == 0 {
                set_maps.push(None);
                continue;
            }
            if j == n_in {
                return Err(at(
                    l_mfs,
                    format!("the last input ({name}) is the plant input u; it cannot have membership functions"),
                ));
            }
            let label = format!("input {j} ({name})");
            let (part, position) = from_mfs(&label, &mfs, warnings)?;
            premises.push(j - 1);
            partitions.push(part);
            set_maps.push(Some(position));
        }
        let out = sections
            .iter()
            .find(|s| s.name == "Output1")
            .ok_or_else(|| at(l_out, "there is no [Output1] section"))?;
        let (l_omfs, k_out) = count(out, "NumMFs")?;
        let mut outputs = Vec::new();
        for m in 1..=k_out {
            let (line, v) = get(out, &format!("MF{m}"))
                .map_err(|_| at(l_omfs, format!("NumMFs={k_out} but [Output1] has no MF{m}")))?;
            let (ty, params) = split_mf(line, &v)?;
            if ty != "linear" {
                return Err(at(
                    line,
                    format!("the output's functions must be 'linear' (a_i . z + b_i u + c_i), got '{ty}'"),
                ));
            }
            if params.len() != n_in + 1 {
                return Err(at(
                    line,
                    format!(
                        "a linear function needs {} numbers (one per input, then the constant), got {}",
                        n_in + 1,
                        params.len()
                    ),
                ));
            }
            if params.iter().any(|x| !x.is_finite()) {
                return Err(at(line, "a coefficient is not a finite number"));
            }
            outputs.push(Consequent {
                a: params[..n].to_vec(),
                b: params[n],
                c: params[n + 1],
            });
        }
        let mut model = TsModel {
            name: get(system, "Name")
                .map(|(_, v)| quoted(&v))
                .unwrap_or_default(),
            n,
            premises,
            partitions,
            rules: Vec::new(),
        };
        let rules_sec = sections
            .iter()
            .find(|s| s.name == "Rules")
            .ok_or_else(|| at(l_rules, "there is no [Rules] section"))?;
        if rules_sec.lines.len() != n_rules {
            return Err(at(
                l_rules,
                format!(
                    "NumRules={n_rules} but [Rules] (line {}) has {} rules",
                    rules_sec.line,
                    rules_sec.lines.len()
                ),
            ));
        }
        let r = model.rule_count();
        if n_rules != r {
            return Err(at(
                l_rules,
                format!("NumRules={n_rules}: the premises' sets make {r} combinations, and the scheme needs each exactly once"),
            ));
        }
        let mut slots: Vec<Option<Consequent>> = vec![None; r];
        for (line, text) in &rules_sec.lines {
            let (ante, out_idx) = parse_rule(*line, text, n_in)?;
            let mut sets = Vec::new();
            for (j, &a) in ante.iter().enumerate() {
                match (&set_maps[j], a) {
                    (None, 0) => {}
                    (None, _) => {
                        return Err(at(
                            *line,
                            format!("input {} has no membership functions, but the rule uses set {a}", j + 1),
                        ))
                    }
                    (Some(_), 0) => {
                        return Err(at(
                            *line,
                            format!("the rule skips premise input {} (0): every rule must name one set of every premise", j + 1),
                        ))
                    }
                    (Some(_), a) if a < 0 => {
                        return Err(at(*line, "a negated premise (NOT) cannot be used".to_string()))
                    }
                    (Some(map), a) => {
                        let a = a as usize;
                        let pos = map.get(a - 1).ok_or_else(|| {
                            at(*line, format!("input {} has no set {a}", j + 1))
                        })?;
                        sets.push(*pos);
                    }
                }
            }
            let i = model.rule_of(&sets);
            let cons = outputs
                .get(out_idx.wrapping_sub(1))
                .ok_or_else(|| at(*line, format!("the output has no function {out_idx}")))?;
            if slots[i].is_some() {
                return Err(at(*line, "this combination of sets has a rule already"));
            }
            slots[i] = Some(cons.clone());
        }
        model.rules = slots.into_iter().map(Option::unwrap_or_default).collect();
        model.validate()?;
        Ok(model)
    }
}

impl Default for Consequent {
    fn default() -> Self {
        Consequent {
            a: Vec::new(),
            b: 0.0,
            c: 0.0,
        }
    }
}

struct Section {
    name: String,
    line: usize,
    keys: Vec<(String, String, usize)>,
    /// The lines of `[Rules]`.
    lines: Vec<(usize, String)>,
}

/// The file's sections, each named once, each key once in its section (a
/// second `[Input1]` or `DefuzzMethod=` would otherwise be ignored or taken
/// without a word), with every `Range=[lo hi]` checked.
fn sections(text: &str) -> Result<Vec<Section>, ModelError> {
    let mut out: Vec<Section> = Vec::new();
    // a byte-order mark (Windows editors) is not part of the text
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let l = raw.trim();
        if l.is_empty() || l.starts_with('%') || l.starts_with('#') {
            continue;
        }
        if l.starts_with('[') && l.ends_with(']') && !l.contains('=') {
            let name = l[1..l.len() - 1].trim().to_string();
            if let Some(first) = out.iter().find(|s| s.name == name) {
                return Err(at(
                    line,
                    format!("a second [{name}] (the first is at line {})", first.line),
                ));
            }
            out.push(Section {
                name,
                line,
                keys: Vec::new(),
                lines: Vec::new(),
            });
            continue;
        }
        let Some(sec) = out.last_mut() else {
            return Err(at(line, "text before the first [Section]"));
        };
        if sec.name == "Rules" {
            sec.lines.push((line, l.to_string()));
        } else if let Some((k, v)) = l.split_once('=') {
            let (k, v) = (k.trim(), v.trim());
            if let Some((_, _, first)) = sec.keys.iter().find(|(key, _, _)| key == k) {
                return Err(at(
                    line,
                    format!(
                        "a second {k} in [{}] (the first is at line {first})",
                        sec.name
                    ),
                ));
            }
            if k == "Range" {
                range(line, v)?;
            }
            sec.keys.push((k.to_string(), v.to_string(), line));
        } else {
            return Err(at(line, format!("expected KEY=VALUE, got `{l}`")));
        }
    }
    Ok(out)
}

/// `Range=[lo hi]`: two numbers, `lo < hi`. tsfuzzy does not clip to it
/// (neither does MATLAB's `evalfis`, which warns), but a range that is not
/// one is a broken file.
fn range(line: usize, v: &str) -> Result<[f64; 2], ModelError> {
    let inner = v
        .strip_prefix('[')
        .and_then(|p| p.strip_suffix(']'))
        .ok_or_else(|| at(line, format!("Range: expected [MIN MAX], got `{v}`")))?;
    let nums: Vec<f64> = inner
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|t| !t.is_empty())
        .map(|t| number(t).ok_or_else(|| at(line, format!("Range: `{t}` is not a number"))))
        .collect::<Result<_, _>>()?;
    match nums.as_slice() {
        [lo, hi] if lo < hi => Ok([*lo, *hi]),
        [lo, hi] => Err(at(
            line,
            format!("Range=[{lo} {hi}]: the minimum must be below the maximum"),
        )),
        _ => Err(at(
            line,
            format!("Range: expected two numbers [MIN MAX], got {}", nums.len()),
        )),
    }
}

/// A `.fis` number: MATLAB writes `Inf` and `-Inf`.
fn number(t: &str) -> Option<f64> {
    match t {
        "Inf" | "inf" | "+Inf" => Some(f64::INFINITY),
        "-Inf" | "-inf" => Some(f64::NEG_INFINITY),
        t => t.parse::<f64>().ok().filter(|x| !x.is_nan()),
    }
}

fn mf_index(key: &str) -> Option<usize> {
    key.strip_prefix("MF")?.parse().ok()
}

/// `'name':'type',[p1 p2 ...]` as its type and numbers.
fn split_mf(line: usize, v: &str) -> Result<(String, Vec<f64>), ModelError> {
    let bad = || at(line, format!("expected 'NAME':'TYPE',[NUMBERS], got `{v}`"));
    let (_, rest) = v.split_once(':').ok_or_else(bad)?;
    let (ty, params) = rest.split_once(',').ok_or_else(bad)?;
    let ty = ty.trim().trim_matches('\'').to_string();
    let params = params.trim();
    let inner = params
        .strip_prefix('[')
        .and_then(|p| p.strip_suffix(']'))
        .ok_or_else(bad)?;
    let mut out = Vec::new();
    for tok in inner
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|t| !t.is_empty())
    {
        let x = match tok {
            "Inf" | "inf" | "+Inf" => f64::INFINITY,
            "-Inf" | "-inf" => f64::NEG_INFINITY,
            t => t
                .parse::<f64>()
                .map_err(|_| at(line, format!("`{t}` is not a number")))?,
        };
        out.push(x);
    }
    Ok((ty, out))
}

fn parse_mf(line: usize, v: &str) -> Result<Mf, ModelError> {
    let (ty, p) = split_mf(line, v)?;
    let need = |k: usize| -> Result<(), ModelError> {
        if p.len() == k {
            Ok(())
        } else {
            Err(at(
                line,
                format!("'{ty}' needs {k} parameters, got {}", p.len()),
            ))
        }
    };
    Ok(match ty.as_str() {
        "trimf" => {
            need(3)?;
            Mf::Triangle {
                a: p[0],
                b: p[1],
                c: p[2],
            }
        }
        "trapmf" => {
            need(4)?;
            Mf::trapezoid(p[0], p[1], p[2], p[3])
        }
        "linzmf" => {
            need(2)?;
            Mf::LeftShoulder {
                top_end: p[0],
                foot: p[1],
            }
        }
        "linsmf" => {
            need(2)?;
            Mf::RightShoulder {
                foot: p[0],
                top_start: p[1],
            }
        }
        "gaussmf" => {
            need(2)?;
            Mf::Gaussian { sigma: p[0], c: p[1] }
        }
        "gbellmf" => {
            need(3)?;
            Mf::Bell {
                a: p[0],
                b: p[1],
                c: p[2],
            }
        }
        other => {
            return Err(at(
                line,
                format!("membership function type '{other}' is not supported (trimf, trapmf, linzmf, linsmf, gaussmf, gbellmf are)"),
            ))
        }
    })
}

/// `i1 i2 ... iN, o (w) : c` as the antecedent indices and the output's.
fn parse_rule(line: usize, text: &str, n_in: usize) -> Result<(Vec<i64>, usize), ModelError> {
    let bad = |m: String| at(line, m);
    let (lhs, rhs) = text.split_once(',').ok_or_else(|| {
        bad(format!(
            "expected `IN1 .. INn, OUT (WEIGHT) : AND_OR`, got `{text}`"
        ))
    })?;
    let ante: Vec<i64> = lhs
        .split_whitespace()
        .map(|t| {
            t.parse::<i64>()
                .map_err(|_| bad(format!("`{t}` is not a set index")))
        })
        .collect::<Result<_, _>>()?;
    if ante.len() != n_in {
        return Err(bad(format!(
            "the rule names {} inputs, the system has {n_in}",
            ante.len()
        )));
    }
    let (out_w, conn) = rhs
        .split_once(':')
        .ok_or_else(|| bad("missing `: 1` (the connection) after the weight".into()))?;
    let conn = conn.trim();
    if conn != "1" {
        return Err(bad(format!(
            "connection {conn}: only AND rules (1) can be used; an OR rule is not a T-S rule of the scheme"
        )));
    }
    let (out, w) = out_w
        .split_once('(')
        .ok_or_else(|| bad("missing `(WEIGHT)` after the output".into()))?;
    let w = w.trim().trim_end_matches(')').trim();
    let weight: f64 = w
        .parse()
        .map_err(|_| bad(format!("`{w}` is not a weight")))?;
    if weight != 1.0 {
        return Err(bad(format!(
            "rule weight {w}: the scheme's rules all have weight 1"
        )));
    }
    let outs: Vec<&str> = out.split_whitespace().collect();
    let [o] = outs.as_slice() else {
        return Err(bad("a rule names one output function".into()));
    };
    let o: usize = o
        .parse()
        .map_err(|_| bad(format!("`{o}` is not an output function index")))?;
    Ok((ante, o))
}
