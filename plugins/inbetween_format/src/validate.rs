//! The rules a parsed document must follow, checked all at once so that `inbetween check` can
//! list every problem. With the caps of [`Limits`] (the defaults in brackets):
//!
//! * **Sizes**: at most `max_shapes` shapes (100,000), `max_tracks` tracks (500,000),
//!   `max_ik_chains` chains (10,000), `max_keys_per_track` keys in a track or speed graph
//!   (100,000), `max_name_bytes` bytes in a name (1,024).
//! * **Header**: `page_size` positive; `page_color` components in `0..=1`; `fps` in [`FPS_RANGE`] (1 to 240); `frames` in
//!   `1..=max_frames` (10,000,000).
//! * **Numbers**: every float finite (no NaN, no infinity) and within `±max_abs` (1e9).
//! * **Shapes**: ids unique; a parent exists, no parent chain is a cycle (a shape that is its own
//!   parent included) or deeper than `max_depth` (256); neither scale component is zero (the
//!   editor's rule: a zero scale makes the transform singular); fill components in `0..=1`;
//!   revolute limits within `[-pi, pi]` with `min <= max`; prismatic limits with `min <= max` and an
//!   axis that normalises in `f32` (`(1e-45, 0)` does not: its squared length is 0).
//! * **Tracks**: the shape exists; one track per channel of a shape; keys sorted by frame (at
//!   most one per frame), each frame in `0..=max_frames`; timings usable as written (a `Steps`
//!   count in 1 to 10,000, finite parameters); fill keys in `0..=1` (every bad component named);
//!   a speed graph has keys, speeds at least 0 and times in order; handles none or one pair per key;
//!   graph handles (format 2) name a component the channel has, at most once per component and
//!   side, with finite offsets and a frame offset on their side (`Left` at most 0, `Right` at
//!   least 0).
//! * **Onion skins** (the editor's settings): `before` and `after` in `0..=10`, `step` in
//!   `1..=10`, both tints in `0..=1`.
//! * **IK chains**: root, effector and target exist; the effector is a descendant of the root and
//!   not the root itself; the target is outside the chain; `tolerance` positive;
//!   `max_iterations` in 1 to [`MAX_IK_ITERATIONS`] (10,000).
//!
//! Each problem names its place (the shape, the track and its key, speed key or handle by
//! index, the IK chain) and echoes the value as read (whole numbers in full, floats in their
//! shortest round-trip form).
//!
//! Linear in the size of the document (hash maps keyed by id, one walk per parent chain with
//! memoised depths), so hostile files fail fast.

use std::collections::{HashMap, HashSet};
use std::fmt;

/// Most iterations an IK chain may ask for per frame.
pub const MAX_IK_ITERATIONS: u32 = 10_000;

use inbetween_curves::timing::TimingError;
use thiserror::Error;

use crate::file::Limits;
use crate::schema::*;

/// The longest image path a document may hold, in bytes (a path longer than any file system's).
const MAX_PATH_BYTES: usize = 4096;

/// Where in the document a [`Problem`] is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Place {
    /// The document header (page size, fps, frames) or the document as a whole.
    Document,
    /// The shape with this id.
    Shape(u64),
    /// A track; `key` is the index of the key (in the file's order) when one key is at fault.
    Track {
        /// Index of the track in `tracks`.
        index: usize,
        /// The animated shape's id.
        shape: u64,
        /// The channel.
        channel: Channel,
        /// Index of the key, if the problem is one key (or one of its handles).
        key: Option<usize>,
        /// A speed key or a handle, if the problem is one.
        part: Option<TrackPart>,
    },
    /// The IK chain with this index in `ik`.
    Ik(usize),
    /// A clip (its name, length, events): 0 the first clip, `i` the clip `clips[i - 1]`.
    Clip(usize),
    /// The event default with this index in `events`.
    Event(usize),
    /// The mix table (its default, or the pair with this index in `mix.pairs`).
    Mix(Option<usize>),
}

/// A part of a track smaller than a key, for [`Place::Track`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TrackPart {
    /// The speed key with this index in the track's speed graph.
    SpeedKey(usize),
    /// The handle of [`Place::Track`]'s key: 0 the in-handle, 1 the out-handle.
    Handle(usize),
    /// The graph handle with this index in [`Place::Track`]'s key's `handles`.
    GraphHandle(usize),
}

impl fmt::Display for Place {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Place::Document => write!(f, "document"),
            Place::Shape(id) => write!(f, "shape {id}"),
            Place::Track {
                index,
                shape,
                channel,
                key,
                part,
            } => {
                write!(f, "track {index} ({channel:?} of shape {shape})")?;
                match (part, key) {
                    (Some(TrackPart::SpeedKey(i)), _) => write!(f, " speed key {i}"),
                    (Some(TrackPart::Handle(side)), Some(key)) => {
                        let which = if *side == 0 { "in" } else { "out" };
                        write!(f, " handle {side} ({which}) of key {key}")
                    }
                    (Some(TrackPart::Handle(side)), None) => write!(f, " handle {side}"),
                    (Some(TrackPart::GraphHandle(i)), Some(key)) => {
                        write!(f, " graph handle {i} of key {key}")
                    }
                    (Some(TrackPart::GraphHandle(i)), None) => write!(f, " graph handle {i}"),
                    (None, Some(key)) => write!(f, " key {key}"),
                    (None, None) => Ok(()),
                }
            }
            Place::Ik(index) => write!(f, "IK chain {index}"),
            Place::Clip(index) => write!(f, "clip {index}"),
            Place::Event(index) => write!(f, "event default {index}"),
            Place::Mix(None) => write!(f, "mix default"),
            Place::Mix(Some(index)) => write!(f, "mix {index}"),
        }
    }
}

