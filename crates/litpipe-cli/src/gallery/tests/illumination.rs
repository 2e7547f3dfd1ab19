//! Slides 9-20: the terms of the equation, attenuation, coloured lights, the room.

use super::super::analysis::*;
use super::super::draw::Projector;
use super::super::*;
use super::{ctx, disc_means, increasing};
use litpipe::glam::Vec3;

#[test]
fn slide_9_brightness_rises_with_kd_in_proportion() {
    let scene = ctx().scene("09-diffuse.toml").unwrap();
    let frame = ctx().render(&scene, Outputs::default()).unwrap();
    let means = disc_means(&scene, &frame, 0.9);
    assert!(increasing(&means), "{means:?}");
    // No ambient light: the image is proportional to kd.
    for (m, o) in means.iter().zip(&scene.objects) {
        let ratio = m / o.material.kd / (means[0] / scene.objects[0].material.kd);
        assert!((ratio - 1.0).abs() < 0.01, "{ratio}");
    }
}

#[test]
fn slide_9_ambient_lifts_the_unlit_side_by_ka() {
    let scene = ctx().scene("09-ambient.toml").unwrap();
    let frame = ctx().render(&scene, Outputs::default()).unwrap();
    let means = disc_means(&scene, &frame, 0.9);
    assert!(increasing(&means), "{means:?}");
    let b = brightness(&frame);
    for (k, o) in scene.objects.iter().enumerate() {
        // The darkest point of each sphere faces away from the light: there only ka Ia O is left.
        let darkest = object_disc(&scene, k, 0.9)
            .iter()
            .map(|&i| b[i])
            .fold(f32::MAX, f32::min);
        let expected = o.material.ka * gray(scene.ambient * o.material.ambient_color);
        assert!((darkest - expected).abs() < 1e-3, "{darkest} vs {expected}");
    }
}

/// The brightest value of each panel, less the ambient term.
fn lit_peaks(scene: &Scene, panels: &[(f32, Frame)]) -> Vec<f32> {
    let m = &scene.objects[0].material;
    let ambient = m.ka * gray(scene.ambient * m.ambient_color);
    panels
        .iter()
        .map(|(_, f)| brightness(f).into_iter().fold(0.0f32, f32::max) - ambient)
        .collect()
}

#[test]
fn slides_10_11_the_light_dims_with_distance_as_each_of_a_b_c_says() {
    let scene = ctx().scene("10-attenuation.toml").unwrap();
    let own = fig_light::distance_panels(ctx(), &scene, None).unwrap();
    let peaks = lit_peaks(&scene, &own);
    assert!(peaks.windows(2).all(|w| w[1] < w[0]), "{peaks:?}");
    let d0 = own[0].0;
    for (name, abc) in fig_light::single_terms(d0) {
        let panels = fig_light::distance_panels(ctx(), &scene, Some(abc)).unwrap();
        let peaks = lit_peaks(&scene, &panels);
        // The brightest point faces the light (N . L = 1) at the nearest distance d: its lit
        // part is proportional to f_att(d), 1 for a, d0/d for b, (d0/d)^2 for c.
        for ((d, _), p) in panels.iter().zip(&peaks) {
            let expected = litpipe::lighting::attenuation(abc, *d);
            let measured = p / peaks[0];
            assert!(
                (measured - expected).abs() < 0.03,
                "{name} at {d}: {measured} vs {expected}"
            );
        }
    }
}

/// Specular term of each sphere: (pixels brighter than half of ks, largest value).
fn highlights(scene: &Scene, frame: &Frame) -> Vec<(usize, f32)> {
    let s = &frame.terms.as_ref().unwrap().specular;
    (0..scene.objects.len())
        .map(|k| {
            let ks = scene.objects[k].material.ks;
            let disc = object_disc(scene, k, 1.0);
            let wide = disc
                .iter()
                .filter(|&&i| gray(rgb_at(s, i)) > 0.5 * ks)
                .count();
            let max = disc.iter().map(|&i| gray(rgb_at(s, i))).fold(0.0, f32::max);
            (wide, max)
        })
        .collect()
}

#[test]
fn slides_12_13_the_highlight_widens_as_n_falls_and_brightens_with_ks() {
    let scene = ctx().scene("12-specular.toml").unwrap();
    let terms = Outputs {
        terms: true,
        ..Outputs::default()
    };
    let h = highlights(&scene, &ctx().render(&scene, terms).unwrap());
    for row in h.chunks(5) {
        let sizes: Vec<usize> = row.iter().map(|r| r.0).collect();
        assert!(
            sizes.windows(2).all(|w| w[1] < w[0]),
            "smaller as n grows: {sizes:?}"
        );
    }
    for column in 0..5 {
        let peaks: Vec<f32> = (0..3).map(|r| h[5 * r + column].1).collect();
        assert!(increasing(&peaks), "brighter as ks grows: {peaks:?}");
    }
}

