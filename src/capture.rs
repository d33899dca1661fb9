//! Capturing a rendered frame once it is really drawn.
//!
//! Render pipelines compile asynchronously (dozens of frames on a software renderer), so a capture
//! after a fixed few frames can come out blank. [`CapturePlugin`] watches the render world's
//! pipeline cache and takes the screenshot only after it has had nothing waiting for
//! [`READY_FRAMES`] frames in a row (or after [`MAX_FRAMES`], with a warning).

use std::path::PathBuf;
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::{Arc, Mutex};

use bevy::prelude::*;
use bevy::render::render_resource::PipelineCache;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};
use bevy::render::{Render, RenderApp, RenderSystems};

/// Consecutive frames with no pipeline waiting before a capture.
pub const READY_FRAMES: u32 = 10;
/// Frames after which a capture is taken regardless.
pub const MAX_FRAMES: u32 = 3000;

/// Where to capture from.
#[derive(Clone, Debug)]
pub enum CaptureTarget {
    /// The primary window.
    PrimaryWindow,
    /// A render-target image.
    Image(Handle<Image>),
}

/// A request to capture one frame.
#[derive(Resource, Clone, Debug)]
pub struct CaptureRequest {
    /// What to capture.
    pub target: CaptureTarget,
    /// Save the capture here as PNG.
    pub path: Option<PathBuf>,
    /// Quit once the capture is saved.
    pub exit: bool,
    frames: u32,
    requested: bool,
}

impl CaptureRequest {
    /// Whether frames must still run for it: until the capture is asked for, and, when it quits
    /// once saved, until then.
    pub fn waiting(&self) -> bool {
        !self.requested || self.exit
    }

    /// A request for `target`.
    pub fn new(target: CaptureTarget, path: Option<PathBuf>, exit: bool) -> Self {
        Self {
            target,
            path,
            exit,
            frames: 0,
            requested: false,
        }
    }
}

/// The captured frame, shared so a caller outside the app can take it.
#[derive(Resource, Clone, Default)]
pub struct CapturedFrame(pub Arc<Mutex<Option<image::RgbaImage>>>);

impl CapturedFrame {
    /// Takes the captured image, if there is one yet.
    pub fn take(&self) -> Option<image::RgbaImage> {
        self.0.lock().ok().and_then(|mut g| g.take())
    }
}

/// Consecutive frames the render world's pipeline cache had nothing waiting.
#[derive(Resource, Clone, Default)]
pub struct PipelinesReady(Arc<AtomicU32>);

impl PipelinesReady {
    /// The current count.
    pub fn frames(&self) -> u32 {
        self.0.load(Ordering::Relaxed)
    }

    /// Whether pipelines compiled lately: until they have settled, frames still change on their
    /// own (a shape appears once its pipeline is ready).
    pub fn settling(&self) -> bool {
        self.frames() < READY_FRAMES
    }
}

/// Adds pipeline tracking and frame capture.
pub struct CapturePlugin;

impl Plugin for CapturePlugin {
    fn build(&self, app: &mut App) {
        let ready = PipelinesReady::default();
        app.insert_resource(ready.clone())
            .init_resource::<CapturedFrame>()
            .add_systems(
                Last,
                request_capture.run_if(resource_exists::<CaptureRequest>),
            );
        if let Some(render_app) = app.get_sub_app_mut(RenderApp) {
            render_app
                .insert_resource(ready)
                .add_systems(Render, track_pipelines.in_set(RenderSystems::Cleanup));
        }
    }
}

fn track_pipelines(cache: Res<PipelineCache>, ready: Res<PipelinesReady>) {
    if cache.waiting_pipelines().next().is_none() {
        ready.0.fetch_add(1, Ordering::Relaxed);
    } else {
        ready.0.store(0, Ordering::Relaxed);
    }
}

fn request_capture(
    mut commands: Commands,
    mut request: ResMut<CaptureRequest>,
    ready: Res<PipelinesReady>,
) {
    request.frames += 1;
    if request.requested {
        return;
    }
    let timed_out = request.frames >= MAX_FRAMES;
    if !(ready.frames() >= READY_FRAMES && request.frames >= 2 * READY_FRAMES || timed_out) {
        return;
    }
    if timed_out {
        warn!("pipelines still compiling after {MAX_FRAMES} frames; capturing anyway");
    }
    request.requested = true;
    let screenshot = match &request.target {
        CaptureTarget::PrimaryWindow => Screenshot::primary_window(),
        CaptureTarget::Image(handle) => Screenshot::image(handle.clone()),
    };
    commands.spawn(screenshot).observe(on_captured);
}

fn on_captured(
    captured: On<ScreenshotCaptured>,
    request: Res<CaptureRequest>,
    frame: Res<CapturedFrame>,
    mut exit: MessageWriter<AppExit>,
) {
    let image = match captured.image.clone().try_into_dynamic() {
        Ok(image) => image.to_rgba8(),
        Err(e) => {
            error!("cannot read the captured frame: {e}");
            exit.write(AppExit::error());
            return;
        }
    };
    if let Some(path) = &request.path {
        // The window's alpha is not meaningful; save opaque RGB.
        let rgb = image::DynamicImage::ImageRgba8(image.clone()).to_rgb8();
        match rgb.save(path) {
            Ok(()) => info!("saved {}", path.display()),
            Err(e) => {
                error!("cannot save {}: {e}", path.display());
                exit.write(AppExit::error());
                return;
            }
        }
    }
    if let Ok(mut slot) = frame.0.lock() {
        *slot = Some(image);
    }
    if request.exit {
        exit.write(AppExit::Success);
    }
}
