//! One component per animated channel.
//!
//! | component | value | writes |
//! | --- | --- | --- |
//! | [`TranslationTrack`] | [`PathKey`] (position + Bezier/Hermite handles) | `Transform::translation` x, y (z, the layer, is kept) |
//! | [`RotationTrack`] | `f32` radians about z, unwrapped (0 to `2 pi` is a full turn) | `Transform::rotation` |
//! | [`ScaleTrack`] | `Vec2` | `Transform::scale` x, y (z kept) |
//! | [`VerticesTrack`] | `[Vec2; 4]` | `inbetween_shapes::Shape::Quad { vertices }` (feature `shapes`; an ellipse is left alone) |
//! | [`FillTrack`] | [`Srgba`]: sRGB-encoded channels in `[0, 1]`, straight alpha, mixed in Oklab | `inbetween_shapes::Fill` (feature `shapes`) |
//!
//! Colours are stored as `inbetween_curves::Srgba` (four `f32`, the same as files store fills) rather than
//! `bevy::color::Color`, so tracks serialise without bevy_color and the crate builds without a renderer.
//!
//! The four simple channels are newtypes over [`Track`] and deref to it, so the editing methods
//! ([`Track::insert`], [`Track::remove`], [`Track::move_key`], [`Track::set_timing`], [`Track::set_value`]) are
//! called on the component directly. [`TranslationTrack`] wraps its keys so that every edit also drops its cached
//! path; it offers the same methods.

use std::sync::OnceLock;

use bevy::prelude::{
    Component, Deref, DerefMut, Reflect, ReflectComponent, ReflectDefault, ReflectDeserialize,
    ReflectSerialize,
};
use bevy_math::Vec2;
use inbetween_curves::{
    ConstantSpeed, Continuity, HandleKind, KeySides, Path2, PathKey, PathKind, Side, SpeedProfile,
    Srgba, Timing,
};
use serde::{Deserialize, Serialize};

use crate::error::KeyframeError;
use crate::track::{Key, PathHandles, Segment, Track};

/// Relative accuracy of the arc-length table built for constant-speed and speed-graph timing.
pub const ARC_LENGTH_ACCURACY: f64 = 1e-6;

/// Rotation about z in radians, not wrapped: keys of 0 and `2 pi` make one full turn.
#[derive(
    Component, Debug, Clone, PartialEq, Default, Serialize, Deserialize, Deref, DerefMut, Reflect,
)]
#[reflect(opaque)]
#[reflect(Component, Default, Debug, PartialEq, Clone, Serialize, Deserialize)]
#[serde(transparent)]
pub struct RotationTrack(pub Track<f32>);

/// Scale in x and y.
#[derive(
    Component, Debug, Clone, PartialEq, Default, Serialize, Deserialize, Deref, DerefMut, Reflect,
)]
#[reflect(opaque)]
#[reflect(Component, Default, Debug, PartialEq, Clone, Serialize, Deserialize)]
#[serde(transparent)]
pub struct ScaleTrack(pub Track<Vec2>);

/// The four vertices of a quad shape, in its local space.
#[derive(
    Component, Debug, Clone, PartialEq, Default, Serialize, Deserialize, Deref, DerefMut, Reflect,
)]
#[reflect(opaque)]
#[reflect(Component, Default, Debug, PartialEq, Clone, Serialize, Deserialize)]
#[serde(transparent)]
pub struct VerticesTrack(pub Track<[Vec2; 4]>);

/// Fill colour, sRGB-encoded with straight alpha, interpolated in Oklab.
#[derive(
    Component, Debug, Clone, PartialEq, Default, Serialize, Deserialize, Deref, DerefMut, Reflect,
)]
#[reflect(opaque)]
#[reflect(Component, Default, Debug, PartialEq, Clone, Serialize, Deserialize)]
#[serde(transparent)]
pub struct FillTrack(pub Track<Srgba>);

/// How a translation track's position moves in time along its path.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub enum TranslationTiming {
    /// Each key is reached at its frame; between keys the leaving key's [`Timing`] shapes the path parameter of
    /// the segment.
    #[default]
    ByKeyTimes,
    /// Constant speed along the whole path, from the first key's frame to the last key's frame (arc-length
    /// reparameterisation). The keys' positions shape the path; frames of the keys between the first and the last,
    /// and every key's timing, are ignored.
    ConstantSpeed,
    /// A speed-time graph drives the distance along the path: the profile's times are frames (the same frames as
    /// the keys), its speeds world units per frame. Position at frame `f` is the point at distance
    /// `profile.distance_at(f)` from the first key, clamped to the path's end. Key frames and timings are ignored.
    SpeedGraph(SpeedProfile),
}

