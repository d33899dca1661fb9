//! Drawing shapes with the rectangle and ellipse tools.

use bevy::prelude::*;
use inbetween::tools::Tool;
use inbetween_shapes::Shape;

use crate::harness::{Editor, assert_near, world_corners};

#[test]
fn a_drag_draws_a_rectangle_with_the_dragged_corners() {
    let mut editor = Editor::new();
    let (a, b) = (Vec2::new(-200.0, -100.0), Vec2::new(150.0, 120.0));
    let shape = editor.draw_rectangle(a, b);
    let corners = world_corners(&shape);
    assert_near(corners[0], a, 1e-2);
    assert_near(corners[2], b, 1e-2);
    assert!(matches!(shape.shape, Shape::Quad { .. }));
    assert_eq!(
        editor.selection(),
        vec![shape.id],
        "the new shape is selected"
    );
}

#[test]
fn dragging_up_and_left_also_works() {
    let mut editor = Editor::new();
    let (a, b) = (Vec2::new(100.0, 100.0), Vec2::new(-50.0, -20.0));
    let shape = editor.draw_rectangle(a, b);
    let corners = world_corners(&shape);
    assert_near(corners[0], Vec2::new(-50.0, -20.0), 1e-2);
    assert_near(corners[2], Vec2::new(100.0, 100.0), 1e-2);
}

#[test]
fn shift_draws_a_circle_with_the_ellipse_tool() {
    let mut editor = Editor::new();
    editor.use_tool(KeyCode::KeyE, Tool::Ellipse);
    editor.key_down(KeyCode::ShiftLeft);
    editor.drag_world(Vec2::ZERO, Vec2::new(200.0, 80.0));
    editor.key_up(KeyCode::ShiftLeft);
    let shape = editor.only_shape();
    let Shape::Ellipse { radii, .. } = shape.shape else {
        panic!("expected an ellipse, got {:?}", shape.shape);
    };
    assert!((radii.x - radii.y).abs() < 1e-3, "round: {radii}");
    assert!(
        (radii.x - 100.0).abs() < 1e-2,
        "the larger side wins: {radii}"
    );
}

#[test]
fn a_zero_size_drag_creates_nothing() {
    let mut editor = Editor::new();
    editor.use_tool(KeyCode::KeyR, Tool::Rectangle);
    let p = editor.screen_of(Vec2::new(10.0, 10.0));
    editor.click(p);
    // A drag along one axis has zero area.
    editor.drag(p, p + Vec2::new(80.0, 0.0));
    assert!(editor.shapes().is_empty());
}

#[test]
fn shapes_can_be_drawn_outside_the_page() {
    let mut editor = Editor::new();
    let page = editor
        .app
        .world()
        .resource::<inbetween::document::DocumentSettings>()
        .page_size;
    let outside = page * 0.5 + Vec2::splat(30.0);
    // Zoom out so the area off the page is on screen.
    editor.tap(KeyCode::Minus);
    editor.tap(KeyCode::Minus);
    let shape = editor.draw_rectangle(outside, outside + Vec2::splat(20.0));
    assert!(shape.transform.translation.is_finite());
}
