//! The fuzz targets, bounded, in `make test`: for every reader, every seed of
//! `fuzz/corpus/<target>/` and every minimised afl finding of `fuzz/regressions/<target>/`,
//! then a deterministic mutation loop over them (bit flips, byte insertions and deletions,
//! splices of two seeds, 4-byte fields and numbers overwritten with boundary values such as
//! 0xFFFFFFFF, dictionary words), through the same harness as the afl targets
//! (`fuzz/src/harness.rs`, included by path). Fails on any panic, on an input that takes 2 s or
//! more, and aborts the process (printing the input) on one that hangs for 20 s or allocates
//! more than 256 MiB at once. A failing input is printed as hex and saved under
//! `target/fuzz-failures/`. `LITPIPE_FUZZ_ITERATIONS=N` sets the loop's length (per reader).
//!
//! The long campaigns are afl's: `scripts/fuzz.sh` (README, "Fuzzing").

#[allow(dead_code)]
#[path = "../../../fuzz/src/harness.rs"]
mod harness;

use harness::{Target, run};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::io::Write;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Mutated inputs per reader: about 3 s each in the test profile on the project's 2-core
/// machine (a scene builds its primitives' meshes, so it takes the longest per input).
fn default_iterations(target: Target) -> usize {
    match target {
        Target::Obj => 200_000,
        Target::Ply => 100_000,
        Target::Stl => 1_000_000,
        Target::Gltf => 120_000,
        Target::Glb => 120_000,
        Target::Scene => 6_000,
    }
}
/// The slowest a single input may be.
const MAX_INPUT_TIME: Duration = Duration::from_secs(2);
/// After this long on one input the process aborts (a hang would otherwise never end).
const HANG: Duration = Duration::from_secs(20);
/// The largest single allocation a reader may make on these small inputs.
const MAX_ALLOCATION: usize = 256 << 20;
/// The largest mutated input.
const MAX_LEN: usize = 1 << 16;

// ---------------------------------------------------------------------------------------------
// An allocation over MAX_ALLOCATION prints the input being read on that thread, then aborts.

struct Capped;

thread_local! {
    static CURRENT: Cell<(*const u8, usize, &'static str)> =
        const { Cell::new((std::ptr::null(), 0, "")) };
}

#[global_allocator]
static ALLOC: Capped = Capped;

fn check_size(size: usize) {
    if size > MAX_ALLOCATION {
        let (ptr, len, target) = CURRENT.with(Cell::get);
        let mut err = std::io::stderr().lock();
        let _ = writeln!(
            err,
            "fuzz_corpus: the {target} reader asked for {size} bytes at once on this input:"
        );
        if !ptr.is_null() {
            // SAFETY: set by `guarded` to the input it is reading, alive for the call.
            let input = unsafe { std::slice::from_raw_parts(ptr, len) };
            let mut line = [0u8; 64];
            for chunk in input.chunks(32) {
                for (i, b) in chunk.iter().enumerate() {
                    let hex = b"0123456789abcdef";
                    line[2 * i] = hex[usize::from(b >> 4)];
                    line[2 * i + 1] = hex[usize::from(b & 15)];
                }
                let _ = err.write_all(&line[..2 * chunk.len()]);
                let _ = err.write_all(b"\n");
            }
        }
        std::process::abort();
    }
}

// SAFETY: forwards to `System`, checking only the size.
unsafe impl GlobalAlloc for Capped {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        check_size(layout.size());
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        check_size(layout.size());
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        check_size(new_size);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

// ---------------------------------------------------------------------------------------------
// Inputs.

fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz")
}

/// The files of `dir`, sorted by name (none if it does not exist).
fn files_in(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut files: Vec<(String, Vec<u8>)> = entries
        .filter_map(Result::ok)
        .filter(|e| e.path().is_file())
        .filter(|e| !e.file_name().to_string_lossy().starts_with('.'))
        .map(|e| {
            let bytes = std::fs::read(e.path()).expect("a corpus file reads");
            (e.file_name().to_string_lossy().into_owned(), bytes)
        })
        .collect();
    files.sort();
    files
}

/// The words of an afl dictionary (`"text"` lines, `\xNN` escapes).
fn dictionary(target: Target) -> Vec<Vec<u8>> {
    let path = fuzz_dir().join(format!("dict/{}.dict", target.name()));
    let Ok(text) = std::fs::read_to_string(path) else {
        return Vec::new();
    };
    text.lines()
        .filter_map(|l| l.trim().strip_prefix('"')?.strip_suffix('"'))
        .map(|w| {
            let b = w.as_bytes();
            let mut out = Vec::new();
            let mut i = 0;
            while i < b.len() {
                if b[i] == b'\\' && b.get(i + 1) == Some(&b'x') && i + 3 < b.len() {
                    let hex = std::str::from_utf8(&b[i + 2..i + 4]).unwrap_or("");
                    if let Ok(v) = u8::from_str_radix(hex, 16) {
                        out.push(v);
                        i += 4;
                        continue;
                    }
                }
                if b[i] == b'\\' && i + 1 < b.len() {
                    i += 1;
                }
                out.push(b[i]);
                i += 1;
            }
            out
        })
        .filter(|w| !w.is_empty())
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Mutations: a fixed xorshift generator, so every run tries the same inputs.

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        // xorshift64*
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next() % n as u64) as usize
        }
    }
}

