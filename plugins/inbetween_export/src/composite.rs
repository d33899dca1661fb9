//! Compositing coverage into a linear-light canvas, and the one conversion to sRGB8 at the end.
//!
//! Bevy's canvas renders into an sRGB target (`Rgba8UnormSrgb`): the GPU decodes the stored bytes
//! to linear light, blends there, and encodes the result. Blending the sRGB bytes instead gives a
//! visibly different colour for translucent fills (black at alpha 0.5 over white is sRGB 188 in
//! linear light, 128 in byte space). So the canvas keeps premultiplied linear-light `f32`
//! pixels and each shape is composited with the source-over formula, its alpha scaled by the
//! anti-aliased coverage `cov` (0..=1) of the pixel:
//!
//! ```text
//! k   = a * cov
//! dst = dst * (1 - k) + (lin(c) * k, k)        (rgb premultiplied, then alpha)
//! ```
//!
//! where `lin` is the sRGB decoding in [`crate::colour`]. Over an opaque page the alpha stays 1 and
//! this is exactly Bevy's `ALPHA_BLENDING` on an sRGB target. Each pixel is converted to sRGB8
//! once at the end (straight alpha: colour divided by alpha when the background is not opaque).

use crate::colour::{linear_to_srgb8_table, lookup};
use crate::frame::RgbaFrame;

/// A premultiplied linear-light RGBA canvas: a band of an image's rows at a time.
///
/// Only the pixels shapes touch are ever written: each row keeps the span of columns that hold
/// values of their own, and everything outside it is the background. So clearing and the final
/// conversion cost what the shapes cover, not the whole image. The band ([`Self::begin`]) is
/// rows `top..top + rows` of the image; coordinates stay the image's.
#[derive(Clone, Debug)]
pub(crate) struct LinearCanvas {
    width: u32,
    /// The first row of the band, in the image.
    top: u32,
    /// Rows in the band.
    rows: u32,
    pixels: Vec<[f32; 4]>,
    /// Per row of the band, the columns `lo..hi` that hold their own values (empty when
    /// `lo >= hi`).
    spans: Vec<(u32, u32)>,
    background: [f32; 4],
    opaque: bool,
}

impl LinearCanvas {
    /// A canvas of `width` columns and bands of up to `rows` rows, every pixel transparent black.
    pub(crate) fn new(width: u32, rows: u32) -> Self {
        Self {
            width,
            top: 0,
            rows,
            pixels: vec![[0.0; 4]; width as usize * rows as usize],
            spans: vec![(0, 0); rows as usize],
            background: [0.0; 4],
            opaque: false,
        }
    }

    /// Starts the band of image rows `top..top + rows` (at most the canvas's rows), every pixel
    /// `background` (premultiplied linear light).
    pub(crate) fn begin(&mut self, top: u32, rows: u32, background: [f32; 4]) {
        self.top = top;
        self.rows = rows.min(self.spans.len() as u32);
        self.spans.fill((0, 0));
        self.background = background;
        self.opaque = background[3] >= 1.0;
    }

    /// The band's image rows.
    pub(crate) fn band(&self) -> std::ops::Range<u32> {
        self.top..self.top + self.rows
    }

    /// Makes columns `x0..x1` of `row` hold their own values, filling what is new with the
    /// background.
    fn claim(&mut self, row: u32, x0: u32, x1: u32) {
        let base = row as usize * self.width as usize;
        let (lo, hi) = self.spans[row as usize];
        let bg = self.background;
        if lo >= hi {
            self.pixels[base + x0 as usize..base + x1 as usize].fill(bg);
            self.spans[row as usize] = (x0, x1);
            return;
        }
        if x0 < lo {
            self.pixels[base + x0 as usize..base + lo as usize].fill(bg);
        }
        if x1 > hi {
            self.pixels[base + hi as usize..base + x1 as usize].fill(bg);
        }
        self.spans[row as usize] = (lo.min(x0), hi.max(x1));
    }