/// Derived data of a translation track, built on first use after an edit.
#[derive(Debug, Clone)]
enum PathCache {
    /// By key times on a curved path.
    Path(Path2),
    /// Constant speed or a speed graph.
    Even(Box<ConstantSpeed>),
}

/// A lazily built [`PathCache`]; not part of the track's value (ignored by `PartialEq` and serde).
#[derive(Debug, Clone, Default)]
struct Cache(OnceLock<Option<Box<PathCache>>>);

impl PartialEq for Cache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// Translation in x and y: keys (positions with handles), a [`PathKind`] between them and a
/// [`TranslationTiming`].
///
/// Sampling by key times on a linear path is a plain lerp with the key's timing (eases that overshoot do
/// overshoot). On a curved path the timed local `t` is clamped to `[0, 1]` and evaluates the cubic segment
/// between the two keys. The path (and, for constant speed or a speed graph, its arc-length table) is built on the
/// first sample after an edit and cached; every edit method drops the cache.
#[derive(Component, Debug, Clone, PartialEq, Default, Serialize, Deserialize, Reflect)]
#[reflect(opaque)]
#[reflect(Component, Default, Debug, PartialEq, Clone, Serialize, Deserialize)]
#[serde(try_from = "TranslationTrackData", into = "TranslationTrackData")]
pub struct TranslationTrack {
    keys: Track<PathKey>,
    path: PathKind,
    /// The timing mode and the cached path, boxed together: rarely used, and it keeps the component small
    /// (sampling streams through them).
    cold: Box<Cold>,
    /// Linear path timed by key times (the common case, sampled without a path); kept inline so that checking
    /// it reads no heap memory.
    plain: Plain,
}

/// The rarely read part of a [`TranslationTrack`].
#[derive(Debug, Clone, PartialEq, Default)]
struct Cold {
    timing: TranslationTiming,
    cache: Cache,
}

/// Derived from the path kind and timing mode; ignored by `PartialEq`.
#[derive(Debug, Clone, Copy)]
struct Plain(bool);

impl Default for Plain {
    fn default() -> Self {
        Plain(true)
    }
}

impl PartialEq for Plain {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// The serialised form of a [`TranslationTrack`] (validated on the way in).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TranslationTrackData {
    /// The keys.
    pub keys: Track<PathKey>,
    /// Path between keys.
    #[serde(default)]
    pub path: PathKind,
    /// Timing mode.
    #[serde(default)]
    pub timing: TranslationTiming,
}

impl TryFrom<TranslationTrackData> for TranslationTrack {
    type Error = KeyframeError;
    fn try_from(d: TranslationTrackData) -> Result<Self, Self::Error> {
        let mut track = TranslationTrack::from_track(d.keys);
        track.set_path_kind(d.path)?;
        track.set_timing_mode(d.timing);
        Ok(track)
    }
}

impl From<TranslationTrack> for TranslationTrackData {
    fn from(t: TranslationTrack) -> Self {
        Self {
            keys: t.keys,
            path: t.path,
            timing: t.cold.timing,
        }
    }
}

fn path_kind_is_finite(kind: &PathKind) -> bool {
    match kind {
        PathKind::Cardinal { tension } => tension.is_finite(),
        _ => true,
    }
}

impl TranslationTrack {
    /// An empty track with a linear path timed by key times.
    pub fn new() -> Self {
        Self::default()
    }

    /// A track from validated keys (linear path, by key times).
    pub fn from_track(keys: Track<PathKey>) -> Self {
        Self {
            keys,
            ..Default::default()
        }
    }

    /// A linear path through positions at frames, each leaving with its timing. Errors as [`Track::from_keys`].
    pub fn from_positions(
        keys: impl IntoIterator<Item = (u32, Vec2, Timing)>,
    ) -> Result<Self, KeyframeError> {
        Ok(Self::from_track(Track::from_keys(
            keys.into_iter()
                .map(|(f, p, t)| Key::new(f, PathKey::at(p), t)),
        )?))
    }

    /// Builder: with `kind`. Errors: a non-finite tension.
    pub fn with_path_kind(mut self, kind: PathKind) -> Result<Self, KeyframeError> {
        self.set_path_kind(kind)?;
        Ok(self)
    }

    /// Builder: with a timing mode.
    pub fn with_timing_mode(mut self, timing: TranslationTiming) -> Self {
        self.set_timing_mode(timing);
        self
    }

