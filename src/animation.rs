//! Keyframes in the editor: a shape's tracks as one value ([`TrackSet`]) that commands swap, the
//! pure key operations the timeline offers (record, delete, retime, copy and paste, set
//! interpolation), and the rule that an edit of an animated channel keys that channel at the
//! current frame (never silently its neighbours).
//!
//! The tracks themselves are `inbetween_keyframes` components, so what the timeline edits is what
//! `KeyframePlugin` plays, in the editor and in a game.

use bevy::prelude::*;
use inbetween_keyframes::{
    FillTrack, Key, KeyframeClock, PathKey, RotationTrack, ScaleTrack, Srgba, Timing, Track,
    TranslationTrack, VerticesTrack,
};
use inbetween_shapes::{Fill, Shape, ShapeId};

use crate::document::ShapeIndex;
use crate::tools::frame::angle_of;

/// An animated channel of a shape: the file format's, so the timeline's rows and a file's tracks
/// are one list in one order.
pub use inbetween_scene::schema::Channel;

/// A channel's row label on the timeline.
pub fn channel_label(channel: Channel) -> &'static str {
    match channel {
        Channel::Translation => "Position",
        Channel::Rotation => "Rotation",
        Channel::Scale => "Scale",
        Channel::Vertices => "Vertices",
        Channel::Fill => "Fill",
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

/// What a shape looks like at one moment: the values a key records.
#[derive(Clone, Debug, PartialEq)]
pub struct Pose {
    /// Pivot position.
    pub translation: Vec2,
    /// Rotation angle.
    pub rotation: f32,
    /// Scale.
    pub scale: Vec2,
    /// Quad vertices (ellipses have none).
    pub vertices: Option<[Vec2; 4]>,
    /// Fill.
    pub fill: Srgba,
}

impl Pose {
    /// The pose of a shape from its components.
    pub fn of(transform: &Transform, shape: &Shape, fill: Color) -> Self {
        let c = fill.to_srgba();
        Pose {
            translation: transform.translation.truncate(),
            rotation: angle_of(transform),
            scale: transform.scale.truncate(),
            vertices: match shape {
                Shape::Quad { vertices } => Some(*vertices),
                Shape::Ellipse { .. } => None,
            },
            fill: Srgba {
                r: c.red,
                g: c.green,
                b: c.blue,
                a: c.alpha,
            },
        }
    }
}

/// The angle equal to `angle` modulo a full turn that is nearest `reference`, so recording after a
/// key at 350 degrees a rotation shown as 10 degrees keys 370, a short turn, not a long one back.
pub fn unwrap_near(angle: f32, reference: f32) -> f32 {
    let tau = std::f32::consts::TAU;
    angle + ((reference - angle) / tau).round() * tau
}

fn upsert<T: inbetween_keyframes::TrackValue + Clone>(track: &mut Track<T>, frame: u32, value: T) {
    // Keep the key's interpolation when it is replaced.
    let timing = track.get(frame).map(|k| k.timing).unwrap_or(Timing::Linear);
    let _ = track.insert(Key::new(frame, value, timing));
}

impl TrackSet {
    /// True when no channel is animated.
    pub fn is_empty(&self) -> bool {
        self.channels().is_empty()
    }

    /// The animated channels.
    pub fn channels(&self) -> Vec<Channel> {
        let mut out = Vec::new();
        if self.translation.is_some() {
            out.push(Channel::Translation);
        }
        if self.rotation.is_some() {
            out.push(Channel::Rotation);
        }
        if self.scale.is_some() {
            out.push(Channel::Scale);
        }
        if self.vertices.is_some() {
            out.push(Channel::Vertices);
        }
        if self.fill.is_some() {
            out.push(Channel::Fill);
        }
        out
    }

    /// The frames that have a key in `channel`.
    pub fn frames(&self, channel: Channel) -> Vec<u32> {
        fn f<T: inbetween_keyframes::TrackValue>(t: &Track<T>) -> Vec<u32> {
            t.keys().iter().map(|k| k.frame).collect()
        }
        match channel {
            Channel::Translation => self
                .translation
                .as_ref()
                .map(|t| t.keys().keys().iter().map(|k| k.frame).collect()),
            Channel::Rotation => self.rotation.as_ref().map(|t| f(&t.0)),
            Channel::Scale => self.scale.as_ref().map(|t| f(&t.0)),
            Channel::Vertices => self.vertices.as_ref().map(|t| f(&t.0)),
            Channel::Fill => self.fill.as_ref().map(|t| f(&t.0)),
        }
        .unwrap_or_default()
    }

    /// Every frame with a key in any channel, sorted, once each.
    pub fn all_frames(&self) -> Vec<u32> {
        let mut frames: Vec<u32> = Channel::ALL.iter().flat_map(|c| self.frames(*c)).collect();
        frames.sort_unstable();
        frames.dedup();
        frames
    }

    /// Records `pose` at `frame` in `channels` (creating tracks as needed); a key already at that
    /// frame is replaced, keeping its interpolation.
    pub fn record(&mut self, frame: u32, pose: &Pose, channels: &[Channel]) {
        for channel in channels {
            match channel {
                Channel::Translation => {
                    let track = self.translation.get_or_insert_with(TranslationTrack::new);
                    let timing = track
                        .keys()
                        .get(frame)
                        .map(|k| k.timing)
                        .unwrap_or(Timing::Linear);
                    let _ = track.insert(Key::new(frame, PathKey::at(pose.translation), timing));
                }
                Channel::Rotation => {
                    let track = self.rotation.get_or_insert_with(RotationTrack::default);
                    let reference = track
                        .prev_key(frame)
                        .or(track.next_key(frame))
                        .map(|k| k.value);
                    let angle = reference.map_or(pose.rotation, |r| unwrap_near(pose.rotation, r));
                    upsert(&mut track.0, frame, angle);
                }
                Channel::Scale => upsert(
                    &mut self.scale.get_or_insert_with(ScaleTrack::default).0,
                    frame,
                    pose.scale,
                ),
                Channel::Vertices => {
                    if let Some(v) = pose.vertices {
                        upsert(
                            &mut self.vertices.get_or_insert_with(VerticesTrack::default).0,
                            frame,
                            v,
                        );
                    }
                }
                Channel::Fill => upsert(
                    &mut self.fill.get_or_insert_with(FillTrack::default).0,
                    frame,
                    pose.fill,
                ),
            }
        }
    }

    /// Applies `f` to the key frames of one channel: `f` gets the track's keys and returns the new
    /// keys. Keys that land on one frame merge (the last wins); a track left empty is removed.
    fn edit_channel(&mut self, channel: Channel, f: &mut dyn FnMut(u32) -> Option<u32>) {
        fn retime<T: inbetween_keyframes::TrackValue + Clone>(
            track: &Track<T>,
            f: &mut dyn FnMut(u32) -> Option<u32>,
        ) -> Option<Track<T>> {
            let keys: Vec<Key<T>> = track
                .keys()
                .iter()
                .filter_map(|k| f(k.frame).map(|frame| Key { frame, ..*k }))
                .collect();
            let mut out = Track::new();
            for k in keys {
                let _ = out.insert(k);
            }
            (!out.is_empty()).then_some(out)
        }
        match channel {
            Channel::Translation => {
                if let Some(t) = &self.translation {
                    self.translation = retime(t.keys(), f).map(|keys| {
                        TranslationTrack::from_track(keys)
                            .with_path_kind(t.path_kind())
                            .unwrap_or_else(|_| t.clone())
                            .with_timing_mode(t.timing_mode().clone())
                    });
                }
            }
            Channel::Rotation => {
                self.rotation = self
                    .rotation
                    .as_ref()
                    .and_then(|t| retime(&t.0, f))
                    .map(RotationTrack)
            }
            Channel::Scale => {
                self.scale = self
                    .scale
                    .as_ref()
                    .and_then(|t| retime(&t.0, f))
                    .map(ScaleTrack)
            }
            Channel::Vertices => {
                self.vertices = self
                    .vertices
                    .as_ref()
                    .and_then(|t| retime(&t.0, f))
                    .map(VerticesTrack)
            }
            Channel::Fill => {
                self.fill = self
                    .fill
                    .as_ref()
                    .and_then(|t| retime(&t.0, f))
                    .map(FillTrack)
            }
        }
    }

    /// Deletes the keys at `frames` in `channel`.
    pub fn delete(&mut self, channel: Channel, frames: &[u32]) {
        self.edit_channel(channel, &mut |f| (!frames.contains(&f)).then_some(f));
    }

    /// Moves the keys at `frames` in `channel` by `delta` frames (clamped at frame 0); a moved key
    /// landing on a key that stays replaces it.
    pub fn shift(&mut self, channel: Channel, frames: &[u32], delta: i64) {
        // Keys that stay go first, so moved keys win where they land.
        let moved: Vec<u32> = frames.to_vec();
        let mut staying = self.clone();
        staying.edit_channel(channel, &mut |f| (!moved.contains(&f)).then_some(f));
        let mut moving = self.clone();
        moving.edit_channel(channel, &mut |f| {
            moved
                .contains(&f)
                .then(|| (f as i64 + delta).clamp(0, u32::MAX as i64) as u32)
        });
        *self = staying.merged(channel, &moving);
    }

    /// This set with `other`'s keys of `channel` inserted over its own.
    fn merged(mut self, channel: Channel, other: &TrackSet) -> TrackSet {
        fn merge<T: inbetween_keyframes::TrackValue + Clone>(
            a: Option<&Track<T>>,
            b: Option<&Track<T>>,
        ) -> Option<Track<T>> {
            let mut out = a.cloned().unwrap_or_default();
            for k in b.map(|t| t.keys().to_vec()).unwrap_or_default() {
                let _ = out.insert(k);
            }
            (!out.is_empty()).then_some(out)
        }
        match channel {
            Channel::Translation => {
                let base = self
                    .translation
                    .clone()
                    .or_else(|| other.translation.clone());
                let keys = merge(
                    self.translation.as_ref().map(|t| t.keys()),
                    other.translation.as_ref().map(|t| t.keys()),
                );
                self.translation = match (base, keys) {
                    (Some(b), Some(k)) => Some(
                        TranslationTrack::from_track(k)
                            .with_path_kind(b.path_kind())
                            .unwrap_or_else(|_| b.clone())
                            .with_timing_mode(b.timing_mode().clone()),
                    ),
                    _ => None,
                };
            }
            Channel::Rotation => {
                self.rotation = merge(
                    self.rotation.as_ref().map(|t| &t.0),
                    other.rotation.as_ref().map(|t| &t.0),
                )
                .map(RotationTrack)
            }
            Channel::Scale => {
                self.scale = merge(
                    self.scale.as_ref().map(|t| &t.0),
                    other.scale.as_ref().map(|t| &t.0),
                )
                .map(ScaleTrack)
            }
            Channel::Vertices => {
                self.vertices = merge(
                    self.vertices.as_ref().map(|t| &t.0),
                    other.vertices.as_ref().map(|t| &t.0),
                )
                .map(VerticesTrack)
            }
            Channel::Fill => {
                self.fill = merge(
                    self.fill.as_ref().map(|t| &t.0),
                    other.fill.as_ref().map(|t| &t.0),
                )
                .map(FillTrack)
            }
        }
        self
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
            out.edit_channel(channel, &mut |f| keep.contains(&f).then_some(f));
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
            moved.edit_channel(channel, &mut |f| {
                Some((f as i64 + delta).clamp(0, u32::MAX as i64) as u32)
            });
            *self = std::mem::take(self).merged(channel, &moved);
        }
    }

    /// Sets how the keys at `frames` of `channel` leave for the next key.
    pub fn set_timing(&mut self, channel: Channel, frames: &[u32], timing: Timing) {
        for frame in frames {
            let _ = match channel {
                Channel::Translation => self
                    .translation
                    .as_mut()
                    .map(|t| t.set_timing(*frame, timing).map(|_| ())),
                Channel::Rotation => self
                    .rotation
                    .as_mut()
                    .map(|t| t.set_timing(*frame, timing).map(|_| ())),
                Channel::Scale => self
                    .scale
                    .as_mut()
                    .map(|t| t.set_timing(*frame, timing).map(|_| ())),
                Channel::Vertices => self
                    .vertices
                    .as_mut()
                    .map(|t| t.set_timing(*frame, timing).map(|_| ())),
                Channel::Fill => self
                    .fill
                    .as_mut()
                    .map(|t| t.set_timing(*frame, timing).map(|_| ())),
            };
        }
    }

    /// The timing of the key at `frame` in `channel`.
    pub fn timing(&self, channel: Channel, frame: u32) -> Option<Timing> {
        match channel {
            Channel::Translation => self
                .translation
                .as_ref()
                .and_then(|t| t.keys().get(frame))
                .map(|k| k.timing),
            Channel::Rotation => self
                .rotation
                .as_ref()
                .and_then(|t| t.get(frame))
                .map(|k| k.timing),
            Channel::Scale => self
                .scale
                .as_ref()
                .and_then(|t| t.get(frame))
                .map(|k| k.timing),
            Channel::Vertices => self
                .vertices
                .as_ref()
                .and_then(|t| t.get(frame))
                .map(|k| k.timing),
            Channel::Fill => self
                .fill
                .as_ref()
                .and_then(|t| t.get(frame))
                .map(|k| k.timing),
        }
    }
}

