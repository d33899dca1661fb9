//! Several clips per rig in a game: the format's clips, the player's events, cross-fades and
//! layers, driven by explicit time steps.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use inbetween_keyframes::player::{ClipEvent, ClipPlayer, blend};
use inbetween_keyframes::{KeyframePlugin, RotationTrack};
use inbetween_scene::*;

/// Two shapes (an arm, a hand under it), three clips: `idle` (the first clip: the arm turns 0
/// to 1 rad over 24 frames, events on 0, 6, 6, 18 and 23), `wave` (the arm to 2 rad and the
/// hand's fill, 12 frames) and `once` (12 frames, not looping, no keys).
const DOC: &str = r#"(
  format: 4, page_size: (640.0, 480.0), fps: 24, frames: 24,
  shapes: [
    (id: 1, name: "arm", parent: None, joint: None,
     transform: (translation: (0.0, 0.0), z: 1.0, rotation: 0.0, scale: (1.0, 1.0)),
     geometry: Ellipse(center: (0.0, 0.0), radii: (20.0, 5.0)), fill: (1.0, 0.0, 0.0, 1.0)),
    (id: 2, name: "hand", parent: Some(1), joint: None,
     transform: (translation: (20.0, 0.0), z: 1.0, rotation: 0.5, scale: (1.0, 1.0)),
     geometry: Ellipse(center: (0.0, 0.0), radii: (5.0, 5.0)), fill: (1.0, 0.0, 0.0, 1.0)),
  ],
  tracks: [Rotation(shape: 1, keys: [(0, 0.0), (24, 1.0)])],
  clip: (name: "idle", events: [
    (frame: 0, name: "start"),
    (frame: 6, name: "step", int: Some(1)),
    (frame: 6, name: "step", int: Some(2), string: Some("left")),
    (frame: 18, name: "step", float: Some(0.5)),
    (frame: 23, name: "end"),
  ]),
  clips: [
    (name: "wave", frames: 12, tracks: [
      Rotation(shape: 1, keys: [(0, 2.0), (12, 3.0)]),
      Fill(shape: 2, keys: [(0, (0.0, 1.0, 0.0, 1.0))]),
      Rotation(shape: 2, keys: [(0, 1.5)]),
    ]),
    (name: "once", frames: 12, looping: false),
  ],
  events: [(name: "step", float: 0.25, string: "right")],
  mix: (default: 0.5, pairs: [(from: "wave", to: "once", seconds: 0.0)]),
)"#;

struct Game {
    app: App,
    root: Entity,
    arm: Entity,
    hand: Entity,
    fired: Arc<Mutex<Vec<ClipEvent>>>,
}

impl Game {
    fn new(display_fps: f64) -> Self {
        let doc = parse(DOC).expect("a format-4 document reads");
        let mut app = App::new();
        app.add_plugins((MinimalPlugins, TransformPlugin, KeyframePlugin))
            .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
                1.0 / display_fps,
            )));
        let root = app.world_mut().spawn(Transform::default()).id();
        let spawned = spawn_scene(app.world_mut(), &doc, Some(root)).expect("spawns");
        // The global clock is left paused: the player alone plays this character.
        let fired = Arc::new(Mutex::new(Vec::new()));
        let sink = fired.clone();
        app.world_mut()
            .entity_mut(root)
            .insert(ClipPlayer::playing("idle"))
            .observe(move |event: On<ClipEvent>| {
                sink.lock()
                    .expect("not poisoned")
                    .push(event.event().clone())
            });
        // Bevy's first update has no delta.
        app.update();
        Game {
            root,
            arm: spawned.shapes[&1],
            hand: spawned.shapes[&2],
            app,
            fired,
        }
    }

    fn step(&mut self, seconds: f64) {
        self.app
            .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
                seconds,
            )));
        self.app.update();
    }

    fn run(&mut self, display_fps: f64, seconds: f64) {
        for _ in 0..(seconds * display_fps).round() as usize {
            self.step(1.0 / display_fps);
        }
    }

    fn player(&mut self) -> Mut<'_, ClipPlayer> {
        self.app
            .world_mut()
            .get_mut::<ClipPlayer>(self.root)
            .expect("a player")
    }

    fn angle(&self, e: Entity) -> f32 {
        let t = self.app.world().get::<Transform>(e).expect("transform");
        t.rotation.to_euler(EulerRot::ZYX).0
    }

    fn names(&self) -> Vec<String> {
        let fired = self.fired.lock().expect("not poisoned");
        fired.iter().map(|e| e.name.clone()).collect()
    }

    fn take(&self) -> Vec<ClipEvent> {
        std::mem::take(&mut *self.fired.lock().expect("not poisoned"))
    }
}

