//! PLY bodies through `ply-rs-bw`: ASCII ones and binary layouts the direct reader does not
//! take, with its errors told in litpipe's words.

use super::*;
use crate::error::{ErrorKind, LoadError, escaped};
use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{
    ElementDef, Encoding, Header, PropertyAccess, PropertyAccessResult, PropertyType, ScalarType,
};
use std::path::Path;

/// A record of an element litpipe does not read.
pub(super) struct Skip;

impl PropertyAccess for Skip {
    fn new() -> Self {
        Skip
    }
}

/// A vertex record: every attribute litpipe reads, by slot.
pub(super) struct Vertex([f32; 23]);

impl Vertex {
    fn set(&mut self, name: &str, value: f64, scale: f64) -> PropertyAccessResult {
        match slot(name) {
            Some(s) => {
                let scale = if COLOR_SLOTS.contains(&s) { scale } else { 1.0 };
                self.0[s] = (value / scale) as f32;
                PropertyAccessResult::Set
            }
            None => PropertyAccessResult::Ignored,
        }
    }
}

impl PropertyAccess for Vertex {
    fn new() -> Self {
        Vertex([0.0; 23])
    }
    fn set_char(&mut self, name: &str, value: i8) -> PropertyAccessResult {
        self.set(name, value.into(), color_scale(&ScalarType::Char))
    }
    fn set_uchar(&mut self, name: &str, value: u8) -> PropertyAccessResult {
        self.set(name, value.into(), color_scale(&ScalarType::UChar))
    }
    fn set_short(&mut self, name: &str, value: i16) -> PropertyAccessResult {
        self.set(name, value.into(), color_scale(&ScalarType::Short))
    }
    fn set_ushort(&mut self, name: &str, value: u16) -> PropertyAccessResult {
        self.set(name, value.into(), color_scale(&ScalarType::UShort))
    }
    fn set_int(&mut self, name: &str, value: i32) -> PropertyAccessResult {
        self.set(name, value.into(), color_scale(&ScalarType::Int))
    }
    fn set_uint(&mut self, name: &str, value: u32) -> PropertyAccessResult {
        self.set(name, value.into(), color_scale(&ScalarType::UInt))
    }
    fn set_float(&mut self, name: &str, value: f32) -> PropertyAccessResult {
        self.set(name, value.into(), 1.0)
    }
    fn set_double(&mut self, name: &str, value: f64) -> PropertyAccessResult {
        self.set(name, value, 1.0)
    }
}

/// A face record: its corner lists under either name.
#[derive(Default)]
pub(super) struct Face {
    vertex_indices: Vec<i64>,
    vertex_index: Vec<i64>,
}

impl Face {
    fn set<T: Into<i64>>(&mut self, name: &str, value: Vec<T>) -> PropertyAccessResult {
        let list = match name {
            "vertex_indices" => &mut self.vertex_indices,
            "vertex_index" => &mut self.vertex_index,
            _ => return PropertyAccessResult::Ignored,
        };
        *list = value.into_iter().map(Into::into).collect();
        PropertyAccessResult::Set
    }
}

impl PropertyAccess for Face {
    fn new() -> Self {
        Face::default()
    }
    fn set_list_char(&mut self, name: &str, value: Vec<i8>) -> PropertyAccessResult {
        self.set(name, value)
    }
    fn set_list_uchar(&mut self, name: &str, value: Vec<u8>) -> PropertyAccessResult {
        self.set(name, value)
    }
    fn set_list_short(&mut self, name: &str, value: Vec<i16>) -> PropertyAccessResult {
        self.set(name, value)
    }
    fn set_list_ushort(&mut self, name: &str, value: Vec<u16>) -> PropertyAccessResult {
        self.set(name, value)
    }
    fn set_list_int(&mut self, name: &str, value: Vec<i32>) -> PropertyAccessResult {
        self.set(name, value)
    }
    fn set_list_uint(&mut self, name: &str, value: Vec<u32>) -> PropertyAccessResult {
        self.set(name, value)
    }
}

