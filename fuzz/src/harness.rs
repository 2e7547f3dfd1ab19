//! One fuzz input through one reader. Shared, by `#[path]`, by the afl targets (`fuzz/src/bin`)
//! and by `crates/litpipe-io/tests/fuzz_corpus.rs`, so that a file found by afl replays the same
//! way in the test. Only std and litpipe-io here.
//!
//! Input layout per target:
//! - `obj`: the OBJ's bytes, then optionally a NUL byte (`SPLIT`) and the bytes of the `.mtl`
//!   file: every `mtllib` name the OBJ gives opens those bytes (none without a NUL);
//! - `gltf`: the glTF JSON, then optionally NUL and the bytes of every external file it names
//!   (buffers, images);
//! - `glb`, `ply`, `stl`: the whole input is the file; a GLB's external files are missing;
//! - `scene`: the scene TOML (invalid UTF-8 replaced by U+FFFD), parsed with a base folder that
//!   does not exist, so a mesh file named by a scene is never found on disk.

use litpipe_io::mesh_file::{self, Files, Format};
use std::path::{Path, PathBuf};

/// What separates a file from the external file it names (`obj`, `gltf`).
pub const SPLIT: u8 = 0;

/// The folder a fuzzed scene's mesh paths are relative to: it does not exist.
pub const SCENE_BASE: &str = "/nonexistent/litpipe-fuzz";

/// The fuzz targets, one per reader.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// OBJ with its MTL.
    Obj,
    /// PLY.
    Ply,
    /// STL.
    Stl,
    /// glTF JSON with an external buffer.
    Gltf,
    /// GLB.
    Glb,
    /// Scene TOML.
    Scene,
}

impl Target {
    /// Every target, in the order the README lists them.
    pub const ALL: [Target; 6] = [
        Target::Obj,
        Target::Ply,
        Target::Stl,
        Target::Gltf,
        Target::Glb,
        Target::Scene,
    ];

    /// The target's name: its binary, its corpus folder `fuzz/corpus/<name>`.
    pub fn name(self) -> &'static str {
        match self {
            Target::Obj => "obj",
            Target::Ply => "ply",
            Target::Stl => "stl",
            Target::Gltf => "gltf",
            Target::Glb => "glb",
            Target::Scene => "scene",
        }
    }
}

/// In-memory neighbours of a fuzzed file: every name opens `bytes`, or none exists.
pub struct MemFiles<'a> {
    /// The bytes every name opens, or `None` for "no such file".
    pub bytes: Option<&'a [u8]>,
}

impl Files for MemFiles<'_> {
    fn read(&self, _name: &str) -> std::io::Result<Vec<u8>> {
        match self.bytes {
            Some(b) => Ok(b.to_vec()),
            None => Err(std::io::Error::new(
                std::io::ErrorKind::NotFound,
                "no such file",
            )),
        }
    }
    fn path(&self, name: &str) -> PathBuf {
        PathBuf::from(name)
    }
}

/// `data` cut at its first `SPLIT` byte: the file and, if there is one, its external file.
pub fn split(data: &[u8]) -> (&[u8], Option<&[u8]>) {
    match data.iter().position(|&b| b == SPLIT) {
        Some(i) => (&data[..i], Some(&data[i + 1..])),
        None => (data, None),
    }
}

fn mesh(format: Format, name: &str, data: &[u8], external: Option<&[u8]>) -> bool {
    let files = MemFiles { bytes: external };
    mesh_file::read(format, Path::new(name), data, &files).is_ok()
}

/// Reads `data` with `target`'s reader; whether it was accepted (the result is otherwise
/// discarded). Must never panic, hang or exhaust memory, whatever `data` is.
pub fn run(target: Target, data: &[u8]) -> bool {
    match target {
        Target::Obj => {
            let (obj, mtl) = split(data);
            mesh(Format::Obj, "fuzz.obj", obj, mtl)
        }
        Target::Gltf => {
            let (json, buffer) = split(data);
            mesh(Format::Gltf, "fuzz.gltf", json, buffer)
        }
        Target::Glb => mesh(Format::Glb, "fuzz.glb", data, None),
        Target::Ply => mesh(Format::Ply, "fuzz.ply", data, None),
        Target::Stl => mesh(Format::Stl, "fuzz.stl", data, None),
        Target::Scene => {
            let text = String::from_utf8_lossy(data);
            litpipe_io::scene_file::parse(&text, Path::new("fuzz.toml"), Path::new(SCENE_BASE))
                .is_ok()
        }
    }
}
