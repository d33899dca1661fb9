//! The timeline, driven like a user: keys recorded with K, the playhead moved with the arrow keys
//! and the ruler, keys clicked, dragged, deleted, copied and pasted, and the pose checked.

use bevy::prelude::*;
use inbetween::actions::EditorAction;
use inbetween::animation::{Channel, KeySelection, TrackSet, tracks_of};
use inbetween::document::ShapeIndex;
use inbetween::tools::Tool;
use inbetween::ui::Panels;
use inbetween::ui::timeline::TimelineLayout;
use inbetween_keyframes::{KeyframeClock, Timing, TranslationTrack};
use inbetween_shapes::ShapeId;

use crate::harness::Editor;

fn act(editor: &mut Editor, action: EditorAction) {
    editor.app.world_mut().write_message(action);
    editor.frames(2);
}

fn tracks(editor: &Editor, id: ShapeId) -> TrackSet {
    let world = editor.app.world();
    let entity = world.resource::<ShapeIndex>().get(id).expect("shape");
    tracks_of(world, entity)
}

/// Runs frames until the view stops moving (egui spreads a wheel's scroll over its input time,
/// the harness's test clock, so the same frames settle it on any machine), at most a second's
/// worth.
fn settle(editor: &mut Editor) {
    let mut last = (f64::NAN, f32::NAN);
    for _ in 0..60 {
        editor.frames(1);
        let l = layout(editor);
        let now = (l.first_frame, l.px_per_frame);
        if now == last {
            return;
        }
        last = now;
    }
}

fn layout(editor: &Editor) -> TimelineLayout {
    editor
        .app
        .world()
        .resource::<Panels>()
        .timeline
        .layout
        .clone()
}

fn x(editor: &mut Editor, id: ShapeId) -> f32 {
    editor
        .shapes()
        .iter()
        .find(|s| s.id == id)
        .map(|s| s.transform.translation.x)
        .expect("shape")
}

/// A rectangle at the origin keyed at frame 0, moved 240 units right and keyed at frame 12.
fn animated_rectangle() -> (Editor, ShapeId) {
    let mut editor = Editor::new();
    let shape = editor.draw_rectangle(Vec2::new(-50.0, -25.0), Vec2::new(50.0, 25.0));
    editor.use_tool(KeyCode::KeyV, Tool::Select);
    editor.tap(KeyCode::KeyK);
    assert_eq!(
        tracks(&editor, shape.id).frames(Channel::Translation),
        vec![0]
    );
    editor.go_to(12);
    // The position channel is animated, so the move keys it at frame 12.
    editor.drag_world(Vec2::new(10.0, 10.0), Vec2::new(250.0, 10.0));
    assert_eq!(
        tracks(&editor, shape.id).frames(Channel::Translation),
        vec![0, 12]
    );
    (editor, shape.id)
}

fn key_screen(editor: &Editor, id: ShapeId, channel: Option<Channel>, frame: u32) -> Vec2 {
    let l = layout(editor);
    let (_, _, y) = l
        .rows
        .iter()
        .find(|(i, c, _)| *i == id && *c == channel)
        .copied()
        .expect("the shape's row");
    Vec2::new(l.x_of(frame), y)
}

#[test]
fn scrubbing_shows_the_in_between_pose_whichever_way_the_frame_is_reached() {
    let (mut editor, id) = animated_rectangle();
    editor.go_to(6);
    let by_arrows = x(&mut editor, id);
    assert!(
        (by_arrows - 120.0).abs() < 1e-3,
        "linear in-between: {by_arrows}"
    );

    // The ruler.
    editor.go_to(0);
    let l = layout(&editor);
    editor.click(Vec2::new(l.x_of(6), (l.ruler[1] + l.ruler[3]) / 2.0));
    editor.frames(1);
    assert_eq!(editor.current_frame(), 6);
    assert_eq!(x(&mut editor, id), by_arrows);

    // Playing: the clock reaches the same time.
    let fps = editor.app.world().resource::<KeyframeClock>().fps() as f64;
    let _ = editor
        .app
        .world_mut()
        .resource_mut::<KeyframeClock>()
        .seek_time(6.0 / fps);
    editor.frames(1);
    assert_eq!(x(&mut editor, id), by_arrows);
}

