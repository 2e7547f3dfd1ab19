//! Slides 36-38: screen-space interpolation, T-junctions, vertex normals that flatten
//! curvature.

use super::analysis::{normal_error, rgb_at, subdivide};
use super::describe::{self, num};
use super::draw::{Canvas, Projector, heat_map};
use super::overlay::{self, world_mesh};
use super::{Ctx, Figure, Made};
use litpipe::normals::{self, NormalMode};
use litpipe::specimens::{Corrugation, cube_true_normal};
use litpipe::topology;
use litpipe::{Frame, Interpolation, Mesh, Outputs, Scene};
use std::sync::Arc;

pub const FIGURES: &[Figure] = &[
    Figure {
        id: "36-interpolation",
        slide: "36",
        title: "Screen-space against perspective-correct interpolation",
        look: "Columns: perspective-correct, screen-space, and their difference (heat map). On \
               the two-triangle floor and the 12-triangle cube, screen-space interpolation puts \
               the eye-space positions in the wrong place and the light's pool bends and kinks \
               at the diagonals; cut into small triangles (rows 2 and 4) the two agree.",
        scenes: &["36-plane.toml", "36-cube.toml"],
        make: interpolation,
    },
    Figure {
        id: "37-t-junctions",
        slide: "37",
        title: "A T-junction seam, and the same mesh repaired",
        look: "Top: the mesh as it is, with the seam along the middle where four vertices of \
               the small quads sit on the edges of big ones (circled). Bottom: after `litpipe \
               mesh fix`, which splits the big triangles at those vertices: the seam is gone.",
        scenes: &["37-tjunction.toml"],
        make: tjunctions,
    },
    Figure {
        id: "38-vertex-normals",
        slide: "38",
        title: "Vertex normals that flatten the surface",
        look: "Columns: averaged, area-weighted, angle-weighted normals, and averaged normals \
               split at creases over 30 degrees. The corrugated sheet looks flat with all three \
               weightings, since its vertex normals are all vertical; the welded cube is \
               rounded off. The heat maps below each row give the angle between the shading \
               normal and the true normal, 0 (black) to 60 degrees (pale yellow).",
        scenes: &["38-corrugated.toml", "38-cube.toml"],
        make: vertex_normals,
    },
];

/// One row of the interpolation figure.
pub struct InterpolationRow {
    pub label: String,
    pub scene: Scene,
    pub perspective: Frame,
    pub screen: Frame,
    /// The largest channel difference per pixel, unclamped.
    pub difference: Vec<f32>,
}

fn with_mesh(scene: &Scene, mesh: Mesh) -> Scene {
    let mut s = scene.clone();
    s.objects[0].mesh = Arc::new(mesh);
    s
}

/// How many times the small-triangle rows split every triangle into four.
pub const SUBDIVISIONS: u32 = 4;

pub fn interpolation_rows(ctx: &Ctx) -> Result<Vec<InterpolationRow>, String> {
    let mut rows = Vec::new();
    for name in ["36-plane.toml", "36-cube.toml"] {
        let mut coarse = ctx.scene(name)?;
        ctx.resize(&mut coarse, 256, 192);
        let fine = with_mesh(&coarse, subdivide(&coarse.objects[0].mesh, SUBDIVISIONS));
        for (scene, label) in [(coarse, "as in the file"), (fine, "subdivided")] {
            let mut frames = Vec::new();
            for i in [Interpolation::Perspective, Interpolation::Screen] {
                let mut s = scene.clone();
                s.render.interpolation = i;
                frames.push(ctx.render(&s, Outputs::default())?);
            }
            let (p, s) = (&frames[0], &frames[1]);
            let (lp, ls) = (p.linear.as_ref().unwrap(), s.linear.as_ref().unwrap());
            let difference = (0..(p.width * p.height) as usize)
                .map(|i| (rgb_at(lp, i) - rgb_at(ls, i)).abs().max_element())
                .collect();
            let triangles = scene.objects[0].mesh.triangles().len();
            let screen = frames.pop().unwrap();
            let perspective = frames.pop().unwrap();
            rows.push(InterpolationRow {
                label: format!("{name}, {label}: {triangles} triangles"),
                scene,
                perspective,
                screen,
                difference,
            });
        }
    }
    Ok(rows)
}

