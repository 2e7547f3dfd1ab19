use super::*;
use crate::mesh_file::{FileMaterial, NoFiles, TextureRef};
use base64::Engine;
use litpipe::glam::{Vec2, Vec3};
use litpipe::scene::Material;
use std::path::PathBuf;

const REAL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/real-meshes"
);

/// Packs accessors into one base64 buffer and writes the glTF around them.
#[derive(Default)]
struct Gltf {
    bin: Vec<u8>,
    views: Vec<String>,
    accessors: Vec<String>,
}

impl Gltf {
    /// Adds a buffer view of `bytes` (padded to 4) and returns its index.
    fn view(&mut self, bytes: &[u8]) -> usize {
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        self.views.push(format!(
            r#"{{"buffer": 0, "byteOffset": {offset}, "byteLength": {}}}"#,
            bytes.len()
        ));
        self.views.len() - 1
    }

    /// Adds an accessor with `extra` JSON fields and returns its index.
    fn accessor(&mut self, fields: String) -> usize {
        self.accessors.push(format!("{{{fields}}}"));
        self.accessors.len() - 1
    }

    fn typed(&mut self, bytes: &[u8], component: u32, count: usize, ty: &str, norm: bool) -> usize {
        let v = self.view(bytes);
        self.accessor(format!(
            r#""bufferView": {v}, "componentType": {component}, "count": {count}, "type": "{ty}", "normalized": {norm}"#
        ))
    }

    fn f32s(&mut self, data: &[f32], ty: &str) -> usize {
        let n = match ty {
            "VEC2" => 2,
            "VEC3" => 3,
            "VEC4" => 4,
            _ => 1,
        };
        let bytes: Vec<u8> = data.iter().flat_map(|x| x.to_le_bytes()).collect();
        self.typed(&bytes, 5126, data.len() / n, ty, false)
    }

    fn u16s(&mut self, data: &[u16]) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|x| x.to_le_bytes()).collect();
        self.typed(&bytes, 5123, data.len(), "SCALAR", false)
    }

    /// The whole file, with `rest` (more top-level fields, without braces).
    fn json(&self, rest: &str) -> String {
        let b64 = base64::engine::general_purpose::STANDARD.encode(&self.bin);
        format!(
            r#"{{"asset": {{"version": "2.0"}},
  "buffers": [{{"byteLength": {}, "uri": "data:application/octet-stream;base64,{b64}"}}],
  "bufferViews": [{}],
  "accessors": [{}],
  {rest}}}"#,
            self.bin.len(),
            self.views.join(", "),
            self.accessors.join(", ")
        )
    }

    /// The same as a GLB file, the buffer in the BIN chunk.
    fn glb(&self, rest: &str) -> Vec<u8> {
        let json = format!(
            r#"{{"asset": {{"version": "2.0"}},
  "buffers": [{{"byteLength": {}}}],
  "bufferViews": [{}],
  "accessors": [{}],
  {rest}}}"#,
            self.bin.len(),
            self.views.join(", "),
            self.accessors.join(", ")
        );
        glb_of(json.as_bytes(), Some(&self.bin))
    }
}

fn glb_of(json: &[u8], bin: Option<&[u8]>) -> Vec<u8> {
    let pad = |data: &[u8], with: u8| {
        let mut v = data.to_vec();
        while !v.len().is_multiple_of(4) {
            v.push(with);
        }
        v
    };
    let json = pad(json, b' ');
    let mut out = b"glTF".to_vec();
    out.extend(2u32.to_le_bytes());
    out.extend(0u32.to_le_bytes());
    out.extend((json.len() as u32).to_le_bytes());
    out.extend(CHUNK_JSON.to_le_bytes());
    out.extend(&json);
    if let Some(bin) = bin {
        let bin = pad(bin, 0);
        out.extend((bin.len() as u32).to_le_bytes());
        out.extend(CHUNK_BIN.to_le_bytes());
        out.extend(&bin);
    }
    let len = out.len() as u32;
    out[8..12].copy_from_slice(&len.to_le_bytes());
    out
}

fn load(json: &str) -> Result<MeshFile, LoadError> {
    read(Path::new("t.gltf"), json.as_bytes(), &NoFiles)
}

fn load_ok(json: &str) -> MeshFile {
    load(json).unwrap_or_else(|e| panic!("{e}\n{json}"))
}

fn load_err(json: &str) -> String {
    match load(json) {
        Ok(_) => panic!("expected an error from\n{json}"),
        Err(e) => e.to_string(),
    }
}

fn real(name: &str) -> MeshFile {
    let path = PathBuf::from(REAL).join(name);
    crate::mesh_file::load_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() < 1e-5
}

fn assert_close(a: Vec3, b: Vec3) {
    assert!(close(a, b), "{a} != {b}");
}

/// One triangle in the xy plane, facing +z, with normals.
fn triangle(g: &mut Gltf) -> (usize, usize) {
    let p = g.f32s(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0], "VEC3");
    let n = g.f32s(&[0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0], "VEC3");
    (p, n)
}

fn one_mesh(p: usize, n: usize) -> String {
    format!(
        r#""meshes": [{{"primitives": [{{"attributes": {{"POSITION": {p}, "NORMAL": {n}}}}}]}}]"#
    )
}

#[test]
fn nested_nodes_compose_parent_times_child() {
    let mut g = Gltf::default();
    let (p, n) = triangle(&mut g);
    // Parent: 90 degrees about z, then translated by (1, 2, 3). Child: scale 2 and translate
    // (0, 0, 1), as a column-major matrix.
    let s = std::f32::consts::FRAC_1_SQRT_2;
    let json = g.json(&format!(
        r#"{},
  "nodes": [
    {{"children": [1], "translation": [1, 2, 3], "rotation": [0, 0, {s}, {s}]}},
    {{"mesh": 0, "matrix": [2,0,0,0, 0,2,0,0, 0,0,2,0, 0,0,1,1]}}],
  "scenes": [{{"nodes": [0]}}], "scene": 0"#,
        one_mesh(p, n)
    ));
    let f = load_ok(&json);
    let m = &f.mesh;
    // By hand: child (x, y, z) -> (2x, 2y, 2z + 1); parent (x, y, z) -> (1 - y, 2 + x, 3 + z).
    assert_eq!(m.triangles(), &[[0, 1, 2]]);
    assert_close(m.positions()[0], Vec3::new(1.0, 2.0, 4.0));
    assert_close(m.positions()[1], Vec3::new(1.0, 4.0, 4.0));
    assert_close(m.positions()[2], Vec3::new(-1.0, 2.0, 4.0));
    for &nrm in m.normals() {
        assert_close(nrm, Vec3::Z);
    }
    // No material: the caller's default stands in.
    assert!(f.materials.is_empty() && f.material_ids.is_empty());
}

