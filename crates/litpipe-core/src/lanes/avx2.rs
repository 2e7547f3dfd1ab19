//! Lanes in AVX registers, written with `std::arch` intrinsics, for the pipeline's functions
//! compiled with AVX2: [`Avx2x16`], sixteen lanes in two registers (two independent chains,
//! which hide the latency of the divisions and square roots better than one: eight lanes in
//! one register measured 13-19% slower for Phong), and [`Avx2x8`], eight lanes in one, for
//! groups that would fill half of sixteen.
//!
//! [`Lanes<16>`] leaves the choice of vector instructions to LLVM, which fully unrolls its
//! loops and then packs the scalar operations back into vectors (the SLP vectoriser). Over
//! the long dependency chains of interpolation and the illumination equation that packing is
//! fragile: lanes get shuffled between registers and spilled one at a time. Here every
//! operation is the one instruction that computes it per lane, so the code is what it reads.
//!
//! Every operation is the same IEEE operation per lane as `f32`'s (no fused multiply-add, no
//! approximate reciprocal), so the results are bit for bit those of [`Lanes<16>`] and of the
//! scalar path. The one liberty: [`Real::max`] of `+0` and `-0` may give either zero, as
//! `f32::max` may; every zero it can make only reaches `pow` (where `x <= 0` gives the same
//! result) or a clamp to `[0, 1]`.
//!
//! Safety: the type's operations execute AVX instructions. It is only used inside functions
//! compiled with `#[target_feature(enable = "avx2")]`, which the pipeline calls after
//! `SimdLevel::is_supported` (its `simd_fns!` functions); the `#[inline(always)]` operations
//! are inlined there, and the intrinsics with them.

use super::{Lanes, Real, Wide, pow_one_whole_exponent};
use std::arch::x86_64::*;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// `8 R` `f32` lanes in `R` AVX registers. Only for code compiled with AVX2 (module docs).
#[derive(Debug, Clone, Copy)]
pub struct Avx2<const R: usize>([__m256; R]);

/// Sixteen lanes in two registers.
pub type Avx2x16 = Avx2<2>;

/// Eight lanes in one register: for groups that fill at most half of an [`Avx2x16`].
pub type Avx2x8 = Avx2<1>;

/// Applies a one- or two-operand intrinsic to each register.
macro_rules! each {
    ($f:ident, $a:expr) => {{
        let a = $a;
        let mut r = a.0;
        for i in 0..R {
            // Safety: AVX is enabled where this type is used (module docs). (Some of the
            // functions are this module's safe wrappers.)
            #[allow(unused_unsafe)]
            let v = unsafe { $f(a.0[i]) };
            r[i] = v;
        }
        Avx2(r)
    }};
    ($f:ident, $a:expr, $b:expr) => {{
        let (a, b) = ($a, $b);
        let mut r = a.0;
        for i in 0..R {
            // Safety: as above.
            #[allow(unused_unsafe)]
            let v = unsafe { $f(a.0[i], b.0[i]) };
            r[i] = v;
        }
        Avx2(r)
    }};
}

macro_rules! binop {
    ($trait:ident, $fn:ident, $intrinsic:ident) => {
        impl<const R: usize> $trait for Avx2<R> {
            type Output = Avx2<R>;
            #[inline(always)]
            fn $fn(self, o: Avx2<R>) -> Avx2<R> {
                each!($intrinsic, self, o)
            }
        }
    };
}
binop!(Add, add, _mm256_add_ps);
binop!(Sub, sub, _mm256_sub_ps);
binop!(Mul, mul, _mm256_mul_ps);
binop!(Div, div, _mm256_div_ps);

impl<const R: usize> Neg for Avx2<R> {
    type Output = Avx2<R>;
    #[inline(always)]
    fn neg(self) -> Avx2<R> {
        // Flips the sign bit, as `-x` does.
        each!(_mm256_xor_ps, self, Avx2::<R>::all(-0.0))
    }
}

