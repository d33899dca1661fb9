//! Pan and zoom.

use bevy::prelude::*;
use inbetween::viewport::camera::{MAX_ZOOM, MIN_ZOOM};

use crate::harness::{Editor, assert_near};

#[test]
fn wheel_zoom_keeps_the_point_under_the_cursor() {
    let mut editor = Editor::new();
    let cursor = Vec2::new(400.0, 300.0);
    editor.move_to(cursor);
    let before = editor.world_of(cursor);
    let zoom = editor.view().zoom;
    editor.wheel(3.0);
    assert!(editor.view().zoom > zoom * 1.3);
    assert_near(editor.world_of(cursor), before, 1e-3);
    editor.wheel(-5.0);
    assert_near(editor.world_of(cursor), before, 1e-3);
}

#[test]
fn middle_drag_pans_with_the_pointer() {
    let mut editor = Editor::new();
    let (from, to) = (Vec2::new(500.0, 400.0), Vec2::new(650.0, 330.0));
    editor.move_to(from);
    let grabbed = editor.world_of(from);
    editor.drag_with(MouseButton::Middle, from, to, 5);
    assert_near(editor.world_of(to), grabbed, 1e-3);
    assert!(editor.shapes().is_empty(), "panning draws nothing");
}

#[test]
fn space_drag_pans_even_with_a_drawing_tool() {
    let mut editor = Editor::new();
    editor.tap(KeyCode::KeyR);
    let (from, to) = (Vec2::new(500.0, 400.0), Vec2::new(420.0, 480.0));
    editor.move_to(from);
    let grabbed = editor.world_of(from);
    editor.key_down(KeyCode::Space);
    editor.drag(from, to);
    editor.key_up(KeyCode::Space);
    assert_near(editor.world_of(to), grabbed, 1e-3);
    assert!(editor.shapes().is_empty());
}

#[test]
fn extreme_zoom_is_clamped_and_stays_precise() {
    let mut editor = Editor::new();
    let cursor = Vec2::new(600.0, 400.0);
    editor.move_to(cursor);
    let window = editor.window();
    for _ in 0..200 {
        editor.send(bevy::input::mouse::MouseWheel {
            unit: bevy::input::mouse::MouseScrollUnit::Line,
            x: 0.0,
            y: 10.0,
            window,
            phase: bevy::input::touch::TouchPhase::Moved,
        });
    }
    editor.frames(1);
    assert_eq!(editor.view().zoom, MAX_ZOOM);
    // A tiny rectangle drawn at the largest zoom keeps sub-pixel corners.
    let a = editor.world_of(cursor);
    let shape = editor.draw_rectangle(a, a + Vec2::new(0.5, 0.25));
    let b = shape.shape.local_bounds();
    assert!(
        (b.size() - Vec2::new(0.5, 0.25)).length() < 1e-3,
        "{:?}",
        b.size()
    );
    for _ in 0..400 {
        editor.tap(KeyCode::Minus);
        if editor.view().zoom == MIN_ZOOM {
            break;
        }
    }
    assert_eq!(editor.view().zoom, MIN_ZOOM);
    assert!(editor.view().center.is_finite());
    editor.tap(KeyCode::Home);
    assert!(
        editor.view().zoom > MIN_ZOOM,
        "fit page brings the page back"
    );
}

#[test]
fn plus_and_minus_zoom_towards_the_cursor_on_the_canvas() {
    let mut editor = Editor::new();
    let cursor = Vec2::new(300.0, 250.0);
    editor.move_to(cursor);
    let before = editor.world_of(cursor);
    let zoom = editor.view().zoom;
    editor.tap(KeyCode::Equal);
    assert!(editor.view().zoom > zoom);
    assert_near(editor.world_of(cursor), before, 1e-3);
    editor.tap(KeyCode::Minus);
    editor.tap(KeyCode::Minus);
    assert!(editor.view().zoom < zoom);
    assert_near(editor.world_of(cursor), before, 1e-3);
}

/// Shapes at z = +-1e9 (valid) are inside the canvas camera's clip planes, and the page and grid
/// sit behind the lowest of them.
#[test]
fn the_page_stays_behind_and_the_camera_sees_shapes_at_any_z() {
    use inbetween::viewport::camera::CanvasCamera;
    use inbetween::viewport::page::{Grid, Page};

    let mut editor = Editor::new();
    let mut doc = inbetween::headless::generated_document(3, 2);
    for (shape, z) in doc.shapes.iter_mut().zip([1.0e9, -1.0e9, 0.0]) {
        shape.parent = None;
        shape.transform.z = z;
    }
    let path = crate::harness::fresh_dir("far-z").join("far.inb.ron");
    std::fs::write(&path, inbetween_scene::to_ron_string(&doc)).expect("write");
    inbetween::document_session::open_document(editor.app.world_mut(), &path).expect("opens");
    editor.frames(3);
    let world = editor.app.world_mut();
    let page_z = world
        .query_filtered::<&GlobalTransform, With<Page>>()
        .single(world)
        .expect("page")
        .translation()
        .z;
    let grid_z = world
        .query_filtered::<&GlobalTransform, With<Grid>>()
        .single(world)
        .expect("grid")
        .translation()
        .z;
    let (camera_z, near, far) = {
        let (t, p) = world
            .query_filtered::<(&GlobalTransform, &Projection), With<CanvasCamera>>()
            .single(world)
            .expect("canvas camera");
        let Projection::Orthographic(o) = p else {
            panic!("an orthographic canvas")
        };
        (t.translation().z, o.near, o.far)
    };
    assert!(
        grid_z < page_z && page_z < -1.0e9,
        "grid {grid_z}, page {page_z}"
    );
    for z in [1.0e9, -1.0e9, page_z, grid_z] {
        assert!(
            (camera_z - far..=camera_z - near).contains(&z),
            "z {z} outside the planes {near}..{far}"
        );
    }
}
