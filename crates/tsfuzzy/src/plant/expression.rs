//! Plants written in the scenario file (`model = "expression"`): named
//! states, parameters, one expression per state derivative (`u` is the
//! actuator's output `Phi`), and optionally a measurement map `z = T(x)`
//! with its inverse. Local models come from exact symbolic derivatives.

use super::{LocalModels, Plant};
use crate::expr::{parse, Expr, Names, ParseError, TooLarge};
use tsfuzzy_core::MAX_STATES;

/// A plant given by expressions.
#[derive(Clone, Debug)]
pub struct ExpressionPlant {
    n: usize,
    /// `x_j'` in the variables `[x_1..x_n, u]`.
    f: Vec<Expr>,
    /// `z_j = T_j(x)` in `[x_1..x_n]`, if the states are not the normal form.
    measure: Option<Vec<Expr>>,
    /// `x_j = T^{-1}_j(z)` in `[z_1..z_n]`.
    inverse: Option<Vec<Expr>>,
    /// `z_n' = G(z, u)` in `[z_1..z_n, u]`.
    g: Expr,
    /// `dG/dz_j`.
    dg_dz: Vec<Expr>,
    /// `dG/du`.
    dg_du: Expr,
}

/// Where an expression failed: which list, which entry, what.
#[derive(Clone, Debug, PartialEq)]
pub struct ExpressionError {
    /// The key, e.g. `plant.derivatives[3]`.
    pub key: String,
    /// The problem (with its column).
    pub message: String,
}

fn parse_list(
    key: &str,
    srcs: &[String],
    names: &Names<'_>,
) -> Result<Vec<Expr>, Vec<ExpressionError>> {
    let mut out = Vec::new();
    let mut errs = Vec::new();
    for (i, src) in srcs.iter().enumerate() {
        match parse(src, names) {
            Ok(e) => out.push(e),
            Err(ParseError { pos, message }) => errs.push(ExpressionError {
                key: format!("{key}[{i}]"),
                message: format!("at column {}: {message}", pos + 1),
            }),
        }
    }
    if errs.is_empty() {
        Ok(out)
    } else {
        Err(errs)
    }
}

