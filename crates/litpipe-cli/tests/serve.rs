//! `litpipe serve` as a user runs it: the binary copied into a temporary folder with no
//! checkout around it, started there, and spoken to over TCP. The page and its module come
//! from the binary alone; POST /render gives the CLI's PNG bytes and the CLI's messages; slow
//! and malformed clients are cut off without harm to the others.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const CUBE_OBJ: &str = include_str!("../../../scenes/gallery/cube-welded.obj");

struct Server {
    child: Child,
    url: String,
    /// The binary's folder and the folder it runs in, both outside the checkout.
    dir: tempfile::TempDir,
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Server {
    fn bin(&self) -> PathBuf {
        self.dir.path().join("bin/litpipe")
    }
    fn run_dir(&self) -> PathBuf {
        self.dir.path().join("run")
    }
    fn addr(&self) -> String {
        self.url
            .trim_start_matches("http://")
            .trim_end_matches('/')
            .to_string()
    }
}

/// Copies the built binary into a fresh temporary folder and starts `serve` there.
fn start(args: &[&str]) -> Server {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("bin")).unwrap();
    std::fs::create_dir_all(dir.path().join("run")).unwrap();
    let bin = dir.path().join("bin/litpipe");
    std::fs::copy(env!("CARGO_BIN_EXE_litpipe"), &bin).unwrap();
    assert!(
        !dir.path()
            .ancestors()
            .any(|a| a.join("Cargo.toml").exists()),
        "the temporary folder is inside a checkout"
    );
    let mut child = Command::new(&bin)
        .arg("serve")
        .args(["--port", "0"])
        .args(args)
        .current_dir(dir.path().join("run"))
        .env_clear()
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let url = line
        .split_whitespace()
        .find(|w| w.starts_with("http://"))
        .unwrap_or_else(|| panic!("no URL in {line:?}"))
        .to_string();
    assert!(url.starts_with("http://127.0.0.1:"), "{url}");
    Server { child, url, dir }
}

fn agent() -> ureq::Agent {
    ureq::Agent::config_builder()
        .http_status_as_error(false)
        .timeout_global(Some(Duration::from_secs(120)))
        .build()
        .into()
}

/// Status, Content-Type and body of a request.
fn answer(r: Result<ureq::http::Response<ureq::Body>, ureq::Error>) -> (u16, String, Vec<u8>) {
    let mut r = r.unwrap();
    let ct = r
        .headers()
        .get("content-type")
        .map_or(String::new(), |v| v.to_str().unwrap().to_string());
    let body = r
        .body_mut()
        .with_config()
        .limit(64 << 20)
        .read_to_vec()
        .unwrap();
    (r.status().as_u16(), ct, body)
}

fn error_of(body: &[u8]) -> String {
    let v: serde_json::Value = serde_json::from_slice(body).unwrap();
    v["error"].as_str().unwrap().to_string()
}

fn web() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../web")
}

#[test]
fn the_page_and_its_module_come_from_the_binary_alone() {
    let server = start(&[]);
    let agent = agent();
    for (path, file, content_type) in [
        ("", "index.html", "text/html; charset=utf-8"),
        ("index.html", "index.html", "text/html; charset=utf-8"),
        ("main.js", "main.js", "text/javascript; charset=utf-8"),
        ("worker.js", "worker.js", "text/javascript; charset=utf-8"),
        ("style.css", "style.css", "text/css; charset=utf-8"),
        ("litpipe_wasm.wasm", "litpipe_wasm.wasm", "application/wasm"),
    ] {
        let (status, ct, body) = answer(agent.get(format!("{}{path}", server.url)).call());
        assert_eq!((status, ct.as_str()), (200, content_type), "{path}");
        assert_eq!(body, std::fs::read(web().join(file)).unwrap(), "{path}");
    }
    let wasm = std::fs::read(web().join("litpipe_wasm.wasm")).unwrap();
    assert_eq!(&wasm[..4], b"\0asm");
    // Without --api there is no render endpoint.
    let (status, _, body) = answer(
        agent
            .post(format!("{}render", server.url))
            .header("Content-Type", "model/obj")
            .send(CUBE_OBJ.as_bytes()),
    );
    assert_eq!((status, error_of(&body).as_str()), (404, "no such path"));
}

