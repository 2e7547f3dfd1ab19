//! The PLY reader's tests.

use super::*;
use proptest::prelude::*;

const REAL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/real-meshes"
);

#[derive(Clone, Copy, Debug, PartialEq)]
enum Enc {
    Ascii,
    Le,
    Be,
}

impl Enc {
    fn name(self) -> &'static str {
        match self {
            Enc::Ascii => "ascii",
            Enc::Le => "binary_little_endian",
            Enc::Be => "binary_big_endian",
        }
    }
}

fn integer(ty: &str) -> bool {
    !matches!(ty, "float" | "double" | "float32" | "float64")
}

fn put(out: &mut Vec<u8>, ty: &str, v: f64, enc: Enc) {
    if enc == Enc::Ascii {
        if integer(ty) {
            out.extend_from_slice(format!("{} ", v as i64).as_bytes());
        } else {
            out.extend_from_slice(format!("{v} ").as_bytes());
        }
        return;
    }
    macro_rules! b {
        ($x:expr) => {{
            let x = $x;
            if enc == Enc::Le {
                out.extend_from_slice(&x.to_le_bytes())
            } else {
                out.extend_from_slice(&x.to_be_bytes())
            }
        }};
    }
    match ty {
        "char" | "int8" => b!(v as i8),
        "uchar" | "uint8" => b!(v as u8),
        "short" | "int16" => b!(v as i16),
        "ushort" | "uint16" => b!(v as u16),
        "int" | "int32" => b!(v as i32),
        "uint" | "uint32" => b!(v as u32),
        "float" | "float32" => b!(v as f32),
        "double" | "float64" => b!(v),
        _ => panic!("unknown type {ty}"),
    }
}

/// A PLY file: vertices with `props` (name, type), faces as lists `list` (count type,
/// index type, name) with optional extra face properties after the list.
struct Spec<'a> {
    props: &'a [(&'a str, &'a str)],
    vertices: &'a [Vec<f64>],
    list: (&'a str, &'a str, &'a str),
    faces: &'a [Vec<i64>],
}

fn ply(spec: &Spec, enc: Enc) -> Vec<u8> {
    let mut out = format!(
        "ply\nformat {} 1.0\ncomment made by a test\nelement vertex {}\n",
        enc.name(),
        spec.vertices.len()
    );
    for (name, ty) in spec.props {
        out += &format!("property {ty} {name}\n");
    }
    out += &format!(
        "element face {}\nproperty list {} {} {}\nend_header\n",
        spec.faces.len(),
        spec.list.0,
        spec.list.1,
        spec.list.2
    );
    let mut out = out.into_bytes();
    let newline = |out: &mut Vec<u8>| {
        if enc == Enc::Ascii {
            out.pop();
            out.push(b'\n');
        }
    };
    for v in spec.vertices {
        for ((_, ty), x) in spec.props.iter().zip(v) {
            put(&mut out, ty, *x, enc);
        }
        newline(&mut out);
    }
    for f in spec.faces {
        put(&mut out, spec.list.0, f.len() as f64, enc);
        for &i in f {
            put(&mut out, spec.list.1, i as f64, enc);
        }
        newline(&mut out);
    }
    out
}

fn load(bytes: &[u8]) -> Result<Mesh, LoadError> {
    read(Path::new("t.ply"), bytes).map(|f| f.mesh)
}

/// Reads `bytes` through both readers and checks they agree.
fn load_both(bytes: &[u8]) -> Result<Mesh, LoadError> {
    let fast = read_with(Path::new("t.ply"), bytes, true).map(|f| f.mesh);
    let slow = read_with(Path::new("t.ply"), bytes, false).map(|f| f.mesh);
    match (&fast, &slow) {
        (Ok(a), Ok(b)) => assert_eq!(a, b, "the direct reader and ply-rs-bw disagree"),
        (Err(_), Err(_)) => {}
        _ => panic!("one reader failed: direct {fast:?}, ply-rs-bw {slow:?}"),
    }
    fast
}

fn err(bytes: &[u8]) -> LoadError {
    let e = load(bytes).expect_err("the file should be refused");
    let slow = read_with(Path::new("t.ply"), bytes, false).expect_err("refused by both");
    assert!(!e.message.chars().any(char::is_control), "{e}");
    assert!(!slow.message.chars().any(char::is_control), "{slow}");
    e
}

