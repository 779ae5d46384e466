//! An experiment, not part of tsfuzzy (docs/performance.md, "A sin and cos
//! of our own"): a `sin`/`cos` that returns the platform library's bits
//! without its code. Each is evaluated to about 2^-64 relative error and
//! rounded; where the exact value may lie within 1/32 ulp of a rounding
//! midpoint (or outside 2^-27 <= |x| < 204/64), the library is called
//! instead. glibc rounds every other argument as we do if its own error
//! stays below 1/32 ulp; `glibc` below measures how close to a midpoint it
//! misrounds.
//!
//! ```text
//! python3 benchmarks/sincos_table.py > benchmarks/sincos_table.inc
//! rustc --edition 2021 -O benchmarks/sincos_experiment.rs -o /tmp/sincos
//! /tmp/sincos check 100000000 0 3.19   # ours against the library: fallbacks, differences
//! /tmp/sincos glibc 100000000 0 0.126  # the library's misroundings near midpoints
//! taskset -c 1 /tmp/sincos bench 0.1 1.0  # ns per value
//! ```
//!
//! The method: x = k/64 + t with |t| <= 1/128 (exact), then
//! sin x = S cos t + C sin t and cos x = C cos t - S sin t, with S, C the
//! table's sin and cos of k/64 (a 27-bit head plus a double tail), t split
//! into a 26-bit head (so that head times head is exact), Fast2Sum for the
//! leading sum, short Taylor polynomials for cos t - 1 and sin t - t, and
//! a second Fast2Sum for the error `e` of the rounded result `r`. The
//! bound on what the sums leave out is 2^-62 (|S or C| + |t|), five times
//! the one an operation-by-operation count gives.

#![allow(clippy::all)]

#[repr(C, align(64))]
struct Table([[u64; 8]; 256]);
static TABLE: Table = Table(include!("sincos_table.inc"));

const MASK: u64 = !((1u64 << 27) - 1); // keeps 26 significant bits
const S3: f64 = -1.0 / 6.0;
const S5: f64 = 1.0 / 120.0;
const S7: f64 = -1.0 / 5040.0;
const C4: f64 = 1.0 / 24.0;
const C6: f64 = -1.0 / 720.0;
const LIMIT: f64 = 204.0 / 64.0;
const TINY: f64 = 7.450580596923828e-9; // 2^-27: sin x = x, cos x = 1 below
const MAGIC: f64 = 6755399441055744.0; // 1.5 * 2^52: rounds to an integer
const E: f64 = 2.168404344971009e-19; // 2^-62
const DELTA: f64 = 1.0 / 32.0; // the margin for the library's own error, in ulps
const KEEP: f64 = 1.0 - 2.0 * DELTA;
const SIGN: u64 = 0x8000_0000_0000_0000;

/// The largest |e| for which `r` is the nearest double to `r + e` with
/// `DELTA` ulp to spare, less `err`: half an ulp of the binade just below
/// `r`'s bits (its own unless `r` is a power of two), so never too large.
#[inline(always)]
fn limit(r: f64, err: f64) -> f64 {
    let b = r.to_bits().wrapping_sub(1) & 0x7FF0_0000_0000_0000;
    f64::from_bits(b.wrapping_sub(53 << 52)) * KEEP - err
}

/// `(sin x, e_s, err_s, cos x, e_c, err_c)` before any test: the rounded
/// results, their errors and the bounds on what the errors miss.
#[inline(always)]
fn parts(x: f64) -> (f64, f64, f64, f64, f64, f64) {
    let ax = x.abs();
    let kf = ax.min(LIMIT) * 64.0 + MAGIC;
    let k = (kf.to_bits() & 255) as usize;
    let t = ax - (kf - MAGIC) * (1.0 / 64.0);
    let [s1, s2, c1, c2, s, c, es, ec] = TABLE.0[k].map(f64::from_bits);
    let t1 = f64::from_bits(t.to_bits() & MASK);
    let t2 = t - t1;
    let tt = t * t;
    let cm = tt * (-0.5 + tt * (C4 + tt * C6));
    let sm = t * tt * (S3 + tt * (S5 + tt * S7));
    let et = E * t.abs();
    // sin(a + t) = sin a cos t + cos a sin t
    let p = c1 * t1;
    let h = s1 + p;
    let he = p - (h - s1);
    let lo = he + (s2 + (c1 * t2 + (c2 * t + (s * cm + c * sm))));
    let rs = h + lo;
    let e_s = lo - (rs - h);
    // cos(a + t) = cos a cos t - sin a sin t
    let q = s1 * t1;
    let g = c1 - q;
    let ge = (c1 - g) - q;
    let lo2 = ge + (c2 - (s1 * t2 + (s2 * t - (c * cm - s * sm))));
    let rc = g + lo2;
    let e_c = lo2 - (rc - g);
    let rs = f64::from_bits(rs.to_bits() ^ (x.to_bits() & SIGN));
    (rs, e_s, es + et, rc, e_c, ec + et)
}

