//! The command line as a user meets it: exit status, one clear error line, no partial files.
#![allow(clippy::needless_range_loop)] // Parallel arrays read clearest by index.

mod common;

use common::litpipe;
use std::path::{Path, PathBuf};

fn scenes() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes"))
}

/// Runs a failing render of `scene_text` (written to `scene.toml`) and returns stderr,
/// checking the exit status, that stderr is one line with no panic, and that no output appears.
fn fails(scene_text: &str, extra: &[(&str, &str)]) -> String {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("scene.toml"), scene_text).unwrap();
    for (name, text) in extra {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    let out = litpipe(&["render", "scene.toml", "-o", "out.png"], dir.path());
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!out.status.success(), "expected failure; stderr: {stderr}");
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "one line: {stderr}");
    assert!(
        !stderr.contains("panicked") && !stderr.contains("RUST_BACKTRACE"),
        "{stderr}"
    );
    assert!(
        !dir.path().join("out.png").exists(),
        "no output file on failure"
    );
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name())
        .collect();
    assert!(
        leftovers
            .iter()
            .all(|n| !n.to_string_lossy().ends_with(".tmp")),
        "no temporary files: {leftovers:?}"
    );
    stderr
}

const GOOD: &str = r#"
[render]
width = 32
height = 24
[materials.red]
color = [1.0, 0.0, 0.0]
[[objects]]
mesh = "sphere"
material = "red"
"#;

#[test]
fn no_arguments_renders_the_room() {
    let dir = tempfile::tempdir().unwrap();
    let out = litpipe(&[], dir.path());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (w, h, rgb) = litpipe_io::image::read_png(&dir.path().join("render.png")).unwrap();
    assert_eq!((w, h), (800, 600));
    assert!(rgb.iter().any(|&b| b > 0));
}

#[test]
fn renders_a_scene_file_with_overrides() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.toml"), GOOD).unwrap();
    let out = litpipe(
        &[
            "render",
            "s.toml",
            "-o",
            "x.png",
            "--width",
            "40",
            "--shading",
            "flat",
            "--threads",
            "1",
        ],
        dir.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (w, h, _) = litpipe_io::image::read_png(&dir.path().join("x.png")).unwrap();
    assert_eq!((w, h), (40, 24));
}

