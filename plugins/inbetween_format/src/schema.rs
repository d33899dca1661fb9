//! The serde types of a `*.inb.ron` document, format [`FORMAT`].
//!
//! Field order here is the order in the file, so it is part of the format: add fields at the end
//! of a struct, with `#[serde(default)]`, and bump [`FORMAT`] (with a migration in
//! [`crate::migrate`]) when a change is not backwards compatible.
//!
//! Every vector is a `[f32; N]` array, written as a RON tuple `(x, y)`; every colour is sRGBA
//! `(r, g, b, a)` in `0..=1`; every angle is radians. Keys are tuples too: `(frame, value)`,
//! `(frame, value, timing)` or, with graph handles, `(frame, value, timing, [handle, ...])`, one
//! per line.
//!
//! **Format 2** added the graph editor's curves: the timing `Bezier` and a key's graph handles,
//! each `(component, side, kind)` such as `(1, Right, Free(2.5, -0.4))`, written only for the
//! sides that are not `AutoClamped` (the default); `Auto` and `Vector` sides store no offsets
//! (they are derived from the neighbouring keys). A format-1 document reads as format 2 with no
//! handles and the same timings, so it plays exactly as before ([`crate::migrate`]).
//!
//! Every field of every record is known: a file with a field this schema does not have is refused
//! with the field, its place and the nearest known name (so a misspelt `trakcs:` is never silently
//! dropped and then saved as `tracks: []`), and the whole-number fields take only whole numbers
//! (`fps: 23.976` is refused by name, with its range).
//!
//! A document is *canonical* when its lists are in the order [`SceneFile::canonicalize`] puts them in (shapes by id, tracks by shape then channel, IK chains by root, effector, target);
//! `inbetween_scene::collect_scene` produces canonical documents, and a canonical document survives
//! spawn-then-collect and save-then-load unchanged.

pub use inbetween_curves::{
    CatmullRomParam, Continuity, CubicBezierTiming, PathKind, Side, SpeedKey, Timing,
};
use serde::{Deserialize, Serialize};

pub use crate::clips::*;
use crate::whole::{self, Whole};

/// The newest format number this build reads and writes, the number of every document in memory.
/// Files with a lower number are migrated on load, files with a higher one are refused
/// ([`crate::SceneError::TooNew`]). Format 3 added image parts (`ShapeRecord::images`); a file
/// is written with the lowest number that holds it ([`SceneFile::written_format`]), so documents
/// without image parts keep their format-2 bytes and a build from before image parts refuses a
/// document with them as newer, by name, instead of stumbling on an unknown field.
/// Format 4 added clips, events and mixes ([`crate::clips`]), written likewise only by documents
/// that use them.
pub const FORMAT: u32 = 4;

/// The format documents with image parts but one plain clip are written in.
pub const FORMAT_WITHOUT_CLIPS: u32 = 3;

/// The format documents without image parts or clips are written in.
pub const FORMAT_WITHOUT_IMAGES: u32 = 2;

/// The formats read with today's schema (each a superset of the one before).
pub const FORMATS_OF_THIS_SCHEMA: core::ops::RangeInclusive<u32> = FORMAT_WITHOUT_IMAGES..=FORMAT;

/// The frame rates a document may have: whole frames per second in `1..=240`, the range of
/// `inbetween_keyframes::KeyframeClock` (the runtime checks that the two agree at compile time).
pub const FPS_RANGE: core::ops::RangeInclusive<u32> = 1..=240;

