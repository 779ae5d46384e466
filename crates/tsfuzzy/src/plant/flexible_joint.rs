//! The single-link flexible-joint manipulator (scheme §1; paper eq. 15, 16).

use super::{LocalModels, Plant};

/// Physical parameters of the flexible joint (all > 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlexibleJoint {
    /// Link mass times gravity times distance to the centre of mass.
    pub mgl: f64,
    /// Link inertia.
    pub i: f64,
    /// Rotor inertia.
    pub j: f64,
    /// Joint stiffness.
    pub k: f64,
}

impl FlexibleJoint {
    /// The parameters assumed for the paper scenario (scheme §9):
    /// `MgL = 5, I = 1, J = 1, k = 40`.
    pub const PAPER: FlexibleJoint = FlexibleJoint {
        mgl: 5.0,
        i: 1.0,
        j: 1.0,
        k: 40.0,
    };

    /// The ratios every equation uses, divided out once.
    fn coefficients(&self) -> Coefficients {
        Coefficients {
            g: self.mgl / self.i,
            ki: self.k / self.i,
            kj: self.k / self.j,
            j: self.j,
            b: self.k / (self.i * self.j),
            ik: self.i / self.k,
        }
    }

    /// Eq. 15 with the `k/J` fix of scheme §9: `x = [q1, q1', q2, q2']`.
    pub fn physical_derivative(&self, x: &[f64], phi: f64, dx: &mut [f64]) {
        self.coefficients().physical_derivative(x, phi, dx)
    }

    /// `a(z)` of eq. 16 as derived again in scheme §1.
    pub fn a(&self, z: &[f64]) -> f64 {
        self.coefficients().a(z)
    }

    /// `b = k / (I J)`.
    pub fn b(&self) -> f64 {
        self.coefficients().b
    }

    /// The normal form (eq. 16): a chain of integrators ending in
    /// `z4' = a(z) + b Phi`.
    pub fn normal_form_derivative(&self, z: &[f64], phi: f64, dz: &mut [f64]) {
        self.coefficients().normal_form_derivative(z, phi, dz)
    }

    /// The analytic gradient of `a(z)` (scheme §1).
    pub fn grad_a(&self, z: &[f64], out: &mut [f64]) {
        let c = self.coefficients();
        let (s, co) = (z[0].sin(), z[0].cos());
        out[0] = c.g * (co * (z[1] * z[1] - c.kj) + s * z[2]);
        out[1] = 2.0 * c.g * z[1] * s;
        out[2] = -(c.ki + c.kj + c.g * co);
        out[3] = 0.0;
    }

    /// `z = T(x)` (scheme §1).
    pub fn to_normal_form(&self, x: &[f64], z: &mut [f64]) {
        self.coefficients().t(x, z)
    }

    /// `x = T^{-1}(z)` (scheme §1).
    pub fn from_normal_form(&self, z: &[f64], x: &mut [f64]) {
        self.coefficients().t_inv(z, x)
    }
}

/// `MgL/I`, `k/I`, `k/J`, `J`, `b = k/(IJ)` and `I/k`, so that the per-stage
/// equations divide only where the printed ones must (`Phi / J`).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Coefficients {
    g: f64,
    ki: f64,
    kj: f64,
    j: f64,
    b: f64,
    ik: f64,
}

impl Coefficients {
    #[inline(always)]
    fn physical_derivative(&self, x: &[f64], phi: f64, dx: &mut [f64]) {
        let (x1, x2, x3, x4) = (x[0], x[1], x[2], x[3]);
        dx[0] = x2;
        dx[1] = -self.g * x1.sin() - self.ki * (x1 - x3);
        dx[2] = x4;
        dx[3] = self.kj * (x1 - x3) + phi / self.j;
    }

    #[inline(always)]
    fn a(&self, z: &[f64]) -> f64 {
        self.g * z[0].sin() * (z[1] * z[1] - self.kj)
            - z[2] * (self.ki + self.kj + self.g * z[0].cos())
    }

    #[inline(always)]
    fn normal_form_derivative(&self, z: &[f64], phi: f64, dz: &mut [f64]) {
        dz[0] = z[1];
        dz[1] = z[2];
        dz[2] = z[3];
        dz[3] = self.a(z) + self.b * phi;
    }

    #[inline(always)]
    fn t(&self, x: &[f64], z: &mut [f64]) {
        z[0] = x[0];
        z[1] = x[1];
        z[2] = -self.g * x[0].sin() - self.ki * (x[0] - x[2]);
        z[3] = -self.g * x[0].cos() * x[1] - self.ki * (x[1] - x[3]);
    }

    fn t_inv(&self, z: &[f64], x: &mut [f64]) {
        x[0] = z[0];
        x[1] = z[1];
        x[2] = z[0] + self.ik * (z[2] + self.g * z[0].sin());
        x[3] = z[1] + self.ik * (z[3] + self.g * z[0].cos() * z[1]);
    }
}

