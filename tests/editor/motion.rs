//! Motion paths, path kinds, timing modes and the speed graph, driven as a user drives them: the
//! inspector's Motion section (through egui), pointer drags on the canvas and on the Speed tab,
//! the arrow keys to step frames; positions are read from the propagated world transforms.

use bevy::prelude::*;
use bevy_egui::egui;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use inbetween::animation::TrackSet;
use inbetween::history::{Change, EditorCommand};
use inbetween::ui::UiIntent;
use inbetween::ui::motion::MotionSection;
use inbetween::viewport::motion_path::MotionPaths;
use inbetween_keyframes::{
    KeyframeClock, PathKind, SpeedKey, Timing, TranslationTiming, TranslationTrack,
};
use inbetween_shapes::ShapeId;

use crate::harness::{Editor, assert_near};

/// A rectangle drawn with the pointer, keyed at `keys` (frame, world position) with a linear path.
fn animated_shape(editor: &mut Editor, keys: &[(u32, Vec2)]) -> ShapeId {
    let settings = editor
        .app
        .world()
        .resource::<inbetween::document::DocumentSettings>()
        .clone();
    let last = keys.iter().map(|(f, _)| *f).max().unwrap_or(0);
    if last >= settings.frames {
        editor.execute(EditorCommand::SetTiming {
            before: (settings.fps, settings.frames),
            after: (settings.fps, last + 1),
        });
    }
    let shape = editor.draw_rectangle(Vec2::new(-10.0, -10.0), Vec2::new(10.0, 10.0));
    let track =
        TranslationTrack::from_positions(keys.iter().map(|(f, p)| (*f, *p, Timing::Linear)))
            .expect("valid keys");
    let before = tracks(editor, shape.id);
    let mut after = before.clone();
    after.put(track);
    editor.execute(EditorCommand::SetTracks(vec![Change {
        id: shape.id,
        before,
        after,
    }]));
    editor.use_tool(KeyCode::KeyV, inbetween::tools::Tool::Select);
    assert_eq!(editor.selection(), vec![shape.id]);
    shape.id
}

fn tracks(editor: &Editor, id: ShapeId) -> TrackSet {
    inbetween::animation::tracks_of(editor.app.world(), editor.entity(id))
}

fn translation(editor: &Editor, id: ShapeId) -> TranslationTrack {
    tracks(editor, id)
        .get::<TranslationTrack>()
        .cloned()
        .expect("a translation track")
}

fn document_bytes(editor: &mut Editor) -> String {
    let doc = inbetween::document_session::document_file(editor.app.world_mut());
    inbetween_scene::to_ron_string(&doc)
}

type State = (MotionSection, ShapeId, TrackSet, Vec<UiIntent>);

/// The inspector's Motion section alone, for the shape `id` with `tracks`.
fn motion_section(id: ShapeId, tracks: TrackSet) -> Harness<'static, State> {
    Harness::builder()
        .with_size(egui::vec2(300.0, 500.0))
        .build_ui_state(
            |ui, s: &mut State| {
                let intents = s.0.ui(ui, Some((s.1, &s.2)), true);
                s.3.extend(intents);
            },
            (MotionSection::default(), id, tracks, Vec::new()),
        )
}

/// Opens one of the Motion section's menus (the combo box showing `current`) and picks `choice`
/// in it, with the shape's tracks as the editor has them; returns the recorded commands.
fn pick_in_motion_section(
    editor: &Editor,
    id: ShapeId,
    current: &str,
    choice: &str,
) -> Vec<EditorCommand> {
    let mut harness = motion_section(id, tracks(editor, id));
    harness.run();
    harness
        .get_all_by_role(egui::accesskit::Role::ComboBox)
        .find(|n| n.value().as_deref() == Some(current))
        .unwrap_or_else(|| panic!("a menu showing {current}"))
        .click();
    harness.run();
    harness.get_by_label(choice).click();
    harness.run();
    harness
        .state()
        .3
        .iter()
        .filter_map(|i| match i {
            UiIntent::Submit(s) if !s.preview => Some(s.command.clone()),
            _ => None,
        })
        .collect()
}

