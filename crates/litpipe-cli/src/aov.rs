//! `--aov`: the equation's terms and the geometry as images of their own.

use litpipe::pipeline::output::encode;
use litpipe::{Encoding, Frame, Outputs};
use litpipe_io::LoadError;
use std::path::{Path, PathBuf};

/// One output variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Aov {
    Emission,
    Ambient,
    Diffuse,
    Specular,
    Normal,
    Position,
    Depth,
    Coverage,
    Linear,
    Light(usize),
}

const NAMES: &str =
    "ambient, diffuse, specular, emission, normal, position, depth, coverage, linear, light:K";

/// Parses the `--aov` list.
pub fn parse(list: &[String]) -> Result<Vec<Aov>, String> {
    list.iter()
        .filter(|s| !s.is_empty())
        .map(|s| {
            Ok(match s.as_str() {
                "emission" => Aov::Emission,
                "ambient" => Aov::Ambient,
                "diffuse" => Aov::Diffuse,
                "specular" => Aov::Specular,
                "normal" => Aov::Normal,
                "position" => Aov::Position,
                "depth" => Aov::Depth,
                "coverage" => Aov::Coverage,
                "linear" => Aov::Linear,
                other => match other.strip_prefix("light:").map(str::parse::<usize>) {
                    Some(Ok(k)) => Aov::Light(k),
                    _ => {
                        return Err(format!(
                            "--aov: unknown output \"{other}\"; the outputs are: {NAMES}"
                        ));
                    }
                },
            })
        })
        .collect()
}

/// The frame planes the list needs.
pub fn outputs(aovs: &[Aov]) -> Outputs {
    let mut o = Outputs::default();
    for a in aovs {
        match a {
            Aov::Emission | Aov::Ambient | Aov::Diffuse | Aov::Specular => o.terms = true,
            Aov::Normal => o.normal = true,
            Aov::Position => o.position = true,
            Aov::Depth => o.depth = true,
            Aov::Coverage => o.coverage = true,
            Aov::Linear => o.linear = true,
            Aov::Light(k) => {
                o.terms = true;
                o.light = Some(*k);
            }
        }
    }
    o
}

fn name(a: Aov) -> String {
    match a {
        Aov::Light(k) => format!("light{k}"),
        other => format!("{other:?}").to_lowercase(),
    }
}

fn sibling(output: &Path, suffix: &str, ext: &str) -> PathBuf {
    let stem = output
        .file_stem()
        .map_or("render".into(), |s| s.to_string_lossy().to_string());
    output.with_file_name(format!("{stem}-{suffix}.{ext}"))
}

/// Writes every requested variable beside `output`, as a viewable PNG and as PFM floats.
pub fn write_all(
    aovs: &[Aov],
    frame: &Frame,
    output: &Path,
    encoding: Encoding,
) -> Result<(), LoadError> {
    let (w, h) = (frame.width, frame.height);
    for &a in aovs {
        let terms = frame.terms.as_ref();
        // (float values, channels, bytes for viewing)
        let (values, channels): (Vec<f32>, usize) = match a {
            Aov::Emission => (terms.unwrap().emission.clone(), 3),
            Aov::Ambient => (terms.unwrap().ambient.clone(), 3),
            Aov::Diffuse => (terms.unwrap().diffuse.clone(), 3),
            Aov::Specular => (terms.unwrap().specular.clone(), 3),
            Aov::Light(_) => (terms.unwrap().light.clone().unwrap_or_default(), 3),
            Aov::Linear => (frame.linear.clone().unwrap_or_default(), 3),
            Aov::Normal => (frame.normal.clone().unwrap_or_default(), 3),
            Aov::Position => (frame.position.clone().unwrap_or_default(), 3),
            Aov::Depth => (frame.depth.clone().unwrap_or_default(), 1),
            Aov::Coverage => (
                frame
                    .coverage
                    .as_ref()
                    .map(|c| c.iter().map(|&v| v as f32).collect())
                    .unwrap_or_default(),
                1,
            ),
        };
        let bytes: Vec<u8> = match a {
            // Normals as colours: 0.5 + 0.5 n, the usual normal-map look.
            Aov::Normal => values
                .iter()
                .map(|&v| {
                    if v == 0.0 {
                        0
                    } else {
                        ((0.5 + 0.5 * v).clamp(0.0, 1.0) * 255.0).round() as u8
                    }
                })
                .collect(),
            // Depth, position and coverage are stretched over their range to be visible.
            Aov::Depth | Aov::Position | Aov::Coverage => {
                let (lo, hi) = values
                    .iter()
                    .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &v| {
                        (lo.min(v), hi.max(v))
                    });
                let span = if hi > lo { hi - lo } else { 1.0 };
                let scaled: Vec<u8> = values
                    .iter()
                    .map(|&v| (((v - lo) / span) * 255.0).round() as u8)
                    .collect();
                if channels == 1 {
                    scaled.iter().flat_map(|&g| [g, g, g]).collect()
                } else {
                    scaled
                }
            }
            _ => values
                .chunks_exact(3)
                .flat_map(|c| encode(litpipe::glam::Vec3::new(c[0], c[1], c[2]), encoding))
                .collect(),
        };
        let n = name(a);
        litpipe_io::image::write_png(&sibling(output, &n, "png"), w, h, &bytes)?;
        litpipe_io::image::write_pfm(&sibling(output, &n, "pfm"), w, h, channels, &values)?;
    }
    Ok(())
}
