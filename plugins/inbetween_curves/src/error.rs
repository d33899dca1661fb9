//! The one error type of the crate.

/// Why a curve, path or profile could not be built.
///
/// Evaluation never fails (it clamps and documents); only constructors that validate caller data return this.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CurveError {
    /// No keys (points, knots or speed keys) were given where at least one is needed.
    #[error("no keys given")]
    NoKeys,
    /// A coordinate, time, speed or parameter was NaN or infinite.
    #[error("key {index} is not finite")]
    NonFinite {
        /// Index of the offending key.
        index: usize,
    },
    /// Two slices that must have the same length do not.
    #[error("expected {expected} values, found {found}")]
    LengthMismatch {
        /// The length required.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// Key times are not sorted in non-decreasing order.
    #[error("key {index} is earlier than the key before it")]
    NotSorted {
        /// Index of the first key out of order.
        index: usize,
    },
    /// A speed was negative.
    #[error("speed at key {index} is negative")]
    NegativeSpeed {
        /// Index of the offending key.
        index: usize,
    },
    /// Both speeds around an interval of non-zero length are zero, so it would take forever to travel.
    #[error("speeds at keys {index} and {} are both zero over a non-zero distance", index + 1)]
    ZeroSpeedInterval {
        /// Index of the key that starts the interval.
        index: usize,
    },
    /// An index was out of range.
    #[error("index {index} out of range (length {len})")]
    IndexOutOfRange {
        /// The index given.
        index: usize,
        /// The length of the collection.
        len: usize,
    },
}
