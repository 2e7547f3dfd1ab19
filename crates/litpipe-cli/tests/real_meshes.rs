//! Every real mesh file of the shared sample collection (`../shared/data/real-meshes`, read in
//! place) renders in the quick look: the triangle count its manifest gives, framed in the
//! middle of the image, and the same image from each encoding of the same mesh. And one mesh
//! written as OBJ, PLY, STL and GLB renders the same image from each.
//!
//! `LITPIPE_SAVE_DIR=DIR cargo test -p litpipe-cli --test real_meshes` also writes the images
//! there, to look at.

use litpipe::{RenderSettings, Renderer};
use litpipe_io::framing::View;
use litpipe_io::mesh_file::{self, Format, MeshFile, NoFiles};
use std::path::{Path, PathBuf};

fn real(name: &str) -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/real-meshes"
    ))
    .join(name)
}

fn settings() -> RenderSettings {
    RenderSettings {
        width: 200,
        height: 150,
        ..RenderSettings::default()
    }
}

/// The quick look of `file`, as RGB bytes.
fn quick_look(file: &MeshFile, name: &str) -> Vec<u8> {
    let scene = litpipe_io::quick_look(file, settings(), View::default());
    let frame = Renderer::new(2).unwrap().render(&scene).unwrap();
    if let Ok(dir) = std::env::var("LITPIPE_SAVE_DIR") {
        let out = Path::new(&dir).join(format!("{}.png", name.replace('/', "_")));
        litpipe_io::image::write_png(&out, frame.width, frame.height, &frame.color).unwrap();
    }
    frame.color
}

/// The covered fraction of the image and the centre of the covered pixels' box, in
/// fractions of the image's sides. The quick look's background is black.
fn coverage(rgb: &[u8]) -> (f32, [f32; 2]) {
    let (w, h) = (settings().width as usize, settings().height as usize);
    let (mut n, mut lo, mut hi) = (0, [w, h], [0, 0]);
    for y in 0..h {
        for x in 0..w {
            if rgb[3 * (y * w + x)..3 * (y * w + x) + 3] != [0, 0, 0] {
                n += 1;
                lo = [lo[0].min(x), lo[1].min(y)];
                hi = [hi[0].max(x), hi[1].max(y)];
            }
        }
    }
    let centre = [
        (lo[0] + hi[0]) as f32 / 2.0 / w as f32,
        (lo[1] + hi[1]) as f32 / 2.0 / h as f32,
    ];
    (n as f32 / (w * h) as f32, centre)
}

