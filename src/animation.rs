//! Keyframes in the editor: a shape's tracks as one value ([`TrackSet`]) that commands swap, the
//! pure key operations the timeline offers (record, delete, retime, copy and paste, set
//! interpolation), and the rule that an edit of an animated channel keys that channel at the
//! current frame (never silently its neighbours).
//!
//! The tracks themselves are `inbetween_keyframes` components, so what the timeline edits is what
//! `KeyframePlugin` plays, in the editor and in a game.

use bevy::prelude::*;
use inbetween_keyframes::{KeyframeClock, Srgba, Timing};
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

/// A shape's tracks as one value, and what a key records: `inbetween_keyframes`' own types, whose
/// key edits are written once for every channel.
pub use inbetween_keyframes::{Pose, TrackQuery, TrackSet, tracks_in, unwrap_near};

/// The pose of a shape from its components.
pub fn pose_from(transform: &Transform, shape: &Shape, fill: Color) -> Pose {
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
    Some(pose_from(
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

    /// Sets every graph handle side of the selected keys to `kind` (one undo step).
    pub fn set_handles(world: &mut World, kind: inbetween_keyframes::HandleKind) {
        let mut changes = Vec::new();
        for (id, keys) in selected_by_shape(world) {
            let Some(before) = tracks(world, id) else {
                continue;
            };
            let mut after = before.clone();
            for (channel, frame) in &keys {
                after.set_handle_kinds(*channel, &[*frame], kind);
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
