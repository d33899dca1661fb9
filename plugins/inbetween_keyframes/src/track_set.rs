//! A shape's tracks as one value ([`TrackSet`]), and the one trait every channel's component
//! implements ([`ChannelTrack`]), so that key edits (record, delete, retime, merge, copy and
//! paste, set interpolation, graph edits) and moving tracks on and off entities are written
//! once for every channel. A set holds each channel's track type-erased ([`AnyTrack`]); the
//! channels an entity may carry are the registered ones ([`crate::registry`]).

use std::any::Any;
use std::collections::BTreeMap;

use bevy::ecs::system::EntityCommands;
use bevy::ecs::world::{EntityRef, EntityWorldMut};
use bevy::prelude::{App, Component, Transform};
use bevy::reflect::{GetTypeRegistration, TypePath};
use inbetween_curves::{Channel, ChannelSpec, HandleKind, KeySides, Side, Timing};

use crate::error::KeyframeError;
use crate::registry;
use crate::track::{GraphKey, HandleSet, Key, KeyRecord, Track, TrackValue};

/// What a shape looks like at one moment, channel by channel as numbers: the values a key
/// records ([`Pose::of`] reads them off an entity).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Pose(BTreeMap<Channel, Vec<f32>>);

impl Pose {
    /// No values.
    pub fn new() -> Self {
        Pose::default()
    }

    /// This pose with channel `C` at `value`.
    pub fn with<C: ChannelTrack>(mut self, value: C::Value) -> Self {
        self.set::<C>(value);
        self
    }

    /// Sets channel `C`'s value.
    pub fn set<C: ChannelTrack>(&mut self, value: C::Value) {
        self.0.insert(C::CHANNEL, value.components());
    }

    /// Channel `C`'s value, if the pose has one.
    pub fn get<C: ChannelTrack>(&self) -> Option<C::Value> {
        self.0
            .get(&C::CHANNEL)
            .map(|c| C::Value::from_components(c))
    }

    /// The numbers of `channel`'s value.
    pub fn numbers(&self, channel: Channel) -> Option<&[f32]> {
        self.0.get(&channel).map(Vec::as_slice)
    }

    /// The channels this pose has a value of, in the canonical order.
    pub fn channels(&self) -> impl Iterator<Item = Channel> + '_ {
        self.0.keys().copied()
    }

    /// Sets the numbers of `channel`'s value.
    pub fn set_numbers(&mut self, channel: Channel, numbers: Vec<f32>) {
        self.0.insert(channel, numbers);
    }

    /// What `entity` shows now, every registered channel that reads it ([`ChannelTrack::current`]).
    pub fn of(entity: &EntityRef) -> Pose {
        let mut pose = Pose::default();
        for entry in registry::entries() {
            if let Some(numbers) = (entry.current)(entity) {
                pose.0.insert(entry.info.channel, numbers);
            }
        }
        pose
    }
}

/// The angle equal to `angle` modulo a full turn that is nearest `reference`, so recording after a
/// key at 350 degrees a rotation shown as 10 degrees keys 370, a short turn, not a long one back.
pub fn unwrap_near(angle: f32, reference: f32) -> f32 {
    let tau = std::f32::consts::TAU;
    angle + ((reference - angle) / tau).round() * tau
}

