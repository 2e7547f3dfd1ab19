//! Load errors: one line that names the file, and the line and column where known.

use std::fmt;
use std::path::{Path, PathBuf};

/// Something in an input file (or the file itself) that cannot be used.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadError {
    /// The file, as the user named it.
    pub file: PathBuf,
    /// 1-based line and column, where known.
    pub location: Option<(usize, usize)>,
    /// Byte offset into a binary file, where known (and no line is).
    pub byte: Option<u64>,
    /// What is wrong, in one sentence.
    pub message: String,
    /// What kind of problem this is, for callers that map errors to exception types.
    pub kind: ErrorKind,
}

/// The broad class of a [`LoadError`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// A file does not exist.
    NotFound,
    /// A file could not be read or written for another reason.
    Io,
    /// The content is malformed or a value is out of range.
    Invalid,
    /// A value has the wrong type.
    Type,
}

impl LoadError {
    /// An error with no position.
    pub fn new(file: impl AsRef<Path>, kind: ErrorKind, message: impl Into<String>) -> Self {
        LoadError {
            file: file.as_ref().to_path_buf(),
            location: None,
            byte: None,
            message: message.into(),
            kind,
        }
    }

    /// An error at byte `offset` of `source`.
    pub fn at(
        file: impl AsRef<Path>,
        source: &str,
        offset: Option<usize>,
        kind: ErrorKind,
        message: impl Into<String>,
    ) -> Self {
        LoadError {
            location: offset.map(|o| line_column(source, o)),
            ..LoadError::new(file, kind, message)
        }
    }

    /// An error at byte `offset` of a binary file.
    pub fn at_byte(
        file: impl AsRef<Path>,
        offset: u64,
        kind: ErrorKind,
        message: impl Into<String>,
    ) -> Self {
        LoadError {
            byte: Some(offset),
            ..LoadError::new(file, kind, message)
        }
    }

    /// An error at 1-based `line` of a text file.
    pub fn at_line(
        file: impl AsRef<Path>,
        line: usize,
        kind: ErrorKind,
        message: impl Into<String>,
    ) -> Self {
        LoadError {
            location: Some((line, 1)),
            ..LoadError::new(file, kind, message)
        }
    }

    /// An I/O error on `file`.
    pub fn io(file: impl AsRef<Path>, e: &std::io::Error) -> Self {
        let kind = if e.kind() == std::io::ErrorKind::NotFound {
            ErrorKind::NotFound
        } else {
            ErrorKind::Io
        };
        let message = match e.kind() {
            std::io::ErrorKind::NotFound => "no such file".to_string(),
            _ => e.to_string(),
        };
        LoadError::new(file, kind, message)
    }
}

/// 1-based line and column (in characters) of byte `offset` in `source`.
pub fn line_column(source: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(source.len());
    let before = &source[..source.floor_char_boundary(offset)];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some((line, column)) = self.location {
            write!(f, ":{line}:{column}")?;
        } else if let Some(byte) = self.byte {
            write!(f, ": byte {byte}")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for LoadError {}

/// `text` made safe to print inside a message: control characters (such as the escape that
/// starts a terminal's control sequences) are written as Rust escapes (`\u{1b}`), and past
/// 80 characters the rest is cut to `...`. Every piece of a file that a message quotes goes
/// through this, so printing an error cannot clear or retitle the user's terminal.
pub fn escaped(text: &str) -> String {
    const MAX: usize = 80;
    let mut out = String::new();
    for (i, c) in text.chars().enumerate() {
        if i == MAX {
            out.push_str("...");
            break;
        }
        if c.is_control() || c == '\u{fffd}' {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_are_one_based() {
        let s = "a = 1\nbb = 2\n";
        assert_eq!(line_column(s, 0), (1, 1));
        assert_eq!(line_column(s, 6), (2, 1));
        assert_eq!(line_column(s, 9), (2, 4));
    }

    #[test]
    fn escaped_text_has_no_control_characters() {
        let e = escaped("a\x1b[2J\x1b]0;owned\x07b\u{e9}\n");
        assert_eq!(e, "a\\u{1b}[2J\\u{1b}]0;owned\\u{7}b\u{e9}\\n");
        assert!(!e.chars().any(char::is_control));
        assert_eq!(escaped(&"x".repeat(100)), format!("{}...", "x".repeat(80)));
    }

    #[test]
    fn a_byte_offset_is_shown_when_no_line_is() {
        let e = LoadError::at_byte("m.stl", 84, ErrorKind::Invalid, "bad");
        assert_eq!(e.to_string(), "m.stl: byte 84: bad");
    }

    #[test]
    fn display_is_one_line_with_position() {
        let e = LoadError::at("s.toml", "x\ny = 3", Some(2), ErrorKind::Invalid, "bad");
        assert_eq!(e.to_string(), "s.toml:2:1: bad");
    }
}
