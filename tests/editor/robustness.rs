//! Bad input: non-finite and huge values, commands on shapes that are gone, undo past the start.

use bevy::prelude::*;
use inbetween::history::{Change, EditorCommand, History, SubmitCommand};
use inbetween_shapes::{Shape, ShapeId};

use crate::harness::Editor;

fn submit(editor: &mut Editor, command: EditorCommand) {
    editor
        .app
        .world_mut()
        .write_message(SubmitCommand::record(command));
    editor.frames(1);
}

#[test]
fn non_finite_values_are_refused_and_nothing_changes() {
    let mut editor = Editor::new();
    let shape = editor.draw_rectangle(Vec2::ZERO, Vec2::new(40.0, 30.0));
    let history_len = editor.app.world().resource::<History>().len();
    let mut bad = shape.transform;
    bad.translation.x = f32::NAN;
    submit(
        &mut editor,
        EditorCommand::SetTransforms(vec![Change {
            id: shape.id,
            before: shape.transform,
            after: bad,
        }]),
    );
    let mut zero = shape.transform;
    zero.scale = Vec3::new(0.0, 1.0, 1.0);
    submit(
        &mut editor,
        EditorCommand::SetTransforms(vec![Change {
            id: shape.id,
            before: shape.transform,
            after: zero,
        }]),
    );
    let huge = Shape::Quad {
        vertices: [Vec2::splat(f32::INFINITY); 4],
    };
    submit(
        &mut editor,
        EditorCommand::SetShapes(vec![Change {
            id: shape.id,
            before: shape.shape.clone(),
            after: huge,
        }]),
    );
    assert_eq!(editor.only_shape(), shape);
    let history = editor.app.world().resource::<History>();
    assert_eq!(
        history.len(),
        history_len,
        "refused commands are not recorded"
    );
    assert!(history.last_error.is_some(), "the refusal is reported");
}

#[test]
fn a_command_on_a_deleted_shape_is_an_error_not_a_panic() {
    let mut editor = Editor::new();
    let shape = editor.draw_rectangle(Vec2::ZERO, Vec2::new(40.0, 30.0));
    editor.tap(KeyCode::Delete);
    assert!(editor.shapes().is_empty());
    submit(
        &mut editor,
        EditorCommand::SetFills(vec![Change {
            id: shape.id,
            before: shape.fill,
            after: Color::BLACK,
        }]),
    );
    submit(
        &mut editor,
        EditorCommand::DeleteShapes {
            ids: vec![ShapeId(999)],
            deleted: Vec::new(),
            chains: Vec::new(),
        },
    );
    assert!(editor.shapes().is_empty());
    assert!(
        editor
            .app
            .world()
            .resource::<History>()
            .last_error
            .is_some()
    );
}

#[test]
fn undo_and_redo_past_the_ends_do_nothing() {
    let mut editor = Editor::new();
    for _ in 0..3 {
        editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    }
    editor.draw_rectangle(Vec2::ZERO, Vec2::new(40.0, 30.0));
    for _ in 0..3 {
        editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    }
    assert!(editor.shapes().is_empty());
    for _ in 0..3 {
        editor.chord(KeyCode::ControlLeft, KeyCode::KeyY);
    }
    assert_eq!(editor.shapes().len(), 1);
}

#[test]
fn a_group_that_fails_halfway_leaves_nothing_behind() {
    let mut editor = Editor::new();
    let shape = editor.draw_rectangle(Vec2::ZERO, Vec2::new(40.0, 30.0));
    let mut moved = shape.transform;
    moved.translation.x += 100.0;
    submit(
        &mut editor,
        EditorCommand::Group {
            label: "Broken".into(),
            commands: vec![
                EditorCommand::SetTransforms(vec![Change {
                    id: shape.id,
                    before: shape.transform,
                    after: moved,
                }]),
                EditorCommand::SetFills(vec![Change {
                    id: ShapeId(12345),
                    before: Color::WHITE,
                    after: Color::BLACK,
                }]),
            ],
        },
    );
    assert_eq!(editor.only_shape(), shape, "the first part was rolled back");
}

#[test]
fn clicks_and_drags_far_outside_the_page_are_harmless() {
    let mut editor = Editor::new();
    editor.tap(KeyCode::KeyV);
    for _ in 0..30 {
        editor.tap(KeyCode::Minus);
    }
    let canvas = editor.view().viewport;
    editor.drag(canvas.min + Vec2::splat(2.0), canvas.max - Vec2::splat(2.0));
    editor.tap(KeyCode::KeyR);
    editor.drag(canvas.min + Vec2::splat(2.0), canvas.max - Vec2::splat(2.0));
    let zoom = editor.view().zoom;
    let shapes = editor.shapes();
    assert_eq!(
        shapes.len(),
        1,
        "the marquee drew nothing, the rectangle tool one shape"
    );
    let s = &shapes[0];
    assert!(s.transform.is_finite() && s.shape.is_finite(), "{s:?}");
    let size = s.shape.local_bounds().size() * s.transform.scale.truncate();
    let expected = (canvas.size() - Vec2::splat(4.0)) / zoom;
    assert!(
        (size - expected).abs().max_element() <= expected.max_element() * 1e-3,
        "the rectangle spans the drag: {size} vs {expected}"
    );
}