#[test]
fn dragging_a_key_retimes_it_in_one_undo_step() {
    let (mut editor, id) = animated_rectangle();
    editor.frames(2);
    let from = key_screen(&editor, id, None, 12);
    let to = Vec2::new(layout(&editor).x_of(20), from.y);
    editor.drag(from, to);
    assert_eq!(
        tracks(&editor, id).frames(Channel::Translation),
        vec![0, 20]
    );
    assert_eq!(
        tracks(&editor, id).frames(Channel::Rotation),
        vec![0],
        "keys not dragged stay"
    );
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert_eq!(
        tracks(&editor, id).frames(Channel::Translation),
        vec![0, 12]
    );
}

#[test]
fn clicked_keys_are_deleted_copied_and_pasted() {
    let (mut editor, id) = animated_rectangle();
    editor.frames(2);
    // Click the key at 12, Shift-click the one at 0: both selected.
    editor.click(key_screen(&editor, id, None, 12));
    editor.key_down(KeyCode::ShiftLeft);
    editor.click(key_screen(&editor, id, None, 0));
    editor.key_up(KeyCode::ShiftLeft);
    let selected = editor.app.world().resource::<KeySelection>().0.clone();
    // Frame 0 keys position, rotation and scale (K); frame 12 only the moved position.
    assert_eq!(selected.len(), 4, "{selected:?}");

    editor.chord(KeyCode::ControlLeft, KeyCode::KeyC);
    editor.go_to(30);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyV);
    assert_eq!(
        tracks(&editor, id).frames(Channel::Translation),
        vec![0, 12, 30, 42]
    );

    // Select only the key at 42 and delete it; the shape stays.
    editor.frames(1);
    editor.click(key_screen(&editor, id, None, 42));
    editor.tap(KeyCode::Delete);
    assert_eq!(
        tracks(&editor, id).frames(Channel::Translation),
        vec![0, 12, 30]
    );
    assert_eq!(
        editor.shapes().len(),
        1,
        "Delete with keys selected deletes keys, not shapes"
    );
}

#[test]
fn interpolation_set_on_a_key_changes_the_in_betweens() {
    let (mut editor, id) = animated_rectangle();
    editor.frames(2);
    // The shape's summary row: a click selects the keys of every channel at that frame.
    editor.click(key_screen(&editor, id, None, 0));
    assert_eq!(editor.app.world().resource::<KeySelection>().len(), 3);
    act(&mut editor, EditorAction::SetKeyTiming(Timing::Step));
    assert_eq!(
        tracks(&editor, id).timing(Channel::Translation, 0),
        Some(Timing::Step)
    );
    editor.go_to(6);
    assert!(
        (x(&mut editor, id) - 0.0).abs() < 1e-3,
        "a step key holds its value"
    );
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    editor.frames(1);
    assert_eq!(
        tracks(&editor, id).timing(Channel::Translation, 0),
        Some(Timing::Linear)
    );
}

#[test]
fn editing_between_keys_keys_that_frame_and_leaves_the_neighbours() {
    let (mut editor, id) = animated_rectangle();
    let before = tracks(&editor, id);
    editor.go_to(6);
    let here = x(&mut editor, id);
    editor.drag_world(Vec2::new(here, 0.0), Vec2::new(here, 80.0));
    let after = tracks(&editor, id);
    assert_eq!(after.frames(Channel::Translation), vec![0, 6, 12]);
    let t0 = before.get::<TranslationTrack>().and_then(|t| t.sample(0.0));
    let t12 = before
        .get::<TranslationTrack>()
        .and_then(|t| t.sample(12.0));
    assert_eq!(
        after.get::<TranslationTrack>().and_then(|t| t.sample(0.0)),
        t0
    );
    assert_eq!(
        after.get::<TranslationTrack>().and_then(|t| t.sample(12.0)),
        t12
    );
    editor.go_to(0);
    editor.go_to(6);
    let y = editor.shapes()[0].transform.translation.y;
    assert!(
        (y - 80.0).abs() < 1e-2,
        "scrubbing back shows the edit: {y}"
    );
}

