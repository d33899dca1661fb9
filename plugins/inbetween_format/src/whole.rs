//! Whole-number fields, read from whatever number the file holds, so that a fraction, a negative
//! or a value past the field's type is refused naming the field, the value as written and the
//! valid range (`fps = 23.976: must be a whole number from 1 to 240`), not with `ron`'s
//! "Expected comma" one character after the point.
//!
//! The value itself is left to validation when it fits the field's type (so that
//! [`crate::parse_unvalidated`] still reads `fps: 1000` for a repair tool); only what the type
//! cannot hold is refused here. The ranges are the ones validation checks ([`crate::Limits`]).

use std::marker::PhantomData;

use serde::de::{self, DeserializeSeed, Deserializer, Visitor};

/// Starts the message of a refused whole number, which [`crate::file`] completes with the
/// number as the file writes it: `MARK field MARK range MARK value-as-read`.
pub(crate) const MARK: char = '\u{1}';

/// The rule every whole-number field states.
pub(crate) fn rule(range: &str) -> String {
    format!("must be a whole number from {range}")
}

/// The ranges, as the messages state them (validation's caps; a test pins them to [`crate::Limits`]).
pub(crate) mod range {
    /// Any `u32` (newer ones are refused as newer).
    pub const FORMAT: &str = "0 to 4294967295";
    /// [`crate::FPS_RANGE`].
    pub const FPS: &str = "1 to 240";
    /// `1..=`[`crate::Limits::max_frames`].
    pub const FRAMES: &str = "1 to 10000000";
    /// `0..=`[`crate::Limits::max_frames`].
    pub const KEY_FRAME: &str = "0 to 10000000";
    /// The most components a channel has (a quad's 8 vertex coordinates); validation checks
    /// each channel's own count.
    pub const HANDLE_COMPONENT: &str = "0 to 7";
    /// Any `u64`.
    pub const ID: &str = "0 to 18446744073709551615";
    /// `1..=`[`crate::validate::MAX_IK_ITERATIONS`].
    pub const ITERATIONS: &str = "1 to 10000";
    /// `0..=`[`crate::MAX_ONION_GHOSTS`].
    pub const ONION_GHOSTS: &str = "0 to 10";
    /// `1..=`[`crate::MAX_ONION_GHOSTS`].
    pub const ONION_STEP: &str = "1 to 10";
}

/// Reads a whole number of type `T` for the field `field` (with the valid `range` for messages).
pub(crate) struct Whole<T> {
    field: &'static str,
    range: &'static str,
    _type: PhantomData<T>,
}

impl<T> Whole<T> {
    pub(crate) const fn new(field: &'static str, range: &'static str) -> Self {
        Whole {
            field,
            range,
            _type: PhantomData,
        }
    }

    fn refuse<E: de::Error>(&self, as_read: impl std::fmt::Display) -> E {
        E::custom(format_args!(
            "{MARK}{}{MARK}{}{MARK}{as_read}",
            self.field, self.range
        ))
    }
}

impl<'de, T: TryFrom<u64>> Visitor<'de> for Whole<T> {
    type Value = T;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: a whole number from {}", self.field, self.range)
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<T, E> {
        T::try_from(v).map_err(|_| self.refuse(v))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<T, E> {
        match u64::try_from(v) {
            Ok(v) => self.visit_u64(v),
            Err(_) => Err(self.refuse(v)),
        }
    }

    fn visit_u128<E: de::Error>(self, v: u128) -> Result<T, E> {
        match u64::try_from(v) {
            Ok(v) => self.visit_u64(v),
            Err(_) => Err(self.refuse(v)),
        }
    }

    fn visit_i128<E: de::Error>(self, v: i128) -> Result<T, E> {
        match u64::try_from(v) {
            Ok(v) => self.visit_u64(v),
            Err(_) => Err(self.refuse(v)),
        }
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<T, E> {
        Err(self.refuse(v))
    }
}

impl<'de, T: TryFrom<u64>> DeserializeSeed<'de> for Whole<T> {
    type Value = T;

    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> Result<T, D::Error> {
        // Any number: `ron` then hands over fractions and negatives instead of stopping at them.
        deserializer.deserialize_any(self)
    }
}

/// `format`.
pub(crate) fn format<'de, D: Deserializer<'de>>(d: D) -> Result<u32, D::Error> {
    Whole::new("format", range::FORMAT).deserialize(d)
}

/// `fps`.
pub(crate) fn fps<'de, D: Deserializer<'de>>(d: D) -> Result<u32, D::Error> {
    Whole::new("fps", range::FPS).deserialize(d)
}

/// `frames`.
pub(crate) fn frames<'de, D: Deserializer<'de>>(d: D) -> Result<u32, D::Error> {
    Whole::new("frames", range::FRAMES).deserialize(d)
}

/// An event key's `frame`.
pub(crate) fn frame<'de, D: Deserializer<'de>>(d: D) -> Result<u32, D::Error> {
    Whole::new("frame", range::KEY_FRAME).deserialize(d)
}

/// A shape's `id`.
pub(crate) fn id<'de, D: Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
    Whole::new("id", range::ID).deserialize(d)
}

/// A track's `shape`.
pub(crate) fn shape<'de, D: Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
    Whole::new("shape", range::ID).deserialize(d)
}

