//! What every stage reads or writes for a frame, defined before all of them: the SIMD level
//! the frame is compiled for, the values fixed for the frame ([`FrameContext`]), which images
//! are wanted ([`Outputs`]), and the frame's planes as the tiles write them ([`FrameTarget`],
//! [`PixelOut`]).

use crate::lighting::{EyeLight, LightingModel};
use crate::scene::{Material, RenderSettings, Scene};
use glam::{Mat4, Vec3};

/// How the vertex lighting, the flat colours, rasterization and Gouraud and Phong shading are
/// compiled and how many points each step takes. Every level gives the same image, bit for
/// bit: the same operations in the same order per pixel, only more pixels per instruction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SimdLevel {
    /// One pixel at a time: the reference.
    Scalar,
    /// Eight at a time in portable code (SSE2 on x86-64).
    Lanes8,
    /// Sixteen at a time compiled for AVX2 (with FMA, BMI1/2, LZCNT and POPCNT, as every
    /// AVX2 CPU has; no multiply and add is fused, which would change results): two 8-wide
    /// registers per value, which gives the long dependency chains of `pow` twice the
    /// independent work.
    Avx2,
    /// Sixteen at a time compiled for AVX-512 F, VL, BW and DQ (Skylake-SP and later): the
    /// last three give the compiler masked and narrow-integer forms of the vector code.
    Avx512,
}

#[cfg(target_arch = "x86_64")]
use std::arch::is_x86_feature_detected as has;

/// The bit-manipulation extensions every CPU with AVX2 has (Haswell and later), which the
/// AVX2 and AVX-512 functions are also compiled with.
#[cfg(target_arch = "x86_64")]
fn x86_bit_features() -> bool {
    has!("bmi1") && has!("bmi2") && has!("lzcnt") && has!("popcnt")
}

impl SimdLevel {
    /// Every level, from the reference up.
    pub const ALL: [SimdLevel; 4] = [
        SimdLevel::Scalar,
        SimdLevel::Lanes8,
        SimdLevel::Avx2,
        SimdLevel::Avx512,
    ];

