//! Issue 22's reference measure and issue 23's, both sides in one binary, one run.
//!
//! * `characters`: CPU time per frame (wall time of one `App::update`) of 100 and 1,000 cut-out
//!   characters of 20 image parts: ours (`KeyframePlugin` + `IkPlugin`, as the main workspace's
//!   `benches/characters.rs`) against the same scene as Bevy `Sprite`s animated by bevy_animation. No
//!   renderer on either side; `TransformPlugin` on both; the same task pools.
//! * `clips`: issue 23: 1,000 characters cross-fading walk and idle every second over a second,
//!   without and with four events a second per clip: ours (`ClipPlayer`, as `benches/characters.rs`)
//!   against bevy_animation (an `AnimationGraph` of the two clips, `AnimationTransitions`), and
//!   the floor under both: the same characters with every part's `Transform` written by one
//!   trivial system, then propagated.
//!
//! Before timing, each app is checked to move: poses and shown images change between two updates,
//! and one character of each side shows the same pose.
//!
//! `CARGO_TARGET_DIR=$HOME/.cache/inbetween-reference cargo bench --manifest-path benches/reference/Cargo.toml`

use std::time::{Duration, Instant};

use bevy::prelude::App;
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use inbetween_reference_bench::*;

/// Runs `update` once, then 10 more times, and asserts that both sums changed.
fn check_moves(app: &mut App, pose: fn(&mut App) -> (f32, u64), what: &str) {
    app.update();
    let first = pose(app);
    for _ in 0..10 {
        app.update();
    }
    let later = pose(app);
    println!("check: {what}: pose sum {first:?} -> {later:?}");
    assert!(
        first.0 != later.0 && first.1 != later.1,
        "{what} does not move: {first:?} {later:?}"
    );
}

/// One character each side, the same updates: the same pose to within `tolerance`.
fn check_same_pose(doc: &inbetween_scene::SceneFile) {
    let mut a = ours(doc, 1);
    let mut b = reference(doc, 1);
    let mut worst = Difference::default();
    for update in 1..=90 {
        a.update();
        b.update();
        // bevy_animation threads a new graph from the asset's event: its first update may not play.
        if update < 3 {
            continue;
        }
        let d = difference(doc, &mut a, &mut b);
        assert_eq!(d.parts, 20);
        // On whole document frames (every 5th update: 60 fps over 24; the first update's delta is
        // zero) the reference's curves pass through our samples: the poses agree to rounding (f32
        // `angle_between` of two equal rotations reads up to 1e-3). In between, its straight segments
        // cut the eased keys' curves. Image and draw-order keys sit on whole frames, where either
        // side's clock rounding can put a swap an update apart: they are compared off whole frames.
        let frame = a
            .world()
            .resource::<inbetween_keyframes::KeyframeClock>()
            .frame_f64();
        if (frame - frame.round()).abs() < 1e-6 {
            assert!(
                d.distance < 0.05 && d.angle < 2e-3,
                "update {update}: {d:?}"
            );
        } else {
            assert!(d.images == 0 && d.depth < 1e-3, "update {update}: {d:?}");
        }
        worst.distance = worst.distance.max(d.distance);
        worst.angle = worst.angle.max(d.angle);
    }
    println!(
        "check: one character, 90 updates: the reference within {:.3} page units and {:.4} rad of ours, \
         the same images and draw order",
        worst.distance, worst.angle
    );
    assert!(worst.distance < 2.0 && worst.angle < 0.05, "{worst:?}");
}

/// Both sides' `App::update` in turns of `BLOCK` updates (`blocks` turns each, the order swapped every
/// turn, the first `WARM` updates of a turn not counted: the other app has just had the caches), so
/// that a load that comes and goes on the machine (a shared VM's steal time) falls on both alike.
/// Prints the medians and lower deciles of the updates timed, and their ratios.
fn paired(what: &str, mut a: App, mut b: App, blocks: usize) {
    const BLOCK: usize = 25;
    const WARM: usize = 5;
    let turn = |app: &mut App, into: &mut Vec<f64>| {
        for i in 0..BLOCK {
            let start = Instant::now();
            app.update();
            if i >= WARM {
                into.push(start.elapsed().as_secs_f64() * 1e3);
            }
        }
    };
    let (mut ta, mut tb) = (Vec::new(), Vec::new());
    for block in 0..blocks {
        if block % 2 == 0 {
            turn(&mut a, &mut ta);
            turn(&mut b, &mut tb);
        } else {
            turn(&mut b, &mut tb);
            turn(&mut a, &mut ta);
        }
    }
    let quantile = |v: &mut Vec<f64>, q: f64| {
        v.sort_by(f64::total_cmp);
        v[((v.len() - 1) as f64 * q) as usize]
    };
    let (ma, mb) = (quantile(&mut ta, 0.5), quantile(&mut tb, 0.5));
    let (la, lb) = (quantile(&mut ta, 0.1), quantile(&mut tb, 0.1));
    println!(
        "paired: {what}, {} updates each in turns of {BLOCK}: median ours {ma:.3} ms, \
         bevy_animation {mb:.3} ms (x{:.2}); lower decile ours {la:.3} ms, bevy_animation {lb:.3} ms (x{:.2})",
        ta.len(),
        mb / ma,
        lb / la
    );
}

