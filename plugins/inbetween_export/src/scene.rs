//! The input of the rasteriser: one frame described as plain values, and how to render it.

use bevy_math::Vec2;

use crate::texture::ShapeTexture;

/// The largest image side the exporter renders, in pixels (the smallest is 1).
pub const MAX_SIDE: u32 = 8192;

/// One frame of the document as the rasteriser sees it: the page, and the shapes in draw order.
///
/// The caller samples the world at the frame (keyframes, IK, transform propagation) and flattens
/// every shape into a world-space polygon; the rasteriser never sees entities or components.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameScene {
    /// The world-space rectangle of the page (y up, as in Bevy's world).
    pub view: ViewRect,
    /// The page colour: sRGB components and straight alpha, as the document stores it. Drawn
    /// under the shapes when [`RenderOptions::background`] is [`Background::Page`].
    pub page_color: [f32; 4],
    /// The shapes, back to front (the editor's order: z, then document order).
    pub shapes: Vec<DrawShape>,
}

/// A world-space rectangle (y up). The view is fitted into the image keeping its aspect ratio
/// and centred, as the editor's page render does: when the aspects differ, the image shows more of
/// the world on two sides.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewRect {
    /// The bottom-left corner.
    pub min: Vec2,
    /// The top-right corner.
    pub max: Vec2,
}

impl Default for ViewRect {
    /// A 100 x 100 square centred on the origin.
    fn default() -> Self {
        Self::from_center_size(Vec2::ZERO, Vec2::splat(100.0))
    }
}

impl ViewRect {
    /// The rectangle of `size` centred on `center`.
    pub fn from_center_size(center: Vec2, size: Vec2) -> Self {
        Self {
            min: center - size * 0.5,
            max: center + size * 0.5,
        }
    }

    /// The width and height (negative when inverted).
    pub fn size(&self) -> Vec2 {
        self.max - self.min
    }

    /// True when both corners are finite and the rectangle has a positive width and height.
    pub fn is_valid(&self) -> bool {
        let size = self.size();
        self.min.is_finite() && self.max.is_finite() && size.x > 0.0 && size.y > 0.0
    }
}

/// One filled shape, already placed in the world.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DrawShape {
    /// The outline as a closed polygon in world space (the last point is not repeated), already
    /// transformed by the shape's world transform. Ellipses come flattened by the caller
    /// (`inbetween_shapes`' `Shape::outline()` gives 64 segments). Filled with the even-odd rule,
    /// which is what `Shape::contains` tests. An outline with fewer than three points or a
    /// non-finite coordinate is skipped.
    pub outline: Vec<Vec2>,
    /// The fill: sRGB components and straight alpha, as the document stores it (`Fill`). A
    /// non-finite component skips the shape; the others are clamped to 0..=1. On an image part
    /// it tints the texture (white shows the image as it is).
    pub fill: [f32; 4],
    /// An image part's texture and how it lies on the outline; `None` for a flat fill.
    pub texture: Option<ShapeTexture>,
}

/// What lies under the shapes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Background {
    /// The scene's page colour, over the whole image (the editor's canvas clear colour).
    #[default]
    Page,
    /// Nothing: the image keeps an alpha channel, straight (not premultiplied) as PNG stores it.
    Transparent,
    /// A colour of its own: sRGB components and straight alpha.
    Color([f32; 4]),
}

/// The size of the image and its background.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    /// Image width in pixels, 1 to [`MAX_SIDE`].
    pub width: u32,
    /// Image height in pixels, 1 to [`MAX_SIDE`].
    pub height: u32,
    /// What the shapes are drawn over.
    pub background: Background,
}

impl RenderOptions {
    /// Options for a `width` x `height` image over the page colour.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            background: Background::Page,
        }
    }

    /// The same options with another background.
    pub fn with_background(mut self, background: Background) -> Self {
        self.background = background;
        self
    }
}
