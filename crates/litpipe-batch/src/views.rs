//! Views: `orbit:N[:ELEVATION]`, `sphere:N` and cameras files; each view becomes a camera to
//! world matrix (nerfstudio's convention: OpenGL axes, the camera looks down -Z), and the
//! rendered camera is always rebuilt from that matrix, so `transforms.json` reproduces it.

use litpipe::glam::Vec3;
use litpipe::scene::{Camera, Light, Projection, RenderSettings};
use litpipe_io::framing::{self, Bounds, View};
use serde_json::Value;
use std::path::Path;

/// A camera to world matrix, rows first.
pub type Matrix = [[f32; 4]; 4];

/// Which views to render of every input.
#[derive(Debug, Clone, PartialEq)]
pub enum Views {
    /// `n` views evenly spread about +y at `elevation` degrees, the first from +z.
    Orbit {
        /// Number of views.
        n: usize,
        /// Degrees above the horizontal.
        elevation: f32,
    },
    /// `n` views on a Fibonacci sphere (deterministic, evenly spread).
    Sphere {
        /// Number of views.
        n: usize,
    },
    /// Fixed cameras, from a file in the layout of `transforms.json`.
    Cameras {
        /// Camera to world matrices, rows first, and the near and far planes where the file
        /// gave them (as `transforms.json` does).
        frames: Vec<(Matrix, Option<(f32, f32)>)>,
        /// The vertical field of view in degrees, if the file gave one.
        fov_y: Option<f32>,
    },
}

/// The elevation of `orbit:N` without one, degrees.
pub const DEFAULT_ELEVATION: f32 = 20.0;

/// The largest number of views per input.
pub const MAX_VIEWS: usize = 100_000;

impl Views {
    /// Parses `orbit:N[:ELEVATION]`, `sphere:N` or the path of a cameras JSON file.
    pub fn parse(text: &str) -> Result<Views, String> {
        let count = |s: &str| -> Result<usize, String> {
            match s.parse::<usize>() {
                Ok(n) if (1..=MAX_VIEWS).contains(&n) => Ok(n),
                _ => Err(format!(
                    "--views {text}: the number of views must be 1..={MAX_VIEWS}, got \"{s}\""
                )),
            }
        };
        if let Some(rest) = text.strip_prefix("orbit:") {
            let mut parts = rest.splitn(2, ':');
            let n = count(parts.next().unwrap_or(""))?;
            let elevation = match parts.next() {
                None => DEFAULT_ELEVATION,
                Some(e) => match e.parse::<f32>() {
                    Ok(v) if v.is_finite() && v.abs() <= 90.0 => v,
                    _ => {
                        return Err(format!(
                            "--views {text}: the elevation must be degrees in -90..=90, got \"{e}\""
                        ));
                    }
                },
            };
            return Ok(Views::Orbit { n, elevation });
        }
        if let Some(rest) = text.strip_prefix("sphere:") {
            return Ok(Views::Sphere { n: count(rest)? });
        }
        if text.ends_with(".json") {
            return read_cameras(Path::new(text));
        }
        Err(format!(
            "--views \"{text}\": expected orbit:N[:ELEVATION], sphere:N or a cameras .json file"
        ))
    }

    /// The number of views.
    pub fn len(&self) -> usize {
        match self {
            Views::Orbit { n, .. } | Views::Sphere { n } => *n,
            Views::Cameras { frames, .. } => frames.len(),
        }
    }

    /// Whether there are no views (never, once parsed).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The vertical field of view, degrees.
    pub fn fov_y(&self) -> f32 {
        match self {
            Views::Cameras { fov_y: Some(f), .. } => *f,
            _ => framing::FOV_Y_DEGREES,
        }
    }

