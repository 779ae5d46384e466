//! The T-S rule base: premises, rule order, product inference and the
//! normalized weights `h_i` (scheme §3; paper eq. 1, 2, 17).
//!
//! Rules are all combinations of one set per premise variable, the first
//! premise variable varying slowest: with premises `(z1, z2)` and three sets
//! each, rule 1 is `(set 1, set 1)`, rule 2 `(set 1, set 2)`, ..., rule 9
//! `(set 3, set 3)`.

use crate::error::CoreError;
use crate::membership::{triangular_partition, Shape};
use crate::real::Real;
use crate::MAX_STATES;

/// A rule base over triangular partitions, borrowing caller storage.
///
/// `peaks` holds the peaks of every premise's partition back to back, and
/// `counts[p]` says how many belong to premise `p`. `premises[p]` is the
/// 0-based index of the state component that drives premise `p`.
#[derive(Clone, Copy, Debug)]
pub struct RuleBase<'a, T = f64> {
    premises: &'a [usize],
    peaks: &'a [T],
    counts: &'a [usize],
    /// Per premise; empty means all triangles.
    shapes: &'a [Shape],
    /// Aligned with `peaks` (may be empty for all-triangle bases).
    widths: &'a [T],
    /// Aligned with `peaks` (bells only; may be empty).
    slopes: &'a [T],
    rules: usize,
    /// `stride[p]` = product of the partition sizes after premise `p`.
    stride: [usize; MAX_STATES],
}

/// Up to this many premises, [`RuleBase::weights`] visits only the `2^p`
/// rules that can fire.
const SPARSE_PREMISES: usize = 4;

impl<'a, T: Real> RuleBase<'a, T> {
    /// Checks and binds the storage. `n` is the state dimension; every
    /// premise must index a state component, each partition needs at least
    /// two strictly increasing finite peaks.
    pub fn new(
        n: usize,
        premises: &'a [usize],
        peaks: &'a [T],
        counts: &'a [usize],
    ) -> Result<Self, CoreError> {
        if premises.is_empty() || premises.len() > MAX_STATES || premises.len() > n {
            return Err(CoreError::Dimension {
                what: "premise count",
                got: premises.len(),
            });
        }
        if counts.len() != premises.len() {
            return Err(CoreError::Length {
                what: "partition counts",
                expected: premises.len(),
                got: counts.len(),
            });
        }
        if counts.iter().any(|&k| k < 2) {
            return Err(CoreError::Value {
                what: "every partition needs at least two peaks",
            });
        }
        let total = counts
            .iter()
            .try_fold(0usize, |acc, &k| acc.checked_add(k))
            .ok_or(CoreError::Value {
                what: "too many peaks",
            })?;
        if total != peaks.len() {
            return Err(CoreError::Length {
                what: "peaks",
                expected: total,
                got: peaks.len(),
            });
        }
        for (i, &p) in premises.iter().enumerate() {
            if p >= n || premises.iter().take(i).any(|&q| q == p) {
                return Err(CoreError::Value {
                    what: "premises must be distinct state indices below n",
                });
            }
        }
        let mut rules = 1usize;
        let mut start = 0;
        for &k in counts {
            // start + k <= total = peaks.len(), checked above
            let part = peaks.get(start..start + k).unwrap_or(&[]);
            if part.iter().any(|c| !c.is_finite()) || part.windows(2).any(|w| w[0] >= w[1]) {
                return Err(CoreError::Value {
                    what: "peaks must be finite and strictly increasing",
                });
            }
            start += k;
            rules = rules.checked_mul(k).ok_or(CoreError::Value {
                what: "too many rules",
            })?;
        }
        // stride[p] = product of the sizes after p (each <= rules: no overflow)
        let mut stride = [1usize; MAX_STATES];
        let mut below = 1usize;
        for (s, &k) in stride.iter_mut().zip(counts).rev() {
            *s = below;
            below = below.saturating_mul(k);
        }
        Ok(RuleBase {
            premises,
            peaks,
            counts,
            shapes: &[],
            widths: &[],
            slopes: &[],
            rules,
            stride,
        })
    }

