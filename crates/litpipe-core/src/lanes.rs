//! Numbers that are one pixel wide or many pixels wide, so that the illumination equation is
//! written once ([`crate::lighting`]) and evaluated either per pixel or 8 or 16 pixels at a
//! time.
//!
//! [`Real`] is implemented by `f32` and by [`Lanes<N>`] ([`F32x8`], [`F32x16`]), lanes stored as
//! an array whose operations are plain per-lane loops: inside a function compiled with AVX2 or
//! AVX-512 LLVM turns each into one or two vector instructions. On x86-64 the AVX2 functions use
//! `Avx2x16` instead, the same operations written with intrinsics (see `avx2.rs` for why).
//! [`Wide`] converts either to and from arrays. Every operation is the same IEEE
//! operation per lane (no fused multiply-add, no approximate reciprocal), so an `N`-wide
//! evaluation gives bit-for-bit the result of `N` scalar ones on every SIMD level.
//!
//! A loop over lanes only vectorises if nothing in it stops LLVM: no `as` conversions that
//! check for overflow, no branches that cannot become selects, and no closure or
//! `array::from_fn` that is not inlined (it would be compiled without the target feature).

use glam::Vec3;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// `Lanes<N>` whose lane `i` is `$e`. A plain indexed loop, not `array::from_fn`: the loop
/// inlines into the AVX2 and AVX-512 functions and becomes vector instructions, `from_fn` does
/// not.
macro_rules! lanes {
    (|$i:ident| $e:expr) => {{
        let mut r = [0.0f32; N];
        #[allow(clippy::needless_range_loop)]
        for $i in 0..N {
            r[$i] = $e;
        }
        Lanes(r)
    }};
}

/// A real number per lane.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// Every lane `v`.
    fn splat(v: f32) -> Self;
    /// The larger of the two, per lane (`f32::max`).
    fn max(self, other: Self) -> Self;
    /// Square root per lane.
    fn sqrt(self) -> Self;
    /// `self^e` per lane for `self >= 0` ([`pow`]).
    fn powf(self, e: Self) -> Self;
    /// `a` where `c > 0`, else 0, per lane.
    fn where_positive(c: Self, a: Self) -> Self;
    /// `a` where `x >= y`, else 0, per lane.
    fn where_ge(x: Self, y: Self, a: Self) -> Self;
    /// Whether any lane is `> 0` (NaN is not): for skipping work whose result would be
    /// exactly zero in every lane.
    fn any_positive(self) -> bool;
    /// Whether every lane is finite.
    fn all_finite(self) -> bool;
}

impl Real for f32 {
    #[inline(always)]
    fn splat(v: f32) -> Self {
        v
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f32::max(self, other)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }
    #[inline(always)]
    fn powf(self, e: Self) -> Self {
        pow(self, e)
    }
    #[inline(always)]
    fn where_positive(c: Self, a: Self) -> Self {
        if c > 0.0 { a } else { 0.0 }
    }
    #[inline(always)]
    fn where_ge(x: Self, y: Self, a: Self) -> Self {
        if x >= y { a } else { 0.0 }
    }
    #[inline(always)]
    fn any_positive(self) -> bool {
        self > 0.0
    }
    #[inline(always)]
    fn all_finite(self) -> bool {
        self.is_finite()
    }
}

/// [`Real`] numbers of `N` lanes that convert to and from arrays: the pipeline's SIMD code is
/// generic over them, so that a level can bring its own lane type.
pub trait Wide<const N: usize>: Real {
    /// Lane `i` is `a[i]`.
    fn from_array(a: [f32; N]) -> Self;
    /// The lanes in order.
    fn to_array(self) -> [f32; N];
    /// Linear bytes of colours `(r, g, b)` packed as `r | g << 8 | b << 16` per lane: each
    /// channel `round(255 clamp(v, 0, 1))` with NaN as 0, exactly as
    /// `pipeline::output::packed_lanes` computes it.
    #[inline(always)]
    fn pack_linear(r: Self, g: Self, b: Self) -> [u32; N] {
        crate::pipeline::output::packed_lanes(&r.to_array(), &g.to_array(), &b.to_array())
    }
}