fn interpolation(ctx: &Ctx) -> Result<Made, String> {
    let rows = interpolation_rows(ctx)?;
    let max = rows
        .iter()
        .flat_map(|r| r.difference.iter().copied())
        .fold(0.0f32, f32::max);
    let mut panels = Vec::new();
    let mut params = Vec::new();
    for (k, r) in rows.iter().enumerate() {
        let mask: Vec<bool> = r.difference.iter().map(|_| true).collect();
        let (w, h) = (r.perspective.width, r.perspective.height);
        panels.push(Canvas::from_frame(&r.perspective));
        panels.push(Canvas::from_frame(&r.screen));
        panels.push(heat_map(w, h, &r.difference, max, &mask, [0, 0, 0]));
        let row_max = r.difference.iter().copied().fold(0.0f32, f32::max);
        params.push(format!(
            "row {}: {}; largest difference {}",
            k + 1,
            r.label,
            num(row_max)
        ));
    }
    params.push(format!(
        "heat maps: 0 (black) to {} (pale yellow), the largest difference of any channel",
        num(max)
    ));
    for r in rows.iter().step_by(2) {
        params.push(describe::light(&r.scene.lights[0]));
    }
    Ok(Made {
        image: Canvas::grid(&panels, 3, 4),
        params,
    })
}

/// The T-junction figure's data: the mesh as in the file and repaired, each with its frame.
pub struct TJunctions {
    pub scene: Scene,
    pub frame: Frame,
    pub report: topology::Report,
    pub fixed_scene: Scene,
    pub fixed_frame: Frame,
}

/// The mesh of object 0 repaired as `litpipe mesh fix` does it, with normals `mode`.
pub fn repaired(mesh: &Mesh, mode: NormalMode) -> Mesh {
    let tolerance = topology::default_tolerance(mesh);
    let (welded, _, _) = topology::weld(mesh, tolerance);
    let (split, _) = topology::split_t_junctions(&welded, tolerance);
    normals::apply(split, mode)
}

pub fn tjunction_data(ctx: &Ctx) -> Result<TJunctions, String> {
    let scene = ctx.scene("37-tjunction.toml")?;
    let outputs = Outputs {
        depth: true,
        ..Outputs::default()
    };
    let frame = ctx.render(&scene, outputs)?;
    let mesh = &scene.objects[0].mesh;
    let report = topology::check(mesh, topology::default_tolerance(mesh));
    let fixed_scene = with_mesh(&scene, repaired(mesh, NormalMode::Average));
    let fixed_frame = ctx.render(&fixed_scene, outputs)?;
    Ok(TJunctions {
        scene,
        frame,
        report,
        fixed_scene,
        fixed_frame,
    })
}

fn tjunctions(ctx: &Ctx) -> Result<Made, String> {
    let d = tjunction_data(ctx)?;
    let mut panels = Vec::new();
    for (scene, frame, marks) in [
        (&d.scene, &d.frame, true),
        (&d.fixed_scene, &d.fixed_frame, false),
    ] {
        let plain = Canvas::from_frame(frame);
        let mut wired = plain.clone();
        overlay::wireframe(
            &mut wired,
            scene,
            frame,
            &world_mesh(scene, 0),
            ctx.px(1.0),
            [40, 40, 70],
        );
        if marks {
            let projector = Projector::new(scene);
            let m = scene.objects[0].transform.world_from_model();
            for j in &d.report.t_junctions {
                if let Some(c) = projector.world_to_pixel(m.transform_point3(j.position)) {
                    wired.circle(c, ctx.px(6.0), ctx.px(2.0), [230, 30, 30]);
                }
            }
        }
        panels.push(plain);
        panels.push(wired);
    }
    let fixed = &d.fixed_scene.objects[0].mesh;
    let mut params = vec![
        format!(
            "top: tjunction.obj, {} triangles, {} T-junctions (red circles)",
            d.report.triangles,
            d.report.t_junctions.len()
        ),
        format!(
            "bottom: repaired, {} triangles, normals averaged again",
            fixed.triangles().len()
        ),
        describe::material(&d.scene.objects[0].material),
    ];
    params.extend(describe::scene(&d.scene));
    Ok(Made {
        image: Canvas::grid(&panels, 2, 4),
        params,
    })
}

