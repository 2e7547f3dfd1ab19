//! Slides 9-13: the terms of the illumination equation, swept: kd, ka, the attenuation of a
//! point light, n and ks.

use super::analysis::object_sphere;
use super::describe::{self, num};
use super::draw::Canvas;
use super::plot::{Chart, PALETTE, Series, charts, padded_range};
use super::{Ctx, Figure, Made};
use litpipe::lighting::attenuation;
use litpipe::scene::{LightKind, Scene};
use litpipe::{Frame, Outputs};

pub const FIGURES: &[Figure] = &[
    Figure {
        id: "09-diffuse",
        slide: "9",
        title: "Diffuse reflection for kd = 0.4 ... 1.0",
        look: "The same sphere under the same light: only kd changes, and the whole lit side \
               brightens in proportion while the side facing away from the light stays black.",
        scenes: &["09-diffuse.toml"],
        make: diffuse,
    },
    Figure {
        id: "09-ambient",
        slide: "9",
        title: "Ambient and diffuse reflection, kd = 0.4 and ka = 0.0 ... 0.6",
        look: "The ambient term adds the same amount everywhere, so the dark side that no light \
               reaches is lifted out of the black, and the sphere looks flatter as ka grows.",
        scenes: &["09-ambient.toml"],
        make: ambient,
    },
    Figure {
        id: "10-distance",
        slide: "10",
        title: "The same light at increasing distance",
        look: "The light keeps its direction and moves away: the shading keeps its shape but \
               dims by f_att = 1 / (a + b d + c d^2).",
        scenes: &["10-attenuation.toml"],
        make: distance,
    },
    Figure {
        id: "11-abc",
        slide: "11",
        title: "The effect of each of a, b and c",
        look: "Rows: a alone (no fall-off), b alone (1/d), c alone (1/d^2), each scaled to give \
               f_att = 1 at the nearest distance; the plot shows f_att against d, with the \
               panels' distances marked.",
        scenes: &["10-attenuation.toml"],
        make: abc,
    },
    Figure {
        id: "12-specular",
        slide: "12-13",
        title: "Phong's specular term: sweeps of n and ks",
        look: "Left to right n grows and the highlight shrinks and sharpens; top to bottom ks \
               grows and the highlight brightens; the diffuse shading is the same everywhere.",
        scenes: &["12-specular.toml"],
        make: specular,
    },
    Figure {
        id: "13-cos-n",
        slide: "13",
        title: "cos^n(alpha): n gives the sharpness",
        look: "The fall-off of the highlight as V moves away from R: the larger n, the narrower \
               the curve, and the smaller and sharper the highlight.",
        scenes: &["12-specular.toml"],
        make: cos_n,
    },
];

/// A scene rendered as one panel, with the parameter that varies from object to object.
fn sweep(
    ctx: &Ctx,
    name: &str,
    what: &str,
    f: fn(&litpipe::Material) -> f32,
) -> Result<Made, String> {
    let scene = ctx.scene(name)?;
    let frame = ctx.render(&scene, Outputs::default())?;
    let mut params = vec![format!(
        "left to right: {what} = {}",
        describe::distinct(&scene, f).join(", ")
    )];
    params.push(format!(
        "first sphere: {}",
        describe::material(&scene.objects[0].material)
    ));
    params.extend(describe::scene(&scene));
    Ok(Made {
        image: Canvas::from_frame(&frame),
        params,
    })
}

fn diffuse(ctx: &Ctx) -> Result<Made, String> {
    sweep(ctx, "09-diffuse.toml", "kd", |m| m.kd)
}

fn ambient(ctx: &Ctx) -> Result<Made, String> {
    sweep(ctx, "09-ambient.toml", "ka", |m| m.ka)
}

/// How far the light is moved, as multiples of its distance in the scene file.
pub const DISTANCE_FACTORS: [f32; 5] = [1.0, 1.5, 2.0, 3.0, 4.0];

/// The panels of slides 10-11: light 0 (a point light) moved along its direction from object 0
/// to each of [`DISTANCE_FACTORS`], with `abc` instead of its own attenuation if given.
/// Returns each panel's distance from the light to the nearest point of the object, and the
/// frame.
pub fn distance_panels(
    ctx: &Ctx,
    scene: &Scene,
    abc: Option<[f32; 3]>,
) -> Result<Vec<(f32, Frame)>, String> {
    let LightKind::Point {
        position,
        attenuation: own,
    } = scene
        .lights
        .first()
        .map(|l| l.kind)
        .ok_or("the scene needs a light")?
    else {
        return Err("lights[0] must be a point light".into());
    };
    let (centre, radius) = object_sphere(scene, 0);
    let base = position - centre;
    let mut out = Vec::new();
    for k in DISTANCE_FACTORS {
        let mut s = scene.clone();
        s.lights[0].kind = LightKind::Point {
            position: centre + k * base,
            attenuation: abc.unwrap_or(own),
        };
        out.push((
            k * base.length() - radius,
            ctx.render(&s, Outputs::default())?,
        ));
    }
    Ok(out)
}

/// The nearest distance of the scene-file light and its attenuation.
fn file_light(scene: &Scene) -> Result<(f32, [f32; 3]), String> {
    match scene.lights.first().map(|l| l.kind) {
        Some(LightKind::Point {
            position,
            attenuation,
        }) => {
            let (centre, radius) = object_sphere(scene, 0);
            Ok((position.distance(centre) - radius, attenuation))
        }
        _ => Err("lights[0] must be a point light".into()),
    }
}

