//! The CPU rasteriser: world-space polygons to anti-aliased coverage (tiny-skia), composited in
//! linear light (see [`crate::composite`]).
//!
//! Each shape is filled into a coverage mask the size of its pixel bounding box only, so the
//! cost of a shape follows its area on screen, not the image's. The masks are made first, then
//! the image is composited a band of [`BAND_ROWS`] rows at a time (each shape through its mask's
//! rows in the band), so the linear-light canvas is a band's size, stays in a core's cache and is
//! never a whole image's 16 bytes a pixel; each band goes to sRGB8 as soon as its shapes are in.
//! Every pixel gets the same operations in the same order as in one whole-image pass. The work is single-threaded and uses only exact,
//! ordered `f32` operations, so the same scene gives the same bytes on every run and machine
//! thread count.

use bevy_math::Vec2;
use tiny_skia::{FillRule, IntSize, Mask, PathBuilder, Transform};

use crate::colour::premultiplied_linear;
use crate::composite::LinearCanvas;
use crate::error::ExportError;
use crate::frame::RgbaFrame;
use crate::scene::{Background, DrawShape, FrameScene, MAX_SIDE, RenderOptions, ViewRect};
use crate::texture::ShapeTexture;

/// How far (in pixels) a polygon may reach past the image before it is clipped to the image
/// first. Clipping keeps huge shapes (a background rectangle a million units wide) inside the
/// range tiny-skia's fixed-point maths accepts.
const CLIP_MARGIN: f64 = 64.0;

/// Image rows composited at a time: 1,920 columns of linear RGBA by 32 rows is 1 MB, a core's
/// cache here, and a 1080-row frame is 34 bands (each shape's set-up is made once a frame).
const BAND_ROWS: u32 = 32;

/// Checks an image size: each side 1 to [`MAX_SIDE`].
pub fn check_size(width: u32, height: u32) -> Result<(), ExportError> {
    if (1..=MAX_SIDE).contains(&width) && (1..=MAX_SIDE).contains(&height) {
        Ok(())
    } else {
        Err(ExportError::BadSize { width, height })
    }
}

/// Renders one scene to a new frame. For many frames, keep a [`Rasterizer`] instead: it reuses
/// its buffers.
pub fn render_frame(scene: &FrameScene, options: &RenderOptions) -> Result<RgbaFrame, ExportError> {
    Rasterizer::new(*options)?.render(scene)
}

/// Renders scenes of one size and background, reusing its canvas and coverage buffers between
/// frames.
#[derive(Debug)]
pub struct Rasterizer {
    options: RenderOptions,
    /// Rows a band has ([`BAND_ROWS`]; other sizes in tests, which must give the same bytes).
    band_rows: u32,
    canvas: LinearCanvas,
    /// Coverage buffers of earlier frames, reused.
    spare: Vec<Vec<u8>>,
    points: Vec<[f64; 2]>,
    scratch: Vec<[f64; 2]>,
    prepared: Vec<Prepared>,
}

/// One shape of a frame made ready to fill, band by band: its colour, pixel bounding box, its
/// coverage mask over the box, and an image part's triangles.
#[derive(Debug)]
struct Prepared {
    /// The shape's index in the scene.
    shape: usize,
    color: [f32; 4],
    x0: u32,
    y0: u32,
    width: u32,
    height: u32,
    /// Anti-aliased coverage of the box, row by row (`width` bytes a row).
    coverage: Vec<u8>,
    /// An image part's triangles in pixel space (empty for a flat fill).
    triangles: Vec<TexturedTriangle>,
}

/// Maps world space (y up) to pixel space (y down, pixel `i` spans `i..i + 1`).
#[derive(Clone, Copy, Debug)]
struct PixelMap {
    scale: f64,
    center: [f64; 2],
    half_size: [f64; 2],
}

impl PixelMap {
    fn new(view: &ViewRect, width: u32, height: u32) -> Result<Self, ExportError> {
        if !view.is_valid() {
            return Err(ExportError::BadView {
                min: view.min,
                max: view.max,
            });
        }
        let size = view.size();
        let scale = (width as f64 / size.x as f64).min(height as f64 / size.y as f64);
        let center = (view.min + view.max) * 0.5;
        Ok(Self {
            scale,
            center: [center.x as f64, center.y as f64],
            half_size: [width as f64 * 0.5, height as f64 * 0.5],
        })
    }