#[test]
fn render_gives_the_cli_bytes_and_the_cli_messages() {
    let server = start(&["--api"]);
    let agent = agent();
    let run = server.run_dir();
    std::fs::write(run.join("cube.obj"), CUBE_OBJ).unwrap();
    for options in [
        &[][..],
        &[("width", "96"), ("height", "64")][..],
        &[
            ("width", "80"),
            ("height", "80"),
            ("shading", "flat"),
            ("samples", "1"),
        ][..],
        &[
            ("width", "64"),
            ("height", "48"),
            ("shading", "gouraud"),
            ("alpha", "true"),
        ][..],
        &[
            ("width", "64"),
            ("height", "64"),
            ("azimuth", "-35"),
            ("elevation", "40"),
            ("samples", "16"),
        ][..],
    ] {
        let query: Vec<String> = options.iter().map(|(k, v)| format!("{k}={v}")).collect();
        let (status, ct, png) = answer(
            agent
                .post(format!("{}render?{}", server.url, query.join("&")))
                .header("Content-Type", "model/obj")
                .send(CUBE_OBJ.as_bytes()),
        );
        assert_eq!(
            (status, ct.as_str()),
            (200, "image/png"),
            "{query:?}: {}",
            String::from_utf8_lossy(&png)
        );
        let mut cli = Command::new(server.bin());
        cli.current_dir(&run)
            .args(["render", "cube.obj", "-o", "cli.png"]);
        for (k, v) in options {
            if *k == "alpha" {
                cli.arg("--alpha");
            } else {
                cli.arg(format!("--{k}")).arg(v);
            }
        }
        assert!(cli.status().unwrap().success());
        assert!(
            png == std::fs::read(run.join("cli.png")).unwrap(),
            "{query:?}: the PNG differs from the CLI's"
        );
    }

    // A malformed file: the CLI's line, without its "litpipe: error: " prefix.
    let bad = "v 0 0 0\nv 1 0 0\nf 1 2 9\n";
    std::fs::write(run.join("body.obj"), bad).unwrap();
    let cli = Command::new(server.bin())
        .current_dir(&run)
        .args(["render", "body.obj", "-o", "x.png"])
        .output()
        .unwrap();
    assert!(!cli.status.success());
    let line = String::from_utf8(cli.stderr).unwrap();
    let (status, _, body) = answer(
        agent
            .post(format!("{}render", server.url))
            .header("Content-Type", "model/obj")
            .send(bad.as_bytes()),
    );
    assert_eq!(status, 400);
    assert_eq!(format!("litpipe: error: {}\n", error_of(&body)), line);
    assert!(!run.join("x.png").exists());

    // A symlink in the server's folder is not a part.
    std::os::unix::fs::symlink(run.join("cube.obj"), run.join("link.obj")).unwrap();
    let (status, _, body) = answer(
        agent
            .post(format!("{}render", server.url))
            .header("Content-Type", "application/toml")
            .send(b"[[objects]]\nmesh = \"link.obj\"\n".as_slice()),
    );
    assert_eq!(status, 400);
    assert!(
        error_of(&body).contains("mesh file link.obj not found"),
        "{}",
        error_of(&body)
    );
}

/// Reads what the server sends until it closes, or `limit` passes.
fn read_until_closed(stream: &mut TcpStream, limit: Duration) -> (Vec<u8>, bool) {
    stream
        .set_read_timeout(Some(Duration::from_millis(100)))
        .unwrap();
    let start = Instant::now();
    let mut got = Vec::new();
    let mut buf = [0u8; 4096];
    while start.elapsed() < limit {
        match stream.read(&mut buf) {
            Ok(0) => return (got, true),
            Ok(n) => got.extend_from_slice(&buf[..n]),
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) => {}
            Err(_) => return (got, true),
        }
    }
    (got, false)
}