/// A whole document: page, timing, shapes, keyframe tracks and IK chains.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(rename = "SceneFile", deny_unknown_fields)]
pub struct SceneFile {
    /// Format number; [`FORMAT`] for documents made by this build.
    #[serde(deserialize_with = "whole::format")]
    pub format: u32,
    /// Width and height of the page (the exported frame), world units.
    pub page_size: [f32; 2],
    /// The page's colour, sRGBA in `0..=1`: what the editor's page and an export's background
    /// show. Written only when it is not [`PAGE_WHITE`], so documents that never set it keep
    /// their bytes.
    #[serde(default = "page_white", skip_serializing_if = "is_page_white")]
    pub page_color: [f32; 4],
    /// Frames per second, a whole number in `1..=240` (the keyframe clock's range).
    #[serde(deserialize_with = "whole::fps")]
    pub fps: u32,
    /// Length of the animation in frames, `1..=`[`Limits::max_frames`](crate::Limits::max_frames):
    /// frames `0..frames` play.
    #[serde(deserialize_with = "whole::frames")]
    pub frames: u32,
    /// Every shape, in any order (canonical: by id).
    pub shapes: Vec<ShapeRecord>,
    /// Keyframe tracks, one per animated channel of a shape.
    #[serde(default)]
    pub tracks: Vec<TrackRecord>,
    /// IK chains.
    #[serde(default)]
    pub ik: Vec<IkRecord>,
    /// The editor's onion-skin settings (a game ignores them). Written only when they differ
    /// from [`OnionRecord::default`], so documents that never touched them keep their bytes.
    #[serde(default, skip_serializing_if = "OnionRecord::is_default")]
    pub onion: OnionRecord,
    /// The first clip's name, loop flag and events (its length and tracks are `frames` and
    /// `tracks`); written only when not `main`, looping, without events.
    #[serde(default, skip_serializing_if = "ClipHead::is_default")]
    pub clip: ClipHead,
    /// The clips after the first.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub clips: Vec<ClipRecord>,
    /// Default payloads per event name.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub events: Vec<EventRecord>,
    /// How long cross-fades between clips last.
    #[serde(default, skip_serializing_if = "MixTable::is_default")]
    pub mix: MixTable,
}

/// The page colour of a document that sets none: opaque white.
pub const PAGE_WHITE: [f32; 4] = [1.0, 1.0, 1.0, 1.0];

fn page_white() -> [f32; 4] {
    PAGE_WHITE
}

fn is_page_white(colour: &[f32; 4]) -> bool {
    *colour == PAGE_WHITE
}

impl Default for SceneFile {
    /// An empty 1280x720 page at 24 fps, 48 frames long.
    fn default() -> Self {
        SceneFile {
            format: FORMAT,
            page_size: [1280.0, 720.0],
            page_color: PAGE_WHITE,
            fps: 24,
            frames: 48,
            shapes: Vec::new(),
            tracks: Vec::new(),
            ik: Vec::new(),
            onion: OnionRecord::default(),
            clip: ClipHead::default(),
            clips: Vec::new(),
            events: Vec::new(),
            mix: MixTable::default(),
        }
    }
}

impl SceneFile {
    /// Sorts the lists into canonical order: shapes by id, tracks by (shape, channel), IK chains
    /// by (root, effector, target). Stable, so duplicates (which validation reports) keep their
    /// relative order.
    /// Also drops all-zero translation handles and all-default continuities (the same as none).
    pub fn canonicalize(&mut self) {
        let every_track = self
            .tracks
            .iter_mut()
            .chain(self.clips.iter_mut().flat_map(|c| c.tracks.iter_mut()));
        for track in every_track {
            if let TrackRecord::Translation {
                handles,
                continuity,
                ..
            } = track
            {
                if handles.iter().flatten().flatten().all(|&h| h == 0.0) {
                    handles.clear();
                }
                if continuity.iter().all(|c| *c == Continuity::default()) {
                    continuity.clear();
                }
            }
        }
        self.shapes.sort_by_key(|s| s.id);
        self.tracks.sort_by_key(|t| (t.shape(), t.channel()));
        for clip in &mut self.clips {
            clip.tracks.sort_by_key(|t| (t.shape(), t.channel()));
        }
        self.ik.sort_by_key(|c| (c.root, c.effector, c.target));
    }

    /// This document in canonical order (see [`SceneFile::canonicalize`]).
    pub fn canonical(mut self) -> Self {
        self.canonicalize();
        self
    }

    /// The shape with this id, if any (linear search).
    pub fn shape(&self, id: u64) -> Option<&ShapeRecord> {
        self.shapes.iter().find(|s| s.id == id)
    }
}

/// One shape: identity, place in the hierarchy, joint, transform, geometry and fill.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ShapeRecord {
    /// Stable id, unique in the document (`inbetween_shapes::ShapeId`).
    #[serde(deserialize_with = "whole::id")]
    pub id: u64,
    /// Display name (may be empty).
    pub name: String,
    /// The id of the parent shape; `None` for a top-level shape.
    #[serde(default, deserialize_with = "whole::parent")]
    pub parent: Option<u64>,
    /// How this shape moves relative to its parent under IK; `None` for a plain child (or a
    /// top-level shape).
    pub joint: Option<JointRecord>,
    /// Local transform (relative to the parent).
    pub transform: TransformRecord,
    /// Geometry in local space.
    pub geometry: Geometry,
    /// Fill colour, sRGBA in `0..=1`. On an image part, a tint: the image's colours times this
    /// (white draws the image as it is).
    pub fill: [f32; 4],
    /// The images of an image part (a textured quad), the first one shown; empty for a flat
    /// shape. Written only when not empty, so flat documents keep their bytes.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub images: Vec<ImageRecord>,
}

