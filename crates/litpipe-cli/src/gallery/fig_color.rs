//! Slides 14-20: the vectors N, L, R, V; coloured lights adding up; one object colour under
//! different lights; the room with ambient, diffuse and specular terms added one by one.

use super::analysis::{covered, object_disc, rgb_at, shade_for_viewer};
use super::describe::{self, vec3};
use super::draw::{Canvas, Projector, Rgb, world_arrow};
use super::{Ctx, Figure, Made};
use litpipe::glam::{Quat, Vec2, Vec3};
use litpipe::lighting::reflect;
use litpipe::pipeline::output::encode;
use litpipe::scene::{LightKind, Scene};
use litpipe::{Frame, Outputs};

pub const FIGURES: &[Figure] = &[
    Figure {
        id: "14-vectors",
        slide: "14",
        title: "N, L, R and V at points of a shaded sphere",
        look: "White N is the normal, yellow L points to the light, red R = 2N(N.L) - L is L \
               mirrored about N, cyan V points to the eye; at the centre of the highlight R and \
               V coincide. Left: from the eye, so V points straight out of the picture (a dot); \
               right: the same sphere, shaded for that eye, seen from beside it.",
        scenes: &["14-vectors.toml"],
        make: vectors,
    },
    Figure {
        id: "16-object-color",
        slide: "15-16",
        title: "One object colour under different light colours",
        look: "An orange teapot under white, red, green and blue light: each channel is the \
               object's colour times the light's, so it is bright under red, dim under green \
               and almost black under blue, while the highlight (Os = white) takes the light's \
               colour.",
        scenes: &["16-object-color.toml"],
        make: object_color,
    },
    Figure {
        id: "17-colored-lights",
        slide: "17",
        title: "Coloured point lights add up on a white object",
        look: "Left: red, green and blue spot lights on a white wall; where two overlap their \
               light adds to yellow, cyan or magenta, where all three do to white. Right: the \
               same three colours from three sides of a white sphere, each highlight in the \
               colour of its light.",
        scenes: &["15-rgb-spots.toml", "17-rgb-sphere.toml"],
        make: colored_lights,
    },
    Figure {
        id: "18-room",
        slide: "18-20",
        title: "The room: ambient, + diffuse, + specular",
        look: "Ambient alone gives every object one flat colour; the diffuse term adds shape \
               and the falloff of the lamps; the specular term adds the highlights on the \
               sphere, the teapot, the vase and the floor.",
        scenes: &["room.toml"],
        make: room,
    },
];

/// The colours of the four vectors.
pub const N_COLOR: Rgb = [255, 255, 255];
pub const L_COLOR: Rgb = [255, 205, 0];
pub const R_COLOR: Rgb = [240, 40, 60];
pub const V_COLOR: Rgb = [0, 215, 255];

/// The four unit vectors at a world-space point of the surface.
#[derive(Debug, Clone, Copy)]
pub struct Probe {
    pub p: Vec3,
    pub n: Vec3,
    pub l: Vec3,
    pub r: Vec3,
    pub v: Vec3,
}

/// Everything slide 14's figure shows: the view from the eye, the view from beside it, and the
/// probes (the first is the centre of the highlight).
pub struct Vectors {
    pub scene: Scene,
    pub front: Frame,
    pub side_scene: Scene,
    pub side: Frame,
    /// The side view, shaded for the eye of `scene`.
    pub side_shaded: Vec<Vec3>,
    pub probes: Vec<Probe>,
}

/// How far the side camera is turned about the target, degrees.
pub const SIDE_ANGLE: f32 = -40.0;

