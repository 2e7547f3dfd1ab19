//! Checks that a [`Scene`] can be rendered: every number finite and in range.
//!
//! Loaders check their input as they read it and point at the line; this is the last guard for
//! scenes built in code (Python, WebAssembly), so a bad value is an error, never a panic or a
//! silently black image.

use crate::scene::{LightKind, MAX_IMAGE_SIDE, Projection, Scene};
use glam::Vec3;

/// A value in a scene that cannot be rendered, with the path of the field, such as
/// `lights[1].attenuation`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{path}: {message}")]
pub struct SceneError {
    /// Where the value is, in the scene contract's key names.
    pub path: String,
    /// What is wrong with it.
    pub message: String,
}

fn err(path: impl std::fmt::Display, message: impl Into<String>) -> SceneError {
    SceneError {
        path: path.to_string(),
        message: message.into(),
    }
}

/// The path of field `name` of entry `index` of list `list`, e.g. `lights[2].position`:
/// formatted only when an error names it, so that checking a valid scene allocates nothing
/// (renderers validate every frame).
#[derive(Clone, Copy)]
struct Field<'a> {
    list: &'static str,
    index: usize,
    name: &'a str,
}

impl std::fmt::Display for Field<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}[{}].{}", self.list, self.index, self.name)
    }
}

fn finite(path: impl std::fmt::Display + Copy, v: f32) -> Result<(), SceneError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(err(path, format!("must be a finite number, not {v}")))
    }
}

fn finite3(path: impl std::fmt::Display + Copy, v: Vec3) -> Result<(), SceneError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(err(
            path,
            format!("must be finite numbers, not {:?}", v.to_array()),
        ))
    }
}

fn non_negative3(path: impl std::fmt::Display + Copy, v: Vec3) -> Result<(), SceneError> {
    finite3(path, v)?;
    if v.min_element() < 0.0 {
        return Err(err(
            path,
            format!("must not be negative, got {:?}", v.to_array()),
        ));
    }
    Ok(())
}

fn attenuation(path: impl std::fmt::Display + Copy, abc: [f32; 3]) -> Result<(), SceneError> {
    finite3(path, Vec3::from_array(abc))?;
    if abc.iter().any(|&k| k < 0.0) || abc.iter().all(|&k| k == 0.0) {
        return Err(err(
            path,
            format!("[a, b, c] must be non-negative and not all zero, got {abc:?}"),
        ));
    }
    Ok(())
}