fn one_loop() -> Vec<&'static str> {
    vec!["start", "step", "step", "step", "end"]
}

#[test]
fn events_fire_exactly_once_per_crossing_at_any_rate_through_loops_and_hitches() {
    for fps in [24.0, 60.0, 144.0] {
        // The first update's delta is zero: it fires the events on frame 0 only.
        let mut game = Game::new(fps);
        assert_eq!(game.names(), ["start"], "at {fps}");
        // Three loops and a quarter (to frame 6: its two keys).
        game.run(fps, 3.0 + 7.0 / 24.0 - 0.01);
        let mut want = one_loop();
        for _ in 0..2 {
            want.extend(one_loop());
        }
        want.extend(["start", "step", "step"]);
        assert_eq!(game.names(), want, "at {fps}");
        // A 1 s hitch from frame ~6.8: 18, 23, 0 and 6 twice, once each.
        game.take();
        game.step(1.0);
        assert_eq!(
            game.names(),
            ["step", "end", "start", "step", "step"],
            "at {fps}"
        );
    }
    // The payloads: the key's own, else the name's default.
    let mut game = Game::new(60.0);
    game.run(60.0, 0.9);
    let fired = game.take();
    let steps: Vec<_> = fired.iter().filter(|e| e.name == "step").collect();
    assert_eq!(steps.len(), 3);
    assert_eq!((steps[0].payload.int, steps[0].payload.float), (1, 0.25));
    assert_eq!(steps[0].payload.string, "right");
    assert_eq!(steps[1].payload.string, "left");
    assert_eq!((steps[2].payload.int, steps[2].payload.float), (0, 0.5));
    assert!(
        fired
            .iter()
            .all(|e| e.entity == game.root && e.clip == "idle")
    );
}

#[test]
fn backwards_a_seek_and_a_pause_fire_what_they_should() {
    let mut game = Game::new(60.0);
    game.take();
    game.player().set_speed(-1.0);
    // Back from frame 0 over 1.5 loops: 23, 18, 6, 6, 0, then 23, 18.
    game.run(60.0, 1.5);
    assert_eq!(
        game.names(),
        ["end", "step", "step", "step", "start", "end", "step"]
    );
    game.take();
    game.player().set_speed(1.0).seek(17.0);
    game.step(1.0 / 60.0);
    assert!(game.names().is_empty(), "a seek fires nothing");
    game.player().pause();
    game.run(60.0, 1.0);
    assert!(game.names().is_empty(), "paused");
    game.player().resume();
    game.run(60.0, 0.1);
    assert_eq!(game.names(), ["step"], "17 to 19.4 crosses 18");
}

#[test]
fn a_crossfade_is_the_blend_of_the_two_clips_poses_at_every_frame() {
    let mut game = Game::new(24.0);
    game.run(24.0, 0.25); // idle at frame 6
    game.take();
    game.player().play("wave"); // the table's default mix: 0.5 s
    let idle = |frame: f64| (frame.floor() / 24.0) as f32; // 0 to 1 rad over 24 frames
    let wave = |frame: f64| (2.0 + frame.floor() / 12.0) as f32;
    for i in 1..=15 {
        game.step(1.0 / 24.0);
        // The update that starts wave shows its frame 0 with the mix at 0; idle plays on.
        let t = (i - 1) as f64; // frames since the mix began
        let alpha = ((t / 24.0) / 0.5).min(1.0) as f32;
        let mut want = [idle(6.0 + i as f64)];
        let wave_frame = t.rem_euclid(12.0);
        blend::mix_into(
            inbetween_curves::Blend::Angle,
            &mut want,
            &[wave(wave_frame)],
            alpha,
            0.5,
        );
        let got = game.angle(game.arm);
        let diff = blend::shortest_arc(got, want[0]).abs();
        assert!(diff < 1e-4, "frame {i}: {got} against {}", want[0]);
        // The hand's rotation is keyed by wave only: setup 0.5 mixing to 1.5.
        let mut hand = [0.5];
        blend::mix_into(
            inbetween_curves::Blend::Angle,
            &mut hand,
            &[1.5],
            alpha,
            0.5,
        );
        assert!(
            (game.angle(game.hand) - hand[0]).abs() < 1e-4,
            "hand at {i}"
        );
    }
    assert_eq!(game.player().current(0), Some("wave"));
    assert!(!game.player().is_mixing(0));
    // idle's events do not fire while it fades out (frames 7..18 passed during the mix).
    assert!(game.names().is_empty(), "{:?}", game.names());
    // No mix for a pair the table lists at 0: "wave" to "once" switches at once.
    game.player().play("once");
    game.step(1.0 / 24.0);
    assert!(!game.player().is_mixing(0));
    assert!(
        game.angle(game.arm).abs() < 1e-6,
        "once keys nothing: setup pose"
    );
}