/// The normal variants of slide 38, left to right.
pub const VARIANTS: [(&str, NormalMode, Option<f32>); 4] = [
    ("averaged", NormalMode::Average, None),
    ("area-weighted", NormalMode::Area, None),
    ("angle-weighted", NormalMode::Angle, None),
    ("averaged, crease 30 deg", NormalMode::Average, Some(30.0)),
];

/// The largest angle error the heat maps show, degrees.
pub const ERROR_SCALE: f32 = 60.0;

/// One panel of slide 38: its frame, brightness and per-pixel normal error.
pub struct NormalPanel {
    pub scene: Scene,
    pub frame: Frame,
    pub error: Vec<Option<f32>>,
}

/// The panels of slide 38: for the corrugated sheet, then the cube, each of [`VARIANTS`].
pub fn normal_panels(ctx: &Ctx) -> Result<Vec<Vec<NormalPanel>>, String> {
    let corrugation = Corrugation::default();
    let sheet_truth = move |p: litpipe::glam::Vec3| corrugation.true_normal(p.x);
    let truths: [(&str, &dyn Fn(litpipe::glam::Vec3) -> litpipe::glam::Vec3); 2] = [
        ("38-corrugated.toml", &sheet_truth),
        ("38-cube.toml", &cube_true_normal),
    ];
    let outputs = Outputs {
        depth: true,
        position: true,
        normal: true,
        ..Outputs::default()
    };
    let mut rows = Vec::new();
    for (name, truth) in truths {
        let scene = ctx.scene(name)?;
        let o = &scene.objects[0].mesh;
        let bare =
            Mesh::new(o.positions().to_vec(), o.triangles().to_vec()).map_err(|e| e.to_string())?;
        let mut row = Vec::new();
        for (_, mode, crease) in VARIANTS {
            let mesh = match crease {
                Some(a) => normals::with_creases(&bare, mode, a),
                None => normals::apply(bare.clone(), mode),
            };
            let s = with_mesh(&scene, mesh);
            let frame = ctx.render(&s, outputs)?;
            let error = normal_error(&s, &frame, truth);
            row.push(NormalPanel {
                scene: s,
                frame,
                error,
            });
        }
        rows.push(row);
    }
    Ok(rows)
}

fn vertex_normals(ctx: &Ctx) -> Result<Made, String> {
    let rows = normal_panels(ctx)?;
    let mut panels = Vec::new();
    let mut params = Vec::new();
    for (row, name) in rows.iter().zip(["corrugated sheet", "welded cube"]) {
        let mut errors = Vec::new();
        let mut stats = Vec::new();
        for (p, (label, _, _)) in row.iter().zip(VARIANTS) {
            panels.push(Canvas::from_frame(&p.frame));
            let values: Vec<f32> = p.error.iter().map(|e| e.unwrap_or(0.0)).collect();
            let mask: Vec<bool> = p.error.iter().map(Option::is_some).collect();
            let (w, h) = (p.frame.width, p.frame.height);
            errors.push(heat_map(w, h, &values, ERROR_SCALE, &mask, [20, 20, 28]));
            let seen: Vec<f32> = p.error.iter().flatten().copied().collect();
            let mean = seen.iter().sum::<f32>() / seen.len().max(1) as f32;
            stats.push(format!("{label} {}", num(mean)));
        }
        panels.extend(errors);
        params.push(format!(
            "{name}: mean angle error (degrees): {}",
            stats.join(", ")
        ));
    }
    let sheet = &rows[0][0].scene;
    params.push(format!("heat maps: 0 to {ERROR_SCALE} degrees"));
    params.extend(describe::scene(sheet));
    Ok(Made {
        image: Canvas::grid(&panels, 4, 4),
        params,
    })
}
