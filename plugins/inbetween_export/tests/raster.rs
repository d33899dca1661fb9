//! The rasteriser: positions, anti-aliasing, linear-light blending, alpha, determinism, bad input.

mod common;

use bevy_math::Vec2;
use common::*;
use inbetween_export::colour::{linear_to_srgb, srgb_to_linear};
use inbetween_export::{
    Background, DrawShape, ExportError, FrameScene, Rasterizer, RenderOptions, ViewRect,
    render_frame,
};

// Components at n / 255, so the expected bytes are not at a rounding boundary.
const RED: [f32; 4] = [230.0 / 255.0, 26.0 / 255.0, 26.0 / 255.0, 1.0];

fn render(scene: &FrameScene) -> inbetween_export::RgbaFrame {
    render_frame(scene, &RenderOptions::new(100, 100)).expect("renders")
}

#[test]
fn rectangle_inside_outside_and_edges() {
    // World x -20.5..20, y 10..30: columns 29.5..70, rows 20..40 (y up becomes rows down).
    let frame = render(&scene(vec![rect(
        Vec2::new(-20.5, 10.0),
        Vec2::new(20.0, 30.0),
        RED,
    )]));
    let red = [230, 26, 26, 255];
    assert_eq!(frame.pixel(50, 30), Some(red), "inside");
    assert_eq!(frame.pixel(30, 20), Some(red), "inside corner pixel");
    assert_eq!(
        frame.pixel(69, 39),
        Some(red),
        "inside opposite corner pixel"
    );
    assert_eq!(
        frame.pixel(70, 30),
        Some([255; 4]),
        "right of the right edge"
    );
    assert_eq!(frame.pixel(50, 40), Some([255; 4]), "below: world y < 10");
    assert_eq!(frame.pixel(50, 19), Some([255; 4]), "above: world y > 30");
    assert_eq!(
        frame.pixel(50, 60),
        Some([255; 4]),
        "mirror position (no y flip) is empty"
    );
    // Column 29 is half covered: the linear-light blend of red and white at coverage 1/2.
    let edge = frame.pixel(29, 30).expect("in the image");
    for (channel, fill) in [(0, RED[0]), (1, RED[1])] {
        let expected = over(1.0, fill, 0.5) as i32;
        assert!(
            (edge[channel] as i32 - expected).abs() <= 2,
            "edge channel {channel}: {} vs {expected}",
            edge[channel]
        );
    }
}

#[test]
fn ellipse_inside_outside_and_edge() {
    let blue = [26.0 / 255.0, 77.0 / 255.0, 230.0 / 255.0, 1.0];
    // Centre world (10, -10) = pixel (60, 60); radii 30.5 x 20.
    let frame = render(&scene(vec![ellipse(
        Vec2::new(10.0, -10.0),
        Vec2::new(30.5, 20.0),
        blue,
    )]));
    let inside = [26, 77, 230, 255];
    assert_eq!(frame.pixel(60, 60), Some(inside), "centre");
    assert_eq!(
        frame.pixel(89, 59),
        Some(inside),
        "just inside the right end"
    );
    assert_eq!(frame.pixel(60, 41), Some(inside), "just inside the top");
    assert_eq!(
        frame.pixel(88, 43),
        Some([255; 4]),
        "the bounding box's corner is outside"
    );
    assert_eq!(frame.pixel(60, 39), Some([255; 4]), "above the top");
    // The right end reaches x = 40.5, half of column 90.
    let edge = frame.pixel(90, 59).expect("in the image");
    assert!(
        edge[0] > inside[0] + 20 && edge[0] < 250,
        "partly covered: {edge:?}"
    );
}

#[test]
fn translucent_fill_blends_in_linear_light() {
    let black_half = [0.0, 0.0, 0.0, 0.5];
    let frame = render(&scene(vec![rect(
        Vec2::splat(-30.0),
        Vec2::splat(30.0),
        black_half,
    )]));
    let expected = (linear_to_srgb(0.5) * 255.0).round() as u8;
    assert_eq!(expected, 188, "the formula gives 188, not 128");
    assert_eq!(frame.pixel(50, 50), Some([188, 188, 188, 255]));

    // A colour over a coloured page, channel by channel.
    let page = [0.9, 0.8, 0.1, 1.0];
    let fill = [0.2, 0.6, 0.9, 0.3];
    let mut s = scene(vec![rect(Vec2::splat(-30.0), Vec2::splat(30.0), fill)]);
    s.page_color = page;
    let px = render(&s).pixel(50, 50).expect("in the image");
    for (c, got) in px.iter().take(3).enumerate() {
        assert_eq!(*got, over(page[c], fill[c], 0.3), "channel {c}");
    }
}

