//! The panels: clicks on egui reach egui, not the canvas; the tool box and menus work by clicking.

use bevy::prelude::*;
use inbetween::tools::Tool;

use crate::harness::{Editor, WINDOW};

#[test]
fn a_click_on_a_panel_does_not_reach_the_canvas() {
    let mut editor = Editor::new();
    let shape = editor.draw_rectangle(Vec2::new(-50.0, -50.0), Vec2::new(50.0, 50.0));
    editor.use_tool(KeyCode::KeyR, Tool::Rectangle);
    let canvas = editor.view().viewport;
    assert!(
        canvas.min.x > 0.0 && canvas.max.x < WINDOW.x && canvas.max.y < WINDOW.y,
        "panels take room: {canvas:?}"
    );
    // A drag over the inspector (right panel) and over the timeline (bottom panel).
    let inspector = Vec2::new((canvas.max.x + WINDOW.x) / 2.0, 400.0);
    editor.drag(inspector, inspector + Vec2::new(-20.0, 60.0));
    let timeline = Vec2::new(600.0, (canvas.max.y + WINDOW.y) / 2.0);
    editor.drag(timeline, timeline + Vec2::new(50.0, 10.0));
    assert_eq!(editor.shapes().len(), 1, "no shape was drawn under a panel");
    assert_eq!(editor.selection(), vec![shape.id]);
}

#[test]
fn the_tool_box_buttons_pick_tools() {
    let mut editor = Editor::new();
    let canvas = editor.view().viewport;
    let x = canvas.min.x / 2.0;
    // The buttons stack from the top of the tool box, one per tool, in `Tool::ALL` order.
    let mut seen = Vec::new();
    let mut y = canvas.min.y + 4.0;
    while y < canvas.min.y + 300.0 {
        editor.click(Vec2::new(x, y));
        if seen.last() != Some(&editor.tool()) {
            seen.push(editor.tool());
        }
        y += 6.0;
    }
    assert_eq!(
        seen,
        Tool::ALL.to_vec(),
        "clicking down the tool box visits every tool in order"
    );
}

#[test]
fn a_drag_that_starts_on_the_canvas_keeps_the_pointer_over_a_panel() {
    let mut editor = Editor::new();
    editor.use_tool(KeyCode::KeyR, Tool::Rectangle);
    let canvas = editor.view().viewport;
    let from = canvas.center();
    let to = Vec2::new(canvas.max.x + 30.0, canvas.center().y + 50.0);
    editor.drag(from, to);
    let shape = editor.only_shape();
    let width = shape.shape.local_bounds().size().x;
    assert!(
        (width - (to.x - from.x) / editor.view().zoom).abs() < 0.1,
        "the drag reached the release point: {width}"
    );
}
