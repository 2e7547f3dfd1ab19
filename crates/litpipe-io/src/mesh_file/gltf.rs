//! glTF 2.0 files, as JSON (`.gltf`) or in the binary container (`.glb`, told by its magic
//! `glTF`, not by the extension), through the `gltf` crate's JSON model (`gltf::json`).
//!
//! What is read: the default scene (or scene 0, or with no scenes every root node), with its
//! hierarchy of `matrix` or TRS transforms composed parent × child and applied to the
//! positions (normals by the inverse transpose, renormalised; a node whose world matrix
//! mirrors, with a negative determinant, has its triangles' winding flipped so that front
//! faces stay counter-clockwise). A mesh used by several nodes is drawn once per node. Every
//! triangle primitive (`TRIANGLES`, `TRIANGLE_STRIP`, `TRIANGLE_FAN`; points and lines are
//! skipped with a warning), indexed by u8, u16 or u32 or not at all, with `POSITION`,
//! `NORMAL`, `COLOR_0` (alpha dropped) and `TEXCOORD_0` (flipped to `v' = 1 - v`, since the
//! core's `(0, 0)` is the image's bottom-left and glTF's its top-left), as floats or
//! normalized integers (and plain integers, `KHR_mesh_quantization`), dense or sparse. All
//! primitives are merged into one mesh with one material id per triangle; the materials are
//! mapped onto the lecture's equation as `docs/gltf-materials.md` says (see [`material`]).
//!
//! Ignored: cameras, lights, skins, morph targets, animations (the rest pose is drawn), alpha
//! modes (everything is opaque), texture coordinates other than `TEXCOORD_0`, and
//! `KHR_texture_transform` (read, not applied: textures are not applied yet).
//!
//! Hostile files: the JSON is deserialised by serde into `gltf::json::Root` without the
//! crate's validation (which indexes `accessors` with a POSITION index it has not checked, and
//! rejects the legacy `"byteStride": 0`); every index this reader follows is looked up with
//! `get`, every accessor is checked against its view and every view against its buffer, every
//! buffer's `byteLength` against the bytes present, all before reading. The node hierarchy
//! must be a forest (a node reached twice is an error, so cycles and exponential sharing are
//! too), and the drawn mesh may have at most [`scene::MAX_ELEMENTS`] vertices and triangles.

mod accessor;
mod material;
mod scene;
#[cfg(test)]
mod tests;

use super::{Files, MeshFile};
use crate::error::{ErrorKind, LoadError, escaped};
use accessor::{Layout, Span};
use gltf::json;
use scene::{assemble, draws, plan};
use std::borrow::Cow;
use std::path::Path;

/// The extensions that litpipe reads, or that change nothing it reads, when a file requires
/// them.
const SUPPORTED_EXTENSIONS: &[&str] = &[
    "KHR_materials_pbrSpecularGlossiness",
    "KHR_materials_unlit",
    "KHR_materials_emissive_strength",
    "KHR_texture_transform",
    "KHR_mesh_quantization",
];

/// What the checks need: the file's name for messages, its JSON, and the limits.
struct Ctx<'a> {
    path: &'a Path,
    root: &'a json::Root,
    limits: Limits,
}

/// Bounds on what a file can make the reader allocate beyond its own bytes.
#[derive(Debug, Clone, Copy)]
struct Limits {
    /// Bytes of zeros that sparse accessors without a buffer view may declare: 64 times the
    /// file's size, plus 1 MiB.
    zeros: usize,
    /// Vertices, and triangles, the drawn mesh may have: [`scene::MAX_ELEMENTS`], or fewer
    /// where the caller's [`Files::max_elements`] says.
    elements: usize,
}

