//! The session behind the page, natively: parameters, views, objects and the C ABI.

use litpipe_wasm::meshes::{ObjectKind, parse_obj, t_junction};
use litpipe_wasm::{Params, Session, View};

fn session(params: &str) -> Session {
    let mut s = Session::new().expect("a renderer");
    s.params.apply("width=64;height=64").unwrap();
    s.params.apply(params).unwrap();
    s
}

fn render(params: &str) -> Vec<u8> {
    let mut s = session(params);
    s.render().unwrap();
    assert_eq!(s.size(), (64, 64));
    s.rgba().to_vec()
}

fn covered(rgba: &[u8]) -> usize {
    let bg = [rgba[0], rgba[1], rgba[2]];
    rgba.chunks_exact(4).filter(|p| p[..3] != bg).count()
}

#[test]
fn parameters_parse_and_reject_bad_values() {
    let mut p = Params::default();
    p.apply("shading=gouraud; ks=0.25\nlight=1,2,3;view=specular;object=torus")
        .unwrap();
    assert_eq!(p.ks, 0.25);
    assert_eq!(p.light.to_array(), [1.0, 2.0, 3.0]);
    assert_eq!(p.view, View::Specular);
    assert_eq!(p.object, ObjectKind::Torus);
    for (bad, message) in [
        (
            "shading=toon",
            "shading must be one of flat, gouraud, phong",
        ),
        ("ks=-1", "ks must be from 0 to 10"),
        ("ks=abc", "ks must be a number"),
        ("attenuation=0,0,0", "must not all be 0"),
        ("light=1,2", "three numbers"),
        ("colour=1,1,1", "unknown parameter \"colour\""),
        ("width", "is not key=value"),
        ("pitch=95", "pitch must be from -89 to 89"),
        ("samples=3", "samples must be one of 1, 2, 4, 8, 16"),
    ] {
        let err = Params::default().apply(bad).unwrap_err();
        assert!(err.contains(message), "{bad}: {err}");
    }
}

#[test]
fn samples_anti_alias_the_silhouette_only() {
    // With 4 samples a pixel the object's interior is the single-sample image exactly (a
    // pixel one triangle covers whole is shaded once, at its centre); the pixels that change
    // lie on edges, where the colour is between the surface's and the background's. The
    // plane's two triangles face the camera, so its only edges are the silhouette and the
    // diagonal between them.
    let params = "object=plane;yaw=10;pitch=30";
    let one = render(params);
    let four = render(&format!("{params};samples=4"));
    let (bg, changed) = ([one[0], one[1], one[2]], one.chunks(4).zip(four.chunks(4)));
    let mut edge = 0;
    for (i, (a, b)) in changed.enumerate() {
        if a != b {
            edge += 1;
            // An edge pixel next to a pixel of another kind (background or surface).
            let (x, y) = (i % 64, i / 64);
            let near_bg = [(0i32, 1i32), (0, -1), (1, 0), (-1, 0), (1, 1), (-1, -1)]
                .iter()
                .any(|&(dx, dy)| {
                    let (u, v) = (x as i32 + dx, y as i32 + dy);
                    (0..64).contains(&u)
                        && (0..64).contains(&v)
                        && one[4 * (v as usize * 64 + u as usize)..][..3] == bg
                });
            // Inside, only the diagonal's pixels are mixed: two triangles of one flat surface
            // shaded almost alike, so their average is within a level of either.
            let close = a[..3].iter().zip(&b[..3]).all(|(p, q)| p.abs_diff(*q) <= 1);
            assert!(
                near_bg || close,
                "pixel ({x}, {y}) changed inside the plane: {a:?} -> {b:?}"
            );
        }
    }
    assert!(edge > 20, "{edge} edge pixels anti-aliased");
    assert!(
        covered(&four) >= covered(&one),
        "samples only add partial coverage"
    );
}

#[test]
fn every_object_renders() {
    for (name, kind) in ObjectKind::ALL {
        if kind == ObjectKind::Obj {
            continue;
        }
        let rgba = render(&format!("object={name}"));
        assert!(
            covered(&rgba) > 300,
            "{name} covers {} pixels",
            covered(&rgba)
        );
    }
}