    /// The cameras of every view of an input with `bounds`, in order.
    pub fn cameras(&self, bounds: Bounds, render: &RenderSettings) -> Vec<ViewCamera> {
        let from_view = |view: View| {
            let (camera, _, _) = framing::camera(bounds, render, view);
            ViewCamera {
                c2w: c2w_from_look_at(camera.eye, camera.target, camera.up),
                near: camera.near,
                far: camera.far,
            }
        };
        match self {
            Views::Orbit { n, elevation } => (0..*n)
                .map(|k| {
                    from_view(View {
                        azimuth: Some(360.0 * k as f32 / *n as f32),
                        elevation: Some(*elevation),
                    })
                })
                .collect(),
            Views::Sphere { n } => (0..*n).map(|k| from_view(fibonacci(k, *n))).collect(),
            Views::Cameras { frames, .. } => frames
                .iter()
                .map(|(m, planes)| {
                    let eye = Vec3::new(m[0][3], m[1][3], m[2][3]);
                    let (near, far) = planes.unwrap_or_else(|| {
                        let (near, far) = framing::near_far(bounds, eye.distance(bounds.centre));
                        (near.max(bounds.radius * 1e-4), far)
                    });
                    ViewCamera { c2w: *m, near, far }
                })
                .collect(),
        }
    }
}

/// View `k` of `n` on the Fibonacci sphere: heights evenly spaced from top to bottom, each
/// turned by the golden angle from the one before.
fn fibonacci(k: usize, n: usize) -> View {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let y = 1.0 - (2.0 * k as f64 + 1.0) / n as f64;
    let azimuth = (golden * k as f64).to_degrees() % 360.0;
    View {
        azimuth: Some(azimuth as f32),
        elevation: Some(y.clamp(-1.0, 1.0).asin().to_degrees() as f32),
    }
}

/// One view's camera: the camera to world matrix (rows first, OpenGL axes) and the depth range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewCamera {
    /// Camera to world, rows first: columns right, up, back (the camera looks down -Z) and
    /// the eye.
    pub c2w: [[f32; 4]; 4],
    /// Near plane distance.
    pub near: f32,
    /// Far plane distance.
    pub far: f32,
}

