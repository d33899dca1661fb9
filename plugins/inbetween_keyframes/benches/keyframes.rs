//! CPU per frame of our keyframe tracks against bevy_animation, same animation, same run.
//!
//! Each of N shapes gets translation, rotation and scale channels of 30 keys (frames 0, 4, .., 116 at 60 fps,
//! linear, different values per shape). Ours: `TranslationTrack` + `RotationTrack` + `ScaleTrack` components and
//! `KeyframePlugin`, sampling at the exact (sub-frame) playhead. bevy_animation: one `AnimationClip` holding
//! `UnevenSampleAutoCurve` translation (Vec3), rotation (Quat) and scale (Vec3) curves for every target, played
//! by one `AnimationPlayer` on a root entity, the shapes its children with `AnimationTargetId` + `AnimatedBy`
//! (bevy's skinned-mesh setup, its fastest path). Both apps: `MinimalPlugins` (bevy built without
//! `multi_threaded`, so every system runs on one core), time advanced by `TimeUpdateStrategy::ManualDuration`
//! of 1/60 s; one iteration is one `app.update()`. No transform propagation in the main groups (both write local
//! `Transform` only); the `propagate` group adds `TransformPlugin` to both. Times are the thread's CPU time
//! (`cpu_time::ThreadTime`), not wall time.

use std::time::Duration;

use bevy::animation::{AnimatedBy, AnimationTargetId, animated_field};
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use inbetween_keyframes::prelude::*;

const KEYS: u32 = 30;
const KEY_SPACING: u32 = 4;
const FPS: u32 = 60;

/// Deterministic per-shape values (splitmix-ish hash to [-1, 1]).
fn h(i: u64, k: u64, c: u64) -> f32 {
    let mut x = i
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add(k.wrapping_mul(0xBF58_476D_1CE4_E5B9))
        .wrapping_add(c.wrapping_mul(0x94D0_49BB_1331_11EB));
    x ^= x >> 31;
    x = x.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    x ^= x >> 29;
    (x >> 40) as f32 / (1u64 << 23) as f32 - 1.0
}

struct Anim {
    translation: Vec<Vec2>,
    rotation: Vec<f32>,
    scale: Vec<Vec2>,
}

fn anim(i: usize) -> Anim {
    let i = i as u64;
    let k = 0..KEYS as u64;
    Anim {
        translation: k
            .clone()
            .map(|k| Vec2::new(h(i, k, 0), h(i, k, 1)) * 500.0)
            .collect(),
        rotation: k.clone().map(|k| h(i, k, 2) * 6.0).collect(),
        scale: k
            .map(|k| Vec2::new(1.0 + 0.5 * h(i, k, 3), 1.0 + 0.5 * h(i, k, 4)))
            .collect(),
    }
}

fn frame(k: usize) -> u32 {
    k as u32 * KEY_SPACING
}

fn base_app(propagate: bool) -> App {
    let mut app = App::new();
    app.add_plugins(MinimalPlugins)
        .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
            1.0 / FPS as f64,
        )));
    if propagate {
        app.add_plugins(TransformPlugin);
    }
    app
}

fn ours(n: usize, propagate: bool) -> App {
    let mut app = base_app(propagate);
    app.add_plugins(KeyframePlugin);
    app.world_mut().resource_mut::<KeyframeSettings>().subframe = true;
    let mut clock = KeyframeClock::new(
        FPS,
        FrameRange::new(0, frame(KEYS as usize - 1)).expect("range"),
        LoopMode::Loop,
    )
    .expect("fps");
    clock.play();
    app.insert_resource(clock);
    let world = app.world_mut();
    let batch: Vec<_> = (0..n)
        .map(|i| {
            let a = anim(i);
            let tr = TranslationTrack::from_positions(
                a.translation
                    .iter()
                    .enumerate()
                    .map(|(k, &p)| (frame(k), p, Timing::Linear)),
            )
            .expect("finite");
            let rot = RotationTrack(
                Track::from_keys(
                    a.rotation
                        .iter()
                        .enumerate()
                        .map(|(k, &r)| Key::linear(frame(k), r)),
                )
                .expect("finite"),
            );
            let sc = ScaleTrack(
                Track::from_keys(
                    a.scale
                        .iter()
                        .enumerate()
                        .map(|(k, &s)| Key::linear(frame(k), s)),
                )
                .expect("finite"),
            );
            (Transform::default(), tr, rot, sc)
        })
        .collect();
    world.spawn_batch(batch);
    app
}

fn bevy_anim(n: usize, propagate: bool) -> App {
    let mut app = base_app(propagate);
    app.add_plugins((
        bevy::asset::AssetPlugin::default(),
        bevy::animation::AnimationPlugin,
    ));
    let times: Vec<f32> = (0..KEYS as usize)
        .map(|k| frame(k) as f32 / FPS as f32)
        .collect();
    let mut clip = AnimationClip::default();
    let mut targets = Vec::with_capacity(n);
    for i in 0..n {
        let a = anim(i);
        let id = AnimationTargetId::from_name(&Name::new(format!("shape{i}")));
        clip.add_curve_to_target(
            id,
            AnimatableCurve::new(
                animated_field!(Transform::translation),
                UnevenSampleAutoCurve::new(
                    times
                        .iter()
                        .copied()
                        .zip(a.translation.iter().map(|p| p.extend(0.0))),
                )
                .expect("curve"),
            ),
        );
        clip.add_curve_to_target(
            id,
            AnimatableCurve::new(
                animated_field!(Transform::rotation),
                UnevenSampleAutoCurve::new(
                    times
                        .iter()
                        .copied()
                        .zip(a.rotation.iter().map(|&r| Quat::from_rotation_z(r))),
                )
                .expect("curve"),
            ),
        );
        clip.add_curve_to_target(
            id,
            AnimatableCurve::new(
                animated_field!(Transform::scale),
                UnevenSampleAutoCurve::new(
                    times
                        .iter()
                        .copied()
                        .zip(a.scale.iter().map(|s| s.extend(1.0))),
                )
                .expect("curve"),
            ),
        );
        targets.push(id);
    }
    let world = app.world_mut();
    let clip = world.resource_mut::<Assets<AnimationClip>>().add(clip);
    let (graph, index) = AnimationGraph::from_clip(clip);
    let graph = world.resource_mut::<Assets<AnimationGraph>>().add(graph);
    let mut player = AnimationPlayer::default();
    player.play(index).repeat();
    let root = world
        .spawn((Transform::default(), player, AnimationGraphHandle(graph)))
        .id();
    let batch: Vec<_> = targets
        .into_iter()
        .map(|id| (Transform::default(), id, AnimatedBy(root), ChildOf(root)))
        .collect();
    world.spawn_batch(batch);
    app
}