pub(super) fn read_with_ply_rs(
    path: &Path,
    header: &Header,
    scan: &Scan,
    plan: &Plan,
    body: &[u8],
) -> Result<Decoded, LoadError> {
    let ascii = header.encoding == Encoding::Ascii;
    let mut reader = Reader::new(body);
    let mut vertices: Vec<Vertex> = Vec::new();
    let mut faces: Vec<Face> = Vec::new();
    // The body line (ASCII) or record number at which each element starts.
    let mut first_record = 0usize;
    let mut vertex_first = 0;
    let mut face_first = 0;
    // The byte offset of the vertex records, while every record before them has a fixed size.
    let mut vertex_offset = Some(0usize);
    let mut fixed_before = Some(0usize);
    for (k, element) in header.elements.values().enumerate() {
        let failed = |e: ply_rs_bw::parser::ParseError| {
            ply_rs_error(path, header, scan, body, element, first_record, &e)
        };
        if k == plan.vertex {
            vertex_first = first_record;
            vertex_offset = fixed_before;
            vertices = Parser::<Vertex>::new()
                .read_payload_for_element(&mut reader, element, header)
                .map_err(failed)?;
        } else if k == plan.face {
            face_first = first_record;
            faces = Parser::<Face>::new()
                .read_payload_for_element(&mut reader, element, header)
                .map_err(failed)?;
        } else {
            Parser::<Skip>::new()
                .read_payload_for_element(&mut reader, element, header)
                .map_err(failed)?;
        }
        first_record += element.count;
        fixed_before = fixed_before
            .zip(fixed_size(element))
            .map(|(before, size)| before + size * element.count);
    }
    let mut out = plan.decoded(vertices.len(), faces.len().saturating_mul(2));
    for v in &vertices {
        out.push_vertex(plan, &v.0);
    }
    drop(vertices);
    let line_of = |first: usize, i: usize| scan.header_lines + first + i + 1;
    let vertex_size = fixed_size(&header.elements[plan.vertex]);
    out.check_positions(|i, m| {
        if ascii {
            LoadError::at_line(path, line_of(vertex_first, i), ErrorKind::Invalid, m)
        } else if let Some((offset, size)) = vertex_offset.zip(vertex_size) {
            let o = scan.body_start + offset + i * size;
            LoadError::at_byte(path, o as u64, ErrorKind::Invalid, m)
        } else {
            LoadError::new(path, ErrorKind::Invalid, m)
        }
    })?;
    for (f, face) in faces.iter().enumerate() {
        let corners = if plan.indices_name == "vertex_indices" {
            &face.vertex_indices
        } else {
            &face.vertex_index
        };
        fan(
            f,
            corners.iter().copied(),
            plan.n_vertices,
            &mut out.triangles,
        )
        .map_err(|m| {
            if ascii {
                LoadError::at_line(path, line_of(face_first, f), ErrorKind::Invalid, m)
            } else {
                LoadError::new(path, ErrorKind::Invalid, m)
            }
        })?;
    }
    Ok(out)
}

/// `ply-rs-bw`'s error while reading `element`'s records (the first of which is record
/// `first` of the body), told in litpipe's words and placed at its line where it has one.
pub(super) fn ply_rs_error(
    path: &Path,
    header: &Header,
    scan: &Scan,
    body: &[u8],
    element: &ElementDef,
    first: usize,
    e: &ply_rs_bw::parser::ParseError,
) -> LoadError {
    let name = escaped(&element.name);
    // ply-rs-bw counts the body's lines (or binary records) from 1.
    let index = e.line().map(|l| l.saturating_sub(1).saturating_sub(first));
    if e.kind() == std::io::ErrorKind::UnexpectedEof {
        let which = index.map_or_else(String::new, |i| format!(" {i}"));
        return LoadError::new(
            path,
            ErrorKind::Invalid,
            format!(
                "the file ends inside {name}{which} (the header declares {}; the file is truncated)",
                element.count
            ),
        );
    }
    if header.encoding == Encoding::Ascii {
        if e.kind() == std::io::ErrorKind::InvalidData && e.line().is_none() {
            return LoadError::new(
                path,
                ErrorKind::Invalid,
                format!("the {name} lines are not text (invalid UTF-8)"),
            );
        }
        if let (Some(line), Some(i)) = (e.line(), index) {
            let text = body
                .split(|&b| b == b'\n')
                .nth(line - 1)
                .map(header_line)
                .unwrap_or_default();
            let why = diagnose_ascii(&text, element)
                .unwrap_or_else(|| format!("cannot read the line \"{}\"", escaped(&text)));
            return LoadError::at_line(
                path,
                scan.header_lines + line,
                ErrorKind::Invalid,
                format!("{name} {i}: {why}"),
            );
        }
    }
    let which = index.map_or_else(String::new, |i| format!(" {i}"));
    LoadError::new(
        path,
        ErrorKind::Invalid,
        format!("cannot read {name}{which}: {}", first_line(&e.to_string())),
    )
}