/// One image of an image part: the file, relative to the document's folder, and its content
/// hash, so a changed or replaced file is noticed.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, Eq, Hash)]
#[serde(deny_unknown_fields)]
pub struct ImageRecord {
    /// A name for the image (a mouth shape, "open", "closed"); the file's stem on import.
    pub name: String,
    /// The file, relative to the document's folder, with `/` between folders (the editor writes
    /// it so). It may climb out of the document's folder (`../art/head.png`, art kept beside
    /// the animation), but a game loads only what lies inside its assets folder and refuses the
    /// rest (`../../etc/passwd`, an absolute path) with a message naming it.
    pub path: String,
    /// The BLAKE3 hash of the file's bytes, 64 lower-case hex digits, or empty when unknown.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub hash: String,
    /// The part of the file that is this image, `(x, y, width, height)` in pixels from its top
    /// left: an image packed into an atlas (`inbetween export --format game`). `None`: the
    /// whole file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub region: Option<[u32; 4]>,
}

impl ImageRecord {
    /// Why `path` is not an image path, if it is not: empty, a backslash (folders are
    /// separated by `/`), a `#`, a control character, or no file name at its end. (Where it may
    /// point is the reader's call: a game refuses what lies outside its assets folder.)
    pub fn path_problem(path: &str) -> Option<&'static str> {
        if path.is_empty() {
            return Some("is empty");
        }
        if path.contains('\\') {
            return Some("must have / between folders, not \\");
        }
        if path.contains('#') {
            return Some("has a #, which a game's asset path reads as a label");
        }
        if path.chars().any(char::is_control) {
            return Some("has a control character");
        }
        let last = path.rsplit('/').next().unwrap_or_default();
        matches!(last, "" | "." | "..").then_some("names no file")
    }
}

impl SceneFile {
    /// The format number a file of this document says: 4 when it has clips, events or mixes
    /// ([`SceneFile::has_clips`]), else 3 when a shape has images, else 2.
    pub fn written_format(&self) -> u32 {
        if self.has_clips() {
            FORMAT
        } else if self.shapes.iter().any(|s| !s.images.is_empty()) {
            FORMAT_WITHOUT_CLIPS
        } else {
            FORMAT_WITHOUT_IMAGES
        }
    }
}

impl Default for ShapeRecord {
    /// A grey 100x100 square at the origin with id 0.
    fn default() -> Self {
        ShapeRecord {
            id: 0,
            name: String::new(),
            parent: None,
            joint: None,
            transform: TransformRecord::default(),
            geometry: Geometry::Quad {
                vertices: [[-50.0, -50.0], [50.0, -50.0], [50.0, 50.0], [-50.0, 50.0]],
            },
            fill: [0.8, 0.8, 0.8, 1.0],
            images: Vec::new(),
        }
    }
}

/// A 2D local transform.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TransformRecord {
    /// Position of the pivot in the parent's frame.
    pub translation: [f32; 2],
    /// Stacking order: the `z` of the translation (higher draws on top).
    pub z: f32,
    /// Rotation about the pivot, radians counter-clockwise (not wrapped: `2 pi` is a full turn).
    pub rotation: f32,
    /// Scale about the pivot; neither component may be zero (a zero scale makes the transform
    /// singular, and the editor refuses it too).
    pub scale: [f32; 2],
}

impl Default for TransformRecord {
    fn default() -> Self {
        TransformRecord {
            translation: [0.0, 0.0],
            z: 0.0,
            rotation: 0.0,
            scale: [1.0, 1.0],
        }
    }
}

/// Shape geometry in local space; mirrors `inbetween_shapes::Shape`.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum Geometry {
    /// A quadrilateral with four vertices in order around the outline.
    Quad {
        /// The corners.
        vertices: [[f32; 2]; 4],
    },
    /// An axis-aligned ellipse.
    Ellipse {
        /// Centre.
        center: [f32; 2],
        /// Half-width and half-height.
        radii: [f32; 2],
    },
}

