//! Export against the Bevy render, side by side in one run: the bundled walk cycle through
//! `DocumentFrames` at 512x512 (sampling, rasterising alone, a PNG sequence and a GIF end to
//! end), the same frames rendered by Bevy headless (the page render the tests compare with, on
//! whatever adapter wgpu finds: lavapipe here), and a generated 1,000-shape document at
//! 1920x1080 to PNG.
//!
//! `cargo bench --bench export` (add `-- --quick` for one repetition, `-- --cutout` for only the
//! cut-out character's rows, best of 12, without Bevy's render). Each case runs its frames
//! `REPEATS` times; the table shows the best repetition's wall time per frame, the process CPU
//! time per frame in that repetition (all threads: `cpu-time`'s process clock), and the threads
//! that ran in it (threads of this process whose CPU time grew, from `/proc/self/task`).

#![allow(missing_docs)]

use std::collections::HashMap;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use bevy::app::ScheduleRunnerPlugin;
use bevy::camera::RenderTarget;
use bevy::prelude::*;
use bevy::render::render_resource::{TextureFormat, TextureUsages};
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};
use bevy::window::ExitCondition;
use bevy::winit::WinitPlugin;
use cpu_time::ProcessTime;
use inbetween::capture::{CapturePlugin, PipelinesReady, READY_FRAMES};
use inbetween::document_session::read_document;
use inbetween::export::frames::DocumentFrames;
use inbetween::export::job::{ExportFormat, ExportRequest, OutputSize};
use inbetween_export::{
    Background, ExportError, FrameScene, FrameSink, Looping, Rasterizer, RenderOptions, RgbaFrame,
    SequenceInfo, export_threaded,
};
use inbetween_keyframes::{KeyframeClock, KeyframeSettings};
use inbetween_scene::SceneFile;
use inbetween_shapes::DepthSpan;

const REPEATS: usize = 3;

/// One measured repetition.
#[derive(Clone, Copy, Debug)]
struct Run {
    wall: Duration,
    cpu: Duration,
    threads: usize,
    frames: u32,
}

/// CPU ticks of every live thread of this process, by thread id.
fn thread_ticks() -> HashMap<u32, u64> {
    let mut out = HashMap::new();
    let Ok(dir) = std::fs::read_dir("/proc/self/task") else {
        return out;
    };
    for entry in dir.flatten() {
        let Some(tid) = entry.file_name().to_str().and_then(|s| s.parse().ok()) else {
            continue;
        };
        let Ok(stat) = std::fs::read_to_string(entry.path().join("stat")) else {
            continue;
        };
        // Fields after the command name (which may hold spaces) in parentheses: utime is the
        // 14th field of the line, stime the 15th.
        let Some(rest) = stat.rsplit_once(')').map(|(_, r)| r) else {
            continue;
        };
        let fields: Vec<&str> = rest.split_whitespace().collect();
        let ticks = |i: usize| {
            fields
                .get(i)
                .and_then(|f| f.parse::<u64>().ok())
                .unwrap_or(0)
        };
        out.insert(tid, ticks(11) + ticks(12));
    }
    out
}

/// Runs `f` (which renders `frames` frames) and measures it.
fn measure(frames: u32, f: &mut dyn FnMut()) -> Run {
    let before = thread_ticks();
    let cpu = ProcessTime::now();
    let start = Instant::now();
    f();
    let wall = start.elapsed();
    let cpu = cpu.elapsed();
    let after = thread_ticks();
    let threads = after
        .iter()
        .filter(|(tid, t)| before.get(tid).is_none_or(|b| *t > b))
        .count();
    Run {
        wall,
        cpu,
        threads,
        frames,
    }
}

/// The best of `repeats` runs (by wall time).
fn best(repeats: usize, frames: u32, mut f: impl FnMut()) -> Run {
    (0..repeats)
        .map(|_| measure(frames, &mut f))
        .min_by_key(|r| r.wall)
        .expect("at least one repetition")
}

