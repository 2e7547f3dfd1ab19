//! Measurements on rendered frames, shared by the figures (for their plots and overlays) and by
//! the tests (to check that each figure shows what its slide is about).

use super::draw::Projector;
use litpipe::glam::{Mat4, Vec2, Vec3};
use litpipe::lighting::{EyeLight, LightingModel, illuminate};
use litpipe::{Frame, Mesh, Scene};

/// Value `i` of an RGB `f32` plane.
pub fn rgb_at(plane: &[f32], i: usize) -> Vec3 {
    Vec3::new(plane[3 * i], plane[3 * i + 1], plane[3 * i + 2])
}

/// The mean of the three channels, the gallery's measure of brightness.
pub fn gray(c: Vec3) -> f32 {
    (c.x + c.y + c.z) / 3.0
}

/// The unclamped brightness of every pixel (the frame must have its linear plane).
pub fn brightness(frame: &Frame) -> Vec<f32> {
    let linear = frame
        .linear
        .as_ref()
        .expect("rendered with the linear plane");
    (0..(frame.width * frame.height) as usize)
        .map(|i| gray(rgb_at(linear, i)))
        .collect()
}

/// Which pixels a surface covers (the frame must have its depth plane, or else its position
/// plane).
pub fn covered(frame: &Frame) -> Vec<bool> {
    if let Some(depth) = &frame.depth {
        depth.iter().map(|&d| d < 1.0).collect()
    } else {
        let p = frame
            .position
            .as_ref()
            .expect("rendered with depth or position");
        p.chunks_exact(3).map(|c| c != [0.0; 3]).collect()
    }
}

/// The bounding sphere of object `k` in world space: (centre, radius).
pub fn object_sphere(scene: &Scene, k: usize) -> (Vec3, f32) {
    let o = &scene.objects[k];
    let m = o.transform.world_from_model();
    let points: Vec<Vec3> = o
        .mesh
        .positions()
        .iter()
        .map(|&p| m.transform_point3(p))
        .collect();
    let (lo, hi) = points
        .iter()
        .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), &p| {
            (lo.min(p), hi.max(p))
        });
    let centre = 0.5 * (lo + hi);
    let radius = points
        .iter()
        .map(|p| p.distance(centre))
        .fold(0.0, f32::max);
    (centre, radius)
}

/// The pixels within `fraction` of the projected radius of object `k`'s bounding sphere
/// around its projected centre (a disc for the gallery's spheres).
pub fn object_disc(scene: &Scene, k: usize, fraction: f32) -> Vec<usize> {
    let p = Projector::new(scene);
    let (centre, radius) = object_sphere(scene, k);
    let right = p.eye_from_world.inverse().transform_vector3(Vec3::X);
    let (Some(c), Some(e)) = (
        p.world_to_pixel(centre),
        p.world_to_pixel(centre + radius * right),
    ) else {
        return Vec::new();
    };
    let r = fraction * c.distance(e);
    let (w, h) = (scene.render.width as usize, scene.render.height as usize);
    let mut out = Vec::new();
    for y in 0..h {
        for x in 0..w {
            if Vec2::new(x as f32 + 0.5, y as f32 + 0.5).distance(c) <= r {
                out.push(y * w + x);
            }
        }
    }
    out
}

/// The mean and the maximum of `values` over `pixels`.
#[cfg(test)]
pub fn mean_max(values: &[f32], pixels: &[usize]) -> (f32, f32) {
    let sum: f32 = pixels.iter().map(|&i| values[i]).sum();
    let max = pixels.iter().map(|&i| values[i]).fold(f32::MIN, f32::max);
    (sum / pixels.len().max(1) as f32, max)
}

/// Row `y` of a one-value-per-pixel image.
pub fn scanline(values: &[f32], width: u32, y: u32) -> Vec<f32> {
    values[(y * width) as usize..((y + 1) * width) as usize].to_vec()
}

/// `v[i + 1] - v[i]`.
pub fn differences(v: &[f32]) -> Vec<f32> {
    v.windows(2).map(|w| w[1] - w[0]).collect()
}

/// The world-from-eye matrix of a scene's camera.
pub fn world_from_eye(scene: &Scene) -> Mat4 {
    scene.camera.eye_from_world().inverse()
}