/// Picks in the Motion section and applies what it recorded, as the editor does.
fn choose(editor: &mut Editor, id: ShapeId, current: &str, choice: &str) {
    let commands = pick_in_motion_section(editor, id, current, choice);
    assert_eq!(
        commands.len(),
        1,
        "one command for one choice: {commands:?}"
    );
    for c in commands {
        editor.execute(c);
    }
}

/// The shape's world position at every frame of `frames`, stepping with the arrow keys.
fn positions(editor: &mut Editor, id: ShapeId, frames: std::ops::RangeInclusive<u32>) -> Vec<Vec2> {
    editor
        .app
        .world_mut()
        .resource_mut::<KeyframeClock>()
        .seek_frame(*frames.start());
    editor.frames(1);
    let mut out = Vec::new();
    for f in frames.clone() {
        assert_eq!(editor.app.world().resource::<KeyframeClock>().frame(), f);
        out.push(editor.global(id).translation().truncate());
        if f < *frames.end() {
            editor.tap(KeyCode::ArrowRight);
        }
    }
    out
}

const CURVE: [(u32, Vec2); 5] = [
    (0, Vec2::new(-200.0, -40.0)),
    (20, Vec2::new(-100.0, 40.0)),
    (40, Vec2::new(0.0, -40.0)),
    (60, Vec2::new(100.0, 40.0)),
    (80, Vec2::new(200.0, -40.0)),
];

#[test]
fn constant_speed_on_a_catmull_rom_path_moves_evenly() {
    let mut editor = Editor::new();
    // Uneven key times: by key times the speed changes from segment to segment.
    let mut keys = CURVE;
    keys[1].0 = 8;
    keys[3].0 = 68;
    let id = animated_shape(&mut editor, &keys);
    choose(&mut editor, id, "Linear", "Catmull-Rom centripetal");
    assert!(matches!(
        translation(&editor, id).path_kind(),
        PathKind::CatmullRom(_)
    ));
    let uneven = positions(&mut editor, id, 0..=80);
    let steps = |p: &[Vec2]| -> Vec<f32> { p.windows(2).map(|w| w[0].distance(w[1])).collect() };
    let spread = |s: &[f32]| {
        let (lo, hi) = s
            .iter()
            .fold((f32::MAX, 0.0f32), |(lo, hi), d| (lo.min(*d), hi.max(*d)));
        hi / lo - 1.0
    };
    assert!(
        spread(&steps(&uneven)) > 0.5,
        "by key times the speed varies"
    );
    choose(&mut editor, id, "By key times", "Constant speed");
    // Measured as chords of the curve, which fall short of its arcs by about
    // (step * curvature)^2 / 24: 80 frames keep that under 0.1 % on this curve.
    let even = positions(&mut editor, id, 0..=80);
    let s = steps(&even);
    assert!(
        spread(&s) <= 0.005,
        "distance per frame equal within 0.5 %: spread {:.4}, {s:?}",
        spread(&s)
    );
    assert_near(even[0], CURVE[0].1, 1e-3);
    assert_near(even[80], CURVE[4].1, 1e-3);
    // The curve is curved: the steps are not on one line.
    assert!(even.iter().any(|p| p.y > 20.0) && even.iter().any(|p| p.y < -20.0));
}

/// Screen point of a speed key on the Speed tab.
fn speed_key_screen(editor: &Editor, key: SpeedKey) -> Vec2 {
    editor
        .app
        .world()
        .resource::<inbetween::ui::Panels>()
        .timeline
        .speed
        .layout
        .point_of(key)
}

/// Opens the Speed tab by its tab button; returns where it drew the graphs.
fn open_speed_tab(editor: &mut Editor) -> inbetween::ui::speed::SpeedLayout {
    let speed = |editor: &Editor| {
        editor
            .app
            .world()
            .resource::<inbetween::ui::Panels>()
            .timeline
            .speed
            .layout
            .clone()
    };
    let [x0, y0, x1, y1] = speed(editor).tabs[1];
    editor.click(Vec2::new((x0 + x1) / 2.0, (y0 + y1) / 2.0));
    editor.frames(2);
    speed(editor)
}