#[test]
fn normals_take_the_inverse_transpose() {
    let mut g = Gltf::default();
    let p = g.f32s(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0], "VEC3");
    let s = std::f32::consts::FRAC_1_SQRT_2;
    let n = g.f32s(&[0.0, -s, s, 0.0, -s, s, 0.0, -s, s], "VEC3");
    let json = g.json(&format!(
        r#"{}, "nodes": [{{"mesh": 0, "scale": [1, 2, 1]}}], "scenes": [{{"nodes": [0]}}]"#,
        one_mesh(p, n)
    ));
    let m = load_ok(&json).mesh;
    // The plane y = z stretched in y becomes y = 2z, whose normal is (0, -1, 2) / sqrt 5.
    let want = Vec3::new(0.0, -1.0, 2.0).normalize();
    assert_close(m.normals()[0], want);
    let face = litpipe::normals::face_normal(m.corners(0));
    assert_close(face, want);
}

#[test]
fn a_mirroring_node_flips_the_winding() {
    let mut g = Gltf::default();
    let (p, n) = triangle(&mut g);
    let json = g.json(&format!(
        r#"{}, "nodes": [{{"mesh": 0, "scale": [-1, 1, 1]}}], "scenes": [{{"nodes": [0]}}]"#,
        one_mesh(p, n)
    ));
    let m = load_ok(&json).mesh;
    assert_eq!(m.triangles(), &[[0, 2, 1]]);
    assert_close(m.positions()[1], Vec3::new(-1.0, 0.0, 0.0));
    // Still facing +z, counter-clockwise, as the file's normals say.
    assert_close(litpipe::normals::face_normal(m.corners(0)), Vec3::Z);
    assert_close(m.normals()[0], Vec3::Z);
}

#[test]
fn a_mesh_used_by_two_nodes_is_drawn_twice() {
    let mut g = Gltf::default();
    let (p, n) = triangle(&mut g);
    let json = g.json(&format!(
        r#"{}, "materials": [{{"name": "only"}}],
  "nodes": [{{"mesh": 0}}, {{"mesh": 0, "translation": [10, 0, 0]}}, {{"children": [0, 1]}}],
  "scenes": [{{"nodes": [2]}}]"#,
        one_mesh(p, n)
    ));
    let m = load_ok(&json).mesh;
    assert_eq!(m.positions().len(), 6);
    assert_eq!(m.triangles(), &[[0, 1, 2], [3, 4, 5]]);
    assert_close(m.positions()[4], Vec3::new(11.0, 0.0, 0.0));
}

#[test]
fn without_scenes_every_root_node_is_drawn() {
    let mut g = Gltf::default();
    let (p, n) = triangle(&mut g);
    let json = g.json(&format!(
        r#"{}, "nodes": [{{"mesh": 0}}, {{"children": [2]}}, {{"mesh": 0, "translation": [0, 0, 5]}}]"#,
        one_mesh(p, n)
    ));
    let m = load_ok(&json).mesh;
    assert_eq!(m.triangles().len(), 2);
    assert_close(m.positions()[3], Vec3::new(0.0, 0.0, 5.0));
}

#[test]
fn strips_and_fans_make_the_specs_triangles() {
    let mut g = Gltf::default();
    let p = g.f32s(&[0.0; 15], "VEC3");
    let strip = g.u16s(&[0, 1, 2, 3, 4]);
    let fan = g.u16s(&[0, 1, 2, 3]);
    let mesh = |mode: u32, i: usize| {
        format!(
            r#""meshes": [{{"primitives": [{{"attributes": {{"POSITION": {p}}}, "indices": {i}, "mode": {mode}}}]}}],
  "nodes": [{{"mesh": 0}}]"#
        )
    };
    let m = load_ok(&g.json(&mesh(5, strip))).mesh;
    assert_eq!(m.triangles(), &[[0, 1, 2], [1, 3, 2], [2, 3, 4]]);
    let m = load_ok(&g.json(&mesh(6, fan))).mesh;
    assert_eq!(m.triangles(), &[[1, 2, 0], [2, 3, 0]]);
    // Not indexed: the vertices in order.
    let json = g.json(&format!(
        r#""meshes": [{{"primitives": [{{"attributes": {{"POSITION": {p}}}, "mode": 5}}]}}],
  "nodes": [{{"mesh": 0}}]"#
    ));
    let m = load_ok(&json).mesh;
    assert_eq!(m.triangles(), &[[0, 1, 2], [1, 3, 2], [2, 3, 4]]);
}

#[test]
fn points_and_lines_are_skipped() {
    let mut g = Gltf::default();
    let (p, n) = triangle(&mut g);
    let json = g.json(&format!(
        r#""meshes": [{{"primitives": [
    {{"attributes": {{"POSITION": {p}}}, "mode": 0}},
    {{"attributes": {{"POSITION": {p}, "NORMAL": {n}}}, "mode": 1}},
    {{"attributes": {{"POSITION": {p}}}}}]}}],
  "nodes": [{{"mesh": 0}}]"#
    ));
    let f = load_ok(&json);
    assert_eq!(f.mesh.triangles(), &[[0, 1, 2]]);
    assert!(!f.mesh.has_normals());
    assert!(f.warnings[0].contains("2 point or line primitive(s) skipped"));
    let json = g.json(r#""meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 1}]}], "nodes": [{"mesh": 0}]"#);
    assert!(load_err(&json).contains("no triangles"));
}