    /// A rule base whose premise `p` has sets of shape `shapes[p]`;
    /// `widths` and `slopes` are aligned with `peaks` (flat-top half-widths
    /// for trapezoids, `sigma` for Gaussians, `a` and `b` for bells;
    /// ignored for triangles).
    pub fn with_shapes(
        n: usize,
        premises: &'a [usize],
        peaks: &'a [T],
        counts: &'a [usize],
        shapes: &'a [Shape],
        widths: &'a [T],
        slopes: &'a [T],
    ) -> Result<Self, CoreError> {
        let mut rb = RuleBase::new(n, premises, peaks, counts)?;
        if shapes.len() != premises.len() {
            return Err(CoreError::Length {
                what: "shapes",
                expected: premises.len(),
                got: shapes.len(),
            });
        }
        let needs_widths = shapes.iter().any(|s| *s != Shape::Triangle);
        let needs_slopes = shapes.contains(&Shape::Bell);
        for (what, v, needed) in [
            ("widths", widths, needs_widths),
            ("slopes", slopes, needs_slopes),
        ] {
            if needed && v.len() != peaks.len() {
                return Err(CoreError::Length {
                    what,
                    expected: peaks.len(),
                    got: v.len(),
                });
            }
        }
        let mut start = 0;
        for (&k, &shape) in counts.iter().zip(shapes) {
            // start + k <= peaks.len(): RuleBase::new checked the counts
            let c = peaks.get(start..start + k).unwrap_or(&[]);
            let w = widths.get(start..start + k).unwrap_or(&[]);
            let b = slopes.get(start..start + k).unwrap_or(&[]);
            match shape {
                Shape::Triangle => {}
                Shape::Trapezoid => {
                    if w.iter().any(|x| !(x.is_finite() && *x >= T::ZERO))
                        || c.windows(2)
                            .zip(w.windows(2))
                            .any(|(c, w)| !(c[0] + w[0] < c[1] - w[1]))
                    {
                        return Err(CoreError::Value {
                            what: "trapezoid half-widths must be >= 0 and leave a slope between neighbouring tops",
                        });
                    }
                }
                Shape::Gaussian | Shape::Bell => {
                    if w.iter().any(|x| !(x.is_finite() && *x > T::ZERO)) {
                        return Err(CoreError::Value {
                            what: "Gaussian and bell widths must be finite and > 0",
                        });
                    }
                    if shape == Shape::Bell && b.iter().any(|x| !(x.is_finite() && *x > T::ZERO)) {
                        return Err(CoreError::Value {
                            what: "bell slopes must be finite and > 0",
                        });
                    }
                }
            }
            start += k;
        }
        rb.shapes = shapes;
        rb.widths = widths;
        rb.slopes = slopes;
        Ok(rb)
    }

    fn shape(&self, p: usize) -> Shape {
        self.shapes.get(p).copied().unwrap_or_default()
    }

    /// Grade of set `set` of premise `p` (whose peaks start at `start`).
    #[inline]
    fn grade(&self, p: usize, start: usize, set: usize, v: T) -> T {
        let k = self.counts.get(p).copied().unwrap_or(0);
        let end = start.saturating_add(k);
        let Some(peaks) = self.peaks.get(start..end) else {
            return T::NAN; // cannot happen for a checked base
        };
        match self.shape(p) {
            Shape::Triangle => triangular_partition(peaks, set, v),
            shape => shape.grade(
                peaks,
                self.widths.get(start..end).unwrap_or(&[]),
                self.slopes.get(start..end).unwrap_or(&[]),
                set,
                v,
            ),
        }
    }

    /// The premise count, bounded by every array `new` checked against it.
    #[inline]
    fn np(&self) -> usize {
        self.premises.len().min(self.counts.len()).min(MAX_STATES)
    }

    /// Number of rules `R` (the product of the partition sizes).
    pub fn rule_count(&self) -> usize {
        self.rules
    }

    /// Number of premise variables.
    pub fn premise_count(&self) -> usize {
        self.premises.len()
    }

    /// The 0-based state index of premise `p`.
    pub fn premise(&self, p: usize) -> Option<usize> {
        self.premises.get(p).copied()
    }