/// A square pyramid: a quad base and four triangles, with normals, colours and uvs.
fn pyramid_vertices() -> Vec<Vec<f64>> {
    // x y z nx ny nz red green blue u v
    vec![
        vec![-1.0, 0.0, -1.0, 0.0, -1.0, 0.0, 255.0, 0.0, 0.0, 0.0, 0.0],
        vec![1.0, 0.0, -1.0, 0.0, -1.0, 0.0, 0.0, 255.0, 0.0, 1.0, 0.0],
        vec![1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 255.0, 1.0, 1.0],
        vec![-1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 51.0, 102.0, 204.0, 0.0, 1.0],
        vec![0.0, 2.5, 0.0, 0.0, 1.0, 0.0, 255.0, 255.0, 255.0, 0.5, 0.25],
    ]
}

const PYRAMID_PROPS: [(&str, &str); 11] = [
    ("x", "float"),
    ("y", "float"),
    ("z", "float"),
    ("nx", "float"),
    ("ny", "float"),
    ("nz", "float"),
    ("red", "uchar"),
    ("green", "uchar"),
    ("blue", "uchar"),
    ("u", "float"),
    ("v", "float"),
];

fn pyramid_faces() -> Vec<Vec<i64>> {
    vec![
        vec![0, 1, 2, 3],
        vec![0, 4, 1],
        vec![1, 4, 2],
        vec![2, 4, 3],
        vec![3, 4, 0],
    ]
}

fn pyramid(enc: Enc) -> Vec<u8> {
    ply(
        &Spec {
            props: &PYRAMID_PROPS,
            vertices: &pyramid_vertices(),
            list: ("uchar", "int", "vertex_indices"),
            faces: &pyramid_faces(),
        },
        enc,
    )
}

fn check_pyramid(m: &Mesh) {
    let v = pyramid_vertices();
    let positions: Vec<Vec3> = v
        .iter()
        .map(|r| Vec3::new(r[0] as f32, r[1] as f32, r[2] as f32))
        .collect();
    assert_eq!(m.positions(), &positions[..]);
    let normals: Vec<Vec3> = v
        .iter()
        .map(|r| Vec3::new(r[3] as f32, r[4] as f32, r[5] as f32))
        .collect();
    assert_eq!(m.normals(), &normals[..]);
    let colors: Vec<Vec3> = v
        .iter()
        .map(|r| Vec3::new(r[6] as f32, r[7] as f32, r[8] as f32) / 255.0)
        .collect();
    assert_eq!(m.colors(), &colors[..]);
    assert_eq!(m.colors()[3], Vec3::new(0.2, 0.4, 0.8));
    let uvs: Vec<Vec2> = v
        .iter()
        .map(|r| Vec2::new(r[9] as f32, r[10] as f32))
        .collect();
    assert_eq!(m.uvs(), &uvs[..]);
    assert_eq!(
        m.triangles(),
        &[
            [0, 1, 2],
            [0, 2, 3],
            [0, 4, 1],
            [1, 4, 2],
            [2, 4, 3],
            [3, 4, 0]
        ]
    );
}

#[test]
fn ascii_and_both_binaries_give_the_same_mesh() {
    let ascii = load_both(&pyramid(Enc::Ascii)).unwrap();
    let le = load_both(&pyramid(Enc::Le)).unwrap();
    let be = load_both(&pyramid(Enc::Be)).unwrap();
    check_pyramid(&ascii);
    assert_eq!(ascii, le);
    assert_eq!(ascii, be);
}

#[test]
fn crlf_line_breaks_and_extra_spaces() {
    let text = String::from_utf8(pyramid(Enc::Ascii)).unwrap();
    let crlf = text
        .replace('\n', " \r\n")
        .replace("format ascii", "format  ascii");
    check_pyramid(&load_both(crlf.as_bytes()).unwrap());
    // A binary file whose header lines end in CRLF: the body starts after end_header's.
    let bytes = pyramid(Enc::Le);
    let head = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap()
        + 11;
    let header = String::from_utf8(bytes[..head].to_vec())
        .unwrap()
        .replace('\n', "\r\n");
    let mut crlf = header.into_bytes();
    crlf.extend_from_slice(&bytes[head..]);
    check_pyramid(&load_both(&crlf).unwrap());
}