#[test]
fn renders_a_mesh_file_framed_automatically() {
    let dir = tempfile::tempdir().unwrap();
    // A cube of quads far from the origin, with one degenerate triangle that must be skipped.
    let obj = "v 10 10 10\nv 12 10 10\nv 12 12 10\nv 10 12 10\nv 10 10 12\nv 12 10 12\nv 12 12 12\nv 10 12 12\n\
               f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\nf 1 1 2\n";
    std::fs::write(dir.path().join("cube.obj"), obj).unwrap();
    let out = litpipe(
        &["render", "cube.obj", "--width", "64", "--height", "48"],
        dir.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (_, _, rgb) = litpipe_io::image::read_png(&dir.path().join("render.png")).unwrap();
    // The mesh is framed: the centre pixel is on it, the corner is background.
    let centre = 3 * (24 * 64 + 32);
    assert_ne!(
        &rgb[centre..centre + 3],
        &[0, 0, 0],
        "the framed mesh covers the centre"
    );
    assert!(rgb[centre] > 40, "and it is lit");
    assert_eq!(&rgb[0..3], &[0, 0, 0]);
}

#[test]
fn bench_prints_one_json_object() {
    let out = litpipe(
        &[
            "bench", "room", "--frames", "3", "--warmup", "1", "--width", "64", "--height", "48",
        ],
        &scenes(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in ["frames", "ms_median", "ms_min", "triangles", "pixels"] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    assert_eq!(v["frames"], 3);
    assert_eq!(v["pixels"], 64 * 48);
    // Stage times are parts of a frame: each between 0 and the slowest frame.
    let stages = &v["stage_ms_median"];
    for k in ["vertex", "setup", "tiles"] {
        let t = stages[k].as_f64().expect("a stage time");
        assert!(t >= 0.0 && t <= v["ms_max"].as_f64().unwrap(), "{k}: {v}");
    }
    // The framebuffer is RGBA8 and 32-bit depth; the room's meshes are not empty.
    let memory = &v["memory"];
    assert_eq!(memory["framebuffer_bytes"], 8 * 64 * 48);
    assert!(memory["mesh_bytes"].as_u64().unwrap() > 0);
    if cfg!(target_os = "linux") {
        assert!(memory["peak_rss_bytes"].as_u64().unwrap() > 0, "{v}");
    }
}

#[test]
fn missing_scene_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = litpipe(&["render", "nope.toml", "-o", "out.png"], dir.path());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains("nope.toml: no such file"), "{stderr}");
    assert!(!dir.path().join("out.png").exists());
}

#[test]
fn malformed_toml_names_line_and_column() {
    let e = fails("[render]\nwidth = 32\nheight = = 3\n", &[]);
    assert!(e.contains("scene.toml:3:"), "{e}");
}

#[test]
fn unknown_key_suggests_the_nearest() {
    let e = fails("[render]\nwidht = 32\n", &[]);
    assert!(
        e.contains("scene.toml:2:1") && e.contains("unknown key `widht`; did you mean `width`?"),
        "{e}"
    );
    let e = fails("[render]\nshading = \"phongg\"\n", &[]);
    assert!(e.contains("did you mean `phong`?"), "{e}");
    let e = fails("[[objects]]\nmesh = \"sphere\"\nsegmnets = 8\n", &[]);
    assert!(e.contains("did you mean `segments`?"), "{e}");
}

#[test]
fn wrong_type_is_an_error() {
    let e = fails("[render]\nwidth = \"big\"\n", &[]);
    assert!(
        e.contains("scene.toml:2:9") && e.contains("invalid type"),
        "{e}"
    );
}

#[test]
fn nan_and_infinity_are_errors() {
    let e = fails(
        &GOOD.replace(
            "color = [1.0, 0.0, 0.0]",
            "color = [1.0, 0.0, 0.0]\nka = nan",
        ),
        &[],
    );
    assert!(
        e.contains("materials.red.ka") && e.contains("finite"),
        "{e}"
    );
    let e = fails(&format!("{GOOD}\n[camera]\nfov_y = inf\n"), &[]);
    assert!(
        e.contains("camera.fov_y") && e.contains("scene.toml:"),
        "{e}"
    );
}

#[test]
fn sizes_out_of_range_are_errors() {
    let e = fails("[render]\nwidth = 0\n", &[]);
    assert!(
        e.contains("scene.toml:2:9") && e.contains("1..=16384"),
        "{e}"
    );
    let e = fails("[render]\nheight = 20000\n", &[]);
    assert!(e.contains("1..=16384"), "{e}");
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.toml"), GOOD).unwrap();
    let out = litpipe(
        &["render", "s.toml", "-o", "o.png", "--width", "0"],
        dir.path(),
    );
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("render.width"));
    assert!(!dir.path().join("o.png").exists());
}

#[test]
fn missing_material_is_an_error() {
    let e = fails(
        &GOOD.replace("material = \"red\"", "material = \"rde\""),
        &[],
    );
    assert!(
        e.contains("unknown material \"rde\"; did you mean \"red\"?"),
        "{e}"
    );
}

#[test]
fn missing_mesh_file_is_an_error() {
    let e = fails("[[objects]]\nmesh = \"missing.obj\"\n", &[]);
    assert!(
        e.contains("scene.toml:2:8") && e.contains("missing.obj not found"),
        "{e}"
    );
}

#[test]
fn out_of_range_obj_index_is_an_error() {
    let e = fails(
        "[[objects]]\nmesh = \"bad.obj\"\n",
        &[("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")],
    );
    assert!(e.contains("bad.obj:4:7") && e.contains("vertex 9"), "{e}");
}

#[test]
fn unknown_primitive_and_parameter_are_errors() {
    let e = fails("[[objects]]\nmesh = \"spheer\"\n", &[]);
    assert!(e.contains("did you mean \"sphere\"?"), "{e}");
    let e = fails("[[objects]]\nmesh = \"cube\"\nrings = 3\n", &[]);
    assert!(
        e.contains("scene.toml:3:9") && e.contains("has no parameter `rings`"),
        "{e}"
    );
    let e = fails("[[objects]]\nmesh = \"sphere\"\nsegments = 2\n", &[]);
    assert!(e.contains("segments"), "{e}");
}

#[test]
fn bad_light_is_an_error() {
    let e = fails(
        "[[lights]]\nkind = \"point\"\nintensity = [1.0, 1.0, 1.0]\n",
        &[],
    );
    assert!(e.contains("needs `position`"), "{e}");
    let e = fails(
        "[[lights]]\nkind = \"spot\"\nposition = [0.0, 1.0, 0.0]\ndirection = [0.0, -1.0, 0.0]\ncutoff = 120.0\n",
        &[],
    );
    assert!(
        e.contains("lights[0].cutoff") && e.contains("scene.toml:5:"),
        "{e}"
    );
}

