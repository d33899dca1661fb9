//! The generic keyframe track: keys sorted by frame in one `Vec`, sampled by binary search or a playback cursor.
//!
//! **Frames.** A key's frame is a `u32` frame number at the clock's frame rate (frame `n` is at `n / fps`
//! seconds). Whole frames make "a key at an existing frame" exact (no epsilon), can never be NaN, and are what a
//! timeline shows; sampling takes an `f32` frame, so in-betweens at sub-frame times still work.
//!
//! **Sampling** at frame `f`: before (or at) the first key, the first key's value; at or after the last key, the
//! last key's value; otherwise the segment `i` with `frame_i <= f < frame_{i+1}`, local
//! `t = (f - frame_i) / (frame_{i+1} - frame_i)`, value `lerp(v_i, v_{i+1}, timing_i.apply(t))` (the *leaving*
//! key's timing shapes the segment). NaN counts as the first key's frame.
//!
//! **Graph curves.** A key leaving with [`Timing::Bezier`] makes its segment a cubic Bezier in (frame, value)
//! per value component ([`TrackValue::component`]), with control points from the leaving key's right handles
//! and the next key's left handles ([`Track::handles`], [`inbetween_curves::graph_curve`]). Handles of the
//! automatic kinds (`AutoClamped`, the default, `Auto`, `Vector`) are derived from the neighbouring keys by
//! every edit ([`Track::from_keys`], [`Track::insert`], [`Track::remove`], [`Track::move_key`],
//! [`Track::set_value`], the handle edits), so they are always current when read or sampled. A colour under
//! Bezier is mixed per sRGB channel (clamped to `[0, 1]`), not in Oklab as under the presets. The other timings
//! ignore the handles, so version-1 documents keep their exact motion.
//!
//! **Handles live beside the keys**, in a table the track allocates only once a key leaves with
//! [`Timing::Bezier`] or has a side that is not `AutoClamped`: sampling a preset segment reads frames, values and
//! timings only, so a track without graph curves keeps its keys as small as before handles existed.
//!
//! **Finding the segment** costs O(log k) by binary search; during playback the track remembers the last segment
//! (a relaxed atomic, so sampling needs only `&self` and runs in parallel) and checks it and the next one first,
//! which makes forward playback O(1). The cursor changes speed only, never the result: the value depends on the
//! frame alone.

use core::num::NonZeroU32;
use core::sync::atomic::{AtomicU32, Ordering};

use bevy_math::Vec2;
use inbetween_curves::graph_curve::{self, Handle, HandleKind, KeySides, Side};
use inbetween_curves::{Continuity, Interpolate, PathKey, Srgba, Timing};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::error::KeyframeError;

/// Largest magnitude of a handle offset an edit accepts (the file format's cap on every float).
pub const MAX_HANDLE_OFFSET: f32 = 1.0e9;

/// The graph handles of one key: one [`KeySides`] per value component. Implemented for `[KeySides; N]`.
pub trait HandleSet:
    Copy + PartialEq + core::fmt::Debug + Default + Send + Sync + 'static + Serialize + DeserializeOwned
{
    /// The sides of every component, in component order.
    fn sides(&self) -> &[KeySides];
    /// The same, to change.
    fn sides_mut(&mut self) -> &mut [KeySides];
    /// True when every side is `AutoClamped` (the default: nothing to store).
    fn is_default(&self) -> bool {
        self.sides().iter().all(KeySides::is_default)
    }
}

impl<const N: usize> HandleSet for [KeySides; N]
where
    [KeySides; N]: Default + Serialize + DeserializeOwned,
{
    #[inline]
    fn sides(&self) -> &[KeySides] {
        self
    }
    #[inline]
    fn sides_mut(&mut self) -> &mut [KeySides] {
        self
    }
}

/// A path key's handle settings: the graph sides of its x and y, and how its two spatial handles
/// ([`PathKey::handle_in`], [`PathKey::handle_out`]) are tied when one moves. Authoring data that
/// sampling never reads, so it lives in the track's handle table, not in the key.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PathHandles {
    /// The graph sides of x and y.
    pub graph: [KeySides; 2],
    /// How the spatial handles are tied ([`Continuity::constrain`]).
    #[serde(default)]
    pub continuity: Continuity,
}

impl HandleSet for PathHandles {
    #[inline]
    fn sides(&self) -> &[KeySides] {
        &self.graph
    }
    #[inline]
    fn sides_mut(&mut self) -> &mut [KeySides] {
        &mut self.graph
    }
    fn is_default(&self) -> bool {
        self.continuity == Continuity::default() && self.graph.iter().all(KeySides::is_default)
    }
}

/// A value a track can hold and interpolate, seen by the graph editor as `f32` components.
pub trait TrackValue: Copy + PartialEq + core::fmt::Debug {
    /// One [`KeySides`] per component (`[KeySides; N]` with `N` = `component_names().len()`).
    type Handles: HandleSet;
    /// The value at fraction `t` from `a` to `b` (`t` as given: eases may overshoot `[0, 1]`).
    fn lerp(a: Self, b: Self, t: f32) -> Self;
    /// True when every component is finite (checked on every edit).
    fn is_finite(&self) -> bool;
    /// The names of the components the graph editor shows, in index order.
    fn component_names() -> &'static [&'static str];
    /// Component `i` (0 when `i` is out of range).
    fn component(&self, i: usize) -> f32;
    /// Sets component `i` (nothing when `i` is out of range).
    fn set_component(&mut self, i: usize, v: f32);
    /// The value whose components are all 0.
    fn zero() -> Self;
    /// The value with components `c` (missing ones 0): how a channel's keys come from a file
    /// and a pose's numbers become a key.
    fn from_components(c: &[f32]) -> Self {
        let mut v = Self::zero();
        for (i, x) in c.iter().enumerate() {
            v.set_component(i, *x);
        }
        v
    }
    /// Every component, in index order.
    fn components(&self) -> Vec<f32> {
        (0..Self::component_names().len())
            .map(|i| self.component(i))
            .collect()
    }
    /// The value a Bezier segment gives once every component is set: as is, or clamped to its domain
    /// (a colour's channels to `[0, 1]`).
    #[inline]
    fn bezier_finish(self) -> Self {
        self
    }
}

impl TrackValue for f32 {
    fn zero() -> Self {
        0.0
    }
    type Handles = [KeySides; 1];
    #[inline]
    fn lerp(a: Self, b: Self, t: f32) -> Self {
        a + (b - a) * t
    }
    fn is_finite(&self) -> bool {
        f32::is_finite(*self)
    }
    fn component_names() -> &'static [&'static str] {
        &["value"]
    }
    #[inline]
    fn component(&self, i: usize) -> f32 {
        if i == 0 { *self } else { 0.0 }
    }
    #[inline]
    fn set_component(&mut self, i: usize, v: f32) {
        if i == 0 {
            *self = v;
        }
    }
}

