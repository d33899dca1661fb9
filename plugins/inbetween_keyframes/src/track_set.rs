//! A shape's tracks as one value ([`TrackSet`]), and the one trait every channel's component
//! implements ([`ChannelTrack`]), so that key edits (record, delete, retime, merge, copy and
//! paste, set interpolation) and moving tracks on and off entities are written once for every
//! channel. Adding a channel is a component, its `ChannelTrack` impl, a field here and one arm
//! in [`dispatch`].

use bevy::ecs::system::EntityCommands;
use bevy::ecs::world::{EntityRef, EntityWorldMut};
use bevy::prelude::{Component, Entity, Query};
use bevy_math::Vec2;
use inbetween_curves::{Channel, HandleKind, PathKey, Side, Srgba, Timing};

use crate::channels::{FillTrack, RotationTrack, ScaleTrack, TranslationTrack, VerticesTrack};
use crate::error::KeyframeError;
use crate::track::{GraphKey, Key, KeyRecord, Track, TrackValue};

/// What a shape looks like at one moment: the values a key records.
#[derive(Clone, Debug, PartialEq)]
pub struct Pose {
    /// Pivot position.
    pub translation: Vec2,
    /// Rotation angle, radians.
    pub rotation: f32,
    /// Scale.
    pub scale: Vec2,
    /// Quad vertices (ellipses have none).
    pub vertices: Option<[Vec2; 4]>,
    /// Fill.
    pub fill: Srgba,
}

/// The angle equal to `angle` modulo a full turn that is nearest `reference`, so recording after a
/// key at 350 degrees a rotation shown as 10 degrees keys 370, a short turn, not a long one back.
pub fn unwrap_near(angle: f32, reference: f32) -> f32 {
    let tau = std::f32::consts::TAU;
    angle + ((reference - angle) / tau).round() * tau
}

/// The keyframe component of one channel.
pub trait ChannelTrack: Component + Clone + PartialEq + Default {
    /// The channel.
    const CHANNEL: Channel;
    /// The value of a key.
    type Value: TrackValue;
    /// The keys.
    fn track(&self) -> &Track<Self::Value>;
    /// This track with other keys and its own settings (a translation track's path and timing
    /// mode).
    fn with_track(&self, keys: Track<Self::Value>) -> Self;
    /// The value a key at `frame` records of `pose` (`None`: this shape has no such value).
    fn value_at(&self, frame: u32, pose: &Pose) -> Option<Self::Value>;
    /// The track's place in a set.
    fn slot(set: &TrackSet) -> &Option<Self>;
    /// The track's place in a set, to change.
    fn slot_mut(set: &mut TrackSet) -> &mut Option<Self>;
    /// Component `component` of the value this track plays at `frame` (what the canvas shows).
    fn sample_component(&self, component: usize, frame: f32) -> Option<f32> {
        self.track().sample(frame).map(|v| v.component(component))
    }
    /// Whether the graph curves are what plays (see [`TranslationTrack::graph_editable`]).
    fn graph_editable(&self) -> bool {
        true
    }
}

impl ChannelTrack for TranslationTrack {
    const CHANNEL: Channel = Channel::Translation;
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
    fn value_at(&self, _frame: u32, pose: &Pose) -> Option<PathKey> {
        Some(PathKey::at(pose.translation))
    }
    fn sample_component(&self, component: usize, frame: f32) -> Option<f32> {
        self.sample(frame).map(|p| p.component(component))
    }
    fn graph_editable(&self) -> bool {
        TranslationTrack::graph_editable(self)
    }
    fn slot(set: &TrackSet) -> &Option<Self> {
        &set.translation
    }
    fn slot_mut(set: &mut TrackSet) -> &mut Option<Self> {
        &mut set.translation
    }
}

impl ChannelTrack for RotationTrack {
    const CHANNEL: Channel = Channel::Rotation;
    type Value = f32;
    fn track(&self) -> &Track<f32> {
        &self.0
    }
    fn with_track(&self, keys: Track<f32>) -> Self {
        RotationTrack(keys)
    }
    fn value_at(&self, frame: u32, pose: &Pose) -> Option<f32> {
        // Unwrapped next to its neighbour, so the turn to it is the short way.
        let reference = self
            .prev_key(frame)
            .or(self.next_key(frame))
            .map(|k| k.value);
        Some(reference.map_or(pose.rotation, |r| unwrap_near(pose.rotation, r)))
    }
    fn slot(set: &TrackSet) -> &Option<Self> {
        &set.rotation
    }
    fn slot_mut(set: &mut TrackSet) -> &mut Option<Self> {
        &mut set.rotation
    }
}