#[inline(always)]
fn cmp_gt(a: __m256, b: __m256) -> __m256 {
    // Safety: as in `each!`.
    unsafe { _mm256_cmp_ps::<_CMP_GT_OQ>(a, b) }
}
#[inline(always)]
fn cmp_ge(a: __m256, b: __m256) -> __m256 {
    // Safety: as in `each!`.
    unsafe { _mm256_cmp_ps::<_CMP_GE_OQ>(a, b) }
}
#[inline(always)]
fn cmp_eq(a: __m256, b: __m256) -> __m256 {
    // Safety: as in `each!`.
    unsafe { _mm256_cmp_ps::<_CMP_EQ_OQ>(a, b) }
}
/// `a` where `b` is NaN, else `m`.
#[inline(always)]
fn unless_nan(m: __m256, a: __m256, b: __m256) -> __m256 {
    // Safety: as in `each!`.
    unsafe { _mm256_blendv_ps(m, a, _mm256_cmp_ps::<_CMP_UNORD_Q>(b, b)) }
}
#[inline(always)]
fn sqrt(a: __m256) -> __m256 {
    // Safety: as in `each!`.
    unsafe { _mm256_sqrt_ps(a) }
}

impl<const R: usize> Avx2<R> {
    /// Every lane `v`.
    #[inline(always)]
    fn all(v: f32) -> Self {
        // Safety: as in `each!`.
        Avx2([unsafe { _mm256_set1_ps(v) }; R])
    }

    /// Whether every lane of mask `m` is set (`all`) or any is.
    #[inline(always)]
    fn mask_bits(m: Self, all: bool) -> bool {
        let mut acc = m.0[0];
        for i in 1..R {
            // Safety: as in `each!`.
            acc = unsafe {
                if all {
                    _mm256_and_ps(acc, m.0[i])
                } else {
                    _mm256_or_ps(acc, m.0[i])
                }
            };
        }
        // Safety: as in `each!`.
        let bits = unsafe { _mm256_movemask_ps(acc) };
        if all { bits == 0xff } else { bits != 0 }
    }
}

impl<const R: usize> Real for Avx2<R>
where
    Avx2<R>: ToLanes,
{
    #[inline(always)]
    fn splat(v: f32) -> Self {
        Self::all(v)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        // `maxps(a, b)` is `a > b ? a : b`, so `b` where either is NaN; `f32::max` gives the
        // operand that is not NaN, so `a` where `b` is NaN.
        let m = each!(_mm256_max_ps, self, o);
        let mut r = m.0;
        for (i, r) in r.iter_mut().enumerate() {
            *r = unless_nan(m.0[i], self.0[i], o.0[i]);
        }
        Avx2(r)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        each!(sqrt, self)
    }
    #[inline(always)]
    fn powf(self, e: Self) -> Self {
        // `Lanes::powf`'s choice: one whole exponent in every lane squares here, in registers;
        // anything else goes through `Lanes`, which gives every lane `pow`'s result.
        // Safety: as in `each!`.
        let e0 = unsafe { _mm_cvtss_f32(_mm256_castps256_ps128(e.0[0])) };
        let same = Self::mask_bits(each!(cmp_eq, e, Self::splat(e0)), true);
        if same && let Some(r) = pow_one_whole_exponent(self, e0) {
            return r;
        }
        self.pow_lanes(e)
    }
    #[inline(always)]
    fn where_positive(c: Self, a: Self) -> Self {
        each!(_mm256_and_ps, each!(cmp_gt, c, Self::splat(0.0)), a)
    }
    #[inline(always)]
    fn where_ge(x: Self, y: Self, a: Self) -> Self {
        each!(_mm256_and_ps, each!(cmp_ge, x, y), a)
    }
    #[inline(always)]
    fn any_positive(self) -> bool {
        Self::mask_bits(each!(cmp_gt, self, Self::splat(0.0)), false)
    }
    #[inline(always)]
    fn all_finite(self) -> bool {
        // `x - x` is 0 for finite `x` and NaN for infinities and NaN.
        #[allow(clippy::eq_op)]
        let d = self - self;
        Self::mask_bits(each!(cmp_eq, d, Self::splat(0.0)), true)
    }
}

