//! Stage 1, vertex processing: transforms, and per-vertex lighting for Gouraud shading.
//!
//! Every object's vertices go through `clip_from_eye * eye_from_world * world_from_model`. The
//! illumination equation is evaluated "after the model-view transformation" (slide 22), so
//! positions and normals are also kept in eye space; normals go through the inverse transpose
//! of the model-view matrix so that they stay perpendicular to non-uniformly scaled surfaces.
//!
//! All objects are concatenated into one vertex stream and one triangle stream, so later stages
//! see a single flat array of triangles in submission order.

use super::FrameContext;
use crate::lighting::{Sample, illuminate, illuminate_sample};
use crate::scene::{Scene, Shading};
use glam::{Mat3, Vec3, Vec4};
use rayon::prelude::*;

/// Vertices processed per parallel task. Fixed, so the work split never depends on the
/// number of threads (the results would not differ anyway: vertices are independent).
const VERTEX_CHUNK: usize = 4096;

/// The transformed vertices of every object, one entry per vertex, in object order.
#[derive(Debug, Default)]
pub(crate) struct VertexStream {
    /// Clip-space positions.
    pub clip: Vec<Vec4>,
    /// The planes each clip-space position is outside of (`clip::outcode`).
    pub outcode: Vec<u8>,
    /// Screen positions of the vertices with outcode 0 (`setup::project`); unused otherwise.
    pub screen: Vec<super::setup::ScreenVertex>,
    /// Eye-space positions.
    pub eye_position: Vec<Vec3>,
    /// Eye-space unit normals (zero where the mesh has a zero normal).
    pub eye_normal: Vec<Vec3>,
    /// Gouraud: the unclamped intensity with `N` (front faces).
    pub color_front: Vec<Vec3>,
    /// Gouraud with two-sided lighting: the unclamped intensity with `-N` (back faces).
    pub color_back: Vec<Vec3>,
    /// Gouraud with term images: the terms with `N`, then (two-sided) with `-N`.
    pub sample_front: Vec<Sample>,
    pub sample_back: Vec<Sample>,
}

/// Every object's triangles with global vertex indices, in submission order.
#[derive(Debug, Default)]
pub(crate) struct TriangleStream {
    /// Global vertex indices.
    pub indices: Vec<[u32; 3]>,
    /// The object each triangle belongs to.
    pub object: Vec<u32>,
}

/// Per-object values the later stages need.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ObjectInfo {
    /// Index into `FrameContext::materials`.
    pub material: u32,
    /// Whether the model-view matrix mirrors (negative determinant): the winding on screen is
    /// then reversed, and front and back are swapped back so that mirrored objects are not
    /// drawn inside out (as three.js does).
    pub mirrored: bool,
}

