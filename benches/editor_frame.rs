//! The editor's open time and CPU time per frame, without rendering, for large documents: 2,000,
//! 10,000 and 50,000 shapes (two tracks of 4 keys each) and one shape with a 100,000-key track.
//!
//! The graph editor (`graph ...`): 25 shapes selected, 50 channels (a translation and a rotation
//! track each, so 75 curves) of 200 keys, idle and while one key is dragged (a preview every
//! frame).
//!
//! `taskset -c 0 cargo bench --bench editor_frame` runs it on one core; the app has one task-pool
//! thread either way. Each measurement is one `App::update` (the whole frame: input, tools, the
//! panels' egui pass, animation, IK, transforms; no GPU) or one File > Open of the document
//! (`open_document`, then the frames until the panels have drawn it).
//!
//! `-- motion` runs only the motion-path frames (100 selected shapes of 50 keys, one key dragged).
//!
//! `-- images` runs only the image parts: 500 parts showing 20 different 1024 x 1024 PNGs (each
//! part turning over two keys), opened, idle, scrubbed.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use bevy::prelude::*;
use criterion::{Criterion, criterion_group, criterion_main};
use inbetween::actions::EditorAction;
use inbetween::document_session::{Autosave, open_document};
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
    // Its documents take minutes to write and open: skipped when only `motion` or `images` is
    // asked for.
    if std::env::args()
        .skip(1)
        .any(|a| a == "motion" || a == "images")
    {
        return;
    }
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

/// Motion paths for 100 selected shapes of 50 keys each (Catmull-Rom paths; 90 of the shapes are
/// children, so their paths are composed with their parents' sampled transforms), redrawn every
/// frame while one key is dragged: each measured frame applies the drag's preview command to one
/// shape (as `tools::path_edit` sends it on every pointer move), rebuilds that shape's cached path
/// and draws all 100. `motion paths hidden` is the same frame with View > Motion paths off.
fn bench_motion(c: &mut Criterion) {
    use inbetween::history::{Change, EditorCommand, SubmitCommand};
    use inbetween_keyframes::{CatmullRomParam, PathKind, TranslationTrack};
    use inbetween_scene::schema::TrackRecord;

    let mut doc = generated_document(100, 50);
    for t in &mut doc.tracks {
        if let TrackRecord::Translation { path, .. } = t {
            *path = PathKind::CatmullRom(CatmullRomParam::Centripetal);
        }
    }
    let path = std::env::temp_dir().join("inbetween-bench-motion.inb.ron");
    std::fs::write(&path, inbetween_scene::to_ron_string(&doc)).expect("the bench document");
    let mut app = editor();
    open(&mut app, &path);
    app.world_mut().write_message(EditorAction::SelectAll);
    app.update();
    app.update();
    let paths = app
        .world()
        .resource::<inbetween::viewport::motion_path::MotionPaths>()
        .paths
        .len();
    assert_eq!(paths, 100, "every selected shape has its path");
    let id = inbetween_shapes::ShapeId(1);
    let entity = app
        .world()
        .resource::<inbetween::document::ShapeIndex>()
        .get(id)
        .expect("shape 1");
    let before = inbetween::animation::tracks_of(app.world(), entity);
    let track: TranslationTrack = before
        .get::<TranslationTrack>()
        .cloned()
        .expect("a translation track");
    let mut step = 0u32;
    let mut drag = |app: &mut App| {
        step += 1;
        let moved = inbetween::motion::move_key(
            &track,
            25,
            Vec2::new(step as f32 % 40.0, (step as f32 * 0.37).sin() * 30.0),
        )
        .expect("key 25 moves");
        let mut after = before.clone();
        after.put(moved);
        app.world_mut()
            .write_message(SubmitCommand::preview(EditorCommand::SetTracks(vec![
                Change {
                    id,
                    before: before.clone(),
                    after,
                },
            ])));
        app.update();
    };
    let mut group = c.benchmark_group("editor");
    group.sample_size(20);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(5));
    group.bench_function("motion paths 100x50 key drag frame", |b| {
        b.iter(|| drag(&mut app))
    });
    app.world_mut()
        .write_message(EditorAction::ToggleMotionPaths);
    app.update();
    group.bench_function("motion paths hidden 100x50 key drag frame", |b| {
        b.iter(|| drag(&mut app))
    });
    group.finish();
}

/// Writes a pointer message the way winit does: as itself and on the window event stream.
fn send<M: Message + Clone + Into<bevy::window::WindowEvent>>(app: &mut App, message: M) {
    let world = app.world_mut();
    world.write_message(message.clone());
    world.write_message(message.into());
}

fn window(app: &mut App) -> Entity {
    app.world_mut()
        .query_filtered::<Entity, With<bevy::window::PrimaryWindow>>()
        .single(app.world())
        .expect("a primary window")
}

fn move_to(app: &mut App, window: Entity, to: Vec2) {
    send(
        app,
        bevy::window::CursorMoved {
            window,
            position: to,
            delta: None,
        },
    );
}