    /// The keys (read-only: edit through this type's methods so the cache stays right).
    pub fn keys(&self) -> &Track<PathKey> {
        &self.keys
    }

    /// The path kind between keys.
    pub fn path_kind(&self) -> PathKind {
        self.path
    }

    /// The timing mode.
    pub fn timing_mode(&self) -> &TranslationTiming {
        &self.cold.timing
    }

    fn invalidate(&mut self) {
        self.cold.cache = Cache::default();
        self.plain = Plain(matches!(
            (&self.path, &self.cold.timing),
            (PathKind::Linear, TranslationTiming::ByKeyTimes)
        ));
    }

    /// Sets the path kind; returns the old one. Errors: a non-finite tension.
    pub fn set_path_kind(&mut self, kind: PathKind) -> Result<PathKind, KeyframeError> {
        if !path_kind_is_finite(&kind) {
            return Err(KeyframeError::NonFinitePathKind);
        }
        let old = core::mem::replace(&mut self.path, kind);
        self.invalidate();
        Ok(old)
    }

    /// Sets the timing mode; returns the old one. (A [`SpeedProfile`] is validated when it is built.)
    pub fn set_timing_mode(&mut self, timing: TranslationTiming) -> TranslationTiming {
        let old = core::mem::replace(&mut self.cold.timing, timing);
        self.invalidate();
        old
    }

    /// See [`Track::insert`].
    pub fn insert(&mut self, key: Key<PathKey>) -> Result<Option<Key<PathKey>>, KeyframeError> {
        let r = self.keys.insert(key)?;
        self.invalidate();
        Ok(r)
    }

    /// Inserts a key at `position` with zero handles (see [`Track::insert`]).
    pub fn insert_position(
        &mut self,
        frame: u32,
        position: Vec2,
        timing: Timing,
    ) -> Result<Option<Key<PathKey>>, KeyframeError> {
        self.insert(Key::new(frame, PathKey::at(position), timing))
    }

    /// See [`Track::remove`].
    pub fn remove(&mut self, frame: u32) -> Result<Key<PathKey>, KeyframeError> {
        let r = self.keys.remove(frame)?;
        self.invalidate();
        Ok(r)
    }

    /// See [`Track::move_key`].
    pub fn move_key(&mut self, from: u32, to: u32) -> Result<Option<Key<PathKey>>, KeyframeError> {
        let r = self.keys.move_key(from, to)?;
        self.invalidate();
        Ok(r)
    }

    /// See [`Track::set_timing`].
    pub fn set_timing(&mut self, frame: u32, timing: Timing) -> Result<Timing, KeyframeError> {
        let r = self.keys.set_timing(frame, timing)?;
        self.invalidate();
        Ok(r)
    }

    /// See [`Track::set_value`] (position and handles).
    pub fn set_value(&mut self, frame: u32, value: PathKey) -> Result<PathKey, KeyframeError> {
        let r = self.keys.set_value(frame, value)?;
        self.invalidate();
        Ok(r)
    }

    /// See [`Track::set_component`] (the position's x or y).
    pub fn set_component(
        &mut self,
        frame: u32,
        component: usize,
        value: f32,
    ) -> Result<f32, KeyframeError> {
        let r = self.keys.set_component(frame, component, value)?;
        self.invalidate();
        Ok(r)
    }

    /// See [`Track::set_handle_kind`].
    pub fn set_handle_kind(
        &mut self,
        frame: u32,
        component: usize,
        side: Side,
        kind: HandleKind,
    ) -> Result<KeySides, KeyframeError> {
        let r = self.keys.set_handle_kind(frame, component, side, kind)?;
        self.invalidate();
        Ok(r)
    }

    /// See [`Track::set_handle_kinds`].
    pub fn set_handle_kinds(
        &mut self,
        frame: u32,
        kind: HandleKind,
    ) -> Result<PathHandles, KeyframeError> {
        let r = self.keys.set_handle_kinds(frame, kind)?;
        self.invalidate();
        Ok(r)
    }

    /// How key `index`'s path handles are tied (`None` out of range).
    pub fn continuity(&self, index: usize) -> Option<Continuity> {
        self.keys.handles(index).map(|h| h.continuity)
    }