#[test]
fn every_scalar_type_for_positions_counts_and_indices() {
    let types = [
        "char", "uchar", "short", "ushort", "int", "uint", "float", "double", "int8", "uint8",
        "int16", "uint16", "int32", "uint32", "float32", "float64",
    ];
    let vertices = vec![
        vec![0.0, 0.0, 0.0],
        vec![2.0, 0.0, 0.0],
        vec![2.0, 3.0, 0.0],
        vec![0.0, 3.0, 1.0],
    ];
    let faces = vec![vec![0, 1, 2, 3]];
    for ty in types {
        for enc in [Enc::Ascii, Enc::Le, Enc::Be] {
            let props = [("x", ty), ("y", ty), ("z", ty)];
            let mut lists = vec![("uchar", ty)];
            if integer(ty) {
                lists.push((ty, "uint"));
                lists.push((ty, ty));
            }
            for (count, index) in lists {
                let index = if integer(index) { index } else { "int" };
                let bytes = ply(
                    &Spec {
                        props: &props,
                        vertices: &vertices,
                        list: (count, index, "vertex_indices"),
                        faces: &faces,
                    },
                    enc,
                );
                let m = load_both(&bytes)
                    .unwrap_or_else(|e| panic!("{ty} {count} {index} {enc:?}: {e}"));
                assert_eq!(m.positions()[2], Vec3::new(2.0, 3.0, 0.0), "{ty} {enc:?}");
                assert_eq!(m.positions()[3], Vec3::new(0.0, 3.0, 1.0), "{ty} {enc:?}");
                assert_eq!(m.triangles(), &[[0, 1, 2], [0, 2, 3]], "{ty} {enc:?}");
            }
        }
    }
}

#[test]
fn a_quad_and_a_pentagon_are_fans() {
    let vertices: Vec<Vec<f64>> = (0..9).map(|i| vec![i as f64, 0.0, 1.0]).collect();
    for enc in [Enc::Ascii, Enc::Le, Enc::Be] {
        let bytes = ply(
            &Spec {
                props: &[("x", "float"), ("y", "float"), ("z", "float")],
                vertices: &vertices,
                list: ("uchar", "uint", "vertex_indices"),
                faces: &[vec![0, 1, 2, 3], vec![4, 5, 6, 7, 8]],
            },
            enc,
        );
        let m = load_both(&bytes).unwrap();
        assert_eq!(
            m.triangles(),
            &[[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7], [4, 7, 8]]
        );
        assert!(!m.has_normals() && !m.has_colors() && m.uvs().is_empty());
    }
}

/// A triangle with the attribute properties `props` after x y z, whose values are `values`
/// for every vertex.
fn triangle_with(props: &[(&str, &str)], values: &[f64], enc: Enc) -> Vec<u8> {
    let mut all = vec![("x", "float"), ("y", "float"), ("z", "float")];
    all.extend_from_slice(props);
    let vertices: Vec<Vec<f64>> = (0..3)
        .map(|i| {
            let mut v = vec![i as f64, (i * i) as f64, 0.0];
            v.extend_from_slice(values);
            v
        })
        .collect();
    ply(
        &Spec {
            props: &all,
            vertices: &vertices,
            list: ("uchar", "int", "vertex_indices"),
            faces: &[vec![0, 1, 2]],
        },
        enc,
    )
}

#[test]
fn colours_as_bytes_or_floats_under_every_name() {
    for enc in [Enc::Ascii, Enc::Le, Enc::Be] {
        let bytes = triangle_with(
            &[
                ("red", "uchar"),
                ("green", "uchar"),
                ("blue", "uchar"),
                ("alpha", "uchar"),
            ],
            &[255.0, 51.0, 0.0, 7.0],
            enc,
        );
        let m = load_both(&bytes).unwrap();
        assert_eq!(m.colors(), &[Vec3::new(1.0, 0.2, 0.0); 3]);
        for names in [
            ["red", "green", "blue"],
            ["r", "g", "b"],
            ["diffuse_red", "diffuse_green", "diffuse_blue"],
        ] {
            let props: Vec<(&str, &str)> = names.iter().map(|n| (*n, "float")).collect();
            let m = load_both(&triangle_with(&props, &[0.25, 0.5, 2.0], enc)).unwrap();
            assert_eq!(m.colors(), &[Vec3::new(0.25, 0.5, 2.0); 3], "{names:?}");
        }
        // A ushort channel is divided by 65535.
        let props = [("red", "ushort"), ("green", "ushort"), ("blue", "ushort")];
        let m = load_both(&triangle_with(&props, &[65535.0, 0.0, 65535.0], enc)).unwrap();
        assert_eq!(m.colors()[0], Vec3::new(1.0, 0.0, 1.0));
        // Two channels alone are no colour.
        let props = [("red", "uchar"), ("green", "uchar")];
        let m = load_both(&triangle_with(&props, &[1.0, 2.0], enc)).unwrap();
        assert!(!m.has_colors());
    }
}

