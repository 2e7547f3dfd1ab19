//! Whole frames of the benchmark spheres at 1920x1080, per shading mode, thread count and SIMD
//! level: `cargo bench -p litpipe --bench frame`. Compare within one run; the machine is shared.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use litpipe::scene::Shading;
use litpipe::{Renderer, SimdLevel};

mod support;
use support::sphere_scene;

fn phong_by_simd_level(c: &mut Criterion) {
    let mut g = c.benchmark_group("phong_1080p_sphere1k");
    g.sample_size(10);
    let scene = sphere_scene(22, 23, Shading::Phong);
    for level in SimdLevel::ALL.into_iter().filter(|l| l.is_supported()) {
        let r = Renderer::with_simd(2, level).unwrap();
        g.bench_function(BenchmarkId::from_parameter(level.name()), |b| {
            b.iter(|| r.render(&scene).unwrap())
        });
    }
    g.finish();
}

fn modes_and_threads(c: &mut Criterion) {
    let mut g = c.benchmark_group("sphere100k_1080p");
    g.sample_size(10);
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        let scene = sphere_scene(224, 222, shading);
        for threads in [1, 2] {
            let r = Renderer::new(threads).unwrap();
            g.bench_function(
                BenchmarkId::new(format!("{shading:?}").to_lowercase(), format!("{threads}t")),
                |b| b.iter(|| r.render(&scene).unwrap()),
            );
        }
    }
    g.finish();
}

criterion_group!(benches, phong_by_simd_level, modes_and_threads);
criterion_main!(benches);
