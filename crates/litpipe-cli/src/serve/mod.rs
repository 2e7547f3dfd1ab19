//! `litpipe serve`: the browser page from the binary ([`page`]) and, with `--api`, a render
//! service ([`api`]) built to meet hostile input and load: every resource bounded (body bytes,
//! triangles, pixels, samples, render time, renders at once and waiting, connections, header,
//! body and socket timeouts), closed by default (127.0.0.1, no CORS, a posted scene reads only
//! its posted parts: [`parts`]), and a panic in a handler answered 500, never the process's end.
//!
//! The stack: axum on tokio; connections are served by hyper's HTTP/1 server (for its header
//! read timeout) over sockets with read and write timeouts (tokio-io-timeout); renders run on
//! tokio's blocking pool behind two semaphores (admitted requests, renders at once).

mod api;
mod page;
mod parts;
#[cfg(test)]
mod tests;

use crate::Failure;
use axum::Router;
use axum::http::{HeaderValue, Method, StatusCode, header};
use axum::response::{IntoResponse, Response};
use clap::Args;
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::service::TowerToHyperService;
use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::time::Duration;
use tokio::net::TcpListener;
use tokio::sync::Semaphore;

/// `litpipe serve`'s options.
#[derive(Args, Clone, Debug)]
pub(crate) struct ServeArgs {
    /// Port to listen on (0: a free port; the printed URL says which).
    #[arg(long, default_value_t = 8123)]
    port: u16,
    /// Address to listen on. The default answers this machine only; another (such as 0.0.0.0)
    /// exposes the server to the network.
    #[arg(long, default_value = "127.0.0.1")]
    host: std::net::IpAddr,
    /// Also serve the render API: POST /render and GET /health.
    #[arg(long)]
    api: bool,
    /// Let pages of this origin (such as https://app.example.com) call the server from a
    /// browser (CORS); none may by default.
    #[arg(long)]
    cors: Option<String>,
    #[command(flatten)]
    limits: Limits,
}

/// The service's limits. Memory stays below about (jobs + queue) x max-body-bytes for the
/// bodies held, plus jobs x what one render of max-triangles at max-pixels and max-samples
/// needs.
#[derive(Args, Clone, Debug)]
pub(crate) struct Limits {
    /// Largest request body, in bytes (a mesh file, or a scene with its parts): 413 past it.
    #[arg(long, default_value_t = 32 << 20)]
    max_body_bytes: usize,
    /// Most triangles a posted mesh or scene may have: 422 past it.
    #[arg(long, default_value_t = 2_000_000)]
    max_triangles: usize,
    /// Most pixels (width x height) of one image: 422 past it.
    #[arg(long, default_value_t = 2048 * 2048)]
    max_pixels: u64,
    /// Most samples per pixel: 422 past it.
    #[arg(long, default_value_t = 16)]
    max_samples: u32,
    /// Seconds a render may take (the load of the files and the frame): 422 past it.
    #[arg(long, default_value_t = 30.0)]
    max_render_seconds: f64,
    /// Renders at once (0: one per core).
    #[arg(long, default_value_t = 0)]
    jobs: usize,
    /// Worker threads of each render.
    #[arg(long, default_value_t = 1)]
    render_threads: usize,
    /// Requests that may wait for a render besides those rendering: 503 with Retry-After
    /// past it.
    #[arg(long, default_value_t = 8)]
    queue: usize,
    /// Connections open at once; more wait in the system's backlog.
    #[arg(long, default_value_t = 256)]
    max_connections: usize,
    /// Seconds for a request's headers to arrive.
    #[arg(long, default_value_t = 10.0)]
    header_timeout_seconds: f64,
    /// Seconds for a request's whole body to arrive: 408 past it.
    #[arg(long, default_value_t = 30.0)]
    body_timeout_seconds: f64,
    /// Seconds a connection may wait on a read or a write of its socket (an idle keep-alive
    /// connection, a client that stops reading the response) before it is closed.
    #[arg(long, default_value_t = 60.0)]
    socket_timeout_seconds: f64,
}

impl Default for Limits {
    fn default() -> Self {
        use clap::FromArgMatches;
        let cmd = <Limits as Args>::augment_args(clap::Command::new("limits"));
        Limits::from_arg_matches(&cmd.get_matches_from(["limits"])).expect("the defaults parse")
    }
}

impl Limits {
    fn seconds(value: f64, flag: &str) -> Result<Duration, Failure> {
        Duration::try_from_secs_f64(value)
            .ok()
            .filter(|d| !d.is_zero())
            .ok_or_else(|| {
                Failure(format!(
                    "--{flag} must be a positive number of seconds, got {value}"
                ))
            })
    }

