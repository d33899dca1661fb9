//! The one error type of the crate.

use inbetween_curves::CurveError;

/// Why a track edit or a clock setting was refused. Nothing in the crate panics on bad input; it returns this.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KeyframeError {
    /// A key's value (or a path handle) was NaN or infinite.
    #[error("the value of the key at frame {frame} is not finite")]
    NonFiniteValue {
        /// Frame of the offending key.
        frame: u32,
    },
    /// A key's timing curve has a NaN or infinite parameter.
    #[error("the timing of the key at frame {frame} is not finite")]
    NonFiniteTiming {
        /// Frame of the offending key.
        frame: u32,
    },
    /// A handle offset was NaN, infinite or larger than [`crate::track::MAX_HANDLE_OFFSET`].
    #[error("the handle of the key at frame {frame} is not finite or too large")]
    NonFiniteHandle {
        /// Frame of the key.
        frame: u32,
    },
    /// A value component index past the channel's components.
    #[error("component {component} does not exist (the value has {count})")]
    NoComponent {
        /// The index given.
        component: usize,
        /// How many components the value has.
        count: usize,
    },
    /// No key at the frame an edit named.
    #[error("no key at frame {frame}")]
    NoKeyAt {
        /// The frame asked for.
        frame: u32,
    },
    /// A frame rate outside `1..=240` (or not a whole number, NaN, infinite).
    #[error("frame rate {fps} is not a whole number in 1..=240")]
    InvalidFps {
        /// The rate given.
        fps: f64,
    },
    /// A time or frame given to the clock was NaN or infinite, or a time was negative.
    #[error("time {time} is not a finite, non-negative number")]
    InvalidTime {
        /// The time given.
        time: f64,
    },
    /// A frame range whose start is after its end.
    #[error("frame range {start}..={end} is empty")]
    InvalidRange {
        /// First frame.
        start: u32,
        /// Last frame.
        end: u32,
    },
    /// A path kind with a non-finite parameter (a cardinal spline's tension).
    #[error("the path kind has a non-finite parameter")]
    NonFinitePathKind,
    /// A speed graph or path could not be built.
    #[error(transparent)]
    Curve(#[from] CurveError),
}