/// `pow` through [`Lanes`] of the same width, for what [`Avx2`] does not square itself.
pub trait ToLanes {
    /// `self^e` per lane, as `Lanes::powf`.
    fn pow_lanes(self, e: Self) -> Self;
}

/// `byte(unit(v))` per lane (`pipeline::output`): `maxps(v, 0)` is 0 where `v` is NaN, as
/// `unit` gives; then the clamp to 1, the scale, the half and the truncation.
#[inline(always)]
fn byte(v: __m256) -> __m256i {
    // Safety: as in `each!`.
    unsafe {
        let v = _mm256_min_ps(_mm256_max_ps(v, _mm256_setzero_ps()), _mm256_set1_ps(1.0));
        _mm256_cvttps_epi32(_mm256_add_ps(
            _mm256_mul_ps(v, _mm256_set1_ps(255.0)),
            _mm256_set1_ps(0.5),
        ))
    }
}

macro_rules! wide {
    ($r:literal, $n:literal) => {
        impl Wide<$n> for Avx2<$r> {
            #[inline(always)]
            fn from_array(a: [f32; $n]) -> Self {
                let mut r = Avx2::<$r>::all(0.0).0;
                for (i, r) in r.iter_mut().enumerate() {
                    // Safety: as in `each!`; the pointer addresses 8 floats of `a`.
                    *r = unsafe { _mm256_loadu_ps(a.as_ptr().add(8 * i)) };
                }
                Avx2(r)
            }
            #[inline(always)]
            fn to_array(self) -> [f32; $n] {
                let mut a = [0.0f32; $n];
                for (i, r) in self.0.iter().enumerate() {
                    // Safety: as in `each!`; the pointer addresses 8 floats of `a`.
                    unsafe { _mm256_storeu_ps(a.as_mut_ptr().add(8 * i), *r) };
                }
                a
            }

            #[inline(always)]
            fn pack_linear(r: Self, g: Self, b: Self) -> [u32; $n] {
                let mut packed = [0u32; $n];
                for i in 0..$r {
                    // Safety: as in `each!`; the pointer addresses 8 of `packed`'s entries.
                    unsafe {
                        let (r, g, b) = (byte(r.0[i]), byte(g.0[i]), byte(b.0[i]));
                        let rgb = _mm256_or_si256(
                            r,
                            _mm256_or_si256(_mm256_slli_epi32::<8>(g), _mm256_slli_epi32::<16>(b)),
                        );
                        _mm256_storeu_si256(packed.as_mut_ptr().add(8 * i).cast(), rgb);
                    }
                }
                packed
            }
        }

        impl ToLanes for Avx2<$r> {
            #[inline(always)]
            fn pow_lanes(self, e: Self) -> Self {
                Self::from_array(Lanes(self.to_array()).powf(Lanes(e.to_array())).0)
            }
        }
    };
}
wide!(2, 16);
wide!(1, 8);

#[cfg(test)]
mod tests {
    use super::*;