#[test]
fn every_real_file_renders_framed_with_its_triangle_count() {
    // File, triangles drawn (MANIFEST.md), materials.
    let files = [
        ("gltf/Box.gltf", 12, 1),
        ("gltf/BoxTextured.gltf", 12, 1),
        ("gltf/BoxVertexColors.gltf", 12, 0),
        ("gltf/Duck.gltf", 4212, 1),
        ("gltf/rgb_cube_with_primitives.gltf", 12, 3),
        ("glb/CesiumMilkTruck.glb", 3624, 4),
        ("glb/Duck.glb", 4212, 1),
        ("ply/test_pos_color_ascii.ply", 224, 0),
        ("ply/test_pos_color.ply", 224, 0),
        ("ply/test_pos_color_big_endian.ply", 224, 0),
        ("ply/suzanne.ply", 968, 0),
        ("stl/Spider_ascii.stl", 1368, 0),
        ("stl/Spider_binary.stl", 1368, 0),
        ("obj/fuze/fuze.obj", 1000, 1),
        ("obj/spider/spider.obj", 1368, 5),
        ("derived/test_pos_color_ascii.trimesh_binary_le.ply", 224, 0),
        ("derived/Spider_ascii.trimesh_binary.stl", 1368, 0),
        ("derived/Duck.trimesh.glb", 4212, 1),
    ];
    for (name, triangles, materials) in files {
        let file = mesh_file::load_file(&real(name)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(file.mesh.triangles().len(), triangles, "{name}: triangles");
        assert_eq!(file.materials.len(), materials, "{name}: materials");
        assert!(file.warnings.is_empty(), "{name}: {:?}", file.warnings);
        let (covered, centre) = coverage(&quick_look(&file, name));
        assert!(
            (0.05..0.8).contains(&covered),
            "{name}: {covered} of the image covered"
        );
        for c in centre {
            assert!((c - 0.5).abs() < 0.12, "{name}: centred at {centre:?}");
        }
    }
}

#[test]
fn each_encoding_of_the_same_real_mesh_renders_the_same_image() {
    // The binary PLYs hold the f32 nearest the ASCII file's decimals, which the ASCII reader
    // need not find bit for bit: their images may differ by rounding (1/255 in a few pixels);
    // the others are the same bytes decoded two ways.
    let groups: [(&[&str], usize); 3] = [
        (
            &[
                "ply/test_pos_color_ascii.ply",
                "ply/test_pos_color.ply",
                "ply/test_pos_color_big_endian.ply",
                "derived/test_pos_color_ascii.trimesh_binary_le.ply",
            ],
            10,
        ),
        (&["gltf/Duck.gltf", "glb/Duck.glb"], 0),
        (
            &[
                "stl/Spider_binary.stl",
                "derived/Spider_ascii.trimesh_binary.stl",
            ],
            0,
        ),
    ];
    for (group, tolerated) in groups {
        let images: Vec<Vec<u8>> = group
            .iter()
            .map(|n| quick_look(&mesh_file::load_file(&real(n)).unwrap(), n))
            .collect();
        for (n, image) in group.iter().zip(&images) {
            let differ: Vec<u8> = image
                .iter()
                .zip(&images[0])
                .filter(|(a, b)| a != b)
                .map(|(a, b)| a.abs_diff(*b))
                .collect();
            assert!(
                differ.len() <= tolerated && differ.iter().all(|&d| d <= 1),
                "{n} differs from {} in {} channels",
                group[0],
                differ.len()
            );
        }
    }
}

/// A GLB of `mesh`'s positions and triangles (u32 indices), one node, no material.
fn glb(mesh: &litpipe::Mesh) -> Vec<u8> {
    let mut bin: Vec<u8> = Vec::new();
    for p in mesh.positions() {
        for v in p.to_array() {
            bin.extend_from_slice(&v.to_le_bytes());
        }
    }
    let index_offset = bin.len();
    for t in mesh.triangles() {
        for i in t {
            bin.extend_from_slice(&i.to_le_bytes());
        }
    }
    let (lo, hi) = mesh.bounds().unwrap();
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],
"buffers":[{{"byteLength":{len}}}],
"bufferViews":[{{"buffer":0,"byteLength":{index_offset}}},{{"buffer":0,"byteOffset":{index_offset},"byteLength":{ilen}}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":{nv},"type":"VEC3","min":[{},{},{}],"max":[{},{},{}]}},
{{"bufferView":1,"componentType":5125,"count":{ni},"type":"SCALAR"}}]}}"#,
        lo.x,
        lo.y,
        lo.z,
        hi.x,
        hi.y,
        hi.z,
        len = bin.len(),
        ilen = bin.len() - index_offset,
        nv = mesh.positions().len(),
        ni = 3 * mesh.triangles().len(),
    );
    let mut json = json.into_bytes();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

#[test]
fn one_mesh_as_obj_ply_stl_and_glb_renders_the_same_image() {
    // A welded mesh without normals, its vertices numbered in order of first use (as an STL
    // reader's welding numbers them), so that every reader gives the same mesh.
    let teapot = litpipe::primitives::Primitive::Teapot {
        size: 1.0,
        tessellation: 6,
    }
    .mesh();
    let (p, _, t) = teapot.into_parts();
    let welded = litpipe::Mesh::new(p, t).unwrap();
    let order = welded.submesh(0..welded.triangles().len());
    let encoded = [
        (
            Format::Obj,
            litpipe_io::obj_writer::obj_text(&order, "").into_bytes(),
        ),
        (Format::Ply, litpipe_io::mesh_writer::ply_bytes(&order, "")),
        (Format::Stl, litpipe_io::mesh_writer::stl_bytes(&order, "")),
        (Format::Glb, glb(&order)),
    ];
    let mut images = Vec::new();
    for (format, bytes) in &encoded {
        let name = format!("teapot.{}", format.extension());
        let file = mesh_file::read(*format, Path::new(&name), bytes, &NoFiles)
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            file.mesh.triangles().len(),
            order.triangles().len(),
            "{name}"
        );
        for tri in 0..order.triangles().len() {
            assert_eq!(
                file.mesh.corners(tri),
                order.corners(tri),
                "{name}: triangle {tri}"
            );
        }
        images.push((name.clone(), quick_look(&file, &name)));
    }
    let (covered, _) = coverage(&images[0].1);
    assert!(covered > 0.1, "the teapot is in the image: {covered}");
    for (name, image) in &images {
        assert!(image == &images[0].1, "{name} differs from {}", images[0].0);
    }
}

