//! The render API: `POST /render` (a mesh file, a scene TOML, or a multipart body of a scene
//! and the files it names; the quick look's options as query parameters; a PNG back) and
//! `GET /health` (the counts in progress, and the limits).
//!
//! A request goes through, in order: the query and the body's format (400, 415, before any
//! byte of the body is read), admission (at most jobs + queue requests hold a body: 503 with
//! Retry-After past it), the body within its size and time (413, 408), a render slot (at most
//! jobs at once; 503 when none frees within the render time), then, on tokio's blocking pool,
//! the CLI's own load (400 with its message), the limits on the loaded scene (422), the render
//! and the PNG, within the render time (422).

use super::parts::{self, Parts};
use super::{ApiError, Gauge, Limits, Shared};
use crate::{Failure, Input, Origin, Overrides, QUICK_LOOK_SAMPLES};
use axum::Router;
use axum::body::Body;
use axum::extract::{DefaultBodyLimit, FromRequest, Multipart, Request, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use clap::ValueEnum;
use http_body_util::BodyExt;
use litpipe_io::error::escaped;
use litpipe_io::mesh_file::Format;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::Duration;

pub(super) fn routes(shared: Arc<Shared>) -> Router {
    Router::new()
        .route("/render", post(render))
        .route("/health", get(health))
        // The body's size is bounded by `read_body`, with its own status and message.
        .layer(DefaultBodyLimit::disable())
        .with_state(shared)
}

async fn health(State(shared): State<Arc<Shared>>) -> Response {
    (
        [(header::CONTENT_TYPE, "application/json")],
        super::health(&shared).to_string(),
    )
        .into_response()
}

/// What a body is: one file of a format, a scene TOML alone, or a multipart body.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Mesh(Format),
    Scene,
    Multipart,
}

/// What was posted, read.
enum Posted {
    Mesh {
        name: PathBuf,
        format: Format,
        bytes: Vec<u8>,
        parts: Parts,
    },
    Scene {
        name: PathBuf,
        source: String,
        parts: Parts,
    },
}

fn bad(message: impl Into<String>) -> ApiError {
    ApiError::new(StatusCode::BAD_REQUEST, message)
}

fn over_limit(message: impl Into<String>) -> ApiError {
    ApiError::new(StatusCode::UNPROCESSABLE_ENTITY, message)
}

fn busy(shared: &Shared, why: &str) -> ApiError {
    shared
        .counters
        .rejected_busy
        .fetch_add(1, Ordering::Relaxed);
    ApiError {
        retry_after: Some(1),
        ..ApiError::new(
            StatusCode::SERVICE_UNAVAILABLE,
            format!("busy: {why}; retry later"),
        )
    }
}

const QUERY_KEYS: &str = "width, height, shading, samples, alpha, azimuth, elevation, format";

/// The query: the quick look's options, and the body's format if given.
fn parse_query(query: &str, threads: usize) -> Result<(Overrides, Option<Kind>), ApiError> {
    let mut o = Overrides {
        threads,
        ..Overrides::default()
    };
    let mut format = None;
    let mut seen: Vec<String> = Vec::new();
    for (key, value) in form_urlencoded::parse(query.as_bytes()) {
        let (key, value) = (key.as_ref(), value.as_ref());
        if seen.iter().any(|k| k == key) {
            return Err(bad(format!(
                "query parameter \"{}\" is given twice",
                escaped(key)
            )));
        }
        seen.push(key.to_string());
        let whole = || {
            value.parse::<u32>().map_err(|_| {
                bad(format!(
                    "{key} must be a whole number, got \"{}\"",
                    escaped(value)
                ))
            })
        };
        let number = || {
            value.parse::<f32>().map_err(|_| {
                bad(format!(
                    "{key} must be a number of degrees, got \"{}\"",
                    escaped(value)
                ))
            })
        };
        match key {
            "width" => o.width = Some(whole()?),
            "height" => o.height = Some(whole()?),
            "samples" => o.samples = Some(whole()?),
            "azimuth" => o.azimuth = Some(number()?),
            "elevation" => o.elevation = Some(number()?),
            "shading" => {
                o.shading = Some(crate::ShadingArg::from_str(value, true).map_err(|_| {
                    bad(format!(
                        "shading must be flat, gouraud or phong, got \"{}\"",
                        escaped(value)
                    ))
                })?)
            }
            "alpha" => {
                o.alpha = match value {
                    "" | "true" | "1" => true,
                    "false" | "0" => false,
                    _ => {
                        return Err(bad(format!(
                            "alpha must be true or false, got \"{}\"",
                            escaped(value)
                        )));
                    }
                }
            }
            "format" => {
                format = Some(match value.to_ascii_lowercase().as_str() {
                    "toml" => Kind::Scene,
                    v => Kind::Mesh(Format::from_name(v).ok_or_else(|| {
                        ApiError::new(
                            StatusCode::UNSUPPORTED_MEDIA_TYPE,
                            format!(
                                "unknown format \"{}\"; litpipe reads glb, gltf, obj, ply, stl and toml",
                                escaped(value)
                            ),
                        )
                    })?),
                })
            }
            _ => {
                return Err(bad(format!(
                    "unknown query parameter \"{}\"; POST /render takes {QUERY_KEYS}",
                    escaped(key)
                )));
            }
        }
    }
    Ok((o, format))
}