impl Ctx<'_> {
    fn invalid(&self, message: impl Into<String>) -> LoadError {
        LoadError::new(self.path, ErrorKind::Invalid, message)
    }

    /// Checks that `count` elements of `element` bytes at `offset` in buffer view `view`, `stride`
    /// apart (the view's `byteStride` where `strided`, else tightly packed), fit in the view,
    /// and the view in its buffer's declared length. `user` names the reader in messages.
    fn span(
        &self,
        user: &str,
        view: usize,
        offset: u128,
        count: u128,
        element: u128,
        strided: bool,
    ) -> Result<Span, LoadError> {
        let Some(v) = self.root.buffer_views.get(view) else {
            return Err(self.invalid(format!(
                "{user}: bufferView {view} does not exist (the file has {})",
                self.root.buffer_views.len()
            )));
        };
        let (view_start, view_len) = self.view_range(view, v)?;
        let stride = match v.byte_stride {
            Some(s) if strided && s.0 != 0 => s.0 as u128,
            _ => element,
        };
        if stride < element {
            return Err(self.invalid(format!(
                "bufferViews[{view}]: byteStride {stride} is less than the {element} bytes of \
                 an element of {user}"
            )));
        }
        let need = match count {
            0 => 0,
            n => offset + stride * (n - 1) + element,
        };
        if need > view_len {
            return Err(self.invalid(format!(
                "{user}: count {count} needs {need} bytes but bufferView {view} has {view_len}"
            )));
        }
        Ok(Span {
            buffer: v.buffer.value(),
            offset: (view_start + offset) as usize,
            stride: stride as usize,
        })
    }

    /// The start and length of buffer view `index` in its buffer, checked against the buffer's
    /// declared length.
    fn view_range(&self, index: usize, v: &json::buffer::View) -> Result<(u128, u128), LoadError> {
        let b = v.buffer.value();
        let Some(buffer) = self.root.buffers.get(b) else {
            return Err(self.invalid(format!(
                "bufferViews[{index}]: buffer {b} does not exist (the file has {})",
                self.root.buffers.len()
            )));
        };
        let start = v.byte_offset.map_or(0, |o| u128::from(o.0));
        let len = u128::from(v.byte_length.0);
        let buffer_len = u128::from(buffer.byte_length.0);
        if start + len > buffer_len {
            return Err(self.invalid(format!(
                "bufferViews[{index}]: bytes {start} to {} are past the end of buffer {b}, \
                 whose byteLength is {buffer_len}",
                start + len
            )));
        }
        Ok((start, len))
    }
}

/// Reads `bytes`, a glTF JSON or GLB file; `path` names it in messages and `files` opens its
/// external buffers and images.
pub(crate) fn read(path: &Path, bytes: &[u8], files: &dyn Files) -> Result<MeshFile, LoadError> {
    let (json_bytes, json_at, bin) = if bytes.starts_with(b"glTF") {
        let glb = glb(path, bytes)?;
        (glb.json, Some(glb.json_at), glb.bin)
    } else {
        let text = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
        (text, None, None)
    };
    let root = parse_json(path, json_bytes, json_at)?;
    check_extensions(path, &root)?;
    let ctx = Ctx {
        path,
        root: &root,
        limits: Limits {
            zeros: bytes.len().saturating_mul(64).saturating_add(1 << 20),
            elements: files.max_elements().min(scene::MAX_ELEMENTS),
        },
    };
    let draws = draws(&ctx)?;
    let mut warnings = Vec::new();
    let plans = plan(&ctx, &draws, &mut warnings)?;

    // The buffers: the geometry's must all be there; an image's missing buffer only loses the
    // texture.
    let mut needed = vec![false; root.buffers.len()];
    for p in &plans {
        for b in p.layouts().flat_map(Layout::buffers) {
            needed[b] = true;
        }
    }
    let mut loaded: Vec<Option<Cow<[u8]>>> = vec![None; root.buffers.len()];
    for (i, _) in needed.iter().enumerate().filter(|(_, n)| **n) {
        loaded[i] = Some(load_buffer(&ctx, i, bin, files)?);
    }
    for b in material::image_buffers(&ctx) {
        if loaded[b].is_none() {
            match load_buffer(&ctx, b, bin, files) {
                Ok(data) => loaded[b] = Some(data),
                Err(e) => warnings.push(format!("{e}; the textures in it are not kept")),
            }
        }
    }
    let buffers: Vec<&[u8]> = loaded.iter().map(|b| b.as_deref().unwrap_or(&[])).collect();
    let have: Vec<bool> = loaded.iter().map(Option::is_some).collect();

    let materials: Vec<super::FileMaterial> = root
        .materials
        .iter()
        .enumerate()
        .map(|(i, m)| material::convert(&ctx, i, m, &buffers, &have, files, &mut warnings))
        .collect();
    // A primitive without a material takes the caller's default material (the scene's
    // default, or the quick look's neutral one), as a PLY, STL or OBJ without materials does,
    // so that the same mesh renders the same from every format; glTF's own default material
    // (white, fully metallic and rough) would make such files look unlike the others.
    let default_id = u32::MAX;
    let mesh = assemble(&ctx, &draws, &plans, &buffers, default_id)?;
    // No ids: every triangle takes material 0, or the default when there is none.
    let material_ids = match mesh.material_ids.uniform() {
        Some(id) if id == 0 || (materials.is_empty() && id == default_id) => Vec::new(),
        _ => mesh.material_ids.into_vec(),
    };
    Ok(MeshFile {
        mesh: mesh.mesh,
        material_ids,
        materials,
        warnings,
    })
}

