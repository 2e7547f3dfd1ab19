//! The one golden-image comparison helper. `BLESS=1 cargo test` rewrites the references;
//! otherwise an image must match its reference within the tolerance, and a mismatch writes the
//! actual image and a difference image to `target/golden-diff/`.
#![allow(dead_code)]

use std::path::PathBuf;

/// Largest per-channel difference that counts as equal (rounding differences of pow/sqrt).
pub const CHANNEL_TOLERANCE: u8 = 2;
/// Fraction of pixels allowed to exceed the channel tolerance.
pub const PIXEL_FRACTION: f64 = 0.0005;

fn golden_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// Compares an RGB image with `tests/golden/<name>.png`.
pub fn check_golden(name: &str, width: u32, height: u32, rgb: &[u8]) {
    let path = golden_dir().join(format!("{name}.png"));
    if std::env::var_os("BLESS").is_some_and(|v| v == "1") {
        litpipe_io::image::write_png(&path, width, height, rgb).unwrap();
        eprintln!("blessed {}", path.display());
        return;
    }
    let (gw, gh, golden) = litpipe_io::image::read_png(&path).unwrap_or_else(|e| {
        panic!("no golden image for `{name}` ({e}); look at the image, then run with BLESS=1")
    });
    assert_eq!(
        (gw, gh),
        (width, height),
        "`{name}`: size differs from the golden image"
    );
    let mut bad = 0usize;
    let mut worst = 0u8;
    let mut diff = vec![0u8; rgb.len()];
    for (i, (a, b)) in rgb.chunks_exact(3).zip(golden.chunks_exact(3)).enumerate() {
        let d = (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap();
        worst = worst.max(d);
        if d > CHANNEL_TOLERANCE {
            bad += 1;
        }
        let v = (d as u32 * 16).min(255) as u8;
        diff[3 * i..3 * i + 3].copy_from_slice(&[v, v, v]);
    }
    let allowed = (PIXEL_FRACTION * (width * height) as f64).floor() as usize;
    if bad > allowed {
        let out = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/golden-diff");
        std::fs::create_dir_all(&out).unwrap();
        let actual = out.join(format!("{name}-actual.png"));
        let diff_path = out.join(format!("{name}-diff.png"));
        litpipe_io::image::write_png(&actual, width, height, rgb).unwrap();
        litpipe_io::image::write_png(&diff_path, width, height, &diff).unwrap();
        panic!(
            "`{name}`: {bad} pixels differ by more than {CHANNEL_TOLERANCE}/255 (allowed {allowed}), worst {worst}; see {} and {}",
            actual.display(),
            diff_path.display()
        );
    }
}
