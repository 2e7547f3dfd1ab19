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
