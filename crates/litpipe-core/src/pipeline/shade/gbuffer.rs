//! A tile's G-buffer: the visible pixels' positions, normals, materials, places and (for a
//! frame with vertex colours) surface colours as a structure of arrays, the staging area of short runs, the triangle caches and the tile's
//! packed bytes, shared by the many-wide Gouraud and Phong passes.

use super::gouraud::TriColors;
use super::phong::TriGeometry;
use super::planes::{LanePlanes, Planes};
use super::resolve_lanes::RESOLVE_CACHE;
use super::runs::CACHE;
use crate::lanes::{V3, Wide};
use crate::pipeline::raster::NO_TRIANGLE;
use crate::pipeline::viewport::TILE;
use glam::Vec4;

/// The widest group `phong::light_groups` and `gouraud::gouraud_pass` take.
pub(super) const GROUP: usize = 16;
// `light_groups` masks places in the tile with `TILE * TILE - 1`.
const _: () = assert!((TILE * TILE).is_power_of_two());

/// Pixels the staging area of `phong::geometry_pass` and `gouraud::gouraud_pass` holds; a
/// multiple of [`GROUP`].
pub(super) const STAGE: usize = 64;

/// Short runs' pixels, one lane each: for Phong with their triangles' attribute planes
/// ([`Stage::push`], the fields that [`Field`] lays out, read by `phong::flush_stage`) and,
/// in a frame with vertex colours, their colours' planes ([`Stage::push_color`]); for
/// Gouraud with their colours' numerators and denominator in fields 0 to 3
/// ([`Stage::push_numerators`], read by `gouraud::flush_colors`).
pub(super) struct Stage {
    pub(super) fields: Box<StageFields>,
    pub(super) pixel: [u16; STAGE],
    pub(super) material: [u32; STAGE],
    pub(super) len: usize,
}

impl Stage {
    fn new() -> Self {
        Stage {
            fields: Box::new(StageFields([[1.0; STAGE]; STAGE_FIELDS])),
            pixel: [0; STAGE],
            material: [0; STAGE],
            len: 0,
        }
    }

    /// Phong: appends a pixel at `dx, dy` from the planes' origin, with its triangle's planes
    /// and material.
    #[inline(always)]
    pub(super) fn push<const K: usize>(
        &mut self,
        planes: &Planes<K>,
        dx: f32,
        dy: f32,
        material: u32,
        pixel: u16,
    ) {
        let i = self.len;
        let f = &mut self.fields.0;
        for k in 0..K {
            f[Field::C0(k).at::<K>()][i] = planes.c0[k];
            f[Field::Cdx(k).at::<K>()][i] = planes.cdx[k];
            f[Field::Cdy(k).at::<K>()][i] = planes.cdy[k];
        }
        for (k, &d) in planes.den.iter().enumerate() {
            f[Field::Den(k).at::<K>()][i] = d;
        }
        f[Field::Dx.at::<K>()][i] = dx;
        f[Field::Dy.at::<K>()][i] = dy;
        self.pixel[i] = pixel;
        self.material[i] = material;
        self.len = i + 1;
    }

    /// Phong in a frame with vertex colours: the planes of the surface colour of the pixel that
    /// [`Stage::push`] appends next.
    #[inline(always)]
    pub(super) fn push_color(&mut self, planes: &Planes<3>) {
        let i = self.len;
        let f = &mut self.fields.0;
        for k in 0..3 {
            f[Field::Color(k).at::<6>()][i] = planes.c0[k];
            f[Field::Color(3 + k).at::<6>()][i] = planes.cdx[k];
            f[Field::Color(6 + k).at::<6>()][i] = planes.cdy[k];
            f[Field::Color(9 + k).at::<6>()][i] = planes.den[k];
        }
    }

    /// Gouraud: appends a pixel with its colour's numerators and denominator, in fields 0 to 3.
    #[inline(always)]
    pub(super) fn push_numerators(&mut self, n: Vec4, pixel: u16) {
        let i = self.len;
        let f = &mut self.fields.0;
        let [r, g, b, den] = n.to_array();
        (f[0][i], f[1][i], f[2][i], f[3][i]) = (r, g, b, den);
        self.pixel[i] = pixel;
        self.len = i + 1;
    }
}

/// The fields of the most a stage holds: Phong's six attributes and the surface colour's
/// planes.
const STAGE_FIELDS: usize = Field::Color(COLOR_FIELDS - 1).at::<6>() + 1;

/// The surface colour's planes: three numerators' `c0`, `cdx` and `cdy`, and its own
/// denominator (which [`Planes::WHITE`] sets apart from the geometry's).
const COLOR_FIELDS: usize = 12;

