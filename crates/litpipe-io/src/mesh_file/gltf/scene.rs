//! The scene's node hierarchy, its triangle primitives checked before reading, and the merged
//! mesh.

use super::Ctx;
use super::accessor::{Layout, float_decoder, index_decoder};
use crate::error::LoadError;
use gltf::json;
use json::accessor::Type;
use json::mesh::{Mode, Semantic};
use json::validation::Checked;
use litpipe::Mesh;
use litpipe::glam::{Mat3, Mat4, Quat, Vec2, Vec3};

/// At most this many vertices, and as many triangles, are drawn from one file (2^27): a bound
/// on what instancing can multiply a small file into.
pub(crate) const MAX_ELEMENTS: usize = 1 << 27;

/// One node's mesh, to be drawn with the node's world matrix.
pub(super) struct Draw {
    node: usize,
    mesh: usize,
    world: Mat4,
}

/// The meshes the scene draws, with their world matrices, in the order of a depth-first walk
/// of the nodes (children in the order they are listed).
pub(super) fn draws(ctx: &Ctx) -> Result<Vec<Draw>, LoadError> {
    let root = ctx.root;
    let n = root.nodes.len();
    let check_node = |user: &str, i: usize| {
        if i < n {
            Ok(i)
        } else {
            Err(ctx.invalid(format!(
                "{user}: node {i} does not exist (the file has {n})"
            )))
        }
    };
    let scene_index = match root.scene {
        Some(s) => Some(s.value()),
        None if !root.scenes.is_empty() => Some(0),
        None => None,
    };
    let roots: Vec<usize> = match scene_index {
        Some(s) => {
            let Some(scene) = root.scenes.get(s) else {
                return Err(ctx.invalid(format!(
                    "scene: scene {s} does not exist (the file has {})",
                    root.scenes.len()
                )));
            };
            let user = format!("scenes[{s}].nodes");
            scene
                .nodes
                .iter()
                .map(|i| check_node(&user, i.value()))
                .collect::<Result<_, _>>()?
        }
        None => {
            // No scene: every node that is no node's child.
            let mut child = vec![false; n];
            for node in &root.nodes {
                for c in node.children.iter().flatten() {
                    if let Some(slot) = child.get_mut(c.value()) {
                        *slot = true;
                    }
                }
            }
            (0..n).filter(|&i| !child[i]).collect()
        }
    };
    let mut seen = vec![false; n];
    let mut out = Vec::new();
    let mut stack: Vec<(usize, Mat4)> = roots.iter().rev().map(|&i| (i, Mat4::IDENTITY)).collect();
    while let Some((i, parent)) = stack.pop() {
        if std::mem::replace(&mut seen[i], true) {
            return Err(ctx.invalid(format!(
                "nodes[{i}] is reached twice from the scene: the node hierarchy must be a tree"
            )));
        }
        let node = &root.nodes[i];
        let world = parent * local_matrix(ctx, i, node)?;
        if let Some(m) = node.mesh {
            let m = m.value();
            if m >= root.meshes.len() {
                return Err(ctx.invalid(format!(
                    "nodes[{i}].mesh: mesh {m} does not exist (the file has {})",
                    root.meshes.len()
                )));
            }
            out.push(Draw {
                node: i,
                mesh: m,
                world,
            });
        }
        let user = format!("nodes[{i}].children");
        for c in node.children.iter().flatten().rev() {
            stack.push((check_node(&user, c.value())?, world));
        }
    }
    Ok(out)
}

/// A node's local matrix: its `matrix`, or translation × rotation × scale.
fn local_matrix(ctx: &Ctx, i: usize, node: &json::Node) -> Result<Mat4, LoadError> {
    let not_finite = |what: &str| ctx.invalid(format!("nodes[{i}].{what} is not finite"));
    if let Some(m) = node.matrix {
        if !m.iter().all(|x| x.is_finite()) {
            return Err(not_finite("matrix"));
        }
        return Ok(Mat4::from_cols_array(&m));
    }
    let t = Vec3::from_array(node.translation.unwrap_or([0.0; 3]));
    let s = Vec3::from_array(node.scale.unwrap_or([1.0; 3]));
    let r = node.rotation.map_or([0.0, 0.0, 0.0, 1.0], |q| q.0);
    if !t.is_finite() {
        return Err(not_finite("translation"));
    }
    if !s.is_finite() {
        return Err(not_finite("scale"));
    }
    if !r.iter().all(|x| x.is_finite()) {
        return Err(not_finite("rotation"));
    }
    let q = Quat::from_array(r);
    let q = if q.length_squared() > 0.0 {
        q.normalize()
    } else {
        Quat::IDENTITY
    };
    Ok(Mat4::from_scale_rotation_translation(s, q, t))
}

