//! The editor's open time and CPU time per frame, without rendering, for large documents: 2,000,
//! 10,000 and 50,000 shapes (two tracks of 4 keys each) and one shape with a 100,000-key track.
//!
//! `taskset -c 0 cargo bench --bench editor_frame` runs it on one core; the app has one task-pool
//! thread either way. Each measurement is one `App::update` (the whole frame: input, tools, the
//! panels' egui pass, animation, IK, transforms; no GPU) or one File > Open of the document
//! (`open_document`, then the frames until the panels have drawn it).

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use bevy::prelude::*;
use criterion::{Criterion, criterion_group, criterion_main};
use inbetween::actions::EditorAction;
use inbetween::document::session::{Autosave, open_document};
use inbetween::headless::{generated_document, headless_editor};

/// Frames run after an open, for the panels to lay out and draw the document once.
const SETTLE_FRAMES: usize = 3;

fn editor() -> App {
    let dir = std::env::temp_dir().join(format!("inbetween-bench-{}", std::process::id()));
    let mut app = headless_editor(
        UVec2::new(1280, 800),
        Autosave::in_folder(Some(dir), Duration::from_secs(3600)),
        Some(1),
    );
    for _ in 0..5 {
        app.update();
    }
    app
}

fn write_doc(name: &str, shapes: usize, keys: usize) -> PathBuf {
    let path = std::env::temp_dir().join(format!("inbetween-bench-{name}.inb.ron"));
    let text = inbetween_scene::to_ron_string(&generated_document(shapes, keys));
    std::fs::write(&path, text).expect("the bench document is written");
    path
}

fn open(app: &mut App, path: &Path) {
    open_document(app.world_mut(), path).expect("the bench document opens");
    for _ in 0..SETTLE_FRAMES {
        app.update();
    }
}

fn bench(c: &mut Criterion) {
    let cases = [
        ("2k shapes", 2_000, 4),
        ("10k shapes", 10_000, 4),
        ("50k shapes", 50_000, 4),
        ("100k-key track", 1, 100_000),
    ];
    let empty = write_doc("empty", 0, 0);
    let mut group = c.benchmark_group("editor");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(5));
    for (name, shapes, keys) in cases {
        let path = write_doc(&name.replace(' ', "-"), shapes, keys);
        let mut app = editor();
        // Open: from an empty document each time, as File > Open after File > New.
        group.bench_function(format!("open {name}"), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    open(&mut app, &empty);
                    let t = Instant::now();
                    open(&mut app, &path);
                    total += t.elapsed();
                }
                total
            })
        });
        open(&mut app, &path);
        group.bench_function(format!("idle frame {name}"), |b| b.iter(|| app.update()));
        // Scrubbing: the playhead to another frame every frame, as a drag along the ruler does
        // (strides of 7,919 frames, so no two frames in a row are near each other).
        let frames = generated_document(shapes, keys).frames;
        let mut at = 0u32;
        group.bench_function(format!("scrub frame {name}"), |b| {
            b.iter(|| {
                at = (at + 7_919) % frames;
                app.world_mut().write_message(EditorAction::SeekFrame(at));
                app.update();
            })
        });
        group.bench_function(format!("play frame {name}"), |b| {
            app.world_mut().write_message(EditorAction::PlayPause);
            app.update();
            b.iter(|| app.update());
            app.world_mut().write_message(EditorAction::PlayPause);
            app.update();
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
