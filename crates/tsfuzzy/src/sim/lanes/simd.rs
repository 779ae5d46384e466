//! A row of eight `f64` lanes as vector values, for the batched runs
//! (`sim/lanes/`, whose private module this is): the [`Simd`] trait and its
//! implementations, [`Plain`] (an array, any CPU) and, on x86-64,
//! [`Avx512`] (the eight in one 512-bit register) and [`Avx2`] (four of
//! them in one 256-bit register: a step runs once for each half, so that
//! its values fit AVX2's sixteen registers; in two registers each, eight
//! lanes at once made the compiler spill a third of its instructions to
//! the stack).
//!
//! Every operation is the IEEE operation of each lane on its own, so each
//! gives the numbers of the scalar code bit for bit: `+ - * /` round as the
//! scalar instructions do, no multiply and add are fused, comparisons are
//! Rust's (false when a lane is NaN; `!=` true), `abs` and the negation
//! touch the sign bit only, and a select picks one of two finished values.
//! `lanes_tests.rs` runs the batches with each implementation against the
//! scalar runs.
//!
//! With the dispatch in `isa.rs` this is the crate's only `unsafe` code:
//! the intrinsics, and loading and storing a row. The vector types are
//! private to `sim/lanes/`, which makes their values only inside its step
//! compiled for their instruction set, called only after the CPU was
//! checked for it (`Batch::step`).
//!
//! NaN payloads: where two different NaNs meet in one operation, which one
//! survives follows the operand order the compiler chose, in the scalar code
//! and here alike; the tests compare the bits of every number, NaNs
//! included, and pass with this compiler. Printed results (`NaN`) do not
//! depend on it.

// lane and component loops index several arrays in step
#![allow(clippy::needless_range_loop)]

/// How many lanes a [`Row`] has (a [`Simd`] value holds [`Simd::LANES`]
/// of them).
pub(super) const W: usize = 8;

/// One number per lane.
pub(super) type Row = [f64; W];

/// The lanes of a [`Row`] (all of them, or [`Simd::LANES`]) and the
/// per-lane operations the batch needs.
pub(super) trait Simd: Copy {
    /// A per-lane condition.
    type Mask: Copy;
    /// The lanes of a [`Row`] a value holds: all [`W`], or a part (AVX2's
    /// four, so that a step's values fit its sixteen registers). Operations
    /// read and write these lanes only; [`Simd::bools`] is false for the
    /// others.
    const LANES: core::ops::Range<usize> = 0..W;
    fn load(a: &Row) -> Self;
    fn store(self, a: &mut Row);
    fn splat(v: f64) -> Self;
    fn add(self, o: Self) -> Self;
    fn sub(self, o: Self) -> Self;
    fn mul(self, o: Self) -> Self;
    fn div(self, o: Self) -> Self;
    fn neg(self) -> Self;
    fn abs(self) -> Self;
    /// `self <= o` (false for NaN).
    fn le(self, o: Self) -> Self::Mask;
    /// `self < o`.
    fn lt(self, o: Self) -> Self::Mask;
    /// `self >= o`.
    fn ge(self, o: Self) -> Self::Mask;
    /// `self > o`.
    fn gt(self, o: Self) -> Self::Mask;
    /// `self == o`.
    fn eq(self, o: Self) -> Self::Mask;
    /// `self != o` (true for NaN).
    fn ne(self, o: Self) -> Self::Mask;
    /// `!(self <= o)` (true for NaN).
    fn not_le(self, o: Self) -> Self::Mask;
    /// The condition false in every lane.
    fn none() -> Self::Mask;
    fn not(m: Self::Mask) -> Self::Mask;
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    fn or(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// Whether the condition of any of [`Simd::LANES`] holds.
    fn any(m: Self::Mask) -> bool;
    /// The lanes' conditions as an array.
    fn bools(m: Self::Mask) -> [bool; W];
    /// Per lane, `if m { a } else { b }`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
}

/// The lanes as a plain array, one operation per lane (any CPU).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Plain(Row);

impl Plain {
    #[inline(always)]
    fn map(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut r = [0.0; W];
        for l in 0..W {
            r[l] = f(self.0[l], o.0[l]);
        }
        Plain(r)
    }

