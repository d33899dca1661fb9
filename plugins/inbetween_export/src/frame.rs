//! A rendered frame: 8-bit sRGB with straight alpha, rows top to bottom.

/// A rendered image: `width * height` pixels of sRGB8 with straight (not premultiplied) alpha,
/// rows from the top of the picture down, four bytes a pixel (R, G, B, A). This is what PNG,
/// APNG, GIF, the sprite sheet and ffmpeg's `rgba` input take.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RgbaFrame {
    width: u32,
    height: u32,
    pixels: Vec<u8>,
}

impl RgbaFrame {
    /// A frame of `width` x `height` fully transparent pixels.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            pixels: vec![0; width as usize * height as usize * 4],
        }
    }

    /// Wraps `pixels`; `None` unless it holds exactly `width * height * 4` bytes.
    pub fn from_raw(width: u32, height: u32, pixels: Vec<u8>) -> Option<Self> {
        (pixels.len() == width as usize * height as usize * 4).then_some(Self {
            width,
            height,
            pixels,
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The pixel bytes, row-major from the top-left corner.
    pub fn as_bytes(&self) -> &[u8] {
        &self.pixels
    }

    /// The pixel bytes, mutable (the rasteriser writes into a reused frame).
    pub fn as_bytes_mut(&mut self) -> &mut [u8] {
        &mut self.pixels
    }

    /// The pixel bytes, taken.
    pub fn into_vec(self) -> Vec<u8> {
        self.pixels
    }

    /// The pixel at column `x`, row `y` (row 0 is the top), or `None` outside the image.
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 4]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = (y as usize * self.width as usize + x as usize) * 4;
        let p = &self.pixels[i..i + 4];
        Some([p[0], p[1], p[2], p[3]])
    }

    /// Copies the `width` x `height` block whose top-left pixel is (`x`, `y`) into a new frame;
    /// `None` if the block does not lie inside the image.
    pub fn crop(&self, x: u32, y: u32, width: u32, height: u32) -> Option<RgbaFrame> {
        if x.checked_add(width)? > self.width || y.checked_add(height)? > self.height {
            return None;
        }
        let mut out = Vec::with_capacity(width as usize * height as usize * 4);
        for row in y..y + height {
            let start = (row as usize * self.width as usize + x as usize) * 4;
            out.extend_from_slice(&self.pixels[start..start + width as usize * 4]);
        }
        RgbaFrame::from_raw(width, height, out)
    }

    /// Copies `other` into this frame with its top-left pixel at (`x`, `y`), clipped to this frame.
    pub fn blit(&mut self, other: &RgbaFrame, x: u32, y: u32) {
        let w = other.width.min(self.width.saturating_sub(x)) as usize;
        let h = other.height.min(self.height.saturating_sub(y));
        for row in 0..h {
            let src = row as usize * other.width as usize * 4;
            let dst = ((y + row) as usize * self.width as usize + x as usize) * 4;
            self.pixels[dst..dst + w * 4].copy_from_slice(&other.pixels[src..src + w * 4]);
        }
    }
}
