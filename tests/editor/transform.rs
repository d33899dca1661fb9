//! Selecting and transforming shapes with the select tool, and editing vertices.

use bevy::prelude::*;
use inbetween::tools::Tool;
use inbetween::tools::frame::{ROTATION_SNAP, angle_of};
use inbetween_shapes::Shape;

use crate::harness::{Editor, assert_near, world_corners};

/// A rectangle from (-100, -50) to (100, 50), with the select tool active.
fn editor_with_rectangle() -> (Editor, inbetween::document::ShapeData) {
    let mut editor = Editor::new();
    let shape = editor.draw_rectangle(Vec2::new(-100.0, -50.0), Vec2::new(100.0, 50.0));
    editor.use_tool(KeyCode::KeyV, Tool::Select);
    (editor, shape)
}

/// Drags the rotate handle of a single selected shape by `angle` radians about its pivot.
fn rotate_by(editor: &mut Editor, angle: f32, shift: bool) {
    let shape = editor.only_shape();
    let corners = world_corners(&shape);
    let top_mid = (corners[2] + corners[3]) * 0.5;
    let pivot = shape.transform.translation.truncate();
    let up = (top_mid - pivot).normalize();
    // The handle sits 28 pixels above the top side.
    let handle = top_mid + up * 28.0 / editor.view().zoom;
    let target = pivot + Vec2::from_angle(angle).rotate(handle - pivot);
    if shift {
        editor.key_down(KeyCode::ShiftLeft);
    }
    editor.drag_world(handle, target);
    if shift {
        editor.key_up(KeyCode::ShiftLeft);
    }
}

#[test]
fn click_selects_by_exact_geometry_not_bounding_box() {
    let mut editor = Editor::new();
    editor.use_tool(KeyCode::KeyE, Tool::Ellipse);
    editor.drag_world(Vec2::new(-100.0, -100.0), Vec2::new(100.0, 100.0));
    let id = editor.only_shape().id;
    editor.use_tool(KeyCode::KeyV, Tool::Select);
    editor.tap(KeyCode::Escape);
    assert!(editor.selection().is_empty(), "Escape clears the selection");
    // Inside the bounding box, outside the circle.
    let corner = editor.screen_of(Vec2::new(90.0, 90.0));
    editor.click(corner);
    assert!(editor.selection().is_empty());
    let centre = editor.screen_of(Vec2::new(10.0, -20.0));
    editor.click(centre);
    assert_eq!(editor.selection(), vec![id]);
}

#[test]
fn shift_click_adds_and_box_select_picks_enclosed_shapes() {
    let mut editor = Editor::new();
    let a = editor.draw_rectangle(Vec2::new(-300.0, -50.0), Vec2::new(-200.0, 50.0));
    let b = editor.draw_rectangle(Vec2::new(200.0, -50.0), Vec2::new(300.0, 50.0));
    editor.use_tool(KeyCode::KeyV, Tool::Select);
    editor.click(editor.screen_of(Vec2::new(-250.0, 0.0)));
    assert_eq!(editor.selection(), vec![a.id]);
    editor.key_down(KeyCode::ShiftLeft);
    editor.click(editor.screen_of(Vec2::new(250.0, 0.0)));
    editor.key_up(KeyCode::ShiftLeft);
    assert_eq!(editor.selection(), vec![a.id, b.id]);
    // A click on empty canvas clears; a box around the right one selects only it.
    editor.click(editor.screen_of(Vec2::new(0.0, 200.0)));
    assert!(editor.selection().is_empty());
    editor.drag_world(Vec2::new(150.0, -100.0), Vec2::new(350.0, 100.0));
    assert_eq!(editor.selection(), vec![b.id]);
}

