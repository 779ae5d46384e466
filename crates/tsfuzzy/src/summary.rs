//! A run's [`Summary`] (what `summary.json` holds) and the one list of its
//! scalar metrics ([`METRICS`], [`Summary::metrics`]) that the run
//! printout, `compare`, `sweep` and the report all read.

use serde::{Deserialize, Serialize};

/// JSON has no NaN or infinity: serde_json writes them as `null`. These
/// read `null` back as NaN, so that a diverged run's summary loads again;
/// they also read the strings `"NaN"`, `"Infinity"` and `"-Infinity"`,
/// which a summary kept exactly (the Python package's pickles) writes.
mod nan_null {
    use serde::de::Error;
    use serde::{Deserialize, Deserializer};
    use serde_json::Value;

    fn value<E: Error>(v: Option<Value>) -> Result<f64, E> {
        match v {
            None | Some(Value::Null) => Ok(f64::NAN),
            Some(Value::Number(x)) => x
                .as_f64()
                .ok_or_else(|| E::custom(format!("{x} is not a double"))),
            Some(Value::String(w)) => match w.as_str() {
                "NaN" => Ok(f64::NAN),
                "Infinity" => Ok(f64::INFINITY),
                "-Infinity" => Ok(f64::NEG_INFINITY),
                _ => Err(E::custom(format!(
                    "`{w}` is not a number (NaN, Infinity and -Infinity are)"
                ))),
            },
            Some(other) => Err(E::custom(format!(
                "expected a number, null, \"NaN\", \"Infinity\" or \"-Infinity\", got {other}"
            ))),
        }
    }

    pub fn f64<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        value(Option::<Value>::deserialize(d)?)
    }

    pub fn vec<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        Vec::<Option<Value>>::deserialize(d)?
            .into_iter()
            .map(value)
            .collect()
    }

    /// A metric that is left out when it does not apply: present, `null`
    /// is a value that was not finite (`Some(NaN)`), not "does not apply".
    pub fn opt<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        f64(d).map(Some)
    }
}

/// The word for a number that is not finite, as JavaScript and Python's
/// `json` write it and [`Summary`]'s reader takes it: `NaN`, `Infinity`
/// or `-Infinity`.
pub fn non_finite_word(x: f64) -> &'static str {
    if x.is_nan() {
        "NaN"
    } else if x > 0.0 {
        "Infinity"
    } else {
        "-Infinity"
    }
}

/// What `summary.json` holds (`docs/format.md`, plus a few extras). Numbers that
/// are not finite (a diverged run's last state) are written as `null`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// The scenario's name.
    pub name: String,
    /// Whether the run diverged.
    pub diverged: bool,
    /// Time of the step at which it diverged.
    pub diverged_at: Option<f64>,
    /// The state component that left the allowed range first.
    pub diverged_component: Option<String>,
    /// How it did: `became NaN`, `became infinite`, or `left the allowed
    /// range (|value| <= L)` (absent in summaries written before it).
    #[serde(default)]
    pub diverged_reason: Option<String>,
    /// `z` at the last recorded row.
    #[serde(deserialize_with = "nan_null::vec")]
    pub final_z: Vec<f64>,
    /// `e = z - z_hat` at the last recorded row.
    #[serde(deserialize_with = "nan_null::vec")]
    pub final_e: Vec<f64>,
    /// Euclidean norm of `final_z`.
    #[serde(deserialize_with = "nan_null::f64")]
    pub final_z_norm: f64,
    /// Largest `|u|` over recorded rows.
    #[serde(deserialize_with = "nan_null::f64")]
    pub max_abs_u: f64,
    /// Integral of `|z1|` (trapezoid over recorded rows).
    #[serde(deserialize_with = "nan_null::f64")]
    pub iae_z1: f64,
    /// Integral of `z1^2`.
    #[serde(deserialize_with = "nan_null::f64")]
    pub ise_z1: f64,
    /// Total variation of `u` over recorded rows.
    #[serde(deserialize_with = "nan_null::f64")]
    pub total_variation_u: f64,
    /// 2% settling time of `z1`, if it settled.
    pub settling_time_z1: Option<f64>,
    /// Integral of `|y - y_d|` (trapezoid), with a reference.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "nan_null::opt"
    )]
    pub iae_ey: Option<f64>,
    /// Integral of `(y - y_d)^2`, with a reference.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "nan_null::opt"
    )]
    pub ise_ey: Option<f64>,
    /// RMS of `y - y_d` over the recorded rows of the second half of the
    /// run, with a reference.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "nan_null::opt"
    )]
    pub rms_ey_last_half: Option<f64>,
    /// RMS of `y - y_d` over the recorded span, `sqrt(ISE / span)`, with a
    /// reference.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "nan_null::opt"
    )]
    pub rms_ey: Option<f64>,
    /// The largest `|y - y_d|` of a recorded row, with a reference.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "nan_null::opt"
    )]
    pub max_abs_ey: Option<f64>,
    /// RMS of `z1` over the recorded rows of the second half of the run,
    /// without a reference: the regulation error once the start is over,
    /// what a persistent load or noise leaves (absent in summaries written
    /// before it, and with a reference, where `rms_ey_last_half` is its
    /// counterpart).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "nan_null::opt"
    )]
    pub rms_z1_last_half: Option<f64>,
    /// With a saturation (`deadzone.u_max`, scheme §13), the share, from 0
    /// to 1, of the recorded rows whose command `|u|` exceeds it (absent
    /// without one, and in summaries written before it).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "nan_null::opt"
    )]
    pub saturated_share: Option<f64>,
    /// Last row of `P`.
    pub p1: Vec<f64>,
    /// Last row of `A_s`.
    pub a_d: Vec<f64>,
    /// `P`.
    pub p: Vec<Vec<f64>>,
    /// Eigenvalues of `A_s` as `[re, im]`.
    pub a_s_eigenvalues: Vec<[f64; 2]>,
    /// Steps taken.
    pub steps: u64,
    /// Rows recorded.
    pub rows: u64,
    /// Time of the last recorded row.
    pub t_end: f64,
    /// Wall-clock seconds of the run (set-up excluded).
    pub wall_time_s: f64,
}

