//! The service's answers, in process (the router called as a tower service, no sockets):
//! status codes and messages of every endpoint, every path-escape attempt, every limit, the
//! queue, a panicking handler, CORS. tests/serve.rs runs the binary itself over TCP.

use super::*;
use axum::body::{Body, Bytes};
use axum::http::Request;
use tower::ServiceExt;

fn limits() -> Limits {
    Limits {
        jobs: 2,
        ..Limits::default()
    }
}

fn service(limits: Limits) -> (Router, Arc<Shared>) {
    let shared = Shared::new(limits.checked().unwrap_or_else(|f| panic!("{}", f.0)));
    let app = app(shared.clone(), true, None).unwrap_or_else(|f| panic!("{}", f.0));
    (app, shared)
}

struct Answer {
    status: StatusCode,
    headers: axum::http::HeaderMap,
    body: Vec<u8>,
}

impl Answer {
    /// The error's one line, checking the body is exactly `{"error": "..."}`.
    fn error(&self) -> String {
        assert_eq!(
            self.headers[header::CONTENT_TYPE],
            "application/json",
            "status {}",
            self.status
        );
        let v: serde_json::Value = serde_json::from_slice(&self.body).expect("JSON");
        let o = v.as_object().expect("an object");
        assert_eq!(o.len(), 1, "{v}");
        let m = o["error"].as_str().expect("a string").to_string();
        assert!(!m.is_empty() && !m.contains('\n'), "{m:?}");
        m
    }

    /// The PNG's width and height, checking it is a PNG.
    fn png_size(&self) -> (u32, u32) {
        assert_eq!(
            self.status,
            StatusCode::OK,
            "{}",
            String::from_utf8_lossy(&self.body)
        );
        assert_eq!(self.headers[header::CONTENT_TYPE], "image/png");
        assert_eq!(&self.body[..8], b"\x89PNG\r\n\x1a\n");
        let be = |i: usize| u32::from_be_bytes(self.body[i..i + 4].try_into().unwrap());
        (be(16), be(20))
    }
}

async fn send(app: &Router, request: Request<Body>) -> Answer {
    let response = app.clone().oneshot(request).await.expect("infallible");
    let (parts, body) = response.into_parts();
    let body = axum::body::to_bytes(body, usize::MAX).await.expect("body");
    Answer {
        status: parts.status,
        headers: parts.headers,
        body: body.to_vec(),
    }
}

fn post(uri: &str, content_type: &str, body: impl Into<Body>) -> Request<Body> {
    Request::post(uri)
        .header(header::CONTENT_TYPE, content_type)
        .body(body.into())
        .unwrap()
}

const CUBE_OBJ: &str = include_str!("../../../../scenes/gallery/cube-welded.obj");

fn sphere(segments: f64) -> litpipe::Mesh {
    let mut p = litpipe::primitives::Primitive::from_name("sphere").unwrap();
    p.set("segments", segments).unwrap();
    p.set("rings", segments / 2.0).unwrap();
    p.mesh()
}

/// A multipart/form-data body of (field name, file name, bytes).
fn multipart(parts: &[(&str, Option<&str>, &[u8])]) -> (String, Vec<u8>) {
    let boundary = "litpipe-test-boundary-7d1f";
    let mut body = Vec::new();
    for (name, file, bytes) in parts {
        body.extend_from_slice(format!("--{boundary}\r\n").as_bytes());
        let file = file.map_or(String::new(), |f| format!("; filename=\"{f}\""));
        body.extend_from_slice(
            format!("Content-Disposition: form-data; name=\"{name}\"{file}\r\n\r\n").as_bytes(),
        );
        body.extend_from_slice(bytes);
        body.extend_from_slice(b"\r\n");
    }
    body.extend_from_slice(format!("--{boundary}--\r\n").as_bytes());
    (format!("multipart/form-data; boundary={boundary}"), body)
}

