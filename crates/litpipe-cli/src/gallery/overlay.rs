//! Overlays drawn over rendered images: wireframes, face and vertex normals, markers. Each
//! projects world-space geometry with the scene's camera and draws only what the frame's depth
//! plane shows is visible.

use super::draw::{Canvas, Projector, Rgb, world_arrow};
use litpipe::glam::Vec3;
use litpipe::normals::face_normal;
use litpipe::{Frame, Mesh, Scene};

/// Depth slack for "on the visible surface", in window depth.
const DEPTH_SLACK: f32 = 2e-3;

/// Whether world point `p` is on the surface the frame shows (not hidden behind it).
pub fn visible(projector: &Projector, frame: &Frame, p: Vec3) -> bool {
    let depth = frame.depth.as_ref().expect("rendered with depth");
    let Some((px, z)) = projector.eye_to_pixel(projector.eye_from_world.transform_point3(p)) else {
        return false;
    };
    let (x, y) = (px.x.floor(), px.y.floor());
    if x < 0.0 || y < 0.0 || x >= frame.width as f32 || y >= frame.height as f32 {
        return false;
    }
    // The nearest depth around the pixel, so points on silhouettes and edges count.
    let mut nearest = f32::INFINITY;
    for dy in -1i64..=1 {
        for dx in -1i64..=1 {
            let (xx, yy) = (x as i64 + dx, y as i64 + dy);
            if xx >= 0 && yy >= 0 && xx < frame.width as i64 && yy < frame.height as i64 {
                nearest = nearest.min(depth[(yy * frame.width as i64 + xx) as usize]);
            }
        }
    }
    z <= nearest + DEPTH_SLACK
}

/// Object `k`'s mesh in world space: positions, and normals by the inverse transpose.
pub fn world_mesh(scene: &Scene, k: usize) -> Mesh {
    let o = &scene.objects[k];
    let m = o.transform.world_from_model();
    let nm = m.inverse().transpose();
    let positions = o.mesh.positions().iter().map(|&p| m.transform_point3(p));
    let normals = o
        .mesh
        .normals()
        .iter()
        .map(|&n| nm.transform_vector3(n).normalize_or_zero());
    Mesh::with_normals(
        positions.collect(),
        normals.collect(),
        o.mesh.triangles().to_vec(),
    )
    .expect("a transformed mesh is valid")
}

fn faces_eye(scene: &Scene, p: Vec3, n: Vec3) -> bool {
    n.dot(scene.camera.eye - p) > 0.0
}

/// The visible edges of front-facing triangles of `mesh` (world space).
pub fn wireframe(
    canvas: &mut Canvas,
    scene: &Scene,
    frame: &Frame,
    mesh: &Mesh,
    width: f32,
    color: Rgb,
) {
    let projector = Projector::new(scene);
    let mut done = std::collections::HashSet::new();
    for (t, tri) in mesh.triangles().iter().enumerate() {
        let c = mesh.corners(t);
        if !faces_eye(scene, (c[0] + c[1] + c[2]) / 3.0, face_normal(c)) {
            continue;
        }
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            if !done.insert((a.min(b), a.max(b))) {
                continue;
            }
            let (pa, pb) = (c[k], c[(k + 1) % 3]);
            if !visible(&projector, frame, 0.5 * (pa + pb)) {
                continue;
            }
            if let (Some(qa), Some(qb)) =
                (projector.world_to_pixel(pa), projector.world_to_pixel(pb))
            {
                canvas.line(qa, qb, width, color);
            }
        }
    }
}

/// An arrow along the face normal at the centroid of every visible front-facing triangle.
pub fn face_normals(
    canvas: &mut Canvas,
    scene: &Scene,
    frame: &Frame,
    mesh: &Mesh,
    length: f32,
    width: f32,
    color: Rgb,
) {
    let projector = Projector::new(scene);
    for t in 0..mesh.triangles().len() {
        let c = mesh.corners(t);
        let (p, n) = ((c[0] + c[1] + c[2]) / 3.0, face_normal(c));
        if faces_eye(scene, p, n) && visible(&projector, frame, p) {
            world_arrow(canvas, &projector, p, n, length, width, color);
        }
    }
}

/// An arrow along the vertex normal at every visible vertex whose normal faces the eye.
pub fn vertex_normals(
    canvas: &mut Canvas,
    scene: &Scene,
    frame: &Frame,
    mesh: &Mesh,
    length: f32,
    width: f32,
    color: Rgb,
) {
    let projector = Projector::new(scene);
    for (&p, &n) in mesh.positions().iter().zip(mesh.normals()) {
        if faces_eye(scene, p, n) && visible(&projector, frame, p) {
            world_arrow(canvas, &projector, p, n, length, width, color);
        }
    }
}

/// Small ticks at the left and right ends of image row `y`, marking a scanline.
pub fn row_ticks(canvas: &mut Canvas, y: u32, length: f32, width: f32, color: Rgb) {
    let yc = y as f32 + 0.5;
    let w = canvas.width as f32;
    let (a, b) = (
        litpipe::glam::Vec2::new(0.0, yc),
        litpipe::glam::Vec2::new(length, yc),
    );
    canvas.line(a, b, width, color);
    let (a, b) = (
        litpipe::glam::Vec2::new(w - length, yc),
        litpipe::glam::Vec2::new(w, yc),
    );
    canvas.line(a, b, width, color);
}
