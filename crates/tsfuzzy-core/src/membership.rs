//! Membership functions (scheme §3, the paper's Figs. 2 and 3).
//!
//! The scheme's premises use *triangular partitions with saturating
//! shoulders* ([`triangular_partition`]): given ordered peaks
//! `c_1 < ... < c_K`, the first set is 1 left of `c_1`, the last is 1 right
//! of `c_K`, and the grades of all `K` sets sum to one on the whole line.
//! The other shapes ([`Membership`]) are for later extensions.

use crate::real::Real;

/// Grade of set `k` (0-based) of the triangular partition with `peaks`
/// (scheme §3):
///
/// - `k = 0`: 1 for `v <= c_1`, falling linearly to 0 at `c_2`;
/// - `0 < k < K-1`: a triangle with peak 1 at `c_k`, feet at its neighbours;
/// - `k = K-1`: 1 for `v >= c_K`, falling linearly to 0 at `c_{K-1}`.
///
/// Returns 0 for a `k` out of range or fewer than two peaks (never panics).
#[inline]
pub fn triangular_partition<T: Real>(peaks: &[T], k: usize, v: T) -> T {
    if peaks.len() < 2 {
        return T::ZERO;
    }
    let Some(&c) = peaks.get(k) else {
        return T::ZERO;
    };
    if v <= c {
        let Some(&l) = k.checked_sub(1).and_then(|i| peaks.get(i)) else {
            return T::ONE; // k = 0: the left shoulder
        };
        if v <= l {
            T::ZERO
        } else {
            (v - l) / (c - l)
        }
    } else {
        let Some(&r) = peaks.get(k + 1) else {
            return T::ONE; // k = K-1: the right shoulder
        };
        if v >= r {
            T::ZERO
        } else {
            (r - v) / (r - c)
        }
    }
}

/// Grade of set `k` of a *trapezoidal* partition: set `k` is 1 on its flat
/// top `[c_k - w_k, c_k + w_k]`, falls linearly to 0 at the next set's top
/// `c_{k+1} - w_{k+1}` (and rises likewise from the previous one's), the end
/// sets saturate. With every `w_k = 0` it is [`triangular_partition`];
/// like it, the grades sum to 1 everywhere. Needs `c_k + w_k < c_{k+1} -
/// w_{k+1}`.
#[inline]
pub fn trapezoid_partition<T: Real>(peaks: &[T], half_widths: &[T], k: usize, v: T) -> T {
    if peaks.len() < 2 {
        return T::ZERO;
    }
    let (Some(&c), Some(&w)) = (peaks.get(k), half_widths.get(k)) else {
        return T::ZERO;
    };
    let (lo, hi) = (c - w, c + w);
    if v < lo {
        let Some(&pc) = k.checked_sub(1).and_then(|i| peaks.get(i)) else {
            return T::ONE;
        };
        let prev = pc + half_widths.get(k - 1).copied().unwrap_or(T::ZERO);
        if v <= prev {
            T::ZERO
        } else {
            (v - prev) / (lo - prev)
        }
    } else if v <= hi {
        T::ONE
    } else {
        let Some(&nc) = peaks.get(k + 1) else {
            return T::ONE;
        };
        let next = nc - half_widths.get(k + 1).copied().unwrap_or(T::ZERO);
        if v >= next {
            T::ZERO
        } else {
            (next - v) / (next - hi)
        }
    }
}

/// The shape of one premise variable's sets (scheme §3 uses triangles).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Shape {
    /// [`triangular_partition`] over the peaks.
    #[default]
    Triangle,
    /// [`trapezoid_partition`]: peaks with flat-top half-widths.
    Trapezoid,
    /// Gaussians at the peaks with widths `sigma`.
    Gaussian,
    /// Generalized bells at the peaks with half-widths `a` and slopes `b`.
    Bell,
}

impl Shape {
    /// Whether at most two adjacent sets are non-zero anywhere and the
    /// grades sum to 1 (a partition of unity).
    pub fn is_partition(self) -> bool {
        matches!(self, Shape::Triangle | Shape::Trapezoid)
    }

    /// Grade of set `k` with centres `peaks`, widths and slopes (both as
    /// long as `peaks`; ignored where the shape has none).
    #[inline]
    pub fn grade<T: Real>(self, peaks: &[T], widths: &[T], slopes: &[T], k: usize, v: T) -> T {
        match self {
            Shape::Triangle => triangular_partition(peaks, k, v),
            Shape::Trapezoid => trapezoid_partition(peaks, widths, k, v),
            Shape::Gaussian => match (peaks.get(k), widths.get(k)) {
                (Some(&c), Some(&sigma)) => Membership::Gaussian { c, sigma }.grade(v),
                _ => T::ZERO,
            },
            Shape::Bell => match (peaks.get(k), widths.get(k), slopes.get(k)) {
                (Some(&c), Some(&a), Some(&b)) => Membership::Bell { a, b, c }.grade(v),
                _ => T::ZERO,
            },
        }
    }
}

/// A single membership function of one of the common shapes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Membership<T = f64> {
    /// Triangle with feet `a`, `c` and peak `b` (`a <= b <= c`).
    Triangle {
        /// Left foot.
        a: T,
        /// Peak.
        b: T,
        /// Right foot.
        c: T,
    },
    /// Trapezoid rising on `[a, b]`, 1 on `[b, c]`, falling on `[c, d]`.
    Trapezoid {
        /// Left foot.
        a: T,
        /// Left shoulder.
        b: T,
        /// Right shoulder.
        c: T,
        /// Right foot.
        d: T,
    },
    /// Gaussian `exp(-(v - c)^2 / (2 sigma^2))`.
    Gaussian {
        /// Centre.
        c: T,
        /// Width (> 0).
        sigma: T,
    },
    /// Generalized bell `1 / (1 + |(v - c) / a|^(2 b))`.
    Bell {
        /// Half width (> 0).
        a: T,
        /// Slope exponent (> 0).
        b: T,
        /// Centre.
        c: T,
    },
}