pub fn vector_data(ctx: &Ctx) -> Result<Vectors, String> {
    let scene = ctx.scene_one_sample("14-vectors.toml")?;
    let geometry = Outputs {
        position: true,
        normal: true,
        depth: true,
        terms: true,
        ..Outputs::default()
    };
    let front = ctx.render(&scene, geometry)?;
    let world_from_eye = super::analysis::world_from_eye(&scene);
    let (positions, normals) = (front.position.as_ref(), front.normal.as_ref());
    let (positions, normals) = (positions.unwrap(), normals.unwrap());
    let mask = covered(&front);
    let specular = &front.terms.as_ref().unwrap().specular;
    // The centre of the highlight, then two points on the lit side of the first object.
    let highlight = (0..mask.len())
        .filter(|&i| mask[i])
        .max_by(|&a, &b| rgb_at(specular, a).x.total_cmp(&rgb_at(specular, b).x))
        .ok_or("nothing is visible")?;
    let (w, h) = (front.width as usize, front.height as usize);
    let disc = object_disc(&scene, 0, 1.0);
    let centre = disc.iter().fold(Vec2::ZERO, |s, &i| {
        s + Vec2::new((i % w) as f32, (i / w) as f32)
    }) / disc.len().max(1) as f32;
    let radius = (disc.len() as f32 / std::f32::consts::PI).sqrt();
    let mut pixels = vec![highlight];
    for offset in [Vec2::new(-0.62, 0.2), Vec2::new(0.35, 0.55)] {
        let q = centre + radius * offset;
        let i = q.y.round() as usize * w + q.x.round() as usize;
        if q.x >= 0.0 && q.y >= 0.0 && i < w * h && mask[i] {
            pixels.push(i);
        }
    }
    let probes = pixels
        .iter()
        .map(|&i| {
            let p = world_from_eye.transform_point3(rgb_at(positions, i));
            let n = world_from_eye
                .transform_vector3(rgb_at(normals, i))
                .normalize();
            let l = match scene.lights[0].kind {
                LightKind::Directional { direction } => -direction.normalize(),
                LightKind::Point { position, .. } | LightKind::Spot { position, .. } => {
                    (position - p).normalize()
                }
            };
            let v = (scene.camera.eye - p).normalize();
            Probe {
                p,
                n,
                l,
                r: reflect(n, l),
                v,
            }
        })
        .collect();

    let mut side_scene = scene.clone();
    let turn = Quat::from_axis_angle(scene.camera.up.normalize(), SIDE_ANGLE.to_radians());
    side_scene.camera.eye = scene.camera.target + turn * (scene.camera.eye - scene.camera.target);
    let side = ctx.render(&side_scene, geometry)?;
    let side_shaded = shade_for_viewer(&scene, &side_scene, &side);
    Ok(Vectors {
        scene,
        front,
        side_scene,
        side,
        side_shaded,
        probes,
    })
}

fn draw_probes(canvas: &mut Canvas, scene: &Scene, probes: &[Probe], ctx: &Ctx, with_v: bool) {
    let projector = Projector::new(scene);
    let length = 0.7 * super::analysis::object_sphere(scene, 0).1;
    let width = ctx.px(2.0);
    for q in probes {
        for (v, color) in [(q.l, L_COLOR), (q.n, N_COLOR)] {
            world_arrow(canvas, &projector, q.p, v, length, width, color);
        }
        if with_v {
            world_arrow(canvas, &projector, q.p, q.v, length, 1.8 * width, V_COLOR);
        } else if let Some(c) = projector.world_to_pixel(q.p) {
            canvas.circle(c, ctx.px(3.0), width, V_COLOR);
        }
        // R last and narrower, so that it shows inside V where the two coincide.
        world_arrow(canvas, &projector, q.p, q.r, length, width, R_COLOR);
    }
}

fn vectors(ctx: &Ctx) -> Result<Made, String> {
    let d = vector_data(ctx)?;
    let shown = ctx.render_shown(&d.scene)?;
    // The probes are drawn at the single-sample render's pixels: the same image size.
    debug_assert_eq!((shown.width, shown.height), (d.front.width, d.front.height));
    let mut front = Canvas::from_frame(&shown);
    draw_probes(&mut front, &d.scene, &d.probes, ctx, false);
    let encoding = d.scene.render.encoding;
    let mut side = Canvas::new(d.side.width, d.side.height, [0, 0, 0]);
    for (i, c) in d.side_shaded.iter().enumerate() {
        side.rgb[3 * i..3 * i + 3].copy_from_slice(&encode(*c, encoding));
    }
    draw_probes(&mut side, &d.side_scene, &d.probes, ctx, true);
    let h = d.probes[0];
    let mut params = vec![format!(
        "highlight at {}: N.L = {:.3}, R.V = {:.4}",
        vec3(h.p),
        h.n.dot(h.l),
        h.r.dot(h.v)
    )];
    params.push(format!(
        "right panel: camera turned {SIDE_ANGLE} deg about the up axis, shaded for the left \
         panel's eye with the same equation"
    ));
    params.push(describe::material(&d.scene.objects[0].material));
    params.extend(describe::scene(&d.scene));
    Ok(Made {
        image: Canvas::row(&[front, side], 4),
        params,
    })
}