impl TrackValue for Vec2 {
    fn zero() -> Self {
        Vec2::ZERO
    }
    type Handles = [KeySides; 2];
    #[inline]
    fn lerp(a: Self, b: Self, t: f32) -> Self {
        a + (b - a) * t
    }
    fn is_finite(&self) -> bool {
        Vec2::is_finite(*self)
    }
    fn component_names() -> &'static [&'static str] {
        &["x", "y"]
    }
    #[inline]
    fn component(&self, i: usize) -> f32 {
        self.to_array().get(i).copied().unwrap_or(0.0)
    }
    #[inline]
    fn set_component(&mut self, i: usize, v: f32) {
        match i {
            0 => self.x = v,
            1 => self.y = v,
            _ => {}
        }
    }
}

impl TrackValue for [Vec2; 4] {
    fn zero() -> Self {
        [Vec2::ZERO; 4]
    }
    type Handles = [KeySides; 8];
    #[inline]
    fn lerp(a: Self, b: Self, t: f32) -> Self {
        core::array::from_fn(|i| a[i] + (b[i] - a[i]) * t)
    }
    fn is_finite(&self) -> bool {
        self.iter().all(|v| v.is_finite())
    }
    /// Vertex `i / 2`, x for even `i`, y for odd.
    fn component_names() -> &'static [&'static str] {
        &[
            "v0.x", "v0.y", "v1.x", "v1.y", "v2.x", "v2.y", "v3.x", "v3.y",
        ]
    }
    #[inline]
    fn component(&self, i: usize) -> f32 {
        self.get(i / 2).map_or(0.0, |v| v.component(i % 2))
    }
    #[inline]
    fn set_component(&mut self, i: usize, v: f32) {
        if let Some(p) = self.get_mut(i / 2) {
            p.set_component(i % 2, v);
        }
    }
}

impl TrackValue for Srgba {
    fn zero() -> Self {
        Srgba::new(0.0, 0.0, 0.0, 0.0)
    }
    type Handles = [KeySides; 4];
    /// Oklab mixing ([`inbetween_curves::value`]), clamped to `[0, 1]` per channel.
    #[inline]
    fn lerp(a: Self, b: Self, t: f32) -> Self {
        <Srgba as Interpolate>::lerp(a, b, t)
    }
    fn is_finite(&self) -> bool {
        self.r.is_finite() && self.g.is_finite() && self.b.is_finite() && self.a.is_finite()
    }
    /// The sRGB-encoded channels and alpha.
    fn component_names() -> &'static [&'static str] {
        &["r", "g", "b", "a"]
    }
    #[inline]
    fn component(&self, i: usize) -> f32 {
        [self.r, self.g, self.b, self.a]
            .get(i)
            .copied()
            .unwrap_or(0.0)
    }
    #[inline]
    fn set_component(&mut self, i: usize, v: f32) {
        match i {
            0 => self.r = v,
            1 => self.g = v,
            2 => self.b = v,
            3 => self.a = v,
            _ => {}
        }
    }
    /// Each channel clamped to `[0, 1]` (Bezier handles may overshoot).
    #[inline]
    fn bezier_finish(self) -> Self {
        let c = |v: f32| v.clamp(0.0, 1.0);
        Srgba::new(c(self.r), c(self.g), c(self.b), c(self.a))
    }
}

impl TrackValue for PathKey {
    fn zero() -> Self {
        PathKey::at(Vec2::ZERO)
    }
    /// The position's x and y, and the continuity of the path handles (`handle_in`, `handle_out`: the
    /// motion path's shape in space, not graph handles).
    type Handles = PathHandles;
    /// Positions (and handles) mix linearly; a path kind other than linear goes through [`inbetween_curves::Path2`]
    /// instead (see [`crate::TranslationTrack`]).
    #[inline]
    fn lerp(a: Self, b: Self, t: f32) -> Self {
        PathKey {
            position: a.position + (b.position - a.position) * t,
            handle_in: a.handle_in + (b.handle_in - a.handle_in) * t,
            handle_out: a.handle_out + (b.handle_out - a.handle_out) * t,
        }
    }
    fn is_finite(&self) -> bool {
        self.position.is_finite() && self.handle_in.is_finite() && self.handle_out.is_finite()
    }
    fn component_names() -> &'static [&'static str] {
        &["x", "y"]
    }
    #[inline]
    fn component(&self, i: usize) -> f32 {
        self.position.component(i)
    }
    #[inline]
    fn set_component(&mut self, i: usize, v: f32) {
        self.position.set_component(i, v);
    }
}

/// One key: a frame, a value and how the value leaves for the next key. Its graph handles are the track's
/// ([`Track::handles`]): sampling reads these three fields only, except under [`Timing::Bezier`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Key<T: TrackValue> {
    /// Frame number at the clock's frame rate.
    pub frame: u32,
    /// The value at that frame.
    pub value: T,
    /// How the segment from this key to the next is timed (ignored on the last key).
    #[serde(default)]
    pub timing: Timing,
}

impl<T: TrackValue> Key<T> {
    /// A key leaving with `timing`.
    pub fn new(frame: u32, value: T, timing: Timing) -> Self {
        Self {
            frame,
            value,
            timing,
        }
    }

    /// A key leaving linearly.
    pub fn linear(frame: u32, value: T) -> Self {
        Self::new(frame, value, Timing::Linear)
    }
}

/// A key with its graph handles: how a track serialises each key (the handles only when one side is not
/// `AutoClamped`), and what [`Track::from_records`] takes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound(
    serialize = "T: Serialize",
    deserialize = "T: Deserialize<'de> + TrackValue"
))]
pub struct KeyRecord<T: TrackValue> {
    /// Frame number at the clock's frame rate.
    pub frame: u32,
    /// The value at that frame.
    pub value: T,
    /// How the segment from this key to the next is timed.
    #[serde(default)]
    pub timing: Timing,
    /// One [`KeySides`] per value component; the offsets of the automatic kinds are derived by the track.
    #[serde(default, skip_serializing_if = "HandleSet::is_default")]
    pub handles: T::Handles,
}

impl<T: TrackValue> KeyRecord<T> {
    /// `key` with `handles`.
    pub fn new(key: Key<T>, handles: T::Handles) -> Self {
        Self {
            frame: key.frame,
            value: key.value,
            timing: key.timing,
            handles,
        }
    }

    /// The key without its handles.
    pub fn key(&self) -> Key<T> {
        Key::new(self.frame, self.value, self.timing)
    }
}