#[test]
fn dragging_the_body_translates_and_is_one_undo_step() {
    let (mut editor, shape) = editor_with_rectangle();
    editor.drag_world(Vec2::new(10.0, 10.0), Vec2::new(110.0, -40.0));
    let moved = editor.only_shape();
    assert_near(
        moved.transform.translation.truncate(),
        shape.transform.translation.truncate() + Vec2::new(100.0, -50.0),
        1e-2,
    );
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert_eq!(
        editor.only_shape().transform,
        shape.transform,
        "one undo undoes the whole drag"
    );
    editor.key_down(KeyCode::ControlLeft);
    editor.chord(KeyCode::ShiftLeft, KeyCode::KeyZ);
    editor.key_up(KeyCode::ControlLeft);
    assert_eq!(
        editor.only_shape().transform,
        moved.transform,
        "Ctrl+Shift+Z redoes it"
    );
}

#[test]
fn corner_drag_on_a_rotated_shape_keeps_the_opposite_corner() {
    let (mut editor, _) = editor_with_rectangle();
    rotate_by(&mut editor, 0.6, false);
    let rotated = editor.only_shape();
    assert!(
        (angle_of(&rotated.transform) - 0.6).abs() < 1e-2,
        "rotated by the handle: {}",
        angle_of(&rotated.transform)
    );
    let corners = world_corners(&rotated);
    // Drag the top-right corner handle outwards along the shape's own axes.
    let target =
        corners[2] + Vec2::from_angle(angle_of(&rotated.transform)).rotate(Vec2::new(60.0, 35.0));
    editor.drag_world(corners[2], target);
    let scaled = editor.only_shape();
    let after = world_corners(&scaled);
    assert_near(after[0], corners[0], 1e-4);
    assert_near(after[2], target, 0.05);
    assert!(scaled.transform.scale.x > 1.0 && scaled.transform.scale.y > 1.0);
}

#[test]
fn side_drag_with_alt_scales_about_the_centre() {
    let (mut editor, shape) = editor_with_rectangle();
    let right_mid = Vec2::new(100.0, 0.0);
    editor.key_down(KeyCode::AltLeft);
    editor.drag_world(right_mid, Vec2::new(150.0, 30.0));
    editor.key_up(KeyCode::AltLeft);
    let scaled = editor.only_shape();
    assert_near(
        scaled.transform.translation.truncate(),
        shape.transform.translation.truncate(),
        1e-3,
    );
    assert!(
        (scaled.transform.scale.x - 1.5).abs() < 1e-2,
        "{}",
        scaled.transform.scale
    );
    assert!(
        (scaled.transform.scale.y - 1.0).abs() < 1e-6,
        "a side handle leaves the other axis"
    );
}

#[test]
fn shift_rotation_snaps_to_15_degrees() {
    let (mut editor, _) = editor_with_rectangle();
    rotate_by(&mut editor, 0.5, true);
    let angle = angle_of(&editor.only_shape().transform);
    let steps = angle / ROTATION_SNAP;
    assert!(
        (steps - steps.round()).abs() < 1e-4,
        "angle {} is not a multiple of 15 degrees",
        angle.to_degrees()
    );
    assert!((angle.to_degrees() - 30.0).abs() < 1e-3);
}

#[test]
fn moving_the_pivot_keeps_the_shape_in_place() {
    let (mut editor, shape) = editor_with_rectangle();
    let before = world_corners(&shape);
    editor.key_down(KeyCode::AltLeft);
    editor.drag_world(Vec2::ZERO, Vec2::new(-60.0, 20.0));
    editor.key_up(KeyCode::AltLeft);
    let moved = editor.only_shape();
    assert_near(
        moved.transform.translation.truncate(),
        Vec2::new(-60.0, 20.0),
        1e-2,
    );
    for (a, b) in before.iter().zip(world_corners(&moved)) {
        assert_near(*a, b, 1e-3);
    }
    // Rotation now turns about the new pivot.
    rotate_by(&mut editor, 0.3, false);
    assert_near(
        editor.only_shape().transform.translation.truncate(),
        Vec2::new(-60.0, 20.0),
        1e-2,
    );
}