/// A number as the file holds it, for messages: integers are shown in full (not rounded
/// through `f32`: `4294967295` stays `4294967295`), floats as the file writes them when
/// [`crate::parse`] found them there ([`Number::Written`]), else in their shortest round-trip form.
#[derive(Clone, Debug, PartialEq)]
pub enum Number {
    /// A float field.
    Float(f32),
    /// An integer field.
    Integer(u64),
    /// A float field and the text the file gives it (`1e10`, `4294967295`, `-100.0`).
    Written(f32, String),
}

impl Number {
    /// The float, for a float field.
    pub fn float(&self) -> Option<f32> {
        match *self {
            Number::Float(v) | Number::Written(v, _) => Some(v),
            Number::Integer(_) => None,
        }
    }
}

impl fmt::Display for Number {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            // Shortest round-trip digits; with an exponent when large or tiny (`1e30`, not
            // thirty-one digits).
            Number::Float(v) if v.is_finite() && v != 0.0 && !(1e-5..1e16).contains(&v.abs()) => {
                write!(f, "{v:e}")
            }
            Number::Float(v) => write!(f, "{v}"),
            Number::Integer(v) => write!(f, "{v}"),
            Number::Written(_, ref text) => f.write_str(text),
        }
    }
}

impl From<f32> for Number {
    fn from(v: f32) -> Self {
        Number::Float(v)
    }
}

impl From<u32> for Number {
    fn from(v: u32) -> Self {
        Number::Integer(v.into())
    }
}

/// What is wrong.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum ProblemKind {
    /// A number is NaN or infinite.
    #[error("{field} is not finite ({value})")]
    NotFinite {
        /// Which number.
        field: &'static str,
        /// Its value.
        value: f32,
    },
    /// A number is finite but not allowed (too large, negative, zero, min above max, ...).
    #[error("{field} = {value}: {rule}")]
    OutOfRange {
        /// Which number.
        field: &'static str,
        /// Its value, as in the file.
        value: Number,
        /// The rule it breaks.
        rule: String,
    },
    /// Colour components out of `0..=1` (NaN and infinities included), every one named.
    #[error("{field} has {}: each component must be in 0..=1", format_components(.bad))]
    Colour {
        /// `"fill"`.
        field: &'static str,
        /// The bad components: their name (`'r'`, `'g'`, `'b'`, `'a'`) and value.
        bad: Vec<(char, Number)>,
    },
    /// A prismatic axis with no direction: its length is zero (or underflows to zero) in `f32`.
    #[error(
        "prismatic axis = ({}, {}): gives no direction (its length is 0 in f32); use a non-zero axis such as (1.0, 0.0)",
        .axis[0],
        .axis[1]
    )]
    Axis {
        /// The axis as read.
        axis: [Number; 2],
    },
    /// An IK chain's root is its effector: the chain has no joint to move.
    #[error("root and effector are both shape {id}; the effector must be a descendant of the root")]
    RootIsEffector {
        /// The shape.
        id: u64,
    },
    /// Several shapes share an id.
    #[error("the id is used by {count} shapes")]
    DuplicateId {
        /// How many shapes use it.
        count: usize,
    },
    /// The parent id names no shape.
    #[error("parent {parent} does not exist")]
    MissingParent {
        /// The missing id.
        parent: u64,
    },
    /// Following parents from this shape comes back to it.
    #[error("its parent chain is a cycle: {}", format_ids(.members))]
    Cycle {
        /// The ids on the cycle, starting at this shape.
        members: Vec<u64>,
    },
    /// The shape is nested deeper than [`Limits::max_depth`] (reported once per chain, at the
    /// first shape past the limit).
    #[error("nested more than {limit} levels deep")]
    TooDeep {
        /// The limit.
        limit: usize,
    },
    /// A string is longer than allowed.
    #[error("{what} is {len} bytes long; the limit is {limit}")]
    TooLong {
        /// Which string.
        what: &'static str,
        /// Its length.
        len: usize,
        /// The limit.
        limit: usize,
    },
    /// A list is longer than allowed.
    #[error("{count} {what}; the limit is {limit}")]
    TooMany {
        /// What is counted.
        what: &'static str,
        /// How many there are.
        count: usize,
        /// The limit.
        limit: usize,
    },
    /// An image part's image record is unusable: its path or hash, or a part that is not a quad.
    #[error("image {path:?} {why}")]
    Image {
        /// The image's path as in the file.
        path: String,
        /// What is wrong with it.
        why: &'static str,
    },
    /// A key's timing is unusable for another reason than a non-finite parameter (those are
    /// [`ProblemKind::NotFinite`] with the field `"timing"`): a `Steps` count out of range.
    #[error("timing: {0}")]
    Timing(TimingError),
    /// A key's frame is not after the previous key's.
    #[error("frame {frame} is not after the previous key's frame {previous}")]
    UnsortedKey {
        /// This key's frame.
        frame: u32,
        /// The previous key's frame.
        previous: u32,
    },
    /// A speed graph has no keys, a negative speed or a time before the previous key's (the
    /// place names the speed key).
    #[error("{rule}")]
    SpeedGraph {
        /// Index of the speed key (0 for an empty graph).
        index: usize,
        /// The rule it breaks.
        rule: &'static str,
    },
    /// Two tracks animate the same channel of the same shape.
    #[error("another track already animates this channel")]
    DuplicateTrack,
    /// A shape referred to does not exist.
    #[error("{role} {id} does not exist")]
    MissingShape {
        /// What the reference is (`"shape"`, `"root"`, `"effector"`, `"target"`).
        role: &'static str,
        /// The missing id.
        id: u64,
    },
    /// Bezier/Hermite handles do not match the keys.
    #[error("{count} handle pairs for {keys} keys (want none or one per key)")]
    HandleCount {
        /// Number of handle pairs.
        count: usize,
        /// Number of keys.
        keys: usize,
    },
    /// Handle continuities do not match the keys.
    #[error("{count} continuities for {keys} keys (want none or one per key)")]
    ContinuityCount {
        /// Number of continuities.
        count: usize,
        /// Number of keys.
        keys: usize,
    },
    /// Two graph handles of one key name the same component and side.
    #[error("a second handle for component {component}, side {side:?}")]
    DuplicateHandle {
        /// The component.
        component: u32,
        /// The side.
        side: Side,
    },
    /// The keyframe crate refused the track when it was spawned.
    #[error("refused by the keyframe tracks: {reason}")]
    Rejected {
        /// Its reason.
        reason: String,
    },
    /// An IK chain's effector is not below its root.
    #[error("effector {effector} is not a descendant of root {root}")]
    NotDescendant {
        /// The root.
        root: u64,
        /// The effector.
        effector: u64,
    },
    /// A clip's or an event's name is unusable.
    #[error("{what} {name:?} {why}")]
    Name {
        /// `"clip name"`, `"event name"`.
        what: &'static str,
        /// The name as read.
        name: String,
        /// What is wrong with it.
        why: &'static str,
    },
    /// A mix names a clip the document does not have.
    #[error("{role} clip {name:?} does not exist")]
    MissingClip {
        /// `"from"` or `"to"`.
        role: &'static str,
        /// The name.
        name: String,
    },
    /// An IK chain's target is one of its own joints.
    #[error("target {target} is part of the chain")]
    TargetInChain {
        /// The target.
        target: u64,
    },
}

