//! Export without a renderer: sampled frames rasterised on the CPU and encoded to PNG, APNG, GIF,
//! a sprite sheet or (through ffmpeg) video.
//!
//! The caller describes each frame as plain values, a [`FrameScene`]: the page rectangle in the
//! world, the page colour, and the shapes as world-space polygons with their fills, back to front.
//! [`Rasterizer`] fills them with tiny-skia's anti-aliased coverage and composites in linear
//! light, as Bevy's canvas does on its sRGB render target:
//!
//! ```text
//! k = a * cov;   dst = dst * (1 - k) + (lin(c) * k, k)      (premultiplied linear RGBA)
//! ```
//!
//! (see [`composite`](crate::composite) for why). No GPU, window or Bevy app is involved, and
//! the same scene gives the same bytes on every run. A [`FrameSink`] takes the frames; [`export`]
//! drives any sink with a cancel flag and a progress callback, and every output appears
//! atomically, only once complete.
//!
//! ```
//! use std::sync::atomic::AtomicBool;
//! use bevy_math::Vec2;
//! use inbetween_export::prelude::*;
//!
//! let scene = |i: u32| FrameScene {
//!     view: ViewRect::from_center_size(Vec2::ZERO, Vec2::splat(200.0)),
//!     page_color: [1.0, 1.0, 1.0, 1.0],
//!     shapes: vec![DrawShape {
//!         outline: vec![
//!             Vec2::new(-50.0 + i as f32, -50.0),
//!             Vec2::new(50.0 + i as f32, -50.0),
//!             Vec2::new(50.0 + i as f32, 50.0),
//!             Vec2::new(-50.0 + i as f32, 50.0),
//!         ],
//!         fill: [1.0, 0.0, 0.0, 1.0],
//!         texture: None,
//!     }],
//! };
//! let options = RenderOptions::new(64, 64);
//! let frame = render_frame(&scene(0), &options)?;
//! assert_eq!(frame.pixel(32, 32), Some([255, 0, 0, 255]));
//!
//! let folder = tempfile::tempdir().unwrap();
//! let sink = GifSink::new(folder.path().join("walk.gif"), GifOptions::default());
//! export(&options, 12, 4, scene, sink, &AtomicBool::new(false), |_progress| {})?;
//! assert!(folder.path().join("walk.gif").is_file());
//! # Ok::<(), ExportError>(())
//! ```

mod atomic;
pub mod colour;
pub mod composite;
mod driver;
pub mod encode;
mod error;
mod frame;
pub mod raster;
mod scene;
mod sink;
pub mod texture;

pub use driver::{Progress, export, export_rendered, export_threaded};
pub use encode::apng::ApngSink;
pub use encode::gif::{GifOptions, GifQuantizer, GifSink};
pub use encode::png::{PngSequenceSink, encode_png, write_png};
pub use encode::sheet::{SheetOptions, SpriteSheetSink};
pub use encode::video::{VideoContainer, VideoOptions, VideoSink, find_program};
pub use error::ExportError;
pub use frame::RgbaFrame;
pub use raster::{Rasterizer, check_size, render_frame};
pub use scene::{Background, DrawShape, FrameScene, MAX_SIDE, RenderOptions, ViewRect};
pub use sink::{FrameSink, Looping, MAX_FPS, SequenceInfo};
pub use texture::{ShapeTexture, Texture};

/// `use inbetween_export::prelude::*;` brings the scene types, the rasteriser, the sinks and
/// the driver.
pub mod prelude {
    #[doc(hidden)]
    pub use crate::{
        ApngSink, Background, DrawShape, ExportError, FrameScene, FrameSink, GifOptions, GifSink,
        Looping, PngSequenceSink, Progress, Rasterizer, RenderOptions, RgbaFrame, ShapeTexture,
        SheetOptions, SpriteSheetSink, Texture, VideoContainer, VideoOptions, VideoSink, ViewRect,
        export, render_frame,
    };
}