/// The keyframe component of one channel: the Bevy half of a channel, beside its file half
/// ([`ChannelSpec`]). `app.register_channel::<C>()` ([`crate::RegisterChannel`]) makes the
/// format, the scene, the keyframe player and the editor know it.
pub trait ChannelTrack:
    Component + Clone + PartialEq + Default + core::fmt::Debug + GetTypeRegistration + TypePath
{
    /// The file's and the editor's half.
    type Spec: ChannelSpec;
    /// The channel.
    const CHANNEL: Channel = <Self::Spec as ChannelSpec>::CHANNEL;
    /// The value of a key.
    type Value: TrackValue;
    /// The keys.
    fn track(&self) -> &Track<Self::Value>;
    /// This track with other keys and its own settings (a translation track's path and timing
    /// mode).
    fn with_track(&self, keys: Track<Self::Value>) -> Self;
    /// The value a key at `frame` records of `pose` (`None`: this shape has no such value).
    fn value_at(&self, _frame: u32, pose: &Pose) -> Option<Self::Value> {
        pose.get::<Self>()
    }
    /// The value `entity` shows now, for [`Pose::of`] (`None`: it has none).
    fn current(_entity: &EntityRef) -> Option<Self::Value> {
        None
    }
    /// Shows `value` on `entity` as sampling does (the clip player's write, after it blends).
    fn write(_entity: &mut bevy::ecs::world::EntityWorldMut, _value: Self::Value) {}
    /// Whether this channel is a part of the local `Transform` (translation, rotation, scale,
    /// depth), shown with [`ChannelTrack::pose_transform`]: the clip player composes these into
    /// world transforms itself ([`crate::player`]).
    const IN_TRANSFORM: bool = false;
    /// Shows `value` on a local transform (channels that are [`ChannelTrack::IN_TRANSFORM`]).
    fn pose_transform(_transform: &mut Transform, _value: Self::Value) {}
    /// Adds what plays this channel (its sampling system) to `app`; called once per app.
    fn install(_app: &mut App) {}
    /// The value this track plays at `frame` (what the canvas shows).
    fn sample_value(&self, frame: f32) -> Option<Self::Value> {
        self.track().sample(frame)
    }
    /// Component `component` of the value this track plays at `frame`.
    fn sample_component(&self, component: usize, frame: f32) -> Option<f32> {
        self.sample_value(frame).map(|v| v.component(component))
    }
    /// Whether the graph curves are what plays (see [`crate::TranslationTrack::graph_editable`]).
    fn graph_editable(&self) -> bool {
        true
    }
}

/// A key's numbers, whichever channel: how a file's keys become a track with no code per
/// channel ([`crate::registry::ChannelEntry::from_keys`]).
#[derive(Clone, Debug, PartialEq)]
pub struct NumberKey {
    /// The frame.
    pub frame: u32,
    /// The value's components.
    pub value: Vec<f32>,
    /// How it leaves.
    pub timing: Timing,
    /// One graph handle pair per component (missing ones automatic).
    pub sides: Vec<KeySides>,
}

/// `base`'s settings with `keys` as numbers. A key given with its sides (as
/// [`AnyTrack::number_keys`] gives them) at the frame of one of `base`'s keys keeps what that key
/// carries besides its numbers (a translation key's path handles, its continuity); a key with
/// no sides is a new key, with automatic handles.
pub(crate) fn track_from_numbers<C: ChannelTrack>(
    base: &C,
    keys: Vec<NumberKey>,
) -> Result<C, KeyframeError> {
    let old: BTreeMap<u32, KeyRecord<C::Value>> =
        base.track().records().map(|r| (r.frame, r)).collect();
    let records = keys.into_iter().map(|k| {
        let carried = old.get(&k.frame).filter(|_| !k.sides.is_empty());
        let (mut value, mut handles) = carried.map_or_else(
            || (C::Value::zero(), Default::default()),
            |r| (r.value, r.handles),
        );
        for (i, x) in k.value.iter().enumerate() {
            value.set_component(i, *x);
        }
        for (slot, s) in handles.sides_mut().iter_mut().zip(k.sides) {
            *slot = s;
        }
        KeyRecord::new(Key::new(k.frame, value, k.timing), handles)
    });
    Ok(base.with_track(Track::from_records(records)?))
}