    #[inline(always)]
    fn test(self, o: Self, f: impl Fn(f64, f64) -> bool) -> [bool; W] {
        let mut r = [false; W];
        for l in 0..W {
            r[l] = f(self.0[l], o.0[l]);
        }
        r
    }
}

impl Simd for Plain {
    type Mask = [bool; W];
    #[inline(always)]
    fn load(a: &Row) -> Self {
        Plain(*a)
    }
    #[inline(always)]
    fn store(self, a: &mut Row) {
        *a = self.0;
    }
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Plain([v; W])
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        self.map(o, |a, b| a + b)
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        self.map(o, |a, b| a - b)
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        self.map(o, |a, b| a * b)
    }
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        self.map(o, |a, b| a / b)
    }
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(self, |a, _| -a)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        self.map(self, |a, _| a.abs())
    }
    #[inline(always)]
    fn le(self, o: Self) -> [bool; W] {
        self.test(o, |a, b| a <= b)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> [bool; W] {
        self.test(o, |a, b| a < b)
    }
    #[inline(always)]
    fn ge(self, o: Self) -> [bool; W] {
        self.test(o, |a, b| a >= b)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> [bool; W] {
        self.test(o, |a, b| a > b)
    }
    #[inline(always)]
    fn eq(self, o: Self) -> [bool; W] {
        self.test(o, |a, b| a == b)
    }
    #[inline(always)]
    fn ne(self, o: Self) -> [bool; W] {
        self.test(o, |a, b| a != b)
    }
    #[inline(always)]
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    fn not_le(self, o: Self) -> [bool; W] {
        self.test(o, |a, b| !(a <= b))
    }
    #[inline(always)]
    fn none() -> [bool; W] {
        [false; W]
    }
    #[inline(always)]
    fn not(m: [bool; W]) -> [bool; W] {
        m.map(|b| !b)
    }
    #[inline(always)]
    fn and(a: [bool; W], b: [bool; W]) -> [bool; W] {
        core::array::from_fn(|l| a[l] && b[l])
    }
    #[inline(always)]
    fn or(a: [bool; W], b: [bool; W]) -> [bool; W] {
        core::array::from_fn(|l| a[l] || b[l])
    }
    #[inline(always)]
    fn any(m: [bool; W]) -> bool {
        m.iter().any(|&b| b)
    }
    #[inline(always)]
    fn bools(m: [bool; W]) -> [bool; W] {
        m
    }
    #[inline(always)]
    fn select(m: [bool; W], a: Self, b: Self) -> Self {
        let mut r = [0.0; W];
        for l in 0..W {
            r[l] = if m[l] { a.0[l] } else { b.0[l] };
        }
        Plain(r)
    }
}

#[cfg(target_arch = "x86_64")]
pub(super) use avx2::Avx2;
#[cfg(target_arch = "x86_64")]
pub(super) use avx512::Avx512;

#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
mod avx512 {
    use super::{Row, Simd, W};
    use core::arch::x86_64::*;

    /// The lanes in one AVX-512 register. Only values made inside a function
    /// compiled with AVX-512F, DQ and VL (`#[target_feature]`), on a CPU
    /// checked for them, may use it: `lanes/isa.rs` calls such a function only
    /// after `is_x86_feature_detected!`.
    #[derive(Clone, Copy, Debug)]
    pub(in crate::sim::lanes) struct Avx512(__m512d);

    // SAFETY (every `unsafe` below): an `Avx512` value exists only inside
    // the batch's step compiled for AVX-512 (`lanes/isa.rs`, `step_avx512`),
    // which runs only where `is_x86_feature_detected!` found AVX-512F, DQ
    // and VL; the operations are inlined into it, and the intrinsics with
    // them.
    impl Simd for Avx512 {
        type Mask = __mmask8;
        #[inline(always)]
        fn load(a: &Row) -> Self {
            // SAFETY: `a` is 8 readable `f64`s; `loadu` needs no alignment.
            Avx512(unsafe { _mm512_loadu_pd(a.as_ptr()) })
        }
        #[inline(always)]
        fn store(self, a: &mut Row) {
            // SAFETY: `a` is 8 writable `f64`s; `storeu` needs no alignment.
            unsafe { _mm512_storeu_pd(a.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn splat(v: f64) -> Self {
            Avx512(unsafe { _mm512_set1_pd(v) })
        }
        #[inline(always)]
        fn add(self, o: Self) -> Self {
            Avx512(unsafe { _mm512_add_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn sub(self, o: Self) -> Self {
            Avx512(unsafe { _mm512_sub_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn mul(self, o: Self) -> Self {
            Avx512(unsafe { _mm512_mul_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn div(self, o: Self) -> Self {
            Avx512(unsafe { _mm512_div_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn neg(self) -> Self {
            Avx512(unsafe { _mm512_xor_pd(self.0, _mm512_set1_pd(-0.0)) })
        }
        #[inline(always)]
        fn abs(self) -> Self {
            Avx512(unsafe { _mm512_abs_pd(self.0) })
        }
        #[inline(always)]
        fn le(self, o: Self) -> __mmask8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_LE_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn lt(self, o: Self) -> __mmask8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn ge(self, o: Self) -> __mmask8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_GE_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn gt(self, o: Self) -> __mmask8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_GT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn eq(self, o: Self) -> __mmask8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn ne(self, o: Self) -> __mmask8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_NEQ_UQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn not_le(self, o: Self) -> __mmask8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_NLE_UQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn none() -> __mmask8 {
            0
        }
        #[inline(always)]
        fn not(m: __mmask8) -> __mmask8 {
            !m
        }
        #[inline(always)]
        fn and(a: __mmask8, b: __mmask8) -> __mmask8 {
            a & b
        }
        #[inline(always)]
        fn or(a: __mmask8, b: __mmask8) -> __mmask8 {
            a | b
        }
        #[inline(always)]
        fn any(m: __mmask8) -> bool {
            m != 0
        }
        #[inline(always)]
        fn bools(m: __mmask8) -> [bool; W] {
            core::array::from_fn(|l| m >> l & 1 == 1)
        }
        #[inline(always)]
        fn select(m: __mmask8, a: Self, b: Self) -> Self {
            // lanes of `m` from `a`, the others from `b`
            Avx512(unsafe { _mm512_mask_blend_pd(m, b.0, a.0) })
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
mod avx2 {
    use super::{Row, Simd, W};
    use core::arch::x86_64::*;

    /// Half of the lanes, `H` = 0 (lanes 0 to 3) or 1 (4 to 7), in one AVX
    /// register: a step runs once for each half. Only values made inside a
    /// function compiled with AVX2 (`#[target_feature]`), on a CPU checked
    /// for it, may use it: `lanes/isa.rs` calls such a function only after
    /// `is_x86_feature_detected!`.
    #[derive(Clone, Copy, Debug)]
    pub(in crate::sim::lanes) struct Avx2<const H: usize>(__m256d);

    /// A condition per lane: all ones or all zeros, as the comparisons give.
    #[derive(Clone, Copy, Debug)]
    pub(in crate::sim::lanes) struct Mask(__m256d);

    const _: () = assert!(W == 8);

    macro_rules! binary {
        ($name:ident, $op:ident) => {
            #[inline(always)]
            fn $name(self, o: Self) -> Self {
                unsafe { Avx2($op(self.0, o.0)) }
            }
        };
    }

    macro_rules! compare {
        ($name:ident, $pred:ident) => {
            #[inline(always)]
            fn $name(self, o: Self) -> Mask {
                unsafe { Mask(_mm256_cmp_pd::<$pred>(self.0, o.0)) }
            }
        };
    }

    macro_rules! logic {
        ($name:ident, $op:ident) => {
            #[inline(always)]
            fn $name(a: Mask, b: Mask) -> Mask {
                unsafe { Mask($op(a.0, b.0)) }
            }
        };
    }

    // SAFETY (every `unsafe` below): an `Avx2` value exists only inside the
    // batch's step compiled for AVX2 (`lanes/isa.rs`, `step_avx2`), which runs
    // only where `is_x86_feature_detected!` found AVX2; the operations are
    // inlined into it, and the intrinsics with them.
    impl<const H: usize> Simd for Avx2<H> {
        type Mask = Mask;
        const LANES: core::ops::Range<usize> = 4 * H..4 * H + 4;
        #[inline(always)]
        fn load(a: &Row) -> Self {
            const { assert!(H < 2) };
            let half = &a[4 * H..4 * H + 4];
            // SAFETY: `half` is 4 readable `f64`s; `loadu` needs no alignment.
            unsafe { Avx2(_mm256_loadu_pd(half.as_ptr())) }
        }
        #[inline(always)]
        fn store(self, a: &mut Row) {
            const { assert!(H < 2) };
            let half = &mut a[4 * H..4 * H + 4];
            // SAFETY: `half` is 4 writable `f64`s; `storeu` needs no alignment.
            unsafe { _mm256_storeu_pd(half.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn splat(v: f64) -> Self {
            unsafe { Avx2(_mm256_set1_pd(v)) }
        }
        binary!(add, _mm256_add_pd);
        binary!(sub, _mm256_sub_pd);
        binary!(mul, _mm256_mul_pd);
        binary!(div, _mm256_div_pd);
        #[inline(always)]
        fn neg(self) -> Self {
            unsafe { Avx2(_mm256_xor_pd(self.0, _mm256_set1_pd(-0.0))) }
        }
        #[inline(always)]
        fn abs(self) -> Self {
            unsafe { Avx2(_mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0)) }
        }
        compare!(le, _CMP_LE_OQ);
        compare!(lt, _CMP_LT_OQ);
        compare!(ge, _CMP_GE_OQ);
        compare!(gt, _CMP_GT_OQ);
        compare!(eq, _CMP_EQ_OQ);
        compare!(ne, _CMP_NEQ_UQ);
        compare!(not_le, _CMP_NLE_UQ);
        #[inline(always)]
        fn none() -> Mask {
            unsafe { Mask(_mm256_setzero_pd()) }
        }
        #[inline(always)]
        fn not(m: Mask) -> Mask {
            unsafe {
                Mask(_mm256_xor_pd(
                    m.0,
                    _mm256_castsi256_pd(_mm256_set1_epi64x(-1)),
                ))
            }
        }
        logic!(and, _mm256_and_pd);
        logic!(or, _mm256_or_pd);
        #[inline(always)]
        fn any(m: Mask) -> bool {
            unsafe { _mm256_movemask_pd(m.0) != 0 }
        }
        #[inline(always)]
        fn bools(m: Mask) -> [bool; W] {
            let bits = unsafe { _mm256_movemask_pd(m.0) } << (4 * H);
            core::array::from_fn(|l| bits >> l & 1 == 1)
        }
        #[inline(always)]
        fn select(m: Mask, a: Self, b: Self) -> Self {
            // lanes of `m` from `a`, the others from `b`
            unsafe { Avx2(_mm256_blendv_pd(b.0, a.0, m.0)) }
        }
    }
}
