//! A view's files: the PNG, depth as an EXR of camera-space distances and normals as an EXR
//! of world-space unit vectors; and the folder that becomes an input's output only when
//! complete.

use exr::prelude::{
    AnyChannel, AnyChannels, Encoding, FlatSamples, Image, Layer, LayerAttributes, WritableImage,
};
use std::path::{Path, PathBuf};

/// What the renderer gave for one view, copied out of its reused frame.
pub struct ViewPlanes {
    /// Image width and height.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// RGB or RGBA bytes.
    pub color: Vec<u8>,
    /// Whether `color` is RGBA.
    pub rgba: bool,
    /// Window depth in [0, 1] (1 where nothing was drawn), if asked.
    pub depth: Option<Vec<f32>>,
    /// Eye-space normals, XYZ, if asked.
    pub normal: Option<Vec<f32>>,
    /// The view's camera to world matrix, rows first.
    pub c2w: [[f32; 4]; 4],
    /// The view's near plane.
    pub near: f32,
    /// The view's far plane.
    pub far: f32,
}

/// The distance along the view axis (camera-space `-z`) of window depth `d` for an OpenGL
/// perspective projection with planes `near` and `far`; 0 where nothing was drawn (`d = 1`),
/// as nerfstudio reads a missing depth.
pub fn camera_depth(d: f32, near: f32, far: f32) -> f32 {
    if d >= 1.0 {
        return 0.0;
    }
    let (n, f) = (near as f64, far as f64);
    let ndc = 2.0 * d as f64 - 1.0;
    (2.0 * n * f / (f + n - ndc * (f - n))) as f32
}

/// The world-space normal of the eye-space normal `n` for the camera `c2w` (its rotation);
/// zero stays zero (nothing drawn).
pub fn world_normal(n: [f32; 3], c2w: &[[f32; 4]; 4]) -> [f32; 3] {
    let mut out = [0f32; 3];
    for (r, o) in out.iter_mut().enumerate() {
        *o = c2w[r][0] * n[0] + c2w[r][1] * n[1] + c2w[r][2] * n[2];
    }
    out
}

/// The compression of the EXR files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ExrCompression {
    /// None: the fastest, the largest.
    None,
    /// Run-length encoding in 64x64 tiles: nearly as fast, small where nothing was drawn.
    #[default]
    Rle,
    /// ZIP in blocks of 16 lines: the smallest, the slowest.
    Zip,
}

impl ExrCompression {
    /// Parses `none`, `rle` or `zip`.
    pub fn parse(s: &str) -> Result<Self, String> {
        match s {
            "none" => Ok(Self::None),
            "rle" => Ok(Self::Rle),
            "zip" => Ok(Self::Zip),
            _ => Err(format!(
                "unknown EXR compression \"{s}\"; expected none, rle or zip"
            )),
        }
    }

    fn encoding(self) -> Encoding {
        match self {
            Self::None => Encoding::UNCOMPRESSED,
            Self::Rle => Encoding::FAST_LOSSLESS,
            Self::Zip => Encoding::SMALL_LOSSLESS,
        }
    }
}

/// Encodes one float image as EXR (the same bytes every time): one channel `Y`, or three
/// `R`, `G`, `B`, from pixel-interleaved `values`, as 32-bit floats or (`half`) 16-bit.
pub fn encode_exr(
    width: u32,
    height: u32,
    values: &[f32],
    channels: usize,
    half: bool,
    compression: ExrCompression,
) -> Result<Vec<u8>, String> {
    let (w, h) = (width as usize, height as usize);
    let plane = |c: usize| {
        let it = values.iter().skip(c).step_by(channels).copied();
        if half {
            FlatSamples::F16(it.map(half::f16::from_f32).collect())
        } else {
            FlatSamples::F32(it.collect())
        }
    };
    let names: &[&str] = if channels == 1 {
        &["Y"]
    } else {
        &["R", "G", "B"]
    };
    let list = names
        .iter()
        .enumerate()
        .map(|(c, name)| AnyChannel::new(*name, plane(c)))
        .collect();
    let layer = Layer::new(
        (w, h),
        LayerAttributes::default(),
        compression.encoding(),
        AnyChannels::sort(list),
    );
    let mut out = std::io::Cursor::new(Vec::new());
    Image::from_layer(layer)
        .write()
        .non_parallel()
        .to_buffered(&mut out)
        .map_err(|e| format!("EXR encoding failed: {e}"))?;
    Ok(out.into_inner())
}

