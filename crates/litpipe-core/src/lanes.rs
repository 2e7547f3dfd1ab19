//! Numbers that are one pixel wide or eight pixels wide, so that the illumination equation is
//! written once ([`crate::lighting`]) and evaluated either per pixel or eight pixels at a time.
//!
//! [`Real`] is implemented by `f32` and by [`F32x8`], eight lanes stored as an array whose
//! operations are plain per-lane loops: inside a function compiled with AVX2 or AVX-512 LLVM
//! turns each into one vector instruction. Every operation is the same IEEE operation per lane
//! (no fused multiply-add, no approximate reciprocal), so an eight-wide evaluation gives
//! bit-for-bit the result of eight scalar ones on every SIMD level.

use glam::Vec3;
use std::ops::{Add, Div, Mul, Neg, Sub};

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
    /// `self^e` per lane (`f32::powf`).
    fn powf(self, e: Self) -> Self;
    /// `a` where `c > 0`, else 0, per lane.
    fn where_positive(c: Self, a: Self) -> Self;
    /// `a` where `x >= y`, else 0, per lane.
    fn where_ge(x: Self, y: Self, a: Self) -> Self;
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
        f32::powf(self, e)
    }
    #[inline(always)]
    fn where_positive(c: Self, a: Self) -> Self {
        if c > 0.0 { a } else { 0.0 }
    }
    #[inline(always)]
    fn where_ge(x: Self, y: Self, a: Self) -> Self {
        if x >= y { a } else { 0.0 }
    }
}

/// Eight `f32` lanes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C, align(32))]
pub struct F32x8(pub [f32; 8]);

macro_rules! lanewise {
    ($trait:ident, $fn:ident, $op:tt) => {
        impl $trait for F32x8 {
            type Output = F32x8;
            #[inline(always)]
            fn $fn(self, o: F32x8) -> F32x8 {
                F32x8(std::array::from_fn(|i| self.0[i] $op o.0[i]))
            }
        }
    };
}
lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);
lanewise!(Div, div, /);

impl Neg for F32x8 {
    type Output = F32x8;
    #[inline(always)]
    fn neg(self) -> F32x8 {
        F32x8(self.0.map(|v| -v))
    }
}

impl Real for F32x8 {
    #[inline(always)]
    fn splat(v: f32) -> Self {
        F32x8([v; 8])
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        F32x8(std::array::from_fn(|i| f32::max(self.0[i], o.0[i])))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F32x8(self.0.map(f32::sqrt))
    }
    #[inline(always)]
    fn powf(self, e: Self) -> Self {
        F32x8(std::array::from_fn(|i| f32::powf(self.0[i], e.0[i])))
    }
    #[inline(always)]
    fn where_positive(c: Self, a: Self) -> Self {
        F32x8(std::array::from_fn(
            |i| if c.0[i] > 0.0 { a.0[i] } else { 0.0 },
        ))
    }
    #[inline(always)]
    fn where_ge(x: Self, y: Self, a: Self) -> Self {
        F32x8(std::array::from_fn(|i| {
            if x.0[i] >= y.0[i] { a.0[i] } else { 0.0 }
        }))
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

impl V3<F32x8> {
    /// Lane `i` as a `Vec3`.
    #[inline(always)]
    pub fn lane(&self, i: usize) -> Vec3 {
        Vec3::new(self.x.0[i], self.y.0[i], self.z.0[i])
    }
}