/// a alone, b alone, c alone, scaled so that each gives f_att = 1 at distance `d0`.
pub fn single_terms(d0: f32) -> [(&'static str, [f32; 3]); 3] {
    [
        ("a alone", [1.0, 0.0, 0.0]),
        ("b alone", [0.0, 1.0 / d0, 0.0]),
        ("c alone", [0.0, 0.0, 1.0 / (d0 * d0)]),
    ]
}

fn row_of(panels: &[(f32, Frame)]) -> Canvas {
    let images: Vec<Canvas> = panels.iter().map(|(_, f)| Canvas::from_frame(f)).collect();
    Canvas::row(&images, 2)
}

fn distances(panels: &[(f32, Frame)]) -> String {
    let d: Vec<String> = panels.iter().map(|(d, _)| num(*d)).collect();
    format!(
        "left to right, distance d from the light to the nearest point: {}",
        d.join(", ")
    )
}

fn distance(ctx: &Ctx) -> Result<Made, String> {
    let scene = ctx.scene("10-attenuation.toml")?;
    let panels = distance_panels(ctx, &scene, None)?;
    let mut params = vec![distances(&panels)];
    params.push(describe::material(&scene.objects[0].material));
    params.extend(describe::scene(&scene));
    Ok(Made {
        image: row_of(&panels),
        params,
    })
}

fn abc(ctx: &Ctx) -> Result<Made, String> {
    let scene = ctx.scene("10-attenuation.toml")?;
    let (d0, own) = file_light(&scene)?;
    let mut rows = Vec::new();
    let mut params = Vec::new();
    let mut series = Vec::new();
    let mut marks = Vec::new();
    let d_max = DISTANCE_FACTORS[4] * (d0 + object_sphere(&scene, 0).1) * 1.05;
    let curve = |abc: [f32; 3]| -> Vec<(f32, f32)> {
        (0..=200)
            .map(|i| {
                let d = 0.25 * d0 + (d_max - 0.25 * d0) * i as f32 / 200.0;
                (d, attenuation(abc, d))
            })
            .collect()
    };
    for (k, (label, terms)) in single_terms(d0).into_iter().enumerate() {
        let panels = distance_panels(ctx, &scene, Some(terms))?;
        if k == 0 {
            params.push(distances(&panels));
            marks = panels.iter().map(|(d, _)| *d).collect();
        }
        params.push(format!(
            "row {}: {label}, (a, b, c) = ({}, {}, {})",
            k + 1,
            num(terms[0]),
            num(terms[1]),
            num(terms[2])
        ));
        rows.push(row_of(&panels));
        series.push(Series {
            label: label.into(),
            color: PALETTE[k],
            points: curve(terms),
        });
    }
    series.push(Series {
        label: format!(
            "scene file ({}, {}, {})",
            num(own[0]),
            num(own[1]),
            num(own[2])
        ),
        color: [90, 90, 90],
        points: curve(own),
    });
    let column = Canvas::column(&rows, 2);
    let top = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .fold(0.0f32, f32::max)
        .min(2.5);
    let plot = charts(
        ((column.height as f32 * 0.95) as u32).max(160),
        column.height,
        &[Chart {
            title: "f_att = 1 / (a + b d + c d^2)".into(),
            x_label: "d".into(),
            y_label: "f_att".into(),
            x_range: 0.0..d_max,
            y_range: 0.0..top * 1.05,
            markers: marks,
            series,
        }],
    )?;
    params.extend(describe::scene(&scene));
    Ok(Made {
        image: Canvas::row(&[column, plot], 6),
        params,
    })
}

fn specular(ctx: &Ctx) -> Result<Made, String> {
    let scene = ctx.scene("12-specular.toml")?;
    let frame = ctx.render(&scene, Outputs::default())?;
    let mut params = vec![
        format!(
            "columns: n = {}",
            describe::distinct(&scene, |m| m.shininess).join(", ")
        ),
        format!(
            "rows: ks = {}",
            describe::distinct(&scene, |m| m.ks).join(", ")
        ),
        format!(
            "first sphere: {}",
            describe::material(&scene.objects[0].material)
        ),
    ];
    params.extend(describe::scene(&scene));
    Ok(Made {
        image: Canvas::from_frame(&frame),
        params,
    })
}

fn cos_n(ctx: &Ctx) -> Result<Made, String> {
    let scene = ctx.scene("12-specular.toml")?;
    let mut ns: Vec<f32> = vec![1.0];
    for o in &scene.objects {
        if !ns.contains(&o.material.shininess) {
            ns.push(o.material.shininess);
        }
    }
    let series = ns
        .iter()
        .take(PALETTE.len())
        .enumerate()
        .map(|(k, &n)| Series {
            label: format!("n = {}", num(n)),
            color: PALETTE[k],
            points: (-180..=180)
                .map(|i| {
                    let a = i as f32 * 0.5;
                    (a, a.to_radians().cos().max(0.0).powf(n))
                })
                .collect(),
        })
        .collect();
    let w = (560.0 * ctx.scale).round().max(160.0) as u32;
    let plot = charts(
        w,
        w * 5 / 8,
        &[Chart {
            title: "(R . V)^n = cos^n(alpha)".into(),
            x_label: "alpha, the angle between R and V (degrees)".into(),
            y_label: "cos^n(alpha)".into(),
            x_range: -90.0..90.0,
            y_range: padded_range([0.0, 1.0]),
            markers: vec![],
            series,
        }],
    )?;
    let ns: Vec<String> = ns.iter().map(|&n| num(n)).collect();
    Ok(Made {
        image: plot,
        params: vec![format!("n = {} (1 and the scene's values)", ns.join(", "))],
    })
}
