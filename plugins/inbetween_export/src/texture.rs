//! Images for image parts, sampled as the canvas's shader samples them.
//!
//! A [`Texture`] keeps the decoded sRGB8 bytes with straight alpha (what a PNG holds and what
//! Bevy uploads as `Rgba8UnormSrgb`). [`Texture::sample`] is the shader's filter
//! (`inbetween_shapes`' `shape_material.wgsl`): bilinear over premultiplied linear-light texels,
//! clamped to the edge, texel centres at `(i + 0.5) / size` (OpenGL 4.6 core, section 8.14.2):
//!
//! ```text
//! p = uv * size - 0.5,  i = floor(p),  f = p - i
//! t = lerp(lerp(P(i), P(i + (1, 0)), f.x), lerp(P(i + (0, 1)), P(i + (1, 1)), f.x), f.y)
//! P(x, y) = (lin(rgb) * a, a) of the texel at (x, y), clamped to the image
//! ```
//!
//! Premultiplying before filtering is what keeps a transparent texel's colour (often black) out
//! of an edge: filtering straight alpha would darken every anti-aliased outline of the art.

use std::sync::{LazyLock, OnceLock};

use bevy_math::Vec2;

use crate::colour::srgb_to_linear;
use crate::error::ExportError;

/// sRGB8 to linear light, one entry per byte.
static SRGB8_TO_LINEAR: LazyLock<[f32; 256]> =
    LazyLock::new(|| std::array::from_fn(|i| srgb_to_linear(i as f32 / 255.0)));

/// A decoded image: `width` x `height` texels of sRGB8 with straight alpha, rows top to bottom.
#[derive(Clone)]
pub struct Texture {
    width: u32,
    height: u32,
    bytes: Vec<u8>,
    /// The texels premultiplied in linear light, made on the first sample (what filtering
    /// reads: four texels a pixel).
    premultiplied: OnceLock<Vec<[f32; 4]>>,
}

impl PartialEq for Texture {
    fn eq(&self, other: &Self) -> bool {
        (self.width, self.height) == (other.width, other.height) && self.bytes == other.bytes
    }
}

impl std::fmt::Debug for Texture {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Texture({} x {})", self.width, self.height)
    }
}

impl Texture {
    /// An image of `width` x `height` from its RGBA8 bytes (sRGB, straight alpha, rows top to
    /// bottom). An error when a side is 0 or the bytes are not `width * height * 4`.
    pub fn from_srgba8(width: u32, height: u32, bytes: Vec<u8>) -> Result<Self, ExportError> {
        let expected = width as usize * height as usize * 4;
        if width == 0 || height == 0 || bytes.len() != expected {
            return Err(ExportError::BadTexture {
                width,
                height,
                bytes: bytes.len(),
            });
        }
        Ok(Self {
            width,
            height,
            bytes,
            premultiplied: OnceLock::new(),
        })
    }

    /// The image's width in texels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// The image's height in texels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The RGBA8 bytes, rows top to bottom.
    pub fn as_bytes(&self) -> &[u8] {
        &self.bytes
    }

    /// Every texel premultiplied in linear light (made once).
    fn texels(&self) -> &[[f32; 4]] {
        self.premultiplied.get_or_init(|| {
            let table = &*SRGB8_TO_LINEAR;
            self.bytes
                .chunks_exact(4)
                .map(|px| {
                    let a = px[3] as f32 / 255.0;
                    [
                        table[px[0] as usize] * a,
                        table[px[1] as usize] * a,
                        table[px[2] as usize] * a,
                        a,
                    ]
                })
                .collect()
        })
    }

    /// The filtered colour at `uv` (0..=1 across the image, v down), premultiplied linear light:
    /// the module's formula, in `f32` as the shader computes it. A non-finite `uv` samples the
    /// first texel.
    pub fn sample(&self, uv: Vec2) -> [f32; 4] {
        self.sample_in(uv, None)
    }

