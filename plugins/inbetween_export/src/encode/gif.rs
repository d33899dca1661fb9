//! GIF through the gif crate, with one palette shared by every frame.
//!
//! The sink asks for a preview pass: it counts every colour of every frame (a histogram, not the
//! frames, so memory does not grow with the length), builds one palette of at most 256 entries
//! from it, then maps each frame's pixels to their nearest entry without dithering. One palette
//! and no dither noise mean a flat colour gets the same index in every frame: nothing flickers.
//! Pixels with alpha below 128 become a reserved transparent index (GIF has no partial alpha),
//! and frames then replace each other (disposal to background) rather than pile up.
//!
//! The quantiser is [`GifQuantizer::Oklab`] by default (quantette's Wu on the colour counts in
//! Oklab, nearest entry in Oklab); [`GifQuantizer::NeuQuant`] (the `color_quant` crate the gif
//! crate uses) is kept for comparison. On the walk-cycle frames of `benches/raster.rs` Wu in
//! Oklab had the lower error and was faster to build; the bench's `gif_quantizer` group measures
//! both.

use std::collections::HashMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::PathBuf;

use quantette::color_map::IndexedColorMap;
use quantette::color_map::NearestNeighborColorMap;
use quantette::color_space::{oklab_to_srgb8, srgb8_to_oklab};
use quantette::deps::palette::{Oklab, Srgb};
use quantette::wu::{BinnerF32x3, WuF32x3};
use quantette::{PaletteCounts, PaletteSize};

use crate::atomic::AtomicFile;
use crate::error::ExportError;
use crate::frame::RgbaFrame;
use crate::sink::{FrameSink, Looping, SequenceInfo, SinkState};

/// Pixels with alpha below this are transparent in a GIF; the others are opaque.
const ALPHA_THRESHOLD: u8 = 128;

/// Pixels NeuQuant learns from at most (a deterministic, evenly strided sample of all frames).
const NEUQUANT_SAMPLES: u64 = 1 << 20;

/// How the shared palette is built.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GifQuantizer {
    /// quantette: Wu's colour quantiser over the exact colour counts of all frames, in Oklab (a
    /// perceptual space), pixels mapped to the nearest entry in Oklab.
    #[default]
    Oklab,
    /// NeuQuant (Dekker 1994, the `color_quant` crate), trained on a sample of the frames'
    /// pixels in sRGB.
    NeuQuant,
}

/// Options of a GIF export.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GifOptions {
    /// How many times it plays.
    pub looping: Looping,
    /// How the palette is built.
    pub quantizer: GifQuantizer,
}

/// A GIF at `path`, written atomically (a temporary file renamed at the end).
///
/// Delays are in centiseconds, frame `i` starting at `round(100 * i / fps)`, so the total is
/// right to within 10 ms. Browsers show delays under 2 cs as 10 cs: above 50 fps some frames
/// get 1 cs and play slower there.
pub struct GifSink {
    path: PathBuf,
    options: GifOptions,
    state: SinkState,
    histogram: ColorHistogram,
    palette: Option<SharedPalette>,
    file: Option<AtomicFile>,
    encoder: Option<gif::Encoder<BufWriter<File>>>,
    indices: Vec<u8>,
}

impl std::fmt::Debug for GifSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GifSink")
            .field("path", &self.path)
            .field("options", &self.options)
            .finish_non_exhaustive()
    }
}

impl GifSink {
    /// A GIF at `path`.
    pub fn new(path: impl Into<PathBuf>, options: GifOptions) -> Self {
        Self {
            path: path.into(),
            options,
            state: SinkState::default(),
            histogram: ColorHistogram::default(),
            palette: None,
            file: None,
            encoder: None,
            indices: Vec::new(),
        }
    }
}

impl FrameSink for GifSink {
    fn begin(&mut self, info: &SequenceInfo) -> Result<(), ExportError> {
        self.state.begin(info)?;
        let pixels = info.width as u64 * info.height as u64 * info.frame_count as u64;
        self.histogram.sample_stride = pixels.div_ceil(NEUQUANT_SAMPLES).max(1);
        self.histogram.keep_samples = self.options.quantizer == GifQuantizer::NeuQuant;
        self.file = Some(AtomicFile::create(&self.path)?);
        Ok(())
    }

    fn wants_preview(&self) -> bool {
        true
    }

    fn preview_frame(&mut self, frame: &RgbaFrame) -> Result<(), ExportError> {
        self.state.info()?.check_frame(frame)?;
        self.histogram.add(frame);
        Ok(())
    }

