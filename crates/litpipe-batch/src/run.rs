//! The pipeline: loaders, render workers and encoders on threads of their own.

use crate::files::{self, ViewPlanes};
use crate::views::{self, ViewCamera};
use crate::{Event, Input, Options, Report, Row, Totals};
use litpipe::scene::{Object, Scene};
use litpipe::{Frame, Outputs, Renderer};
use litpipe_io::framing::{self, Bounds};
use std::io::Write;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, Sender, SyncSender, channel, sync_channel};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// A loaded input, or why it could not be.
struct Loaded {
    index: usize,
    started: Instant,
    result: Result<(Vec<Object>, Bounds), String>,
}

/// An input being rendered: counts down as its views are written; whoever brings it to zero
/// finishes the input.
struct InFlight {
    index: usize,
    started: Instant,
    cameras: Vec<ViewCamera>,
    fov_y: f32,
    /// The views still to write, plus one while the worker is still sending views.
    remaining: AtomicUsize,
    failure: Mutex<Option<String>>,
    abandoned: AtomicBool,
}

impl InFlight {
    fn fail(&self, message: String) {
        let mut f = self.failure.lock().unwrap_or_else(|e| e.into_inner());
        f.get_or_insert(message);
    }
}

struct EncodeJob {
    input: Arc<InFlight>,
    view: usize,
    planes: ViewPlanes,
}

/// Nanoseconds per stage: load, render, encode, write.
#[derive(Default)]
struct Clocks([AtomicU64; 4]);

impl Clocks {
    fn add(&self, stage: usize, since: Instant) {
        self.0[stage].fetch_add(since.elapsed().as_nanos() as u64, Ordering::Relaxed);
    }
    fn seconds(&self, stage: usize) -> f64 {
        self.0[stage].load(Ordering::Relaxed) as f64 * 1e-9
    }
}

/// Shared by every thread of a batch.
struct Shared<'a> {
    inputs: &'a [Input],
    out: &'a Path,
    opts: &'a Options,
    stop: &'a AtomicBool,
    clocks: Clocks,
    rows: Sender<Msg>,
}

enum Msg {
    Row(Row),
    View,
}

impl Shared<'_> {
    fn row(&self, index: usize, started: Instant, result: Result<usize, String>) {
        let input = &self.inputs[index];
        let (status, error, views) = match result {
            Ok(n) => ("ok", None, n),
            Err(e) => ("error", Some(e), 0),
        };
        let _ = self.rows.send(Msg::Row(Row {
            input: input.path.display().to_string(),
            name: input.name.clone(),
            status,
            error,
            views,
            seconds: (started.elapsed().as_secs_f64() * 1e3).round() / 1e3,
            index,
        }));
    }

    fn over_time(&self, started: Instant) -> Option<String> {
        let limit = self.opts.time_limit?;
        (started.elapsed() > limit).then(|| {
            format!(
                "over the time limit of {} s (--time-limit)",
                limit.as_secs_f64()
            )
        })
    }

    /// Finishes an input whose last view is written: `transforms.json`, then the rename.
    fn finish(&self, f: &InFlight) {
        let name = &self.inputs[f.index].name;
        if f.abandoned.load(Ordering::Relaxed) {
            files::discard(self.out, name);
            return;
        }
        let failure = f.failure.lock().unwrap_or_else(|e| e.into_inner()).take();
        let result = match failure {
            Some(e) => Err(e),
            None => {
                let t = Instant::now();
                let json = transforms_json(self.opts, &f.cameras, f.fov_y);
                let dir = files::partial_dir(self.out, name);
                let r = files::write_file(&dir, "transforms.json", json.as_bytes())
                    .and_then(|()| files::finish(self.out, name))
                    .map(|()| f.cameras.len());
                self.clocks.add(3, t);
                r
            }
        };
        if result.is_err() {
            files::discard(self.out, name);
        }
        self.row(f.index, f.started, result);
    }

    fn done_one(&self, f: &InFlight) {
        if f.remaining.fetch_sub(1, Ordering::AcqRel) == 1 {
            self.finish(f);
        }
    }
}

/// The file stem of view `k` of `n`: zero-padded to at least three digits.
pub fn view_stem(k: usize, n: usize) -> String {
    let digits = (n.saturating_sub(1)).to_string().len().max(3);
    format!("{k:0digits$}")
}