fn profile_keys(editor: &Editor, id: ShapeId) -> Vec<SpeedKey> {
    match translation(editor, id).timing_mode() {
        TranslationTiming::SpeedGraph(p) => p.keys().to_vec(),
        other => panic!("not a speed graph: {other:?}"),
    }
}

#[test]
fn the_speed_graph_sets_the_speed_frame_by_frame() {
    let mut editor = Editor::new();
    let id = animated_shape(
        &mut editor,
        &[(0, Vec2::new(-300.0, 0.0)), (40, Vec2::new(300.0, 0.0))],
    );
    choose(&mut editor, id, "By key times", "Speed graph");
    // Switching keeps the motion: a constant 15 per frame over the 600 long path.
    let keys = profile_keys(&editor, id);
    assert_eq!(keys.len(), 2);
    assert!((keys[0].speed - 15.0).abs() < 1e-3, "{keys:?}");
    let layout = open_speed_tab(&mut editor);
    assert!(
        layout.speed[2] > layout.speed[0],
        "the speed graph was laid out: {layout:?}"
    );
    // Drag the first key down to speed 5 (the axis keeps its scale during the drag).
    let from = speed_key_screen(&editor, keys[0]);
    let to = Vec2::new(from.x, layout.y_of_speed(5.0));
    editor.drag_with(MouseButton::Left, from, to, 8);
    let dragged = profile_keys(&editor, id);
    assert!(
        (dragged[0].speed - 5.0).abs() < 0.2 && dragged[0].time == 0.0,
        "the drag set the first key's speed: {dragged:?}"
    );
    // Double-click the graph at frame 20, speed 12: a new key.
    let layout = editor
        .app
        .world()
        .resource::<inbetween::ui::Panels>()
        .timeline
        .speed
        .layout
        .clone();
    let at = Vec2::new(layout.x_of(20.0), layout.y_of_speed(12.0));
    editor.move_to(at);
    editor.double_click();
    let added = profile_keys(&editor, id);
    assert_eq!(added.len(), 3, "a double click added a key: {added:?}");
    assert!(
        (added[1].time - 20.0).abs() < 0.2 && (added[1].speed - 12.0).abs() < 0.5,
        "{added:?}"
    );
    // The shape's speed frame to frame is the graph's: the mean over [f, f + 1] of a speed that
    // is linear in time is its value at f + 1/2 (one piece), within 1 %.
    let profile =
        inbetween_keyframes::SpeedProfile::new(added.clone()).expect("the graph is valid");
    let p = positions(&mut editor, id, 0..=40);
    let mut checked = 0;
    for f in 0..40u32 {
        let moved = p[f as usize].distance(p[f as usize + 1]);
        if profile.distance_at(f as f32 + 1.0) >= 600.0 {
            break; // past the end of the path the shape holds
        }
        let key_inside = added
            .iter()
            .any(|k| k.time > f as f32 && k.time < f as f32 + 1.0);
        if key_inside {
            continue;
        }
        let v = profile.speed_at(f as f32 + 0.5);
        assert!(
            (moved - v).abs() <= 0.01 * v,
            "frame {f}: moved {moved}, graph {v}"
        );
        checked += 1;
    }
    assert!(checked >= 20, "checked {checked} frames");
    assert!(p.iter().all(|q| q.is_finite()));
    // The ticks: when the graph brings the shape to each key (the first at frame 0).
    let ticks = editor
        .app
        .world()
        .resource::<inbetween::ui::Panels>()
        .timeline
        .speed
        .layout
        .key_times
        .clone();
    assert_eq!(ticks.len(), 2);
    assert_eq!(ticks[0], Some(0.0));
    let end = ticks[1].expect("the graph reaches the end");
    assert!(
        (profile.distance_at(end) - 600.0).abs() < 0.05,
        "tick at {end}"
    );
    // A double click on a key deletes it.
    let layout = editor
        .app
        .world()
        .resource::<inbetween::ui::Panels>()
        .timeline
        .speed
        .layout
        .clone();
    editor.move_to(layout.point_of(added[1]));
    editor.double_click();
    assert_eq!(profile_keys(&editor, id).len(), 2, "the key was deleted");
}