#[test]
fn queues_layers_masks_and_bad_requests() {
    let mut game = Game::new(24.0);
    // An unknown clip is a warning, and idle plays on.
    game.player().play("jump");
    game.step(1.0 / 24.0);
    assert_eq!(game.player().current(0), Some("idle"));
    // Asking for the clip that plays, every frame, lets it play on.
    let before = game.player().frame(0).expect("a frame");
    for _ in 0..3 {
        game.player().play("idle");
        game.step(1.0 / 24.0);
    }
    let after = game.player().frame(0).expect("a frame");
    assert!((after - before - 3.0).abs() < 1e-6, "{before} to {after}");
    game.player().seek(0.0);
    game.step(0.0);
    // Queued after idle's loop ends (frame 24), then once, which ends and holds its last frame.
    game.player().queue("wave");
    game.run(24.0, 22.0 / 24.0);
    assert_eq!(game.player().current(0), Some("idle"));
    game.run(24.0, 2.0 / 24.0);
    assert_eq!(game.player().current(0), Some("wave"));
    // A layer on the hand only, at half weight, over the base.
    game.player().play("idle");
    game.step(1.0); // idle starts (at its frame 0, the mix at 0)
    game.step(1.0); // and the mix is over
    game.player()
        .layer(1)
        .play("wave")
        .set_weight(7.0) // clamped to 1
        .set_mask(["hand"]);
    game.step(1.0 / 24.0);
    assert!(
        (game.angle(game.hand) - 1.5).abs() < 1e-5,
        "the layer's hand"
    );
    let arm = game.angle(game.arm);
    assert!(
        arm < 1.0,
        "the arm is idle's ({arm}), masked out of the layer"
    );
    game.player().layer(1).set_weight(0.5);
    game.step(1.0 / 24.0);
    assert!(
        (game.angle(game.hand) - 1.0).abs() < 1e-5,
        "half of 0.5 to 1.5"
    );
    // Non-finite speeds and mixes are refused.
    game.player().set_speed(f32::NAN).crossfade("wave", -1.0);
    assert_eq!(game.player().speed(), 1.0);
    // The rig's own track (the first clip's, spawned on the arm) is still there for an editor.
    assert!(game.app.world().get::<RotationTrack>(game.arm).is_some());
}

