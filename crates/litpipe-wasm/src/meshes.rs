//! The two meshes the page needs that are not built-in primitives (the lecture's T-junction and
//! a mesh file dropped on the page: OBJ, PLY, STL, GLB or glTF), and the choice of mesh for
//! each object of the page.

use litpipe::Mesh;
use litpipe::glam::Vec3;
use litpipe::primitives::Primitive;

/// The objects the page offers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ObjectKind {
    /// A UV sphere of 12 segments and 7 rings: big faces, so Gouraud misses highlights.
    SphereCoarse,
    /// A UV sphere of 64 segments and 32 rings.
    SphereFine,
    /// The default icosphere (2 subdivisions).
    Icosphere,
    /// The Utah teapot, 8 x 8 quads per patch (4096 triangles).
    Teapot,
    /// The default torus.
    Torus,
    /// The cube.
    Cube,
    /// A 16-sided cylinder: flat shading shows a staircase of facets (Mach bands).
    Cylinder,
    /// A square of two triangles: screen-space interpolation bends what is drawn on it.
    Plane,
    /// A cylinder patch whose upper half is refined and lower half is not: T-junctions.
    TJunction,
    /// The mesh file passed to the session (any format [`read_mesh`] reads; the name `obj`
    /// in the parameter string is kept from when it was OBJ only).
    Obj,
}

impl ObjectKind {
    /// Every kind with its name in the parameter string.
    pub const ALL: [(&'static str, ObjectKind); 10] = [
        ("sphere_coarse", ObjectKind::SphereCoarse),
        ("sphere_fine", ObjectKind::SphereFine),
        ("icosphere", ObjectKind::Icosphere),
        ("teapot", ObjectKind::Teapot),
        ("torus", ObjectKind::Torus),
        ("cube", ObjectKind::Cube),
        ("cylinder", ObjectKind::Cylinder),
        ("plane", ObjectKind::Plane),
        ("tjunction", ObjectKind::TJunction),
        ("obj", ObjectKind::Obj),
    ];

    /// The name in the parameter string.
    pub fn name(self) -> &'static str {
        ObjectKind::ALL
            .iter()
            .find(|(_, k)| *k == self)
            .map_or("?", |(n, _)| n)
    }

    /// Whether the surface is open, so that its back is visible: drawn without culling and
    /// lit on both sides.
    pub fn is_open(self) -> bool {
        matches!(
            self,
            ObjectKind::Plane | ObjectKind::TJunction | ObjectKind::Obj
        )
    }

    /// The mesh of a built-in kind, with its analytic normals; `None` for [`ObjectKind::Obj`].
    pub fn builtin_mesh(self) -> Option<Mesh> {
        let primitive = |name: &str, params: &[(&str, f64)]| {
            let mut p = Primitive::from_name(name).expect("a built-in primitive name");
            for &(k, v) in params {
                p.set(k, v).expect("a valid primitive parameter");
            }
            p.mesh()
        };
        Some(match self {
            ObjectKind::SphereCoarse => primitive("sphere", &[("segments", 12.0), ("rings", 7.0)]),
            ObjectKind::SphereFine => primitive("sphere", &[("segments", 64.0), ("rings", 32.0)]),
            ObjectKind::Icosphere => primitive("icosphere", &[]),
            ObjectKind::Teapot => primitive("teapot", &[]),
            ObjectKind::Torus => primitive("torus", &[]),
            ObjectKind::Cube => primitive("cube", &[]),
            ObjectKind::Cylinder => primitive("cylinder", &[("segments", 16.0)]),
            ObjectKind::Plane => primitive("plane", &[]),
            ObjectKind::TJunction => t_junction(),
            ObjectKind::Obj => return None,
        })
    }
}