/// One key of one value component as the graph editor draws it: the key's point and its two handles as
/// offsets ([`GraphKey::left_point`], [`GraphKey::right_point`] give them in (frame, value)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraphKey {
    /// The key's frame.
    pub frame: u32,
    /// The component's value at the key.
    pub value: f32,
    /// How the key leaves for the next (`Timing::Bezier` uses the handles).
    pub timing: Timing,
    /// The side towards the previous key.
    pub left: Handle,
    /// The side towards the next key.
    pub right: Handle,
}

impl GraphKey {
    /// The key in (frame, value).
    pub fn point(&self) -> (f32, f32) {
        (self.frame as f32, self.value)
    }
    /// The left handle's end in (frame, value).
    pub fn left_point(&self) -> (f32, f32) {
        (self.frame as f32 + self.left.dt, self.value + self.left.dv)
    }
    /// The right handle's end in (frame, value).
    pub fn right_point(&self) -> (f32, f32) {
        (
            self.frame as f32 + self.right.dt,
            self.value + self.right.dv,
        )
    }
}

/// True when the timing's parameters are finite (so it shapes `t` as written, with no silent fallback):
/// [`Timing::is_finite`].
pub fn timing_is_finite(timing: &Timing) -> bool {
    timing.is_finite()
}

fn validate<T: TrackValue>(key: &Key<T>) -> Result<(), KeyframeError> {
    if !key.value.is_finite() {
        return Err(KeyframeError::NonFiniteValue { frame: key.frame });
    }
    if !timing_is_finite(&key.timing) {
        return Err(KeyframeError::NonFiniteTiming { frame: key.frame });
    }
    Ok(())
}

/// The playback cursor: the segment found by the last sample. Not part of the track's value (ignored by
/// `PartialEq`, serde and `Debug`'s meaning); clones copy it.
#[derive(Default)]
pub(crate) struct Cursor(AtomicU32);

impl Cursor {
    #[inline]
    fn get(&self) -> usize {
        self.0.load(Ordering::Relaxed) as usize
    }
    #[inline]
    fn set(&self, i: usize) {
        if self.get() != i {
            self.0.store(i as u32, Ordering::Relaxed);
        }
    }
}

impl Clone for Cursor {
    fn clone(&self) -> Self {
        Self(AtomicU32::new(self.0.load(Ordering::Relaxed)))
    }
}

impl PartialEq for Cursor {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl core::fmt::Debug for Cursor {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{}", self.get())
    }
}

/// Where a frame falls on a track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Segment {
    /// Before the first key, after the last, or on a track of one key: hold key `index`.
    Hold(usize),
    /// Between key `index` and `index + 1`, at local `t` in `(0, 1)` (before timing).
    Between {
        /// Index of the key the segment leaves from.
        index: usize,
        /// Local fraction of the segment's frames.
        t: f32,
    },
}

/// Keys sorted by frame, one per frame, in contiguous storage. See the module docs for sampling.
///
/// Serialises as the plain list of keys ([`KeyRecord`]s, with their handles where not automatic).
/// Deserialising validates like [`Track::from_keys`] (non-finite values or timings are an error; unsorted keys
/// are sorted and keys at the same frame merge, the later one winning).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(
    try_from = "Vec<KeyRecord<T>>",
    into = "Vec<KeyRecord<T>>",
    bound(
        serialize = "T: Serialize + Clone",
        deserialize = "T: Deserialize<'de> + TrackValue"
    )
)]
pub struct Track<T: TrackValue> {
    /// A boxed slice, not a `Vec`: 8 bytes less in every component (sampling streams through them), and edits
    /// rebuild the storage anyway. Holding before the first key or after the last (a finished channel) reads
    /// no key memory through the playback copy.
    keys: Box<[Key<T>]>,
    handles: HandleTable<T::Handles>,
    cursor: Cursor,
    play: PlayCache<T>,
}

/// The keys' graph handles, one entry per key, in a box of their own (one pointer in the component): absent
/// until a key leaves with [`Timing::Bezier`] or gets a side that is not `AutoClamped`. While absent every
/// key's sides are `AutoClamped`, derived when read ([`Track::handles`]). Equality compares what the table
/// means, so an absent table equals one of automatic sides.
#[derive(Debug, Clone, Default)]
struct HandleTable<H>(Option<Box<Box<[H]>>>);

impl<H: HandleSet> PartialEq for HandleTable<H> {
    fn eq(&self, other: &Self) -> bool {
        match (&self.0, &other.0) {
            (None, None) => true,
            (Some(a), Some(b)) => a == b,
            (Some(t), None) | (None, Some(t)) => t.iter().all(HandleSet::is_default),
        }
    }
}

impl<H: HandleSet> HandleTable<H> {
    fn get(&self) -> Option<&[H]> {
        self.0.as_deref().map(|b| &b[..])
    }

    /// Edits the table as a `Vec` when there is one (kept the keys' length by the caller).
    fn edit(&mut self, f: impl FnOnce(&mut Vec<H>)) {
        if let Some(b) = self.0.as_mut() {
            let mut v = core::mem::take(&mut **b).into_vec();
            f(&mut v);
            **b = v.into_boxed_slice();
        }
    }
}

impl<T: TrackValue> Default for Track<T> {
    fn default() -> Self {
        Self {
            keys: Box::default(),
            handles: HandleTable::default(),
            cursor: Cursor::default(),
            play: PlayCache::default(),
        }
    }
}

impl<T: TrackValue> TryFrom<Vec<KeyRecord<T>>> for Track<T> {
    type Error = KeyframeError;
    fn try_from(keys: Vec<KeyRecord<T>>) -> Result<Self, Self::Error> {
        Self::from_records(keys)
    }
}

impl<T: TrackValue> From<Track<T>> for Vec<KeyRecord<T>> {
    fn from(track: Track<T>) -> Self {
        track.records().collect()
    }
}

impl<T: TrackValue> Track<T> {
    /// An empty track (samples to `None`).
    pub fn new() -> Self {
        Self::default()
    }

    /// A track from keys in any order, every side `AutoClamped`. Errors on the first non-finite value or
    /// timing; keys at the same frame merge, the later one in `keys` winning (as if inserted one by one).
    pub fn from_keys(keys: impl IntoIterator<Item = Key<T>>) -> Result<Self, KeyframeError> {
        Self::from_records(
            keys.into_iter()
                .map(|k| KeyRecord::new(k, T::Handles::default())),
        )
    }