#[test]
fn ambient_diffuse_and_specular_add_up_to_the_image() {
    for shading in ["flat", "gouraud", "phong"] {
        let base = format!("shading={shading};light2=1");
        let color = render(&format!("{base};view=color"));
        let terms: Vec<Vec<u8>> = ["ambient", "diffuse", "specular"]
            .iter()
            .map(|v| render(&format!("{base};view={v}")))
            .collect();
        let bg = [color[0], color[1], color[2]];
        let mut checked = 0;
        for (i, px) in color.chunks_exact(4).enumerate() {
            if px[..3] == bg {
                continue;
            }
            for c in 0..3 {
                let sum: u32 = terms.iter().map(|t| u32::from(t[4 * i + c])).sum();
                if px[c] < 250 && sum < 250 {
                    // Each term is rounded to a byte on its own.
                    assert!(sum.abs_diff(u32::from(px[c])) <= 2, "{shading}: pixel {i}");
                    checked += 1;
                }
            }
        }
        assert!(checked > 1000, "{shading}: {checked} channels compared");
    }
}

#[test]
fn gouraud_misses_a_highlight_inside_a_face() {
    let preset = "object=sphere_coarse;ks=0.9;n=200;yaw=5;pitch=0;distance=4.2;\
                  light=1.2679,0,2.7189;width=128;height=128";
    let peak = |shading: &str| {
        let mut s = session(&format!("{preset};shading={shading}"));
        s.render().unwrap();
        s.rgba().chunks_exact(4).map(|p| p[1]).max().unwrap()
    };
    let (gouraud, phong) = (peak("gouraud"), peak("phong"));
    assert!(phong > gouraud + 60, "gouraud {gouraud}, phong {phong}");
}

#[test]
fn normal_depth_and_checker_views_differ_from_the_image() {
    let color = render("view=color");
    for view in ["normal", "depth", "checker"] {
        let other = render(&format!("view={view}"));
        assert_eq!(
            covered(&other),
            covered(&color),
            "{view} covers the same pixels"
        );
        assert_ne!(other, color, "{view}");
    }
}

#[test]
fn screen_space_interpolation_bends_the_checker() {
    let plane = "object=plane;view=checker;pitch=16;yaw=30;distance=2.1";
    let perspective = render(&format!("{plane};interpolation=perspective"));
    let screen = render(&format!("{plane};interpolation=screen"));
    let differing = perspective
        .chunks_exact(4)
        .zip(screen.chunks_exact(4))
        .filter(|(a, b)| a != b)
        .count();
    assert!(differing > 100, "{differing} pixels differ");
}

#[test]
fn the_t_junction_patch_has_t_vertices_on_lower_edges() {
    let mesh = t_junction();
    let p = mesh.positions();
    // A T-vertex: used by upper triangles, on the segment between two lower-row vertices, and
    // a vertex of no triangle that has a corner at y = -1.
    let lower: Vec<[u32; 3]> = mesh
        .triangles()
        .iter()
        .copied()
        .filter(|t| t.iter().any(|&i| p[i as usize].y == -1.0))
        .collect();
    let t_vertices = (0..p.len() as u32)
        .filter(|&v| p[v as usize].y == 0.0)
        .filter(|&v| !lower.iter().any(|t| t.contains(&v)))
        .count();
    assert_eq!(t_vertices, 4);
    assert!(mesh.has_normals());
}

#[test]
fn obj_files_load_and_bad_ones_are_errors() {
    let quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
    assert_eq!(parse_obj(quad).unwrap().triangles().len(), 2);
    assert!(parse_obj("v 0 0 0\n").unwrap_err().contains("no faces"));
    assert!(parse_obj("v 0 0 0\nf 1 2 9\n").is_err());

    let mut s = session("object=obj");
    assert!(s.render().unwrap_err().contains("no OBJ file"));
    s.load_obj(quad).unwrap();
    s.params.apply("yaw=0;pitch=0").unwrap();
    s.render().unwrap();
    assert!(covered(s.rgba()) > 500);
}

#[test]
fn the_c_abi_round_trips() {
    use litpipe_wasm::*;
    let text = |s: &str| {
        let p = lp_alloc(s.len());
        // Safety: p has s.len() writable bytes.
        unsafe { std::ptr::copy_nonoverlapping(s.as_ptr(), p, s.len()) };
        p
    };
    // Safety: every pointer comes from the functions above and lives until freed.
    unsafe {
        let s = lp_session_new();
        assert!(!s.is_null());
        assert_eq!(lp_width(s), 0);
        let good = "width=32;height=16;object=cube";
        let p = text(good);
        assert_eq!(lp_set(s, p, good.len()), 0);
        lp_free(p, good.len());
        assert_eq!(lp_render(s), 0);
        assert_eq!((lp_width(s), lp_height(s), lp_triangles(s)), (32, 16, 12));
        let pixels = std::slice::from_raw_parts(lp_pixels(s), 4 * 32 * 16);
        assert!(pixels.chunks_exact(4).all(|p| p[3] == 255));

        let bad = "ks=oops";
        let p = text(bad);
        assert_eq!(lp_set(s, p, bad.len()), -1);
        lp_free(p, bad.len());
        let error = std::slice::from_raw_parts(lp_error_ptr(s), lp_error_len(s));
        assert_eq!(
            std::str::from_utf8(error).unwrap(),
            "ks must be a number, not \"oops\""
        );

        let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        let p = text(obj);
        assert_eq!(lp_load_obj(s, p, obj.len()), 0);
        lp_free(p, obj.len());
        assert_eq!(lp_render(s), 0);
        assert_eq!(lp_triangles(s), 1);
        lp_session_free(s);
    }
}

