//! Built-in primitives: the shapes a scene names instead of a mesh file.
//!
//! Every generator follows the same conventions: right-handed and y up, centred at the origin
//! (the teapot stands on y = 0 instead), triangles counter-clockwise seen from outside so that
//! the face normal `(B - A) x (C - A)` points outward, and analytic unit vertex normals attached
//! to the mesh. Because a scene may replace those normals by averaged ones, the meshes are
//! welded wherever the surface is smooth (the sphere's seam, its poles) and split only where it
//! has a crease (the cube's edges, the rims of caps), and none contains a zero-area triangle.
//!
//! A [`Primitive`] is plain data: [`Primitive::from_name`] gives the defaults,
//! [`Primitive::set`] changes one validated parameter at a time, as a scene loader reads them,
//! and [`Primitive::mesh`] generates the triangles.

mod bezier;
mod planar;
mod revolve;
mod sphere;
pub mod teapot;
mod torus;
mod weld;

#[cfg(test)]
mod checks;

use crate::mesh::Mesh;
use glam::Vec3;

pub use teapot::parse_bpt;

/// A built-in shape with its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Primitive {
    /// A UV sphere: `segments` meridians, `rings` bands of latitude, single-vertex poles.
    Sphere {
        /// Radius (default 1).
        radius: f32,
        /// Vertices around each circle of latitude, at least 3 (default 32).
        segments: u32,
        /// Bands from pole to pole, at least 2 (default 16).
        rings: u32,
    },
    /// An icosahedron whose triangles are each split into four `subdivisions` times, with every
    /// new vertex projected onto the sphere.
    Icosphere {
        /// Radius (default 1).
        radius: f32,
        /// Subdivision steps, 0 to 8 (default 2).
        subdivisions: u32,
    },
    /// An axis-aligned cube with split vertices at its edges (24 vertices, 12 triangles).
    Cube {
        /// Edge length (default 2, spanning -1..1).
        size: f32,
    },
    /// A square in the xz plane at y = 0, facing +y, made of `subdivisions` x `subdivisions`
    /// quads.
    Plane {
        /// Edge length (default 2, spanning -1..1 in x and z).
        size: f32,
        /// Quads along each edge, 1 to 4096 (default 1).
        subdivisions: u32,
    },
    /// A cylinder around the y axis from y = -height/2 to +height/2.
    Cylinder {
        /// Radius (default 1).
        radius: f32,
        /// Height (default 2).
        height: f32,
        /// Vertices around the axis, at least 3 (default 32).
        segments: u32,
        /// Whether the two ends are closed by discs (default true).
        caps: bool,
    },
    /// A cone around the y axis with its base at y = -height/2 and its apex at +height/2.
    Cone {
        /// Radius of the base (default 1).
        radius: f32,
        /// Height (default 2).
        height: f32,
        /// Vertices around the axis, at least 3 (default 32).
        segments: u32,
        /// Whether the base is closed by a disc (default true).
        caps: bool,
    },
    /// A torus lying in the xz plane around the y axis.
    Torus {
        /// Distance from the axis to the centre of the tube (default 1).
        radius: f32,
        /// Radius of the tube (default 0.25).
        tube_radius: f32,
        /// Steps around the y axis, at least 3 (default 48).
        segments: u32,
        /// Steps around the tube, at least 3 (default 24).
        tube_segments: u32,
    },
    /// The Utah teapot (Newell 1975) from its 32 bicubic Bezier patches, standing on y = 0 with
    /// its body around the y axis and the spout towards +x.
    Teapot {
        /// Scale: the belly's radius is `size` and the height `1.575 * size` (default 1).
        size: f32,
        /// Each patch becomes a `tessellation` x `tessellation` grid, 1 to 64 (default 8).
        tessellation: u32,
    },
}

