//! The parameter lines of the index page, read from the scenes as rendered (so an edited scene
//! file is described as it is).

use litpipe::glam::Vec3;
use litpipe::scene::{LightKind, Material, Projection, Scene};

/// A number with at most three decimals and no trailing zeros.
pub fn num(v: f32) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// `(x, y, z)`.
pub fn vec3(v: Vec3) -> String {
    format!("({}, {}, {})", num(v.x), num(v.y), num(v.z))
}

/// `ka, kd, ks, n` and the colour of a material.
pub fn material(m: &Material) -> String {
    format!(
        "O = {}, ka = {}, kd = {}, ks = {}, n = {}",
        vec3(m.diffuse_color),
        num(m.ka),
        num(m.kd),
        num(m.ks),
        num(m.shininess)
    )
}

/// One light, as the scene file would say it.
pub fn light(l: &litpipe::Light) -> String {
    let colour = if l.diffuse == l.specular {
        format!("intensity {}", vec3(l.diffuse))
    } else {
        format!("Id {}, Is {}", vec3(l.diffuse), vec3(l.specular))
    };
    match l.kind {
        LightKind::Point {
            position,
            attenuation: [a, b, c],
        } => format!(
            "point light at {}, {colour}, (a, b, c) = ({}, {}, {})",
            vec3(position),
            num(a),
            num(b),
            num(c)
        ),
        LightKind::Directional { direction } => {
            format!("directional light travelling {}, {colour}", vec3(direction))
        }
        LightKind::Spot {
            position,
            direction,
            cutoff,
            exponent,
            ..
        } => format!(
            "spot light at {} towards {}, cutoff {} deg, exponent {}, {colour}",
            vec3(position),
            vec3(direction),
            num(cutoff),
            num(exponent)
        ),
    }
}

/// The image-wide settings, the camera, the ambient light and the lights.
pub fn scene(s: &Scene) -> Vec<String> {
    let r = &s.render;
    let projection = match s.camera.projection {
        Projection::Perspective { fov_y } => format!("perspective, fov_y {} deg", num(fov_y)),
        Projection::Orthographic { height } => format!("orthographic, height {}", num(height)),
    };
    let mut out = vec![
        format!(
            "{} x {} per panel, {:?} shading, {:?} interpolation, {:?} specular, {:?} viewer",
            r.width, r.height, r.shading, r.interpolation, r.specular, r.viewer
        )
        .to_lowercase(),
        format!(
            "camera: {projection}, eye {}, target {}",
            vec3(s.camera.eye),
            vec3(s.camera.target)
        ),
        format!("ambient Ia = {}", vec3(s.ambient)),
    ];
    out.extend(s.lights.iter().map(light));
    out
}

/// The distinct values of `f` over the objects' materials, in order of first appearance.
pub fn distinct(s: &Scene, f: impl Fn(&Material) -> f32) -> Vec<String> {
    let mut seen: Vec<f32> = Vec::new();
    for o in &s.objects {
        let v = f(&o.material);
        if !seen.contains(&v) {
            seen.push(v);
        }
    }
    seen.into_iter().map(num).collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn numbers_are_short() {
        assert_eq!(super::num(0.55), "0.55");
        assert_eq!(super::num(200.0), "200");
        assert_eq!(super::num(-0.0001), "0");
    }
}