#[test]
fn auto_key_records_edits_of_still_shapes() {
    let mut editor = Editor::new();
    let shape = editor.draw_rectangle(Vec2::new(-50.0, -25.0), Vec2::new(50.0, 25.0));
    editor.use_tool(KeyCode::KeyV, Tool::Select);
    editor.drag_world(Vec2::new(10.0, 0.0), Vec2::new(60.0, 0.0));
    assert!(
        tracks(&editor, shape.id).is_empty(),
        "without auto-key an edit is just an edit"
    );
    act(&mut editor, EditorAction::ToggleAutoKey);
    editor.go_to(5);
    editor.drag_world(Vec2::new(60.0, 0.0), Vec2::new(90.0, 0.0));
    assert_eq!(
        tracks(&editor, shape.id).frames(Channel::Translation),
        vec![5]
    );
}

#[test]
fn a_deleted_shape_takes_its_keys_and_undo_brings_them_back() {
    let (mut editor, id) = animated_rectangle();
    let keys = tracks(&editor, id);
    editor.tap(KeyCode::Escape);
    let at = Vec2::new(x(&mut editor, id) + 20.0, 0.0);
    editor.click(editor.screen_of(at));
    assert_eq!(editor.selection(), vec![id]);
    editor.tap(KeyCode::Delete);
    assert!(editor.shapes().is_empty());
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert_eq!(tracks(&editor, id), keys);
}

#[test]
fn space_plays_and_pauses_but_not_after_a_space_pan() {
    let mut editor = Editor::new();
    editor.move_to(Vec2::new(500.0, 300.0));
    editor.tap(KeyCode::Space);
    assert!(editor.app.world().resource::<KeyframeClock>().is_playing());
    editor.tap(KeyCode::Space);
    assert!(!editor.app.world().resource::<KeyframeClock>().is_playing());
    editor.key_down(KeyCode::Space);
    editor.drag(Vec2::new(500.0, 300.0), Vec2::new(560.0, 330.0));
    editor.key_up(KeyCode::Space);
    assert!(!editor.app.world().resource::<KeyframeClock>().is_playing());
}

#[test]
fn bad_frame_rates_and_lengths_are_clamped_or_refused() {
    let mut editor = Editor::new();
    let settings = || inbetween::document::DocumentSettings::default();
    act(
        &mut editor,
        EditorAction::SetTiming {
            fps: 0.0,
            frames: 0,
        },
    );
    let s = editor
        .app
        .world()
        .resource::<inbetween::document::DocumentSettings>()
        .clone();
    assert_eq!((s.fps, s.frames), (1, 1));
    act(
        &mut editor,
        EditorAction::SetTiming {
            fps: f32::NAN,
            frames: 96,
        },
    );
    let s = editor
        .app
        .world()
        .resource::<inbetween::document::DocumentSettings>()
        .clone();
    assert_eq!((s.fps, s.frames), (1, 96), "NaN keeps the old rate");
    act(
        &mut editor,
        EditorAction::SetTiming {
            fps: 1.0e9,
            frames: 96,
        },
    );
    let s = editor
        .app
        .world()
        .resource::<inbetween::document::DocumentSettings>()
        .clone();
    assert_eq!(s.fps, 240);
    assert_eq!(editor.app.world().resource::<KeyframeClock>().fps(), 240);
    let _ = settings;
}