    /// Checks the values and resolves `jobs = 0`.
    fn checked(mut self) -> Result<Limits, Failure> {
        for (flag, v) in [
            ("max-render-seconds", self.max_render_seconds),
            ("header-timeout-seconds", self.header_timeout_seconds),
            ("body-timeout-seconds", self.body_timeout_seconds),
            ("socket-timeout-seconds", self.socket_timeout_seconds),
        ] {
            Limits::seconds(v, flag)?;
        }
        for (flag, v) in [
            ("max-body-bytes", self.max_body_bytes),
            ("max-triangles", self.max_triangles),
            ("max-pixels", self.max_pixels as usize),
            ("max-samples", self.max_samples as usize),
            ("render-threads", self.render_threads),
            ("max-connections", self.max_connections),
        ] {
            if v == 0 {
                return Err(Failure(format!("--{flag} must be at least 1")));
            }
        }
        if self.jobs == 0 {
            self.jobs = std::thread::available_parallelism().map_or(1, |n| n.get());
        }
        Ok(self)
    }

    fn duration(&self, value: f64) -> Duration {
        Duration::from_secs_f64(value)
    }
}

/// Counts the server keeps and `GET /health` reports.
#[derive(Default)]
pub(crate) struct Counters {
    connections_open: AtomicUsize,
    requests_in_flight: AtomicUsize,
    renders_queued: AtomicUsize,
    renders_in_progress: AtomicUsize,
    requests_total: AtomicU64,
    renders_total: AtomicU64,
    rejected_busy: AtomicU64,
    render_timeouts: AtomicU64,
}

/// One more in a count while it lives: dropped, whether by the end of the work or by a
/// client's disconnect cancelling it, it takes itself off again.
pub(crate) struct Gauge<'a>(&'a AtomicUsize);

impl<'a> Gauge<'a> {
    pub(crate) fn enter(count: &'a AtomicUsize) -> Gauge<'a> {
        count.fetch_add(1, Ordering::SeqCst);
        Gauge(count)
    }
}

impl Drop for Gauge<'_> {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::SeqCst);
    }
}

/// What every handler shares.
pub(crate) struct Shared {
    limits: Limits,
    counters: Counters,
    /// Requests past the query and headers checks, rendering or waiting: jobs + queue.
    admitted: Arc<Semaphore>,
    /// Renders at once: jobs.
    slots: Arc<Semaphore>,
}

impl Shared {
    fn new(limits: Limits) -> Arc<Shared> {
        Arc::new(Shared {
            admitted: Arc::new(Semaphore::new(limits.jobs + limits.queue)),
            slots: Arc::new(Semaphore::new(limits.jobs)),
            counters: Counters::default(),
            limits,
        })
    }
}

/// The error answer: a status and `{"error": "one line"}`.
#[derive(Debug)]
pub(crate) struct ApiError {
    status: StatusCode,
    message: String,
    retry_after: Option<u64>,
}

