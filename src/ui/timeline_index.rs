//! The timeline's index of the document: the shapes in row order and each shape's key frames.
//!
//! Built once and then kept up to date from change detection, so a frame of the timeline costs
//! what it draws, not what the document holds: the row order changes only when a shape is added,
//! removed, renamed, re-parented or moved in z, and a shape's key frames only when its tracks
//! change (one pass over that shape's keys per edit, none per frame).

use std::collections::HashMap;

use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use inbetween_shapes::ShapeId;

use crate::animation::{Channel, TrackSet, TrackSets};

/// One shape's row.
#[derive(Clone, Debug, PartialEq)]
pub struct OutlineRow {
    /// The shape's entity.
    pub entity: Entity,
    /// The shape.
    pub id: ShapeId,
    /// Its name.
    pub name: String,
    /// Depth in the hierarchy (0 for top-level shapes).
    pub depth: usize,
}

/// The frames of one shape's keys, each list sorted and without repeats.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RowKeys {
    /// The animated channels in canonical order, with their key frames.
    pub channels: Vec<(Channel, Vec<u32>)>,
    /// Every frame with a key in any channel (the summary row).
    pub all: Vec<u32>,
}

impl RowKeys {
    /// The key frames of `tracks`.
    pub fn of(tracks: &TrackSet) -> Self {
        let channels: Vec<(Channel, Vec<u32>)> = tracks
            .channels()
            .into_iter()
            .map(|c| (c, tracks.frames(c)))
            .collect();
        let mut all: Vec<u32> = channels
            .iter()
            .flat_map(|(_, f)| f.iter().copied())
            .collect();
        all.sort_unstable();
        all.dedup();
        Self { channels, all }
    }

    /// The key frames of a line: one channel, or every channel for `None`.
    pub fn frames(&self, channel: Option<Channel>) -> &[u32] {
        match channel {
            None => &self.all,
            Some(c) => self
                .channels
                .iter()
                .find(|(ch, _)| *ch == c)
                .map_or(&[], |(_, f)| f),
        }
    }

    /// Whether `channel` has a key at `frame` (a binary search).
    pub fn has(&self, channel: Channel, frame: u32) -> bool {
        self.frames(Some(channel)).binary_search(&frame).is_ok()
    }
}

/// The index the timeline draws from.
#[derive(Resource, Default, Debug)]
pub struct TimelineIndex {
    rows: Vec<OutlineRow>,
    keys: HashMap<Entity, RowKeys>,
    z: HashMap<Entity, f32>,
    /// Each shape's track edit stamp when its keys were read.
    stamps: HashMap<Entity, (u32, u64)>,
    built: bool,
}

static NO_KEYS: RowKeys = RowKeys {
    channels: Vec::new(),
    all: Vec::new(),
};

impl TimelineIndex {
    /// The rows: top-level shapes topmost (highest z) first, each followed by its children.
    pub fn rows(&self) -> &[OutlineRow] {
        &self.rows
    }

    /// The key frames of a row's shape.
    pub fn keys(&self, entity: Entity) -> &RowKeys {
        self.keys.get(&entity).unwrap_or(&NO_KEYS)
    }
}