/// A joint to the parent; mirrors `inbetween_ik::Joint`.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum JointRecord {
    /// Rotates about the shape's pivot.
    Revolute {
        /// `[min, max]` local rotation, radians in `[-pi, pi]` (`f32::consts::PI`), `min <= max`;
        /// `None` for a free joint.
        limits: Option<[f32; 2]>,
    },
    /// Slides along an axis of the parent's frame.
    Prismatic {
        /// Slide direction in the parent's frame: any length that can be normalised in `f32`
        /// (`(1e-45, 0)` cannot: its squared length is 0).
        axis: [f32; 2],
        /// `[min, max]` signed extension along the axis.
        limits: [f32; 2],
    },
}

/// The channel a track animates (shared with `inbetween_keyframes`, so both name channels alike).
pub use inbetween_curves::{Channel, ChannelInfo, ValueKind};

/// One keyframe track: the keys of one channel of one shape, sorted by frame (at most one key
/// per frame). Written with the channel's name as the variant: `Translation(...)` with its path
/// and timing, every other channel `Name(shape: 1, keys: [...])`. Spawned as the
/// `inbetween_keyframes` component of the channel (`TranslationTrack`, `RotationTrack`, ...).
#[derive(Clone, Debug, PartialEq)]
pub enum TrackRecord {
    /// The shape's translation (`[x, y]`; `z`, the stacking, is not animated), along a path,
    /// with a timing mode.
    Translation {
        /// The animated shape's id.
        shape: u64,
        /// How the path goes through the keys.
        path: PathKind,
        /// Whether key times, constant speed or a speed graph set the motion along the path.
        timing: TimingMode,
        /// The keys, sorted by frame.
        keys: Vec<Key<[f32; 2]>>,
        /// Bezier/Hermite handles of each key as `[in, out]` offsets from the key's position:
        /// empty (all zero), or one pair per key. Canonical: empty when every handle is zero.
        handles: Vec<[[f32; 2]; 2]>,
        /// How each key's two handles are tied when one moves (an editor's setting; sampling
        /// ignores it): empty (every key `Mirrored`, the default), or one per key. Canonical:
        /// empty when every key is `Mirrored`.
        continuity: Vec<Continuity>,
    },
    /// Any other registered channel: keyed values of the channel's [`ValueKind`].
    Keyed(KeyedRecord),
}

/// The keys of one registered channel of one shape (every channel but translation).
#[derive(Clone, Debug, PartialEq)]
pub struct KeyedRecord {
    /// The channel (its name is the record's variant in the file).
    pub channel: Channel,
    /// The animated shape's id.
    pub shape: u64,
    /// The keys, sorted by frame, of the channel's value kind.
    pub keys: KeyList,
}

/// Keys of one value kind ([`ValueKind`]).
#[derive(Clone, Debug, PartialEq)]
pub enum KeyList {
    /// One number per key.
    Scalar(Vec<Key<f32>>),
    /// `(x, y)` per key.
    Pair(Vec<Key<[f32; 2]>>),
    /// `(r, g, b, a)` per key.
    Colour(Vec<Key<[f32; 4]>>),
    /// Four points per key.
    Quad(Vec<Key<[[f32; 2]; 4]>>),
}

impl KeyList {
    /// No keys of `kind`.
    pub fn empty(kind: ValueKind) -> Self {
        match kind {
            ValueKind::Scalar => KeyList::Scalar(Vec::new()),
            ValueKind::Pair => KeyList::Pair(Vec::new()),
            ValueKind::Colour => KeyList::Colour(Vec::new()),
            ValueKind::Quad => KeyList::Quad(Vec::new()),
        }
    }

    /// The kind of value.
    pub fn kind(&self) -> ValueKind {
        match self {
            KeyList::Scalar(_) => ValueKind::Scalar,
            KeyList::Pair(_) => ValueKind::Pair,
            KeyList::Colour(_) => ValueKind::Colour,
            KeyList::Quad(_) => ValueKind::Quad,
        }
    }

    /// Number of keys.
    pub fn len(&self) -> usize {
        match self {
            KeyList::Scalar(k) => k.len(),
            KeyList::Pair(k) => k.len(),
            KeyList::Colour(k) => k.len(),
            KeyList::Quad(k) => k.len(),
        }
    }