#[test]
fn indices_of_every_width() {
    for (component, bytes) in [
        (5121u32, vec![0u8, 2, 1]),
        (
            5123,
            [0u16, 2, 1].iter().flat_map(|x| x.to_le_bytes()).collect(),
        ),
        (
            5125,
            [0u32, 2, 1].iter().flat_map(|x| x.to_le_bytes()).collect(),
        ),
    ] {
        let mut g = Gltf::default();
        let (p, n) = triangle(&mut g);
        let i = g.typed(&bytes, component, 3, "SCALAR", false);
        let json = g.json(&format!(
            r#""meshes": [{{"primitives": [{{"attributes": {{"POSITION": {p}, "NORMAL": {n}}}, "indices": {i}}}]}}],
  "nodes": [{{"mesh": 0}}]"#
        ));
        assert_eq!(
            load_ok(&json).mesh.triangles(),
            &[[0, 2, 1]],
            "componentType {component}"
        );
    }
}

#[test]
fn an_index_out_of_range_is_an_error() {
    let mut g = Gltf::default();
    let (p, _) = triangle(&mut g);
    let i = g.u16s(&[0, 1, 7]);
    let json = g.json(&format!(
        r#""meshes": [{{"primitives": [{{"attributes": {{"POSITION": {p}}}, "indices": {i}}}]}}],
  "nodes": [{{"mesh": 0}}]"#
    ));
    let e = load_err(&json);
    assert!(
        e.contains("meshes[0].primitives[0]: index 7 (at position 2"),
        "{e}"
    );
    assert!(e.contains("the primitive has 3 vertices"), "{e}");
}

#[test]
fn non_finite_positions_are_an_error() {
    let mut g = Gltf::default();
    let p = g.f32s(&[0.0, 0.0, 0.0, f32::NAN, 0.0, 0.0, 0.0, 1.0, 0.0], "VEC3");
    let json = g.json(&format!(
        r#""meshes": [{{"primitives": [{{"attributes": {{"POSITION": {p}}}}}]}}], "nodes": [{{"mesh": 0}}]"#
    ));
    let e = load_err(&json);
    assert!(
        e.contains("accessors[0] (POSITION of meshes[0].primitives[0]): element 1 is not finite"),
        "{e}"
    );
}

#[test]
fn normalized_colors_and_texture_coordinates() {
    let mut g = Gltf::default();
    let (p, _) = triangle(&mut g);
    let c = g.typed(
        &[255, 0, 128, 7, 0, 255, 0, 255, 51, 102, 153, 0],
        5121,
        3,
        "VEC4",
        true,
    );
    let uv: Vec<u8> = [0u16, 0, 65535, 65535, 32768, 16384]
        .iter()
        .flat_map(|x| x.to_le_bytes())
        .collect();
    let t = g.typed(&uv, 5123, 3, "VEC2", true);
    let json = g.json(&format!(
        r#""meshes": [{{"primitives": [{{"attributes": {{"POSITION": {p}, "COLOR_0": {c}, "TEXCOORD_0": {t}}}}}]}}],
  "nodes": [{{"mesh": 0}}]"#
    ));
    let m = load_ok(&json).mesh;
    assert_close(m.colors()[0], Vec3::new(1.0, 0.0, 128.0 / 255.0));
    assert_close(m.colors()[1], Vec3::new(0.0, 1.0, 0.0));
    assert_close(m.colors()[2], Vec3::new(0.2, 0.4, 0.6));
    // glTF's v down from the top becomes v up from the bottom.
    assert_eq!(m.uvs()[0], Vec2::new(0.0, 1.0));
    assert_eq!(m.uvs()[1], Vec2::new(1.0, 0.0));
    assert!((m.uvs()[2] - Vec2::new(32768.0 / 65535.0, 1.0 - 16384.0 / 65535.0)).length() < 1e-6);
}

#[test]
fn primitives_without_attributes_others_have_get_defaults() {
    let mut g = Gltf::default();
    let (p, n) = triangle(&mut g);
    let c = g.f32s(&[0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5], "VEC3");
    let t = g.f32s(&[0.25, 0.25, 0.25, 0.25, 0.25, 0.25], "VEC2");
    let json = g.json(&format!(
        r#""meshes": [{{"primitives": [
    {{"attributes": {{"POSITION": {p}, "NORMAL": {n}, "COLOR_0": {c}, "TEXCOORD_0": {t}}}, "material": 0}},
    {{"attributes": {{"POSITION": {p}}}}}]}}],
  "materials": [{{"name": "grey"}}],
  "nodes": [{{"mesh": 0, "rotation": [1, 0, 0, 0]}}]"#
    ));
    let f = load_ok(&json);
    let m = &f.mesh;
    assert_eq!(m.positions().len(), 6);
    // Rotated half a turn about x: the file's normals and the computed ones both face -z.
    for k in 0..6 {
        assert_close(m.normals()[k], -Vec3::Z);
    }
    assert_close(m.colors()[0], Vec3::splat(0.5));
    assert_close(m.colors()[4], Vec3::ONE);
    assert_eq!(m.uvs()[0], Vec2::new(0.25, 0.75));
    assert_eq!(m.uvs()[4], Vec2::ZERO);
    // The second primitive has no material: it takes the caller's default (an id past the
    // end of the file's).
    assert_eq!(f.material_ids, vec![0, u32::MAX]);
    assert_eq!(f.materials.len(), 1);
}

