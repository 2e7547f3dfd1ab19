//! The files posted with a request, and nothing else: what a posted scene's `mesh = NAME`
//! and its mesh files' own references (an OBJ's `.mtl`, a glTF's buffers) are looked up in.
//! No name is ever joined to a path on the server: a name is a key in a map, so `../`, an
//! absolute path, a symlink's name or an encoded variant of them is simply not a posted part.

use litpipe_io::mesh_file::Files;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Mutex;

/// Most parts one multipart body may have.
pub(super) const MAX_PARTS: usize = 64;

/// The posted parts, by name.
#[derive(Default)]
pub(crate) struct Parts {
    files: BTreeMap<String, Vec<u8>>,
    /// The names looked up that no part has, for the message of a failed load.
    missing: Mutex<Vec<String>>,
    /// What a glTF part may draw (`--max-triangles`), checked before the reader allocates.
    max_elements: Option<usize>,
}

/// Checks that `name` is a plain file name: what a part may be called.
pub(crate) fn check_name(name: &str) -> Result<(), String> {
    let plain = !name.is_empty()
        && name.len() <= 255
        && name != "."
        && name != ".."
        && !name.contains(['/', '\\'])
        && !name.chars().any(char::is_control);
    if plain {
        Ok(())
    } else {
        Err(format!(
            "part \"{}\": a part's name must be a plain file name (no /, \\, .. or control characters, at most 255 bytes)",
            litpipe_io::error::escaped(name)
        ))
    }
}

impl Parts {
    /// Adds a part; its name must be [`check_name`]'s plain file name, not taken before.
    pub(crate) fn insert(&mut self, name: String, bytes: Vec<u8>) -> Result<(), String> {
        check_name(&name)?;
        if self.files.len() >= MAX_PARTS {
            return Err(format!("more than {MAX_PARTS} parts"));
        }
        if self.files.contains_key(&name) {
            return Err(format!(
                "part \"{}\" is posted twice",
                litpipe_io::error::escaped(&name)
            ));
        }
        self.files.insert(name, bytes);
        Ok(())
    }

    /// No parts yet; a glTF part may draw at most `max_triangles` triangles and vertices.
    pub(crate) fn limited(max_triangles: usize) -> Parts {
        Parts {
            max_elements: Some(max_triangles),
            ..Parts::default()
        }
    }

    /// How many parts there are.
    pub(crate) fn len(&self) -> usize {
        self.files.len()
    }

    /// Takes the part `name` out.
    pub(crate) fn take(&mut self, name: &str) -> Option<Vec<u8>> {
        self.files.remove(name)
    }

    /// The parts' names, comma-separated, for messages.
    pub(crate) fn names(&self) -> String {
        if self.files.is_empty() {
            return "none".into();
        }
        let names: Vec<String> = self
            .files
            .keys()
            .map(|n| litpipe_io::error::escaped(n))
            .collect();
        names.join(", ")
    }

    /// The names looked up that were not posted.
    pub(crate) fn missing(&self) -> Vec<String> {
        self.missing.lock().map(|m| m.clone()).unwrap_or_default()
    }
}

impl Files for Parts {
    fn read(&self, name: &str) -> std::io::Result<Vec<u8>> {
        match self.files.get(name) {
            Some(bytes) => Ok(bytes.clone()),
            None => {
                if let Ok(mut m) = self.missing.lock() {
                    m.push(name.to_string());
                }
                Err(std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    "not a posted part",
                ))
            }
        }
    }

    fn path(&self, name: &str) -> PathBuf {
        PathBuf::from(name)
    }

    fn max_elements(&self) -> usize {
        self.max_elements.unwrap_or(usize::MAX)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_that_are_not_plain_file_names_are_refused() {
        for bad in [
            "",
            ".",
            "..",
            "../x.obj",
            "a/../../x.obj",
            "/etc/passwd",
            "..\\x.obj",
            "C:\\x.obj",
            "sub/x.obj",
            "x\u{0}.obj",
            "x\n.obj",
        ] {
            let err = check_name(bad).unwrap_err();
            assert!(err.contains("plain file name"), "{bad:?}: {err}");
        }
        for good in ["x.obj", "..x.obj", "%2e%2e%2fx.obj", "a b.STL", "model.glb"] {
            assert_eq!(check_name(good), Ok(()), "{good:?}");
        }
    }

    #[test]
    fn lookups_see_only_the_posted_parts() {
        let mut parts = Parts::default();
        parts.insert("a.obj".into(), b"v 0 0 0".to_vec()).unwrap();
        assert_eq!(parts.read("a.obj").unwrap(), b"v 0 0 0");
        // Names that would reach the same file through a folder are other names here.
        for other in ["./a.obj", "../a.obj", "/a.obj", "A.OBJ", "a.obj/"] {
            assert_eq!(
                parts.read(other).unwrap_err().kind(),
                std::io::ErrorKind::NotFound
            );
        }
        assert_eq!(parts.missing().len(), 5);
        assert!(parts.insert("a.obj".into(), Vec::new()).is_err());
    }
}
