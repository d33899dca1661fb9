//! A sprite sheet: every frame in one PNG grid, and a JSON description in Aseprite's "array"
//! layout, which game engines and Bevy sprite-sheet crates read.
//!
//! ```json
//! { "frames": [ { "filename": "walk_0000.png", "frame": {"x":0,"y":0,"w":64,"h":64},
//!                 "rotated": false, "trimmed": false,
//!                 "spriteSourceSize": {"x":0,"y":0,"w":64,"h":64},
//!                 "sourceSize": {"w":64,"h":64}, "duration": 42 }, ... ],
//!   "meta": { "app": "inbetween", "version": "0.1.0", "image": "walk.png",
//!             "format": "RGBA8888", "size": {"w":256,"h":128}, "scale": "1",
//!             "frameTags": [ {"name":"walk","from":0,"to":11,"direction":"forward"} ] } }
//! ```
//! Frames fill the grid row by row from the top-left; durations are in milliseconds, frame `i`
//! starting at `round(1000 * i / fps)`.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::atomic::AtomicFile;
use crate::encode::png::encode_error;
use crate::error::ExportError;
use crate::frame::RgbaFrame;
use crate::sink::{FrameSink, SequenceInfo, SinkState};

/// The largest sheet side, in pixels (the common GPU texture limit).
pub const MAX_SHEET_SIDE: u64 = 16384;

/// Options of a sprite sheet.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SheetOptions {
    /// Frames a row; `None` makes the grid as square as it can (`ceil(sqrt(count))` columns).
    pub columns: Option<u32>,
    /// The name of the one frame tag covering all frames, and the stem of frame names
    /// (`{tag}_0000.png`); empty takes the PNG's file stem.
    pub tag: String,
    /// Frame tags one after the other, `(name, frames)`, when the sheet holds several clips (a
    /// rig's walk, idle and wave); empty: the one tag above over every frame.
    pub clips: Vec<(String, u32)>,
}

/// A sprite sheet: the grid PNG at `image_path` and its JSON at `json_path`, both written
/// atomically and only together, at [`finish`](FrameSink::finish).
#[derive(Debug)]
pub struct SpriteSheetSink {
    image_path: PathBuf,
    json_path: PathBuf,
    options: SheetOptions,
    state: SinkState,
    columns: u32,
    sheet: Option<RgbaFrame>,
}

impl SpriteSheetSink {
    /// A sheet at `image_path` (a `.png`) described by `json_path`.
    pub fn new(
        image_path: impl Into<PathBuf>,
        json_path: impl Into<PathBuf>,
        options: SheetOptions,
    ) -> Self {
        Self {
            image_path: image_path.into(),
            json_path: json_path.into(),
            options,
            state: SinkState::default(),
            columns: 1,
            sheet: None,
        }
    }

    /// The columns and rows of the grid for `frame_count` frames.
    pub fn grid(&self, frame_count: u32) -> (u32, u32) {
        let count = frame_count.max(1);
        let columns = self
            .options
            .columns
            .unwrap_or_else(|| (count as f64).sqrt().ceil() as u32)
            .clamp(1, count);
        (columns, count.div_ceil(columns))
    }

    fn tag(&self) -> String {
        if self.options.tag.is_empty() {
            file_stem(&self.image_path)
        } else {
            self.options.tag.clone()
        }
    }
}

fn file_stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "frame".to_owned())
}

impl FrameSink for SpriteSheetSink {
    fn begin(&mut self, info: &SequenceInfo) -> Result<(), ExportError> {
        self.state.begin(info)?;
        let (columns, rows) = self.grid(info.frame_count);
        let width = columns as u64 * info.width as u64;
        let height = rows as u64 * info.height as u64;
        if width > MAX_SHEET_SIDE || height > MAX_SHEET_SIDE {
            return Err(ExportError::SheetTooLarge { width, height });
        }
        // Fail early on a missing or unwritable folder: the temporary files are made at the end.
        for path in [&self.image_path, &self.json_path] {
            drop(AtomicFile::create(path)?);
        }
        self.columns = columns;
        self.sheet = Some(RgbaFrame::new(width as u32, height as u32));
        Ok(())
    }

