//! PNG: one frame to a file, and a folder of numbered PNGs (one per frame).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, channel, sync_channel};
use std::thread::JoinHandle;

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
/// sequence is cheap to export again, an `fsync` a frame is not), on a thread of the sink's own
/// so the next frame renders meanwhile (at most [`FRAMES_IN_FLIGHT`] frames wait for it; the
/// bytes do not depend on the thread). All are renamed into place by
/// [`finish`](FrameSink::finish). Until then nothing of the new export is visible,
/// and dropping the sink (an error, a cancel) deletes the temporary files and the folder if the
/// sink created it. Once every frame is in place, the frames of an earlier, longer export into
/// the same folder are removed: files named exactly like this sequence's (`PREFIX_` then the
/// same number of digits, then `.png`) whose index is past the new last frame, so nobody takes
/// them for part of the new export. Nothing else in the folder is touched.
#[derive(Debug)]
pub struct PngSequenceSink {
    folder: PathBuf,
    prefix: String,
    state: SinkState,
    staged: Vec<Staged>,
    created_folder: bool,
    worker: Option<Worker>,
}

/// Frames handed to the encoding thread and not yet encoded, at most.
pub const FRAMES_IN_FLIGHT: usize = 2;

/// One frame's file encoded by the worker, and the frame's buffer back for reuse.
type Encoded = (Result<Staged, ExportError>, RgbaFrame);

/// The encoding thread: frames in, staged files (and the buffers) out, in order.
#[derive(Debug)]
struct Worker {
    jobs: Option<SyncSender<(PathBuf, RgbaFrame)>>,
    results: Receiver<Encoded>,
    thread: Option<JoinHandle<()>>,
    /// Buffers back from the worker, for the next frames.
    spare: Vec<RgbaFrame>,
}

impl Worker {
    fn start() -> Result<Self, ExportError> {
        let (jobs, inbox) = sync_channel::<(PathBuf, RgbaFrame)>(FRAMES_IN_FLIGHT);
        let (outbox, results) = channel::<Encoded>();
        let thread = std::thread::Builder::new()
            .name("png-encoder".into())
            .spawn(move || {
                for (path, frame) in inbox {
                    let staged = stage_png(&path, &frame, false);
                    if outbox.send((staged, frame)).is_err() {
                        return;
                    }
                }
            })
            .map_err(|e| ExportError::io(Path::new("png-encoder thread"), e))?;
        Ok(Self {
            jobs: Some(jobs),
            results,
            thread: Some(thread),
            spare: Vec::new(),
        })
    }

    /// Moves what the worker finished into `staged`; the first error it met, if any.
    fn collect(&mut self, staged: &mut Vec<Staged>, wait: bool) -> Result<(), ExportError> {
        let mut first_error = None;
        loop {
            let next = if wait {
                self.results.recv().ok()
            } else {
                self.results.try_recv().ok()
            };
            let Some((result, frame)) = next else {
                break;
            };
            self.spare.push(frame);
            match result {
                Ok(s) => staged.push(s),
                Err(e) => {
                    first_error.get_or_insert(e);
                }
            }
        }
        first_error.map_or(Ok(()), Err)
    }

    /// Hands `frame` (copied) to the worker to be written to `path`; waits while
    /// [`FRAMES_IN_FLIGHT`] frames are queued.
    fn send(&mut self, path: PathBuf, frame: &RgbaFrame) -> Result<(), ExportError> {
        let mut copy = match self.spare.pop() {
            Some(f) if (f.width(), f.height()) == (frame.width(), frame.height()) => f,
            _ => RgbaFrame::new(frame.width(), frame.height()),
        };
        copy.as_bytes_mut().copy_from_slice(frame.as_bytes());
        let stopped = || ExportError::Sequence("the PNG encoder thread stopped");
        let jobs = self.jobs.as_ref().ok_or_else(stopped)?;
        jobs.send((path, copy)).map_err(|_| stopped())
    }

    /// Stops taking frames and waits for the thread to end.
    fn stop(&mut self) {
        self.jobs = None;
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.stop();
        // Files still in the channel are dropped with it: their temporaries are deleted.
    }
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
            worker: None,
        }
    }

    /// The path of frame `index` in a sequence of `frame_count` frames.
    pub fn frame_path(&self, index: u32, frame_count: u32) -> PathBuf {
        let digits = digits_for(frame_count);
        self.folder
            .join(format!("{}_{index:0digits$}.png", self.prefix))
    }

    /// The frame index in `name` if it is exactly this sequence's pattern with `digits` digits.
    fn index_in(&self, name: &str, digits: usize) -> Option<u64> {
        let number = name
            .strip_prefix(self.prefix.as_str())?
            .strip_prefix('_')?
            .strip_suffix(".png")?;
        (number.len() == digits && number.bytes().all(|b| b.is_ascii_digit()))
            .then(|| number.parse().ok())
            .flatten()
    }

    /// Removes the files of this sequence's pattern numbered `frame_count` or more: what an
    /// earlier, longer export left. Best effort: a file that cannot be removed stays.
    fn remove_stale_frames(&self, frame_count: u32) {
        let digits = digits_for(frame_count);
        let Ok(entries) = std::fs::read_dir(&self.folder) else {
            return;
        };
        for entry in entries.flatten() {
            let Some(index) = entry
                .file_name()
                .to_str()
                .and_then(|name| self.index_in(name, digits))
            else {
                continue;
            };
            let is_file = entry.file_type().is_ok_and(|t| t.is_file());
            if is_file && index >= u64::from(frame_count) {
                let _ = std::fs::remove_file(entry.path());
            }
        }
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
        if self.worker.is_none() {
            self.worker = Some(Worker::start()?);
        }
        let Some(worker) = self.worker.as_mut() else {
            return Err(ExportError::Sequence("the PNG encoder thread stopped"));
        };
        worker.collect(&mut self.staged, false)?;
        worker.send(path, frame)
    }

    fn finish(&mut self) -> Result<(), ExportError> {
        let info = self.state.finish()?;
        if let Some(mut worker) = self.worker.take() {
            worker.jobs = None;
            worker.collect(&mut self.staged, true)?;
            worker.stop();
        }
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
        self.remove_stale_frames(info.frame_count);
        Ok(())
    }
}

/// The digits of a frame number in a sequence of `frame_count` frames: at least four.
fn digits_for(frame_count: u32) -> usize {
    frame_count.saturating_sub(1).to_string().len().max(4)
}

impl Drop for PngSequenceSink {
    fn drop(&mut self) {
        // The worker first, so no file appears after the folder is cleaned.
        self.worker = None;
        self.staged.clear();
        if self.created_folder {
            let _ = std::fs::remove_dir(&self.folder);
        }
    }
}
