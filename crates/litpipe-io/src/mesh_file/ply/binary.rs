//! The direct reader of binary PLY bodies whose layout it knows: one pass over the bytes.

use super::*;
use crate::error::{ErrorKind, LoadError, escaped};
use ply_rs_bw::ply::{Encoding, Header, PropertyType, ScalarType};
use std::path::Path;

/// A scalar at the start of `b`, as `f64` (`b` holds at least its size).
#[inline]
pub(super) fn scalar_at(b: &[u8], t: &ScalarType, big: bool) -> f64 {
    macro_rules! get {
        ($ty:ty, $n:expr) => {{
            let a: [u8; $n] = b[..$n].try_into().unwrap_or([0; $n]);
            f64::from(if big {
                <$ty>::from_be_bytes(a)
            } else {
                <$ty>::from_le_bytes(a)
            })
        }};
    }
    match t {
        ScalarType::Char => f64::from(b[0] as i8),
        ScalarType::UChar => f64::from(b[0]),
        ScalarType::Short => get!(i16, 2),
        ScalarType::UShort => get!(u16, 2),
        ScalarType::Int => get!(i32, 4),
        ScalarType::UInt => get!(u32, 4),
        ScalarType::Float => get!(f32, 4),
        ScalarType::Double => get!(f64, 8),
    }
}

/// An integer type's largest value, which a colour channel of that type is divided by.
pub(super) fn color_scale(t: &ScalarType) -> f64 {
    match t {
        ScalarType::Char => f64::from(i8::MAX),
        ScalarType::UChar => f64::from(u8::MAX),
        ScalarType::Short => f64::from(i16::MAX),
        ScalarType::UShort => f64::from(u16::MAX),
        ScalarType::Int => f64::from(i32::MAX),
        ScalarType::UInt => f64::from(u32::MAX),
        ScalarType::Float | ScalarType::Double => 1.0,
    }
}

/// How the direct reader walks one property of a record with lists: the list's count and item
/// types (`None` for a scalar), the scalar's or item's size, and whether it is the corners.
pub(super) type Step = (Option<(ScalarType, ScalarType)>, usize, bool);

