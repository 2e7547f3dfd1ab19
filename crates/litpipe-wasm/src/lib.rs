//! litpipe in the browser: a small C ABI over WebAssembly linear memory, with no bindings
//! generator and no bundler. The page's worker (`web/worker.js`) calls it like this:
//!
//! ```text
//! s   = lp_session_new()                      // null if the renderer could not start
//! buf = lp_alloc(len); write UTF-8 text at buf
//! lp_set(s, buf, len)                         // "key=value;key=value", see session::Params
//! lp_load_obj(s, buf, len)                    // an OBJ file's text; sets object=obj
//! lp_load_mesh(s, name, name_len, buf, len)   // a mesh file's bytes, its format by the
//!                                             // extension of the UTF-8 name; sets object=obj
//! lp_free(buf, len)
//! lp_render(s)                                // 0 on success
//! read lp_width(s) * lp_height(s) * 4 RGBA bytes at lp_pixels(s)
//! on a non-zero status: read lp_error_len(s) UTF-8 bytes at lp_error_ptr(s)
//! lp_session_free(s)
//! ```
//!
//! Every function that returns a status returns 0 on success and -1 on failure, with the reason
//! kept as the session's error text. Pointers into linear memory stay valid until the next call
//! into the module (which may grow the memory): copy what you read at once.
//!
//! The crate only builds scenes ([`session`], [`meshes`]); every pixel is drawn by
//! [`litpipe::Renderer`]. It builds natively too, where `examples/native_ref.rs` renders the
//! same parameter strings for the browser test to compare with.

pub mod meshes;
pub mod session;

pub use session::{Params, Session, View};

/// A session behind the ABI: the state and the text of its last error.
pub struct Handle {
    session: Session,
    error: String,
}

impl Handle {
    fn status(&mut self, result: Result<(), String>) -> i32 {
        match result {
            Ok(()) => {
                self.error.clear();
                0
            }
            Err(e) => {
                self.error = e;
                -1
            }
        }
    }
}

/// Allocates `len` zeroed bytes for the caller to write into; free them with [`lp_free`].
#[unsafe(no_mangle)]
pub extern "C" fn lp_alloc(len: usize) -> *mut u8 {
    Box::into_raw(vec![0u8; len].into_boxed_slice()).cast()
}

/// Frees bytes from [`lp_alloc`].
///
/// # Safety
/// `ptr` and `len` must come from one call of [`lp_alloc`], and be freed once.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn lp_free(ptr: *mut u8, len: usize) {
    if !ptr.is_null() {
        // Safety: the caller passes back exactly what lp_alloc returned.
        drop(unsafe { Box::from_raw(std::ptr::slice_from_raw_parts_mut(ptr, len)) });
    }
}

/// A new session with the default parameters, or null if the renderer could not start.
#[unsafe(no_mangle)]
pub extern "C" fn lp_session_new() -> *mut Handle {
    match Session::new() {
        Ok(session) => Box::into_raw(Box::new(Handle {
            session,
            error: String::new(),
        })),
        Err(_) => std::ptr::null_mut(),
    }
}

/// Ends a session.
///
/// # Safety
/// `s` must come from [`lp_session_new`] and not be used afterwards.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn lp_session_free(s: *mut Handle) {
    if !s.is_null() {
        // Safety: the caller gives up a pointer from lp_session_new.
        drop(unsafe { Box::from_raw(s) });
    }
}

/// The UTF-8 text at `ptr`, lossily.
///
/// # Safety
/// `ptr` must point to `len` readable bytes (or be anything when `len` is 0).
unsafe fn text<'a>(ptr: *const u8, len: usize) -> std::borrow::Cow<'a, str> {
    if len == 0 {
        return "".into();
    }
    // Safety: guaranteed by the caller.
    String::from_utf8_lossy(unsafe { std::slice::from_raw_parts(ptr, len) })
}

/// Applies the parameter text at `ptr` (`key=value` items separated by `;` or newlines).
/// Returns 0, or -1 with the items before the bad one applied.
///
/// # Safety
/// `s` must be a live session and `ptr` point to `len` readable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn lp_set(s: *mut Handle, ptr: *const u8, len: usize) -> i32 {
    // Safety: guaranteed by the caller.
    let (h, params) = unsafe { (&mut *s, text(ptr, len)) };
    let result = h.session.params.apply(&params);
    h.status(result)
}

/// Parses the OBJ file text at `ptr` and makes it the object. Returns 0 or -1.
///
/// # Safety
/// `s` must be a live session and `ptr` point to `len` readable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn lp_load_obj(s: *mut Handle, ptr: *const u8, len: usize) -> i32 {
    // Safety: guaranteed by the caller.
    let (h, obj) = unsafe { (&mut *s, text(ptr, len)) };
    let result = h.session.load_obj(&obj);
    h.status(result)
}

/// Reads the mesh file whose bytes are at `ptr` (OBJ, PLY, STL, GLB, or glTF with its buffers
/// as data URIs; the format by the extension of the UTF-8 file name at `name`) and makes it the
/// object. Returns 0 or -1.
///
/// # Safety
/// `s` must be a live session, `name` point to `name_len` readable bytes and `ptr` to `len`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn lp_load_mesh(
    s: *mut Handle,
    name: *const u8,
    name_len: usize,
    ptr: *const u8,
    len: usize,
) -> i32 {
    // Safety: guaranteed by the caller.
    let (h, name) = unsafe { (&mut *s, text(name, name_len)) };
    let bytes: &[u8] = if len == 0 {
        &[]
    } else {
        // Safety: guaranteed by the caller.
        unsafe { std::slice::from_raw_parts(ptr, len) }
    };
    let result = h.session.load_mesh(&name, bytes);
    h.status(result)
}

/// Renders the current view. Returns 0 or -1.
///
/// # Safety
/// `s` must be a live session.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn lp_render(s: *mut Handle) -> i32 {
    // Safety: guaranteed by the caller.
    let h = unsafe { &mut *s };
    let result = h.session.render();
    h.status(result)
}

/// The RGBA bytes of the last render, `4 * lp_width * lp_height` of them, row 0 at the top.
///
/// # Safety
/// `s` must be a live session.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn lp_pixels(s: *const Handle) -> *const u8 {
    // Safety: guaranteed by the caller.
    unsafe { &*s }.session.rgba().as_ptr()
}

/// The width of the last render (0 before the first).
///
/// # Safety
/// `s` must be a live session.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn lp_width(s: *const Handle) -> u32 {
    // Safety: guaranteed by the caller.
    unsafe { &*s }.session.size().0
}

/// The height of the last render (0 before the first).
///
/// # Safety
/// `s` must be a live session.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn lp_height(s: *const Handle) -> u32 {
    // Safety: guaranteed by the caller.
    unsafe { &*s }.session.size().1
}

/// Triangles submitted in the last render.
///
/// # Safety
/// `s` must be a live session.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn lp_triangles(s: *const Handle) -> u32 {
    // Safety: guaranteed by the caller.
    unsafe { &*s }.session.triangles() as u32
}

/// The UTF-8 text of the last error (empty after a success).
///
/// # Safety
/// `s` must be a live session.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn lp_error_ptr(s: *const Handle) -> *const u8 {
    // Safety: guaranteed by the caller.
    unsafe { &*s }.error.as_ptr()
}

/// The length in bytes of the last error's text.
///
/// # Safety
/// `s` must be a live session.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn lp_error_len(s: *const Handle) -> usize {
    // Safety: guaranteed by the caller.
    unsafe { &*s }.error.len()
}