    /// [`from_keys`](Self::from_keys) with each key's handles (the offsets of automatic sides are derived).
    pub fn from_records(
        keys: impl IntoIterator<Item = KeyRecord<T>>,
    ) -> Result<Self, KeyframeError> {
        let mut keys: Vec<(Key<T>, T::Handles)> =
            keys.into_iter().map(|r| (r.key(), r.handles)).collect();
        for (k, _) in &keys {
            validate(k)?;
        }
        // Stable sort keeps input order among equal frames; keep the last of each run.
        keys.sort_by_key(|(k, _)| k.frame);
        let mut merged: Vec<(Key<T>, T::Handles)> = Vec::with_capacity(keys.len());
        for k in keys {
            match merged.last_mut() {
                Some(last) if last.0.frame == k.0.frame => *last = k,
                _ => merged.push(k),
            }
        }
        let needs_table = merged
            .iter()
            .any(|(k, h)| k.timing == Timing::Bezier || !h.is_default());
        let handles = needs_table.then(|| merged.iter().map(|(_, h)| *h).collect());
        let mut track = Self {
            keys: merged.into_iter().map(|(k, _)| k).collect(),
            handles: HandleTable(handles.map(Box::new)),
            cursor: Cursor::default(),
            play: PlayCache::default(),
        };
        track.derive_handles(0, usize::MAX);
        track.refresh();
        Ok(track)
    }

