//! The migration chain: each older format is parsed with its own types and upgraded one step at
//! a time until it is [`FORMAT`].
//!
//! To change the format: freeze the current types into a `vN` module here (a copy of the schema
//! types as they were), bump [`FORMAT`], add a `VN` arm to `Versioned` with an `upgrade` from
//! `vN` to `vN+1`, and add a test that a file of the old format loads.
//!
//! Format 0 is the pre-release draft layout (separate `width`/`height`, rotation in degrees,
//! no joints, tracks or IK). No released build wrote it; it is kept as the worked example of a
//! step, and its test pins the mechanism.
//!
//! Format 1 is the first released layout: keys without graph handles and no `Bezier` timing.
//! Its upgrade keeps every key's timing and stores no handles, so every track plays exactly as
//! in format 1 (the presets ignore handles). Format 2 is a superset of format 1's text, so the
//! fast reader reads a format-1 file as format 2 and [`upgrade_read_as_current`] finishes the
//! step; a format-1 file that uses format-2 features is parsed with the frozen [`v1`] types,
//! which refuse them with their place.

use crate::file::SceneError;
use crate::schema::{FORMAT, SceneFile};

/// A document at some format, on its way to [`FORMAT`].
enum Versioned {
    V0(v0::SceneFile),
    V1(v1::SceneFile),
    V2(SceneFile),
}

/// A format-1 document read with the current types (format 2 is a superset of format 1's text),
/// upgraded to [`FORMAT`]: `Some` when it uses nothing format 1 lacks (no `Bezier` timing, no
/// graph handles), `None` otherwise (then it must be read with [`v1`]'s types).
pub(crate) fn upgrade_read_as_current(mut doc: SceneFile) -> Option<SceneFile> {
    if doc.format != 1 || !v1::holds_only_v1(&doc) {
        return None;
    }
    doc.format = FORMAT;
    Some(doc)
}

/// Parses `text` as format `found` and migrates it to [`FORMAT`]; refuses newer formats.
pub(crate) fn from_format(
    found: u32,
    text: &str,
    options: &ron::Options,
) -> Result<SceneFile, SceneError> {
    let mut doc = match found {
        0 => Versioned::V0(
            options
                .from_str(text)
                .map_err(|e| SceneError::from_ron(e, text))?,
        ),
        1 => Versioned::V1(
            options
                .from_str(text)
                .map_err(|e| SceneError::from_ron(e, text))?,
        ),
        2..=FORMAT => Versioned::V2(
            options
                .from_str(text)
                .map_err(|e| SceneError::from_ron(e, text))?,
        ),
        _ => {
            return Err(SceneError::TooNew {
                found,
                supported: FORMAT,
            });
        }
    };
    loop {
        doc = match doc {
            Versioned::V0(d) => Versioned::V1(d.upgrade()),
            Versioned::V1(d) => Versioned::V2(d.upgrade()),
            Versioned::V2(mut d) => {
                d.format = FORMAT;
                return Ok(d);
            }
        };
    }
}

/// Format 0, the draft layout.
pub mod v0 {
    use serde::{Deserialize, Serialize};

    use super::v1;
    use crate::schema::{Geometry, TransformRecord};

    /// A format-0 document.
    #[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
    #[serde(rename = "SceneFile", deny_unknown_fields)]
    pub struct SceneFile {
        /// Always 0.
        pub format: u32,
        /// Page width.
        pub width: f32,
        /// Page height.
        pub height: f32,
        /// Frames per second.
        pub fps: f32,
        /// Length in frames.
        pub frames: u32,
        /// The shapes.
        pub shapes: Vec<ShapeRecord>,
    }

    /// A format-0 shape.
    #[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
    #[serde(deny_unknown_fields)]
    pub struct ShapeRecord {
        /// Id.
        pub id: u64,
        /// Name.
        pub name: String,
        /// Parent id.
        pub parent: Option<u64>,
        /// Translation.
        pub position: [f32; 2],
        /// Stacking.
        pub depth: f32,
        /// Rotation in degrees.
        pub angle_degrees: f32,
        /// Scale.
        pub scale: [f32; 2],
        /// Geometry (unchanged in format 1).
        pub geometry: Geometry,
        /// sRGBA.
        pub color: [f32; 4],
    }

