//! Stage 6, output: the displayed value is `clamp(I, 0, 1)`, encoded as a byte.

use crate::scene::Encoding;
use glam::Vec3;

/// The sRGB transfer function (IEC 61966-2-1) of a linear value in [0, 1].
#[inline]
pub fn srgb_from_linear(v: f32) -> f32 {
    if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

/// `clamp(v, 0, 1)` with NaN mapped to 0, the safer byte (`f32::clamp` keeps NaN). The same
/// two operations per lane wherever colours are encoded.
#[inline(always)]
#[allow(clippy::manual_clamp)] // Deliberately not `clamp`: NaN must become 0.
pub fn unit(v: f32) -> f32 {
    f32::min(f32::max(v, 0.0), 1.0)
}

/// `round(255 v)` for `v` in [0, 1]: adding one half and truncating rounds half away from zero
/// like `f32::round`, without the libm call `round` becomes on baseline x86-64.
#[inline(always)]
pub fn byte(v: f32) -> u8 {
    (v * 255.0 + 0.5) as u8
}

/// Linear [`encode`] of `N` colours at once, each packed as `r | g << 8 | b << 16`: per channel
/// [`byte`]`(`[`unit`](unit())`(i))`, the same clamp, scale and truncation, with a conversion that
/// vectorises (`as u8` checks each lane for NaN and overflow).
#[inline(always)]
pub fn packed_lanes<const N: usize>(r: &[f32; N], g: &[f32; N], b: &[f32; N]) -> [u32; N] {
    let mut packed = [0u32; N];
    #[allow(clippy::needless_range_loop)] // Indexed so that it vectorises.
    for k in 0..N {
        let channel = |i: f32| {
            // Safety: `unit` maps every input, NaN included, into [0, 1], so the value is in
            // [0.5, 255.5]: finite and in range of i32.
            unsafe { (unit(i) * 255.0 + 0.5).to_int_unchecked::<i32>() as u32 }
        };
        packed[k] = channel(r[k]) | channel(g[k]) << 8 | channel(b[k]) << 16;
    }
    packed
}

/// Fills `dst` (whole pixels of three bytes) with the colour `rgb`: eight pixels as three
/// 8-byte words at a time (the pattern repeats every 24 bytes), then four as three 4-byte
/// words, then one. Straight from registers: a pattern built in memory by narrow stores and
/// loaded back wide would stall.
#[inline]
pub fn fill_rgb(dst: &mut [u8], rgb: [u8; 3]) {
    debug_assert_eq!(dst.len() % 3, 0);
    if dst.len() < 24 {
        // Fewer than eight pixels (a small triangle's row): the words would cost more.
        for px in dst.chunks_exact_mut(3) {
            px.copy_from_slice(&rgb);
        }
        return;
    }
    let [r, g, b] = rgb.map(u64::from);
    // The pattern from each of its three phases: r g b r g b r g | b r g b r g b r | g b r ...
    let phase = |a: u64, b: u64, c: u64| {
        let p = a | b << 8 | c << 16;
        p | p << 24 | p << 48
    };
    let words = [phase(r, g, b), phase(b, r, g), phase(g, b, r)];
    let mut eights = dst.chunks_exact_mut(24);
    for chunk in &mut eights {
        chunk[0..8].copy_from_slice(&words[0].to_le_bytes());
        chunk[8..16].copy_from_slice(&words[1].to_le_bytes());
        chunk[16..24].copy_from_slice(&words[2].to_le_bytes());
    }
    let rest = eights.into_remainder();
    let mut fours = rest.chunks_exact_mut(12);
    for chunk in &mut fours {
        // Bytes 0-3, 4-7 and 8-11 of the pattern: the phases 0, 1 and 2 of four bytes.
        chunk[0..4].copy_from_slice(&(words[0] as u32).to_le_bytes());
        chunk[4..8].copy_from_slice(&(words[2] as u32).to_le_bytes());
        chunk[8..12].copy_from_slice(&(words[1] as u32).to_le_bytes());
    }
    for px in fours.into_remainder().chunks_exact_mut(3) {
        px.copy_from_slice(&rgb);
    }
}

/// Writes pixels packed as `r | g << 8 | b << 16` (see [`packed_lanes`]) as three bytes each:
/// four pixels as three words at a time.
#[inline]
pub fn unpack_rgb(dst: &mut [u8], packed: &[u32]) {
    debug_assert_eq!(dst.len(), 3 * packed.len());
    let mut out = dst.chunks_exact_mut(12);
    let mut src = packed.chunks_exact(4);
    for (o, p) in (&mut out).zip(&mut src) {
        let w = [
            p[0] | p[1] << 24,
            p[1] >> 8 | p[2] << 16,
            p[2] >> 16 | p[3] << 8,
        ];
        o[0..4].copy_from_slice(&w[0].to_le_bytes());
        o[4..8].copy_from_slice(&w[1].to_le_bytes());
        o[8..12].copy_from_slice(&w[2].to_le_bytes());
    }
    for (o, p) in out
        .into_remainder()
        .chunks_exact_mut(3)
        .zip(src.remainder())
    {
        o.copy_from_slice(&p.to_le_bytes()[..3]);
    }
}

/// One channel: `round(255 * clamp(I, 0, 1))`, through the sRGB curve if asked.
#[inline]
pub fn encode_channel(i: f32, encoding: Encoding) -> u8 {
    let v = unit(i);
    let v = match encoding {
        Encoding::Linear => v,
        Encoding::Srgb => srgb_from_linear(v),
    };
    byte(v)
}

/// A colour's three bytes.
#[inline]
pub fn encode(c: Vec3, encoding: Encoding) -> [u8; 3] {
    [
        encode_channel(c.x, encoding),
        encode_channel(c.y, encoding),
        encode_channel(c.z, encoding),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_encode_like_one_channel() {
        let values = [
            -1.0,
            0.0,
            0.2,
            0.5,
            1.0 / 510.0,
            0.999,
            1.0,
            7.0,
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            1e-30,
            0.25,
            0.75,
            3.0 / 510.0,
            0.123,
        ];
        // Each value in each channel, with the other channels holding other values.
        let mut shifted = values;
        shifted.rotate_left(5);
        let mut shifted2 = values;
        shifted2.rotate_left(11);
        for (r, g, b) in [
            (&values, &shifted, &shifted2),
            (&shifted, &shifted2, &values),
            (&shifted2, &values, &shifted),
        ] {
            let got = packed_lanes(r, g, b);
            for k in 0..values.len() {
                let want = encode(Vec3::new(r[k], g[k], b[k]), Encoding::Linear);
                assert_eq!(
                    got[k].to_le_bytes(),
                    [want[0], want[1], want[2], 0],
                    "lane {k}"
                );
            }
        }
    }

    #[test]
    fn fill_and_unpack_write_every_pixel_and_nothing_else() {
        let rgb = [7, 130, 255];
        for n in 0..70 {
            // A sentinel byte on each side catches writes outside the slice.
            let mut buf = vec![0xaa_u8; 3 * n + 2];
            fill_rgb(&mut buf[1..=3 * n], rgb);
            assert_eq!((buf[0], buf[3 * n + 1]), (0xaa, 0xaa), "n = {n}");
            for (k, px) in buf[1..=3 * n].chunks_exact(3).enumerate() {
                assert_eq!(px, rgb, "n = {n}, pixel {k}");
            }

            let packed: Vec<u32> = (0..n as u32)
                .map(|k| 0x00_ff_ff_ff & (k * 0x01_03_05 + 9))
                .collect();
            let mut buf = vec![0xaa_u8; 3 * n + 2];
            unpack_rgb(&mut buf[1..=3 * n], &packed);
            assert_eq!((buf[0], buf[3 * n + 1]), (0xaa, 0xaa), "n = {n}");
            for (px, p) in buf[1..=3 * n].chunks_exact(3).zip(&packed) {
                assert_eq!(px, &p.to_le_bytes()[..3], "n = {n}");
            }
        }
    }

    #[test]
    fn linear_encoding_rounds_and_clamps() {
        assert_eq!(encode_channel(0.5, Encoding::Linear), 128);
        assert_eq!(encode_channel(0.2, Encoding::Linear), 51);
        assert_eq!(encode_channel(-1.0, Encoding::Linear), 0);
        assert_eq!(encode_channel(7.0, Encoding::Linear), 255);
        assert_eq!(encode_channel(f32::NAN, Encoding::Linear), 0);
    }

    #[test]
    fn srgb_encoding_follows_the_standard_curve() {
        // Linear 0.5 is sRGB 0.7354, byte 188; the linear toe below 0.0031308.
        assert_eq!(encode_channel(0.5, Encoding::Srgb), 188);
        assert_eq!(encode_channel(0.002, Encoding::Srgb), 7);
        assert_eq!(encode_channel(1.0, Encoding::Srgb), 255);
        assert!((srgb_from_linear(0.18) - 0.461_356).abs() < 1e-5);
    }
}