/// One character each side cross-fading walk and idle: the pose the reference blends against ours,
/// over 150 updates (two and a half cross-fades).
fn check_same_mix(doc: &inbetween_scene::SceneFile) {
    let mut a = ours_players(doc, 1, false);
    let mut b = blending(doc, 1, false);
    // `INB_WHOLE_FRAMES` samples ours at whole frames, as `benches/characters.rs` does: not the
    // pose between frames bevy_animation plays, so nothing to hold it to.
    let strict = std::env::var_os("INB_WHOLE_FRAMES").is_none();
    let mut worst = Difference::default();
    let mut switches = 0;
    for update in 1..=150 {
        a.update();
        b.update();
        if update < 3 {
            continue;
        }
        let d = difference(doc, &mut a, &mut b);
        worst.distance = worst.distance.max(d.distance);
        worst.angle = worst.angle.max(d.angle);
        // Image and draw-order keys sit on whole frames: a swap may land an update apart.
        if d.images > 0 || d.depth > 1e-3 {
            let world = a.world_mut();
            let mut q = world.query::<&inbetween_keyframes::player::ClipPlayer>();
            let frame = q.single(world).expect("a player").frame(0).expect("a clip");
            assert!(
                !strict || (frame - frame.round()).abs() < 1e-6,
                "update {update}, frame {frame}: {d:?}"
            );
            switches += 1;
        }
    }
    println!(
        "check: one character cross-fading, 150 updates: the reference within {:.3} page units and \
         {:.4} rad of ours; an image or the draw order an update apart on {switches} updates (on \
         whole frames, where the keys are)",
        worst.distance, worst.angle
    );
    if strict {
        assert!(worst.distance < 2.0 && worst.angle < 0.1, "{worst:?}");
    }
}

fn bench(c: &mut Criterion) {
    let doc = character();
    println!(
        "threads: {} task-pool threads in all (compute {}, async compute {}, IO {})",
        threads(),
        {
            // The pools exist once an app has built its plugins.
            drop(ours(&doc, 0));
            bevy::tasks::ComputeTaskPool::get().thread_num()
        },
        bevy::tasks::AsyncComputeTaskPool::get().thread_num(),
        bevy::tasks::IoTaskPool::get().thread_num()
    );
    check_same_pose(&doc);
    check_same_mix(&doc);
    paired(
        "1000 characters",
        ours(&doc, 1_000),
        reference(&doc, 1_000),
        30,
    );
    // Past the first second, so that every character is in a cross-fade throughout.
    let warm = |mut app: App| {
        for _ in 0..70 {
            app.update();
        }
        app
    };
    paired(
        "1000 characters cross-fading, no events",
        warm(ours_players(&doc, 1_000, false)),
        warm(blending(&doc, 1_000, false)),
        30,
    );

    let mut group = c.benchmark_group("characters");
    group.sample_size(20);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(5));
    for n in [100, 1_000] {
        let mut app = ours(&doc, n);
        check_moves(&mut app, pose_ours, &format!("ours, {n} characters"));
        group.bench_with_input(BenchmarkId::new("ours", n), &n, |b, _| {
            b.iter(|| app.update())
        });
        drop(app);
        let mut app = reference(&doc, n);
        check_moves(
            &mut app,
            pose_reference,
            &format!("bevy_animation, {n} characters"),
        );
        group.bench_with_input(BenchmarkId::new("bevy_animation", n), &n, |b, _| {
            b.iter(|| app.update())
        });
    }
    group.finish();

    // Issue 23: 1,000 characters cross-fading walk and idle every second, without and with four
    // events a second per clip; ours and bevy_animation turn about.
    let mut group = c.benchmark_group("clips");
    group.sample_size(20);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(5));
    let n = 1_000;
    for events in [false, true] {
        let label = if events { "with events" } else { "no events" };
        let mut app = ours_players(&doc, n, events);
        check_mix(&mut app, mixing_ours, n, events, &format!("ours, {label}"));
        group.bench_with_input(BenchmarkId::new(format!("ours, {label}"), n), &n, |b, _| {
            b.iter(|| app.update())
        });
        drop(app);
        let mut app = blending(&doc, n, events);
        check_mix(
            &mut app,
            mixing_reference,
            n,
            events,
            &format!("bevy_animation, {label}"),
        );
        group.bench_with_input(
            BenchmarkId::new(format!("bevy_animation, {label}"), n),
            &n,
            |b, _| b.iter(|| app.update()),
        );
    }
    // What both sides pay at least: every part's transform written, then propagated.
    let mut app = propagation_floor(&doc, n);
    app.update();
    let first = pose_ours(&mut app).0;
    for _ in 0..10 {
        app.update();
    }
    assert_ne!(first, pose_ours(&mut app).0, "the floor does not move");
    group.bench_with_input(
        BenchmarkId::new("floor: transform writes and propagation", n),
        &n,
        |b, _| b.iter(|| app.update()),
    );
    group.finish();
}

/// The cross-fading apps move, every character is in a mix after 1.5 s, and events fire (or not):
/// prints the events a second a character.
fn check_mix(app: &mut App, mixing: fn(&mut App) -> usize, n: usize, events: bool, what: &str) {
    let sum = |app: &mut App| {
        let world = app.world_mut();
        let mut q = world.query::<&bevy::prelude::GlobalTransform>();
        q.iter(world)
            .map(|g| g.translation().x + g.translation().y)
            .sum::<f32>()
    };
    app.update();
    let first = sum(app);
    for _ in 0..90 {
        app.update();
    }
    assert_ne!(first, sum(app), "{what} does not move");
    assert_eq!(mixing(app), n, "{what}: every character is in a cross-fade");
    let fired = app.world().resource::<Fired>().0;
    assert_eq!(fired > 0, events, "{what}: {fired} events");
    println!(
        "check: {what}: moves, {n} characters mixing, {:.1} events a second a character",
        fired as f64 / n as f64 / 1.5
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