impl ChannelTrack for ScaleTrack {
    const CHANNEL: Channel = Channel::Scale;
    type Value = Vec2;
    fn track(&self) -> &Track<Vec2> {
        &self.0
    }
    fn with_track(&self, keys: Track<Vec2>) -> Self {
        ScaleTrack(keys)
    }
    fn value_at(&self, _frame: u32, pose: &Pose) -> Option<Vec2> {
        Some(pose.scale)
    }
    fn slot(set: &TrackSet) -> &Option<Self> {
        &set.scale
    }
    fn slot_mut(set: &mut TrackSet) -> &mut Option<Self> {
        &mut set.scale
    }
}

impl ChannelTrack for VerticesTrack {
    const CHANNEL: Channel = Channel::Vertices;
    type Value = [Vec2; 4];
    fn track(&self) -> &Track<[Vec2; 4]> {
        &self.0
    }
    fn with_track(&self, keys: Track<[Vec2; 4]>) -> Self {
        VerticesTrack(keys)
    }
    fn value_at(&self, _frame: u32, pose: &Pose) -> Option<[Vec2; 4]> {
        pose.vertices
    }
    fn slot(set: &TrackSet) -> &Option<Self> {
        &set.vertices
    }
    fn slot_mut(set: &mut TrackSet) -> &mut Option<Self> {
        &mut set.vertices
    }
}

impl ChannelTrack for FillTrack {
    const CHANNEL: Channel = Channel::Fill;
    type Value = Srgba;
    fn track(&self) -> &Track<Srgba> {
        &self.0
    }
    fn with_track(&self, keys: Track<Srgba>) -> Self {
        FillTrack(keys)
    }
    fn value_at(&self, _frame: u32, pose: &Pose) -> Option<Srgba> {
        Some(pose.fill)
    }
    fn slot(set: &TrackSet) -> &Option<Self> {
        &set.fill
    }
    fn slot_mut(set: &mut TrackSet) -> &mut Option<Self> {
        &mut set.fill
    }
}

/// The track components of an entity, as a system queries them (see [`tracks_in`]).
pub type TrackData = (
    Option<&'static TranslationTrack>,
    Option<&'static RotationTrack>,
    Option<&'static ScaleTrack>,
    Option<&'static VerticesTrack>,
    Option<&'static FillTrack>,
);

/// A query of shapes' tracks.
pub type TrackQuery<'w, 's> = Query<'w, 's, TrackData>;

/// The tracks of `entity` through a [`TrackQuery`] (empty for an entity it does not match).
pub fn tracks_in(query: &TrackQuery, entity: Entity) -> TrackSet {
    query
        .get(entity)
        .map_or_else(|_| TrackSet::default(), TrackSet::from_item)
}

/// Work to do on the track of one channel, whichever it is.
pub trait ChannelVisitor {
    /// What the work gives back.
    type Output;
    /// Does the work on channel `C`.
    fn visit<C: ChannelTrack>(self) -> Self::Output;
}

/// Runs `visitor` on the component type of `channel`: the one place that maps channels to
/// components.
pub fn dispatch<V: ChannelVisitor>(channel: Channel, visitor: V) -> V::Output {
    match channel {
        Channel::Translation => visitor.visit::<TranslationTrack>(),
        Channel::Rotation => visitor.visit::<RotationTrack>(),
        Channel::Scale => visitor.visit::<ScaleTrack>(),
        Channel::Vertices => visitor.visit::<VerticesTrack>(),
        Channel::Fill => visitor.visit::<FillTrack>(),
    }
}

/// All tracks of one shape. `None`: the channel is not animated.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct TrackSet {
    /// Position keys.
    pub translation: Option<TranslationTrack>,
    /// Rotation keys.
    pub rotation: Option<RotationTrack>,
    /// Scale keys.
    pub scale: Option<ScaleTrack>,
    /// Vertex keys (quads).
    pub vertices: Option<VerticesTrack>,
    /// Fill keys.
    pub fill: Option<FillTrack>,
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

impl TrackSet {
    /// The track of channel `C`.
    pub fn get<C: ChannelTrack>(&self) -> Option<&C> {
        C::slot(self).as_ref()
    }

