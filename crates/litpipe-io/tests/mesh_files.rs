//! Mesh files in scenes and the quick look: the file's materials, one object per material,
//! `material = NAME` overriding them, warnings for missing material libraries, and messages.

use litpipe::glam::Vec3;
use litpipe::scene::Material;
use litpipe_io::mesh_file::{self, Format, MeshFile, NoFiles, TextureRef};
use std::path::Path;

const TWO_MATERIALS_OBJ: &str = "mtllib two.mtl\n\
v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\n\
vt 0 0\nvt 1 0\nvt 1 1\n\
usemtl red\nf 1/1 2/2 3/3\nf 1/1 3/3 4/1\n\
usemtl shiny\nf 2/1 5/2 3/3\n";

const TWO_MATERIALS_MTL: &str = "newmtl red\n\
Ka 0.1 0.0 0.0\nKd 0.8 0.1 0.1\nKs 0.5 0.5 0.5\nNs 20\nKe 0.0 0.0 0.2\n\
map_Kd -s 1 1 1 -bm 0.5 wood grain.png\n\
newmtl shiny\nKd 0.2 0.3 0.4\nKs 1 1 1\nNs 200\nillum 2\n\
newmtl matte\nKd 0.5 0.5 0.5\nKs 1 1 1\nillum 1\n";

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn mtl_materials_map_onto_the_equation_as_the_contract_says() {
    let dir = tempfile::tempdir().unwrap();
    let obj = write(dir.path(), "two.obj", TWO_MATERIALS_OBJ);
    write(dir.path(), "two.mtl", TWO_MATERIALS_MTL);
    let file = mesh_file::load_file(&obj).unwrap();
    assert!(file.warnings.is_empty(), "{:?}", file.warnings);
    assert_eq!(file.mesh.triangles().len(), 3);
    assert_eq!(file.materials.len(), 3);
    let red = &file.materials[0];
    assert_eq!(red.name, "red");
    assert_eq!(
        red.material,
        Material {
            ambient_color: Vec3::new(0.1, 0.0, 0.0),
            diffuse_color: Vec3::new(0.8, 0.1, 0.1),
            specular_color: Vec3::splat(0.5),
            emission: Vec3::new(0.0, 0.0, 0.2),
            ka: 1.0,
            kd: 1.0,
            ks: 1.0,
            shininess: 20.0,
        }
    );
    assert_eq!(
        red.texture,
        Some(TextureRef::File(dir.path().join("wood grain.png")))
    );
    // Left out: Ka = Kd; illum 1 has no highlight.
    let shiny = &file.materials[1].material;
    assert_eq!(shiny.ambient_color, Vec3::new(0.2, 0.3, 0.4));
    assert_eq!((shiny.ks, shiny.shininess), (1.0, 200.0));
    assert_eq!(file.materials[2].material.ks, 0.0);
    // Each usemtl group's triangles carry its id.
    let red_id = 0;
    let shiny_id = 1;
    let ids: Vec<u32> = file.material_ids.clone();
    assert_eq!(ids, vec![red_id, red_id, shiny_id]);
    assert_eq!(file.mesh.uvs().len(), file.mesh.positions().len());
}

