//! Inputs: mesh and scene files, folders of them (searched recursively, in name order), and
//! list files (`.txt`: one path a line; `.jsonl`: one JSON string or `{"input": ..., "name":
//! ...}` a line), relative paths in a list being relative to the list's folder.

use serde_json::Value;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// One input of a batch: a file to render and the name of its output folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Input {
    /// The file, as given or found.
    pub path: PathBuf,
    /// The output folder's name (`OUT/NAME/`), unique in the batch.
    pub name: String,
}

/// The extensions of files that folders are searched for.
pub const EXTENSIONS: [&str; 6] = ["obj", "ply", "stl", "gltf", "glb", "toml"];

fn has_render_extension(p: &Path) -> bool {
    p.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| EXTENSIONS.iter().any(|x| e.eq_ignore_ascii_case(x)))
}

fn extension_is(p: &Path, ext: &str) -> bool {
    p.extension().is_some_and(|e| e.eq_ignore_ascii_case(ext))
}

/// Expands `args` into the batch's inputs, in order, each with a unique name: the file's stem
/// (characters other than letters, digits, `-`, `_` and `.` become `_`), with `-2`, `-3`, ...
/// for a stem seen before. A path that does not exist stays an input (its row will say so); a
/// list file or folder that cannot be read is an error.
pub fn expand(args: &[PathBuf]) -> Result<Vec<Input>, String> {
    let mut found: Vec<(PathBuf, Option<String>)> = Vec::new();
    for a in args {
        if a.is_dir() {
            let mut files = Vec::new();
            walk(a, &mut files)?;
            files.sort();
            found.extend(files.into_iter().map(|f| (f, None)));
        } else if extension_is(a, "txt") || extension_is(a, "jsonl") {
            read_list(a, &mut found)?;
        } else {
            found.push((a.clone(), None));
        }
    }
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut inputs = Vec::with_capacity(found.len());
    for (path, name) in found {
        let base = name.unwrap_or_else(|| {
            path.file_stem()
                .map_or("input".into(), |s| s.to_string_lossy().into_owned())
        });
        let base = safe_name(&base);
        let n = seen.entry(base.clone()).or_insert(0);
        *n += 1;
        let name = if *n == 1 { base } else { format!("{base}-{n}") };
        inputs.push(Input { path, name });
    }
    // A later `-2` could still meet an earlier name that was `x-2` by itself.
    let mut all = std::collections::HashSet::new();
    for i in &inputs {
        if !all.insert(i.name.clone()) {
            return Err(format!(
                "two inputs would both write to the folder \"{}\"; name them in a .jsonl list",
                i.name
            ));
        }
    }
    Ok(inputs)
}

/// A name safe as one folder: letters, digits, `-`, `_` and `.` kept, others `_`; never
/// empty, `.` or `..`.
pub fn safe_name(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() || s.chars().all(|c| c == '.') {
        format!("_{s}")
    } else {
        s
    }
}

fn walk(dir: &Path, files: &mut Vec<PathBuf>) -> Result<(), String> {
    let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for entry in entries {
        let entry = entry.map_err(|e| format!("{}: {e}", dir.display()))?;
        let path = entry.path();
        let kind = entry
            .file_type()
            .map_err(|e| format!("{}: {e}", path.display()))?;
        if kind.is_dir() {
            walk(&path, files)?;
        } else if has_render_extension(&path) {
            files.push(path);
        }
    }
    Ok(())
}

fn read_list(list: &Path, found: &mut Vec<(PathBuf, Option<String>)>) -> Result<(), String> {
    let text = std::fs::read_to_string(list).map_err(|e| format!("{}: {e}", list.display()))?;
    let base = list.parent().unwrap_or(Path::new(""));
    let jsonl = extension_is(list, "jsonl");
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || (!jsonl && line.starts_with('#')) {
            continue;
        }
        let at = || format!("{}:{}", list.display(), i + 1);
        let (path, name) = if jsonl {
            let v: Value =
                serde_json::from_str(line).map_err(|e| format!("{}: not JSON: {e}", at()))?;
            match v {
                Value::String(s) => (s, None),
                Value::Object(ref o) => {
                    let path = o.get("input").and_then(Value::as_str).ok_or_else(|| {
                        format!("{}: expected \"input\": \"PATH\" in the object", at())
                    })?;
                    let name = match o.get("name") {
                        None | Some(Value::Null) => None,
                        Some(Value::String(n)) => Some(n.clone()),
                        Some(_) => return Err(format!("{}: \"name\" must be a string", at())),
                    };
                    (path.to_string(), name)
                }
                _ => {
                    return Err(format!(
                        "{}: expected a path string or an object with \"input\"",
                        at()
                    ));
                }
            }
        } else {
            (line.to_string(), None)
        };
        let p = Path::new(&path);
        found.push((
            if p.is_absolute() {
                p.to_path_buf()
            } else {
                base.join(p)
            },
            name,
        ));
    }
    Ok(())
}