impl<const N: usize> Wide<N> for Lanes<N> {
    #[inline(always)]
    fn from_array(a: [f32; N]) -> Self {
        Lanes(a)
    }
    #[inline(always)]
    fn to_array(self) -> [f32; N] {
        self.0
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2;
#[cfg(target_arch = "x86_64")]
pub(crate) use avx2::{Avx2x8, Avx2x16};

/// `N` `f32` lanes.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(64))]
pub struct Lanes<const N: usize>(pub [f32; N]);

/// Eight lanes: one AVX2 register.
pub type F32x8 = Lanes<8>;
/// Sixteen lanes: one AVX-512 register.
pub type F32x16 = Lanes<16>;

impl<const N: usize> Default for Lanes<N> {
    fn default() -> Self {
        Lanes([0.0; N])
    }
}

macro_rules! lanewise {
    ($trait:ident, $fn:ident, $op:tt) => {
        impl<const N: usize> $trait for Lanes<N> {
            type Output = Lanes<N>;
            #[inline(always)]
            fn $fn(self, o: Lanes<N>) -> Lanes<N> {
                lanes!(|i| self.0[i] $op o.0[i])
            }
        }
    };
}
lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);
lanewise!(Div, div, /);

impl<const N: usize> Neg for Lanes<N> {
    type Output = Lanes<N>;
    #[inline(always)]
    fn neg(self) -> Lanes<N> {
        lanes!(|i| -self.0[i])
    }
}

impl<const N: usize> Real for Lanes<N> {
    #[inline(always)]
    fn splat(v: f32) -> Self {
        Lanes([v; N])
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        lanes!(|i| f32::max(self.0[i], o.0[i]))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        lanes!(|i| self.0[i].sqrt())
    }
    #[inline(always)]
    fn powf(self, e: Self) -> Self {
        let e0 = e.0[0];
        if e.0
            .iter()
            .fold(true, |same, &ei| same & (ei.to_bits() == e0.to_bits()))
        {
            // One exponent in every lane (one material): the choice between the two ways of
            // `pow` is made once, and the squarings' count is a loop over the exponent's bits.
            if let Some(r) = pow_one_whole_exponent(self, e0) {
                return r;
            }
            return lanes!(|i| pow_exp_log(self.0[i], e.0[i]));
        }
        // Lanes of different materials: each lane as `pow` computes it. Squaring for every
        // lane's bits with a factor of exactly 1 where a lane's bit is clear gives each lane
        // the products of its own exponent, so the results equal the scalar ones. A lane
        // whose bits are done (or that takes the other way) squares 1 from then on, so that
        // no product is subnormal here either.
        let mut whole = [0u32; N];
        let mut floor = [0.0f32; N];
        let mut is_whole = [false; N];
        for i in 0..N {
            if let Some(n) = whole_exponent(e.0[i]) {
                (whole[i], floor[i], is_whole[i]) = (n, squaring_floor(n), true);
            }
        }
        let mut base = lanes!(|i| if !is_whole[i] {
            1.0
        } else if self.0[i] >= floor[i] {
            self.0[i]
        } else {
            0.0
        });
        let mut r = Lanes::splat(1.0);
        let bits = u32::BITS - whole.iter().fold(0, |all, &n| all | n).leading_zeros();
        for bit in 0..bits {
            r = lanes!(|i| r.0[i]
                * if (whole[i] >> bit) & 1 == 1 {
                    base.0[i]
                } else {
                    1.0
                });
            base = lanes!(|i| if whole[i] >> bit > 1 {
                base.0[i] * base.0[i]
            } else {
                1.0
            });
        }
        let general = lanes!(|i| pow_exp_log(self.0[i], e.0[i]));
        lanes!(|i| if is_whole[i] { r.0[i] } else { general.0[i] })
    }
    #[inline(always)]
    fn where_positive(c: Self, a: Self) -> Self {
        lanes!(|i| if c.0[i] > 0.0 { a.0[i] } else { 0.0 })
    }
    #[inline(always)]
    fn where_ge(x: Self, y: Self, a: Self) -> Self {
        lanes!(|i| if x.0[i] >= y.0[i] { a.0[i] } else { 0.0 })
    }
    #[inline(always)]
    fn any_positive(self) -> bool {
        // `fold` rather than `any`, which stops early and so does not vectorise.
        self.0.iter().fold(false, |any, &v| any | (v > 0.0))
    }
    #[inline(always)]
    fn all_finite(self) -> bool {
        self.0.iter().fold(true, |all, &v| all & v.is_finite())
    }
}

/// A 3-vector of lanes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct V3<R> {
    /// x per lane.
    pub x: R,
    /// y per lane.
    pub y: R,
    /// z per lane.
    pub z: R,
}