/// Reads a shape's tracks.
pub fn tracks_of(world: &World, entity: Entity) -> TrackSet {
    let e = match world.get_entity(entity) {
        Ok(e) => e,
        Err(_) => return TrackSet::default(),
    };
    TrackSet {
        translation: e.get::<TranslationTrack>().cloned(),
        rotation: e.get::<RotationTrack>().cloned(),
        scale: e.get::<ScaleTrack>().cloned(),
        vertices: e.get::<VerticesTrack>().cloned(),
        fill: e.get::<FillTrack>().cloned(),
    }
}

/// The tracks of shapes as a system reads them (see [`tracks_in`]).
pub type TrackQuery<'w, 's> = Query<
    'w,
    's,
    (
        Option<&'static TranslationTrack>,
        Option<&'static RotationTrack>,
        Option<&'static ScaleTrack>,
        Option<&'static VerticesTrack>,
        Option<&'static FillTrack>,
    ),
>;

/// Reads a shape's tracks through a [`TrackQuery`] (empty for an entity it does not match).
pub fn tracks_in(query: &TrackQuery, entity: Entity) -> TrackSet {
    match query.get(entity) {
        Ok((translation, rotation, scale, vertices, fill)) => TrackSet {
            translation: translation.cloned(),
            rotation: rotation.cloned(),
            scale: scale.cloned(),
            vertices: vertices.cloned(),
            fill: fill.cloned(),
        },
        Err(_) => TrackSet::default(),
    }
}

