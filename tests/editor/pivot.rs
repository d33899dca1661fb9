//! Moving the pivot: Alt+drag on its marker, the drawing (and its children) staying put at every
//! frame of an animation, one undo; a plain drag on the marker moves the shape.

use bevy::prelude::*;
use inbetween::document_session::document_text;
use inbetween::tools::Tool;
use inbetween_keyframes::KeyframeClock;
use inbetween_shapes::ShapeId;

use crate::harness::{Editor, assert_near};

/// World point of a shape's local point, through its propagated `GlobalTransform`.
fn world_point(editor: &Editor, id: ShapeId, local: Vec2) -> Vec2 {
    editor
        .global(id)
        .transform_point(local.extend(0.0))
        .truncate()
}

/// Shows `frame` (as the timeline's scrub does) and lets sampling and propagation run.
fn show_frame(editor: &mut Editor, frame: u32) {
    editor
        .app
        .world_mut()
        .resource_mut::<KeyframeClock>()
        .seek_frame(frame);
    editor.frames(1);
}

/// The world outlines of `ids` at every frame of the document.
fn outlines(editor: &mut Editor, ids: &[ShapeId], frames: u32) -> Vec<Vec<[Vec2; 4]>> {
    (0..frames)
        .map(|f| {
            show_frame(editor, f);
            ids.iter().map(|id| editor.global_corners(*id)).collect()
        })
        .collect()
}

/// Drags the rotate handle of the selected (single) shape `id` by `angle` radians about its pivot.
fn rotate(editor: &mut Editor, id: ShapeId, angle: f32) {
    let b = editor
        .app
        .world()
        .get::<inbetween_shapes::Shape>(editor.entity(id))
        .expect("a shape")
        .local_bounds();
    let top = world_point(editor, id, Vec2::new(b.center().x, b.max.y));
    let pivot = world_point(editor, id, Vec2::ZERO);
    let up = (world_point(editor, id, Vec2::new(b.center().x, b.max.y + 1.0)) - top).normalize();
    let handle = top + up * 28.0 / editor.view().zoom;
    let target = pivot + Vec2::from_angle(angle).rotate(handle - pivot);
    editor.drag_world(handle, target);
}

#[test]
fn an_alt_drag_of_the_pivot_keeps_the_animated_drawing_still_at_every_frame() {
    let mut editor = Editor::new();
    let parent = editor
        .draw_rectangle(Vec2::new(-250.0, -50.0), Vec2::new(-50.0, 50.0))
        .id;
    let child = editor
        .draw_rectangle(Vec2::new(100.0, -30.0), Vec2::new(220.0, 30.0))
        .id;
    // Link the child to the parent with the joint tool.
    editor.use_tool(KeyCode::KeyJ, Tool::Joint);
    editor.click(editor.screen_of(Vec2::new(-150.0, 0.0)));
    editor.click(editor.screen_of(Vec2::new(160.0, 0.0)));
    assert_eq!(editor.parent_of(child), Some(parent));
    editor.use_tool(KeyCode::KeyV, Tool::Select);

    // Key both at frame 0.
    editor.click(editor.screen_of(Vec2::new(-200.0, 30.0)));
    assert_eq!(editor.selection(), vec![parent]);
    editor.tap(KeyCode::KeyK);
    editor.click(editor.screen_of(Vec2::new(200.0, 20.0)));
    assert_eq!(editor.selection(), vec![child]);
    editor.tap(KeyCode::KeyK);

    // At frame 24: the parent somewhere else, turned; the child moved along it.
    for _ in 0..24 {
        editor.tap(KeyCode::ArrowRight);
    }
    assert_eq!(
        editor.app.world().resource::<KeyframeClock>().frame(),
        24,
        "the playhead is at frame 24"
    );
    editor.click(editor.screen_of(Vec2::new(-200.0, 30.0)));
    assert_eq!(editor.selection(), vec![parent]);
    editor.drag_world(Vec2::new(-200.0, 30.0), Vec2::new(-80.0, 90.0));
    editor.frames(1);
    rotate(&mut editor, parent, 0.7);
    editor.frames(1);
    let child_body = world_point(&editor, child, Vec2::new(40.0, 15.0));
    editor.click(editor.screen_of(child_body));
    assert_eq!(editor.selection(), vec![child]);
    editor.drag_world(child_body, child_body + Vec2::new(0.0, 40.0));
    editor.frames(1);

    let frames = editor
        .app
        .world()
        .resource::<inbetween::document::DocumentSettings>()
        .frames;
    let ids = [parent, child];
    let before = outlines(&mut editor, &ids, frames);
    assert!(
        before[0][0][0].distance(before[24][0][0]) > 50.0,
        "the parent is animated"
    );

    // Alt+drag the parent's pivot at frame 24.
    show_frame(&mut editor, 24);
    let body = world_point(&editor, parent, Vec2::new(-60.0, 30.0));
    editor.click(editor.screen_of(body));
    assert_eq!(editor.selection(), vec![parent]);
    let text = document_text(editor.app.world_mut());
    let undo_depth = editor
        .app
        .world()
        .resource::<inbetween::history::History>()
        .len();
    let pivot = world_point(&editor, parent, Vec2::ZERO);
    let target = pivot + Vec2::new(70.0, -35.0);
    editor.key_down(KeyCode::AltLeft);
    editor.drag_world(pivot, target);
    editor.key_up(KeyCode::AltLeft);
    editor.frames(1);
    assert_near(world_point(&editor, parent, Vec2::ZERO), target, 1e-2);
    assert_eq!(
        editor
            .app
            .world()
            .resource::<inbetween::history::History>()
            .len(),
        undo_depth + 1,
        "one history entry"
    );

    let after = outlines(&mut editor, &ids, frames);
    for (f, (a, b)) in before.iter().zip(&after).enumerate() {
        for (shape, (a, b)) in a.iter().zip(b).enumerate() {
            for (p, q) in a.iter().zip(b) {
                assert!(
                    p.distance(*q) <= 1e-3,
                    "frame {f}, shape {shape}: {p} moved to {q}"
                );
            }
        }
    }

    // One undo puts the document back exactly.
    show_frame(&mut editor, 24);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    editor.frames(1);
    assert_eq!(document_text(editor.app.world_mut()), text);
}

#[test]
fn a_plain_drag_on_the_pivot_marker_moves_the_shape() {
    let mut editor = Editor::new();
    let shape = editor.draw_rectangle(Vec2::new(-100.0, -50.0), Vec2::new(100.0, 50.0));
    editor.use_tool(KeyCode::KeyV, Tool::Select);
    editor.click(editor.screen_of(Vec2::new(50.0, 20.0)));
    assert_eq!(editor.selection(), vec![shape.id]);
    let pivot = shape.transform.translation.truncate();
    editor.drag_world(pivot, pivot + Vec2::new(40.0, 25.0));
    let moved = editor.only_shape();
    assert_near(
        moved.transform.translation.truncate(),
        pivot + Vec2::new(40.0, 25.0),
        1e-2,
    );
    assert_eq!(
        moved.shape, shape.shape,
        "the pivot stays where it is on the shape"
    );
}

#[test]
fn the_status_line_tells_how_to_move_the_pivot() {
    assert!(Tool::Select.hint().contains("Alt+drag the pivot"));
}
