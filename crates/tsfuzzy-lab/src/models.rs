//! `tsfuzzy model`: a scenario's or a run's T-S model out as MATLAB `.fis`
//! or fuzzylite FLL, a model file into a scenario, and the consequents
//! identified from recorded data (`docs/models.md`, [`tsfuzzy::models`]).

use crate::rundata::RunData;
use crate::Error;
use std::path::Path;
use tsfuzzy::models::identify::{central_difference, identify, Data, Fit, Method};
use tsfuzzy::models::TsModel;
use tsfuzzy::scenario::from_model::{apply_model, read_model_file};
use tsfuzzy::{Scenario, ScenarioError, Setup};

/// The formats of `model export`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// MATLAB Fuzzy Logic Toolbox `.fis`.
    Fis,
    /// fuzzylite FLL.
    Fll,
}

/// Which consequents `model export` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum At {
    /// The initial estimates (`a_hat0`, `b_hat0`, `c_hat0`).
    Start,
    /// As adapted at the last row of a run folder.
    End,
}

/// A refused input: a scenario's (`key` empty), or a flag's or a file's
/// (`--at`, `DATA`, `FILE`: not "invalid scenario").
fn invalid(key: &str, message: impl AsRef<str>) -> Error {
    if key.is_empty() {
        return Error::Run(
            ScenarioError::Invalid {
                issues: vec![tsfuzzy::Issue::new(key, message.as_ref())],
            }
            .into(),
        );
    }
    Error::Flag {
        flag: key.to_string(),
        message: message.as_ref().to_string(),
    }
}

/// The model of `source` (a scenario file, or a run folder) at `at`.
pub fn model_of(source: &Path, at: At) -> Result<TsModel, Error> {
    model_of_noting(source, at, &mut Vec::new())
}

/// [`model_of`], with what the user should know of the model in
/// `warnings` (the estimates at the end of a run that diverged).
pub fn model_of_noting(
    source: &Path,
    at: At,
    warnings: &mut Vec<String>,
) -> Result<TsModel, Error> {
    if source.is_dir() {
        crate::outdir::not_in_use(source)?;
        let run = RunData::load(source)?;
        let setup = Setup::new(&run.scenario)?;
        if at == At::End && run.summary.diverged {
            let when = run
                .summary
                .diverged_at
                .map_or_else(String::new, |t| format!(" at t = {t} s"));
            warnings.push(format!(
                "{}: the run diverged{when}: its last row's estimates are those of a run that failed, not an adapted model",
                source.display()
            ));
        }
        let theta = match at {
            At::Start => setup.theta0().to_vec(),
            At::End => {
                let last = run.rows().checked_sub(1).ok_or_else(|| {
                    invalid(
                        "--at",
                        format!("{}: the run recorded no rows", source.display()),
                    )
                })?;
                let est = crate::plot::estimates_at(&run, &setup, last).ok_or_else(|| {
                    invalid(
                        "--at",
                        format!(
                            "{}: trajectory.csv lacks estimate columns",
                            source.display()
                        ),
                    )
                })?;
                let mut theta = vec![0.0; setup.n()];
                theta.extend(est);
                theta
            }
        };
        Ok(TsModel::from_setup(&setup, &theta))
    } else {
        if at == At::End {
            return Err(invalid(
                "--at",
                "end: the adapted model comes from a run folder (tsfuzzy run ... --out DIR), not a scenario file",
            ));
        }
        let sc = Scenario::from_path(source)?;
        let setup = Setup::new(&sc)?;
        Ok(TsModel::from_setup(&setup, setup.theta0()))
    }
}

/// The model of `source` as text in `format`.
pub fn export(source: &Path, format: Format, at: At) -> Result<String, Error> {
    export_noting(source, format, at, &mut Vec::new())
}

/// [`export`], with what the user should know of the model in `warnings`
/// ([`model_of_noting`]).
pub fn export_noting(
    source: &Path,
    format: Format,
    at: At,
    warnings: &mut Vec<String>,
) -> Result<String, Error> {
    let m = model_of_noting(source, at, warnings)?;
    m.validate().map_err(|e| {
        let diverged = if warnings.is_empty() {
            String::new()
        } else {
            " (the run diverged: export --at start, or the end of a run that did not)".into()
        };
        invalid(
            "--at",
            format!(
                "{}: the model cannot be written: {e}{diverged}",
                source.display()
            ),
        )
    })?;
    Ok(match format {
        Format::Fis => m.to_fis(),
        Format::Fll => m.to_fll(),
    })
}