/// `transforms.json` of an input (nerfstudio's convention).
fn transforms_json(opts: &Options, cameras: &[ViewCamera], fov_y: f32) -> String {
    let (w, h) = (opts.render.width, opts.render.height);
    let fl = views::focal_length(fov_y, h);
    let frames: Vec<serde_json::Value> = cameras
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let stem = view_stem(k, cameras.len());
            let mut f = serde_json::json!({
                "file_path": format!("{stem}.png"),
                "transform_matrix": c.c2w,
                "near": c.near,
                "far": c.far,
            });
            if opts.depth {
                f["depth_file_path"] = format!("{stem}-depth.exr").into();
            }
            if opts.normal {
                f["normal_file_path"] = format!("{stem}-normal.exr").into();
            }
            f
        })
        .collect();
    let json = serde_json::json!({
        "camera_model": "OPENCV",
        "camera_angle_x": 2.0 * (0.5 * w as f64 / fl).atan(),
        "camera_angle_y": 2.0 * (0.5 * h as f64 / fl).atan(),
        "fl_x": fl,
        "fl_y": fl,
        "cx": 0.5 * w as f64,
        "cy": 0.5 * h as f64,
        "w": w,
        "h": h,
        "k1": 0.0, "k2": 0.0, "p1": 0.0, "p2": 0.0,
        "frames": frames,
    });
    serde_json::to_string_pretty(&json).expect("JSON values print") + "\n"
}

/// Reads an input and checks its limits.
fn load(input: &Input, opts: &Options) -> Result<(Vec<Object>, Bounds), String> {
    let at = input.path.display();
    let meta = std::fs::metadata(&input.path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => format!("{at}: no such file"),
        _ => format!("{at}: {e}"),
    })?;
    if !meta.is_file() {
        return Err(format!("{at}: not a file"));
    }
    if meta.len() > opts.max_file_bytes {
        return Err(format!(
            "{at}: {} bytes, over the limit of {} (--max-file-bytes)",
            meta.len(),
            opts.max_file_bytes
        ));
    }
    let read = std::panic::catch_unwind(|| {
        litpipe_io::load_scene_or_mesh_from(
            &input.path,
            opts.render.clone(),
            framing::View::default(),
        )
    });
    let (scene, _warnings) = match read {
        Ok(r) => r.map_err(|e| e.to_string())?,
        Err(_) => return Err(format!("{at}: internal error while reading")),
    };
    let triangles: usize = scene.objects.iter().map(|o| o.mesh.triangles().len()).sum();
    if triangles > opts.max_triangles {
        return Err(format!(
            "{at}: {triangles} triangles, over the limit of {} (--max-triangles)",
            opts.max_triangles
        ));
    }
    if triangles == 0 {
        return Err(format!("{at}: no triangles to render"));
    }
    let bounds = framing::bounds(&scene.objects);
    Ok((scene.objects, bounds))
}

fn loader(s: &Shared, next: &AtomicUsize, todo: &[usize], tx: SyncSender<Loaded>) {
    loop {
        if s.stop.load(Ordering::Relaxed) {
            return;
        }
        let Some(&index) = todo.get(next.fetch_add(1, Ordering::Relaxed)) else {
            return;
        };
        let started = Instant::now();
        let result = load(&s.inputs[index], s.opts);
        s.clocks.add(0, started);
        if let Err(e) = result {
            s.row(index, started, Err(e));
            continue;
        }
        if tx
            .send(Loaded {
                index,
                started,
                result,
            })
            .is_err()
        {
            return;
        }
    }
}

/// One renderer (one thread) and its frame per worker, kept from batch to batch by whoever
/// renders many (the Ray backend's actors): their memory is reused, not made anew.
pub struct Renderers(Vec<Mutex<(Renderer, Frame)>>);

impl Renderers {
    /// `workers` renderers (0: one per core).
    pub fn new(workers: usize) -> Result<Renderers, String> {
        let n = match workers {
            0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
            n => n,
        };
        (0..n)
            .map(|_| {
                Renderer::new(1)
                    .map(|r| Mutex::new((r, Frame::default())))
                    .map_err(|e| e.to_string())
            })
            .collect::<Result<Vec<_>, _>>()
            .map(Renderers)
    }

