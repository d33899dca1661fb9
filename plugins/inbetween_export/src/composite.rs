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

/// A premultiplied linear-light RGBA canvas.
#[derive(Clone, Debug)]
pub(crate) struct LinearCanvas {
    width: u32,
    height: u32,
    pixels: Vec<[f32; 4]>,
    opaque: bool,
}

impl LinearCanvas {
    /// A canvas of `width` x `height`, every pixel transparent black.
    pub(crate) fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            pixels: vec![[0.0; 4]; width as usize * height as usize],
            opaque: false,
        }
    }

    /// Sets every pixel to `background` (premultiplied linear light).
    pub(crate) fn clear(&mut self, background: [f32; 4]) {
        self.pixels.fill(background);
        self.opaque = background[3] >= 1.0;
    }

    /// Composites a colour (premultiplied linear light, alpha `color[3]`) through a coverage
    /// block of `block_width` columns whose top-left pixel is (`x0`, `y0`). The block must lie
    /// inside the canvas.
    pub(crate) fn composite(
        &mut self,
        x0: u32,
        y0: u32,
        block_width: u32,
        coverage: &[u8],
        color: [f32; 4],
    ) {
        // k for each coverage byte, and the premultiplied source it brings.
        let mut weights = [0.0f32; 256];
        for (cov, k) in weights.iter_mut().enumerate() {
            *k = color[3] * (cov as f32 / 255.0);
        }
        let straight = if color[3] > 0.0 {
            [color[0] / color[3], color[1] / color[3], color[2] / color[3]]
        } else {
            return;
        };
        let bw = block_width as usize;
        for (row, cov_row) in coverage.chunks_exact(bw).enumerate() {
            let start = (y0 as usize + row) * self.width as usize + x0 as usize;
            let dst_row = &mut self.pixels[start..start + bw];
            for (dst, &cov) in dst_row.iter_mut().zip(cov_row) {
                if cov == 0 {
                    continue;
                }
                let k = weights[cov as usize];
                let keep = 1.0 - k;
                dst[0] = dst[0] * keep + straight[0] * k;
                dst[1] = dst[1] * keep + straight[1] * k;
                dst[2] = dst[2] * keep + straight[2] * k;
                dst[3] = dst[3] * keep + k;
            }
        }
    }

    /// Writes the canvas to `out` as sRGB8 with straight alpha. `out` must be the canvas's size.
    pub(crate) fn write_rgba8(&self, out: &mut RgbaFrame) {
        debug_assert_eq!((out.width(), out.height()), (self.width, self.height));
        let table = linear_to_srgb8_table();
        let bytes = out.as_bytes_mut();
        if self.opaque {
            for (px, o) in self.pixels.iter().zip(bytes.chunks_exact_mut(4)) {
                o[0] = lookup(table, px[0]);
                o[1] = lookup(table, px[1]);
                o[2] = lookup(table, px[2]);
                o[3] = 255;
            }
            return;
        }
        for (px, o) in self.pixels.iter().zip(bytes.chunks_exact_mut(4)) {
            let a = px[3].clamp(0.0, 1.0);
            let alpha = (a * 255.0 + 0.5) as u8;
            if alpha == 0 {
                o.copy_from_slice(&[0, 0, 0, 0]);
                continue;
            }
            let inv = 1.0 / a;
            o[0] = lookup(table, px[0] * inv);
            o[1] = lookup(table, px[1] * inv);
            o[2] = lookup(table, px[2] * inv);
            o[3] = alpha;
        }
    }
}
