//! The gallery's figures, rendered at a reduced size, each checked for the property its slide
//! is about.

use super::*;
use std::sync::OnceLock;

mod illumination;
mod shading;

fn scenes_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/gallery"))
}

/// A context on the gallery's scene files at half size, copied as `run` copies them (into the
/// target folder, beside the test binary).
fn ctx() -> &'static Ctx {
    static CTX: OnceLock<Ctx> = OnceLock::new();
    CTX.get_or_init(|| {
        let exe = std::env::current_exe().unwrap();
        let dir = exe.parent().unwrap().join("gallery-test-scenes");
        std::fs::create_dir_all(&dir).unwrap();
        for (name, text) in scenes::FILES {
            std::fs::write(dir.join(name), text).unwrap();
        }
        Ctx::new(&dir, 0.5, 0).unwrap()
    })
}

#[test]
fn every_file_of_the_scene_folder_is_built_in() {
    let mut on_disk: Vec<String> = std::fs::read_dir(scenes_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "README.md")
        .collect();
    on_disk.push("room.toml".into());
    on_disk.sort();
    let mut built_in: Vec<String> = scenes::FILES.iter().map(|f| f.0.to_string()).collect();
    built_in.sort();
    assert_eq!(
        on_disk, built_in,
        "scenes.rs lists every file of scenes/gallery"
    );
}

#[test]
fn shipped_meshes_are_the_generated_specimens() {
    for (name, mesh, comment) in scenes::specimen_meshes() {
        let text = litpipe_io::obj_writer::obj_text(&mesh, comment);
        let path = scenes_dir().join(name);
        if std::env::var_os("BLESS").is_some_and(|v| v == "1") {
            std::fs::write(&path, &text).unwrap();
            continue;
        }
        let shipped = std::fs::read_to_string(&path).unwrap();
        assert!(
            shipped == text,
            "{name} differs from its generator; BLESS=1 rewrites it"
        );
        let embedded = scenes::FILES.iter().find(|f| f.0 == name).unwrap().1;
        assert_eq!(embedded, text, "{name}: the binary embeds a stale copy");
    }
}

use super::analysis::*;

/// The mean brightness over each object's disc (`fraction` of its projected radius).
fn disc_means(scene: &Scene, frame: &Frame, fraction: f32) -> Vec<f32> {
    let b = brightness(frame);
    (0..scene.objects.len())
        .map(|k| mean_max(&b, &object_disc(scene, k, fraction)).0)
        .collect()
}

fn increasing(v: &[f32]) -> bool {
    v.windows(2).all(|w| w[1] > w[0])
}

#[test]
fn the_gallery_writes_every_figure_and_its_index() {
    let dir = tempfile::tempdir().unwrap();
    let options = Options {
        output: dir.path().join("out"),
        scenes: None,
        only: vec![],
        scale: 0.25,
        threads: 0,
        progress: false,
    };
    assert_eq!(run(&options).unwrap(), figures().len());
    let index = std::fs::read_to_string(dir.path().join("out/index.html")).unwrap();
    for f in figures() {
        let (w, h, rgb) =
            litpipe_io::image::read_png(&dir.path().join(format!("out/{}.png", f.id))).unwrap();
        assert!(w >= 40 && h >= 40, "{}: {w} x {h}", f.id);
        assert!(rgb.iter().any(|&b| b > 40), "{} is not black", f.id);
        assert!(
            index.contains(&format!("<section id=\"{}\">", f.id)),
            "{}",
            f.id
        );
        assert!(index.contains(&format!("Slide {}", f.slide)));
        assert!(index.contains(&html::escape(f.look)));
        for s in f.scenes {
            assert!(dir.path().join("out/scenes").join(s).exists(), "{s}");
        }
    }
    // Every figure has parameters, and the ids are unique.
    let mut ids: Vec<&str> = figures().iter().map(|f| f.id).collect();
    ids.sort();
    ids.dedup();
    assert_eq!(ids.len(), figures().len());
}

#[test]
fn a_broken_scene_folder_fails_without_an_index() {
    let dir = tempfile::tempdir().unwrap();
    let scenes = dir.path().join("scenes");
    std::fs::create_dir(&scenes).unwrap();
    for (name, text) in scenes::FILES {
        std::fs::write(scenes.join(name), text).unwrap();
    }
    std::fs::write(scenes.join("09-diffuse.toml"), "[render]\nwidht = 3\n").unwrap();
    let out = dir.path().join("out");
    let options = Options {
        output: out.clone(),
        scenes: Some(scenes),
        only: vec![],
        scale: 0.25,
        threads: 1,
        progress: false,
    };
    let e = run(&options).unwrap_err();
    assert!(
        e.contains("09-diffuse.toml:2:1") && e.contains("widht"),
        "{e}"
    );
    assert!(!out.join("index.html").exists() && !out.join("09-ambient.png").exists());
    let only = Options {
        only: vec!["no-such".into()],
        ..options
    };
    assert!(run(&only).unwrap_err().contains("09-diffuse, 09-ambient"));
}