/// Runs the vertex stage for the whole scene, reusing the buffers' memory.
pub(crate) fn run(
    scene: &Scene,
    ctx: &FrameContext,
    viewport: &super::setup::Viewport,
    vertices: &mut VertexStream,
    triangles: &mut TriangleStream,
    objects: &mut Vec<ObjectInfo>,
) {
    let n_vertices: usize = scene.objects.iter().map(|o| o.mesh.positions().len()).sum();
    let n_triangles: usize = scene.objects.iter().map(|o| o.mesh.triangles().len()).sum();
    let gouraud = ctx.settings.shading == Shading::Gouraud;
    let two_sided_gouraud = gouraud && ctx.settings.two_sided;

    resize_zeroed(&mut vertices.clip, n_vertices);
    resize_zeroed(&mut vertices.outcode, n_vertices);
    resize_zeroed(&mut vertices.screen, n_vertices);
    resize_zeroed(&mut vertices.eye_position, n_vertices);
    resize_zeroed(&mut vertices.eye_normal, n_vertices);
    vertices.color_front.clear();
    vertices.color_back.clear();
    vertices.sample_front.clear();
    vertices.sample_back.clear();
    if gouraud && ctx.terms {
        vertices.sample_front.resize(n_vertices, Sample::default());
    }
    if two_sided_gouraud && ctx.terms {
        vertices.sample_back.resize(n_vertices, Sample::default());
    }
    if gouraud {
        vertices.color_front.resize(n_vertices, Vec3::ZERO);
    }
    if two_sided_gouraud {
        vertices.color_back.resize(n_vertices, Vec3::ZERO);
    }
    triangles.indices.clear();
    triangles.indices.reserve(n_triangles);
    triangles.object.clear();
    triangles.object.reserve(n_triangles);
    objects.clear();

    let mut base = 0usize;
    for (object_index, object) in scene.objects.iter().enumerate() {
        let mesh = &object.mesh;
        let n = mesh.positions().len();
        let eye_from_model = ctx.eye_from_world * object.transform.world_from_model();
        let clip_from_model = ctx.clip_from_eye * eye_from_model;
        // Normals by the inverse transpose (the contract; Foley and van Dam 5.6).
        let normal_from_model = Mat3::from_mat4(eye_from_model).inverse().transpose();
        let mirrored = Mat3::from_mat4(eye_from_model).determinant() < 0.0;
        objects.push(ObjectInfo {
            material: object_index as u32,
            mirrored,
        });
        let material = &ctx.materials[object_index];

        let range = base..base + n;
        let positions = mesh.positions();
        let normals = mesh.normals();
        vertices.clip[range.clone()]
            .par_chunks_mut(VERTEX_CHUNK)
            .zip(vertices.outcode[range.clone()].par_chunks_mut(VERTEX_CHUNK))
            .zip(vertices.screen[range.clone()].par_chunks_mut(VERTEX_CHUNK))
            .zip(vertices.eye_position[range.clone()].par_chunks_mut(VERTEX_CHUNK))
            .zip(vertices.eye_normal[range.clone()].par_chunks_mut(VERTEX_CHUNK))
            .enumerate()
            .for_each(|(chunk, ((((clip, code), screen), eye_p), eye_n))| {
                let start = chunk * VERTEX_CHUNK;
                for k in 0..clip.len() {
                    let p = positions[start + k];
                    clip[k] = clip_from_model * p.extend(1.0);
                    // Once per vertex rather than once per triangle corner.
                    code[k] = super::clip::outcode(clip[k], viewport.guard);
                    if code[k] == 0 {
                        screen[k] = super::setup::project(clip[k], viewport).unwrap_or_default();
                    }
                    eye_p[k] = eye_from_model.transform_point3(p);
                    eye_n[k] = match normals.get(start + k) {
                        Some(&nrm) => (normal_from_model * nrm).normalize_or_zero(),
                        None => Vec3::ZERO,
                    };
                }
            });

        if gouraud {
            let eye_p = &vertices.eye_position[range.clone()];
            let eye_n = &vertices.eye_normal[range.clone()];
            let light = |k: usize, sign: f32| {
                illuminate(
                    eye_p[k],
                    sign * eye_n[k],
                    material,
                    ctx.ambient,
                    &ctx.lights,
                    &ctx.model,
                )
            };
            vertices.color_front[range.clone()]
                .par_chunks_mut(VERTEX_CHUNK)
                .enumerate()
                .for_each(|(chunk, out)| {
                    for (k, c) in out.iter_mut().enumerate() {
                        *c = light(chunk * VERTEX_CHUNK + k, 1.0);
                    }
                });
            if ctx.terms {
                let sample = |k: usize, sign: f32| {
                    illuminate_sample(
                        eye_p[k],
                        sign * eye_n[k],
                        material,
                        ctx.ambient,
                        &ctx.lights,
                        &ctx.model,
                        ctx.chosen_light,
                    )
                };
                for (k, out) in vertices.sample_front[range.clone()].iter_mut().enumerate() {
                    *out = sample(k, 1.0);
                }
                if two_sided_gouraud {
                    for (k, out) in vertices.sample_back[range.clone()].iter_mut().enumerate() {
                        *out = sample(k, -1.0);
                    }
                }
            }
            if two_sided_gouraud {
                vertices.color_back[range.clone()]
                    .par_chunks_mut(VERTEX_CHUNK)
                    .enumerate()
                    .for_each(|(chunk, out)| {
                        for (k, c) in out.iter_mut().enumerate() {
                            *c = light(chunk * VERTEX_CHUNK + k, -1.0);
                        }
                    });
            }
        }

        let offset = base as u32;
        triangles
            .indices
            .extend(mesh.triangles().iter().map(|t| t.map(|i| i + offset)));
        triangles.object.extend(std::iter::repeat_n(
            object_index as u32,
            mesh.triangles().len(),
        ));
        base += n;
    }
}

/// Resizes a buffer to `n` zeroed elements, keeping its allocation.
fn resize_zeroed<T: Copy + Default>(buf: &mut Vec<T>, n: usize) {
    buf.clear();
    buf.resize(n, T::default());
}