#[test]
fn a_handle_drag_on_a_mirrored_key_keeps_the_path_smooth_and_undoes_to_the_same_bytes() {
    let mut editor = Editor::new();
    let id = animated_shape(&mut editor, &CURVE[..3]);
    let linear = document_bytes(&mut editor);
    choose(&mut editor, id, "Linear", "Bezier");
    let bezier = document_bytes(&mut editor);
    assert_ne!(linear, bezier);
    editor.frames(1);
    // The path passes through its keys (the cached path at the key frames, in world space).
    let path = editor.app.world().resource::<MotionPaths>().paths[&id].clone();
    for k in &path.keys {
        let at = path.points[(k.frame - path.first_frame) as usize];
        assert_near(at, k.world, 1e-3);
    }
    for (f, p) in &CURVE[..3] {
        assert_near(
            translation(&editor, id).sample(*f as f32).expect("keys"),
            *p,
            1e-3,
        );
    }
    // Drag the middle key's outgoing handle up and out.
    let handle = path.keys[1].handles.expect("a Bezier key has handles")[1];
    let target = handle + Vec2::new(25.0, 60.0);
    editor.drag_world(handle, target);
    let key = translation(&editor, id).keys().keys()[1].value;
    assert_near(key.position + key.handle_out, target, 0.5);
    assert_near(key.handle_in, -key.handle_out, 1e-4);
    // C1 at the key: the derivatives either side agree (finite differences).
    let keys: Vec<_> = translation(&editor, id)
        .keys()
        .keys()
        .iter()
        .map(|k| k.value)
        .collect();
    let p = inbetween_curves::Path2::from_keys(PathKind::Bezier, &keys).expect("a path");
    let e = 1e-3;
    let left = (p.eval(0, 1.0) - p.eval(0, 1.0 - e)) / e;
    let right = (p.eval(1, e) - p.eval(1, 0.0)) / e;
    assert!(
        (left - right).length() <= 0.01 * left.length(),
        "C1 at the key: {left} vs {right}"
    );
    // The dope sheet reads the same keys: still three, at the same frames.
    assert_eq!(
        tracks(&editor, id).frames(inbetween::animation::Channel::Translation),
        vec![0, 20, 40]
    );
    // One history entry for the drag, undone to the same bytes.
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert_eq!(
        document_bytes(&mut editor),
        bezier,
        "the handle drag undoes exactly"
    );
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert_eq!(
        document_bytes(&mut editor),
        linear,
        "the path kind change undoes exactly"
    );
}

#[test]
fn timing_mode_and_key_drags_undo_to_the_same_bytes_and_escape_cancels() {
    let mut editor = Editor::new();
    let id = animated_shape(&mut editor, &CURVE[..3]);
    let start = document_bytes(&mut editor);
    choose(&mut editor, id, "By key times", "Constant speed");
    assert_ne!(document_bytes(&mut editor), start);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert_eq!(
        document_bytes(&mut editor),
        start,
        "the timing change undoes exactly"
    );
    // Drag a key on the path; Escape during the drag puts it back.
    editor.frames(1);
    let key = editor.app.world().resource::<MotionPaths>().paths[&id].keys[2].world;
    let from = editor.screen_of(key);
    let to = editor.screen_of(key + Vec2::new(0.0, 80.0));
    editor.move_to(from);
    editor.press(MouseButton::Left);
    for i in 1..=5 {
        editor.move_to(from.lerp(to, i as f32 / 5.0));
    }
    assert_near(
        translation(&editor, id).keys().keys()[2].value.position,
        key + Vec2::new(0.0, 80.0),
        0.5,
    );
    editor.tap(KeyCode::Escape);
    editor.release(MouseButton::Left);
    assert_eq!(
        document_bytes(&mut editor),
        start,
        "Escape cancelled the key drag"
    );
    // A whole drag moves the key, not the shape's other keys, as one command.
    editor.drag_world(key, key + Vec2::new(0.0, 80.0));
    let moved = translation(&editor, id);
    assert_near(
        moved.keys().keys()[2].value.position,
        key + Vec2::new(0.0, 80.0),
        0.5,
    );
    assert_near(moved.keys().keys()[1].value.position, CURVE[1].1, 1e-4);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert_eq!(
        document_bytes(&mut editor),
        start,
        "the key drag undoes exactly"
    );
}