#[test]
fn texture_coordinates_under_every_name_unflipped() {
    for enc in [Enc::Ascii, Enc::Le, Enc::Be] {
        for names in [
            ["u", "v"],
            ["s", "t"],
            ["texture_u", "texture_v"],
            ["texture_s", "texture_t"],
        ] {
            let props: Vec<(&str, &str)> = names.iter().map(|n| (*n, "float")).collect();
            let m = load_both(&triangle_with(&props, &[0.25, 0.75], enc)).unwrap();
            assert_eq!(m.uvs(), &[Vec2::new(0.25, 0.75); 3], "{names:?}");
        }
        let props = [("nx", "double"), ("ny", "double"), ("nz", "double")];
        let m = load_both(&triangle_with(&props, &[0.0, 0.0, 2.0], enc)).unwrap();
        assert_eq!(m.normals(), &[Vec3::Z; 3]);
    }
}

#[test]
fn vertex_index_is_read_like_vertex_indices() {
    for enc in [Enc::Ascii, Enc::Le, Enc::Be] {
        let spec = |name| Spec {
            props: &PYRAMID_PROPS,
            vertices: &[],
            list: ("uchar", "int", name),
            faces: &[],
        };
        let a = ply(
            &Spec {
                vertices: &pyramid_vertices(),
                faces: &pyramid_faces(),
                ..spec("vertex_index")
            },
            enc,
        );
        check_pyramid(&load_both(&a).unwrap());
    }
}

#[test]
fn properties_in_any_order_and_other_elements_are_skipped() {
    let order = [10, 6, 2, 8, 4, 0, 9, 1, 7, 3, 5];
    let props: Vec<(&str, &str)> = order.iter().map(|&k| PYRAMID_PROPS[k]).collect();
    let vertices: Vec<Vec<f64>> = pyramid_vertices()
        .iter()
        .map(|v| order.iter().map(|&k| v[k]).collect())
        .collect();
    for enc in [Enc::Ascii, Enc::Le, Enc::Be] {
        let bytes = ply(
            &Spec {
                props: &props,
                vertices: &vertices,
                list: ("uchar", "int", "vertex_indices"),
                faces: &pyramid_faces(),
            },
            enc,
        );
        check_pyramid(&load_both(&bytes).unwrap());
    }
    // Faces first, with properties around the list, and an edge element in between.
    for enc in [Enc::Ascii, Enc::Le, Enc::Be] {
        let mut out = format!(
            "ply\nformat {} 1.0\nelement face 2\nproperty uchar flags\n\
             property list uchar int vertex_indices\nproperty float quality\n\
             element edge 1\nproperty list uchar int vertex1\nproperty int vertex2\n\
             element vertex 4\nproperty double z\nproperty short x\nproperty float y\n\
             end_header\n",
            enc.name()
        )
        .into_bytes();
        let nl = |out: &mut Vec<u8>| {
            if enc == Enc::Ascii {
                out.push(b'\n')
            }
        };
        for f in [[0, 1, 2], [0, 2, 3]] {
            put(&mut out, "uchar", 9.0, enc);
            put(&mut out, "uchar", 3.0, enc);
            for i in f {
                put(&mut out, "int", i as f64, enc);
            }
            put(&mut out, "float", 0.5, enc);
            nl(&mut out);
        }
        put(&mut out, "uchar", 2.0, enc);
        put(&mut out, "int", 1.0, enc);
        put(&mut out, "int", 2.0, enc);
        put(&mut out, "int", 3.0, enc);
        nl(&mut out);
        for v in [
            [0.0, 1.0, 2.0],
            [3.0, 4.0, 5.0],
            [6.0, 7.0, 8.0],
            [9.0, 10.0, 11.0],
        ] {
            put(&mut out, "double", v[0], enc);
            put(&mut out, "short", v[1], enc);
            put(&mut out, "float", v[2], enc);
            nl(&mut out);
        }
        let m = load_both(&out).unwrap_or_else(|e| panic!("{enc:?}: {e}"));
        assert_eq!(m.positions()[1], Vec3::new(4.0, 5.0, 3.0));
        assert_eq!(m.triangles(), &[[0, 1, 2], [0, 2, 3]]);
    }
}