/// Why a primitive or one of its parameters was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PrimitiveError {
    /// The name is not one of [`Primitive::NAMES`].
    #[error(
        "unknown primitive \"{0}\"; the built-in primitives are: sphere, icosphere, cube, plane, cylinder, cone, torus, teapot"
    )]
    UnknownName(String),
    /// The primitive has no parameter of that name.
    #[error("primitive \"{primitive}\" has no parameter `{parameter}`; it takes: {accepted}")]
    UnknownParameter {
        /// The primitive's name.
        primitive: &'static str,
        /// The parameter that was asked for.
        parameter: String,
        /// The parameters it does take, separated by ", ".
        accepted: String,
    },
    /// The value is not allowed for that parameter.
    #[error("parameter `{parameter}` of \"{primitive}\" must be {expected}, not {value}")]
    OutOfRange {
        /// The primitive's name.
        primitive: &'static str,
        /// The parameter's name.
        parameter: &'static str,
        /// What it must be, as a phrase ("an integer from 3 to 4096").
        expected: &'static str,
        /// The rejected value.
        value: f64,
    },
}

/// The admissible range of a count parameter.
#[derive(Debug, Clone, Copy)]
struct Count {
    min: u32,
    max: u32,
    expected: &'static str,
}

impl Count {
    /// Clamps a count that did not come through [`Primitive::set`].
    fn clamp(self, n: u32) -> u32 {
        n.clamp(self.min, self.max)
    }
}

// The upper limits keep every mesh below about 17 million vertices, far inside `u32` indices.
const SEGMENTS: Count = Count {
    min: 3,
    max: 4096,
    expected: "an integer from 3 to 4096",
};
const RINGS: Count = Count {
    min: 2,
    max: 4096,
    expected: "an integer from 2 to 4096",
};
const ICO_SUBDIVISIONS: Count = Count {
    min: 0,
    max: 8,
    expected: "an integer from 0 to 8",
};
const PLANE_SUBDIVISIONS: Count = Count {
    min: 1,
    max: 4096,
    expected: "an integer from 1 to 4096",
};
const TESSELLATION: Count = Count {
    min: 1,
    max: 64,
    expected: "an integer from 1 to 64",
};

/// Lengths are kept within six orders of magnitude of 1 so that no product in the generators
/// (areas of the smallest triangles included) underflows or overflows `f32`.
const MIN_LENGTH: f64 = 1e-6;
const MAX_LENGTH: f64 = 1e6;
const LENGTH_EXPECTED: &str = "a positive number from 1e-6 to 1e6";

/// Clamps a length that did not come through [`Primitive::set`]; NaN becomes `default`.
fn length(x: f32, default: f32) -> f32 {
    if x.is_nan() {
        default
    } else {
        x.clamp(MIN_LENGTH as f32, MAX_LENGTH as f32)
    }
}

