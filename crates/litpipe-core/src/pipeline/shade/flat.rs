//! Flat shading: each triangle's one colour from setup (the equation at its centroid with the
//! face normal), written as runs of one colour straight into the frame's rows.

use super::ShadeInputs;
use super::runs::run_length;
use crate::pipeline::frame::FrameTarget;
use crate::pipeline::output;
use crate::pipeline::raster::{NO_TRIANGLE, Rect};
use crate::pipeline::viewport::TILE;

/// Writes a flat-shaded tile: every run of pixels won by one triangle (or none) is one colour,
/// the triangle's encoded once (or the background's).
pub(super) fn shade_tile(inputs: &ShadeInputs, rect: Rect, ids: &[u32], target: &FrameTarget) {
    let encoding = inputs.ctx.settings.encoding;
    let background = output::encode(inputs.ctx.settings.background, encoding);
    let width = (rect[2] - rect[0] + 1) as usize;
    // The last triangle seen and its encoded colour: neighbours, and a triangle's rows, mostly
    // share triangles.
    let mut last: (u32, [u8; 3]) = (NO_TRIANGLE, background);
    for y in rect[1]..=rect[3] {
        let start = ((y - rect[1]) as u32 * TILE) as usize;
        let ids = &ids[start..start + width];
        // Safety: tiles are disjoint, so this tile's rows are written by this thread alone,
        // and `rect` lies inside the image.
        let row = unsafe { target.color_row(y as usize, rect[0] as usize, width) };
        let mut k = 0;
        while k < width {
            // A run of pixels won by one triangle (one colour) or by none.
            let id = ids[k];
            let run = run_length(&ids[k..], id);
            let out = &mut row[3 * k..3 * (k + run)];
            if id == NO_TRIANGLE {
                output::fill_rgb(out, background);
            } else {
                if id != last.0 {
                    let chunk = &inputs.chunks[(id >> 16) as usize];
                    let color = chunk.flat_colors[(id & 0xffff) as usize];
                    last = (id, output::encode(color, encoding));
                }
                output::fill_rgb(out, last.1);
            }
            k += run;
        }
    }
}
