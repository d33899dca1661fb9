//! Baking to steps ("on twos") through the timeline's clicks and the Key menu's action, checked
//! against the smooth motion as a game samples it, and undone in one step.

use bevy::prelude::*;
use inbetween::actions::EditorAction;
use inbetween::animation::{Channel, KeySelection, TrackSet, tracks_of};
use inbetween::document::ShapeIndex;
use inbetween::document_session::{document_file, document_text};
use inbetween::export::frames::DocumentFrames;
use inbetween::tools::Tool;
use inbetween_keyframes::Timing;
use inbetween_keyframes::prelude::EaseFunction;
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

fn key_screen(editor: &Editor, id: ShapeId, frame: u32) -> Vec2 {
    editor.dope_sheet_key(id, frame)
}

/// World positions of the shape at `frames`, as a game computes them.
fn positions(editor: &mut Editor, id: ShapeId, frames: &[u32]) -> Vec<Vec2> {
    let file = document_file(editor.app.world_mut());
    let mut source = DocumentFrames::new(&file, Color::WHITE, false).expect("frames");
    frames
        .iter()
        .map(|f| {
            source
                .sample(f64::from(*f))
                .into_iter()
                .find(|s| s.id == id.0)
                .map(|s| s.translation.truncate())
                .expect("the shape")
        })
        .collect()
}

/// A rectangle keyed at 0 (easing in and out) and at 12, 240 units to the right.
fn eased_rectangle() -> (Editor, ShapeId) {
    let mut editor = Editor::new();
    let shape = editor.draw_rectangle(Vec2::new(-50.0, -25.0), Vec2::new(50.0, 25.0));
    editor.use_tool(KeyCode::KeyV, Tool::Select);
    editor.tap(KeyCode::KeyK);
    editor.go_to(12);
    editor.drag_world(Vec2::new(10.0, 10.0), Vec2::new(250.0, 10.0));
    assert_eq!(
        tracks(&editor, shape.id).frames(Channel::Translation),
        [0, 12]
    );
    editor.frames(2);
    editor.click(key_screen(&editor, shape.id, 0));
    act(
        &mut editor,
        EditorAction::SetKeyTiming(Timing::Ease(EaseFunction::CubicInOut)),
    );
    (editor, shape.id)
}

#[test]
fn bake_on_twos_keys_every_second_frame_holding_the_smooth_motion_and_undoes_in_one_step() {
    let (mut editor, id) = eased_rectangle();
    let before_text = document_text(editor.app.world_mut());
    let all: Vec<u32> = (0..=12).collect();
    let smooth = positions(&mut editor, id, &all);
    // The ease makes the in-betweens uneven: not a straight line in time.
    assert!((smooth[3].x - smooth[0].x) < 0.25 * (smooth[12].x - smooth[0].x) - 1.0);

    // Select the keys at 0 and 12 in the dope sheet, then Key > Bake on twos.
    editor.click(key_screen(&editor, id, 0));
    editor.key_down(KeyCode::ShiftLeft);
    editor.click(key_screen(&editor, id, 12));
    editor.key_up(KeyCode::ShiftLeft);
    assert!(editor.app.world().resource::<KeySelection>().len() >= 2);
    let history_before = editor
        .app
        .world()
        .resource::<inbetween::history::History>()
        .len();
    act(&mut editor, EditorAction::BakeKeys(2));
    let history = editor.app.world().resource::<inbetween::history::History>();
    assert_eq!(history.len(), history_before + 1, "one command");
    assert_eq!(history.undo_label().as_deref(), Some("Bake on Twos"));

    let baked = tracks(&editor, id);
    assert_eq!(
        baked.frames(Channel::Translation),
        [0, 2, 4, 6, 8, 10, 12],
        "a key on every second frame"
    );
    for f in [0, 2, 4, 6, 8, 10] {
        assert_eq!(
            baked.timing(Channel::Translation, f),
            Some(Timing::Step),
            "frame {f} is stepped"
        );
    }
    // The baked keys are the key selection now.
    assert_eq!(editor.app.world().resource::<KeySelection>().len(), 7);
    let stepped = positions(&mut editor, id, &all);
    for f in (0..=12).step_by(2) {
        assert!(
            stepped[f].distance(smooth[f]) < 1e-3,
            "frame {f}: baked {} vs smooth {}",
            stepped[f],
            smooth[f]
        );
    }
    for f in (1..12).step_by(2) {
        assert!(
            stepped[f].distance(smooth[f - 1]) < 1e-3,
            "frame {f} holds frame {}'s pose",
            f - 1
        );
    }

    // One undo: the document's bytes as they were.
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    editor.frames(1);
    assert_eq!(document_text(editor.app.world_mut()), before_text);
}

#[test]
fn unbake_switches_stepped_keys_back_to_linear_and_bad_requests_change_nothing() {
    let (mut editor, id) = eased_rectangle();
    // The shape selected and no keys: its whole tracks are baked, on threes.
    editor
        .app
        .world_mut()
        .resource_mut::<KeySelection>()
        .clear();
    act(&mut editor, EditorAction::BakeKeys(3));
    let baked = tracks(&editor, id);
    assert_eq!(baked.frames(Channel::Translation), [0, 3, 6, 9, 12]);
    act(&mut editor, EditorAction::UnbakeKeys);
    let unbaked = tracks(&editor, id);
    for f in [0, 3, 6, 9] {
        assert_eq!(
            unbaked.timing(Channel::Translation, f),
            Some(Timing::Linear)
        );
    }
    // Undo of the unbake gives the stepped keys back.
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    editor.frames(1);
    assert_eq!(tracks(&editor, id), baked);

    // A single key with nothing after it: nothing to bake, a message, no history entry.
    let text = document_text(editor.app.world_mut());
    let len = editor
        .app
        .world()
        .resource::<inbetween::history::History>()
        .len();
    editor.app.world_mut().resource_mut::<KeySelection>().0 = vec![(id, Channel::Translation, 12)];
    act(&mut editor, EditorAction::BakeKeys(2));
    assert_eq!(
        editor
            .app
            .world()
            .resource::<inbetween::history::History>()
            .len(),
        len
    );
    assert!(
        editor
            .last_error()
            .is_some_and(|e| e.contains("nothing to bake"))
    );
    // Keys of a deleted shape and an absurd N are harmless.
    editor.app.world_mut().resource_mut::<KeySelection>().0 = vec![
        (ShapeId(9999), Channel::Translation, 0),
        (id, Channel::Translation, 0),
        (id, Channel::Translation, 12),
    ];
    act(&mut editor, EditorAction::BakeKeys(u32::MAX));
    let t = tracks(&editor, id);
    assert_eq!(t.frames(Channel::Translation), [0, 12]);
    assert_ne!(
        document_text(editor.app.world_mut()),
        text,
        "baked on 1000s: one stepped key"
    );
}