/// Ours, or `None` where the library must answer.
#[inline(always)]
fn fast(x: f64) -> Option<(f64, f64)> {
    let ax = x.abs();
    if !(ax < LIMIT) {
        return None;
    }
    if ax < TINY {
        return Some((x, 1.0));
    }
    let (rs, e_s, err_s, rc, e_c, err_c) = parts(x);
    if (e_s.abs() < limit(rs, err_s)) & (e_c.abs() < limit(rc, err_c)) {
        Some((rs, rc))
    } else {
        None
    }
}

#[inline(always)]
fn sin_cos(x: f64) -> (f64, f64) {
    match fast(x) {
        Some(v) => v,
        None => library(x),
    }
}

/// The library's (one `sincos` call: the compiler joins the two), and ours
/// for |x| < 2^-27 (the same values).
#[inline(never)]
fn library(x: f64) -> (f64, f64) {
    if x.abs() < TINY {
        (x, 1.0)
    } else {
        (x.sin(), x.cos())
    }
}

/// Four lanes with AVX2, the same operations as `parts` and `fast`.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::*;
    use core::arch::x86_64::*;

    #[target_feature(enable = "avx2")]
    unsafe fn limit4(r: __m256d, err: __m256d) -> __m256d {
        let b = _mm256_castpd_si256(r);
        let b = _mm256_and_si256(
            _mm256_sub_epi64(b, _mm256_set1_epi64x(1)),
            _mm256_set1_epi64x(0x7FF0_0000_0000_0000),
        );
        let h = _mm256_castsi256_pd(_mm256_sub_epi64(b, _mm256_set1_epi64x(53 << 52)));
        _mm256_sub_pd(_mm256_mul_pd(h, _mm256_set1_pd(KEEP)), err)
    }

    /// The sum of sin + cos over `n` arguments, four at a time.
    #[target_feature(enable = "avx2")]
    pub unsafe fn sum4(n: u64, lo: f64, hi: f64, fallback: bool) -> f64 {
        let mut acc = 0.0;
        for i in (0..n).step_by(4) {
            let xs = core::array::from_fn(|l| uniform(i + l as u64, lo, hi));
            let (s, c) = sin_cos4(&xs, fallback);
            acc += (s[0] + c[0]) + (s[1] + c[1]) + (s[2] + c[2]) + (s[3] + c[3]);
        }
        acc
    }

    /// `fallback: false` leaves the lanes the library should answer as
    /// they are (to time the vector part alone).
    #[target_feature(enable = "avx2")]
    #[inline]
    pub unsafe fn sin_cos4(x: &[f64; 4], fallback: bool) -> ([f64; 4], [f64; 4]) {
        let add = |a, b| _mm256_add_pd(a, b);
        let sub = |a, b| _mm256_sub_pd(a, b);
        let mul = |a, b| _mm256_mul_pd(a, b);
        let sp = |v| _mm256_set1_pd(v);
        let xv = _mm256_loadu_pd(x.as_ptr());
        let sign = sp(-0.0);
        let ax = _mm256_andnot_pd(sign, xv);
        let kf = add(mul(_mm256_min_pd(ax, sp(LIMIT)), sp(64.0)), sp(MAGIC));
        let t = sub(ax, mul(sub(kf, sp(MAGIC)), sp(1.0 / 64.0)));
        let ki = _mm256_and_si256(_mm256_castpd_si256(kf), _mm256_set1_epi64x(255));
        let base = TABLE.0.as_ptr() as *const f64;
        let row = |k: i64| base.add(8 * (k as usize & 255));
        let ks = [
            _mm256_extract_epi64::<0>(ki),
            _mm256_extract_epi64::<1>(ki),
            _mm256_extract_epi64::<2>(ki),
            _mm256_extract_epi64::<3>(ki),
        ];
        let r: [__m256d; 4] = core::array::from_fn(|l| _mm256_load_pd(row(ks[l])));
        let q: [__m256d; 4] = core::array::from_fn(|l| _mm256_load_pd(row(ks[l]).add(4)));
        // transpose the rows' halves [s1 s2 c1 c2] and [s c es ec]
        let (a01, b01) = (_mm256_unpacklo_pd(r[0], r[1]), _mm256_unpackhi_pd(r[0], r[1]));
        let (a23, b23) = (_mm256_unpacklo_pd(r[2], r[3]), _mm256_unpackhi_pd(r[2], r[3]));
        let s1 = _mm256_permute2f128_pd::<0x20>(a01, a23);
        let c1 = _mm256_permute2f128_pd::<0x31>(a01, a23);
        let s2 = _mm256_permute2f128_pd::<0x20>(b01, b23);
        let c2 = _mm256_permute2f128_pd::<0x31>(b01, b23);
        let (e01, f01) = (_mm256_unpacklo_pd(q[0], q[1]), _mm256_unpackhi_pd(q[0], q[1]));
        let (e23, f23) = (_mm256_unpacklo_pd(q[2], q[3]), _mm256_unpackhi_pd(q[2], q[3]));
        let s = _mm256_permute2f128_pd::<0x20>(e01, e23);
        let es = _mm256_permute2f128_pd::<0x31>(e01, e23);
        let c = _mm256_permute2f128_pd::<0x20>(f01, f23);
        let ec = _mm256_permute2f128_pd::<0x31>(f01, f23);
        let t1 = _mm256_and_pd(t, _mm256_castsi256_pd(_mm256_set1_epi64x(MASK as i64)));
        let t2 = sub(t, t1);
        let tt = mul(t, t);
        let cm = mul(tt, add(sp(-0.5), mul(tt, add(sp(C4), mul(tt, sp(C6))))));
        let sm = mul(mul(t, tt), add(sp(S3), mul(tt, add(sp(S5), mul(tt, sp(S7))))));
        let et = mul(sp(E), _mm256_andnot_pd(sign, t));
        let p = mul(c1, t1);
        let h = add(s1, p);
        let he = sub(p, sub(h, s1));
        let lo = add(he, add(s2, add(mul(c1, t2), add(mul(c2, t), add(mul(s, cm), mul(c, sm))))));
        let rs = add(h, lo);
        let e_s = sub(lo, sub(rs, h));
        let q = mul(s1, t1);
        let g = sub(c1, q);
        let ge = sub(sub(c1, g), q);
        let lo2 = add(ge, sub(c2, add(mul(s1, t2), sub(mul(s2, t), sub(mul(c, cm), mul(s, sm))))));
        let rc = add(g, lo2);
        let e_c = sub(lo2, sub(rc, g));
        let ok_s = _mm256_cmp_pd::<_CMP_LT_OQ>(_mm256_andnot_pd(sign, e_s), limit4(rs, add(es, et)));
        let ok_c = _mm256_cmp_pd::<_CMP_LT_OQ>(_mm256_andnot_pd(sign, e_c), limit4(rc, add(ec, et)));
        let in_range = _mm256_and_pd(
            _mm256_cmp_pd::<_CMP_LT_OQ>(ax, sp(LIMIT)),
            _mm256_cmp_pd::<_CMP_GE_OQ>(ax, sp(TINY)),
        );
        let ok = _mm256_movemask_pd(_mm256_and_pd(_mm256_and_pd(ok_s, ok_c), in_range));
        let (mut so, mut co) = ([0.0; 4], [0.0; 4]);
        _mm256_storeu_pd(so.as_mut_ptr(), _mm256_xor_pd(rs, _mm256_and_pd(xv, sign)));
        _mm256_storeu_pd(co.as_mut_ptr(), rc);
        if fallback && ok != 15 {
            for l in 0..4 {
                if ok >> l & 1 == 0 {
                    (so[l], co[l]) = library(x[l]);
                }
            }
        }
        (so, co)
    }
}