/// The camera to world matrix of a camera at `eye` looking at `target` with `up`.
pub fn c2w_from_look_at(eye: Vec3, target: Vec3, up: Vec3) -> [[f32; 4]; 4] {
    let f = (target - eye).normalize();
    let r = f.cross(up).normalize();
    let u = r.cross(f);
    [
        [r.x, u.x, -f.x, eye.x],
        [r.y, u.y, -f.y, eye.y],
        [r.z, u.z, -f.z, eye.z],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// The camera a `transform_matrix` describes: eye at its translation, looking down its -Z
/// column (target = eye - Z), up its Y column.
pub fn camera_from_c2w(c2w: &[[f32; 4]; 4], fov_y: f32, near: f32, far: f32) -> Camera {
    let column = |j: usize| Vec3::new(c2w[0][j], c2w[1][j], c2w[2][j]);
    let eye = column(3);
    Camera {
        eye,
        target: eye - column(2),
        up: column(1),
        projection: Projection::Perspective { fov_y },
        near,
        far,
    }
}

/// The framing's lights for the camera `c2w`: fixed relative to the camera's own axes.
pub fn lights_for(c2w: &[[f32; 4]; 4]) -> Vec<Light> {
    let column = |j: usize| Vec3::new(c2w[0][j], c2w[1][j], c2w[2][j]);
    framing::lights(column(2), column(1))
}

/// The focal length in pixels of a vertical field of view `fov_y` (degrees) over `height`.
pub fn focal_length(fov_y: f32, height: u32) -> f64 {
    0.5 * height as f64 / (0.5 * (fov_y as f64).to_radians()).tan()
}

/// Reads a cameras file: `frames[].transform_matrix` (4x4, camera to world, OpenGL axes) with
/// optional `near` and `far` (otherwise the framing's planes for the camera's distance), and
/// a field of view from `fl_y` with `h`, or `camera_angle_y`, or `camera_angle_x` with `w` and
/// `h` (radians); without one, the framing's 35 degrees.
fn read_cameras(path: &Path) -> Result<Views, String> {
    let at = path.display();
    let text = std::fs::read_to_string(path).map_err(|e| format!("{at}: {e}"))?;
    let json: Value =
        serde_json::from_str(&text).map_err(|e| format!("{at}: not valid JSON: {e}"))?;
    let frames = json
        .get("frames")
        .and_then(Value::as_array)
        .ok_or_else(|| format!("{at}: expected an object with a \"frames\" list"))?;
    if frames.is_empty() || frames.len() > MAX_VIEWS {
        return Err(format!(
            "{at}: \"frames\" must have 1..={MAX_VIEWS} cameras, has {}",
            frames.len()
        ));
    }
    let mut matrices = Vec::with_capacity(frames.len());
    for (i, f) in frames.iter().enumerate() {
        let bad = || {
            format!(
                "{at}: frames[{i}].transform_matrix must be 4 rows of 4 finite numbers, the last [0, 0, 0, 1]"
            )
        };
        let rows = f
            .get("transform_matrix")
            .and_then(Value::as_array)
            .filter(|r| r.len() == 4)
            .ok_or_else(bad)?;
        let mut m = [[0f32; 4]; 4];
        for (r, row) in rows.iter().enumerate() {
            let row = row.as_array().filter(|r| r.len() == 4).ok_or_else(bad)?;
            for (c, v) in row.iter().enumerate() {
                m[r][c] = v
                    .as_f64()
                    .map(|v| v as f32)
                    .filter(|v| v.is_finite())
                    .ok_or_else(bad)?;
            }
        }
        if m[3] != [0.0, 0.0, 0.0, 1.0] {
            return Err(bad());
        }
        let column = |j: usize| Vec3::new(m[0][j], m[1][j], m[2][j]);
        if column(2).length() < 1e-6 || column(1).cross(column(2)).length() < 1e-6 {
            return Err(format!(
                "{at}: frames[{i}].transform_matrix: its Y and Z columns must be non-zero and not parallel"
            ));
        }
        let plane = |k: &str| f.get(k).and_then(Value::as_f64).map(|v| v as f32);
        let planes = match (plane("near"), plane("far")) {
            (Some(n), Some(f)) if n > 0.0 && f > n && f.is_finite() => Some((n, f)),
            (None, None) => None,
            _ => {
                return Err(format!(
                    "{at}: frames[{i}]: \"near\" and \"far\" must be given together, 0 < near < far"
                ));
            }
        };
        matrices.push((m, planes));
    }
    let number = |k: &str| json.get(k).and_then(Value::as_f64);
    let fov_y = if let (Some(fl), Some(h)) = (number("fl_y"), number("h")) {
        Some(2.0 * (0.5 * h / fl).atan())
    } else if let Some(a) = number("camera_angle_y") {
        Some(a)
    } else if let (Some(a), Some(w), Some(h)) = (number("camera_angle_x"), number("w"), number("h"))
    {
        Some(2.0 * ((0.5 * a).tan() * h / w).atan())
    } else {
        None
    };
    let fov_y = match fov_y.map(|r| r.to_degrees() as f32) {
        Some(f) if !(f.is_finite() && f > 0.0 && f < 180.0) => {
            return Err(format!(
                "{at}: the field of view must be in (0, 180) degrees, got {f}"
            ));
        }
        other => other,
    };
    Ok(Views::Cameras {
        frames: matrices,
        fov_y,
    })
}

/// The view's own scene pieces: the camera and the lights.
pub fn camera_and_lights(view: &ViewCamera, fov_y: f32) -> (Camera, Vec<Light>) {
    (
        camera_from_c2w(&view.c2w, fov_y, view.near, view.far),
        lights_for(&view.c2w),
    )
}