/// The body's kind, from `?format=` or the Content-Type.
fn body_kind(headers: &HeaderMap, format: Option<Kind>) -> Result<Kind, ApiError> {
    let content_type = headers
        .get(header::CONTENT_TYPE)
        .map(|v| String::from_utf8_lossy(v.as_bytes()).to_ascii_lowercase());
    let essence = content_type
        .as_deref()
        .map(|c| c.split(';').next().unwrap_or("").trim());
    if essence == Some("multipart/form-data") {
        if format.is_some() {
            return Err(bad(
                "format is for a body that is one file; a multipart body's parts are named by their file names",
            ));
        }
        return Ok(Kind::Multipart);
    }
    if let Some(f) = format {
        return Ok(f);
    }
    let kind = match essence.unwrap_or("") {
        "model/stl"
        | "model/x.stl-binary"
        | "model/x.stl-ascii"
        | "application/sla"
        | "application/vnd.ms-pki.stl" => Kind::Mesh(Format::Stl),
        "model/obj" | "text/x-obj" => Kind::Mesh(Format::Obj),
        "model/ply" | "application/ply" | "text/x-ply" => Kind::Mesh(Format::Ply),
        "model/gltf-binary" => Kind::Mesh(Format::Glb),
        "model/gltf+json" => Kind::Mesh(Format::Gltf),
        "application/toml" | "text/x-toml" | "application/x-toml" => Kind::Scene,
        other => {
            let what = if other.is_empty() {
                "no Content-Type".to_string()
            } else {
                format!("Content-Type \"{}\"", escaped(other))
            };
            return Err(ApiError::new(
                StatusCode::UNSUPPORTED_MEDIA_TYPE,
                format!(
                    "unknown body format ({what}): name it with ?format=glb|gltf|obj|ply|stl|toml, a model/... Content-Type, or post multipart/form-data"
                ),
            ));
        }
    };
    Ok(kind)
}

/// The body, at most `limit` bytes, arriving within `timeout`.
async fn read_body(body: Body, limit: usize, timeout: Duration) -> Result<Vec<u8>, ApiError> {
    let too_large = || {
        ApiError::new(
            StatusCode::PAYLOAD_TOO_LARGE,
            format!(
                "the request body is larger than this server's limit of {limit} bytes (--max-body-bytes)"
            ),
        )
    };
    let deadline = tokio::time::Instant::now() + timeout;
    let mut body = body;
    let mut out = Vec::new();
    loop {
        let frame = match tokio::time::timeout_at(deadline, body.frame()).await {
            Err(_) => {
                return Err(ApiError::new(
                    StatusCode::REQUEST_TIMEOUT,
                    format!(
                        "the request body did not arrive within {} s (--body-timeout-seconds)",
                        timeout.as_secs_f64()
                    ),
                ));
            }
            Ok(None) => return Ok(out),
            Ok(Some(Err(e))) => {
                return Err(bad(format!("the request body could not be read: {e}")));
            }
            Ok(Some(Ok(frame))) => frame,
        };
        if let Ok(data) = frame.into_data() {
            if out.len() + data.len() > limit {
                return Err(too_large());
            }
            out.extend_from_slice(&data);
        }
    }
}

