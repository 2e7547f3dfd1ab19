//! Shaded colours into bytes and the bytes into the frame's rows: the tile's packed colours,
//! the background, and `N` colours encoded at once as `output::encode` encodes one.

use super::ShadeInputs;
use crate::lanes::{V3, Wide};
use crate::pipeline::frame::{FrameContext, FrameTarget};
use crate::pipeline::output;
use crate::pipeline::raster::Rect;
use crate::pipeline::viewport::TILE;
use glam::Vec3;

/// The background colour's bytes, packed as `r | g << 8 | b << 16`.
pub(super) fn packed_background(ctx: &FrameContext) -> u32 {
    let [r, g, b] = output::encode(ctx.settings.background, ctx.settings.encoding);
    u32::from_le_bytes([r, g, b, 0])
}

/// Writes the background colour over the whole of `rect`.
pub(crate) fn fill_background(inputs: &ShadeInputs, rect: Rect, target: &FrameTarget) {
    let background = output::encode(inputs.ctx.settings.background, inputs.ctx.settings.encoding);
    let width = (rect[2] - rect[0] + 1) as usize;
    // One row built once and copied whole (a pixel's three bytes at a time is much slower).
    let mut pattern = [0u8; 3 * TILE as usize];
    output::fill_rgb(&mut pattern, background);
    for y in rect[1]..=rect[3] {
        // Safety: tiles are disjoint, so this tile's rows are written by this thread alone,
        // and `rect` lies inside the image.
        let row = unsafe { target.color_row(y as usize, rect[0] as usize, width) };
        row.copy_from_slice(&pattern[..3 * width]);
    }
}

/// Writes a tile's packed colours, `y * TILE + x`, into the frame's rows.
pub(super) fn write_rows(rect: Rect, rgb: &[u32], target: &FrameTarget) {
    let width = (rect[2] - rect[0] + 1) as usize;
    for y in rect[1]..=rect[3] {
        let start = ((y - rect[1]) as u32 * TILE) as usize;
        // Safety: tiles are disjoint, so this tile's rows are written by this thread alone,
        // and `rect` lies inside the image.
        let row = unsafe { target.color_row(y as usize, rect[0] as usize, width) };
        output::unpack_rgb(row, &rgb[start..start + width]);
    }
}

/// `N` unclamped colours encoded and packed as `r | g << 8 | b << 16`: [`output::encode`]
/// per lane, all lanes at once for linear bytes.
#[inline(always)]
pub(super) fn encode_lanes<W: Wide<N>, const N: usize>(
    c: &V3<W>,
    encoding: crate::scene::Encoding,
) -> [u32; N] {
    match encoding {
        // Linear bytes for all lanes at once: the same clamp and rounding as `encode`.
        crate::scene::Encoding::Linear => W::pack_linear(c.x, c.y, c.z),
        crate::scene::Encoding::Srgb => {
            let [r, g, b] = [c.x.to_array(), c.y.to_array(), c.z.to_array()];
            let mut packed = [0u32; N];
            for (lane, out) in packed.iter_mut().enumerate() {
                let c = Vec3::new(r[lane], g[lane], b[lane]);
                let [r, g, b] = output::encode(c, encoding);
                *out = u32::from_le_bytes([r, g, b, 0]);
            }
            packed
        }
    }
}