impl ExpressionPlant {
    /// Builds the plant: `states` names `x`, `params` are constants,
    /// `derivatives[j]` is `x_j'` in the states and `u`; `measurement` (in
    /// the states) and `inverse` (in `z1..zn`) come together or not at all.
    pub fn new(
        states: &[String],
        params: &[(String, f64)],
        derivatives: &[String],
        measurement: Option<&[String]>,
        inverse: Option<&[String]>,
    ) -> Result<ExpressionPlant, Vec<ExpressionError>> {
        let n = states.len();
        let err = |key: &str, message: String| {
            vec![ExpressionError {
                key: key.to_string(),
                message,
            }]
        };
        if n == 0 || n > MAX_STATES {
            return Err(err(
                "plant.states",
                format!("must name 1 to {MAX_STATES} states, got {n}"),
            ));
        }
        check_state_names(states, params)?;
        check_params(params)?;
        if derivatives.len() != n {
            return Err(err(
                "plant.derivatives",
                format!(
                    "must have one expression per state ({n}), got {}",
                    derivatives.len()
                ),
            ));
        }
        let mut vars: Vec<String> = states.to_vec();
        vars.push("u".into());
        // the time, for plants that change or are driven (scheme §13)
        vars.push("t".into());
        let f = parse_list(
            "plant.derivatives",
            derivatives,
            &Names {
                vars: &vars,
                consts: params,
            },
        )?;
        let z_names: Vec<String> = (1..=n).map(|j| format!("z{j}")).collect();
        let inverse_src = inverse;
        let (measure, inverse, g) = match (measurement, inverse) {
            (None, None) => (None, None, f[n - 1].clone()),
            (Some(m), Some(inv)) => {
                if m.len() != n {
                    return Err(err(
                        "plant.measurement",
                        format!("must have {n} expressions, got {}", m.len()),
                    ));
                }
                if inv.len() != n {
                    return Err(err(
                        "plant.inverse",
                        format!("must have {n} expressions, got {}", inv.len()),
                    ));
                }
                let t = parse_list(
                    "plant.measurement",
                    m,
                    &Names {
                        vars: states,
                        consts: params,
                    },
                )?;
                let mut zvars = z_names.clone();
                zvars.push("u".into());
                let ti = parse_list(
                    "plant.inverse",
                    inv,
                    &Names {
                        vars: &zvars,
                        consts: params,
                    },
                )?;
                // z_n' = sum_j dT_n/dx_j f_j(x, u), then x = T^{-1}(z)
                let too = |key: String| move |e: TooLarge| err(&key, e.to_string());
                let mut zn_dot = Expr::Num(0.0);
                for (j, fj) in f.iter().enumerate() {
                    let dt = t[n - 1]
                        .try_diff(j)
                        .map_err(too(format!("plant.measurement[{}]", n - 1)))?;
                    let term = Expr::Mul(Box::new(dt), Box::new(fj.clone()));
                    zn_dot = Expr::Add(Box::new(zn_dot), Box::new(term)).simplify();
                    if zn_dot.height() > crate::expr::MAX_HEIGHT {
                        return Err(err(
                            "plant.measurement",
                            format!(
                                "z{n}' built from it is deeper than {} levels; simplify the map",
                                crate::expr::MAX_HEIGHT
                            ),
                        ));
                    }
                }
                let mut subs: Vec<Option<Expr>> = ti.iter().cloned().map(Some).collect();
                subs.push(None); // u stays u
                subs.push(None); // and t stays t
                let g = zn_dot
                    .try_substitute(&subs)
                    .map_err(too("plant.inverse".into()))?;
                (Some(t), Some(ti), g)
            }
            (Some(_), None) => {
                return Err(err(
                    "plant.inverse",
                    "missing: a measurement map needs its inverse x = T^-1(z), in z1..zn".into(),
                ))
            }
            (None, Some(_)) => {
                return Err(err(
                    "plant.measurement",
                    "missing: an inverse needs the measurement map z = T(x)".into(),
                ))
            }
        };
        // every expression parsed (an unknown name, likely a parameter
        // misspelt, was named there with its suggestion): now a parameter
        // none of them uses is refused
        check_unused(params, derivatives, measurement, inverse_src)?;
        if measure.is_none() {
            // the states are the normal form: a chain of integrators
            for (j, fj) in f.iter().enumerate().take(n - 1) {
                if *fj != Expr::Var(j + 1) {
                    return Err(err(
                        &format!("plant.derivatives[{j}]"),
                        format!(
                            "without a measurement map the states are the normal form, so this must be `{}` (the next state); give plant.measurement and plant.inverse otherwise",
                            states[j + 1]
                        ),
                    ));
                }
            }
        }
        let key_g = if measure.is_some() {
            "plant.measurement".to_string()
        } else {
            format!("plant.derivatives[{}]", n - 1)
        };
        let too_large = |e: TooLarge| err(&key_g, e.to_string());
        let dg_du = g.try_diff(n).map_err(too_large)?;
        if !g.depends_on(n) {
            return Err(err(
                &key_g,
                "does not depend on u: the input must enter z_n' (z_n' = a(z) + b(z) u with b != 0)".into(),
            ));
        }
        if dg_du.depends_on(n) || g.nonlinear_in(n) {
            return Err(err(
                &format!("plant.derivatives[{}]", n - 1),
                "the plant must be affine in u (z_n' = a(z) + b(z) u): u may not appear inside a function or a power".into(),
            ));
        }
        let dg_dz = (0..n)
            .map(|j| g.try_diff(j))
            .collect::<Result<Vec<_>, _>>()
            .map_err(too_large)?;
        let plant = ExpressionPlant {
            n,
            f,
            measure,
            inverse,
            g,
            dg_dz,
            dg_du,
        };
        Ok(plant)
    }

    /// With a measurement map: checks at `z0` that `T(T^-1(z0)) = z0` and
    /// that `T` makes a chain of integrators there (`z_j' = z_{j+1}` for
    /// `j < n`, at `u = 0` and `u = 1`), to a relative `1e-7`.
    pub fn check_map_at(&self, z0: &[f64]) -> Result<(), ExpressionError> {
        let (Some(t), Some(_)) = (&self.measure, &self.inverse) else {
            return Ok(());
        };
        let n = self.n;
        let mut x = vec![0.0; n];
        self.state_from_normal_form(z0, &mut x);
        let mut z = vec![0.0; n];
        self.measure(&x, &mut z);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-7 * (1.0 + a.abs().max(b.abs()));
        if let Some(j) = (0..n).find(|&j| !close(z[j], z0[j])) {
            return Err(ExpressionError {
                key: "plant.inverse".into(),
                message: format!(
                    "is not the inverse of plant.measurement at z0: T(T^-1(z0)) has z{} = {} instead of {}",
                    j + 1,
                    z[j],
                    z0[j]
                ),
            });
        }
        for u in [0.0, 1.0] {
            let mut dx = vec![0.0; n];
            self.derivative(&x, u, &mut dx);
            for j in 0..n - 1 {
                // z_j' = grad T_j . x'
                let mut dzj = 0.0;
                for (k, dxk) in dx.iter().enumerate() {
                    let d = t[j].try_diff(k).map_err(|e| ExpressionError {
                        key: format!("plant.measurement[{j}]"),
                        message: e.to_string(),
                    })?;
                    dzj += d.eval(&x) * dxk;
                }
                if !close(dzj, z[j + 1]) {
                    return Err(ExpressionError {
                        key: format!("plant.measurement[{j}]"),
                        message: format!(
                            "the map must make a chain of integrators, but at z0 (u = {u}) z{}' = {dzj} while z{} = {}",
                            j + 1,
                            j + 2,
                            z[j + 1]
                        ),
                    });
                }
            }
        }
        Ok(())
    }
}