    fn apply(&self, p: Vec2) -> [f64; 2] {
        [
            self.half_size[0] + (p.x as f64 - self.center[0]) * self.scale,
            self.half_size[1] - (p.y as f64 - self.center[1]) * self.scale,
        ]
    }
}

impl Rasterizer {
    /// A rasteriser for images of `options`' size; an error if a side is 0 or above
    /// [`MAX_SIDE`].
    pub fn new(options: RenderOptions) -> Result<Self, ExportError> {
        Self::with_band_rows(options, BAND_ROWS)
    }

    fn with_band_rows(options: RenderOptions, band_rows: u32) -> Result<Self, ExportError> {
        check_size(options.width, options.height)?;
        let band_rows = band_rows.clamp(1, options.height);
        Ok(Self {
            options,
            band_rows,
            canvas: LinearCanvas::new(options.width, band_rows),
            spare: Vec::new(),
            points: Vec::new(),
            scratch: Vec::new(),
            prepared: Vec::new(),
        })
    }

    /// The options this rasteriser renders with.
    pub fn options(&self) -> &RenderOptions {
        &self.options
    }

    /// Renders `scene` to a new frame.
    pub fn render(&mut self, scene: &FrameScene) -> Result<RgbaFrame, ExportError> {
        let mut frame = RgbaFrame::new(self.options.width, self.options.height);
        self.render_into(scene, &mut frame)?;
        Ok(frame)
    }

    /// Renders `scene` into `frame`, which must be of the rasteriser's size (else
    /// [`ExportError::FrameSize`]). The view must be finite with a positive width and height
    /// (else [`ExportError::BadView`]); shapes with degenerate or non-finite outlines or fills
    /// are skipped.
    pub fn render_into(
        &mut self,
        scene: &FrameScene,
        frame: &mut RgbaFrame,
    ) -> Result<(), ExportError> {
        let (width, height) = (self.options.width, self.options.height);
        if (frame.width(), frame.height()) != (width, height) {
            return Err(ExportError::FrameSize {
                expected: (width, height),
                got: (frame.width(), frame.height()),
            });
        }
        let map = PixelMap::new(&scene.view, width, height)?;
        let background = match self.options.background {
            Background::Page => scene.page_color,
            Background::Transparent => [0.0; 4],
            Background::Color(c) => c,
        };
        let background = premultiplied_linear(background).unwrap_or([0.0; 4]);
        let mut prepared = std::mem::take(&mut self.prepared);
        self.spare.extend(prepared.drain(..).map(|p| p.coverage));
        for (i, shape) in scene.shapes.iter().enumerate() {
            if let Some(p) = self.prepare(i, shape, &map) {
                prepared.push(p);
            }
        }
        let mut top = 0;
        while top < height {
            let rows = self.band_rows.min(height - top);
            self.canvas.begin(top, rows, background);
            for p in &prepared {
                self.fill_band(p, &scene.shapes[p.shape]);
            }
            self.canvas.write_rgba8(frame);
            top += rows;
        }
        self.prepared = prepared;
        Ok(())
    }

