//! One export, as the command line and the editor's dialog ask for it: which frames, at which
//! size, into which format, and the run that renders and writes them.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use bevy::prelude::*;
use inbetween_export::{
    ApngSink, Background, ExportError, FrameSink, GifOptions, GifSink, Looping, MAX_SIDE,
    PngSequenceSink, Progress, RenderOptions, RgbaFrame, SequenceInfo, SheetOptions,
    SpriteSheetSink, VideoContainer, VideoOptions, VideoSink,
};
use inbetween_scene::SceneFile;

use super::frames::DocumentFrames;

/// What an export writes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ExportFormat {
    /// A folder with a PNG per frame, `name_0000.png`.
    #[default]
    PngSequence,
    /// An animated GIF.
    Gif,
    /// An animated PNG.
    Apng,
    /// A sprite sheet `OUT.png` with Aseprite's array JSON `OUT.json` beside it.
    Sheet,
    /// H.264 video in MP4, through `ffmpeg` on `PATH`.
    Mp4,
    /// VP9 video in WebM, through `ffmpeg` on `PATH`.
    Webm,
}

impl ExportFormat {
    /// Every format, in the order the dialog lists them.
    pub const ALL: [ExportFormat; 6] = [
        ExportFormat::PngSequence,
        ExportFormat::Gif,
        ExportFormat::Apng,
        ExportFormat::Sheet,
        ExportFormat::Mp4,
        ExportFormat::Webm,
    ];

    /// The name `--format` takes.
    pub fn name(self) -> &'static str {
        match self {
            ExportFormat::PngSequence => "png",
            ExportFormat::Gif => "gif",
            ExportFormat::Apng => "apng",
            ExportFormat::Sheet => "sheet",
            ExportFormat::Mp4 => "mp4",
            ExportFormat::Webm => "webm",
        }
    }

    /// What the dialog shows.
    pub fn label(self) -> &'static str {
        match self {
            ExportFormat::PngSequence => "PNG sequence (folder)",
            ExportFormat::Gif => "GIF",
            ExportFormat::Apng => "Animated PNG",
            ExportFormat::Sheet => "Sprite sheet + JSON",
            ExportFormat::Mp4 => "MP4 video (ffmpeg)",
            ExportFormat::Webm => "WebM video (ffmpeg)",
        }
    }

    /// The format a `--format` name means.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|f| f.name().eq_ignore_ascii_case(name))
    }

    /// The format an output path implies: its extension, or a folder when it has none.
    pub fn from_path(path: &Path) -> Result<Self, JobError> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            None => Ok(ExportFormat::PngSequence),
            Some("gif") => Ok(ExportFormat::Gif),
            Some("apng") => Ok(ExportFormat::Apng),
            Some("mp4") => Ok(ExportFormat::Mp4),
            Some("webm") => Ok(ExportFormat::Webm),
            Some("png") => Err(JobError::AmbiguousPng(path.to_path_buf())),
            Some(other) => Err(JobError::UnknownFormat(other.to_string())),
        }
    }
}

/// The size of the exported frames.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OutputSize {
    /// The page's size in world units times this factor.
    Scale(f32),
    /// Exactly this many pixels; the page is fitted inside, centred.
    Pixels(u32, u32),
}

impl Default for OutputSize {
    fn default() -> Self {
        OutputSize::Scale(1.0)
    }
}

/// An export as the user asked for it.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportRequest {
    /// The file or folder to write.
    pub output: PathBuf,
    /// What to write.
    pub format: ExportFormat,
    /// The document frames, first and last included (`None`: the whole document).
    pub frames: Option<(u32, u32)>,
    /// Frames per second of the output (`None`: the document's). Another rate samples the
    /// animation at the output's frame times.
    pub fps: Option<u32>,
    /// The frame size.
    pub size: OutputSize,
    /// What is behind the shapes.
    pub background: Background,
    /// How often a GIF or APNG plays.
    pub looping: Looping,
    /// Threads that rasterise frames (`None`: every core but one).
    pub threads: Option<usize>,
}