    /// The peaks of premise `p`'s partition.
    pub fn partition(&self, p: usize) -> Option<&'a [T]> {
        let k = *self.counts.get(p)?;
        let start: usize = self.counts.iter().take(p).sum();
        self.peaks.get(start..start.checked_add(k)?)
    }

    /// The set (0-based) that rule `rule` uses for premise `p`: the rule
    /// index written in mixed radix, the first premise as the most
    /// significant digit.
    pub fn set_of(&self, rule: usize, p: usize) -> Option<usize> {
        if rule >= self.rules || p >= self.premises.len() {
            return None;
        }
        let below: usize = self.counts.iter().skip(p + 1).product();
        rule.checked_div(below)?.checked_rem(*self.counts.get(p)?)
    }

    /// The centre of rule `rule`: each premise variable at its set's peak,
    /// every other component 0 (scheme §3). `out` has length `n`.
    pub fn centre(&self, rule: usize, out: &mut [T]) -> Result<(), CoreError> {
        if rule >= self.rules {
            return Err(CoreError::Value {
                what: "rule index out of range",
            });
        }
        out.iter_mut().for_each(|x| *x = T::ZERO);
        for p in 0..self.premises.len() {
            let (Some(set), Some(part)) = (self.set_of(rule, p), self.partition(p)) else {
                continue;
            };
            if let (Some(slot), Some(&c)) = (
                self.premises.get(p).and_then(|&i| out.get_mut(i)),
                part.get(set),
            ) {
                *slot = c;
            }
        }
        Ok(())
    }

    /// Product-inference weights `w_i` into `w` (length `R`); returns their
    /// sum. `w_i` is the product, first premise first, of rule `i`'s grades.
    ///
    /// In a triangular partition at most two adjacent sets are non-zero at
    /// any point, so each premise's two grades are computed once; with up
    /// to four premises only the `2^p` rules that can fire are visited,
    /// otherwise all rules are walked with an odometer. The values are
    /// exactly those of [`RuleBase::weights_per_rule`].
    pub fn weights(&self, z: &[T], w: &mut [T]) -> T {
        self.weights_sparse(z, w).0
    }

    /// [`RuleBase::weights`], also returning, on the sparse path, the `2^p`
    /// rule indices that may be non-zero (`None` otherwise).
    fn weights_sparse(&self, z: &[T], w: &mut [T]) -> (T, Option<[usize; 1 << SPARSE_PREMISES]>) {
        // (bounded by what `new` checked, so the optimizer can drop the
        // bounds checks below: no panic is reachable from a step)
        let np = self.np();
        if self.shapes.iter().any(|s| !s.is_partition()) {
            // every set may be non-zero: the direct walk
            return (self.weights_per_rule(z, w), None);
        }
        let mut lo = [0usize; MAX_STATES];
        let mut g_lo = [T::ZERO; MAX_STATES];
        let mut g_hi = [T::ZERO; MAX_STATES];
        let mut start = 0usize;
        for p in 0..np {
            let k = self.counts[p];
            let Some(part) = self.peaks.get(start..start.saturating_add(k)) else {
                return (self.weights_per_rule(z, w), None);
            };
            let part_start = start;
            start += k;
            let v = match z.get(self.premises[p]) {
                Some(v) if !v.is_nan() => *v,
                _ => return (self.weights_per_rule(z, w), None),
            };
            // the interval [c_j, c_{j+1}) holding v, clamped to the ends
            let j = part
                .partition_point(|c| *c <= v)
                .saturating_sub(1)
                .min(k.saturating_sub(2));
            lo[p] = j;
            g_lo[p] = self.grade(p, part_start, j, v);
            g_hi[p] = self.grade(p, part_start, j + 1, v);
        }
        if np <= SPARSE_PREMISES {
            // Only the 2^p rules made of each premise's two live sets can
            // be non-zero; visit them in increasing rule order (first
            // premise slowest), so that the sum adds the same terms in the
            // same order as a walk over all rules would.
            w.iter_mut().take(self.rules).for_each(|x| *x = T::ZERO);
            let mut sum = T::ZERO;
            let mut live = [usize::MAX; 1 << SPARSE_PREMISES];
            for (combo, slot) in live.iter_mut().enumerate().take(1usize << np) {
                let mut index = 0;
                let mut prod = T::ONE;
                for p in 0..np {
                    let hi = (combo >> (np - 1 - p)) & 1 == 1;
                    index += (lo[p] + hi as usize) * self.stride[p];
                    let g = if hi { g_hi[p] } else { g_lo[p] };
                    prod = if p == 0 { g } else { prod * g };
                }
                if let Some(wi) = w.get_mut(index) {
                    *wi = prod;
                }
                *slot = index;
                sum += prod;
            }
            return (sum, Some(live));
        }
        let grade = |p: usize, set: usize| -> T {
            if set == lo[p] {
                g_lo[p]
            } else if set == lo[p] + 1 {
                g_hi[p]
            } else {
                T::ZERO
            }
        };
        // odometer over the rules, last premise fastest
        let mut digit = [0usize; MAX_STATES];
        let mut sum = T::ZERO;
        for wi in w.iter_mut().take(self.rules) {
            let mut prod = grade(0, digit[0]);
            for p in 1..np {
                prod *= grade(p, digit[p]);
            }
            *wi = prod;
            sum += prod;
            for p in (0..np).rev() {
                digit[p] += 1;
                if digit[p] < self.counts[p] {
                    break;
                }
                digit[p] = 0;
            }
        }
        (sum, None)
    }

    /// [`RuleBase::weights`] the direct way: every set of every premise for
    /// every rule. Used for non-numbers (NaN propagates) and as the
    /// reference in tests.
    pub fn weights_per_rule(&self, z: &[T], w: &mut [T]) -> T {
        let np = self.np();
        let mut grades = [T::ZERO; MAX_STATES];
        let mut sum = T::ZERO;
        for (rule, wi) in w.iter_mut().take(self.rules).enumerate() {
            // decode the digits, last premise fastest
            let mut rem = rule;
            let mut end = self.peaks.len();
            for p in (0..np).rev() {
                let k = self.counts[p];
                let start = end.saturating_sub(k);
                let v = z.get(self.premises[p]).copied().unwrap_or(T::NAN);
                grades[p] = self.grade(p, start, rem.checked_rem(k).unwrap_or(0), v);
                rem = rem.checked_div(k).unwrap_or(0);
                end = start;
            }
            let mut prod = grades[0];
            for g in grades.iter().take(np).skip(1) {
                prod *= *g;
            }
            *wi = prod;
            sum += prod;
        }
        sum
    }

    /// Normalized weights `h_i = w_i / sum_j w_j` into `h` (length `R`);
    /// returns the sum of the raw weights (for triangular partitions it is 1
    /// up to rounding, and never 0 for a finite `z`).
    pub fn normalized_weights(&self, z: &[T], h: &mut [T]) -> T {
        let (sum, live) = self.weights_sparse(z, h);
        match live {
            // every other h_i is 0, and 0 / sum = 0 for a finite non-zero sum
            Some(live) if sum.is_finite() && sum != T::ZERO => {
                for &i in live.iter().take(1 << self.premises.len()) {
                    if let Some(hi) = h.get_mut(i) {
                        *hi /= sum;
                    }
                }
            }
            _ => h.iter_mut().take(self.rules).for_each(|hi| *hi /= sum),
        }
        sum
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;
    use proptest::prelude::*;

    const PEAKS: [f64; 6] = [-PI, 0.0, PI, -PI, 0.0, PI];

    fn paper() -> RuleBase<'static> {
        RuleBase::new(4, &[0, 1], &PEAKS, &[3, 3]).unwrap()
    }

    #[test]
    fn rule_order_first_premise_slowest() {
        let rb = paper();
        assert_eq!(rb.rule_count(), 9);
        let mut c = [0.0; 4];
        let expect = [
            (-PI, -PI),
            (-PI, 0.0),
            (-PI, PI),
            (0.0, -PI),
            (0.0, 0.0),
            (0.0, PI),
            (PI, -PI),
            (PI, 0.0),
            (PI, PI),
        ];
        for (i, &(a, b)) in expect.iter().enumerate() {
            rb.centre(i, &mut c).unwrap();
            assert_eq!(c, [a, b, 0.0, 0.0], "rule {}", i + 1);
        }
        // at a rule's centre, that rule has h = 1
        for i in 0..9 {
            rb.centre(i, &mut c).unwrap();
            let mut h = [0.0; 9];
            rb.normalized_weights(&c, &mut h);
            for (j, hj) in h.iter().enumerate() {
                assert_eq!(*hj, if i == j { 1.0 } else { 0.0 });
            }
        }
    }

    #[test]
    fn bad_rule_bases_are_errors() {
        assert!(RuleBase::new(4, &[0, 0], &PEAKS, &[3, 3]).is_err());
        assert!(RuleBase::new(4, &[0, 4], &PEAKS, &[3, 3]).is_err());
        assert!(RuleBase::new(4, &[0, 1], &PEAKS, &[3, 2]).is_err());
        assert!(RuleBase::new(4, &[0, 1], &[0.0, 0.0, 1.0, 2.0], &[2, 2]).is_err());
        assert!(RuleBase::new(4, &[0], &[1.0], &[1]).is_err());
        assert!(RuleBase::<f64>::new(4, &[], &[], &[]).is_err());
        // counts whose sum wraps around to the number of peaks: an error, not a panic
        assert!(RuleBase::new(2, &[0, 1], &[0.0, 1.0], &[usize::MAX, 3]).is_err());
        assert!(RuleBase::new(2, &[0, 1], &[0.0, 1.0], &[usize::MAX, 1]).is_err());
    }

    proptest! {
        #[test]
        fn fast_weights_equal_the_direct_ones(z1 in -12.0f64..12.0, z2 in -12.0f64..12.0, z3 in -4.0f64..4.0, pick in 0usize..8) {
            let peaks = [-2.0, 0.5, -1.0, 0.0, 1.0, 3.0, -1.0, 1.0];
            let rb = RuleBase::new(3, &[2, 0, 1], &peaks, &[2, 4, 2]).unwrap();
            // also exactly at peaks and outside the shoulders
            let mut z = [z1, z2, z3];
            z[pick % 3] = peaks[pick];
            let (mut fast, mut slow) = ([0.0; 16], [0.0; 16]);
            let sf = rb.weights(&z, &mut fast);
            let ss = rb.weights_per_rule(&z, &mut slow);
            prop_assert_eq!(sf, ss);
            prop_assert_eq!(fast, slow);
        }

        #[test]
        fn shaped_bases_normalize_and_trapezoids_take_the_sparse_path(z1 in -4.0f64..4.0, z2 in -4.0f64..4.0) {
            use crate::membership::Shape;
            let peaks = [-1.0, 0.0, 1.0, -2.0, 2.0];
            let widths = [0.2, 0.1, 0.3, 0.5, 0.5];
            let slopes = [1.0, 2.0, 1.5, 2.0, 2.0];
            for shapes in [[Shape::Trapezoid, Shape::Triangle], [Shape::Gaussian, Shape::Bell], [Shape::Trapezoid, Shape::Bell]] {
                let rb = RuleBase::with_shapes(2, &[0, 1], &peaks, &[3, 2], &shapes, &widths, &slopes).unwrap();
                let (mut fast, mut slow) = ([0.0; 6], [0.0; 6]);
                prop_assert_eq!(rb.weights(&[z1, z2], &mut fast), rb.weights_per_rule(&[z1, z2], &mut slow));
                prop_assert_eq!(fast, slow);
                // independently: rule i = (set i / 2 of z1, set i % 2 of z2),
                // each grade from the shape's own formula
                for i in 0..6 {
                    let g1 = shapes[0].grade(&peaks[..3], &widths[..3], &slopes[..3], i / 2, z1);
                    let g2 = shapes[1].grade(&peaks[3..], &widths[3..], &slopes[3..], i % 2, z2);
                    prop_assert_eq!(fast[i], g1 * g2);
                }
                // partitions take the sparse path
                let sparse = rb.weights_sparse(&[z1, z2], &mut slow).1.is_some();
                prop_assert_eq!(sparse, shapes.iter().all(|s| s.is_partition()));
                let mut h = [0.0; 6];
                rb.normalized_weights(&[z1, z2], &mut h);
                prop_assert!((h.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            }
        }

        #[test]
        fn odometer_path_equals_the_direct_one(z in proptest::collection::vec(-3.0f64..3.0, 5)) {
            let peaks = [-1.0, 1.0, -2.0, 0.0, 2.0, -1.0, 1.0, -0.5, 0.5, -1.0, 0.0, 1.0];
            let rb = RuleBase::new(5, &[0, 1, 2, 3, 4], &peaks, &[2, 3, 2, 2, 3]).unwrap();
            let (mut fast, mut slow) = ([0.0; 72], [0.0; 72]);
            prop_assert_eq!(rb.weights(&z, &mut fast), rb.weights_per_rule(&z, &mut slow));
            prop_assert_eq!(fast, slow);
        }

        #[test]
        fn weights_sum_to_one(z1 in -10.0f64..10.0, z2 in -10.0f64..10.0, z3 in -3.0f64..3.0) {
            // three premises, uneven partitions
            let peaks = [-2.0, 0.5, -1.0, 0.0, 1.0, 3.0, -1.0, 1.0];
            let rb = RuleBase::new(3, &[2, 0, 1], &peaks, &[2, 4, 2]).unwrap();
            prop_assert_eq!(rb.rule_count(), 16);
            let mut h = [0.0; 16];
            let sum = rb.normalized_weights(&[z1, z2, z3], &mut h);
            prop_assert!((sum - 1.0).abs() < 1e-12);
            let hs: f64 = h.iter().sum();
            prop_assert!((hs - 1.0).abs() < 1e-12);
            prop_assert!(h.iter().all(|x| (0.0..=1.0 + 1e-15).contains(x)));
        }
    }
}