    /// Writes the frame. If no preview pass came (a caller without the driver), the palette is
    /// built from the first frame alone.
    fn push_frame(&mut self, frame: &RgbaFrame) -> Result<(), ExportError> {
        let index = self.state.next_frame(frame)?;
        let info = self.state.info()?;
        if self.palette.is_none() {
            if self.histogram.is_empty() {
                self.histogram.add(frame);
            }
            self.palette = Some(SharedPalette::build(
                &self.histogram,
                self.options.quantizer,
            ));
            self.histogram = ColorHistogram::default();
        }
        let Some(palette) = self.palette.as_mut() else {
            return Err(ExportError::Sequence("no palette"));
        };
        if self.encoder.is_none() {
            let file = self
                .file
                .as_ref()
                .ok_or(ExportError::Sequence("a frame before begin"))?;
            let mut encoder = gif::Encoder::new(
                file.writer()?,
                info.width as u16,
                info.height as u16,
                &palette.rgb,
            )
            .map_err(|e| gif_error(&self.path, e))?;
            let repeat = match self.options.looping {
                Looping::Forever => gif::Repeat::Infinite,
                Looping::Plays(n) => gif::Repeat::Finite(n.max(1) - 1),
            };
            encoder
                .set_repeat(repeat)
                .map_err(|e| gif_error(&self.path, e))?;
            self.encoder = Some(encoder);
        }
        palette.map_frame(frame, &mut self.indices);
        let mut gif_frame = gif::Frame {
            width: info.width as u16,
            height: info.height as u16,
            delay: info.frame_duration(index, 100).min(u16::MAX as u32) as u16,
            buffer: std::borrow::Cow::Borrowed(&self.indices),
            ..gif::Frame::default()
        };
        if let Some(t) = palette.transparent {
            gif_frame.transparent = Some(t);
            gif_frame.dispose = gif::DisposalMethod::Background;
        }
        let encoder = self
            .encoder
            .as_mut()
            .ok_or(ExportError::Sequence("no encoder"))?;
        encoder
            .write_frame(&gif_frame)
            .map_err(|e| gif_error(&self.path, e))
    }

    fn finish(&mut self) -> Result<(), ExportError> {
        self.state.finish()?;
        let (Some(encoder), Some(file)) = (self.encoder.take(), self.file.take()) else {
            return Err(ExportError::Sequence("finish before begin"));
        };
        let mut w = encoder.into_inner().map_err(|e| gif_error(&self.path, e))?;
        w.flush().map_err(|e| ExportError::io(&self.path, e))?;
        drop(w);
        file.commit()
    }
}

/// A gif crate error as an [`ExportError`] naming `path`.
fn gif_error(path: &std::path::Path, e: gif::EncodingError) -> ExportError {
    match e {
        gif::EncodingError::Io(io) => ExportError::io(path, io),
        other => ExportError::encode(path, other),
    }
}

/// The opaque colours of all frames with their pixel counts, whether any pixel is transparent,
/// and (for NeuQuant) a strided sample of the pixels.
#[derive(Debug, Default)]
struct ColorHistogram {
    counts: HashMap<u32, u64>,
    any_transparent: bool,
    keep_samples: bool,
    sample_stride: u64,
    seen: u64,
    samples: Vec<u8>,
}

/// R, G and B packed in a `u32` (a hash key).
fn pack(p: &[u8]) -> u32 {
    ((p[0] as u32) << 16) | ((p[1] as u32) << 8) | p[2] as u32
}

fn unpack(c: u32) -> [u8; 3] {
    [(c >> 16) as u8, (c >> 8) as u8, c as u8]
}

impl ColorHistogram {
    fn is_empty(&self) -> bool {
        self.counts.is_empty() && !self.any_transparent
    }

    fn add(&mut self, frame: &RgbaFrame) {
        // Runs of one colour are counted together: flat fills make long runs.
        let mut run: Option<(u32, u64)> = None;
        let stride = self.sample_stride.max(1);
        for p in frame.as_bytes().chunks_exact(4) {
            if self.keep_samples {
                if self.seen.is_multiple_of(stride) && p[3] >= ALPHA_THRESHOLD {
                    self.samples.extend_from_slice(&[p[0], p[1], p[2], 255]);
                }
                self.seen += 1;
            }
            if p[3] < ALPHA_THRESHOLD {
                self.any_transparent = true;
                continue;
            }
            let c = pack(p);
            match &mut run {
                Some((rc, n)) if *rc == c => *n += 1,
                _ => {
                    if let Some((rc, n)) = run {
                        *self.counts.entry(rc).or_insert(0) += n;
                    }
                    run = Some((c, 1));
                }
            }
        }
        if let Some((rc, n)) = run {
            *self.counts.entry(rc).or_insert(0) += n;
        }
    }
}

/// The palette every frame uses, and how pixels find their entry.
struct SharedPalette {
    /// The colour table, 3 bytes an entry (the transparent entry, if any, is last).
    rgb: Vec<u8>,
    transparent: Option<u8>,
    nearest: Nearest,
    cache: HashMap<u32, u8>,
}