/// Why an export was refused or failed.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    /// An extension no format has.
    #[error(
        "unknown output format `{0}`: use a folder (PNG per frame), .gif, .apng, .mp4, .webm, or --format sheet"
    )]
    UnknownFormat(String),
    /// `.png` could be a sheet or a single frame.
    #[error("{} is a .png: give a folder for a PNG per frame, .apng for an animated PNG, or --format sheet for a sprite sheet", .0.display())]
    AmbiguousPng(PathBuf),
    /// The range is empty, inverted or past the document.
    #[error("frames {first}..={last}: {why}")]
    BadRange {
        /// First frame asked for.
        first: u32,
        /// Last frame asked for.
        last: u32,
        /// What is wrong with it.
        why: String,
    },
    /// A frame rate out of range.
    #[error("fps {0} is out of range (1 to 240)")]
    BadFps(u32),
    /// A size of 0 or above the cap, or a scale that gives one.
    #[error("the frames would be {0}x{1} pixels; each side must be 1 to {MAX_SIDE}")]
    BadSize(u64, u64),
    /// The folder the output goes into does not exist.
    #[error("the folder {} does not exist", .0.display())]
    MissingFolder(PathBuf),
    /// The document could not be loaded for export.
    #[error("{0}")]
    Document(String),
    /// Rendering or writing failed (the sinks leave no partial file).
    #[error(transparent)]
    Export(#[from] ExportError),
}

/// What an export will do, checked: the frames, their size and rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExportPlan {
    /// First document frame.
    pub first: u32,
    /// Last document frame (included).
    pub last: u32,
    /// Output frames per second.
    pub fps: u32,
    /// Number of output frames.
    pub count: u32,
    /// Output size in pixels.
    pub width: u32,
    /// Output size in pixels.
    pub height: u32,
}

impl ExportPlan {
    /// The document frame (fractional when the output rate differs) of output frame `i`.
    pub fn document_frame(&self, i: u32, document_fps: u32) -> f64 {
        f64::from(self.first) + f64::from(i) * f64::from(document_fps) / f64::from(self.fps)
    }
}

impl ExportRequest {
    /// Checks the request against `file` without writing anything.
    pub fn plan(&self, file: &SceneFile) -> Result<ExportPlan, JobError> {
        let frames = file.frames.max(1);
        let (first, last) = self.frames.unwrap_or((0, frames - 1));
        let bad = |why: &str| JobError::BadRange {
            first,
            last,
            why: why.to_string(),
        };
        if last < first {
            return Err(bad("the last frame is before the first"));
        }
        if last >= frames {
            return Err(bad(&format!(
                "the document's frames are 0..={}",
                frames - 1
            )));
        }
        let fps = self.fps.unwrap_or(file.fps);
        if !(1..=240).contains(&fps) {
            return Err(JobError::BadFps(fps));
        }
        let span = u64::from(last - first);
        let count = span * u64::from(fps) / u64::from(file.fps.max(1)) + 1;
        let count = u32::try_from(count).map_err(|_| bad("too many frames"))?;
        let page = Vec2::from_array(file.page_size);
        let (w, h) = match self.size {
            OutputSize::Pixels(w, h) => (u64::from(w), u64::from(h)),
            OutputSize::Scale(s) => {
                let px = |v: f32| -> u64 {
                    let p = (f64::from(v) * f64::from(s)).round();
                    if p.is_finite() && p >= 0.0 {
                        p.min(u64::MAX as f64) as u64
                    } else {
                        0
                    }
                };
                (px(page.x), px(page.y))
            }
        };
        let side = 1..=u64::from(MAX_SIDE);
        if !side.contains(&w) || !side.contains(&h) {
            return Err(JobError::BadSize(w, h));
        }
        if let Some(folder) = self.output_folder()
            && !folder.is_dir()
        {
            return Err(JobError::MissingFolder(folder));
        }
        Ok(ExportPlan {
            first,
            last,
            fps,
            count,
            width: w as u32,
            height: h as u32,
        })
    }