impl ApiError {
    pub(crate) fn new(status: StatusCode, message: impl Into<String>) -> ApiError {
        ApiError {
            status,
            message: message.into(),
            retry_after: None,
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let body = serde_json::json!({ "error": self.message }).to_string();
        let mut response = (
            self.status,
            [(header::CONTENT_TYPE, "application/json")],
            body,
        )
            .into_response();
        if let Some(s) = self.retry_after {
            response
                .headers_mut()
                .insert(header::RETRY_AFTER, HeaderValue::from(s));
        }
        response
    }
}

/// The whole application: the page, the API if asked for, and the layers every answer goes
/// through (a caught panic becomes a 500; CORS only for `cors`).
pub(crate) fn app(shared: Arc<Shared>, api: bool, cors: Option<&str>) -> Result<Router, Failure> {
    let mut router = page::routes();
    if api {
        router = router.merge(api::routes(shared.clone()));
    }
    finish(router, shared, cors)
}

/// The layers around `router`, and the answer to unknown paths.
fn finish(router: Router, shared: Arc<Shared>, cors: Option<&str>) -> Result<Router, Failure> {
    let counted = shared.clone();
    let mut router = router
        .fallback(|| async { ApiError::new(StatusCode::NOT_FOUND, "no such path") })
        .method_not_allowed_fallback(|| async {
            ApiError::new(
                StatusCode::METHOD_NOT_ALLOWED,
                "this path does not take that method",
            )
        })
        .layer(tower_http::catch_panic::CatchPanicLayer::custom(
            |_: Box<dyn std::any::Any + Send>| {
                ApiError::new(
                    StatusCode::INTERNAL_SERVER_ERROR,
                    "internal error (a bug in litpipe; the server goes on)",
                )
                .into_response()
            },
        ))
        .layer(axum::middleware::from_fn(
            move |req: axum::extract::Request, next: axum::middleware::Next| {
                let shared = counted.clone();
                async move {
                    shared
                        .counters
                        .requests_total
                        .fetch_add(1, Ordering::Relaxed);
                    let _g = Gauge::enter(&shared.counters.requests_in_flight);
                    let mut response = next.run(req).await;
                    response.headers_mut().insert(
                        header::X_CONTENT_TYPE_OPTIONS,
                        HeaderValue::from_static("nosniff"),
                    );
                    response
                }
            },
        ));
    if let Some(origin) = cors {
        let origin = HeaderValue::from_str(origin)
            .ok()
            .filter(|_| origin.starts_with("http://") || origin.starts_with("https://"))
            .ok_or_else(|| {
                Failure(format!(
                    "--cors must be an origin such as https://app.example.com, got \"{}\"",
                    litpipe_io::error::escaped(origin)
                ))
            })?;
        router = router.layer(
            tower_http::cors::CorsLayer::new()
                .allow_origin(origin)
                .allow_methods([Method::GET, Method::POST])
                .allow_headers([header::CONTENT_TYPE]),
        );
    }
    Ok(router)
}

/// Runs `litpipe serve` until the process is stopped.
pub(crate) fn run(args: ServeArgs) -> Result<(), Failure> {
    let limits = args.limits.clone().checked()?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .thread_name("litpipe-serve")
        .build()
        .map_err(|e| Failure(format!("cannot start the server's runtime: {e}")))?;
    runtime.block_on(async move {
        let addr = SocketAddr::new(args.host, args.port);
        let listener = TcpListener::bind(addr)
            .await
            .map_err(|e| Failure(format!("cannot listen on {addr}: {e}")))?;
        let local = listener
            .local_addr()
            .map_err(|e| Failure(format!("cannot listen on {addr}: {e}")))?;
        let shared = Shared::new(limits);
        let app = app(shared.clone(), args.api, args.cors.as_deref())?;
        let host = match local {
            SocketAddr::V6(a) => format!("[{}]", a.ip()),
            SocketAddr::V4(a) => a.ip().to_string(),
        };
        let api = if args.api {
            " (API: POST /render, GET /health)"
        } else {
            ""
        };
        println!("litpipe: serving http://{host}:{}/{api}", local.port());
        use std::io::Write;
        let _ = std::io::stdout().flush();
        accept(listener, app, shared).await;
        Ok(())
    })
}

/// Accepts connections for ever, at most `max_connections` at once, each served by hyper's
/// HTTP/1 server with a header read timeout, over a socket whose reads and writes time out.
async fn accept(listener: TcpListener, app: Router, shared: Arc<Shared>) {
    let limits = &shared.limits;
    let open = Arc::new(Semaphore::new(limits.max_connections));
    let header_timeout = limits.duration(limits.header_timeout_seconds);
    let socket_timeout = limits.duration(limits.socket_timeout_seconds);
    loop {
        let Ok(permit) = open.clone().acquire_owned().await else {
            return;
        };
        let stream = match listener.accept().await {
            Ok((stream, _)) => stream,
            Err(e) => {
                // Such as too many open files: wait a little rather than spin.
                eprintln!("litpipe: accept failed: {e}");
                tokio::time::sleep(Duration::from_millis(50)).await;
                continue;
            }
        };
        let _ = stream.set_nodelay(true);
        let mut stream = tokio_io_timeout::TimeoutStream::new(stream);
        stream.set_read_timeout(Some(socket_timeout));
        stream.set_write_timeout(Some(socket_timeout));
        let io = TokioIo::new(Box::pin(stream));
        let service = TowerToHyperService::new(app.clone());
        let shared = shared.clone();
        tokio::spawn(async move {
            let _permit = permit;
            let _open = Gauge::enter(&shared.counters.connections_open);
            let connection = hyper::server::conn::http1::Builder::new()
                .timer(TokioTimer::new())
                .header_read_timeout(header_timeout)
                .max_buf_size(64 * 1024)
                .serve_connection(io, service);
            // A client gone, a timeout or a malformed request ends this connection only.
            let _ = connection.await;
        });
    }
}

/// `GET /health`'s JSON.
fn health(shared: &Shared) -> serde_json::Value {
    let c = &shared.counters;
    let l = &shared.limits;
    let get = |a: &AtomicUsize| a.load(Ordering::SeqCst);
    let get64 = |a: &AtomicU64| a.load(Ordering::SeqCst);
    serde_json::json!({
        "status": "ok",
        "version": env!("CARGO_PKG_VERSION"),
        "renders_in_progress": get(&c.renders_in_progress),
        "renders_queued": get(&c.renders_queued),
        "connections_open": get(&c.connections_open),
        // This request itself is one.
        "requests_in_flight": get(&c.requests_in_flight),
        "requests_total": get64(&c.requests_total),
        "renders_total": get64(&c.renders_total),
        "rejected_busy_total": get64(&c.rejected_busy),
        "render_timeouts_total": get64(&c.render_timeouts),
        "limits": {
            "max_body_bytes": l.max_body_bytes,
            "max_triangles": l.max_triangles,
            "max_pixels": l.max_pixels,
            "max_samples": l.max_samples,
            "max_render_seconds": l.max_render_seconds,
            "jobs": l.jobs,
            "render_threads": l.render_threads,
            "queue": l.queue,
            "max_connections": l.max_connections,
        },
    })
}