    /// Sets how the path handles of the key at `frame` are tied; returns the old mode. The handles
    /// themselves are the caller's ([`Continuity::constrain`] gives the other one). Errors: no key
    /// there.
    pub fn set_continuity(
        &mut self,
        frame: u32,
        continuity: Continuity,
    ) -> Result<Continuity, KeyframeError> {
        let i = self
            .keys
            .keys()
            .binary_search_by_key(&frame, |k| k.frame)
            .map_err(|_| KeyframeError::NoKeyAt { frame })?;
        let mut h = self.keys.handles(i).unwrap_or_default();
        let old = core::mem::replace(&mut h.continuity, continuity);
        self.keys.set_handles(frame, h)?;
        Ok(old)
    }

    /// See [`Track::move_handle`].
    pub fn move_handle(
        &mut self,
        frame: u32,
        component: usize,
        side: Side,
        dt: f32,
        dv: f32,
    ) -> Result<KeySides, KeyframeError> {
        let r = self.keys.move_handle(frame, component, side, dt, dv)?;
        self.invalidate();
        Ok(r)
    }

    /// Removes every key.
    pub fn clear(&mut self) {
        self.keys.clear();
        self.invalidate();
    }

    /// True when the position's x and y are sampled from the keys' graph curves: a linear path timed by key
    /// times. On other paths and timing modes a `Timing::Bezier` key moves along the path linearly in time (as
    /// `Timing::Linear`), so a graph editor shows those curves read-only.
    pub fn graph_editable(&self) -> bool {
        self.is_plain()
    }

    /// True when sampling needs no path (linear by key times): the fast path.
    #[inline]
    fn is_plain(&self) -> bool {
        self.plain.0
    }

    fn cache(&self) -> Option<&PathCache> {
        self.cold
            .cache
            .0
            .get_or_init(|| {
                let keys: Vec<PathKey> = self.keys.keys().iter().map(|k| k.value).collect();
                let path = Path2::from_keys(self.path, &keys).ok()?;
                Some(Box::new(match self.cold.timing {
                    TranslationTiming::ByKeyTimes => PathCache::Path(path),
                    _ => PathCache::Even(Box::new(ConstantSpeed::new(path, ARC_LENGTH_ACCURACY))),
                }))
            })
            .as_deref()
    }

    /// Builds the cached path now (otherwise the first sample after an edit does).
    pub fn prepare(&self) {
        if !self.is_plain() {
            let _ = self.cache();
        }
    }

    /// Total path length (builds the cache), `None` when empty.
    pub fn path_length(&self) -> Option<f64> {
        let keys: Vec<PathKey> = self.keys.keys().iter().map(|k| k.value).collect();
        match self.cache() {
            Some(PathCache::Even(cs)) => Some(cs.length()),
            Some(PathCache::Path(p)) => Some(p.arclen(ARC_LENGTH_ACCURACY)),
            None => Path2::from_keys(self.path, &keys)
                .ok()
                .map(|p| p.arclen(ARC_LENGTH_ACCURACY)),
        }
    }

    /// The position at `frame`, or `None` when the track has no keys.
    #[inline]
    pub fn sample(&self, frame: f32) -> Option<Vec2> {
        if self.is_plain() {
            return self.keys.sample(frame).map(|k| k.position);
        }
        let keys = self.keys.keys();
        let first = keys.first()?;
        if keys.len() == 1 {
            return Some(first.value.position);
        }
        match (&self.cold.timing, self.cache()) {
            (TranslationTiming::ByKeyTimes, Some(PathCache::Path(path))) => {
                Some(match self.keys.segment(frame)? {
                    Segment::Hold(i) => keys[i].value.position,
                    Segment::Between { index, t } => {
                        path.eval(index, keys[index].timing.apply(t).clamp(0.0, 1.0))
                    }
                })
            }
            (TranslationTiming::ConstantSpeed, Some(PathCache::Even(cs))) => {
                let (f0, f1) = self.keys.frame_span()?;
                let span = (f1 - f0) as f32;
                let u = if span > 0.0 {
                    (frame - f0 as f32) / span
                } else {
                    1.0
                };
                Some(cs.sample_fraction(u))
            }
            (TranslationTiming::SpeedGraph(profile), Some(PathCache::Even(cs))) => {
                Some(cs.sample(profile.distance_at(frame)))
            }
            // Unreachable with validated keys; fall back to the key-time lerp rather than panic.
            _ => self.keys.sample(frame).map(|k| k.position),
        }
    }

    /// See [`Track::warm`].
    #[inline]
    pub fn warm(&self, frame: f32) -> u32 {
        if self.is_plain() {
            self.keys.warm(frame)
        } else {
            0
        }
    }