    /// True when no channel is animated.
    pub fn is_empty(&self) -> bool {
        Channel::ALL.iter().all(|c| !self.has(*c))
    }

    /// Whether `channel` is animated.
    pub fn has(&self, channel: Channel) -> bool {
        struct Has<'a>(&'a TrackSet);
        impl ChannelVisitor for Has<'_> {
            type Output = bool;
            fn visit<C: ChannelTrack>(self) -> bool {
                C::slot(self.0).is_some()
            }
        }
        dispatch(channel, Has(self))
    }

    /// The animated channels, in the canonical order.
    pub fn channels(&self) -> Vec<Channel> {
        Channel::ALL.into_iter().filter(|c| self.has(*c)).collect()
    }

    /// The frames that have a key in `channel`.
    pub fn frames(&self, channel: Channel) -> Vec<u32> {
        struct Frames<'a>(&'a TrackSet);
        impl ChannelVisitor for Frames<'_> {
            type Output = Vec<u32>;
            fn visit<C: ChannelTrack>(self) -> Vec<u32> {
                C::slot(self.0).as_ref().map_or_else(Vec::new, |t| {
                    t.track().keys().iter().map(|k| k.frame).collect()
                })
            }
        }
        dispatch(channel, Frames(self))
    }

    /// Every frame with a key in any channel, sorted, once each.
    pub fn all_frames(&self) -> Vec<u32> {
        let mut frames: Vec<u32> = Channel::ALL.iter().flat_map(|c| self.frames(*c)).collect();
        frames.sort_unstable();
        frames.dedup();
        frames
    }

    /// The timing of the key at `frame` in `channel`.
    pub fn timing(&self, channel: Channel, frame: u32) -> Option<Timing> {
        struct Get<'a>(&'a TrackSet, u32);
        impl ChannelVisitor for Get<'_> {
            type Output = Option<Timing>;
            fn visit<C: ChannelTrack>(self) -> Option<Timing> {
                C::slot(self.0)
                    .as_ref()
                    .and_then(|t| t.track().get(self.1))
                    .map(|k| k.timing)
            }
        }
        dispatch(channel, Get(self, frame))
    }

    /// Records `pose` at `frame` in `channels` (creating tracks as needed); a key already at that
    /// frame is replaced, keeping its interpolation.
    pub fn record(&mut self, frame: u32, pose: &Pose, channels: &[Channel]) {
        struct Record<'a>(&'a mut TrackSet, u32, &'a Pose);
        impl ChannelVisitor for Record<'_> {
            type Output = ();
            fn visit<C: ChannelTrack>(self) {
                let Record(set, frame, pose) = self;
                let track = C::slot_mut(set).get_or_insert_with(C::default);
                let Some(value) = track.value_at(frame, pose) else {
                    return;
                };
                let timing = track
                    .track()
                    .get(frame)
                    .map_or(Timing::Linear, |k| k.timing);
                let mut keys = track.track().clone();
                let _ = keys.insert(Key::new(frame, value, timing));
                *track = track.with_track(keys);
            }
        }
        for &channel in channels {
            dispatch(channel, Record(self, frame, pose));
            // A channel the shape has no value for (vertices of an ellipse) stays unanimated.
            if !self.has(channel) || self.frames(channel).is_empty() {
                self.remove(channel);
            }
        }
    }

    /// Stops animating `channel`.
    pub fn remove(&mut self, channel: Channel) {
        struct Remove<'a>(&'a mut TrackSet);
        impl ChannelVisitor for Remove<'_> {
            type Output = ();
            fn visit<C: ChannelTrack>(self) {
                *C::slot_mut(self.0) = None;
            }
        }
        dispatch(channel, Remove(self));
    }

    /// Maps the key frames of one channel by `f` (`None` drops the key). Keys that land on one
    /// frame merge (the last wins); a track left empty is removed.
    pub fn retime(&mut self, channel: Channel, f: &mut dyn FnMut(u32) -> Option<u32>) {
        struct Retime<'a, 'f>(&'a mut TrackSet, &'f mut dyn FnMut(u32) -> Option<u32>);
        impl ChannelVisitor for Retime<'_, '_> {
            type Output = ();
            fn visit<C: ChannelTrack>(self) {
                let slot = C::slot_mut(self.0);
                *slot = slot
                    .as_ref()
                    .and_then(|t| Some(t.with_track(retimed(t.track(), self.1)?)));
            }
        }
        dispatch(channel, Retime(self, f));
    }

    /// This set with `other`'s keys of `channel` inserted over its own (its settings kept, or
    /// `other`'s when this set does not animate the channel).
    pub fn merged(mut self, channel: Channel, other: &TrackSet) -> TrackSet {
        struct Merge<'a>(&'a mut TrackSet, &'a TrackSet);
        impl ChannelVisitor for Merge<'_> {
            type Output = ();
            fn visit<C: ChannelTrack>(self) {
                let Some(theirs) = C::slot(self.1) else {
                    return;
                };
                let slot = C::slot_mut(self.0);
                let base = slot.clone().unwrap_or_else(|| theirs.clone());
                // Theirs after ours: where both have a key, theirs wins, handles and all.
                let ours = slot.iter().flat_map(|t| t.track().records());
                let Ok(keys) = Track::from_records(ours.chain(theirs.track().records())) else {
                    return;
                };
                *slot = (!keys.is_empty()).then(|| base.with_track(keys));
            }
        }
        dispatch(channel, Merge(&mut self, other));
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
        for channel in Channel::ALL {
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
        for channel in Channel::ALL {
            moved.retime(channel, &mut |f| {
                Some((f as i64 + delta).clamp(0, u32::MAX as i64) as u32)
            });
            *self = std::mem::take(self).merged(channel, &moved);
        }
    }

    /// Sets how the keys at `frames` of `channel` leave for the next key.
    pub fn set_timing(&mut self, channel: Channel, frames: &[u32], timing: Timing) {
        struct SetTiming<'a>(&'a mut TrackSet, &'a [u32], Timing);
        impl ChannelVisitor for SetTiming<'_> {
            type Output = ();
            fn visit<C: ChannelTrack>(self) {
                if let Some(t) = C::slot_mut(self.0) {
                    let mut keys = t.track().clone();
                    for &frame in self.1 {
                        let _ = keys.set_timing(frame, self.2);
                    }
                    *t = t.with_track(keys);
                }
            }
        }
        dispatch(channel, SetTiming(self, frames, timing));
    }

    /// Sets every handle side of the keys at `frames` of `channel` to `kind` (see
    /// [`Track::set_handle_kinds`]); frames with no key are skipped.
    pub fn set_handle_kinds(&mut self, channel: Channel, frames: &[u32], kind: HandleKind) {
        struct SetKinds<'a>(&'a mut TrackSet, &'a [u32], HandleKind);
        impl ChannelVisitor for SetKinds<'_> {
            type Output = ();
            fn visit<C: ChannelTrack>(self) {
                if let Some(t) = C::slot_mut(self.0) {
                    let mut keys = t.track().clone();
                    for &frame in self.1 {
                        let _ = keys.set_handle_kinds(frame, self.2);
                    }
                    *t = t.with_track(keys);
                }
            }
        }
        dispatch(channel, SetKinds(self, frames, kind));
    }

    /// One edit of one key's graph data in `channel`, whichever channel it is: the panel's entry point.
    /// Errors as the [`Track`] method it calls; no track is [`KeyframeError::NoKeyAt`]. The set is unchanged
    /// on error.
    pub fn edit_graph(&mut self, channel: Channel, edit: GraphEdit) -> Result<(), KeyframeError> {
        struct Edit<'a>(&'a mut TrackSet, GraphEdit);
        impl ChannelVisitor for Edit<'_> {
            type Output = Result<(), KeyframeError>;
            fn visit<C: ChannelTrack>(self) -> Result<(), KeyframeError> {
                let frame = self.1.frame();
                let Some(t) = C::slot_mut(self.0) else {
                    return Err(KeyframeError::NoKeyAt { frame });
                };
                let mut keys = t.track().clone();
                match self.1 {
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
                    GraphEdit::SetTiming { frame, timing } => {
                        keys.set_timing(frame, timing).map(drop)?
                    }
                }
                *t = t.with_track(keys);
                Ok(())
            }
        }
        dispatch(channel, Edit(self, edit))
    }

    /// The names of `channel`'s value components (the graph's channel tree), in index order.
    pub fn component_names(channel: Channel) -> &'static [&'static str] {
        struct Names;
        impl ChannelVisitor for Names {
            type Output = &'static [&'static str];
            fn visit<C: ChannelTrack>(self) -> &'static [&'static str] {
                <C::Value as TrackValue>::component_names()
            }
        }
        dispatch(channel, Names)
    }

    /// Every key of component `component` of `channel` as the graph draws it (empty when not animated).
    pub fn graph_keys(&self, channel: Channel, component: usize) -> Vec<GraphKey> {
        struct Keys<'a>(&'a TrackSet, usize);
        impl ChannelVisitor for Keys<'_> {
            type Output = Vec<GraphKey>;
            fn visit<C: ChannelTrack>(self) -> Vec<GraphKey> {
                C::slot(self.0)
                    .as_ref()
                    .map_or_else(Vec::new, |t| t.track().graph_keys(self.1))
            }
        }
        dispatch(channel, Keys(self, component))
    }

    /// Component `component` of `channel` as it plays at `frame` (the curve to draw), `None` when not
    /// animated.
    pub fn sample_component(&self, channel: Channel, component: usize, frame: f32) -> Option<f32> {
        struct Sample<'a>(&'a TrackSet, usize, f32);
        impl ChannelVisitor for Sample<'_> {
            type Output = Option<f32>;
            fn visit<C: ChannelTrack>(self) -> Option<f32> {
                C::slot(self.0).as_ref()?.sample_component(self.1, self.2)
            }
        }
        dispatch(channel, Sample(self, component, frame))
    }

    /// Whether `channel`'s graph curves are what plays, so handles may be edited (false for a translation
    /// on a curved path or another timing mode; see [`TranslationTrack::graph_editable`]). False when not
    /// animated.
    pub fn graph_editable(&self, channel: Channel) -> bool {
        struct Editable<'a>(&'a TrackSet);
        impl ChannelVisitor for Editable<'_> {
            type Output = bool;
            fn visit<C: ChannelTrack>(self) -> bool {
                C::slot(self.0).as_ref().is_some_and(|t| t.graph_editable())
            }
        }
        dispatch(channel, Editable(self))
    }

    /// The tracks of one [`TrackData`] query item.
    pub fn from_item(
        (translation, rotation, scale, vertices, fill): (
            Option<&TranslationTrack>,
            Option<&RotationTrack>,
            Option<&ScaleTrack>,
            Option<&VerticesTrack>,
            Option<&FillTrack>,
        ),
    ) -> TrackSet {
        TrackSet {
            translation: translation.cloned(),
            rotation: rotation.cloned(),
            scale: scale.cloned(),
            vertices: vertices.cloned(),
            fill: fill.cloned(),
        }
    }

    /// Reads the tracks of an entity.
    pub fn of(entity: &EntityRef) -> TrackSet {
        struct Read<'a, 'w>(&'a mut TrackSet, &'a EntityRef<'w>);
        impl ChannelVisitor for Read<'_, '_> {
            type Output = ();
            fn visit<C: ChannelTrack>(self) {
                *C::slot_mut(self.0) = self.1.get::<C>().cloned();
            }
        }
        let mut set = TrackSet::default();
        for channel in Channel::ALL {
            dispatch(channel, Read(&mut set, entity));
        }
        set
    }

    /// Puts these tracks on an entity: each animated channel's component inserted, the others
    /// removed.
    pub fn write_to(&self, entity: &mut EntityWorldMut) {
        struct Write<'a, 'w>(&'a TrackSet, &'a mut EntityWorldMut<'w>);
        impl ChannelVisitor for Write<'_, '_> {
            type Output = ();
            fn visit<C: ChannelTrack>(self) {
                match C::slot(self.0) {
                    Some(t) => {
                        self.1.insert(t.clone());
                    }
                    None => {
                        self.1.remove::<C>();
                    }
                }
            }
        }
        for channel in Channel::ALL {
            dispatch(channel, Write(self, entity));
        }
    }

    /// Inserts the animated channels' components with `commands` (spawning a document).
    pub fn insert_with(self, commands: &mut EntityCommands) {
        struct Insert<'a, 'c>(&'a mut TrackSet, &'a mut EntityCommands<'c>);
        impl ChannelVisitor for Insert<'_, '_> {
            type Output = ();
            fn visit<C: ChannelTrack>(self) {
                if let Some(t) = C::slot_mut(self.0).take() {
                    self.1.insert(t);
                }
            }
        }
        let mut set = self;
        for channel in Channel::ALL {
            dispatch(channel, Insert(&mut set, commands));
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