/// A reproducible uniform stream in [lo, hi).
#[inline(always)]
fn uniform(i: u64, lo: f64, hi: f64) -> f64 {
    let u = (i.wrapping_add(1)).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 11;
    lo + (u as f64) * (1.0 / 9007199254740992.0) * (hi - lo)
}

fn check(n: u64, lo: f64, hi: f64) {
    let (mut fallback, mut differ, mut differ4) = (0u64, 0u64, 0u64);
    let have_avx2 = cfg!(target_arch = "x86_64") && std::is_x86_feature_detected!("avx2");
    for i in 0..n {
        let x = uniform(i, lo, hi);
        let lib = (x.sin().to_bits(), x.cos().to_bits());
        match fast(x) {
            Some((s, c)) if (s.to_bits(), c.to_bits()) != lib => {
                differ += 1;
                if differ <= 5 {
                    eprintln!("differs at x = {x:e}: {s:e} {c:e}");
                }
            }
            Some(_) => {}
            None => fallback += 1,
        }
        #[cfg(target_arch = "x86_64")]
        if have_avx2 && i % 4 == 3 {
            let xs = [uniform(i - 3, lo, hi), uniform(i - 2, lo, hi), uniform(i - 1, lo, hi), x];
            let (s, c) = unsafe { avx2::sin_cos4(&xs, true) };
            for l in 0..4 {
                if (s[l].to_bits(), c[l].to_bits()) != (xs[l].sin().to_bits(), xs[l].cos().to_bits()) {
                    differ4 += 1;
                }
            }
        }
    }
    println!(
        "{n} arguments in [{lo}, {hi}): library called for {fallback} ({:.2} %); \
         results other than the library's: {differ} (scalar), {differ4} (AVX2, 4 lanes)",
        100.0 * fallback as f64 / n as f64
    );
}