/// One scalar metric of a [`Summary`]: its name (the `summary.json` key and
/// the `compare.csv` / `sweep.csv` column), a label for people, and whether
/// it measures the run's quality (as opposed to facts of the run: when it
/// diverged, how many steps, its end time).
#[derive(Clone, Copy, Debug)]
pub struct MetricDef {
    /// The key / column name.
    pub name: &'static str,
    /// A short label for tables and figures.
    pub label: &'static str,
    /// Whether it measures quality (the columns of a comparison).
    pub quality: bool,
    /// Whether it counts something (written without a fraction).
    pub integer: bool,
    /// Whether it measures tracking (`ey = y - y_d`; absent without a
    /// reference).
    pub tracking: bool,
    /// Whether it measures regulation only (absent with a reference).
    pub regulation: bool,
    /// Whether it measures the saturation (absent without `u_max`).
    pub saturation: bool,
    get: fn(&Summary) -> Option<f64>,
}

impl MetricDef {
    /// This metric's value in `s` (`None` where it does not apply, e.g. no
    /// settling time, or no divergence).
    pub fn value(&self, s: &Summary) -> Option<f64> {
        (self.get)(s)
    }

    /// The value as a CSV field: empty where it does not apply, counts as
    /// integers, other numbers in the shortest form that reads back to
    /// the same `f64`.
    pub fn csv_field(&self, s: &Summary) -> String {
        match self.value(s) {
            None => String::new(),
            Some(v) if self.integer => format!("{}", v as u64),
            Some(v) => crate::output::shortest(v),
        }
    }
}

macro_rules! metric {
    ($name:ident, $label:expr, $quality:expr, |$s:ident| $get:expr) => {
        MetricDef {
            name: stringify!($name),
            label: $label,
            quality: $quality,
            integer: false,
            tracking: false,
            regulation: false,
            saturation: false,
            get: |$s: &Summary| $get,
        }
    };
}

/// Every scalar metric of a run, in the order the CSV files write them.
pub const METRICS: &[MetricDef] = &[
    metric!(diverged_at, "diverged at [s]", false, |s| s.diverged_at),
    metric!(final_z_norm, "final |z|", true, |s| Some(s.final_z_norm)),
    metric!(max_abs_u, "max |u|", true, |s| Some(s.max_abs_u)),
    metric!(iae_z1, "IAE of z1", true, |s| Some(s.iae_z1)),
    metric!(ise_z1, "ISE of z1", true, |s| Some(s.ise_z1)),
    metric!(total_variation_u, "total variation of u", true, |s| Some(
        s.total_variation_u
    )),
    metric!(
        settling_time_z1,
        "settling time of z1 (2%) [s]",
        true,
        |s| s.settling_time_z1
    ),
    MetricDef {
        regulation: true,
        ..metric!(rms_z1_last_half, "RMS of z1, second half", true, |s| s
            .rms_z1_last_half)
    },
    MetricDef {
        tracking: true,
        ..metric!(iae_ey, "IAE of ey", true, |s| s.iae_ey)
    },
    MetricDef {
        tracking: true,
        ..metric!(rms_ey, "RMS of ey", true, |s| s.rms_ey)
    },
    MetricDef {
        tracking: true,
        ..metric!(max_abs_ey, "max |ey|", true, |s| s.max_abs_ey)
    },
    MetricDef {
        tracking: true,
        ..metric!(rms_ey_last_half, "RMS of ey, second half", true, |s| s
            .rms_ey_last_half)
    },
    MetricDef {
        saturation: true,
        ..metric!(saturated_share, "share of rows saturated", true, |s| s
            .saturated_share)
    },
    MetricDef {
        integer: true,
        ..metric!(steps, "steps", false, |s| Some(s.steps as f64))
    },
    metric!(t_end, "end time [s]", false, |s| Some(s.t_end)),
];

