//! Golden images of the default scene and of each shading mode.

mod golden_helper;
use golden_helper::check_golden;
use litpipe::{Renderer, Shading};
use std::path::Path;

fn scenes_dir() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes"))
}

#[test]
fn default_room() {
    let scene = litpipe_io::default_scene();
    let frame = Renderer::new(0).unwrap().render(&scene).unwrap();
    check_golden("room", frame.width, frame.height, &frame.color);
}

#[test]
fn teapot_in_each_shading_mode() {
    let mut scene = litpipe_io::scene_file::load(&scenes_dir().join("teapot.toml")).unwrap();
    for (shading, name) in [
        (Shading::Flat, "teapot-flat"),
        (Shading::Gouraud, "teapot-gouraud"),
        (Shading::Phong, "teapot-phong"),
    ] {
        scene.render.shading = shading;
        let frame = Renderer::new(0).unwrap().render(&scene).unwrap();
        check_golden(name, frame.width, frame.height, &frame.color);
    }
}
