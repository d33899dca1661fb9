//! Load (parse + validate) and save of a document with 10,000 shapes, 5 tracks each (one per
//! channel: translation, rotation, scale, vertices, fill) and 50 keys a track; plus the peak
//! heap memory of each, measured with a counting global allocator.
//!
//! Our load and save run long lists on two threads and ron's on one, so each of ours is timed
//! twice, as the machine has it and with `INBETWEEN_THREADS=1` (both halves in turn on this
//! thread, as on `wasm32`), and every measurement also sums the process's CPU time (all threads)
//! over the same iterations; a table of both follows each group.
//!
//! `cargo bench -p inbetween_format --bench load_save`

// A counting allocator needs `unsafe impl GlobalAlloc`; it only forwards to the system allocator.
// The process CPU clock is read through libc, and the thread switch is an environment variable.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::hint::black_box;
use std::sync::atomic::{AtomicBool, AtomicIsize, Ordering};
use std::time::{Duration, Instant};

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion, criterion_group, criterion_main};
use inbetween_format::*;

struct Counting;

static LIVE: AtomicIsize = AtomicIsize::new(0);
static PEAK: AtomicIsize = AtomicIsize::new(0);
/// Counting only inside [`peak_of`]: two threads updating one counter on every allocation would
/// slow the timed runs (the counter's cache line moves between the cores).
static COUNTING: AtomicBool = AtomicBool::new(false);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() && COUNTING.load(Ordering::Relaxed) {
            let size = layout.size() as isize;
            let live = LIVE.fetch_add(size, Ordering::Relaxed) + size;
            PEAK.fetch_max(live, Ordering::Relaxed);
        }
        p
    }
    // Forwarded too: the default would be `alloc` plus a memset, where the system allocator
    // hands out fresh zero pages untouched (`calloc`), and the writer relies on that.
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() && COUNTING.load(Ordering::Relaxed) {
            let size = layout.size() as isize;
            let live = LIVE.fetch_add(size, Ordering::Relaxed) + size;
            PEAK.fetch_max(live, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        if COUNTING.load(Ordering::Relaxed) {
            LIVE.fetch_sub(layout.size() as isize, Ordering::Relaxed);
        }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() && COUNTING.load(Ordering::Relaxed) {
            let grow = new_size as isize - layout.size() as isize;
            let live = LIVE.fetch_add(grow, Ordering::Relaxed) + grow;
            PEAK.fetch_max(live, Ordering::Relaxed);
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Peak heap bytes allocated by `f` above what was live when it started (what `f` frees of older
/// memory counts against it, so `LIVE` may go below zero).
fn peak_of<T>(f: impl FnOnce() -> T) -> (T, usize) {
    LIVE.store(0, Ordering::Relaxed);
    PEAK.store(0, Ordering::Relaxed);
    COUNTING.store(true, Ordering::SeqCst);
    let out = f();
    COUNTING.store(false, Ordering::SeqCst);
    (out, PEAK.load(Ordering::Relaxed).max(0) as usize)
}

/// splitmix64: a deterministic value stream.
struct Rng {
    state: u64,
    /// Round values to 0.01 (as typed, or as an editor that snaps writes them), or keep all
    /// of f32's digits (as a free drag leaves them).
    round: bool,
}

impl Rng {
    fn next(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[lo, hi)`.
    fn value(&mut self, lo: f32, hi: f32) -> f32 {
        let u = (self.next() >> 40) as f32 / (1u64 << 24) as f32;
        let v = lo + (hi - lo) * u;
        if self.round {
            (v * 100.0).round() / 100.0
        } else {
            v
        }
    }
    fn unit(&mut self) -> f32 {
        self.value(0.0, 1.0)
    }
}

/// Key `k` of a track: every other frame; one key in five eases, one in five steps.
fn key<T>(k: usize, value: T) -> Key<T> {
    let timing = match k % 5 {
        0 => Timing::Ease(bevy_math::curve::EaseFunction::CubicInOut),
        1 => Timing::Step,
        _ => Timing::Linear,
    };
    Key::new((k * 2) as u32, value, timing)
}

/// CPU time of this process so far, user and system, all its threads (those that have ended
/// too): `clock_gettime(CLOCK_PROCESS_CPUTIME_ID)`, in nanoseconds. The machine is shared and our
/// code uses two threads, so wall time alone can overstate or understate our cost.
#[cfg(all(target_os = "linux", target_pointer_width = "64"))]
fn process_cpu() -> Option<Duration> {
    /// `struct timespec` where `time_t` and `long` are 64 bits.
    #[repr(C)]
    struct Timespec {
        tv_sec: i64,
        tv_nsec: i64,
    }
    unsafe extern "C" {
        fn clock_gettime(clock: i32, out: *mut Timespec) -> i32;
    }
    const CLOCK_PROCESS_CPUTIME_ID: i32 = 2;
    let mut t = Timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `t` is a writable `struct timespec` of this target's layout.
    if unsafe { clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &mut t) } != 0 {
        return None;
    }
    Some(Duration::new(
        u64::try_from(t.tv_sec).ok()?,
        u32::try_from(t.tv_nsec).ok()?,
    ))
}

/// Elsewhere the CPU columns read "n/a".
#[cfg(not(all(target_os = "linux", target_pointer_width = "64")))]
fn process_cpu() -> Option<Duration> {
    None
}

/// Wall and process CPU seconds of `f` (CPU `NaN` where the clock is missing).
fn timed<T>(f: impl FnOnce() -> T) -> (T, f64, f64) {
    let cpu = process_cpu();
    let start = Instant::now();
    let out = f();
    let wall = start.elapsed().as_secs_f64();
    let cpu = match (cpu, process_cpu()) {
        (Some(before), Some(after)) => after.saturating_sub(before).as_secs_f64(),
        _ => f64::NAN,
    };
    (out, wall, cpu)
}

/// How many threads our code may use: what the machine has (two here), or one.
#[derive(Clone, Copy, PartialEq)]
enum Threads {
    Machine,
    One,
}

/// Sets `INBETWEEN_THREADS`, which the library reads at every parallel step: `1` keeps both
/// halves on the calling thread; unset, the machine decides.
fn use_threads(threads: Threads) {
    // SAFETY: called between measurements, on the only thread of this process: criterion, built
    // without rayon, runs everything here, and the library's threads are scoped, so they have
    // ended; nothing reads the environment concurrently.
    unsafe {
        match threads {
            Threads::One => std::env::set_var("INBETWEEN_THREADS", "1"),
            Threads::Machine => std::env::remove_var("INBETWEEN_THREADS"),
        }
    }
}

/// One measurement's totals over every iteration criterion ran (warm-up included).
struct Row {
    name: &'static str,
    iters: u64,
    wall: Duration,
    /// `None` where the process CPU clock is missing.
    cpu: Option<Duration>,
}

/// Benchmarks `f` in `group` with `threads`, timing wall (criterion's figure) and, over the same
/// iterations, the process's CPU time; appends the totals to `rows`.
fn measure<O>(
    group: &mut BenchmarkGroup<'_, WallTime>,
    rows: &mut Vec<Row>,
    name: &'static str,
    threads: Threads,
    mut f: impl FnMut() -> O,
) {
    use_threads(threads);
    let mut row = Row {
        name,
        iters: 0,
        wall: Duration::ZERO,
        cpu: Some(Duration::ZERO),
    };
    group.bench_function(name, |b| {
        b.iter_custom(|iters| {
            let cpu = process_cpu();
            let start = Instant::now();
            for _ in 0..iters {
                black_box(f());
            }
            let wall = start.elapsed();
            let spent = cpu
                .zip(process_cpu())
                .map(|(before, after)| after.saturating_sub(before));
            row.iters += iters;
            row.wall += wall;
            row.cpu = row.cpu.zip(spent).map(|(sum, more)| sum + more);
            wall
        })
    });
    use_threads(Threads::Machine);
    rows.push(row);
}

/// The rows as a table: mean wall and mean process CPU per iteration, and their ratio (about 1
/// on one thread, up to 2 on two).
fn print_rows(group: &str, rows: &[Row]) {
    println!("\n{group}: means over every iteration run (warm-up included), wall and process CPU");
    println!(
        "{:<62} {:>6} {:>10} {:>10} {:>9}",
        "measurement", "iters", "wall ms", "CPU ms", "CPU/wall"
    );
    for row in rows {
        let per = |d: Duration| d.as_secs_f64() * 1e3 / row.iters.max(1) as f64;
        let wall = per(row.wall);
        let (cpu, ratio) = match row.cpu {
            Some(cpu) => (
                format!("{:.1}", per(cpu)),
                format!("{:.2}", per(cpu) / wall),
            ),
            None => ("n/a".to_owned(), "n/a".to_owned()),
        };
        println!(
            "{:<62} {:>6} {:>10.1} {:>10} {:>9}",
            row.name, row.iters, wall, cpu, ratio
        );
    }
    println!();
}

/// The benchmark document: values rounded to 0.01.
pub fn big_document(shapes: u64, keys: usize) -> SceneFile {
    document_of(shapes, keys, true)
}

/// The benchmark document with every value at f32's full precision.
pub fn big_precise_document(shapes: u64, keys: usize) -> SceneFile {
    document_of(shapes, keys, false)
}

fn document_of(shapes: u64, keys: usize, round: bool) -> SceneFile {
    let mut rng = Rng { state: 42, round };
    let mut doc = SceneFile::default();
    for id in 0..shapes {
        let w = rng.value(5.0, 200.0);
        let h = rng.value(5.0, 200.0);
        doc.shapes.push(ShapeRecord {
            id,
            name: format!("shape {id}"),
            // Groups of ten: a root and a chain of nine below it.
            parent: (id % 10 != 0).then(|| id - 1),
            joint: (id % 10 != 0).then_some(JointRecord::Revolute {
                limits: Some([-1.5, 1.5]),
            }),
            transform: TransformRecord {
                translation: [rng.value(-500.0, 500.0), rng.value(-500.0, 500.0)],
                z: (id % 100) as f32,
                rotation: rng.value(-3.0, 3.0),
                scale: [1.0, 1.0],
            },
            geometry: Geometry::Quad {
                vertices: [[-w, -h], [w, -h], [w, h], [-w, h]],
            },
            fill: [rng.unit(), rng.unit(), rng.unit(), 1.0],
            images: Vec::new(),
        });
        let v2 = |rng: &mut Rng, lo, hi| [rng.value(lo, hi), rng.value(lo, hi)];
        doc.tracks.push(TrackRecord::Translation {
            shape: id,
            path: PathKind::CatmullRom(CatmullRomParam::Centripetal),
            timing: TimingMode::ByKeyTimes,
            keys: (0..keys)
                .map(|k| key(k, v2(&mut rng, -500.0, 500.0)))
                .collect(),
            handles: Vec::new(),
            continuity: vec![],
        });
        doc.tracks.push(TrackRecord::keyed(
            Channel::Rotation,
            id,
            KeyList::Scalar((0..keys).map(|k| key(k, rng.value(-6.0, 6.0))).collect()),
        ));
        doc.tracks.push(TrackRecord::keyed(
            Channel::Scale,
            id,
            KeyList::Pair((0..keys).map(|k| key(k, v2(&mut rng, 0.5, 2.0))).collect()),
        ));
        doc.tracks.push(TrackRecord::keyed(
            Channel::Vertices,
            id,
            KeyList::Quad(
                (0..keys)
                    .map(|k| {
                        let d = rng.value(-5.0, 5.0);
                        key(k, [[-w + d, -h], [w, -h - d], [w, h], [-w, h + d]])
                    })
                    .collect(),
            ),
        ));
        doc.tracks.push(TrackRecord::keyed(
            Channel::Fill,
            id,
            KeyList::Colour(
                (0..keys)
                    .map(|k| key(k, [rng.unit(), rng.unit(), rng.unit(), 1.0]))
                    .collect(),
            ),
        ));
    }
    doc
}

fn bench(c: &mut Criterion) {
    use_threads(Threads::Machine);
    let doc = big_document(10_000, 50);
    let ((text, save_peak), save_wall, save_cpu) = timed(|| peak_of(|| to_ron_string(&doc)));
    let ((parsed, load_peak), load_wall, load_cpu) = timed(|| peak_of(|| parse(&text)));
    println!(
        "one run: load {load_wall:.3} s wall / {load_cpu:.2} s CPU, save {save_wall:.3} s wall / {save_cpu:.2} s CPU"
    );
    let parsed = parsed.expect("the benchmark document is valid");
    assert_eq!(parsed, doc);
    assert_eq!(
        text,
        to_ron_string_with_ron(&doc),
        "the fast writer writes ron's bytes"
    );
    // The one-thread path writes and reads the same.
    use_threads(Threads::One);
    let (one_text, one_save_wall, one_save_cpu) = timed(|| to_ron_string(&doc));
    let (one_parsed, one_load_wall, one_load_cpu) = timed(|| parse(&text));
    use_threads(Threads::Machine);
    println!(
        "one run, one thread: load {one_load_wall:.3} s wall / {one_load_cpu:.2} s CPU, save {one_save_wall:.3} s wall / {one_save_cpu:.2} s CPU"
    );
    assert!(one_text == text, "one thread writes the same bytes");
    assert!(
        one_parsed.is_ok_and(|d| d == doc),
        "one thread reads the same document"
    );
    drop(one_text);
    let mb = |b: usize| b as f64 / (1 << 20) as f64;
    println!(
        "document: {} shapes, {} tracks, {} keys; file {:.1} MiB ({} bytes)",
        doc.shapes.len(),
        doc.tracks.len(),
        doc.tracks.iter().map(TrackRecord::key_count).sum::<usize>(),
        mb(text.len()),
        text.len()
    );
    println!(
        "peak heap above the input: load {:.1} MiB ({:.2}x file), save {:.1} MiB ({:.2}x file)",
        mb(load_peak),
        load_peak as f64 / text.len() as f64,
        mb(save_peak),
        save_peak as f64 / text.len() as f64
    );
    drop(parsed);

    let name = "scene_10k_shapes_5_tracks_50_keys";
    let mut group = c.benchmark_group(name);
    group.sample_size(10);
    let mut rows = Vec::new();
    let load = || parse(black_box(&text)).map(|d| d.shapes.len());
    let save = || to_ron_string(black_box(&doc)).len();
    measure(
        &mut group,
        &mut rows,
        "load (parse + validate)",
        Threads::Machine,
        load,
    );
    measure(
        &mut group,
        &mut rows,
        "load (parse + validate), one thread",
        Threads::One,
        load,
    );
    measure(
        &mut group,
        &mut rows,
        "load with ron (reference: ron::from_str + validate)",
        Threads::Machine,
        || {
            ron::Options::default()
                .with_recursion_limit(Limits::DEFAULT.max_ron_depth)
                .from_str::<SceneFile>(black_box(&text))
                .map(|d| d.validate().is_ok())
        },
    );
    measure(
        &mut group,
        &mut rows,
        "validate only",
        Threads::Machine,
        || black_box(&doc).validate().is_ok(),
    );
    measure(
        &mut group,
        &mut rows,
        "save (to_ron_string)",
        Threads::Machine,
        save,
    );
    measure(
        &mut group,
        &mut rows,
        "save (to_ron_string), one thread",
        Threads::One,
        save,
    );
    measure(
        &mut group,
        &mut rows,
        "save with ron (reference: to_ron_string_with_ron)",
        Threads::Machine,
        || to_ron_string_with_ron(black_box(&doc)).len(),
    );
    group.finish();
    print_rows(name, &rows);

    // Not the target's document: the same one with unrounded values (9 significant digits), the
    // writer's slow case.
    let precise = big_precise_document(10_000, 50);
    let text = to_ron_string(&precise);
    // Longer than the default cap on file size.
    let limits = Limits {
        max_bytes: 256 << 20,
        ..Limits::DEFAULT
    };
    let read_back = parse_with(&text, &limits);
    assert!(
        read_back.as_ref().is_ok_and(|d| *d == precise),
        "the full-precision document reads back"
    );
    drop(read_back);
    println!("full-precision document: file {:.1} MiB", mb(text.len()));
    let name = "scene_10k_shapes_full_precision_values";
    let mut group = c.benchmark_group(name);
    group.sample_size(10);
    let mut rows = Vec::new();
    let load = || parse_with(black_box(&text), &limits).map(|d| d.shapes.len());
    let save = || to_ron_string(black_box(&precise)).len();
    measure(
        &mut group,
        &mut rows,
        "load (parse + validate)",
        Threads::Machine,
        load,
    );
    measure(
        &mut group,
        &mut rows,
        "load (parse + validate), one thread",
        Threads::One,
        load,
    );
    measure(
        &mut group,
        &mut rows,
        "save (to_ron_string)",
        Threads::Machine,
        save,
    );
    measure(
        &mut group,
        &mut rows,
        "save (to_ron_string), one thread",
        Threads::One,
        save,
    );
    measure(
        &mut group,
        &mut rows,
        "save with ron (reference: to_ron_string_with_ron)",
        Threads::Machine,
        || to_ron_string_with_ron(black_box(&precise)).len(),
    );
    group.finish();
    print_rows(name, &rows);
}

/// Hostile files are refused quickly: the inputs of `tests/format/hostile.rs`, timed here
/// rather than asserted there.
fn hostile(c: &mut Criterion) {
    let shape = |id: u64, parent: Option<u64>| ShapeRecord {
        id,
        parent,
        ..ShapeRecord::default()
    };
    let doc = |shapes: Vec<ShapeRecord>| SceneFile {
        shapes,
        ..SceneFile::default()
    };
    let deep = doc((0..10_000u64).map(|i| shape(i, i.checked_sub(1))).collect());
    let cycle = doc((0..20_000u64)
        .map(|i| shape(i, Some((i + 1) % 20_000)))
        .collect());
    let deep_text = to_ron_string(&deep);
    let cycle_text = to_ron_string(&cycle);
    let brackets = "[".repeat(100_000_000);
    let mut g = c.benchmark_group("hostile");
    g.sample_size(10);
    g.bench_function("validate a 10000-deep parent chain", |b| {
        b.iter(|| deep.validate().is_err())
    });
    g.bench_function("parse a 10000-deep parent chain", |b| {
        b.iter(|| parse(&deep_text).is_err())
    });
    g.bench_function("validate a 20000-long cycle", |b| {
        b.iter(|| cycle.validate().is_err())
    });
    g.bench_function("parse a 20000-long cycle", |b| {
        b.iter(|| parse(&cycle_text).is_err())
    });
    g.bench_function("parse 100 MB of brackets", |b| {
        b.iter(|| parse(&brackets).is_err())
    });
    g.finish();
}

criterion_group!(benches, bench, hostile);
criterion_main!(benches);