#[test]
fn several_shapes_move_scale_and_rotate_together() {
    let mut editor = Editor::new();
    editor.draw_rectangle(Vec2::new(-300.0, -50.0), Vec2::new(-200.0, 50.0));
    editor.draw_rectangle(Vec2::new(200.0, -50.0), Vec2::new(300.0, 50.0));
    editor.use_tool(KeyCode::KeyV, Tool::Select);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyA);
    assert_eq!(editor.selection().len(), 2);
    editor.drag_world(Vec2::new(-250.0, 0.0), Vec2::new(-250.0, 100.0));
    let shapes = editor.shapes();
    assert_near(
        shapes[0].transform.translation.truncate(),
        Vec2::new(-250.0, 100.0),
        1e-2,
    );
    assert_near(
        shapes[1].transform.translation.truncate(),
        Vec2::new(250.0, 100.0),
        1e-2,
    );
    // Right side of the group box, dragged to double the width about the left side.
    editor.drag_world(Vec2::new(300.0, 100.0), Vec2::new(900.0, 100.0));
    let shapes = editor.shapes();
    assert_near(world_corners(&shapes[0])[0], Vec2::new(-300.0, 50.0), 1e-2);
    assert_near(world_corners(&shapes[1])[2], Vec2::new(900.0, 150.0), 0.05);
}

#[test]
fn vertex_drag_moves_only_that_vertex() {
    let (mut editor, shape) = editor_with_rectangle();
    editor.use_tool(KeyCode::KeyA, Tool::Vertex);
    let Shape::Quad { vertices: before } = shape.shape else {
        panic!("a quad")
    };
    let top_right = Vec2::new(100.0, 50.0);
    editor.drag_world(top_right, Vec2::new(140.0, 90.0));
    let Shape::Quad { vertices: after } = editor.only_shape().shape else {
        panic!("still a quad")
    };
    let moved: Vec<usize> = (0..4).filter(|i| before[*i] != after[*i]).collect();
    assert_eq!(
        moved.len(),
        1,
        "exactly one vertex moved: {before:?} -> {after:?}"
    );
    assert_near(
        after[moved[0]] + shape.transform.translation.truncate(),
        Vec2::new(140.0, 90.0),
        1e-2,
    );
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert_eq!(editor.only_shape().shape, shape.shape);
}

#[test]
fn escape_during_a_drag_puts_the_shape_back() {
    let (mut editor, shape) = editor_with_rectangle();
    let from = editor.screen_of(Vec2::new(10.0, 10.0));
    editor.move_to(from);
    editor.press(MouseButton::Left);
    editor.move_to(from + Vec2::new(80.0, 40.0));
    assert_ne!(
        editor.only_shape().transform,
        shape.transform,
        "the drag previews live"
    );
    editor.tap(KeyCode::Escape);
    editor.release(MouseButton::Left);
    assert_eq!(editor.only_shape().transform, shape.transform);
}

#[test]
fn delete_removes_the_selection_and_undo_brings_it_back() {
    let (mut editor, shape) = editor_with_rectangle();
    editor.click(editor.screen_of(Vec2::ZERO + Vec2::new(20.0, 0.0)));
    editor.tap(KeyCode::Delete);
    assert!(editor.shapes().is_empty());
    assert!(editor.selection().is_empty());
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert_eq!(editor.only_shape(), shape);
}

#[test]
fn fill_tool_colours_the_clicked_shape() {
    let (mut editor, shape) = editor_with_rectangle();
    let colour = Color::srgb(1.0, 0.0, 0.5);
    editor
        .app
        .world_mut()
        .resource_mut::<inbetween::tools::ToolSettings>()
        .fill = colour;
    editor.use_tool(KeyCode::KeyF, Tool::Fill);
    editor.click(editor.screen_of(Vec2::new(-80.0, 40.0)));
    assert_eq!(editor.only_shape().fill, colour);
    assert_ne!(shape.fill, colour);
}