#[test]
fn clips_save_and_read_back_and_bad_ones_are_refused_by_name() {
    let doc = parse(DOC).expect("reads");
    assert_eq!(doc.clip_views().len(), 3);
    let text = to_ron_string(&doc);
    assert!(text.contains("format: 4"), "{text}");
    assert_eq!(parse(&text).expect("reads back"), doc);
    assert_eq!(
        to_ron_string(&parse(&text).expect("reads")),
        text,
        "same bytes"
    );
    // A document without clips keeps its format and bytes.
    let plain = SceneFile {
        clip: ClipHead::default(),
        clips: Vec::new(),
        events: Vec::new(),
        mix: MixTable::default(),
        ..doc.clone()
    };
    assert!(to_ron_string(&plain).contains("format: 2"));
    for (from, to, says) in [
        (
            r#"(name: "idle", events"#,
            r#"(name: "", events"#,
            r#"clip name "" is empty"#,
        ),
        (
            r#"(name: "idle", events"#,
            r#"(name: "wave", events"#,
            "is used by another clip",
        ),
        (
            "float: Some(0.5))",
            "float: Some(NaN))",
            "event float is not finite",
        ),
        ("default: 0.5", "default: -1.0", "must not be negative"),
        (
            r#"to: "once""#,
            r#"to: "run""#,
            r#"to clip "run" does not exist"#,
        ),
    ] {
        assert!(DOC.contains(from), "{from}");
        let error = parse(&DOC.replacen(from, to, 1)).expect_err(to).to_string();
        assert!(error.contains(says), "{to}: {error}");
    }
    // A clip name that is not UTF-8: the file is refused with the byte's place.
    let mut bytes = DOC.as_bytes().to_vec();
    let at = DOC.find("\"wave\"").expect("the name") + 1;
    bytes[at] = 0xFF;
    let error = parse_bytes(&bytes, &Limits::default())
        .expect_err("not UTF-8")
        .to_string();
    assert!(
        error.contains(&format!("not UTF-8 text (invalid byte at offset {at})")),
        "{error}"
    );
    // Non-finite mixes are refused too.
    let error = parse(&DOC.replacen("default: 0.5", "default: inf", 1))
        .expect_err("infinite")
        .to_string();
    assert!(error.contains("mix seconds is not finite"), "{error}");
}

/// A headless game of `doc` under one root, IK on, stepped 1/24 s at a time.
fn ik_game(doc: &SceneFile) -> (App, Entity, SpawnedScene) {
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        TransformPlugin,
        KeyframePlugin,
        inbetween_ik::IkPlugin,
    ))
    .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
        1.0 / 24.0,
    )));
    let root = app.world_mut().spawn(Transform::default()).id();
    let spawned = spawn_scene(app.world_mut(), doc, Some(root)).expect("spawns");
    (app, root, spawned)
}

#[test]
fn a_crossfade_of_an_ik_target_is_the_blend_of_the_clips_then_ik() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/examples/two_link_arm.inb.ron");
    let mut doc = read_file(&path).expect("the bundled arm");
    // A second clip moves the IK target elsewhere.
    doc.clips.push(ClipRecord {
        name: "reach".into(),
        frames: 24,
        looping: true,
        tracks: vec![TrackRecord::Translation {
            shape: 5,
            path: PathKind::Linear,
            timing: TimingMode::ByKeyTimes,
            keys: vec![
                Key::linear(0, [-120.0, 80.0]),
                Key::linear(24, [-60.0, -100.0]),
            ],
            handles: vec![],
            continuity: vec![],
        }],
        events: vec![],
    });
    doc.validate().expect("valid");
    // The two clips' own poses of the target, as their tracks sample them.
    let main = inbetween_scene::world::track_sets(&doc.tracks).expect("tracks")[&5].clone();
    let reach =
        inbetween_scene::world::track_sets(&doc.clips[0].tracks).expect("tracks")[&5].clone();
    let at = |set: &inbetween_keyframes::TrackSet, frame: f32| {
        Vec2::new(
            set.sample_component(Channel::Translation, 0, frame)
                .expect("x"),
            set.sample_component(Channel::Translation, 1, frame)
                .expect("y"),
        )
    };
    // The game plays main for 12 frames, then cross-fades into reach over half a second.
    let (mut game, root, spawned) = ik_game(&doc);
    game.world_mut()
        .entity_mut(root)
        .insert(ClipPlayer::playing("main"));
    let mut targets = Vec::new();
    for step in 0..=36u32 {
        if step == 13 {
            game.world_mut()
                .get_mut::<ClipPlayer>(root)
                .expect("player")
                .crossfade("reach", 0.5);
        }
        game.update();
        let target = if step < 13 {
            at(&main, step as f32)
        } else {
            // Reach starts at its frame 0 with the mix at 0; main plays on.
            let t = (step - 13) as f32;
            let alpha = (t / 12.0).min(1.0);
            at(&main, step as f32).lerp(at(&reach, t), alpha)
        };
        let shown = game
            .world()
            .get::<Transform>(spawned.shapes[&5])
            .expect("target")
            .translation
            .truncate();
        assert!(
            shown.abs_diff_eq(target, 1e-3),
            "step {step}: {shown} against {target}"
        );
        targets.push(target);
    }
    // The same targets put by hand in a game without clips: IK gives the same arm, every step.
    let (mut by_hand, _, hand) = ik_game(&doc);
    by_hand
        .world_mut()
        .entity_mut(hand.shapes[&5])
        .remove::<inbetween_keyframes::TranslationTrack>();
    let (mut replay, replay_root, again) = ik_game(&doc);
    replay
        .world_mut()
        .entity_mut(replay_root)
        .insert(ClipPlayer::playing("main"));
    let mut bends = Vec::new();
    for (step, target) in targets.iter().enumerate() {
        if step == 13 {
            replay
                .world_mut()
                .get_mut::<ClipPlayer>(replay_root)
                .expect("player")
                .crossfade("reach", 0.5);
        }
        by_hand
            .world_mut()
            .get_mut::<Transform>(hand.shapes[&5])
            .expect("target")
            .translation = target.extend(
            doc.shapes
                .iter()
                .find(|s| s.id == 5)
                .map_or(0.0, |s| s.transform.z),
        );
        by_hand.update();
        replay.update();
        for id in [2, 3, 4] {
            let a = replay
                .world()
                .get::<GlobalTransform>(again.shapes[&id])
                .expect("bone");
            let b = by_hand
                .world()
                .get::<GlobalTransform>(hand.shapes[&id])
                .expect("bone");
            assert!(
                a.translation().abs_diff_eq(b.translation(), 1e-2)
                    && a.rotation().abs_diff_eq(b.rotation(), 1e-4),
                "step {step}, bone {id}: {a:?} against {b:?}"
            );
        }
        let elbow = replay
            .world()
            .get::<GlobalTransform>(again.shapes[&3])
            .expect("bone");
        bends.push(elbow.rotation());
    }
    // IK did move the arm to follow the mixed target.
    assert!(
        !bends[0].abs_diff_eq(bends[36], 0.05),
        "{:?} {:?}",
        bends[0],
        bends[36]
    );
}