    /// Composites a colour (premultiplied linear light, alpha `color[3]`) through a coverage
    /// block of `block_width` columns whose top-left pixel is (`x0`, `y0`). The block must lie
    /// inside the band.
    pub(crate) fn composite(
        &mut self,
        x0: u32,
        y0: u32,
        block_width: u32,
        coverage: &[u8],
        color: [f32; 4],
    ) {
        if color[3] <= 0.0 || block_width == 0 {
            return;
        }
        // k for each coverage byte.
        let mut weights = [0.0f32; 256];
        for (cov, k) in weights.iter_mut().enumerate() {
            *k = color[3] * (cov as f32 / 255.0);
        }
        let source = [
            color[0] / color[3],
            color[1] / color[3],
            color[2] / color[3],
            1.0,
        ];
        // Full coverage of an opaque colour replaces the pixel: k = 1 gives dst * 0 + s * 1,
        // which is s bit for bit (dst is finite), so those runs are a plain fill.
        let opaque = color[3] >= 1.0;
        self.covered_rows(x0, y0, block_width, coverage, |dst_row, cov_row, _, _| {
            if opaque {
                composite_opaque_row(dst_row, cov_row, &weights, source);
            } else {
                blend_row(dst_row, cov_row, &weights, source);
            }
        });
    }

    /// Calls `row(pixels, coverage, x, y)` for each row of a coverage block with any coverage:
    /// the canvas's pixels from the row's first to its last covered column (claimed, see
    /// [`Self::claim`]), their coverage, and the first one's column and the row.
    fn covered_rows(
        &mut self,
        x0: u32,
        y0: u32,
        block_width: u32,
        coverage: &[u8],
        mut row: impl FnMut(&mut [[f32; 4]], &[u8], u32, u32),
    ) {
        if block_width == 0 {
            return;
        }
        for (i, cov_row) in coverage.chunks_exact(block_width as usize).enumerate() {
            // Only the columns with coverage need values of their own.
            let Some(first) = cov_row.iter().position(|c| *c != 0) else {
                continue;
            };
            let last = cov_row.iter().rposition(|c| *c != 0).unwrap_or(first);
            let y = y0 + i as u32;
            let local = y - self.top;
            self.claim(local, x0 + first as u32, x0 + last as u32 + 1);
            let start = local as usize * self.width as usize + x0 as usize;
            row(
                &mut self.pixels[start + first..start + last + 1],
                &cov_row[first..=last],
                x0 + first as u32,
                y,
            );
        }
    }

    /// Composites a colour that varies per pixel (an image part's filtered texture): `colour(x,
    /// y)` gives the premultiplied linear colour `p` at the pixel's centre, and
    /// `dst = dst * (1 - p.a * cov) + p * cov`, the same source-over as [`Self::composite`].
    pub(crate) fn composite_varying(
        &mut self,
        x0: u32,
        y0: u32,
        block_width: u32,
        coverage: &[u8],
        mut colour: impl FnMut(u32, u32) -> [f32; 4],
    ) {
        self.covered_rows(x0, y0, block_width, coverage, |dst_row, cov_row, x, y| {
            for (i, (d, &cov)) in dst_row.iter_mut().zip(cov_row).enumerate() {
                if cov == 0 {
                    continue;
                }
                let p = colour(x + i as u32, y);
                let c = cov as f32 / 255.0;
                let keep = 1.0 - p[3] * c;
                for (d, s) in d.iter_mut().zip(p) {
                    *d = *d * keep + s * c;
                }
            }
        });
    }

    /// One pixel to sRGB8 with straight alpha.
    #[inline]
    fn convert(&self, table: &[u8], px: &[f32; 4]) -> [u8; 4] {
        if self.opaque {
            return [
                lookup(table, px[0]),
                lookup(table, px[1]),
                lookup(table, px[2]),
                255,
            ];
        }
        let a = px[3].clamp(0.0, 1.0);
        let alpha = (a * 255.0 + 0.5) as u8;
        if alpha == 0 {
            return [0; 4];
        }
        let inv = 1.0 / a;
        [
            lookup(table, px[0] * inv),
            lookup(table, px[1] * inv),
            lookup(table, px[2] * inv),
            alpha,
        ]
    }