#[tokio::test]
async fn every_format_renders_by_content_type_or_query() {
    let (app, _) = service(limits());
    let mesh = sphere(16.0);
    let stl = litpipe_io::mesh_writer::stl_bytes(&mesh, "test");
    let ply = litpipe_io::mesh_writer::ply_bytes(&mesh, "test");
    for (uri, ct, body) in [
        ("/render?width=40&height=30", "model/stl", stl.clone()),
        (
            "/render?width=40&height=30&format=stl",
            "application/octet-stream",
            stl,
        ),
        ("/render?width=40&height=30", "model/ply", ply.clone()),
        ("/render?width=40&height=30&format=PLY", "text/plain", ply),
        ("/render?width=40&height=30", "model/obj", CUBE_OBJ.into()),
        (
            "/render?width=40&height=30&shading=flat&samples=1&alpha=true&azimuth=30&elevation=-20",
            "model/obj",
            CUBE_OBJ.into(),
        ),
        (
            "/render?width=40&height=30",
            "application/toml",
            b"[[objects]]\nmesh = \"teapot\"\n".to_vec(),
        ),
    ] {
        let a = send(&app, post(uri, ct, body)).await;
        assert_eq!(a.png_size(), (40, 30), "{uri} {ct}");
    }
}

#[tokio::test]
async fn bad_requests_are_400_with_one_line() {
    let (app, shared) = service(limits());
    for (uri, ct, body, expect) in [
        (
            "/render?bogus=1",
            "model/obj",
            CUBE_OBJ,
            "unknown query parameter \"bogus\"",
        ),
        (
            "/render?width=4&width=5",
            "model/obj",
            CUBE_OBJ,
            "\"width\" is given twice",
        ),
        (
            "/render?width=wide",
            "model/obj",
            CUBE_OBJ,
            "width must be a whole number, got \"wide\"",
        ),
        (
            "/render?shading=toon",
            "model/obj",
            CUBE_OBJ,
            "shading must be flat, gouraud or phong",
        ),
        (
            "/render?alpha=maybe",
            "model/obj",
            CUBE_OBJ,
            "alpha must be true or false",
        ),
        (
            "/render?width=0",
            "model/obj",
            CUBE_OBJ,
            "query: render.width: must be in 1..=16384, got 0",
        ),
        ("/render?samples=3", "model/obj", CUBE_OBJ, "query: "),
        (
            "/render?elevation=91",
            "model/obj",
            CUBE_OBJ,
            "elevation must be a number of degrees in -90..=90, got 91",
        ),
        (
            "/render?azimuth=NaN",
            "model/obj",
            CUBE_OBJ,
            "azimuth must be a finite number of degrees",
        ),
        (
            "/render?azimuth=10",
            "application/toml",
            "[[objects]]\nmesh = \"cube\"\n",
            "scene.toml: azimuth and elevation choose the view of a mesh file",
        ),
        ("/render", "model/obj", "v 0 0 0\nf 1 2 3\n", "body.obj:2"),
        ("/render", "model/stl", "solid x\nfacet oops", "body.stl"),
        (
            "/render",
            "application/toml",
            "[render]\nwidht = 3\n",
            "scene.toml:2:1: ",
        ),
        (
            "/render",
            "application/toml",
            "[[objects]]\nmesh = \"sphere\"\nsegments = -1\n",
            "scene.toml:3:12: objects[0]",
        ),
    ] {
        let a = send(&app, post(uri, ct, body)).await;
        assert_eq!(a.status, StatusCode::BAD_REQUEST, "{uri}: {}", a.error());
        let m = a.error();
        assert!(m.contains(expect), "{uri}: {m:?} lacks {expect:?}");
    }
    // Not UTF-8, empty, and a multipart body that is not one.
    let a = send(&app, post("/render", "application/toml", vec![0xff, 0xfe])).await;
    assert_eq!(
        (a.status, a.error().as_str()),
        (
            StatusCode::BAD_REQUEST,
            "scene.toml: the scene is not UTF-8 text"
        )
    );
    let a = send(&app, post("/render", "model/glb", Vec::new())).await;
    assert_eq!(
        a.status,
        StatusCode::UNSUPPORTED_MEDIA_TYPE,
        "{}",
        a.error()
    );
    let a = send(&app, post("/render", "model/gltf-binary", Vec::new())).await;
    assert_eq!(a.status, StatusCode::BAD_REQUEST, "{}", a.error());
    let a = send(
        &app,
        post("/render", "multipart/form-data; boundary=x", "garbage"),
    )
    .await;
    assert_eq!(a.status, StatusCode::BAD_REQUEST);
    assert!(
        a.error().starts_with("malformed multipart body"),
        "{}",
        a.error()
    );
    let a = send(&app, post("/render", "multipart/form-data", "garbage")).await;
    assert_eq!(a.status, StatusCode::BAD_REQUEST, "{}", a.error());
    assert_eq!(
        shared.counters.renders_in_progress.load(Ordering::SeqCst),
        0
    );
}