/// A channel's track, whichever channel: what a [`TrackSet`] holds. Implemented for every
/// [`ChannelTrack`]; each method is the typed operation on the keys.
pub trait AnyTrack: Send + Sync + 'static {
    /// The channel.
    fn channel(&self) -> Channel;
    /// A copy.
    fn clone_box(&self) -> Box<dyn AnyTrack>;
    /// Equal to `other` (the same channel and keys).
    fn same(&self, other: &dyn AnyTrack) -> bool;
    /// For `Debug`.
    fn fmt_debug(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result;
    /// The concrete component, to downcast.
    fn as_any(&self) -> &dyn Any;
    /// The same, to change.
    fn as_any_mut(&mut self) -> &mut dyn Any;
    /// The frames with a key.
    fn frames(&self) -> Vec<u32>;
    /// The timing of the key at `frame`.
    fn timing(&self, frame: u32) -> Option<Timing>;
    /// Records `pose` at `frame` (a key there is replaced, keeping its timing); `false` when
    /// the pose has no value for this channel.
    fn record(&mut self, frame: u32, pose: &Pose) -> bool;
    /// The keys with frames mapped by `f` (`None` drops a key; see [`TrackSet::retime`]).
    fn retimed(&self, f: &mut dyn FnMut(u32) -> Option<u32>) -> Option<Box<dyn AnyTrack>>;
    /// `ours` (this channel's, or none) with these keys inserted over them.
    fn merged_into(&self, ours: Option<&dyn AnyTrack>) -> Option<Box<dyn AnyTrack>>;
    /// Sets the timing of the keys at `frames`.
    fn set_timing(&mut self, frames: &[u32], timing: Timing);
    /// Sets every handle side of the keys at `frames`.
    fn set_handle_kinds(&mut self, frames: &[u32], kind: HandleKind);
    /// One graph edit ([`TrackSet::edit_graph`]).
    fn edit_graph(&mut self, edit: GraphEdit) -> Result<(), KeyframeError>;
    /// The keys of one component as the graph draws them.
    fn graph_keys(&self, component: usize) -> Vec<GraphKey>;
    /// Component `component` as it plays at `frame`.
    fn sample_component(&self, component: usize, frame: f32) -> Option<f32>;
    /// The value as it plays at `frame`, its numbers into `out` (as many as both have); nothing
    /// written where the track plays nothing.
    fn sample_into(&self, frame: f32, out: &mut [f32]);
    /// Whether the graph curves are what plays.
    fn graph_editable(&self) -> bool;
    /// How many numbers a value has.
    fn component_count(&self) -> usize;
    /// `(frame, component value)` of every key.
    fn component_keys(&self, component: usize) -> Vec<(u32, f32)>;
    /// Sets component `component` of the key at `frame` to `f(old)`; `false` (unchanged) when
    /// there is no key, `f` refuses or the track does.
    fn map_component(
        &mut self,
        component: usize,
        frame: u32,
        f: &dyn Fn(f32) -> Option<f32>,
    ) -> bool;
    /// Adds a key at `frame` holding the value played there (leaving as its nearest key);
    /// `false` when a key is there or the played value is not finite.
    fn insert_sampled(&mut self, frame: u32) -> bool;
    /// Every key as numbers.
    fn number_keys(&self) -> Vec<NumberKey>;
    /// This track's settings with other keys, as numbers (refused as
    /// [`Track::from_records`] refuses).
    fn with_number_keys(&self, keys: Vec<NumberKey>) -> Result<Box<dyn AnyTrack>, KeyframeError>;
    /// Inserts the component on `entity`.
    fn insert_on(&self, entity: &mut EntityWorldMut);
    /// Inserts the component with `commands`.
    fn insert_with(&self, commands: &mut EntityCommands);
}

impl std::fmt::Debug for dyn AnyTrack {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.fmt_debug(f)
    }
}

/// `keys` with each key's frame mapped by `f` (`None` drops the key); keys landing on one frame
/// merge, the last wins. `None` when no key is left.
fn retimed<T: TrackValue>(
    keys: &Track<T>,
    f: &mut dyn FnMut(u32) -> Option<u32>,
) -> Option<Track<T>> {
    // Keys carry their handles; a later key landing on an earlier one's frame wins, as an insert would.
    let moved: Vec<KeyRecord<T>> = keys
        .records()
        .filter_map(|mut r| {
            r.frame = f(r.frame)?;
            Some(r)
        })
        .collect();
    let out = Track::from_records(moved).ok()?;
    (!out.is_empty()).then_some(out)
}