#[test]
fn sparse_accessors_substitute_values() {
    let mut g = Gltf::default();
    let base = g.view(
        &[0.0f32; 9]
            .iter()
            .flat_map(|x| x.to_le_bytes())
            .collect::<Vec<u8>>(),
    );
    let idx = g.view(
        &[2u16, 0]
            .iter()
            .flat_map(|x| x.to_le_bytes())
            .collect::<Vec<u8>>(),
    );
    let values: Vec<u8> = [0.0f32, 1.0, 0.0, 5.0, 6.0, 7.0]
        .iter()
        .flat_map(|x| x.to_le_bytes())
        .collect();
    let val = g.view(&values);
    // Dense zeros with two substitutions, and the same without a bufferView.
    for view in [format!(r#""bufferView": {base}, "#), String::new()] {
        let mut g2 = Gltf {
            bin: g.bin.clone(),
            views: g.views.clone(),
            accessors: Vec::new(),
        };
        let p = g2.accessor(format!(
            r#"{view}"componentType": 5126, "count": 3, "type": "VEC3",
  "sparse": {{"count": 2, "indices": {{"bufferView": {idx}, "componentType": 5123}},
             "values": {{"bufferView": {val}}}}}"#
        ));
        let json = g2.json(&format!(
            r#""meshes": [{{"primitives": [{{"attributes": {{"POSITION": {p}}}}}]}}], "nodes": [{{"mesh": 0}}]"#
        ));
        let m = load_ok(&json).mesh;
        assert_eq!(
            m.positions(),
            &[
                Vec3::new(5.0, 6.0, 7.0),
                Vec3::ZERO,
                Vec3::new(0.0, 1.0, 0.0)
            ]
        );
    }
    // A substitution past the end.
    let mut g3 = Gltf {
        bin: g.bin.clone(),
        views: g.views.clone(),
        accessors: Vec::new(),
    };
    let bad = g3.view(
        &[9u16, 0]
            .iter()
            .flat_map(|x| x.to_le_bytes())
            .collect::<Vec<u8>>(),
    );
    let p = g3.accessor(format!(
        r#""bufferView": {base}, "componentType": 5126, "count": 3, "type": "VEC3",
  "sparse": {{"count": 2, "indices": {{"bufferView": {bad}, "componentType": 5123}}, "values": {{"bufferView": {val}}}}}"#
    ));
    let json = g3.json(&format!(
        r#""meshes": [{{"primitives": [{{"attributes": {{"POSITION": {p}}}}}]}}], "nodes": [{{"mesh": 0}}]"#
    ));
    assert!(
        load_err(&json).contains("accessors[0].sparse: index 9 (substitution 0) is out of range")
    );
}

#[test]
fn a_data_uri_that_is_not_base64_names_the_buffer() {
    let json = r#"{"asset": {"version": "2.0"},
  "buffers": [{"byteLength": 4, "uri": "data:application/octet-stream;base64,@@@@"}],
  "bufferViews": [{"buffer": 0, "byteLength": 4}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 1, "type": "SCALAR"},
                {"bufferView": 0, "componentType": 5126, "count": 0, "type": "VEC3"}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 1}}]}], "nodes": [{"mesh": 0}]}"#;
    // With no triangles (count 0) nothing is read...
    assert!(load_err(json).contains("no triangles"));
    // ... but with one, the buffer is.
    let json = json
        .replace(r#""count": 0"#, r#""count": 3"#)
        .replace(r#""byteLength": 4"#, r#""byteLength": 36"#);
    let e = load_err(&json);
    assert!(
        e.starts_with("t.gltf: buffers[0]: the data URI is not valid base64"),
        "{e}"
    );
}

#[test]
fn a_missing_external_buffer_names_the_buffer_and_the_file() {
    let json = r#"{"asset": {"version": "2.0"},
  "buffers": [{"byteLength": 36, "uri": "my%20mesh.bin"}],
  "bufferViews": [{"buffer": 0, "byteLength": 36}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}], "nodes": [{"mesh": 0}]}"#;
    let dir = tempfile::tempdir().unwrap();
    let files = crate::mesh_file::Dir(dir.path().to_path_buf());
    let e = read(Path::new("t.gltf"), json.as_bytes(), &files).unwrap_err();
    assert_eq!(e.kind, ErrorKind::NotFound);
    assert!(e.message.starts_with("buffers[0]: cannot read \""), "{e}");
    assert!(e.message.contains("my mesh.bin\": no such file"), "{e}");
    // The same file present (the URI percent-decoded) reads.
    let data: Vec<u8> = [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        .iter()
        .flat_map(|x| x.to_le_bytes())
        .collect();
    std::fs::write(dir.path().join("my mesh.bin"), &data).unwrap();
    let f = read(Path::new("t.gltf"), json.as_bytes(), &files).unwrap();
    assert_eq!(f.mesh.positions()[1], Vec3::X);
    // Shorter than its byteLength.
    std::fs::write(dir.path().join("my mesh.bin"), &data[..20]).unwrap();
    let e = read(Path::new("t.gltf"), json.as_bytes(), &files).unwrap_err();
    assert!(
        e.message
            .contains("buffers[0]: byteLength is 36 but the buffer has 20 bytes"),
        "{e}"
    );
}

#[test]
fn a_required_extension_litpipe_lacks_is_named() {
    let mut g = Gltf::default();
    let (p, n) = triangle(&mut g);
    let rest = format!(
        r#"{}, "nodes": [{{"mesh": 0}}], "extensionsUsed": ["KHR_draco_mesh_compression", "EXT_foo"],
  "extensionsRequired": ["KHR_materials_unlit", "KHR_draco_mesh_compression"]"#,
        one_mesh(p, n)
    );
    let e = load_err(&g.json(&rest));
    assert!(
        e.contains(
            "extensionsRequired[1]: the file requires the extension \"KHR_draco_mesh_compression\""
        ),
        "{e}"
    );
    // Used but not required: ignored.
    let rest = rest.replace(
        r#""extensionsRequired": ["KHR_materials_unlit", "KHR_draco_mesh_compression"]"#,
        r#""extensionsRequired": ["KHR_mesh_quantization"]"#,
    );
    load_ok(&g.json(&rest));
}