#[tokio::test]
async fn unknown_formats_are_415_paths_404_methods_405() {
    let (app, _) = service(limits());
    for (uri, ct, expect) in [
        (
            "/render",
            "application/octet-stream",
            "unknown body format (Content-Type \"application/octet-stream\")",
        ),
        ("/render?format=fbx", "model/obj", "unknown format \"fbx\""),
    ] {
        let a = send(&app, post(uri, ct, CUBE_OBJ)).await;
        assert_eq!(a.status, StatusCode::UNSUPPORTED_MEDIA_TYPE);
        assert!(a.error().contains(expect), "{}", a.error());
    }
    let a = send(
        &app,
        Request::post("/render").body(Body::from(CUBE_OBJ)).unwrap(),
    )
    .await;
    assert_eq!(a.status, StatusCode::UNSUPPORTED_MEDIA_TYPE);
    assert!(a.error().contains("no Content-Type"), "{}", a.error());
    let (ct, body) = multipart(&[("file", Some("model.fbx"), b"x")]);
    let a = send(&app, post("/render", &ct, body)).await;
    assert_eq!(
        a.status,
        StatusCode::UNSUPPORTED_MEDIA_TYPE,
        "{}",
        a.error()
    );

    let a = send(
        &app,
        Request::get("/etc/passwd").body(Body::empty()).unwrap(),
    )
    .await;
    assert_eq!(
        (a.status, a.error().as_str()),
        (StatusCode::NOT_FOUND, "no such path")
    );
    let a = send(
        &app,
        Request::get("/../Cargo.toml").body(Body::empty()).unwrap(),
    )
    .await;
    assert_eq!(a.status, StatusCode::NOT_FOUND);
    let a = send(&app, Request::get("/render").body(Body::empty()).unwrap()).await;
    assert_eq!(a.status, StatusCode::METHOD_NOT_ALLOWED);
    a.error();
    let a = send(&app, Request::get("/health").body(Body::empty()).unwrap()).await;
    assert_eq!(a.status, StatusCode::OK);
    let h: serde_json::Value = serde_json::from_slice(&a.body).unwrap();
    assert_eq!(h["status"], "ok");
    assert_eq!(h["renders_in_progress"], 0);
    assert_eq!(h["renders_queued"], 0);
    assert_eq!(h["limits"]["jobs"], 2);
}