fn row(name: &str, target: &str, run: Run) {
    let per_frame = run.wall.as_secs_f64() / f64::from(run.frames);
    let cpu_per_frame = run.cpu.as_secs_f64() / f64::from(run.frames);
    println!(
        "| {name} | {:.1} | {:.2} ms | {:.2} ms | {} | {target} |",
        1.0 / per_frame,
        per_frame * 1e3,
        cpu_per_frame * 1e3,
        run.threads,
    );
}

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/examples")
        .join(format!("{name}.inb.ron"))
}

/// 1,000 shapes scattered over a 1920 x 1080 page, each moving and turning over 48 frames: a
/// mix of ellipses and quads of 10 to 80 units, at 7 depths, every fourth translucent.
fn thousand_shapes() -> SceneFile {
    use inbetween_scene::schema::*;
    let mut state = 0x2545_f491_u32;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        state as f32 / u32::MAX as f32
    };
    let mut doc = SceneFile {
        page_size: [1920.0, 1080.0],
        page_color: inbetween_scene::PAGE_WHITE,
        fps: 24,
        frames: 48,
        ..SceneFile::default()
    };
    for i in 0..1000u64 {
        let id = i + 1;
        let pos = [next() * 1920.0 - 960.0, next() * 1080.0 - 540.0];
        let size = [10.0 + next() * 70.0, 10.0 + next() * 70.0];
        let alpha = if i % 4 == 0 { 0.5 } else { 1.0 };
        let fill = [next(), next(), next(), alpha];
        let (hx, hy) = (size[0] * 0.5, size[1] * 0.5);
        let geometry = if i % 2 == 0 {
            Geometry::Ellipse {
                center: [0.0, 0.0],
                radii: [hx, hy],
            }
        } else {
            Geometry::Quad {
                vertices: [[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]],
            }
        };
        let angle = next() * 3.0;
        doc.shapes.push(ShapeRecord {
            id,
            name: format!("shape {id}"),
            parent: None,
            joint: None,
            transform: TransformRecord {
                translation: pos,
                z: (i % 7) as f32,
                rotation: angle,
                scale: [1.0, 1.0],
            },
            geometry,
            fill,
            images: Vec::new(),
        });
        doc.tracks.push(TrackRecord::Translation {
            shape: id,
            path: PathKind::Linear,
            timing: TimingMode::ByKeyTimes,
            keys: vec![
                Key::linear(0, pos),
                Key::linear(47, [pos[0] + 40.0, pos[1] - 20.0]),
            ],
            handles: Vec::new(),
            continuity: Vec::new(),
        });
        doc.tracks.push(TrackRecord::keyed(
            Channel::Rotation,
            id,
            KeyList::Scalar(vec![Key::linear(0, angle), Key::linear(47, angle + 1.0)]),
        ));
    }
    doc
}

fn request(output: PathBuf, format: ExportFormat, width: u32, height: u32) -> ExportRequest {
    ExportRequest {
        output,
        format,
        frames: None,
        fps: None,
        size: OutputSize::Pixels(width, height),
        background: Background::Page,
        looping: Looping::Forever,
        threads: Some(1),
    }
}

/// Runs an export end to end, as `inbetween export` does (the document already read).
fn export(file: &SceneFile, request: &ExportRequest) {
    request
        .run(
            file,
            Color::WHITE,
            &Default::default(),
            &AtomicBool::new(false),
            |_| {},
        )
        .expect("the bench export runs");
}

/// Bevy's headless page render of a document as a game plays it (`InbetweenPlugins`), with the
/// clock seeked frame by frame and each frame read back from the GPU before the next is asked
/// for.
struct BevyPages {
    app: App,
    target: Handle<Image>,
    slot: Arc<Mutex<Option<Image>>>,
    /// `app.update()` calls that rendering frames took, and the frames (the renders a frame
    /// costs: pipelined rendering hands a frame's pixels back a few updates later).
    updates: (u64, u64),
}

impl BevyPages {
    fn new(file: &SceneFile, size: UVec2) -> Self {
        Self::with_images(file, size, &Default::default())
    }