/// Writes a shape's tracks (inserting and removing components) and asks for a resample, so the
/// shape shows its pose at the playhead.
pub fn set_tracks(world: &mut World, entity: Entity, tracks: &TrackSet) {
    let Ok(mut e) = world.get_entity_mut(entity) else {
        return;
    };
    fn put<C: Component + Clone>(e: &mut EntityWorldMut, c: &Option<C>) {
        match c {
            Some(c) => {
                e.insert(c.clone());
            }
            None => {
                e.remove::<C>();
            }
        }
    }
    put(&mut e, &tracks.translation);
    put(&mut e, &tracks.rotation);
    put(&mut e, &tracks.scale);
    put(&mut e, &tracks.vertices);
    put(&mut e, &tracks.fill);
    if let Some(mut clock) = world.get_resource_mut::<KeyframeClock>() {
        clock.request_resample();
    }
}

/// The pose of a live shape.
pub fn pose_of(world: &World, id: ShapeId) -> Option<Pose> {
    let entity = world.resource::<ShapeIndex>().get(id)?;
    let e = world.get_entity(entity).ok()?;
    Some(Pose::of(
        e.get::<Transform>()?,
        e.get::<Shape>()?,
        e.get::<Fill>().map_or(Color::WHITE, |f| f.0),
    ))
}

