//! The browser page, embedded in the binary: web/'s files, with the WebAssembly module that
//! scripts/build-wasm.sh builds and commits (web/litpipe_wasm.wasm, checked against its
//! sources by `scripts/build-wasm.sh --check` in the browser test), so that an installed
//! litpipe serves the page with no checkout and building the CLI needs no wasm32 target.

use axum::Router;
use axum::http::{HeaderValue, header};
use axum::response::IntoResponse;
use axum::routing::get;

/// Each file of the page: its name, its Content-Type and its bytes.
pub(crate) const FILES: [(&str, &str, &[u8]); 5] = [
    (
        "index.html",
        "text/html; charset=utf-8",
        include_bytes!("../../../../web/index.html"),
    ),
    (
        "main.js",
        "text/javascript; charset=utf-8",
        include_bytes!("../../../../web/main.js"),
    ),
    (
        "worker.js",
        "text/javascript; charset=utf-8",
        include_bytes!("../../../../web/worker.js"),
    ),
    (
        "style.css",
        "text/css; charset=utf-8",
        include_bytes!("../../../../web/style.css"),
    ),
    (
        "litpipe_wasm.wasm",
        "application/wasm",
        include_bytes!("../../../../web/litpipe_wasm.wasm"),
    ),
];

/// The page's scripts come from this server alone; WebAssembly may be compiled.
const CONTENT_SECURITY_POLICY: &str = "default-src 'self'; script-src 'self' 'wasm-unsafe-eval'; \
     img-src 'self' data: blob:; object-src 'none'; base-uri 'none'; frame-ancestors 'none'";

/// `GET /` (index.html) and `GET /NAME` for each of [`FILES`].
pub(super) fn routes() -> Router {
    let mut router = Router::new();
    for (name, content_type, bytes) in FILES {
        let answer = move || async move {
            (
                [
                    (header::CONTENT_TYPE, HeaderValue::from_static(content_type)),
                    (header::CACHE_CONTROL, HeaderValue::from_static("no-cache")),
                    (
                        header::CONTENT_SECURITY_POLICY,
                        HeaderValue::from_static(CONTENT_SECURITY_POLICY),
                    ),
                ],
                bytes,
            )
                .into_response()
        };
        if name == "index.html" {
            router = router.route("/", get(answer));
        }
        router = router.route(&format!("/{name}"), get(answer));
    }
    router
}
