//! `[fuzzy] from = "model.fis"` (or `.fll`): a scenario's rule base and
//! initial consequents read from a MATLAB or fuzzylite model file
//! ([`crate::models`]). The file's partitions become `fuzzy.premises`,
//! `peaks`, `shapes`, `widths` and `slopes`, and its consequents
//! `estimator.a_hat0`, `b_hat0` and (with affine consequents) `c_hat0`;
//! the scenario then reads as if they had been written there, and a run
//! folder's `scenario.toml` holds them written out.

use crate::error::{Issue, ScenarioError};
use crate::models::TsModel;
use std::path::Path;
use toml::{Table, Value};

fn issue(key: &str, message: impl AsRef<str>) -> ScenarioError {
    ScenarioError::Invalid {
        issues: vec![Issue::new(key, message.as_ref())],
    }
}

/// Reads a model file by its extension (`.fis` or `.fll`), with the
/// warnings of the import.
pub fn read_model_file(path: &Path) -> Result<(TsModel, Vec<String>), String> {
    // the kind first: a name that is no model file (`from = ""`, the
    // scenario's folder) is not read
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    if ext != "fis" && ext != "fll" {
        return Err(format!(
            "{}: the file's extension must be .fis (MATLAB) or .fll (fuzzylite)",
            path.display()
        ));
    }
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut warnings = Vec::new();
    let model = match ext.as_str() {
        "fis" => TsModel::from_fis(&text, &mut warnings),
        _ => TsModel::from_fll(&text, &mut warnings),
    }
    .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok((model, warnings))
}

/// Puts `model` into the scenario tree `root`: the `[fuzzy]` table
/// replaced, `a_hat0`, `b_hat0` and `c_hat0` set. `what` names the
/// model's source in messages. Refused when the scenario gives any of
/// these itself, when the model's state count is not the plant's, and when
/// the model has constant terms but the scenario linear consequents.
pub fn apply_model(root: &mut Table, model: &TsModel, what: &str) -> Result<(), ScenarioError> {
    let n_plant = root
        .get("plant")
        .and_then(|p| p.get("z0"))
        .and_then(Value::as_array)
        .map(Vec::len);
    if let Some(n) = n_plant {
        if n != model.n {
            return Err(issue(
                "fuzzy.from",
                format!(
                    "{what} has {} state inputs (z1..z{} before u), the plant's z0 has {n}",
                    model.n, model.n
                ),
            ));
        }
    }
    let est = root
        .entry("estimator")
        .or_insert_with(|| Value::Table(Table::new()));
    let Value::Table(est) = est else {
        return Err(issue("estimator", "must be a table"));
    };
    let affine = est
        .get("consequents")
        .and_then(Value::as_str)
        .is_some_and(|c| c == "affine");
    if model.is_affine() && !affine {
        return Err(issue(
            "fuzzy.from",
            format!(
                "{what} has constant terms c_i; set estimator.consequents = \"affine\" (with estimator.gamma_c, 0 to keep them fixed) to use them"
            ),
        ));
    }
    let (a, b, c) = model.consequent_values();
    est.insert("a_hat0".into(), a);
    est.insert("b_hat0".into(), b);
    if affine {
        est.insert("c_hat0".into(), c);
    }
    root.insert("fuzzy".into(), Value::Table(model.fuzzy_table()));
    Ok(())
}

/// Resolves `fuzzy.from` in the scenario tree `root` (relative to `dir`),
/// if there is one; returns whether there was.
pub fn resolve(root: &mut Table, dir: &Path) -> Result<bool, ScenarioError> {
    let Some(Value::Table(fuzzy)) = root.get("fuzzy") else {
        return Ok(false);
    };
    let Some(from) = fuzzy.get("from") else {
        return Ok(false);
    };
    let Some(file) = from.as_str() else {
        return Err(issue("fuzzy.from", "must be a file name (a string)"));
    };
    if let Some(k) = fuzzy.keys().find(|k| *k != "from") {
        return Err(issue(
            &format!("fuzzy.{k}"),
            "given with fuzzy.from, which sets the whole rule base; give one or the other",
        ));
    }
    if let Some(Value::Table(est)) = root.get("estimator") {
        for k in ["a_hat0", "b_hat0", "c_hat0"] {
            if est.contains_key(k) {
                return Err(issue(
                    &format!("estimator.{k}"),
                    "given with fuzzy.from, whose consequents set it; give one or the other",
                ));
            }
        }
    }
    let path = dir.join(file);
    let (model, warnings) = read_model_file(&path).map_err(|e| issue("fuzzy.from", e))?;
    // what differs from the file cannot be said from here: refused, and
    // `tsfuzzy model import` shows it and writes the scenario
    if let Some(w) = warnings.first() {
        return Err(issue(
            "fuzzy.from",
            format!(
                "{}: {w}; tsfuzzy model import FILE --scenario S --out S2 writes the rule base into a scenario, with this warning",
                path.display()
            ),
        ));
    }
    apply_model(root, &model, &path.display().to_string())?;
    Ok(true)
}