impl<R: Real> V3<R> {
    /// Every lane `v`.
    #[inline(always)]
    pub fn splat(v: Vec3) -> Self {
        V3 {
            x: R::splat(v.x),
            y: R::splat(v.y),
            z: R::splat(v.z),
        }
    }
    /// The dot product per lane, summed x, then y, then z.
    #[inline(always)]
    pub fn dot(self, o: Self) -> R {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// The length per lane.
    #[inline(always)]
    pub fn length(self) -> R {
        self.dot(self).sqrt()
    }
    /// Unit length where the length is positive, zero elsewhere.
    #[inline(always)]
    pub fn normalize_or_zero(self) -> Self {
        let len = self.length();
        let inv = R::where_positive(len, R::splat(1.0) / len);
        self * inv
    }
    /// Scales every lane.
    #[inline(always)]
    pub fn scale(self, s: R) -> Self {
        self * s
    }
}

impl<R: Real> Add for V3<R> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        V3 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
}
impl<R: Real> Sub for V3<R> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        V3 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
}
impl<R: Real> Mul for V3<R> {
    type Output = Self;
    /// Per channel.
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        V3 {
            x: self.x * o.x,
            y: self.y * o.y,
            z: self.z * o.z,
        }
    }
}
impl<R: Real> Mul<R> for V3<R> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, s: R) -> Self {
        V3 {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
}
impl<R: Real> Div<R> for V3<R> {
    type Output = Self;
    #[inline(always)]
    fn div(self, s: R) -> Self {
        V3 {
            x: self.x / s,
            y: self.y / s,
            z: self.z / s,
        }
    }
}
impl<R: Real> Neg for V3<R> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        V3 {
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }
}