/// The scenario tree of `path`, as text and table.
fn scenario_table(path: &Path) -> Result<toml::Table, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    text.parse::<toml::Table>()
        .map_err(|e| invalid("", format!("{}: {e}", path.display())))
}

/// Checks that `t` is a valid scenario and returns it as TOML text.
fn checked(t: toml::Table) -> Result<String, Error> {
    let sc = Scenario::from_table(t)?;
    Setup::new(&sc)?;
    Ok(sc.to_toml()?)
}

/// The scenario `scenario` with the rule base and initial consequents of
/// `model_file` in place of its own; returns the new scenario's text and
/// the import's warnings.
pub fn import(model_file: &Path, scenario: &Path) -> Result<(String, Vec<String>), Error> {
    // a file that cannot be read is an I/O error (exit 1), as a scenario's
    if let Err(e) = std::fs::File::open(model_file).and_then(|f| {
        if f.metadata()?.is_dir() {
            Err(std::io::Error::other("is a folder, not a model file"))
        } else {
            Ok(())
        }
    }) {
        return Err(Error::io(model_file, e));
    }
    let (model, warnings) = read_model_file(model_file).map_err(|e| invalid("FILE", e))?;
    let mut t = scenario_table(scenario)?;
    // the scenario's premise order numbers its rules (and its per-rule
    // gains): the model's rules follow it when the premises are the same
    let order: Option<Vec<usize>> = t
        .get("fuzzy")
        .and_then(|f| f.get("premises"))
        .and_then(toml::Value::as_array)
        .and_then(|a| {
            a.iter()
                .map(|v| v.as_integer().and_then(|p| usize::try_from(p - 1).ok()))
                .collect()
        });
    let model = order
        .and_then(|o| model.with_premise_order(&o))
        .unwrap_or(model);
    if let Some(toml::Value::Table(est)) = t.get_mut("estimator") {
        for k in ["a_hat0", "b_hat0", "c_hat0"] {
            est.remove(k);
        }
    }
    apply_model(&mut t, &model, &model_file.display().to_string())?;
    Ok((checked(t)?, warnings))
}

/// What `model identify` found.
#[derive(Debug)]
pub struct Identified {
    /// The new scenario's text.
    pub scenario: String,
    /// The fit.
    pub fit: Fit,
    /// What the user should know (a derivative from differences, clipped
    /// input gains, thin rules).
    pub warnings: Vec<String>,
    /// The number of samples used.
    pub samples: usize,
}

