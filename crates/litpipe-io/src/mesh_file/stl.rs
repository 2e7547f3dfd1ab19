//! STL files, ASCII and binary, read by litpipe's own small reader.
//!
//! A file is binary exactly when its size is `84 + 50 n`, with `n` the little-endian `u32` at
//! byte 80; otherwise it is read as ASCII. The word `solid` at the start decides nothing:
//! binary files whose 80-byte header starts with `solid` are common (SolidWorks writes them),
//! which is why `stl_io`, which goes by that word, is not used. ASCII files may mix case, use
//! CRLF or tabs, and hold several `solid ... endsolid` blocks, which are merged.
//!
//! Identical corner positions (bitwise-equal `f32` triples, `-0.0` taken as `0.0`) are welded
//! into one vertex, numbered in order of first use, so that smooth normals can be computed.
//! The file's facet normals are not used and the mesh has no normals: the caller computes them
//! with a crease angle, so that a CAD part keeps its sharp edges. A binary STL's two attribute
//! bytes per facet, which VisCAM and SolidView use for colours, are ignored.

use super::{MeshFile, mesh_error};
use crate::error::{ErrorKind, LoadError, escaped};
use litpipe::Mesh;
use litpipe::glam::Vec3;
use std::io::Read;
use std::path::Path;

/// Reads `bytes`, a STL file; `path` names it in messages.
pub(crate) fn read(path: &Path, bytes: &[u8]) -> Result<MeshFile, LoadError> {
    read_from(path, bytes, bytes.len() as u64)
}

/// Reads a STL file of `len` bytes from `source`; `path` names it in messages. A binary file
/// is read 50-byte record by record, its corners welded as they come, so that nothing but
/// the mesh's own arrays (and a table of a third of their size) is held; an ASCII file is
/// read whole, as text.
pub(crate) fn read_from(
    path: &Path,
    mut source: impl Read,
    len: u64,
) -> Result<MeshFile, LoadError> {
    let io = |e: std::io::Error| LoadError::io(path, &e);
    let mut head = Vec::with_capacity(84);
    (&mut source).take(84).read_to_end(&mut head).map_err(io)?;
    let declared = declared_triangles(&head);
    let weld = match declared {
        Some(n) if len == binary_size(n) => read_binary(path, source, n)?,
        _ => {
            let mut bytes = head;
            source.read_to_end(&mut bytes).map_err(io)?;
            match ascii_text(&bytes) {
                Some(text) => read_ascii(path, text, declared, bytes.len())?,
                None => return Err(neither(path, bytes.len(), declared, "it is not text")),
            }
        }
    };
    if weld.triangles.is_empty() {
        return Err(LoadError::new(
            path,
            ErrorKind::Invalid,
            "the STL file has no facets",
        ));
    }
    let mesh = Mesh::new(weld.positions, weld.triangles).map_err(|e| mesh_error(path, e))?;
    Ok(MeshFile::from_mesh(mesh))
}

/// The triangle count of a binary header, if the file is long enough to have one.
fn declared_triangles(bytes: &[u8]) -> Option<u32> {
    let n: [u8; 4] = bytes.get(80..84)?.try_into().ok()?;
    Some(u32::from_le_bytes(n))
}

fn binary_size(n: u32) -> u64 {
    84 + 50 * u64::from(n)
}

/// The error for a file that is neither a binary STL (by its size) nor an ASCII one.
fn neither(path: &Path, len: usize, declared: Option<u32>, why: &str) -> LoadError {
    let binary = match declared {
        Some(n) => format!(
            "the file has {len} bytes, but a binary STL of the {n} triangles its header \
             declares has 84 + 50 x {n} = {} bytes",
            binary_size(n)
        ),
        None => format!("the file has {len} bytes, fewer than a binary STL's 84-byte header"),
    };
    LoadError::new(
        path,
        ErrorKind::Invalid,
        format!("neither a binary STL ({binary}) nor an ASCII STL ({why}); it may be truncated"),
    )
}

