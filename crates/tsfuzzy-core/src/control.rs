//! The control laws (scheme §6; paper eq. 12 and 18): the desired
//! actuator output divided by `m_hat`, `v`, which the dead-zone inverse
//! ([`crate::deadzone::DeadZone::inverse`]) turns into the command `u`.

use crate::dot;
use crate::real::Real;

/// Which control law computes `v` (scheme §6).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Law {
    /// Eq. 12: `v = sum_i h_i (a_d - a_hat_i) . z / (m_hat b_hat_i)`.
    #[default]
    Paper,
    /// `v = (a_d - sum_i h_i a_hat_i) . z / (m_hat sum_i h_i b_hat_i)`: makes
    /// the fuzzy model's last row equal `a_d . z` exactly.
    CertaintyEquivalence,
}

/// Eq. 12 (and 18, summed over all `R` rules): `v = sum_i h_i (a_d -
/// a_hat_i) . z / (m_hat b_hat_i)`. `a_hat` is rule-major (`R x n`).
/// Rules with `h_i = 0` are skipped, so their `b_hat_i` is never divided by.
#[inline]
pub fn paper_law<T: Real>(h: &[T], a_d: &[T], a_hat: &[T], b_hat: &[T], m_hat: T, z: &[T]) -> T {
    paper_law_affine(h, a_d, (a_hat, b_hat, &[]), m_hat, z)
}

/// [`paper_law`] with affine consequents (scheme §12): `v = sum_i h_i
/// [(a_d - a_hat_i) . z - c_hat_i] / (m_hat b_hat_i)`; an empty `c_hat` is
/// the linear law.
#[inline]
pub fn paper_law_affine<T: Real>(
    h: &[T],
    a_d: &[T],
    (a_hat, b_hat, c_hat): (&[T], &[T], &[T]),
    m_hat: T,
    z: &[T],
) -> T {
    let n = a_d.len();
    let affine = !c_hat.is_empty();
    let mut v = T::ZERO;
    for (i, ((hi, ai), bi)) in h
        .iter()
        .zip(a_hat.chunks_exact(n.max(1)))
        .zip(b_hat)
        .enumerate()
    {
        if *hi == T::ZERO {
            continue;
        }
        let mut num = T::ZERO;
        for ((&ad, &a), &zj) in a_d.iter().zip(ai).zip(z) {
            num += (ad - a) * zj;
        }
        if affine {
            num -= c_hat.get(i).copied().unwrap_or(T::ZERO);
        }
        v += *hi * num / (m_hat * *bi);
    }
    v
}

/// The certainty-equivalence law: `v = (a_d - sum_i h_i a_hat_i) . z /
/// (m_hat sum_i h_i b_hat_i)`.
#[inline]
pub fn certainty_equivalence_law<T: Real>(
    h: &[T],
    a_d: &[T],
    a_hat: &[T],
    b_hat: &[T],
    m_hat: T,
    z: &[T],
) -> T {
    certainty_equivalence_from(dot(a_d, z), h, (a_hat, b_hat, &[]), m_hat, z)
}

/// `v = [num - sum_i h_i (a_hat_i . z + c_hat_i)] / (m_hat sum_i h_i
/// b_hat_i)`: the certainty-equivalence law with `num = a_d . z`
/// (regulation) or the tracking term; an empty `c_hat` is the linear law.
#[inline]
pub fn certainty_equivalence_from<T: Real>(
    mut num: T,
    h: &[T],
    (a_hat, b_hat, c_hat): (&[T], &[T], &[T]),
    m_hat: T,
    z: &[T],
) -> T {
    // n from the estimates themselves (R x n and R): a longer z buffer
    // changes nothing
    let n = if b_hat.is_empty() {
        z.len()
    } else {
        a_hat.len() / b_hat.len()
    };
    let affine = !c_hat.is_empty();
    let mut bsum = T::ZERO;
    for (i, ((hi, ai), bi)) in h
        .iter()
        .zip(a_hat.chunks_exact(n.max(1)))
        .zip(b_hat)
        .enumerate()
    {
        if *hi == T::ZERO {
            continue;
        }
        let f = if affine {
            dot(ai, z) + c_hat.get(i).copied().unwrap_or(T::ZERO)
        } else {
            dot(ai, z)
        };
        num -= *hi * f;
        bsum += *hi * *bi;
    }
    num / (m_hat * bsum)
}

/// A conventional comparison design (not in the paper): linear state
/// feedback that places the poles of `A_s` on the plant linearized at one
/// point, `z_n' = a0 . z + b0 Phi`: `v = (a_d - a0) . z / (m_hat b0)`.
#[inline]
pub fn linear_feedback_law<T: Real>(a_d: &[T], a0: &[T], b0: T, m_hat: T, z: &[T]) -> T {
    let mut num = T::ZERO;
    for ((&ad, &a), &zj) in a_d.iter().zip(a0).zip(z) {
        num += (ad - a) * zj;
    }
    num / (m_hat * b0)
}

