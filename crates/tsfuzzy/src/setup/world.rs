//! The plant as it really is (scheme §13): `[model]` (the nominal model the
//! design uses), `plant.changes`, `deadzone.u_max`, `[disturbance]` and
//! `[noise]`. Without any of them the world is the paper's: the design
//! knows the plant, which receives exactly `Phi(u)`.

use super::checker::Checker;
use crate::noise::Noise;
use crate::plant::Plant;
use crate::reference::Reference;
use crate::scenario::{Gains, Scenario};
use std::collections::BTreeMap;

/// The uncertain world, as far as it is valid.
#[derive(Default)]
pub(super) struct World {
    /// The nominal model, when `[model]` differs from the plant.
    pub(super) nominal: Option<Box<dyn Plant>>,
    /// The plant from each change time on (increasing times).
    pub(super) changes: Vec<(f64, Box<dyn Plant>)>,
    /// Saturation of the command.
    pub(super) u_max: Option<f64>,
    /// `d(t)`.
    pub(super) disturbance: Option<Reference>,
    /// Measurement noise.
    pub(super) noise: Option<Noise>,
}

/// The plant of `sc` with the parameters `in_force` updated by `params`
/// (whose names must be the plant's), problems reported under `key`
/// (`model.params`, `plant.changes[i].params`).
fn plant_with(
    sc: &Scenario,
    in_force: &BTreeMap<String, f64>,
    params: &BTreeMap<String, f64>,
    key: &str,
    c: &mut Checker,
) -> Option<Box<dyn Plant>> {
    let mut ok = true;
    for name in params.keys() {
        if !in_force.contains_key(name) {
            let known: Vec<&str> = in_force.keys().map(String::as_str).collect();
            c.bad(
                format!("{key}.{name}"),
                format!(
                    "the plant has no parameter `{name}` (it has {})",
                    known.join(", ")
                ),
            );
            ok = false;
        }
    }
    if !ok {
        return None;
    }
    let mut s = sc.clone();
    s.plant.params = in_force.clone();
    s.plant
        .params
        .extend(params.iter().map(|(k, v)| (k.clone(), *v)));
    let mut inner = Checker::default();
    let plant = super::plant::build(&s, &mut inner);
    for i in inner.issues {
        let k = i.key.replacen("plant.params", key, 1);
        c.bad(k, i.message);
    }
    plant
}

/// Checks the scheme §13 keys. `own_plant` is true for a caller's plant,
/// which has no parameters the scenario could change.
pub(super) fn check(sc: &Scenario, n: usize, own_plant: bool, c: &mut Checker) -> World {
    let mut w = World::default();
    let base = &sc.plant.params;
    if own_plant && (sc.model.is_some() || !sc.plant.changes.is_empty()) {
        let key = if sc.model.is_some() {
            "model"
        } else {
            "plant.changes"
        };
        c.bad(
            key,
            "needs a built-in or expression plant (a plant given in Rust has no parameters to change)",
        );
    } else {
        if let Some(m) = &sc.model {
            w.nominal = plant_with(sc, base, &m.params, "model.params", c);
        }
        let mut params = base.clone();
        let mut last = f64::NEG_INFINITY;
        for (i, ch) in sc.plant.changes.iter().enumerate() {
            let key = format!("plant.changes[{i}]");
            let d = sc.simulation.duration;
            if !(ch.t >= 0.0 && ch.t <= d) {
                c.bad(
                    format!("{key}.t"),
                    format!("must lie in [0, simulation.duration = {d}], got {}", ch.t),
                );
            } else if ch.t <= last {
                c.bad(
                    format!("{key}.t"),
                    format!("change times must increase, but {} follows {last}", ch.t),
                );
            }
            last = last.max(ch.t);
            // a change holds until the next one changes it again; one that
            // is refused leaves the parameters as they were (its problems
            // are reported once, under its own key)
            if let Some(p) = plant_with(sc, &params, &ch.params, &format!("{key}.params"), c) {
                params.extend(ch.params.iter().map(|(k, v)| (k.clone(), *v)));
                w.changes.push((ch.t, p));
            }
        }
    }
    if let Some(u) = sc.deadzone.u_max {
        if !(u.is_finite() && u > 0.0) {
            c.bad(
                "deadzone.u_max",
                format!("must be a finite number > 0, got {u}"),
            );
        } else {
            w.u_max = Some(u);
        }
    }
    if let Some(spec) = &sc.disturbance {
        match Reference::in_section(spec, 0, "disturbance") {
            Ok(d) => w.disturbance = Some(d),
            Err(issues) => c.issues.extend(issues),
        }
    }
    if let Some(ns) = &sc.noise {
        let std = match &ns.std {
            Gains::All(x) => Some(vec![*x; n]),
            Gains::PerRule(v) if v.len() == n => Some(v.clone()),
            Gains::PerRule(v) => {
                c.bad(
                    "noise.std",
                    format!(
                        "must be one number or {n} numbers (one per state), got {}",
                        v.len()
                    ),
                );
                None
            }
        };
        if let Some(std) = std {
            let mut ok = true;
            for (j, s) in std.iter().enumerate() {
                if !(s.is_finite() && *s >= 0.0) {
                    let key = match &ns.std {
                        Gains::All(_) => "noise.std".to_string(),
                        Gains::PerRule(_) => format!("noise.std[{j}]"),
                    };
                    c.bad(key, format!("must be a finite number >= 0, got {s}"));
                    ok = false;
                    break;
                }
            }
            if ok {
                w.noise = Some(Noise { std, seed: ns.seed });
            }
        }
    }
    w
}