    /// The keys with their handles, in frame order (what serialising writes).
    pub fn records(&self) -> impl Iterator<Item = KeyRecord<T>> + '_ {
        (0..self.keys.len()).filter_map(|i| Some(KeyRecord::new(self.keys[i], self.handles(i)?)))
    }

    /// The graph handles of key `index`, derived sides current; `None` out of range.
    pub fn handles(&self, index: usize) -> Option<T::Handles> {
        if index >= self.keys.len() {
            return None;
        }
        Some(match self.handles.get().and_then(|t| t.get(index)) {
            Some(h) => *h,
            None => {
                let mut h = T::Handles::default();
                self.derive_into(index, &mut h);
                h
            }
        })
    }

    /// Whether the track keeps a handle table (for tests of the memory layout).
    #[doc(hidden)]
    pub fn has_handle_table(&self) -> bool {
        self.handles.0.is_some()
    }

    /// The table, allocated (automatic sides, derived) if there was none.
    fn handle_table(&mut self) -> &mut [T::Handles] {
        if self.handles.0.is_none() {
            self.handles.0 = Some(Box::new(
                vec![T::Handles::default(); self.keys.len()].into_boxed_slice(),
            ));
            self.derive_handles(0, usize::MAX);
        }
        match self.handles.0.as_deref_mut() {
            Some(t) => t,
            None => &mut [],
        }
    }

    /// Derives the automatic sides of `h`, the handles of key `i`, from its neighbours.
    fn derive_into(&self, i: usize, h: &mut T::Handles) {
        let point = |k: &Key<T>, c: usize| (k.frame as f32, k.value.component(c));
        let Some(key) = self.keys.get(i) else {
            return;
        };
        for (c, sides) in h.sides_mut().iter_mut().enumerate() {
            let prev = i.checked_sub(1).map(|p| point(&self.keys[p], c));
            let next = self.keys.get(i + 1).map(|k| point(k, c));
            graph_curve::derive_sides(prev, point(key, c), next, sides);
        }
    }

    /// Recomputes the derived handle sides ([`graph_curve::derive_sides`]) of keys `from..=to` (clamped to the
    /// track) from their neighbours, when there is a table.
    fn derive_handles(&mut self, from: usize, to: usize) {
        let Some(mut table) = self.handles.0.take() else {
            return;
        };
        let n = self.keys.len().min(table.len());
        if n > 0 {
            for i in from..=to.min(n - 1) {
                self.derive_into(i, &mut table[i]);
            }
        }
        self.handles.0 = Some(table);
    }

    /// Derives the handles of the keys around index `i` (its neighbours' automatic sides depend on it).
    fn derive_around(&mut self, i: usize) {
        self.derive_handles(i.saturating_sub(1), i.saturating_add(1));
    }

    /// Drops the playback copy after an edit.
    fn refresh(&mut self) {
        self.play = PlayCache::default();
    }

    /// Edits the keys (and the handle table, when there is one, the same way) as `Vec`s, then stores them back
    /// (exact size) and drops the playback copy.
    fn edit<R>(
        &mut self,
        f: impl FnOnce(&mut Vec<Key<T>>) -> R,
        g: impl FnOnce(&mut Vec<T::Handles>),
    ) -> R {
        let mut keys = core::mem::take(&mut self.keys).into_vec();
        let r = f(&mut keys);
        self.keys = keys.into_boxed_slice();
        self.handles.edit(g);
        self.refresh();
        r
    }

    /// The keys, sorted by frame, at most one per frame.
    #[inline]
    pub fn keys(&self) -> &[Key<T>] {
        &self.keys
    }

    /// Number of keys.
    pub fn len(&self) -> usize {
        self.keys.len()
    }

    /// True when the track has no keys.
    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }

    /// Index of the key at `frame`, or where it would be inserted.
    fn search(&self, frame: u32) -> Result<usize, usize> {
        self.keys.binary_search_by_key(&frame, |k| k.frame)
    }

    /// The key at exactly `frame`.
    pub fn get(&self, frame: u32) -> Option<&Key<T>> {
        self.search(frame).ok().map(|i| &self.keys[i])
    }

    /// The value held at `frame`: the last key's at or before it (the first key's before the
    /// first), whatever the keys' timing says. What switches rather than moves (which image shows,
    /// the draw order) plays this way, as Spine's attachment and draw-order keys do.
    pub fn held(&self, frame: f32) -> Option<T> {
        let frame = if frame.is_finite() { frame } else { 0.0 };
        let i = self.keys.partition_point(|k| k.frame as f32 <= frame);
        self.keys.get(i.saturating_sub(1)).map(|k| k.value)
    }

    /// The last key strictly before `frame` (for "jump to previous key").
    pub fn prev_key(&self, frame: u32) -> Option<&Key<T>> {
        let i = self.keys.partition_point(|k| k.frame < frame);
        i.checked_sub(1).map(|i| &self.keys[i])
    }

    /// The first key strictly after `frame` (for "jump to next key").
    pub fn next_key(&self, frame: u32) -> Option<&Key<T>> {
        let i = self.keys.partition_point(|k| k.frame <= frame);
        self.keys.get(i)
    }

    /// First and last key frames, or `None` when empty.
    pub fn frame_span(&self) -> Option<(u32, u32)> {
        match (self.keys.first(), self.keys.last()) {
            (Some(a), Some(b)) => Some((a.frame, b.frame)),
            _ => None,
        }
    }

    /// Inserts `key`; a key already at its frame is replaced (duplicates merge) and returned, so an undo can put
    /// it back. A replaced key's handle kinds stay (re-keying a value keeps its handle types, as in Blender); a
    /// new key's sides are `AutoClamped`. Errors (track unchanged): non-finite value or timing.
    pub fn insert(&mut self, key: Key<T>) -> Result<Option<Key<T>>, KeyframeError> {
        validate(&key)?;
        let bezier = key.timing == Timing::Bezier;
        let old = match self.search(key.frame) {
            Ok(i) => {
                let old = core::mem::replace(&mut self.keys[i], key);
                self.derive_around(i);
                self.refresh();
                Some(old)
            }
            Err(i) => {
                self.edit(
                    |keys| keys.insert(i, key),
                    |h| h.insert(i, T::Handles::default()),
                );
                self.derive_around(i);
                None
            }
        };
        if bezier {
            self.handle_table();
        }
        Ok(old)
    }

    /// Removes and returns the key at `frame`. Errors: no key there.
    pub fn remove(&mut self, frame: u32) -> Result<Key<T>, KeyframeError> {
        match self.search(frame) {
            Ok(i) => {
                let key = self.edit(
                    |keys| keys.remove(i),
                    |h| {
                        h.remove(i);
                    },
                );
                // Keys i - 1 and i are now neighbours.
                self.derive_handles(i.saturating_sub(1), i);
                Ok(key)
            }
            Err(_) => Err(KeyframeError::NoKeyAt { frame }),
        }
    }

    /// Moves the key at `from` to frame `to`, keeping its value and timing. If another key is at `to`, the moved
    /// key replaces it and the replaced key is returned (merge: the key being moved wins, as when dropping a
    /// dragged key on another). Moving to the same frame is a no-op returning `Ok(None)`. Errors: no key at `from`.
    pub fn move_key(&mut self, from: u32, to: u32) -> Result<Option<Key<T>>, KeyframeError> {
        let i = self
            .search(from)
            .map_err(|_| KeyframeError::NoKeyAt { frame: from })?;
        if from == to {
            return Ok(None);
        }
        let mut key = self.keys[i];
        key.frame = to;
        // Where the key lands, in the list without it: replacing key `j`, or inserted at `j`.
        let rest = |j: usize| if j > i { j - 1 } else { j };
        let target = match self.search(to) {
            Ok(j) => Ok(rest(j)),
            Err(j) => Err(rest(j)),
        };
        let replaced = self.edit(
            |keys| {
                keys.remove(i);
                match target {
                    Ok(j) => Some(core::mem::replace(&mut keys[j], key)),
                    Err(j) => {
                        keys.insert(j, key);
                        None
                    }
                }
            },
            |h| {
                let moved = h.remove(i);
                match target {
                    Ok(j) => h[j] = moved,
                    Err(j) => h.insert(j, moved),
                }
            },
        );
        self.derive_handles(0, usize::MAX);
        Ok(replaced)
    }

    /// Sets how the key at `frame` leaves for the next one; returns the old timing. Errors: no key there, or a
    /// non-finite timing parameter.
    pub fn set_timing(&mut self, frame: u32, timing: Timing) -> Result<Timing, KeyframeError> {
        if !timing_is_finite(&timing) {
            return Err(KeyframeError::NonFiniteTiming { frame });
        }
        let i = self
            .search(frame)
            .map_err(|_| KeyframeError::NoKeyAt { frame })?;
        let old = core::mem::replace(&mut self.keys[i].timing, timing);
        if timing == Timing::Bezier {
            self.handle_table();
        }
        self.refresh();
        Ok(old)
    }

    /// Sets the value of the key at `frame`; returns the old value. Errors: no key there, or a non-finite value.
    pub fn set_value(&mut self, frame: u32, value: T) -> Result<T, KeyframeError> {
        if !value.is_finite() {
            return Err(KeyframeError::NonFiniteValue { frame });
        }
        let i = self
            .search(frame)
            .map_err(|_| KeyframeError::NoKeyAt { frame })?;
        let old = core::mem::replace(&mut self.keys[i].value, value);
        self.derive_around(i);
        self.refresh();
        Ok(old)
    }

    /// Sets component `component` of the value of the key at `frame` (a key moved in value on the graph);
    /// returns the old component. Errors: no key there, no such component, a non-finite value.
    pub fn set_component(
        &mut self,
        frame: u32,
        component: usize,
        value: f32,
    ) -> Result<f32, KeyframeError> {
        let i = self.key_component(frame, component)?;
        let mut v = self.keys[i].value;
        let old = v.component(component);
        v.set_component(component, value);
        self.set_value(frame, v)?;
        Ok(old)
    }

    /// The index of the key at `frame`, checking that `component` exists.
    fn key_component(&self, frame: u32, component: usize) -> Result<usize, KeyframeError> {
        let count = T::component_names().len();
        if component >= count {
            return Err(KeyframeError::NoComponent { component, count });
        }
        self.search(frame)
            .map_err(|_| KeyframeError::NoKeyAt { frame })
    }

    /// Sets the kind of one handle side of the key at `frame`; returns that component's old sides. Turning an
    /// automatic side into `Aligned` or `Free` keeps its current offset (the curve does not jump); a side set
    /// to `Aligned` turns collinear with the other side, keeping its length. Errors: no key there, no such component.
    pub fn set_handle_kind(
        &mut self,
        frame: u32,
        component: usize,
        side: Side,
        kind: HandleKind,
    ) -> Result<KeySides, KeyframeError> {
        let i = self.key_component(frame, component)?;
        let Some(sides) = self.handle_table()[i].sides_mut().get_mut(component) else {
            return Err(KeyframeError::NoComponent {
                component,
                count: T::component_names().len(),
            });
        };
        let old = *sides;
        sides.get_mut(side).kind = kind;
        if kind == HandleKind::Aligned {
            // This side turns to follow the other.
            let other = *sides.get(side.other());
            let h = sides.get_mut(side);
            let (dt, dv) = graph_curve::aligned_to((other.dt, other.dv), (h.dt, h.dv));
            (h.dt, h.dv) = (side.clamp_dt(dt), dv);
        }
        self.derive_handles(i, i);
        self.refresh();
        Ok(old)
    }

    /// Sets every handle side of every component of the key at `frame` to `kind` (the dope sheet's "handle
    /// type" for a key); returns the old handles. Errors: no key there.
    pub fn set_handle_kinds(
        &mut self,
        frame: u32,
        kind: HandleKind,
    ) -> Result<T::Handles, KeyframeError> {
        let i = self
            .search(frame)
            .map_err(|_| KeyframeError::NoKeyAt { frame })?;
        let handles = &mut self.handle_table()[i];
        let old = *handles;
        for sides in handles.sides_mut() {
            sides.left.kind = kind;
            sides.right.kind = kind;
            if kind == HandleKind::Aligned {
                let l = sides.left;
                let (dt, dv) =
                    graph_curve::aligned_to((l.dt, l.dv), (sides.right.dt, sides.right.dv));
                (sides.right.dt, sides.right.dv) = (Side::Right.clamp_dt(dt), dv);
            }
        }
        self.derive_handles(i, i);
        self.refresh();
        Ok(old)
    }

    /// Replaces the handle settings of the key at `frame` (the offsets of automatic sides are derived);
    /// returns the old ones. Errors: no key there, or an offset not finite or larger than
    /// [`MAX_HANDLE_OFFSET`].
    pub fn set_handles(
        &mut self,
        frame: u32,
        handles: T::Handles,
    ) -> Result<T::Handles, KeyframeError> {
        let i = self
            .search(frame)
            .map_err(|_| KeyframeError::NoKeyAt { frame })?;
        let bad =
            |h: &Handle| !(h.dt.abs() <= MAX_HANDLE_OFFSET && h.dv.abs() <= MAX_HANDLE_OFFSET);
        if handles.sides().iter().any(|s| {
            (!s.left.kind.is_automatic() && bad(&s.left))
                || (!s.right.kind.is_automatic() && bad(&s.right))
        }) {
            return Err(KeyframeError::NonFiniteHandle { frame });
        }
        let old = self.handles(i).unwrap_or_default();
        if self.handles.0.is_none() && handles.is_default() {
            return Ok(old);
        }
        self.handle_table()[i] = handles;
        self.derive_handles(i, i);
        self.refresh();
        Ok(old)
    }

    /// Moves one handle of the key at `frame` to offset `(dt, dv)` from the key (frames, value units), with
    /// Blender's rules: `dt` is clamped to the side (a left handle never points later than its key, a right
    /// one never earlier); a moved `Auto`/`AutoClamped` side becomes `Aligned` (an automatic other side, except
    /// `Vector`, becomes `Aligned` too, where it was), a moved `Vector` side becomes `Free`; an `Aligned` other
    /// side turns to stay collinear, keeping its length; an `Aligned` side whose other side is not `Aligned`
    /// only changes length (it stays collinear with that side). Returns that component's old sides.
    ///
    /// Errors (the track unchanged): no key there, no such component, `dt` or `dv` not finite or larger than
    /// [`MAX_HANDLE_OFFSET`].
    pub fn move_handle(
        &mut self,
        frame: u32,
        component: usize,
        side: Side,
        dt: f32,
        dv: f32,
    ) -> Result<KeySides, KeyframeError> {
        if !(dt.abs() <= MAX_HANDLE_OFFSET && dv.abs() <= MAX_HANDLE_OFFSET) {
            return Err(KeyframeError::NonFiniteHandle { frame });
        }
        let i = self.key_component(frame, component)?;
        let Some(sides) = self.handle_table()[i].sides_mut().get_mut(component) else {
            return Err(KeyframeError::NoComponent {
                component,
                count: T::component_names().len(),
            });
        };
        let old = *sides;
        let moved = sides.get_mut(side);
        let was = moved.kind;
        moved.kind = match was {
            HandleKind::Auto | HandleKind::AutoClamped => HandleKind::Aligned,
            HandleKind::Vector => HandleKind::Free,
            k => k,
        };
        (moved.dt, moved.dv) = (side.clamp_dt(dt), dv);
        let (dt, dv) = (moved.dt, moved.dv);
        let other = sides.get_mut(side.other());
        if matches!(was, HandleKind::Auto | HandleKind::AutoClamped)
            && matches!(other.kind, HandleKind::Auto | HandleKind::AutoClamped)
        {
            other.kind = HandleKind::Aligned;
        }
        if other.kind == HandleKind::Aligned {
            let (odt, odv) = graph_curve::aligned_to((dt, dv), (other.dt, other.dv));
            (other.dt, other.dv) = (side.other().clamp_dt(odt), odv);
        } else if sides.get(side).kind == HandleKind::Aligned {
            // Collinear with a side that does not follow: only the length changes.
            let o = *sides.get(side.other());
            let moved = sides.get_mut(side);
            let (mdt, mdv) = graph_curve::aligned_to((o.dt, o.dv), (moved.dt, moved.dv));
            (moved.dt, moved.dv) = (side.clamp_dt(mdt), mdv);
        }
        self.derive_handles(i, i);
        self.refresh();
        Ok(old)
    }

    /// Key `index` as the graph draws component `component`: its point and both handle sides (derived sides
    /// are current). `None` out of range.
    pub fn graph_key(&self, index: usize, component: usize) -> Option<GraphKey> {
        let k = self.keys.get(index)?;
        let handles = self.handles(index)?;
        let sides = handles.sides().get(component)?;
        Some(GraphKey {
            frame: k.frame,
            value: k.value.component(component),
            timing: k.timing,
            left: sides.left,
            right: sides.right,
        })
    }

    /// Every key of component `component` as the graph draws it (empty when there is no such component).
    pub fn graph_keys(&self, component: usize) -> Vec<GraphKey> {
        (0..self.keys.len())
            .filter_map(|i| self.graph_key(i, component))
            .collect()
    }

    /// The handles of keys `i` and `i + 1` for a Bezier segment (automatic when there is no table).
    fn segment_handles(&self, i: usize) -> (T::Handles, T::Handles) {
        match self.handles.get() {
            Some(t) if i + 1 < t.len() => (t[i], t[i + 1]),
            _ => (
                self.handles(i).unwrap_or_default(),
                self.handles(i + 1).unwrap_or_default(),
            ),
        }
    }

    /// [`bezier_between`] on segment `i`.
    #[inline(never)]
    fn bezier(&self, i: usize, frame: f32) -> T {
        let (ha, hb) = self.segment_handles(i);
        bezier_between(&self.keys[i], &self.keys[i + 1], &ha, &hb, frame)
    }

    /// Removes every key.
    pub fn clear(&mut self) {
        self.keys = Box::default();
        self.handles = HandleTable::default();
        self.refresh();
    }

    /// Heap bytes held by the key storage and the handle table, if any.
    pub fn heap_bytes(&self) -> usize {
        let table = self.handles.get().map_or(0, |t| {
            core::mem::size_of::<Box<[T::Handles]>>() + core::mem::size_of_val(t)
        });
        self.keys.len() * core::mem::size_of::<Key<T>>() + table
    }

    /// Where `frame` falls (see the module docs), or `None` on an empty track. Updates the playback cursor.
    #[inline(always)]
    pub fn segment(&self, frame: f32) -> Option<Segment> {
        let keys = &self.keys[..];
        let n = keys.len();
        if n == 0 {
            return None;
        }
        let inside = |i: usize| keys[i].frame as f32 <= frame && frame < keys[i + 1].frame as f32;
        // The cursor's segment and the next one first: during playback that reads only the keys the segment
        // needs (the first and last keys are other cache lines). Inside a segment, `first <= frame < last`, so
        // the holds below could only differ exactly at the first key, which `frame == a` below holds too.
        let near = if n >= 2 {
            let c = self.cursor.get().min(n - 2);
            if inside(c) {
                Some(c)
            } else if c + 1 < n - 1 && inside(c + 1) {
                Some(c + 1)
            } else {
                None
            }
        } else {
            None
        };
        let index = match near {
            Some(i) => i,
            None => {
                if !(frame > keys[0].frame as f32) {
                    return Some(Segment::Hold(0));
                }
                if frame >= keys[n - 1].frame as f32 {
                    return Some(Segment::Hold(n - 1));
                }
                // Here n >= 2 and first < frame < last: the first key after `frame` is in 1..n.
                keys.partition_point(|k| k.frame as f32 <= frame)
                    .saturating_sub(1)
                    .min(n - 2)
            }
        };
        self.cursor.set(index);
        let (a, b) = (keys[index].frame as f32, keys[index + 1].frame as f32);
        if frame == a {
            // Exactly on a key: its value as stored (a colour's Oklab round trip is not exact).
            return Some(Segment::Hold(index));
        }
        Some(Segment::Between {
            index,
            t: (frame - a) / (b - a),
        })
    }

    /// The value at `frame` (see the module docs), or `None` on an empty track.
    #[inline]
    pub fn sample(&self, frame: f32) -> Option<T> {
        Some(match self.segment(frame)? {
            Segment::Hold(i) => self.keys[i].value,
            Segment::Between { index, .. } => {
                let (a, b) = (&self.keys[index], &self.keys[index + 1]);
                if a.timing == Timing::Bezier {
                    self.bezier(index, frame)
                } else {
                    between(
                        a.frame as f32,
                        b.frame as f32,
                        a.value,
                        b.value,
                        &a.timing,
                        frame,
                    )
                }
            }
        })
    }

    /// The same value as [`sample`](Self::sample) (bit for bit), faster during playback: the track keeps a copy of
    /// the segment it is in beside its keys, so while the frame stays in that segment (or keeps holding before
    /// the first key or after the last) no key memory is read. This is what the plugin's systems call, through
    /// `Mut::bypass_change_detection` so that sampling does not mark the track changed.
    #[inline(always)]
    pub fn sample_mut(&mut self, frame: f32) -> Option<T> {
        if let Some(p) = &self.play.0
            && p.lo <= frame
            && frame < p.hi
        {
            return Some(match p.shape() {
                Shape::Hold => p.a,
                Shape::Linear => between(p.lo, p.hi, p.a, p.b, &Timing::Linear, frame),
                Shape::Step => between(p.lo, p.hi, p.a, p.b, &Timing::Step, frame),
                Shape::SineBlend => between(p.lo, p.hi, p.a, p.b, &Timing::SineBlend, frame),
                Shape::Cubic => between(p.lo, p.hi, p.a, p.b, &Timing::Cubic, frame),
                Shape::Bezier => self.bezier(p.index(), frame),
                // Eases and Bezier timings stay with their key (24 bytes each would double the copy).
                Shape::Other => between(p.lo, p.hi, p.a, p.b, &self.keys[p.index()].timing, frame),
            });
        }
        self.sample_moved(frame)
    }

    /// [`sample_mut`](Self::sample_mut) once the frame left the copied segment: out of line, so that the
    /// in-segment path stays small where it is inlined.
    #[inline(never)]
    fn sample_moved(&mut self, frame: f32) -> Option<T> {
        let n = self.keys.len();
        // Playing forward into the next segment: its first key's frame and value are the copy's end, so only the
        // key after it is read (the same segment and value as `segment` would give: the frame is past the first
        // key and before the last).
        if let Some(p) = &self.play.0
            && p.shape() != Shape::Hold
            && frame >= p.hi
        {
            let i = p.index() + 1;
            if i + 1 < n {
                let k = &self.keys[i + 1];
                let hi = k.frame as f32;
                if frame < hi {
                    let play =
                        Playhead::new(p.hi, hi, p.b, k.value, i, p.next(), Shape::of(&k.timing));
                    self.cursor.set(i);
                    let timing = match play.shape() {
                        Shape::Linear => &Timing::Linear,
                        Shape::Step => &Timing::Step,
                        Shape::SineBlend => &Timing::SineBlend,
                        Shape::Cubic => &Timing::Cubic,
                        Shape::Bezier => {
                            let v = self.bezier(i, frame);
                            return self.keep(v, play);
                        }
                        Shape::Hold | Shape::Other => &self.keys[i].timing,
                    };
                    let v = between(play.lo, play.hi, play.a, play.b, timing, frame);
                    return self.keep(v, play);
                }
            }
        }
        let segment = self.segment(frame)?;
        let (value, play) = match segment {
            Segment::Hold(i) => {
                let k = &self.keys[i];
                let (lo, hi) = if i == 0 && !(frame > k.frame as f32) {
                    (f32::NEG_INFINITY, k.frame as f32)
                } else if i + 1 == n {
                    (k.frame as f32, f32::INFINITY)
                } else {
                    // Exactly on an inner key: the segment it starts (sampled at `lo` it gives the key's value).
                    let b = &self.keys[i + 1];
                    let play = Playhead::new(
                        k.frame as f32,
                        b.frame as f32,
                        k.value,
                        b.value,
                        i,
                        Shape::of(&k.timing),
                        Shape::of(&b.timing),
                    );
                    return self.keep(k.value, play);
                };
                let play = Playhead::new(lo, hi, k.value, k.value, i, Shape::Hold, Shape::Hold);
                (k.value, play)
            }
            Segment::Between { index, .. } => {
                let (a, b) = (&self.keys[index], &self.keys[index + 1]);
                let play = Playhead::new(
                    a.frame as f32,
                    b.frame as f32,
                    a.value,
                    b.value,
                    index,
                    Shape::of(&a.timing),
                    Shape::of(&b.timing),
                );
                let v = if a.timing == Timing::Bezier {
                    self.bezier(index, frame)
                } else {
                    between(play.lo, play.hi, play.a, play.b, &a.timing, frame)
                };
                (v, play)
            }
        };
        self.keep(value, play)
    }

    /// Starts loading the key memory the next [`sample_mut`](Self::sample_mut) at `frame` will read, if it will
    /// read any (the frame left the copied segment); returns a value to feed to `black_box` so the loads happen.
    /// A system that walks many tracks calls this for a batch of them first, so their cache misses overlap
    /// instead of queueing one after the other. No effect on results.
    #[inline]
    pub fn warm(&self, frame: f32) -> u32 {
        if let Some(p) = &self.play.0
            && p.lo <= frame
            && frame < p.hi
        {
            return match p.shape() {
                Shape::Other | Shape::Bezier => self.keys[p.index()].frame,
                _ => 0,
            };
        }
        let c = self.cursor.get();
        let f = |i: usize| self.keys.get(i).map_or(0, |k| k.frame);
        f(c) ^ f(c + 1) ^ f(c + 2)
    }

    /// The key frames [`warm`](Self::warm) would read, pushed to `out` at `*len` (room for 3): a system collects
    /// them for a batch of tracks and then reads them in one tight loop, so that many more of their cache misses
    /// are in flight at once than when the reads are spread among the checks.
    #[inline]
    pub(crate) fn warm_refs<'a>(&'a self, frame: f32, out: &mut [&'a u32], len: &mut usize) {
        if let Some(p) = &self.play.0
            && p.lo <= frame
            && frame < p.hi
        {
            if matches!(p.shape(), Shape::Other | Shape::Bezier)
                && let Some(k) = self.keys.get(p.index())
            {
                out[*len] = &k.frame;
                *len += 1;
            }
            return;
        }
        let c = self.cursor.get();
        for k in self.keys.iter().skip(c).take(3) {
            out[*len] = &k.frame;
            *len += 1;
        }
    }

    #[inline]
    fn keep(&mut self, value: T, play: Playhead<T>) -> Option<T> {
        self.play.0 = (self.keys.len() <= MAX_PLAY_KEYS).then_some(play);
        Some(value)
    }
}