    /// Whether this CPU can run the level.
    pub fn is_supported(self) -> bool {
        match self {
            SimdLevel::Scalar | SimdLevel::Lanes8 => true,
            #[cfg(target_arch = "x86_64")]
            SimdLevel::Avx2 => has!("avx2") && has!("fma") && x86_bit_features(),
            #[cfg(target_arch = "x86_64")]
            SimdLevel::Avx512 => {
                has!("avx512f")
                    && has!("avx512vl")
                    && has!("avx512bw")
                    && has!("avx512dq")
                    && x86_bit_features()
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The levels a test compares: every level this CPU supports. The levels it cannot run
    /// are named on stderr (a test cannot check them here), and an environment variable
    /// `LITPIPE_REQUIRE_SIMD` listing levels by name (`avx2,avx512`) makes a missing one a
    /// panic, so that a machine meant to test a level cannot skip it silently.
    #[doc(hidden)]
    pub fn levels_under_test() -> Vec<SimdLevel> {
        let (run, skipped): (Vec<_>, Vec<_>) =
            SimdLevel::ALL.into_iter().partition(|l| l.is_supported());
        if !skipped.is_empty() {
            let names: Vec<_> = skipped.iter().map(|l| l.name()).collect();
            eprintln!(
                "SIMD levels not tested (this CPU lacks them): {}",
                names.join(", ")
            );
        }
        if let Ok(required) = std::env::var("LITPIPE_REQUIRE_SIMD") {
            for name in required.split(',').map(str::trim).filter(|n| !n.is_empty()) {
                let level = SimdLevel::ALL.into_iter().find(|l| l.name() == name);
                match level {
                    None => panic!("LITPIPE_REQUIRE_SIMD names `{name}`, not a SIMD level"),
                    Some(l) if !l.is_supported() => {
                        panic!("LITPIPE_REQUIRE_SIMD requires `{name}`, which this CPU cannot run")
                    }
                    Some(_) => {}
                }
            }
        }
        run
    }

    /// The best level this CPU supports.
    pub fn detect() -> Self {
        *SimdLevel::ALL
            .iter()
            .rev()
            .find(|l| l.is_supported())
            .unwrap_or(&SimdLevel::Scalar)
    }

    /// The level's name, as `--simd` takes it.
    pub fn name(self) -> &'static str {
        match self {
            SimdLevel::Scalar => "scalar",
            SimdLevel::Lanes8 => "lanes8",
            SimdLevel::Avx2 => "avx2",
            SimdLevel::Avx512 => "avx512",
        }
    }
}

/// Values that are fixed for a frame: matrices, eye-space lights, materials.
pub(crate) struct FrameContext {
    pub settings: RenderSettings,
    pub eye_from_world: Mat4,
    pub clip_from_eye: Mat4,
    pub lights: Vec<EyeLight>,
    pub ambient: Vec3,
    pub model: LightingModel,
    pub materials: Vec<Material>,
    /// Whether the per-term images are wanted, and which light's contribution.
    pub terms: bool,
    pub chosen_light: Option<usize>,
    pub simd: SimdLevel,
}

impl FrameContext {
    /// The frame's values, in `lights` and `materials` (cleared first) to reuse their memory.
    pub(super) fn new(
        scene: &Scene,
        outputs: Outputs,
        simd: SimdLevel,
        mut lights: Vec<EyeLight>,
        mut materials: Vec<Material>,
    ) -> Self {
        let settings = scene.render.clone();
        let eye_from_world = scene.camera.eye_from_world();
        let aspect = settings.width as f32 / settings.height as f32;
        lights.clear();
        lights.extend(
            scene
                .lights
                .iter()
                .map(|l| EyeLight::from_world(l, &eye_from_world)),
        );
        materials.clear();
        materials.extend(scene.objects.iter().map(|o| o.material));
        FrameContext {
            eye_from_world,
            clip_from_eye: scene.camera.clip_from_eye(aspect),
            lights,
            ambient: scene.ambient,
            model: LightingModel {
                specular: settings.specular,
                viewer: settings.viewer,
                attenuate_specular: settings.attenuate_specular,
            },
            materials,
            terms: outputs.terms || outputs.light.is_some(),
            chosen_light: outputs.light,
            simd,
            settings,
        }
    }
}

/// Which images a render produces besides the encoded colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Outputs {
    /// The unclamped linear intensity per pixel, RGB `f32`.
    pub linear: bool,
    /// The window depth in [0, 1] per pixel (1 where nothing was drawn).
    pub depth: bool,
    /// How many triangles covered each pixel centre, before the depth test (overdraw).
    pub coverage: bool,
    /// The interpolated eye-space position per pixel, XYZ `f32` (0 where nothing was drawn).
    pub position: bool,
    /// The shading normal per pixel, eye space, XYZ `f32`: the face normal for flat shading,
    /// the renormalised interpolated normal otherwise (0 where nothing was drawn).
    pub normal: bool,
    /// The equation's terms as images: emission, ambient, diffuse and specular, unclamped RGB;
    /// they add up to `linear` (for Gouraud shading to rounding: the colour interpolates the
    /// vertices' totals, the images each term). Each is interpolated the way the shading mode
    /// interpolates.
    pub terms: bool,
    /// The diffuse plus specular contribution of light `K` (in scene order) as an image.
    pub light: Option<usize>,
}

impl Outputs {
    /// Whether nothing but the encoded colour is asked for.
    pub fn wants_only_color(&self) -> bool {
        *self == Outputs::default()
    }
}

/// Everything written for one pixel.
pub(crate) struct PixelOut {
    pub bytes: [u8; 3],
    pub linear: Vec3,
    pub depth: f32,
    pub coverage: u32,
    pub position: Vec3,
    pub normal: Vec3,
    pub sample: crate::lighting::Sample,
}

/// Raw pointers into a frame's planes, written by the tiles in parallel.
pub(crate) struct FrameTarget {
    pub(super) width: usize,
    pub(super) color: *mut u8,
    pub(super) linear: *mut f32,
    pub(super) depth: *mut f32,
    pub(super) coverage: *mut u32,
    pub(super) position: *mut f32,
    pub(super) normal: *mut f32,
    /// Emission, ambient, diffuse, specular, chosen light.
    pub(super) terms: [*mut f32; 5],
    /// Coverage as alpha bytes (`RenderSettings::alpha`), written by `shade::resolve`.
    pub(super) alpha: *mut u8,
}

// Safety: every tile writes a disjoint set of pixels (see `FrameTarget::write`).
unsafe impl Sync for FrameTarget {}
unsafe impl Send for FrameTarget {}

impl FrameTarget {
    /// The colour bytes of pixels `x..x + n` of row `y`.
    ///
    /// # Safety
    /// The pixels must be inside the image, and no other thread may access them while the
    /// slice lives.
    #[inline]
    #[allow(clippy::mut_from_ref)] // The rows come from a raw pointer; disjointness is the contract.
    pub unsafe fn color_row(&self, y: usize, x: usize, n: usize) -> &mut [u8] {
        // Safety: guaranteed by the caller.
        unsafe { std::slice::from_raw_parts_mut(self.color.add(3 * (y * self.width + x)), 3 * n) }
    }