    /// Makes one shape ready to fill; `None` when the shape is invalid, degenerate or off the
    /// image.
    fn prepare(&mut self, index: usize, shape: &DrawShape, map: &PixelMap) -> Option<Prepared> {
        let color = premultiplied_linear(shape.fill)?;
        if color[3] <= 0.0 || shape.outline.len() < 3 {
            return None;
        }
        let (width, height) = (self.options.width as f64, self.options.height as f64);
        self.points.clear();
        for p in &shape.outline {
            let q = map.apply(*p);
            if !(q[0].is_finite() && q[1].is_finite()) {
                return None;
            }
            self.points.push(q);
        }
        let (mut lo, mut hi) = bounds(&self.points);
        if hi[0] <= 0.0 || hi[1] <= 0.0 || lo[0] >= width || lo[1] >= height {
            return None;
        }
        if lo[0] < -CLIP_MARGIN
            || lo[1] < -CLIP_MARGIN
            || hi[0] > width + CLIP_MARGIN
            || hi[1] > height + CLIP_MARGIN
        {
            let rect = [-1.0, -1.0, width + 1.0, height + 1.0];
            clip_polygon(&mut self.points, &mut self.scratch, rect);
            if self.points.len() < 3 {
                return None;
            }
            (lo, hi) = bounds(&self.points);
        }
        // The pixel bounding box, clamped to the image.
        let x0 = lo[0].floor().max(0.0) as u32;
        let y0 = lo[1].floor().max(0.0) as u32;
        let x1 = hi[0].ceil().min(width) as u32;
        let y1 = hi[1].ceil().min(height) as u32;
        if x0 >= x1 || y0 >= y1 {
            return None;
        }
        let path = self.block_path(x0, y0)?;
        let triangles = match &shape.texture {
            Some(texture) => {
                let triangles = map_texture(shape, texture, map);
                if triangles.is_empty() {
                    return None;
                }
                triangles
            }
            None => Vec::new(),
        };
        let (bw, bh) = (x1 - x0, y1 - y0);
        let size = IntSize::from_wh(bw, bh)?;
        let mut data = self.spare.pop().unwrap_or_default();
        data.clear();
        data.resize(bw as usize * bh as usize, 0);
        let mut mask = Mask::from_vec(data, size)?;
        mask.fill_path(&path, FillRule::EvenOdd, true, Transform::identity());
        Some(Prepared {
            shape: index,
            color,
            x0,
            y0,
            width: bw,
            height: bh,
            coverage: mask.take(),
            triangles,
        })
    }

    /// Composites the rows of a prepared shape that lie in the canvas's band.
    fn fill_band(&mut self, p: &Prepared, shape: &DrawShape) {
        let band = self.canvas.band();
        let (top, bottom) = (p.y0.max(band.start), (p.y0 + p.height).min(band.end));
        if top >= bottom {
            return;
        }
        let row = p.width as usize;
        let rows = &p.coverage[(top - p.y0) as usize * row..(bottom - p.y0) as usize * row];
        match &shape.texture {
            None => self.canvas.composite(p.x0, top, p.width, rows, p.color),
            Some(texture) => {
                let (triangles, color) = (&p.triangles, p.color);
                self.canvas
                    .composite_varying(p.x0, top, p.width, rows, |x, y| {
                        let centre = [x as f32 + 0.5, y as f32 + 0.5];
                        let uv = uv_at(triangles, centre);
                        let t = texture.image.sample_in(uv, texture.region);
                        std::array::from_fn(|k| t[k] * color[k])
                    });
            }
        }
    }

    /// The polygon in `points` as a closed tiny-skia path relative to the block at (`x0`, `y0`);
    /// `None` when tiny-skia finds it degenerate.
    fn block_path(&self, x0: u32, y0: u32) -> Option<tiny_skia::Path> {
        let (ox, oy) = (x0 as f64, y0 as f64);
        let mut builder = PathBuilder::with_capacity(self.points.len() + 1, self.points.len());
        let mut iter = self.points.iter();
        let first = iter.next()?;
        builder.move_to((first[0] - ox) as f32, (first[1] - oy) as f32);
        for p in iter {
            builder.line_to((p[0] - ox) as f32, (p[1] - oy) as f32);
        }
        builder.close();
        builder.finish()
    }
}

/// An image part's triangles in pixel space; empty when the texture does not fit the outline (a
/// coordinate or index per point missing) or every triangle is degenerate, which skips the shape.
fn map_texture(shape: &DrawShape, texture: &ShapeTexture, map: &PixelMap) -> Vec<TexturedTriangle> {
    if texture.uvs.len() != shape.outline.len() {
        return Vec::new();
    }
    let mut out = Vec::with_capacity(texture.triangles.len());
    for tri in &texture.triangles {
        let corner = |i: u32| -> Option<([f64; 2], Vec2)> {
            let i = i as usize;
            Some((map.apply(*shape.outline.get(i)?), *texture.uvs.get(i)?))
        };
        let (Some(a), Some(b), Some(c)) = (corner(tri[0]), corner(tri[1]), corner(tri[2])) else {
            return Vec::new();
        };
        if let Some(t) = TexturedTriangle::new([a, b, c]) {
            out.push(t);
        }
    }
    out
}