/// The value between two keys at frames `lo < hi`; exactly `a` at `lo`. Shared by both sampling paths so they
/// agree bit for bit.
#[inline(always)]
fn between<T: TrackValue>(lo: f32, hi: f32, a: T, b: T, timing: &Timing, frame: f32) -> T {
    if frame == lo {
        return a;
    }
    T::lerp(a, b, timing.apply((frame - lo) / (hi - lo)))
}

/// The value between keys `a` and `b` (consecutive) when `a` leaves with [`Timing::Bezier`]: each component
/// on its own cubic ([`graph_curve::segment_value`]), starting from the linear mix for any part of the value
/// that is not a component (a path key's spatial handles), with `a`'s handles `ha` and `b`'s `hb`. Exactly
/// `a.value` at `a`'s frame. Called out of line ([`Track::bezier`]): the preset paths stay small where they
/// are inlined.
fn bezier_between<T: TrackValue>(
    a: &Key<T>,
    b: &Key<T>,
    ha: &T::Handles,
    hb: &T::Handles,
    frame: f32,
) -> T {
    let (lo, hi) = (a.frame as f32, b.frame as f32);
    if frame == lo {
        return a.value;
    }
    let mut out = T::lerp(a.value, b.value, (frame - lo) / (hi - lo));
    for (c, (ra, lb)) in ha.sides().iter().zip(hb.sides()).enumerate() {
        let (r, l) = (ra.right, lb.left);
        let v = graph_curve::segment_value(
            (lo, a.value.component(c)),
            (r.dt, r.dv),
            (hi, b.value.component(c)),
            (l.dt, l.dv),
            frame,
        );
        out.set_component(c, v);
    }
    out.bezier_finish()
}