#[tokio::test]
async fn a_scene_reads_its_parts_and_nothing_else() {
    let (app, _) = service(limits());
    // A part it names renders.
    let scene = b"[render]\nwidth = 32\nheight = 24\n[[objects]]\nmesh = \"cube.obj\"\n";
    let (ct, body) = multipart(&[
        ("scene", None, scene),
        ("cube.obj", Some("cube.obj"), CUBE_OBJ.as_bytes()),
    ]);
    assert_eq!(
        send(&app, post("/render", &ct, body)).await.png_size(),
        (32, 24)
    );

    // A real file on this machine, by absolute path, and through a symlink to it.
    let real = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenes/gallery/cube-welded.obj")
        .canonicalize()
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let link = dir.path().join("link.obj");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    let cwd_relative = "../../scenes/gallery/cube-welded.obj".to_string();
    for name in [
        real.display().to_string(),
        link.display().to_string(),
        cwd_relative,
        "../cube.obj".into(),
        "./cube.obj".into(),
        "sub/../cube.obj".into(),
        "%2e%2e%2fcube.obj".into(),
        "..%2Fcube.obj".into(),
        "..\\\\cube.obj".into(),
        "/etc/passwd.obj".into(),
        "file:///etc/passwd.obj".into(),
        "link.obj".into(),
    ] {
        let scene = format!("[[objects]]\nmesh = \"{name}\"\n");
        let (ct, body) = multipart(&[
            ("scene", None, scene.as_bytes()),
            ("cube.obj", Some("cube.obj"), CUBE_OBJ.as_bytes()),
        ]);
        let a = send(&app, post("/render", &ct, body)).await;
        assert_eq!(a.status, StatusCode::BAD_REQUEST, "{name}");
        let m = a.error();
        assert!(
            m.contains("not found (a posted scene may name only the parts posted with it; posted: cube.obj)"),
            "{name}: {m}"
        );
    }
    // A scene posted alone can name no file at all.
    let scene = format!("[[objects]]\nmesh = \"{}\"\n", real.display());
    let a = send(&app, post("/render", "application/toml", scene.clone())).await;
    assert_eq!(a.status, StatusCode::BAD_REQUEST);
    assert!(a.error().contains("not found"), "{}", a.error());

    // A glTF part's buffer outside the parts.
    let gltf = format!(
        r#"{{"asset":{{"version":"2.0"}},"buffers":[{{"uri":"{}","byteLength":36}}]}}"#,
        real.display()
    );
    let (ct, body) = multipart(&[("m.gltf", Some("m.gltf"), gltf.as_bytes())]);
    let a = send(&app, post("/render", &ct, body)).await;
    assert_eq!(a.status, StatusCode::BAD_REQUEST, "{}", a.error());

    // Part names that are not plain file names, as a file name or as a field name.
    for bad in [
        "../cube.obj",
        "/tmp/cube.obj",
        "a/b.obj",
        "..\\cube.obj",
        "..",
        "",
    ] {
        for parts in [
            [
                ("scene", None, scene.as_bytes()),
                ("x", Some(bad), CUBE_OBJ.as_bytes()),
            ],
            [
                ("scene", None, scene.as_bytes()),
                (bad, None, CUBE_OBJ.as_bytes()),
            ],
            [
                ("scene", Some(bad), scene.as_bytes()),
                ("c.obj", None, CUBE_OBJ.as_bytes()),
            ],
        ] {
            let (ct, body) = multipart(&parts);
            let a = send(&app, post("/render", &ct, body)).await;
            assert_eq!(a.status, StatusCode::BAD_REQUEST, "{bad:?}");
            let m = a.error();
            assert!(
                m.contains("plain file name") || m.contains("no name"),
                "{bad:?}: {m}"
            );
        }
    }
}

