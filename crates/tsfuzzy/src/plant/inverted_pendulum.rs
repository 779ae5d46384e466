//! The inverted pendulum on a cart, the classic fuzzy-control benchmark
//! (e.g. Wang, "Adaptive Fuzzy Systems and Control", 1994; Slotine & Li,
//! "Applied Nonlinear Control", 1991), as in the paper's abstract. State
//! `z = [angle, rate]` (normal form), input the force on the cart:
//!
//! ```text
//! z1' = z2
//! z2' = a(z) + b(z) Phi,
//! a(z) = (g sin z1 - m l z2^2 cos z1 sin z1 / (mc + m)) / (l (4/3 - m cos^2 z1 / (mc + m)))
//! b(z) = (cos z1 / (mc + m)) / (l (4/3 - m cos^2 z1 / (mc + m)))
//! ```
//!
//! with `g` gravity, `mc` the cart's mass, `m` the pole's mass and `l` the
//! half-length of the pole. The input gain depends on the state, so the
//! rules' `b_i` differ.

use super::{LocalModels, Plant};

/// The pendulum's parameters (all > 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InvertedPendulum {
    /// Gravity.
    pub g: f64,
    /// Cart mass.
    pub mc: f64,
    /// Pole mass.
    pub m: f64,
    /// Half-length of the pole.
    pub l: f64,
}

impl InvertedPendulum {
    /// The usual benchmark values: `g = 9.8, mc = 1, m = 0.1, l = 0.5`.
    pub const CLASSIC: InvertedPendulum = InvertedPendulum {
        g: 9.8,
        mc: 1.0,
        m: 0.1,
        l: 0.5,
    };

    fn total(&self) -> f64 {
        self.mc + self.m
    }

    /// The denominator `l (4/3 - m cos^2 z1 / (mc + m))`.
    fn den(&self, z1: f64) -> f64 {
        let c = z1.cos();
        self.l * (4.0 / 3.0 - self.m * c * c / self.total())
    }

    /// `a(z)`.
    #[inline(always)]
    pub fn a(&self, z: &[f64]) -> f64 {
        let (s, c) = (z[0].sin(), z[0].cos());
        (self.g * s - self.m * self.l * z[1] * z[1] * c * s / self.total()) / self.den(z[0])
    }

    /// `b(z)`.
    #[inline(always)]
    pub fn b(&self, z: &[f64]) -> f64 {
        (z[0].cos() / self.total()) / self.den(z[0])
    }

    /// `grad a(z)`, analytically.
    pub fn grad_a(&self, z: &[f64], out: &mut [f64]) {
        let (s, c) = (z[0].sin(), z[0].cos());
        let mt = self.total();
        let num = self.g * s - self.m * self.l * z[1] * z[1] * c * s / mt;
        let den = self.den(z[0]);
        // d/dz1 of c s is cos(2 z1); d/dz1 of -m c^2 / mt is 2 m c s / mt
        let dnum = self.g * c - self.m * self.l * z[1] * z[1] * (c * c - s * s) / mt;
        let dden = self.l * 2.0 * self.m * c * s / mt;
        out[0] = (dnum * den - num * dden) / (den * den);
        out[1] = (-2.0 * self.m * self.l * z[1] * c * s / mt) / den;
    }
}

impl LocalModels for InvertedPendulum {
    fn linearize(&self, z: &[f64], a_row: &mut [f64]) -> f64 {
        self.grad_a(z, a_row);
        self.b(z)
    }
}

impl Plant for InvertedPendulum {
    fn name(&self) -> &str {
        "inverted-pendulum"
    }
    fn dim(&self) -> usize {
        2
    }
    #[inline(always)]
    fn derivative(&self, x: &[f64], phi: f64, dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = self.a(x) + self.b(x) * phi;
    }
    #[inline(always)]
    fn derivative_at(&self, _t: f64, x: &[f64], phi: f64, dx: &mut [f64]) {
        self.derivative(x, phi, dx)
    }
    fn normal_form_affine(&self, z: &[f64]) -> Option<(f64, f64)> {
        Some((self.a(z), self.b(z)))
    }
    fn local_models(&self) -> Option<&dyn LocalModels> {
        Some(self)
    }
    fn builtin(&self) -> Option<super::Builtin<'_>> {
        Some(super::Builtin::InvertedPendulum(self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gradient_agrees_with_finite_differences_and_the_upright_linearization() {
        let p = InvertedPendulum::CLASSIC;
        for z in [[0.0, 0.0], [0.3, -1.2], [-1.0, 2.0], [2.5, 0.7]] {
            let mut g = [0.0; 2];
            p.grad_a(&z, &mut g);
            for j in 0..2 {
                let h = 1e-6;
                let (mut zp, mut zm) = (z, z);
                zp[j] += h;
                zm[j] -= h;
                let fd = (p.a(&zp) - p.a(&zm)) / (2.0 * h);
                assert!(
                    (g[j] - fd).abs() < 1e-7 * (1.0 + fd.abs()),
                    "{z:?} d/dz{}: {} vs {fd}",
                    j + 1,
                    g[j]
                );
            }
        }
        // upright: a ~ g z1 / (l (4/3 - m / mt)), b = 1 / (mt l (4/3 - m / mt))
        let mt = 1.1;
        let d = 0.5 * (4.0 / 3.0 - 0.1 / mt);
        let mut g = [0.0; 2];
        let b = p.linearize(&[0.0, 0.0], &mut g);
        assert!((g[0] - 9.8 / d).abs() < 1e-12 && g[1] == 0.0);
        assert!((b - 1.0 / (mt * d)).abs() < 1e-12);
    }
}