    /// Writes the band to its rows of `out` as sRGB8 with straight alpha. `out` must be the
    /// canvas's width and hold the band's rows.
    pub(crate) fn write_rgba8(&self, out: &mut RgbaFrame) {
        debug_assert!(out.width() == self.width && out.height() >= self.top + self.rows);
        let table = linear_to_srgb8_table();
        let background = self.convert(table, &self.background);
        let width = self.width as usize;
        let first = self.top as usize * width * 4;
        let bytes = &mut out.as_bytes_mut()[first..first + self.rows as usize * width * 4];
        for (row, out_row) in bytes.chunks_exact_mut(width * 4).enumerate() {
            let (lo, hi) = self.spans[row];
            let (lo, hi) = if lo < hi {
                (lo as usize, hi as usize)
            } else {
                (0, 0)
            };
            for o in out_row[..lo * 4].chunks_exact_mut(4) {
                o.copy_from_slice(&background);
            }
            for o in out_row[hi * 4..].chunks_exact_mut(4) {
                o.copy_from_slice(&background);
            }
            // Runs of one value (flat fills) convert once.
            let mut last_in = self.background;
            let mut last_out = background;
            let pixels = &self.pixels[row * width + lo..row * width + hi];
            for (px, o) in pixels
                .iter()
                .zip(out_row[lo * 4..hi * 4].chunks_exact_mut(4))
            {
                if *px != last_in {
                    last_in = *px;
                    last_out = self.convert(table, px);
                }
                o.copy_from_slice(&last_out);
            }
        }
    }
}

/// Source-over of `source` (straight linear colour, alpha 1) through `coverage` with the weights
/// `k` per coverage byte: `dst = dst * (1 - k) + source * k`. No branch on zero coverage: k = 0
/// leaves dst bit for bit (dst * 1 + s * 0).
#[inline]
fn blend_row(dst: &mut [[f32; 4]], coverage: &[u8], weights: &[f32; 256], source: [f32; 4]) {
    for (d, &cov) in dst.iter_mut().zip(coverage) {
        let k = weights[cov as usize];
        let keep = 1.0 - k;
        for (d, s) in d.iter_mut().zip(source) {
            *d = *d * keep + s * k;
        }
    }
}

/// [`blend_row`] for an opaque colour: runs of full coverage are filled with the source (the
/// same bits the formula gives), the anti-aliased pixels between them blend.
#[inline]
fn composite_opaque_row(
    dst: &mut [[f32; 4]],
    coverage: &[u8],
    weights: &[f32; 256],
    source: [f32; 4],
) {
    let mut x = 0;
    while x < coverage.len() {
        let full = coverage[x..].iter().take_while(|c| **c == 255).count();
        dst[x..x + full].fill(source);
        x += full;
        let partial = coverage[x..].iter().take_while(|c| **c != 255).count();
        blend_row(
            &mut dst[x..x + partial],
            &coverage[x..x + partial],
            weights,
            source,
        );
        x += partial;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fill of full-coverage runs gives the formula's bits exactly, over any finite canvas.
    #[test]
    fn the_opaque_fast_path_is_the_formula_bit_for_bit() {
        let mut state = 0x9e37_79b9_u32;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            state
        };
        let mut weights = [0.0f32; 256];
        for (cov, k) in weights.iter_mut().enumerate() {
            *k = cov as f32 / 255.0;
        }
        let source = [0.2, 0.7, 0.05, 1.0];
        for _ in 0..200 {
            let len = (next() % 300) as usize;
            let coverage: Vec<u8> = (0..len)
                .map(|_| match next() % 4 {
                    0 => 0,
                    1 => (next() % 256) as u8,
                    _ => 255,
                })
                .collect();
            let canvas: Vec<[f32; 4]> = (0..len)
                .map(|_| [0; 4].map(|_: i32| (next() % 1000) as f32 / 999.0))
                .collect();
            let (mut fast, mut formula) = (canvas.clone(), canvas);
            composite_opaque_row(&mut fast, &coverage, &weights, source);
            blend_row(&mut formula, &coverage, &weights, source);
            let bits =
                |v: &[[f32; 4]]| -> Vec<u32> { v.iter().flatten().map(|f| f.to_bits()).collect() };
            assert_eq!(bits(&fast), bits(&formula));
        }
    }
}
