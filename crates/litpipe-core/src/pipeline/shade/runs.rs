//! The runs of one triangle's pixels in a tile's visibility buffer, and the choices made per
//! run: which runs go many pixels at a time, and whether a cache of triangles' planes pays.

use crate::pipeline::raster::{NO_TRIANGLE, Rect};
use crate::pipeline::viewport::TILE;

/// The runs of pixels that one triangle won (or none: `id = NO_TRIANGLE`) in a tile, row by
/// row, left to right, as `(id, place, x, y, run)`: `place` is the run's first pixel in the
/// tile (`y * TILE + x` from the tile's corner), `(x, y)` that pixel in the image. An
/// iterator rather than a function taking a closure: a loop body in a closure would be
/// compiled without the caller's `#[target_feature]`s.
pub(super) struct Runs<'a> {
    rect: Rect,
    ids: &'a [u32],
    width: usize,
    y: i32,
    /// The current row's run starts not yet returned, one bit per pixel.
    starts: u64,
    /// Where the current row starts in `ids`.
    row: usize,
}

impl<'a> Runs<'a> {
    #[inline(always)]
    pub(super) fn new(rect: Rect, ids: &'a [u32]) -> Self {
        let width = (rect[2] - rect[0] + 1) as usize;
        debug_assert!(width <= TILE as usize);
        let mut runs = Runs {
            rect,
            ids,
            width,
            y: rect[1],
            starts: 0,
            row: 0,
        };
        runs.starts = runs.row_starts();
        runs
    }

    /// The run starts of row `self.y`: pixel 0 and every pixel whose id differs from its left
    /// neighbour's, within the row's width. Found for the whole row at once, so that finding
    /// each run is a count of trailing zeros rather than a scan that mispredicts its end.
    #[inline(always)]
    fn row_starts(&mut self) -> u64 {
        const T: usize = TILE as usize;
        self.row = (self.y - self.rect[1]) as usize * T;
        let row: &[u32; T] = self.ids[self.row..self.row + T].try_into().expect("a row");
        let mut differs = 1u64;
        for k in 1..T {
            differs |= u64::from(row[k] != row[k - 1]) << k;
        }
        let inside = if self.width == T {
            u64::MAX
        } else {
            (1u64 << self.width) - 1
        };
        differs & inside
    }
}

impl Iterator for Runs<'_> {
    type Item = (u32, usize, i32, i32, usize);

    #[inline(always)]
    fn next(&mut self) -> Option<Self::Item> {
        if self.starts == 0 {
            self.y += 1;
            if self.y > self.rect[3] {
                return None;
            }
            self.starts = self.row_starts();
        }
        let k = self.starts.trailing_zeros() as usize;
        self.starts &= self.starts - 1;
        let end = if self.starts == 0 {
            self.width
        } else {
            self.starts.trailing_zeros() as usize
        };
        let at = self.row + k;
        Some((self.ids[at], at, self.rect[0] + k as i32, self.y, end - k))
    }
}

/// The entry of direct-mapped `cache` for triangle `id`, made with `make` if the slot holds
/// another triangle.
#[inline(always)]
pub(super) fn cached<T>(cache: &mut [(u32, T)], id: u32, make: impl FnOnce() -> T) -> &T {
    let slot = &mut cache[id as usize % CACHE];
    if slot.0 != id {
        *slot = (id, make());
    }
    &slot.1
}

/// Runs at the start of a tile that [`cache_pays`] looks at.
const CACHE_SAMPLE: usize = 128;

/// Whether the triangle cache of `gouraud::gouraud_pass` and `phong::geometry_pass` pays in
/// this tile: a triangle's pixels lie on several rows, with other triangles' in between, and a
/// direct-mapped cache by id keeps its constants for its next row. Where most triangles
/// cover a pixel or two of one row it rarely holds the one asked for (13% of the runs on the
/// 1M bunny, against 34% on the regular 1M sphere and 75% at 100k), and filling it costs more
/// than making the constants again: the pass then goes without it, the constants staying in
/// registers (bunny Gouraud -3%, Phong -2.5% at 1 thread). It is kept in a tile that is not
/// `dense` ([`dense`]: more than four of its pixels per triangle binned to it, as on the 1k to
/// 100k spheres: without it there the 10k sphere was 14-23% slower) without looking further, and
/// elsewhere if at least a quarter of the tile's first [`CACHE_SAMPLE`] runs would have found
/// their triangle (a second walk over those runs, which cost the 1k sphere 15% when every
/// tile took it). The values are the same either way.
#[inline(always)]
pub(super) fn cache_pays(rect: Rect, ids: &[u32], dense: bool) -> bool {
    if !dense {
        return true;
    }
    let mut tags = [NO_TRIANGLE; CACHE];
    let (mut runs, mut hits) = (0, 0);
    for (id, ..) in Runs::new(rect, ids).take(CACHE_SAMPLE) {
        if id != NO_TRIANGLE {
            let tag = &mut tags[id as usize % CACHE];
            hits += u32::from(*tag == id);
            *tag = id;
            runs += 1;
        }
    }
    4 * hits >= runs
}