/// Reads `data` (a CSV with a header: `z1..zn`, the input column
/// `u_column`, and `dzn`, or `t` to differentiate `zn` by central
/// differences), fits the consequents over `scenario`'s rule base and
/// returns the scenario with them as `a_hat0`, `b_hat0` (and `c_hat0` with
/// `affine`).
pub fn identify_file(
    data: &Path,
    scenario: &Path,
    method: Method,
    affine: bool,
    u_column: &str,
) -> Result<Identified, Error> {
    let sc = Scenario::from_path(scenario)?;
    let setup = Setup::new(&sc)?;
    let n = setup.n();
    let base = TsModel::from_setup(&setup, setup.theta0());
    // a file that cannot be read is an I/O error (exit 1), as a scenario's
    if data.is_dir() {
        return Err(Error::io(
            data,
            std::io::Error::other("is a folder, not a CSV file"),
        ));
    }
    std::fs::File::open(data).map_err(|e| Error::io(data, e))?;
    if let Some(part) = u_column.split('+').find(|c| c.trim().is_empty()) {
        return Err(invalid(
            "--u-column",
            format!("`{u_column}` has an empty column name{}: give a column, or columns joined by + (phi+d)", if part.is_empty() && u_column.is_empty() { "" } else { " beside a + sign" }),
        ));
    }
    let (header, rows) = crate::sweep::read_table_lines(data).map_err(|e| invalid("DATA", e))?;
    // names as written, spaces around them aside (`t, z1, z2`)
    let col = |name: &str| header.iter().position(|h| h.trim() == name);
    let mut need = Vec::new();
    let z_cols: Vec<Option<usize>> = (1..=n).map(|j| col(&format!("z{j}"))).collect();
    for (j, c) in z_cols.iter().enumerate() {
        if c.is_none() {
            need.push(format!("z{}", j + 1));
        }
    }
    // the input: a column, or a sum of columns (`phi+d`)
    let u_parts: Vec<Option<usize>> = u_column.split('+').map(|c| col(c.trim())).collect();
    for (c, name) in u_parts.iter().zip(u_column.split('+')) {
        if c.is_none() {
            need.push(name.trim().to_string());
        }
    }
    let dzn_col = col("dzn");
    let t_col = col("t");
    if dzn_col.is_none() && t_col.is_none() {
        need.push("dzn (or t, to differentiate z_n)".into());
    }
    if !need.is_empty() {
        return Err(invalid(
            "DATA",
            format!(
                "{}: missing column{} {} (the header has {})",
                data.display(),
                if need.len() == 1 { "" } else { "s" },
                need.join(", "),
                header.join(", ")
            ),
        ));
    }
    // a column the fit reads must be the only one of its name: which of
    // two `z1` columns was meant cannot be guessed
    let mut used: Vec<String> = (1..=n).map(|j| format!("z{j}")).collect();
    used.extend(u_column.split('+').map(|c| c.trim().to_string()));
    // t only where it is read: to differentiate z_n when there is no dzn
    used.push("dzn".into());
    if col("dzn").is_none() {
        used.push("t".into());
    }
    for name in &used {
        let at: Vec<usize> = (0..header.len())
            .filter(|&c| header[c].trim() == name)
            .collect();
        if at.len() > 1 {
            return Err(invalid(
                "DATA",
                format!(
                    "{}: the header has column {name} {} times (columns {}); which one is meant cannot be told: rename the others",
                    data.display(),
                    at.len(),
                    at.iter().map(|c| (c + 1).to_string()).collect::<Vec<_>>().join(", ")
                ),
            ));
        }
    }
    // each number with the line it is on (line 1 is the header)
    let value = |k: usize, c: usize| -> Result<f64, Error> {
        let (line, row) = &rows[k];
        let f = row.get(c).map(String::as_str).unwrap_or("");
        let bad = |what: &str| {
            invalid(
                "DATA",
                format!(
                    "{} line {line}: column {} is `{f}`, {what}",
                    data.display(),
                    header[c].trim()
                ),
            )
        };
        match f.trim().parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            Ok(_) => Err(bad("not a finite number")),
            Err(_) => Err(bad("not a number")),
        }
    };
    let mut z = Vec::with_capacity(rows.len());
    let mut u = Vec::with_capacity(rows.len());
    for k in 0..rows.len() {
        let zk = z_cols
            .iter()
            .map(|c| value(k, c.unwrap_or(0)))
            .collect::<Result<Vec<_>, _>>()?;
        z.push(zk);
        let mut uk = 0.0;
        for c in &u_parts {
            uk += value(k, c.unwrap_or(0))?;
        }
        u.push(uk);
    }
    let mut warnings = Vec::new();
    if u_column == "u" && col("phi").is_some() {
        warnings.push(
            "the data have a phi column (a tsfuzzy trajectory): there u is the controller's command and phi what the plant received; pass --u-column phi (phi+d with a disturbance)".into(),
        );
    }
    let d = match dzn_col {
        Some(c) => {
            let y = (0..rows.len())
                .map(|k| value(k, c))
                .collect::<Result<_, _>>()?;
            Data { z, u, y }
        }
        None => {
            let tc = t_col.unwrap_or(0);
            let t: Vec<f64> = (0..rows.len())
                .map(|k| value(k, tc))
                .collect::<Result<_, _>>()?;
            if t.windows(2)
                .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
            {
                return Err(invalid(
                    "DATA",
                    format!("{}: t must increase from row to row", data.display()),
                ));
            }
            let zn: Vec<f64> = z.iter().map(|r| r[n - 1]).collect();
            let y = central_difference(&t, &zn);
            warnings.push(format!(
                "no dzn column: z{n}' is estimated by central differences of z{n} over t, which amplifies measurement noise; record dzn if you can"
            ));
            let len = y.len();
            Data {
                z: z.into_iter().skip(1).take(len).collect(),
                u: u.into_iter().skip(1).take(len).collect(),
                y,
            }
        }
    };
    let samples = d.y.len();
    let fit = identify(&base, &d, method, affine).map_err(|e| invalid("DATA", e))?;
    for &i in &fit.thin {
        warnings.push(format!(
            "rule {}: only {:.1} effective samples for its {} parameters; its consequent rests on little data",
            i + 1,
            fit.effective[i],
            n + 1 + usize::from(affine)
        ));
    }
    if fit.rank < fit.parameters {
        warnings.push(format!(
            "the data determine {} of the {} parameter combinations; of the fits that predict the data equally well the smallest (minimum-norm) is written. Over triangular partitions some combinations are always redundant; many more mean the input follows the states (closed-loop data): excite the plant, e.g. with a [disturbance] (--u-column phi+d)",
            fit.rank, fit.parameters
        ));
    }
    if fit.condition > 1e10 {
        warnings.push(format!(
            "the fit is ill-conditioned (condition number {}): small changes in the data change the consequents much",
            tsfuzzy::output::readable(fit.condition)
        ));
    }
    // the projection needs |b_hat_i(0)| >= b_min_i, with the sign the
    // scenario gives b (its b_hat0)
    let mut model = fit.model.clone();
    let b0: f64 = setup.theta0()[setup.layout().b_hat()].iter().sum();
    let sign = if b0 < 0.0 { -1.0 } else { 1.0 };
    for (i, (r, bm)) in model.rules.iter_mut().zip(setup.b_min()).enumerate() {
        if sign * r.b < *bm {
            warnings.push(format!(
                "rule {}: the fitted b = {} is below b_min = {bm} (or of the other sign); set to {} for the projection",
                i + 1,
                tsfuzzy::output::readable(r.b),
                sign * bm
            ));
            r.b = sign * bm;
        }
    }
    let mut t = scenario_table(scenario)?;
    if let Some(toml::Value::Table(est)) = t.get_mut("estimator") {
        for k in ["a_hat0", "b_hat0", "c_hat0"] {
            est.remove(k);
        }
        if affine {
            est.insert("consequents".into(), toml::Value::String("affine".into()));
            est.entry("gamma_c").or_insert(toml::Value::Float(0.0));
        }
    }
    if let Some(toml::Value::Table(f)) = t.get_mut("fuzzy") {
        f.remove("from");
    }
    apply_model(&mut t, &model, &data.display().to_string())?;
    Ok(Identified {
        scenario: checked(t)?,
        fit,
        warnings,
        samples,
    })
}

