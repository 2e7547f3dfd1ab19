//! STL files (being written).

use super::MeshFile;
use crate::error::{ErrorKind, LoadError};
use std::path::Path;

/// Reads `bytes`, a STL file; `path` names it in messages.
pub(crate) fn read(path: &Path, _bytes: &[u8]) -> Result<MeshFile, LoadError> {
    Err(LoadError::new(
        path,
        ErrorKind::Invalid,
        "STL files are not read yet",
    ))
}
