//! `litpipe mesh check FILE` and `litpipe mesh fix FILE -o OUT`: the topology report as JSON,
//! and the repair (weld, split T-junctions, recompute normals) written as OBJ, PLY or STL by
//! the output's extension.

use litpipe::topology::{self, Report};
use litpipe::{Mesh, NormalMode, normals};
use litpipe_io::LoadError;
use serde_json::{Value, json};
use std::path::Path;

/// How `mesh fix` sets the normals of the repaired mesh.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum NormalsArg {
    /// The plain mean of the unit normals of the faces around each vertex (the lecture's).
    Average,
    /// Weighted by triangle area.
    Area,
    /// Weighted by the corner angle.
    Angle,
    /// Each triangle keeps its face normal (vertices are split).
    Face,
    /// Write no normals.
    None,
}

fn load(file: &Path) -> Result<Mesh, String> {
    litpipe_io::mesh_file::load(file).map_err(|e| e.to_string())
}

fn tolerance(file: &Path, mesh: &Mesh, given: Option<f32>) -> Result<f32, String> {
    match given {
        None => Ok(topology::default_tolerance(mesh)),
        Some(t) if t.is_finite() && t > 0.0 => Ok(t),
        Some(t) => Err(format!(
            "{}: --tolerance must be a positive number, got {t}",
            file.display()
        )),
    }
}

fn edges(list: &[[u32; 2]]) -> Value {
    json!({ "count": list.len(), "edges": list })
}

/// The report as JSON.
pub fn report_json(file: &Path, r: &Report) -> Value {
    let duplicates: usize = r.duplicate_vertices.iter().map(|g| g.len() - 1).sum();
    let junctions: Vec<Value> = r
        .t_junctions
        .iter()
        .map(|j| {
            json!({
                "vertex": j.vertex,
                "position": j.position.to_array(),
                "edge": j.edge,
                "triangles": j.triangles,
            })
        })
        .collect();
    let ok = r.degenerate_triangles.is_empty()
        && r.non_manifold_edges.is_empty()
        && r.inconsistent_winding.is_empty()
        && r.t_junctions.is_empty();
    json!({
        "file": file.display().to_string(),
        "ok": ok,
        "triangles": r.triangles,
        "vertices": r.vertices,
        "welded_vertices": r.welded_vertices,
        "tolerance": r.tolerance,
        "indices": "0-based, vertices numbered in the order the faces first use them; edges \
                    join welded vertices, each named by its lowest-numbered vertex",
        "degenerate_triangles": { "count": r.degenerate_triangles.len(), "triangles": r.degenerate_triangles },
        "duplicate_vertices": { "count": duplicates, "groups": r.duplicate_vertices },
        "non_manifold_edges": edges(&r.non_manifold_edges),
        "boundary_edges": edges(&r.boundary_edges),
        "inconsistent_winding": { "count": r.inconsistent_winding.len(), "triangles": r.inconsistent_winding },
        "t_junctions": { "count": junctions.len(), "junctions": junctions },
    })
}