/// The fit as a report for people.
pub fn fit_report(id: &Identified, method: Method) -> String {
    use std::fmt::Write as _;
    let r = tsfuzzy::output::readable;
    let f = &id.fit;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "identified {} rules from {} samples ({} least squares): RMS residual {}, rank {} of {} parameters, condition number {}",
        f.model.rules.len(),
        id.samples,
        match method {
            Method::Global => "global",
            Method::Local => "local, per rule",
        },
        r(f.rms),
        f.rank,
        f.parameters,
        r(f.condition)
    );
    for (i, (e, rule)) in f.effective.iter().zip(&f.model.rules).enumerate() {
        let a: Vec<String> = rule.a.iter().map(|x| r(*x)).collect();
        let _ = writeln!(
            s,
            "  rule {}: {:.1} effective samples; a = [{}], b = {}, c = {}",
            i + 1,
            e,
            a.join(", "),
            r(rule.b),
            r(rule.c)
        );
    }
    s
}

/// Checks that `path` names a model file tsfuzzy can read (by extension).
pub fn check_extension(path: &Path) -> Result<(), Error> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_lowercase)
        .as_deref()
    {
        Some("fis" | "fll") => Ok(()),
        _ => Err(invalid(
            "--out",
            format!("{}: the extension must be .fis or .fll", path.display()),
        )),
    }
}
