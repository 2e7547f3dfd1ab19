//! Renders the 1k-triangle benchmark sphere at 1920x1080 a few times, for profilers that count
//! instructions (valgrind --tool=callgrind) rather than time:
//! `cargo run --release -p litpipe --example profile_frame -- phong avx2 3 [segments rings]`
//! (22 x 23 gives the 1k sphere, 708 x 706 the 1M one).

use litpipe::scene::Shading;
use litpipe::{Renderer, SimdLevel};

#[path = "../benches/support/mod.rs"]
mod support;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let shading = match args.get(1).map(String::as_str) {
        Some("flat") => Shading::Flat,
        Some("gouraud") => Shading::Gouraud,
        _ => Shading::Phong,
    };
    let level = SimdLevel::ALL
        .into_iter()
        .find(|l| Some(l.name()) == args.get(2).map(String::as_str))
        .unwrap_or_else(SimdLevel::detect);
    let frames: usize = args.get(3).and_then(|f| f.parse().ok()).unwrap_or(3);
    let segments = args.get(4).and_then(|f| f.parse().ok()).unwrap_or(22);
    let rings = args.get(5).and_then(|f| f.parse().ok()).unwrap_or(23);
    let scene = support::sphere_scene(segments, rings, shading);
    let renderer = Renderer::with_simd(1, level).expect("supported level");
    let mut shaded = 0;
    for _ in 0..frames {
        shaded = renderer
            .render(&scene)
            .expect("valid scene")
            .stats
            .pixels_shaded;
    }
    println!(
        "{} frames at {}, {shaded} pixels shaded",
        frames,
        level.name()
    );
}