#[test]
fn a_small_file_declaring_two_billion_vertices_fails_at_once() {
    let json = r#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":100}],"bufferViews":[{"buffer":0,"byteLength":100}],"accessors":[{"bufferView":0,"componentType":5126,"count":2147483648,"type":"VEC3"}],"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}]}"#;
    let e = load_err(json);
    assert!(
        e.contains(
            "accessors[0]: count 2147483648 needs 25769803776 bytes but bufferView 0 has 100"
        ),
        "{e}"
    );
    // Sparse zeros without a bufferView are bounded too.
    let json = r#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":4,"uri":"data:,"}],"bufferViews":[{"buffer":0,"byteLength":4}],"accessors":[{"componentType":5126,"count":2147483648,"type":"VEC3","sparse":{"count":0,"indices":{"bufferView":0,"componentType":5123},"values":{"bufferView":0}}}],"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}]}"#;
    let e = load_err(json);
    assert!(
        e.contains("without a bufferView makes 25769803776 bytes of zeros"),
        "{e}"
    );
    // A view past its buffer, and a buffer shorter than it says.
    let json = r#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":8,"uri":"data:;base64,AAAAAAAAAAA="}],"bufferViews":[{"buffer":0,"byteOffset":4,"byteLength":8}],"accessors":[{"bufferView":0,"componentType":5126,"count":1,"type":"VEC3"}],"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}]}"#;
    assert!(load_err(json).contains(
        "bufferViews[0]: bytes 4 to 12 are past the end of buffer 0, whose byteLength is 8"
    ));
    let json = json
        .replace(r#""byteLength":8,"uri""#, r#""byteLength":4000,"uri""#)
        .replace(
            r#""byteOffset":4,"byteLength":8"#,
            r#""byteOffset":0,"byteLength":36"#,
        )
        .replace(r#""count":1"#, r#""count":3"#);
    let e = load_err(&json);
    assert!(
        e.contains("buffers[0]: byteLength is 4000 but the buffer has 8 bytes"),
        "{e}"
    );
}

#[test]
fn node_cycles_and_shared_children_are_errors() {
    let mut g = Gltf::default();
    let (p, n) = triangle(&mut g);
    let mesh = one_mesh(p, n);
    let cycle = g.json(&format!(
        r#"{mesh}, "nodes": [{{"mesh": 0, "children": [1]}}, {{"children": [0]}}], "scenes": [{{"nodes": [0]}}]"#
    ));
    assert!(load_err(&cycle).contains("nodes[0] is reached twice"));
    let shared = g.json(&format!(
        r#"{mesh}, "nodes": [{{"children": [1, 1]}}, {{"mesh": 0}}], "scenes": [{{"nodes": [0]}}]"#
    ));
    assert!(load_err(&shared).contains("nodes[1] is reached twice"));
    let missing = g.json(&format!(
        r#"{mesh}, "nodes": [{{"children": [5]}}], "scenes": [{{"nodes": [0]}}]"#
    ));
    assert!(load_err(&missing).contains("nodes[0].children: node 5 does not exist"));
}

#[test]
fn json_errors_have_a_line_and_column() {
    let e = load(
        r#"{"asset": {"version": "2.0"},
  "nodes": [{"mesh": "x"}]}"#,
    )
    .unwrap_err();
    assert_eq!(e.location.map(|l| l.0), Some(2));
    assert!(
        e.message
            .starts_with("invalid glTF JSON: invalid type: string \"x\""),
        "{e}"
    );
    let e = load("{\"asset\": \x1b[2J").unwrap_err();
    assert!(!e.message.chars().any(char::is_control), "{e}");
    // In a GLB file: the byte offset into the file.
    let bytes = glb_of(b"{\"asset\": {\"version\": \"2.0\"}, ]", None);
    let e = read(Path::new("t.glb"), &bytes, &NoFiles).unwrap_err();
    // The `]` is at offset 30 of the JSON chunk, which starts at byte 20.
    assert_eq!(e.byte, Some(20 + 30));
}

#[test]
fn glb_container_problems_name_the_byte() {
    let mut g = Gltf::default();
    let (p, n) = triangle(&mut g);
    let good = g.glb(&format!(r#"{}, "nodes": [{{"mesh": 0}}]"#, one_mesh(p, n)));
    let m = read(Path::new("t.glb"), &good, &NoFiles).unwrap().mesh;
    assert_eq!(m.positions()[2], Vec3::Y);
    let err = |bytes: &[u8]| read(Path::new("t.bin"), bytes, &NoFiles).unwrap_err();
    let e = err(b"glTF\x02\0\0");
    assert_eq!(
        (e.byte, e.message.as_str()),
        (Some(7), "the GLB header needs 12 bytes but the file has 7")
    );
    let mut v1 = good.clone();
    v1[4] = 1;
    assert_eq!(err(&v1).byte, Some(4));
    let mut long = good.clone();
    long[8..12].copy_from_slice(&(good.len() as u32 + 4).to_le_bytes());
    assert!(err(&long).message.contains("declares"));
    let mut odd = good.clone();
    odd[12..16].copy_from_slice(&5u32.to_le_bytes());
    let e = err(&odd);
    assert_eq!(
        (e.byte, e.message.as_str()),
        (Some(12), "GLB chunk length 5 is not a multiple of 4")
    );
    let mut past = good.clone();
    past[12..16].copy_from_slice(&(1u32 << 30).to_le_bytes());
    assert!(err(&past).message.contains("runs past the end of the file"));
    let mut bin_first = good.clone();
    bin_first[16..20].copy_from_slice(&CHUNK_BIN.to_le_bytes());
    assert!(
        err(&bin_first)
            .message
            .contains("the first GLB chunk is not JSON")
    );
    let cut = &good[..good.len() - 4];
    let mut cut = cut.to_vec();
    let len = cut.len() as u32;
    cut[8..12].copy_from_slice(&len.to_le_bytes());
    assert!(err(&cut).message.contains("runs past the end"));
}

#[test]
fn material_rules() {
    // Metallic-roughness: a rough dielectric, a smooth one, a rough metal, a smooth metal.
    let c = Vec3::new(0.8, 0.4, 0.2);
    let m = material::metallic_roughness(c, 0.0, 1.0);
    assert_eq!((m.diffuse_color, m.ambient_color), (c, c));
    assert_eq!((m.ka, m.kd), (1.0, 1.0));
    assert_eq!(m.specular_color, Vec3::splat(0.04));
    assert_eq!(m.shininess, 1.0);
    assert_eq!(m.ks, 1.5);
    let m = material::metallic_roughness(c, 0.0, 0.5);
    // alpha = 0.25, n = 1 / (2 * 0.0625) - 0.5 = 7.5, ks = 9.5 / 2.
    assert!((m.shininess - 7.5).abs() < 1e-4, "{}", m.shininess);
    assert!((m.ks - 4.75).abs() < 1e-4);
    let m = material::metallic_roughness(c, 1.0, 1.0);
    // A fully rough metal is all diffuse, in its colour.
    assert_eq!((m.diffuse_color, m.specular_color, m.ks), (c, c, 0.0));
    let m = material::metallic_roughness(c, 1.0, 0.2);
    // alpha = 0.04: 4% of the colour diffuse, the rest a tight highlight in the colour.
    assert_close(m.diffuse_color, c * 0.04);
    assert_eq!(m.specular_color, c);
    assert!((m.shininess - 312.0).abs() < 0.1, "{}", m.shininess);
    assert!((m.ks - (m.shininess + 2.0) / 2.0 * 0.96).abs() < 1e-3);
    assert_eq!(material::metallic_roughness(c, 0.0, 0.0).shininess, 1000.0);
    // Half metallic: the F0 between 0.04 and the colour.
    let m = material::metallic_roughness(Vec3::ONE, 0.5, 1.0);
    assert_close(m.specular_color, Vec3::splat(0.52));
    // Rougher is never shinier.
    let mut last = f32::INFINITY;
    for k in 0..=20 {
        let n = material::exponent(k as f32 / 20.0);
        assert!(n <= last && (1.0..=1000.0).contains(&n));
        last = n;
    }

    // From a file: base colour, emission, metallic/roughness, spec-gloss, unlit.
    let mut g = Gltf::default();
    let (p, n) = triangle(&mut g);
    let json = g.json(&format!(
        r#"{}, "nodes": [{{"mesh": 0}}],
  "materials": [
    {{"name": "red", "pbrMetallicRoughness": {{"baseColorFactor": [1, 0, 0, 0.5], "metallicFactor": 0, "roughnessFactor": 0.5}},
      "emissiveFactor": [0.5, 0.25, 0], "extensions": {{"KHR_materials_emissive_strength": {{"emissiveStrength": 4}}}}}},
    {{"name": "sg", "extensions": {{"KHR_materials_pbrSpecularGlossiness": {{
      "diffuseFactor": [0.1, 0.2, 0.3, 1], "specularFactor": [0.9, 0.8, 0.7], "glossinessFactor": 0.5}}}}}},
    {{"name": "flat", "pbrMetallicRoughness": {{"baseColorFactor": [0.2, 0.4, 0.6, 1]}},
      "extensions": {{"KHR_materials_unlit": {{}}}}}},
    {{"pbrMetallicRoughness": {{"baseColorFactor": [-1, 1e39, 0.5, 1], "metallicFactor": 7}}}}]"#,
        one_mesh(p, n)
    ));
    let f = load_ok(&json);
    let names: Vec<&str> = f.materials.iter().map(|m| m.name.as_str()).collect();
    // The primitive has no material: it takes the caller's default (an id past the end).
    assert_eq!(names, ["red", "sg", "flat", ""]);
    assert_eq!(f.material_ids, [u32::MAX]);
    let red = f.materials[0].material;
    assert_eq!(red.diffuse_color, Vec3::X);
    assert_eq!(red.emission, Vec3::new(2.0, 1.0, 0.0));
    assert!((red.shininess - 7.5).abs() < 1e-4);
    let sg = f.materials[1].material;
    assert_close(sg.diffuse_color, Vec3::new(0.1, 0.2, 0.3));
    assert_close(sg.specular_color, Vec3::new(0.9, 0.8, 0.7));
    assert!((sg.shininess - 7.5).abs() < 1e-4);
    assert!((sg.ks - 4.75).abs() < 1e-4);
    let flat = f.materials[2].material;
    assert_close(flat.emission, Vec3::new(0.2, 0.4, 0.6));
    assert_eq!((flat.ka, flat.kd, flat.ks), (0.0, 0.0, 0.0));
    let bad = f.materials[3].material;
    assert!(bad.diffuse_color.is_finite() && bad.diffuse_color.min_element() >= 0.0);
    assert_eq!(bad.specular_color.z, 0.5);
    // The default material: white, metallic 1, roughness 1, so all diffuse.
    let d = material::default_material().material;
    assert_eq!((d.diffuse_color, d.ks), (Vec3::ONE, 0.0));
    assert_eq!(
        material::default_material(),
        FileMaterial {
            name: "default".to_string(),
            material: Material {
                ambient_color: Vec3::ONE,
                diffuse_color: Vec3::ONE,
                specular_color: Vec3::ONE,
                emission: Vec3::ZERO,
                ka: 1.0,
                kd: 1.0,
                ks: 0.0,
                shininess: 1.0,
            },
            texture: None,
        }
    );
}

#[test]
fn textures_are_kept_as_files_or_bytes() {
    let mut g = Gltf::default();
    let (p, n) = triangle(&mut g);
    let png = g.view(b"\x89PNG....");
    let json = g.json(&format!(
        r#"{}, "nodes": [{{"mesh": 0}}],
  "materials": [{{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": 0}}}}}},
                {{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": 1}}}}}},
                {{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": 2}}}}}},
                {{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": 9}}}}}}],
  "textures": [{{"source": 0}}, {{"source": 1}}, {{"source": 2}}],
  "images": [{{"uri": "tex%20a.png"}}, {{"uri": "data:image/jpeg;base64,/9j/"}},
             {{"bufferView": {png}, "mimeType": "image/png"}}]"#,
        one_mesh(p, n)
    ));
    let f = load_ok(&json);
    assert_eq!(
        f.materials[0].texture,
        Some(TextureRef::File(PathBuf::from("tex a.png")))
    );
    assert_eq!(
        f.materials[1].texture,
        Some(TextureRef::Bytes {
            data: vec![0xff, 0xd8, 0xff],
            mime: Some("image/jpeg".to_string())
        })
    );
    assert_eq!(
        f.materials[2].texture,
        Some(TextureRef::Bytes {
            data: b"\x89PNG....".to_vec(),
            mime: Some("image/png".to_string())
        })
    );
    assert_eq!(f.materials[3].texture, None);
    assert!(
        f.warnings
            .iter()
            .any(|w| w.contains("materials[3]: texture 9 does not exist"))
    );
}

// The real files of the shared folder.

#[test]
fn khronos_box() {
    let f = real("gltf/Box.gltf");
    let m = &f.mesh;
    assert_eq!((m.positions().len(), m.triangles().len()), (24, 12));
    let (lo, hi) = m.bounds().unwrap();
    assert_close(lo, Vec3::splat(-0.5));
    assert_close(hi, Vec3::splat(0.5));
    for (t, tri) in m.triangles().iter().enumerate() {
        let face = litpipe::normals::face_normal(m.corners(t));
        // The file's normals agree with the counter-clockwise winding, after the transform.
        assert!(
            face.dot(m.normals()[tri[0] as usize]) > 0.99,
            "triangle {t}"
        );
        // Every face of the cube faces outwards.
        let centre = (m.corners(t)[0] + m.corners(t)[1] + m.corners(t)[2]) / 3.0;
        assert!(face.dot(centre) > 0.0);
    }
    assert_eq!(f.materials.len(), 1);
    assert_close(
        f.materials[0].material.diffuse_color,
        Vec3::new(0.8, 0.0, 0.0),
    );
    assert!(f.material_ids.is_empty());
}

#[test]
fn khronos_box_matrix_is_applied() {
    // The same box with the root's matrix made the identity: the file's positions differ by
    // its column-major [1,0,0,0, 0,0,-1,0, 0,1,0,0, 0,0,0,1], (x, y, z) -> (x, z, -y).
    let text = std::fs::read_to_string(PathBuf::from(REAL).join("gltf/Box.gltf")).unwrap();
    let mut value: json::Value = json::deserialize::from_str(&text).unwrap();
    value["nodes"][0]["matrix"] =
        json::deserialize::from_str("[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]").unwrap();
    let identity = json::serialize::to_string(&value).unwrap();
    let f = real("gltf/Box.gltf");
    let g = read(Path::new("Box.gltf"), identity.as_bytes(), &NoFiles).unwrap();
    assert_ne!(f.mesh.positions(), g.mesh.positions());
    for (a, b) in f.mesh.positions().iter().zip(g.mesh.positions()) {
        assert_close(*a, Vec3::new(b.x, b.z, -b.y));
    }
    for (a, b) in f.mesh.normals().iter().zip(g.mesh.normals()) {
        assert_close(*a, Vec3::new(b.x, b.z, -b.y));
    }
    assert_eq!(f.mesh.triangles(), g.mesh.triangles());
}

#[test]
fn khronos_box_textured_and_vertex_colors() {
    let f = real("gltf/BoxTextured.gltf");
    assert_eq!(
        (f.mesh.positions().len(), f.mesh.triangles().len()),
        (24, 12)
    );
    assert_eq!(f.mesh.uvs().len(), 24);
    let max_u = f.mesh.uvs().iter().map(|t| t.x).fold(0.0, f32::max);
    assert_eq!(max_u, 6.0);
    match &f.materials[0].texture {
        Some(TextureRef::Bytes { data, mime }) => {
            assert!(data.starts_with(b"\x89PNG"));
            assert_eq!(mime.as_deref(), Some("image/png"));
        }
        other => panic!("{other:?}"),
    }

    let f = real("gltf/BoxVertexColors.gltf");
    let m = &f.mesh;
    assert_eq!((m.positions().len(), m.triangles().len()), (24, 12));
    // Colour = position: the RGB cube.
    for (p, c) in m.positions().iter().zip(m.colors()) {
        assert_close(*c, *p);
    }
    // No material: the caller's default.
    assert!(f.materials.is_empty() && f.material_ids.is_empty());
}

#[test]
fn khronos_duck_gltf_and_glb_are_the_same() {
    let a = real("gltf/Duck.gltf");
    let b = real("glb/Duck.glb");
    assert_eq!(
        (a.mesh.positions().len(), a.mesh.triangles().len()),
        (2399, 4212)
    );
    assert_eq!(a.mesh, b.mesh);
    assert_eq!(a.materials, b.materials);
    assert!(a.mesh.has_normals() && a.mesh.uvs().len() == 2399);
    // The root's 0.01 scale: the duck is about 1.6 units tall, not 160.
    let (lo, hi) = a.mesh.bounds().unwrap();
    assert!((hi.y - lo.y - 1.54).abs() < 0.02, "{lo} {hi}");
    let m = a.materials[0].material;
    assert_eq!(m.diffuse_color, Vec3::ONE);
    assert_eq!(m.emission, Vec3::ZERO);
    assert!(
        matches!(&a.materials[0].texture, Some(TextureRef::Bytes { data, .. }) if data.len() == 16302)
    );

    let c = real("derived/Duck.trimesh.glb");
    assert_eq!(c.mesh.triangles(), a.mesh.triangles());
    for (p, q) in c.mesh.positions().iter().zip(a.mesh.positions()) {
        assert!((*p - *q).length() < 1e-5, "{p} {q}");
    }
}

#[test]
fn trimesh_cube_with_three_materials() {
    let f = real("gltf/rgb_cube_with_primitives.gltf");
    assert_eq!(
        (f.mesh.positions().len(), f.mesh.triangles().len()),
        (24, 12)
    );
    let names: Vec<&str> = f.materials.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["Green", "Blue", "Red"]);
    assert_eq!(f.materials[0].material.diffuse_color, Vec3::Y);
    assert_eq!(f.materials[1].material.diffuse_color, Vec3::Z);
    assert_eq!(f.materials[2].material.diffuse_color, Vec3::X);
    assert_eq!(f.material_ids, [0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2]);
}

#[test]
fn cesium_milk_truck() {
    let f = real("glb/CesiumMilkTruck.glb");
    assert_eq!(f.mesh.triangles().len(), 3624);
    assert_eq!(f.materials.len(), 4);
    assert!(f.materials.iter().any(|m| matches!(
        &m.texture,
        Some(TextureRef::Bytes { data, .. }) if data.starts_with(b"\x89PNG")
    )));
    assert_eq!(f.material_ids.len(), 3624);
    assert!(f.material_ids.iter().all(|&i| i < 4));
}

mod hostile {
    use super::*;
    use proptest::prelude::*;

    fn sample() -> (String, Vec<u8>) {
        let mut g = Gltf::default();
        let (p, n) = triangle(&mut g);
        let c = g.typed(
            &[255, 0, 128, 7, 0, 255, 0, 255, 51, 102, 153, 0],
            5121,
            3,
            "VEC4",
            true,
        );
        let i = g.u16s(&[0, 1, 2, 2, 1, 0]);
        let rest = format!(
            r#""meshes": [{{"primitives": [{{"attributes": {{"POSITION": {p}, "NORMAL": {n}, "COLOR_0": {c}}}, "indices": {i}, "mode": 5}}]}}],
  "nodes": [{{"mesh": 0, "children": [1]}}, {{"mesh": 0, "scale": [-1, 1, 1]}}], "scenes": [{{"nodes": [0]}}]"#
        );
        (g.json(&rest), g.glb(&rest))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]

        #[test]
        fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
            let _ = read(Path::new("r.glb"), &bytes, &NoFiles);
            let mut glb = b"glTF\x02\0\0\0".to_vec();
            glb.extend((bytes.len() as u32 + 12).to_le_bytes());
            glb.extend(&bytes);
            let _ = read(Path::new("r.glb"), &glb, &NoFiles);
        }

        #[test]
        fn damaged_glb_files_never_panic(edits in proptest::collection::vec((any::<usize>(), any::<u8>()), 1..8)) {
            let (_, mut glb) = sample();
            for (at, byte) in edits {
                let n = glb.len();
                glb[at % n] = byte;
            }
            let _ = read(Path::new("d.glb"), &glb, &NoFiles);
        }

        #[test]
        fn damaged_numbers_in_json_never_panic(edits in proptest::collection::vec((any::<usize>(), 0u32..7), 1..6)) {
            let (json, _) = sample();
            let mut text = json.into_bytes();
            let replacements: [&[u8]; 7] = [b"0", b"9", b"4294967295", b"-1", b"99999999999", b"1e40", b"3"];
            // Replace digits at random places with other numbers.
            for (at, r) in edits {
                let digits: Vec<usize> = text.iter().enumerate().filter(|(_, b)| b.is_ascii_digit()).map(|(i, _)| i).collect();
                let i = digits[at % digits.len()];
                text.splice(i..i + 1, replacements[r as usize].iter().copied());
            }
            let _ = read(Path::new("d.gltf"), &text, &NoFiles);
        }
    }

    #[test]
    fn the_sample_reads() {
        let (json, glb) = sample();
        let a = load_ok(&json);
        let b = read(Path::new("s.glb"), &glb, &NoFiles).unwrap();
        assert_eq!(a.mesh, b.mesh);
        // Strip (0,1,2),(1,2,2)x,(2,2,1)x,(2,1,0)... degenerate ones dropped; drawn twice.
        assert_eq!(a.mesh.positions().len(), 6);
    }
}

#[test]
fn legacy_zero_stride_and_interleaved_views() {
    // Positions and normals interleaved (stride 24), and a view with the legacy stride 0.
    let data: Vec<u8> = [
        0.0f32, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0,
    ]
    .iter()
    .flat_map(|x| x.to_le_bytes())
    .collect();
    let b64 = base64::engine::general_purpose::STANDARD.encode(&data);
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}},
  "buffers": [{{"byteLength": 72, "uri": "data:application/gltf-buffer;base64,{b64}"}}],
  "bufferViews": [{{"buffer": 0, "byteLength": 72, "byteStride": 24}}, {{"buffer": 0, "byteLength": 36, "byteStride": 0}}],
  "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}},
                {{"bufferView": 0, "byteOffset": 12, "componentType": 5126, "count": 3, "type": "VEC3"}},
                {{"bufferView": 1, "byteStride": 0, "componentType": 5126, "count": 3, "type": "VEC3"}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "NORMAL": 1}}}}, {{"attributes": {{"POSITION": 2}}}}]}}],
  "nodes": [{{"mesh": 0}}]}}"#
    );
    let m = load_ok(&json).mesh;
    assert_eq!(&m.positions()[..3], &[Vec3::ZERO, Vec3::X, Vec3::Y]);
    assert_eq!(m.normals()[..3], [Vec3::Z; 3]);
    // Tightly packed: the first 36 bytes, position, normal, position.
    assert_eq!(&m.positions()[3..], &[Vec3::ZERO, Vec3::Z, Vec3::X]);
    // A stride shorter than the element is an error.
    let bad = json.replace(r#""byteStride": 24"#, r#""byteStride": 8"#);
    assert!(load_err(&bad).contains("bufferViews[0]: byteStride 8 is less than the 12 bytes"));
}