    fn push_frame(&mut self, frame: &RgbaFrame) -> Result<(), ExportError> {
        let index = self.state.next_frame(frame)?;
        let sheet = self
            .sheet
            .as_mut()
            .ok_or(ExportError::Sequence("a frame before begin"))?;
        let (x, y) = cell(index, self.columns, frame.width(), frame.height());
        sheet.blit(frame, x, y);
        Ok(())
    }

    fn finish(&mut self) -> Result<(), ExportError> {
        let info = self.state.finish()?;
        let sheet = self
            .sheet
            .take()
            .ok_or(ExportError::Sequence("finish before begin"))?;
        let mut json = sheet_json(&info, self.columns, &self.tag(), &self.image_path, &sheet);
        if !self.options.clips.is_empty() {
            json.meta.frame_tags = clip_tags(&self.options.clips);
        }
        let json = serde_json::to_vec_pretty(&json)
            .map_err(|e| ExportError::encode(&self.json_path, e))?;

        let image = AtomicFile::create(&self.image_path)?;
        {
            let mut w = image.writer()?;
            crate::encode::png::encode_png(&sheet, &mut w)
                .map_err(|e| encode_error(&self.image_path, e))?;
            std::io::Write::flush(&mut w).map_err(|e| ExportError::io(&self.image_path, e))?;
        }
        let image = image.stage()?;
        let mut text = AtomicFile::create(&self.json_path)?;
        text.write_all(&json)?;
        let text = text.stage()?;
        image.persist()?;
        text.persist()
    }
}

/// The top-left pixel of frame `index`'s cell.
fn cell(index: u32, columns: u32, width: u32, height: u32) -> (u32, u32) {
    ((index % columns) * width, (index / columns) * height)
}

/// The sheet description in Aseprite's array layout.
fn sheet_json(
    info: &SequenceInfo,
    columns: u32,
    tag: &str,
    image_path: &Path,
    sheet: &RgbaFrame,
) -> SheetJson {
    let digits = info.frame_count.saturating_sub(1).to_string().len().max(4);
    let frames = (0..info.frame_count)
        .map(|i| {
            let (x, y) = cell(i, columns, info.width, info.height);
            SheetFrame {
                filename: format!("{tag}_{i:0digits$}.png"),
                frame: Rect {
                    x,
                    y,
                    w: info.width,
                    h: info.height,
                },
                rotated: false,
                trimmed: false,
                sprite_source_size: Rect {
                    x: 0,
                    y: 0,
                    w: info.width,
                    h: info.height,
                },
                source_size: Size {
                    w: info.width,
                    h: info.height,
                },
                duration: info.frame_duration(i, 1000),
            }
        })
        .collect();
    SheetJson {
        frames,
        meta: Meta {
            app: "inbetween",
            version: env!("CARGO_PKG_VERSION"),
            image: image_path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
            format: "RGBA8888",
            size: Size {
                w: sheet.width(),
                h: sheet.height(),
            },
            scale: "1",
            frame_tags: vec![FrameTag {
                name: tag.to_owned(),
                from: 0,
                to: info.frame_count.saturating_sub(1),
                direction: "forward",
            }],
        },
    }
}

/// One tag per clip, over consecutive frames.
fn clip_tags(clips: &[(String, u32)]) -> Vec<FrameTag> {
    let mut from = 0;
    clips
        .iter()
        .map(|(name, frames)| {
            let tag = FrameTag {
                name: name.clone(),
                from,
                to: from + frames.saturating_sub(1),
                direction: "forward",
            };
            from += frames;
            tag
        })
        .collect()
}

#[derive(Serialize)]
struct SheetJson {
    frames: Vec<SheetFrame>,
    meta: Meta,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct SheetFrame {
    filename: String,
    frame: Rect,
    rotated: bool,
    trimmed: bool,
    sprite_source_size: Rect,
    source_size: Size,
    duration: u32,
}

#[derive(Serialize)]
struct Rect {
    x: u32,
    y: u32,
    w: u32,
    h: u32,
}

#[derive(Serialize)]
struct Size {
    w: u32,
    h: u32,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Meta {
    app: &'static str,
    version: &'static str,
    image: String,
    format: &'static str,
    size: Size,
    scale: &'static str,
    frame_tags: Vec<FrameTag>,
}

#[derive(Serialize)]
struct FrameTag {
    name: String,
    from: u32,
    to: u32,
    direction: &'static str,
}