#[test]
fn a_child_path_is_drawn_in_world_space() {
    let mut editor = Editor::new();
    let parent = animated_shape(&mut editor, &[(0, Vec2::ZERO), (10, Vec2::new(100.0, 0.0))]);
    let child = editor.draw_rectangle(Vec2::new(40.0, 40.0), Vec2::new(60.0, 60.0));
    // Link the child under the parent with the joint tool: parent, then child.
    editor.use_tool(KeyCode::KeyJ, inbetween::tools::Tool::Joint);
    editor.click(editor.screen_of(Vec2::ZERO));
    editor.click(editor.screen_of(Vec2::new(50.0, 50.0)));
    assert_eq!(editor.parent_of(child.id), Some(parent));
    let before = tracks(&editor, child.id);
    let mut after = before.clone();
    let local = editor.local(child.id).translation.truncate();
    after.put(
        TranslationTrack::from_positions([
            (0, local, Timing::Linear),
            (10, local + Vec2::new(0.0, 50.0), Timing::Linear),
        ])
        .expect("keys"),
    );
    editor.execute(EditorCommand::SetTracks(vec![Change {
        id: child.id,
        before,
        after,
    }]));
    editor.use_tool(KeyCode::KeyV, inbetween::tools::Tool::Select);
    editor.click(editor.screen_of(Vec2::new(50.0, 50.0)));
    assert_eq!(editor.selection(), vec![child.id]);
    editor.frames(1);
    let path = editor.app.world().resource::<MotionPaths>().paths[&child.id].clone();
    // Frame by frame, the dots are where the child is.
    let p = positions(&mut editor, child.id, 0..=10);
    for (f, q) in p.iter().enumerate() {
        assert_near(path.points[f - path.first_frame as usize], *q, 1e-3);
    }
    assert_near(p[10] - p[0], Vec2::new(100.0, 50.0), 1e-3);
    // Playing the frames changed no track: the cached path was not rebuilt.
    let paths = editor.app.world().resource::<MotionPaths>();
    assert_eq!(paths.rebuilt, 0);
    assert_eq!(paths.paths[&child.id], path);
}

#[test]
fn bad_motion_input_is_refused_or_stays_finite() {
    let mut editor = Editor::new();
    // Coinciding keys on a Catmull-Rom path under constant speed: a zero-length path.
    let id = animated_shape(
        &mut editor,
        &[
            (0, Vec2::new(5.0, 5.0)),
            (10, Vec2::new(5.0, 5.0)),
            (20, Vec2::new(5.0, 5.0)),
        ],
    );
    choose(&mut editor, id, "Linear", "Catmull-Rom chordal");
    choose(&mut editor, id, "By key times", "Constant speed");
    for q in positions(&mut editor, id, 0..=20) {
        assert_near(q, Vec2::new(5.0, 5.0), 1e-4);
    }
    choose(&mut editor, id, "Constant speed", "Speed graph");
    assert!(profile_keys(&editor, id).iter().all(|k| k.speed == 0.0));
    for q in positions(&mut editor, id, 0..=20) {
        assert!(q.is_finite());
    }
    // A negative speed and a tension out of range are refused with a message.
    let track = translation(&editor, id);
    let keys = profile_keys(&editor, id);
    let refused = inbetween::motion::set_speed_key(&keys, 0, 0.0, -2.0);
    assert!(refused.is_err());
    let refused = inbetween::motion::set_path_kind(&track, PathKind::Cardinal { tension: 7.0 });
    let reason = refused.expect_err("tension 7 is out of range");
    editor
        .app
        .world_mut()
        .write_message(inbetween::actions::EditorAction::Refused(reason.clone()));
    editor.frames(1);
    assert_eq!(editor.last_error(), Some(reason));
}