/// Whether the tile holds fewer than four of its pixels per triangle binned to it: mostly
/// triangles of a pixel or two.
#[inline(always)]
pub(super) fn dense(rect: Rect, binned: usize) -> bool {
    let pixels = (rect[2] - rect[0] + 1) as usize * (rect[3] - rect[1] + 1) as usize;
    4 * binned > pixels
}

/// Entries of the triangle caches of `phong::geometry_pass` and `gouraud::gouraud_pass`.
pub(super) const CACHE: usize = 64;

/// Runs of at least this many pixels of one triangle are interpolated `N` at a time with the
/// triangle's constants in every lane; shorter runs (the pixels of small triangles) wait in the
/// staging area with their triangle's constants copied per pixel, and go `N` at a time with a
/// different triangle in each lane. Two since the leftovers of Phong runs can go in
/// half-width groups (`geometry_pass`): against four, 1M Phong -2% (1T and 2T), 100k -4%, 10k
/// unchanged; Gouraud (`gouraud_pass`, whose runs all go in full groups: half-width ones
/// measured no gain there) -1.6% at 1M.
pub(super) const DIRECT_RUN: usize = 2;

/// How many entries from the start of `ids` equal `id`: eight at a time while they all do.
#[inline(always)]
pub(super) fn run_length(ids: &[u32], id: u32) -> usize {
    let mut n = 0;
    for eight in ids.chunks_exact(8) {
        // `fold` rather than `all`, which stops early and so does not vectorise.
        if !eight.iter().fold(true, |same, &i| same & (i == id)) {
            break;
        }
        n += 8;
    }
    n + ids[n..].iter().take_while(|&&i| i == id).count()
}

/// `[0, 1, .., N - 1]`, the lanes' offsets along a row.
#[inline(always)]
pub(super) fn lane_numbers<const N: usize>() -> [f32; N] {
    let mut a = [0.0; N];
    for (i, a) in a.iter_mut().enumerate() {
        *a = i as f32;
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_cover_every_pixel_of_the_rect_once_in_maximal_runs() {
        let mut rng = crate::test_rng::Rng(7);
        let t = TILE as usize;
        for case in 0..200 {
            // Tiles cut by the image's edge too, and ids with long and short runs.
            let (w, h) = (1 + case % t, 1 + (case * 7) % t);
            let rect = [128, 64, 128 + w as i32 - 1, 64 + h as i32 - 1];
            let kinds = 1 + case % 5;
            let ids: Vec<u32> = (0..t * t + 16)
                .map(|_| match rng.below(kinds as u64 + 1) {
                    0 => NO_TRIANGLE,
                    k => k as u32,
                })
                .collect();
            let mut want = Vec::new();
            for y in 0..h {
                let mut k = 0;
                while k < w {
                    let id = ids[y * t + k];
                    let run = ids[y * t + k..y * t + w]
                        .iter()
                        .take_while(|&&i| i == id)
                        .count();
                    want.push((id, y * t + k, rect[0] + k as i32, rect[1] + y as i32, run));
                    k += run;
                }
            }
            let got: Vec<_> = Runs::new(rect, &ids).collect();
            assert_eq!(got, want, "{w} x {h}");
        }
    }

    #[test]
    fn the_cache_is_used_where_runs_find_their_triangle() {
        let t = TILE as usize;
        let rect = [0, 0, t as i32 - 1, t as i32 - 1];
        // Every pixel its own triangle: no run finds its triangle again.
        let unique: Vec<u32> = (0..(t * t + 16) as u32).collect();
        // Triangles four pixels wide and two rows tall: every second row's runs find theirs.
        let pairs: Vec<u32> = (0..t * t + 16)
            .map(|i| ((i / t / 2) * t + i % t / 4) as u32)
            .collect();
        let dense_tile = t * t;
        assert!(!cache_pays(rect, &unique, dense(rect, dense_tile)));
        assert!(cache_pays(rect, &pairs, dense(rect, dense_tile)));
        // Few triangles for the tile's pixels: larger triangles, the cache without looking.
        assert!(cache_pays(rect, &unique, dense(rect, t * t / 4)));
        assert!(!cache_pays(rect, &unique, dense(rect, t * t / 4 + 1)));
    }

    #[test]
    fn run_length_counts_the_leading_equal_ids() {
        for len in 0..40 {
            for run in 0..=len {
                let ids: Vec<u32> = (0..len).map(|i| if i < run { 7 } else { 9 }).collect();
                assert_eq!(run_length(&ids, 7), run, "run {run} of {len}");
            }
        }
        assert_eq!(run_length(&[NO_TRIANGLE; 64], NO_TRIANGLE), 64);
    }
}
