//! Tests of the public API: names, parameters and their errors.

use super::*;

/// The current value of a parameter, as `set` takes it.
fn value_of(p: &Primitive, parameter: &str) -> f64 {
    let mut copy = *p;
    match copy.slot(parameter).unwrap().1 {
        Slot::Length(x) => f64::from(*x),
        Slot::Count(n, _) => f64::from(*n),
        Slot::Flag(b) => f64::from(u8::from(*b)),
    }
}

#[test]
fn every_name_round_trips_with_its_parameters() {
    for name in Primitive::NAMES {
        let mut p = Primitive::from_name(name).unwrap();
        assert_eq!(p.name(), name);
        let defaults = p;
        // Every listed parameter is settable, and setting it to its own value is a no-op.
        for &parameter in p.parameter_names() {
            let value = value_of(&p, parameter);
            p.set(parameter, value).unwrap();
        }
        assert_eq!(p, defaults);
    }
}

#[test]
fn defaults_are_as_documented() {
    let p = |name| Primitive::from_name(name).unwrap();
    assert_eq!(value_of(&p("sphere"), "segments"), 32.0);
    assert_eq!(value_of(&p("sphere"), "rings"), 16.0);
    assert_eq!(value_of(&p("icosphere"), "subdivisions"), 2.0);
    assert_eq!(value_of(&p("cube"), "size"), 2.0);
    assert_eq!(value_of(&p("plane"), "subdivisions"), 1.0);
    assert_eq!(value_of(&p("cylinder"), "height"), 2.0);
    assert_eq!(value_of(&p("cone"), "caps"), 1.0);
    assert_eq!(value_of(&p("torus"), "tube_radius"), 0.25);
    assert_eq!(value_of(&p("torus"), "segments"), 48.0);
    assert_eq!(value_of(&p("teapot"), "tessellation"), 8.0);
}

#[test]
fn set_changes_the_named_parameter() {
    let mut p = Primitive::from_name("torus").unwrap();
    p.set("tube_radius", 0.5).unwrap();
    p.set("tube_segments", 7.0).unwrap();
    assert_eq!(
        p,
        Primitive::Torus {
            radius: 1.0,
            tube_radius: 0.5,
            segments: 48,
            tube_segments: 7
        }
    );
    let mut c = Primitive::from_name("cylinder").unwrap();
    c.set("caps", 0.0).unwrap();
    assert!(matches!(c, Primitive::Cylinder { caps: false, .. }));
    c.set("caps", 1.0).unwrap();
    assert!(matches!(c, Primitive::Cylinder { caps: true, .. }));
}

#[test]
fn unknown_name_lists_the_primitives() {
    let err = Primitive::from_name("spheer").unwrap_err();
    assert_eq!(err, PrimitiveError::UnknownName("spheer".into()));
    assert_eq!(
        err.to_string(),
        "unknown primitive \"spheer\"; the built-in primitives are: sphere, icosphere, cube, \
         plane, cylinder, cone, torus, teapot"
    );
    // The message lists exactly NAMES, and names are matched exactly.
    assert!(err.to_string().ends_with(&Primitive::NAMES.join(", ")));
    assert!(Primitive::from_name("Sphere").is_err());
}

#[test]
fn unknown_parameter_lists_the_accepted_ones() {
    let mut cube = Primitive::from_name("cube").unwrap();
    let err = cube.set("rings", 3.0).unwrap_err();
    assert_eq!(
        err,
        PrimitiveError::UnknownParameter {
            primitive: "cube",
            parameter: "rings".into(),
            accepted: "size".into()
        }
    );
    assert_eq!(
        err.to_string(),
        "primitive \"cube\" has no parameter `rings`; it takes: size"
    );
    let mut sphere = Primitive::from_name("sphere").unwrap();
    assert_eq!(
        sphere.set("subdivisions", 2.0).unwrap_err().to_string(),
        "primitive \"sphere\" has no parameter `subdivisions`; it takes: radius, segments, rings"
    );
}

#[test]
fn out_of_range_values_are_rejected_and_leave_the_primitive_unchanged() {
    let mut sphere = Primitive::from_name("sphere").unwrap();
    let before = sphere;
    let err = sphere.set("segments", 2.0).unwrap_err();
    assert_eq!(
        err.to_string(),
        "parameter `segments` of \"sphere\" must be an integer from 3 to 4096, not 2"
    );
    let err = sphere.set("segments", 3.5).unwrap_err();
    assert!(matches!(
        err,
        PrimitiveError::OutOfRange { parameter: "segments", value, .. } if value == 3.5
    ));
    let err = sphere.set("radius", f64::NAN).unwrap_err();
    assert_eq!(
        err.to_string(),
        "parameter `radius` of \"sphere\" must be a positive number from 1e-6 to 1e6, not NaN"
    );
    for bad in [0.0, -1.0, f64::INFINITY, 1e7] {
        assert!(sphere.set("radius", bad).is_err(), "{bad}");
    }
    assert!(sphere.set("rings", 1.0).is_err());
    assert!(sphere.set("rings", f64::INFINITY).is_err());
    assert_eq!(sphere, before);

    let mut ico = Primitive::from_name("icosphere").unwrap();
    assert!(ico.set("subdivisions", 0.0).is_ok());
    assert!(ico.set("subdivisions", 9.0).is_err());
    let mut cone = Primitive::from_name("cone").unwrap();
    assert_eq!(
        cone.set("caps", 0.5).unwrap_err().to_string(),
        "parameter `caps` of \"cone\" must be 0 (false) or 1 (true), not 0.5"
    );
    let mut teapot = Primitive::from_name("teapot").unwrap();
    assert!(teapot.set("tessellation", 65.0).is_err());
    assert!(teapot.set("tessellation", 64.0).is_ok());
}

#[test]
fn invalid_values_built_directly_are_clamped_not_panicking() {
    let sphere = Primitive::Sphere {
        radius: f32::NAN,
        segments: 0,
        rings: 0,
    };
    let m = sphere.mesh();
    // Clamped to the minimum 3 x 2 sphere of radius 1 (the default): 2 * 3 * (2 - 1).
    assert_eq!(m.triangles().len(), 6);
    assert!(
        m.positions()
            .iter()
            .all(|p| (p.length() - 1.0).abs() < 1e-6)
    );
    let cube = Primitive::Cube { size: -3.0 }.mesh();
    checks::assert_valid(&cube);
    let teapot = Primitive::Teapot {
        size: 1.0,
        tessellation: 0,
    }
    .mesh();
    // One quad per patch is too coarse for the face normals to follow the analytic ones
    // (the rim's single quad is flat and faces up while its corner normals face down), so
    // only soundness is asserted; the winding is checked at finer tessellations.
    checks::assert_sound(&teapot);
    // Two triangles per patch, less one for each of the 8 patches with a degenerate row,
    // less both for the spout's tip, whose four corners lie on one line at this coarseness.
    assert_eq!(teapot.triangles().len(), 2 * 32 - 8 - 2 * 2);
}