/// A staged pixel's values, each in its own field of [`StageFields`]: for `K` attributes,
/// [`Field::at`] is the one statement of the layout, which [`Stage::push`] writes and
/// [`StageFields::planes`] reads.
#[derive(Clone, Copy)]
enum Field {
    /// Attribute `k`'s numerator at the planes' origin.
    C0(usize),
    /// Its step in x.
    Cdx(usize),
    /// Its step in y.
    Cdy(usize),
    /// The denominator's plane: `d0, ddx, ddy`.
    Den(usize),
    /// The pixel's offsets from the planes' origin.
    Dx,
    Dy,
    /// Phong's surface colour planes, [`COLOR_FIELDS`] of them: `c0` of its three channels,
    /// then `cdx`, `cdy` and the denominator's `d0, ddx, ddy`.
    Color(usize),
}

impl Field {
    /// The field's index with `K` attributes.
    #[inline(always)]
    const fn at<const K: usize>(self) -> usize {
        match self {
            Field::C0(k) => k,
            Field::Cdx(k) => K + k,
            Field::Cdy(k) => 2 * K + k,
            Field::Den(k) => 3 * K + k,
            Field::Dx => 3 * K + 3,
            Field::Dy => 3 * K + 4,
            Field::Color(k) => 3 * K + 5 + k,
        }
    }
}

/// The stage's fields of [`STAGE`] pixels each.
pub(super) struct StageFields([[f32; STAGE]; STAGE_FIELDS]);

impl StageFields {
    /// The planes of `K` attributes and `dx, dy` of pixels `at..at + N`, as [`Stage::push`]
    /// stored them.
    #[inline(always)]
    pub(super) fn planes<W: Wide<N>, const N: usize, const K: usize>(
        &self,
        at: usize,
    ) -> (LanePlanes<W, K>, W, W) {
        let mut t = LanePlanes {
            c0: [W::splat(0.0); K],
            cdx: [W::splat(0.0); K],
            cdy: [W::splat(0.0); K],
            den: [W::splat(0.0); 3],
        };
        for k in 0..K {
            t.c0[k] = self.lanes(Field::C0(k).at::<K>(), at);
            t.cdx[k] = self.lanes(Field::Cdx(k).at::<K>(), at);
            t.cdy[k] = self.lanes(Field::Cdy(k).at::<K>(), at);
        }
        for k in 0..3 {
            t.den[k] = self.lanes(Field::Den(k).at::<K>(), at);
        }
        let (dx, dy) = (Field::Dx.at::<K>(), Field::Dy.at::<K>());
        (t, self.lanes(dx, at), self.lanes(dy, at))
    }

    /// The surface colour planes of pixels `at..at + N`, as [`Stage::push_color`] stored them.
    #[inline(always)]
    pub(super) fn color_planes<W: Wide<N>, const N: usize>(&self, at: usize) -> LanePlanes<W, 3> {
        let field = |k: usize| self.lanes::<W, N>(Field::Color(k).at::<6>(), at);
        let mut t = LanePlanes {
            c0: [W::splat(0.0); 3],
            cdx: [W::splat(0.0); 3],
            cdy: [W::splat(0.0); 3],
            den: [W::splat(0.0); 3],
        };
        for k in 0..3 {
            t.c0[k] = field(k);
            t.cdx[k] = field(3 + k);
            t.cdy[k] = field(6 + k);
            t.den[k] = field(9 + k);
        }
        t
    }

    #[inline(always)]
    pub(super) fn lanes<W: Wide<N>, const N: usize>(&self, field: usize, at: usize) -> W {
        W::from_array(self.0[field][at..at + N].try_into().expect("N lanes"))
    }
}

/// A tile's visible pixels as a structure of arrays, for Phong's `shade_tile_lanes`, and the
/// caches, stage and bytes Gouraud's `shade_tile_lanes` also uses.
pub(crate) struct GBuffer {
    /// Recently met triangles' ids, constants and materials, at `id % CACHE`.
    pub(super) cache: Vec<(u32, (TriGeometry, u32))>,
    /// The same in a frame with vertex colours, with the surface colour's planes.
    pub(super) colored_cache: Vec<(u32, (TriGeometry, u32, Planes<3>))>,
    /// Gouraud: recently met triangles' ids and constants, at `id % CACHE`.
    pub(super) colors: Vec<(u32, TriColors)>,
    pub(super) px: Vec<f32>,
    pub(super) py: Vec<f32>,
    pub(super) pz: Vec<f32>,
    pub(super) nx: Vec<f32>,
    pub(super) ny: Vec<f32>,
    pub(super) nz: Vec<f32>,
    /// The surface colour, in a frame with vertex colours (1 for objects without).
    pub(super) cr: Vec<f32>,
    pub(super) cg: Vec<f32>,
    pub(super) cb: Vec<f32>,
    pub(super) material: Vec<u32>,
    /// Each entry's pixel in the tile, `y * TILE + x`.
    pub(super) pixel: Vec<u16>,
    /// The shaded bytes of each pixel of the tile, by pixel.
    /// (Red, green and blue in the low three bytes: one store per pixel.)
    pub(super) rgb: Vec<u32>,
    pub(super) stage: Stage,
    /// Multisampling's mixed pixels lit many at a time (`resolve_lanes`): each entry's number
    /// of samples and unclamped colour, by entry, and the pixels they belong to.
    pub(super) weight: Vec<f32>,
    pub(super) lit: [Vec<f32>; 3],
    pub(super) mixed: Vec<MixedPixel>,
    /// Their triangles' constants, materials and surface colours' planes, at
    /// `id % RESOLVE_CACHE`.
    pub(super) resolve_cache: Vec<(u32, (TriGeometry, u32, Planes<3>))>,
}

