//! Every gesture, cancelled halfway (Escape, or the window losing focus), leaves the document's
//! bytes as they were and nothing on the history: the one edit session every tool drag and panel
//! gesture goes through.

use bevy::prelude::*;
use bevy::window::WindowFocused;
use inbetween::history::History;
use inbetween::tools::Tool;
use inbetween_keyframes::Channel;
use inbetween_shapes::ShapeId;

use crate::harness::{Editor, world_corners};

fn document_bytes(editor: &mut Editor) -> String {
    let doc = inbetween::document_session::document_file(editor.app.world_mut());
    inbetween_scene::to_ron_string(&doc)
}

fn history_len(editor: &Editor) -> usize {
    editor.app.world().resource::<History>().len()
}

/// How a gesture is abandoned.
#[derive(Clone, Copy, Debug)]
enum Abandon {
    Escape,
    FocusLost,
}

fn abandon(editor: &mut Editor, how: Abandon) {
    match how {
        Abandon::Escape => editor.tap(KeyCode::Escape),
        Abandon::FocusLost => {
            let window = editor.window();
            editor.send(WindowFocused {
                window,
                focused: false,
            });
            editor.frames(1);
        }
    }
}

/// Presses at `from` (screen), moves halfway to `to` in steps, checks the preview changed the
/// document, abandons, moves on, releases, and checks the bytes and the history are as before.
fn cancelled_halfway(editor: &mut Editor, what: &str, from: Vec2, to: Vec2, how: Abandon) {
    editor.frames(1);
    let bytes = document_bytes(editor);
    let history = history_len(editor);
    editor.move_to(from);
    editor.press(MouseButton::Left);
    for i in 1..=4 {
        editor.move_to(from.lerp(to, i as f32 / 8.0));
    }
    editor.frames(1);
    assert_ne!(
        document_bytes(editor),
        bytes,
        "{what}: the drag previews live"
    );
    abandon(editor, how);
    // The rest of the drag changes nothing.
    editor.move_to(to);
    editor.release(MouseButton::Left);
    editor.frames(2);
    assert!(
        document_bytes(editor) == bytes,
        "{what} ({how:?}): the document is not back to its bytes"
    );
    assert_eq!(history_len(editor), history, "{what} ({how:?}): recorded");
}

fn rectangle() -> (Editor, ShapeId) {
    let mut editor = Editor::new();
    let shape = editor.draw_rectangle(Vec2::new(-100.0, -50.0), Vec2::new(100.0, 50.0));
    editor.use_tool(KeyCode::KeyV, Tool::Select);
    editor.click(editor.screen_of(Vec2::new(20.0, 0.0)));
    assert_eq!(editor.selection(), vec![shape.id]);
    (editor, shape.id)
}

#[test]
fn every_canvas_gesture_cancelled_halfway_changes_nothing() {
    for how in [Abandon::Escape, Abandon::FocusLost] {
        let (mut editor, _) = rectangle();
        let s = |e: &Editor, p: Vec2| e.screen_of(p);
        let (from, to) = (
            s(&editor, Vec2::new(20.0, 10.0)),
            s(&editor, Vec2::new(220.0, 110.0)),
        );
        cancelled_halfway(&mut editor, "move", from, to, how);

        let corners = world_corners(&editor.only_shape());
        let (from, to) = (
            s(&editor, corners[2]),
            s(&editor, corners[2] + Vec2::new(200.0, 120.0)),
        );
        cancelled_halfway(&mut editor, "scale", from, to, how);

        // The rotate handle sits 28 pixels above the top side.
        let top = (corners[2] + corners[3]) * 0.5 + Vec2::Y * 28.0 / editor.view().zoom;
        let (from, to) = (s(&editor, top), s(&editor, Vec2::new(300.0, 0.0)));
        cancelled_halfway(&mut editor, "rotate", from, to, how);

        editor.key_down(KeyCode::AltLeft);
        let (from, to) = (s(&editor, Vec2::ZERO), s(&editor, Vec2::new(-120.0, 40.0)));
        cancelled_halfway(&mut editor, "pivot", from, to, how);
        editor.key_up(KeyCode::AltLeft);

        editor.use_tool(KeyCode::KeyA, Tool::Vertex);
        let (from, to) = (
            s(&editor, Vec2::new(100.0, 50.0)),
            s(&editor, Vec2::new(180.0, 130.0)),
        );
        cancelled_halfway(&mut editor, "vertex", from, to, how);
    }
}

#[test]
fn an_ik_drag_cancelled_halfway_changes_nothing() {
    for how in [Abandon::Escape, Abandon::FocusLost] {
        let mut editor = Editor::new();
        let centres = [
            Vec2::new(0.0, 0.0),
            Vec2::new(150.0, 0.0),
            Vec2::new(270.0, 0.0),
        ];
        for c in centres {
            editor.draw_rectangle(c - Vec2::splat(20.0), c + Vec2::splat(20.0));
        }
        editor.use_tool(KeyCode::KeyJ, Tool::Joint);
        for pair in centres.windows(2) {
            editor.click(editor.screen_of(pair[0]));
            editor.click(editor.screen_of(pair[1]));
        }
        editor.use_tool(KeyCode::KeyI, Tool::IkHandle);
        let (from, to) = (
            editor.screen_of(centres[2]),
            editor.screen_of(Vec2::new(100.0, 300.0)),
        );
        cancelled_halfway(&mut editor, "IK handle", from, to, how);
    }
}

#[test]
fn a_timeline_retime_cancelled_halfway_changes_nothing() {
    for how in [Abandon::Escape, Abandon::FocusLost] {
        let (mut editor, id) = rectangle();
        editor.tap(KeyCode::KeyK);
        editor.go_to(12);
        editor.drag_world(Vec2::new(10.0, 10.0), Vec2::new(250.0, 10.0));
        editor.frames(2);
        let from = editor.dope_sheet_key(id, 12);
        let to = editor.dope_sheet_key(id, 36);
        cancelled_halfway(&mut editor, "retime", from, to, how);
        let keys = inbetween::animation::tracks_of(editor.app.world(), editor.entity(id));
        assert_eq!(keys.frames(Channel::Translation), vec![0, 12]);
    }
}