impl From<Vec3> for V3<f32> {
    #[inline(always)]
    fn from(v: Vec3) -> Self {
        V3 {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}
impl From<V3<f32>> for Vec3 {
    #[inline(always)]
    fn from(v: V3<f32>) -> Self {
        Vec3::new(v.x, v.y, v.z)
    }
}

impl<const N: usize> V3<Lanes<N>> {
    /// Lane `i` as a `Vec3`.
    #[inline(always)]
    pub fn lane(&self, i: usize) -> Vec3 {
        Vec3::new(self.x.0[i], self.y.0[i], self.z.0[i])
    }
}

/// `x^e` for `x >= 0` and finite `e >= 0`, with operations every SIMD level has (no libm call,
/// no table), so that eight or sixteen lanes compile to straight vector code:
///
/// - for a whole exponent up to [`MAX_SQUARED`] (shininess is usually one), by repeated
///   squaring: a handful of multiplications, relative error at most `(n - 1) 2^-24` (one
///   rounding per multiplication, doubled by each later squaring: 3.8e-6 at 64, 1.8e-6 at
///   32); bases whose power would be below `2^-60` or so give 0, so that no product is
///   subnormal (subnormal arithmetic is slow on many CPUs);
/// - otherwise as `2^(e log2 x)`, with polynomial `log2` and `exp2`, relative error below 2e-6
///   for the exponents materials use; `x^e` underflows to 0 below `2^-126`.
///
/// `0^0 = 1`, `0^e = 0`.
#[inline(always)]
pub fn pow(x: f32, e: f32) -> f32 {
    match whole_exponent(e) {
        Some(n) => pow_whole(if x >= squaring_floor(n) { x } else { 0.0 }, n),
        None => pow_exp_log(x, e),
    }
}

/// The largest exponent [`pow`] computes by repeated squaring.
pub const MAX_SQUARED: u32 = 64;

/// `e` as a whole number if it is one and at most [`MAX_SQUARED`].
#[inline(always)]
fn whole_exponent(e: f32) -> Option<u32> {
    // `e as u32` is exact here: 0 <= e <= 64 and whole.
    (e >= 0.0 && e <= MAX_SQUARED as f32 && e == e.trunc()).then_some(e as u32)
}

/// The smallest base [`pow_whole`] takes for exponent `n`, `2^-floor(120 / n)`: at or above
/// it every product of the squaring is at least `2^-120`, never subnormal (subnormal
/// arithmetic is slow on many CPUs). Bases below it give 0, where the true power is below
/// `2^-60` for any `n` up to [`MAX_SQUARED`], invisible. A power of two from a small table:
/// cheap, and the same for every SIMD level.
#[inline(always)]
fn squaring_floor(n: u32) -> f32 {
    // `floor(120 / n)` from a table: an integer division per `pow` is slow.
    const SHIFTS: [u32; MAX_SQUARED as usize + 1] = {
        let mut t = [0; MAX_SQUARED as usize + 1];
        let mut n = 1;
        while n <= MAX_SQUARED as usize {
            t[n] = 120 / n as u32;
            n += 1;
        }
        t
    };
    match SHIFTS.get(n as usize) {
        Some(&k) if n > 0 => f32::from_bits((127 - k) << 23),
        _ => 0.0,
    }
}

/// `x^e` in every lane for one exponent `e`, if [`pow`] squares for it: the bases below the
/// floor flushed to 0, then [`pow_whole`]. The one such path for every lane type.
#[inline(always)]
fn pow_one_whole_exponent<R: Real>(x: R, e: f32) -> Option<R> {
    let n = whole_exponent(e)?;
    Some(pow_whole(R::where_ge(x, R::splat(squaring_floor(n)), x), n))
}

/// `x^n` by repeated squaring: `x^(2^k)` for each bit `k` of `n`, multiplied into the result
/// from the lowest bit up. The same multiplications in the same order for one lane or many.
#[inline(always)]
fn pow_whole<R: Real>(x: R, n: u32) -> R {
    let mut r = R::splat(1.0);
    let mut base = x;
    let mut n = n;
    while n != 0 {
        if n & 1 == 1 {
            r = r * base;
        }
        n >>= 1;
        if n != 0 {
            base = base * base;
        }
    }
    r
}

/// `x^e` as `2^(e log2 x)` for `x >= 0`: 1 at `0^0`, 0 at `0^e`. Every special case is a select
/// after the arithmetic rather than a branch around it, so that a loop over lanes vectorises.
#[inline(always)]
fn pow_exp_log(x: f32, e: f32) -> f32 {
    let r = exp2(e * log2(x));
    let at_zero = if e == 0.0 { 1.0 } else { 0.0 };
    if x > 0.0 { r } else { at_zero }
}

/// `log2 x` for positive, normal `x` (finite garbage otherwise).
#[inline(always)]
fn log2(x: f32) -> f32 {
    let bits = x.to_bits();
    let exponent = ((bits >> 23) & 0xff) as i32 - 127;
    let m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000); // in [1, 2)
    let big = m > std::f32::consts::SQRT_2;
    let m = if big { m * 0.5 } else { m };
    let exponent = exponent + i32::from(big);
    // log(m) = 2 atanh(t) with t = (m - 1) / (m + 1), |t| <= 0.1716: four odd terms, fitted
    // by weighted least squares for the absolute error (3.5e-10 before rounding to f32, as
    // small as the series' first five terms give).
    let t = (m - 1.0) / (m + 1.0);
    let t2 = t * t;
    let series = t * (1.0 + t2 * (0.333_334_2 + t2 * (0.199_869 + t2 * 0.149_673_7)));
    exponent as f32 + series * (2.0 * std::f32::consts::LOG2_E)
}

/// `2^y`, 0 below -126.
#[inline(always)]
fn exp2(y: f32) -> f32 {
    let underflow = y < -126.0;
    // Clamped so that the conversion below is exact; not `clamp`, which keeps NaN (here NaN
    // becomes -127).
    #[allow(clippy::manual_clamp)]
    let y = y.max(-127.0).min(127.0);
    // k = floor(y + 1/2) by truncating a positive number; f in [-1/2, 1/2]. Not `as i32`,
    // whose checks for NaN and overflow keep a loop over lanes from vectorising.
    // Safety: y + 128.5 lies in [1.5, 255.5] after the clamp, finite and in range of i32.
    let k = unsafe { (y + 128.5).to_int_unchecked::<i32>() } - 128;
    let f = y - k as f32;
    // 2^f = 1 + f P(f) for |f| <= 1/2, P of degree 4 fitted for the relative error
    // (minimax, as Cephes' `exp2f` with one term fewer; below 3e-7 in f32).
    let p = 1.305_559_8e-3;
    let p = p * f + 9.678_145e-3;
    let p = p * f + 5.551_623e-2;
    let p = p * f + 2.402_210_6e-1;
    let p = p * f + 6.931_461e-1;
    let r = (1.0 + f * p) * f32::from_bits(((k + 127) as u32) << 23);
    if underflow { 0.0 } else { r }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pow_matches_libm_closely() {
        let mut worst = 0.0f64;
        for i in 0..=2000 {
            let x = i as f32 / 2000.0;
            for e in [0.5f32, 1.0, 2.0, 7.5, 20.0, 32.0, 80.0, 128.0, 500.0] {
                let want = (x as f64).powf(e as f64);
                let got = pow(x, e) as f64;
                // Relative error where the value is visible, absolute below that.
                let err = (got - want).abs() / want.max(1e-3);
                worst = worst.max(err);
            }
        }
        // 1.2e-6 with the polynomials of `log2` and `exp2`, most of it the rounding of
        // `e log2 x` in f32 for large exponents: a polynomial a degree short would fail.
        assert!(worst < 2e-6, "worst relative error {worst}");
        assert_eq!(pow(0.0, 0.0), 1.0);
        assert_eq!(pow(0.0, 3.0), 0.0);
        assert_eq!(pow(1.0, 50.0), 1.0);
        assert_eq!(pow(2.0, 3.0), 8.0);
        assert_eq!(pow(1e-30, 10.0), 0.0);
    }

    #[test]
    fn whole_exponents_are_squared_accurately() {
        // Every whole exponent `pow` squares, over a fine grid of the bases that matter for a
        // highlight, against the bound of one rounding per multiplication, doubled by each
        // later squaring: `(n - 1) 2^-24`, relative, wherever the power is not flushed.
        let mut worst = 0.0f64;
        for n in 0..=MAX_SQUARED {
            let bound = (n.max(1) - 1) as f64 * 2f64.powi(-24) + 1e-12;
            for i in 0..=100_000 {
                let x = i as f32 / 100_000.0;
                let want = (x as f64).powi(n as i32);
                let got = pow(x, n as f32) as f64;
                if got == 0.0 && x > 0.0 {
                    // Flushed: only where the power is invisible.
                    assert!(want < 2f64.powi(-60), "{x}^{n} = {want} flushed to 0");
                    continue;
                }
                let err = if want == 0.0 {
                    got
                } else {
                    (got - want).abs() / want
                };
                assert!(err <= bound, "{x}^{n}: relative error {err} above {bound}");
                worst = worst.max(err);
                // And nothing subnormal on the way: the result is 0 or normal.
                assert!(
                    got == 0.0 || got >= f32::MIN_POSITIVE as f64,
                    "{x}^{n} = {got}"
                );
            }
        }
        // 3.1e-6 at n = 64 on this grid, against the exponential path's 1.2e-6: a squaring
        // short (x^(n-1)) is off by far more.
        assert!(
            worst > 1e-6 && worst < 3.8e-6,
            "worst relative error {worst}"
        );
        assert_eq!(pow(0.5, 3.0), 0.125);
        assert_eq!(pow(3.0, 4.0), 81.0);
        assert_eq!(pow(0.7, 1.0), 0.7);
        assert_eq!(pow(0.7, 0.0), 1.0);
        // Just past the largest squared exponent, the exponential path.
        assert_eq!(pow(0.9, 65.0), pow_exp_log(0.9, 65.0));
        assert_eq!(pow(0.9, 32.5), pow_exp_log(0.9, 32.5));
    }

    #[test]
    fn lanes_give_the_scalar_pow_for_one_exponent_and_for_mixed_ones() {
        let bases: [f32; 16] = [
            0.0, 1e-30, 0.03, 0.0741, 0.1, 0.25, 0.5, 0.75, 0.9, 0.99, 0.999, 1.0, 1.0000001,
            0.333, 0.6, 0.8,
        ];
        let exponents = [
            0.0f32, 1.0, 2.0, 5.0, 7.5, 32.0, 63.0, 64.0, 65.0, 100.0, 0.5,
        ];
        let x = Lanes::<16>(bases);
        for e in exponents {
            // One exponent in every lane.
            let got = x.powf(Lanes::splat(e));
            for (&b, g) in bases.iter().zip(got.0) {
                assert_eq!(g.to_bits(), pow(b, e).to_bits(), "{b}^{e}");
            }
        }
        // A different exponent in each lane: whole, fractional, zero and past the squared range.
        let mixed = Lanes::<16>(std::array::from_fn(|i| exponents[i % exponents.len()]));
        let got = x.powf(mixed);
        for ((&b, e), g) in bases.iter().zip(mixed.0).zip(got.0) {
            assert_eq!(g.to_bits(), pow(b, e).to_bits(), "{b}^{e}");
        }
    }

    #[test]
    fn eight_lanes_give_the_scalar_results() {
        let a = Lanes::<8>([0.0, 0.1, 0.25, 0.5, 0.75, 0.9, 0.999, 1.0]);
        let e = Lanes::<8>([0.0, 1.0, 2.0, 7.5, 32.0, 80.0, 128.0, 3.0]);
        let got = a.powf(e);
        for i in 0..8 {
            assert_eq!(got.0[i].to_bits(), pow(a.0[i], e.0[i]).to_bits());
        }
    }
}