/// A multipart body's parts: a `scene` part and the files it names, or one mesh file.
async fn read_multipart(
    parts: axum::http::request::Parts,
    bytes: Vec<u8>,
    max_triangles: usize,
) -> Result<Posted, ApiError> {
    let request = Request::from_parts(parts, Body::from(bytes));
    let malformed = |e: axum::extract::multipart::MultipartError| {
        bad(format!("malformed multipart body: {}", e.body_text()))
    };
    let mut multipart = Multipart::from_request(request, &())
        .await
        .map_err(|e| bad(format!("malformed multipart body: {}", e.body_text())))?;
    let mut scene: Option<(String, String)> = None;
    let mut files = Parts::limited(max_triangles);
    let mut first_file: Option<String> = None;
    while let Some(field) = multipart.next_field().await.map_err(malformed)? {
        let field_name = field.name().map(str::to_string);
        let file_name = field.file_name().map(str::to_string);
        let bytes = field.bytes().await.map_err(malformed)?;
        if field_name.as_deref() == Some("scene") {
            if scene.is_some() {
                return Err(bad("the multipart body has two `scene` parts"));
            }
            let name = file_name.unwrap_or_else(|| "scene.toml".into());
            parts::check_name(&name).map_err(bad)?;
            let source = String::from_utf8(bytes.to_vec())
                .map_err(|_| bad(format!("{}: the scene is not UTF-8 text", escaped(&name))))?;
            scene = Some((name, source));
        } else {
            let name = file_name
                .or(field_name)
                .ok_or_else(|| bad("a part of the multipart body has no name"))?;
            first_file.get_or_insert_with(|| name.clone());
            files.insert(name, bytes.to_vec()).map_err(bad)?;
        }
    }
    match (scene, first_file) {
        (Some((name, source)), _) => Ok(Posted::Scene {
            name: name.into(),
            source,
            parts: files,
        }),
        (None, Some(name)) if files.len() == 1 => {
            let path = PathBuf::from(&name);
            let format = Format::of_path(&path).ok_or_else(|| {
                ApiError::new(
                    StatusCode::UNSUPPORTED_MEDIA_TYPE,
                    format!(
                        "part \"{}\": unknown mesh format; litpipe reads .glb, .gltf, .obj, .ply and .stl files",
                        escaped(&name)
                    ),
                )
            })?;
            let bytes = files.take(&name).unwrap_or_default();
            Ok(Posted::Mesh {
                name: path,
                format,
                bytes,
                parts: Parts::limited(max_triangles),
            })
        }
        _ => Err(bad(
            "the multipart body needs a `scene` part (TOML) with the files it names, or a single mesh file",
        )),
    }
}

async fn render(State(shared): State<Arc<Shared>>, request: Request) -> Response {
    match render_request(&shared, request).await {
        Ok(png) => ([(header::CONTENT_TYPE, "image/png")], png).into_response(),
        Err(e) => e.into_response(),
    }
}

async fn render_request(shared: &Arc<Shared>, request: Request) -> Result<Vec<u8>, ApiError> {
    let limits = &shared.limits;
    let (parts, body) = request.into_parts();
    let (overrides, format) = parse_query(parts.uri.query().unwrap_or(""), limits.render_threads)?;
    let kind = body_kind(&parts.headers, format)?;
    let declared = parts
        .headers
        .get(header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok()?.parse::<u64>().ok());
    if declared.is_some_and(|n| n > limits.max_body_bytes as u64) {
        return Err(ApiError::new(
            StatusCode::PAYLOAD_TOO_LARGE,
            format!(
                "the request body is larger than this server's limit of {} bytes (--max-body-bytes)",
                limits.max_body_bytes
            ),
        ));
    }
    // Only admitted requests hold a body in memory.
    let admitted = shared
        .admitted
        .clone()
        .try_acquire_owned()
        .map_err(|_| busy(shared, "every render slot and queue place is taken"))?;
    let queued = Gauge::enter(&shared.counters.renders_queued);
    let timeout = limits.duration(limits.body_timeout_seconds);
    let bytes = read_body(body, limits.max_body_bytes, timeout).await?;
    let posted = match kind {
        Kind::Mesh(format) => Posted::Mesh {
            name: PathBuf::from(format!("body.{}", format.extension())),
            format,
            bytes,
            parts: Parts::limited(limits.max_triangles),
        },
        Kind::Scene => Posted::Scene {
            name: "scene.toml".into(),
            source: String::from_utf8(bytes)
                .map_err(|_| bad("scene.toml: the scene is not UTF-8 text"))?,
            parts: Parts::limited(limits.max_triangles),
        },
        Kind::Multipart => read_multipart(parts, bytes, limits.max_triangles).await?,
    };
    let render_time = limits.duration(limits.max_render_seconds);
    let slot = tokio::time::timeout(render_time, shared.slots.clone().acquire_owned())
        .await
        .map_err(|_| busy(shared, "no render slot freed in time"))?
        .map_err(|_| busy(shared, "the server is stopping"))?;
    drop(queued);
    let work_shared = shared.clone();
    let work = move || {
        let _admitted = admitted;
        let _slot = slot;
        let c = &work_shared.counters;
        let _running = Gauge::enter(&c.renders_in_progress);
        c.renders_total.fetch_add(1, Ordering::Relaxed);
        render_posted(posted, &overrides, &work_shared.limits)
    };
    match tokio::time::timeout(render_time, tokio::task::spawn_blocking(work)).await {
        Err(_) => {
            shared
                .counters
                .render_timeouts
                .fetch_add(1, Ordering::Relaxed);
            Err(over_limit(format!(
                "the render took longer than this server's limit of {} s (--max-render-seconds)",
                render_time.as_secs_f64()
            )))
        }
        Ok(Err(_)) => Err(ApiError::new(
            StatusCode::INTERNAL_SERVER_ERROR,
            "internal error in the render (a bug in litpipe; the server goes on)",
        )),
        Ok(Ok(result)) => result,
    }
}

