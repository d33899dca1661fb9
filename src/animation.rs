//! Keyframes in the editor: a shape's tracks as one value ([`TrackSet`]) that commands swap, the
//! pure key operations the timeline offers (record, delete, retime, copy and paste, set
//! interpolation), and the rule that an edit of an animated channel keys that channel at the
//! current frame (never silently its neighbours).
//!
//! The tracks themselves are `inbetween_keyframes` components, so what the timeline edits is what
//! `KeyframePlugin` plays, in the editor and in a game.

use bevy::prelude::*;
use inbetween_keyframes::KeyframeClock;
use inbetween_shapes::{Shape, ShapeId};

use crate::document::ShapeIndex;

/// An animated channel of a shape: the file format's, so the timeline's rows and a file's tracks
/// are one list in one order.
pub use inbetween_scene::schema::Channel;

/// A channel's row label on the timeline (the registered channel's label).
pub fn channel_label(channel: Channel) -> &'static str {
    inbetween_curves_info(channel).map_or(channel.name(), |c| c.label)
}

fn inbetween_curves_info(channel: Channel) -> Option<inbetween_keyframes::ChannelInfo> {
    inbetween_keyframes::registry::entry(channel).map(|e| e.info)
}

/// A shape's tracks as one value, and what a key records: `inbetween_keyframes`' own types, whose
/// key edits are written once for every channel.
pub use inbetween_keyframes::{Pose, TrackSet, unwrap_near};

/// Every shape's tracks as the tools and panels read them: refreshed from the world before the
/// tools and before the panels each frame ([`refresh_track_sets`]), each shape's set read again
/// only when its edit stamp moved. (A system cannot query every registered channel's component
/// while it also writes others; this is one read of the world per frame instead.)
#[derive(Resource, Default, Debug)]
pub struct TrackSets(std::collections::HashMap<Entity, ((u32, u64), TrackSet)>);

impl TrackSets {
    /// The tracks of `entity` (empty for an entity that is not a shape).
    pub fn of(&self, entity: Entity) -> TrackSet {
        self.0
            .get(&entity)
            .map(|(_, t)| t.clone())
            .unwrap_or_default()
    }

    /// The edit stamp of `entity`'s tracks when they were read.
    pub fn stamp(&self, entity: Entity) -> (u32, u64) {
        self.0.get(&entity).map_or((0, 0), |(s, _)| *s)
    }
}

/// Brings [`TrackSets`] up to date with the world.
pub fn refresh_track_sets(world: &mut World) {
    let mut sets = world.remove_resource::<TrackSets>().unwrap_or_default();
    let mut shapes = world.query_filtered::<EntityRef, With<ShapeId>>();
    let mut seen = std::collections::HashSet::new();
    for e in shapes.iter(world) {
        let stamp = inbetween_keyframes::registry::edit_stamp(&e);
        seen.insert(e.id());
        if sets.0.get(&e.id()).is_none_or(|(s, _)| *s != stamp) {
            sets.0.insert(e.id(), (stamp, TrackSet::of(&e)));
        }
    }
    sets.0.retain(|e, _| seen.contains(e));
    world.insert_resource(sets);
}

/// Reads a shape's tracks.
pub fn tracks_of(world: &World, entity: Entity) -> TrackSet {
    world
        .get_entity(entity)
        .map_or_else(|_| TrackSet::default(), |e| TrackSet::of(&e))
}

/// Writes a shape's tracks (inserting and removing components) and asks for a resample, so the
/// shape shows its pose at the playhead.
pub fn set_tracks(world: &mut World, entity: Entity, tracks: &TrackSet) {
    let Ok(mut e) = world.get_entity_mut(entity) else {
        return;
    };
    tracks.write_to(&mut e);
    if let Some(mut clock) = world.get_resource_mut::<KeyframeClock>() {
        clock.request_resample();
    }
}

/// The pose of a live shape.
pub fn pose_of(world: &World, id: ShapeId) -> Option<Pose> {
    let entity = world.resource::<ShapeIndex>().get(id)?;
    let e = world.get_entity(entity).ok()?;
    e.contains::<Shape>().then(|| Pose::of(&e))
}

/// Whether edits record keys on channels that are not animated yet.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AutoKey(pub bool);

#[cfg(test)]
mod tests {
    use super::*;

    use inbetween_keyframes::{
        FillTrack, PathKey, RotationTrack, ScaleTrack, Srgba, TranslationTrack,
    };

    fn pose(x: f32) -> Pose {
        Pose::new()
            .with::<TranslationTrack>(PathKey::at(Vec2::new(x, 0.0)))
            .with::<RotationTrack>(0.0)
            .with::<ScaleTrack>(Vec2::ONE)
            .with::<FillTrack>(Srgba::new(1.0, 1.0, 1.0, 1.0))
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
        let sample = t.get::<TranslationTrack>().and_then(|t| t.sample(20.0));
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
        p.set::<RotationTrack>(170f32.to_radians());
        t.record(0, &p, &[Channel::Rotation]);
        p.set::<RotationTrack>(-170f32.to_radians());
        t.record(10, &p, &[Channel::Rotation]);
        let k = t
            .get::<RotationTrack>()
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

/// Longest animation the timeline accepts, in frames.
pub const MAX_FRAMES: u32 = 100_000;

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