#[test]
fn slide_14_r_meets_v_at_the_highlight_and_the_side_view_is_the_same_equation() {
    let d = fig_color::vector_data(ctx()).unwrap();
    assert_eq!(d.probes.len(), 3);
    let h = d.probes[0];
    assert!(
        h.r.angle_between(h.v).to_degrees() < 3.0,
        "{}",
        h.r.angle_between(h.v)
    );
    for q in &d.probes {
        // R is L mirrored about N: unit, in the plane of N and L, at the same angle to N.
        assert!((q.r.length() - 1.0).abs() < 1e-4);
        assert!(q.n.dot(q.l.cross(q.r)).abs() < 1e-4);
        assert!((q.n.dot(q.r) - q.n.dot(q.l)).abs() < 1e-4);
    }
    // Shading the front view's own positions and normals reproduces the pipeline's image.
    let again = shade_for_viewer(&d.scene, &d.scene, &d.front);
    let linear = d.front.linear.as_ref().unwrap();
    let mask = covered(&d.front);
    for (i, c) in again.iter().enumerate().filter(|(i, _)| mask[*i]) {
        assert!(
            (*c - rgb_at(linear, i)).abs().max_element() < 2e-3,
            "pixel {i}"
        );
    }
    assert!(covered(&d.side).iter().filter(|&&c| c).count() > 1000 / 4);
    assert_eq!(d.side_shaded.len(), (d.side.width * d.side.height) as usize);
}

fn pixel_of(scene: &Scene, p: Vec3) -> usize {
    let q = Projector::new(scene).world_to_pixel(p).unwrap();
    q.y as usize * scene.render.width as usize + q.x as usize
}

#[test]
fn slides_15_17_coloured_lights_add_up() {
    let scene = ctx().scene("15-rgb-spots.toml").unwrap();
    let full = ctx()
        .render(
            &scene,
            Outputs {
                terms: true,
                ..Outputs::default()
            },
        )
        .unwrap();
    let t = full.terms.as_ref().unwrap();
    let mut sum = vec![0.0f32; t.diffuse.len()];
    for k in 0..scene.lights.len() {
        let alone = ctx()
            .render(
                &scene,
                Outputs {
                    light: Some(k),
                    ..Outputs::default()
                },
            )
            .unwrap();
        for (s, v) in sum.iter_mut().zip(alone.terms.unwrap().light.unwrap()) {
            *s += v;
        }
    }
    for ((s, d), sp) in sum.iter().zip(&t.diffuse).zip(&t.specular) {
        assert!((s - d - sp).abs() < 1e-4);
    }
    // Where the spots hit the wall (z = 0): each alone in its own colour; beyond the middle of
    // two, both added; in the middle, all three: white.
    let hits: Vec<Vec3> = scene
        .lights
        .iter()
        .map(|l| match l.kind {
            litpipe::LightKind::Spot {
                position,
                direction,
                ..
            } => position - position.z / direction.z * direction,
            _ => unreachable!(),
        })
        .collect();
    let linear = full.linear.as_ref().unwrap();
    let at = |p: Vec3| rgb_at(linear, pixel_of(&scene, p));
    let lit = |c: Vec3| [c.x > 0.5, c.y > 0.5, c.z > 0.5];
    assert_eq!(lit(at(Vec3::ZERO)), [true, true, true]);
    for k in 0..3 {
        let mut own = [false; 3];
        own[k] = true;
        assert_eq!(lit(at(hits[k])), own, "spot {k} alone");
        let mut pair = [true; 3];
        pair[k] = false;
        assert_eq!(lit(at(-0.8 * hits[k])), pair, "the other two without {k}");
    }
}

#[test]
fn slide_16_each_channel_is_the_object_colour_times_the_light() {
    let (_, frames) = fig_color::object_color_panels(ctx()).unwrap();
    let diffuse = |f: &Frame| f.terms.as_ref().unwrap().diffuse.clone();
    let white = diffuse(&frames[0]);
    for (k, f) in frames.iter().enumerate().skip(1) {
        let coloured = diffuse(f);
        for i in 0..white.len() {
            let expected = if i % 3 == k - 1 { white[i] } else { 0.0 };
            assert!((coloured[i] - expected).abs() < 1e-5);
        }
    }
}

#[test]
fn slides_18_20_the_room_adds_its_terms_one_by_one() {
    let [(_, ambient), (_, diffuse), (_, full)] = fig_color::room_panels(ctx()).unwrap();
    let t = full.terms.as_ref().unwrap();
    let (a, d) = (ambient.linear.unwrap(), diffuse.linear.unwrap());
    for i in 0..a.len() {
        let base = t.ambient[i] + t.emission[i];
        assert!((a[i] - base).abs() < 1e-4, "ambient only");
        assert!(
            (d[i] - base - t.diffuse[i]).abs() < 1e-4,
            "ambient + diffuse"
        );
    }
    assert!(t.specular.iter().copied().fold(0.0, f32::max) > 0.5);
    assert!(t.diffuse.iter().sum::<f32>() > t.ambient.iter().sum::<f32>());
}