    /// [`Texture::sample`] of the image that is `region` of this texture (`x, y, width,
    /// height` in texels: an image packed into an atlas), clamped to the region's own edge, as
    /// the shader does; `None`, or a region past the texture, samples the whole.
    pub fn sample_in(&self, uv: Vec2, region: Option<[u32; 4]>) -> [f32; 4] {
        let texels = self.texels();
        let uv = if uv.is_finite() { uv } else { Vec2::ZERO };
        let inside = |r: &[u32; 4]| {
            r[2] > 0
                && r[3] > 0
                && r[0].checked_add(r[2]).is_some_and(|e| e <= self.width)
                && r[1].checked_add(r[3]).is_some_and(|e| e <= self.height)
        };
        let [ox, oy, w, h] = region
            .filter(inside)
            .unwrap_or([0, 0, self.width, self.height])
            .map(|v| v as i32);
        let px = uv.x * w as f32 - 0.5;
        let py = uv.y * h as f32 - 0.5;
        let (fx0, fy0) = (px.floor(), py.floor());
        let (fx, fy) = (px - fx0, py - fy0);
        // `as` saturates far outside the image; every texel there clamps to an edge anyway.
        let (ix, iy) = (fx0 as i32, fy0 as i32);
        let clamp = |i: i32, o: i32, n: i32| (i.clamp(0, n - 1) + o) as usize;
        let (x0, x1) = (clamp(ix, ox, w), clamp(ix.saturating_add(1), ox, w));
        let (y0, y1) = (clamp(iy, oy, h), clamp(iy.saturating_add(1), oy, h));
        let row = self.width as usize;
        let (a, b) = (texels[y0 * row + x0], texels[y0 * row + x1]);
        let (c, d) = (texels[y1 * row + x0], texels[y1 * row + x1]);
        std::array::from_fn(|k| {
            let bottom = a[k] + (b[k] - a[k]) * fx;
            let top = c[k] + (d[k] - c[k]) * fx;
            bottom + (top - bottom) * fy
        })
    }
}

/// How an image part's texture lies on its outline: a texture coordinate per outline point, and
/// the triangles (indices into the outline) each mapped affinely, as the canvas's mesh maps them.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeTexture {
    /// The image, shared by every part and frame that shows it.
    pub image: std::sync::Arc<Texture>,
    /// One texture coordinate per outline point (0..=1, v down).
    pub uvs: Vec<Vec2>,
    /// Triangles over the outline points, the mesh's split.
    pub triangles: Vec<[u32; 3]>,
    /// The part of `image` that is the part's image (`x, y, width, height` in texels: an
    /// atlas's region); `None`: the whole.
    pub region: Option<[u32; 4]>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn texture(width: u32, height: u32, texels: &[[u8; 4]]) -> Texture {
        Texture::from_srgba8(width, height, texels.concat()).expect("a valid texture")
    }

    #[test]
    fn a_texel_centre_samples_that_texel_exactly() {
        let t = texture(2, 1, &[[255, 0, 0, 255], [0, 0, 255, 255]]);
        assert_eq!(t.sample(Vec2::new(0.25, 0.5)), [1.0, 0.0, 0.0, 1.0]);
        assert_eq!(t.sample(Vec2::new(0.75, 0.5)), [0.0, 0.0, 1.0, 1.0]);
        // Clamped to the edge beyond the outer centres.
        assert_eq!(t.sample(Vec2::new(0.0, 0.5)), [1.0, 0.0, 0.0, 1.0]);
        assert_eq!(t.sample(Vec2::new(7.0, -3.0)), [0.0, 0.0, 1.0, 1.0]);
    }

    #[test]
    fn halfway_to_a_transparent_texel_keeps_the_colour_and_halves_the_alpha() {
        // Straight-alpha filtering would give half black here: the fringe this filter avoids.
        let t = texture(2, 1, &[[255, 255, 255, 255], [0, 0, 0, 0]]);
        let s = t.sample(Vec2::new(0.5, 0.5));
        assert_eq!(s, [0.5, 0.5, 0.5, 0.5]);
        assert_eq!(s[0] / s[3], 1.0, "the straight colour stays white");
    }

    #[test]
    fn bad_sizes_and_non_finite_coordinates_are_handled() {
        assert!(Texture::from_srgba8(0, 1, Vec::new()).is_err());
        assert!(Texture::from_srgba8(2, 2, vec![0; 15]).is_err());
        let t = texture(1, 1, &[[0, 255, 0, 255]]);
        assert_eq!(
            t.sample(Vec2::new(f32::NAN, f32::INFINITY)),
            [0.0, 1.0, 0.0, 1.0]
        );
        assert_eq!(t.sample(Vec2::splat(1e30)), [0.0, 1.0, 0.0, 1.0]);
    }
}
