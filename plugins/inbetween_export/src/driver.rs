//! One driver for every sink: render each frame, hand it over, report progress, stop on cancel.
//!
//! Frames are independent, so [`export_threaded`] rasterises a batch of them at once, one
//! [`Rasterizer`] per thread (scoped threads; the scenes are sampled in order first, since
//! sampling runs one Bevy world), and hands them to the sink in order. The rasteriser is
//! deterministic, so the bytes are those of a one-thread export.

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
    /// Passes over the frames: 2 when the sink looks at every frame before writing (a GIF's
    /// palette), else 1. `total / passes` is the number of frames exported.
    pub passes: u32,
}

impl Progress {
    /// The frame count of the export (one pass).
    pub fn frames(&self) -> u32 {
        self.total / self.passes.max(1)
    }

    /// The pass under way, from 1, and the frames done in it.
    pub fn in_pass(&self) -> (u32, u32) {
        let frames = self.frames().max(1);
        let pass = (self.done.saturating_sub(1) / frames + 1).min(self.passes.max(1));
        (pass, self.done - (pass - 1) * frames)
    }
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
    scene_at: impl FnMut(u32) -> FrameScene,
    sink: S,
    cancel: &AtomicBool,
    on_progress: impl FnMut(Progress),
) -> Result<(), ExportError> {
    export_threaded(
        options,
        fps,
        frame_count,
        scene_at,
        sink,
        cancel,
        on_progress,
        1,
    )
}

/// [`export`] rasterising on `threads` threads (at least 1): the same frames, the same bytes.
/// Cancel is read before every batch of `4 * threads` frames and before each frame is handed
/// over.
#[allow(clippy::too_many_arguments)]
pub fn export_threaded<S: FrameSink>(
    options: &RenderOptions,
    fps: u32,
    frame_count: u32,
    mut scene_at: impl FnMut(u32) -> FrameScene,
    mut sink: S,
    cancel: &AtomicBool,
    mut on_progress: impl FnMut(Progress),
    threads: usize,
) -> Result<(), ExportError> {
    let threads = threads.max(1);
    let mut rasterizers = (0..threads)
        .map(|_| Rasterizer::new(*options))
        .collect::<Result<Vec<_>, _>>()?;
    let info = SequenceInfo {
        width: options.width,
        height: options.height,
        fps,
        frame_count,
    };
    info.check()?;
    sink.begin(&info)?;
    let passes: u32 = if sink.wants_preview() { 2 } else { 1 };
    let total = frame_count.saturating_mul(passes);
    let batch = (threads * 4).min(frame_count as usize).max(1);
    let mut frames: Vec<RgbaFrame> = (0..batch)
        .map(|_| RgbaFrame::new(info.width, info.height))
        .collect();
    let mut done = 0;
    for pass in 0..passes {
        let mut start = 0;
        while start < frame_count {
            if cancel.load(Ordering::Relaxed) {
                return Err(ExportError::Cancelled);
            }
            let end = (start + batch as u32).min(frame_count);
            let scenes: Vec<FrameScene> = (start..end).map(&mut scene_at).collect();
            let frames = &mut frames[..scenes.len()];
            render_batch(&mut rasterizers, &scenes, frames)?;
            for frame in frames.iter() {
                if cancel.load(Ordering::Relaxed) {
                    return Err(ExportError::Cancelled);
                }
                if pass + 1 < passes {
                    sink.preview_frame(frame)?;
                } else {
                    sink.push_frame(frame)?;
                }
                done += 1;
                on_progress(Progress {
                    done,
                    total,
                    passes,
                });
            }
            start = end;
        }
    }
    if cancel.load(Ordering::Relaxed) {
        return Err(ExportError::Cancelled);
    }
    sink.finish()
}

/// Renders `scenes[i]` into `frames[i]`, the scenes split in runs over the rasterisers' threads.
fn render_batch(
    rasterizers: &mut [Rasterizer],
    scenes: &[FrameScene],
    frames: &mut [RgbaFrame],
) -> Result<(), ExportError> {
    if rasterizers.len() == 1 || scenes.len() == 1 {
        for (scene, frame) in scenes.iter().zip(frames) {
            rasterizers[0].render_into(scene, frame)?;
        }
        return Ok(());
    }
    let run = scenes.len().div_ceil(rasterizers.len());
    std::thread::scope(|scope| {
        let workers: Vec<_> = rasterizers
            .iter_mut()
            .zip(scenes.chunks(run).zip(frames.chunks_mut(run)))
            .map(|(rasterizer, (scenes, frames))| {
                scope.spawn(move || {
                    scenes
                        .iter()
                        .zip(frames)
                        .try_for_each(|(scene, frame)| rasterizer.render_into(scene, frame))
                })
            })
            .collect();
        workers.into_iter().try_for_each(|w| {
            w.join()
                .unwrap_or(Err(ExportError::Sequence("a render thread panicked")))
        })
    })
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
            on_progress(Progress {
                done,
                total,
                passes,
            });
        }
    }
    if cancel.load(Ordering::Relaxed) {
        return Err(ExportError::Cancelled);
    }
    sink.finish()
}