/// A binary STL of a tetrahedron (each facet's corners counter-clockwise from outside).
fn tetrahedron_stl() -> Vec<u8> {
    let p = [
        [1.0f32, 1.0, 1.0],
        [1.0, -1.0, -1.0],
        [-1.0, 1.0, -1.0],
        [-1.0, -1.0, 1.0],
    ];
    let faces = [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]];
    let mut bytes = vec![0u8; 80];
    bytes.extend_from_slice(&(faces.len() as u32).to_le_bytes());
    for f in faces {
        bytes.extend_from_slice(&[0u8; 12]);
        for v in f {
            for x in p[v] {
                bytes.extend_from_slice(&x.to_le_bytes());
            }
        }
        bytes.extend_from_slice(&[0u8; 2]);
    }
    bytes
}

#[test]
fn mesh_files_of_every_format_load_by_their_name() {
    use litpipe_wasm::meshes::read_mesh;
    let stl = read_mesh("tetra.STL", &tetrahedron_stl()).unwrap();
    assert_eq!((stl.positions().len(), stl.triangles().len()), (4, 4));
    let ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
               property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n\
               element face 1\nproperty list uchar int vertex_indices\nend_header\n\
               0 0 0 255 0 0\n1 0 0 0 255 0\n0 1 0 0 0 255\n3 0 1 2\n";
    let ply = read_mesh("tri.ply", ply.as_bytes()).unwrap();
    assert_eq!(ply.triangles().len(), 1);
    assert_eq!(ply.colors()[1], litpipe::glam::Vec3::new(0.0, 1.0, 0.0));
    let obj = read_mesh(
        "quad.obj",
        b"mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n",
    );
    assert_eq!(obj.unwrap().triangles().len(), 1);

    // A glTF whose buffer is a separate file: the page has only the dropped file.
    let gltf = r#"{"asset":{"version":"2.0"},"buffers":[{"uri":"data.bin","byteLength":36}],
        "bufferViews":[{"buffer":0,"byteLength":36}],
        "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3",
                      "min":[0,0,0],"max":[1,1,0]}],
        "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
        "nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0}"#;
    let e = read_mesh("tri.gltf", gltf.as_bytes()).unwrap_err();
    assert!(e.contains("tri.gltf") && e.contains("data.bin"), "{e}");
    let e = read_mesh("model.fbx", b"").unwrap_err();
    assert!(e.contains("model.fbx") && e.contains(".glb"), "{e}");
    assert!(
        read_mesh("bad.stl", &[0u8; 90])
            .unwrap_err()
            .contains("bad.stl")
    );

    let mut s = session("yaw=0;pitch=0");
    s.load_mesh("tetra.stl", &tetrahedron_stl()).unwrap();
    assert_eq!(s.params.object, ObjectKind::Obj);
    s.render().unwrap();
    assert_eq!(s.triangles(), 4);
    assert!(covered(s.rgba()) > 300);
    // A failed load keeps the mesh that was loaded.
    assert!(s.load_mesh("x.gltf", gltf.as_bytes()).is_err());
    s.render().unwrap();
    assert_eq!(s.triangles(), 4);
}

#[test]
fn the_c_abi_loads_mesh_bytes() {
    use litpipe_wasm::*;
    let copy = |b: &[u8]| {
        let p = lp_alloc(b.len());
        // Safety: p has b.len() writable bytes.
        unsafe { std::ptr::copy_nonoverlapping(b.as_ptr(), p, b.len()) };
        p
    };
    let stl = tetrahedron_stl();
    // Safety: every pointer comes from the functions above and lives until freed.
    unsafe {
        let s = lp_session_new();
        let (name, bytes) = (copy(b"t.stl"), copy(&stl));
        assert_eq!(lp_load_mesh(s, name, 5, bytes, stl.len()), 0);
        assert_eq!(lp_render(s), 0);
        assert_eq!(lp_triangles(s), 4);
        lp_free(name, 5);
        lp_free(bytes, stl.len());
        let name = copy(b"t.ply");
        assert_eq!(lp_load_mesh(s, name, 5, std::ptr::null(), 0), -1);
        lp_free(name, 5);
        let error = std::slice::from_raw_parts(lp_error_ptr(s), lp_error_len(s));
        assert!(std::str::from_utf8(error).unwrap().starts_with("t.ply"));
        lp_session_free(s);
    }
}