/// Every entity's world transform as Bevy's propagation would make it from the locals.
fn propagated(world: &World, e: Entity) -> GlobalTransform {
    let local = *world.get::<Transform>(e).expect("a transform");
    match world.get::<ChildOf>(e) {
        Some(parent) => propagated(world, parent.parent()).mul_transform(local),
        None => GlobalTransform::from(local),
    }
}

/// Whether every entity with a transform shows the world transform its locals make.
fn all_placed(world: &mut World) -> Result<(), String> {
    let mut q = world.query_filtered::<Entity, With<GlobalTransform>>();
    for e in q.iter(world).collect::<Vec<_>>() {
        let want = propagated(world, e);
        let got = *world.get::<GlobalTransform>(e).expect("a world transform");
        if got != want {
            return Err(format!("{e}: {got:?} against {want:?}"));
        }
    }
    Ok(())
}

#[test]
fn the_player_places_its_shapes_as_bevy_would_and_hands_them_back() {
    use inbetween_keyframes::player::{PosedBy, PosedParts};
    let mut game = Game::new(24.0);
    // The player alone places the character (nothing else in it moves, so Bevy's propagation
    // visits none of it).
    for step in 0..10 {
        game.step(1.0 / 24.0);
        if let Err(e) = all_placed(game.app.world_mut()) {
            panic!("update {step}: {e}");
        }
    }
    let world = game.app.world_mut();
    // A prop in the hand that no clip poses, and a second character held by the hand.
    let prop = world
        .spawn((Transform::from_xyz(3.0, 4.0, 0.5), ChildOf(game.hand)))
        .id();
    let held = world
        .spawn((Transform::from_xyz(-2.0, 1.0, 0.1), ChildOf(game.hand)))
        .id();
    let doc = parse(DOC).expect("reads");
    let inner = spawn_scene(world, &doc, Some(held)).expect("spawns");
    world.entity_mut(held).insert(ClipPlayer::playing("wave"));
    game.step(1.0 / 24.0);
    let posed = |game: &Game, e: Entity| game.app.world().get::<PosedBy>(e).map(|p| p.player());
    assert_eq!(posed(&game, game.arm), Some(game.root));
    assert_eq!(posed(&game, game.hand), Some(game.root));
    assert_eq!(posed(&game, inner.shapes[&2]), Some(held));
    assert_eq!(posed(&game, prop), None, "no clip poses the prop");
    // Every update, through a cross-fade, the root moving, and the prop moving to the arm.
    let moved = |game: &Game, e: Entity| {
        game.app
            .world()
            .get::<GlobalTransform>(e)
            .copied()
            .expect("placed")
    };
    let hand_before = moved(&game, game.hand);
    for step in 0..60 {
        match step {
            10 => {
                game.player().crossfade("wave", 0.5);
            }
            20..=30 => {
                let mut root = game
                    .app
                    .world_mut()
                    .get_mut::<Transform>(game.root)
                    .expect("root");
                root.translation.x += 5.0;
                root.rotate_z(0.05);
            }
            40 => {
                game.app
                    .world_mut()
                    .entity_mut(prop)
                    .insert(ChildOf(game.arm));
            }
            // The game scales the arm, which no clip keys the scale of: the player keeps it.
            50 => {
                (game.app.world_mut().get_mut::<Transform>(game.arm))
                    .expect("the arm")
                    .scale = Vec3::splat(2.0);
            }
            _ => {}
        }
        game.step(1.0 / 24.0);
        if let Err(e) = all_placed(game.app.world_mut()) {
            panic!("update {step}: {e}");
        }
    }
    assert_ne!(moved(&game, game.hand), hand_before, "the hand moved");
    let arm = *game
        .app
        .world()
        .get::<Transform>(game.arm)
        .expect("the arm");
    assert_eq!(arm.scale, Vec3::splat(2.0), "the game's scale is kept");
    // Without the player, the shapes are the rig's own again: its track (idle's) plays them.
    game.app
        .world_mut()
        .entity_mut(game.root)
        .remove::<ClipPlayer>();
    game.step(1.0 / 24.0);
    assert_eq!(posed(&game, game.arm), None);
    assert!(game.app.world().get::<PosedParts>(game.root).is_none());
    let mut clock = game
        .app
        .world_mut()
        .resource_mut::<inbetween_keyframes::KeyframeClock>();
    clock.seek_frame(12);
    game.step(0.0);
    assert!(
        (game.angle(game.arm) - 0.5).abs() < 1e-5,
        "idle's own track at frame 12: {}",
        game.angle(game.arm)
    );
    all_placed(game.app.world_mut()).expect("placed by Bevy");
    // Despawning a player hands its shapes back too.
    game.app.world_mut().entity_mut(held).remove::<ClipPlayer>();
    game.step(1.0 / 24.0);
    assert_eq!(posed(&game, inner.shapes[&1]), None);
}

