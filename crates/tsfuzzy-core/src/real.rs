//! The float type of the run-time scheme: [`Real`], implemented for `f32`
//! and `f64` over `libm`.
//!
//! Everything a controller does at each sample (membership, rules, the
//! dead-zone and its inverses, the estimator and adaptive laws, the control
//! laws, RK4) is generic over `T: Real` with one code path for both types,
//! so the `f32` controller of a Cortex-M4F and the `f64` one of the
//! simulator are the same source. The design-time pieces (poles,
//! Lyapunov, eigenvalues) stay `f64`: they run once, on the host or at
//! start-up, and their results are converted with [`Real::from_f64`].

use core::fmt::Debug;
use core::iter::Sum;
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// A floating-point type the run-time scheme can compute in (`f32` or
/// `f64`). Literals are written with [`Real::lit`].
pub trait Real:
    Copy
    + Default
    + Debug
    + PartialEq
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + Sum
    + Send
    + Sync
    + 'static
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// Not a number.
    const NAN: Self;
    /// The type's name, for reports (`"f32"` or `"f64"`).
    const NAME: &'static str;

    /// The nearest value of this type (rounding for `f32`).
    fn from_f64(x: f64) -> Self;
    /// The value as an `f64` (exact for both types).
    fn to_f64(self) -> f64;
    /// A literal: `T::lit(0.5)`. Same as [`Real::from_f64`].
    #[inline]
    fn lit(x: f64) -> Self {
        Self::from_f64(x)
    }
    /// `|x|`.
    fn abs(self) -> Self;
    /// `e^x`.
    fn exp(self) -> Self;
    /// `tanh x`.
    fn tanh(self) -> Self;
    /// `x^y`.
    fn powf(self, y: Self) -> Self;
    /// Neither infinite nor NaN.
    fn is_finite(self) -> bool;
    /// NaN.
    fn is_nan(self) -> bool;
}

macro_rules! impl_real {
    ($t:ty, $name:literal, $abs:path, $exp:path, $tanh:path, $pow:path) => {
        impl Real for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const NAN: Self = <$t>::NAN;
            const NAME: &'static str = $name;
            #[inline]
            fn from_f64(x: f64) -> Self {
                x as $t
            }
            #[inline]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline]
            fn abs(self) -> Self {
                $abs(self)
            }
            #[inline]
            fn exp(self) -> Self {
                $exp(self)
            }
            #[inline]
            fn tanh(self) -> Self {
                $tanh(self)
            }
            #[inline]
            fn powf(self, y: Self) -> Self {
                $pow(self, y)
            }
            #[inline]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
            #[inline]
            fn is_nan(self) -> bool {
                <$t>::is_nan(self)
            }
        }
    };
}

impl_real!(f64, "f64", libm::fabs, libm::exp, libm::tanh, libm::pow);
impl_real!(f32, "f32", libm::fabsf, libm::expf, libm::tanhf, libm::powf);

/// Converts a slice of `f64` into `out` (as long as the shorter of the two).
#[inline]
pub fn convert_slice<T: Real>(from: &[f64], out: &mut [T]) {
    for (o, x) in out.iter_mut().zip(from) {
        *o = T::from_f64(*x);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn both<T: Real>() {
        assert_eq!(T::lit(-2.5).abs(), T::lit(2.5));
        assert_eq!(T::ZERO.exp(), T::ONE);
        assert_eq!(T::ZERO.tanh(), T::ZERO);
        assert_eq!(T::lit(2.0).powf(T::lit(3.0)), T::lit(8.0));
        assert!(T::NAN.is_nan() && !T::NAN.is_finite());
        assert!((T::lit(1.0).tanh().to_f64() - libm::tanh(1.0)).abs() < 1e-7);
    }

    #[test]
    fn f32_and_f64_agree_on_the_basics() {
        both::<f32>();
        both::<f64>();
        assert_eq!(<f32 as Real>::from_f64(0.1), 0.1f32);
        assert_eq!(<f32 as Real>::NAME, "f32");
        let mut out = [0.0f32; 2];
        convert_slice(&[1.5, -0.25, 9.0], &mut out);
        assert_eq!(out, [1.5, -0.25]);
    }
}
