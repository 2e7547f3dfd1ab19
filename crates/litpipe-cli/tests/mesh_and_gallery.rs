//! `litpipe mesh check`, `litpipe mesh fix` and `litpipe gallery` as a user meets them.

mod common;

use common::litpipe;
use std::path::PathBuf;
use std::process::Output;

fn gallery_scenes() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/gallery"))
}

fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON object")
}

/// Checks a failure: status 1, one line on stderr naming `file`, no panic.
fn fails(out: &Output, file: &str) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "one line: {stderr}");
    assert!(stderr.contains(file), "names {file}: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    stderr
}

#[test]
fn check_reports_the_t_junctions_with_their_positions() {
    let dir = tempfile::tempdir().unwrap();
    let obj = gallery_scenes().join("tjunction.obj");
    let r = json(&litpipe(
        &["mesh", "check", obj.to_str().unwrap()],
        dir.path(),
    ));
    assert_eq!(r["ok"], false);
    assert_eq!(r["t_junctions"]["count"], 4);
    for j in r["t_junctions"]["junctions"].as_array().unwrap() {
        let p = j["position"].as_array().unwrap();
        assert!(p[0].as_f64().unwrap().abs() < 1e-6, "on x = 0: {p:?}");
        assert_eq!(j["triangles"].as_array().unwrap().len(), 1);
    }
    for key in [
        "degenerate_triangles",
        "duplicate_vertices",
        "non_manifold_edges",
        "inconsistent_winding",
    ] {
        assert_eq!(r[key]["count"], 0, "{key}");
    }
    assert!(
        r["boundary_edges"]["count"].as_u64().unwrap() > 0,
        "an open sheet"
    );
    assert_eq!(r["triangles"], 80);
}

#[test]
fn check_finds_duplicates_flips_and_degenerate_faces() {
    let dir = tempfile::tempdir().unwrap();
    // A unit square of two triangles, the second wound the wrong way, a duplicate of vertex 1,
    // and a zero-area sliver.
    let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 1 0 0\nf 1 2 3\nf 1 4 3\nf 1 5 2\n";
    std::fs::write(dir.path().join("bad.obj"), obj).unwrap();
    let r = json(&litpipe(&["mesh", "check", "bad.obj"], dir.path()));
    assert_eq!(r["duplicate_vertices"]["count"], 1);
    assert_eq!(r["degenerate_triangles"]["count"], 1);
    assert_eq!(r["inconsistent_winding"]["count"], 1);
    assert_eq!(r["ok"], false);
}

#[test]
fn fix_repairs_the_junctions_and_writes_an_obj() {
    let dir = tempfile::tempdir().unwrap();
    let obj = gallery_scenes().join("tjunction.obj");
    let args = [
        "mesh",
        "fix",
        obj.to_str().unwrap(),
        "-o",
        "fixed.obj",
        "--normals",
        "angle",
    ];
    let s = json(&litpipe(&args, dir.path()));
    assert_eq!(s["t_junctions_repaired"], 4);
    assert_eq!(s["t_junctions_left"], 0);
    assert_eq!(s["triangles"], 84, "four big triangles split in two");
    let text = std::fs::read_to_string(dir.path().join("fixed.obj")).unwrap();
    assert!(text.starts_with("# written by litpipe mesh fix"));
    assert!(text.contains("\nvn ") && text.contains("//"));
    let r = json(&litpipe(&["mesh", "check", "fixed.obj"], dir.path()));
    assert_eq!(r["ok"], true);
    assert_eq!(r["t_junctions"]["count"], 0);

    // A cube from a file with split normals: welded to 8 corners, normals split again at 60 degrees.
    let cube: String = litpipe_io::obj_writer::obj_text(
        &litpipe::primitives::Primitive::Cube { size: 2.0 }.mesh(),
        "",
    );
    std::fs::write(dir.path().join("cube.obj"), cube).unwrap();
    let s = json(&litpipe(
        &[
            "mesh",
            "fix",
            "cube.obj",
            "-o",
            "c2.obj",
            "--crease-angle",
            "60",
        ],
        dir.path(),
    ));
    assert_eq!(s["vertices_welded"], 16);
    assert_eq!(s["vertices"], 24);
    let s = json(&litpipe(
        &[
            "mesh",
            "fix",
            "cube.obj",
            "-o",
            "c3.obj",
            "--normals",
            "none",
        ],
        dir.path(),
    ));
    assert_eq!(s["vertices"], 8);
    assert!(
        !std::fs::read_to_string(dir.path().join("c3.obj"))
            .unwrap()
            .contains("vn ")
    );
}

#[test]
fn mesh_errors_are_one_line_and_leave_no_output() {
    let dir = tempfile::tempdir().unwrap();
    fails(
        &litpipe(&["mesh", "check", "missing.obj"], dir.path()),
        "missing.obj",
    );
    std::fs::write(dir.path().join("broken.obj"), "v 0 0 0\nf 1 2 3\n").unwrap();
    let e = fails(
        &litpipe(&["mesh", "check", "broken.obj"], dir.path()),
        "broken.obj:2:",
    );
    assert!(e.contains("vertex 2"), "{e}");
    let out = litpipe(&["mesh", "fix", "broken.obj", "-o", "out.obj"], dir.path());
    fails(&out, "broken.obj");
    assert!(!dir.path().join("out.obj").exists());
    let good = gallery_scenes().join("cube-welded.obj");
    let good = good.to_str().unwrap();
    let out = litpipe(
        &["mesh", "fix", good, "-o", "no/such/dir/out.obj"],
        dir.path(),
    );
    fails(&out, "out.obj");
    let out = litpipe(&["mesh", "check", good, "--tolerance=0"], dir.path());
    fails(&out, "cube-welded.obj");
    let out = litpipe(
        &[
            "mesh",
            "fix",
            good,
            "-o",
            "o.obj",
            "--normals",
            "face",
            "--crease-angle",
            "30",
        ],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(!dir.path().join("o.obj").exists());
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert!(
        leftovers
            .iter()
            .all(|n| !n.to_string_lossy().ends_with(".tmp")),
        "{leftovers:?}"
    );
}

#[test]
fn gallery_renders_chosen_figures_and_rejects_unknown_ones() {
    let dir = tempfile::tempdir().unwrap();
    let out = litpipe(
        &[
            "gallery",
            "-o",
            "g",
            "--scale",
            "0.25",
            "--only",
            "09-diffuse,37-t-junctions",
        ],
        dir.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let g = dir.path().join("g");
    for f in [
        "index.html",
        "09-diffuse.png",
        "37-t-junctions.png",
        "scenes/09-diffuse.toml",
        "scenes/tjunction.obj",
    ] {
        assert!(g.join(f).exists(), "{f}");
    }
    assert!(!g.join("09-ambient.png").exists());
    // The copied scene renders on its own, as the index page says.
    let out = litpipe(
        &[
            "render",
            "g/scenes/37-tjunction.toml",
            "-o",
            "t.png",
            "--width",
            "64",
            "--height",
            "48",
        ],
        dir.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let e = fails(
        &litpipe(&["gallery", "-o", "h", "--only", "nope"], dir.path()),
        "nope",
    );
    assert!(e.contains("09-diffuse"), "lists the figures: {e}");
    assert!(!dir.path().join("h/index.html").exists());
}
