//! The control law (scheme §6, eq. 12) and the estimator's sums (eq. 8)
//! of the fast path, over the live rules.

use super::Kernel;
use crate::plant::SplitPlant;
use tsfuzzy_core::control::{tracking_term, Law};
use tsfuzzy_core::dot;

impl<'s, P: SplitPlant + ?Sized, const N: usize, const R: usize, const EXACT: bool>
    Kernel<'s, P, N, R, EXACT>
{
    /// `v` (scheme §6, eq. 12 or the certainty-equivalence law; with a
    /// reference, their tracking forms) over the live rules, and `u`
    /// through the dead-zone inverse. `yd` is `[y_d, ..., y_d^(n)]`;
    /// `slots` as in [`Kernel::firing`].
    #[inline(always)]
    pub(super) fn command(
        &self,
        slots: bool,
        z: &[f64; N],
        a_hat: &[[f64; N]],
        b_hat: &[f64],
        yd: Option<&[f64]>,
    ) -> (f64, f64) {
        let m_hat = self.model.m;
        let v = match (self.law, yd) {
            (Law::Paper, None) => return self.paper_fused(slots, z, a_hat, b_hat).0,
            (Law::Paper, Some(yd)) => {
                let r = tracking_term(&self.a_d, z, yd);
                let mut v = 0.0;
                self.firing(slots, a_hat, b_hat, |hi, ai, bi| {
                    v += hi * (r - dot(ai, z)) / (m_hat * bi);
                });
                v
            }
            (Law::CertaintyEquivalence, yd) => {
                let mut num = match yd {
                    None => dot(&self.a_d, z),
                    Some(yd) => tracking_term(&self.a_d, z, yd),
                };
                let mut bsum = 0.0;
                self.firing(slots, a_hat, b_hat, |hi, ai, bi| {
                    num -= hi * dot(ai, z);
                    bsum += hi * bi;
                });
                num / (m_hat * bsum)
            }
        };
        (self.model.inverse(self.inverse, v), v)
    }

    /// The live rules' sums in eq. 8, `sum_i h_i (a_hat_i - a_d) . z` and
    /// `sum_i h_i b_hat_i`, as tsfuzzy_core::estimator::z_hat_derivative.
    #[inline(always)]
    pub(super) fn estimator_sums(
        &self,
        slots: bool,
        z: &[f64; N],
        a_hat: &[[f64; N]],
        b_hat: &[f64],
    ) -> (f64, f64) {
        let (mut corr, mut bsum) = (0.0, 0.0);
        self.firing(slots, a_hat, b_hat, |hi, ai, bi| {
            corr += hi * self.correction(ai, z);
            bsum += hi * bi;
        });
        (corr, bsum)
    }

    /// [`Kernel::correction`] out of line, for the rare NaN sum (kept out
    /// of the fused pass so that the pass stays inlined).
    #[cold]
    #[inline(never)]
    pub(super) fn nan_correction(&self, ai: &[f64; N], z: &[f64; N]) -> f64 {
        self.correction(ai, z)
    }

    /// One rule's `(a_hat_i - a_d) . z` in eq. 8, summed from `+0` in
    /// component order.
    #[inline(always)]
    pub(super) fn correction(&self, ai: &[f64; N], z: &[f64; N]) -> f64 {
        let mut d = 0.0;
        for j in 0..N {
            d += (ai[j] - self.a_d[j]) * z[j];
        }
        d
    }

    /// `u` by the paper's law (eq. 12, regulation) and the sums of
    /// [`Kernel::estimator_sums`], in one pass over the live rules: the
    /// estimator's `(a_hat_i - a_d) . z` is the exact negative of the law's
    /// `(a_d - a_hat_i) . z` (each term is negated exactly, and rounding to
    /// nearest is symmetric), except that a sum of zero is `+0` both ways.
    #[inline(always)]
    pub(super) fn paper_fused(
        &self,
        slots: bool,
        z: &[f64; N],
        a_hat: &[[f64; N]],
        b_hat: &[f64],
    ) -> ((f64, f64), (f64, f64)) {
        let m_hat = self.model.m;
        let (mut v, mut corr, mut bsum) = (0.0, 0.0, 0.0);
        self.firing(slots, a_hat, b_hat, |hi, ai, bi| {
            let mut num = 0.0;
            for j in 0..N {
                num += (self.a_d[j] - ai[j]) * z[j];
            }
            v += hi * num / (m_hat * bi);
            let d = if num == 0.0 {
                0.0
            } else if num.is_nan() {
                // negation would flip a NaN's sign: the estimator's own sum
                self.nan_correction(ai, z)
            } else {
                -num
            };
            corr += hi * d;
            bsum += hi * bi;
        });
        ((self.model.inverse(self.inverse, v), v), (corr, bsum))
    }
}