/// `plant.params`: no parameter may be named `u`, `t` or `pi` (the input,
/// the time and the constant would be shadowed) or like a function.
fn check_params(params: &[(String, f64)]) -> Result<(), Vec<ExpressionError>> {
    let mut errs = Vec::new();
    for (name, _) in params {
        let key = format!("plant.params.{name}");
        if ["u", "t", "pi"].contains(&name.as_str()) {
            errs.push(ExpressionError {
                key,
                message: format!(
                    "`{name}` is a reserved name (u is the input, t the time, pi the constant); rename the parameter"
                ),
            });
        } else if crate::expr::is_function(name) {
            errs.push(ExpressionError {
                key,
                message: format!("`{name}` is a function's name; rename the parameter"),
            });
        }
    }
    if errs.is_empty() {
        Ok(())
    } else {
        Err(errs)
    }
}

/// `plant.params`, once every expression has parsed: each parameter must
/// be used by one of them (an unused one is a typo, or a sweep axis that
/// changes nothing). Asked after the parses, so that a misspelt name (`gg`
/// for `g`) is named by its expression, with the suggestion, rather than
/// hidden behind "`g` is not used".
fn check_unused(
    params: &[(String, f64)],
    derivatives: &[String],
    measurement: Option<&[String]>,
    inverse: Option<&[String]>,
) -> Result<(), Vec<ExpressionError>> {
    // (every expression lexes here: each has parsed)
    let used: Vec<String> = derivatives
        .iter()
        .chain(measurement.unwrap_or_default())
        .chain(inverse.unwrap_or_default())
        .filter_map(|src| crate::expr::identifiers(src))
        .flatten()
        .collect();
    let errs: Vec<ExpressionError> = params
        .iter()
        .filter(|(name, _)| !used.iter().any(|u| u == name))
        .map(|(name, _)| ExpressionError {
            key: format!("plant.params.{name}"),
            message: "is not used by any of plant.derivatives, plant.measurement or plant.inverse; remove it (or use it)".into(),
        })
        .collect();
    if errs.is_empty() {
        Ok(())
    } else {
        Err(errs)
    }
}

/// `plant.states`: names (letters, digits, `_`), each used once and none
/// of them `u`, `t`, `pi` or a parameter.
fn check_state_names(
    states: &[String],
    params: &[(String, f64)],
) -> Result<(), Vec<ExpressionError>> {
    let err = |key: &str, message: String| {
        vec![ExpressionError {
            key: key.to_string(),
            message,
        }]
    };
    let mut seen: Vec<&str> = Vec::new();
    for (i, s) in states.iter().enumerate() {
        let ok_name = s
            .chars()
            .next()
            .is_some_and(|c| c.is_alphabetic() || c == '_')
            && s.chars().all(|c| c.is_alphanumeric() || c == '_');
        if !ok_name {
            return Err(err(
                &format!("plant.states[{i}]"),
                format!("`{s}` is not a name (letters, digits, _)"),
            ));
        }
        if seen.contains(&s.as_str())
            || s == "u"
            || s == "t"
            || s == "pi"
            || params.iter().any(|(p, _)| p == s)
        {
            return Err(err(
                &format!("plant.states[{i}]"),
                format!("`{s}` is used twice (states, parameters, u, t and pi must all differ)"),
            ));
        }
        seen.push(s);
    }
    Ok(())
}

/// `[v..., u, t]` on the stack (no allocation per call).
fn with_u(v: &[f64], u: f64, t: f64) -> ([f64; MAX_STATES + 2], usize) {
    let mut buf = [0.0; MAX_STATES + 2];
    let n = v.len().min(MAX_STATES);
    buf[..n].copy_from_slice(&v[..n]);
    buf[n] = u;
    buf[n + 1] = t;
    (buf, n + 2)
}

