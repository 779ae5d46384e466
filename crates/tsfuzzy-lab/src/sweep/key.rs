//! Key paths into a scenario's TOML tree (`plant.z0[1]`, `deadzone.br`):
//! parsed, followed, set, and whether the key takes whole numbers, for the
//! sweep's axes and Python's `replace`.

use super::scenario_from_value;
use toml::Value;

/// One step of a key path.
#[derive(Clone, Debug, PartialEq)]
pub enum Step {
    /// A table key.
    Key(String),
    /// An array index (0-based).
    Index(usize),
}

/// Parses `a.b[1].c` into steps.
pub fn parse_key(key: &str) -> Result<Vec<Step>, String> {
    let mut steps = Vec::new();
    for part in key.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if name.is_empty() {
            return Err(format!("`{key}` has an empty key segment"));
        }
        steps.push(Step::Key(name.to_string()));
        while !rest.is_empty() {
            let close = rest
                .find(']')
                .ok_or_else(|| format!("`{key}`: unclosed `[`"))?;
            let idx: usize = rest[1..close]
                .parse()
                .map_err(|_| format!("`{key}`: `{}` is not an index", &rest[1..close]))?;
            steps.push(Step::Index(idx));
            rest = &rest[close + 1..];
            if !rest.is_empty() && !rest.starts_with('[') {
                return Err(format!("`{key}`: unexpected `{rest}`"));
            }
        }
    }
    Ok(steps)
}

/// The value at `path` in `root`, if the path leads to one.
pub(super) fn get_path<'a>(root: &'a Value, path: &[Step]) -> Option<&'a Value> {
    let mut cur = root;
    for s in path {
        cur = match (s, cur) {
            (Step::Key(k), Value::Table(t)) => t.get(k)?,
            (Step::Index(i), Value::Array(a)) => a.get(*i)?,
            _ => return None,
        };
    }
    Some(cur)
}

/// Whether `path` leads to a value of `root`.
pub(super) fn path_exists(root: &Value, path: &[Step]) -> bool {
    get_path(root, path).is_some()
}

/// A float as a TOML integer, when it is one exactly (a whole number
/// within `i64`); `None` for a fraction, NaN, an infinity or a number past
/// `i64`'s range.
pub(crate) fn as_integer(f: f64) -> Option<i64> {
    // 2^63 is exact in f64; every whole f64 in [-2^63, 2^63) fits in i64
    const LIMIT: f64 = 9_223_372_036_854_775_808.0;
    (f.fract() == 0.0 && (-LIMIT..LIMIT).contains(&f)).then_some(f as i64)
}

/// Whether the key at `path` (written `key`) takes whole numbers only (a
/// seed, `simulation.record_every`), as the scenario's own types say:
/// `typed` is the scenario written back as a tree (its integers are
/// integers and its floats floats, whatever the file wrote: `k = 45` is a
/// float key); a key `typed` lacks (an optional seed left out) is asked of
/// `raw` by setting it to 0.5 in a copy, which an integer key refuses at
/// its own key as not a whole number. `false` when neither can tell.
pub fn integer_key(typed: &Value, raw: &Value, path: &[Step], key: &str) -> bool {
    match get_path(typed, path) {
        Some(Value::Integer(_)) => return true,
        Some(Value::Float(_)) => return false,
        _ => {}
    }
    let mut probe = raw.clone();
    if set_path(&mut probe, path, Value::Float(0.5)).is_err() {
        return false;
    }
    scenario_from_value(probe).is_err_and(|e| {
        e.issues()
            .first()
            .is_some_and(|i| i.key == key && i.message.contains("expected a whole number"))
    })
}

/// `v` as the value of a key: a float for an integer key becomes that
/// integer when it is a whole number within `i64` (`2.0` for
/// `simulation.record_every`); another float (`2.5`, `1e30`) is left a
/// float, for the scenario to refuse at that key.
pub fn whole(v: Value, integer: bool) -> Value {
    match v {
        Value::Float(f) if integer => as_integer(f).map_or(Value::Float(f), Value::Integer),
        v => v,
    }
}

/// A drawn number as the value of its key: rounded for an integer key (a
/// seed), so that `sweep.csv` records the number the run uses.
pub(super) fn drawn(integer: bool, x: f64) -> Value {
    if integer {
        whole(Value::Float(x.round()), true)
    } else {
        Value::Float(x)
    }
}

