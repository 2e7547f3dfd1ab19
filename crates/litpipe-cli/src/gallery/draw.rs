//! Drawing into RGB images: anti-aliased lines, arrows and circles for the overlays, panels put
//! side by side, heat maps; and the camera's projection of world points to pixels.

use litpipe::glam::{Mat4, Vec2, Vec3};
use litpipe::{Frame, Scene};

/// An RGB image, row 0 at the top, as litpipe's frames are.
#[derive(Debug, Clone, PartialEq)]
pub struct Canvas {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
}

/// A colour as three bytes.
pub type Rgb = [u8; 3];

/// The gallery's background between panels.
pub const GAP_COLOR: Rgb = [255, 255, 255];

impl Canvas {
    /// A canvas filled with `color`.
    pub fn new(width: u32, height: u32, color: Rgb) -> Self {
        let rgb = color.repeat((width * height) as usize);
        Canvas { width, height, rgb }
    }

    /// The colour image of a frame.
    pub fn from_frame(frame: &Frame) -> Self {
        Canvas {
            width: frame.width,
            height: frame.height,
            rgb: frame.color.clone(),
        }
    }

    /// The colour at `(x, y)`.
    #[cfg(test)]
    pub fn get(&self, x: u32, y: u32) -> Rgb {
        let i = 3 * (y * self.width + x) as usize;
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }

    /// Mixes `color` into pixel `(x, y)` with weight `alpha` in 0..=1; outside pixels are
    /// ignored.
    pub fn blend(&mut self, x: i64, y: i64, color: Rgb, alpha: f32) {
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 || alpha <= 0.0 {
            return;
        }
        let i = 3 * (y as usize * self.width as usize + x as usize);
        let a = alpha.min(1.0);
        for (dst, &src) in self.rgb[i..i + 3].iter_mut().zip(&color) {
            let old = *dst as f32;
            *dst = (old + a * (src as f32 - old)).round() as u8;
        }
    }

    /// A line from `p` to `q` (pixel coordinates, pixel centres at `.5`), `width` pixels wide,
    /// anti-aliased by the distance of each pixel centre to the segment.
    pub fn line(&mut self, p: Vec2, q: Vec2, width: f32, color: Rgb) {
        let r = 0.5 * width;
        let lo = p.min(q) - Vec2::splat(r + 1.0);
        let hi = p.max(q) + Vec2::splat(r + 1.0);
        let d = q - p;
        let len2 = d.length_squared().max(1e-12);
        for y in lo.y.floor() as i64..=hi.y.ceil() as i64 {
            for x in lo.x.floor() as i64..=hi.x.ceil() as i64 {
                let c = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                let t = ((c - p).dot(d) / len2).clamp(0.0, 1.0);
                let dist = c.distance(p + t * d);
                self.blend(x, y, color, r + 0.5 - dist);
            }
        }
    }

    /// An arrow from `p` to `q` with a head of two strokes.
    pub fn arrow(&mut self, p: Vec2, q: Vec2, width: f32, color: Rgb) {
        self.line(p, q, width, color);
        let d = q - p;
        let len = d.length();
        if len < 1e-3 {
            return;
        }
        let head = (0.28 * len).clamp(3.0, 5.0 + 2.0 * width);
        let back = -d / len * head;
        let side = Vec2::new(-back.y, back.x) * 0.55;
        self.line(q, q + back + side, width, color);
        self.line(q, q + back - side, width, color);
    }

    /// A circle of radius `r` around `c`, `width` pixels wide.
    pub fn circle(&mut self, c: Vec2, r: f32, width: f32, color: Rgb) {
        let reach = r + width + 1.0;
        for y in (c.y - reach).floor() as i64..=(c.y + reach).ceil() as i64 {
            for x in (c.x - reach).floor() as i64..=(c.x + reach).ceil() as i64 {
                let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                let dist = (p.distance(c) - r).abs();
                self.blend(x, y, color, 0.5 * width + 0.5 - dist);
            }
        }
    }

    /// Copies `other` into this canvas with its top-left corner at `(x, y)`.
    pub fn paste(&mut self, other: &Canvas, x: u32, y: u32) {
        for row in 0..other.height.min(self.height.saturating_sub(y)) {
            let n = other.width.min(self.width.saturating_sub(x)) as usize;
            let src = 3 * (row * other.width) as usize;
            let dst = 3 * ((y + row) * self.width + x) as usize;
            self.rgb[dst..dst + 3 * n].copy_from_slice(&other.rgb[src..src + 3 * n]);
        }
    }

    /// Panels in a grid of `columns`, row by row, separated by `gap` pixels of [`GAP_COLOR`];
    /// each cell is as large as the largest panel of its row and column.
    pub fn grid(panels: &[Canvas], columns: usize, gap: u32) -> Canvas {
        let columns = columns.max(1);
        let rows = panels.len().div_ceil(columns);
        let mut widths = vec![0; columns];
        let mut heights = vec![0; rows];
        for (k, p) in panels.iter().enumerate() {
            widths[k % columns] = widths[k % columns].max(p.width);
            heights[k / columns] = heights[k / columns].max(p.height);
        }
        let total_w = widths.iter().sum::<u32>() + gap * (columns as u32 - 1);
        let total_h = heights.iter().sum::<u32>() + gap * (rows as u32).saturating_sub(1);
        let mut out = Canvas::new(total_w.max(1), total_h.max(1), GAP_COLOR);
        for (k, p) in panels.iter().enumerate() {
            let (c, r) = (k % columns, k / columns);
            let x = widths[..c].iter().sum::<u32>() + gap * c as u32;
            let y = heights[..r].iter().sum::<u32>() + gap * r as u32;
            out.paste(p, x, y);
        }
        out
    }