impl<C: ChannelTrack> AnyTrack for C {
    fn channel(&self) -> Channel {
        C::CHANNEL
    }
    fn clone_box(&self) -> Box<dyn AnyTrack> {
        Box::new(self.clone())
    }
    fn same(&self, other: &dyn AnyTrack) -> bool {
        other.as_any().downcast_ref::<C>() == Some(self)
    }
    fn fmt_debug(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Debug::fmt(self, f)
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
    fn frames(&self) -> Vec<u32> {
        self.track().keys().iter().map(|k| k.frame).collect()
    }
    fn timing(&self, frame: u32) -> Option<Timing> {
        self.track().get(frame).map(|k| k.timing)
    }
    fn record(&mut self, frame: u32, pose: &Pose) -> bool {
        let Some(value) = self.value_at(frame, pose) else {
            return false;
        };
        let timing = self.track().get(frame).map_or(Timing::Linear, |k| k.timing);
        let mut keys = self.track().clone();
        let _ = keys.insert(Key::new(frame, value, timing));
        *self = self.with_track(keys);
        true
    }
    fn retimed(&self, f: &mut dyn FnMut(u32) -> Option<u32>) -> Option<Box<dyn AnyTrack>> {
        Some(Box::new(self.with_track(retimed(self.track(), f)?)))
    }
    fn merged_into(&self, ours: Option<&dyn AnyTrack>) -> Option<Box<dyn AnyTrack>> {
        let ours = ours.and_then(|o| o.as_any().downcast_ref::<C>());
        let base = ours.unwrap_or(self);
        // Theirs after ours: where both have a key, theirs wins, handles and all.
        let mine = ours.into_iter().flat_map(|t| t.track().records());
        let keys = Track::from_records(mine.chain(self.track().records())).ok()?;
        (!keys.is_empty()).then(|| Box::new(base.with_track(keys)) as Box<dyn AnyTrack>)
    }
    fn set_timing(&mut self, frames: &[u32], timing: Timing) {
        let mut keys = self.track().clone();
        for &frame in frames {
            let _ = keys.set_timing(frame, timing);
        }
        *self = self.with_track(keys);
    }
    fn set_handle_kinds(&mut self, frames: &[u32], kind: HandleKind) {
        let mut keys = self.track().clone();
        for &frame in frames {
            let _ = keys.set_handle_kinds(frame, kind);
        }
        *self = self.with_track(keys);
    }
    fn edit_graph(&mut self, edit: GraphEdit) -> Result<(), KeyframeError> {
        let mut keys = self.track().clone();
        match edit {
            GraphEdit::MoveHandle {
                frame,
                component,
                side,
                dt,
                dv,
            } => keys.move_handle(frame, component, side, dt, dv).map(drop)?,
            GraphEdit::SetHandleKind {
                frame,
                component,
                side,
                kind,
            } => keys
                .set_handle_kind(frame, component, side, kind)
                .map(drop)?,
            GraphEdit::SetComponent {
                frame,
                component,
                value,
            } => keys.set_component(frame, component, value).map(drop)?,
            GraphEdit::SetTiming { frame, timing } => keys.set_timing(frame, timing).map(drop)?,
        }
        *self = self.with_track(keys);
        Ok(())
    }
    fn graph_keys(&self, component: usize) -> Vec<GraphKey> {
        self.track().graph_keys(component)
    }
    fn sample_component(&self, component: usize, frame: f32) -> Option<f32> {
        ChannelTrack::sample_component(self, component, frame)
    }
    fn sample_into(&self, frame: f32, out: &mut [f32]) {
        if let Some(value) = ChannelTrack::sample_value(self, frame) {
            let count = <C::Value as TrackValue>::component_names().len();
            for (i, x) in out.iter_mut().enumerate().take(count) {
                *x = value.component(i);
            }
        }
    }
    fn graph_editable(&self) -> bool {
        ChannelTrack::graph_editable(self)
    }
    fn component_count(&self) -> usize {
        <C::Value as TrackValue>::component_names().len()
    }
    fn component_keys(&self, component: usize) -> Vec<(u32, f32)> {
        self.track()
            .keys()
            .iter()
            .map(|k| (k.frame, k.value.component(component)))
            .collect()
    }
    fn map_component(
        &mut self,
        component: usize,
        frame: u32,
        f: &dyn Fn(f32) -> Option<f32>,
    ) -> bool {
        let Some(key) = self.track().get(frame) else {
            return false;
        };
        let mut value = key.value;
        let Some(v) = f(value.component(component)) else {
            return false;
        };
        value.set_component(component, v);
        let mut keys = self.track().clone();
        if keys.set_value(frame, value).is_err() {
            return false;
        }
        *self = self.with_track(keys);
        true
    }
    fn insert_sampled(&mut self, frame: u32) -> bool {
        let track = self.track();
        if track.get(frame).is_some() {
            return false;
        }
        // The nearest key's value with every component set to the played one, so a
        // translation key keeps its path handles.
        let Some(near) = track.prev_key(frame).or(track.next_key(frame)).copied() else {
            return false;
        };
        let mut value = near.value;
        for i in 0..AnyTrack::component_count(self) {
            match ChannelTrack::sample_component(self, i, frame as f32) {
                Some(v) if v.is_finite() => value.set_component(i, v),
                _ => return false,
            }
        }
        let mut keys = track.clone();
        // The new key copies its neighbour (frame changed, value as sampled), so whatever a
        // key carries besides its value comes along.
        if keys
            .insert(Key {
                frame,
                value,
                ..near
            })
            .is_err()
        {
            return false;
        }
        *self = self.with_track(keys);
        true
    }
    fn number_keys(&self) -> Vec<NumberKey> {
        self.track()
            .records()
            .map(|k| NumberKey {
                frame: k.frame,
                value: k.value.components(),
                timing: k.timing,
                sides: k.handles.sides().to_vec(),
            })
            .collect()
    }
    fn with_number_keys(&self, keys: Vec<NumberKey>) -> Result<Box<dyn AnyTrack>, KeyframeError> {
        Ok(Box::new(track_from_numbers(self, keys)?))
    }
    fn insert_on(&self, entity: &mut EntityWorldMut) {
        entity.insert(self.clone());
    }
    fn insert_with(&self, commands: &mut EntityCommands) {
        commands.insert(self.clone());
    }
}

/// The track components of an entity, as a query reads them ([`TrackSet::of`]): the entity,
/// so every registered channel is seen (read-only access to every component, so it is for
/// `World::query` rather than a system that writes anything).
pub type TrackData = EntityRef<'static>;

/// All tracks of one shape, by channel. A channel without a track is not animated.
#[derive(Default)]
pub struct TrackSet(BTreeMap<Channel, Box<dyn AnyTrack>>);

impl Clone for TrackSet {
    fn clone(&self) -> Self {
        TrackSet(self.0.iter().map(|(c, t)| (*c, t.clone_box())).collect())
    }
}

impl PartialEq for TrackSet {
    fn eq(&self, other: &Self) -> bool {
        self.0.len() == other.0.len()
            && self
                .0
                .iter()
                .zip(&other.0)
                .all(|((a, x), (b, y))| a == b && x.same(y.as_ref()))
    }
}

impl std::fmt::Debug for TrackSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_map().entries(self.0.iter()).finish()
    }
}