impl<T: Real> Membership<T> {
    /// The grade of `v`, in `[0, 1]` for valid parameters.
    pub fn grade(&self, v: T) -> T {
        match *self {
            Membership::Triangle { a, b, c } => Membership::Trapezoid { a, b, c: b, d: c }.grade(v),
            Membership::Trapezoid { a, b, c, d } => {
                if v < a || v > d {
                    T::ZERO
                } else if v < b {
                    (v - a) / (b - a)
                } else if v <= c {
                    T::ONE
                } else if v < d {
                    (d - v) / (d - c)
                } else {
                    // v == d with c == d
                    T::ONE
                }
            }
            Membership::Gaussian { c, sigma } => {
                let x = (v - c) / sigma;
                (T::lit(-0.5) * x * x).exp()
            }
            Membership::Bell { a, b, c } => {
                let x = ((v - c) / a).abs();
                T::ONE / (T::ONE + x.powf(T::lit(2.0) * b))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const PEAKS: [f64; 3] = [-core::f64::consts::PI, 0.0, core::f64::consts::PI];

    #[test]
    fn shoulders_saturate_and_peaks_are_one() {
        assert_eq!(triangular_partition(&PEAKS, 0, -10.0), 1.0);
        assert_eq!(triangular_partition(&PEAKS, 2, 10.0), 1.0);
        assert_eq!(triangular_partition(&PEAKS, 1, 10.0), 0.0);
        for k in 0..3 {
            assert_eq!(triangular_partition(&PEAKS, k, PEAKS[k]), 1.0);
        }
        // halfway between peaks: one half each
        let v = -core::f64::consts::FRAC_PI_2;
        assert!((triangular_partition(&PEAKS, 0, v) - 0.5).abs() < 1e-15);
        assert!((triangular_partition(&PEAKS, 1, v) - 0.5).abs() < 1e-15);
        assert_eq!(triangular_partition(&PEAKS, 2, v), 0.0);
        // out of range set or degenerate partition: 0, no panic
        assert_eq!(triangular_partition(&PEAKS, 3, 0.0), 0.0);
        assert_eq!(triangular_partition(&[1.0], 0, 0.0), 0.0);
    }

    #[test]
    fn other_shapes() {
        let t = Membership::Trapezoid {
            a: 0.0,
            b: 1.0,
            c: 2.0,
            d: 4.0,
        };
        assert_eq!(t.grade(-1.0), 0.0);
        assert_eq!(t.grade(0.5), 0.5);
        assert_eq!(t.grade(1.5), 1.0);
        assert_eq!(t.grade(3.0), 0.5);
        assert_eq!(t.grade(5.0), 0.0);
        let tri = Membership::Triangle {
            a: -1.0,
            b: 0.0,
            c: 1.0,
        };
        assert_eq!(tri.grade(0.0), 1.0);
        assert_eq!(tri.grade(0.25), 0.75);
        let g = Membership::Gaussian { c: 1.0, sigma: 2.0 };
        assert_eq!(g.grade(1.0), 1.0);
        assert!((g.grade(3.0) - (-0.5f64).exp()).abs() < 1e-15);
        let b = Membership::Bell {
            a: 2.0,
            b: 3.0,
            c: 0.0,
        };
        assert_eq!(b.grade(0.0), 1.0);
        assert!((b.grade(2.0) - 0.5).abs() < 1e-15);
    }

    fn sorted_peaks() -> impl Strategy<Value = std::vec::Vec<f64>> {
        proptest::collection::vec(0.01f64..5.0, 2..7).prop_map(|gaps| {
            let mut acc = -7.0;
            gaps.iter()
                .map(|g| {
                    acc += g;
                    acc
                })
                .collect()
        })
    }

    proptest! {
        #[test]
        fn trapezoid_partition_sums_to_one_and_reduces_to_triangles(peaks in sorted_peaks(), v in -50.0f64..50.0, frac in 0.0f64..0.45) {
            // half-widths a fraction of the smallest gap keep the tops apart
            let gap = peaks.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
            let w: std::vec::Vec<f64> = peaks.iter().map(|_| frac * gap).collect();
            let sum: f64 = (0..peaks.len()).map(|k| trapezoid_partition(&peaks, &w, k, v)).sum();
            prop_assert!((sum - 1.0).abs() < 1e-12, "sum {sum}");
            let zero = std::vec![0.0; peaks.len()];
            for k in 0..peaks.len() {
                let a = trapezoid_partition(&peaks, &zero, k, v);
                let b = triangular_partition(&peaks, k, v);
                prop_assert!((a - b).abs() < 1e-12);
            }
        }

        #[test]
        fn partition_sums_to_one_everywhere(peaks in sorted_peaks(), v in -50.0f64..50.0) {
            let sum: f64 = (0..peaks.len()).map(|k| triangular_partition(&peaks, k, v)).sum();
            prop_assert!((sum - 1.0).abs() < 1e-12, "sum {sum}");
            for k in 0..peaks.len() {
                let g = triangular_partition(&peaks, k, v);
                prop_assert!((0.0..=1.0).contains(&g));
            }
        }
    }
}