    const SPECIAL: [f32; 16] = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.5,
        1e-40,
        -1e-40,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NAN,
        f32::MAX,
        f32::MIN_POSITIVE,
        3.0,
        1e30,
        -2.5,
        0.999,
    ];

    /// `b` rotated by `k` lanes: every pair of special values meets in some rotation.
    fn rotated(k: usize) -> [f32; 16] {
        std::array::from_fn(|i| SPECIAL[(i + k) % 16])
    }

    /// Each operation's result for `W` (`Avx2x16` or `Avx2x8`) and for `Lanes<N>` (the
    /// reference, `f32`'s operations per lane).
    #[target_feature(enable = "avx2")]
    fn both<W: Wide<N>, const N: usize>(
        a: [f32; N],
        b: [f32; N],
    ) -> Vec<(&'static str, [f32; N], [f32; N])> {
        let (x, y) = (W::from_array(a), W::from_array(b));
        let (u, v) = (Lanes(a), Lanes(b));
        let base = a.map(|a| a.abs().min(2.0));
        let exponents: [f32; N] = std::array::from_fn(|i| [0.0, 1.0, 2.0, 32.0, 7.5, 64.0][i % 6]);
        let bool_lanes = |b: bool| [if b { 1.0 } else { 0.0 }; N];
        vec![
            ("add", (x + y).to_array(), (u + v).0),
            ("sub", (x - y).to_array(), (u - v).0),
            ("mul", (x * y).to_array(), (u * v).0),
            ("div", (x / y).to_array(), (u / v).0),
            ("neg", (-x).to_array(), (-u).0),
            ("max", x.max(y).to_array(), u.max(v).0),
            ("sqrt", x.sqrt().to_array(), u.sqrt().0),
            (
                "where_positive",
                W::where_positive(x, y).to_array(),
                Lanes::where_positive(u, v).0,
            ),
            (
                "where_ge",
                W::where_ge(x, y, x).to_array(),
                Lanes::where_ge(u, v, u).0,
            ),
            (
                "any_positive",
                bool_lanes(x.any_positive()),
                bool_lanes(u.any_positive()),
            ),
            (
                "all_finite",
                bool_lanes(x.all_finite()),
                bool_lanes(u.all_finite()),
            ),
            (
                "pack_linear",
                W::pack_linear(x, y, x * y).map(f32::from_bits),
                Lanes::pack_linear(u, v, u * v).map(f32::from_bits),
            ),
            (
                "pow, mixed exponents",
                W::from_array(base)
                    .powf(W::from_array(exponents))
                    .to_array(),
                Lanes(base).powf(Lanes(exponents)).0,
            ),
            (
                "pow, one exponent",
                W::from_array(base).powf(W::splat(32.0)).to_array(),
                Lanes(base).powf(Lanes::splat(32.0)).0,
            ),
            (
                "pow, one fractional exponent",
                W::from_array(base).powf(W::splat(7.5)).to_array(),
                Lanes(base).powf(Lanes::splat(7.5)).0,
            ),
        ]
    }

    /// `both`'s results with the lanes as vectors, to check either width alike.
    type Results = Vec<(&'static str, Vec<f32>, Vec<f32>)>;
    fn as_vecs<const N: usize>(r: Vec<(&'static str, [f32; N], [f32; N])>) -> Results {
        r.into_iter()
            .map(|(op, g, w)| (op, g.to_vec(), w.to_vec()))
            .collect()
    }

    #[test]
    fn every_operation_gives_the_bits_of_f32s() {
        if !(is_x86_feature_detected!("avx2")) {
            eprintln!("no AVX2 here: nothing to compare");
            return;
        }
        for k in 0..16 {
            let (a, b) = (SPECIAL, rotated(k));
            let half = |v: [f32; 16], h: usize| -> [f32; 8] { v[8 * h..][..8].try_into().unwrap() };
            // Safety: AVX2 was detected above.
            let mut cases = vec![(
                a.to_vec(),
                b.to_vec(),
                as_vecs(unsafe { both::<Avx2x16, 16>(a, b) }),
            )];
            for h in 0..2 {
                let (a, b) = (half(a, h), half(b, h));
                // Safety: as above.
                cases.push((
                    a.to_vec(),
                    b.to_vec(),
                    as_vecs(unsafe { both::<Avx2x8, 8>(a, b) }),
                ));
            }
            for (a, b, results) in cases {
                for (op, got, want) in results {
                    for i in 0..a.len() {
                        let (g, w) = (got[i], want[i]);
                        // `max` of two zeros may give either zero (module docs).
                        let zeros = op == "max" && a[i] == 0.0 && b[i] == 0.0;
                        let same = g.to_bits() == w.to_bits() || (g.is_nan() && w.is_nan());
                        assert!(
                            same || (zeros && g == 0.0),
                            "{op}({}, {}) = {g} where f32 gives {w} ({} lanes)",
                            a[i],
                            b[i],
                            a.len()
                        );
                    }
                }
            }
        }
    }
}