/// A triangle primitive, checked and ready to read.
pub(super) struct Plan {
    draw: usize,
    mesh: usize,
    primitive: usize,
    mode: Mode,
    positions: Layout,
    normals: Option<Layout>,
    colors: Option<Layout>,
    uvs: Option<Layout>,
    indices: Option<Layout>,
    material: Option<u32>,
}

impl Plan {
    pub(super) fn layouts(&self) -> impl Iterator<Item = &Layout> {
        std::iter::once(&self.positions)
            .chain(&self.normals)
            .chain(&self.colors)
            .chain(&self.uvs)
            .chain(&self.indices)
    }

    /// How many corners the primitive lists.
    fn corners(&self) -> usize {
        self.indices.as_ref().unwrap_or(&self.positions).count
    }

    /// How many triangles the corners make (before degenerate strip triangles are dropped).
    fn triangles(&self) -> usize {
        match self.mode {
            Mode::Triangles => self.corners() / 3,
            _ => self.corners().saturating_sub(2),
        }
    }

    fn name(&self) -> String {
        format!("meshes[{}].primitives[{}]", self.mesh, self.primitive)
    }
}

/// Checks every triangle primitive the scene draws (their accessors against their views, the
/// views against the buffers' declared lengths), and the size of the whole.
pub(super) fn plan(
    ctx: &Ctx,
    draws: &[Draw],
    warnings: &mut Vec<String>,
) -> Result<Vec<Plan>, LoadError> {
    let root = ctx.root;
    let mut plans = Vec::new();
    let mut skipped = 0;
    let (mut vertices, mut triangles) = (0usize, 0usize);
    for (d, draw) in draws.iter().enumerate() {
        let mesh = &root.meshes[draw.mesh];
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let me = format!("meshes[{}].primitives[{p}]", draw.mesh);
            let mode = match prim.mode {
                Checked::Valid(m @ (Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan)) => {
                    m
                }
                Checked::Valid(_) => {
                    skipped += 1;
                    continue;
                }
                Checked::Invalid => {
                    return Err(ctx.invalid(format!("{me}.mode is not a glTF primitive mode")));
                }
            };
            let attribute = |semantic: Semantic, name: &str, types: &[Type]| {
                prim.attributes
                    .get(&Checked::Valid(semantic))
                    .map(|a| Layout::of(ctx, &format!("{me}.attributes.{name}"), a.value(), types))
                    .transpose()
            };
            let Some(positions) = attribute(Semantic::Positions, "POSITION", &[Type::Vec3])? else {
                return Err(ctx.invalid(format!("{me} has no POSITION attribute")));
            };
            let normals = attribute(Semantic::Normals, "NORMAL", &[Type::Vec3])?;
            let colors = attribute(Semantic::Colors(0), "COLOR_0", &[Type::Vec3, Type::Vec4])?;
            let uvs = attribute(Semantic::TexCoords(0), "TEXCOORD_0", &[Type::Vec2])?;
            for (name, layout) in [
                ("NORMAL", &normals),
                ("COLOR_0", &colors),
                ("TEXCOORD_0", &uvs),
            ] {
                if let Some(l) = layout
                    && l.count != positions.count
                {
                    return Err(ctx.invalid(format!(
                        "{me}.attributes.{name}: accessor {} has {} elements but POSITION has {}",
                        l.index, l.count, positions.count
                    )));
                }
            }
            let indices = prim
                .indices
                .map(|i| Layout::of(ctx, &format!("{me}.indices"), i.value(), &[Type::Scalar]))
                .transpose()?;
            if let Some(l) = &indices
                && index_decoder(l.component_type).is_none()
            {
                return Err(ctx.invalid(format!(
                    "{me}.indices: accessor {} is not of unsigned bytes, shorts or ints",
                    l.index
                )));
            }
            let material = match prim.material {
                None => None,
                Some(m) if m.value() < root.materials.len() => Some(m.value() as u32),
                Some(m) => {
                    return Err(ctx.invalid(format!(
                        "{me}.material: material {} does not exist (the file has {})",
                        m.value(),
                        root.materials.len()
                    )));
                }
            };
            let plan = Plan {
                draw: d,
                mesh: draw.mesh,
                primitive: p,
                mode,
                positions,
                normals,
                colors,
                uvs,
                indices,
                material,
            };
            vertices = vertices.saturating_add(plan.positions.count);
            triangles = triangles.saturating_add(plan.triangles());
            let most = ctx.limits.elements;
            if vertices > most || triangles > most {
                return Err(ctx.invalid(format!(
                    "the scene draws more than {most} vertices or triangles (at {me}, \
                     drawn by nodes[{}]); litpipe reads at most that many",
                    draw.node
                )));
            }
            plans.push(plan);
        }
    }
    if skipped > 0 {
        warnings.push(format!(
            "{}: {skipped} point or line primitive(s) skipped: litpipe draws triangles",
            ctx.path.display()
        ));
    }
    if plans.is_empty() || triangles == 0 {
        return Err(ctx.invalid("the glTF scene has no triangles"));
    }
    Ok(plans)
}