#[test]
fn a_scene_object_takes_the_files_materials_one_object_each_unless_overridden() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "two.obj", TWO_MATERIALS_OBJ);
    write(dir.path(), "two.mtl", TWO_MATERIALS_MTL);
    let scene = write(
        dir.path(),
        "s.toml",
        "[materials.blue]\ncolor = [0.0, 0.0, 1.0]\n\
         [[objects]]\nmesh = \"two.obj\"\ntranslate = [1.0, 2.0, 3.0]\n\
         [[objects]]\nmesh = \"two.obj\"\nmaterial = \"blue\"\n",
    );
    let s = litpipe_io::scene_file::load(&scene).unwrap();
    assert_eq!(
        s.objects.len(),
        3,
        "two objects for the two materials, one overridden"
    );
    assert_eq!(s.objects[0].mesh.triangles().len(), 2);
    assert_eq!(s.objects[1].mesh.triangles().len(), 1);
    assert_eq!(
        s.objects[0].material.diffuse_color,
        Vec3::new(0.8, 0.1, 0.1)
    );
    assert_eq!(
        s.objects[1].material.diffuse_color,
        Vec3::new(0.2, 0.3, 0.4)
    );
    assert_eq!(s.objects[0].transform.translate, Vec3::new(1.0, 2.0, 3.0));
    assert_eq!(s.objects[1].transform.translate, Vec3::new(1.0, 2.0, 3.0));
    assert_eq!(s.objects[2].mesh.triangles().len(), 3);
    assert_eq!(
        s.objects[2].material.diffuse_color,
        Vec3::new(0.0, 0.0, 1.0)
    );
    // The split keeps only the vertices each part uses: the shiny triangle uses 3 of 5.
    assert_eq!(s.objects[1].mesh.positions().len(), 3);

    // What became of each entry: its objects and the file it read (shared by both entries).
    let source = std::fs::read_to_string(&scene).unwrap();
    let parsed = litpipe_io::scene_file::parse_detailed(&source, &scene, dir.path()).unwrap();
    assert_eq!(parsed.scene, s);
    let ranges: Vec<_> = parsed.sources.iter().map(|o| o.objects.clone()).collect();
    assert_eq!(ranges, vec![0..2, 2..3]);
    let files: Vec<_> = parsed
        .sources
        .iter()
        .map(|o| o.file.clone().unwrap())
        .collect();
    assert!(std::sync::Arc::ptr_eq(&files[0], &files[1]));
    assert_eq!(files[0].materials.len(), 3, "red, shiny and matte (unused)");
    let primitive = "[[objects]]\nmesh = \"cube\"\n";
    let parsed =
        litpipe_io::scene_file::parse_detailed(primitive, Path::new("p.toml"), dir.path()).unwrap();
    assert_eq!(parsed.sources.len(), 1);
    assert!(parsed.sources[0].file.is_none() && parsed.sources[0].objects == (0..1));
}

#[test]
fn a_missing_mtl_is_a_warning_and_the_default_material() {
    let dir = tempfile::tempdir().unwrap();
    let obj = write(dir.path(), "two.obj", TWO_MATERIALS_OBJ);
    let file = mesh_file::load_file(&obj).unwrap();
    assert_eq!(file.warnings.len(), 1, "{:?}", file.warnings);
    assert!(
        file.warnings[0].contains("two.mtl") && file.warnings[0].contains("default material"),
        "{}",
        file.warnings[0]
    );
    assert!(file.materials.is_empty() && file.material_ids.is_empty());
    let scene = write(dir.path(), "s.toml", "[[objects]]\nmesh = \"two.obj\"\n");
    let (s, warnings) = litpipe_io::scene_file::load_with_warnings(&scene).unwrap();
    assert_eq!(warnings, file.warnings);
    assert_eq!(s.objects.len(), 1);
    assert_eq!(s.objects[0].material, Material::default());
}

#[test]
fn obj_vertex_colours_are_read() {
    let obj = "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nf 1 2 3\n";
    let f = mesh_file::read(Format::Obj, Path::new("c.obj"), obj.as_bytes(), &NoFiles).unwrap();
    assert_eq!(f.mesh.colors(), &[Vec3::X, Vec3::Y, Vec3::Z]);
}

fn obj_error(text: &[u8]) -> String {
    mesh_file::read(Format::Obj, Path::new("bad.obj"), text, &NoFiles)
        .map(|_: MeshFile| ())
        .unwrap_err()
        .to_string()
}

#[test]
fn bad_obj_lines_are_named_by_line() {
    let v = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    assert_eq!(
        obj_error(format!("{v}f 1 2\n").as_bytes()),
        "bad.obj:4:1: a face needs at least 3 corners; this one has 2"
    );
    assert_eq!(
        obj_error(b"v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n"),
        "bad.obj:2:1: vertex value \"nan\" is not a finite number"
    );
    assert_eq!(
        obj_error(b"v 0 0 0\nv 1 1e39 0\nv 0 1 0\nf 1 2 3\n"),
        "bad.obj:2:1: vertex value \"1e39\" is not a finite number"
    );
    assert_eq!(
        obj_error(b"v 0 0 0 1 0 0\nv 1 0 0\nv 0 1 0 1 1 1\nf 1 2 3\n"),
        "bad.obj:2:1: this vertex has no colour, unlike the first vertex: vertex colours must \
         be given on every `v` line or none"
    );
    // A terminal escape in a face token is quoted escaped, never raw.
    let e = obj_error(format!("{v}f 1 2 \x1b[2J\x1b]0;owned\x07\n").as_bytes());
    assert!(!e.chars().any(char::is_control), "{e:?}");
    assert!(e.contains("\\u{1b}[2J"), "{e}");
    assert_eq!(
        obj_error(b"# nothing\n"),
        "bad.obj: the OBJ file has no faces"
    );
}

