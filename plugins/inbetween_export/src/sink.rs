//! The extension point of export: a [`FrameSink`] takes rendered frames one by one. PNG
//! sequences, GIF, APNG, sprite sheets and ffmpeg video are sinks; [`crate::export`] drives any
//! of them.

use crate::error::ExportError;
use crate::frame::RgbaFrame;
use crate::raster::check_size;

/// The highest frame rate a document has (fps is an integer 1..=240).
pub const MAX_FPS: u32 = 240;

/// What a sink is told before the first frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SequenceInfo {
    /// Frame width in pixels.
    pub width: u32,
    /// Frame height in pixels.
    pub height: u32,
    /// Frames per second, 1 to [`MAX_FPS`].
    pub fps: u32,
    /// How many frames will be pushed (at least 1).
    pub frame_count: u32,
}

impl SequenceInfo {
    /// Checks the size (1 to 8192 a side), the frame rate and that there is a frame.
    pub fn check(&self) -> Result<(), ExportError> {
        check_size(self.width, self.height)?;
        if !(1..=MAX_FPS).contains(&self.fps) {
            return Err(ExportError::BadFps(self.fps));
        }
        if self.frame_count == 0 {
            return Err(ExportError::NoFrames);
        }
        Ok(())
    }

    /// How long frame `index` shows, in `1 / units_per_second` (100 for a GIF's centiseconds,
    /// 1000 for milliseconds). Frame `i` starts at `round(i * units / fps)`, so the rounding of
    /// each frame is taken back by the next and the sequence lasts `frame_count / fps` seconds to
    /// within one unit.
    pub fn frame_duration(&self, index: u32, units_per_second: u32) -> u32 {
        let start = |i: u32| -> u64 {
            // round(i * units / fps), halves up, in integers.
            let n = i as u64 * units_per_second as u64;
            let d = self.fps.max(1) as u64;
            (2 * n + d) / (2 * d)
        };
        (start(index + 1) - start(index)) as u32
    }

    /// Checks that `frame` has this sequence's size.
    pub fn check_frame(&self, frame: &RgbaFrame) -> Result<(), ExportError> {
        if (frame.width(), frame.height()) == (self.width, self.height) {
            Ok(())
        } else {
            Err(ExportError::FrameSize {
                expected: (self.width, self.height),
                got: (frame.width(), frame.height()),
            })
        }
    }
}

/// How many times an animation plays.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Looping {
    /// Over and over.
    #[default]
    Forever,
    /// This many times in all (1 plays once and stops; 0 is taken as 1).
    Plays(u16),
}

/// Receives the frames of one export, in order.
///
/// The driver calls [`begin`](FrameSink::begin) once, then, if
/// [`wants_preview`](FrameSink::wants_preview), [`preview_frame`](FrameSink::preview_frame) for
/// every frame, then [`push_frame`](FrameSink::push_frame) for every frame, then
/// [`finish`](FrameSink::finish). Only `finish` makes the output appear (atomically): a sink
/// dropped before it, after an error or a cancel, removes everything it wrote.
pub trait FrameSink {
    /// Starts the export. Checks the sequence and the destination (a missing or unwritable folder
    /// is an error here, before any frame is rendered).
    fn begin(&mut self, info: &SequenceInfo) -> Result<(), ExportError>;

    /// True when the sink must see every frame once before it writes any (the GIF's palette,
    /// shared by all frames). Rendering is cheap and deterministic, so the driver renders twice
    /// rather than holding every frame in memory.
    fn wants_preview(&self) -> bool {
        false
    }

    /// One frame of the preview pass, in order.
    fn preview_frame(&mut self, _frame: &RgbaFrame) -> Result<(), ExportError> {
        Ok(())
    }

    /// The next frame to write.
    fn push_frame(&mut self, frame: &RgbaFrame) -> Result<(), ExportError>;

    /// Completes the output and moves it into place.
    fn finish(&mut self) -> Result<(), ExportError>;
}

impl<S: FrameSink + ?Sized> FrameSink for Box<S> {
    fn begin(&mut self, info: &SequenceInfo) -> Result<(), ExportError> {
        (**self).begin(info)
    }
    fn wants_preview(&self) -> bool {
        (**self).wants_preview()
    }
    fn preview_frame(&mut self, frame: &RgbaFrame) -> Result<(), ExportError> {
        (**self).preview_frame(frame)
    }
    fn push_frame(&mut self, frame: &RgbaFrame) -> Result<(), ExportError> {
        (**self).push_frame(frame)
    }
    fn finish(&mut self) -> Result<(), ExportError> {
        (**self).finish()
    }
}

/// Tracks a sink's progress through begin, frames and finish, so misuse is an error, not a
/// corrupt file.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct SinkState {
    info: Option<SequenceInfo>,
    pushed: u32,
    finished: bool,
}

impl SinkState {
    /// Records `begin`.
    pub(crate) fn begin(&mut self, info: &SequenceInfo) -> Result<(), ExportError> {
        if self.info.is_some() {
            return Err(ExportError::Sequence("begin called twice"));
        }
        info.check()?;
        self.info = Some(*info);
        Ok(())
    }

    /// The sequence, once begun.
    pub(crate) fn info(&self) -> Result<SequenceInfo, ExportError> {
        self.info
            .ok_or(ExportError::Sequence("a frame before begin"))
    }

    /// Checks a frame about to be written and returns its index.
    pub(crate) fn next_frame(&mut self, frame: &RgbaFrame) -> Result<u32, ExportError> {
        let info = self.info()?;
        if self.finished || self.pushed >= info.frame_count {
            return Err(ExportError::Sequence("more frames than announced"));
        }
        info.check_frame(frame)?;
        self.pushed += 1;
        Ok(self.pushed - 1)
    }

    /// Checks that every frame was written, and marks the sink finished.
    pub(crate) fn finish(&mut self) -> Result<SequenceInfo, ExportError> {
        let info = self.info()?;
        if self.finished {
            return Err(ExportError::Sequence("finish called twice"));
        }
        if self.pushed != info.frame_count {
            return Err(ExportError::Sequence("fewer frames than announced"));
        }
        self.finished = true;
        Ok(info)
    }
}
