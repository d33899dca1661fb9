//! PNG: one frame to a file, and a folder of numbered PNGs (one per frame).

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::atomic::{AtomicFile, Staged};
use crate::error::ExportError;
use crate::frame::RgbaFrame;
use crate::sink::{FrameSink, SequenceInfo, SinkState};

/// Encodes `frame` as an 8-bit RGBA PNG into `w`, with the png crate's `Fast` compression
/// (fdeflate: flat-colour frames shrink well and encode several times faster than `Balanced`).
pub fn encode_png<W: Write>(frame: &RgbaFrame, w: W) -> Result<(), png::EncodingError> {
    let mut encoder = png::Encoder::new(w, frame.width(), frame.height());
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Fast);
    encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(frame.as_bytes())?;
    writer.finish()
}

/// Writes `frame` to `path` as a PNG, atomically: a temporary file in the same folder is renamed
/// over `path` once complete, so an existing file is replaced only by a whole new one.
pub fn write_png(path: &Path, frame: &RgbaFrame) -> Result<(), ExportError> {
    stage_png(path, frame, true)?.persist()
}

/// Encodes `frame` to a complete temporary file beside `path`, not yet renamed; `sync` waits
/// for the disk.
fn stage_png(path: &Path, frame: &RgbaFrame, sync: bool) -> Result<Staged, ExportError> {
    let file = AtomicFile::create(path)?;
    let mut w = file.writer()?;
    encode_png(frame, &mut w).map_err(|e| encode_error(path, e))?;
    w.flush().map_err(|e| ExportError::io(path, e))?;
    drop(w);
    if sync {
        file.stage()
    } else {
        Ok(file.stage_unsynced())
    }
}

/// A png crate error as an [`ExportError`] naming `path` (I/O errors stay I/O errors).
pub(crate) fn encode_error(path: &Path, e: png::EncodingError) -> ExportError {
    match e {
        png::EncodingError::IoError(io) => ExportError::io(path, io),
        other => ExportError::encode(path, other),
    }
}

/// A folder of PNGs, `PREFIX_0000.png`, `PREFIX_0001.png`, ... (at least four digits, more when
/// there are 10,000 frames or more).
///
/// Every frame is encoded to a temporary file in the folder as it arrives (not `fsync`ed: a
/// sequence is cheap to export again, an `fsync` a frame is not); all are renamed into place by
/// [`finish`](FrameSink::finish). Until then nothing of the new export is visible,
/// and dropping the sink (an error, a cancel) deletes the temporary files and the folder if the
/// sink created it. Frames of an earlier, longer export beyond this one's count are left as
/// they were.
#[derive(Debug)]
pub struct PngSequenceSink {
    folder: PathBuf,
    prefix: String,
    state: SinkState,
    staged: Vec<Staged>,
    created_folder: bool,
}

impl PngSequenceSink {
    /// Frames go into `folder` (created if missing; its parent must exist), named
    /// `{prefix}_{index}.png` with the index from 0.
    pub fn new(folder: impl Into<PathBuf>, prefix: impl Into<String>) -> Self {
        Self {
            folder: folder.into(),
            prefix: prefix.into(),
            state: SinkState::default(),
            staged: Vec::new(),
            created_folder: false,
        }
    }

    /// The path of frame `index` in a sequence of `frame_count` frames.
    pub fn frame_path(&self, index: u32, frame_count: u32) -> PathBuf {
        let digits = frame_count.saturating_sub(1).to_string().len().max(4);
        self.folder
            .join(format!("{}_{index:0digits$}.png", self.prefix))
    }
}

impl FrameSink for PngSequenceSink {
    fn begin(&mut self, info: &SequenceInfo) -> Result<(), ExportError> {
        self.state.begin(info)?;
        match std::fs::metadata(&self.folder) {
            Ok(meta) if meta.is_dir() => Ok(()),
            Ok(_) => Err(ExportError::io(
                &self.folder,
                std::io::Error::new(std::io::ErrorKind::NotADirectory, "not a folder"),
            )),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                std::fs::create_dir(&self.folder).map_err(|e| ExportError::io(&self.folder, e))?;
                self.created_folder = true;
                Ok(())
            }
            Err(e) => Err(ExportError::io(&self.folder, e)),
        }
    }

    fn push_frame(&mut self, frame: &RgbaFrame) -> Result<(), ExportError> {
        let index = self.state.next_frame(frame)?;
        let count = self.state.info()?.frame_count;
        let path = self.frame_path(index, count);
        self.staged.push(stage_png(&path, frame, false)?);
        Ok(())
    }

    fn finish(&mut self) -> Result<(), ExportError> {
        self.state.finish()?;
        let mut placed: Vec<PathBuf> = Vec::with_capacity(self.staged.len());
        for staged in std::mem::take(&mut self.staged) {
            let dest = staged.dest().to_path_buf();
            if let Err(e) = staged.persist() {
                // Take back the frames already renamed: no partial sequence is left.
                for p in &placed {
                    let _ = std::fs::remove_file(p);
                }
                return Err(e);
            }
            placed.push(dest);
        }
        self.created_folder = false;
        Ok(())
    }
}

impl Drop for PngSequenceSink {
    fn drop(&mut self) {
        self.staged.clear();
        if self.created_folder {
            let _ = std::fs::remove_dir(&self.folder);
        }
    }
}