    /// The number of workers.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether there are none (never: `new` makes at least one).
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

fn worker(
    s: &Shared,
    rx: &Mutex<Receiver<Loaded>>,
    tx: SyncSender<EncodeJob>,
    slot: &Mutex<(Renderer, Frame)>,
) {
    let mut guard = slot.lock().unwrap_or_else(|e| e.into_inner());
    let (renderer, frame) = &mut *guard;
    let outputs = Outputs {
        depth: s.opts.depth,
        normal: s.opts.normal,
        ..Outputs::default()
    };
    loop {
        let job = rx.lock().unwrap_or_else(|e| e.into_inner()).recv();
        let Ok(job) = job else { return };
        let name = &s.inputs[job.index].name;
        let (objects, bounds) = match job.result {
            Ok(x) => x,
            Err(e) => {
                s.row(job.index, job.started, Err(e));
                continue;
            }
        };
        if s.stop.load(Ordering::Relaxed) {
            continue;
        }
        if let Some(e) = s.over_time(job.started) {
            s.row(job.index, job.started, Err(format!("{name}: {e}")));
            continue;
        }
        if let Err(e) = files::fresh_partial(s.out, name) {
            s.row(job.index, job.started, Err(e));
            continue;
        }
        let cameras = s.opts.views.cameras(bounds, &s.opts.render);
        let fov_y = s.opts.views.fov_y();
        let n = cameras.len();
        let flight = Arc::new(InFlight {
            index: job.index,
            started: job.started,
            cameras,
            fov_y,
            remaining: AtomicUsize::new(n + 1),
            failure: Mutex::new(None),
            abandoned: AtomicBool::new(false),
        });
        let mut scene = Scene {
            render: s.opts.render.clone(),
            camera: Default::default(),
            ambient: framing::AMBIENT,
            lights: Vec::new(),
            objects,
        };
        for k in 0..n {
            if s.stop.load(Ordering::Relaxed) {
                flight.abandoned.store(true, Ordering::Relaxed);
            }
            if let Some(e) = s.over_time(job.started) {
                flight.fail(format!("{name}: {e}, after {k} of {n} views"));
            }
            if flight.abandoned.load(Ordering::Relaxed)
                || flight.failure.lock().is_ok_and(|f| f.is_some())
            {
                // The views not sent will never count down.
                flight.remaining.fetch_sub(n - k, Ordering::AcqRel);
                break;
            }
            (scene.camera, scene.lights) = views::camera_and_lights(&flight.cameras[k], fov_y);
            let t = Instant::now();
            let rendered = renderer.render_into(&scene, outputs, frame);
            s.clocks.add(1, t);
            if let Err(e) = rendered {
                flight.fail(format!("{}: {e}", s.inputs[job.index].path.display()));
                flight.remaining.fetch_sub(n - k, Ordering::AcqRel);
                break;
            }
            let planes = ViewPlanes {
                width: frame.width,
                height: frame.height,
                rgba: frame.alpha.is_some(),
                color: if frame.alpha.is_some() {
                    frame.rgba()
                } else {
                    frame.color.clone()
                },
                depth: frame.depth.clone(),
                normal: frame.normal.clone(),
                c2w: flight.cameras[k].c2w,
                near: flight.cameras[k].near,
                far: flight.cameras[k].far,
            };
            let job = EncodeJob {
                input: flight.clone(),
                view: k,
                planes,
            };
            if tx.send(job).is_err() {
                return;
            }
        }
        s.done_one(&flight);
    }
}

fn encoder(s: &Shared, rx: &Mutex<Receiver<EncodeJob>>) {
    loop {
        let job = rx.lock().unwrap_or_else(|e| e.into_inner()).recv();
        let Ok(job) = job else { return };
        let f = &job.input;
        let skip = f.abandoned.load(Ordering::Relaxed)
            || f.failure.lock().is_ok_and(|f| f.is_some())
            || s.stop.load(Ordering::Relaxed);
        if skip {
            f.abandoned
                .fetch_or(s.stop.load(Ordering::Relaxed), Ordering::Relaxed);
        } else {
            let name = &s.inputs[f.index].name;
            let t = Instant::now();
            let encoded = files::encode_view(
                &view_stem(job.view, f.cameras.len()),
                &job.planes,
                s.opts.exr_compression,
            );
            s.clocks.add(2, t);
            let t = Instant::now();
            let dir = files::partial_dir(s.out, name);
            let written = encoded.and_then(|list| {
                list.iter()
                    .try_for_each(|(file, bytes)| files::write_file(&dir, file, bytes))
            });
            s.clocks.add(3, t);
            match written {
                Ok(()) => {
                    let _ = s.rows.send(Msg::View);
                }
                Err(e) => f.fail(format!("{name}: {e}")),
            }
        }
        s.done_one(f);
    }
}

/// Counts a thread as ended when dropped, even by a panic.
struct Alive<'a>(&'a AtomicUsize);

impl Drop for Alive<'_> {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::SeqCst);
    }
}

/// Renders `inputs` into `out` with `opts`: skips inputs whose `OUT/NAME/` is complete, renders
/// the others, and (with `opts.write_results`) writes `OUT/results.jsonl` as rows arrive and
/// again, in input order, at the end. Setting `stop` stops the batch: inputs not yet finished
/// are dropped (their partial folders removed) and the rows so far are kept. `events` hears of
/// every row and every view, on the calling thread.
pub fn run(
    inputs: &[Input],
    out: &Path,
    opts: &Options,
    stop: &AtomicBool,
    events: &mut dyn FnMut(Event),
) -> Result<Report, String> {
    let renderers = Renderers::new(opts.workers)?;
    run_with(&renderers, inputs, out, opts, stop, events)
}

