//! `litpipe batch` and `litpipe turntable`: the layout and transforms.json against the
//! contract, cameras that reproduce the images through a scene file, depth and normal files
//! against the AOVs, bad inputs, a rerun after a kill, and the same bytes for any worker count.

mod common;

use common::litpipe;
use litpipe::glam::Vec3;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn real(name: &str) -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/real-meshes"
    ))
    .join(name)
}

fn text(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn json(p: &Path) -> Value {
    serde_json::from_str(&text(p)).unwrap()
}

fn rows(out: &Path) -> Vec<Value> {
    text(&out.join("results.jsonl"))
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn run_ok(args: &[&str], dir: &Path) {
    let o = litpipe(args, dir);
    assert!(
        o.status.success(),
        "litpipe {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Every file under `dir`, by relative path, with its bytes.
fn tree(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(base: &Path, d: &Path, out: &mut BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(base, &p, out);
            } else {
                let rel = p.strip_prefix(base).unwrap().to_string_lossy().into_owned();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

/// The two folders hold the same files with the same bytes (naming the ones that differ).
fn assert_same_tree(a: &Path, b: &Path) {
    let (ta, tb) = (tree(a), tree(b));
    assert_eq!(ta.keys().collect::<Vec<_>>(), tb.keys().collect::<Vec<_>>());
    let differ: Vec<&String> = ta.keys().filter(|k| ta[*k] != tb[*k]).collect();
    assert!(
        differ.is_empty(),
        "{} and {} differ in {differ:?}",
        a.display(),
        b.display()
    );
}

fn matrix(frame: &Value) -> [[f32; 4]; 4] {
    let mut m = [[0f32; 4]; 4];
    for (r, row) in frame["transform_matrix"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
    {
        for (c, v) in row.as_array().unwrap().iter().enumerate() {
            m[r][c] = v.as_f64().unwrap() as f32;
        }
    }
    m
}

fn column(m: &[[f32; 4]; 4], j: usize) -> Vec3 {
    Vec3::new(m[0][j], m[1][j], m[2][j])
}

/// Reads an EXR's channels by name.
fn read_exr(p: &Path) -> (usize, usize, BTreeMap<String, Vec<f32>>) {
    use exr::prelude::*;
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_file(p)
        .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let layer = image.layer_data;
    let channels = layer
        .channel_data
        .list
        .iter()
        .map(|c| {
            (
                c.name.to_string(),
                c.sample_data.values_as_f32().collect::<Vec<f32>>(),
            )
        })
        .collect();
    (layer.size.0, layer.size.1, channels)
}

#[test]
fn layout_and_every_field_of_transforms_json() {
    let dir = tempfile::tempdir().unwrap();
    let suzanne = real("ply/suzanne.ply");
    let args = [
        "batch",
        suzanne.to_str().unwrap(),
        "-o",
        "out",
        "--views",
        "orbit:3:30",
        "--aov",
        "depth,normal",
        "--width",
        "80",
        "--height",
        "60",
        "--quiet",
    ];
    run_ok(&args, dir.path());
    let out = dir.path().join("out");
    let mut names: Vec<String> = std::fs::read_dir(out.join("suzanne"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut expected = vec!["transforms.json".to_string()];
    for k in 0..3 {
        for f in ["", "-depth", "-normal"] {
            expected.push(format!(
                "00{k}{f}{}",
                if f.is_empty() { ".png" } else { ".exr" }
            ));
        }
    }
    expected.sort();
    assert_eq!(names, expected);
    let top: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(top.len(), 2, "only suzanne/ and results.jsonl: {top:?}");

    let t = json(&out.join("suzanne/transforms.json"));
    let fl = 30.0 / (17.5f64.to_radians()).tan();
    assert!((t["fl_y"].as_f64().unwrap() - fl).abs() < 1e-9);
    assert_eq!(t["fl_x"], t["fl_y"], "square pixels");
    assert_eq!(t["cx"].as_f64(), Some(40.0));
    assert_eq!(t["cy"].as_f64(), Some(30.0));
    assert_eq!(t["w"].as_u64(), Some(80));
    assert_eq!(t["h"].as_u64(), Some(60));
    assert_eq!(t["camera_model"], "OPENCV");
    for k in ["k1", "k2", "p1", "p2"] {
        assert_eq!(t[k].as_f64(), Some(0.0));
    }
    let ax = t["camera_angle_x"].as_f64().unwrap();
    assert!((ax - 2.0 * (40.0 / fl).atan()).abs() < 1e-12);
    assert!((t["camera_angle_y"].as_f64().unwrap() - 35f64.to_radians()).abs() < 1e-9);
    let frames = t["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 3);
    for (k, f) in frames.iter().enumerate() {
        assert_eq!(f["file_path"], format!("00{k}.png"));
        assert_eq!(f["depth_file_path"], format!("00{k}-depth.exr"));
        assert_eq!(f["normal_file_path"], format!("00{k}-normal.exr"));
        let m = matrix(f);
        assert_eq!(m[3], [0.0, 0.0, 0.0, 1.0]);
        let (r, u, b) = (column(&m, 0), column(&m, 1), column(&m, 2));
        for v in [r, u, b] {
            assert!((v.length() - 1.0).abs() < 1e-5);
        }
        assert!(r.dot(u).abs() < 1e-5 && r.dot(b).abs() < 1e-5 && u.dot(b).abs() < 1e-5);
        assert!((r.cross(u) - b).length() < 1e-5, "right-handed: X x Y = Z");
        // 30 degrees up, looking down at the object: the back axis Z points up by sin 30.
        assert!((b.y - 0.5).abs() < 1e-5, "elevation 30: {b}");
        assert!(u.y > 0.0, "up is up");
        // Views 120 degrees apart about +y.
        let azimuth = b.x.atan2(b.z).to_degrees();
        let want = [0.0, 120.0, -120.0][k];
        assert!((azimuth - want).abs() < 1e-3, "view {k}: azimuth {azimuth}");
        let (near, far) = (f["near"].as_f64().unwrap(), f["far"].as_f64().unwrap());
        assert!(0.0 < near && near < far);
    }
    // The three eyes are equally far from the centre they look at.
    let eyes: Vec<Vec3> = frames.iter().map(|f| column(&matrix(f), 3)).collect();
    let backs: Vec<Vec3> = frames.iter().map(|f| column(&matrix(f), 2)).collect();
    // Eye k = centre + d * back k: solve with the first two and check the third.
    let d = (eyes[0] - eyes[1]).length() / (backs[0] - backs[1]).length();
    let centre = eyes[0] - d * backs[0];
    assert!((eyes[2] - (centre + d * backs[2])).length() < 1e-3 * d);

    let r = rows(&out);
    assert_eq!(r.len(), 1);
    let keys: Vec<&String> = r[0].as_object().unwrap().keys().collect();
    assert_eq!(
        keys,
        ["error", "input", "name", "seconds", "status", "views"],
        "the contract's fields"
    );
    assert_eq!(r[0]["input"], suzanne.to_str().unwrap());
    assert_eq!(r[0]["name"], "suzanne");
    assert_eq!(r[0]["status"], "ok");
    assert_eq!(r[0]["error"], Value::Null);
    assert_eq!(r[0]["views"], 3);
    assert!(r[0]["seconds"].as_f64().unwrap() > 0.0);
}

fn f64_text(v: f32) -> String {
    // The f32's exact value, which TOML reads back to the same f32.
    format!("{:?}", v as f64)
}

fn vec_text(v: Vec3) -> String {
    format!("[{}, {}, {}]", f64_text(v.x), f64_text(v.y), f64_text(v.z))
}

#[test]
fn cameras_in_transforms_json_reproduce_the_images() {
    let dir = tempfile::tempdir().unwrap();
    let suzanne = real("ply/suzanne.ply");
    let common = [
        "--width",
        "96",
        "--height",
        "72",
        "--alpha",
        "--samples",
        "4",
        "--quiet",
    ];
    let mut args = vec![
        "batch",
        suzanne.to_str().unwrap(),
        "-o",
        "a",
        "--views",
        "sphere:5",
    ];
    args.extend(common);
    run_ok(&args, dir.path());
    let a = dir.path().join("a/suzanne");
    let t = json(&a.join("transforms.json"));
    let (w, h) = (t["w"].as_u64().unwrap(), t["h"].as_u64().unwrap());
    let fov_y = (2.0 * (0.5 * h as f64 / t["fl_y"].as_f64().unwrap()).atan()).to_degrees();
    let material = litpipe_io::framing::default_material();
    for (k, f) in t["frames"].as_array().unwrap().iter().enumerate() {
        // The scene file a reader of transforms.json would write: the camera from the matrix
        // and the intrinsics, the framing's lights for that camera, its material.
        let m = matrix(f);
        let eye = column(&m, 3);
        let lights = litpipe_io::framing::lights(column(&m, 2), column(&m, 1));
        let mut toml = format!(
            "[render]\nwidth = {w}\nheight = {h}\nsamples = 4\nalpha = true\n\n[camera]\neye = {}\ntarget = {}\nup = {}\nfov_y = {fov_y:?}\nnear = {}\nfar = {}\n\n[ambient]\nintensity = {}\n\n",
            vec_text(eye),
            vec_text(eye - column(&m, 2)),
            vec_text(column(&m, 1)),
            f["near"].as_f64().unwrap(),
            f["far"].as_f64().unwrap(),
            vec_text(litpipe_io::framing::AMBIENT),
        );
        for l in &lights {
            let litpipe::scene::LightKind::Directional { direction } = l.kind else {
                panic!("the framing's lights are directional")
            };
            toml += &format!(
                "[[lights]]\nkind = \"directional\"\ndirection = {}\ndiffuse = {}\nspecular = {}\n\n",
                vec_text(direction),
                vec_text(l.diffuse),
                vec_text(l.specular)
            );
        }
        toml += &format!(
            "[materials.grey]\nambient_color = {}\ndiffuse_color = {}\nspecular_color = {}\nka = {}\nkd = {}\nks = {}\nshininess = {}\n\n[[objects]]\nmesh = {:?}\nmaterial = \"grey\"\n",
            vec_text(material.ambient_color),
            vec_text(material.diffuse_color),
            vec_text(material.specular_color),
            f64_text(material.ka),
            f64_text(material.kd),
            f64_text(material.ks),
            f64_text(material.shininess),
            suzanne.to_str().unwrap(),
        );
        let scene = dir.path().join(format!("view{k}.toml"));
        std::fs::write(&scene, toml).unwrap();
        let png = format!("view{k}.png");
        run_ok(&["render", scene.to_str().unwrap(), "-o", &png], dir.path());
        let ours = std::fs::read(dir.path().join(&png)).unwrap();
        let batch = std::fs::read(a.join(f["file_path"].as_str().unwrap())).unwrap();
        assert!(
            ours == batch,
            "view {k}: the scene file's render differs from the batch's"
        );
        // Not an empty image: most of the object is in view.
        let (_, _, rgb) =
            litpipe_io::image::read_png(&a.join(f["file_path"].as_str().unwrap())).unwrap();
        let lit = rgb.chunks(3).filter(|p| p.iter().any(|&c| c > 30)).count();
        assert!(lit > (w * h / 10) as usize, "view {k}: {lit} lit pixels");
    }
    // And the file as a cameras file gives the same bytes for every file.
    let views = a.join("transforms.json");
    let mut args = vec![
        "batch",
        suzanne.to_str().unwrap(),
        "-o",
        "b",
        "--views",
        views.to_str().unwrap(),
    ];
    args.extend(common);
    run_ok(&args, dir.path());
    assert_same_tree(&a, &dir.path().join("b/suzanne"));
}

#[test]
fn depth_and_normal_files_agree_with_the_aovs() {
    let dir = tempfile::tempdir().unwrap();
    let duck = real("glb/Duck.glb");
    run_ok(
        &[
            "batch",
            duck.to_str().unwrap(),
            "-o",
            "out",
            "--views",
            "sphere:3",
            "--aov",
            "depth,normal",
            "--width",
            "64",
            "--height",
            "48",
            "--samples",
            "1",
            "--quiet",
        ],
        dir.path(),
    );
    let out = dir.path().join("out/Duck");
    let t = json(&out.join("transforms.json"));
    let render = litpipe::RenderSettings {
        width: 64,
        height: 48,
        samples: 1,
        ..Default::default()
    };
    let (scene, _) = litpipe_io::load_scene_or_mesh_from(
        &duck,
        render.clone(),
        litpipe_io::framing::View::default(),
    )
    .unwrap();
    let renderer = litpipe::Renderer::new(1).unwrap();
    for f in t["frames"].as_array().unwrap() {
        let m = matrix(f);
        let view = litpipe_batch::views::ViewCamera {
            c2w: m,
            near: f["near"].as_f64().unwrap() as f32,
            far: f["far"].as_f64().unwrap() as f32,
        };
        let (camera, lights) = litpipe_batch::views::camera_and_lights(&view, 35.0);
        let s = litpipe::Scene {
            render: render.clone(),
            camera,
            lights,
            ambient: litpipe_io::framing::AMBIENT,
            objects: scene.objects.clone(),
        };
        let outputs = litpipe::Outputs {
            depth: true,
            normal: true,
            position: true,
            ..Default::default()
        };
        let frame = renderer.render_with(&s, outputs).unwrap();
        let (w, h, depth) = read_exr(&out.join(f["depth_file_path"].as_str().unwrap()));
        assert_eq!((w, h), (64, 48));
        let z = &depth["Y"];
        let (window, position, normal) = (
            frame.depth.as_ref().unwrap(),
            frame.position.as_ref().unwrap(),
            frame.normal.as_ref().unwrap(),
        );
        let (_, _, nexr) = read_exr(&out.join(f["normal_file_path"].as_str().unwrap()));
        let mut drawn = 0;
        for i in 0..w * h {
            if window[i] >= 1.0 {
                assert_eq!(z[i], 0.0, "nothing drawn: depth 0");
                for c in ["R", "G", "B"] {
                    assert_eq!(nexr[c][i], 0.0);
                }
                continue;
            }
            drawn += 1;
            // The camera-space distance is the eye-space position's -z.
            let pz = -position[3 * i + 2];
            assert!(
                (z[i] - pz).abs() < 1e-4 * pz,
                "pixel {i}: depth {} vs -z {pz}",
                z[i]
            );
            // World normals: the eye-space AOV turned by the camera's rotation.
            let n = Vec3::from_slice(&normal[3 * i..3 * i + 3]);
            let world = column(&m, 0) * n.x + column(&m, 1) * n.y + column(&m, 2) * n.z;
            let got = Vec3::new(nexr["R"][i], nexr["G"][i], nexr["B"][i]);
            assert!((got - world).length() < 2e-3, "pixel {i}: {got} vs {world}");
            assert!((got.length() - 1.0).abs() < 3e-3);
        }
        assert!(drawn > w * h / 10, "{drawn} pixels drawn");
    }
}

#[test]
fn bad_inputs_are_error_rows_and_the_good_ones_finish() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("corrupt.stl"),
        b"solid x\n facet normal 0 0 1\n garbage\n",
    )
    .unwrap();
    let list = format!(
        "{}\ncorrupt.stl\nmissing.obj\n{}\n{}\n",
        real("ply/suzanne.ply").display(),
        real("stl/Spider_binary.stl").display(),
        real("glb/Duck.glb").display(),
    );
    std::fs::write(dir.path().join("list.txt"), list).unwrap();
    let o = litpipe(
        &[
            "batch",
            "list.txt",
            "-o",
            "out",
            "--views",
            "orbit:2",
            "--width",
            "32",
            "--height",
            "32",
            "--max-triangles",
            "2000",
            "--quiet",
        ],
        dir.path(),
    );
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("3 of 5 inputs failed"), "{stderr}");
    let out = dir.path().join("out");
    let r = rows(&out);
    let status: Vec<(&str, &str)> = r
        .iter()
        .map(|r| (r["name"].as_str().unwrap(), r["status"].as_str().unwrap()))
        .collect();
    assert_eq!(
        status,
        [
            ("suzanne", "ok"),
            ("corrupt", "error"),
            ("missing", "error"),
            ("Spider_binary", "ok"),
            ("Duck", "error"),
        ]
    );
    let error = |k: usize| r[k]["error"].as_str().unwrap().to_string();
    assert!(error(1).contains("corrupt.stl"), "{}", error(1));
    assert!(error(2).contains("missing.obj") && error(2).contains("no such file"));
    assert!(
        error(4).contains("4212 triangles, over the limit of 2000 (--max-triangles)"),
        "{}",
        error(4)
    );
    for k in [1, 2, 4] {
        assert_eq!(r[k]["views"], 0);
        assert!(!error(k).contains('\n'));
        assert!(!out.join(r[k]["name"].as_str().unwrap()).exists());
    }
    for k in [0, 3] {
        assert_eq!(r[k]["views"], 2);
        assert!(
            out.join(r[k]["name"].as_str().unwrap())
                .join("001.png")
                .exists()
        );
    }
    assert!(!tree(&out).keys().any(|k| k.contains(".partial")));
}

#[test]
fn a_rerun_after_a_kill_completes_without_redoing_finished_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let suzanne = real("ply/suzanne.ply");
    let n = 60;
    let list: String = (0..n)
        .map(|k| {
            format!(
                "{{\"input\": {:?}, \"name\": \"s{k:02}\"}}\n",
                suzanne.to_str().unwrap()
            )
        })
        .collect();
    std::fs::write(dir.path().join("list.jsonl"), list).unwrap();
    let args = [
        "batch",
        "list.jsonl",
        "-o",
        "out",
        "--views",
        "orbit:12",
        "--width",
        "128",
        "--height",
        "128",
        "--aov",
        "depth",
        "--workers",
        "1",
        "--quiet",
    ];
    let out = dir.path().join("out");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_litpipe"))
        .args(args)
        .current_dir(dir.path())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    loop {
        let done =
            std::fs::read_to_string(out.join("results.jsonl")).map_or(0, |t| t.lines().count());
        if done >= 2 {
            break;
        }
        assert!(
            start.elapsed().as_secs() < 120,
            "no input finished in 120 s"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let complete: Vec<String> = (0..n)
        .map(|k| format!("s{k:02}"))
        .filter(|s| out.join(s).exists())
        .collect();
    assert!(
        complete.len() >= 2 && complete.len() < n,
        "{} complete",
        complete.len()
    );
    let stamp = |s: &str| {
        std::fs::metadata(out.join(s).join("000.png"))
            .unwrap()
            .modified()
            .unwrap()
    };
    let before: Vec<_> = complete.iter().map(|s| stamp(s)).collect();
    for s in &complete {
        assert_eq!(
            tree(&out.join(s)).len(),
            25,
            "{s}: a complete folder has all its files"
        );
    }

    let mut again: Vec<&str> = args.to_vec();
    again.push("--timings");
    let o = litpipe(&again, dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let totals: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(totals["skipped"].as_u64(), Some(complete.len() as u64));
    assert_eq!(
        totals["rendered"].as_u64(),
        Some((n - complete.len()) as u64)
    );
    let after: Vec<_> = complete.iter().map(|s| stamp(s)).collect();
    assert_eq!(before, after, "finished inputs were not rendered again");
    let r = rows(&out);
    assert_eq!(r.len(), n);
    for (k, row) in r.iter().enumerate() {
        assert_eq!(row["name"], format!("s{k:02}"));
        assert_eq!(row["status"], "ok");
        assert_eq!(row["views"], 12);
    }
    let files = tree(&out);
    assert!(
        !files.keys().any(|k| k.contains(".partial")),
        "no partial folder is kept"
    );
    assert_eq!(files.len(), 25 * n + 1);
    // The resumed inputs are byte for byte the ones rendered before the kill.
    let first = &complete[0];
    let other = (0..n)
        .map(|k| format!("s{k:02}"))
        .find(|s| !complete.contains(s))
        .unwrap();
    assert_same_tree(&out.join(first), &out.join(other));
}

#[test]
fn the_same_bytes_for_any_number_of_workers() {
    let dir = tempfile::tempdir().unwrap();
    let inputs = [
        real("ply/suzanne.ply"),
        real("glb/Duck.glb"),
        real("obj/spider/spider.obj"),
        real("stl/Spider_binary.stl"),
        real("gltf/rgb_cube_with_primitives.gltf"),
    ];
    let mut trees = Vec::new();
    for workers in ["1", "2", "3"] {
        let out = format!("w{workers}");
        let mut args: Vec<&str> = vec!["batch"];
        args.extend(inputs.iter().map(|p| p.to_str().unwrap()));
        args.extend([
            "-o",
            &out,
            "--views",
            "sphere:4",
            "--aov",
            "depth,normal",
            "--alpha",
            "--width",
            "48",
            "--height",
            "40",
            "--workers",
            workers,
            "--quiet",
        ]);
        run_ok(&args, dir.path());
        let mut t = tree(&dir.path().join(&out));
        let results = t.remove("results.jsonl").unwrap();
        let rows: Vec<Value> = String::from_utf8(results)
            .unwrap()
            .lines()
            .map(|l| {
                let mut v: Value = serde_json::from_str(l).unwrap();
                v["seconds"] = Value::Null;
                v
            })
            .collect();
        trees.push((t, rows));
    }
    assert_eq!(trees[0].0.len(), 5 * (1 + 3 * 4));
    assert_eq!(trees[0].1.len(), 5);
    for k in 1..3 {
        assert!(
            trees[0].0 == trees[k].0,
            "files differ with workers {}",
            k + 1
        );
        assert_eq!(trees[0].1, trees[k].1);
    }
}

#[test]
fn turntable_writes_an_animation() {
    let dir = tempfile::tempdir().unwrap();
    let suzanne = real("ply/suzanne.ply");
    for out in ["spin.gif", "spin.png"] {
        run_ok(
            &[
                "turntable",
                suzanne.to_str().unwrap(),
                "-o",
                out,
                "--frames",
                "8",
                "--width",
                "40",
                "--height",
                "40",
            ],
            dir.path(),
        );
    }
    let gif = std::fs::read(dir.path().join("spin.gif")).unwrap();
    let mut decoder = gif::DecodeOptions::new();
    decoder.set_color_output(gif::ColorOutput::RGBA);
    let mut d = decoder.read_info(gif.as_slice()).unwrap();
    let mut frames = Vec::new();
    while let Some(f) = d.read_next_frame().unwrap() {
        assert_eq!((f.width, f.height), (40, 40));
        frames.push(f.buffer.to_vec());
    }
    assert_eq!(frames.len(), 8);
    assert!(frames[0] != frames[2], "the frames turn");
    let png = png::Decoder::new(std::io::Cursor::new(
        std::fs::read(dir.path().join("spin.png")).unwrap(),
    ));
    let reader = png.read_info().unwrap();
    let anim = reader.info().animation_control.unwrap();
    assert_eq!(anim.num_frames, 8);
    let bad = litpipe(
        &["turntable", suzanne.to_str().unwrap(), "-o", "spin.mp4"],
        dir.path(),
    );
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains(".gif or .png"));
}

#[test]
fn an_input_over_the_time_limit_is_an_error_row() {
    let dir = tempfile::tempdir().unwrap();
    let suzanne = real("ply/suzanne.ply");
    let o = litpipe(
        &[
            "batch",
            suzanne.to_str().unwrap(),
            "-o",
            "out",
            "--views",
            "orbit:50",
            "--width",
            "64",
            "--height",
            "64",
            "--time-limit",
            "0.000001",
            "--quiet",
        ],
        dir.path(),
    );
    assert!(!o.status.success());
    let out = dir.path().join("out");
    let r = rows(&out);
    assert_eq!(r[0]["status"], "error");
    let e = r[0]["error"].as_str().unwrap();
    assert!(
        e.contains("over the time limit of 0.000001 s (--time-limit)"),
        "{e}"
    );
    assert_eq!(
        tree(&out).len(),
        1,
        "only results.jsonl: nothing partial is kept"
    );
}

#[test]
fn ctrl_c_stops_with_the_rows_so_far() {
    let dir = tempfile::tempdir().unwrap();
    let suzanne = real("ply/suzanne.ply");
    let n = 200;
    let list: String = (0..n).map(|_| format!("{}\n", suzanne.display())).collect();
    std::fs::write(dir.path().join("list.txt"), list).unwrap();
    let out = dir.path().join("out");
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_litpipe"))
        .args([
            "batch",
            "list.txt",
            "-o",
            "out",
            "--views",
            "orbit:24",
            "--width",
            "128",
            "--height",
            "128",
            "--workers",
            "1",
            "--quiet",
        ])
        .current_dir(dir.path())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while std::fs::read_to_string(out.join("results.jsonl")).map_or(0, |t| t.lines().count()) < 1 {
        assert!(
            start.elapsed().as_secs() < 120,
            "no input finished in 120 s"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let kill = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("interrupted:") && stderr.contains(&format!("of {n} inputs finished")),
        "{stderr}"
    );
    let r = rows(&out);
    assert!(!r.is_empty() && r.len() < n, "{} rows", r.len());
    let folders = std::fs::read_dir(&out).unwrap().count() - 1;
    assert_eq!(folders, r.len(), "a folder per row, none partial");
    assert!(
        r.iter()
            .all(|row| row["status"] == "ok" && row["views"] == 24)
    );
}