/// Encodes a view's files: `(file name, bytes)` for the PNG and the float images asked for.
/// Depth is written as 32-bit floats, normals as 16-bit (a unit vector needs no more).
pub fn encode_view(
    stem: &str,
    v: &ViewPlanes,
    compression: ExrCompression,
) -> Result<Vec<(String, Vec<u8>)>, String> {
    let png = if v.rgba {
        litpipe_io::image::encode_png_rgba(v.width, v.height, &v.color)
    } else {
        litpipe_io::image::encode_png(v.width, v.height, &v.color)
    }
    .map_err(|e| format!("PNG encoding failed: {e}"))?;
    let mut files = vec![(format!("{stem}.png"), png)];
    if let Some(d) = &v.depth {
        let z: Vec<f32> = d.iter().map(|&d| camera_depth(d, v.near, v.far)).collect();
        files.push((
            format!("{stem}-depth.exr"),
            encode_exr(v.width, v.height, &z, 1, false, compression)?,
        ));
    }
    if let Some(n) = &v.normal {
        let world: Vec<f32> = n
            .chunks_exact(3)
            .flat_map(|n| world_normal([n[0], n[1], n[2]], &v.c2w))
            .collect();
        files.push((
            format!("{stem}-normal.exr"),
            encode_exr(v.width, v.height, &world, 3, true, compression)?,
        ));
    }
    Ok(files)
}

/// The folder an input is written into before it is complete: `OUT/NAME.partial/`.
pub fn partial_dir(out: &Path, name: &str) -> PathBuf {
    out.join(format!("{name}.partial"))
}

/// Writes `bytes` to `dir/file` (the folder is private to one input until renamed, so a
/// plain write is enough: a killed run leaves only a `.partial` folder, never a finished one).
pub fn write_file(dir: &Path, file: &str, bytes: &[u8]) -> Result<(), String> {
    std::fs::write(dir.join(file), bytes).map_err(|e| format!("{}: {e}", dir.join(file).display()))
}

/// Makes `OUT/NAME.partial/` empty and ready.
pub fn fresh_partial(out: &Path, name: &str) -> Result<PathBuf, String> {
    let dir = partial_dir(out, name);
    if dir.exists() {
        std::fs::remove_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    Ok(dir)
}

/// Renames a complete `OUT/NAME.partial/` to `OUT/NAME/`, replacing an older `OUT/NAME/`.
pub fn finish(out: &Path, name: &str) -> Result<(), String> {
    let (from, to) = (partial_dir(out, name), out.join(name));
    if to.exists() {
        std::fs::remove_dir_all(&to).map_err(|e| format!("{}: {e}", to.display()))?;
    }
    std::fs::rename(&from, &to).map_err(|e| format!("{}: {e}", to.display()))
}

/// Removes an abandoned `OUT/NAME.partial/`, if any.
pub fn discard(out: &Path, name: &str) {
    let _ = std::fs::remove_dir_all(partial_dir(out, name));
}

/// Whether `OUT/NAME/` is a complete output: only complete ones are renamed into place, and
/// `transforms.json` is written last. Returns the number of views it holds.
pub fn complete_views(out: &Path, name: &str) -> Option<usize> {
    let text = std::fs::read_to_string(out.join(name).join("transforms.json")).ok()?;
    let json: serde_json::Value = serde_json::from_str(&text).ok()?;
    Some(json.get("frames")?.as_array()?.len())
}