/// Times `app.update()` in CPU time of this thread (bevy is built without `multi_threaded`, so every system runs
/// here): on a shared machine, wall time would also count the time spent waiting for a core.
fn cpu(b: &mut criterion::Bencher, app: &mut App) {
    b.iter_custom(|iters| {
        let start = cpu_time::ThreadTime::now();
        for _ in 0..iters {
            app.update();
        }
        start.elapsed()
    })
}

fn warm(mut app: App) -> App {
    for _ in 0..5 {
        app.update();
    }
    app
}

fn print_memory() {
    use std::mem::size_of;
    let tr =
        TranslationTrack::from_positions((0..KEYS).map(|k| (k * 4, Vec2::ONE, Timing::Linear)))
            .expect("finite");
    let rot = Track::from_keys((0..KEYS).map(|k| Key::linear(k * 4, 1.0f32))).expect("finite");
    let sc = Track::from_keys((0..KEYS).map(|k| Key::linear(k * 4, Vec2::ONE))).expect("finite");
    println!(
        "memory: size_of Timing {} B, Key<f32> {} B, Key<Vec2> {} B, Key<PathKey> (translation) {} B",
        size_of::<Timing>(),
        size_of::<Key<f32>>(),
        size_of::<Key<Vec2>>(),
        size_of::<Key<PathKey>>()
    );
    println!(
        "memory: 30-key tracks heap: translation {} B, rotation {} B, scale {} B; components: TranslationTrack {} B, RotationTrack {} B, ScaleTrack {} B",
        tr.heap_bytes(),
        rot.heap_bytes(),
        sc.heap_bytes(),
        size_of::<TranslationTrack>(),
        size_of::<RotationTrack>(),
        size_of::<ScaleTrack>()
    );
    println!(
        "memory: bevy_animation UnevenSampleAutoCurve samples: Vec3 {} B + f32 time {} B per key; Quat {} B + {} B",
        size_of::<Vec3>(),
        size_of::<f32>(),
        size_of::<Quat>(),
        size_of::<f32>()
    );
}

/// Sanity: both apps move their shapes.
fn check(n: usize) {
    let mut a = warm(ours(n, false));
    let mut q = a.world_mut().query::<&Transform>();
    let moved = q
        .iter(a.world())
        .filter(|t| t.translation != Vec3::ZERO)
        .count();
    let mut b = warm(bevy_anim(n, false));
    let mut q = b
        .world_mut()
        .query_filtered::<&Transform, With<AnimatedBy>>();
    let moved_b = q
        .iter(b.world())
        .filter(|t| t.translation != Vec3::ZERO)
        .count();
    println!("check: {n} shapes, ours moved {moved}, bevy_animation moved {moved_b}");
    assert_eq!(moved, n);
    assert_eq!(moved_b, n);
}

fn bench(c: &mut Criterion) {
    print_memory();
    check(1000);
    let sizes: Vec<usize> = std::env::var("KF_SIZES")
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![1_000, 10_000, 50_000, 100_000]);
    let mut group = c.benchmark_group("frame");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    if std::env::var("KF_FRAMES").is_ok() {
        let mut app = warm(ours(sizes[0], false));
        for _ in 0..3 {
            let mut v = vec![];
            for _ in 0..8 {
                let t = cpu_time::ThreadTime::now();
                app.update();
                v.push(t.elapsed().as_secs_f64() * 1e3);
            }
            println!("frames ms: {v:.2?}");
        }
        return;
    }
    for &n in &sizes {
        let mut app = warm(ours(n, false));
        group.bench_with_input(BenchmarkId::new("keyframes", n), &n, |b, _| {
            cpu(b, &mut app)
        });
        drop(app);
        let mut app = warm(bevy_anim(n, false));
        group.bench_with_input(BenchmarkId::new("bevy_animation", n), &n, |b, _| {
            cpu(b, &mut app)
        });
    }
    group.finish();

    let mut group = c.benchmark_group("propagate");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    let n = 10_000;
    let mut app = warm(ours(n, true));
    group.bench_with_input(BenchmarkId::new("keyframes", n), &n, |b, _| {
        cpu(b, &mut app)
    });
    drop(app);
    let mut app = warm(bevy_anim(n, true));
    group.bench_with_input(BenchmarkId::new("bevy_animation", n), &n, |b, _| {
        cpu(b, &mut app)
    });
    group.finish();

    // An empty app, to subtract the fixed cost of an update.
    let mut group = c.benchmark_group("baseline");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(2));
    let mut app = warm(base_app(false));
    group.bench_function("empty_update", |b| cpu(b, &mut app));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