/// A copy of the segment last sampled by [`Track::sample_mut`]: frames `[lo, hi)`, its two values and the shape
/// of its timing (the leaving key `index` holds an ease or Bezier timing), or a held value.
#[derive(Debug, Clone, Copy)]
struct Playhead<T> {
    lo: f32,
    hi: f32,
    a: T,
    b: T,
    /// `index << 6 | shape << 3 | next` (`next`: the shape of key `index + 1`'s timing, unless holding). One
    /// word, not three fields: with the cursor beside it the copy fits where it did before graph handles, and
    /// a shape is never 0, so `Option<Playhead>` needs no tag either.
    tag: NonZeroU32,
}

/// Tracks with more keys than this keep no playback copy (the index would not fit beside the shapes); they
/// sample through [`Track::sample`], with the same values.
const MAX_PLAY_KEYS: usize = 1 << 26;

impl<T> Playhead<T> {
    #[inline(always)]
    fn new(lo: f32, hi: f32, a: T, b: T, index: usize, shape: Shape, next: Shape) -> Self {
        let tag = (index as u32) << 6 | (shape as u32) << 3 | next as u32;
        Self {
            lo,
            hi,
            a,
            b,
            tag: NonZeroU32::new(tag).unwrap_or(NonZeroU32::MIN),
        }
    }
    #[inline(always)]
    fn index(&self) -> usize {
        (self.tag.get() >> 6) as usize
    }
    #[inline(always)]
    fn shape(&self) -> Shape {
        Shape::from_bits(self.tag.get() >> 3)
    }
    #[inline(always)]
    fn next(&self) -> Shape {
        Shape::from_bits(self.tag.get())
    }
}

