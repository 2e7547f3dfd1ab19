//! PNG output, written to a temporary file beside the target and renamed into place, so a
//! failed or interrupted write never leaves a partial image (and never clobbers an old one).

use crate::error::{ErrorKind, LoadError};
use std::io::Write;
use std::path::Path;

/// Encodes `rgb` (`3 * width * height` bytes, top row first) as an 8-bit RGB PNG.
pub fn encode_png(width: u32, height: u32, rgb: &[u8]) -> Result<Vec<u8>, png::EncodingError> {
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::Fast);
        let mut writer = encoder.write_header()?;
        writer.write_image_data(rgb)?;
    }
    Ok(out)
}

/// Encodes `rgba` (`4 * width * height` bytes, top row first, straight alpha) as an 8-bit
/// RGBA PNG.
pub fn encode_png_rgba(
    width: u32,
    height: u32,
    rgba: &[u8],
) -> Result<Vec<u8>, png::EncodingError> {
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, width, height);
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::Fast);
        let mut writer = encoder.write_header()?;
        writer.write_image_data(rgba)?;
    }
    Ok(out)
}

/// Writes a rendered frame as PNG to `path`, atomically: RGBA if it has an alpha plane
/// (`render.alpha`), RGB otherwise.
pub fn write_frame_png(path: &Path, frame: &litpipe::Frame) -> Result<(), LoadError> {
    let bytes = encode_frame_png(frame)
        .map_err(|e| LoadError::new(path, ErrorKind::Io, format!("PNG encoding failed: {e}")))?;
    write_atomically(path, &bytes)
}

/// Encodes a rendered frame as PNG, as [`write_frame_png`] writes it: RGBA if it has an alpha
/// plane (`render.alpha`), RGB otherwise.
pub fn encode_frame_png(frame: &litpipe::Frame) -> Result<Vec<u8>, png::EncodingError> {
    match frame.alpha {
        None => encode_png(frame.width, frame.height, &frame.color),
        Some(_) => encode_png_rgba(frame.width, frame.height, &frame.rgba()),
    }
}

/// Writes `bytes` to `path` atomically: a temporary file in the same folder, then a rename.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), LoadError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let file_name = path
        .file_name()
        .ok_or_else(|| LoadError::new(path, ErrorKind::Io, "is not a file name"))?;
    let tmp = dir.join(format!(
        ".{}.{}.tmp",
        file_name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        if e.kind() == std::io::ErrorKind::NotFound {
            LoadError::new(path, ErrorKind::NotFound, "the folder does not exist")
        } else {
            LoadError::io(path, &e)
        }
    })
}

/// Writes an RGB image as PNG to `path`, atomically.
pub fn write_png(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<(), LoadError> {
    let bytes = encode_png(width, height, rgb)
        .map_err(|e| LoadError::new(path, ErrorKind::Io, format!("PNG encoding failed: {e}")))?;
    write_atomically(path, &bytes)
}

/// Reads an 8-bit RGB or RGBA PNG into `(width, height, rgb)`.
pub fn read_png(path: &Path) -> Result<(u32, u32, Vec<u8>), LoadError> {
    let file = std::fs::File::open(path).map_err(|e| LoadError::io(path, &e))?;
    let bad = |e: png::DecodingError| {
        LoadError::new(path, ErrorKind::Invalid, format!("not a readable PNG: {e}"))
    };
    let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().map_err(bad)?;
    let mut buf = vec![0; reader.output_buffer_size().unwrap_or(0)];
    let info = reader.next_frame(&mut buf).map_err(bad)?;
    let data = &buf[..info.buffer_size()];
    let rgb = match info.color_type {
        png::ColorType::Rgb => data.to_vec(),
        png::ColorType::Rgba => data
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect(),
        png::ColorType::Grayscale => data.iter().flat_map(|&g| [g, g, g]).collect(),
        png::ColorType::GrayscaleAlpha => data
            .chunks_exact(2)
            .flat_map(|p| [p[0], p[0], p[0]])
            .collect(),
        png::ColorType::Indexed => {
            return Err(LoadError::new(
                path,
                ErrorKind::Invalid,
                "indexed PNGs are not supported",
            ));
        }
    };
    Ok((info.width, info.height, rgb))
}

/// Writes a float image as PFM (Portable Float Map), atomically: `channels` is 1 (`Pf`) or 3
/// (`PF`); `data` is row-major from the top row, as litpipe's frames are. PFM stores rows from
/// the bottom, little-endian when the scale is negative.
pub fn write_pfm(
    path: &Path,
    width: u32,
    height: u32,
    channels: usize,
    data: &[f32],
) -> Result<(), LoadError> {
    debug_assert!(channels == 1 || channels == 3);
    debug_assert_eq!(data.len(), width as usize * height as usize * channels);
    let magic = if channels == 3 { "PF" } else { "Pf" };
    let mut bytes = format!("{magic}\n{width} {height}\n-1.0\n").into_bytes();
    let row = width as usize * channels;
    for y in (0..height as usize).rev() {
        for v in &data[y * row..(y + 1) * row] {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    write_atomically(path, &bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pfm_has_header_and_bottom_up_rows() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x.pfm");
        write_pfm(&p, 1, 2, 1, &[1.0, 2.0]).unwrap();
        let b = std::fs::read(&p).unwrap();
        let header = b"Pf\n1 2\n-1.0\n";
        assert_eq!(&b[..header.len()], header);
        assert_eq!(&b[header.len()..header.len() + 4], &2.0f32.to_le_bytes());
    }

    #[test]
    fn png_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x.png");
        let rgb = [1u8, 2, 3, 4, 5, 6];
        write_png(&p, 2, 1, &rgb).unwrap();
        assert_eq!(read_png(&p).unwrap(), (2, 1, rgb.to_vec()));
    }
}