fn colored_lights(ctx: &Ctx) -> Result<Made, String> {
    let mut panels = Vec::new();
    let mut params = Vec::new();
    for name in ["15-rgb-spots.toml", "17-rgb-sphere.toml"] {
        let scene = ctx.scene(name)?;
        panels.push(Canvas::from_frame(&ctx.render(&scene, Outputs::default())?));
        params.push(format!("{name}:"));
        params.extend(
            scene
                .lights
                .iter()
                .map(|l| format!("  {}", describe::light(l))),
        );
        params.push(format!(
            "  {}",
            describe::material(&scene.objects[0].material)
        ));
    }
    Ok(Made {
        image: Canvas::row(&panels, 4),
        params,
    })
}

/// The light colours of slide 16's panels.
pub const LIGHT_COLORS: [(&str, Vec3); 4] = [
    ("white", Vec3::ONE),
    ("red", Vec3::X),
    ("green", Vec3::Y),
    ("blue", Vec3::Z),
];

/// Slide 16's panels: the scene with light 0 in each of [`LIGHT_COLORS`].
pub fn object_color_panels(ctx: &Ctx) -> Result<(Scene, Vec<Frame>), String> {
    let scene = ctx.scene("16-object-color.toml")?;
    let scene_light = scene.lights.first().ok_or("the scene needs a light")?;
    let strength = scene_light.diffuse.max_element();
    let mut frames = Vec::new();
    for (_, c) in LIGHT_COLORS {
        let mut s = scene.clone();
        s.lights[0].diffuse = strength * c;
        s.lights[0].specular = strength * c;
        let outputs = Outputs {
            terms: true,
            ..Outputs::default()
        };
        frames.push(ctx.render(&s, outputs)?);
    }
    Ok((scene, frames))
}

fn object_color(ctx: &Ctx) -> Result<Made, String> {
    let (scene, frames) = object_color_panels(ctx)?;
    let panels: Vec<Canvas> = frames.iter().map(Canvas::from_frame).collect();
    let names: Vec<&str> = LIGHT_COLORS.iter().map(|c| c.0).collect();
    let mut params = vec![format!("left to right, light 0: {}", names.join(", "))];
    params.push(describe::material(&scene.objects[0].material));
    params.extend(describe::scene(&scene));
    Ok(Made {
        image: Canvas::row(&panels, 4),
        params,
    })
}

/// The room's three variants: ambient only (no lights), ambient + diffuse (every ks = 0), and
/// the full equation, at 400 x 300 (times the scale). The full one carries its terms.
pub fn room_panels(ctx: &Ctx) -> Result<[(Scene, Frame); 3], String> {
    let mut full = ctx.scene_one_sample("room.toml")?;
    ctx.resize(&mut full, 400, 300);
    let mut ambient = full.clone();
    ambient.lights.clear();
    let mut diffuse = full.clone();
    for o in &mut diffuse.objects {
        o.material.ks = 0.0;
    }
    let terms = Outputs {
        terms: true,
        ..Outputs::default()
    };
    let a = ctx.render(&ambient, Outputs::default())?;
    let d = ctx.render(&diffuse, Outputs::default())?;
    let f = ctx.render(&full, terms)?;
    Ok([(ambient, a), (diffuse, d), (full, f)])
}

fn room(ctx: &Ctx) -> Result<Made, String> {
    let panels = room_panels(ctx)?;
    let images = panels
        .iter()
        .map(|(s, _)| ctx.render_shown(s).map(|f| Canvas::from_frame(&f)))
        .collect::<Result<Vec<_>, _>>()?;
    let full = &panels[2].0;
    let mut params = vec![
        "left: ambient only (the lights removed; the monitor's emission stays)".to_string(),
        "middle: ambient + diffuse (ks = 0 for every material)".to_string(),
        "right: ambient + diffuse + specular, scenes/room.toml as it is".to_string(),
    ];
    params.extend(describe::scene(full));
    Ok(Made {
        image: Canvas::row(&images, 4),
        params,
    })
}