/// A GLB file's chunks.
struct Glb<'a> {
    json: &'a [u8],
    /// The byte offset of the JSON chunk's data in the file.
    json_at: u64,
    bin: Option<&'a [u8]>,
}

const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;

/// Splits a GLB file into its JSON and BIN chunks, checking every length.
fn glb<'a>(path: &Path, bytes: &'a [u8]) -> Result<Glb<'a>, LoadError> {
    let bad = |at: usize, message: String| {
        LoadError::at_byte(path, at as u64, ErrorKind::Invalid, message)
    };
    let word = |at: usize| {
        bytes
            .get(at..at + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    let (Some(version), Some(length)) = (word(4), word(8)) else {
        return Err(bad(
            bytes.len(),
            format!(
                "the GLB header needs 12 bytes but the file has {}",
                bytes.len()
            ),
        ));
    };
    if version != 2 {
        return Err(bad(
            4,
            format!("GLB version {version}; litpipe reads version 2"),
        ));
    }
    let length = length as usize;
    if length > bytes.len() {
        return Err(bad(
            8,
            format!(
                "the GLB header declares {length} bytes but the file has {}",
                bytes.len()
            ),
        ));
    }
    let bytes = &bytes[..length];
    let mut at = 12;
    let mut json = None;
    let mut bin = None;
    while at < length {
        let header = if at + 8 <= length {
            (word(at), word(at + 4))
        } else {
            (None, None)
        };
        let (Some(len), Some(kind)) = header else {
            return Err(bad(
                at,
                format!(
                    "a GLB chunk header needs 8 bytes but {} are left",
                    length - at
                ),
            ));
        };
        let len = len as usize;
        if !len.is_multiple_of(4) {
            return Err(bad(
                at,
                format!("GLB chunk length {len} is not a multiple of 4"),
            ));
        }
        let start = at + 8;
        if len > length - start {
            return Err(bad(
                at,
                format!(
                    "a GLB chunk of {len} bytes runs past the end of the file ({length} bytes)"
                ),
            ));
        }
        let data = &bytes[start..start + len];
        match kind {
            CHUNK_JSON if json.is_none() => json = Some((data, start as u64)),
            _ if json.is_none() => {
                return Err(bad(at, "the first GLB chunk is not JSON".to_string()));
            }
            CHUNK_BIN if bin.is_none() => bin = Some(data),
            // Other chunks (and repeated ones) are to be ignored.
            _ => {}
        }
        at = start + len;
    }
    let Some((json, json_at)) = json else {
        return Err(bad(12, "the GLB file has no JSON chunk".to_string()));
    };
    Ok(Glb { json, json_at, bin })
}

/// Deserialises the JSON; `at` is the byte offset of the JSON in a GLB file.
fn parse_json(path: &Path, json: &[u8], at: Option<u64>) -> Result<json::Root, LoadError> {
    let mut root: json::Root = json::deserialize::from_slice(json).map_err(|e| {
        let mut message = e.to_string();
        if let Some(cut) = message.rfind(" at line ") {
            message.truncate(cut);
        }
        let message = format!("invalid glTF JSON: {}", escaped(&message));
        match (e.line(), at) {
            (0, _) => LoadError::new(path, ErrorKind::Invalid, message),
            (line, None) => LoadError {
                location: Some((line, e.column().max(1))),
                ..LoadError::new(path, ErrorKind::Invalid, message)
            },
            (line, Some(at)) => {
                let offset = offset_of(json, line, e.column());
                LoadError::at_byte(path, at + offset as u64, ErrorKind::Invalid, message)
            }
        }
    })?;
    // The legacy "byteStride": 0 means tightly packed, as no byteStride does.
    for view in &mut root.buffer_views {
        if view.byte_stride.is_some_and(|s| s.0 == 0) {
            view.byte_stride = None;
        }
    }
    Ok(root)
}

/// The byte offset of 1-based `line` and `column` in `text`.
fn offset_of(text: &[u8], line: usize, column: usize) -> usize {
    let start = if line <= 1 {
        0
    } else {
        text.iter()
            .enumerate()
            .filter(|(_, b)| **b == b'\n')
            .nth(line - 2)
            .map_or(text.len(), |(i, _)| i + 1)
    };
    (start + column.saturating_sub(1)).min(text.len())
}

fn check_extensions(path: &Path, root: &json::Root) -> Result<(), LoadError> {
    for (i, name) in root.extensions_required.iter().enumerate() {
        if !SUPPORTED_EXTENSIONS.contains(&name.as_str()) {
            return Err(LoadError::new(
                path,
                ErrorKind::Invalid,
                format!(
                    "extensionsRequired[{i}]: the file requires the extension \"{}\", which \
                     litpipe does not read (it reads {})",
                    escaped(name),
                    SUPPORTED_EXTENSIONS.join(", ")
                ),
            ));
        }
    }
    Ok(())
}

/// A buffer's bytes: the GLB BIN chunk, a data URI's, or an external file's, checked to hold
/// at least its `byteLength` and cut to it.
fn load_buffer<'a>(
    ctx: &Ctx,
    index: usize,
    bin: Option<&'a [u8]>,
    files: &dyn Files,
) -> Result<Cow<'a, [u8]>, LoadError> {
    let buffer = &ctx.root.buffers[index];
    let me = format!("buffers[{index}]");
    let data: Cow<[u8]> = match buffer.uri.as_deref() {
        None => match bin {
            Some(bin) if index == 0 => Cow::Borrowed(bin),
            Some(_) => {
                return Err(ctx.invalid(format!(
                    "{me} has no uri, and only buffer 0 can be the GLB's BIN chunk"
                )));
            }
            None => {
                return Err(
                    ctx.invalid(format!("{me} has no uri and the file has no GLB BIN chunk"))
                );
            }
        },
        Some(uri) => match data_uri(uri) {
            Some(parsed) => Cow::Owned(
                parsed
                    .map_err(|e| ctx.invalid(format!("{me}: the data URI {e}")))?
                    .1,
            ),
            None => {
                let name = uri_path(uri);
                let shown = files.path(&name);
                let data = files.read(&name).map_err(|e| {
                    let io = LoadError::io(&shown, &e);
                    let message = format!(
                        "{me}: cannot read \"{}\": {}",
                        escaped(&shown.display().to_string()),
                        io.message
                    );
                    LoadError::new(ctx.path, io.kind, message)
                })?;
                Cow::Owned(data)
            }
        },
    };
    let declared = buffer.byte_length.0;
    if (data.len() as u64) < declared {
        return Err(ctx.invalid(format!(
            "{me}: byteLength is {declared} but the buffer has {} bytes",
            data.len()
        )));
    }
    Ok(match data {
        Cow::Borrowed(b) => Cow::Borrowed(&b[..declared as usize]),
        Cow::Owned(mut v) => {
            v.truncate(declared as usize);
            Cow::Owned(v)
        }
    })
}