/// Checks every value of `scene`.
pub fn scene(scene: &Scene) -> Result<(), SceneError> {
    let r = &scene.render;
    for (name, v) in [("render.width", r.width), ("render.height", r.height)] {
        if !(1..=MAX_IMAGE_SIDE).contains(&v) {
            return Err(err(
                name,
                format!("must be in 1..={MAX_IMAGE_SIDE}, got {v}"),
            ));
        }
    }
    finite3("render.background", r.background)?;
    if !crate::scene::SAMPLE_COUNTS.contains(&r.samples) {
        return Err(err(
            "render.samples",
            format!("must be 1, 2, 4, 8 or 16, got {}", r.samples),
        ));
    }

    let c = &scene.camera;
    finite3("camera.eye", c.eye)?;
    finite3("camera.target", c.target)?;
    finite3("camera.up", c.up)?;
    finite("camera.near", c.near)?;
    finite("camera.far", c.far)?;
    if c.near <= 0.0 {
        return Err(err("camera.near", format!("must be > 0, got {}", c.near)));
    }
    if c.far <= c.near {
        return Err(err(
            "camera.far",
            format!("must be greater than near ({}), got {}", c.near, c.far),
        ));
    }
    let forward = c.target - c.eye;
    if forward.length_squared() == 0.0 {
        return Err(err("camera.target", "must differ from camera.eye"));
    }
    if forward.cross(c.up).length_squared()
        <= 1e-12 * forward.length_squared() * c.up.length_squared()
    {
        return Err(err(
            "camera.up",
            "must not be zero or parallel to the view direction",
        ));
    }
    match c.projection {
        Projection::Perspective { fov_y } => {
            finite("camera.fov_y", fov_y)?;
            if !(fov_y > 0.0 && fov_y < 180.0) {
                return Err(err(
                    "camera.fov_y",
                    format!("must be in (0, 180) degrees, got {fov_y}"),
                ));
            }
        }
        Projection::Orthographic { height } => {
            finite("camera.height", height)?;
            if height <= 0.0 {
                return Err(err("camera.height", format!("must be > 0, got {height}")));
            }
        }
    }

    non_negative3("ambient.intensity", scene.ambient)?;
    for (i, light) in scene.lights.iter().enumerate() {
        let p = |name| Field {
            list: "lights",
            index: i,
            name,
        };
        non_negative3(p("diffuse"), light.diffuse)?;
        non_negative3(p("specular"), light.specular)?;
        match light.kind {
            LightKind::Point {
                position,
                attenuation: abc,
            } => {
                finite3(p("position"), position)?;
                attenuation(p("attenuation"), abc)?;
            }
            LightKind::Directional { direction } => {
                finite3(p("direction"), direction)?;
                if direction == Vec3::ZERO {
                    return Err(err(p("direction"), "must not be zero"));
                }
            }
            LightKind::Spot {
                position,
                direction,
                cutoff,
                exponent,
                attenuation: abc,
            } => {
                finite3(p("position"), position)?;
                finite3(p("direction"), direction)?;
                if direction == Vec3::ZERO {
                    return Err(err(p("direction"), "must not be zero"));
                }
                finite(p("cutoff"), cutoff)?;
                if !(0.0..=90.0).contains(&cutoff) {
                    return Err(err(
                        p("cutoff"),
                        format!("must be in 0..=90 degrees, got {cutoff}"),
                    ));
                }
                finite(p("exponent"), exponent)?;
                if exponent < 0.0 {
                    return Err(err(p("exponent"), format!("must be >= 0, got {exponent}")));
                }
                attenuation(p("attenuation"), abc)?;
            }
        }
    }

    for (i, object) in scene.objects.iter().enumerate() {
        let p = |name| Field {
            list: "objects",
            index: i,
            name,
        };
        let m = &object.material;
        non_negative3(p("material.ambient_color"), m.ambient_color)?;
        non_negative3(p("material.diffuse_color"), m.diffuse_color)?;
        non_negative3(p("material.specular_color"), m.specular_color)?;
        non_negative3(p("material.emission"), m.emission)?;
        for (name, v) in [
            ("material.ka", m.ka),
            ("material.kd", m.kd),
            ("material.ks", m.ks),
            ("material.shininess", m.shininess),
        ] {
            finite(p(name), v)?;
            if v < 0.0 {
                return Err(err(p(name), format!("must be >= 0, got {v}")));
            }
        }
        let t = &object.transform;
        finite3(p("scale"), t.scale)?;
        finite3(p("rotate"), t.rotate)?;
        finite3(p("translate"), t.translate)?;
        if t.scale.x * t.scale.y * t.scale.z == 0.0 {
            return Err(err(
                p("scale"),
                format!("must not be zero on any axis, got {:?}", t.scale.to_array()),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::*;

    #[test]
    fn default_scene_is_valid() {
        assert_eq!(scene(&Scene::default()), Ok(()));
    }

    #[test]
    fn errors_name_the_field() {
        let mut s = Scene::default();
        s.render.width = 0;
        assert_eq!(
            scene(&s).unwrap_err().to_string(),
            "render.width: must be in 1..=16384, got 0"
        );
        let mut s = Scene::default();
        s.render.samples = 3;
        assert_eq!(
            scene(&s).unwrap_err().to_string(),
            "render.samples: must be 1, 2, 4, 8 or 16, got 3"
        );
        let mut s = Scene::default();
        s.camera.near = f32::NAN;
        assert_eq!(scene(&s).unwrap_err().path, "camera.near");
        let mut s = Scene::default();
        s.lights.push(Light {
            kind: LightKind::Point {
                position: Vec3::ONE,
                attenuation: [0.0; 3],
            },
            diffuse: Vec3::ONE,
            specular: Vec3::ONE,
        });
        assert_eq!(scene(&s).unwrap_err().path, "lights[0].attenuation");
    }
}
