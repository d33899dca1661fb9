//! Shortcuts come from key events with the modifiers held when each key went down, and an idle
//! editor asks for no frames.

use bevy::input::ButtonState;
use bevy::prelude::*;
use bevy::window::RequestRedraw;
use inbetween::document_session::document_text;

use crate::harness::Editor;

#[test]
fn a_chord_pressed_and_released_within_one_frame_still_works() {
    let mut editor = Editor::new();
    editor.draw_rectangle(Vec2::ZERO, Vec2::new(40.0, 30.0));
    let drawn = document_text(editor.app.world_mut());
    // Ctrl+Z in one frame: Ctrl is up again by the frame's end, but it was down with Z.
    editor.chord_in_one_frame(KeyCode::ControlLeft, KeyCode::KeyZ);
    editor.frames(1);
    assert!(editor.shapes().is_empty(), "undone");
    // Shift joins Ctrl for redo, all four presses and releases in one frame.
    for (key, state) in [
        (KeyCode::ControlLeft, ButtonState::Pressed),
        (KeyCode::ShiftLeft, ButtonState::Pressed),
        (KeyCode::KeyZ, ButtonState::Pressed),
        (KeyCode::KeyZ, ButtonState::Released),
        (KeyCode::ShiftLeft, ButtonState::Released),
        (KeyCode::ControlLeft, ButtonState::Released),
    ] {
        editor.send_key(key, state);
    }
    editor.frames(2);
    assert_eq!(document_text(editor.app.world_mut()), drawn, "redone");
    // Z after Ctrl went up in the same frame is a plain Z: no undo.
    for (key, state) in [
        (KeyCode::ControlLeft, ButtonState::Pressed),
        (KeyCode::ControlLeft, ButtonState::Released),
        (KeyCode::KeyZ, ButtonState::Pressed),
        (KeyCode::KeyZ, ButtonState::Released),
    ] {
        editor.send_key(key, state);
    }
    editor.frames(2);
    assert_eq!(document_text(editor.app.world_mut()), drawn, "a plain Z");
    // A held Ctrl across frames works as before.
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert!(editor.shapes().is_empty(), "undone with a held Ctrl");
}

fn redraws_requested(editor: &Editor) -> usize {
    editor
        .app
        .world()
        .resource::<Messages<RequestRedraw>>()
        .iter_current_update_messages()
        .count()
}

#[test]
fn an_idle_editor_asks_for_no_frames_and_playback_asks_for_every_one() {
    let mut editor = Editor::new();
    editor.draw_rectangle(Vec2::ZERO, Vec2::new(40.0, 30.0));
    // Let egui's animations (a button's hover fade) end.
    editor.frames(60);
    for _ in 0..10 {
        editor.frames(1);
        assert_eq!(redraws_requested(&editor), 0, "idle");
    }
    editor.tap(KeyCode::Space);
    let start = editor.current_frame();
    for _ in 0..10 {
        editor.frames(1);
        assert!(redraws_requested(&editor) > 0, "playing");
    }
    assert!(editor.current_frame() > start, "the playhead moved");
    editor.tap(KeyCode::Space);
    editor.frames(60);
    for _ in 0..10 {
        editor.frames(1);
        assert_eq!(redraws_requested(&editor), 0, "paused");
    }
}

fn wait_of(editor: &Editor) -> std::time::Duration {
    match editor
        .app
        .world()
        .resource::<bevy::winit::WinitSettings>()
        .focused_mode
    {
        bevy::winit::UpdateMode::Reactive { wait, .. } => wait,
        other => panic!("the editor spins: {other:?}"),
    }
}

/// The window loop sleeps until input, or until the autosave has a change to write: an
/// unchanged document sets no timer, an unsaved change one no longer than the interval.
#[test]
fn the_idle_wait_is_the_autosave_when_there_is_a_change_to_protect() {
    use inbetween::redraw::IDLE_WAKE;
    let dir = crate::harness::fresh_dir("idle-wait");
    let interval = std::time::Duration::from_secs(10);
    let mut app = inbetween::headless::headless_editor(
        crate::harness::WINDOW.as_uvec2(),
        inbetween::document_session::Autosave::in_folder(Some(dir.clone()), interval),
        None,
    );
    app.insert_resource(inbetween::redraw::update_mode());
    let mut editor = Editor::with_app(app);
    editor.frames(2);
    assert_eq!(wait_of(&editor), IDLE_WAKE, "nothing to protect");
    editor.draw_rectangle(Vec2::ZERO, Vec2::new(40.0, 30.0));
    let wait = wait_of(&editor);
    assert!(
        wait <= interval && wait > std::time::Duration::ZERO,
        "an unsaved change wakes for the autosave: {wait:?}"
    );
    editor
        .app
        .world_mut()
        .write_message(inbetween::actions::EditorAction::SaveTo(
            dir.join("saved.inb.ron"),
        ));
    editor.frames(2);
    assert_eq!(wait_of(&editor), IDLE_WAKE, "saved: nothing to protect");
}