/// Sets the value at `path` in `root` (tables on the way are created; an
/// index must exist). The value is set as it is: [`whole`] makes `2.0` the
/// integer an integer key needs ([`integer_key`]).
pub fn set_path(root: &mut Value, path: &[Step], v: Value) -> Result<(), String> {
    let Some((last, init)) = path.split_last() else {
        return Err("empty key".into());
    };
    let mut cur = root;
    for s in init {
        cur = match (s, cur) {
            (Step::Key(k), Value::Table(t)) => t
                .entry(k.clone())
                .or_insert_with(|| Value::Table(Default::default())),
            (Step::Index(i), Value::Array(a)) => {
                let len = a.len();
                a.get_mut(*i)
                    .ok_or_else(|| format!("index {i} is out of range (length {len})"))?
            }
            (Step::Key(k), _) => return Err(format!("`{k}` is not inside a table")),
            (Step::Index(i), _) => return Err(format!("[{i}] is not inside an array")),
        };
    }
    match (last, cur) {
        (Step::Key(k), Value::Table(t)) => {
            t.insert(k.clone(), v);
            Ok(())
        }
        (Step::Index(i), Value::Array(a)) => {
            let len = a.len();
            let slot = a
                .get_mut(*i)
                .ok_or_else(|| format!("index {i} is out of range (length {len})"))?;
            *slot = v;
            Ok(())
        }
        _ => Err("the key does not lead into a table or an array".into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::scenario_from_value;

    #[test]
    fn key_paths() {
        assert_eq!(
            parse_key("plant.z0[1]").unwrap(),
            vec![
                Step::Key("plant".into()),
                Step::Key("z0".into()),
                Step::Index(1)
            ]
        );
        assert_eq!(parse_key("fuzzy.peaks[0][2]").unwrap().len(), 4);
        assert!(parse_key("a..b").is_err());
        assert!(parse_key("a[x]").is_err());
        let mut v: Value = Value::Table("a = [1, 2]".parse().unwrap());
        set_path(&mut v, &parse_key("a[1]").unwrap(), Value::Integer(5)).unwrap();
        set_path(&mut v, &parse_key("b.c").unwrap(), Value::Integer(6)).unwrap();
        assert_eq!(v["a"][1].as_integer(), Some(5));
        assert_eq!(v["b"]["c"].as_integer(), Some(6));
        assert!(set_path(&mut v, &parse_key("a[7]").unwrap(), Value::Integer(0)).is_err());
        // a whole float for an integer key becomes the integer; a fraction
        // or a number past i64 stays a float, for the scenario to refuse;
        // a float key keeps its float
        assert_eq!(whole(Value::Float(42.0), true), Value::Integer(42));
        assert_eq!(whole(Value::Float(42.0), false), Value::Float(42.0));
        for f in [41.6, 1e30, -9.3e18, f64::NAN, f64::INFINITY] {
            assert!(
                matches!(whole(Value::Float(f), true), Value::Float(_)),
                "{f}"
            );
        }
        // a draw for it is rounded before (and so recorded as the integer)
        assert_eq!(drawn(true, 41.6), Value::Integer(42));
        assert_eq!(drawn(true, 1e30), Value::Float(1e30));
        assert_eq!(drawn(false, 41.6), Value::Float(41.6));
        assert_eq!(as_integer(-9_223_372_036_854_775_808.0), Some(i64::MIN));
        assert_eq!(as_integer(9_223_372_036_854_775_808.0), None);
    }

    #[test]
    fn integer_keys_are_told_by_the_scenario_not_by_the_file() {
        // the file writes a float key as an integer (`k = 45`, `z0 = [0.5,
        // 0, 0, 0]`) and leaves an integer key out (the noise seed)
        let text = tsfuzzy::scenario::PAPER_SCENARIO_TOML
            .replace("k = 40.0", "k = 40")
            .replace(", 0.0]", ", 0]")
            .replace("\n[simulation]", "\n[noise]\nstd = 0.01\n\n[simulation]");
        let raw = Value::Table(text.parse().unwrap());
        let sc = scenario_from_value(raw.clone()).unwrap();
        let typed = Value::try_from(&sc).unwrap();
        // by the typed tree, and by the probe alone (a key the typed tree
        // lacks)
        let blank = Value::Table(Default::default());
        for types in [&typed, &blank] {
            let is_int = |key: &str| integer_key(types, &raw, &parse_key(key).unwrap(), key);
            assert!(is_int("simulation.record_every"));
            assert!(is_int("noise.seed"), "a seed the base leaves out");
            for key in [
                "plant.params.k",
                "plant.z0[3]",
                "deadzone.br",
                "controller.poles",
            ] {
                assert!(!is_int(key), "{key}");
            }
        }
        assert_eq!(
            get_path(&raw, &parse_key("plant.params.k").unwrap()),
            Some(&Value::Integer(40))
        );
    }
}