/// The bytes as text, if they are: UTF-8 without control characters other than whitespace.
fn ascii_text(bytes: &[u8]) -> Option<&str> {
    let text = std::str::from_utf8(bytes).ok()?;
    text.bytes()
        .all(|b| b >= 0x20 || matches!(b, b'\t' | b'\n' | b'\r' | 0x0c))
        .then_some(text)
}

/// Facets in one read of a binary STL.
const RECORDS_PER_READ: usize = 4096;

/// Every facet of a binary STL of `n` facets, read from `source` after the 84-byte header
/// (the file's size already checked), welded.
fn read_binary(path: &Path, mut source: impl Read, n: u32) -> Result<Weld, LoadError> {
    let n = n as usize;
    let mut weld = Weld::new(n);
    let mut buf = vec![0u8; 50 * RECORDS_PER_READ.min(n)];
    let mut done = 0;
    while done < n {
        let k = RECORDS_PER_READ.min(n - done);
        let chunk = &mut buf[..50 * k];
        source
            .read_exact(chunk)
            .map_err(|e| LoadError::io(path, &e))?;
        for (j, record) in chunk.chunks_exact(50).enumerate() {
            let f = |k: usize| {
                let b: [u8; 4] = record[k..k + 4].try_into().unwrap_or([0; 4]);
                f32::from_le_bytes(b)
            };
            let v = |c: usize| Vec3::new(f(12 + 12 * c), f(16 + 12 * c), f(20 + 12 * c));
            let tri = [v(0), v(1), v(2)];
            if let Some(c) = tri.iter().position(|p| !p.is_finite()) {
                let i = done + j;
                let p = tri[c];
                return Err(LoadError::at_byte(
                    path,
                    84 + 50 * i as u64,
                    ErrorKind::Invalid,
                    format!(
                        "facet {i}: vertex {c} is not finite: ({}, {}, {})",
                        p.x, p.y, p.z
                    ),
                ));
            }
            weld.push(tri);
        }
        done += k;
    }
    Ok(weld)
}