    /// True with no keys.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Every key as `(frame, numbers, timing, handles)`, the value flattened.
    pub fn numbered(&self) -> Vec<(u32, Vec<f32>, Timing, &[HandleRecord])> {
        fn go<T>(
            keys: &[Key<T>],
            flat: impl Fn(&T) -> Vec<f32>,
        ) -> Vec<(u32, Vec<f32>, Timing, &[HandleRecord])> {
            keys.iter()
                .map(|k| (k.frame, flat(&k.value), k.timing, k.handles.as_slice()))
                .collect()
        }
        match self {
            KeyList::Scalar(k) => go(k, |v| vec![*v]),
            KeyList::Pair(k) => go(k, |v| v.to_vec()),
            KeyList::Colour(k) => go(k, |v| v.to_vec()),
            KeyList::Quad(k) => go(k, |v| v.as_flattened().to_vec()),
        }
    }
}

/// `Key<[f32; N]>`-shaped values as flat numbers: how the scene crate turns any channel's keys
/// into its track without knowing the channel.
pub trait KeyNumbers: Sized {
    /// The value from `numbers` (missing numbers are 0).
    fn from_numbers(numbers: &[f32]) -> Self;
}

impl KeyNumbers for f32 {
    fn from_numbers(numbers: &[f32]) -> Self {
        numbers.first().copied().unwrap_or(0.0)
    }
}

impl<const N: usize> KeyNumbers for [f32; N] {
    fn from_numbers(numbers: &[f32]) -> Self {
        std::array::from_fn(|i| numbers.get(i).copied().unwrap_or(0.0))
    }
}

impl KeyNumbers for [[f32; 2]; 4] {
    fn from_numbers(numbers: &[f32]) -> Self {
        std::array::from_fn(|i| <[f32; 2]>::from_numbers(numbers.get(2 * i..).unwrap_or(&[])))
    }
}

impl KeyList {
    /// Keys of `kind` from `(frame, numbers, timing, handles)`.
    pub fn from_numbered(
        kind: ValueKind,
        keys: impl IntoIterator<Item = (u32, Vec<f32>, Timing, Vec<HandleRecord>)>,
    ) -> Self {
        fn go<T: KeyNumbers>(
            keys: impl IntoIterator<Item = (u32, Vec<f32>, Timing, Vec<HandleRecord>)>,
        ) -> Vec<Key<T>> {
            keys.into_iter()
                .map(|(frame, v, timing, handles)| {
                    Key::new(frame, T::from_numbers(&v), timing).with_handles(handles)
                })
                .collect()
        }
        match kind {
            ValueKind::Scalar => KeyList::Scalar(go(keys)),
            ValueKind::Pair => KeyList::Pair(go(keys)),
            ValueKind::Colour => KeyList::Colour(go(keys)),
            ValueKind::Quad => KeyList::Quad(go(keys)),
        }
    }
}

impl TrackRecord {
    /// A keyed track of `channel` (every channel but translation).
    pub fn keyed(channel: Channel, shape: u64, keys: KeyList) -> Self {
        TrackRecord::Keyed(KeyedRecord {
            channel,
            shape,
            keys,
        })
    }

    /// The id of the animated shape.
    pub fn shape(&self) -> u64 {
        match self {
            TrackRecord::Translation { shape, .. } => *shape,
            TrackRecord::Keyed(k) => k.shape,
        }
    }

    /// Sets the id of the animated shape.
    pub fn set_shape(&mut self, id: u64) {
        match self {
            TrackRecord::Translation { shape, .. } => *shape = id,
            TrackRecord::Keyed(k) => k.shape = id,
        }
    }

    /// The animated channel.
    pub fn channel(&self) -> Channel {
        match self {
            TrackRecord::Translation { .. } => Channel::Translation,
            TrackRecord::Keyed(k) => k.channel,
        }
    }

    /// Number of keys.
    pub fn key_count(&self) -> usize {
        match self {
            TrackRecord::Translation { keys, .. } => keys.len(),
            TrackRecord::Keyed(k) => k.keys.len(),
        }
    }
}

