//! The view volume and the viewport, as every stage from the vertex stage on sees them: the
//! outcodes of clip-space points against the near and far planes and the guard band (`clip`
//! cuts the triangles they flag), the viewport's tile grid, and the perspective divide and
//! viewport transform with snapping to the 16.8 fixed-point grid (`setup`'s edge functions
//! are exact on it). The vertex stage computes a vertex's outcode and snapped position once,
//! and clipping and setup use the same functions for the vertices they make, so a shared
//! vertex gets the same bits everywhere.

use glam::{Vec2, Vec4};

/// Sub-pixel bits of the fixed-point grid.
pub(crate) const SUBPIXEL_BITS: u32 = 8;
/// One pixel in fixed point.
pub(crate) const ONE: i64 = 1 << SUBPIXEL_BITS;
/// Half a pixel in fixed point: the offset of a pixel centre.
pub(crate) const HALF: i64 = ONE / 2;
/// Tile side in pixels.
pub(crate) const TILE: u32 = 64;
/// The guard band reaches this many pixels beyond each side of the viewport.
const GUARD_PIXELS: f32 = 8192.0;

/// The viewport: image size, tile grid and guard band.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Viewport {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Tiles across.
    pub tiles_x: u32,
    /// Tiles down.
    pub tiles_y: u32,
    /// Guard band half-extent in NDC units (the viewport is 1).
    pub guard: Vec2,
}

impl Viewport {
    /// The viewport of a `width` x `height` image.
    pub fn new(width: u32, height: u32) -> Self {
        Viewport {
            width,
            height,
            tiles_x: width.div_ceil(TILE),
            tiles_y: height.div_ceil(TILE),
            guard: Vec2::new(
                1.0 + 2.0 * GUARD_PIXELS / width as f32,
                1.0 + 2.0 * GUARD_PIXELS / height as f32,
            ),
        }
    }

    /// Number of tiles.
    pub fn n_tiles(&self) -> usize {
        (self.tiles_x * self.tiles_y) as usize
    }
}

/// A vertex after the perspective divide and the viewport transform, snapped. `repr(C)`: the
/// vertex stage's AVX2 path writes it as four 4-byte lanes.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[repr(C)]
pub(crate) struct ScreenVertex {
    /// 16.8 fixed-point pixel coordinates, row 0 at the top; below 2^23 in magnitude inside
    /// the guard band.
    pub xy: [i32; 2],
    /// Window depth in [0, 1].
    pub z: f32,
    /// `1 / w`.
    pub inv_w: f32,
}

/// Divides clip-space `p` by `w` and maps it to the viewport, snapped; `None` where the
/// result is not finite or `w <= 0`. Every vertex, clipped or not, goes through this one
/// function, so a vertex shared by several triangles snaps to the same point in each.
#[inline]
pub(crate) fn project(p: Vec4, viewport: &Viewport) -> Option<ScreenVertex> {
    let (w, h) = (viewport.width as f32, viewport.height as f32);
    let iw = 1.0 / p.w;
    // Perspective divide, then the viewport transform with row 0 at the top.
    let sx = (p.x * iw * 0.5 + 0.5) * w;
    let sy = (0.5 - p.y * iw * 0.5) * h;
    let sz = p.z * iw * 0.5 + 0.5;
    if !(sx.is_finite() && sy.is_finite() && sz.is_finite() && iw > 0.0) {
        return None;
    }
    Some(ScreenVertex {
        xy: [snap(sx * ONE as f32), snap(sy * ONE as f32)],
        z: sz,
        inv_w: iw,
    })
}

/// Rounds a finite fixed-point coordinate to the nearest integer, halves away from zero, without
/// the libm call `f32::round` becomes on baseline x86-64. Every vertex goes through this one
/// function, so a shared vertex snaps to the same point in every triangle.
#[inline]
fn snap(v: f32) -> i32 {
    if v >= 0.0 {
        (v + 0.5) as i32
    } else {
        (v - 0.5) as i32
    }
}

/// The six planes, as bits of an outcode.
pub(crate) const NEAR: u8 = 1;
pub(crate) const FAR: u8 = 2;
pub(crate) const LEFT: u8 = 4;
pub(crate) const RIGHT: u8 = 8;
pub(crate) const BOTTOM: u8 = 16;
pub(crate) const TOP: u8 = 32;
pub(crate) const PLANES: [u8; 6] = [NEAR, FAR, LEFT, RIGHT, BOTTOM, TOP];

/// Signed distance of `p` to `plane`, in clip units; inside when >= 0.
#[inline]
pub(crate) fn distance(p: Vec4, plane: u8, guard: Vec2) -> f32 {
    match plane {
        NEAR => p.z + p.w,
        FAR => p.w - p.z,
        LEFT => guard.x * p.w + p.x,
        RIGHT => guard.x * p.w - p.x,
        BOTTOM => guard.y * p.w + p.y,
        _ => guard.y * p.w - p.y,
    }
}

/// The planes `p` is outside of. A NaN distance counts as outside, so a vertex with a NaN
/// coordinate is outside every plane that coordinate enters.
#[inline]
pub(crate) fn outcode(p: Vec4, guard: Vec2) -> u8 {
    let mut code = 0;
    for plane in PLANES {
        let d = distance(p, plane, guard);
        if d.is_nan() || d < 0.0 {
            code |= plane;
        }
    }
    code
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: Vec2 = Vec2::new(4.0, 4.0);

    #[test]
    fn outcodes_name_the_planes() {
        assert_eq!(outcode(Vec4::new(0.0, 0.0, 0.0, 1.0), G), 0);
        assert_eq!(outcode(Vec4::new(0.0, 0.0, -2.0, 1.0), G), NEAR);
        assert_eq!(
            outcode(Vec4::new(5.0, -5.0, 2.0, 1.0), G),
            FAR | RIGHT | BOTTOM
        );
        assert_eq!(outcode(Vec4::new(f32::NAN, 0.0, 0.0, 1.0), G), LEFT | RIGHT);
    }
}