    impl SceneFile {
        /// The same document in format 1.
        pub fn upgrade(self) -> v1::SceneFile {
            v1::SceneFile {
                format: 1,
                page_size: [self.width, self.height],
                // Format 0 allowed fractional rates; the clock takes whole ones.
                fps: self.fps.round().clamp(0.0, u32::MAX as f32) as u32,
                frames: self.frames,
                shapes: self
                    .shapes
                    .into_iter()
                    .map(|s| v1::ShapeRecord {
                        id: s.id,
                        name: s.name,
                        parent: s.parent,
                        joint: None,
                        transform: TransformRecord {
                            translation: s.position,
                            z: s.depth,
                            rotation: s.angle_degrees.to_radians(),
                            scale: s.scale,
                        },
                        geometry: s.geometry,
                        fill: s.color,
                        images: Vec::new(),
                    })
                    .collect(),
                tracks: Vec::new(),
                ik: Vec::new(),
            }
        }
    }
}

/// Format 1, frozen: the types of the first released layout where they differ from format 2
/// (the document, its tracks, keys and timings); the records format 2 did not change are shared.
pub mod v1 {
    use serde::{Deserialize, Serialize};

    use crate::schema::{self, Timing as TimingV2};
    pub use crate::schema::{
        CubicBezierTiming, IkRecord, PathKind, ShapeRecord, SpeedKey, TimingMode,
    };
    use crate::whole::{self, Whole};
    use inbetween_curves::prelude::EaseFunction;

    /// A format-1 document.
    #[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
    #[serde(rename = "SceneFile", deny_unknown_fields)]
    pub struct SceneFile {
        /// Always 1.
        #[serde(deserialize_with = "whole::format")]
        pub format: u32,
        /// Page size.
        pub page_size: [f32; 2],
        /// Frames per second.
        #[serde(deserialize_with = "whole::fps")]
        pub fps: u32,
        /// Length in frames.
        #[serde(deserialize_with = "whole::frames")]
        pub frames: u32,
        /// The shapes (unchanged in format 2).
        pub shapes: Vec<ShapeRecord>,
        /// Keyframe tracks.
        #[serde(default)]
        pub tracks: Vec<TrackRecord>,
        /// IK chains (unchanged in format 2).
        #[serde(default)]
        pub ik: Vec<IkRecord>,
    }

    /// A format-1 track.
    #[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
    #[serde(deny_unknown_fields)]
    #[allow(missing_docs)]
    pub enum TrackRecord {
        /// Translation along a path.
        Translation {
            #[serde(deserialize_with = "whole::shape")]
            shape: u64,
            path: PathKind,
            timing: TimingMode,
            keys: Vec<Key<[f32; 2]>>,
            #[serde(default, skip_serializing_if = "Vec::is_empty")]
            handles: Vec<[[f32; 2]; 2]>,
        },
        /// Rotation.
        Rotation {
            #[serde(deserialize_with = "whole::shape")]
            shape: u64,
            keys: Vec<Key<f32>>,
        },
        /// Scale.
        Scale {
            #[serde(deserialize_with = "whole::shape")]
            shape: u64,
            keys: Vec<Key<[f32; 2]>>,
        },
        /// Quad vertices.
        Vertices {
            #[serde(deserialize_with = "whole::shape")]
            shape: u64,
            keys: Vec<Key<[[f32; 2]; 4]>>,
        },
        /// Fill.
        Fill {
            #[serde(deserialize_with = "whole::shape")]
            shape: u64,
            keys: Vec<Key<[f32; 4]>>,
        },
    }

    /// A format-1 timing: format 2's without `Bezier`.
    #[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
    #[allow(missing_docs)]
    pub enum Timing {
        Step,
        Linear,
        SineBlend,
        Cubic,
        Ease(EaseFunction),
        CubicBezier(CubicBezierTiming),
    }

    impl Timing {
        fn upgrade(self) -> TimingV2 {
            match self {
                Timing::Step => TimingV2::Step,
                Timing::Linear => TimingV2::Linear,
                Timing::SineBlend => TimingV2::SineBlend,
                Timing::Cubic => TimingV2::Cubic,
                Timing::Ease(f) => TimingV2::Ease(f),
                Timing::CubicBezier(c) => TimingV2::CubicBezier(c),
            }
        }
    }

    /// A format-1 key: `(frame, value)` or `(frame, value, timing)`.
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub struct Key<T> {
        /// Frame.
        pub frame: u32,
        /// Value.
        pub value: T,
        /// Timing.
        pub timing: Timing,
    }