    /// See [`Track::warm_refs`].
    #[inline]
    pub(crate) fn warm_refs<'a>(&'a self, frame: f32, out: &mut [&'a u32], len: &mut usize) {
        if self.is_plain() {
            self.keys.warm_refs(frame, out, len);
        }
    }

    /// The same position as [`sample`](Self::sample), bit for bit, using the track's playback copy of its
    /// current segment on a linear path (see [`Track::sample_mut`]).
    #[inline(always)]
    pub fn sample_mut(&mut self, frame: f32) -> Option<Vec2> {
        if self.is_plain() {
            return self.keys.sample_mut(frame).map(|k| k.position);
        }
        self.sample(frame)
    }

    /// Heap bytes: key storage plus the cached path and arc-length table, if built (an estimate for the table:
    /// 48 bytes per piece plus per-segment data).
    pub fn heap_bytes(&self) -> usize {
        let boxed = core::mem::size_of::<Cold>();
        let cache = boxed
            + match self.cold.cache.0.get().and_then(|c| c.as_deref()) {
                Some(PathCache::Path(p)) => {
                    core::mem::size_of::<PathCache>() + p.segment_count() * 32
                }
                Some(PathCache::Even(cs)) => {
                    let segs = cs.path().segment_count();
                    core::mem::size_of::<ConstantSpeed>()
                        + segs * (32 + 32 + 8)
                        + cs.table().piece_count() * (48 + 4)
                }
                _ => 0,
            };
        self.keys.heap_bytes() + cache
    }
}

// The built-in channels' Bevy halves: the component, what a key records, what the entity shows
// now and what plays it. Translation, rotation and scale are played together by the plugin's
// transform sampler (one pass over `Transform`); the others by `registry::sample_channel`.

use bevy::ecs::world::EntityRef;
#[cfg(feature = "shapes")]
use bevy::prelude::DetectChangesMut;
use bevy::prelude::{App, Transform};
use inbetween_curves::channel::{FillSpec, RotationSpec, ScaleSpec, TranslationSpec, VerticesSpec};

use crate::track_set::{ChannelTrack, Pose, unwrap_near};

fn transform_of(entity: &EntityRef) -> Option<Transform> {
    entity.get::<Transform>().copied()
}

impl ChannelTrack for TranslationTrack {
    type Spec = TranslationSpec;
    type Value = PathKey;
    fn track(&self) -> &Track<PathKey> {
        self.keys()
    }
    fn with_track(&self, keys: Track<PathKey>) -> Self {
        // The kind was accepted once, so it is accepted again; keep the keys either way.
        TranslationTrack::from_track(keys.clone())
            .with_path_kind(self.path_kind())
            .unwrap_or_else(|_| TranslationTrack::from_track(keys))
            .with_timing_mode(self.timing_mode().clone())
    }
    fn current(entity: &EntityRef) -> Option<PathKey> {
        transform_of(entity).map(|t| PathKey::at(t.translation.truncate()))
    }
    fn write(entity: &mut bevy::ecs::world::EntityWorldMut, value: PathKey) {
        crate::registry::write_in_transform::<Self>(entity, value);
    }
    const IN_TRANSFORM: bool = true;
    fn pose_transform(t: &mut Transform, value: PathKey) {
        t.translation.x = value.position.x;
        t.translation.y = value.position.y;
    }
    fn sample_value(&self, frame: f32) -> Option<PathKey> {
        self.sample(frame).map(PathKey::at)
    }
    fn graph_editable(&self) -> bool {
        TranslationTrack::graph_editable(self)
    }
}

crate::registry::builtin_channel!(TranslationTrack);

impl ChannelTrack for RotationTrack {
    type Spec = RotationSpec;
    type Value = f32;
    fn track(&self) -> &Track<f32> {
        &self.0
    }
    fn with_track(&self, keys: Track<f32>) -> Self {
        RotationTrack(keys)
    }
    fn value_at(&self, frame: u32, pose: &Pose) -> Option<f32> {
        let angle = pose.get::<Self>()?;
        // Unwrapped next to its neighbour, so the turn to it is the short way.
        let reference = self
            .prev_key(frame)
            .or(self.next_key(frame))
            .map(|k| k.value);
        Some(reference.map_or(angle, |r| unwrap_near(angle, r)))
    }
    fn current(entity: &EntityRef) -> Option<f32> {
        transform_of(entity).map(|t| t.rotation.to_euler(bevy_math::EulerRot::ZYX).0)
    }
    fn write(entity: &mut bevy::ecs::world::EntityWorldMut, angle: f32) {
        crate::registry::write_in_transform::<Self>(entity, angle);
    }
    const IN_TRANSFORM: bool = true;
    fn pose_transform(t: &mut Transform, angle: f32) {
        t.rotation = bevy::math::Quat::from_rotation_z(angle);
    }
}

