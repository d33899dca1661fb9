//! APNG (animated PNG) through the png crate's animated writer: every frame whole, the delay
//! `1 / fps` exactly as the fraction APNG stores.

use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;

use crate::atomic::AtomicFile;
use crate::encode::png::encode_error;
use crate::error::ExportError;
use crate::frame::RgbaFrame;
use crate::sink::{FrameSink, Looping, SequenceInfo, SinkState};

/// An animated PNG at `path`, written atomically (a temporary file renamed at the end).
pub struct ApngSink {
    path: PathBuf,
    looping: Looping,
    state: SinkState,
    file: Option<AtomicFile>,
    writer: Option<png::Writer<BufWriter<File>>>,
}

impl std::fmt::Debug for ApngSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ApngSink")
            .field("path", &self.path)
            .field("looping", &self.looping)
            .finish_non_exhaustive()
    }
}

impl ApngSink {
    /// An APNG at `path` that plays as `looping` says.
    pub fn new(path: impl Into<PathBuf>, looping: Looping) -> Self {
        Self {
            path: path.into(),
            looping,
            state: SinkState::default(),
            file: None,
            writer: None,
        }
    }
}

/// APNG's `num_plays`: 0 loops forever.
fn num_plays(looping: Looping) -> u32 {
    match looping {
        Looping::Forever => 0,
        Looping::Plays(n) => n.max(1) as u32,
    }
}

impl FrameSink for ApngSink {
    fn begin(&mut self, info: &SequenceInfo) -> Result<(), ExportError> {
        self.state.begin(info)?;
        let file = AtomicFile::create(&self.path)?;
        let mut encoder = png::Encoder::new(file.writer()?, info.width, info.height);
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::Fast);
        encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        let path = &self.path;
        encoder
            .set_animated(info.frame_count, num_plays(self.looping))
            .map_err(|e| encode_error(path, e))?;
        // fps is at most 240, so the fraction fits APNG's u16 fields.
        encoder
            .set_frame_delay(1, info.fps as u16)
            .map_err(|e| encode_error(path, e))?;
        self.writer = Some(encoder.write_header().map_err(|e| encode_error(path, e))?);
        self.file = Some(file);
        Ok(())
    }

    fn push_frame(&mut self, frame: &RgbaFrame) -> Result<(), ExportError> {
        self.state.next_frame(frame)?;
        let writer = self
            .writer
            .as_mut()
            .ok_or(ExportError::Sequence("a frame before begin"))?;
        writer
            .write_image_data(frame.as_bytes())
            .map_err(|e| encode_error(&self.path, e))
    }

    fn finish(&mut self) -> Result<(), ExportError> {
        self.state.finish()?;
        let (Some(writer), Some(file)) = (self.writer.take(), self.file.take()) else {
            return Err(ExportError::Sequence("finish before begin"));
        };
        writer.finish().map_err(|e| encode_error(&self.path, e))?;
        file.commit()
    }
}