    impl<T: Serialize> Serialize for Key<T> {
        fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
            use serde::ser::SerializeTuple;
            let linear = self.timing == Timing::Linear;
            let mut tuple = serializer.serialize_tuple(if linear { 2 } else { 3 })?;
            tuple.serialize_element(&self.frame)?;
            tuple.serialize_element(&self.value)?;
            if !linear {
                tuple.serialize_element(&self.timing)?;
            }
            tuple.end()
        }
    }

    impl<'de, T: Deserialize<'de>> Deserialize<'de> for Key<T> {
        fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
            struct KeyVisitor<T>(std::marker::PhantomData<T>);
            impl<'de, T: Deserialize<'de>> serde::de::Visitor<'de> for KeyVisitor<T> {
                type Value = Key<T>;
                fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                    f.write_str("a key: (frame, value) or (frame, value, timing)")
                }
                fn visit_seq<A: serde::de::SeqAccess<'de>>(
                    self,
                    mut seq: A,
                ) -> Result<Key<T>, A::Error> {
                    use serde::de::Error;
                    let frame = seq
                        .next_element_seed(Whole::<u32>::new("key frame", whole::range::KEY_FRAME))?
                        .ok_or_else(|| A::Error::invalid_length(0, &self))?;
                    let value = seq
                        .next_element()?
                        .ok_or_else(|| A::Error::invalid_length(1, &self))?;
                    let timing = seq.next_element()?.unwrap_or(Timing::Linear);
                    Ok(Key {
                        frame,
                        value,
                        timing,
                    })
                }
            }
            deserializer.deserialize_tuple(3, KeyVisitor(std::marker::PhantomData))
        }
    }

    fn keys<T>(keys: Vec<Key<T>>) -> Vec<schema::Key<T>> {
        keys.into_iter()
            .map(|k| schema::Key::new(k.frame, k.value, k.timing.upgrade()))
            .collect()
    }

    impl TrackRecord {
        fn upgrade(self) -> schema::TrackRecord {
            use schema::{Channel, KeyList, TrackRecord as Now};
            let keyed = Now::keyed;
            match self {
                TrackRecord::Translation {
                    shape,
                    path,
                    timing,
                    keys: k,
                    handles,
                } => schema::TrackRecord::Translation {
                    shape,
                    path,
                    timing,
                    keys: keys(k),
                    handles,
                    continuity: Vec::new(),
                },
                // Format 1 knew exactly these channels; its schema here is frozen history.
                TrackRecord::Rotation { shape, keys: k } => {
                    keyed(Channel::Rotation, shape, KeyList::Scalar(keys(k)))
                }
                TrackRecord::Scale { shape, keys: k } => {
                    keyed(Channel::Scale, shape, KeyList::Pair(keys(k)))
                }
                TrackRecord::Vertices { shape, keys: k } => {
                    keyed(Channel::Vertices, shape, KeyList::Quad(keys(k)))
                }
                TrackRecord::Fill { shape, keys: k } => {
                    keyed(Channel::Fill, shape, KeyList::Colour(keys(k)))
                }
            }
        }
    }

    impl SceneFile {
        /// The same document in format 2: every key keeps its timing and gets no stored handles
        /// (all `AutoClamped`, which only `Bezier` keys, none here, would use).
        pub fn upgrade(self) -> schema::SceneFile {
            schema::SceneFile {
                format: crate::schema::FORMAT,
                page_size: self.page_size,
                page_color: schema::PAGE_WHITE,
                fps: self.fps,
                frames: self.frames,
                shapes: self.shapes,
                tracks: self.tracks.into_iter().map(TrackRecord::upgrade).collect(),
                ik: self.ik,
                ..schema::SceneFile::default()
            }
        }
    }

    /// True when a document read with the format-2 types uses nothing format 1 lacks.
    pub(crate) fn holds_only_v1(doc: &schema::SceneFile) -> bool {
        fn plain<T>(keys: &[schema::Key<T>]) -> bool {
            keys.iter()
                .all(|k| k.handles.is_empty() && k.timing != TimingV2::Bezier)
        }
        // Onion-skin settings and path continuity arrived with format 2 as well.
        doc.onion == schema::OnionRecord::default()
            && !doc.has_clips()
            && doc.tracks.iter().all(|t| match t {
                schema::TrackRecord::Translation {
                    keys, continuity, ..
                } => plain(keys) && continuity.is_empty(),
                schema::TrackRecord::Keyed(k) => match &k.keys {
                    schema::KeyList::Scalar(keys) => plain(keys),
                    schema::KeyList::Pair(keys) => plain(keys),
                    schema::KeyList::Colour(keys) => plain(keys),
                    schema::KeyList::Quad(keys) => plain(keys),
                },
            })
    }
}