/// The ideal comparison design (not in the paper): exact feedback
/// linearization with the true `a(z)` and `b(z)`, `v = (a_d . z - a(z)) /
/// (m_hat b(z))`, so that with an exact dead-zone model `z_n' = a_d . z`.
#[inline]
pub fn feedback_linearization_law<T: Real>(a_d: &[T], a: T, b: T, m_hat: T, z: &[T]) -> T {
    (dot(a_d, z) - a) / (m_hat * b)
}

/// The tracking term `y_d^(n) + a_d . (z - z_d)` with `yd = [y_d, y_d',
/// ..., y_d^(n)]` (`n + 1` numbers) and `z_d` its first `n`.
#[inline]
pub fn tracking_term<T: Real>(a_d: &[T], z: &[T], yd: &[T]) -> T {
    let n = a_d.len();
    let mut r = yd.get(n).copied().unwrap_or(T::NAN);
    for ((&ad, &zj), &ydj) in a_d.iter().zip(z).zip(yd) {
        r += ad * (zj - ydj);
    }
    r
}

/// Eq. 12 for tracking `y = z1` to `y_d` (an extension): `v = sum_i h_i
/// [y_d^(n) + a_d . (z - z_d) - a_hat_i . z] / (m_hat b_hat_i)`. With
/// `y_d = 0` it equals [`paper_law`] in exact arithmetic; the simulator
/// calls [`paper_law`] itself when there is no reference.
#[inline]
pub fn paper_law_tracking<T: Real>(
    h: &[T],
    a_d: &[T],
    a_hat: &[T],
    b_hat: &[T],
    m_hat: T,
    z: &[T],
    yd: &[T],
) -> T {
    paper_law_tracking_affine(h, a_d, (a_hat, b_hat, &[]), m_hat, z, yd)
}

/// [`paper_law_tracking`] with affine consequents: `v = sum_i h_i [y_d^(n) +
/// a_d . (z - z_d) - a_hat_i . z - c_hat_i] / (m_hat b_hat_i)`.
#[inline]
pub fn paper_law_tracking_affine<T: Real>(
    h: &[T],
    a_d: &[T],
    (a_hat, b_hat, c_hat): (&[T], &[T], &[T]),
    m_hat: T,
    z: &[T],
    yd: &[T],
) -> T {
    let n = a_d.len();
    let affine = !c_hat.is_empty();
    let r = tracking_term(a_d, z, yd);
    let mut v = T::ZERO;
    for (i, ((hi, ai), bi)) in h
        .iter()
        .zip(a_hat.chunks_exact(n.max(1)))
        .zip(b_hat)
        .enumerate()
    {
        if *hi == T::ZERO {
            continue;
        }
        let f = if affine {
            dot(ai, z) + c_hat.get(i).copied().unwrap_or(T::ZERO)
        } else {
            dot(ai, z)
        };
        v += *hi * (r - f) / (m_hat * *bi);
    }
    v
}

/// The certainty-equivalence law for tracking: `v = [y_d^(n) + a_d . (z -
/// z_d) - (sum_i h_i a_hat_i) . z] / (m_hat sum_i h_i b_hat_i)`.
#[inline]
pub fn certainty_equivalence_law_tracking<T: Real>(
    h: &[T],
    a_d: &[T],
    a_hat: &[T],
    b_hat: &[T],
    m_hat: T,
    z: &[T],
    yd: &[T],
) -> T {
    certainty_equivalence_from(tracking_term(a_d, z, yd), h, (a_hat, b_hat, &[]), m_hat, z)
}