/// One triangle of an image part in pixel space, with the affine map from a pixel to its texture
/// coordinate: barycentric weights `(1 - s - t, s, t)` of the corners `a`, `b`, `c`, where
/// `(s, t)` solves `p - a = s (b - a) + t (c - a)`. Each triangle is mapped affinely, as the
/// GPU interpolates a mesh's UVs on screen (no perspective in 2D).
#[derive(Clone, Copy, Debug)]
struct TexturedTriangle {
    /// `s = s[0] x + s[1] y + s[2]`, and `t` likewise: the weights are affine in the pixel.
    s: [f32; 3],
    t: [f32; 3],
    uv: [Vec2; 3],
}

impl TexturedTriangle {
    /// `None` for a triangle with no area.
    fn new(corners: [([f64; 2], Vec2); 3]) -> Option<Self> {
        let [(a, ua), (b, ub), (c, uc)] = corners;
        let e1 = [b[0] - a[0], b[1] - a[1]];
        let e2 = [c[0] - a[0], c[1] - a[1]];
        let det = e1[0] * e2[1] - e1[1] * e2[0];
        if det.abs() < 1e-12 || !det.is_finite() {
            return None;
        }
        let inv = 1.0 / det;
        // s = ((x - a.x) e2.y - (y - a.y) e2.x) / det, t = (e1.x (y - a.y) - e1.y (x - a.x)) / det.
        let s = [
            e2[1] * inv,
            -e2[0] * inv,
            (a[1] * e2[0] - a[0] * e2[1]) * inv,
        ];
        let t = [
            -e1[1] * inv,
            e1[0] * inv,
            (a[0] * e1[1] - a[1] * e1[0]) * inv,
        ];
        Some(Self {
            s: s.map(|v| v as f32),
            t: t.map(|v| v as f32),
            uv: [ua, ub, uc],
        })
    }

    /// The point's `(s, t)`.
    #[inline]
    fn weights(&self, p: [f32; 2]) -> (f32, f32) {
        (
            self.s[0] * p[0] + self.s[1] * p[1] + self.s[2],
            self.t[0] * p[0] + self.t[1] * p[1] + self.t[2],
        )
    }

    #[inline]
    fn uv(&self, (s, t): (f32, f32)) -> Vec2 {
        let [ua, ub, uc] = self.uv;
        ua + (ub - ua) * s + (uc - ua) * t
    }
}

/// The texture coordinate at pixel-space point `p`: from the triangle that holds it, or, for an
/// anti-aliased edge pixel whose centre lies just outside, the one it is least outside of
/// (extrapolated; the sampler clamps to the image's edge).
#[inline]
fn uv_at(triangles: &[TexturedTriangle], p: [f32; 2]) -> Vec2 {
    let mut best = (f32::NEG_INFINITY, Vec2::ZERO);
    for tri in triangles {
        let (s, t) = tri.weights(p);
        let inside = s.min(t).min(1.0 - s - t);
        if inside >= 0.0 {
            return tri.uv((s, t));
        }
        if inside > best.0 {
            best = (inside, tri.uv((s, t)));
        }
    }
    best.1
}

/// The smallest and largest coordinates of `points`.
fn bounds(points: &[[f64; 2]]) -> ([f64; 2], [f64; 2]) {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in points {
        lo = [lo[0].min(p[0]), lo[1].min(p[1])];
        hi = [hi[0].max(p[0]), hi[1].max(p[1])];
    }
    (lo, hi)
}