/// Whether edits record keys on channels that are not animated yet.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AutoKey(pub bool);

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(x: f32) -> Pose {
        Pose {
            translation: Vec2::new(x, 0.0),
            rotation: 0.0,
            scale: Vec2::ONE,
            vertices: None,
            fill: Srgba {
                r: 1.0,
                g: 1.0,
                b: 1.0,
                a: 1.0,
            },
        }
    }

    #[test]
    fn record_shift_delete_paste() {
        let mut t = TrackSet::default();
        t.record(0, &pose(0.0), &[Channel::Translation]);
        t.record(10, &pose(10.0), &[Channel::Translation]);
        t.record(20, &pose(20.0), &[Channel::Translation]);
        assert_eq!(t.frames(Channel::Translation), vec![0, 10, 20]);
        t.shift(Channel::Translation, &[10], 5);
        assert_eq!(t.frames(Channel::Translation), vec![0, 15, 20]);
        // Moving onto an occupied frame replaces that key.
        t.shift(Channel::Translation, &[15], 5);
        assert_eq!(t.frames(Channel::Translation), vec![0, 20]);
        let sample = t.translation.as_ref().and_then(|t| t.sample(20.0));
        assert_eq!(sample, Some(Vec2::new(10.0, 0.0)), "the moved key won");
        let clip = t.extract(&[(Channel::Translation, 0), (Channel::Translation, 20)]);
        t.paste(&clip, 30);
        assert_eq!(t.frames(Channel::Translation), vec![0, 20, 30, 50]);
        t.delete(Channel::Translation, &[0, 20, 30, 50]);
        assert!(t.is_empty(), "a track without keys is removed");
    }

    #[test]
    fn rotation_keys_unwrap_to_the_short_way() {
        let mut t = TrackSet::default();
        let mut p = pose(0.0);
        p.rotation = 170f32.to_radians();
        t.record(0, &p, &[Channel::Rotation]);
        p.rotation = -170f32.to_radians();
        t.record(10, &p, &[Channel::Rotation]);
        let k = t
            .rotation
            .as_ref()
            .and_then(|r| r.get(10))
            .map(|k| k.value.to_degrees());
        assert!((k.unwrap_or(0.0) - 190.0).abs() < 1e-3, "{k:?}");
    }
}