/// Shades the surface seen in `seen` (rendered from `seen_scene`'s camera with the position
/// and normal planes) with `scene`'s material of object 0, lights and camera as the viewer: the
/// image the illumination equation gives for the eye of `scene`, seen from another camera.
/// Pixels that show nothing get `scene`'s background.
pub fn shade_for_viewer(scene: &Scene, seen_scene: &Scene, seen: &Frame) -> Vec<Vec3> {
    let eye_from_world = scene.camera.eye_from_world();
    let to_viewer = eye_from_world * world_from_eye(seen_scene);
    let lights: Vec<EyeLight> = scene
        .lights
        .iter()
        .map(|l| EyeLight::from_world(l, &eye_from_world))
        .collect();
    let model = LightingModel {
        specular: scene.render.specular,
        viewer: scene.render.viewer,
        attenuate_specular: scene.render.attenuate_specular,
    };
    let material = scene.objects[0].material;
    let positions = seen.position.as_ref().expect("rendered with positions");
    let normals = seen.normal.as_ref().expect("rendered with normals");
    let mask = covered(seen);
    (0..mask.len())
        .map(|i| {
            if !mask[i] {
                return scene.render.background;
            }
            let p = to_viewer.transform_point3(rgb_at(positions, i));
            let n = to_viewer
                .transform_vector3(rgb_at(normals, i))
                .normalize_or_zero();
            illuminate(p, n, &material, scene.ambient, &lights, &model)
        })
        .collect()
}

/// Splits every triangle into four, `levels` times; normals (if any) are interpolated and
/// renormalised. The surface is the same, only its triangles are smaller.
pub fn subdivide(mesh: &Mesh, levels: u32) -> Mesh {
    let mut positions = mesh.positions().to_vec();
    let mut normals = mesh.normals().to_vec();
    let mut triangles = mesh.triangles().to_vec();
    for _ in 0..levels {
        let mut midpoint = std::collections::HashMap::new();
        let mut mid = |a: u32, b: u32, positions: &mut Vec<Vec3>, normals: &mut Vec<Vec3>| {
            *midpoint.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let (pa, pb) = (positions[a as usize], positions[b as usize]);
                positions.push(0.5 * (pa + pb));
                if !normals.is_empty() {
                    let n = (normals[a as usize] + normals[b as usize]).normalize_or_zero();
                    normals.push(n);
                }
                positions.len() as u32 - 1
            })
        };
        let mut next = Vec::with_capacity(4 * triangles.len());
        for &[a, b, c] in &triangles {
            let ab = mid(a, b, &mut positions, &mut normals);
            let bc = mid(b, c, &mut positions, &mut normals);
            let ca = mid(c, a, &mut positions, &mut normals);
            next.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
        }
        triangles = next;
    }
    Mesh::with_normals(positions, normals, triangles).expect("a subdivision is a valid mesh")
}

/// The angle in degrees between the shading normal of each pixel of `frame` (rendered with the
/// normal and position planes) and the true normal `truth(model-space point)` of object 0 (in
/// its model space); `None` where nothing is seen.
pub fn normal_error(
    scene: &Scene,
    frame: &Frame,
    truth: impl Fn(Vec3) -> Vec3,
) -> Vec<Option<f32>> {
    let world_from_model = scene.objects[0].transform.world_from_model();
    let model_from_eye = world_from_model.inverse() * world_from_eye(scene);
    // Normals go from model to eye space by the inverse transpose.
    let eye_from_model_normal = model_from_eye.transpose();
    let positions = frame.position.as_ref().expect("rendered with positions");
    let normals = frame.normal.as_ref().expect("rendered with normals");
    covered(frame)
        .iter()
        .enumerate()
        .map(|(i, &seen)| {
            seen.then(|| {
                let p = model_from_eye.transform_point3(rgb_at(positions, i));
                let t = eye_from_model_normal
                    .transform_vector3(truth(p))
                    .normalize_or_zero();
                let n = rgb_at(normals, i).normalize_or_zero();
                n.dot(t).clamp(-1.0, 1.0).acos().to_degrees()
            })
        })
        .collect()
}
