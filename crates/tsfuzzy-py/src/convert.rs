//! Python values as TOML values, for `Scenario.from_dict`, `replace` and
//! sweep dicts: walked directly rather than through `json.dumps`, so that a
//! NaN reaches the scenario's own check (`plant.params.k: must be a finite
//! number, got NaN`, as from a TOML file), NumPy arrays and scalars are
//! taken as their lists and numbers, and what has no TOML value is refused
//! naming its key.

use crate::binding::TsfuzzyError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use toml::Value;

/// At most this deep (a scenario is four levels deep; a self-containing
/// list would recurse for ever).
const MAX_DEPTH: usize = 32;

/// `v` as a TOML value; `key` is the dotted key path it sits at, for the
/// error (`plant.z0[1]`), empty at the top.
pub(crate) fn to_toml(v: &Bound<'_, PyAny>, key: &str) -> PyResult<Value> {
    walk(v, key, 0)
}

fn at(key: &str) -> String {
    if key.is_empty() {
        "the value".into()
    } else {
        key.to_string()
    }
}

fn walk(v: &Bound<'_, PyAny>, key: &str, depth: usize) -> PyResult<Value> {
    if depth > MAX_DEPTH {
        return Err(TsfuzzyError::new_err(format!(
            "{}: nested more than {MAX_DEPTH} levels deep",
            at(key)
        )));
    }
    // bool before int: Python's bool is an int
    if v.is_instance_of::<PyBool>() {
        return Ok(Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return v.extract::<i64>().map(Value::Integer).map_err(|_| {
            TsfuzzyError::new_err(format!(
                "{}: the integer {v} is out of range (a scenario's integers are 64-bit)",
                at(key)
            ))
        });
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(Value::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, item) in d.iter() {
            let Ok(name) = k.extract::<String>() else {
                return Err(TsfuzzyError::new_err(format!(
                    "{}: a key must be a string, got {}",
                    at(key),
                    k.repr()?
                )));
            };
            let path = if key.is_empty() {
                name.clone()
            } else {
                format!("{key}.{name}")
            };
            t.insert(name, walk(&item, &path, depth + 1)?);
        }
        return Ok(Value::Table(t));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut out = Vec::new();
        for (i, item) in v.try_iter()?.enumerate() {
            out.push(walk(&item?, &format!("{key}[{i}]"), depth + 1)?);
        }
        return Ok(Value::Array(out));
    }
    if v.is_none() {
        let hint = if key.ends_with(']') {
            "a list's items must be values"
        } else {
            "leave the key out for its default"
        };
        return Err(TsfuzzyError::new_err(format!(
            "{}: None has no TOML value; {hint}",
            at(key)
        )));
    }
    // a path (`root / "base.toml"` for a sweep's base, a model file): its
    // text
    if v.hasattr("__fspath__")? {
        let p = v.call_method0("__fspath__")?;
        if let Ok(text) = p.extract::<String>() {
            return Ok(Value::String(text));
        }
    }
    // NumPy arrays and scalars (np.float32(45), np.int64(3), np.bool_)
    // and pandas Series: their Python lists and numbers (a Series is taken
    // as a list, as `df["z0"]` is meant; `dict(series)` gives its keys)
    if v.hasattr("tolist")? {
        let plain = v.call_method0("tolist")?;
        if !plain.is(v) {
            return walk(&plain, key, depth + 1);
        }
    }
    // a mapping that is not a dict (MappingProxy, a ChainMap)
    if v.hasattr("items")? {
        let d = PyDict::new(v.py());
        for item in v.call_method0("items")?.try_iter()? {
            let (k, x): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item?.extract()?;
            d.set_item(k, x)?;
        }
        return walk(d.as_any(), key, depth);
    }
    // other numbers (fractions.Fraction, decimal.Decimal)
    if v.hasattr("__float__")? {
        return Ok(Value::Float(v.call_method0("__float__")?.extract()?));
    }
    Err(TsfuzzyError::new_err(format!(
        "{}: a {} cannot be a scenario value (numbers, strings, booleans, lists and dicts can)",
        at(key),
        v.get_type().name()?
    )))
}