/// A document with more shapes than rows fit and a long length: the wheel scrolls the rows,
/// Ctrl+wheel zooms the frames about the pointer and Shift+wheel pans them, and the ruler still
/// seeks to the frame under the pointer.
#[test]
fn the_wheel_scrolls_rows_and_zooms_and_pans_frames() {
    let mut editor = Editor::new();
    let doc = inbetween::headless::generated_document(300, 400);
    let path = crate::harness::fresh_dir("timeline-nav").join("many.inb.ron");
    std::fs::write(&path, inbetween_scene::to_ron_string(&doc)).expect("write");
    inbetween::document_session::open_document(editor.app.world_mut(), &path).expect("opens");
    editor.frames(5);
    let before = layout(&editor);
    assert!(before.rows.len() >= 3, "{:?}", before.rows);
    let (first_row, _, row_y) = before.rows[0];

    // Down the rows.
    let over_keys = Vec2::new(before.x0 + 200.0, row_y + 20.0);
    editor.move_to(over_keys);
    editor.wheel(-3.0);
    editor.frames(3);
    let scrolled = layout(&editor);
    assert_ne!(scrolled.rows[0].0, first_row, "the rows scrolled");
    assert_eq!(
        scrolled.rows.len(),
        before.rows.len(),
        "as many rows in view"
    );

    // Zoom the frames about the pointer: more pixels per frame, the frame under it stays.
    let frame_under = scrolled.frame_at(over_keys.x);
    editor.key_down(KeyCode::ControlLeft);
    editor.wheel(3.0);
    editor.frames(3);
    editor.key_up(KeyCode::ControlLeft);
    let zoomed = layout(&editor);
    assert!(
        zoomed.px_per_frame > scrolled.px_per_frame * 1.2,
        "{} -> {}",
        scrolled.px_per_frame,
        zoomed.px_per_frame
    );
    assert!(
        zoomed.frame_at(over_keys.x).abs_diff(frame_under) <= 1,
        "frame under the pointer {frame_under} -> {}",
        zoomed.frame_at(over_keys.x)
    );

    // Pan later in time, then seek by the ruler to the frame under the pointer.
    editor.key_down(KeyCode::ShiftLeft);
    editor.wheel(-5.0);
    editor.frames(3);
    editor.key_up(KeyCode::ShiftLeft);
    settle(&mut editor);
    let panned = layout(&editor);
    assert!(
        panned.first_frame > zoomed.first_frame,
        "{} -> {}",
        zoomed.first_frame,
        panned.first_frame
    );
    let ruler_point = Vec2::new(over_keys.x, (panned.ruler[1] + panned.ruler[3]) / 2.0);
    let target = panned.frame_at(ruler_point.x);
    editor.click(ruler_point);
    editor.frames(2);
    assert_eq!(editor.current_frame(), target);
}

#[test]
fn bezier_from_the_key_menu_bends_the_in_betweens_and_one_undo_restores_the_bytes() {
    use inbetween::document_session::document_text;
    use inbetween::ui::timeline::timing_choices;
    use inbetween_keyframes::HandleKind;
    // The dope sheet's menu offers the graph editor's interpolations.
    let choices = timing_choices();
    for (label, timing) in [
        ("Constant", Timing::Step),
        ("Linear", Timing::Linear),
        ("Bezier (graph handles)", Timing::Bezier),
    ] {
        assert!(choices.contains(&(label, timing)), "{label}");
    }
    let (mut editor, id) = animated_rectangle();
    editor.frames(2);
    // The document holds the shape's live pose, so every text here is taken at frame 3.
    editor.go_to(3);
    let before = document_text(editor.app.world_mut());
    assert!(
        (x(&mut editor, id) - 60.0).abs() < 1e-3,
        "linear: a quarter of 240"
    );
    // Select the keys at frame 0 and leave them with Bezier, as the menu's entry does.
    editor.click(key_screen(&editor, id, None, 0));
    act(&mut editor, EditorAction::SetKeyTiming(Timing::Bezier));
    editor.go_to(3);
    // Automatic (clamped) handles are flat at the end keys: the cubic Hermite with zero end slopes,
    // 240 * (3 t^2 - 2 t^3) at t = 1/4.
    assert!(
        (x(&mut editor, id) - 37.5).abs() < 1e-2,
        "{}",
        x(&mut editor, id)
    );
    let bezier_text = document_text(editor.app.world_mut());
    assert_ne!(bezier_text, before);
    assert!(bezier_text.contains("Bezier"), "{bezier_text}");
    // Vector handles on both keys make the segment straight again.
    editor.click(key_screen(&editor, id, None, 12));
    editor.key_down(KeyCode::ShiftLeft);
    editor.click(key_screen(&editor, id, None, 0));
    editor.key_up(KeyCode::ShiftLeft);
    act(&mut editor, EditorAction::SetKeyHandles(HandleKind::Vector));
    editor.go_to(3);
    assert!(
        (x(&mut editor, id) - 60.0).abs() < 1e-2,
        "{}",
        x(&mut editor, id)
    );
    // One undo each: the handle kinds, then the interpolation, and every byte is back.
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    editor.frames(2);
    assert_eq!(document_text(editor.app.world_mut()), bezier_text);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    editor.frames(2);
    assert!((x(&mut editor, id) - 60.0).abs() < 1e-3);
    assert_eq!(document_text(editor.app.world_mut()), before);
}