/// A key: a whole frame number, a value, how the value leaves for the next key, and its graph
/// handles (the same fields as `inbetween_keyframes::Key`).
///
/// Written as a tuple, `(frame, value)` for a linear key with no stored handles,
/// `(frame, value, timing)` otherwise, and `(frame, value, timing, [handle, ...])` when it has
/// handles, one key per line: keys are most of a document, so they are kept short.
#[derive(Clone, Debug, PartialEq)]
pub struct Key<T> {
    /// Frame number at the document's frame rate.
    pub frame: u32,
    /// The channel's value at that frame.
    pub value: T,
    /// Timing of the segment to the next key (ignored on the last key).
    pub timing: Timing,
    /// The graph handle sides that are not `AutoClamped`, at most one per component and side
    /// (canonical: by component, then left before right). Format 2.
    pub handles: Vec<HandleRecord>,
}

/// One graph handle side of one value component of a key (format 2): the component's index
/// (`0` for a rotation; `x`, `y` for a translation or scale; `r, g, b, a` for a fill; vertex
/// `i / 2`'s x or y for vertices), the side, and how it is set.
///
/// Written `(component, side, kind)`, e.g. `(0, Left, Vector)` or `(1, Right, Free(2.5, -0.4))`.
#[derive(Serialize, Clone, Copy, Debug, PartialEq)]
pub struct HandleRecord(
    /// The value component.
    pub u32,
    /// Which side of the key.
    pub Side,
    /// Its kind (and offsets, for the stored kinds).
    pub HandleSpec,
);

impl<'de> Deserialize<'de> for HandleRecord {
    /// As the derived form, with the component read as a whole number (a fraction or a
    /// negative is refused naming the field, as the key frame is).
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct HandleVisitor;
        impl<'de> serde::de::Visitor<'de> for HandleVisitor {
            type Value = HandleRecord;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a graph handle: (component, side, kind)")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<HandleRecord, A::Error> {
                use serde::de::Error;
                let component = seq
                    .next_element_seed(Whole::<u32>::new(
                        "handle component",
                        whole::range::HANDLE_COMPONENT,
                    ))?
                    .ok_or_else(|| A::Error::invalid_length(0, &self))?;
                let side = seq
                    .next_element()?
                    .ok_or_else(|| A::Error::invalid_length(1, &self))?;
                let spec = seq
                    .next_element()?
                    .ok_or_else(|| A::Error::invalid_length(2, &self))?;
                Ok(HandleRecord(component, side, spec))
            }
        }
        deserializer.deserialize_tuple_struct("HandleRecord", 3, HandleVisitor)
    }
}

/// How a graph handle side is set (mirrors `inbetween_curves::HandleKind`; `AutoClamped`, the
/// default, is never written). Offsets are `(frames, value units)` from the key: a `Left` side's
/// frame offset is at most 0, a `Right` side's at least 0.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub enum HandleSpec {
    /// Smooth, derived from the neighbours (may overshoot).
    Auto,
    /// Points at the neighbouring key, derived.
    Vector,
    /// Stored, collinear with the other side.
    Aligned(f32, f32),
    /// Stored, independent.
    Free(f32, f32),
}

impl HandleSpec {
    /// The stored offsets `(dt, dv)`, for the kinds that store them.
    pub fn offsets(&self) -> Option<(f32, f32)> {
        match *self {
            HandleSpec::Aligned(dt, dv) | HandleSpec::Free(dt, dv) => Some((dt, dv)),
            HandleSpec::Auto | HandleSpec::Vector => None,
        }
    }
}

impl<T: Serialize> Serialize for Key<T> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeTuple;
        let linear = is_linear(&self.timing);
        let handles = !self.handles.is_empty();
        let len = if handles {
            4
        } else if linear {
            2
        } else {
            3
        };
        let mut tuple = serializer.serialize_tuple(len)?;
        tuple.serialize_element(&self.frame)?;
        tuple.serialize_element(&self.value)?;
        if len > 2 {
            tuple.serialize_element(&self.timing)?;
        }
        if handles {
            tuple.serialize_element(&self.handles)?;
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
                f.write_str(
                    "a key: (frame, value), (frame, value, timing) or (frame, value, timing, handles)",
                )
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
                let handles = seq.next_element()?.unwrap_or_default();
                Ok(Key {
                    frame,
                    value,
                    timing,
                    handles,
                })
            }
        }

        deserializer.deserialize_tuple(4, KeyVisitor(std::marker::PhantomData))
    }
}