/// Every facet of an ASCII STL, welded.
fn read_ascii(
    path: &Path,
    text: &str,
    declared: Option<u32>,
    len: usize,
) -> Result<Weld, LoadError> {
    // Words with their 1-based lines.
    let mut words = text
        .lines()
        .enumerate()
        .flat_map(|(i, l)| l.split_ascii_whitespace().map(move |w| (i + 1, w)))
        .peekable();
    let at = |line: usize, msg: String| LoadError::at_line(path, line, ErrorKind::Invalid, msg);
    let is = |w: &str, k: &str| w.eq_ignore_ascii_case(k);
    match words.peek() {
        Some((_, w)) if is(w, "solid") => {}
        _ => {
            return Err(neither(
                path,
                len,
                declared,
                "it does not start with \"solid\"",
            ));
        }
    }
    let mut weld = Weld::new(0);
    // The facet being read: its line and corners so far.
    let mut facet: Option<(usize, Vec<Vec3>)> = None;
    let mut in_loop = false;
    let mut in_solid = false;
    let number = |line: usize, word: Option<(usize, &str)>, what: &str| -> Result<f32, LoadError> {
        let Some((l, w)) = word.filter(|(l, _)| *l == line) else {
            return Err(at(line, format!("{what} has fewer than 3 numbers")));
        };
        match w.parse::<f32>() {
            Ok(x) if x.is_finite() => Ok(x),
            Ok(_) => Err(at(l, format!("{what} \"{}\" is not finite", escaped(w)))),
            Err(_) => Err(at(l, format!("{what} \"{}\" is not a number", escaped(w)))),
        }
    };
    while let Some((line, word)) = words.next() {
        let keyword = word.to_ascii_lowercase();
        match keyword.as_str() {
            "solid" | "endsolid" => {
                if let Some((start, _)) = facet {
                    return Err(at(
                        line,
                        format!("\"{word}\" inside the facet that starts at line {start}"),
                    ));
                }
                if keyword == "solid" && in_solid {
                    return Err(at(
                        line,
                        "\"solid\" before the previous one's \"endsolid\"".into(),
                    ));
                }
                in_solid = keyword == "solid";
                // The name is the rest of the line.
                while words.next_if(|(l, _)| *l == line).is_some() {}
            }
            "facet" => {
                if !in_solid {
                    return Err(at(line, "\"facet\" outside \"solid ... endsolid\"".into()));
                }
                if let Some((start, _)) = facet {
                    return Err(at(
                        line,
                        format!("\"facet\" inside the facet that starts at line {start}"),
                    ));
                }
                // `normal nx ny nz`: checked to be numbers, not used.
                if words
                    .next_if(|(l, w)| *l == line && is(w, "normal"))
                    .is_some()
                {
                    for _ in 0..3 {
                        let word = words.next_if(|(l, _)| *l == line);
                        match word.map(|(_, w)| w.parse::<f32>()) {
                            Some(Ok(_)) => {}
                            _ => {
                                let w = word.map_or("", |(_, w)| w);
                                return Err(at(
                                    line,
                                    format!("the facet normal \"{}\" is not a number", escaped(w)),
                                ));
                            }
                        }
                    }
                }
                facet = Some((line, Vec::with_capacity(3)));
            }
            "outer" => {
                if words.next_if(|(_, w)| is(w, "loop")).is_none() {
                    return Err(at(line, "\"outer\" without \"loop\"".into()));
                }
                if facet.is_none() || in_loop {
                    return Err(at(line, "\"outer loop\" outside a facet".into()));
                }
                in_loop = true;
            }
            "vertex" => {
                let Some((_, v)) = facet.as_mut().filter(|_| in_loop) else {
                    return Err(at(
                        line,
                        "\"vertex\" outside \"outer loop ... endloop\"".into(),
                    ));
                };
                let what = "the vertex coordinate";
                let x = number(line, words.next_if(|(l, _)| *l == line), what)?;
                let y = number(line, words.next_if(|(l, _)| *l == line), what)?;
                let z = number(line, words.next_if(|(l, _)| *l == line), what)?;
                v.push(Vec3::new(x, y, z));
            }
            "endloop" => {
                if !in_loop {
                    return Err(at(line, "\"endloop\" without \"outer loop\"".into()));
                }
                in_loop = false;
            }
            "endfacet" => {
                let Some((start, v)) = facet.take() else {
                    return Err(at(line, "\"endfacet\" without \"facet\"".into()));
                };
                if in_loop {
                    return Err(at(line, "\"endfacet\" before \"endloop\"".into()));
                }
                match v[..] {
                    [a, b, c] => weld.push([a, b, c]),
                    _ => {
                        return Err(at(
                            start,
                            format!(
                                "the facet has {} vertices; an STL facet has exactly 3",
                                v.len()
                            ),
                        ));
                    }
                }
            }
            _ => {
                return Err(at(
                    line,
                    format!(
                        "unexpected \"{}\" (expected facet, outer loop, vertex, endloop, \
                         endfacet or endsolid)",
                        escaped(word)
                    ),
                ));
            }
        }
    }
    if let Some((start, _)) = facet {
        return Err(at(
            start,
            "the file ends inside this facet (it is truncated)".into(),
        ));
    }
    Ok(weld)
}

/// Welds identical corners as facets come: one vertex per distinct position, numbered in
/// order of first use, found through an open-addressing table of vertex numbers (4 bytes a
/// slot, at most half full), keyed by the bits of the position they name.
struct Weld {
    positions: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    /// `vertex + 1` per slot, or 0 for an empty one; its length is a power of two.
    table: Vec<u32>,
}

/// The bits a corner is welded by: `-0.0` as `0.0`.
fn key(p: Vec3) -> [u32; 3] {
    let bits = |x: f32| if x == 0.0 { 0 } else { x.to_bits() };
    [bits(p.x), bits(p.y), bits(p.z)]
}

/// Two multiply-folds over the 96 bits of a key, which spread them over the low bits.
fn hash([x, y, z]: [u32; 3]) -> usize {
    let fold = |a: u64, b: u64| {
        let m = u128::from(a) * u128::from(b);
        (m as u64) ^ ((m >> 64) as u64)
    };
    let lo = u64::from(x) | u64::from(y) << 32;
    fold(
        lo ^ 0x243f_6a88_85a3_08d3,
        u64::from(z) ^ 0x1319_8a2e_0370_7344,
    ) as usize
}