#[test]
fn a_point_cloud_is_refused_with_its_vertex_count() {
    let none = b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n\
        property float y\nproperty float z\nend_header\n0 0 0\n1 1 1\n";
    let e = err(none);
    assert!(
        e.message
            .contains("point cloud: 2 vertices and no faces, so there is nothing to shade"),
        "{e}"
    );
    let zero = ply(
        &Spec {
            props: &PYRAMID_PROPS,
            vertices: &pyramid_vertices(),
            list: ("uchar", "int", "vertex_indices"),
            faces: &[],
        },
        Enc::Le,
    );
    assert!(err(&zero).message.contains("point cloud: 5 vertices"));
}

#[test]
fn a_huge_count_in_a_small_file_fails_before_reading() {
    for enc in [Enc::Ascii, Enc::Le, Enc::Be] {
        let mut bytes = format!(
            "ply\nformat {} 1.0\nelement vertex 2147483648\nproperty float x\n\
             property float y\nproperty float z\nelement face 1\n\
             property list uchar int vertex_indices\nend_header\n",
            enc.name()
        )
        .into_bytes();
        bytes.resize(bytes.len().max(100), b'0');
        let e = err(&bytes);
        let min = if enc == Enc::Ascii { 2 } else { 12 };
        assert_eq!(e.location, Some((3, 1)), "{e}");
        assert!(
            e.message.starts_with(&format!(
                "the header declares 2147483648 \"vertex\" elements, which need at least \
                 {} bytes ({min} each)",
                2147483648u64 * min
            )),
            "{e}"
        );
    }
    // The faces' count, after the vertices, and a count past 2^64 bytes.
    let e = err(
        b"ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n\
        property float y\nproperty float z\nelement face 18446744073709551615\n\
        property list uchar int vertex_indices\nproperty double q\nend_header\n\
        \0\0\0\0\0\0\0\0\0\0\0\0",
    );
    assert_eq!(e.location, Some((7, 1)));
    assert!(e.message.contains("more than 2^64 bytes"), "{e}");
    // An element of no properties still needs a byte per record to be believed.
    let e = err(
        b"ply\nformat binary_little_endian 1.0\nelement nothing 4000000000\n\
        element vertex 1\nproperty float x\nproperty float y\nproperty float z\n\
        element face 0\nproperty list uchar int vertex_indices\nend_header\n",
    );
    assert!(e.message.contains("\"nothing\""), "{e}");
}

#[test]
fn a_truncated_body_is_an_error() {
    for enc in [Enc::Ascii, Enc::Le, Enc::Be] {
        let bytes = pyramid(enc);
        // Cut inside the faces: the count check passes, the faces run out.
        let cut = &bytes[..bytes.len() - 9];
        let e = err(cut);
        assert!(
            e.message.contains("truncated") || e.message.contains("ends before"),
            "{enc:?}: {e}"
        );
    }
    let e = err(b"ply\nformat ascii 1.0\nelement vertex 3\n");
    assert!(e.message.contains("no end_header"), "{e}");
}

