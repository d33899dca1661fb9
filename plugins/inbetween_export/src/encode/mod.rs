//! The encoders, one sink per file: PNG sequence, APNG, GIF, sprite sheet, ffmpeg video.

pub mod apng;
pub mod gif;
pub mod png;
pub mod sheet;
pub mod video;
