//! One driver for every sink: render each frame, hand it over, report progress, stop on cancel.
//!
//! Frames are independent, so [`export_threaded`] is a pipeline: this thread samples the scenes
//! in order (sampling runs one Bevy world) and hands each to the next free rasteriser thread (one
//! [`Rasterizer`] each, scoped threads), which renders it into a frame buffer from a small pool;
//! the finished frames come back in any order and go to the sink in order. Sampling, rendering
//! and the sink overlap, no thread waits for a batch's slowest frame, and only `threads` frame
//! buffers exist. The rasteriser is deterministic, so the bytes are those of a one-thread
//! export.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, mpsc};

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
/// Cancel is read before every scene is sampled and before each frame is handed over.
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
    let mut done = 0;
    for pass in 0..passes {
        let preview = pass + 1 < passes;
        let mut hand_over = |frame: &RgbaFrame| -> Result<(), ExportError> {
            if cancel.load(Ordering::Relaxed) {
                return Err(ExportError::Cancelled);
            }
            if preview {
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
            Ok(())
        };
        if let [rasterizer] = rasterizers.as_mut_slice() {
            let mut frame = RgbaFrame::new(info.width, info.height);
            for i in 0..frame_count {
                if cancel.load(Ordering::Relaxed) {
                    return Err(ExportError::Cancelled);
                }
                rasterizer.render_into(&scene_at(i), &mut frame)?;
                hand_over(&frame)?;
            }
        } else {
            pipeline(
                &mut rasterizers,
                &info,
                &mut scene_at,
                cancel,
                &mut hand_over,
            )?;
        }
    }
    if cancel.load(Ordering::Relaxed) {
        return Err(ExportError::Cancelled);
    }
    sink.finish()
}

/// A scene to render into a frame buffer, and its place in the sequence.
type Job = (u32, FrameScene, RgbaFrame);

/// A rendered frame (or why it could not be), and its place in the sequence.
type Rendered = (u32, Result<RgbaFrame, (ExportError, RgbaFrame)>);

/// One pass over the frames on the rasterisers' threads (see the module docs): `hand_over`
/// gets every frame, in order.
fn pipeline(
    rasterizers: &mut [Rasterizer],
    info: &SequenceInfo,
    scene_at: &mut impl FnMut(u32) -> FrameScene,
    cancel: &AtomicBool,
    hand_over: &mut impl FnMut(&RgbaFrame) -> Result<(), ExportError>,
) -> Result<(), ExportError> {
    let frame_count = info.frame_count;
    // A buffer for each thread to render into. (One more would let a thread go on while the
    // next frame in order is still being rendered, but each fresh buffer costs its page faults,
    // 8 MB at 1920x1080, which measured more than the wait it saves.)
    let pool = rasterizers.len();
    let (jobs, queue) = mpsc::sync_channel::<Job>(rasterizers.len());
    let queue = Mutex::new(queue);
    let (results, finished) = mpsc::channel::<Rendered>();
    std::thread::scope(|scope| {
        let workers: Vec<_> = rasterizers
            .iter_mut()
            .map(|rasterizer| {
                let (queue, results) = (&queue, results.clone());
                scope.spawn(move || {
                    loop {
                        // The lock is held only while waiting for the next job.
                        let job = match queue.lock() {
                            Ok(q) => q.recv(),
                            Err(_) => return,
                        };
                        let Ok((i, scene, mut frame)) = job else {
                            return;
                        };
                        let rendered = match rasterizer.render_into(&scene, &mut frame) {
                            Ok(()) => Ok(frame),
                            Err(e) => Err((e, frame)),
                        };
                        if results.send((i, rendered)).is_err() {
                            return;
                        }
                    }
                })
            })
            .collect();
        drop(results);
        let outcome = (|| -> Result<(), ExportError> {
            let mut free: Vec<RgbaFrame> = Vec::with_capacity(pool);
            let mut made = 0;
            let mut waiting: BTreeMap<u32, RgbaFrame> = BTreeMap::new();
            let (mut sent, mut next) = (0u32, 0u32);
            while next < frame_count {
                // Keep every thread busy: a scene for each free buffer.
                while sent < frame_count && (made < pool || !free.is_empty()) {
                    if cancel.load(Ordering::Relaxed) {
                        return Err(ExportError::Cancelled);
                    }
                    let frame = match free.pop() {
                        Some(f) => f,
                        None => {
                            made += 1;
                            RgbaFrame::new(info.width, info.height)
                        }
                    };
                    jobs.send((sent, scene_at(sent), frame))
                        .map_err(|_| ExportError::Sequence("a render thread stopped"))?;
                    sent += 1;
                }
                let (i, rendered) = finished
                    .recv()
                    .map_err(|_| ExportError::Sequence("a render thread panicked"))?;
                waiting.insert(i, rendered.map_err(|(e, _)| e)?);
                // Every frame that is next in order goes to the sink.
                while let Some(frame) = waiting.remove(&next) {
                    hand_over(&frame)?;
                    free.push(frame);
                    next += 1;
                }
            }
            Ok(())
        })();
        // No more jobs: the threads finish what they hold and stop.
        drop(jobs);
        let joined = workers.into_iter().all(|w| w.join().is_ok());
        match outcome {
            Ok(()) if !joined => Err(ExportError::Sequence("a render thread panicked")),
            other => other,
        }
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