/// The plant's equations for `L` runs side by side (one number per lane),
/// for the batched runs of `sim/lanes/`: the same operations in the same
/// order as [`Coefficients`]' scalar methods, lane by lane (the batched
/// runs' tests compare them number for number).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(crate) struct Lanes<const L: usize> {
    g: [f64; L],
    ki: [f64; L],
    kj: [f64; L],
    j: [f64; L],
    b: [f64; L],
    physical: bool,
}

impl<const L: usize> Lanes<L> {
    /// Lanes with the paper's plant until [`Lanes::set`].
    pub(crate) fn new(physical: bool) -> Self {
        let c = FlexibleJoint::PAPER.coefficients();
        Lanes {
            g: [c.g; L],
            ki: [c.ki; L],
            kj: [c.kj; L],
            j: [c.j; L],
            b: [c.b; L],
            physical,
        }
    }

    /// Lane `l` runs `plant` (whose coordinates must be the lanes').
    pub(crate) fn set(&mut self, l: usize, plant: &FlexibleJointPlant) -> bool {
        let c = plant.c;
        let (Some(g), Some(ki), Some(kj), Some(j), Some(b)) = (
            self.g.get_mut(l),
            self.ki.get_mut(l),
            self.kj.get_mut(l),
            self.j.get_mut(l),
            self.b.get_mut(l),
        ) else {
            return false;
        };
        (*g, *ki, *kj, *j, *b) = (c.g, c.ki, c.kj, c.j, c.b);
        plant.physical == self.physical
    }

    /// Lane `to` takes lane `from`'s plant.
    pub(crate) fn copy_lane(&mut self, from: usize, to: usize) {
        for v in [
            &mut self.g,
            &mut self.ki,
            &mut self.kj,
            &mut self.j,
            &mut self.b,
        ] {
            if let Some(&f) = v.get(from) {
                if let Some(t) = v.get_mut(to) {
                    *t = f;
                }
            }
        }
    }

    /// The lanes' `MgL/I` ([`Coefficients`]; the others likewise).
    pub(crate) fn g(&self) -> &[f64; L] {
        &self.g
    }
    pub(crate) fn ki(&self) -> &[f64; L] {
        &self.ki
    }
    pub(crate) fn kj(&self) -> &[f64; L] {
        &self.kj
    }
    pub(crate) fn j(&self) -> &[f64; L] {
        &self.j
    }
    pub(crate) fn b(&self) -> &[f64; L] {
        &self.b
    }
    pub(crate) fn physical(&self) -> bool {
        self.physical
    }
}

impl LocalModels for FlexibleJoint {
    fn linearize(&self, z: &[f64], a_row: &mut [f64]) -> f64 {
        self.grad_a(z, a_row);
        self.b()
    }
}

/// The flexible joint as a [`Plant`], integrated either in normal form or
/// in its physical coordinates (eq. 15) and measured through `T`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlexibleJointPlant {
    params: FlexibleJoint,
    physical: bool,
    c: Coefficients,
}

impl FlexibleJointPlant {
    /// The plant with `params`, integrated in physical coordinates (eq. 15)
    /// when `physical`, else in normal form (eq. 16).
    pub fn new(params: FlexibleJoint, physical: bool) -> FlexibleJointPlant {
        FlexibleJointPlant {
            params,
            physical,
            c: params.coefficients(),
        }
    }

    /// The parameters.
    pub fn params(&self) -> FlexibleJoint {
        self.params
    }
}

/// The flexible joint is affine in `Phi`: `z4' = a(z) + b Phi` (normal
/// form) and `x4' = k/J (x1 - x3) + Phi / J` (physical), each the sum of
/// its input-free term and its `Phi` term, in that order.
impl super::SplitPlant for FlexibleJointPlant {
    #[inline(always)]
    fn input_free(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        let c = &self.c;
        if self.physical {
            let (x1, x2, x3, x4) = (x[0], x[1], x[2], x[3]);
            dx[0] = x2;
            dx[1] = -c.g * x1.sin() - c.ki * (x1 - x3);
            dx[2] = x4;
            dx[3] = c.kj * (x1 - x3);
        } else {
            dx[0] = x[1];
            dx[1] = x[2];
            dx[2] = x[3];
            dx[3] = c.a(x);
        }
    }

    #[inline(always)]
    fn with_input(&self, _t: f64, _x: &[f64], phi: f64, dx: &mut [f64]) {
        if self.physical {
            dx[3] += phi / self.c.j;
        } else {
            dx[3] += self.c.b * phi;
        }
    }
}

