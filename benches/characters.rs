//! A game's CPU time per frame for 1,000 cut-out characters of 20 image parts each: keyframe
//! sampling (rotation walks, a bob, image swaps, draw-order keys), IK and transform propagation,
//! as `InbetweenPlugins` runs them, without a renderer (`KeyframePlugin`, `IkPlugin` and Bevy's
//! `TransformPlugin` on `MinimalPlugins`, the way export samples a document).
//!
//! The character is the bundled Pip (13 parts, the ground among them) with 7 more parts hanging
//! from its torso (7 keyed image swaps on top of Pip's 2), spawned 1,000 times with `inbetween_scene::spawn_scene`
//! under a root each; the clock advances 1/60 s a frame, every character at the same frame.
//! `cargo bench --bench characters`; each row is one `App::update`.

use std::time::Duration;

use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use criterion::{Criterion, criterion_group, criterion_main};
use inbetween_curves::ChannelSpec;
use inbetween_keyframes::player::{ClipEvent, ClipPlayer};
use inbetween_keyframes::{ImageSpec, KeyframeClock, KeyframePlugin, KeyframeSettings};
use inbetween_scene::schema::*;

fn character() -> SceneFile {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/examples/cutout/pip.inb.ron");
    let mut doc = inbetween::document_session::read_document(&path).expect("Pip reads");
    let images = doc
        .shapes
        .iter()
        .find(|s| s.name == "mouth")
        .map(|s| s.images.clone())
        .expect("a mouth");
    for i in 0..7u64 {
        let id = 100 + i;
        doc.shapes.push(ShapeRecord {
            id,
            name: format!("patch {i}"),
            parent: Some(2),
            joint: Some(JointRecord::Revolute { limits: None }),
            transform: TransformRecord {
                translation: [i as f32 * 4.0 - 12.0, 60.0],
                z: 0.2,
                ..TransformRecord::default()
            },
            geometry: Geometry::Quad {
                vertices: [[-6.0, -3.0], [6.0, -3.0], [6.0, 3.0], [-6.0, 3.0]],
            },
            fill: [1.0; 4],
            images: images.clone(),
        });
        doc.tracks.push(TrackRecord::keyed(
            ImageSpec::CHANNEL,
            id,
            KeyList::Scalar(vec![
                Key::linear(0, 0.0),
                Key::linear(4 + i as u32, 1.0),
                Key::linear(12 + i as u32, 0.0),
            ]),
        ));
    }
    assert_eq!(doc.shapes.len(), 20);
    doc
}

/// A game without a renderer, as export samples a document: sampling, IK and propagation,
/// 60 updates a second.
fn headless() -> App {
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        bevy::transform::TransformPlugin,
        KeyframePlugin,
        inbetween_ik::IkPlugin,
    ))
    .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
        1.0 / 60.0,
    )));
    app
}

fn game(characters: usize) -> App {
    let mut app = headless();
    app.insert_resource(KeyframeSettings {
        subframe: true,
        ..default()
    });
    app.finish();
    app.cleanup();
    let doc = character();
    for _ in 0..characters {
        let root = app.world_mut().spawn(Transform::default()).id();
        inbetween_scene::spawn_scene(app.world_mut(), &doc, Some(root)).expect("spawns");
    }
    {
        let mut clock = app.world_mut().resource_mut::<KeyframeClock>();
        clock
            .set_document_timing(doc.fps, doc.frames)
            .expect("timing");
        clock.play();
    }
    // The clock plays: poses and shown images change from frame to frame.
    let pose = |app: &mut App| {
        let world = app.world_mut();
        let mut q = world.query::<(&GlobalTransform, Option<&inbetween_shapes::ShownImage>)>();
        q.iter(world)
            .map(|(g, s)| (g.translation().x + g.translation().y, s.map_or(0, |s| s.0)))
            .fold((0.0, 0), |(a, b), (x, s)| (a + x, b + s))
    };
    app.update();
    let first = pose(&mut app);
    for _ in 0..10 {
        app.update();
    }
    let later = pose(&mut app);
    assert!(
        first.0 != later.0 && first.1 != later.1,
        "{first:?} {later:?}"
    );
    app
}