    /// Panels side by side.
    pub fn row(panels: &[Canvas], gap: u32) -> Canvas {
        Canvas::grid(panels, panels.len(), gap)
    }

    /// Panels one above the other.
    pub fn column(panels: &[Canvas], gap: u32) -> Canvas {
        Canvas::grid(panels, 1, gap)
    }
}

/// A perceptually ordered colour ramp from black through purple and orange to pale yellow
/// (after matplotlib's "inferno"), for `t` in 0..=1.
pub fn heat_color(t: f32) -> Rgb {
    const STOPS: [[f32; 3]; 6] = [
        [0.0, 0.0, 0.016],
        [0.259, 0.039, 0.408],
        [0.576, 0.149, 0.404],
        [0.867, 0.319, 0.227],
        [0.988, 0.647, 0.039],
        [0.988, 1.0, 0.643],
    ];
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let s = t * (STOPS.len() - 1) as f32;
    let i = (s.floor() as usize).min(STOPS.len() - 2);
    let f = s - i as f32;
    let c = |k: usize| STOPS[i][k] + f * (STOPS[i + 1][k] - STOPS[i][k]);
    [0, 1, 2].map(|k| (c(k) * 255.0).round() as u8)
}

/// A heat map of `values` (one per pixel) from 0 to `max`; pixels where `mask` is false get
/// `background`.
pub fn heat_map(
    width: u32,
    height: u32,
    values: &[f32],
    max: f32,
    mask: &[bool],
    background: Rgb,
) -> Canvas {
    let mut out = Canvas::new(width, height, background);
    for (i, (&v, &m)) in values.iter().zip(mask).enumerate() {
        if m {
            out.rgb[3 * i..3 * i + 3].copy_from_slice(&heat_color(v / max.max(1e-12)));
        }
    }
    out
}

/// A horizontal colour bar of the heat ramp, for the index page's legends.
pub fn heat_bar(width: u32, height: u32) -> Canvas {
    let mut out = Canvas::new(width, height, [0, 0, 0]);
    for x in 0..width {
        let c = heat_color(x as f32 / (width - 1).max(1) as f32);
        for y in 0..height {
            let i = 3 * (y * width + x) as usize;
            out.rgb[i..i + 3].copy_from_slice(&c);
        }
    }
    out
}

/// The scene camera's mapping from world and eye space to pixel coordinates, exactly as the
/// pipeline's viewport transform does it (row 0 at the top, pixel centres at `.5`).
#[derive(Debug, Clone, Copy)]
pub struct Projector {
    pub eye_from_world: Mat4,
    pub clip_from_eye: Mat4,
    pub width: f32,
    pub height: f32,
}

impl Projector {
    /// The projection of `scene`'s camera at its image size.
    pub fn new(scene: &Scene) -> Self {
        let (w, h) = (scene.render.width as f32, scene.render.height as f32);
        Projector {
            eye_from_world: scene.camera.eye_from_world(),
            clip_from_eye: scene.camera.clip_from_eye(w / h),
            width: w,
            height: h,
        }
    }

    /// The pixel position and window depth (0..1) of an eye-space point, or `None` behind
    /// the eye.
    pub fn eye_to_pixel(&self, p: Vec3) -> Option<(Vec2, f32)> {
        let c = self.clip_from_eye * p.extend(1.0);
        if c.w <= 1e-6 {
            return None;
        }
        let n = c.truncate() / c.w;
        Some((
            Vec2::new(
                (n.x * 0.5 + 0.5) * self.width,
                (0.5 - n.y * 0.5) * self.height,
            ),
            n.z * 0.5 + 0.5,
        ))
    }

    /// The pixel position of a world-space point.
    pub fn world_to_pixel(&self, p: Vec3) -> Option<Vec2> {
        self.eye_to_pixel(self.eye_from_world.transform_point3(p))
            .map(|(px, _)| px)
    }
}

/// Draws an arrow for a world-space vector `v` (unit) at point `p`, `length` world units long,
/// if both ends project in front of the camera.
pub fn world_arrow(
    canvas: &mut Canvas,
    projector: &Projector,
    p: Vec3,
    v: Vec3,
    length: f32,
    width: f32,
    color: Rgb,
) {
    if let (Some(a), Some(b)) = (
        projector.world_to_pixel(p),
        projector.world_to_pixel(p + length * v),
    ) {
        canvas.arrow(a, b, width, color);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_cover_their_pixels_and_grids_lay_out_panels() {
        let mut c = Canvas::new(20, 10, [0, 0, 0]);
        c.line(Vec2::new(2.0, 5.5), Vec2::new(18.0, 5.5), 1.0, [255, 0, 0]);
        assert_eq!(c.get(10, 5), [255, 0, 0]);
        assert_eq!(c.get(10, 1), [0, 0, 0]);
        let g = Canvas::grid(&[c.clone(), c.clone(), c], 2, 4);
        assert_eq!((g.width, g.height), (44, 24));
        assert_eq!(g.get(22, 2), GAP_COLOR);
        assert_eq!(g.get(34, 5), [255, 0, 0]);
    }

    #[test]
    fn the_heat_ramp_is_monotonic_in_brightness() {
        let lum = |c: Rgb| 0.3 * c[0] as f32 + 0.59 * c[1] as f32 + 0.11 * c[2] as f32;
        let mut last = -1.0;
        for k in 0..=20 {
            let l = lum(heat_color(k as f32 / 20.0));
            assert!(l > last, "{k}");
            last = l;
        }
    }
}