impl TrackSet {
    /// The track of channel `C`.
    pub fn get<C: ChannelTrack>(&self) -> Option<&C> {
        self.0.get(&C::CHANNEL)?.as_any().downcast_ref::<C>()
    }

    /// The track of channel `C`, to change.
    pub fn get_mut<C: ChannelTrack>(&mut self) -> Option<&mut C> {
        self.0
            .get_mut(&C::CHANNEL)?
            .as_any_mut()
            .downcast_mut::<C>()
    }

    /// Takes channel `C`'s track out of the set.
    pub fn take<C: ChannelTrack>(&mut self) -> Option<C> {
        let t = self.get::<C>().cloned();
        self.0.remove(&C::CHANNEL);
        t
    }

    /// This set with `track` as its channel's track.
    pub fn with<C: ChannelTrack>(mut self, track: C) -> Self {
        self.put(track);
        self
    }

    /// Sets `track` as its channel's track (kept even with no keys, as a file may have it).
    pub fn put<C: ChannelTrack>(&mut self, track: C) {
        self.0.insert(C::CHANNEL, Box::new(track));
    }

    /// The track of `channel`, whichever it is.
    pub fn track(&self, channel: Channel) -> Option<&dyn AnyTrack> {
        self.0.get(&channel).map(|t| t.as_ref())
    }

    /// The track of `channel`, to change.
    pub fn track_mut(&mut self, channel: Channel) -> Option<&mut (dyn AnyTrack + 'static)> {
        self.0.get_mut(&channel).map(|t| t.as_mut())
    }

    /// Sets a type-erased track (the registry's conversions).
    pub fn put_any(&mut self, track: Box<dyn AnyTrack>) {
        self.0.insert(track.channel(), track);
    }

    /// True when no channel is animated.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Whether `channel` is animated.
    pub fn has(&self, channel: Channel) -> bool {
        self.0.contains_key(&channel)
    }

    /// The animated channels, in the canonical order.
    pub fn channels(&self) -> Vec<Channel> {
        self.0.keys().copied().collect()
    }

    /// The frames that have a key in `channel`.
    pub fn frames(&self, channel: Channel) -> Vec<u32> {
        self.track(channel).map_or_else(Vec::new, |t| t.frames())
    }

