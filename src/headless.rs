//! The editor without a window system or a renderer: what the integration tests drive with input
//! events and what the editor benchmarks time. Everything but drawing runs, the panels included.

use bevy::prelude::*;
use bevy::render::RenderPlugin;
use bevy::render::settings::WgpuSettings;
use bevy::window::{ExitCondition, WindowResolution};
use bevy::winit::WinitPlugin;

use crate::EditorPlugin;
use crate::document_session::Autosave;

/// The editor app with a `size` window that no window system backs, no GPU, `autosave` as its
/// data folder, and `threads` task-pool threads (`None`: Bevy's default, one per core).
pub fn headless_editor(size: UVec2, autosave: Autosave, threads: Option<usize>) -> App {
    build(size, autosave, threads, false)
}

/// [`headless_editor`] with a renderer (a software one where there is no GPU) and
/// [`crate::capture::CapturePlugin`]: point the canvas camera at an image to see what it draws.
pub fn rendering_editor(size: UVec2, autosave: Autosave) -> App {
    build(size, autosave, None, true)
}

fn build(size: UVec2, autosave: Autosave, threads: Option<usize>, render: bool) -> App {
    let mut app = App::new();
    app.insert_resource(autosave);
    let mut task_pool = TaskPoolPlugin::default();
    if let Some(n) = threads {
        task_pool.task_pool_options = TaskPoolOptions::with_num_threads(n);
    }
    let wgpu = if render {
        WgpuSettings::default()
    } else {
        WgpuSettings {
            backends: None,
            ..default()
        }
    };
    app.add_plugins(
        DefaultPlugins
            .set(task_pool)
            .set(crate::no_asset_watching())
            .set(RenderPlugin {
                render_creation: wgpu.into(),
                ..default()
            })
            .set(WindowPlugin {
                primary_window: Some(Window {
                    resolution: WindowResolution::new(size.x, size.y),
                    ..default()
                }),
                exit_condition: ExitCondition::DontExit,
                ..default()
            })
            .disable::<WinitPlugin>()
            // One global logger per process; tests build many apps.
            .disable::<bevy::log::LogPlugin>(),
    )
    .add_plugins(EditorPlugin);
    if render {
        app.add_plugins(crate::capture::CapturePlugin);
    }
    // There is no winit window to place an IME candidate box on.
    app.world_mut()
        .resource_mut::<bevy_egui::EguiGlobalSettings>()
        .enable_ime = false;
    app.finish();
    app.cleanup();
    app
}

/// A valid document of `shapes` quads, for benchmarks and tests of large documents: groups of
/// ten, each a parent with nine children; every shape moves and turns (a translation and a
/// rotation track of `keys` keys each, spread over the length). With `shapes == 1`, one shape
/// with those two tracks.
pub fn generated_document(shapes: usize, keys: usize) -> inbetween_scene::SceneFile {
    use inbetween_scene::schema::*;
    let frames = (keys as u32).saturating_mul(2).max(48);
    let step = (frames / keys.max(1) as u32).max(1);
    let mut doc = SceneFile {
        frames,
        ..SceneFile::default()
    };
    for i in 0..shapes {
        let id = i as u64 + 1;
        let parent = (i % 10 != 0).then(|| (i - i % 10) as u64 + 1);
        let base = match parent {
            Some(_) => [12.0, 0.0],
            None => [
                (i % 100) as f32 * 12.0 - 600.0,
                (i / 100 % 60) as f32 * 12.0 - 360.0,
            ],
        };
        doc.shapes.push(ShapeRecord {
            id,
            name: format!("shape {id}"),
            parent,
            joint: None,
            transform: TransformRecord {
                translation: base,
                z: (i % 7) as f32,
                rotation: 0.0,
                scale: [1.0, 1.0],
            },
            geometry: Geometry::Quad {
                vertices: [[-5.0, -5.0], [5.0, -5.0], [5.0, 5.0], [-5.0, 5.0]],
            },
            fill: [0.2, 0.4 + (i % 5) as f32 * 0.1, 0.7, 1.0],
            images: Vec::new(),
        });
        let frame = |k: usize| k as u32 * step;
        doc.tracks.push(TrackRecord::Translation {
            shape: id,
            path: PathKind::Linear,
            timing: TimingMode::ByKeyTimes,
            keys: (0..keys)
                .map(|k| {
                    Key::linear(
                        frame(k),
                        [base[0] + (k % 2) as f32 * 10.0, base[1] + (k % 3) as f32],
                    )
                })
                .collect(),
            handles: Vec::new(),
            continuity: vec![],
        });
        doc.tracks.push(TrackRecord::keyed(
            Channel::Rotation,
            id,
            KeyList::Scalar(
                (0..keys)
                    .map(|k| Key::linear(frame(k), (k % 4) as f32 * 0.3))
                    .collect(),
            ),
        ));
    }
    doc
}