#[test]
fn transparent_background_gives_straight_alpha() {
    let options = RenderOptions::new(100, 100).with_background(Background::Transparent);
    let red_half = [1.0, 0.0, 0.0, 0.5];
    let blue_half = [0.0, 0.0, 1.0, 0.5];
    let s = scene(vec![
        rect(Vec2::new(-40.0, -10.0), Vec2::new(10.0, 10.0), red_half),
        rect(Vec2::new(0.0, -10.0), Vec2::new(40.0, 10.0), blue_half),
    ]);
    let frame = render_frame(&s, &options).expect("renders");
    assert_eq!(frame.pixel(5, 5), Some([0, 0, 0, 0]), "nothing drawn");
    assert_eq!(
        frame.pixel(20, 50),
        Some([255, 0, 0, 128]),
        "red alone, straight"
    );
    // Blue over red: premultiplied (0.25, 0, 0.5, 0.75), straight (1/3, 0, 2/3).
    let r = (linear_to_srgb(0.25 / 0.75) * 255.0).round() as u8;
    let b = (linear_to_srgb(0.5 / 0.75) * 255.0).round() as u8;
    assert_eq!(frame.pixel(55, 50), Some([r, 0, b, 191]), "overlap");
    // A page colour of its own.
    let options = options.with_background(Background::Color([0.0, 1.0, 0.0, 1.0]));
    let frame = render_frame(&s, &options).expect("renders");
    assert_eq!(frame.pixel(5, 5), Some([0, 255, 0, 255]));
}

#[test]
fn y_up_in_the_world_is_down_in_the_image() {
    let frame = render(&scene(vec![rect(
        Vec2::new(-10.0, 30.0),
        Vec2::new(10.0, 45.0),
        RED,
    )]));
    assert_ne!(
        frame.pixel(50, 10),
        Some([255; 4]),
        "high in the world: top rows"
    );
    assert_eq!(
        frame.pixel(50, 90),
        Some([255; 4]),
        "bottom rows stay empty"
    );
}

#[test]
fn view_fits_the_image_keeping_aspect() {
    // A 100 x 100 view in a 200 x 100 image: 1 unit = 1 pixel, centred, 50 px more each side.
    let s = scene(vec![rect(
        Vec2::new(-50.0, -50.0),
        Vec2::new(-40.0, 50.0),
        RED,
    )]);
    let frame = render_frame(&s, &RenderOptions::new(200, 100)).expect("renders");
    assert_ne!(frame.pixel(55, 50), Some([255; 4]));
    assert_eq!(frame.pixel(45, 50), Some([255; 4]));
}

#[test]
fn same_scene_same_bytes() {
    let options = RenderOptions::new(160, 90);
    let a = render_frame(&moving(3), &options).expect("renders");
    let mut rasterizer = Rasterizer::new(options).expect("size is valid");
    let _ = rasterizer.render(&moving(7)).expect("renders");
    let b = rasterizer.render(&moving(3)).expect("renders");
    assert_eq!(a, b, "a reused rasteriser gives the same bytes");
    let c = std::thread::spawn(move || render_frame(&moving(3), &options).expect("renders"))
        .join()
        .expect("thread ran");
    assert_eq!(a, c, "another thread gives the same bytes");
}

#[test]
fn bad_outlines_are_skipped() {
    let nan = Vec2::new(f32::NAN, 0.0);
    let inf = Vec2::new(f32::INFINITY, 0.0);
    let shapes = vec![
        DrawShape {
            outline: vec![],
            fill: RED,
            texture: None,
        },
        DrawShape {
            outline: vec![Vec2::ZERO, Vec2::ONE],
            fill: RED,
            texture: None,
        },
        DrawShape {
            outline: vec![Vec2::ZERO, Vec2::ONE, nan],
            fill: RED,
            texture: None,
        },
        DrawShape {
            outline: vec![Vec2::ZERO, Vec2::ONE, inf],
            fill: RED,
            texture: None,
        },
        DrawShape {
            outline: vec![Vec2::ZERO, Vec2::ONE, Vec2::splat(2.0)],
            fill: RED,
            texture: None,
        },
        rect(
            Vec2::splat(-10.0),
            Vec2::splat(10.0),
            [f32::NAN, 0.0, 0.0, 1.0],
        ),
        rect(
            Vec2::splat(-10.0),
            Vec2::splat(10.0),
            [0.0, 0.0, 0.0, f32::INFINITY],
        ),
        rect(Vec2::splat(-10.0), Vec2::splat(10.0), [0.0, 0.0, 0.0, 0.0]),
        rect(Vec2::splat(200.0), Vec2::splat(300.0), RED),
    ];
    let frame = render(&scene(shapes));
    assert!(frame.as_bytes().iter().all(|b| *b == 255), "nothing drawn");
}

#[test]
fn huge_shapes_are_clipped_not_dropped() {
    let frame = render(&scene(vec![rect(
        Vec2::splat(-1.0e30),
        Vec2::new(1.0e30, 0.0),
        [0.0, 0.0, 0.0, 1.0],
    )]));
    assert_eq!(
        frame.pixel(0, 99),
        Some([0, 0, 0, 255]),
        "the lower half is black"
    );
    assert_eq!(frame.pixel(99, 50), Some([0, 0, 0, 255]));
    assert_eq!(
        frame.pixel(50, 49),
        Some([255; 4]),
        "the upper half is white"
    );
}