/// An IK chain's `root`.
pub(crate) fn root<'de, D: Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
    Whole::new("root", range::ID).deserialize(d)
}

/// An IK chain's `effector`.
pub(crate) fn effector<'de, D: Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
    Whole::new("effector", range::ID).deserialize(d)
}

/// An IK chain's `target`.
pub(crate) fn target<'de, D: Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
    Whole::new("target", range::ID).deserialize(d)
}

/// An IK chain's `max_iterations`.
pub(crate) fn max_iterations<'de, D: Deserializer<'de>>(d: D) -> Result<u32, D::Error> {
    Whole::new("max_iterations", range::ITERATIONS).deserialize(d)
}

/// The onion skin's `before`.
pub(crate) fn onion_before<'de, D: Deserializer<'de>>(d: D) -> Result<u32, D::Error> {
    Whole::new("before", range::ONION_GHOSTS).deserialize(d)
}

/// The onion skin's `after`.
pub(crate) fn onion_after<'de, D: Deserializer<'de>>(d: D) -> Result<u32, D::Error> {
    Whole::new("after", range::ONION_GHOSTS).deserialize(d)
}

/// The onion skin's `step`.
pub(crate) fn onion_step<'de, D: Deserializer<'de>>(d: D) -> Result<u32, D::Error> {
    Whole::new("step", range::ONION_STEP).deserialize(d)
}

/// A shape's `parent`: `None` or `Some(id)`.
pub(crate) fn parent<'de, D: Deserializer<'de>>(d: D) -> Result<Option<u64>, D::Error> {
    struct Parent;

    impl<'de> Visitor<'de> for Parent {
        type Value = Option<u64>;

        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("parent: None or Some(id)")
        }

        fn visit_none<E: de::Error>(self) -> Result<Option<u64>, E> {
            Ok(None)
        }

        fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<Option<u64>, D::Error> {
            Whole::new("parent", range::ID).deserialize(d).map(Some)
        }
    }

    d.deserialize_option(Parent)
}

#[cfg(test)]
mod tests {
    use super::range;
    use crate::{FPS_RANGE, Limits, MAX_IK_ITERATIONS};

    #[test]
    fn the_ranges_in_messages_are_the_caps() {
        let limits = Limits::DEFAULT;
        assert_eq!(
            range::FPS,
            format!("{} to {}", FPS_RANGE.start(), FPS_RANGE.end())
        );
        assert_eq!(range::FRAMES, format!("1 to {}", limits.max_frames));
        assert_eq!(range::KEY_FRAME, format!("0 to {}", limits.max_frames));
        assert_eq!(range::ID, format!("0 to {}", u64::MAX));
        assert_eq!(range::ITERATIONS, format!("1 to {MAX_IK_ITERATIONS}"));
        assert_eq!(range::FORMAT, format!("0 to {}", u32::MAX));
        assert_eq!(
            range::ONION_GHOSTS,
            format!("0 to {}", crate::MAX_ONION_GHOSTS)
        );
        assert_eq!(
            range::ONION_STEP,
            format!("1 to {}", crate::MAX_ONION_GHOSTS)
        );
    }
}