#[test]
fn wrong_magic_and_unknown_format() {
    assert!(
        err(b"PLY\nformat ascii 1.0\nend_header\n")
            .message
            .contains("not a PLY file")
    );
    assert!(
        err(b"solid cube\n")
            .message
            .contains("does not start with the line \"ply\"")
    );
    assert!(err(b"").message.contains("not a PLY file"));
    let e = err(b"ply\nformat binary_middle_endian\x1b[2J 1.0\nend_header\n");
    assert_eq!(e.location, Some((2, 1)));
    assert!(
        e.message
            .starts_with("unknown PLY format \"binary_middle_endian\\u{1b}[2J\"")
    );
    let e = err(b"ply\nelement vertex 1\nend_header\n");
    assert!(e.message.contains("no format line"), "{e}");
    let e = err(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n");
    assert_eq!(e.location, Some((4, 1)), "{e}");
    assert!(
        e.message
            .contains("malformed PLY header line \"property float128 x\"")
    );
    let e = err(
        b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n\
        property double x\nend_header\n",
    );
    assert!(
        e.message
            .contains("property \"x\" of element \"vertex\" is declared twice")
    );
}

#[test]
fn bad_faces_are_named() {
    for enc in [Enc::Ascii, Enc::Le, Enc::Be] {
        let spec = |faces| Spec {
            props: &PYRAMID_PROPS,
            vertices: &[],
            list: ("uchar", "int", "vertex_indices"),
            faces,
        };
        let vertices = pyramid_vertices();
        let faces = [vec![0, 1, 2], vec![0, 1, 5]];
        let e = err(&ply(
            &Spec {
                vertices: &vertices,
                ..spec(&faces)
            },
            enc,
        ));
        assert!(
            e.message
                .contains("face 1 refers to vertex 5, but the file has 5 vertices"),
            "{e}"
        );
        if enc == Enc::Ascii {
            assert_eq!(e.location, Some((25, 1)), "{e}");
        } else {
            assert!(e.byte.is_some(), "{e}");
        }
        let faces = [vec![0, 1, 2], vec![0, 1, 2], vec![-1, 1, 2]];
        let e = err(&ply(
            &Spec {
                vertices: &vertices,
                ..spec(&faces)
            },
            enc,
        ));
        assert!(e.message.contains("face 2 refers to vertex -1"), "{e}");
        let faces = [vec![0, 1]];
        let e = err(&ply(
            &Spec {
                vertices: &vertices,
                ..spec(&faces)
            },
            enc,
        ));
        assert!(
            e.message
                .contains("face 0 has 2 corners; a face needs at least 3"),
            "{e}"
        );
    }
}

#[test]
fn non_finite_positions_are_placed() {
    let header = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n\
        property float y\nproperty float z\nelement face 1\n\
        property list uchar int vertex_indices\nend_header\n";
    for (value, shown) in [
        ("nan", "\"nan\", not a finite number"),
        ("-inf", "\"-inf\""),
    ] {
        let text = format!("{header}0 0 0\n1 {value} 0\n0 1 0\n3 0 1 2\n");
        let e = err(text.as_bytes());
        assert_eq!(e.location, Some((11, 1)), "{e}");
        assert!(e.message.starts_with("vertex 1: y is "), "{e}");
        assert!(e.message.contains(shown), "{e}");
    }
    // Too large for f32: read, then found not finite.
    let e = err(format!("{header}0 0 0\n1 1 0\n0 1e39 0\n3 0 1 2\n").as_bytes());
    assert_eq!(e.location, Some((12, 1)), "{e}");
    assert!(
        e.message
            .contains("vertex 2 has a position that is not finite"),
        "{e}"
    );
    // A wrong value elsewhere is named too.
    let e = err(format!("{header}0 0 0\n1 1 0\n0 1 0\n3 0 x 2\n").as_bytes());
    assert_eq!(e.location, Some((13, 1)), "{e}");
    assert!(
        e.message
            .contains("face 0: vertex_indices[1] \"x\" is not a number"),
        "{e}"
    );
    let e = err(format!("{header}0 0 0\n1 1. 0\n0 1 0\n3 0 1 2\n").as_bytes());
    assert!(
        e.message
            .contains("y \"1.\" is not a number as PLY writes one"),
        "{e}"
    );
    let e = err(format!("{header}0 0 0\n1 1\n0 1 0\n3 0 1 2\n").as_bytes());
    assert!(
        e.message.contains("vertex 1: the line ends before z"),
        "{e}"
    );
    for enc in [Enc::Le, Enc::Be] {
        let mut vertices = pyramid_vertices();
        vertices[3][2] = f64::NAN;
        let bytes = ply(
            &Spec {
                props: &PYRAMID_PROPS,
                vertices: &vertices,
                list: ("uchar", "int", "vertex_indices"),
                faces: &pyramid_faces(),
            },
            enc,
        );
        let e = err(&bytes);
        let body = bytes
            .windows(11)
            .position(|w| w == b"end_header\n")
            .unwrap()
            + 11;
        // 8 floats and 3 bytes a vertex.
        assert_eq!(e.byte, Some((body + 3 * 35) as u64), "{e}");
        assert!(
            e.message
                .contains("vertex 3 has a position that is not finite"),
            "{e}"
        );
    }
}

#[test]
fn the_real_draco_spheres_agree_in_every_encoding() {
    let files = [
        "ply/test_pos_color_ascii.ply",
        "ply/test_pos_color.ply",
        "ply/test_pos_color_big_endian.ply",
        "derived/test_pos_color_ascii.trimesh_binary_le.ply",
    ];
    let meshes: Vec<Mesh> = files
        .iter()
        .map(|f| {
            let bytes = std::fs::read(format!("{REAL}/{f}")).unwrap();
            load_both(&bytes).unwrap_or_else(|e| panic!("{f}: {e}"))
        })
        .collect();
    for (m, f) in meshes.iter().zip(files) {
        assert_eq!(m.positions().len(), 114, "{f}");
        assert_eq!(m.triangles().len(), 224, "{f}");
        assert_eq!(m.colors().len(), 114, "{f}");
        assert!(!m.has_normals() && m.uvs().is_empty(), "{f}");
        // The colours are bytes over 255: 20 distinct ones.
        let mut distinct: Vec<[u32; 3]> = m
            .colors()
            .iter()
            .map(|c| (*c * 255.0).round().as_uvec3().to_array())
            .collect();
        distinct.sort();
        distinct.dedup();
        assert_eq!(distinct.len(), 20, "{f}");
        // draco's two binary files hold the same f32 bits, and trimesh's re-encoding of
        // the ASCII file the ASCII file's values; the ASCII file writes 6 significant
        // digits, so the two pairs agree to within rounding of the sixth.
        let twin = if f.contains("ascii") {
            &meshes[0]
        } else {
            &meshes[1]
        };
        assert_eq!(m.positions(), twin.positions(), "{f}");
        for (a, b) in m.positions().iter().zip(meshes[1].positions()) {
            assert!((*a - *b).abs().max_element() <= 1e-6, "{f}: {a} vs {b}");
        }
        assert_eq!(m.colors(), meshes[1].colors(), "{f}");
        assert_eq!(m.triangles(), meshes[1].triangles(), "{f}");
    }
}

#[test]
fn suzanne_has_quads_normals_and_uvs() {
    let bytes = std::fs::read(format!("{REAL}/ply/suzanne.ply")).unwrap();
    let m = load_both(&bytes).unwrap();
    assert_eq!(m.positions().len(), 1966);
    assert_eq!(m.triangles().len(), 968);
    assert_eq!(m.normals().len(), 1966);
    assert_eq!(m.uvs().len(), 1966);
    assert!(m.normals().iter().all(|n| (n.length() - 1.0).abs() < 1e-3));
    assert!(
        m.uvs()
            .iter()
            .all(|t| (0.0..=1.0).contains(&t.x) && (0.0..=1.0).contains(&t.y))
    );
    let (lo, hi) = m.bounds().unwrap();
    assert!(lo.x < -1.3 && hi.x > 1.3, "{lo} {hi}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        let _ = read_with(Path::new("r.ply"), &bytes, true);
        let _ = read_with(Path::new("r.ply"), &bytes, false);
    }

    #[test]
    fn random_bodies_never_panic(
        enc in 0..3usize,
        body in proptest::collection::vec(any::<u8>(), 0..400),
        cut in 0..1000usize,
    ) {
        let enc = [Enc::Ascii, Enc::Le, Enc::Be][enc];
        let file = pyramid(enc);
        let head = file.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
        let mut bytes = file[..head].to_vec();
        bytes.extend_from_slice(&body);
        let _ = read_with(Path::new("r.ply"), &bytes, true);
        let _ = read_with(Path::new("r.ply"), &bytes, false);
        // And the real file cut anywhere, or with one byte changed.
        let cut = cut % file.len();
        let _ = load_both(&file[..cut]);
        let mut changed = file.clone();
        changed[cut] ^= body.first().copied().unwrap_or(1) | 1;
        let _ = read_with(Path::new("r.ply"), &changed, true);
        let _ = read_with(Path::new("r.ply"), &changed, false);
    }
}