enum Nearest {
    Oklab(NearestNeighborColorMap<Oklab, f32, 3>),
    NeuQuant(color_quant::NeuQuant),
    /// No opaque pixel at all: everything is transparent.
    Empty,
}

impl SharedPalette {
    fn build(histogram: &ColorHistogram, quantizer: GifQuantizer) -> Self {
        let transparent = histogram.any_transparent;
        let colors = if transparent { 255 } else { 256 };
        // Sorted so the palette never depends on the hash map's order.
        let mut entries: Vec<(u32, u64)> = histogram.counts.iter().map(|(c, n)| (*c, *n)).collect();
        entries.sort_unstable();
        let (mut rgb, nearest) = if entries.is_empty() {
            (vec![0, 0, 0], Nearest::Empty)
        } else {
            match quantizer {
                GifQuantizer::Oklab => oklab_palette(&entries, colors),
                GifQuantizer::NeuQuant => neuquant_palette(histogram, &entries, colors),
            }
        };
        let transparent = transparent.then(|| {
            let index = (rgb.len() / 3) as u8;
            rgb.extend_from_slice(&[0, 0, 0]);
            index
        });
        Self {
            rgb,
            transparent,
            nearest,
            cache: HashMap::new(),
        }
    }

    fn index_of(&mut self, c: u32) -> u8 {
        if let Some(i) = self.cache.get(&c) {
            return *i;
        }
        let [r, g, b] = unpack(c);
        let i = match &self.nearest {
            Nearest::Oklab(map) => {
                let lab = srgb8_to_oklab(&[Srgb::new(r, g, b)]);
                lab.first().map_or(0, |l| map.palette_index(l))
            }
            Nearest::NeuQuant(nq) => nq.index_of(&[r, g, b, 255]).min(255) as u8,
            Nearest::Empty => 0,
        };
        self.cache.insert(c, i);
        i
    }

    fn map_frame(&mut self, frame: &RgbaFrame, out: &mut Vec<u8>) {
        out.clear();
        out.reserve(frame.as_bytes().len() / 4);
        let mut last: Option<(u32, u8)> = None;
        for p in frame.as_bytes().chunks_exact(4) {
            if p[3] < ALPHA_THRESHOLD {
                out.push(self.transparent.unwrap_or(0));
                continue;
            }
            let c = pack(p);
            let i = match last {
                Some((lc, li)) if lc == c => li,
                _ => {
                    let i = self.index_of(c);
                    last = Some((c, i));
                    i
                }
            };
            out.push(i);
        }
    }
}

/// Wu's quantiser (quantette) over the colour counts, in Oklab.
fn oklab_palette(entries: &[(u32, u64)], colors: u16) -> (Vec<u8>, Nearest) {
    let srgb: Vec<Srgb<u8>> = entries
        .iter()
        .map(|(c, _)| {
            let [r, g, b] = unpack(*c);
            Srgb::new(r, g, b)
        })
        .collect();
    // Counts scaled so their sum fits quantette's u32 (huge exports), never below 1.
    let total: u64 = entries.iter().map(|(_, n)| *n).sum();
    let shift = (64 - total.leading_zeros()).saturating_sub(31);
    let counts: Vec<u32> = entries
        .iter()
        .map(|(_, n)| ((n >> shift).max(1)).min(u32::MAX as u64) as u32)
        .collect();
    let lab = srgb8_to_oklab(&srgb);
    let palette_lab = PaletteCounts::new(lab, counts)
        .ok()
        .and_then(|pc| WuF32x3::run_palette_counts(&pc, BinnerF32x3::oklab_from_srgb8()))
        .map(|wu| wu.palette(PaletteSize::from_u16_clamped(colors)));
    let Some(palette_lab) = palette_lab else {
        return (vec![0, 0, 0], Nearest::Empty);
    };
    let rgb: Vec<u8> = oklab_to_srgb8(palette_lab.as_slice())
        .iter()
        .flat_map(|c| [c.red, c.green, c.blue])
        .collect();
    let map = NearestNeighborColorMap::new(palette_lab);
    (rgb, Nearest::Oklab(map))
}

/// NeuQuant (color_quant) trained on the sampled pixels.
fn neuquant_palette(
    histogram: &ColorHistogram,
    entries: &[(u32, u64)],
    colors: u16,
) -> (Vec<u8>, Nearest) {
    let mut samples = histogram.samples.clone();
    if samples.is_empty() {
        samples = entries
            .iter()
            .flat_map(|(c, _)| {
                let [r, g, b] = unpack(*c);
                [r, g, b, 255]
            })
            .collect();
    }
    let nq = color_quant::NeuQuant::new(10, colors as usize, &samples);
    let rgb = nq.color_map_rgb();
    (rgb, Nearest::NeuQuant(nq))
}
