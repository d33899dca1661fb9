//! Why an export failed. Every error about a file names its path.

use std::path::PathBuf;

use bevy_math::Vec2;

/// Why a render or an export failed.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// An image side is 0 or above [`crate::MAX_SIDE`].
    #[error("image size {width}x{height} is out of range (each side 1 to 8192)")]
    BadSize {
        /// The width asked for.
        width: u32,
        /// The height asked for.
        height: u32,
    },
    /// The scene's view rectangle is not finite or has no area.
    #[error("the page rectangle {min}..{max} is empty or not finite")]
    BadView {
        /// Its bottom-left corner.
        min: Vec2,
        /// Its top-right corner.
        max: Vec2,
    },
    /// The frame rate is 0 or above [`crate::MAX_FPS`].
    #[error("frame rate {0} is out of range (1 to 240)")]
    BadFps(u32),
    /// There is nothing to export.
    #[error("there are no frames to export")]
    NoFrames,
    /// A frame does not have the size the export began with.
    #[error("a frame is {}x{}, the export is {}x{}", got.0, got.1, expected.0, expected.1)]
    FrameSize {
        /// The export's size.
        expected: (u32, u32),
        /// The frame's size.
        got: (u32, u32),
    },
    /// A sink was driven out of order (a frame before `begin`, more frames than announced, ...).
    #[error("export sink misused: {0}")]
    Sequence(&'static str),
    /// Reading or writing a file failed.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// An encoder refused the data (a PNG, APNG or GIF error, or the sheet's JSON).
    #[error("cannot encode {}: {message}", path.display())]
    Encode {
        /// The file being written.
        path: PathBuf,
        /// The encoder's message.
        message: String,
    },
    /// The sprite sheet would exceed the largest texture side engines accept.
    #[error("the sprite sheet would be {width}x{height}; each side must be at most 16384")]
    SheetTooLarge {
        /// The sheet's width.
        width: u64,
        /// The sheet's height.
        height: u64,
    },
    /// An external program (ffmpeg) is not on PATH.
    #[error("`{program}` was not found on PATH; install it to export video")]
    ProgramNotFound {
        /// The program's name.
        program: String,
    },
    /// An external program (ffmpeg) failed.
    #[error("`{program}` failed writing {}: {message}", path.display())]
    Program {
        /// The program's name.
        program: String,
        /// The file it was writing.
        path: PathBuf,
        /// Its exit status and the last lines it printed.
        message: String,
    },
    /// An image's bytes do not match its size.
    #[error("an image of {width}x{height} needs {} bytes of RGBA8, it has {bytes}", *width as u64 * *height as u64 * 4)]
    BadTexture {
        /// The width given.
        width: u32,
        /// The height given.
        height: u32,
        /// The number of bytes given.
        bytes: usize,
    },
    /// The export was cancelled; nothing was left behind.
    #[error("export cancelled")]
    Cancelled,
}

impl ExportError {
    /// An [`ExportError::Io`] for `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source,
        }
    }

    /// An [`ExportError::Encode`] for `path`.
    pub fn encode(path: impl Into<PathBuf>, message: impl std::fmt::Display) -> Self {
        Self::Encode {
            path: path.into(),
            message: message.to_string(),
        }
    }
}