    /// The pages of `file`, its image parts showing `images` (by path).
    fn with_images(file: &SceneFile, size: UVec2, images: &inbetween::images::Images) -> Self {
        let mut app = App::new();
        app.add_plugins(
            DefaultPlugins
                .set(WindowPlugin {
                    primary_window: None,
                    exit_condition: ExitCondition::DontExit,
                    ..default()
                })
                .disable::<WinitPlugin>(),
        )
        .add_plugins((
            ScheduleRunnerPlugin::run_loop(Duration::ZERO),
            inbetween_scene::InbetweenPlugins,
            CapturePlugin,
        ))
        .insert_resource(KeyframeSettings {
            auto_advance: false,
            ..default()
        })
        .insert_resource(ClearColor(Color::WHITE));
        app.finish();
        app.cleanup();
        let mut target =
            Image::new_target_texture(size.x, size.y, TextureFormat::Rgba8UnormSrgb, None);
        target.texture_descriptor.usage |= TextureUsages::COPY_SRC;
        let target = app.world_mut().resource_mut::<Assets<Image>>().add(target);
        let page = Vec2::from_array(file.page_size);
        let scale = (page / size.as_vec2()).max_element();
        let zs = || file.shapes.iter().map(|s| s.transform.z);
        let (near, far) = DepthSpan::of([
            zs().filter(|z| *z < 0.0).sum::<f32>(),
            zs().filter(|z| *z > 0.0).sum::<f32>(),
        ])
        .clip_planes(0.0);
        app.world_mut().spawn((
            Camera2d,
            RenderTarget::Image(target.clone().into()),
            Projection::Orthographic(OrthographicProjection {
                near,
                far,
                scale,
                ..OrthographicProjection::default_2d()
            }),
        ));
        let spawned =
            inbetween_scene::spawn_scene(app.world_mut(), file, None).expect("the document spawns");
        for s in file.shapes.iter().filter(|s| !s.images.is_empty()) {
            let textures: Vec<Option<inbetween_shapes::PartTexture>> = s
                .images
                .iter()
                .map(|i| {
                    let image = inbetween::images::bevy_image(images.get(&i.path)?);
                    let image = app.world_mut().resource_mut::<Assets<Image>>().add(image);
                    Some(inbetween_shapes::PartTexture::whole(image))
                })
                .collect();
            app.world_mut()
                .entity_mut(spawned.shapes[&s.id])
                .insert(inbetween_shapes::PartTextures(textures));
        }
        {
            let mut clock = app.world_mut().resource_mut::<KeyframeClock>();
            clock
                .set_document_timing(file.fps, file.frames)
                .expect("the document's timing");
            clock.pause();
        }
        let mut pages = Self {
            app,
            target,
            slot: Arc::default(),
            updates: (0, 0),
        };
        // Pipelines compile asynchronously: wait until none has been waiting for a while, then
        // take one frame so the first measured frame is a steady one.
        for _ in 0..3000 {
            pages.app.update();
            if pages.app.world().resource::<PipelinesReady>().frames() >= READY_FRAMES {
                break;
            }
        }
        pages.render(0);
        pages.updates = (0, 0);
        pages
    }

    /// Renders document frame `frame` and waits for its pixels.
    fn render(&mut self, frame: u32) -> Image {
        {
            let mut clock = self.app.world_mut().resource_mut::<KeyframeClock>();
            clock.seek_frame(frame);
            clock.request_resample();
        }
        let slot = self.slot.clone();
        self.app
            .world_mut()
            .spawn(Screenshot::image(self.target.clone()))
            .observe(move |captured: On<ScreenshotCaptured>| {
                if let Ok(mut s) = slot.lock() {
                    *s = Some(captured.image.clone());
                }
            });
        for _ in 0..100 {
            self.app.update();
            self.updates.0 += 1;
            if let Some(image) = self.slot.lock().ok().and_then(|mut s| s.take()) {
                self.updates.1 += 1;
                return image;
            }
        }
        panic!("no frame came back from the GPU in 100 updates");
    }
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let repeats = if quick { 1 } else { REPEATS };
    let dir = tempfile::tempdir().expect("a temporary folder");
    let walk = read_document(&example("walk_cycle")).expect("the walk cycle reads");
    let n = walk.frames;
    println!(
        "walk_cycle: {n} frames at 512x512; 1,000 shapes: 48 frames at 1920x1080; best of {repeats}"
    );
    println!();
    println!("| case | frames/s | wall per frame | CPU per frame | threads | target |");
    println!("| --- | --- | --- | --- | --- | --- |");
    if std::env::args().any(|a| a == "--cutout") {
        // Only the cut-out character's rows, best of more repetitions (the VM is noisy).
        cutout(&dir, 4 * REPEATS, true);
        return;
    }