/// Clips the polygon in `points` to the rectangle `[xmin, ymin, xmax, ymax]` (Sutherland and
/// Hodgman, 1974: one pass per edge of the rectangle). Parts outside become runs along the
/// rectangle's edges, which lie outside the image and so add no coverage.
fn clip_polygon(points: &mut Vec<[f64; 2]>, scratch: &mut Vec<[f64; 2]>, rect: [f64; 4]) {
    // Each edge: the axis it bounds, its position, and whether inside is below (max) or above.
    let edges = [
        (0, rect[0], false),
        (0, rect[2], true),
        (1, rect[1], false),
        (1, rect[3], true),
    ];
    for (axis, limit, is_max) in edges {
        let inside = |p: &[f64; 2]| {
            if is_max {
                p[axis] <= limit
            } else {
                p[axis] >= limit
            }
        };
        scratch.clear();
        let n = points.len();
        for i in 0..n {
            let cur = points[i];
            let prev = points[(i + n - 1) % n];
            let (cur_in, prev_in) = (inside(&cur), inside(&prev));
            if cur_in != prev_in {
                let t = (limit - prev[axis]) / (cur[axis] - prev[axis]);
                let other = 1 - axis;
                let mut q = [0.0; 2];
                q[axis] = limit;
                q[other] = prev[other] + (cur[other] - prev[other]) * t;
                scratch.push(q);
            }
            if cur_in {
                scratch.push(cur);
            }
        }
        std::mem::swap(points, scratch);
        if points.is_empty() {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::texture::{ShapeTexture, Texture};

    /// Edges at every angle and sub-pixel offset, a translucent ellipse, a textured rotated
    /// quad: shapes that cross many bands.
    fn crossing_scene() -> FrameScene {
        let turn = |points: [Vec2; 4], angle: f32, at: Vec2| -> Vec<Vec2> {
            let (s, c) = angle.sin_cos();
            points
                .iter()
                .map(|p| Vec2::new(p.x * c - p.y * s, p.x * s + p.y * c) + at)
                .collect()
        };
        let quad = [
            Vec2::new(-30.0, -20.0),
            Vec2::new(30.0, -20.0),
            Vec2::new(30.0, 20.0),
            Vec2::new(-30.0, 20.0),
        ];
        let texels: Vec<u8> = (0..64u32)
            .flat_map(|i| {
                [
                    (i * 37 % 256) as u8,
                    (i * 91 % 256) as u8,
                    120,
                    (i * 13 % 256) as u8,
                ]
            })
            .collect();
        let image = std::sync::Arc::new(Texture::from_srgba8(8, 8, texels).expect("an image"));
        let ellipse: Vec<Vec2> = (0..64)
            .map(|i| {
                let a = i as f32 / 64.0 * std::f32::consts::TAU;
                Vec2::new(10.0 + 45.0 * a.cos(), -5.0 + 33.3 * a.sin())
            })
            .collect();
        FrameScene {
            view: ViewRect::from_center_size(Vec2::ZERO, Vec2::new(200.0, 150.0)),
            page_color: [0.9, 0.85, 0.8, 1.0],
            shapes: vec![
                DrawShape {
                    outline: turn(quad, 0.37, Vec2::new(-20.3, 10.7)),
                    fill: [1.0; 4],
                    texture: Some(ShapeTexture {
                        image,
                        uvs: vec![
                            Vec2::new(0.0, 1.0),
                            Vec2::new(1.0, 1.0),
                            Vec2::new(1.0, 0.0),
                            Vec2::new(0.0, 0.0),
                        ],
                        triangles: vec![[0, 1, 2], [0, 2, 3]],
                        region: None,
                    }),
                },
                DrawShape {
                    outline: ellipse,
                    fill: [0.2, 0.5, 0.9, 0.6],
                    texture: None,
                },
                DrawShape {
                    outline: turn(
                        [
                            Vec2::new(-90.0, -1.3),
                            Vec2::new(90.0, -1.3),
                            Vec2::new(90.0, 1.3),
                            Vec2::new(-90.0, 1.3),
                        ],
                        1.1,
                        Vec2::new(3.1, -2.2),
                    ),
                    fill: [0.1, 0.1, 0.1, 1.0],
                    texture: None,
                },
            ],
        }
    }

    #[test]
    fn bands_of_any_height_give_the_bytes_of_one_band() {
        let options = RenderOptions::new(200, 150);
        let scene = crossing_scene();
        let whole = Rasterizer::with_band_rows(options, 150)
            .and_then(|mut r| r.render(&scene))
            .expect("renders");
        for rows in [1, 7, 32, 149] {
            let banded = Rasterizer::with_band_rows(options, rows)
                .and_then(|mut r| r.render(&scene))
                .expect("renders");
            let diffs: Vec<(usize, u8, u8)> = banded
                .as_bytes()
                .iter()
                .zip(whole.as_bytes())
                .enumerate()
                .filter(|(_, (a, b))| a != b)
                .map(|(i, (a, b))| (i, *a, *b))
                .collect();
            assert!(
                diffs.is_empty(),
                "bands of {rows} rows differ from one band: {diffs:?}"
            );
        }
        // The scene draws something in every band, so the comparison means something.
        let page = whole.pixel(0, 0).expect("a corner");
        assert!(
            (0..150)
                .step_by(32)
                .all(|y| (0..200).any(|x| whole.pixel(x, y) != Some(page)))
        );
    }
}
