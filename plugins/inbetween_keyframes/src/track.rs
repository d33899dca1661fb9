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
//! **Finding the segment** costs O(log k) by binary search; during playback the track remembers the last segment
//! (a relaxed atomic, so sampling needs only `&self` and runs in parallel) and checks it and the next one first,
//! which makes forward playback O(1). The cursor changes speed only, never the result: the value depends on the
//! frame alone.

use core::sync::atomic::{AtomicU32, Ordering};

use bevy_math::Vec2;
use inbetween_curves::{Interpolate, PathKey, Srgba, Timing};
use serde::{Deserialize, Serialize};

use crate::error::KeyframeError;

/// A value a track can hold and interpolate.
pub trait TrackValue: Copy + PartialEq + core::fmt::Debug {
    /// The value at fraction `t` from `a` to `b` (`t` as given: eases may overshoot `[0, 1]`).
    fn lerp(a: Self, b: Self, t: f32) -> Self;
    /// True when every component is finite (checked on every edit).
    fn is_finite(&self) -> bool;
}

impl TrackValue for f32 {
    #[inline]
    fn lerp(a: Self, b: Self, t: f32) -> Self {
        a + (b - a) * t
    }
    fn is_finite(&self) -> bool {
        f32::is_finite(*self)
    }
}

impl TrackValue for Vec2 {
    #[inline]
    fn lerp(a: Self, b: Self, t: f32) -> Self {
        a + (b - a) * t
    }
    fn is_finite(&self) -> bool {
        Vec2::is_finite(*self)
    }
}

impl TrackValue for [Vec2; 4] {
    #[inline]
    fn lerp(a: Self, b: Self, t: f32) -> Self {
        core::array::from_fn(|i| a[i] + (b[i] - a[i]) * t)
    }
    fn is_finite(&self) -> bool {
        self.iter().all(|v| v.is_finite())
    }
}

impl TrackValue for Srgba {
    /// Oklab mixing ([`inbetween_curves::value`]), clamped to `[0, 1]` per channel.
    #[inline]
    fn lerp(a: Self, b: Self, t: f32) -> Self {
        <Srgba as Interpolate>::lerp(a, b, t)
    }
    fn is_finite(&self) -> bool {
        self.r.is_finite() && self.g.is_finite() && self.b.is_finite() && self.a.is_finite()
    }
}

impl TrackValue for PathKey {
    /// Positions (and handles) mix linearly; a path kind other than linear goes through [`inbetween_curves::Path2`]
    /// instead (see [`crate::TranslationTrack`]).
    #[inline]
    fn lerp(a: Self, b: Self, t: f32) -> Self {
        PathKey {
            position: a.position + (b.position - a.position) * t,
            handle_in: a.handle_in + (b.handle_in - a.handle_in) * t,
            handle_out: a.handle_out + (b.handle_out - a.handle_out) * t,
            continuity: a.continuity,
        }
    }
    fn is_finite(&self) -> bool {
        self.position.is_finite() && self.handle_in.is_finite() && self.handle_out.is_finite()
    }
}

/// One key: a frame, a value, and how the value leaves for the next key.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Key<T> {
    /// Frame number at the clock's frame rate.
    pub frame: u32,
    /// The value at that frame.
    pub value: T,
    /// How the segment from this key to the next is timed (ignored on the last key).
    #[serde(default)]
    pub timing: Timing,
}

impl<T> Key<T> {
    /// A key leaving with `timing`.
    pub const fn new(frame: u32, value: T, timing: Timing) -> Self {
        Self {
            frame,
            value,
            timing,
        }
    }

    /// A key leaving linearly.
    pub const fn linear(frame: u32, value: T) -> Self {
        Self::new(frame, value, Timing::Linear)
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
/// Serialises as the plain list of keys. Deserialising validates like [`Track::from_keys`] (non-finite values or
/// timings are an error; unsorted keys are sorted and keys at the same frame merge, the later one winning).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(
    try_from = "Vec<Key<T>>",
    into = "Vec<Key<T>>",
    bound(
        serialize = "T: Serialize + Clone",
        deserialize = "T: Deserialize<'de> + TrackValue"
    )
)]
pub struct Track<T> {
    /// A boxed slice, not a `Vec`: 8 bytes less in every component (sampling streams through them), and edits
    /// rebuild the storage anyway. Holding before the first key or after the last (a finished channel) reads
    /// no key memory through the playback copy.
    keys: Box<[Key<T>]>,
    cursor: Cursor,
    play: PlayCache<T>,
}

