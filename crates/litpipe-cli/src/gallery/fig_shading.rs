//! Slides 23-35: face and vertex normals; flat, Gouraud and Phong shading; Gouraud spreading
//! and missing highlights; Mach bands with their intensity profiles.

use super::analysis::{brightness, covered, differences, scanline};
use super::describe;
use super::draw::{Canvas, Projector};
use super::overlay::{self, world_mesh};
use super::plot::{Chart, PALETTE, Series, charts, padded_range};
use super::{Ctx, Figure, Made};
use litpipe::{Frame, Outputs, Scene, Shading};

pub const FIGURES: &[Figure] = &[
    Figure {
        id: "23-normals",
        slide: "23",
        title: "Face normals and vertex normals",
        look: "Left: each triangle's normal N = (B - A) x (C - A), over the flat-shaded \
               sphere. Right: each vertex's normal, the average of the normals of the \
               triangles around it, over the Gouraud-shaded sphere; the wireframe shows the \
               triangles.",
        scenes: &["23-normals.toml"],
        make: normals,
    },
    Figure {
        id: "24-shading",
        slide: "24-32",
        title: "Flat, Gouraud and Phong shading of the same object",
        look: "Flat: one colour per triangle, every facet visible. Gouraud: smooth colours, but \
               the highlight is a polygon that follows the triangles. Phong: normals \
               interpolated, the equation at every pixel, a round highlight.",
        scenes: &["24-shading.toml"],
        make: shading,
    },
    Figure {
        id: "29-highlights",
        slide: "29",
        title: "Gouraud spreads a highlight, or misses it; Phong does not",
        look: "Left pair, Gouraud then Phong: the highlight falls on a vertex and Gouraud \
               spreads it over all the triangles around it. Right pair: it falls inside a \
               triangle, no vertex sees it, and Gouraud misses it completely.",
        scenes: &["29-spread.toml", "29-miss.toml"],
        make: highlights,
    },
    Figure {
        id: "34-mach-bands",
        slide: "34-35",
        title: "Mach bands: flat, Gouraud and Phong, with the profile of the middle row",
        look: "Flat: the intensity is a staircase with a jump at every edge (the derivative is \
               0 with spikes), and the eye sees light and dark bands beside each step. Gouraud: \
               no jumps, but the slope changes at every edge (the derivative is a staircase) and \
               the bands remain. Phong: both nearly smooth. Blue lines: the edges.",
        scenes: &["34-mach.toml"],
        make: mach,
    },
];

fn with_shading(scene: &Scene, shading: Shading) -> Scene {
    let mut s = scene.clone();
    s.render.shading = shading;
    s
}

const DEPTH: Outputs = Outputs {
    linear: true,
    depth: true,
    coverage: false,
    position: false,
    normal: false,
    terms: false,
    light: None,
};

fn normals(ctx: &Ctx) -> Result<Made, String> {
    let scene = ctx.scene("23-normals.toml")?;
    let mesh = world_mesh(&scene, 0);
    let length = 0.35 * super::analysis::object_sphere(&scene, 0).1;
    let (thin, thick) = (ctx.px(1.0), ctx.px(1.6));
    let flat = with_shading(&scene, Shading::Flat);
    let f = ctx.render(&flat, DEPTH)?;
    let mut left = Canvas::from_frame(&f);
    overlay::face_normals(&mut left, &flat, &f, &mesh, length, thick, [255, 220, 60]);
    let smooth = with_shading(&scene, Shading::Gouraud);
    let g = ctx.render(&smooth, DEPTH)?;
    let mut right = Canvas::from_frame(&g);
    overlay::wireframe(&mut right, &smooth, &g, &mesh, thin, [40, 40, 60]);
    overlay::vertex_normals(&mut right, &smooth, &g, &mesh, length, thick, [0, 215, 255]);
    let o = &scene.objects[0];
    let mut params = vec![
        format!(
            "{} triangles, {} vertices; yellow: face normals, cyan: vertex normals",
            o.mesh.triangles().len(),
            o.mesh.positions().len()
        ),
        describe::material(&o.material),
    ];
    params.extend(describe::scene(&scene));
    Ok(Made {
        image: Canvas::row(&[left, right], 4),
        params,
    })
}