impl Plant for ExpressionPlant {
    fn name(&self) -> &str {
        "expression"
    }
    fn dim(&self) -> usize {
        self.n
    }
    fn derivative(&self, x: &[f64], phi: f64, dx: &mut [f64]) {
        self.derivative_at(0.0, x, phi, dx);
    }
    fn derivative_at(&self, t: f64, x: &[f64], phi: f64, dx: &mut [f64]) {
        let (vars, len) = with_u(x, phi, t);
        for (d, e) in dx.iter_mut().zip(&self.f) {
            *d = e.eval(&vars[..len]);
        }
    }
    fn measure(&self, x: &[f64], z: &mut [f64]) {
        match &self.measure {
            Some(t) => {
                for (zj, e) in z.iter_mut().zip(t) {
                    *zj = e.eval(x);
                }
            }
            None => z.copy_from_slice(x),
        }
    }
    fn state_from_normal_form(&self, z: &[f64], x: &mut [f64]) {
        match &self.inverse {
            Some(ti) => {
                let (vars, len) = with_u(z, 0.0, 0.0);
                for (xj, e) in x.iter_mut().zip(ti) {
                    *xj = e.eval(&vars[..len]);
                }
            }
            None => x.copy_from_slice(z),
        }
    }
    fn has_own_coordinates(&self) -> bool {
        self.measure.is_some()
    }
    /// At `t = 0` for a plant whose derivatives use `t` (the design's view).
    fn normal_form_affine(&self, z: &[f64]) -> Option<(f64, f64)> {
        let (vars, len) = with_u(z, 0.0, 0.0);
        Some((self.g.eval(&vars[..len]), self.dg_du.eval(&vars[..len])))
    }
    fn local_models(&self) -> Option<&dyn LocalModels> {
        Some(self)
    }
}

