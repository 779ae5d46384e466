//! `[plant]`: a built-in plant with its parameters, or an expression
//! plant, checked (scheme §1; `docs/plants.md`).

use super::checker::Checker;
use crate::error::nearest;
use crate::plant::{ExpressionPlant, FlexibleJoint, FlexibleJointPlant, InvertedPendulum, Plant};
use crate::scenario::{Coordinates, Scenario};

/// Built-in plant models.
pub const PLANT_MODELS: &[&str] = &["flexible-joint", "inverted-pendulum", "expression"];

/// The plant and its local models, if `[plant]` is valid (problems are
/// not reported; [`Setup::new`](super::Setup::new) does that).
pub fn plant_of(s: &Scenario) -> Option<Box<dyn Plant>> {
    build(s, &mut Checker::default())
}

/// The named parameters of a built-in plant, each required and > 0; an
/// unknown name is an error with the nearest valid one.
fn plant_params(s: &Scenario, model: &str, names: &[&str], c: &mut Checker) -> Option<Vec<f64>> {
    let spec = &s.plant;
    let mut ok = true;
    for key in spec.params.keys() {
        if !names.contains(&key.as_str()) {
            let hint = nearest(key, names.iter().copied())
                .map(|n| format!("; did you mean `{n}`?"))
                .unwrap_or_default();
            c.bad(
                format!("plant.params.{key}"),
                format!(
                    "unknown parameter of the {model} plant (it has {}){hint}",
                    names.join(", ")
                ),
            );
            ok = false;
        }
    }
    let mut vals = Vec::with_capacity(names.len());
    for name in names {
        match spec.params.get(*name) {
            Some(x) => ok &= c.positive(&format!("plant.params.{name}"), *x),
            None => {
                c.bad(
                    format!("plant.params.{name}"),
                    format!(
                        "missing: the {model} plant needs {} (all > 0)",
                        names.join(", ")
                    ),
                );
                ok = false;
            }
        }
        vals.push(spec.params.get(*name).copied().unwrap_or(f64::NAN));
    }
    ok.then_some(vals)
}

/// The nominal model of `[model]` (scheme §13): the plant with those
/// parameters in place of its own, if both are valid (`None` without a
/// `[model]`).
pub fn nominal_of(s: &Scenario) -> Option<Box<dyn Plant>> {
    let m = s.model.as_ref()?;
    let mut t = s.clone();
    t.plant
        .params
        .extend(m.params.iter().map(|(k, v)| (k.clone(), *v)));
    build(&t, &mut Checker::default())
}

pub(super) fn build(s: &Scenario, c: &mut Checker) -> Option<Box<dyn Plant>> {
    let spec = &s.plant;
    if spec.model != "expression" {
        for (key, given) in [
            ("states", spec.states.is_some()),
            ("derivatives", spec.derivatives.is_some()),
            ("measurement", spec.measurement.is_some()),
            ("inverse", spec.inverse.is_some()),
        ] {
            if given {
                c.bad(
                    format!("plant.{key}"),
                    format!(
                        "is only used with model = \"expression\" (this plant is \"{}\")",
                        spec.model
                    ),
                );
            }
        }
    }
    match spec.model.as_str() {
        "expression" => {
            let mut ok = true;
            let mut consts = Vec::new();
            for (name, v) in &spec.params {
                ok &= c.finite(&format!("plant.params.{name}"), *v);
                consts.push((name.clone(), *v));
            }
            let (Some(states), Some(derivs)) = (&spec.states, &spec.derivatives) else {
                c.bad(
                    "plant",
                    "model = \"expression\" needs states = [names] and derivatives = [one expression per state]",
                );
                return None;
            };
            if spec.coordinates == Coordinates::Physical && spec.measurement.is_none() {
                c.bad(
                    "plant.coordinates",
                    "\"physical\" needs a measurement map (plant.measurement and plant.inverse); without one the states are the normal form",
                );
                ok = false;
            }
            if spec.measurement.is_some() && spec.coordinates != Coordinates::Physical {
                c.bad(
                    "plant.coordinates",
                    "a measurement map means the states are the plant's own coordinates: set coordinates = \"physical\"",
                );
                ok = false;
            }
            match ExpressionPlant::new(
                states,
                &consts,
                derivs,
                spec.measurement.as_deref(),
                spec.inverse.as_deref(),
            ) {
                Ok(p) if ok => {
                    if spec.z0.len() == p.dim() && spec.z0.iter().all(|v| v.is_finite()) {
                        if let Err(e) = p.check_map_at(&spec.z0) {
                            c.bad(e.key, e.message);
                            return None;
                        }
                    }
                    Some(Box::new(p))
                }
                Ok(_) => None,
                Err(errs) => {
                    for e in errs {
                        c.bad(e.key, e.message);
                    }
                    None
                }
            }
        }
        "flexible-joint" => {
            let v = plant_params(s, "flexible-joint", &["MgL", "I", "J", "k"], c)?;
            let params = FlexibleJoint {
                mgl: v[0],
                i: v[1],
                j: v[2],
                k: v[3],
            };
            Some(Box::new(FlexibleJointPlant::new(
                params,
                spec.coordinates == Coordinates::Physical,
            )))
        }
        "inverted-pendulum" => {
            let v = plant_params(s, "inverted-pendulum", &["g", "mc", "m", "l"], c);
            if spec.coordinates == Coordinates::Physical {
                c.bad(
                    "plant.coordinates",
                    "the inverted-pendulum's state [angle, rate] is already its normal form: use \"normal-form\"",
                );
                return None;
            }
            let v = v?;
            Some(Box::new(InvertedPendulum {
                g: v[0],
                mc: v[1],
                m: v[2],
                l: v[3],
            }))
        }
        other => {
            let hint = nearest(other, PLANT_MODELS.iter().copied())
                .map(|n| format!("; did you mean \"{n}\"?"))
                .unwrap_or_default();
            c.bad(
                "plant.model",
                format!(
                    "unknown plant model \"{other}\" (built-in: {}; Rust users pass their own to Setup::with_plant){hint}",
                    PLANT_MODELS.join(", ")
                ),
            );
            None
        }
    }
}