#[test]
fn a_failed_render_keeps_the_old_output() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("out.png"), b"precious").unwrap();
    std::fs::write(dir.path().join("s.toml"), "[render]\nwidth = -1\n").unwrap();
    let out = litpipe(&["render", "s.toml", "-o", "out.png"], dir.path());
    assert!(!out.status.success());
    assert_eq!(
        std::fs::read(dir.path().join("out.png")).unwrap(),
        b"precious"
    );
}

#[test]
fn unwritable_output_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.toml"), GOOD).unwrap();
    let out = litpipe(
        &["render", "s.toml", "-o", "no/such/dir/out.png"],
        dir.path(),
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains("no/such/dir/out.png") && stderr.contains("folder does not exist"),
        "{stderr}"
    );
}

fn read_pfm(path: &Path) -> (usize, usize, usize, Vec<f32>) {
    let b = std::fs::read(path).unwrap();
    let mut fields = Vec::new();
    let mut start = 0;
    for (i, &c) in b.iter().enumerate() {
        if c == b'\n' {
            fields.push(String::from_utf8_lossy(&b[start..i]).to_string());
            start = i + 1;
            if fields.len() == 3 {
                break;
            }
        }
    }
    let channels = if fields[0] == "PF" { 3 } else { 1 };
    let dims: Vec<usize> = fields[1].split(' ').map(|v| v.parse().unwrap()).collect();
    let data = b[start..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    (dims[0], dims[1], channels, data)
}

#[test]
fn aovs_are_written_and_add_up_to_the_linear_image() {
    let dir = tempfile::tempdir().unwrap();
    let scene = format!("{GOOD}\n[[lights]]\nkind = \"point\"\nposition = [1.0, 2.0, 3.0]\n");
    std::fs::write(dir.path().join("s.toml"), scene).unwrap();
    let out = litpipe(
        &[
            "render",
            "s.toml",
            "-o",
            "o.png",
            "--aov",
            "emission,ambient,diffuse,specular,linear,light:0,normal,depth",
        ],
        dir.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for name in [
        "emission", "ambient", "diffuse", "specular", "linear", "light0", "normal", "depth",
    ] {
        assert!(
            dir.path().join(format!("o-{name}.png")).exists(),
            "{name}.png"
        );
    }
    let parts: Vec<Vec<f32>> = ["emission", "ambient", "diffuse", "specular"]
        .iter()
        .map(|n| read_pfm(&dir.path().join(format!("o-{n}.pfm"))).3)
        .collect();
    let (w, h, c, linear) = read_pfm(&dir.path().join("o-linear.pfm"));
    assert_eq!((w, h, c), (32, 24, 3));
    let mut lit = 0;
    for i in 0..linear.len() {
        let sum: f32 = parts.iter().map(|p| p[i]).sum();
        assert!((sum - linear[i]).abs() < 1e-5);
        lit += usize::from(sum > 0.0);
    }
    assert!(lit > 100);
    // With one light, its contribution is the whole diffuse + specular.
    let light = read_pfm(&dir.path().join("o-light0.pfm")).3;
    for i in 0..light.len() {
        assert!((light[i] - parts[2][i] - parts[3][i]).abs() < 1e-5);
    }
    let (_, _, dc, _) = read_pfm(&dir.path().join("o-depth.pfm"));
    assert_eq!(dc, 1);
}

#[test]
fn every_simd_level_writes_the_same_image() {
    let dir = tempfile::tempdir().unwrap();
    let scenes = scenes();
    let teapot = scenes.join("teapot.toml");
    let mut images = Vec::new();
    for level in litpipe::SimdLevel::ALL {
        let (required, level) = (level.is_supported(), level.name());
        let out = dir.path().join(format!("{level}.png"));
        let o = litpipe(
            &[
                "render",
                teapot.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
                "--simd",
                level,
                "--width",
                "160",
                "--height",
                "120",
            ],
            dir.path(),
        );
        let stderr = String::from_utf8_lossy(&o.stderr);
        if !o.status.success() {
            // A CPU without the level says so in one line; every supported level must match.
            assert!(!required, "{level} is supported here but failed: {stderr}");
            assert!(stderr.contains("does not support SIMD level"), "{stderr}");
            continue;
        }
        images.push((level, litpipe_io::image::read_png(&out).unwrap()));
    }
    // The levels this CPU runs (named on stderr when it lacks some, a failure when
    // LITPIPE_REQUIRE_SIMD requires one it lacks).
    let tested = litpipe::SimdLevel::levels_under_test();
    assert_eq!(images.len(), tested.len(), "every level the CPU has ran");
    for (level, image) in &images[1..] {
        assert_eq!(image, &images[0].1, "{level} differs from scalar");
    }
}