    /// The folder that must exist before the export: the parent of a file, or of the sequence's
    /// folder (which the export creates).
    fn output_folder(&self) -> Option<PathBuf> {
        let parent = self.output.parent()?;
        Some(if parent.as_os_str().is_empty() {
            PathBuf::from(".")
        } else {
            parent.to_path_buf()
        })
    }

    /// The files the export writes (the sheet's image and JSON, or the one file or folder).
    pub fn outputs(&self) -> Vec<PathBuf> {
        match self.format {
            ExportFormat::Sheet => {
                let (png, json) = sheet_paths(&self.output);
                vec![png, json]
            }
            _ => vec![self.output.clone()],
        }
    }

    /// Renders and writes the frames of `file`, reading `cancel` before every frame and calling
    /// `progress` after each. On error or cancel no output is left half written.
    pub fn run(
        &self,
        file: &SceneFile,
        page_colour: Color,
        images: &crate::images::Images,
        cancel: &AtomicBool,
        progress: impl FnMut(Progress),
    ) -> Result<ExportPlan, JobError> {
        self.run_into(
            file,
            page_colour,
            images,
            cancel,
            progress,
            self.sink(Vec::new()),
        )
    }

    /// A sprite sheet of every clip of `file`, one after the other, each named by a frame tag
    /// (Aseprite's `frameTags`): what a game's sprite animation reads. The other formats write
    /// one output a clip ([`ExportRequest::for_clip`]).
    pub fn run_sheet_of_clips(
        &self,
        file: &SceneFile,
        page_colour: Color,
        images: &crate::images::Images,
        cancel: &AtomicBool,
        mut progress: impl FnMut(Progress),
    ) -> Result<ExportPlan, JobError> {
        let views: Vec<(String, SceneFile)> = file
            .clip_views()
            .iter()
            .filter_map(|c| Some((c.name.to_owned(), file.showing(c.name)?)))
            .collect();
        let mut tags = Vec::new();
        for (name, view) in &views {
            tags.push((name.clone(), self.plan(view)?.count));
        }
        let total = tags.iter().map(|t| t.1).sum();
        let sheet = std::rc::Rc::new(std::cell::RefCell::new(self.sink(tags)));
        let mut plan = None;
        for (i, (_, view)) in views.iter().enumerate() {
            let part = ClipSpan {
                sheet: sheet.clone(),
                total,
                first: i == 0,
                last: i + 1 == views.len(),
            };
            plan = Some(self.run_into(
                view,
                page_colour,
                images,
                cancel,
                &mut progress,
                Box::new(part),
            )?);
        }
        plan.map(|p| ExportPlan { count: total, ..p })
            .ok_or(JobError::Export(inbetween_export::ExportError::NoFrames))
    }

    /// This request for clip `name` of a document with several: a folder `OUT/NAME` for a PNG
    /// sequence, else `OUT`'s stem with `-NAME` (`walk.gif` to `walk-idle.gif`).
    pub fn for_clip(&self, name: &str) -> ExportRequest {
        let output = match self.format {
            ExportFormat::PngSequence => self.output.join(name),
            _ => {
                let stem = self
                    .output
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default();
                let ext = self
                    .output
                    .extension()
                    .map(|e| format!(".{}", e.to_string_lossy()))
                    .unwrap_or_default();
                self.output.with_file_name(format!("{stem}-{name}{ext}"))
            }
        };
        ExportRequest {
            output,
            ..self.clone()
        }
    }