impl LocalModels for ExpressionPlant {
    /// `a_i = dG/dz` and `b_i = dG/du` at `(z, u = 0)`: the derivatives of
    /// the last normal-form row with respect to the states and to `u`.
    /// At `t = 0` for a plant whose derivatives use `t`.
    fn linearize(&self, z: &[f64], a_row: &mut [f64]) -> f64 {
        let (vars, len) = with_u(z, 0.0, 0.0);
        for (a, e) in a_row.iter_mut().zip(&self.dg_dz) {
            *a = e.eval(&vars[..len]);
        }
        self.dg_du.eval(&vars[..len])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::FlexibleJoint;

    fn s(v: &[&str]) -> Vec<String> {
        v.iter().map(|x| x.to_string()).collect()
    }

    fn params() -> Vec<(String, f64)> {
        vec![
            ("MgL".into(), 5.0),
            ("I".into(), 1.0),
            ("J".into(), 1.0),
            ("k".into(), 40.0),
        ]
    }

    #[test]
    fn the_flexible_joint_as_expressions_matches_the_built_in_model() {
        let normal = ExpressionPlant::new(
            &s(&["z1", "z2", "z3", "z4"]),
            &params(),
            &s(&[
                "z2",
                "z3",
                "z4",
                "(MgL/I)*sin(z1)*(z2^2 - k/J) - z3*(k/I + k/J + (MgL/I)*cos(z1)) + k/(I*J)*u",
            ]),
            None,
            None,
        )
        .unwrap();
        // physical coordinates, with T and its inverse
        let physical = ExpressionPlant::new(
            &s(&["q1", "w1", "q2", "w2"]),
            &params(),
            &s(&[
                "w1",
                "-(MgL/I)*sin(q1) - (k/I)*(q1 - q2)",
                "w2",
                "(k/J)*(q1 - q2) + u/J",
            ]),
            Some(&s(&[
                "q1",
                "w1",
                "-(MgL/I)*sin(q1) - (k/I)*(q1 - q2)",
                "-(MgL/I)*cos(q1)*w1 - (k/I)*(w1 - w2)",
            ])),
            Some(&s(&[
                "z1",
                "z2",
                "z1 + (I/k)*(z3 + (MgL/I)*sin(z1))",
                "z2 + (I/k)*(z4 + (MgL/I)*cos(z1)*z2)",
            ])),
        )
        .unwrap();
        let fj = FlexibleJoint::PAPER;
        for z in [
            [0.6, 0.6, 0.6, 0.0],
            [-2.0, 1.5, -3.0, 4.0],
            [3.1, 0.0, 0.0, 0.0],
        ] {
            let (mut g1, mut g2, mut g3) = ([0.0; 4], [0.0; 4], [0.0; 4]);
            let b1 = fj.linearize(&z, &mut g1);
            let b2 = normal.linearize(&z, &mut g2);
            let b3 = physical.linearize(&z, &mut g3);
            for j in 0..4 {
                assert!(
                    (g1[j] - g2[j]).abs() < 1e-12 && (g1[j] - g3[j]).abs() < 1e-9,
                    "{z:?}: {g1:?} {g2:?} {g3:?}"
                );
            }
            assert!((b1 - b2).abs() < 1e-12 && (b1 - b3).abs() < 1e-9);
            let (a, b) = physical.normal_form_affine(&z).unwrap();
            assert!((a - fj.a(&z)).abs() < 1e-9 && (b - 40.0).abs() < 1e-12);
        }
    }

    #[test]
    fn expression_errors_name_the_key_and_column() {
        let e = ExpressionPlant::new(&s(&["x"]), &[], &s(&["x + kk*u"]), None, None).unwrap_err();
        assert_eq!(e[0].key, "plant.derivatives[0]");
        assert!(
            e[0].message.contains("column 5") && e[0].message.contains("unknown name `kk`"),
            "{:?}",
            e
        );
        let e = ExpressionPlant::new(&s(&["x", "y"]), &[], &s(&["y"]), None, None).unwrap_err();
        assert!(
            e[0].key == "plant.derivatives" && e[0].message.contains("one expression per state")
        );
        let e =
            ExpressionPlant::new(&s(&["x", "x"]), &[], &s(&["x", "x"]), None, None).unwrap_err();
        assert_eq!(e[0].key, "plant.states[1]");
        let e =
            ExpressionPlant::new(&s(&["x"]), &[], &s(&["u"]), Some(&s(&["x"])), None).unwrap_err();
        assert_eq!(e[0].key, "plant.inverse");
        let e = ExpressionPlant::new(&s(&["x"]), &[], &s(&["sin(x"]), None, None).unwrap_err();
        assert!(e[0].message.contains("expected `)`"), "{:?}", e);
    }

    #[test]
    fn a_character_the_language_lacks_is_named_even_with_parameters() {
        // every parameter is used, but one expression does not lex: its
        // error is the one reported, not "k is not used"
        let p = [("k".to_string(), 2.0)];
        let e = ExpressionPlant::new(&s(&["x"]), &p, &s(&["k*x + u $"]), None, None).unwrap_err();
        assert_eq!(e.len(), 1, "{e:?}");
        assert_eq!(e[0].key, "plant.derivatives[0]");
        assert!(e[0].message.contains("unexpected character `$`"), "{e:?}");
        // a parameter no expression uses is still refused where all lex
        let p = [("k".to_string(), 2.0), ("kk".to_string(), 1.0)];
        let e = ExpressionPlant::new(&s(&["x"]), &p, &s(&["k*x + u"]), None, None).unwrap_err();
        assert_eq!(e[0].key, "plant.params.kk");
        assert!(e[0].message.contains("is not used"), "{e:?}");
    }

    #[test]
    fn a_misspelt_parameter_is_named_not_the_one_it_leaves_unused() {
        // `gg` for `g`: the parse names it and suggests `g`; "g is not
        // used" would send the user the wrong way
        let p = [("g".to_string(), 9.8), ("l".to_string(), 1.0)];
        let states = s(&["theta", "omega"]);
        let f = s(&["omega", "(gg/l)*sin(theta) + u"]);
        let e = ExpressionPlant::new(&states, &p, &f, None, None).unwrap_err();
        assert_eq!(e.len(), 1, "{e:?}");
        assert_eq!(e[0].key, "plant.derivatives[1]");
        assert!(
            e[0].message.contains("unknown name `gg`") && e[0].message.contains("did you mean `g`"),
            "{e:?}"
        );
        // the same where the unknown name is a function's (`ln` without
        // its parentheses): the parse names it, not "l is not used"
        let f = s(&["omega", "(g/ln)*sin(theta) + u"]);
        let e = ExpressionPlant::new(&states, &p, &f, None, None).unwrap_err();
        assert!(
            e.len() == 1
                && e[0].key == "plant.derivatives[1]"
                && !e[0].message.contains("not used"),
            "{e:?}"
        );
        // an unused parameter beside an inverse (whose names are z1..zn)
        // is still named
        let p = [("k".to_string(), 2.0), ("c".to_string(), 1.0)];
        let e = ExpressionPlant::new(
            &s(&["x"]),
            &p,
            &s(&["k*x + u"]),
            Some(&s(&["x"])),
            Some(&s(&["z1"])),
        )
        .unwrap_err();
        assert_eq!(e[0].key, "plant.params.c", "{e:?}");
    }
}