/// Renders `bytes` written as `name` and returns stderr, checking the failure as a user meets
/// it: exit status 1, one line naming the file, no panic, no output file.
fn render_fails(name: &str, bytes: &[u8]) -> String {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(name), bytes).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_litpipe"))
        .args(["render", name, "-o", "out.png"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(1), "{name}: {stderr}");
    assert_eq!(
        stderr.trim_end().lines().count(),
        1,
        "{name}: one line: {stderr}"
    );
    assert!(
        stderr.starts_with(&format!("litpipe: error: {name}")),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(
        !stderr.chars().any(|c| c.is_control() && c != '\n'),
        "{stderr:?}"
    );
    assert!(!dir.path().join("out.png").exists(), "{name}: no output");
    stderr
}

#[test]
fn bad_mesh_files_fail_with_one_line_naming_the_file_and_place() {
    // A binary STL cut short: its size is neither 84 + 50 n nor text.
    let mut stl = litpipe_io::mesh_writer::stl_bytes(
        &litpipe::primitives::Primitive::Cube { size: 1.0 }.mesh(),
        "",
    );
    stl.truncate(stl.len() - 7);
    render_fails("cut.stl", &stl);
    // A PLY of a few bytes declaring 2^31 vertices fails at once.
    let mut ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 2147483648\n\
property float x\nproperty float y\nproperty float z\nend_header\n"
        .to_vec();
    ply.resize(ply.len() + 16, 0);
    let e = render_fails("bomb.ply", &ply);
    assert!(e.contains("2147483648"), "{e}");
    // A point cloud.
    let cloud = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n\
property float z\nend_header\n0 0 0\n";
    let e = render_fails("cloud.ply", cloud.as_bytes());
    assert!(e.contains("point cloud"), "{e}");
    // glTF: a missing buffer file, a data URI that is not base64, a required extension.
    let gltf = |buffer: &str, extra: &str| {
        format!(
            r#"{{"asset":{{"version":"2.0"}},{extra}"buffers":[{{"byteLength":36,"uri":"{buffer}"}}],
"bufferViews":[{{"buffer":0,"byteLength":36}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],"nodes":[{{"mesh":0}}],"scenes":[{{"nodes":[0]}}]}}"#
        )
    };
    let e = render_fails("missing.gltf", gltf("gone.bin", "").as_bytes());
    assert!(e.contains("gone.bin"), "{e}");
    let e = render_fails(
        "notbase64.gltf",
        gltf("data:application/octet-stream;base64,@@@@", "").as_bytes(),
    );
    assert!(e.contains("base64"), "{e}");
    let draco = r#""extensionsUsed":["KHR_draco_mesh_compression"],"extensionsRequired":["KHR_draco_mesh_compression"],"#;
    let e = render_fails("draco.gltf", gltf("gone.bin", draco).as_bytes());
    assert!(e.contains("KHR_draco_mesh_compression"), "{e}");
    // Wrong magic, and a face index out of range with a terminal escape in the file.
    render_fails("magic.glb", b"glTX\x02\0\0\0\x0c\0\0\0");
    let e = render_fails(
        "escape.obj",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 \x1b]0;owned\x07\n",
    );
    assert!(e.contains("escape.obj:4:"), "{e}");
    render_fails("short.obj", b"v 0 0 0\nv 1 0 0\nf 1 2\n");
    render_fails("nan.obj", b"v 0 0 0\nv 1 NaN 0\nv 0 1 0\nf 1 2 3\n");
}