/// A key in the timeline: which shape, which channel, which frame.
pub type KeyRef = (ShapeId, Channel, u32);

/// The keys selected in the timeline.
#[derive(Resource, Clone, Debug, Default, PartialEq, Deref, DerefMut)]
pub struct KeySelection(pub Vec<KeyRef>);

/// Copied keys: per shape, the copied tracks (frames as they were).
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct KeyClipboard(pub Vec<(ShapeId, TrackSet)>);

/// Keeps the playback clock's frame rate and range on the document's.
pub fn sync_clock_to_document(
    settings: Res<crate::document::DocumentSettings>,
    clock: Option<ResMut<KeyframeClock>>,
) {
    let Some(mut clock) = clock else { return };
    if !settings.is_changed() && !clock.is_added() {
        return;
    }
    // The one set-up games use too: frames `0..=frames-1`.
    if let Err(e) = clock.set_document_timing(settings.fps, settings.frames) {
        warn!("the playback clock kept its timing: {e}");
    }
}

/// The channels a recorded command changed, per shape.
fn edited_channels(command: &crate::history::EditorCommand, out: &mut Vec<(ShapeId, Channel)>) {
    use crate::history::EditorCommand as C;
    match command {
        C::SetTransforms(changes) => {
            for c in changes {
                if c.before.translation.truncate() != c.after.translation.truncate() {
                    out.push((c.id, Channel::Translation));
                }
                if c.before.rotation != c.after.rotation {
                    out.push((c.id, Channel::Rotation));
                }
                if c.before.scale != c.after.scale {
                    out.push((c.id, Channel::Scale));
                }
            }
        }
        C::SetShapes(changes) => out.extend(changes.iter().map(|c| (c.id, Channel::Vertices))),
        C::SetFills(changes) => out.extend(changes.iter().map(|c| (c.id, Channel::Fill))),
        C::Group { commands, .. } => commands.iter().for_each(|c| edited_channels(c, out)),
        _ => {}
    }
}

/// The shapes whose tracks a command sets.
fn tracks_set_by(command: &crate::history::EditorCommand, out: &mut Vec<ShapeId>) {
    use crate::history::EditorCommand as C;
    match command {
        C::SetTracks(changes) => out.extend(changes.iter().map(|c| c.id)),
        C::Group { commands, .. } => commands.iter().for_each(|c| tracks_set_by(c, out)),
        _ => {}
    }
}