/// The timing of a [`Playhead`] in three bits: the parameterless timings inline, the others read from the key.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
enum Shape {
    /// Holds `a`.
    Hold = 1,
    Linear,
    Step,
    SineBlend,
    Cubic,
    /// `Timing::Bezier`: the graph curve of keys `index` and `index + 1`.
    Bezier,
    /// `Timing::Ease` or `Timing::CubicBezier`: the timing of key `index`.
    Other,
}

impl Shape {
    #[inline(always)]
    fn from_bits(bits: u32) -> Self {
        match bits & 7 {
            1 => Shape::Hold,
            2 => Shape::Linear,
            3 => Shape::Step,
            4 => Shape::SineBlend,
            5 => Shape::Cubic,
            6 => Shape::Bezier,
            _ => Shape::Other,
        }
    }

    #[inline]
    fn of(timing: &Timing) -> Self {
        match timing {
            Timing::Linear => Shape::Linear,
            Timing::Step => Shape::Step,
            Timing::SineBlend => Shape::SineBlend,
            Timing::Cubic => Shape::Cubic,
            Timing::Bezier => Shape::Bezier,
            Timing::Ease(_) | Timing::CubicBezier(_) => Shape::Other,
        }
    }
}

/// Derived playback state: ignored by `PartialEq` and serde, dropped by every edit.
#[derive(Debug, Clone, Copy)]
struct PlayCache<T>(Option<Playhead<T>>);

impl<T> Default for PlayCache<T> {
    fn default() -> Self {
        Self(None)
    }
}

impl<T> PartialEq for PlayCache<T> {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}
