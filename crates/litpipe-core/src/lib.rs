//! litpipe: the lit rasterization pipeline of the lecture *Illumination and Shading*, on the CPU.
//!
//! The pipeline, in order (each stage is a module of [`pipeline`]):
//!
//! 1. `pipeline::vertex`: model-view and projection transforms; eye-space positions and
//!    normals (normals by the inverse transpose); for Gouraud shading, the illumination
//!    equation at every vertex.
//! 2. `pipeline::clip`: outcodes, trivial reject, homogeneous clipping against the near and
//!    far planes and, for triangles that leave it, the guard band.
//! 3. `pipeline::setup`: perspective divide, viewport, snapping to 16.8 fixed point, culling,
//!    edge functions with the top-left rule, depth planes; binning into 64x64 tiles.
//! 4. `pipeline::raster`: per tile, in submission order, coverage and the depth test into a
//!    visibility buffer (nearest triangle per pixel).
//! 5. `pipeline::shade`: per visible pixel, flat, Gouraud or Phong shading with the
//!    [`lighting`] equation.
//! 6. [`pipeline::output`]: clamping and linear or sRGB encoding into bytes.
//!
//! The illumination equation itself lives in [`lighting`], in one function that reads like the
//! lecture's slide 16. Meshes and their normals are in [`mesh`] and [`normals`], the built-in
//! shapes in [`primitives`], and the plain-data scene description in [`scene`].
//!
//! The crate does no I/O and keeps no global state: a [`Renderer`] owns its thread pool and
//! scratch memory, takes a [`Scene`] and returns a [`Frame`].

#![warn(missing_docs)]

pub mod lanes;
pub mod lighting;
pub mod mesh;
pub mod normals;
pub mod pipeline;
pub mod primitives;
pub mod scene;
pub mod specimens;
#[cfg(test)]
mod test_rng;
pub mod topology;
pub mod validate;

pub use glam;
pub use mesh::{Mesh, MeshError};
pub use normals::NormalMode;
pub use pipeline::{Frame, FrameStats, Outputs, RenderError, Renderer, SimdLevel, StageTimes};
pub use scene::{
    Camera, Cull, Encoding, Interpolation, Light, LightKind, Material, Object, Projection,
    RenderSettings, Scene, Shading, SpecularModel, Transform, Viewer,
};
