//! Renders a session's parameter string natively: the reference the browser test compares the
//! page's canvas with.
//!
//! ```text
//! cargo run --release -p litpipe-wasm --example native_ref -- [--mesh FILE] PARAMS OUT.rgba
//! ```
//!
//! `--mesh FILE` (or `--obj FILE`) loads a mesh file as the page loads a dropped one
//! (`Session::load_mesh` with its bytes and name).
//!
//! PARAMS is the text the page passes to `lp_set` (`key=value;key=value`, applied to the
//! defaults). OUT receives `4 * width * height` RGBA bytes, row 0 at the top; one JSON line on
//! stdout gives the size, the triangles and the milliseconds.

use litpipe_wasm::Session;
use std::process::ExitCode;

fn run() -> Result<String, String> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut obj = None;
    if let Some(i) = args.iter().position(|a| a == "--mesh" || a == "--obj") {
        if i + 1 >= args.len() {
            return Err(format!("{} needs a file", args[i]));
        }
        obj = Some(args.remove(i + 1));
        args.remove(i);
    }
    let [params, out] = &args[..] else {
        return Err("usage: native_ref [--mesh FILE] PARAMS OUT.rgba".to_owned());
    };
    let mut session = Session::new()?;
    if let Some(path) = obj {
        let bytes = std::fs::read(&path).map_err(|e| format!("{path}: {e}"))?;
        let name = std::path::Path::new(&path)
            .file_name()
            .map_or_else(|| path.clone(), |n| n.to_string_lossy().into_owned());
        session
            .load_mesh(&name, &bytes)
            .map_err(|e| format!("{path}: {e}"))?;
    }
    session.params.apply(params)?;
    let start = std::time::Instant::now();
    session.render()?;
    let ms = start.elapsed().as_secs_f64() * 1e3;
    std::fs::write(out, session.rgba()).map_err(|e| format!("{out}: {e}"))?;
    let (w, h) = session.size();
    Ok(format!(
        "{{\"width\":{w},\"height\":{h},\"triangles\":{},\"ms\":{ms:.3}}}",
        session.triangles()
    ))
}

fn main() -> ExitCode {
    match run() {
        Ok(line) => {
            println!("{line}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("native_ref: {e}");
            ExitCode::FAILURE
        }
    }
}