#[tokio::test]
async fn each_limit_is_enforced() {
    let small = Limits {
        max_body_bytes: 1000,
        max_triangles: 500,
        max_pixels: 100 * 100,
        max_samples: 4,
        ..limits()
    };
    let (app, shared) = service(small);
    // Body: declared, and streamed without a length.
    let big = vec![b' '; 1001];
    let a = send(&app, post("/render", "model/obj", big.clone())).await;
    assert_eq!(a.status, StatusCode::PAYLOAD_TOO_LARGE);
    assert!(
        a.error().contains("limit of 1000 bytes (--max-body-bytes)"),
        "{}",
        a.error()
    );
    let chunks = futures_chunks(vec![
        Bytes::from(big[..600].to_vec()),
        Bytes::from(big[600..].to_vec()),
    ]);
    let a = send(&app, post("/render", "model/obj", chunks)).await;
    assert_eq!(a.status, StatusCode::PAYLOAD_TOO_LARGE, "{}", a.error());
    // Exactly at the limit is read (and is not a mesh).
    let a = send(&app, post("/render", "model/obj", vec![b'#'; 1000])).await;
    assert_eq!(a.status, StatusCode::BAD_REQUEST, "{}", a.error());

    for (uri, body, expect) in [
        (
            "/render?width=101&height=100",
            "[[objects]]\nmesh = \"cube\"\n",
            "the image is 101x100 = 10100 pixels, over this server's limit of 10000 (--max-pixels)",
        ),
        (
            "/render",
            "[render]\nwidth = 200\nheight = 200\n[[objects]]\nmesh = \"cube\"\n",
            "over this server's limit of 10000 (--max-pixels)",
        ),
        (
            "/render?width=10&height=10&samples=8",
            "[[objects]]\nmesh = \"cube\"\n",
            "8 samples per pixel is over this server's limit of 4 (--max-samples)",
        ),
        (
            "/render?width=10&height=10",
            "[[objects]]\nmesh = \"sphere\"\nsegments = 64\nrings = 32\n",
            "over this server's limit of 500 (--max-triangles)",
        ),
    ] {
        let a = send(&app, post(uri, "application/toml", body)).await;
        assert_eq!(a.status, StatusCode::UNPROCESSABLE_ENTITY, "{uri} {body}");
        assert!(a.error().contains(expect), "{}", a.error());
    }
    // Just inside every limit renders.
    let a = send(
        &app,
        post(
            "/render?width=100&height=100&samples=4",
            "application/toml",
            "[[objects]]\nmesh = \"cube\"\n",
        ),
    )
    .await;
    assert_eq!(a.png_size(), (100, 100));
    let h = super::health(&shared);
    assert_eq!(
        (
            h["renders_in_progress"].as_u64(),
            h["renders_queued"].as_u64()
        ),
        (Some(0), Some(0))
    );
}

/// A glTF of one triangle's accessor drawn by `n` primitives: n triangles from 48 bytes.
fn gltf_drawing_one_triangle(n: usize) -> String {
    let prim = r#"{"attributes":{"POSITION":0}}"#;
    let prims = vec![prim; n].join(",");
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],"meshes":[{{"primitives":[{prims}]}}],"accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}}],"bufferViews":[{{"buffer":0,"byteLength":36}}],"buffers":[{{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}}]}}"#
    )
}

#[tokio::test]
async fn a_gltf_that_multiplies_its_bytes_is_stopped_before_it_allocates() {
    let (app, _) = service(Limits {
        max_triangles: 500,
        ..limits()
    });
    let a = send(
        &app,
        post(
            "/render?width=8&height=8",
            "model/gltf+json",
            gltf_drawing_one_triangle(150),
        ),
    )
    .await;
    assert_eq!(a.png_size(), (8, 8));
    let a = send(
        &app,
        post(
            "/render?width=8&height=8",
            "model/gltf+json",
            gltf_drawing_one_triangle(200),
        ),
    )
    .await;
    assert_eq!(a.status, StatusCode::BAD_REQUEST);
    assert!(
        a.error()
            .contains("draws more than 500 vertices or triangles"),
        "{}",
        a.error()
    );
}

/// A body of these chunks, without a Content-Length.
fn futures_chunks(chunks: Vec<Bytes>) -> Body {
    let (tx, rx) = tokio::sync::mpsc::channel::<Result<Bytes, std::io::Error>>(chunks.len().max(1));
    for c in chunks {
        tx.try_send(Ok(c)).unwrap();
    }
    drop(tx);
    stream_body(rx)
}

