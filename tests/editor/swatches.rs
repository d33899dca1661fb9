//! Colour swatches show the colour the canvas draws: the tool box's and the inspector's swatch of a
//! fill are painted with the sRGB bytes a shape of that fill renders as (egui's linear `Rgba` fed
//! with sRGB numbers would paint the default fill (137, 196, 243) instead of (64, 140, 229)).

use bevy::prelude::*;
use bevy_egui::egui;
use inbetween::document::{DocumentSettings, ShapeData};
use inbetween::export::render_page;
use inbetween::tools::{Tool, ToolSettings};
use inbetween_shapes::{Shape, ShapeId};

use crate::harness::Editor;

/// The fills checked: the default one first.
const FILLS: [(f32, f32, f32); 4] = [
    (0.25, 0.55, 0.90),
    (0.90, 0.30, 0.10),
    (0.10, 0.70, 0.35),
    (0.80, 0.20, 0.60),
];

/// Canvas pixels of a square of each fill, through the real render pipeline.
fn canvas_pixels() -> Vec<[u8; 3]> {
    let settings = DocumentSettings {
        page_size: Vec2::new(400.0, 100.0),
        page_color: Color::WHITE,
        ..default()
    };
    let xs = [-150.0, -50.0, 50.0, 150.0];
    let shapes: Vec<ShapeData> = FILLS
        .iter()
        .zip(xs)
        .enumerate()
        .map(|(i, ((r, g, b), x))| ShapeData {
            id: ShapeId(i as u64 + 1),
            name: format!("fill {i}"),
            transform: Transform::from_xyz(x, 0.0, 1.0),
            shape: Shape::rectangle(Vec2::splat(60.0)),
            fill: Color::srgb(*r, *g, *b),
        })
        .collect();
    let image = render_page(&settings, &shapes, UVec2::new(400, 100)).expect("rendered");
    // World (x, y) is pixel (200 + x, 50 - y).
    xs.iter()
        .map(|x| {
            let p = image.get_pixel((200.0 + x) as u32, 50).0;
            [p[0], p[1], p[2]]
        })
        .collect()
}

/// The colours of the opaque egui vertices painted where `keep` says (window points).
fn painted(editor: &mut Editor, keep: impl Fn(egui::Pos2) -> bool) -> Vec<[u8; 3]> {
    let world = editor.app.world_mut();
    let mut q = world.query::<&bevy_egui::EguiRenderOutput>();
    q.iter(world)
        .flat_map(|out| out.paint_jobs.iter())
        .filter_map(|job| match &job.primitive {
            egui::epaint::Primitive::Mesh(mesh) => Some(mesh),
            _ => None,
        })
        .flat_map(|mesh| mesh.vertices.iter())
        .filter(|v| v.color.a() == 255 && keep(v.pos))
        .map(|v| [v.color.r(), v.color.g(), v.color.b()])
        .collect()
}

fn near(a: [u8; 3], b: [u8; 3]) -> bool {
    (0..3).all(|i| a[i].abs_diff(b[i]) <= 2)
}

#[test]
fn swatches_show_the_colour_the_canvas_draws() {
    let canvas = canvas_pixels();
    assert!(
        near(canvas[0], [64, 140, 229]),
        "the default fill renders as (64, 140, 229): {:?}",
        canvas[0]
    );
    let mut editor = Editor::new();
    let view = editor.view().viewport;
    for (i, ((r, g, b), expected)) in FILLS.iter().zip(&canvas).enumerate() {
        let fill = Color::srgb(*r, *g, *b);
        editor.app.world_mut().resource_mut::<ToolSettings>().fill = fill;
        editor.frames(2);
        let toolbox = painted(&mut editor, |p| p.x < view.min.x);
        assert!(
            toolbox.iter().any(|c| near(*c, *expected)),
            "fill {i} ({r}, {g}, {b}): the canvas draws {expected:?}; the tool box paints {:?}",
            distinct(&toolbox)
        );
        // A shape of that fill, selected: the inspector's swatch.
        let y = -200.0 + 100.0 * i as f32;
        let shape = editor.draw_rectangle(Vec2::new(-40.0, y), Vec2::new(40.0, y + 60.0));
        assert_eq!(shape.fill, fill);
        editor.use_tool(KeyCode::KeyV, Tool::Select);
        editor.click(editor.screen_of(Vec2::new(20.0, y + 20.0)));
        assert_eq!(editor.selection(), vec![shape.id]);
        editor.frames(2);
        let inspector = painted(&mut editor, |p| p.x > view.max.x);
        assert!(
            inspector.iter().any(|c| near(*c, *expected)),
            "fill {i} ({r}, {g}, {b}): the canvas draws {expected:?}; the inspector paints {:?}",
            distinct(&inspector)
        );
    }
}

fn distinct(colours: &[[u8; 3]]) -> Vec<[u8; 3]> {
    let mut out: Vec<[u8; 3]> = colours.to_vec();
    out.sort_unstable();
    out.dedup();
    out
}

/// The tool box's colour is remembered between sessions (the binary names the file; a corrupt
/// file gives the default).
#[test]
fn the_tool_colour_is_kept_between_sessions() {
    use inbetween::tools::prefs::ToolPrefsFile;
    let file = crate::harness::fresh_dir("tool-prefs").join("tools.ron");
    let session = |file: &std::path::Path| {
        let mut app = inbetween::headless::headless_editor(
            crate::harness::WINDOW.as_uvec2(),
            inbetween::document_session::Autosave::in_folder(None, std::time::Duration::MAX),
            None,
        );
        app.insert_resource(ToolPrefsFile(Some(file.to_path_buf())));
        crate::harness::Editor::with_app(app)
    };
    let fill = |editor: &crate::harness::Editor| {
        editor
            .app
            .world()
            .resource::<inbetween::tools::ToolSettings>()
            .fill
    };
    let mut first = session(&file);
    let default = fill(&first);
    let red = Color::srgba(0.8, 0.1, 0.1, 1.0);
    assert_ne!(default, red);
    first
        .app
        .world_mut()
        .resource_mut::<inbetween::tools::ToolSettings>()
        .fill = red;
    first.frames(1);
    drop(first);
    assert_eq!(
        fill(&session(&file)),
        red,
        "the next session starts with it"
    );
    std::fs::write(&file, "(fill: Some((2.0, nan").expect("written");
    assert_eq!(
        fill(&session(&file)),
        default,
        "a broken file gives the default"
    );
}
