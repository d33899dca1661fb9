//! Helpers shared by the export tests.

#![allow(dead_code, missing_docs)]

use bevy_math::Vec2;
use inbetween_export::colour::{linear_to_srgb, srgb_to_linear};
use inbetween_export::{DrawShape, FrameScene, ViewRect};

pub const WHITE: [f32; 4] = [1.0, 1.0, 1.0, 1.0];

/// A 100 x 100 view centred on the origin: at 100 x 100 pixels one world unit is one pixel,
/// world (x, y) is pixel column 50 + x and row 50 - y.
pub fn view() -> ViewRect {
    ViewRect::from_center_size(Vec2::ZERO, Vec2::splat(100.0))
}

pub fn rect(min: Vec2, max: Vec2, fill: [f32; 4]) -> DrawShape {
    DrawShape {
        outline: vec![min, Vec2::new(max.x, min.y), max, Vec2::new(min.x, max.y)],
        fill,
        texture: None,
    }
}

pub fn ellipse(center: Vec2, radii: Vec2, fill: [f32; 4]) -> DrawShape {
    DrawShape {
        outline: (0..64)
            .map(|i| {
                let a = i as f32 / 64.0 * std::f32::consts::TAU;
                center + radii * Vec2::new(a.cos(), a.sin())
            })
            .collect(),
        fill,
        texture: None,
    }
}

pub fn scene(shapes: Vec<DrawShape>) -> FrameScene {
    FrameScene {
        view: view(),
        page_color: WHITE,
        shapes,
    }
}

/// sRGB8 of `c` (straight sRGB, 0..=1).
pub fn srgb8(c: f32) -> u8 {
    (c.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// The expected sRGB8 of fill `c` at alpha `a` over `page`, blended in linear light.
pub fn over(page: f32, c: f32, a: f32) -> u8 {
    let lin = srgb_to_linear(page) as f64 * (1.0 - a as f64) + srgb_to_linear(c) as f64 * a as f64;
    (linear_to_srgb(lin) * 255.0).round() as u8
}

/// A moving scene: frame `i` has a red square moved by `4 * i` and a translucent ellipse.
pub fn moving(i: u32) -> FrameScene {
    let dx = 4.0 * i as f32;
    scene(vec![
        rect(
            Vec2::new(-40.0 + dx, -10.0),
            Vec2::new(-10.0 + dx, 20.0),
            [0.9, 0.1, 0.1, 1.0],
        ),
        ellipse(
            Vec2::new(10.0, -20.0),
            Vec2::new(25.0, 10.0),
            [0.1, 0.2, 0.8, 0.5],
        ),
    ])
}

/// Names of the entries of `dir`, sorted.
pub fn entries(dir: &std::path::Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}
