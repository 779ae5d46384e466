//! Scenario values that take more than one form (a number or a list, a
//! keyword or numbers), with error messages that say which forms are
//! allowed.

use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};
use std::fmt;

/// A per-rule list: one number for every rule, or `R` numbers.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Gains {
    /// The same value for every rule.
    All(f64),
    /// One value per rule.
    PerRule(Vec<f64>),
}

/// A per-rule list or the keyword `"linearized"` (from the local models).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum GainsOrLinearized {
    /// `"linearized"`.
    Linearized(Linearized),
    /// Numbers.
    Values(Gains),
}

/// The keyword `"linearized"`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub enum Linearized {
    /// `"linearized"`.
    #[default]
    #[serde(rename = "linearized")]
    Linearized,
}

/// `estimator.a_hat0`: `"linearized"` or `R` rows of `n` numbers.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum AHat0 {
    /// From the plant's local models at the rule centres (scheme §3).
    Linearized(Linearized),
    /// Given rows.
    Rows(Vec<Vec<f64>>),
}

impl Default for AHat0 {
    fn default() -> Self {
        AHat0::Linearized(Linearized::Linearized)
    }
}

/// A pole: a real number or `[re, im]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Pole {
    /// A real pole.
    Real(f64),
    /// `[re, im]`.
    Complex([f64; 2]),
}

/// `controller.Q`: a number (times the identity) or `n` rows of `n` numbers.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum QSpec {
    /// `q I`.
    Scalar(f64),
    /// The full matrix.
    Matrix(Vec<Vec<f64>>),
}

fn numbers<'de, A: SeqAccess<'de>>(mut seq: A) -> Result<Vec<f64>, A::Error> {
    let mut out = Vec::new();
    while let Some(x) = seq.next_element::<f64>()? {
        out.push(x);
    }
    Ok(out)
}

fn rows<'de, A: SeqAccess<'de>>(mut seq: A) -> Result<Vec<Vec<f64>>, A::Error> {
    let mut out = Vec::new();
    while let Some(x) = seq.next_element::<Vec<f64>>()? {
        out.push(x);
    }
    Ok(out)
}

macro_rules! number_visits {
    ($wrap:expr) => {
        fn visit_f64<E: de::Error>(self, v: f64) -> Result<Self::Value, E> {
            Ok($wrap(v))
        }
        fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
            Ok($wrap(v as f64))
        }
        fn visit_u64<E: de::Error>(self, v: u64) -> Result<Self::Value, E> {
            Ok($wrap(v as f64))
        }
    };
}

fn keyword<E: de::Error>(v: &str) -> Result<Linearized, E> {
    if v == "linearized" {
        Ok(Linearized::Linearized)
    } else {
        Err(E::custom(format!(
            "unknown keyword \"{v}\": the only keyword allowed here is \"linearized\""
        )))
    }
}

impl<'de> Deserialize<'de> for Gains {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Gains;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number (the same for every rule) or a list of numbers, one per rule")
            }
            number_visits!(Gains::All);
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Gains, A::Error> {
                numbers(seq).map(Gains::PerRule)
            }
        }
        d.deserialize_any(V)
    }
}

impl<'de> Deserialize<'de> for GainsOrLinearized {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = GainsOrLinearized;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("\"linearized\", a number (the same for every rule) or a list of numbers, one per rule")
            }
            number_visits!(|v| GainsOrLinearized::Values(Gains::All(v)));
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
                keyword(v).map(GainsOrLinearized::Linearized)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
                numbers(seq).map(|v| GainsOrLinearized::Values(Gains::PerRule(v)))
            }
        }
        d.deserialize_any(V)
    }
}

impl<'de> Deserialize<'de> for AHat0 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = AHat0;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("\"linearized\" or a list of rows (one per rule) of n numbers")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
                keyword(v).map(AHat0::Linearized)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
                rows(seq).map(AHat0::Rows)
            }
        }
        d.deserialize_any(V)
    }
}

impl<'de> Deserialize<'de> for Pole {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Pole;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a real pole (a number) or a complex pole [re, im]")
            }
            number_visits!(Pole::Real);
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
                let v = numbers(seq)?;
                match v.as_slice() {
                    [re, im] => Ok(Pole::Complex([*re, *im])),
                    _ => Err(de::Error::custom(format!(
                        "a complex pole is [re, im], two numbers; got {} numbers",
                        v.len()
                    ))),
                }
            }
        }
        d.deserialize_any(V)
    }
}

impl<'de> Deserialize<'de> for QSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = QSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number (times the identity) or n rows of n numbers")
            }
            number_visits!(QSpec::Scalar);
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
                rows(seq).map(QSpec::Matrix)
            }
        }
        d.deserialize_any(V)
    }
}

impl QSpec {
    /// `Q` as a row-major `n x n` matrix, or `None` when the rows do not
    /// have that shape (validation says why).
    pub fn matrix(&self, n: usize) -> Option<Vec<f64>> {
        match self {
            QSpec::Scalar(x) => Some(
                (0..n * n)
                    .map(|k| if k % (n + 1) == 0 { *x } else { 0.0 })
                    .collect(),
            ),
            QSpec::Matrix(rows) if rows.len() == n && rows.iter().all(|r| r.len() == n) => {
                Some(rows.iter().flatten().copied().collect())
            }
            QSpec::Matrix(_) => None,
        }
    }
}

impl Gains {
    /// The list for `r` rules, or `None` when a list has the wrong length.
    pub fn expand(&self, r: usize) -> Option<Vec<f64>> {
        match self {
            Gains::All(v) => Some(vec![*v; r]),
            Gains::PerRule(v) if v.len() == r => Some(v.clone()),
            Gains::PerRule(_) => None,
        }
    }
}

// The scenario's names for the core's choices, converted in one place.

impl From<super::ShapeSpec> for tsfuzzy_core::membership::Shape {
    fn from(s: super::ShapeSpec) -> Self {
        use super::ShapeSpec;
        match s {
            ShapeSpec::Triangle => Self::Triangle,
            ShapeSpec::Trapezoid => Self::Trapezoid,
            ShapeSpec::Gaussian => Self::Gaussian,
            ShapeSpec::Bell => Self::Bell,
        }
    }
}

impl From<super::LawSpec> for tsfuzzy_core::Law {
    fn from(l: super::LawSpec) -> Self {
        match l {
            super::LawSpec::Paper => Self::Paper,
            super::LawSpec::CertaintyEquivalence => Self::CertaintyEquivalence,
        }
    }
}

impl From<super::IntegratorSpec> for tsfuzzy_core::discrete::Integrator {
    fn from(i: super::IntegratorSpec) -> Self {
        match i {
            super::IntegratorSpec::Euler => Self::Euler,
            super::IntegratorSpec::Rk4 => Self::Rk4,
        }
    }
}
