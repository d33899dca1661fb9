//! Rendering through the real pipeline (software Vulkan where there is no GPU) and looking at the
//! pixels.

use bevy::prelude::*;
use inbetween::document::{DocumentSettings, ShapeData};
use inbetween::export::render_page;
use inbetween_shapes::{Shape, ShapeId};

fn pixel(image: &image::RgbaImage, x: u32, y: u32) -> [u8; 4] {
    image.get_pixel(x, y).0
}

#[track_caller]
fn assert_colour(actual: [u8; 4], expected: [u8; 3]) {
    for i in 0..3 {
        assert!(
            actual[i].abs_diff(expected[i]) <= 3,
            "pixel {actual:?}, expected {expected:?}"
        );
    }
}

#[test]
fn known_shapes_render_where_they_are() {
    let settings = DocumentSettings {
        page_size: Vec2::new(400.0, 200.0),
        page_color: Color::WHITE,
        ..default()
    };
    let shapes = vec![
        ShapeData {
            id: ShapeId(1),
            name: "red square".into(),
            transform: Transform::from_xyz(-100.0, 0.0, 1.0),
            shape: Shape::rectangle(Vec2::splat(100.0)),
            fill: Color::srgb(1.0, 0.0, 0.0),
        },
        ShapeData {
            id: ShapeId(2),
            name: "blue circle".into(),
            transform: Transform::from_xyz(100.0, 0.0, 2.0),
            shape: Shape::ellipse(Vec2::splat(100.0)),
            fill: Color::srgb(0.0, 0.0, 1.0),
        },
        ShapeData {
            id: ShapeId(3),
            name: "green over red".into(),
            transform: Transform::from_xyz(-100.0, 0.0, 3.0),
            shape: Shape::rectangle(Vec2::splat(20.0)),
            fill: Color::srgb(0.0, 1.0, 0.0),
        },
    ];
    let image = render_page(&settings, &shapes, UVec2::new(400, 200)).expect("rendered");
    assert_eq!(image.dimensions(), (400, 200));
    // World (x, y) is pixel (200 + x, 100 - y).
    assert_colour(pixel(&image, 100 - 30, 100 + 30), [255, 0, 0]);
    assert_colour(pixel(&image, 300, 100 - 30), [0, 0, 255]);
    // Inside the circle's bounding box, outside the circle: the page.
    assert_colour(pixel(&image, 300 + 45, 100 - 45), [255, 255, 255]);
    // The green square is drawn over the red one (higher z).
    assert_colour(pixel(&image, 100, 100), [0, 255, 0]);
    // Outside every shape.
    assert_colour(pixel(&image, 200, 20), [255, 255, 255]);
    image
        .save(std::env::temp_dir().join("inbetween-render-test.png"))
        .expect("saved");
}

#[test]
fn shapes_far_out_in_z_draw_in_order_over_the_page() {
    let settings = DocumentSettings {
        page_size: Vec2::new(400.0, 200.0),
        page_color: Color::WHITE,
        ..default()
    };
    let square = |id, x: f32, z: f32, size: f32, fill| ShapeData {
        id: ShapeId(id),
        name: format!("z {z}"),
        transform: Transform::from_xyz(x, 0.0, z),
        shape: Shape::rectangle(Vec2::splat(size)),
        fill,
    };
    // Blue far below, red far above it and overlapping, green just above blue: 1e8 apart, then 1.
    let shapes = vec![
        square(1, -40.0, 1.0e8, 100.0, Color::srgb(1.0, 0.0, 0.0)),
        square(2, 40.0, -1.0e8, 100.0, Color::srgb(0.0, 0.0, 1.0)),
        square(3, 80.0, -1.0e8 + 16.0, 20.0, Color::srgb(0.0, 1.0, 0.0)),
    ];
    let image = render_page(&settings, &shapes, UVec2::new(400, 200)).expect("rendered");
    // World (x, y) is pixel (200 + x, 100 - y).
    assert_colour(pixel(&image, 200 - 60, 100), [255, 0, 0]);
    // The overlap (x in -10..10) shows the higher shape.
    assert_colour(pixel(&image, 200, 100), [255, 0, 0]);
    assert_colour(pixel(&image, 200 + 40, 100 - 30), [0, 0, 255]);
    assert_colour(pixel(&image, 200 + 80, 100), [0, 255, 0]);
    assert_colour(pixel(&image, 200, 100 + 80), [255, 255, 255]);
}

/// A shape raised above another on the canvas draws in front from then on: the canvas follows
/// depth changes (Bevy queues a 2D mesh's depth only when it queues the mesh), as export does.
#[test]
fn the_canvas_redraws_in_the_new_order_after_a_raise() {
    let mut editor = crate::harness::Editor::rendering();
    let mut square = |half: f32, colour: Color| {
        let shape = editor.draw_rectangle(Vec2::splat(-half), Vec2::splat(half));
        editor.execute(inbetween::history::EditorCommand::SetFills(vec![
            inbetween::history::Change {
                id: shape.id,
                before: shape.fill,
                after: colour,
            },
        ]));
        shape.id
    };
    let red = square(60.0, Color::srgb(1.0, 0.0, 0.0));
    square(40.0, Color::srgb(0.0, 0.0, 1.0));
    let target = editor.canvas_target();
    let centre = editor.screen_of(Vec2::ZERO);
    let at = |image: &image::RgbaImage| pixel(image, centre.x as u32, centre.y as u32);
    assert_colour(at(&editor.capture(&target)), [0, 0, 255]);
    editor
        .app
        .world_mut()
        .resource_mut::<inbetween::selection::Selection>()
        .0 = vec![red];
    editor.chord(KeyCode::ControlLeft, KeyCode::BracketRight);
    assert_colour(at(&editor.capture(&target)), [255, 0, 0]);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert_colour(at(&editor.capture(&target)), [0, 0, 255]);
}