crate::registry::builtin_channel!(RotationTrack);

impl ChannelTrack for ScaleTrack {
    type Spec = ScaleSpec;
    type Value = Vec2;
    fn track(&self) -> &Track<Vec2> {
        &self.0
    }
    fn with_track(&self, keys: Track<Vec2>) -> Self {
        ScaleTrack(keys)
    }
    fn current(entity: &EntityRef) -> Option<Vec2> {
        transform_of(entity).map(|t| t.scale.truncate())
    }
    fn write(entity: &mut bevy::ecs::world::EntityWorldMut, s: Vec2) {
        crate::registry::write_in_transform::<Self>(entity, s);
    }
    const IN_TRANSFORM: bool = true;
    fn pose_transform(t: &mut Transform, s: Vec2) {
        t.scale.x = s.x;
        t.scale.y = s.y;
    }
}

crate::registry::builtin_channel!(ScaleTrack);

impl ChannelTrack for VerticesTrack {
    type Spec = VerticesSpec;
    type Value = [Vec2; 4];
    fn track(&self) -> &Track<[Vec2; 4]> {
        &self.0
    }
    fn with_track(&self, keys: Track<[Vec2; 4]>) -> Self {
        VerticesTrack(keys)
    }
    #[cfg(feature = "shapes")]
    fn current(entity: &EntityRef) -> Option<[Vec2; 4]> {
        match entity.get::<inbetween_shapes::Shape>()? {
            inbetween_shapes::Shape::Quad { vertices } => Some(*vertices),
            inbetween_shapes::Shape::Ellipse { .. } => None,
        }
    }
    #[cfg(feature = "shapes")]
    fn write(entity: &mut bevy::ecs::world::EntityWorldMut, value: Self::Value) {
        crate::registry::write_sampled::<Self>(entity, value);
    }
    #[cfg(feature = "shapes")]
    fn install(app: &mut App) {
        crate::registry::add_sampler::<Self>(app);
    }
}

crate::registry::builtin_channel!(VerticesTrack);

#[cfg(feature = "shapes")]
impl crate::registry::Sampled for VerticesTrack {
    type Target = inbetween_shapes::Shape;
    fn sample_mut(&mut self, frame: f32) -> Option<[Vec2; 4]> {
        self.0.sample_mut(frame)
    }
    fn apply(value: [Vec2; 4], target: &mut bevy::prelude::Mut<inbetween_shapes::Shape>) {
        // Only a quad has vertices; an unchanged quad is not marked changed (no mesh rebuild).
        if let inbetween_shapes::Shape::Quad { vertices } = target.bypass_change_detection()
            && *vertices != value
        {
            *vertices = value;
            target.set_changed();
        }
    }
}

impl ChannelTrack for FillTrack {
    type Spec = FillSpec;
    type Value = Srgba;
    fn track(&self) -> &Track<Srgba> {
        &self.0
    }
    fn with_track(&self, keys: Track<Srgba>) -> Self {
        FillTrack(keys)
    }
    #[cfg(feature = "shapes")]
    fn current(entity: &EntityRef) -> Option<Srgba> {
        let c = entity.get::<inbetween_shapes::Fill>()?.0.to_srgba();
        Some(Srgba::new(c.red, c.green, c.blue, c.alpha))
    }
    #[cfg(feature = "shapes")]
    fn write(entity: &mut bevy::ecs::world::EntityWorldMut, value: Self::Value) {
        crate::registry::write_sampled::<Self>(entity, value);
    }
    #[cfg(feature = "shapes")]
    fn install(app: &mut App) {
        crate::registry::add_sampler::<Self>(app);
    }
}

crate::registry::builtin_channel!(FillTrack);

#[cfg(feature = "shapes")]
impl crate::registry::Sampled for FillTrack {
    type Target = inbetween_shapes::Fill;
    fn sample_mut(&mut self, frame: f32) -> Option<Srgba> {
        self.0.sample_mut(frame)
    }
    fn apply(c: Srgba, target: &mut bevy::prelude::Mut<inbetween_shapes::Fill>) {
        target.set_if_neq(inbetween_shapes::Fill(bevy::color::Color::srgba(
            c.r, c.g, c.b, c.a,
        )));
    }
}