/// A root at `at` with `doc` spawned under it (its clips from the shared `library`), walking.
fn walker(
    world: &mut World,
    doc: &SceneFile,
    library: &std::sync::Arc<inbetween_keyframes::player::ClipLibrary>,
    at: Transform,
) -> Entity {
    let root = world.spawn((at, Visibility::default())).id();
    inbetween_scene::spawn_scene_sharing(
        &mut world.commands(),
        doc,
        Some(root),
        Some(library.clone()),
    )
    .expect("spawns");
    world.flush();
    world.entity_mut(root).insert(ClipPlayer::playing("walk"));
    root
}

/// Counts the clip events observers receive.
#[derive(Resource, Default)]
struct Fired(u64);

/// Cross-fades every character between walk and idle every second, over a second (so each is
/// always in a mix of two clips).
fn alternate(time: Res<Time>, mut last: Local<f64>, mut players: Query<&mut ClipPlayer>) {
    let now = time.elapsed_secs_f64();
    if now - *last < 1.0 {
        return;
    }
    *last = now;
    for mut player in &mut players {
        let next = if player.current(0) == Some("walk") {
            "idle"
        } else {
            "walk"
        };
        player.crossfade(next, 1.0);
    }
}

/// `characters` characters played by a `ClipPlayer` each, cross-fading between walk and idle
/// every second; with `events`, walk and idle carry four event keys a second each and an
/// observer counts them.
fn players(characters: usize, events: bool) -> App {
    let mut app = headless();
    app.init_resource::<Fired>()
        .add_systems(Update, alternate)
        .add_observer(|_: On<ClipEvent>, mut fired: ResMut<Fired>| fired.0 += 1);
    app.finish();
    app.cleanup();
    let mut doc = character();
    let four = |frames: u32| {
        (0..frames)
            .step_by(6)
            .map(|f| EventKey::new(f, "tick"))
            .collect()
    };
    doc.clip.events = if events { four(doc.frames) } else { Vec::new() };
    for clip in &mut doc.clips {
        clip.events = if events {
            four(clip.frames)
        } else {
            Vec::new()
        };
    }
    // One library of clips for every character, as a game's scene asset shares it.
    let library = std::sync::Arc::new(inbetween_scene::clips::clip_library(&doc));
    for _ in 0..characters {
        walker(app.world_mut(), &doc, &library, Transform::default());
    }
    // The players play: poses change, and the mixes and events happen.
    let pose = |app: &mut App| {
        let world = app.world_mut();
        let mut q = world.query::<&GlobalTransform>();
        q.iter(world)
            .map(|g| g.translation().x + g.translation().y)
            .sum::<f32>()
    };
    app.update();
    let first = pose(&mut app);
    for _ in 0..90 {
        app.update();
    }
    assert_ne!(first, pose(&mut app));
    let mixing = {
        let world = app.world_mut();
        let mut q = world.query::<&ClipPlayer>();
        q.iter(world).filter(|p| p.is_mixing(0)).count()
    };
    assert_eq!(mixing, characters, "every character is in a cross-fade");
    let fired = app.world().resource::<Fired>().0;
    assert_eq!(fired > 0, events, "{fired} events");
    app
}

