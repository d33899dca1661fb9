//! A document's clips as the runtime's player samples them ([`ClipLibrary`]): built once per
//! document, shared by every character spawned from it.

use std::collections::{BTreeSet, HashMap};

use bevy::ecs::world::World;
use inbetween_keyframes::player::{ClipData, ClipLibrary, EventKeyData, EventPayload, Mixes};
use inbetween_keyframes::{Channel, TrackSet, registry};

use crate::schema::*;
use crate::world::{put_track, shape_components};

/// The clips of `file` with their tracks made, events in frame order with their payloads, and
/// the setup pose of every channel some clip keys (read off the shapes as spawned, through the
/// channel registry, so a new channel needs nothing here). `file` is valid
/// ([`SceneFile::validate`]); a track the keyframes refuse is left out.
pub fn clip_library(file: &SceneFile) -> ClipLibrary {
    let slot: HashMap<u64, usize> = file
        .shapes
        .iter()
        .enumerate()
        .map(|(i, s)| (s.id, i))
        .collect();
    let mut keyed: BTreeSet<(usize, Channel)> = BTreeSet::new();
    let clips = file
        .clip_views()
        .into_iter()
        .map(|view| {
            let mut sets: HashMap<usize, TrackSet> = HashMap::new();
            for track in view.tracks {
                let Some(&s) = slot.get(&track.shape()) else {
                    continue;
                };
                if put_track(sets.entry(s).or_default(), track).is_ok() {
                    keyed.insert((s, track.channel()));
                }
            }
            let mut tracks: Vec<(usize, TrackSet)> = sets.into_iter().collect();
            tracks.sort_by_key(|(s, _)| *s);
            let mut events: Vec<EventKeyData> = view
                .events
                .iter()
                .map(|key| {
                    let p = file.payload(key);
                    EventKeyData {
                        frame: key.frame,
                        name: key.name.clone(),
                        payload: EventPayload {
                            int: p.int,
                            float: p.float,
                            string: p.string,
                        },
                    }
                })
                .collect();
            events.sort_by_key(|e| e.frame);
            ClipData {
                name: view.name.to_owned(),
                frames: view.frames,
                looping: view.looping,
                tracks,
                events,
            }
        })
        .collect();
    ClipLibrary {
        shapes: file.shapes.iter().map(|s| s.id).collect(),
        names: file.shapes.iter().map(|s| s.name.clone()).collect(),
        setup: setup_pose(file, &keyed),
        clips,
        fps: file.fps,
        mixes: Mixes {
            default: file.mix.default,
            pairs: file
                .mix
                .pairs
                .iter()
                .map(|m| (m.from.clone(), m.to.clone(), m.seconds))
                .collect(),
        },
        prepared: Default::default(),
    }
}

/// Each keyed `(slot, channel)`'s value on the shape as spawned (no track on it), else the
/// channel's default.
fn setup_pose(
    file: &SceneFile,
    keyed: &BTreeSet<(usize, Channel)>,
) -> Vec<(usize, Channel, Vec<f32>)> {
    let mut world = World::new();
    let mut entities = HashMap::new();
    keyed
        .iter()
        .filter_map(|&(slot, channel)| {
            let entry = registry::entry(channel)?;
            let record = file.shapes.get(slot)?;
            let entity = *entities
                .entry(slot)
                .or_insert_with(|| world.spawn(shape_components(record)).id());
            let numbers = world
                .get_entity(entity)
                .ok()
                .and_then(|e| (entry.current)(&e))
                .unwrap_or_else(|| entry.info.default.to_vec());
            (!numbers.is_empty()).then_some((slot, channel, numbers))
        })
        .collect()
}