impl<T> Default for Track<T> {
    fn default() -> Self {
        Self {
            keys: Box::default(),
            cursor: Cursor::default(),
            play: PlayCache::default(),
        }
    }
}

impl<T: TrackValue> TryFrom<Vec<Key<T>>> for Track<T> {
    type Error = KeyframeError;
    fn try_from(keys: Vec<Key<T>>) -> Result<Self, Self::Error> {
        Self::from_keys(keys)
    }
}

impl<T> From<Track<T>> for Vec<Key<T>> {
    fn from(track: Track<T>) -> Self {
        track.keys.into_vec()
    }
}

impl<T: TrackValue> Track<T> {
    /// An empty track (samples to `None`).
    pub fn new() -> Self {
        Self::default()
    }

    /// A track from keys in any order. Errors on the first non-finite value or timing; keys at the same frame
    /// merge, the later one in `keys` winning (as if inserted one by one).
    pub fn from_keys(keys: impl IntoIterator<Item = Key<T>>) -> Result<Self, KeyframeError> {
        let mut keys: Vec<Key<T>> = keys.into_iter().collect();
        for k in &keys {
            validate(k)?;
        }
        // Stable sort keeps input order among equal frames; keep the last of each run.
        keys.sort_by_key(|k| k.frame);
        let mut merged: Vec<Key<T>> = Vec::with_capacity(keys.len());
        for k in keys {
            match merged.last_mut() {
                Some(last) if last.frame == k.frame => *last = k,
                _ => merged.push(k),
            }
        }
        let mut track = Self {
            keys: merged.into_boxed_slice(),
            cursor: Cursor::default(),
            play: PlayCache::default(),
        };
        track.refresh();
        Ok(track)
    }

    /// Drops the playback copy after an edit.
    fn refresh(&mut self) {
        self.play = PlayCache::default();
    }