#[test]
fn slow_and_malformed_clients_are_cut_off_and_the_server_goes_on() {
    let server = start(&[
        "--api",
        "--header-timeout-seconds",
        "1",
        "--body-timeout-seconds",
        "1",
    ]);
    let addr = server.addr();
    // Headers that never end.
    let mut slow = TcpStream::connect(&addr).unwrap();
    slow.write_all(b"POST /render HTTP/1.1\r\nHost: x\r\nContent-Type: model/obj\r\n")
        .unwrap();
    let start = Instant::now();
    let (_, closed) = read_until_closed(&mut slow, Duration::from_secs(10));
    assert!(closed, "a client slow with its headers kept its connection");
    assert!(
        start.elapsed() < Duration::from_secs(5),
        "{:?}",
        start.elapsed()
    );
    // A body that never ends: 408.
    let mut slow = TcpStream::connect(&addr).unwrap();
    slow.write_all(b"POST /render HTTP/1.1\r\nHost: x\r\nContent-Type: model/obj\r\nContent-Length: 100000\r\n\r\nv 0 0 0\n").unwrap();
    let (got, _) = read_until_closed(&mut slow, Duration::from_secs(10));
    assert!(
        got.starts_with(b"HTTP/1.1 408"),
        "{}",
        String::from_utf8_lossy(&got)
    );
    // Garbage, an enormous header, a bad Content-Length, and a disconnect mid-upload.
    for bytes in [
        b"\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03garbage\r\n\r\n".to_vec(),
        [
            b"GET / HTTP/1.1\r\nHost: x\r\nX-Big: ".as_slice(),
            &vec![b'a'; 200_000],
            b"\r\n\r\n",
        ]
        .concat(),
        b"POST /render HTTP/1.1\r\nHost: x\r\nContent-Length: -5\r\n\r\n".to_vec(),
        b"POST /render HTTP/1.1\r\nHost: x\r\nContent-Length: 5\r\nContent-Length: 6\r\n\r\n"
            .to_vec(),
    ] {
        let mut s = TcpStream::connect(&addr).unwrap();
        let _ = s.write_all(&bytes);
        let (got, closed) = read_until_closed(&mut s, Duration::from_secs(10));
        assert!(closed);
        assert!(
            got.is_empty() || got.starts_with(b"HTTP/1.1 4"),
            "{}",
            String::from_utf8_lossy(&got)
        );
    }
    let mut s = TcpStream::connect(&addr).unwrap();
    s.write_all(b"POST /render HTTP/1.1\r\nHost: x\r\nContent-Type: model/obj\r\nContent-Length: 100000\r\n\r\nv 0 0").unwrap();
    drop(s);

    // Everything is back to rest, and a good request still renders.
    let agent = agent();
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        let (status, _, body) = answer(agent.get(format!("{}health", server.url)).call());
        assert_eq!(status, 200);
        let h: serde_json::Value = serde_json::from_slice(&body).unwrap();
        let rest = h["renders_in_progress"] == 0
            && h["renders_queued"] == 0
            && h["connections_open"] == 1
            && h["requests_in_flight"] == 1;
        if rest {
            break;
        }
        assert!(Instant::now() < deadline, "not back to rest: {h}");
        std::thread::sleep(Duration::from_millis(100));
    }
    let (status, ct, _) = answer(
        agent
            .post(format!("{}render?width=16&height=16", server.url))
            .header("Content-Type", "model/obj")
            .send(CUBE_OBJ.as_bytes()),
    );
    assert_eq!((status, ct.as_str()), (200, "image/png"));
}