const BOUNDARY_U32: [u32; 12] = [
    0,
    1,
    2,
    3,
    0x7f,
    0xff,
    0xffff,
    0x1_0000,
    0x7fff_ffff,
    0x8000_0000,
    0xffff_fffe,
    0xffff_ffff,
];

const BOUNDARY_TEXT: [&str; 14] = [
    "0",
    "-1",
    "1",
    "3",
    "255",
    "65536",
    "2147483647",
    "4294967295",
    "4294967296",
    "18446744073709551615",
    "99999999999999999999",
    "nan",
    "inf",
    "1e39",
];

fn mutate(rng: &mut Rng, input: &mut Vec<u8>, seeds: &[(String, Vec<u8>)], words: &[Vec<u8>]) {
    let len = input.len();
    match rng.below(10) {
        // A bit flip.
        0 if len > 0 => {
            let i = rng.below(len);
            input[i] ^= 1 << rng.below(8);
        }
        // A random byte.
        1 if len > 0 => {
            let i = rng.below(len);
            input[i] = rng.next() as u8;
        }
        // Bytes inserted: random, or one repeated.
        2 => {
            let at = rng.below(len + 1);
            let n = 1 + rng.below(16);
            let b = rng.next() as u8;
            let bytes: Vec<u8> = (0..n)
                .map(|_| if n > 8 { b } else { rng.next() as u8 })
                .collect();
            input.splice(at..at, bytes);
        }
        // A range deleted.
        3 if len > 0 => {
            let at = rng.below(len);
            let n = 1 + rng.below((len - at).min(64));
            input.drain(at..at + n);
        }
        // A range copied elsewhere.
        4 if len > 1 => {
            let from = rng.below(len);
            let n = 1 + rng.below((len - from).min(256));
            let chunk = input[from..from + n].to_vec();
            let at = rng.below(len + 1);
            input.splice(at..at, chunk);
        }
        // Spliced with another seed: this one's start, the other's end.
        5 => {
            let other = &seeds[rng.below(seeds.len())].1;
            let cut = rng.below(len + 1);
            let from = rng.below(other.len() + 1);
            input.truncate(cut);
            input.extend_from_slice(&other[from..]);
        }
        // A 4-byte (or 2-byte) field overwritten with a boundary integer, either byte order.
        6 if len >= 4 => {
            let v = BOUNDARY_U32[rng.below(BOUNDARY_U32.len())];
            let bytes = if rng.below(2) == 0 {
                v.to_le_bytes()
            } else {
                v.to_be_bytes()
            };
            let width = if rng.below(4) == 0 { 2 } else { 4 };
            // Aligned half of the time: binary formats' fields mostly are.
            let mut at = rng.below(len - width + 1);
            if rng.below(2) == 0 {
                at &= !3;
            }
            let src = if width == 2 { &bytes[2..] } else { &bytes[..] };
            input[at..at + width].copy_from_slice(src);
        }
        // A number in the text replaced with a boundary number (`element vertex 4294967295`).
        7 if len > 0 => {
            let start = rng.below(len);
            if let Some(d) = input[start..].iter().position(u8::is_ascii_digit) {
                let a = start + d;
                let b = a + input[a..].iter().take_while(|c| c.is_ascii_digit()).count();
                let text = BOUNDARY_TEXT[rng.below(BOUNDARY_TEXT.len())];
                input.splice(a..b, text.bytes());
            }
        }
        // A dictionary word inserted or written over.
        8 if !words.is_empty() => {
            let w = &words[rng.below(words.len())];
            let at = rng.below(len + 1);
            if rng.below(2) == 0 || at + w.len() > len {
                input.splice(at..at, w.iter().copied());
            } else {
                input[at..at + w.len()].copy_from_slice(w);
            }
        }
        // A line (or a chunk up to a newline) duplicated many times.
        9 if len > 0 => {
            let a = rng.below(len);
            let b = input[a..]
                .iter()
                .position(|&c| c == b'\n')
                .map_or(len, |p| a + p + 1);
            let chunk = input[a..b.min(a + 128)].to_vec();
            let times = 1 + rng.below(32);
            for _ in 0..times {
                input.splice(
                    b.min(input.len())..b.min(input.len()),
                    chunk.iter().copied(),
                );
            }
        }
        _ => {
            let i = rng.below(len + 1);
            input.insert(i, rng.next() as u8);
        }
    }
    input.truncate(MAX_LEN);
}

// ---------------------------------------------------------------------------------------------
// Running one input.

/// What the watchdog thread sees: the input being read and since when.
type Current = Arc<Mutex<Option<(Instant, Vec<u8>)>>>;

fn hex(bytes: &[u8]) -> String {
    let shown = &bytes[..bytes.len().min(4096)];
    let mut s: String = shown.iter().map(|b| format!("{b:02x}")).collect();
    if shown.len() < bytes.len() {
        s.push_str(&format!("... ({} bytes in all)", bytes.len()));
    }
    s
}