/// [`run`] with `renderers` (one worker each) instead of `opts.workers` new ones.
pub fn run_with(
    renderers: &Renderers,
    inputs: &[Input],
    out: &Path,
    opts: &Options,
    stop: &AtomicBool,
    events: &mut dyn FnMut(Event),
) -> Result<Report, String> {
    let start = Instant::now();
    let render = &opts.render;
    let pixels = render.width as u64 * render.height as u64;
    if pixels > opts.max_pixels {
        return Err(format!(
            "{}x{} is {pixels} pixels, over the limit of {} (--max-pixels)",
            render.width, render.height, opts.max_pixels
        ));
    }
    litpipe::validate::scene(&Scene {
        render: render.clone(),
        ..Default::default()
    })
    .map_err(|e| format!("render settings: {e}"))?;
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut log = if opts.write_results {
        let path = out.join("results.jsonl");
        Some(std::fs::File::create(&path).map_err(|e| format!("{}: {e}", path.display()))?)
    } else {
        None
    };
    let workers = renderers.len();
    let (rows_tx, rows_rx) = channel::<Msg>();
    let shared = Shared {
        inputs,
        out,
        opts,
        stop,
        clocks: Clocks::default(),
        rows: rows_tx,
    };
    let mut rows: Vec<Row> = Vec::new();
    let mut totals = Totals::default();
    let mut todo = Vec::new();
    let mut take = |row: Row, totals: &mut Totals, events: &mut dyn FnMut(Event)| {
        if let Some(f) = log.as_mut() {
            let _ = writeln!(f, "{}", row.to_json()).and_then(|()| f.flush());
        }
        events(Event::Row(&row));
        match row.status {
            "ok" if row.seconds == 0.0 => totals.skipped += 1,
            "ok" => totals.rendered += 1,
            _ => totals.failed += 1,
        }
        rows.push(row);
    };
    for (index, input) in inputs.iter().enumerate() {
        match files::complete_views(out, &input.name) {
            Some(n) if n == opts.views.len() => take(
                Row {
                    input: input.path.display().to_string(),
                    name: input.name.clone(),
                    status: "ok",
                    error: None,
                    views: n,
                    seconds: 0.0,
                    index,
                },
                &mut totals,
                events,
            ),
            _ => todo.push(index),
        }
    }
    let next = AtomicUsize::new(0);
    let (load_tx, load_rx) = sync_channel::<Loaded>(workers);
    let (enc_tx, enc_rx) = sync_channel::<EncodeJob>(2 * workers);
    let (load_rx, enc_rx) = (Mutex::new(load_rx), Mutex::new(enc_rx));
    let alive = AtomicUsize::new(0);
    std::thread::scope(|scope| {
        let s = &shared;
        let loaders = workers.clamp(1, 2);
        alive.store(loaders + 2 * workers, Ordering::SeqCst);
        let alive = &alive;
        for _ in 0..loaders {
            let tx = load_tx.clone();
            let (next, todo) = (&next, &todo);
            scope.spawn(move || {
                let _alive = Alive(alive);
                loader(s, next, todo, tx)
            });
        }
        drop(load_tx);
        for slot in &renderers.0 {
            let tx = enc_tx.clone();
            let rx = &load_rx;
            scope.spawn(move || {
                let _alive = Alive(alive);
                worker(s, rx, tx, slot)
            });
        }
        drop(enc_tx);
        for _ in 0..workers {
            let rx = &enc_rx;
            scope.spawn(move || {
                let _alive = Alive(alive);
                encoder(s, rx)
            });
        }
        let mut handle = |m: Msg, totals: &mut Totals| match m {
            Msg::Row(row) => take(row, totals, events),
            Msg::View => {
                totals.views += 1;
                events(Event::View);
            }
        };
        loop {
            match rows_rx.recv_timeout(Duration::from_millis(50)) {
                Ok(m) => handle(m, &mut totals),
                Err(_) if alive.load(Ordering::SeqCst) == 0 => {
                    // Every thread has ended: what they sent is all in the channel.
                    while let Ok(m) = rows_rx.try_recv() {
                        handle(m, &mut totals);
                    }
                    break;
                }
                Err(_) => {}
            }
        }
    });
    rows.sort_by_key(|r| r.index);
    if opts.write_results {
        let lines: Vec<String> = rows.iter().map(Row::to_json).collect();
        crate::write_results(out, &lines)?;
    }
    let c = &shared.clocks;
    totals.load_seconds = c.seconds(0);
    totals.render_seconds = c.seconds(1);
    totals.encode_seconds = c.seconds(2);
    totals.write_seconds = c.seconds(3);
    totals.wall_seconds = start.elapsed().as_secs_f64();
    Ok(Report {
        interrupted: rows.len() < inputs.len(),
        rows,
        totals,
    })
}
