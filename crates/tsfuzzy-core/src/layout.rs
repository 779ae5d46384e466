//! Where each estimate lives in the estimator state vector
//! `theta = [z_hat | a_hat | b_hat | c_hat]` (scheme §5: `z_hat` has `n`
//! entries, `a_hat` is `R x n` rule-major, `b_hat` has `R`; `c_hat`, `R`
//! more, only with affine consequents, scheme §12). Every piece of tsfuzzy
//! that stores the estimates back to back (the discrete controller, the
//! simulator's state, the C API, exported controllers) uses this one
//! layout.

use core::ops::Range;

/// Offsets of the estimates in `theta` for `n` states and `R` rules.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// State dimension `n`.
    pub n: usize,
    /// Rule count `R`.
    pub r: usize,
    /// Entries of `c_hat`: `R` with affine consequents, else 0.
    pub c: usize,
}

impl Layout {
    /// The layout for `n` states and `r` rules.
    pub const fn new(n: usize, r: usize) -> Layout {
        Layout { n, r, c: 0 }
    }

    /// The layout for `n` states and `r` rules, with `c_hat` when `affine`.
    pub const fn with_affine(n: usize, r: usize, affine: bool) -> Layout {
        Layout {
            n,
            r,
            c: if affine { r } else { 0 },
        }
    }

    /// `z_hat`: `0..n`.
    pub const fn z_hat(&self) -> Range<usize> {
        0..self.n
    }

    /// `a_hat`, rule-major (`a_hat_i` is `n + i n .. n + (i + 1) n`).
    pub const fn a_hat(&self) -> Range<usize> {
        self.n..self.n + self.r * self.n
    }

    /// `b_hat`: `R` entries after `a_hat`.
    pub const fn b_hat(&self) -> Range<usize> {
        self.n + self.r * self.n..self.n + self.r * self.n + self.r
    }

    /// `c_hat`: the last `R` entries with affine consequents, else empty.
    pub const fn c_hat(&self) -> Range<usize> {
        self.b_hat().end..self.len()
    }

    /// The whole length `n + R n + R` (`+ R` with affine consequents).
    pub const fn len(&self) -> usize {
        self.n + self.r * self.n + self.r + self.c
    }

    /// Whether the layout holds nothing (`n = 0` and `R = 0`).
    pub const fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The whole length without overflow, or `None` (sizes from outside,
    /// e.g. the C API).
    pub fn checked_len(n: usize, r: usize) -> Option<usize> {
        n.checked_add(r.checked_mul(n)?)?.checked_add(r)
    }

    /// `theta` split into `(z_hat, a_hat, b_hat, c_hat)`; `None` when
    /// `theta` is not exactly [`Layout::len`] long.
    #[allow(clippy::type_complexity)]
    pub fn split<'t, T>(&self, theta: &'t [T]) -> Option<(&'t [T], &'t [T], &'t [T], &'t [T])> {
        if theta.len() != self.len() {
            return None;
        }
        let (z, rest) = theta.split_at_checked(self.n)?;
        let (a, rest) = rest.split_at_checked(self.r * self.n)?;
        let (b, c) = rest.split_at_checked(self.r)?;
        Some((z, a, b, c))
    }

    /// `theta` split mutably into `(z_hat, a_hat, b_hat, c_hat)`; `None`
    /// when `theta` is not exactly [`Layout::len`] long.
    #[allow(clippy::type_complexity)]
    pub fn split_mut<'t, T>(
        &self,
        theta: &'t mut [T],
    ) -> Option<(&'t mut [T], &'t mut [T], &'t mut [T], &'t mut [T])> {
        if theta.len() != self.len() {
            return None;
        }
        let (z, rest) = theta.split_at_mut_checked(self.n)?;
        let (a, rest) = rest.split_at_mut_checked(self.r * self.n)?;
        let (b, c) = rest.split_at_mut_checked(self.r)?;
        Some((z, a, b, c))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_tile_theta() {
        let l = Layout::new(4, 9);
        assert_eq!(l.z_hat(), 0..4);
        assert_eq!(l.a_hat(), 4..40);
        assert_eq!(l.b_hat(), 40..49);
        assert_eq!(l.len(), 49);
        assert_eq!(Layout::checked_len(4, 9), Some(49));
        assert_eq!(Layout::checked_len(usize::MAX, 2), None);
        let theta: [u32; 49] = core::array::from_fn(|i| i as u32);
        let (z, a, b, c) = l.split(&theta).unwrap();
        assert_eq!((z[3], a[0], a[35], b[0], b[8]), (3, 4, 39, 40, 48));
        assert!(c.is_empty());
        assert!(l.split(&theta[..48]).is_none());
        let la = Layout::with_affine(4, 9, true);
        assert_eq!((la.b_hat(), la.c_hat(), la.len()), (40..49, 49..58, 58));
    }
}
