//! Export: the document's frames computed by the game's plugins ([`frames`]), rasterised on the
//! CPU and encoded by `inbetween_export` ([`job`]), from the command line ([`cli`], and [`bake`]
//! for numbers) or the editor's dialog ([`task`], its choices kept by [`prefs`]).
//! [`render_page`] draws one page through Bevy's real render pipeline to an image: the reference
//! the CPU picture is compared with in tests.

pub mod bake;
pub mod cli;
pub mod frames;
pub mod job;
pub mod package;
pub mod prefs;
pub mod task;

use std::time::Duration;

use bevy::app::ScheduleRunnerPlugin;
use bevy::camera::RenderTarget;
use bevy::prelude::*;
use bevy::render::render_resource::{TextureFormat, TextureUsages};
use bevy::window::ExitCondition;
use bevy::winit::WinitPlugin;
use inbetween_shapes::{DepthSpan, ShapesPlugin};

use crate::capture::{CapturePlugin, CaptureRequest, CaptureTarget, CapturedFrame, MAX_FRAMES};
use crate::document::{DocumentSettings, ShapeData, ShapeIndex, spawn_shape};

/// Why a render failed.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The image size is zero or too large.
    #[error("image size {0}x{1} is out of range (1 to 8192)")]
    BadSize(u32, u32),
    /// No frame arrived (no GPU adapter, or the renderer failed).
    #[error("no frame was rendered; is a Vulkan or GL driver (e.g. Mesa lavapipe) installed?")]
    NoFrame,
}

/// Renders the page of a document with `shapes` to an image of `size` pixels.
///
/// Runs a headless Bevy app (no window, no event loop) with the same shape plugin the editor and
/// games use, and waits until the render pipelines are ready before capturing.
pub fn render_page(
    settings: &DocumentSettings,
    shapes: &[ShapeData],
    size: UVec2,
) -> Result<image::RgbaImage, RenderError> {
    let records: Vec<_> = shapes.iter().map(ShapeData::to_record).collect();
    render_records(settings, &records, &Default::default(), size)
}

/// How the shapes of a render are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Drawn {
    /// A mesh a shape, as the editor's canvas draws them.
    Separately,
    /// Under one root marked `DrawBatched`, as a game may draw a character.
    Batched,
}

/// [`render_records`], drawn as `drawn` says, and how many draw calls Bevy's 2D pass made for
/// the frame captured (each batch of its sorted phase is one draw call).
pub fn render_records_counting_draws(
    settings: &DocumentSettings,
    shapes: &[inbetween_scene::ShapeRecord],
    images: &crate::images::Images,
    size: UVec2,
    drawn: Drawn,
) -> Result<(image::RgbaImage, usize), RenderError> {
    let count = DrawCount::default();
    let image = render_with(settings, shapes, images, size, Some(count.clone()), drawn)?;
    Ok((image, count.0.load(std::sync::atomic::Ordering::Relaxed)))
}

/// The draw calls of the 2D pass in the last frame the render world prepared.
#[derive(Resource, Clone, Default)]
struct DrawCount(std::sync::Arc<std::sync::atomic::AtomicUsize>);

/// Counts the 2D pass's draw calls as its render walks them: a run of batched items is one.
fn count_draws(
    phases: Res<
        bevy::render::render_phase::ViewSortedRenderPhases<
            bevy::core_pipeline::core_2d::Transparent2d,
        >,
    >,
    count: Res<DrawCount>,
) {
    use bevy::render::render_phase::PhaseItem;
    let mut draws = 0;
    for phase in phases.0.values() {
        let items: Vec<_> = phase.items.values().collect();
        let mut i = 0;
        while i < items.len() {
            let batch = items[i].batch_range();
            if batch.is_empty() {
                i += 1;
            } else {
                draws += 1;
                i += batch.len();
            }
        }
    }
    if draws > 0 {
        count.0.store(draws, std::sync::atomic::Ordering::Relaxed);
    }
}

/// [`render_page`] of shape records, image parts showing their first image's pixels from
/// `images` (by path; a part whose image is not there draws flat).
pub fn render_records(
    settings: &DocumentSettings,
    shapes: &[inbetween_scene::ShapeRecord],
    images: &crate::images::Images,
    size: UVec2,
) -> Result<image::RgbaImage, RenderError> {
    render_with(settings, shapes, images, size, None, Drawn::Separately)
}