impl<T> Key<T> {
    /// A key leaving with `timing`.
    pub fn new(frame: u32, value: T, timing: Timing) -> Self {
        Key {
            frame,
            value,
            timing,
            handles: Vec::new(),
        }
    }

    /// This key with graph handles.
    pub fn with_handles(mut self, handles: Vec<HandleRecord>) -> Self {
        self.handles = handles;
        self
    }

    /// A key leaving linearly.
    pub fn linear(frame: u32, value: T) -> Self {
        Key::new(frame, value, Timing::Linear)
    }
}

fn is_linear(timing: &Timing) -> bool {
    matches!(timing, Timing::Linear)
}

/// What sets the motion along a translation path (mirrors `inbetween_keyframes::TranslationTiming`).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub enum TimingMode {
    /// Each key is reached at its frame; the leaving key's timing shapes each segment.
    #[default]
    ByKeyTimes,
    /// Constant speed along the whole path, from the first key's frame to the last's.
    ConstantSpeed,
    /// A speed-time graph: times in frames, speeds in world units per frame (non-empty, times
    /// non-decreasing, speeds at least 0).
    SpeedGraph(Vec<SpeedKey>),
}

/// An IK chain (mirrors `inbetween_ik::IkChain`, with shape ids instead of entities).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct IkRecord {
    /// The first joint of the chain.
    #[serde(deserialize_with = "whole::root")]
    pub root: u64,
    /// The end effector, a descendant of `root` (not `root` itself: a chain has a joint).
    #[serde(deserialize_with = "whole::effector")]
    pub effector: u64,
    /// The shape whose position the effector reaches for (not inside the chain).
    #[serde(deserialize_with = "whole::target")]
    pub target: u64,
    /// Algorithm.
    pub solver: SolverRecord,
    /// Converged when the effector is this close to the target (world units, > 0).
    pub tolerance: f32,
    /// Iteration cap per frame, `1..=10000`.
    #[serde(deserialize_with = "whole::max_iterations")]
    pub max_iterations: u32,
    /// Whether the root keeps its position.
    pub pinned_root: bool,
}

/// IK algorithm (mirrors `inbetween_ik::IkSolver`).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SolverRecord {
    /// FABRIK.
    #[default]
    Fabrik,
    /// Jacobian transpose.
    JacobianTranspose,
    /// Damped least squares.
    DampedLeastSquares,
}

/// Most ghosts an onion skin shows on either side of the current frame.
pub const MAX_ONION_GHOSTS: u32 = 10;

/// The editor's onion skins: ghosts of the frames (or keys) around the current one, drawn under
/// it, tinted, fading with distance. Saved with the document so it reopens as it was left.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OnionRecord {
    /// Whether the ghosts are shown.
    pub enabled: bool,
    /// Ghosts before the current frame, `0..=`[`MAX_ONION_GHOSTS`].
    #[serde(deserialize_with = "whole::onion_before")]
    pub before: u32,
    /// Ghosts after the current frame, `0..=`[`MAX_ONION_GHOSTS`].
    #[serde(deserialize_with = "whole::onion_after")]
    pub after: u32,
    /// Frames between ghosts (every `step`-th frame), `1..=`[`MAX_ONION_GHOSTS`]; unused in
    /// keys-only mode.
    #[serde(deserialize_with = "whole::onion_step")]
    pub step: u32,
    /// Ghosts at the neighbouring keys of each shape's tracks instead of at frame offsets.
    pub keys_only: bool,
    /// Ghosts of the selected shapes only.
    pub selection_only: bool,
    /// Tint of the ghosts before the current frame, sRGBA in `0..=1`; its alpha is the opacity of
    /// the nearest ghost, and farther ones fade linearly.
    pub before_tint: [f32; 4],
    /// Tint of the ghosts after the current frame, as `before_tint`.
    pub after_tint: [f32; 4],
}

impl Default for OnionRecord {
    /// Off; one ghost each side, every frame, red-ish before and green-ish after.
    fn default() -> Self {
        OnionRecord {
            enabled: false,
            before: 1,
            after: 1,
            step: 1,
            keys_only: false,
            selection_only: false,
            before_tint: [0.9, 0.25, 0.2, 0.5],
            after_tint: [0.2, 0.75, 0.3, 0.5],
        }
    }
}

impl OnionRecord {
    /// True for the default settings (which files leave out).
    pub fn is_default(&self) -> bool {
        *self == OnionRecord::default()
    }
}