    // The walk cycle through DocumentFrames: sampling, then rasterising the sampled scenes.
    let mut source = DocumentFrames::new(&walk, Color::WHITE, false).expect("frames");
    source.fit_view(512, 512);
    let mut scenes: Vec<FrameScene> = Vec::new();
    let run = best(repeats, n, || {
        scenes = (0..n).map(|f| source.scene_at(f64::from(f))).collect();
    });
    row("walk_cycle: sample (keyframes, IK, transforms)", "-", run);
    let mut rasterizer = Rasterizer::new(RenderOptions::new(512, 512)).expect("size");
    let mut frame = RgbaFrame::new(512, 512);
    let run = best(repeats, n * 10, || {
        for _ in 0..10 {
            for scene in &scenes {
                rasterizer.render_into(scene, &mut frame).expect("renders");
                black_box(frame.as_bytes()[0]);
            }
        }
    });
    row("walk_cycle 512x512: rasterise alone", ">= 300", run);
    let seq = request(dir.path().join("walk"), ExportFormat::PngSequence, 512, 512);
    let run = best(repeats, n, || export(&walk, &seq));
    row("walk_cycle 512x512: PNG sequence end to end", ">= 60", run);
    let gif = request(dir.path().join("walk.gif"), ExportFormat::Gif, 512, 512);
    let run = best(repeats, n, || export(&walk, &gif));
    row("walk_cycle 512x512: GIF end to end", ">= 30", run);

    // The reference: Bevy's render of the same frames.
    let started = Instant::now();
    let mut pages = BevyPages::new(&walk, UVec2::new(512, 512));
    let startup = started.elapsed();
    let run = best(repeats, n, || {
        for f in 0..n {
            black_box(pages.render(f).data.as_ref().map(Vec::len));
        }
    });
    row(
        "walk_cycle 512x512: Bevy headless render + read back (reference)",
        "-",
        run,
    );
    println!(
        "| (Bevy: {:.2} `app.update()` renders per frame until its pixels are back) | | | | | |",
        pages.updates.0 as f64 / pages.updates.1.max(1) as f64
    );
    println!(
        "| (Bevy app start-up until its pipelines are ready: {:.2} s, once) | | | | | |",
        startup.as_secs_f64()
    );
    drop(pages);

    // 1,000 shapes at 1920x1080.
    let many = thousand_shapes();
    let mut source = DocumentFrames::new(&many, Color::WHITE, false).expect("frames");
    source.fit_view(1920, 1080);
    let count = many.frames.min(if quick { 12 } else { 48 });
    let scenes: Vec<FrameScene> = (0..count).map(|f| source.scene_at(f64::from(f))).collect();
    let mut rasterizer = Rasterizer::new(RenderOptions::new(1920, 1080)).expect("size");
    let mut frame = RgbaFrame::new(1920, 1080);
    let run = best(repeats, count, || {
        for scene in &scenes {
            rasterizer.render_into(scene, &mut frame).expect("renders");
            black_box(frame.as_bytes()[0]);
        }
    });
    row("1,000 shapes 1920x1080: rasterise alone", "-", run);
    let mut big = request(
        dir.path().join("many"),
        ExportFormat::PngSequence,
        1920,
        1080,
    );
    big.frames = Some((0, count - 1));
    let run = best(repeats, count, || export(&many, &big));
    row(
        "1,000 shapes 1920x1080: PNG sequence end to end",
        ">= 10",
        run,
    );
    cutout(&dir, repeats, quick);
}

/// A sink that drops the frames: the rasteriser's and the threads' cost alone.
struct Discard;