/// `mesh info`: reads `file` and reports what it holds, how long the read took and the
/// process's peak memory against the decoded arrays.
pub fn info(file: &Path) -> Result<Value, String> {
    let baseline = crate::peak_rss_bytes();
    let start = std::time::Instant::now();
    let f = litpipe_io::mesh_file::load_file(file).map_err(|e| e.to_string())?;
    let seconds = start.elapsed().as_secs_f64();
    let m = &f.mesh;
    let decoded = 12 * (m.positions().len() + m.normals().len() + m.colors().len())
        + 8 * m.uvs().len()
        + 12 * m.triangles().len()
        + 4 * f.material_ids.len();
    let peak = crate::peak_rss_bytes();
    let materials: Vec<Value> = f
        .materials
        .iter()
        .map(|fm| {
            let mat = &fm.material;
            json!({
                "name": fm.name,
                "ambient_color": mat.ambient_color.to_array(),
                "diffuse_color": mat.diffuse_color.to_array(),
                "specular_color": mat.specular_color.to_array(),
                "emission": mat.emission.to_array(),
                "ka": mat.ka, "kd": mat.kd, "ks": mat.ks, "shininess": mat.shininess,
                "texture": fm.texture.as_ref().map(|t| match t {
                    litpipe_io::mesh_file::TextureRef::File(p) => p.display().to_string(),
                    litpipe_io::mesh_file::TextureRef::Bytes { mime, data } =>
                        format!("{} bytes inside the file ({})", data.len(), mime.as_deref().unwrap_or("no type")),
                }),
            })
        })
        .collect();
    Ok(json!({
        "file": file.display().to_string(),
        "triangles": m.triangles().len(),
        "vertices": m.positions().len(),
        "normals": m.has_normals(),
        "colors": m.has_colors(),
        "texture_coordinates": !m.uvs().is_empty(),
        "materials": materials,
        "warnings": f.warnings,
        "load_seconds": seconds,
        "decoded_bytes": decoded,
        "peak_rss_bytes": peak,
        "peak_rss_before_bytes": baseline,
    }))
}

/// `mesh check`: the JSON report of `file`.
pub fn check(file: &Path, given_tolerance: Option<f32>) -> Result<Value, String> {
    let mesh = load(file)?;
    let tol = tolerance(file, &mesh, given_tolerance)?;
    Ok(report_json(file, &topology::check(&mesh, tol)))
}

/// `mesh fix`: repairs `file` into `output` and returns a JSON summary.
pub fn fix(
    file: &Path,
    output: &Path,
    mode: NormalsArg,
    crease_angle: Option<f32>,
    given_tolerance: Option<f32>,
) -> Result<Value, String> {
    if let Some(a) = crease_angle
        && !(0.0..=180.0).contains(&a)
    {
        return Err(format!(
            "--crease-angle must be in 0..=180 degrees, got {a}"
        ));
    }
    if crease_angle.is_some() && matches!(mode, NormalsArg::Face | NormalsArg::None) {
        return Err("--crease-angle applies to --normals average, area or angle".into());
    }
    let mesh = load(file)?;
    let tol = tolerance(file, &mesh, given_tolerance)?;
    let before = topology::check(&mesh, tol);
    let (welded, merged, dropped) = topology::weld(&mesh, tol);
    let (split, repaired) = topology::split_t_junctions(&welded, tol);
    let weighting = match mode {
        NormalsArg::Average => Some(NormalMode::Average),
        NormalsArg::Area => Some(NormalMode::Area),
        NormalsArg::Angle => Some(NormalMode::Angle),
        NormalsArg::Face => Some(NormalMode::Face),
        NormalsArg::None => None,
    };
    let fixed = match (weighting, crease_angle) {
        (None, _) => split,
        (Some(w), Some(a)) => normals::with_creases(&split, w, a),
        (Some(w), None) => normals::apply(split, w),
    };
    let after = topology::check(&fixed, tol);
    let comment = format!(
        "Written by litpipe mesh fix from {}: {merged} vertices welded, {repaired} T-junctions \
         split, normals: {mode:?}{}.",
        file.display(),
        crease_angle.map_or(String::new(), |a| format!(", crease angle {a}")),
    )
    .to_lowercase();
    litpipe_io::mesh_writer::write_mesh(output, &fixed, &comment)
        .map_err(|e: LoadError| e.to_string())?;
    Ok(json!({
        "file": file.display().to_string(),
        "output": output.display().to_string(),
        "tolerance": tol,
        "vertices_welded": merged,
        "collapsed_triangles_removed": dropped,
        "t_junctions_before": before.t_junctions.len(),
        "t_junctions_repaired": repaired,
        "t_junctions_left": after.t_junctions.len(),
        "triangles": fixed.triangles().len(),
        "vertices": fixed.positions().len(),
        "normals": format!("{mode:?}").to_lowercase(),
        "crease_angle": crease_angle,
    }))
}