    /// Every frame with a key in any channel, sorted, once each.
    pub fn all_frames(&self) -> Vec<u32> {
        let mut frames: Vec<u32> = self.0.values().flat_map(|t| t.frames()).collect();
        frames.sort_unstable();
        frames.dedup();
        frames
    }

    /// The timing of the key at `frame` in `channel`.
    pub fn timing(&self, channel: Channel, frame: u32) -> Option<Timing> {
        self.track(channel)?.timing(frame)
    }

    /// Records `pose` at `frame` in `channels` (creating tracks as needed); a key already at that
    /// frame is replaced, keeping its interpolation. A channel the shape has no value for
    /// (vertices of an ellipse) stays unanimated.
    pub fn record(&mut self, frame: u32, pose: &Pose, channels: &[Channel]) {
        for &channel in channels {
            let mut track = match self.0.remove(&channel) {
                Some(t) => t,
                None => match registry::entry(channel) {
                    Some(entry) => (entry.empty)(),
                    None => continue,
                },
            };
            track.record(frame, pose);
            if !track.frames().is_empty() {
                self.0.insert(channel, track);
            }
        }
    }

    /// Stops animating `channel`.
    pub fn remove(&mut self, channel: Channel) {
        self.0.remove(&channel);
    }

    /// Maps the key frames of one channel by `f` (`None` drops the key). Keys that land on one
    /// frame merge (the last wins); a track left empty is removed.
    pub fn retime(&mut self, channel: Channel, f: &mut dyn FnMut(u32) -> Option<u32>) {
        let Some(track) = self.0.remove(&channel) else {
            return;
        };
        if let Some(t) = track.retimed(f) {
            self.0.insert(channel, t);
        }
    }

    /// This set with `other`'s keys of `channel` inserted over its own (its settings kept, or
    /// `other`'s when this set does not animate the channel).
    pub fn merged(mut self, channel: Channel, other: &TrackSet) -> TrackSet {
        let Some(theirs) = other.track(channel) else {
            return self;
        };
        match theirs.merged_into(self.track(channel)) {
            Some(t) => {
                self.0.insert(channel, t);
            }
            None => {
                self.0.remove(&channel);
            }
        }
        self
    }

    /// Deletes the keys at `frames` in `channel`.
    pub fn delete(&mut self, channel: Channel, frames: &[u32]) {
        self.retime(channel, &mut |f| (!frames.contains(&f)).then_some(f));
    }

    /// Moves the keys at `frames` in `channel` by `delta` frames (clamped at frame 0); a moved key
    /// landing on a key that stays replaces it.
    pub fn shift(&mut self, channel: Channel, frames: &[u32], delta: i64) {
        // Keys that stay go first, so moved keys win where they land.
        let mut staying = self.clone();
        staying.retime(channel, &mut |f| (!frames.contains(&f)).then_some(f));
        let mut moving = self.clone();
        moving.retime(channel, &mut |f| {
            frames
                .contains(&f)
                .then(|| (f as i64 + delta).clamp(0, u32::MAX as i64) as u32)
        });
        *self = staying.merged(channel, &moving);
    }

    /// The keys at `frames` of every channel, as a set of their own (for copy).
    pub fn extract(&self, frames: &[(Channel, u32)]) -> TrackSet {
        let mut out = self.clone();
        for channel in self.channels() {
            let keep: Vec<u32> = frames
                .iter()
                .filter(|(c, _)| *c == channel)
                .map(|(_, f)| *f)
                .collect();
            out.retime(channel, &mut |f| keep.contains(&f).then_some(f));
        }
        out
    }

    /// Pastes `clip` with its first key at `frame`, over this set's keys.
    pub fn paste(&mut self, clip: &TrackSet, frame: u32) {
        let Some(first) = clip.all_frames().first().copied() else {
            return;
        };
        let delta = frame as i64 - first as i64;
        let mut moved = clip.clone();
        for channel in clip.channels() {
            moved.retime(channel, &mut |f| {
                Some((f as i64 + delta).clamp(0, u32::MAX as i64) as u32)
            });
            *self = std::mem::take(self).merged(channel, &moved);
        }
    }

    /// Sets how the keys at `frames` of `channel` leave for the next key.
    pub fn set_timing(&mut self, channel: Channel, frames: &[u32], timing: Timing) {
        if let Some(t) = self.track_mut(channel) {
            t.set_timing(frames, timing);
        }
    }