impl Plant for FlexibleJointPlant {
    fn name(&self) -> &str {
        "flexible-joint"
    }
    fn dim(&self) -> usize {
        4
    }
    #[inline(always)]
    fn derivative(&self, x: &[f64], phi: f64, dx: &mut [f64]) {
        if self.physical {
            self.c.physical_derivative(x, phi, dx)
        } else {
            self.c.normal_form_derivative(x, phi, dx)
        }
    }
    #[inline(always)]
    fn derivative_at(&self, _t: f64, x: &[f64], phi: f64, dx: &mut [f64]) {
        self.derivative(x, phi, dx)
    }
    #[inline(always)]
    fn measure(&self, x: &[f64], z: &mut [f64]) {
        if self.physical {
            self.c.t(x, z)
        } else {
            z.copy_from_slice(x)
        }
    }
    fn state_from_normal_form(&self, z: &[f64], x: &mut [f64]) {
        if self.physical {
            self.c.t_inv(z, x)
        } else {
            x.copy_from_slice(z)
        }
    }
    fn has_own_coordinates(&self) -> bool {
        self.physical
    }
    fn normal_form_affine(&self, z: &[f64]) -> Option<(f64, f64)> {
        Some((self.c.a(z), self.c.b))
    }
    fn local_models(&self) -> Option<&dyn LocalModels> {
        Some(&self.params)
    }
    fn builtin(&self) -> Option<super::Builtin<'_>> {
        Some(super::Builtin::FlexibleJoint(self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: FlexibleJoint = FlexibleJoint {
        mgl: 3.7,
        i: 1.3,
        j: 0.7,
        k: 25.0,
    };

    #[test]
    fn t_and_its_inverse_round_trip() {
        let x = [0.4, -1.1, 0.9, 2.5];
        let (mut z, mut back) = ([0.0; 4], [0.0; 4]);
        P.to_normal_form(&x, &mut z);
        P.from_normal_form(&z, &mut back);
        for (a, b) in x.iter().zip(&back) {
            assert!((a - b).abs() < 1e-13);
        }
    }

    #[test]
    fn normal_form_is_the_chain_rule_of_t() {
        // d/dt T(x) = J_T(x) f(x, Phi) must equal the normal form at z = T(x)
        let x = [0.7, 0.3, -0.2, 1.4];
        let phi = 0.8;
        let mut fx = [0.0; 4];
        P.physical_derivative(&x, phi, &mut fx);
        let eps = 1e-6;
        let mut dz_fd = [0.0; 4];
        let (mut zp, mut zm, mut xp, mut xm) = ([0.0; 4], [0.0; 4], x, x);
        for i in 0..4 {
            xp[i] = x[i] + eps * fx[i];
            xm[i] = x[i] - eps * fx[i];
        }
        P.to_normal_form(&xp, &mut zp);
        P.to_normal_form(&xm, &mut zm);
        for i in 0..4 {
            dz_fd[i] = (zp[i] - zm[i]) / (2.0 * eps);
        }
        let mut z = [0.0; 4];
        P.to_normal_form(&x, &mut z);
        let mut dz = [0.0; 4];
        P.normal_form_derivative(&z, phi, &mut dz);
        for i in 0..4 {
            assert!(
                (dz[i] - dz_fd[i]).abs() < 1e-6,
                "component {i}: {} vs {}",
                dz[i],
                dz_fd[i]
            );
        }
    }

    #[test]
    fn gradient_agrees_with_finite_differences() {
        for z in [
            [0.6, 0.6, 0.6, 0.0],
            [-2.0, 1.5, -3.0, 4.0],
            [3.1, -3.1, 0.2, -0.5],
        ] {
            let mut g = [0.0; 4];
            P.grad_a(&z, &mut g);
            for j in 0..4 {
                let h = 1e-5;
                let (mut zp, mut zm) = (z, z);
                zp[j] += h;
                zm[j] -= h;
                let fd = (P.a(&zp) - P.a(&zm)) / (2.0 * h);
                assert!(
                    (g[j] - fd).abs() < 1e-7 * (1.0 + fd.abs()),
                    "da/dz{}: {} vs {fd}",
                    j + 1,
                    g[j]
                );
            }
        }
    }

    #[test]
    fn spec_linearized_models() {
        use std::f64::consts::PI;
        let p = FlexibleJoint::PAPER;
        let c = 5.0 * (PI * PI - 40.0);
        let cases = [
            ([-PI, -PI], [-c, 0.0, -75.0, 0.0]),
            ([-PI, 0.0], [200.0, 0.0, -75.0, 0.0]),
            ([0.0, -PI], [c, 0.0, -85.0, 0.0]),
            ([0.0, 0.0], [-200.0, 0.0, -85.0, 0.0]),
            ([PI, PI], [-c, 0.0, -75.0, 0.0]),
        ];
        for (centre, want) in cases {
            let mut a = [0.0; 4];
            let b = p.linearize(&[centre[0], centre[1], 0.0, 0.0], &mut a);
            assert_eq!(b, 40.0);
            for (g, w) in a.iter().zip(want) {
                assert!((g - w).abs() < 1e-9, "{centre:?}: {a:?} vs {want:?}");
            }
        }
    }
}