/// A mutable view of one parameter, with what it accepts.
enum Slot<'a> {
    Length(&'a mut f32),
    Count(&'a mut u32, Count),
    Flag(&'a mut bool),
}

impl Primitive {
    /// The names of the built-in primitives, as scenes spell them.
    pub const NAMES: [&'static str; 8] = [
        "sphere",
        "icosphere",
        "cube",
        "plane",
        "cylinder",
        "cone",
        "torus",
        "teapot",
    ];

    /// The primitive called `name` (exactly as in [`Primitive::NAMES`]), with its defaults.
    pub fn from_name(name: &str) -> Result<Primitive, PrimitiveError> {
        Ok(match name {
            "sphere" => Primitive::Sphere {
                radius: 1.0,
                segments: 32,
                rings: 16,
            },
            "icosphere" => Primitive::Icosphere {
                radius: 1.0,
                subdivisions: 2,
            },
            "cube" => Primitive::Cube { size: 2.0 },
            "plane" => Primitive::Plane {
                size: 2.0,
                subdivisions: 1,
            },
            "cylinder" => Primitive::Cylinder {
                radius: 1.0,
                height: 2.0,
                segments: 32,
                caps: true,
            },
            "cone" => Primitive::Cone {
                radius: 1.0,
                height: 2.0,
                segments: 32,
                caps: true,
            },
            "torus" => Primitive::Torus {
                radius: 1.0,
                tube_radius: 0.25,
                segments: 48,
                tube_segments: 24,
            },
            "teapot" => Primitive::Teapot {
                size: 1.0,
                tessellation: 8,
            },
            _ => return Err(PrimitiveError::UnknownName(name.to_owned())),
        })
    }

    /// The primitive's name, one of [`Primitive::NAMES`].
    pub fn name(&self) -> &'static str {
        match self {
            Primitive::Sphere { .. } => "sphere",
            Primitive::Icosphere { .. } => "icosphere",
            Primitive::Cube { .. } => "cube",
            Primitive::Plane { .. } => "plane",
            Primitive::Cylinder { .. } => "cylinder",
            Primitive::Cone { .. } => "cone",
            Primitive::Torus { .. } => "torus",
            Primitive::Teapot { .. } => "teapot",
        }
    }

    /// The names of the parameters [`Primitive::set`] accepts, in declaration order.
    pub fn parameter_names(&self) -> &'static [&'static str] {
        match self {
            Primitive::Sphere { .. } => &["radius", "segments", "rings"],
            Primitive::Icosphere { .. } => &["radius", "subdivisions"],
            Primitive::Cube { .. } => &["size"],
            Primitive::Plane { .. } => &["size", "subdivisions"],
            Primitive::Cylinder { .. } | Primitive::Cone { .. } => {
                &["radius", "height", "segments", "caps"]
            }
            Primitive::Torus { .. } => &["radius", "tube_radius", "segments", "tube_segments"],
            Primitive::Teapot { .. } => &["size", "tessellation"],
        }
    }

    /// Sets one parameter by name.
    ///
    /// Lengths (`radius`, `tube_radius`, `size`, `height`) must be from 1e-6 to 1e6; counts
    /// must be whole numbers within their documented range; the flag `caps` takes 0 (false) or
    /// 1 (true). NaN and infinities are always rejected, and a rejected value leaves the
    /// primitive unchanged.
    pub fn set(&mut self, parameter: &str, value: f64) -> Result<(), PrimitiveError> {
        let primitive = self.name();
        let accepted = self.parameter_names().join(", ");
        let Some((name, slot)) = self.slot(parameter) else {
            return Err(PrimitiveError::UnknownParameter {
                primitive,
                parameter: parameter.to_owned(),
                accepted,
            });
        };
        let out_of_range = |expected| PrimitiveError::OutOfRange {
            primitive,
            parameter: name,
            expected,
            value,
        };
        // `contains` is false for NaN, and the ranges are finite, so infinities fail too.
        match slot {
            Slot::Length(x) => {
                if !(MIN_LENGTH..=MAX_LENGTH).contains(&value) {
                    return Err(out_of_range(LENGTH_EXPECTED));
                }
                *x = value as f32;
            }
            Slot::Count(n, range) => {
                if value.fract() != 0.0
                    || !(f64::from(range.min)..=f64::from(range.max)).contains(&value)
                {
                    return Err(out_of_range(range.expected));
                }
                *n = value as u32;
            }
            Slot::Flag(b) => {
                if value != 0.0 && value != 1.0 {
                    return Err(out_of_range("0 (false) or 1 (true)"));
                }
                *b = value == 1.0;
            }
        }
        Ok(())
    }

    /// The parameter called `parameter`, with its static name, or `None`.
    fn slot(&mut self, parameter: &str) -> Option<(&'static str, Slot<'_>)> {
        use Primitive as P;
        Some(match (self, parameter) {
            (
                P::Sphere { radius, .. }
                | P::Icosphere { radius, .. }
                | P::Cylinder { radius, .. }
                | P::Cone { radius, .. }
                | P::Torus { radius, .. },
                "radius",
            ) => ("radius", Slot::Length(radius)),
            (P::Cube { size } | P::Plane { size, .. } | P::Teapot { size, .. }, "size") => {
                ("size", Slot::Length(size))
            }
            (P::Cylinder { height, .. } | P::Cone { height, .. }, "height") => {
                ("height", Slot::Length(height))
            }
            (P::Torus { tube_radius, .. }, "tube_radius") => {
                ("tube_radius", Slot::Length(tube_radius))
            }
            (
                P::Sphere { segments, .. }
                | P::Cylinder { segments, .. }
                | P::Cone { segments, .. }
                | P::Torus { segments, .. },
                "segments",
            ) => ("segments", Slot::Count(segments, SEGMENTS)),
            (P::Torus { tube_segments, .. }, "tube_segments") => {
                ("tube_segments", Slot::Count(tube_segments, SEGMENTS))
            }
            (P::Sphere { rings, .. }, "rings") => ("rings", Slot::Count(rings, RINGS)),
            (P::Icosphere { subdivisions, .. }, "subdivisions") => {
                ("subdivisions", Slot::Count(subdivisions, ICO_SUBDIVISIONS))
            }
            (P::Plane { subdivisions, .. }, "subdivisions") => (
                "subdivisions",
                Slot::Count(subdivisions, PLANE_SUBDIVISIONS),
            ),
            (P::Teapot { tessellation, .. }, "tessellation") => {
                ("tessellation", Slot::Count(tessellation, TESSELLATION))
            }
            (P::Cylinder { caps, .. } | P::Cone { caps, .. }, "caps") => ("caps", Slot::Flag(caps)),
            _ => return None,
        })
    }

    /// Generates the mesh, with analytic unit vertex normals.
    ///
    /// Parameters that did not come through [`Primitive::set`] are clamped into their ranges
    /// (a NaN length becomes the default) rather than causing a panic.
    pub fn mesh(&self) -> Mesh {
        match *self {
            Primitive::Sphere {
                radius,
                segments,
                rings,
            } => sphere::uv_sphere(
                length(radius, 1.0),
                SEGMENTS.clamp(segments),
                RINGS.clamp(rings),
            ),
            Primitive::Icosphere {
                radius,
                subdivisions,
            } => sphere::icosphere(length(radius, 1.0), ICO_SUBDIVISIONS.clamp(subdivisions)),
            Primitive::Cube { size } => planar::cube(length(size, 2.0)),
            Primitive::Plane { size, subdivisions } => {
                planar::plane(length(size, 2.0), PLANE_SUBDIVISIONS.clamp(subdivisions))
            }
            Primitive::Cylinder {
                radius,
                height,
                segments,
                caps,
            } => revolve::cylinder(
                length(radius, 1.0),
                length(height, 2.0),
                SEGMENTS.clamp(segments),
                caps,
            ),
            Primitive::Cone {
                radius,
                height,
                segments,
                caps,
            } => revolve::cone(
                length(radius, 1.0),
                length(height, 2.0),
                SEGMENTS.clamp(segments),
                caps,
            ),
            Primitive::Torus {
                radius,
                tube_radius,
                segments,
                tube_segments,
            } => torus::torus(
                length(radius, 1.0),
                length(tube_radius, 0.25),
                SEGMENTS.clamp(segments),
                SEGMENTS.clamp(tube_segments),
            ),
            Primitive::Teapot { size, tessellation } => {
                teapot::teapot(length(size, 1.0), TESSELLATION.clamp(tessellation))
            }
        }
    }
}

/// Assembles a generator's arrays into a [`Mesh`].
///
/// Triangles whose corners coincide are dropped as a last safeguard: the generators avoid them
/// by construction, but extreme parameter combinations (a spindle torus whose inner circle
/// shrinks to a point) can still produce them, and a zero-area triangle has no normal.
fn assemble(positions: Vec<Vec3>, normals: Vec<Vec3>, mut triangles: Vec<[u32; 3]>) -> Mesh {
    triangles.retain(|t| {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        (b - a).cross(c - a) != Vec3::ZERO
    });
    Mesh::with_normals(positions, normals, triangles)
        .expect("primitive generators produce finite positions and in-range indices")
}

/// The unit vector at angle `phi` around the y axis, in the xz plane: +z at 0, +x at 90
/// degrees. With this convention a quad ordered (angle, angle + step, up) winds outward.
fn around_y(phi: f32) -> Vec3 {
    let (s, c) = phi.sin_cos();
    Vec3::new(s, 0.0, c)
}

#[cfg(test)]
#[path = "api_tests.rs"]
mod tests;