/// A mixed pixel whose entries (one per triangle that covers any of its samples) are
/// `first..first + n` in the G-buffer, with `uncovered` samples of background.
#[derive(Clone, Copy)]
pub(super) struct MixedPixel {
    pub(super) at: u16,
    pub(super) first: u16,
    pub(super) n: u8,
    pub(super) uncovered: u8,
}

impl GBuffer {
    /// Room for a whole tile plus one padded group.
    pub fn new() -> Self {
        let n = (TILE * TILE) as usize + GROUP;
        GBuffer {
            cache: vec![
                (
                    NO_TRIANGLE,
                    (
                        TriGeometry {
                            planes: Planes::UNUSED
                        },
                        0
                    )
                );
                CACHE
            ],
            colored_cache: vec![
                (
                    NO_TRIANGLE,
                    (
                        TriGeometry {
                            planes: Planes::UNUSED
                        },
                        0,
                        Planes::UNUSED
                    )
                );
                CACHE
            ],
            colors: vec![(NO_TRIANGLE, TriColors::UNUSED); CACHE],
            px: vec![0.0; n],
            py: vec![0.0; n],
            pz: vec![0.0; n],
            nx: vec![0.0; n],
            ny: vec![0.0; n],
            nz: vec![0.0; n],
            cr: vec![0.0; n],
            cg: vec![0.0; n],
            cb: vec![0.0; n],
            material: vec![0; n],
            pixel: vec![0; n],
            // Padded: a group of Gouraud pixels may write past the tile's last one.
            rgb: vec![0; n],
            stage: Stage::new(),
            weight: vec![0.0; n],
            lit: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            mixed: Vec::with_capacity((TILE * TILE) as usize),
            resolve_cache: vec![
                (
                    NO_TRIANGLE,
                    (
                        TriGeometry {
                            planes: Planes::UNUSED
                        },
                        0,
                        Planes::UNUSED
                    )
                );
                RESOLVE_CACHE
            ],
        }
    }

    /// Stores `N` pixels with their own materials and places from entry `i` on.
    #[inline(always)]
    pub(super) fn put_lanes<W: Wide<N>, const N: usize>(
        &mut self,
        i: usize,
        p: &V3<W>,
        n: &V3<W>,
        materials: &[u32; N],
        pixels: &[u16; N],
    ) {
        let lanes = i..i + N;
        self.px[lanes.clone()].copy_from_slice(&p.x.to_array());
        self.py[lanes.clone()].copy_from_slice(&p.y.to_array());
        self.pz[lanes.clone()].copy_from_slice(&p.z.to_array());
        self.nx[lanes.clone()].copy_from_slice(&n.x.to_array());
        self.ny[lanes.clone()].copy_from_slice(&n.y.to_array());
        self.nz[lanes.clone()].copy_from_slice(&n.z.to_array());
        self.material[lanes.clone()].copy_from_slice(materials);
        self.pixel[lanes].copy_from_slice(pixels);
    }

    /// Stores `N` pixels' surface colours from entry `i` on.
    #[inline(always)]
    pub(super) fn put_colors<W: Wide<N>, const N: usize>(&mut self, i: usize, c: &V3<W>) {
        let lanes = i..i + N;
        self.cr[lanes.clone()].copy_from_slice(&c.x.to_array());
        self.cg[lanes.clone()].copy_from_slice(&c.y.to_array());
        self.cb[lanes].copy_from_slice(&c.z.to_array());
    }

    /// Copies entry `from` to `to`, with its surface colour if `colored`.
    pub(super) fn copy_entry(&mut self, from: usize, to: usize, colored: bool) {
        for a in [
            &mut self.px,
            &mut self.py,
            &mut self.pz,
            &mut self.nx,
            &mut self.ny,
            &mut self.nz,
        ] {
            a[to] = a[from];
        }
        if colored {
            for a in [&mut self.cr, &mut self.cg, &mut self.cb] {
                a[to] = a[from];
            }
        }
        self.material[to] = self.material[from];
        self.pixel[to] = self.pixel[from];
    }
}