#[test]
fn scene_type_errors_name_the_key() {
    let e = |toml: &str| {
        litpipe_io::scene_file::parse(toml, Path::new("s.toml"), Path::new(""))
            .unwrap_err()
            .to_string()
    };
    assert_eq!(
        e("[render]\nwidth = \"wide\"\n"),
        "s.toml:2:9: render.width: invalid type: string \"wide\", expected an integer"
    );
    assert_eq!(
        e("[[lights]]\nkind = \"point\"\nposition = [0.0, 1.0, true]\n"),
        "s.toml:3:23: lights[0].position: invalid type: boolean `true`, expected a number"
    );
    // `intensity` is what the file wrote; `diffuse` is what it sets.
    let inf = "[[lights]]\nkind = \"point\"\nposition = [0.0, 1.0, 0.0]\n\
               intensity = [inf, 1.0, 1.0]\n[[objects]]\nmesh = \"sphere\"\n";
    assert_eq!(
        e(inf),
        "s.toml:4:13: lights[0].intensity: must be finite numbers, not [inf, 1.0, 1.0]"
    );
    let own = inf.replace("intensity", "diffuse");
    assert!(e(&own).contains("lights[0].diffuse"), "{}", e(&own));
}

#[test]
fn an_unknown_extension_names_the_formats() {
    let e = mesh_file::load_file(Path::new("part.3mf"))
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "part.3mf: unsupported mesh format \"3mf\"; litpipe reads .obj, .ply, .stl, .gltf, \
         .glb files"
    );
}

/// Renders `scene` (TOML, in `dir`) with term images and returns the four terms at pixel
/// `(x, y)`: emission, ambient, diffuse, specular.
fn terms_at(dir: &Path, scene: &str, x: u32, y: u32) -> [Vec3; 4] {
    let path = write(dir, "terms.toml", scene);
    let scene = litpipe_io::scene_file::load(&path).unwrap();
    let outputs = litpipe::Outputs {
        terms: true,
        ..Default::default()
    };
    let frame = litpipe::Renderer::new(1)
        .unwrap()
        .render_with(&scene, outputs)
        .unwrap();
    let t = frame.terms.unwrap();
    let i = 3 * (y * frame.width + x) as usize;
    let at = |v: &[f32]| Vec3::new(v[i], v[i + 1], v[i + 2]);
    [
        at(&t.emission),
        at(&t.ambient),
        at(&t.diffuse),
        at(&t.specular),
    ]
}

/// A scene that looks straight down -z at the file `mesh` (two unit quads in z = 0, left and
/// right of x = 0), lit by a directional light along -z: N = L = R = V = +z, so every term is
/// its factors' product, `(R . V)^n = 1`.
fn facing_scene(mesh: &str) -> String {
    format!(
        "[render]\nwidth = 40\nheight = 20\nviewer = \"infinite\"\ncull = \"none\"\n\
         [camera]\neye = [0.0, 0.0, 5.0]\nprojection = \"orthographic\"\nheight = 1.0\n\
         [ambient]\nintensity = [0.2, 0.3, 0.4]\n\
         [[lights]]\nkind = \"directional\"\ndirection = [0.0, 0.0, -1.0]\n\
         diffuse = [0.5, 0.6, 0.7]\nspecular = [0.9, 0.8, 0.7]\n\
         [[objects]]\nmesh = \"{mesh}\"\n"
    )
}

const IA: Vec3 = Vec3::new(0.2, 0.3, 0.4);
const ID: Vec3 = Vec3::new(0.5, 0.6, 0.7);
const IS: Vec3 = Vec3::new(0.9, 0.8, 0.7);

fn assert_terms(got: [Vec3; 4], want: [Vec3; 4], what: &str) {
    for (k, name) in ["emission", "ambient", "diffuse", "specular"]
        .iter()
        .enumerate()
    {
        assert!(
            got[k].abs_diff_eq(want[k], 1e-6),
            "{what} {name}: {} != {}",
            got[k],
            want[k]
        );
    }
}