fn render_with(
    settings: &DocumentSettings,
    shapes: &[inbetween_scene::ShapeRecord],
    images: &crate::images::Images,
    size: UVec2,
    draws: Option<DrawCount>,
    drawn: Drawn,
) -> Result<image::RgbaImage, RenderError> {
    if size.x == 0 || size.y == 0 || size.x > 8192 || size.y > 8192 {
        return Err(RenderError::BadSize(size.x, size.y));
    }
    let mut app = App::new();
    app.add_plugins(
        DefaultPlugins
            .set(WindowPlugin {
                primary_window: None,
                exit_condition: ExitCondition::DontExit,
                ..default()
            })
            .disable::<WinitPlugin>(),
    )
    .add_plugins((
        ScheduleRunnerPlugin::run_loop(Duration::ZERO),
        ShapesPlugin,
        CapturePlugin,
    ))
    .insert_resource(ClearColor(settings.page_color))
    .init_resource::<ShapeIndex>()
    .insert_resource(settings.clone());
    if let Some(count) = draws
        && let Some(render) = app.get_sub_app_mut(bevy::render::RenderApp)
    {
        render.insert_resource(count).add_systems(
            bevy::render::Render,
            count_draws.in_set(bevy::render::RenderSystems::PrepareBindGroups),
        );
    }
    app.finish();
    app.cleanup();

    let mut target = Image::new_target_texture(size.x, size.y, TextureFormat::Rgba8UnormSrgb, None);
    target.texture_descriptor.usage |= TextureUsages::COPY_SRC;
    let handle = app.world_mut().resource_mut::<Assets<Image>>().add(target);
    // The page fills the image: scale so the page's larger relative side fits.
    let scale = (settings.page_size / size.as_vec2())
        .max_element()
        .max(f32::MIN_POSITIVE);
    // Every shape's z between the clip planes (shapes are blended, ordered by z, so any z draws).
    // A child's world z is a sum of local z's, so it lies between the sums of the negative and of
    // the positive ones.
    let zs = || shapes.iter().map(|s| s.transform.z);
    let (near, far) = DepthSpan::of([
        zs().filter(|z| *z < 0.0).sum::<f32>(),
        zs().filter(|z| *z > 0.0).sum::<f32>(),
    ])
    .clip_planes(0.0);
    app.world_mut().spawn((
        Camera2d,
        RenderTarget::Image(handle.clone().into()),
        Projection::Orthographic(OrthographicProjection {
            near,
            far,
            scale,
            ..OrthographicProjection::default_2d()
        }),
    ));
    let root = (drawn == Drawn::Batched).then(|| {
        app.world_mut()
            .spawn((
                Transform::default(),
                Visibility::default(),
                inbetween_shapes::DrawBatched,
            ))
            .id()
    });
    // Each image read once, shared by the parts that show it (as the editor and a game do).
    let mut textures_by_path: std::collections::HashMap<&str, Handle<Image>> = Default::default();
    for shape in shapes {
        let entity = spawn_shape(app.world_mut(), shape);
        if let Some(root) = root
            && shape.parent.is_none()
        {
            app.world_mut().entity_mut(entity).insert(ChildOf(root));
        }
        let textures: Vec<Option<inbetween_shapes::PartTexture>> = shape
            .images
            .iter()
            .map(|i| {
                let handle = match textures_by_path.get(i.path.as_str()) {
                    Some(h) => h.clone(),
                    None => {
                        let image = crate::images::bevy_image(images.get(&i.path)?);
                        let h = app.world_mut().resource_mut::<Assets<Image>>().add(image);
                        textures_by_path.insert(&i.path, h.clone());
                        h
                    }
                };
                Some(inbetween_shapes::PartTexture::in_region(handle, i.region))
            })
            .collect();
        if !textures.is_empty() {
            app.world_mut()
                .entity_mut(entity)
                .insert(inbetween_shapes::PartTextures(textures));
        }
    }
    app.insert_resource(CaptureRequest::new(
        CaptureTarget::Image(handle),
        None,
        false,
    ));
    let frame = app.world().resource::<CapturedFrame>().clone();
    for _ in 0..MAX_FRAMES + 10 {
        app.update();
        if let Some(image) = frame.take() {
            return Ok(image);
        }
    }
    Err(RenderError::NoFrame)
}
