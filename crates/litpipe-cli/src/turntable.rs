//! `litpipe turntable`: one mesh turning about +y, as an animated GIF or PNG (APNG), with the
//! batch's orbit views.

use crate::Failure;
use clap::Args;
use litpipe::scene::Scene;
use litpipe::{Frame, Outputs, Renderer};
use litpipe_batch::views::{self, Views};
use std::path::PathBuf;

#[derive(Args)]
pub struct TurntableArgs {
    /// A mesh file (.obj, .ply, .stl, .gltf, .glb) or a scene file (.toml; its objects are
    /// framed like a mesh's).
    model: PathBuf,
    /// Output: .gif (256 colours a frame) or .png (an animated PNG, lossless).
    #[arg(short, long, default_value = "spin.gif")]
    output: PathBuf,
    /// Frames in one turn.
    #[arg(long, default_value_t = 36)]
    frames: usize,
    /// Degrees above the horizontal.
    #[arg(long, default_value_t = views::DEFAULT_ELEVATION, allow_negative_numbers = true)]
    elevation: f32,
    /// Frames per second.
    #[arg(long, default_value_t = 15)]
    fps: u16,
    /// Image width in pixels.
    #[arg(long, default_value_t = 320)]
    width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 320)]
    height: u32,
    /// Samples per pixel: 1, 2, 4, 8 or 16.
    #[arg(long, default_value_t = 4)]
    samples: u32,
    /// Worker threads (default: all cores).
    #[arg(long, default_value_t = 0)]
    threads: usize,
}

enum Kind {
    Gif,
    Apng,
}

pub fn run(a: TurntableArgs) -> Result<(), Failure> {
    let ext = a
        .output
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let kind = match ext.as_deref() {
        Some("gif") => Kind::Gif,
        Some("png" | "apng") => Kind::Apng,
        _ => {
            return Err(Failure(format!(
                "{}: the output must end in .gif or .png (animated PNG)",
                a.output.display()
            )));
        }
    };
    if a.fps == 0 || a.fps > 100 {
        return Err(Failure(format!("--fps must be 1..=100, got {}", a.fps)));
    }
    if matches!(kind, Kind::Gif) && (a.width > u16::MAX as u32 || a.height > u16::MAX as u32) {
        return Err(Failure("a GIF is at most 65535 pixels on a side".into()));
    }
    let orbit = Views::parse(&format!("orbit:{}:{}", a.frames, a.elevation)).map_err(|e| {
        Failure(
            e.replace("--views orbit:", "--frames/--elevation: orbit:")
                .to_string(),
        )
    })?;
    let mut scene = Scene {
        render: litpipe::RenderSettings {
            width: a.width,
            height: a.height,
            samples: a.samples,
            ..Default::default()
        },
        ambient: litpipe_io::framing::AMBIENT,
        ..Default::default()
    };
    litpipe::validate::scene(&scene).map_err(|e| Failure(format!("command line: {e}")))?;
    let (loaded, warnings) = litpipe_io::load_scene_or_mesh_from(
        &a.model,
        scene.render.clone(),
        litpipe_io::framing::View::default(),
    )?;
    for w in warnings {
        eprintln!("litpipe: warning: {w}");
    }
    scene.objects = loaded.objects;
    let bounds = litpipe_io::framing::bounds(&scene.objects);
    let renderer = Renderer::new(a.threads).map_err(|e| Failure(e.to_string()))?;
    let mut frame = Frame::default();
    let mut images = Vec::with_capacity(a.frames);
    for cam in orbit.cameras(bounds, &scene.render) {
        (scene.camera, scene.lights) = views::camera_and_lights(&cam, orbit.fov_y());
        renderer
            .render_into(&scene, Outputs::default(), &mut frame)
            .map_err(|e| Failure(format!("{}: {e}", a.model.display())))?;
        images.push(frame.color.clone());
    }
    let bytes = match kind {
        Kind::Gif => encode_gif(a.width as u16, a.height as u16, a.fps, &images),
        Kind::Apng => encode_apng(a.width, a.height, a.fps, &images),
    }
    .map_err(|e| Failure(format!("{}: {e}", a.output.display())))?;
    litpipe_io::image::write_atomically(&a.output, &bytes)?;
    Ok(())
}

fn encode_gif(w: u16, h: u16, fps: u16, images: &[Vec<u8>]) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    {
        let mut enc = gif::Encoder::new(&mut out, w, h, &[]).map_err(|e| e.to_string())?;
        enc.set_repeat(gif::Repeat::Infinite)
            .map_err(|e| e.to_string())?;
        for rgb in images {
            // NeuQuant at speed 10: a palette of its own per frame.
            let mut f = gif::Frame::from_rgb_speed(w, h, rgb, 10);
            f.delay = (100 / fps).max(1);
            enc.write_frame(&f).map_err(|e| e.to_string())?;
        }
    }
    Ok(out)
}

fn encode_apng(w: u32, h: u32, fps: u16, images: &[Vec<u8>]) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Fast);
        enc.set_animated(images.len() as u32, 0)
            .map_err(|e| e.to_string())?;
        enc.set_frame_delay(1, fps).map_err(|e| e.to_string())?;
        let mut writer = enc.write_header().map_err(|e| e.to_string())?;
        for rgb in images {
            writer.write_image_data(rgb).map_err(|e| e.to_string())?;
        }
        writer.finish().map_err(|e| e.to_string())?;
    }
    Ok(out)
}