    /// The sink this request writes to; `clips` names a sheet's frame tags.
    fn sink(&self, clips: Vec<(String, u32)>) -> Box<dyn FrameSink> {
        let stem = self
            .output
            .file_stem()
            .map_or_else(|| "frame".to_string(), |s| s.to_string_lossy().into_owned());
        match self.format {
            ExportFormat::PngSequence => Box::new(PngSequenceSink::new(&self.output, stem)),
            ExportFormat::Gif => Box::new(GifSink::new(
                &self.output,
                GifOptions {
                    looping: self.looping,
                    ..GifOptions::default()
                },
            )),
            ExportFormat::Apng => Box::new(ApngSink::new(&self.output, self.looping)),
            ExportFormat::Sheet => {
                let (png, json) = sheet_paths(&self.output);
                Box::new(SpriteSheetSink::new(
                    png,
                    json,
                    SheetOptions {
                        columns: None,
                        tag: stem,
                        clips,
                    },
                ))
            }
            ExportFormat::Mp4 | ExportFormat::Webm => {
                let container = if self.format == ExportFormat::Mp4 {
                    VideoContainer::Mp4
                } else {
                    VideoContainer::WebM
                };
                Box::new(VideoSink::new(&self.output, VideoOptions::new(container)))
            }
        }
    }

    /// [`ExportRequest::run`] into `sink`.
    fn run_into(
        &self,
        file: &SceneFile,
        page_colour: Color,
        images: &crate::images::Images,
        cancel: &AtomicBool,
        progress: impl FnMut(Progress),
        sink: Box<dyn FrameSink>,
    ) -> Result<ExportPlan, JobError> {
        let plan = self.plan(file)?;
        let subframe = plan.fps != file.fps;
        let mut frames = DocumentFrames::new(file, page_colour, subframe)
            .map_err(JobError::Document)?
            .with_images(images.clone());
        let options = RenderOptions::new(plan.width, plan.height).with_background(self.background);
        frames.fit_view(plan.width, plan.height);
        let scene_at = |i: u32| frames.scene_at(plan.document_frame(i, file.fps));
        // By default every core but one, which the encoder (PNG, GIF, ffmpeg) and the editor
        // keep: on 2 cores two rasterisers and the PNG encoder's thread were slower than one
        // rasteriser (BENCHMARKS.md, "Image parts").
        let threads = self.threads.unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map_or(1, std::num::NonZeroUsize::get)
                .saturating_sub(1)
                .max(1)
        });
        inbetween_export::export_threaded(
            &options, plan.fps, plan.count, scene_at, sink, cancel, progress, threads,
        )?;
        Ok(plan)
    }
}

/// One clip's part of a sheet of several: the sheet begins with the first clip (told the
/// frames of all) and is finished after the last.
struct ClipSpan {
    sheet: std::rc::Rc<std::cell::RefCell<Box<dyn FrameSink>>>,
    total: u32,
    first: bool,
    last: bool,
}

impl FrameSink for ClipSpan {
    fn begin(&mut self, info: &SequenceInfo) -> Result<(), inbetween_export::ExportError> {
        if self.first {
            let all = SequenceInfo {
                frame_count: self.total,
                ..*info
            };
            self.sheet.borrow_mut().begin(&all)?;
        }
        Ok(())
    }
    fn push_frame(&mut self, frame: &RgbaFrame) -> Result<(), inbetween_export::ExportError> {
        self.sheet.borrow_mut().push_frame(frame)
    }
    fn finish(&mut self) -> Result<(), inbetween_export::ExportError> {
        if self.last {
            self.sheet.borrow_mut().finish()?;
        }
        Ok(())
    }
}

/// A sheet's image and JSON: `OUT.png` and `OUT.json` (an `OUT` ending in `.png` keeps it).
fn sheet_paths(output: &Path) -> (PathBuf, PathBuf) {
    let base = if output
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
    {
        output.with_extension("")
    } else {
        output.to_path_buf()
    };
    let with = |ext: &str| {
        let mut p = base.clone().into_os_string();
        p.push(ext);
        PathBuf::from(p)
    };
    (with(".png"), with(".json"))
}