/// `characters` characters of a game with the shapes' own drawing (`ShapesPlugin`: meshes,
/// materials, draw order) on Bevy's default plugins, one clip player each walking; `batched`:
/// every root `DrawBatched`. Without `render`, no GPU (the render world's work is not in it);
/// with it, a renderer (Mesa's lavapipe where there is no GPU: its drawing is CPU time too)
/// drawing every frame into a 64 x 64 image, not pipelined, so one update is the whole frame:
/// the main world's, the render world's (extract, queue, sort, prepare) and the draw calls'.
fn drawn(characters: usize, batched: bool, render: bool) -> App {
    use bevy::render::RenderPlugin;
    use bevy::render::settings::WgpuSettings;
    let mut app = App::new();
    let wgpu = if render {
        WgpuSettings::default()
    } else {
        WgpuSettings {
            backends: None,
            ..default()
        }
    };
    app.add_plugins(
        DefaultPlugins
            .set(RenderPlugin {
                render_creation: wgpu.into(),
                ..default()
            })
            .disable::<bevy::render::pipelined_rendering::PipelinedRenderingPlugin>()
            .set(WindowPlugin {
                primary_window: None,
                exit_condition: bevy::window::ExitCondition::DontExit,
                ..default()
            })
            .disable::<bevy::winit::WinitPlugin>()
            .disable::<bevy::log::LogPlugin>(),
    )
    .add_plugins((
        inbetween_shapes::ShapesPlugin,
        KeyframePlugin,
        inbetween_ik::IkPlugin,
    ))
    .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
        1.0 / 60.0,
    )));
    app.finish();
    app.cleanup();
    if render {
        use bevy::render::render_resource::TextureFormat;
        let target = Image::new_target_texture(64, 64, TextureFormat::Rgba8UnormSrgb, None);
        let handle = app.world_mut().resource_mut::<Assets<Image>>().add(target);
        app.world_mut().spawn((
            Camera2d,
            bevy::camera::RenderTarget::Image(handle.into()),
            Projection::Orthographic(OrthographicProjection {
                scale: 40.0,
                ..OrthographicProjection::default_2d()
            }),
            Transform::from_xyz(1000.0, 1000.0, 0.0),
        ));
    }
    let doc = character();
    let library = std::sync::Arc::new(inbetween_scene::clips::clip_library(&doc));
    for i in 0..characters {
        let at = Transform::from_xyz((i % 40) as f32 * 50.0, (i / 40) as f32 * 80.0, 0.0);
        let root = walker(app.world_mut(), &doc, &library, at);
        if batched {
            app.world_mut()
                .entity_mut(root)
                .insert(inbetween_shapes::DrawBatched);
        }
    }
    // With a renderer, until its pipelines are compiled and every frame draws.
    for _ in 0..if render { 120 } else { 3 } {
        app.update();
    }
    let world = app.world_mut();
    let batches = world
        .query::<&inbetween_shapes::BatchMesh>()
        .iter(world)
        .count();
    let own = world
        .query_filtered::<(), (With<inbetween_shapes::ShapeId>, With<Mesh2d>)>()
        .iter(world)
        .count();
    if batched {
        assert_eq!((batches, own), (characters, 0), "a batch a character");
    } else {
        assert_eq!((batches, own), (0, characters * 20), "a mesh a part");
    }
    app
}

fn bench(c: &mut Criterion) {
    // Only when asked (`-- drawn`, `-- rendered`): each sets up a whole game, the second a
    // renderer whose first frames compile its pipelines.
    let asked = |group: &str| std::env::args().any(|a| a == group);
    if asked("drawn") || asked("rendered") {
        for render in [false, true]
            .into_iter()
            .filter(|r| asked(["drawn", "rendered"][*r as usize]))
        {
            let mut group = timed(c, if render { "rendered" } else { "drawn" });
            for batched in [false, true] {
                let mut app = drawn(1_000, batched, render);
                let name = if batched {
                    "1000 walking characters, batched, one frame"
                } else {
                    "1000 walking characters, a mesh a part, one frame"
                };
                group.bench_function(name, |b| b.iter(|| app.update()));
            }
            group.finish();
        }
        return;
    }
    let mut group = timed(c, "game");
    for n in [100, 1_000] {
        let mut app = game(n);
        group.bench_function(
            format!("{n} characters of 20 image parts, one frame"),
            |b| b.iter(|| app.update()),
        );
    }
    group.finish();
    let mut group = timed(c, "clips");
    for events in [false, true] {
        let mut app = players(1_000, events);
        let name = if events {
            "1000 characters cross-fading walk and idle, 4 events a second each, one frame"
        } else {
            "1000 characters cross-fading walk and idle, one frame"
        };
        group.bench_function(name, |b| b.iter(|| app.update()));
    }
    group.finish();
}

/// A group of 20 samples, 5 s each after 1 s of warming up: every group of this bench.
fn timed<'a>(
    c: &'a mut Criterion,
    name: &str,
) -> criterion::BenchmarkGroup<'a, criterion::measurement::WallTime> {
    let mut group = c.benchmark_group(name);
    group.sample_size(20);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(5));
    group
}

criterion_group!(benches, bench);
criterion_main!(benches);