/// A data URI's MIME type (where it gives one) and bytes.
type DataUri = (Option<String>, Vec<u8>);

/// A `data:` URI's MIME type and bytes (`None` when `uri` is not a data URI), or what is
/// wrong with it.
fn data_uri(uri: &str) -> Option<Result<DataUri, String>> {
    use base64::Engine;
    let rest = uri.strip_prefix("data:")?;
    let Some((meta, payload)) = rest.split_once(',') else {
        return Some(Err("has no comma".to_string()));
    };
    let Some(mime) = meta.strip_suffix(";base64") else {
        return Some(Err("is not base64 (no \";base64\")".to_string()));
    };
    let mime = mime.split(';').next().filter(|m| !m.is_empty());
    let engine = base64::engine::GeneralPurpose::new(
        &base64::alphabet::STANDARD,
        base64::engine::GeneralPurposeConfig::new()
            .with_decode_padding_mode(base64::engine::DecodePaddingMode::Indifferent)
            .with_decode_allow_trailing_bits(true),
    );
    Some(
        engine
            .decode(payload.trim_end())
            .map(|data| (mime.map(str::to_string), data))
            .map_err(|e| format!("is not valid base64 ({e})")),
    )
}

/// A relative URI as a file name: percent-decoded.
fn uri_path(uri: &str) -> String {
    percent_encoding::percent_decode_str(uri)
        .decode_utf8_lossy()
        .into_owned()
}