#[test]
fn mtl_materials_give_the_contracts_terms() {
    let dir = tempfile::tempdir().unwrap();
    let obj = "mtllib m.mtl\nv -1 -0.5 0\nv 0 -0.5 0\nv 0 0.5 0\nv -1 0.5 0\nv 1 -0.5 0\nv 1 0.5 0\n\
               usemtl red\nf 1 2 3\nf 1 3 4\nusemtl shiny\nf 2 5 6\nf 2 6 3\n";
    write(dir.path(), "quads.obj", obj);
    write(dir.path(), "m.mtl", TWO_MATERIALS_MTL);
    let scene = facing_scene("quads.obj");
    // red: Ka (0.1, 0, 0), Kd (0.8, 0.1, 0.1), Ks 0.5, Ke (0, 0, 0.2), each with k = 1.
    assert_terms(
        terms_at(dir.path(), &scene, 10, 10),
        [
            Vec3::new(0.0, 0.0, 0.2),
            Vec3::new(0.1, 0.0, 0.0) * IA,
            Vec3::new(0.8, 0.1, 0.1) * ID,
            Vec3::splat(0.5) * IS,
        ],
        "red",
    );
    // shiny: Kd (0.2, 0.3, 0.4), Ka left out (= Kd), Ks 1.
    let kd = Vec3::new(0.2, 0.3, 0.4);
    assert_terms(
        terms_at(dir.path(), &scene, 30, 10),
        [Vec3::ZERO, kd * IA, kd * ID, IS],
        "shiny",
    );
}

#[test]
fn gltf_materials_give_the_documented_terms() {
    use base64::Engine;
    let positions: [f32; 18] = [
        -1.0, -0.5, 0.0, 0.0, -0.5, 0.0, 0.0, 0.5, 0.0, // left
        0.0, -0.5, 0.0, 1.0, -0.5, 0.0, 1.0, 0.5, 0.0, // right
    ];
    let bytes: Vec<u8> = positions.iter().flat_map(|v| v.to_le_bytes()).collect();
    let uri = base64::engine::general_purpose::STANDARD.encode(&bytes);
    let gltf = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"buffers":[{{"byteLength":72,"uri":"data:application/octet-stream;base64,{uri}"}}],
"bufferViews":[{{"buffer":0,"byteLength":36}},{{"buffer":0,"byteOffset":36,"byteLength":36}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[-1,-0.5,0],"max":[0,0.5,0]}},
{{"bufferView":1,"componentType":5126,"count":3,"type":"VEC3","min":[0,-0.5,0],"max":[1,0.5,0]}}],
"materials":[
 {{"pbrMetallicRoughness":{{"baseColorFactor":[0.6,0.4,0.2,1],"metallicFactor":0,"roughnessFactor":0.5}},
   "emissiveFactor":[0.1,0.0,0.0]}},
 {{"pbrMetallicRoughness":{{"baseColorFactor":[0.9,0.8,0.5,1],"metallicFactor":1,"roughnessFactor":1}}}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"material":0}},{{"attributes":{{"POSITION":1}},"material":1}}]}}]}}"#
    );
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "quads.gltf", &gltf);
    let scene = facing_scene("quads.gltf");
    // Dielectric, roughness 0.5 (alpha 0.25): Od = C, Os = 0.04, n = 7.5, ks = (n + 2) / 2.
    let c = Vec3::new(0.6, 0.4, 0.2);
    assert_terms(
        terms_at(dir.path(), &scene, 10, 12),
        [
            Vec3::new(0.1, 0.0, 0.0),
            c * IA,
            c * ID,
            4.75 * Vec3::splat(0.04) * IS,
        ],
        "plastic",
    );
    // glTF's default parameters (metallic 1, roughness 1): all diffuse in the base colour.
    let c = Vec3::new(0.9, 0.8, 0.5);
    assert_terms(
        terms_at(dir.path(), &scene, 30, 12),
        [Vec3::ZERO, c * IA, c * ID, Vec3::ZERO],
        "rough metal",
    );
}

#[test]
fn scene_files_take_samples_and_alpha() {
    let parse =
        |toml: &str| litpipe_io::scene_file::parse(toml, Path::new("s.toml"), Path::new(""));
    let s = parse("[render]\nsamples = 8\nalpha = true\n").unwrap();
    assert_eq!((s.render.samples, s.render.alpha), (8, true));
    let s = parse("[render]\nwidth = 10\n").unwrap();
    assert_eq!((s.render.samples, s.render.alpha), (1, false));
    assert_eq!(
        parse("[render]\nsamples = 3\n").unwrap_err().to_string(),
        "s.toml:2:11: render.samples must be 1, 2, 4, 8 or 16, got 3"
    );
}