/// Loads what was posted as the CLI's `render` loads a file, checks the limits, renders and
/// encodes the PNG as `render` writes it (so the bytes are the CLI's for the same options).
fn render_posted(
    posted: Posted,
    overrides: &Overrides,
    limits: &Limits,
) -> Result<Vec<u8>, ApiError> {
    let (loaded, parts) = match &posted {
        Posted::Mesh {
            name,
            format,
            bytes,
            parts,
        } => {
            let input = Input::Mesh {
                name,
                format: *format,
                bytes,
                files: parts,
            };
            (
                crate::load(input, overrides, QUICK_LOOK_SAMPLES, Origin::Query),
                parts,
            )
        }
        Posted::Scene {
            name,
            source,
            parts,
        } => {
            let input = Input::Scene {
                name,
                source,
                files: parts,
            };
            (
                crate::load(input, overrides, QUICK_LOOK_SAMPLES, Origin::Query),
                parts,
            )
        }
    };
    let (scene, _warnings) = loaded.map_err(|Failure(message)| {
        if parts.missing().is_empty() || matches!(posted, Posted::Mesh { .. }) {
            bad(message)
        } else {
            bad(format!(
                "{message} (a posted scene may name only the parts posted with it; posted: {})",
                parts.names()
            ))
        }
    })?;
    // The posted bytes are not needed past the load.
    drop(posted);
    check_limits(&scene, limits)?;
    let frame = crate::renderer(overrides)
        .and_then(|r| {
            r.render_with(&scene, litpipe::Outputs::default())
                .map_err(|e| Failure(e.to_string()))
        })
        .map_err(|Failure(m)| bad(m))?;
    litpipe_io::image::encode_frame_png(&frame).map_err(|e| {
        ApiError::new(
            StatusCode::INTERNAL_SERVER_ERROR,
            format!("PNG encoding failed: {e}"),
        )
    })
}

/// The limits on what a loaded scene asks for.
fn check_limits(scene: &litpipe::Scene, limits: &Limits) -> Result<(), ApiError> {
    let r = &scene.render;
    let pixels = r.width as u64 * r.height as u64;
    if pixels > limits.max_pixels {
        return Err(over_limit(format!(
            "the image is {}x{} = {pixels} pixels, over this server's limit of {} (--max-pixels)",
            r.width, r.height, limits.max_pixels
        )));
    }
    if r.samples > limits.max_samples {
        return Err(over_limit(format!(
            "{} samples per pixel is over this server's limit of {} (--max-samples)",
            r.samples, limits.max_samples
        )));
    }
    let triangles: usize = scene.objects.iter().map(|o| o.mesh.triangles().len()).sum();
    if triangles > limits.max_triangles {
        return Err(over_limit(format!(
            "the scene has {triangles} triangles, over this server's limit of {} (--max-triangles)",
            limits.max_triangles
        )));
    }
    Ok(())
}