/// The normal, depth and checker views against the formulas the session documents, computed
/// here from the renderer's own output planes for the session's scene (not from the view code):
/// normal `round(255 (N + 1) / 2)`; depth `round(255 (1 - 0.85 (d - lo) / (hi - lo)))` over the
/// covered pixels' depths `lo..hi`; checker the linear colour times 1 or 0.35 by the parity of
/// the cell `floor(4 p + 1/2)` of the world-space surface point `p`, then encoded. Uncovered
/// pixels keep the colour image's background.
#[test]
fn normal_depth_and_checker_views_follow_their_formulas() {
    use litpipe::glam::{Vec3, Vec4Swizzles};
    use litpipe::pipeline::output::encode;
    use litpipe::{Outputs, Renderer};
    let preset = "object=torus;yaw=30;pitch=20;width=96;height=80";
    let views = |view: &str| {
        let mut s = session(&format!("{preset};view={view}"));
        s.render().unwrap();
        (s.rgba().to_vec(), s.scene().unwrap())
    };
    let (color, scene) = views("color");
    let outputs = Outputs {
        normal: true,
        depth: true,
        position: true,
        linear: true,
        ..Outputs::default()
    };
    let frame = Renderer::new(1)
        .unwrap()
        .render_with(&scene, outputs)
        .unwrap();
    let (normal, depth) = (frame.normal.unwrap(), frame.depth.unwrap());
    let (position, linear) = (frame.position.unwrap(), frame.linear.unwrap());
    let n = (frame.width * frame.height) as usize;
    let drawn: Vec<usize> = (0..n).filter(|&i| depth[i] < 1.0).collect();
    assert!(drawn.len() > 1500, "{} pixels drawn", drawn.len());
    let lo = drawn
        .iter()
        .map(|&i| depth[i])
        .fold(f32::INFINITY, f32::min);
    let hi = drawn
        .iter()
        .map(|&i| depth[i])
        .fold(f32::NEG_INFINITY, f32::max);
    let world_from_eye = scene.camera.eye_from_world().inverse();
    let v3 = |plane: &[f32], i: usize| Vec3::from_slice(&plane[3 * i..3 * i + 3]);
    let (mut dark, mut bright) = (0, 0);
    for view in ["normal", "depth", "checker"] {
        let (rgba, _) = views(view);
        for i in 0..n {
            let got = [rgba[4 * i], rgba[4 * i + 1], rgba[4 * i + 2]];
            let expected = if depth[i] >= 1.0 {
                [color[4 * i], color[4 * i + 1], color[4 * i + 2]]
            } else {
                match view {
                    "normal" => v3(&normal, i)
                        .to_array()
                        .map(|c| (255.0 * ((c + 1.0) / 2.0).clamp(0.0, 1.0)).round() as u8),
                    "depth" => {
                        [(255.0 * (1.0 - 0.85 * (depth[i] - lo) / (hi - lo))).round() as u8; 3]
                    }
                    _ => {
                        let p = (world_from_eye * v3(&position, i).extend(1.0)).xyz();
                        let cell = (4.0 * p + 0.5).floor();
                        let odd = (cell.x + cell.y + cell.z).rem_euclid(2.0) == 1.0;
                        if odd {
                            dark += 1
                        } else {
                            bright += 1
                        }
                        let factor = if odd { 0.35 } else { 1.0 };
                        encode(factor * v3(&linear, i), scene.render.encoding)
                    }
                }
            };
            assert_eq!(got, expected, "{view} view, pixel {i}");
        }
    }
    // The checker has cells of both kinds on the torus.
    assert!(
        dark > 200 && bright > 200,
        "{dark} dark, {bright} bright pixels"
    );
    // The nearest pixel is white, the farthest 15% grey (round(255 * 0.15) = 38).
    let (rgba, _) = views("depth");
    let greys: Vec<u8> = drawn.iter().map(|&i| rgba[4 * i]).collect();
    assert_eq!(greys.iter().max(), Some(&255));
    assert_eq!(greys.iter().min(), Some(&38));
}