/// The definition of the metric called `name`, if there is one.
pub fn metric_def(name: &str) -> Option<&'static MetricDef> {
    METRICS.iter().find(|m| m.name == name)
}

impl Summary {
    /// Every scalar metric as `(name, value)`, in [`METRICS`] order.
    pub fn metrics(&self) -> Vec<(&'static str, Option<f64>)> {
        METRICS.iter().map(|m| (m.name, m.value(self))).collect()
    }

    /// The metric called `name` (`None` for an unknown name; `Some(None)`
    /// where it does not apply).
    pub fn metric(&self, name: &str) -> Option<Option<f64>> {
        metric_def(name).map(|m| m.value(self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn diverged() -> Summary {
        Summary {
            name: "d".into(),
            diverged: true,
            diverged_at: Some(1.5),
            diverged_component: Some("z1".into()),
            diverged_reason: Some("became NaN".into()),
            final_z: vec![f64::NAN, f64::INFINITY],
            // a number serde_json reads one ulp off without its
            // float_roundtrip feature (-0.996798376109514)
            final_e: vec![-0.996_798_376_109_513_9, f64::NEG_INFINITY],
            final_z_norm: f64::NAN,
            max_abs_u: f64::INFINITY,
            iae_z1: 1.0,
            ise_z1: 2.0,
            total_variation_u: 3.0,
            settling_time_z1: None,
            iae_ey: Some(f64::NAN),
            ise_ey: Some(f64::INFINITY),
            rms_ey_last_half: Some(0.25),
            rms_ey: None,
            max_abs_ey: Some(f64::NAN),
            rms_z1_last_half: None,
            saturated_share: Some(f64::NAN),
            p1: vec![1.0],
            a_d: vec![-1.0],
            p: vec![vec![1.0]],
            a_s_eigenvalues: vec![[-1.0, 0.0]],
            steps: 10,
            rows: 3,
            t_end: 1.5,
            wall_time_s: 0.0,
        }
    }

    /// The bits of every number, so that NaN compares equal to NaN.
    fn bits(s: &Summary) -> Vec<u64> {
        let mut v: Vec<f64> = s.final_z.iter().chain(&s.final_e).copied().collect();
        v.extend([s.final_z_norm, s.max_abs_u, s.ise_ey.unwrap_or(-1.0)]);
        for m in METRICS {
            v.push(m.value(s).unwrap_or(-12345.0));
        }
        v.iter().map(|x| x.to_bits()).collect()
    }

    #[test]
    fn a_metric_that_was_not_finite_reads_back_present() {
        // summary.json writes null for it: NaN again, not "does not apply"
        let s = diverged();
        let text = serde_json::to_string(&s).unwrap();
        assert!(
            text.contains("\"iae_ey\":null") && !text.contains("rms_ey\""),
            "{text}"
        );
        let back: Summary = serde_json::from_str(&text).unwrap();
        assert!(back.iae_ey.is_some_and(f64::is_nan));
        assert!(back.ise_ey.is_some_and(f64::is_nan), "null reads as NaN");
        assert_eq!(back.rms_ey, None);
        assert_eq!(back.rms_z1_last_half, None);
        assert_eq!(back.rms_ey_last_half, Some(0.25));
        assert_eq!(back.settling_time_z1, None);
    }

    #[test]
    fn the_words_for_non_finite_numbers_read_back_exactly() {
        let s = diverged();
        let mut v = serde_json::to_value(&s).unwrap();
        let word = |x: f64| serde_json::Value::String(non_finite_word(x).into());
        let map = v.as_object_mut().unwrap();
        for m in METRICS {
            if let Some(x) = m.value(&s).filter(|x| !x.is_finite()) {
                map.insert(m.name.into(), word(x));
            }
        }
        map.insert("ise_ey".into(), word(f64::INFINITY));
        for (k, xs) in [("final_z", &s.final_z), ("final_e", &s.final_e)] {
            let list = xs
                .iter()
                .map(|&x| serde_json::Number::from_f64(x).map_or_else(|| word(x), Into::into))
                .collect();
            map.insert(k.into(), serde_json::Value::Array(list));
        }
        // through the text, as a file or a pickle holds it
        let back: Summary = serde_json::from_str(&v.to_string()).unwrap();
        assert_eq!(bits(&back), bits(&s));
        v["iae_z1"] = "lots".into();
        let e = serde_json::from_value::<Summary>(v.clone())
            .unwrap_err()
            .to_string();
        assert!(e.contains("`lots` is not a number"), "{e}");
        v["iae_z1"] = serde_json::json!([1.0]);
        let e = serde_json::from_value::<Summary>(v)
            .unwrap_err()
            .to_string();
        assert!(e.contains("expected a number, null"), "{e}");
    }
}