/// What the index is built from.
#[derive(SystemParam)]
pub struct IndexSource<'w, 's> {
    shapes: Query<
        'w,
        's,
        (
            Entity,
            &'static ShapeId,
            Option<&'static Name>,
            &'static Transform,
            Option<&'static ChildOf>,
        ),
    >,
    structure: Query<
        'w,
        's,
        (),
        (
            With<ShapeId>,
            Or<(Added<ShapeId>, Changed<ChildOf>, Changed<Name>)>,
        ),
    >,
    moved: Query<'w, 's, (Entity, &'static Transform), (With<ShapeId>, Changed<Transform>)>,
    removed_shapes: RemovedComponents<'w, 's, ShapeId>,
    removed_parents: RemovedComponents<'w, 's, ChildOf>,
    tracks: Res<'w, TrackSets>,
}

impl IndexSource<'_, '_> {
    /// Brings `index` up to date with what changed since the last call.
    pub fn refresh(&mut self, index: &mut TimelineIndex) {
        let removed = self.removed_shapes.read().count() > 0;
        let unparented = self.removed_parents.read().count() > 0;
        let mut restack = !index.built || removed || unparented || !self.structure.is_empty();
        for (entity, t) in &self.moved {
            if index.z.get(&entity) != Some(&t.translation.z) {
                restack = true;
                break;
            }
        }
        if restack {
            self.rebuild_rows(index);
        }

        // A shape's keys are read again when its tracks' edit stamp moved (any channel's).
        let mut stale: Vec<Entity> = Vec::new();
        for row in &index.rows {
            let now = self.tracks.stamp(row.entity);
            if !index.built || index.stamps.get(&row.entity) != Some(&now) {
                index.stamps.insert(row.entity, now);
                stale.push(row.entity);
            }
        }
        for entity in stale {
            if self.shapes.contains(entity) {
                let keys = RowKeys::of(&self.tracks.of(entity));
                index.keys.insert(entity, keys);
            }
        }
        if removed {
            index.keys.retain(|e, _| self.shapes.contains(*e));
            index.stamps.retain(|e, _| self.shapes.contains(*e));
        }
        index.built = true;
    }

    fn rebuild_rows(&self, index: &mut TimelineIndex) {
        let mut nodes: Vec<(Entity, Option<Entity>, f32)> = self
            .shapes
            .iter()
            .map(|(e, _, _, t, parent)| {
                let parent = parent
                    .map(|c| c.parent())
                    .filter(|p| self.shapes.contains(*p));
                (e, parent, t.translation.z)
            })
            .collect();
        // Topmost first; ties in entity order, so the rows do not shuffle between rebuilds.
        nodes.sort_by(|a, b| b.2.total_cmp(&a.2).then(a.0.cmp(&b.0)));
        let mut children: HashMap<Entity, Vec<Entity>> = HashMap::new();
        for (e, parent, _) in &nodes {
            if let Some(p) = parent {
                children.entry(*p).or_default().push(*e);
            }
        }
        index.z = nodes.iter().map(|(e, _, z)| (*e, *z)).collect();
        index.rows.clear();
        let mut stack: Vec<(Entity, usize)> = nodes
            .iter()
            .filter(|n| n.1.is_none())
            .rev()
            .map(|n| (n.0, 0))
            .collect();
        let mut seen = std::collections::HashSet::new();
        while let Some((entity, depth)) = stack.pop() {
            if !seen.insert(entity) {
                continue;
            }
            let Ok((_, id, name, _, _)) = self.shapes.get(entity) else {
                continue;
            };
            index.rows.push(OutlineRow {
                entity,
                id: *id,
                name: name.map(|n| n.to_string()).unwrap_or_default(),
                depth,
            });
            if let Some(kids) = children.get(&entity) {
                stack.extend(kids.iter().rev().map(|k| (*k, depth + 1)));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use inbetween_keyframes::{Key, PathKey, Timing, Track};
    use inbetween_keyframes::{RotationTrack, TranslationTrack};

    #[test]
    fn row_keys_are_sorted_once_each_and_found_by_search() {
        let mut translation = Track::new();
        for f in [10, 0, 5] {
            let _ = translation.insert(Key::new(f, PathKey::at(Vec2::ZERO), Timing::Linear));
        }
        let mut rotation = Track::new();
        for f in [5, 7] {
            let _ = rotation.insert(Key::new(f, 0.0, Timing::Linear));
        }
        let tracks = TrackSet::default()
            .with(TranslationTrack::from_track(translation))
            .with(RotationTrack(rotation));
        let keys = RowKeys::of(&tracks);
        assert_eq!(keys.all, vec![0, 5, 7, 10]);
        assert_eq!(keys.frames(Some(Channel::Translation)), &[0, 5, 10]);
        assert_eq!(keys.frames(Some(Channel::Fill)), &[] as &[u32]);
        assert!(keys.has(Channel::Rotation, 7));
        assert!(!keys.has(Channel::Rotation, 10));
    }
}
