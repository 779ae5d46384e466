//! `[deadzone]` and `[controller.deadzone]`: the actuator's dead-zone and
//! the controller's model of it (scheme §2, eq. 3 to 6).

use super::checker::Checker;
use crate::scenario::{DeadZoneBounds, DeadZoneSpec, Scenario};
use tsfuzzy_core::DeadZone;

/// The true dead-zone and the controller's model, as far as they are valid.
pub(super) struct DeadZones {
    pub(super) truth: Option<DeadZone>,
    pub(super) model: Option<DeadZone>,
}

/// Checks `[deadzone]` (with its bounds) and `[controller.deadzone]`, and
/// fills in the model (the truth when not given).
pub(super) fn check(sc: &mut Scenario, c: &mut Checker) -> DeadZones {
    let truth = c.deadzone("deadzone", &sc.deadzone.model());
    if let (Some(b), Some(t)) = (&sc.deadzone.bounds, truth) {
        c.bounds(b, &t);
    }
    // a model not given is the truth's: its problems are `[deadzone]`'s,
    // already named (not again under a key the file does not have)
    let model = match sc.controller.deadzone {
        Some(spec) => c.deadzone("controller.deadzone", &spec),
        None => truth,
    };
    sc.controller.deadzone = Some(sc.controller.deadzone.unwrap_or(sc.deadzone.model()));
    DeadZones { truth, model }
}

impl Checker {
    pub(super) fn bounds(&mut self, b: &DeadZoneBounds, t: &DeadZone) {
        let key = "deadzone.bounds";
        let pairs = [
            ("m", t.m, b.m_min, b.m_max),
            ("br", t.br, b.br_min, b.br_max),
            ("bl", t.bl, b.bl_min, b.bl_max),
        ];
        for (name, v, lo, hi) in pairs {
            for (side, x) in [("min", lo), ("max", hi)] {
                if let Some(x) = x {
                    self.finite(&format!("{key}.{name}_{side}"), x);
                }
            }
            if let (Some(lo), Some(hi)) = (lo, hi) {
                if lo > hi {
                    self.bad(
                        format!("{key}.{name}_min"),
                        format!("must be <= {name}_max ({hi}), got {lo}"),
                    );
                }
            }
            if lo.is_some_and(|lo| v < lo) || hi.is_some_and(|hi| v > hi) {
                self.bad(
                    format!("deadzone.{name}"),
                    format!(
                        "{v} lies outside deadzone.bounds [{}, {}]: the bounds must contain the true value",
                        lo.map_or("-inf".into(), |x| x.to_string()),
                        hi.map_or("inf".into(), |x| x.to_string())
                    ),
                );
            }
        }
    }
    pub(super) fn deadzone(&mut self, key: &str, d: &DeadZoneSpec) -> Option<DeadZone> {
        let mut ok = self.positive(&format!("{key}.m"), d.m);
        ok &= self.finite(&format!("{key}.br"), d.br);
        ok &= self.finite(&format!("{key}.bl"), d.bl);
        if !ok {
            return None;
        }
        if d.br < 0.0 {
            self.bad(format!("{key}.br"), format!("must be >= 0, got {}", d.br));
            ok = false;
        }
        if d.bl > 0.0 {
            self.bad(format!("{key}.bl"), format!("must be <= 0, got {}", d.bl));
            ok = false;
        }
        if ok && d.bl >= d.br && !(d.bl == 0.0 && d.br == 0.0) {
            self.bad(
                key,
                format!("needs bl < br, got bl = {} and br = {}", d.bl, d.br),
            );
            ok = false;
        }
        if !ok {
            return None;
        }
        DeadZone::new(d.m, d.br, d.bl).ok()
    }
}