/// The merged mesh and its triangles' material ids.
pub(super) struct Assembled {
    pub mesh: Mesh,
    pub material_ids: crate::mesh_file::MaterialIds,
}

/// Reads every planned primitive and merges them.
pub(super) fn assemble(
    ctx: &Ctx,
    draws: &[Draw],
    plans: &[Plan],
    buffers: &[&[u8]],
    default_id: u32,
) -> Result<Assembled, LoadError> {
    let any_normals = plans.iter().any(|p| p.normals.is_some());
    let any_colors = plans.iter().any(|p| p.colors.is_some());
    let any_uvs = plans.iter().any(|p| p.uvs.is_some());
    // The arrays are made at their final size (as far as the bytes present can fill them: a
    // vertex or a triangle takes at least one byte, but for instancing and sparse zeros), so
    // that growing them copies nothing.
    let bytes: usize = buffers.iter().map(|b| b.len()).sum();
    let n_vertices = plans.iter().map(|p| p.positions.count).sum::<usize>();
    let n_vertices = n_vertices.min(bytes);
    let n_triangles = plans.iter().map(Plan::triangles).sum::<usize>().min(bytes);
    let with = |any: bool| Vec::with_capacity(if any { n_vertices } else { 0 });
    let mut positions: Vec<Vec3> = Vec::with_capacity(n_vertices);
    let mut normals: Vec<Vec3> = with(any_normals);
    let mut colors: Vec<Vec3> = with(any_colors);
    let mut uvs: Vec<Vec2> = Vec::with_capacity(if any_uvs { n_vertices } else { 0 });
    let mut triangles: Vec<[u32; 3]> = Vec::with_capacity(n_triangles);
    let mut material_ids = crate::mesh_file::MaterialIds::default();
    for plan in plans {
        let world = draws[plan.draw].world;
        let me = plan.name();
        let base = positions.len() as u32;
        let floats = |l: &Layout| float_decoder(l.component_type, l.normalized);

        // Each accessor is decoded straight into the mesh's arrays.
        let p = &plan.positions;
        let start = positions.len();
        let mut bad = None;
        p.for_each(ctx, buffers, floats(p), 0.0, |k, v: [f32; 3]| {
            if bad.is_none() && !v.iter().all(|x| x.is_finite()) {
                bad = Some((k, v));
            }
            positions.push(world.transform_point3(Vec3::from_array(v)));
            Ok(())
        })?;
        if let Some((k, v)) = bad {
            return Err(ctx.invalid(format!(
                "accessors[{}] (POSITION of {me}): element {k} is not finite ({}, {}, {})",
                p.index, v[0], v[1], v[2]
            )));
        }
        let count = positions.len() - start;

        // Triangles, wound counter-clockwise in the world.
        let mirrored = Mat3::from_mat4(world).determinant() < 0.0;
        let first_triangle = triangles.len();
        let mut push = |a: u32, b: u32, c: u32| {
            let t = if mirrored { [a, c, b] } else { [a, b, c] };
            triangles.push(t.map(|i| i + base));
        };
        let out_of_range = |k: usize, i: u32, l: &Layout| {
            ctx.invalid(format!(
                "{me}: index {i} (at position {k} of accessors[{}]) is out of range: \
                 the primitive has {count} vertices",
                l.index
            ))
        };
        match (&plan.indices, plan.mode) {
            (Some(l), Mode::Triangles) => {
                // Corners three by three, checked as they come.
                let decode = index_decoder(l.component_type).unwrap_or(|_| u32::MAX);
                let (mut tri, mut n) = ([0u32; 3], 0);
                l.for_each(ctx, buffers, decode, 0, |k, [i]: [u32; 1]| {
                    if i as usize >= count {
                        return Err(out_of_range(k, i, l));
                    }
                    tri[n] = i;
                    n += 1;
                    if n == 3 {
                        push(tri[0], tri[1], tri[2]);
                        n = 0;
                    }
                    Ok(())
                })?;
            }
            (None, Mode::Triangles) => {
                for t in 0..count / 3 {
                    let a = 3 * t as u32;
                    push(a, a + 1, a + 2);
                }
            }
            (indices, mode) => {
                let corners: Vec<u32> = match indices {
                    Some(l) => {
                        let decode = index_decoder(l.component_type).unwrap_or(|_| u32::MAX);
                        let mut out = Vec::with_capacity(l.count);
                        l.for_each(ctx, buffers, decode, 0, |k, [i]: [u32; 1]| {
                            if i as usize >= count {
                                return Err(out_of_range(k, i, l));
                            }
                            out.push(i);
                            Ok(())
                        })?;
                        out
                    }
                    None => (0..count as u32).collect(),
                };
                match mode {
                    Mode::TriangleStrip => {
                        // glTF: triangle i is (v_i, v_{i+1+i%2}, v_{i+2-i%2}); the degenerate
                        // ones that join strips are dropped.
                        for i in 0..corners.len().saturating_sub(2) {
                            let (a, b, c) =
                                (corners[i], corners[i + 1 + i % 2], corners[i + 2 - i % 2]);
                            if a != b && b != c && a != c {
                                push(a, b, c);
                            }
                        }
                    }
                    Mode::TriangleFan => {
                        // glTF: triangle i is (v_{i+1}, v_{i+2}, v_0).
                        for i in 0..corners.len().saturating_sub(2) {
                            let (a, b, c) = (corners[i + 1], corners[i + 2], corners[0]);
                            if a != b && b != c && a != c {
                                push(a, b, c);
                            }
                        }
                    }
                    _ => {
                        for t in corners.chunks_exact(3) {
                            push(t[0], t[1], t[2]);
                        }
                    }
                }
            }
        }
        let id = plan.material.unwrap_or(default_id);
        material_ids.resize(triangles.len(), id);

        if any_normals {
            match &plan.normals {
                Some(l) => {
                    let m = normal_matrix(world);
                    let mut bad = None;
                    l.for_each(ctx, buffers, floats(l), 0.0, |k, n: [f32; 3]| {
                        if bad.is_none() && !n.iter().all(|x| x.is_finite()) {
                            bad = Some(k);
                        }
                        normals.push((m * Vec3::from_array(n)).normalize_or_zero());
                        Ok(())
                    })?;
                    if let Some(k) = bad {
                        return Err(ctx.invalid(format!(
                            "accessors[{}] (NORMAL of {me}): element {k} is not finite",
                            l.index
                        )));
                    }
                }
                None => {
                    // Face-averaged (the lecture's mean of the unit face normals).
                    let mut sum = vec![Vec3::ZERO; count];
                    for t in &triangles[first_triangle..] {
                        let n = litpipe::normals::face_normal(t.map(|i| positions[i as usize]));
                        for &i in t {
                            sum[i as usize - start] += n;
                        }
                    }
                    normals.extend(sum.into_iter().map(Vec3::normalize_or_zero));
                }
            }
        }
        if any_colors {
            match &plan.colors {
                Some(l) => l.for_each(ctx, buffers, floats(l), 0.0, |_, c: [f32; 3]| {
                    colors.push(Vec3::from_array(c));
                    Ok(())
                })?,
                None => colors.resize(positions.len(), Vec3::ONE),
            }
        }
        if any_uvs {
            match &plan.uvs {
                Some(l) => l.for_each(ctx, buffers, floats(l), 0.0, |_, [u, v]: [f32; 2]| {
                    uvs.push(Vec2::new(u, 1.0 - v));
                    Ok(())
                })?,
                None => uvs.resize(positions.len(), Vec2::ZERO),
            }
        }
    }
    if triangles.is_empty() {
        return Err(ctx.invalid("the glTF scene has no triangles"));
    }
    let mesh = Mesh::with_normals(positions, normals, triangles)
        .and_then(|m| m.with_colors(colors))
        .and_then(|m| m.with_uvs(uvs))
        .map_err(|e| crate::mesh_file::mesh_error(ctx.path, e))?;
    Ok(Assembled { mesh, material_ids })
}

/// The matrix that takes normals to the world with `world`: the inverse transpose of its
/// linear part, as the cofactor matrix times the determinant's sign (the same direction, with
/// no division, so that a singular matrix makes no infinities).
fn normal_matrix(world: Mat4) -> Mat3 {
    let m = Mat3::from_mat4(world);
    let (a, b, c) = (m.x_axis, m.y_axis, m.z_axis);
    let cofactor = Mat3::from_cols(b.cross(c), c.cross(a), a.cross(b));
    if m.determinant() < 0.0 {
        -cofactor
    } else {
        cofactor
    }
}
