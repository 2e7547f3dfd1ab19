//! glTF 2.0 and GLB files (being written).

use super::{Files, MeshFile};
use crate::error::{ErrorKind, LoadError};
use std::path::Path;

/// Reads `bytes`, a glTF JSON or GLB file; `path` names it in messages and `files` opens its
/// external buffers and images.
pub(crate) fn read(path: &Path, _bytes: &[u8], _files: &dyn Files) -> Result<MeshFile, LoadError> {
    Err(LoadError::new(
        path,
        ErrorKind::Invalid,
        "glTF files are not read yet",
    ))
}