fn in_clip(clip: &Option<usize>) -> String {
    clip.map(|i| format!("clip {}, ", i + 1))
        .unwrap_or_default()
}

fn format_components(bad: &[(char, Number)]) -> String {
    let parts: Vec<String> = bad.iter().map(|(c, v)| format!("{c} = {v}")).collect();
    parts.join(", ")
}

fn format_ids(ids: &[u64]) -> String {
    let mut s = String::new();
    for id in ids.iter().take(16) {
        s.push_str(&id.to_string());
        s.push_str(" -> ");
    }
    if ids.len() > 16 {
        s.push_str("... -> ");
    }
    match ids.first() {
        Some(first) => s.push_str(&first.to_string()),
        None => s.push_str("(empty)"),
    }
    s
}

impl ProblemKind {
    /// The float values this problem echoes, for [`crate::parse`] to show as the file writes them.
    pub(crate) fn floats_mut(&mut self) -> Vec<&mut Number> {
        match self {
            ProblemKind::OutOfRange { value, .. } => vec![value],
            ProblemKind::Colour { bad, .. } => bad.iter_mut().map(|(_, v)| v).collect(),
            ProblemKind::Axis { axis } => axis.iter_mut().collect(),
            _ => Vec::new(),
        }
        .into_iter()
        .filter(|n| matches!(n, Number::Float(v) if v.is_finite()))
        .collect()
    }
}

/// One thing wrong with a document: where, and what.
#[derive(Clone, Debug, PartialEq, Error)]
#[error("{}{place}: {kind}", in_clip(.clip))]
pub struct Problem {
    /// Where.
    pub place: Place,
    /// The clip whose track it is, when it is one of `clips[i]`'s tracks (a [`Place::Track`]
    /// then indexes that clip's `tracks`); `None` for the first clip's and for the rest.
    pub clip: Option<usize>,
    /// What.
    pub kind: ProblemKind,
    /// Where in the text, `(line, column)`, when [`crate::parse`] could find it (a track or a
    /// key of one); not part of the message.
    pub at: Option<(usize, usize)>,
}

impl SceneFile {
    /// Checks every rule with [`Limits::DEFAULT`] and lists every problem found.
    pub fn validate(&self) -> Result<(), Vec<Problem>> {
        self.validate_with(&Limits::DEFAULT)
    }

    /// [`SceneFile::validate`] with other caps.
    pub fn validate_with(&self, limits: &Limits) -> Result<(), Vec<Problem>> {
        let mut v = Validator {
            limits,
            problems: Vec::new(),
        };
        v.document(self);
        if v.problems.is_empty() {
            Ok(())
        } else {
            Err(v.problems)
        }
    }
}

impl OnionRecord {
    /// Checks the onion-skin rules alone (an editor changing the settings uses the file's rules).
    pub fn validate(&self) -> Result<(), Vec<Problem>> {
        let mut v = Validator {
            limits: &Limits::DEFAULT,
            problems: Vec::new(),
        };
        v.onion(self);
        if v.problems.is_empty() {
            Ok(())
        } else {
            Err(v.problems)
        }
    }
}

/// The numbers of a key's value, for the finiteness checks.
trait KeyFloats {
    fn floats(&self) -> &[f32];
}

impl KeyFloats for f32 {
    fn floats(&self) -> &[f32] {
        std::slice::from_ref(self)
    }
}

impl<const N: usize> KeyFloats for [f32; N] {
    fn floats(&self) -> &[f32] {
        self
    }
}

impl KeyFloats for [[f32; 2]; 4] {
    fn floats(&self) -> &[f32] {
        self.as_flattened()
    }
}

/// Tracks from which [`content_problems`] uses two threads.
const PARALLEL_TRACKS: usize = 1024;