#[test]
fn a_channel_that_is_not_a_transform_is_written_when_it_changes() {
    use inbetween_shapes::Fill;
    let mut game = Game::new(24.0);
    game.player().crossfade("wave", 0.0);
    game.step(1.0 / 24.0);
    let fill = |game: &Game| {
        game.app
            .world()
            .get::<Fill>(game.hand)
            .expect("a fill")
            .0
            .to_srgba()
    };
    assert_eq!(
        fill(&game),
        Srgba::new(0.0, 1.0, 0.0, 1.0),
        "wave's one key"
    );
    // A game tints the hand: wave's fill does not change, so the player leaves the tint.
    game.app
        .world_mut()
        .get_mut::<Fill>(game.hand)
        .expect("a fill")
        .0 = Color::srgb(0.0, 0.0, 1.0);
    game.run(24.0, 0.25);
    assert_eq!(
        fill(&game),
        Srgba::new(0.0, 0.0, 1.0, 1.0),
        "the game's tint holds"
    );
    // A cross-fade back to idle (the setup red) changes it: the player shows its mix again.
    game.player().crossfade("idle", 0.5);
    game.run(24.0, 0.25);
    let mid = fill(&game);
    assert!(
        mid.red > 0.3 && mid.green > 0.3 && mid.blue == 0.0,
        "{mid:?}"
    );
    game.run(24.0, 0.5);
    assert_eq!(
        fill(&game),
        Srgba::new(1.0, 0.0, 0.0, 1.0),
        "idle: the setup fill"
    );
}