/// The three shading modes of one scene, in the order flat, Gouraud, Phong.
pub const MODES: [Shading; 3] = [Shading::Flat, Shading::Gouraud, Shading::Phong];

/// `scene` rendered in each of [`MODES`], with depth and linear planes.
pub fn in_each_mode(ctx: &Ctx, scene: &Scene) -> Result<Vec<(Scene, Frame)>, String> {
    MODES
        .iter()
        .map(|&m| {
            let s = with_shading(scene, m);
            let f = ctx.render(&s, DEPTH)?;
            Ok((s, f))
        })
        .collect()
}

fn shading(ctx: &Ctx) -> Result<Made, String> {
    let scene = ctx.scene("24-shading.toml")?;
    let panels = in_each_mode(ctx, &scene)?;
    let images: Vec<Canvas> = panels.iter().map(|(_, f)| Canvas::from_frame(f)).collect();
    let mut params = vec![
        "left to right: flat, Gouraud, Phong".to_string(),
        format!("{} triangles", scene.objects[0].mesh.triangles().len()),
        describe::material(&scene.objects[0].material),
    ];
    params.extend(describe::scene(&scene));
    Ok(Made {
        image: Canvas::row(&images, 4),
        params,
    })
}

/// Slide 29's panels: (spread, Gouraud), (spread, Phong), (miss, Gouraud), (miss, Phong).
pub fn highlight_panels(ctx: &Ctx) -> Result<Vec<Frame>, String> {
    let mut out = Vec::new();
    for name in ["29-spread.toml", "29-miss.toml"] {
        let scene = ctx.scene(name)?;
        for m in [Shading::Gouraud, Shading::Phong] {
            out.push(ctx.render(&with_shading(&scene, m), DEPTH)?);
        }
    }
    Ok(out)
}

fn highlights(ctx: &Ctx) -> Result<Made, String> {
    let frames = highlight_panels(ctx)?;
    let images: Vec<Canvas> = frames.iter().map(Canvas::from_frame).collect();
    let pair = |a: &Canvas, b: &Canvas| Canvas::row(&[a.clone(), b.clone()], 2);
    let image = Canvas::row(
        &[pair(&images[0], &images[1]), pair(&images[2], &images[3])],
        14,
    );
    let spread = ctx.scene("29-spread.toml")?;
    let mut params = vec![
        "left to right: highlight at a vertex (Gouraud, Phong); highlight inside a triangle \
         (Gouraud, Phong)"
            .to_string(),
        format!(
            "icosphere, {} triangles, averaged normals",
            spread.objects[0].mesh.triangles().len()
        ),
        describe::material(&spread.objects[0].material),
    ];
    params.push(format!(
        "29-spread.toml: {}",
        describe::light(&spread.lights[0])
    ));
    let miss = ctx.scene("29-miss.toml")?;
    params.push(format!(
        "29-miss.toml: {}",
        describe::light(&miss.lights[0])
    ));
    Ok(Made { image, params })
}

/// One column of the Mach band figure: the render and its middle row.
pub struct Profile {
    pub scene: Scene,
    pub frame: Frame,
    pub row: u32,
    /// The brightness of each covered pixel of the row: (x, value).
    pub values: Vec<(u32, f32)>,
    /// The x positions (pixel units, from the left) where the row crosses a visible edge.
    pub edges: Vec<f32>,
}

/// The Mach band figure's data, flat, Gouraud and Phong.
pub fn mach_profiles(ctx: &Ctx) -> Result<Vec<Profile>, String> {
    let scene = ctx.scene_one_sample("34-mach.toml")?;
    let mut out = Vec::new();
    for (s, frame) in in_each_mode(ctx, &scene)? {
        let row = frame.height / 2;
        let mask = scanline(
            &covered(&frame)
                .iter()
                .map(|&c| c as u8 as f32)
                .collect::<Vec<_>>(),
            frame.width,
            row,
        );
        let b = scanline(&brightness(&frame), frame.width, row);
        let values = (0..frame.width)
            .filter(|&x| mask[x as usize] > 0.0)
            .map(|x| (x, b[x as usize]))
            .collect();
        let edges = edge_crossings(&s, &frame);
        out.push(Profile {
            scene: s,
            frame,
            row,
            values,
            edges,
        });
    }
    Ok(out)
}

