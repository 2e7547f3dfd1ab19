//! Steady state allocates nothing: once a renderer and a frame have seen a scene, rendering it
//! again into the same frame makes no heap allocation, in every shading mode, on one thread and
//! on several. A counting global allocator (this test binary only) checks it.

mod common;

use common::*;
use litpipe::glam::Vec3;
use litpipe::primitives::Primitive;
use litpipe::scene::*;
use litpipe::{Frame, Outputs, Renderer};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Counts allocations while `COUNTING` is set.
struct Counting;

static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // Safety: forwarded with the caller's layout.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // Safety: forwarded from the caller.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // Safety: forwarded from the caller.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

#[test]
fn rendering_again_into_the_same_frame_allocates_nothing() {
    // More than one setup chunk (8192 triangles), a clipped triangle (the near plane cuts the
    // floor), two objects; then the same with vertex colours on the sphere.
    let plain_sphere = smooth_sphere(1.0, 96, 64);
    let colors = plain_sphere.positions().iter().map(|p| p.abs()).collect();
    let colored_sphere = plain_sphere.clone().with_colors(colors).unwrap();
    let mut floor = object(
        Primitive::Plane {
            size: 40.0,
            subdivisions: 4,
        }
        .mesh(),
        shiny(),
    );
    floor.transform.translate = Vec3::new(0.0, -1.0, 0.0);
    let light = Light {
        kind: LightKind::Point {
            position: Vec3::new(2.0, 2.0, 3.0),
            attenuation: [1.0, 0.1, 0.02],
        },
        diffuse: Vec3::ONE,
        specular: Vec3::ONE,
    };
    let camera = perspective_camera(Vec3::new(0.0, 0.5, 4.0), Vec3::ZERO, 50.0, 0.5, 50.0);
    // Every renderer lives to the end: a dropped renderer's threads exit in the background,
    // and their thread-local destructors (crossbeam's epoch) allocate while another frame is
    // being counted.
    let renderers = [Renderer::new(1).unwrap(), Renderer::new(2).unwrap()];
    for renderer in &renderers {
        let threads = renderer.threads();
        for (shading, sphere) in [Shading::Flat, Shading::Gouraud, Shading::Phong]
            .into_iter()
            .flat_map(|s| [(s, &plain_sphere), (s, &colored_sphere)])
        {
            let s = scene(
                settings(320, 240, shading),
                camera,
                vec![object(sphere.clone(), shiny()), floor.clone()],
                vec![light],
                Vec3::splat(0.1),
            );
            let mut frame = Frame::default();
            renderer
                .render_into(&s, Outputs::default(), &mut frame)
                .unwrap();
            assert!(frame.stats.pixels_shaded > 10_000);
            ALLOCATIONS.store(0, Ordering::Relaxed);
            COUNTING.store(true, Ordering::Relaxed);
            let result = renderer.render_into(&s, Outputs::default(), &mut frame);
            COUNTING.store(false, Ordering::Relaxed);
            result.unwrap();
            assert_eq!(
                ALLOCATIONS.load(Ordering::Relaxed),
                0,
                "allocations in the second {shading:?} frame with {threads} threads (vertex \
                 colours: {})",
                sphere.has_colors()
            );
        }
    }
}
