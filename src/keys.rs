//! The timeline's key operations on the world, each one command (record, delete, shift,
//! paste, set interpolation, step to a key). Above the history: every operation executes one
//! `EditorCommand`.

use bevy::prelude::*;
use inbetween_keyframes::{KeyframeClock, Timing};
use inbetween_shapes::ShapeId;

use crate::animation::*;
use crate::document::ShapeIndex;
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
        for channel in Channel::all() {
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
    if let (Some(target), Some(mut clock)) = (target, world.get_resource_mut::<KeyframeClock>()) {
        clock.pause();
        clock.seek_frame(target);
    }
}