    /// Sets the alpha byte of pixel `(x, y)`, if the frame has an alpha plane.
    ///
    /// # Safety
    /// As [`FrameTarget::write`].
    #[inline]
    pub unsafe fn write_alpha(&self, x: usize, y: usize, alpha: u8) {
        if !self.alpha.is_null() {
            // Safety: guaranteed by the caller.
            unsafe { *self.alpha.add(y * self.width + x) = alpha };
        }
    }

    /// Writes pixel `(x, y)`'s depth, position and normal, where the frame has those planes.
    ///
    /// # Safety
    /// As [`FrameTarget::write`].
    #[inline]
    pub unsafe fn write_geometry(
        &self,
        x: usize,
        y: usize,
        depth: f32,
        position: Vec3,
        normal: Vec3,
    ) {
        let i = y * self.width + x;
        // Safety: guaranteed by the caller; null planes were not requested.
        unsafe {
            for (plane, v) in [(self.position, position), (self.normal, normal)] {
                if !plane.is_null() {
                    plane
                        .add(3 * i)
                        .copy_from_nonoverlapping(v.to_array().as_ptr(), 3);
                }
            }
            if !self.depth.is_null() {
                *self.depth.add(i) = depth;
            }
        }
    }

    /// Writes pixel `(x, y)` to every plane the frame has.
    ///
    /// # Safety
    /// `(x, y)` must be inside the image, and no other thread may write the same pixel.
    #[inline]
    pub unsafe fn write(&self, x: usize, y: usize, px: &PixelOut) {
        let i = y * self.width + x;
        // Safety: the caller guarantees `i` is in bounds and exclusively ours; null planes
        // were not requested and are skipped.
        unsafe {
            self.color
                .add(3 * i)
                .copy_from_nonoverlapping(px.bytes.as_ptr(), 3);
            for (plane, v) in [
                (self.linear, px.linear),
                (self.position, px.position),
                (self.normal, px.normal),
            ] {
                if !plane.is_null() {
                    plane
                        .add(3 * i)
                        .copy_from_nonoverlapping(v.to_array().as_ptr(), 3);
                }
            }
            let t = &px.sample.terms;
            for (plane, v) in self.terms.iter().zip([
                t.emission,
                t.ambient,
                t.diffuse,
                t.specular,
                px.sample.light,
            ]) {
                if !plane.is_null() {
                    plane
                        .add(3 * i)
                        .copy_from_nonoverlapping(v.to_array().as_ptr(), 3);
                }
            }
            if !self.depth.is_null() {
                *self.depth.add(i) = px.depth;
            }
            if !self.coverage.is_null() {
                *self.coverage.add(i) = px.coverage;
            }
        }
    }
}