#[test]
fn quantized_positions() {
    // KHR_mesh_quantization: positions as plain shorts, texture coordinates as normalized bytes.
    let mut g = Gltf::default();
    let p: Vec<u8> = [0i16, 0, 0, 100, 0, 0, 0, -100, 0, 0]
        .iter()
        .flat_map(|x| x.to_le_bytes())
        .collect();
    let p = g.typed(&p[..18], 5122, 3, "VEC3", false);
    let t = g.typed(&[0, 0, 255, 0, 0, 255], 5121, 3, "VEC2", true);
    let json = g.json(&format!(
        r#""meshes": [{{"primitives": [{{"attributes": {{"POSITION": {p}, "TEXCOORD_0": {t}}}}}]}}],
  "nodes": [{{"mesh": 0, "scale": [0.01, 0.01, 0.01]}}], "extensionsRequired": ["KHR_mesh_quantization"]"#
    ));
    let m = load_ok(&json).mesh;
    assert_close(m.positions()[1], Vec3::X);
    assert_close(m.positions()[2], -Vec3::Y);
    assert_eq!(
        m.uvs(),
        &[
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 0.0)
        ]
    );
    // A positive scale mirrors nothing: the winding is the file's.
    assert_eq!(m.triangles(), &[[0, 1, 2]]);
}