fn button(app: &mut App, window: Entity, state: bevy::input::ButtonState) {
    send(
        app,
        bevy::input::mouse::MouseButtonInput {
            button: MouseButton::Left,
            state,
            window,
        },
    );
}

fn graph_bench(c: &mut Criterion) {
    use inbetween::ui::Panels;
    use inbetween::ui::timeline::TimelineTab;
    let mut group = c.benchmark_group("editor");
    group.sample_size(20);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(5));
    let path = write_doc("graph", 25, 200);
    let mut app = editor();
    open(&mut app, &path);
    app.world_mut().write_message(EditorAction::SelectAll);
    app.world_mut().resource_mut::<Panels>().timeline.tab = TimelineTab::Graph;
    for _ in 0..SETTLE_FRAMES {
        app.update();
    }
    let drawn = app.world().resource::<Panels>().graph.layout.keys.len();
    assert!(drawn > 1000, "the graph draws the keys ({drawn})");
    group.bench_function("graph idle frame 50 channels x 200 keys", |b| {
        b.iter(|| app.update())
    });
    // Drag the first key drawn: press on it, then each frame one frame's width further or back.
    let window = window(&mut app);
    let layout = app.world().resource::<Panels>().graph.layout.clone();
    let key = layout.keys[layout.keys.len() / 2].pos;
    let key = Vec2::new(key.x, key.y);
    let step = layout.view.px_per_frame() as f32 * 1.0;
    move_to(&mut app, window, key);
    app.update();
    button(&mut app, window, bevy::input::ButtonState::Pressed);
    app.update();
    let mut i = 0u32;
    group.bench_function("graph drag frame 50 channels x 200 keys", |b| {
        b.iter(|| {
            i += 1;
            let dx = if i.is_multiple_of(2) {
                step
            } else {
                2.0 * step
            };
            move_to(&mut app, window, key + Vec2::new(dx, -3.0 * (i % 3) as f32));
            app.update();
        })
    });
    button(&mut app, window, bevy::input::ButtonState::Released);
    app.update();
    group.finish();
}

/// 500 image parts showing 20 different 1024 x 1024 images (25 parts each), every part turning
/// over two rotation keys: File > Open (reading and decoding the 20 files once), then an idle
/// frame and a scrub frame. No GPU: the textures are made, not uploaded.
fn bench_images(c: &mut Criterion) {
    use inbetween_scene::schema::*;
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "motion") {
        return;
    }
    let dir = std::env::temp_dir().join(format!("inbetween-bench-images-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("the bench folder");
    for i in 0..20u32 {
        let image = image::RgbaImage::from_fn(1024, 1024, |x, y| {
            image::Rgba([(x / 4) as u8, (y / 4) as u8, (i * 12) as u8, 255])
        });
        image
            .save(dir.join(format!("part{i}.png")))
            .expect("a bench image");
    }
    let shapes = (0..500u64)
        .map(|id| ShapeRecord {
            id: id + 1,
            name: format!("part {id}"),
            transform: TransformRecord {
                translation: [
                    (id % 25) as f32 * 40.0 - 500.0,
                    (id / 25) as f32 * 30.0 - 300.0,
                ],
                z: id as f32,
                ..TransformRecord::default()
            },
            geometry: Geometry::Quad {
                vertices: [
                    [-512.0, -512.0],
                    [512.0, -512.0],
                    [512.0, 512.0],
                    [-512.0, 512.0],
                ],
            },
            fill: [1.0; 4],
            images: vec![ImageRecord {
                name: "part".into(),
                path: format!("part{}.png", id % 20),
                hash: String::new(),
                region: None,
            }],
            ..ShapeRecord::default()
        })
        .collect::<Vec<_>>();
    let tracks = (0..500u64)
        .map(|id| {
            TrackRecord::keyed(
                Channel::Rotation,
                id + 1,
                KeyList::Scalar(vec![Key::linear(0, 0.0), Key::linear(47, 1.0)]),
            )
        })
        .collect();
    let doc = SceneFile {
        shapes,
        tracks,
        ..SceneFile::default()
    };
    let path = dir.join("parts.inb.ron");
    std::fs::write(&path, inbetween_scene::to_ron_string(&doc)).expect("the bench document");
    let empty = write_doc("images-empty", 0, 0);
    let mut group = c.benchmark_group("editor");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(5));
    let mut app = editor();
    group.bench_function("images: open 500 parts (20 images of 1024x1024)", |b| {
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
    let error = app
        .world()
        .resource::<inbetween::actions::FileFlow>()
        .error
        .clone();
    assert!(error.is_none(), "the bench's images open: {error:?}");
    group.bench_function("images: idle frame 500 parts", |b| b.iter(|| app.update()));
    let mut at = 0u32;
    group.bench_function("images: scrub frame 500 parts", |b| {
        b.iter(|| {
            at = (at + 7) % 48;
            app.world_mut().write_message(EditorAction::SeekFrame(at));
            app.update();
        })
    });
    group.finish();
}

criterion_group!(benches, bench, bench_motion, graph_bench, bench_images);
criterion_main!(benches);
