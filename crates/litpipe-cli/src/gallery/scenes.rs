//! The gallery's scene files and meshes, embedded from `scenes/gallery/`.

macro_rules! gallery_file {
    ($name:literal) => {
        (
            $name,
            include_str!(concat!("../../../../scenes/gallery/", $name)),
        )
    };
}

/// Every file of `scenes/gallery/`, by name, with its text.
pub const FILES: &[(&str, &str)] = &[
    gallery_file!("09-ambient.toml"),
    gallery_file!("09-diffuse.toml"),
    gallery_file!("10-attenuation.toml"),
    gallery_file!("12-specular.toml"),
    gallery_file!("14-vectors.toml"),
    gallery_file!("15-rgb-spots.toml"),
    gallery_file!("16-object-color.toml"),
    gallery_file!("17-rgb-sphere.toml"),
    gallery_file!("23-normals.toml"),
    gallery_file!("24-shading.toml"),
    gallery_file!("29-miss.toml"),
    gallery_file!("29-spread.toml"),
    gallery_file!("34-mach.toml"),
    gallery_file!("36-cube.toml"),
    gallery_file!("36-plane.toml"),
    gallery_file!("37-tjunction.toml"),
    gallery_file!("38-corrugated.toml"),
    gallery_file!("38-cube.toml"),
    // The room of slides 18-20, the default scene.
    ("room.toml", litpipe_io::ROOM_TOML),
    gallery_file!("corrugated.obj"),
    gallery_file!("cube-welded.obj"),
    gallery_file!("tjunction.obj"),
];

/// The meshes of `scenes/gallery/`, generated: (file name, mesh, header comment). A test checks
/// that the shipped files are exactly these (`BLESS=1` rewrites them).
#[cfg(test)]
pub fn specimen_meshes() -> Vec<(&'static str, litpipe::Mesh, &'static str)> {
    use litpipe::specimens;
    vec![
        (
            "corrugated.obj",
            specimens::Corrugation::default().mesh(),
            "A corrugated sheet y = 0.25 cos(2 pi x), sampled at its crests and troughs only\n\
             (litpipe::specimens::Corrugation::default()); slide 38.",
        ),
        (
            "cube-welded.obj",
            specimens::welded_cube(),
            "A cube from -1 to 1 whose 8 corners are shared by all faces\n\
             (litpipe::specimens::welded_cube()); slide 38.",
        ),
        (
            "tjunction.obj",
            specimens::tjunction_grid().0,
            "A curved sheet of quads, its right half divided: four T-junctions along x = 0\n\
             (litpipe::specimens::tjunction_grid()); slide 37.",
        ),
    ]
}