/// Whether `tok` is a number as PLY's ASCII grammar (and ply-rs-bw) writes it: an optional
/// sign, digits, optionally a point and digits, optionally an exponent.
pub(super) fn ply_number(tok: &str) -> bool {
    let b = tok.as_bytes();
    let mut i = 0;
    let digits = |i: &mut usize| {
        let start = *i;
        while *i < b.len() && b[*i].is_ascii_digit() {
            *i += 1;
        }
        *i > start
    };
    if i < b.len() && (b[i] == b'-' || b[i] == b'+') {
        i += 1;
    }
    if !digits(&mut i) {
        return false;
    }
    if i < b.len() && b[i] == b'.' {
        i += 1;
        if !digits(&mut i) {
            return false;
        }
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        i += 1;
        if i < b.len() && (b[i] == b'-' || b[i] == b'+') {
            i += 1;
        }
        if !digits(&mut i) {
            return false;
        }
    }
    i == b.len()
}

/// What is wrong with an ASCII record `line` of `element`, found again by hand.
pub(super) fn diagnose_ascii(line: &str, element: &ElementDef) -> Option<String> {
    let mut tokens = line.split_ascii_whitespace();
    let check = |tok: Option<&str>, t: &ScalarType, what: &str| -> Option<String> {
        let Some(tok) = tok else {
            return Some(format!(
                "the line ends before {what}; the header declares more values"
            ));
        };
        let shown = escaped(tok);
        let float = matches!(t, ScalarType::Float | ScalarType::Double);
        match tok.parse::<f64>() {
            Ok(v) if !v.is_finite() => {
                return Some(format!("{what} is \"{shown}\", not a finite number"));
            }
            Ok(_) if !ply_number(tok) => {
                return Some(format!(
                    "{what} \"{shown}\" is not a number as PLY writes one (digits on both \
                     sides of a point)"
                ));
            }
            Ok(v) if !float => {
                let (lo, hi) = match t {
                    ScalarType::Char => (f64::from(i8::MIN), f64::from(i8::MAX)),
                    ScalarType::UChar => (0.0, f64::from(u8::MAX)),
                    ScalarType::Short => (f64::from(i16::MIN), f64::from(i16::MAX)),
                    ScalarType::UShort => (0.0, f64::from(u16::MAX)),
                    ScalarType::Int => (f64::from(i32::MIN), f64::from(i32::MAX)),
                    _ => (0.0, f64::from(u32::MAX)),
                };
                if v.fract() != 0.0 || v < lo || v > hi || tok.contains(['.', 'e', 'E']) {
                    return Some(format!(
                        "{what} \"{shown}\" is not a {} (an integer from {lo} to {hi})",
                        type_name(t)
                    ));
                }
            }
            Ok(_) => {}
            Err(_) => return Some(format!("{what} \"{shown}\" is not a number")),
        }
        None
    };
    for (name, p) in &element.properties {
        match &p.data_type {
            PropertyType::Scalar(t) => {
                if let Some(m) = check(tokens.next(), t, name) {
                    return Some(m);
                }
            }
            PropertyType::List(count_type, item) => {
                let tok = tokens.next();
                let what = format!("the length of {name}");
                if let Some(m) = check(tok, count_type, &what) {
                    return Some(m);
                }
                let n: usize = tok.and_then(|t| t.parse().ok()).unwrap_or(0);
                for k in 0..n {
                    if let Some(m) = check(tokens.next(), item, &format!("{name}[{k}]")) {
                        return Some(m);
                    }
                }
            }
        }
    }
    None
}
