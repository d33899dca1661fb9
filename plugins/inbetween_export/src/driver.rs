//! One driver for every sink: render each frame, hand it over, report progress, stop on cancel.

use std::sync::atomic::{AtomicBool, Ordering};

use crate::error::ExportError;
use crate::frame::RgbaFrame;
use crate::raster::Rasterizer;
use crate::scene::{FrameScene, RenderOptions};
use crate::sink::{FrameSink, SequenceInfo};

/// How far an export has come, reported after every frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// Frames rendered so far, over both passes when the sink wants a preview pass.
    pub done: u32,
    /// Frames to render in all (`frame_count`, or twice it with a preview pass).
    pub total: u32,
}

/// Renders `frame_count` scenes (`scene_at(i)` for `i` in `0..frame_count`; the caller maps `i`
/// to the document's frame) with `options` and hands them to `sink`.
///
/// `cancel` is read before every frame: once true, the export stops with
/// [`ExportError::Cancelled`]. `on_progress` is called after every frame. On any error the sink
/// is dropped before returning, which removes what it wrote; on success its output is in place.
pub fn export<S: FrameSink>(
    options: &RenderOptions,
    fps: u32,
    frame_count: u32,
    mut scene_at: impl FnMut(u32) -> FrameScene,
    sink: S,
    cancel: &AtomicBool,
    on_progress: impl FnMut(Progress),
) -> Result<(), ExportError> {
    let mut rasterizer = Rasterizer::new(*options)?;
    let info = SequenceInfo {
        width: options.width,
        height: options.height,
        fps,
        frame_count,
    };
    export_rendered(
        &info,
        |i, frame| rasterizer.render_into(&scene_at(i), frame),
        sink,
        cancel,
        on_progress,
    )
}

/// The driver over frames the caller renders itself: `frame_at(i, frame)` fills `frame` (of
/// `info`'s size, reused between calls) with frame `i` for `i` in `0..info.frame_count`. For
/// frames from elsewhere than [`Rasterizer`]; same contract as [`export`].
pub fn export_rendered<S: FrameSink>(
    info: &SequenceInfo,
    mut frame_at: impl FnMut(u32, &mut RgbaFrame) -> Result<(), ExportError>,
    mut sink: S,
    cancel: &AtomicBool,
    mut on_progress: impl FnMut(Progress),
) -> Result<(), ExportError> {
    info.check()?;
    sink.begin(info)?;
    let passes: u32 = if sink.wants_preview() { 2 } else { 1 };
    let total = info.frame_count.saturating_mul(passes);
    let mut frame = RgbaFrame::new(info.width, info.height);
    let mut done = 0;
    for pass in 0..passes {
        for i in 0..info.frame_count {
            if cancel.load(Ordering::Relaxed) {
                return Err(ExportError::Cancelled);
            }
            frame_at(i, &mut frame)?;
            if pass + 1 < passes {
                sink.preview_frame(&frame)?;
            } else {
                sink.push_frame(&frame)?;
            }
            done += 1;
            on_progress(Progress { done, total });
        }
    }
    if cancel.load(Ordering::Relaxed) {
        return Err(ExportError::Cancelled);
    }
    sink.finish()
}