impl Weld {
    /// For about `facets` facets (a closed mesh has about half as many vertices).
    fn new(facets: usize) -> Weld {
        Weld {
            positions: Vec::with_capacity(facets / 2 + 16),
            triangles: Vec::with_capacity(facets),
            table: vec![0; (facets + 16).next_power_of_two()],
        }
    }

    fn push(&mut self, tri: [Vec3; 3]) {
        let t = tri.map(|p| self.vertex(p));
        self.triangles.push(t);
    }

    /// The number of the vertex at `p`, added if new.
    fn vertex(&mut self, p: Vec3) -> u32 {
        let k = key(p);
        let mask = self.table.len() - 1;
        let mut slot = hash(k) & mask;
        loop {
            match self.table[slot] {
                0 => break,
                v if key(self.positions[v as usize - 1]) == k => return v - 1,
                _ => slot = (slot + 1) & mask,
            }
        }
        let v = self.positions.len() as u32;
        // `+ 0.0` makes `-0.0` the `0.0` it is welded with.
        self.positions.push(p + Vec3::ZERO);
        self.table[slot] = v + 1;
        if 2 * self.positions.len() > self.table.len() {
            self.grow();
        }
        v
    }

    /// Doubles the table.
    fn grow(&mut self) {
        let table = vec![0; 2 * self.table.len()];
        let mask = table.len() - 1;
        self.table = table;
        for (v, p) in self.positions.iter().enumerate() {
            let mut slot = hash(key(*p)) & mask;
            while self.table[slot] != 0 {
                slot = (slot + 1) & mask;
            }
            self.table[slot] = v as u32 + 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const REAL: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/real-meshes"
    );

    fn load(bytes: &[u8]) -> Result<Mesh, LoadError> {
        read(Path::new("t.stl"), bytes).map(|f| f.mesh)
    }

    fn err(bytes: &[u8]) -> LoadError {
        let e = load(bytes).expect_err("the file should be refused");
        assert!(!e.message.chars().any(char::is_control), "{e}");
        e
    }

    /// A binary STL of `tris` with an 80-byte header starting with `header`.
    fn binary(header: &[u8], tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
        let mut out = header.to_vec();
        out.resize(80, b' ');
        out.extend_from_slice(&(tris.len() as u32).to_le_bytes());
        for t in tris {
            out.extend_from_slice(&[0u8; 12]); // the normal, unused
            for v in t {
                for x in v {
                    out.extend_from_slice(&x.to_le_bytes());
                }
            }
            out.extend_from_slice(&[0xff, 0x7f]); // a colour, ignored
        }
        out
    }

    /// A tetrahedron: four triangles on four corners.
    const TETRA: [[[f32; 3]; 3]; 4] = [
        [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]],
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
        [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]],
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    ];

    fn check_tetra(m: &Mesh) {
        assert_eq!(
            m.positions(),
            &[Vec3::ZERO, Vec3::Y, Vec3::X, Vec3::Z],
            "welded in order of first use"
        );
        assert_eq!(m.triangles(), &[[0, 1, 2], [0, 2, 3], [0, 3, 1], [2, 1, 3]]);
        assert!(!m.has_normals());
    }

    fn ascii(tris: &[[[f32; 3]; 3]]) -> String {
        let mut s = "solid tetra\n".to_string();
        for t in tris {
            s += "  facet normal 0 0 0\n    outer loop\n";
            for v in t {
                s += &format!("      vertex {} {} {}\n", v[0], v[1], v[2]);
            }
            s += "    endloop\n  endfacet\n";
        }
        s + "endsolid tetra\n"
    }

    #[test]
    fn binary_and_ascii_are_welded_alike() {
        check_tetra(&load(&binary(b"made by a test", &TETRA)).unwrap());
        check_tetra(&load(ascii(&TETRA).as_bytes()).unwrap());
    }

    #[test]
    fn a_binary_header_starting_with_solid_is_still_binary() {
        let bytes = binary(b"solid part exported by SolidWorks", &TETRA);
        check_tetra(&load(&bytes).unwrap());
        // One byte short, it is neither; the message says what a binary file would need.
        let e = err(&bytes[..bytes.len() - 1]);
        assert_eq!(
            e.message,
            "neither a binary STL (the file has 283 bytes, but a binary STL of the 4 \
             triangles its header declares has 84 + 50 x 4 = 284 bytes) nor an ASCII STL \
             (it is not text); it may be truncated"
        );
    }

    #[test]
    fn ascii_in_any_case_with_crlf_tabs_and_several_solids() {
        let first = ascii(&TETRA[..2]).to_uppercase().replace('\n', "\r\n");
        let second = ascii(&TETRA[2..])
            .replace("  ", "\t")
            .replace("solid tetra", "Solid b");
        let m = load(format!("{first}{second}").as_bytes()).unwrap();
        check_tetra(&m);
        // A facet without a normal, and numbers in exponent form.
        let text = "solid\nfacet\nouter loop\nvertex 0 0 0\nvertex 1e0 0 0\nvertex 0 1.0E+00 0\n\
                    endloop\nendfacet\nendsolid";
        let m = load(text.as_bytes()).unwrap();
        assert_eq!(m.positions(), &[Vec3::ZERO, Vec3::X, Vec3::Y]);
    }

    #[test]
    fn minus_zero_and_zero_are_one_vertex() {
        let tris = [
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            [[-0.0, 0.0, -0.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]],
        ];
        let m = load(&binary(b"", &tris)).unwrap();
        assert_eq!(m.positions().len(), 4);
        assert_eq!(m.triangles(), &[[0, 1, 2], [0, 2, 3]]);
        assert!(m.positions()[0].x.is_sign_positive() && m.positions()[0].z.is_sign_positive());
        // Nearly equal is not equal.
        let tris = [
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            [
                [f32::from_bits(1), 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [1.0, 0.0, 0.0],
            ],
        ];
        assert_eq!(load(&binary(b"", &tris)).unwrap().positions().len(), 4);
    }

    #[test]
    fn ascii_errors_name_their_line() {
        let cases: [(&str, usize, &str); 8] = [
            (
                "solid\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n\
                 endfacet\nendsolid\n",
                2,
                "the facet has 2 vertices; an STL facet has exactly 3",
            ),
            (
                "solid\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
                 vertex 0 1 0\nvertex 1 1 0\nendloop\nendfacet\nendsolid\n",
                2,
                "the facet has 4 vertices",
            ),
            (
                "solid\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 zero 0\n",
                5,
                "the vertex coordinate \"zero\" is not a number",
            ),
            (
                "solid\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 nan 0\n",
                5,
                "the vertex coordinate \"nan\" is not finite",
            ),
            (
                "solid\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 1e39 0\n",
                5,
                "the vertex coordinate \"1e39\" is not finite",
            ),
            (
                "solid\nfacet normal 0 0 1\nouter loop\nvertex 0 0\nvertex 1 1 0\n",
                4,
                "fewer than 3 numbers",
            ),
            (
                "solid\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n",
                2,
                "the file ends inside this facet",
            ),
            ("solid x\n  fecet\n", 2, "unexpected \"fecet\""),
        ];
        for (text, line, msg) in cases {
            let e = err(text.as_bytes());
            assert_eq!(e.location, Some((line, 1)), "{text}: {e}");
            assert!(e.message.contains(msg), "{text}: {e}");
        }
    }

    #[test]
    fn no_facets_and_not_stl() {
        assert_eq!(
            err(b"solid empty\nendsolid empty\n").message,
            "the STL file has no facets"
        );
        assert_eq!(err(&binary(b"", &[])).message, "the STL file has no facets");
        let e = err(b"");
        assert!(
            e.message
                .contains("0 bytes, fewer than a binary STL's 84-byte header"),
            "{e}"
        );
        // Text with a terminal's escape in it is not text.
        let e = err(b"solid x\n  \x1b[2Jfacet\n");
        assert!(
            e.message.contains("nor an ASCII STL (it is not text)"),
            "{e}"
        );
        let e = err(b"ply\nformat ascii 1.0\n");
        assert!(
            e.message.contains("it does not start with \"solid\""),
            "{e}"
        );
        // A binary file declaring more triangles than it has.
        let mut bytes = binary(b"", &TETRA);
        bytes[80..84].copy_from_slice(&1_000_000u32.to_le_bytes());
        let e = err(&bytes);
        assert!(
            e.message.contains("84 + 50 x 1000000 = 50000084 bytes"),
            "{e}"
        );
        assert!(e.message.contains("the file has 284 bytes"), "{e}");
    }

    #[test]
    fn non_finite_binary_corners_are_placed() {
        let mut tris = TETRA;
        tris[2][1][0] = f32::INFINITY;
        let e = err(&binary(b"", &tris));
        assert_eq!(e.byte, Some(84 + 100));
        assert!(
            e.message
                .starts_with("facet 2: vertex 1 is not finite: (inf, 0, 1)"),
            "{e}"
        );
    }

    #[test]
    fn the_spider_in_ascii_and_binary() {
        let files = [
            "stl/Spider_ascii.stl",
            "stl/Spider_binary.stl",
            "derived/Spider_ascii.trimesh_binary.stl",
        ];
        let meshes: Vec<Mesh> = files
            .iter()
            .map(|f| {
                let bytes = std::fs::read(format!("{REAL}/{f}")).unwrap();
                load(&bytes).unwrap_or_else(|e| panic!("{f}: {e}"))
            })
            .collect();
        for (m, f) in meshes.iter().zip(files) {
            assert_eq!(m.triangles().len(), 1368, "{f}");
            assert_eq!(m.positions().len(), 722, "{f}");
            assert!(!m.has_normals(), "{f}");
            // The ASCII file's decimals and the binary files' f32s may round differently in
            // the last bit (the binary was not written from these decimals), so positions
            // agree to a few ulps; the welding and the triangles agree exactly.
            assert_eq!(m.triangles(), meshes[0].triangles(), "{f}");
            for (a, b) in m.positions().iter().zip(meshes[0].positions()) {
                let tolerance = 1e-6 * b.abs().max_element().max(1.0);
                assert!(
                    (*a - *b).abs().max_element() <= tolerance,
                    "{f}: {a} vs {b}"
                );
            }
        }
        // trimesh's binary holds exactly the ASCII file's values.
        assert_eq!(meshes[2].positions(), meshes[0].positions());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]

        #[test]
        fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
            let _ = load(&bytes);
        }

        #[test]
        fn random_words_never_panic(
            words in proptest::collection::vec(
                prop_oneof![
                    Just("solid"), Just("facet"), Just("normal"), Just("outer"), Just("loop"),
                    Just("vertex"), Just("endloop"), Just("endfacet"), Just("endsolid"),
                    Just("1"), Just("-2.5e3"), Just("nan"), Just("\n"), Just("x"),
                ],
                0..80,
            ),
        ) {
            let _ = load(words.join(" ").as_bytes());
        }

        #[test]
        fn binary_round_trip(
            tris in proptest::collection::vec(
                proptest::array::uniform3(proptest::array::uniform3(-2i8..3)),
                1..40,
            ),
        ) {
            let tris: Vec<[[f32; 3]; 3]> =
                tris.iter().map(|t| t.map(|v| v.map(f32::from))).collect();
            let m = load(&binary(b"solid", &tris)).unwrap();
            let a = load(ascii(&tris).as_bytes()).unwrap();
            prop_assert_eq!(&m, &a);
            for (t, tri) in m.triangles().iter().zip(&tris) {
                for k in 0..3 {
                    prop_assert_eq!(m.positions()[t[k] as usize], Vec3::from_array(tri[k]));
                }
            }
            let mut distinct: Vec<[i32; 3]> =
                tris.iter().flatten().map(|v| v.map(|x| x as i32)).collect();
            distinct.sort();
            distinct.dedup();
            prop_assert_eq!(m.positions().len(), distinct.len());
        }
    }
}