fn save(target: Target, what: &str, input: &[u8]) -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/fuzz-failures");
    let _ = std::fs::create_dir_all(&dir);
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in input {
        h = (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
    }
    let path = dir.join(format!("{}-{what}-{h:016x}", target.name()));
    let _ = std::fs::write(&path, input);
    path
}

/// Reads `input` with `target`'s reader: whether it was accepted, or `Err` with a description
/// on a panic or a slow input.
fn guarded(target: Target, input: &[u8], current: &Current) -> Result<bool, String> {
    *current.lock().unwrap() = Some((Instant::now(), input.to_vec()));
    CURRENT.with(|c| c.set((input.as_ptr(), input.len(), target.name())));
    let start = Instant::now();
    let outcome = catch_unwind(AssertUnwindSafe(|| run(target, input)));
    let took = start.elapsed();
    CURRENT.with(|c| c.set((std::ptr::null(), 0, "")));
    *current.lock().unwrap() = None;
    let what = match outcome {
        Err(payload) => {
            let message = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            format!("panicked ({message})")
        }
        Ok(_) if took >= MAX_INPUT_TIME => format!("took {took:?}"),
        Ok(accepted) => return Ok(accepted),
    };
    let kind = if what.starts_with("took") {
        "slow"
    } else {
        "panic"
    };
    let saved = save(target, kind, input);
    Err(format!(
        "the {} reader {what} on {} bytes, saved as {}: {}",
        target.name(),
        input.len(),
        saved.display(),
        hex(input)
    ))
}

/// Aborts the process, printing the input, when one input has run for `HANG`.
fn watchdog(target: Target, current: Current, done: Arc<AtomicBool>) {
    std::thread::spawn(move || {
        while !done.load(Ordering::Relaxed) {
            std::thread::sleep(Duration::from_millis(200));
            let guard = current.lock().unwrap();
            if let Some((since, input)) = guard.as_ref()
                && since.elapsed() > HANG
            {
                let saved = save(target, "hang", input);
                eprintln!(
                    "fuzz_corpus: the {} reader has run for {:?} on this input (saved as {}): {}",
                    target.name(),
                    since.elapsed(),
                    saved.display(),
                    hex(input)
                );
                std::process::abort();
            }
        }
    });
}

fn iterations(target: Target) -> usize {
    std::env::var("LITPIPE_FUZZ_ITERATIONS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| default_iterations(target))
}

fn fuzz(target: Target) {
    let dir = fuzz_dir();
    let seeds = files_in(&dir.join("corpus").join(target.name()));
    let regressions = files_in(&dir.join("regressions").join(target.name()));
    assert!(
        !seeds.is_empty(),
        "no seeds in fuzz/corpus/{}",
        target.name()
    );
    let words = dictionary(target);
    let current: Current = Arc::new(Mutex::new(None));
    let done = Arc::new(AtomicBool::new(false));
    watchdog(target, current.clone(), done.clone());

    let start = Instant::now();
    let mut failures = Vec::new();
    let mut accepted = 0;
    for (name, bytes) in seeds.iter().chain(&regressions) {
        match guarded(target, bytes, &current) {
            Ok(ok) => accepted += usize::from(ok),
            Err(e) => failures.push(format!("{name}: {e}")),
        }
    }
    let pool: Vec<(String, Vec<u8>)> = seeds.iter().chain(&regressions).cloned().collect();
    // Seeded by the target, so adding a target does not change the others' inputs.
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15 ^ (target as u64 + 1).wrapping_mul(0xff51_afd7));
    let n = iterations(target);
    for i in 0..n {
        if failures.len() >= 5 {
            break;
        }
        let mut input = pool[rng.below(pool.len())].1.clone();
        let rounds = 1 + rng.below(4);
        for _ in 0..rounds {
            mutate(&mut rng, &mut input, &pool, &words);
        }
        if let Err(e) = guarded(target, &input, &current) {
            failures.push(format!("mutation {i}: {e}"));
        }
    }
    done.store(true, Ordering::Relaxed);
    eprintln!(
        "fuzz_corpus: {}: {} seeds and {} regressions ({accepted} of them accepted), {n} mutations in {:.2?}",
        target.name(),
        seeds.len(),
        regressions.len(),
        start.elapsed()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn fuzz_obj() {
    fuzz(Target::Obj);
}

#[test]
fn fuzz_ply() {
    fuzz(Target::Ply);
}

#[test]
fn fuzz_stl() {
    fuzz(Target::Stl);
}

#[test]
fn fuzz_gltf() {
    fuzz(Target::Gltf);
}

#[test]
fn fuzz_glb() {
    fuzz(Target::Glb);
}

#[test]
fn fuzz_scene() {
    fuzz(Target::Scene);
}

#[test]
fn every_target_has_seeds() {
    for t in Target::ALL {
        let seeds = files_in(&fuzz_dir().join("corpus").join(t.name()));
        assert!(
            seeds.len() >= 3,
            "fuzz/corpus/{} has too few seeds",
            t.name()
        );
    }
}