/// A patch of the unit cylinder around the y axis, facing +z, whose upper half (y from 0 to 1)
/// has twice as many columns and rows as its lower half (y from -1 to 0).
///
/// Along the boundary y = 0 every second vertex of the upper half is a T-junction: it lies on
/// an edge of the lower half (at the midpoint of the chord, so there is no geometric gap) but is
/// not a vertex of it. Its normal is the cylinder's, at its angle. Gouraud shading evaluates
/// the equation there for the upper triangles, while the lower triangle interpolates between
/// the edge's two ends: a highlight near the T-vertex ends in a seam along the boundary.
pub fn t_junction() -> Mesh {
    const COLUMNS: u32 = 4; // of the lower half; the upper half has 2 * COLUMNS
    let half_angle = 50f32.to_radians();
    let angle = |i: u32, n: u32| -half_angle + 2.0 * half_angle * i as f32 / n as f32;
    let on_cylinder = |theta: f32, y: f32| Vec3::new(theta.sin(), y, theta.cos());
    let radial = |theta: f32| Vec3::new(theta.sin(), 0.0, theta.cos());

    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut push = |p: Vec3, n: Vec3| {
        positions.push(p);
        normals.push(n);
        (positions.len() - 1) as u32
    };
    // Lower row (y = -1) and the boundary's coarse vertices (y = 0).
    let bottom: Vec<u32> = (0..=COLUMNS)
        .map(|i| {
            push(
                on_cylinder(angle(i, COLUMNS), -1.0),
                radial(angle(i, COLUMNS)),
            )
        })
        .collect();
    let coarse: Vec<u32> = (0..=COLUMNS)
        .map(|i| {
            push(
                on_cylinder(angle(i, COLUMNS), 0.0),
                radial(angle(i, COLUMNS)),
            )
        })
        .collect();
    // The boundary seen from above: the coarse vertices, with the T-vertices between them.
    let fine = 2 * COLUMNS;
    let mut boundary = Vec::new();
    for i in 0..=fine {
        if i % 2 == 0 {
            boundary.push(coarse[(i / 2) as usize]);
        } else {
            let a = on_cylinder(angle(i / 2, COLUMNS), 0.0);
            let b = on_cylinder(angle(i / 2 + 1, COLUMNS), 0.0);
            boundary.push(push(0.5 * (a + b), radial(angle(i, fine))));
        }
    }
    let rows_above: Vec<Vec<u32>> = [0.5f32, 1.0]
        .iter()
        .map(|&y| {
            (0..=fine)
                .map(|i| push(on_cylinder(angle(i, fine), y), radial(angle(i, fine))))
                .collect()
        })
        .collect();

    // Quads (u0, v0), (u1, v0), (u1, v1), (u0, v1) wind counter-clockwise seen from outside
    // (d/dtheta x d/dy points away from the axis).
    let mut triangles = Vec::new();
    let mut quads = |lower: &[u32], upper: &[u32]| {
        for i in 0..lower.len() - 1 {
            let (a, b, c, d) = (lower[i], lower[i + 1], upper[i + 1], upper[i]);
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    };
    quads(&bottom, &coarse);
    quads(&boundary, &rows_above[0]);
    quads(&rows_above[0], &rows_above[1]);
    Mesh::with_normals(positions, normals, triangles).expect("the T-junction patch is valid")
}

/// Parses the text of a Wavefront OBJ file with the command line's reader
/// (`litpipe_io::mesh_file::parse_obj`): polygons become triangle fans, every group and object
/// is merged, and the `vn` normals are kept when every face has them.
pub fn parse_obj(text: &str) -> Result<Mesh, String> {
    litpipe_io::mesh_file::parse_obj(std::path::Path::new("the dropped OBJ file"), text)
        .map_err(|e| e.to_string())
}

/// Reads a dropped mesh file with the command line's readers
/// (`litpipe_io::mesh_file::read`), by the extension of `name`: OBJ, PLY, STL, GLB, or glTF
/// whose buffers are data URIs. The file comes alone, so the files it names cannot be opened:
/// an OBJ's `.mtl` is skipped (its materials are not used here anyway) and a glTF's external
/// buffer is an error naming it. Every triangle is kept, with the file's normals when it has
/// them for every vertex.
pub fn read_mesh(name: &str, bytes: &[u8]) -> Result<Mesh, String> {
    use litpipe_io::mesh_file::{Format, NoFiles, read};
    let path = std::path::Path::new(name);
    let format = Format::of_path(path).ok_or_else(|| {
        let known: Vec<String> = Format::ALL
            .iter()
            .map(|f| format!(".{}", f.extension()))
            .collect();
        format!(
            "{name}: not a mesh file the page reads (it reads {})",
            known.join(", ")
        )
    })?;
    read(format, path, bytes, &NoFiles)
        .map(|file| file.mesh)
        .map_err(|e| e.to_string())
}