/// The keys an edit makes: an edit of an animated channel (or of any channel with auto-key on)
/// sets that channel's key at the playhead, so scrubbing back shows the edit and the neighbouring
/// keys stay as they were. A shape whose tracks the command itself sets is left to the command.
/// Call after the edit applied; `None` when nothing is keyed.
pub fn keys_for_edit(
    world: &World,
    command: &crate::history::EditorCommand,
) -> Option<crate::history::EditorCommand> {
    let clock = world.get_resource::<KeyframeClock>()?;
    let frame = clock.frame();
    let auto = world.get_resource::<AutoKey>().is_some_and(|a| a.0);
    let mut edited = Vec::new();
    edited_channels(command, &mut edited);
    // A command that sets a shape's tracks has keyed that shape as it means to (a pivot move
    // rewrites every key so the drawing stays put): no key at the playhead on top.
    let mut keyed = Vec::new();
    tracks_set_by(command, &mut keyed);
    edited.retain(|(id, _)| !keyed.contains(id));
    let mut ids: Vec<ShapeId> = edited.iter().map(|(id, _)| *id).collect();
    ids.sort();
    ids.dedup();
    let mut changes = Vec::new();
    for id in ids {
        let entity = world.resource::<ShapeIndex>().get(id)?;
        let before = tracks_of(world, entity);
        let animated = before.channels();
        let channels: Vec<Channel> = edited
            .iter()
            .filter(|(i, c)| *i == id && (auto || animated.contains(c)))
            .map(|(_, c)| *c)
            .collect();
        if channels.is_empty() {
            continue;
        }
        let pose = pose_of(world, id)?;
        let mut after = before.clone();
        after.record(frame, &pose, &channels);
        if after != before {
            changes.push(crate::history::Change { id, before, after });
        }
    }
    (!changes.is_empty()).then_some(crate::history::EditorCommand::SetTracks(changes))
}

/// Longest animation the timeline accepts, in frames.
pub const MAX_FRAMES: u32 = 100_000;

/// The timeline's key operations on the world, each one command.
pub mod keys {
    use super::*;
    use crate::history::{self, Change, EditorCommand};
    use crate::selection::Selection;

    fn frame(world: &World) -> u32 {
        world
            .get_resource::<KeyframeClock>()
            .map_or(0, |c| c.frame())
    }

    fn submit(world: &mut World, changes: Vec<Change<TrackSet>>) {
        let changes: Vec<_> = changes
            .into_iter()
            .filter(|c| c.before != c.after)
            .collect();
        if !changes.is_empty() {
            let _ = history::execute(world, EditorCommand::SetTracks(changes));
        }
    }

    fn tracks(world: &World, id: ShapeId) -> Option<TrackSet> {
        let entity = world.resource::<ShapeIndex>().get(id)?;
        Some(tracks_of(world, entity))
    }

    /// The selected keys grouped by shape.
    fn selected_by_shape(world: &World) -> Vec<(ShapeId, Vec<(Channel, u32)>)> {
        let mut out: Vec<(ShapeId, Vec<(Channel, u32)>)> = Vec::new();
        for (id, channel, frame) in world.resource::<KeySelection>().iter() {
            match out.iter_mut().find(|(i, _)| i == id) {
                Some((_, keys)) => keys.push((*channel, *frame)),
                None => out.push((*id, vec![(*channel, *frame)])),
            }
        }
        out
    }

    /// K: keys the transform (and every channel already animated) of the selected shapes.
    pub fn record(world: &mut World) {
        let frame = frame(world);
        let ids = world.resource::<Selection>().0.clone();
        let mut changes = Vec::new();
        for id in ids {
            let (Some(before), Some(pose)) = (tracks(world, id), pose_of(world, id)) else {
                continue;
            };
            let mut channels = vec![Channel::Translation, Channel::Rotation, Channel::Scale];
            let extra: Vec<Channel> = before
                .channels()
                .into_iter()
                .filter(|c| !channels.contains(c))
                .collect();
            channels.extend(extra);
            let mut after = before.clone();
            after.record(frame, &pose, &channels);
            changes.push(Change { id, before, after });
        }
        submit(world, changes);
    }