/// A body fed from a channel: it ends when the sender is dropped, stalls while it is held.
fn stream_body(rx: tokio::sync::mpsc::Receiver<Result<Bytes, std::io::Error>>) -> Body {
    struct Chan(tokio::sync::mpsc::Receiver<Result<Bytes, std::io::Error>>);
    impl http_body::Body for Chan {
        type Data = Bytes;
        type Error = std::io::Error;
        fn poll_frame(
            mut self: std::pin::Pin<&mut Self>,
            cx: &mut std::task::Context<'_>,
        ) -> std::task::Poll<Option<Result<http_body::Frame<Bytes>, std::io::Error>>> {
            self.0
                .poll_recv(cx)
                .map(|o| o.map(|r| r.map(http_body::Frame::data)))
        }
    }
    Body::new(Chan(rx))
}

#[tokio::test]
async fn render_time_and_body_time_are_bounded() {
    let (app, shared) = service(Limits {
        max_render_seconds: 0.001,
        body_timeout_seconds: 0.2,
        jobs: 1,
        ..limits()
    });
    let scene =
        "[render]\nwidth = 1024\nheight = 1024\nsamples = 16\n[[objects]]\nmesh = \"teapot\"\n";
    let a = send(&app, post("/render", "application/toml", scene)).await;
    assert_eq!(a.status, StatusCode::UNPROCESSABLE_ENTITY);
    assert!(
        a.error()
            .contains("took longer than this server's limit of 0.001 s (--max-render-seconds)"),
        "{}",
        a.error()
    );
    // A body that stops arriving.
    let (tx, rx) = tokio::sync::mpsc::channel(1);
    tx.send(Ok(Bytes::from_static(b"v 0 0 0\n"))).await.unwrap();
    let a = send(&app, post("/render", "model/obj", stream_body(rx))).await;
    assert_eq!(a.status, StatusCode::REQUEST_TIMEOUT);
    assert!(
        a.error().contains("did not arrive within 0.2 s"),
        "{}",
        a.error()
    );
    drop(tx);
    // The render the deadline gave up on finishes and frees its slot.
    for _ in 0..600 {
        if shared.counters.renders_in_progress.load(Ordering::SeqCst) == 0 {
            break;
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    assert_eq!(
        shared.counters.renders_in_progress.load(Ordering::SeqCst),
        0
    );
    assert_eq!(shared.slots.available_permits(), 1);
    assert_eq!(shared.admitted.available_permits(), 1 + 8);
}

#[tokio::test]
async fn past_the_queue_is_503_with_retry_after() {
    let (app, shared) = service(Limits {
        jobs: 1,
        queue: 1,
        ..limits()
    });
    // Two uploads that have not finished hold the render slot's and the queue's places.
    let (tx1, rx1) = tokio::sync::mpsc::channel(1);
    let (tx2, rx2) = tokio::sync::mpsc::channel(1);
    let first = tokio::spawn(send_owned(
        app.clone(),
        post("/render?width=8&height=8", "model/obj", stream_body(rx1)),
    ));
    let second = tokio::spawn(send_owned(
        app.clone(),
        post("/render?width=8&height=8", "model/obj", stream_body(rx2)),
    ));
    while shared.counters.renders_queued.load(Ordering::SeqCst) < 2 {
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    let a = send(&app, post("/render", "model/obj", CUBE_OBJ)).await;
    assert_eq!(a.status, StatusCode::SERVICE_UNAVAILABLE);
    assert_eq!(a.headers[header::RETRY_AFTER], "1");
    assert!(a.error().starts_with("busy: "), "{}", a.error());
    let h = super::health(&shared);
    assert_eq!(h["rejected_busy_total"], 1);
    // One finishes its upload; the other disconnects mid-upload (its request is dropped).
    tx1.send(Ok(Bytes::from_static(CUBE_OBJ.as_bytes())))
        .await
        .unwrap();
    drop(tx1);
    second.abort();
    drop(tx2);
    assert_eq!(first.await.unwrap().png_size(), (8, 8));
    let _ = second.await;
    assert_eq!(shared.counters.renders_queued.load(Ordering::SeqCst), 0);
    assert_eq!(
        shared.counters.renders_in_progress.load(Ordering::SeqCst),
        0
    );
    assert_eq!(shared.admitted.available_permits(), 2);
    // And the server takes new work.
    assert_eq!(
        send(
            &app,
            post("/render?width=8&height=8", "model/obj", CUBE_OBJ)
        )
        .await
        .png_size(),
        (8, 8)
    );
}

async fn send_owned(app: Router, request: Request<Body>) -> Answer {
    send(&app, request).await
}

#[tokio::test]
async fn a_panicking_handler_is_a_500_and_the_server_goes_on() {
    let shared = Shared::new(limits().checked().ok().unwrap());
    let router = Router::new().route(
        "/boom",
        axum::routing::get(|| async {
            let v: Vec<&str> = Vec::new();
            v.first().copied().expect("a deliberate panic")
        }),
    );
    let app = finish(router.merge(page::routes()), shared.clone(), None)
        .ok()
        .unwrap();
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let a = send(&app, Request::get("/boom").body(Body::empty()).unwrap()).await;
    std::panic::set_hook(hook);
    assert_eq!(a.status, StatusCode::INTERNAL_SERVER_ERROR);
    assert!(a.error().starts_with("internal error"));
    assert_eq!(shared.counters.requests_in_flight.load(Ordering::SeqCst), 0);
    let a = send(&app, Request::get("/").body(Body::empty()).unwrap()).await;
    assert_eq!(a.status, StatusCode::OK);
}

#[tokio::test]
async fn no_cors_unless_asked_for() {
    let preflight = || {
        Request::options("/render")
            .header(header::ORIGIN, "https://app.example.com")
            .header(header::ACCESS_CONTROL_REQUEST_METHOD, "POST")
            .body(Body::empty())
            .unwrap()
    };
    let (closed, _) = service(limits());
    let a = send(&closed, preflight()).await;
    assert!(!a.headers.contains_key(header::ACCESS_CONTROL_ALLOW_ORIGIN));
    let a = send(
        &closed,
        post("/render?width=8&height=8", "model/obj", CUBE_OBJ),
    )
    .await;
    assert!(!a.headers.contains_key(header::ACCESS_CONTROL_ALLOW_ORIGIN));

    let shared = Shared::new(limits().checked().ok().unwrap());
    let open = app(shared, true, Some("https://app.example.com"))
        .ok()
        .unwrap();
    let a = send(&open, preflight()).await;
    assert_eq!(
        a.headers[header::ACCESS_CONTROL_ALLOW_ORIGIN],
        "https://app.example.com"
    );
    assert!(
        app(
            Shared::new(limits().checked().ok().unwrap()),
            true,
            Some("*")
        )
        .is_err()
    );
}

#[tokio::test]
async fn the_page_is_served_without_the_api_and_the_api_only_with_it() {
    let shared = Shared::new(limits().checked().ok().unwrap());
    let page_only = app(shared, false, None).ok().unwrap();
    for (name, content_type, bytes) in page::FILES {
        let a = send(
            &page_only,
            Request::get(format!("/{name}"))
                .body(Body::empty())
                .unwrap(),
        )
        .await;
        assert_eq!(a.status, StatusCode::OK);
        assert_eq!(a.headers[header::CONTENT_TYPE], content_type);
        assert_eq!(a.body, bytes);
    }
    let a = send(&page_only, post("/render", "model/obj", CUBE_OBJ)).await;
    assert_eq!(a.status, StatusCode::NOT_FOUND);
    let a = send(
        &page_only,
        Request::get("/health").body(Body::empty()).unwrap(),
    )
    .await;
    assert_eq!(a.status, StatusCode::NOT_FOUND);
}