    /// Sets every handle side of the keys at `frames` of `channel` to `kind` (see
    /// [`Track::set_handle_kinds`]); frames with no key are skipped.
    pub fn set_handle_kinds(&mut self, channel: Channel, frames: &[u32], kind: HandleKind) {
        if let Some(t) = self.track_mut(channel) {
            t.set_handle_kinds(frames, kind);
        }
    }

    /// One edit of one key's graph data in `channel`, whichever channel it is: the panel's entry point.
    /// Errors as the [`Track`] method it calls; no track is [`KeyframeError::NoKeyAt`]. The set is unchanged
    /// on error.
    pub fn edit_graph(&mut self, channel: Channel, edit: GraphEdit) -> Result<(), KeyframeError> {
        match self.track_mut(channel) {
            Some(t) => t.edit_graph(edit),
            None => Err(KeyframeError::NoKeyAt {
                frame: edit.frame(),
            }),
        }
    }

    /// The names of `channel`'s value components (the graph's channel tree), in index order.
    pub fn component_names(channel: Channel) -> &'static [&'static str] {
        inbetween_curves::channel::info(channel).map_or(&[], |c| c.components)
    }

    /// Every key of component `component` of `channel` as the graph draws it (empty when not animated).
    pub fn graph_keys(&self, channel: Channel, component: usize) -> Vec<GraphKey> {
        self.track(channel)
            .map_or_else(Vec::new, |t| t.graph_keys(component))
    }

    /// Component `component` of `channel` as it plays at `frame` (the curve to draw), `None` when not
    /// animated.
    pub fn sample_component(&self, channel: Channel, component: usize, frame: f32) -> Option<f32> {
        self.track(channel)?.sample_component(component, frame)
    }

    /// Whether `channel`'s graph curves are what plays, so handles may be edited (false for a translation
    /// on a curved path or another timing mode; see [`crate::TranslationTrack::graph_editable`]). False when not
    /// animated.
    pub fn graph_editable(&self, channel: Channel) -> bool {
        self.track(channel).is_some_and(|t| t.graph_editable())
    }

    /// Reads the tracks of an entity (every registered channel).
    pub fn of(entity: &EntityRef) -> TrackSet {
        let mut set = TrackSet::default();
        for entry in registry::entries() {
            if let Some(t) = (entry.read)(entity) {
                set.0.insert(entry.info.channel, t);
            }
        }
        set
    }

    /// Puts these tracks on an entity: each animated channel's component inserted, the other
    /// registered channels' removed.
    pub fn write_to(&self, entity: &mut EntityWorldMut) {
        for entry in registry::entries() {
            match self.0.get(&entry.info.channel) {
                Some(t) => t.insert_on(entity),
                None => (entry.remove)(entity),
            }
        }
    }

    /// Inserts the animated channels' components with `commands` (spawning a document).
    pub fn insert_with(self, commands: &mut EntityCommands) {
        for t in self.0.values() {
            t.insert_with(commands);
        }
    }
}

/// One edit of one key's graph data ([`TrackSet::edit_graph`]): what a graph panel turns a gesture into.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GraphEdit {
    /// [`Track::move_handle`].
    MoveHandle {
        /// The key's frame.
        frame: u32,
        /// The value component.
        component: usize,
        /// Which handle.
        side: Side,
        /// New offset in frames from the key.
        dt: f32,
        /// New offset in value units from the key.
        dv: f32,
    },
    /// [`Track::set_handle_kind`].
    SetHandleKind {
        /// The key's frame.
        frame: u32,
        /// The value component.
        component: usize,
        /// Which side.
        side: Side,
        /// The new kind.
        kind: HandleKind,
    },
    /// [`Track::set_component`]: a key moved in value.
    SetComponent {
        /// The key's frame.
        frame: u32,
        /// The value component.
        component: usize,
        /// The new value.
        value: f32,
    },
    /// [`Track::set_timing`]: the segment's interpolation.
    SetTiming {
        /// The key's frame.
        frame: u32,
        /// The new timing.
        timing: Timing,
    },
}

impl GraphEdit {
    /// The frame of the key edited.
    pub fn frame(&self) -> u32 {
        match *self {
            GraphEdit::MoveHandle { frame, .. }
            | GraphEdit::SetHandleKind { frame, .. }
            | GraphEdit::SetComponent { frame, .. }
            | GraphEdit::SetTiming { frame, .. } => frame,
        }
    }
}