    /// Deletes the selected keys.
    pub fn delete(world: &mut World) {
        let mut changes = Vec::new();
        for (id, keys) in selected_by_shape(world) {
            let Some(before) = tracks(world, id) else {
                continue;
            };
            let mut after = before.clone();
            for channel in Channel::ALL {
                let frames: Vec<u32> = keys
                    .iter()
                    .filter(|(c, _)| *c == channel)
                    .map(|(_, f)| *f)
                    .collect();
                after.delete(channel, &frames);
            }
            changes.push(Change { id, before, after });
        }
        world.resource_mut::<KeySelection>().clear();
        submit(world, changes);
    }

    /// Copies the selected keys.
    pub fn copy(world: &mut World) {
        let clip: Vec<(ShapeId, TrackSet)> = selected_by_shape(world)
            .into_iter()
            .filter_map(|(id, keys)| Some((id, tracks(world, id)?.extract(&keys))))
            .collect();
        if !clip.is_empty() {
            world.resource_mut::<KeyClipboard>().0 = clip;
        }
    }

    /// Pastes copied keys at the playhead, on the shapes they were copied from (or, when one
    /// shape's keys were copied, on every selected shape), keeping their spacing.
    pub fn paste(world: &mut World) {
        let clip = world.resource::<KeyClipboard>().0.clone();
        let Some(first) = clip
            .iter()
            .filter_map(|(_, t)| t.all_frames().first().copied())
            .min()
        else {
            return;
        };
        let frame = frame(world);
        let selection = world.resource::<Selection>().0.clone();
        let targets: Vec<(ShapeId, TrackSet)> = match clip.as_slice() {
            [(_, one)] if !selection.is_empty() => {
                selection.iter().map(|id| (*id, one.clone())).collect()
            }
            _ => clip,
        };
        let mut changes = Vec::new();
        for (id, keys) in targets {
            let Some(before) = tracks(world, id) else {
                continue;
            };
            let offset = keys.all_frames().first().copied().unwrap_or(first) - first;
            let mut after = before.clone();
            after.paste(&keys, frame + offset);
            changes.push(Change { id, before, after });
        }
        submit(world, changes);
    }

    /// Sets the interpolation of the selected keys.
    pub fn set_timing(world: &mut World, timing: Timing) {
        let mut changes = Vec::new();
        for (id, keys) in selected_by_shape(world) {
            let Some(before) = tracks(world, id) else {
                continue;
            };
            let mut after = before.clone();
            for (channel, frame) in &keys {
                after.set_timing(*channel, &[*frame], timing);
            }
            changes.push(Change { id, before, after });
        }
        submit(world, changes);
    }

    /// Jumps the playhead to the previous or next key of the selected shapes (all shapes when
    /// none is selected).
    pub fn jump(world: &mut World, forward: bool) {
        let now = frame(world);
        let mut ids = world.resource::<Selection>().0.clone();
        if ids.is_empty() {
            let mut q = world.query::<&ShapeId>();
            ids = q.iter(world).copied().collect();
        }
        let frames: Vec<u32> = ids
            .iter()
            .filter_map(|id| tracks(world, *id))
            .flat_map(|t| t.all_frames())
            .collect();
        let target = if forward {
            frames.iter().filter(|f| **f > now).min().copied()
        } else {
            frames.iter().filter(|f| **f < now).max().copied()
        };
        if let (Some(target), Some(mut clock)) = (target, world.get_resource_mut::<KeyframeClock>())
        {
            clock.pause();
            clock.seek_frame(target);
        }
    }
}

/// Keyframes in the editor: `KeyframePlugin` plays the tracks; the editor drives the clock (paused
/// at start) and keeps it on the document's frame rate and length.
pub struct TimelinePlugin;

impl Plugin for TimelinePlugin {
    fn build(&self, app: &mut App) {
        if !app.is_plugin_added::<inbetween_keyframes::KeyframePlugin>() {
            app.add_plugins(inbetween_keyframes::KeyframePlugin);
        }
        app.init_resource::<AutoKey>()
            .init_resource::<KeySelection>()
            .init_resource::<KeyClipboard>()
            .add_systems(Startup, pause_clock)
            .add_systems(
                Update,
                sync_clock_to_document.in_set(crate::EditorSystems::Apply),
            );
    }
}

fn pause_clock(clock: Option<ResMut<KeyframeClock>>) {
    if let Some(mut clock) = clock {
        clock.pause();
        clock.seek_frame(0);
    }
}