#[test]
fn bad_sizes_and_views_are_errors() {
    for (w, h) in [(0, 10), (10, 0), (8193, 10), (10, 8193)] {
        let err = render_frame(&scene(vec![]), &RenderOptions::new(w, h)).unwrap_err();
        assert!(matches!(err, ExportError::BadSize { .. }), "{w}x{h}: {err}");
    }
    assert!(render_frame(&scene(vec![]), &RenderOptions::new(8192, 1)).is_ok());
    for view in [
        ViewRect {
            min: Vec2::ZERO,
            max: Vec2::ZERO,
        },
        ViewRect {
            min: Vec2::ONE,
            max: Vec2::ZERO,
        },
        ViewRect {
            min: Vec2::ZERO,
            max: Vec2::new(f32::NAN, 1.0),
        },
    ] {
        let s = FrameScene {
            view,
            ..scene(vec![])
        };
        let err = render_frame(&s, &RenderOptions::new(10, 10)).unwrap_err();
        assert!(matches!(err, ExportError::BadView { .. }), "{err}");
    }
}

#[test]
fn srgb_round_trip_of_the_page() {
    let mut s = scene(vec![]);
    s.page_color = [0.2, 0.4, 0.6, 1.0];
    let px = render(&s).pixel(0, 0).expect("in the image");
    assert_eq!(px, [srgb8(0.2), srgb8(0.4), srgb8(0.6), 255]);
    assert!((srgb_to_linear(1.0) - 1.0).abs() < 1e-6);
}

/// A 4 x 4 image part covering a 4 x 4 render of a 4 x 4 page: a texel per pixel.
fn textured_page(texels: &[[u8; 4]; 16], fill: [f32; 4]) -> FrameScene {
    use inbetween_export::{ShapeTexture, Texture};
    let image = Texture::from_srgba8(4, 4, texels.concat()).expect("a 4 x 4 image");
    FrameScene {
        view: ViewRect::from_center_size(Vec2::ZERO, Vec2::splat(4.0)),
        page_color: [1.0; 4],
        shapes: vec![DrawShape {
            // A quad's vertices as the editor draws them: bottom-left first, counter-clockwise.
            outline: vec![
                Vec2::new(-2.0, -2.0),
                Vec2::new(2.0, -2.0),
                Vec2::new(2.0, 2.0),
                Vec2::new(-2.0, 2.0),
            ],
            fill,
            texture: Some(ShapeTexture {
                image: std::sync::Arc::new(image),
                uvs: vec![
                    Vec2::new(0.0, 1.0),
                    Vec2::new(1.0, 1.0),
                    Vec2::new(1.0, 0.0),
                    Vec2::new(0.0, 0.0),
                ],
                triangles: vec![[0, 1, 2], [0, 2, 3]],
                region: None,
            }),
        }],
    }
}

#[test]
fn an_image_part_shows_its_image_upright_texel_for_texel() {
    // Every texel different: row r, column c holds (40 c + 10, 40 r + 10, 200, 255).
    let texels: [[u8; 4]; 16] =
        std::array::from_fn(|i| [(i % 4) as u8 * 40 + 10, (i / 4) as u8 * 40 + 10, 200, 255]);
    let frame =
        render_frame(&textured_page(&texels, WHITE), &RenderOptions::new(4, 4)).expect("renders");
    for y in 0..4u32 {
        for x in 0..4u32 {
            assert_eq!(
                frame.pixel(x, y),
                Some(texels[(y * 4 + x) as usize]),
                "pixel ({x}, {y}) is the texel under its centre, the image's top row on top"
            );
        }
    }
}

#[test]
fn an_image_part_is_tinted_by_its_fill_and_blends_premultiplied() {
    // A white image whose right half is transparent black; a half-transparent red tint.
    let texels: [[u8; 4]; 16] =
        std::array::from_fn(|i| if i % 4 < 2 { [255; 4] } else { [0, 0, 0, 0] });
    let tint = [1.0, 0.0, 0.0, 0.5];
    let frame =
        render_frame(&textured_page(&texels, tint), &RenderOptions::new(8, 8)).expect("renders");
    // Inside the opaque half: red at alpha 0.5 over the white page, blended in linear light.
    let expected = [255, over(1.0, 0.0, 0.5), over(1.0, 0.0, 0.5), 255];
    assert_eq!(frame.pixel(1, 4), Some(expected));
    // The transparent half shows the page untouched.
    assert_eq!(frame.pixel(7, 4), Some([255; 4]));
    // At the boundary the filter halves the alpha, never darkens: no channel goes below what
    // half the tint would give (straight-alpha filtering would pull in the black).
    let edge = frame.pixel(4, 4).expect("in the image");
    assert_eq!(edge[0], 255, "red stays full at the edge");
    assert!(
        edge[1] >= expected[1],
        "the edge is lighter than the inside, not darker: {edge:?}"
    );
}