/// The hand of the two-link arm is moved by IK only (it has no translation track): selected, it
/// shows a path, and its dots are where the sampler export and bake use puts it at each frame,
/// keyframes then IK. The document is sampled once, not every frame.
#[test]
fn an_ik_driven_shape_shows_where_ik_puts_it() {
    use inbetween::viewport::motion_path::IkPathCache;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/examples/two_link_arm.inb.ron");
    let file = inbetween::document_session::read_document(&path).expect("the example");
    let mut editor = Editor::new();
    editor
        .app
        .world_mut()
        .write_message(inbetween::actions::EditorAction::OpenPath(path));
    editor.frames(2);
    let hand = ShapeId(4);
    editor
        .app
        .world_mut()
        .resource_mut::<inbetween::selection::Selection>()
        .set_single(hand);
    editor.frames(3);
    let points = editor.app.world().resource::<MotionPaths>().paths[&hand]
        .points
        .clone();
    assert_eq!(points.len() as u32, file.frames);
    let mut sampler =
        inbetween::export::frames::DocumentFrames::new(&file, Color::WHITE, false).expect("frames");
    for (f, p) in points.iter().enumerate() {
        let at = sampler
            .sample(f as f64)
            .into_iter()
            .find(|s| s.id == hand.0)
            .expect("the hand")
            .translation
            .truncate();
        assert_near(*p, at, 1e-3);
    }
    let (lo, hi) = points.iter().fold((points[0], points[0]), |(lo, hi), p| {
        (lo.min(*p), hi.max(*p))
    });
    assert!(hi.distance(lo) > 20.0, "IK moves the hand: {lo} to {hi}");
    let samplings = editor.app.world().resource::<IkPathCache>().samplings;
    editor.frames(10);
    assert_eq!(
        editor.app.world().resource::<IkPathCache>().samplings,
        samplings,
        "sampled again only when the document changes"
    );
}

/// A drag of the Cardinal tension slider previews; cancelled halfway (what Escape and focus loss
/// do through `cancel_all`), it gives the preview that puts the track back, and the rest of the
/// drag records nothing.
#[test]
fn a_tension_drag_cancelled_halfway_restores_and_records_nothing() {
    let mut editor = Editor::new();
    let id = animated_shape(
        &mut editor,
        &[
            (0, Vec2::ZERO),
            (12, Vec2::new(120.0, 60.0)),
            (24, Vec2::new(240.0, 0.0)),
        ],
    );
    choose(&mut editor, id, "Linear", "Cardinal");
    let before = tracks(&editor, id);
    let mut harness = motion_section(id, before.clone());
    harness.run();
    let at = harness
        .get_all_by_role(egui::accesskit::Role::Slider)
        .next()
        .expect("the tension slider")
        .rect()
        .center();
    let restore = crate::harness::widget_drag_cancelled_halfway(
        &mut harness,
        at,
        |s| &mut s.3,
        |s, r| s.0.cancel(r),
    );
    let EditorCommand::SetTracks(c) = &restore.command else {
        panic!("{:?}", restore.command)
    };
    assert_eq!(c[0].after, before, "the track as it was");
}

/// A speed key dragged halfway, then Escape: the document's bytes and the history are as before.
#[test]
fn a_speed_key_drag_cancelled_halfway_changes_nothing() {
    let mut editor = Editor::new();
    let id = animated_shape(
        &mut editor,
        &[(0, Vec2::new(-300.0, 0.0)), (40, Vec2::new(300.0, 0.0))],
    );
    choose(&mut editor, id, "By key times", "Speed graph");
    let layout = open_speed_tab(&mut editor);
    let bytes = document_bytes(&mut editor);
    let history = editor
        .app
        .world()
        .resource::<inbetween::history::History>()
        .len();
    let from = speed_key_screen(&editor, profile_keys(&editor, id)[0]);
    let to = Vec2::new(from.x, layout.y_of_speed(5.0));
    editor.move_to(from);
    editor.press(MouseButton::Left);
    for i in 1..=4 {
        editor.move_to(from.lerp(to, i as f32 / 8.0));
    }
    editor.frames(1);
    assert_ne!(document_bytes(&mut editor), bytes, "the drag previews");
    editor.tap(KeyCode::Escape);
    editor.move_to(to);
    editor.release(MouseButton::Left);
    editor.frames(2);
    assert!(
        document_bytes(&mut editor) == bytes,
        "Escape: the speed key is back"
    );
    assert_eq!(
        editor
            .app
            .world()
            .resource::<inbetween::history::History>()
            .len(),
        history
    );
}
