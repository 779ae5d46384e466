//! The series-parallel estimator and its adaptive laws with projection
//! (scheme §5; paper eq. 8, 11, 13, 14).
//!
//! With `e = z - z_hat`, `s = p1 . e` (`p1` the last row of `P`) and the
//! controller's dead-zone model `Phi_hat(u) = m_hat (u + psi_hat(u))`:
//!
//! ```text
//! z_hat'   = A_s z_hat + e_n [ sum_i h_i (a_hat_i - a_d) . z + (sum_i h_i b_hat_i) Phi_hat(u) ]
//! a_hat_i' = gamma_a_i h_i s z
//! b_hat_i' = gamma_b_i h_i s (u + psi_hat(u))
//! ```
//!
//! and the projection of eq. 11: whenever `|b_hat_i| <= b_min_i` and
//! `b_hat_i' sign(b_hat_i) < 0` (`sign(0) = +1`), `b_hat_i' = 0`.

use crate::real::Real;

/// `s = p1 . (z - z_hat)`, the scalar that drives all adaptation.
#[inline]
pub fn adaptation_signal<T: Real>(p1: &[T], z: &[T], z_hat: &[T]) -> T {
    let mut s = T::ZERO;
    for ((&p, &zj), &zh) in p1.iter().zip(z).zip(z_hat) {
        s += p * (zj - zh);
    }
    s
}

/// `z_hat'` of eq. 8 into `dz_hat`, given the normalized weights `h` at the
/// measured `z` and the model's output `phi_hat = Phi_hat(u)`. With affine
/// consequents (scheme §12, `c_hat` not empty) each rule's model adds its
/// `c_hat_i`.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn z_hat_derivative<T: Real>(
    a_d: &[T],
    z: &[T],
    z_hat: &[T],
    h: &[T],
    (a_hat, b_hat, c_hat): (&[T], &[T], &[T]),
    phi_hat: T,
    dz_hat: &mut [T],
) {
    let n = a_d.len();
    if n == 0 || dz_hat.len() < n || z_hat.len() < n {
        return;
    }
    // A_s z_hat: the shift, then the last row a_d . z_hat
    // the chain of integrators: dz_hat_j = z_hat_{j+1}
    for (d, zh) in dz_hat.iter_mut().zip(z_hat.iter().skip(1)).take(n - 1) {
        *d = *zh;
    }
    let mut last = crate::dot(a_d, z_hat);
    let mut corr = T::ZERO;
    let mut bsum = T::ZERO;
    let affine = !c_hat.is_empty();
    for (i, ((hi, ai), bi)) in h
        .iter()
        .zip(a_hat.chunks_exact(n.max(1)))
        .zip(b_hat)
        .enumerate()
    {
        if *hi == T::ZERO {
            continue; // an idle rule adds nothing
        }
        let mut d = T::ZERO;
        for ((&a, &ad), &zj) in ai.iter().zip(a_d).zip(z) {
            d += (a - ad) * zj;
        }
        if affine {
            d += c_hat.get(i).copied().unwrap_or(T::ZERO);
        }
        corr += *hi * d;
        bsum += *hi * *bi;
    }
    last += corr + bsum * phi_hat;
    dz_hat[n - 1] = last;
}

/// The projection of eq. 11 applied to one derivative: returns the
/// derivative to use and whether the projection zeroed it.
#[inline]
pub fn project<T: Real>(b_hat: T, db_hat: T, b_min: T) -> (T, bool) {
    if b_hat.abs() <= b_min && db_hat * crate::sign(b_hat) < T::ZERO {
        (T::ZERO, true)
    } else {
        (db_hat, false)
    }
}

/// The adaptive laws (eq. 13, 14) with the projection (eq. 11) into
/// `da_hat` (rule-major `R x n`) and `db_hat` (`R`); `u_plus_psi = u +
/// psi_hat(u)`. Returns how many `b_hat_i` the projection held.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn adaptive_laws<T: Real>(
    gamma_a: &[T],
    gamma_b: &[T],
    b_min: &[T],
    h: &[T],
    s: T,
    z: &[T],
    u_plus_psi: T,
    b_hat: &[T],
    da_hat: &mut [T],
    db_hat: &mut [T],
) -> usize {
    let n = z.len();
    if n == 0 {
        return 0;
    }
    // idle rules (h_i = 0) get g = 0: four multiplications are cheaper
    // than a branch and a memset
    for ((dai, ga), hi) in da_hat.chunks_exact_mut(n.max(1)).zip(gamma_a).zip(h) {
        let g = *ga * *hi * s;
        for (d, &zj) in dai.iter_mut().zip(z) {
            *d = g * zj;
        }
    }
    let mut held = 0;
    for ((((db, gb), hi), bi), bmin) in db_hat.iter_mut().zip(gamma_b).zip(h).zip(b_hat).zip(b_min)
    {
        let (d, active) = project(*bi, *gb * *hi * s * u_plus_psi, *bmin);
        *db = d;
        held += active as usize;
    }
    held
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projection_only_blocks_motion_towards_zero_inside_the_band() {
        assert_eq!(project(0.004, -1.0, 0.005), (0.0, true));
        assert_eq!(project(0.004, 1.0, 0.005), (1.0, false));
        assert_eq!(project(-0.004, 1.0, 0.005), (0.0, true));
        assert_eq!(project(-0.004, -1.0, 0.005), (-1.0, false));
        assert_eq!(project(0.5, -1.0, 0.005), (-1.0, false));
        // sign(0) = +1
        assert_eq!(project(0.0, -1.0, 0.005), (0.0, true));
        assert_eq!(project(0.0, 1.0, 0.005), (1.0, false));
        // on the boundary itself the projection acts
        assert_eq!(project(0.005, -1.0, 0.005), (0.0, true));
    }

    #[test]
    fn z_hat_derivative_by_hand() {
        let a_d = [-2.0, -3.0];
        let z = [1.0, 2.0];
        let zh = [0.5, -1.0];
        let h = [0.25, 0.75];
        let a_hat = [1.0, 0.0, 0.0, 1.0];
        let b_hat = [2.0, 4.0];
        let mut d = [0.0; 2];
        z_hat_derivative(&a_d, &z, &zh, &h, (&a_hat, &b_hat, &[]), 0.5, &mut d);
        assert_eq!(d[0], -1.0);
        // a_d.zh = -1 + 3 = 2; corr = 0.25 (3*1 + 3*2) + 0.75 (2*1 + 4*2) = 2.25 + 7.5
        // bsum = 0.5 + 3 = 3.5 -> 3.5 * 0.5 = 1.75
        assert!((d[1] - (2.0 + 9.75 + 1.75)).abs() < 1e-14);
        assert!((adaptation_signal(&[1.0, 2.0], &z, &zh) - (0.5 + 6.0)).abs() < 1e-15);
    }
}