impl FrameSink for Discard {
    fn begin(&mut self, _info: &SequenceInfo) -> Result<(), ExportError> {
        Ok(())
    }
    fn push_frame(&mut self, frame: &RgbaFrame) -> Result<(), ExportError> {
        black_box(frame.as_bytes()[0]);
        Ok(())
    }
    fn finish(&mut self) -> Result<(), ExportError> {
        Ok(())
    }
}

/// The bundled cut-out character at 1920x1080: textured against flat fills, on 1, 2 and every
/// core, and against Bevy's render of the same frames with the same textures.
fn cutout(dir: &tempfile::TempDir, repeats: usize, quick: bool) {
    let path = example("cutout/pip");
    let pip = read_document(&path).expect("the cut-out character reads");
    let (images, problems) =
        inbetween::images::read_file_images(&pip, &inbetween::images::document_folder(&path));
    assert!(problems.is_empty(), "{problems:?}");
    let mut flat = pip.clone();
    flat.shapes.iter_mut().for_each(|s| s.images.clear());
    let n = pip.frames;
    let options = RenderOptions::new(1920, 1080);
    let scenes_of = |file: &SceneFile| -> Vec<FrameScene> {
        let mut source = DocumentFrames::new(file, Color::WHITE, false)
            .expect("frames")
            .with_images(images.clone());
        source.fit_view(1920, 1080);
        (0..n).map(|f| source.scene_at(f64::from(f))).collect()
    };
    let (textured, flat_scenes) = (scenes_of(&pip), scenes_of(&flat));
    let all = std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get);
    let mut threads = vec![1, 2];
    if all > 2 {
        threads.push(all);
    }
    // The repetitions of the textured rows take turns between thread counts, so the VM's drift
    // weighs on each count alike; each row is its best repetition.
    let rasterise = |scenes: &[FrameScene], t: usize| {
        measure(n, &mut || {
            export_threaded(
                &options,
                pip.fps,
                n,
                |i| scenes[i as usize].clone(),
                Discard,
                &AtomicBool::new(false),
                |_| {},
                t,
            )
            .expect("renders");
        })
    };
    let mut bests: Vec<Option<Run>> = vec![None; threads.len()];
    for _ in 0..repeats {
        for (k, &t) in threads.iter().enumerate() {
            let run = rasterise(&textured, t);
            if bests[k].as_ref().is_none_or(|b| run.wall < b.wall) {
                bests[k] = Some(run);
            }
        }
    }
    for (k, &t) in threads.iter().enumerate() {
        if let Some(run) = bests[k] {
            let target = if t == 1 { ">= 60" } else { "-" };
            row(
                &format!("pip 1920x1080, image parts: rasterise on {t} thread(s)"),
                target,
                run,
            );
        }
    }
    if let Some(run) = (0..repeats)
        .map(|_| rasterise(&flat_scenes, 1))
        .min_by_key(|r| r.wall)
    {
        row(
            "pip 1920x1080, flat fills: rasterise on 1 thread(s)",
            "-",
            run,
        );
    }
    let mut seq = request(
        dir.path().join("pip"),
        ExportFormat::PngSequence,
        1920,
        1080,
    );
    for t in threads {
        seq.threads = Some(t);
        let run = best(repeats, n, || {
            seq.run(&pip, Color::WHITE, &images, &AtomicBool::new(false), |_| {})
                .expect("exports");
        });
        row(
            &format!("pip 1920x1080: PNG sequence end to end, {t} thread(s)"),
            "-",
            run,
        );
    }
    if quick {
        return;
    }
    let mut pages = BevyPages::with_images(&pip, UVec2::new(1920, 1080), &images);
    let run = best(repeats, n, || {
        for f in 0..n {
            black_box(pages.render(f).data.as_ref().map(Vec::len));
        }
    });
    row(
        "pip 1920x1080: Bevy headless render + read back (reference)",
        "-",
        run,
    );
    println!(
        "| (Bevy: {:.2} `app.update()` renders per frame until its pixels are back) | | | | | |",
        pages.updates.0 as f64 / pages.updates.1.max(1) as f64
    );
}
