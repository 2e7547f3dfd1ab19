//! Frames of the benchmark spheres at 1920x1080: whole frames per shading mode, thread count,
//! SIMD level and sample count, and each stage of the 1M-triangle frame on its own:
//! `cargo bench -p litpipe --bench frame`. Compare within one run; the machine is shared.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use litpipe::scene::Shading;
use litpipe::{Renderer, SimdLevel};
use std::time::Duration;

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

/// Multisampled frames (`RenderSettings::samples`) of the 1k and 1M spheres, Phong, 2 threads:
/// each sample count beside the single-sample frame of the same scene.
fn samples(c: &mut Criterion) {
    let mut g = c.benchmark_group("phong_1080p_samples");
    g.sample_size(10);
    for (name, segments, rings) in [("sphere1k", 22, 23), ("sphere1m", 708, 706)] {
        let mut scene = sphere_scene(segments, rings, Shading::Phong);
        let r = Renderer::new(2).unwrap();
        for samples in [1, 2, 4, 8, 16] {
            scene.render.samples = samples;
            g.bench_function(BenchmarkId::new(name, format!("{samples}x")), |b| {
                b.iter(|| r.render(&scene).unwrap())
            });
        }
    }
    g.finish();
}

/// Picks one stage's time.
type StageOf = fn(&litpipe::StageTimes) -> Duration;

/// Each stage of the 1M-triangle frame, per shading mode, on 2 threads: whole frames are rendered
/// and only the named stage's time (`Renderer::last_stage_times`) is counted.
fn stages(c: &mut Criterion) {
    let mut g = c.benchmark_group("sphere1m_1080p_stages");
    g.sample_size(10);
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        let scene = sphere_scene(708, 706, shading);
        let r = Renderer::new(2).unwrap();
        let stage_names: [(&str, StageOf); 3] = [
            ("vertex", |t| t.vertex),
            ("setup", |t| t.setup),
            ("tiles", |t| t.tiles),
        ];
        for (name, stage) in stage_names {
            let mode = format!("{shading:?}").to_lowercase();
            g.bench_function(BenchmarkId::new(mode, name), |b| {
                b.iter_custom(|iterations| {
                    let mut frame = litpipe::Frame::default();
                    (0..iterations)
                        .map(|_| {
                            r.render_into(&scene, litpipe::Outputs::default(), &mut frame)
                                .unwrap();
                            stage(&r.last_stage_times())
                        })
                        .sum()
                })
            });
        }
    }
    g.finish();
}

criterion_group!(
    benches,
    phong_by_simd_level,
    modes_and_threads,
    samples,
    stages
);
criterion_main!(benches);