/// Where the library's result is not the double nearest the exact value
/// (as far as ours can tell: only where our error bound is below 0.01
/// ulp, which is also how far off the distance may be), how close to the
/// midpoint that exact value was, at most.
fn glibc(n: u64, lo: f64, hi: f64) {
    let (mut miss, mut worst) = ([0u64; 2], [0.0f64; 2]);
    for i in 0..n {
        let x = uniform(i, lo, hi);
        if !(x.abs() < LIMIT && x.abs() >= TINY) {
            continue;
        }
        let (rs, e_s, err_s, rc, e_c, err_c) = parts(x);
        for (j, (r, e, err, lib)) in [(rs, e_s, err_s, x.sin()), (rc, e_c, err_c, x.cos())]
            .into_iter()
            .enumerate()
        {
            let half = limit(r, 0.0) / KEEP;
            if err < 0.01 * half && r.to_bits() != lib.to_bits() {
                miss[j] += 1;
                worst[j] = worst[j].max(0.5 - 0.5 * e.abs() / half);
            }
        }
    }
    println!(
        "{n} arguments in [{lo}, {hi}): the library's sin differs from the nearest double {} times, \
         at most {:.5} ulp from a midpoint; cos {} times, at most {:.5} ulp",
        miss[0], worst[0], miss[1], worst[1]
    );
}

fn bench(lo: f64, hi: f64) {
    const N: u64 = 10_000_000;
    let time = |name: &str, f: &dyn Fn(u64) -> f64| {
        let t0 = std::time::Instant::now();
        let acc = f(N);
        let ns = t0.elapsed().as_secs_f64() * 1e9 / N as f64;
        println!("  {name:<44} {ns:6.2} ns a value  ({acc:.3})");
    };
    for _ in 0..2 {
        time("the arguments alone", &|n| (0..n).map(|i| uniform(i, lo, hi)).sum());
        time("library sin and cos", &|n| {
            (0..n).map(|i| uniform(i, lo, hi)).map(|x| x.sin() + x.cos()).sum()
        });
        time("ours, scalar (library where it must)", &|n| {
            (0..n).map(|i| uniform(i, lo, hi)).map(|x| { let (s, c) = sin_cos(x); s + c }).sum()
        });
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            for fallback in [false, true] {
                let name = if fallback {
                    "ours, AVX2, 4 lanes (library where it must)"
                } else {
                    "ours, AVX2, 4 lanes, never the library"
                };
                // SAFETY: the CPU has AVX2 (checked above)
                time(name, &|n| unsafe { avx2::sum4(n, lo, hi, fallback) });
            }
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let num = |i: usize, d: f64| args.get(i).and_then(|a| a.parse().ok()).unwrap_or(d);
    match args.get(1).map(String::as_str) {
        Some("check") => check(num(2, 1e7) as u64, num(3, 0.0), num(4, 3.19)),
        Some("glibc") => glibc(num(2, 1e7) as u64, num(3, 0.0), num(4, 3.19)),
        Some("bench") => bench(num(2, 0.1), num(3, 1.0)),
        _ => eprintln!("usage: sincos check|glibc N LO HI | bench LO HI"),
    }
}
