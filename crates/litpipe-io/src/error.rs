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
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for LoadError {}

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
    fn display_is_one_line_with_position() {
        let e = LoadError::at("s.toml", "x\ny = 3", Some(2), ErrorKind::Invalid, "bad");
        assert_eq!(e.to_string(), "s.toml:2:1: bad");
    }
}