/// The problems inside each track (not the references between tracks and shapes), with the
/// track's index, in track order.
fn content_problems(limits: &Limits, tracks: &[TrackRecord]) -> Vec<(usize, Problem)> {
    let check = |first: usize, tracks: &[TrackRecord]| {
        let mut out = Vec::new();
        let mut v = Validator {
            limits,
            problems: Vec::new(),
        };
        for (i, track) in tracks.iter().enumerate() {
            v.track_content(first + i, track);
            out.extend(v.problems.drain(..).map(|p| (first + i, p)));
        }
        out
    };
    if tracks.len() < PARALLEL_TRACKS {
        return check(0, tracks);
    }
    let (a, b) = tracks.split_at(tracks.len() / 2);
    let (mut out, rest) = crate::parallel::join(|| check(0, a), || check(a.len(), b));
    out.extend(rest);
    out
}

/// The float parameters of a timing (for the magnitude cap; finiteness is [`Timing::check`]'s).
fn timing_floats(timing: &Timing) -> Vec<f32> {
    use inbetween_curves::prelude::EaseFunction;
    match *timing {
        Timing::CubicBezier(c) => [c.x1, c.y1, c.x2, c.y2]
            .into_iter()
            .filter(|v| v.is_finite())
            .collect(),
        Timing::Ease(EaseFunction::Elastic(omega)) if omega.is_finite() => vec![omega],
        _ => Vec::new(),
    }
}

/// Whether `glam`'s `Vec2::try_normalize` gives a direction for `axis` (as the IK solver
/// normalises it): the reciprocal of its `f32` length is finite and positive.
fn normalises([x, y]: [f32; 2]) -> bool {
    let recip = 1.0 / (x * x + y * y).sqrt();
    recip.is_finite() && recip > 0.0
}

struct Validator<'a> {
    limits: &'a Limits,
    problems: Vec<Problem>,
}

const UNSET: u32 = u32::MAX;
const VISITING: u32 = u32::MAX - 1;
const BROKEN: u32 = u32::MAX - 2;

