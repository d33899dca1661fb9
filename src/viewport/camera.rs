//! The camera that follows the view ([`crate::view::CanvasView`]).

use bevy::camera::visibility::RenderLayers;
use bevy::camera::{CameraOutputMode, Viewport};
use bevy::prelude::*;

pub use crate::view::{CanvasView, MAX_CENTER, MAX_ZOOM, MIN_ZOOM};
use bevy::render::render_resource::BlendState;

/// Marks the editor's canvas camera.
#[derive(Component)]
pub struct CanvasCamera;

/// Spawns the canvas camera (world, inside the canvas viewport) and the UI camera (egui, over the
/// whole window, drawing nothing of the world).
pub fn spawn_canvas_camera(mut commands: Commands) {
    commands.spawn((
        bevy_egui::PrimaryEguiContext,
        Camera2d,
        RenderLayers::none(),
        Camera {
            order: 1,
            output_mode: CameraOutputMode::Write {
                blend_state: Some(BlendState::ALPHA_BLENDING),
                clear_color: ClearColorConfig::None,
            },
            clear_color: ClearColorConfig::Custom(Color::NONE),
            ..default()
        },
    ));
    commands.spawn((
        Camera2d,
        CanvasCamera,
        // The clip planes follow the document's z range (viewport::page::keep_backdrop_behind).
        Projection::Orthographic(OrthographicProjection::default_2d()),
        Transform::default(),
    ));
}

/// Points the camera at the view: its viewport is the canvas rect, its scale the inverse zoom.
pub fn sync_camera_to_view(
    view: Res<CanvasView>,
    windows: Query<&Window>,
    mut cameras: Query<(&mut Camera, &mut Transform, &mut Projection), With<CanvasCamera>>,
) {
    let scale_factor = windows.iter().next().map_or(1.0, |w| w.scale_factor());
    let window_size = windows
        .iter()
        .next()
        .map(|w| UVec2::new(w.physical_width(), w.physical_height()));
    for (mut camera, mut transform, mut projection) in &mut cameras {
        transform.translation.x = view.center.x;
        transform.translation.y = view.center.y;
        if let Projection::Orthographic(ortho) = projection.as_mut() {
            let scale = 1.0 / view.zoom;
            if ortho.scale != scale {
                ortho.scale = scale;
            }
        }
        let Some(window_size) = window_size else {
            continue;
        };
        let min = (view.viewport.min * scale_factor)
            .max(Vec2::ZERO)
            .as_uvec2();
        let max = (view.viewport.max * scale_factor)
            .as_uvec2()
            .min(window_size);
        if max.x <= min.x + 1 || max.y <= min.y + 1 {
            continue;
        }
        let viewport = Viewport {
            physical_position: min,
            physical_size: max - min,
            ..default()
        };
        if camera
            .viewport
            .as_ref()
            .map(|v| (v.physical_position, v.physical_size))
            != Some((viewport.physical_position, viewport.physical_size))
        {
            camera.viewport = Some(viewport);
        }
    }
}