impl Law {
    /// `v` by this law, tracking `yd` (`n + 1` numbers: `y_d` and its
    /// derivatives up to order `n`).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn evaluate_tracking<T: Real>(
        self,
        h: &[T],
        a_d: &[T],
        est: (&[T], &[T], &[T]),
        m_hat: T,
        z: &[T],
        yd: &[T],
    ) -> T {
        match self {
            Law::Paper => paper_law_tracking_affine(h, a_d, est, m_hat, z, yd),
            Law::CertaintyEquivalence => {
                certainty_equivalence_from(tracking_term(a_d, z, yd), h, est, m_hat, z)
            }
        }
    }

    /// `v` by this law, with the estimates `(a_hat, b_hat, c_hat)` (`c_hat`
    /// empty for linear consequents).
    #[inline]
    pub fn evaluate<T: Real>(
        self,
        h: &[T],
        a_d: &[T],
        est: (&[T], &[T], &[T]),
        m_hat: T,
        z: &[T],
    ) -> T {
        match self {
            Law::Paper => paper_law_affine(h, a_d, est, m_hat, z),
            Law::CertaintyEquivalence => certainty_equivalence_from(dot(a_d, z), h, est, m_hat, z),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tracking_laws_reduce_to_regulation_at_zero_and_cancel_by_hand() {
        let h = [0.2, 0.5, 0.3];
        let a_d = [-6.0, -11.0, -6.0];
        let a_hat = [1.0, 2.0, 3.0, -1.0, 0.5, 0.0, 4.0, -2.0, 1.0];
        let z = [0.3, -0.2, 0.7];
        let b = [1.0, 2.0, 4.0];
        let zero = [0.0; 4];
        let p = paper_law_tracking(&h, &a_d, &a_hat, &b, 1.5, &z, &zero);
        assert!((p - paper_law(&h, &a_d, &a_hat, &b, 1.5, &z)).abs() < 1e-14);
        let c = certainty_equivalence_law_tracking(&h, &a_d, &a_hat, &b, 1.5, &z, &zero);
        assert!((c - certainty_equivalence_law(&h, &a_d, &a_hat, &b, 1.5, &z)).abs() < 1e-14);
        // the model's last row then equals y_d^(n) + a_d . (z - z_d)
        let yd = [0.1, -0.4, 0.25, 2.0];
        let c = certainty_equivalence_law_tracking(&h, &a_d, &a_hat, &b, 1.5, &z, &yd);
        let model: f64 = (0..3)
            .map(|i| h[i] * (0..3).map(|j| a_hat[i * 3 + j] * z[j]).sum::<f64>())
            .sum::<f64>()
            + (0..3).map(|i| h[i] * b[i]).sum::<f64>() * 1.5 * c;
        let want = 2.0 + (0..3).map(|j| a_d[j] * (z[j] - yd[j])).sum::<f64>();
        assert!((model - want).abs() < 1e-13);
    }

    #[test]
    fn conventional_laws_by_hand() {
        let a_d = [-6.0, -11.0, -6.0];
        let z = [0.3, -0.2, 0.7];
        // a single rule fixed at (a0, b0) is the linear design
        let a0 = [1.0, -2.0, 0.5];
        let lin = linear_feedback_law(&a_d, &a0, 4.0, 0.5, &z);
        assert!((lin - paper_law(&[1.0], &a_d, &a0, &[4.0], 0.5, &z)).abs() < 1e-15);
        // with the true a, b: b m v + a = a_d . z
        let v = feedback_linearization_law(&a_d, 2.5, 4.0, 0.5, &z);
        assert!((4.0 * 0.5 * v + 2.5 - dot(&a_d, &z)).abs() < 1e-14);
    }

    #[test]
    fn laws_agree_when_all_b_hat_are_equal_and_differ_otherwise() {
        let h = [0.2, 0.5, 0.3];
        let a_d = [-6.0, -11.0, -6.0];
        let a_hat = [1.0, 2.0, 3.0, -1.0, 0.5, 0.0, 4.0, -2.0, 1.0];
        let z = [0.3, -0.2, 0.7];
        let b = [2.0; 3];
        let p = paper_law(&h, &a_d, &a_hat, &b, 1.5, &z);
        let c = certainty_equivalence_law(&h, &a_d, &a_hat, &b, 1.5, &z);
        assert!((p - c).abs() < 1e-14);
        // by hand: sum_i h_i (a_d - a_i).z / (m b)
        let mut want = 0.0;
        for i in 0..3 {
            let num: f64 = (0..3).map(|j| (a_d[j] - a_hat[i * 3 + j]) * z[j]).sum();
            want += h[i] * num / (1.5 * 2.0);
        }
        assert!((p - want).abs() < 1e-14);
        let b2 = [1.0, 2.0, 4.0];
        let p2 = paper_law(&h, &a_d, &a_hat, &b2, 1.5, &z);
        let c2 = certainty_equivalence_law(&h, &a_d, &a_hat, &b2, 1.5, &z);
        assert!((p2 - c2).abs() > 1e-3);
        // certainty equivalence makes the model's last row a_d . z:
        // sum h a_i . z + (sum h b_i) m v = a_d . z
        let model: f64 = (0..3)
            .map(|i| h[i] * (0..3).map(|j| a_hat[i * 3 + j] * z[j]).sum::<f64>())
            .sum::<f64>()
            + (0..3).map(|i| h[i] * b2[i]).sum::<f64>() * 1.5 * c2;
        assert!((model - dot(&a_d, &z)).abs() < 1e-13);
    }
}