impl Validator<'_> {
    fn push(&mut self, place: Place, kind: ProblemKind) {
        self.problems.push(Problem {
            place,
            clip: None,
            kind,
            at: None,
        });
    }

    fn out_of_range(
        &mut self,
        place: Place,
        field: &'static str,
        value: impl Into<Number>,
        rule: impl Into<String>,
    ) {
        self.push(
            place,
            ProblemKind::OutOfRange {
                field,
                value: value.into(),
                rule: rule.into(),
            },
        );
    }

    fn num(&mut self, place: &Place, field: &'static str, value: f32) {
        if !value.is_finite() {
            self.push(*place, ProblemKind::NotFinite { field, value });
        } else if value.abs() > self.limits.max_abs {
            let rule = format!(
                "beyond the largest magnitude allowed ({:e})",
                self.limits.max_abs
            );
            self.out_of_range(*place, field, value, rule);
        }
    }

    /// Each component in `0..=1`; one problem naming every bad one.
    fn colour(&mut self, place: Place, field: &'static str, colour: &[f32; 4]) {
        let bad: Vec<(char, Number)> = ['r', 'g', 'b', 'a']
            .into_iter()
            .zip(colour.iter().copied())
            .filter(|&(_, c)| !(0.0..=1.0).contains(&c))
            .map(|(name, c)| (name, Number::Float(c)))
            .collect();
        if !bad.is_empty() {
            self.push(place, ProblemKind::Colour { field, bad });
        }
    }

    /// Every finite component of every key in `lo..=hi` (non-finite ones are already refused).
    fn in_range(
        &mut self,
        place: &Place,
        keys: &KeyList,
        [lo, hi]: [f32; 2],
        key_place: &dyn Fn(usize, Option<TrackPart>) -> Place,
    ) {
        let _ = place;
        for (k, (_, numbers, _, _)) in keys.numbered().into_iter().enumerate() {
            for v in numbers {
                if v.is_finite() && !(lo..=hi).contains(&v) {
                    self.out_of_range(
                        key_place(k, None),
                        "value",
                        v,
                        format!("must be in {lo}..={hi}"),
                    );
                }
            }
        }
    }

    fn nums(&mut self, place: &Place, field: &'static str, values: &[f32]) {
        for &v in values {
            self.num(place, field, v);
        }
    }

    fn count(&mut self, place: Place, what: &'static str, count: usize, limit: usize) -> bool {
        if count > limit {
            self.push(place, ProblemKind::TooMany { what, count, limit });
            false
        } else {
            true
        }
    }

    fn document(&mut self, doc: &SceneFile) {
        let d = Place::Document;
        self.nums(&d, "page_size", &doc.page_size);
        self.nums(&d, "page_color", &doc.page_color);
        if doc.page_color.iter().all(|c| c.is_finite()) {
            self.colour(d, "page_color", &doc.page_color);
        }
        for (i, &v) in doc.page_size.iter().enumerate() {
            if v.is_finite() && v <= 0.0 {
                let field = if i == 0 { "page width" } else { "page height" };
                self.out_of_range(d, field, v, "must be positive");
            }
        }
        if !FPS_RANGE.contains(&doc.fps) {
            let rule = crate::whole::rule(&format!("{} to {}", FPS_RANGE.start(), FPS_RANGE.end()));
            self.out_of_range(d, "fps", doc.fps, rule);
        }
        if !(1..=self.limits.max_frames).contains(&doc.frames) {
            let rule = crate::whole::rule(&format!("1 to {}", self.limits.max_frames));
            self.out_of_range(d, "frames", doc.frames, rule);
        }
        let shapes_ok = self.count(d, "shapes", doc.shapes.len(), self.limits.max_shapes);
        let tracks_ok = self.count(d, "tracks", doc.tracks.len(), self.limits.max_tracks);
        let ik_ok = self.count(d, "IK chains", doc.ik.len(), self.limits.max_ik_chains);
        if !(shapes_ok && tracks_ok && ik_ok) {
            // Don't spend time on the contents of an oversized document.
            return;
        }

        // Ids: first occurrence wins for lookups; duplicates are reported once per id.
        let mut index: HashMap<u64, usize> = HashMap::with_capacity(doc.shapes.len());
        let mut dup_counts: HashMap<u64, usize> = HashMap::new();
        for (i, s) in doc.shapes.iter().enumerate() {
            if index.insert(s.id, i).is_some() {
                *dup_counts.entry(s.id).or_insert(1) += 1;
            }
            // Keep the first index.
            if let Some(first) = index.get_mut(&s.id) {
                *first = (*first).min(i);
            }
        }
        let mut dups: Vec<_> = dup_counts.into_iter().collect();
        dups.sort_unstable();
        for (id, count) in dups {
            self.push(Place::Shape(id), ProblemKind::DuplicateId { count });
        }

        for s in &doc.shapes {
            self.shape(s);
        }
        let parents = self.hierarchy(doc, &index);
        self.tracks(&doc.tracks, &index);
        self.ik(doc, &index, &parents);
        self.onion(&doc.onion);
        self.clips(doc, &index);
    }

    /// The clips: names (not empty, unique), lengths, tracks and events; the event defaults;
    /// the mix table (finite, not negative, naming clips that exist).
    fn clips(&mut self, doc: &SceneFile, index: &HashMap<u64, usize>) {
        let views = doc.clip_views();
        let total: usize = doc.clips.iter().map(|c| c.tracks.len()).sum();
        if !self.count(
            Place::Document,
            "clips",
            doc.clips.len(),
            self.limits.max_tracks,
        ) || !self.count(
            Place::Document,
            "clip tracks",
            total,
            self.limits.max_tracks,
        ) {
            return;
        }
        let mut names = HashSet::with_capacity(views.len());
        for (i, clip) in views.iter().enumerate() {
            let place = Place::Clip(i);
            self.name(place, "clip name", clip.name);
            if !names.insert(clip.name) {
                self.name_problem(place, "clip name", clip.name, "is used by another clip");
            }
            if i > 0 && !(1..=self.limits.max_frames).contains(&clip.frames) {
                let rule = crate::whole::rule(&format!("1 to {}", self.limits.max_frames));
                self.out_of_range(place, "frames", clip.frames, rule);
            }
            for event in clip.events {
                self.event(place, event);
            }
        }
        for (i, clip) in doc.clips.iter().enumerate() {
            let first = self.problems.len();
            self.tracks(&clip.tracks, index);
            for p in &mut self.problems[first..] {
                p.clip = Some(i);
            }
        }
        let mut defaults = HashSet::with_capacity(doc.events.len());
        for (i, event) in doc.events.iter().enumerate() {
            let place = Place::Event(i);
            self.name(place, "event name", &event.name);
            if !defaults.insert(event.name.as_str()) {
                self.name_problem(place, "event name", &event.name, "has a second default");
            }
            self.num(&place, "float", event.float);
            self.string(place, "string", &event.string);
        }
        self.seconds(Place::Mix(None), doc.mix.default);
        let mut pairs = HashSet::with_capacity(doc.mix.pairs.len());
        for (i, mix) in doc.mix.pairs.iter().enumerate() {
            let place = Place::Mix(Some(i));
            self.seconds(place, mix.seconds);
            for (role, name) in [("from", &mix.from), ("to", &mix.to)] {
                if !names.contains(name.as_str()) {
                    let name = name.clone();
                    self.push(place, ProblemKind::MissingClip { role, name });
                }
            }
            if !pairs.insert((mix.from.as_str(), mix.to.as_str())) {
                let why = "has a second mix to the same clip";
                self.name_problem(place, "from clip", &mix.from, why);
            }
        }
    }

    fn name_problem(&mut self, place: Place, what: &'static str, name: &str, why: &'static str) {
        let name = name.to_owned();
        self.push(place, ProblemKind::Name { what, name, why });
    }

    /// A clip's or an event's name: not empty, not too long, no control characters.
    fn name(&mut self, place: Place, what: &'static str, name: &str) {
        if name.len() > MAX_NAME_BYTES && !name.trim().is_empty() {
            let (len, limit) = (name.len(), MAX_NAME_BYTES);
            self.push(place, ProblemKind::TooLong { what, len, limit });
        } else if let Some(why) = name_problem(name) {
            self.name_problem(place, what, name, why);
        }
    }

    fn string(&mut self, place: Place, what: &'static str, text: &str) {
        if text.len() > MAX_EVENT_STRING_BYTES {
            let (len, limit) = (text.len(), MAX_EVENT_STRING_BYTES);
            self.push(place, ProblemKind::TooLong { what, len, limit });
        }
    }

    /// An event key: its name and payload.
    fn event(&mut self, place: Place, event: &EventKey) {
        self.name(place, "event name", &event.name);
        if let Some(x) = event.float {
            self.num(&place, "event float", x);
        }
        if let Some(text) = &event.string {
            self.string(place, "event string", text);
        }
        if event.frame > self.limits.max_frames {
            let rule = crate::whole::rule(&format!("0 to {}", self.limits.max_frames));
            self.out_of_range(place, "event frame", event.frame, rule);
        }
    }

    /// A mix's length: finite and not negative.
    fn seconds(&mut self, place: Place, seconds: f32) {
        self.num(&place, "mix seconds", seconds);
        if seconds.is_finite() && seconds < 0.0 {
            self.out_of_range(place, "mix seconds", seconds, "must not be negative");
        }
    }

    /// The onion-skin settings: ghost counts in `0..=10`, a step in `1..=10`, tints in `0..=1`.
    fn onion(&mut self, onion: &OnionRecord) {
        let d = Place::Document;
        let ghosts = 0..=MAX_ONION_GHOSTS;
        for (field, value) in [("onion before", onion.before), ("onion after", onion.after)] {
            if !ghosts.contains(&value) {
                let rule = crate::whole::rule(crate::whole::range::ONION_GHOSTS);
                self.out_of_range(d, field, value, rule);
            }
        }
        if !(1..=MAX_ONION_GHOSTS).contains(&onion.step) {
            let rule = crate::whole::rule(crate::whole::range::ONION_STEP);
            self.out_of_range(d, "onion step", onion.step, rule);
        }
        self.colour(d, "onion before_tint", &onion.before_tint);
        self.colour(d, "onion after_tint", &onion.after_tint);
    }

    fn shape(&mut self, s: &ShapeRecord) {
        let p = Place::Shape(s.id);
        if s.name.len() > self.limits.max_name_bytes {
            self.push(
                p,
                ProblemKind::TooLong {
                    what: "name",
                    len: s.name.len(),
                    limit: self.limits.max_name_bytes,
                },
            );
        }
        let t = &s.transform;
        self.nums(&p, "translation", &t.translation);
        self.num(&p, "z", t.z);
        self.num(&p, "rotation", t.rotation);
        self.nums(&p, "scale", &t.scale);
        for &c in &t.scale {
            // The editor's rule (`transform_is_valid`): -0.0 is zero too.
            if c == 0.0 {
                self.out_of_range(
                    p,
                    "scale",
                    c,
                    "must not be zero (a zero scale makes the transform singular)",
                );
            }
        }
        match &s.geometry {
            Geometry::Quad { vertices } => {
                for v in vertices {
                    self.nums(&p, "vertex", v);
                }
            }
            Geometry::Ellipse { center, radii } => {
                self.nums(&p, "ellipse center", center);
                self.nums(&p, "ellipse radii", radii);
            }
        }
        self.colour(p, "fill", &s.fill);
        for image in &s.images {
            self.image(p, image, &s.geometry);
        }
        if let Some(joint) = &s.joint {
            self.joint(&p, joint);
        }
    }

    /// An image record: a document-relative path, a BLAKE3 hex hash or none, on a quad.
    fn image(&mut self, p: Place, image: &ImageRecord, geometry: &Geometry) {
        let bad = |why| ProblemKind::Image {
            path: image.path.clone(),
            why,
        };
        if image.name.len() > self.limits.max_name_bytes || image.path.len() > MAX_PATH_BYTES {
            self.push(p, bad("has a name or path too long"));
        } else if let Some(why) = ImageRecord::path_problem(&image.path) {
            self.push(p, bad(why));
        }
        let hex = |c: char| c.is_ascii_digit() || ('a'..='f').contains(&c);
        if !image.hash.is_empty() && (image.hash.len() != 64 || !image.hash.chars().all(hex)) {
            self.push(
                p,
                bad("has a hash that is not 64 lower-case hex digits (BLAKE3)"),
            );
        }
        if image.region.is_some_and(|[x, y, w, h]| {
            w == 0 || h == 0 || x.checked_add(w).is_none() || y.checked_add(h).is_none()
        }) {
            self.push(p, bad("has an empty region, or one past 4294967295"));
        }
        if !matches!(geometry, Geometry::Quad { .. }) {
            self.push(
                p,
                bad("is on a shape that is not a quad (an image part is a quad)"),
            );
        }
    }

    fn limits_pair(&mut self, p: &Place, field: &'static str, [lo, hi]: [f32; 2]) {
        self.nums(p, field, &[lo, hi]);
        if lo.is_finite() && hi.is_finite() && lo > hi {
            let rule = format!("the minimum is above the maximum ({})", Number::Float(hi));
            self.out_of_range(*p, field, lo, rule);
        }
    }

    fn joint(&mut self, p: &Place, joint: &JointRecord) {
        match joint {
            JointRecord::Revolute { limits } => {
                if let Some(limits) = limits {
                    self.limits_pair(p, "revolute limits", *limits);
                    for &v in limits {
                        // The editor's field goes to 180 degrees, which is `PI` in f32.
                        if v.is_finite() && v.abs() > std::f32::consts::PI {
                            self.out_of_range(
                                *p,
                                "revolute limits",
                                v,
                                "must be within [-pi, pi] radians (-3.1415927 to 3.1415927)",
                            );
                        }
                    }
                }
            }
            JointRecord::Prismatic { axis, limits } => {
                self.nums(p, "prismatic axis", axis);
                if axis.iter().all(|a| a.is_finite()) && !normalises(*axis) {
                    self.push(
                        *p,
                        ProblemKind::Axis {
                            axis: axis.map(Number::Float),
                        },
                    );
                }
                self.limits_pair(p, "prismatic limits", *limits);
            }
        }
    }

    /// Parents, cycles and depth. Returns each shape's parent index (`None` for top-level
    /// shapes, missing parents and shapes on or above a cycle).
    fn hierarchy(&mut self, doc: &SceneFile, index: &HashMap<u64, usize>) -> Vec<Option<usize>> {
        let n = doc.shapes.len();
        let mut parent: Vec<Option<usize>> = Vec::with_capacity(n);
        for s in &doc.shapes {
            parent.push(match s.parent {
                None => None,
                Some(pid) => match index.get(&pid) {
                    Some(&i) => Some(i),
                    None => {
                        self.push(
                            Place::Shape(s.id),
                            ProblemKind::MissingParent { parent: pid },
                        );
                        None
                    }
                },
            });
        }
        let mut depth = vec![UNSET; n];
        let mut path: Vec<usize> = Vec::new();
        for start in 0..n {
            if depth[start] != UNSET {
                continue;
            }
            path.clear();
            let mut cur = start;
            // The depth of the last node on `path`, or BROKEN.
            let last_depth = loop {
                match depth[cur] {
                    UNSET => {
                        depth[cur] = VISITING;
                        path.push(cur);
                        match parent[cur] {
                            None => break 0,
                            Some(p) => cur = p,
                        }
                    }
                    VISITING => {
                        let at = path.iter().position(|&i| i == cur).unwrap_or(0);
                        let members: Vec<u64> =
                            path[at..].iter().map(|&i| doc.shapes[i].id).collect();
                        let first = members.iter().copied().min().unwrap_or(0);
                        let rot = members.iter().position(|&m| m == first).unwrap_or(0);
                        let mut members = members;
                        members.rotate_left(rot);
                        self.push(Place::Shape(first), ProblemKind::Cycle { members });
                        break BROKEN;
                    }
                    BROKEN => break BROKEN,
                    d => break d + 1,
                }
            };
            if last_depth == BROKEN {
                for &i in &path {
                    depth[i] = BROKEN;
                }
                continue;
            }
            let mut d = last_depth;
            for &i in path.iter().rev() {
                depth[i] = d;
                if d as usize == self.limits.max_depth + 1 {
                    self.push(
                        Place::Shape(doc.shapes[i].id),
                        ProblemKind::TooDeep {
                            limit: self.limits.max_depth,
                        },
                    );
                }
                d = d.saturating_add(1).min(BROKEN - 1);
            }
        }
        for (i, p) in parent.iter_mut().enumerate() {
            if depth[i] == BROKEN {
                *p = None;
            }
        }
        parent
    }

    /// The keys of a track; `values` checks their values as plain numbers (fill keys are
    /// checked as colours instead).
    fn keys<T: KeyFloats>(&mut self, place: &Place, keys: &[Key<T>], values: bool) {
        if !self.count(*place, "keys", keys.len(), self.limits.max_keys_per_track) {
            return;
        }
        let mut previous: Option<u32> = None;
        // Keys mostly repeat a timing; an ease is checked by sampling it, so check each one once.
        let mut finite_timing = Timing::Linear;
        for (k, key) in keys.iter().enumerate() {
            let at = match *place {
                Place::Track {
                    index,
                    shape,
                    channel,
                    ..
                } => Place::Track {
                    index,
                    shape,
                    channel,
                    key: Some(k),
                    part: None,
                },
                other => other,
            };
            if values {
                self.nums(&at, "value", key.value.floats());
            }
            if key.frame > self.limits.max_frames {
                let rule = crate::whole::rule(&format!("0 to {}", self.limits.max_frames));
                self.out_of_range(at, "key frame", key.frame, rule);
            }
            if key.timing != finite_timing {
                self.nums(&at, "timing", &timing_floats(&key.timing));
                match key.timing.check() {
                    Ok(()) => finite_timing = key.timing,
                    Err(TimingError::NotFinite) => self.push(
                        at,
                        ProblemKind::NotFinite {
                            field: "timing",
                            value: f32::NAN,
                        },
                    ),
                    Err(error) => self.push(at, ProblemKind::Timing(error)),
                }
            }
            if !key.handles.is_empty() {
                self.graph_handles(&at, key.value.floats().len(), &key.handles);
            }
            if let Some(prev) = previous
                && key.frame <= prev
            {
                self.push(
                    at,
                    ProblemKind::UnsortedKey {
                        frame: key.frame,
                        previous: prev,
                    },
                );
            }
            previous = Some(key.frame);
        }
    }

    /// A key's graph handles (format 2); `components` is how many the channel's value has.
    fn graph_handles(&mut self, at: &Place, components: usize, handles: &[HandleRecord]) {
        for (j, &HandleRecord(component, side, spec)) in handles.iter().enumerate() {
            let place = match *at {
                Place::Track {
                    index,
                    shape,
                    channel,
                    key,
                    ..
                } => Place::Track {
                    index,
                    shape,
                    channel,
                    key,
                    part: Some(TrackPart::GraphHandle(j)),
                },
                other => other,
            };
            if component as usize >= components {
                let rule = format!("a component from 0 to {}", components.saturating_sub(1));
                self.out_of_range(place, "handle component", component, rule);
            }
            if handles[..j].iter().any(|h| h.0 == component && h.1 == side) {
                self.push(place, ProblemKind::DuplicateHandle { component, side });
            }
            if let Some((dt, dv)) = spec.offsets() {
                self.nums(&place, "handle offset", &[dt, dv]);
                let wrong_side = match side {
                    Side::Left => dt > 0.0,
                    Side::Right => dt < 0.0,
                };
                if wrong_side {
                    let rule = match side {
                        Side::Left => "a left handle's frame offset is at most 0",
                        Side::Right => "a right handle's frame offset is at least 0",
                    };
                    self.out_of_range(place, "handle frame offset", dt, rule.to_owned());
                }
            }
        }
    }

    fn speed_graph(&mut self, place: &Place, keys: &[SpeedKey]) {
        if !self.count(
            *place,
            "speed keys",
            keys.len(),
            self.limits.max_keys_per_track,
        ) {
            return;
        }
        if keys.is_empty() {
            self.push(
                *place,
                ProblemKind::SpeedGraph {
                    index: 0,
                    rule: "a speed graph needs at least one key",
                },
            );
        }
        for (i, k) in keys.iter().enumerate() {
            let place = &match *place {
                Place::Track {
                    index,
                    shape,
                    channel,
                    ..
                } => Place::Track {
                    index,
                    shape,
                    channel,
                    key: None,
                    part: Some(TrackPart::SpeedKey(i)),
                },
                other => other,
            };
            self.num(place, "time", k.time);
            self.num(place, "speed", k.speed);
            if k.speed < 0.0 {
                self.push(
                    *place,
                    ProblemKind::SpeedGraph {
                        index: i,
                        rule: "the speed is negative",
                    },
                );
            }
            if i > 0 && k.time < keys[i - 1].time {
                self.push(
                    *place,
                    ProblemKind::SpeedGraph {
                        index: i,
                        rule: "the time is before the previous key's",
                    },
                );
            }
        }
    }

    fn tracks(&mut self, tracks: &[TrackRecord], index: &HashMap<u64, usize>) {
        // What a track holds is checked on two threads for long documents (keys are most of
        // the work); the problems are then listed in track order as one pass would.
        let mut content = content_problems(self.limits, tracks).into_iter().peekable();
        let mut seen: HashMap<(u64, Channel), usize> = HashMap::with_capacity(tracks.len());
        for (i, track) in tracks.iter().enumerate() {
            let (shape, channel) = (track.shape(), track.channel());
            let place = Place::Track {
                index: i,
                shape,
                channel,
                key: None,
                part: None,
            };
            if !index.contains_key(&shape) {
                self.push(
                    place,
                    ProblemKind::MissingShape {
                        role: "shape",
                        id: shape,
                    },
                );
            }
            if seen.insert((shape, channel), i).is_some() {
                self.push(place, ProblemKind::DuplicateTrack);
            }
            while let Some((_, problem)) = content.next_if(|(t, _)| *t == i) {
                self.problems.push(problem);
            }
        }
    }

    /// The keys, path, timing and handles of track `i`.
    fn track_content(&mut self, i: usize, track: &TrackRecord) {
        let (shape, channel) = (track.shape(), track.channel());
        let place = Place::Track {
            index: i,
            shape,
            channel,
            key: None,
            part: None,
        };
        let key_place = |k: usize, part: Option<TrackPart>| Place::Track {
            index: i,
            shape,
            channel,
            key: Some(k),
            part,
        };
        match track {
            TrackRecord::Translation {
                path,
                timing,
                keys,
                handles,
                continuity,
                ..
            } => {
                self.keys(&place, keys, true);
                if !continuity.is_empty() && continuity.len() != keys.len() {
                    self.push(
                        place,
                        ProblemKind::ContinuityCount {
                            count: continuity.len(),
                            keys: keys.len(),
                        },
                    );
                }
                if let PathKind::Cardinal { tension } = path {
                    self.num(&place, "tension", *tension);
                }
                if let TimingMode::SpeedGraph(speed) = timing {
                    self.speed_graph(&place, speed);
                }
                if !handles.is_empty() && handles.len() != keys.len() {
                    self.push(
                        place,
                        ProblemKind::HandleCount {
                            count: handles.len(),
                            keys: keys.len(),
                        },
                    );
                }
                for (k, pair) in handles.iter().enumerate() {
                    for (side, h) in pair.iter().enumerate() {
                        self.nums(&key_place(k, Some(TrackPart::Handle(side))), "handle", h);
                    }
                }
            }
            TrackRecord::Keyed(KeyedRecord { channel, keys, .. }) => {
                // A channel the file names is registered (the reader refuses others).
                let range = inbetween_curves::channel::info(*channel).and_then(|c| c.range);
                match keys {
                    KeyList::Scalar(k) => self.keys(&place, k, true),
                    KeyList::Pair(k) => self.keys(&place, k, true),
                    KeyList::Quad(k) => self.keys(&place, k, true),
                    KeyList::Colour(k) => {
                        self.keys(&place, k, false);
                        for (i, key) in k.iter().enumerate() {
                            self.colour(key_place(i, None), "fill", &key.value);
                        }
                    }
                }
                if let (Some(range), false) = (range, matches!(keys, KeyList::Colour(_))) {
                    self.in_range(&place, keys, range, &key_place);
                }
            }
        }
    }

    fn ik(&mut self, doc: &SceneFile, index: &HashMap<u64, usize>, parents: &[Option<usize>]) {
        for (i, chain) in doc.ik.iter().enumerate() {
            let place = Place::Ik(i);
            let mut found = [None; 3];
            for (slot, (role, id)) in [
                ("root", chain.root),
                ("effector", chain.effector),
                ("target", chain.target),
            ]
            .into_iter()
            .enumerate()
            {
                found[slot] = index.get(&id).copied();
                if found[slot].is_none() {
                    self.push(place, ProblemKind::MissingShape { role, id });
                }
            }
            self.num(&place, "tolerance", chain.tolerance);
            if chain.tolerance.is_finite() && chain.tolerance <= 0.0 {
                self.out_of_range(place, "tolerance", chain.tolerance, "must be positive");
            }
            if !(1..=MAX_IK_ITERATIONS).contains(&chain.max_iterations) {
                let rule = crate::whole::rule(&format!("1 to {MAX_IK_ITERATIONS}"));
                self.out_of_range(place, "max_iterations", chain.max_iterations, rule);
            }
            let [Some(root), Some(effector), Some(target)] = found else {
                continue;
            };
            if root == effector {
                self.push(place, ProblemKind::RootIsEffector { id: chain.root });
                continue;
            }
            // Walk up from the effector to the root (bounded: parents has no cycles).
            let mut cur = Some(effector);
            let mut reached = false;
            let mut target_inside = false;
            let mut steps = 0;
            while let Some(c) = cur {
                if c == target {
                    target_inside = true;
                }
                if c == root {
                    reached = true;
                    break;
                }
                steps += 1;
                if steps > self.limits.max_depth + 1 {
                    break;
                }
                cur = parents[c];
            }
            if !reached {
                self.push(
                    place,
                    ProblemKind::NotDescendant {
                        root: chain.root,
                        effector: chain.effector,
                    },
                );
            } else if target_inside {
                self.push(
                    place,
                    ProblemKind::TargetInChain {
                        target: chain.target,
                    },
                );
            }
        }
    }
}