pub(super) fn read_binary_fast(
    path: &Path,
    header: &Header,
    scan: &Scan,
    plan: &Plan,
    body: &[u8],
) -> Result<Decoded, LoadError> {
    let big = header.encoding == Encoding::BinaryBigEndian;
    let n_faces = header.elements[plan.face].count;
    let mut out = plan.decoded(plan.n_vertices, n_faces);
    let file_offset = |o: usize| (scan.body_start + o) as u64;
    let truncated = |o: usize, what: &str, index: usize| {
        LoadError::at_byte(
            path,
            file_offset(o),
            ErrorKind::Invalid,
            format!(
                "the file ends inside {} {index} (it is truncated)",
                escaped(what)
            ),
        )
    };
    let mut pos = 0usize;
    let mut vertex_start = 0;
    for (k, element) in header.elements.values().enumerate() {
        if k == plan.vertex {
            let size = fixed_size(element).unwrap_or(0);
            // Each slot's offset in the record, its type and its scale.
            let mut fields: Vec<(usize, usize, ScalarType, f64)> = Vec::new();
            let mut off = 0;
            for (name, p) in &element.properties {
                if let PropertyType::Scalar(t) = &p.data_type {
                    if let Some(s) = slot(name) {
                        let scale = if COLOR_SLOTS.contains(&s) {
                            color_scale(t)
                        } else {
                            1.0
                        };
                        fields.push((s, off, t.clone(), scale));
                    }
                    off += scalar_size(t);
                }
            }
            let total = element.count * size; // checked against the body already
            if body.len() - pos < total {
                let i = (body.len() - pos) / size.max(1);
                return Err(truncated(pos + i * size, "vertex", i));
            }
            vertex_start = pos;
            let mut v = [0f32; 23];
            for record in body[pos..pos + total].chunks_exact(size.max(1)) {
                for (s, off, t, scale) in &fields {
                    v[*s] = match t {
                        ScalarType::Float => {
                            let b: [u8; 4] = record[*off..*off + 4].try_into().unwrap_or([0; 4]);
                            if big {
                                f32::from_be_bytes(b)
                            } else {
                                f32::from_le_bytes(b)
                            }
                        }
                        _ => (scalar_at(&record[*off..], t, big) / scale) as f32,
                    };
                }
                out.push_vertex(plan, &v);
            }
            pos += total;
            continue;
        }
        if let Some(size) = fixed_size(element) {
            let total = element.count * size;
            if body.len() - pos < total {
                let i = (body.len() - pos) / size.max(1);
                return Err(truncated(pos + i * size, &element.name, i));
            }
            pos += total;
            continue;
        }
        let is_face = k == plan.face;
        let mut corners: Vec<i64> = Vec::new();
        // The common face record, a single list of 4-byte indices after a one-byte count,
        // read in a tight loop; anything else goes property by property below.
        let simple = is_face && element.properties.len() == 1;
        let item = match element.properties.first().map(|(_, p)| &p.data_type) {
            Some(PropertyType::List(
                ScalarType::UChar,
                t @ (ScalarType::Int | ScalarType::UInt),
            )) => Some(t.clone()),
            _ => None,
        };
        if let Some(item) = item.filter(|_| simple) {
            let n_vertices = plan.n_vertices as u64;
            let signed = item == ScalarType::Int;
            let index_at = |o: usize| -> i64 {
                let b: [u8; 4] = body[o..o + 4].try_into().unwrap_or([0; 4]);
                let u = if big {
                    u32::from_be_bytes(b)
                } else {
                    u32::from_le_bytes(b)
                };
                if signed {
                    i64::from(u as i32)
                } else {
                    i64::from(u)
                }
            };
            for index in 0..element.count {
                let start = pos;
                let Some(&c) = body.get(pos) else {
                    return Err(truncated(start, &element.name, index));
                };
                let n = usize::from(c);
                let end = pos + 1 + 4 * n;
                if end > body.len() {
                    return Err(truncated(start, &element.name, index));
                }
                if n == 3 {
                    let t = [index_at(pos + 1), index_at(pos + 5), index_at(pos + 9)];
                    if t.iter().all(|&i| (i as u64) < n_vertices) {
                        out.triangles.push(t.map(|i| i as u32));
                        pos = end;
                        continue;
                    }
                }
                corners.clear();
                corners.extend((0..n).map(|j| index_at(pos + 1 + 4 * j)));
                fan(
                    index,
                    corners.iter().copied(),
                    plan.n_vertices,
                    &mut out.triangles,
                )
                .map_err(|m| LoadError::at_byte(path, file_offset(start), ErrorKind::Invalid, m))?;
                pos = end;
            }
            continue;
        }
        // Each property's size (scalars) or count and item types (lists), and whether it is
        // the face's corners.
        let steps: Vec<Step> = element
            .properties
            .iter()
            .map(|(name, p)| match &p.data_type {
                PropertyType::Scalar(t) => (None, scalar_size(t), false),
                PropertyType::List(c, t) => (
                    Some((c.clone(), t.clone())),
                    scalar_size(t),
                    is_face && *name == plan.indices_name,
                ),
            })
            .collect();
        for index in 0..element.count {
            let start = pos;
            for (list, size, corners_here) in &steps {
                let Some((count_type, item)) = list else {
                    pos += size;
                    if pos > body.len() {
                        return Err(truncated(start, &element.name, index));
                    }
                    continue;
                };
                let Some(&c) = body.get(pos) else {
                    return Err(truncated(start, &element.name, index));
                };
                let n = match count_type {
                    ScalarType::Char if (c as i8) < 0 => {
                        return Err(LoadError::at_byte(
                            path,
                            file_offset(pos),
                            ErrorKind::Invalid,
                            format!(
                                "{} {index} has a list of {} entries",
                                escaped(&element.name),
                                c as i8
                            ),
                        ));
                    }
                    _ => usize::from(c),
                };
                pos += 1;
                let end = pos + n * size;
                if end > body.len() {
                    return Err(truncated(start, &element.name, index));
                }
                if *corners_here {
                    corners.clear();
                    corners.extend(
                        body[pos..end]
                            .chunks_exact(*size)
                            .map(|b| scalar_at(b, item, big) as i64),
                    );
                }
                pos = end;
            }
            if is_face {
                fan(
                    index,
                    corners.iter().copied(),
                    plan.n_vertices,
                    &mut out.triangles,
                )
                .map_err(|m| LoadError::at_byte(path, file_offset(start), ErrorKind::Invalid, m))?;
            }
        }
    }
    let size = fixed_size(&header.elements[plan.vertex]).unwrap_or(0);
    out.check_positions(|i, m| {
        LoadError::at_byte(
            path,
            file_offset(vertex_start + i * size),
            ErrorKind::Invalid,
            m,
        )
    })?;
    Ok(out)
}