/// Where the vertical edges of object 0 (the cylinder's) cross the image's middle row, for
/// those that are visible: the projections of its vertices moved to the height of the row.
fn edge_crossings(scene: &Scene, frame: &Frame) -> Vec<f32> {
    let projector = Projector::new(scene);
    let mesh = world_mesh(scene, 0);
    let y = scene.camera.target.y;
    let mut xs: Vec<f32> = mesh
        .positions()
        .iter()
        .map(|p| litpipe::glam::Vec3::new(p.x, y, p.z))
        .filter(|&p| overlay::visible(&projector, frame, p))
        .filter_map(|p| projector.world_to_pixel(p).map(|q| q.x))
        .collect();
    xs.sort_by(f32::total_cmp);
    xs.dedup_by(|a, b| (*a - *b).abs() < 0.5);
    xs
}

fn mach(ctx: &Ctx) -> Result<Made, String> {
    let profiles = mach_profiles(ctx)?;
    let all = || profiles.iter().flat_map(|p| p.values.iter().map(|v| v.1));
    let value_range = 0.0..padded_range(all()).end;
    let derivatives: Vec<Vec<(f32, f32)>> = profiles
        .iter()
        .map(|p| {
            let v: Vec<f32> = p.values.iter().map(|v| v.1).collect();
            let d = differences(&v);
            p.values
                .windows(2)
                .zip(d)
                .map(|(w, d)| (w[0].0 as f32 + 0.5, d))
                .collect()
        })
        .collect();
    let mut columns = Vec::new();
    for ((p, d), name) in profiles
        .iter()
        .zip(&derivatives)
        .zip(["flat", "Gouraud", "Phong"])
    {
        let mut image = Canvas::from_frame(&ctx.render_shown(&p.scene)?);
        overlay::row_ticks(&mut image, p.row, ctx.px(14.0), ctx.px(2.0), [255, 60, 60]);
        // The object's extent, and each mode's own range of slopes (they differ tenfold).
        let (x0, x1) = match (p.values.first(), p.values.last()) {
            (Some(a), Some(b)) => (a.0 as f32, b.0 as f32 + 1.0),
            _ => (0.0, p.frame.width as f32),
        };
        let margin = 0.04 * (x1 - x0);
        let x_range = x0 - margin..x1 + margin;
        // The silhouette's steep first and last pixels would dwarf the rest.
        let inner = d.get(2..d.len().saturating_sub(2)).unwrap_or(&[]);
        let slope_range = padded_range(inner.iter().map(|p| p.1).chain([0.0]));
        let points = p.values.iter().map(|&(x, v)| (x as f32 + 0.5, v)).collect();
        let plot = charts(
            p.frame.width,
            (p.frame.height as f32 * 1.25) as u32,
            &[
                Chart {
                    title: format!("{name}: intensity along the row"),
                    x_label: "x (pixels)".into(),
                    y_label: "I".into(),
                    x_range: x_range.clone(),
                    y_range: value_range.clone(),
                    markers: p.edges.clone(),
                    series: vec![Series {
                        label: String::new(),
                        color: PALETTE[0],
                        points,
                    }],
                },
                Chart {
                    title: format!("{name}: its derivative, I(x+1) - I(x)"),
                    x_label: "x (pixels)".into(),
                    y_label: "dI/dx".into(),
                    x_range,
                    y_range: slope_range,
                    markers: p.edges.clone(),
                    series: vec![Series {
                        label: String::new(),
                        color: PALETTE[1],
                        points: d.clone(),
                    }],
                },
            ],
        )?;
        columns.push(Canvas::column(&[image, plot], 4));
    }
    let scene = &profiles[0].scene;
    let mut params = vec![
        "left to right: flat, Gouraud, Phong; red ticks: the row that is plotted".to_string(),
        format!(
            "cylinder of {} faces around; brightness = mean of R, G, B, unclamped",
            scene.objects[0].mesh.triangles().len() / 2
        ),
        describe::material(&scene.objects[0].material),
    ];
    params.extend(describe::scene(scene));
    Ok(Made {
        image: Canvas::row(&columns, 6),
        params,
    })
}