    /// Edits the keys as a `Vec`, then stores them back (exact size) and drops the playback copy.
    fn edit<R>(&mut self, f: impl FnOnce(&mut Vec<Key<T>>) -> R) -> R {
        let mut keys = core::mem::take(&mut self.keys).into_vec();
        let r = f(&mut keys);
        self.keys = keys.into_boxed_slice();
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
    /// it back. Errors (track unchanged): non-finite value or timing.
    pub fn insert(&mut self, key: Key<T>) -> Result<Option<Key<T>>, KeyframeError> {
        validate(&key)?;
        match self.search(key.frame) {
            Ok(i) => {
                let old = core::mem::replace(&mut self.keys[i], key);
                self.refresh();
                Ok(Some(old))
            }
            Err(i) => {
                self.edit(|keys| keys.insert(i, key));
                Ok(None)
            }
        }
    }

    /// Removes and returns the key at `frame`. Errors: no key there.
    pub fn remove(&mut self, frame: u32) -> Result<Key<T>, KeyframeError> {
        match self.search(frame) {
            Ok(i) => Ok(self.edit(|keys| keys.remove(i))),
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
        Ok(self.edit(|keys| {
            let mut key = keys.remove(i);
            key.frame = to;
            match keys.binary_search_by_key(&to, |k| k.frame) {
                Ok(j) => Some(core::mem::replace(&mut keys[j], key)),
                Err(j) => {
                    keys.insert(j, key);
                    None
                }
            }
        }))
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
        self.refresh();
        Ok(old)
    }

    /// Removes every key.
    pub fn clear(&mut self) {
        self.keys = Box::default();
        self.refresh();
    }

    /// Heap bytes held by the key storage (capacity, not length).
    pub fn heap_bytes(&self) -> usize {
        self.keys.len() * core::mem::size_of::<Key<T>>()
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
                between(
                    a.frame as f32,
                    b.frame as f32,
                    a.value,
                    b.value,
                    &a.timing,
                    frame,
                )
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
            return Some(match p.shape {
                Shape::Hold => p.a,
                Shape::Linear => between(p.lo, p.hi, p.a, p.b, &Timing::Linear, frame),
                Shape::Step => between(p.lo, p.hi, p.a, p.b, &Timing::Step, frame),
                Shape::SineBlend => between(p.lo, p.hi, p.a, p.b, &Timing::SineBlend, frame),
                Shape::Cubic => between(p.lo, p.hi, p.a, p.b, &Timing::Cubic, frame),
                // Eases and Bezier timings stay with their key (24 bytes each would double the copy).
                Shape::Other => between(
                    p.lo,
                    p.hi,
                    p.a,
                    p.b,
                    &self.keys[p.index as usize].timing,
                    frame,
                ),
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
            && p.shape != Shape::Hold
            && frame >= p.hi
        {
            let i = p.index as usize + 1;
            if i + 1 < n {
                let k = &self.keys[i + 1];
                let hi = k.frame as f32;
                if frame < hi {
                    let play = Playhead {
                        lo: p.hi,
                        hi,
                        a: p.b,
                        b: k.value,
                        index: i as u32,
                        shape: p.next,
                        next: Shape::of(&k.timing),
                    };
                    self.cursor.set(i);
                    let timing = match play.shape {
                        Shape::Linear => &Timing::Linear,
                        Shape::Step => &Timing::Step,
                        Shape::SineBlend => &Timing::SineBlend,
                        Shape::Cubic => &Timing::Cubic,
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
                    let play = Playhead {
                        lo: k.frame as f32,
                        hi: b.frame as f32,
                        a: k.value,
                        b: b.value,
                        index: i as u32,
                        shape: Shape::of(&k.timing),
                        next: Shape::of(&b.timing),
                    };
                    return self.keep(k.value, play);
                };
                let play = Playhead {
                    lo,
                    hi,
                    a: k.value,
                    b: k.value,
                    index: i as u32,
                    shape: Shape::Hold,
                    next: Shape::Hold,
                };
                (k.value, play)
            }
            Segment::Between { index, .. } => {
                let (a, b) = (&self.keys[index], &self.keys[index + 1]);
                let play = Playhead {
                    lo: a.frame as f32,
                    hi: b.frame as f32,
                    a: a.value,
                    b: b.value,
                    index: index as u32,
                    shape: Shape::of(&a.timing),
                    next: Shape::of(&b.timing),
                };
                let v = between(play.lo, play.hi, play.a, play.b, &a.timing, frame);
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
            return match p.shape {
                Shape::Other => self.keys[p.index as usize].frame,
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
            if p.shape == Shape::Other
                && let Some(k) = self.keys.get(p.index as usize)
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
        self.play.0 = Some(play);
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

/// A copy of the segment last sampled by [`Track::sample_mut`]: frames `[lo, hi)`, its two values and the shape
/// of its timing (the leaving key `index` holds an ease or Bezier timing), or a held value.
#[derive(Debug, Clone, Copy)]
struct Playhead<T> {
    lo: f32,
    hi: f32,
    a: T,
    b: T,
    index: u32,
    shape: Shape,
    /// The shape of key `index + 1`'s timing (the next segment's), unless holding.
    next: Shape,
}

/// The timing of a [`Playhead`] in one byte: the parameterless timings inline, the others read from the key.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Shape {
    /// Holds `a`.
    Hold,
    Linear,
    Step,
    SineBlend,
    Cubic,
    /// `Timing::Ease` or `Timing::CubicBezier`: the timing of key `index`.
    Other,
}

impl Shape {
    #[inline]
    fn of(timing: &Timing) -> Self {
        match timing {
            Timing::Linear => Shape::Linear,
            Timing::Step => Shape::Step,
            Timing::SineBlend => Shape::SineBlend,
            Timing::Cubic => Shape::Cubic,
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
