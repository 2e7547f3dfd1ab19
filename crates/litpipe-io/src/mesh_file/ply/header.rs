//! The PLY header: litpipe's own pass over its lines (magic, format, duplicates, where the
//! body starts), `ply-rs-bw`'s parse of it, and the check of its counts against the body.

use super::*;
use crate::error::{ErrorKind, LoadError, escaped};
use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{ElementDef, Encoding, Header, PropertyType, ScalarType};
use std::collections::HashSet;
use std::path::Path;

/// What the reader's own pass over the header found.
pub(super) struct Scan {
    /// Offset of the first byte after the `end_header` line.
    pub(super) body_start: usize,
    /// Number of lines up to and including `end_header`.
    pub(super) header_lines: usize,
    /// The line of each `element` declaration, in order.
    pub(super) element_lines: Vec<usize>,
}

/// One line of the header as text (lossy, without its line break).
pub(super) fn header_line(raw: &[u8]) -> String {
    let raw = raw.strip_suffix(b"\n").unwrap_or(raw);
    let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
    String::from_utf8_lossy(raw).into_owned()
}

/// Checks the magic, the format line and that no element or property is declared twice, and
/// finds where the body starts.
pub(super) fn scan_header(path: &Path, bytes: &[u8]) -> Result<Scan, LoadError> {
    let mut offset = 0;
    let mut line_no = 0;
    // Names seen, in sets: a header of a million properties must not take a million squared.
    let mut elements: HashSet<String> = HashSet::new();
    let mut element = String::new();
    let mut properties: HashSet<String> = HashSet::new();
    let mut element_lines = Vec::new();
    let mut format_seen = false;
    while offset < bytes.len() {
        let end = bytes[offset..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |p| offset + p + 1);
        let text = header_line(&bytes[offset..end]);
        offset = end;
        line_no += 1;
        let words: Vec<&str> = text.split_ascii_whitespace().collect();
        if line_no == 1 {
            if words != ["ply"] {
                return Err(LoadError::new(
                    path,
                    ErrorKind::Invalid,
                    "not a PLY file: it does not start with the line \"ply\"",
                ));
            }
            continue;
        }
        let bad = |msg: String| Err(LoadError::at_line(path, line_no, ErrorKind::Invalid, msg));
        match words.first().copied() {
            Some("end_header") => {
                if !format_seen {
                    return bad("the header has no format line".into());
                }
                return Ok(Scan {
                    body_start: end,
                    header_lines: line_no,
                    element_lines,
                });
            }
            Some("format") => {
                let known = ["ascii", "binary_little_endian", "binary_big_endian"];
                match words.get(1) {
                    Some(f) if known.contains(f) => format_seen = true,
                    other => {
                        return bad(format!(
                            "unknown PLY format \"{}\"; litpipe reads ascii, \
                             binary_little_endian and binary_big_endian",
                            escaped(other.copied().unwrap_or(""))
                        ));
                    }
                }
            }
            Some("element") => {
                let name = words.get(1).copied().unwrap_or("").to_string();
                if !elements.insert(name.clone()) {
                    return bad(format!("element \"{}\" is declared twice", escaped(&name)));
                }
                element = name;
                properties.clear();
                element_lines.push(line_no);
            }
            Some("property") => {
                let name = words.last().copied().unwrap_or("").to_string();
                if !elements.is_empty() && !properties.insert(name.clone()) {
                    return bad(format!(
                        "property \"{}\" of element \"{}\" is declared twice",
                        escaped(&name),
                        escaped(&element)
                    ));
                }
            }
            _ => {}
        }
    }
    if line_no == 0 {
        return Err(LoadError::new(
            path,
            ErrorKind::Invalid,
            "not a PLY file: it is empty (a PLY file starts with the line \"ply\")",
        ));
    }
    Err(LoadError::new(
        path,
        ErrorKind::Invalid,
        "the PLY header has no end_header line (the file is truncated or not a PLY file)",
    ))
}

/// The header as `ply-rs-bw` reads it.
pub(super) fn parse_header(path: &Path, bytes: &[u8], scan: &Scan) -> Result<Header, LoadError> {
    let mut reader = Reader::new(&bytes[..scan.body_start]);
    Parser::<Skip>::new()
        .read_header(&mut reader)
        .map_err(|e| match e.line() {
            Some(line) => {
                let text = bytes
                    .split(|&b| b == b'\n')
                    .nth(line.saturating_sub(1))
                    .map(header_line)
                    .unwrap_or_default();
                LoadError::at_line(
                    path,
                    line,
                    ErrorKind::Invalid,
                    format!("malformed PLY header line \"{}\"", escaped(&text)),
                )
            }
            None => LoadError::new(
                path,
                ErrorKind::Invalid,
                format!("malformed PLY header: {}", first_line(&e.to_string())),
            ),
        })
}

/// The first line of a library's message, made safe to print.
pub(super) fn first_line(message: &str) -> String {
    escaped(message.lines().next().unwrap_or("").trim())
}

pub(super) fn scalar_size(t: &ScalarType) -> usize {
    match t {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    }
}

pub(super) fn type_name(t: &ScalarType) -> &'static str {
    match t {
        ScalarType::Char => "char",
        ScalarType::UChar => "uchar",
        ScalarType::Short => "short",
        ScalarType::UShort => "ushort",
        ScalarType::Int => "int",
        ScalarType::UInt => "uint",
        ScalarType::Float => "float",
        ScalarType::Double => "double",
    }
}

/// The fewest bytes one binary record of `element` can take (every list empty).
pub(super) fn min_binary_size(element: &ElementDef) -> usize {
    element
        .properties
        .values()
        .map(|p| match &p.data_type {
            PropertyType::Scalar(t) => scalar_size(t),
            PropertyType::List(count, _) => scalar_size(count),
        })
        .sum()
}

/// Whether every record of `element` has the same size (no lists), and that size.
pub(super) fn fixed_size(element: &ElementDef) -> Option<usize> {
    element
        .properties
        .values()
        .all(|p| matches!(p.data_type, PropertyType::Scalar(_)))
        .then(|| min_binary_size(element))
}

/// Refuses a header whose counts the body cannot hold, before anything is read or allocated.
pub(super) fn check_counts(
    path: &Path,
    header: &Header,
    scan: &Scan,
    body_len: usize,
) -> Result<(), LoadError> {
    let ascii = header.encoding == Encoding::Ascii;
    let mut needed: usize = 0;
    for (k, element) in header.elements.values().enumerate() {
        // An ASCII record is a line: at least one number and a line break. A binary record of
        // no properties takes no bytes, but still counts one here so that a count is bounded.
        let min = if ascii {
            2
        } else {
            min_binary_size(element).max(1)
        };
        let total = element.count.checked_mul(min);
        let need = total.map_or_else(|| "more than 2^64".to_string(), |t| format!("at least {t}"));
        needed = total
            .and_then(|t| needed.checked_add(t))
            .unwrap_or(usize::MAX);
        // The last line of an ASCII file may lack its line break.
        let available = if ascii { body_len + 1 } else { body_len };
        if needed > available {
            let line = scan.element_lines.get(k).copied().unwrap_or(1);
            return Err(LoadError::at_line(
                path,
                line,
                ErrorKind::Invalid,
                format!(
                    "the header declares {} \"{}\" elements, which need {need} bytes \
                     ({min} each{}), but only {body_len} bytes follow the header \
                     (the file is truncated or its header is wrong)",
                    element.count,
                    escaped(&element.name),
                    if k > 0 {
                        ", after the elements before it"
                    } else {
                        ""
                    },
                ),
            ));
        }
    }
    Ok(())
}
