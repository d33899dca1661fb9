//! A player's pose as one flat list of numbers: every channel some clip of the document keys,
//! laid out once per document ([`Layout`]), so blending a character's clips is a few loops over
//! a short slice with no lookups or allocations per channel.

use bevy::ecs::world::EntityWorldMut;
use bevy::prelude::Transform;
use inbetween_curves::{Blend, Channel};

use super::{ClipLibrary, Entry, blend};
use crate::registry;
use crate::track_set::AnyTrack;

/// One channel of one shape in the flat pose.
pub(super) struct Place {
    /// The shape's slot.
    pub slot: usize,
    /// Where its numbers start, and how many.
    pub offset: usize,
    pub len: usize,
    /// How two of its values mix.
    pub blend: Blend,
    /// Shows its numbers on the shape.
    pub write: fn(&mut EntityWorldMut, &[f32]),
    /// Shows its numbers on a local transform, for a channel that is part of one (composed into
    /// world transforms by [`super::posed`], not written through `write`).
    pub transform: Option<fn(&mut Transform, &[f32])>,
}

/// Buffers a player's pose is blended in, kept between updates.
#[derive(Debug, Default, Clone)]
pub(crate) struct Scratch {
    /// A layer's pose before it is mixed over the layers below.
    pub over: Vec<f32>,
    /// The poses of clips fading out, one a level.
    spare: Vec<Vec<f32>>,
}

/// The flat pose of a document: the places, the setup pose, and each clip's tracks with the
/// place they write.
pub(super) struct Layout {
    pub places: Vec<Place>,
    /// Per shape slot: its places that are part of its local transform.
    pub transform_places: Vec<Vec<usize>>,
    pub setup: Vec<f32>,
    /// Per clip: `(place, track)`.
    pub tracks: Vec<Vec<(usize, Box<dyn AnyTrack>)>>,
    /// Per clip: the frames of its event keys.
    pub event_frames: Vec<Vec<u32>>,
}

impl Layout {
    pub fn of(library: &ClipLibrary) -> Self {
        let mut places = Vec::with_capacity(library.setup.len());
        let mut setup = Vec::new();
        let mut index: std::collections::HashMap<(usize, Channel), usize> = Default::default();
        for (slot, channel, numbers) in &library.setup {
            let Some(entry) = registry::entry(*channel) else {
                continue;
            };
            index.insert((*slot, *channel), places.len());
            places.push(Place {
                slot: *slot,
                offset: setup.len(),
                len: numbers.len(),
                blend: entry.info.blend,
                write: entry.write,
                transform: entry.pose_transform,
            });
            setup.extend_from_slice(numbers);
        }
        let tracks = library
            .clips
            .iter()
            .map(|clip| {
                clip.tracks
                    .iter()
                    .flat_map(|(slot, set)| {
                        let index = &index;
                        set.channels().into_iter().filter_map(move |channel| {
                            let place = *index.get(&(*slot, channel))?;
                            Some((place, set.track(channel)?.clone_box()))
                        })
                    })
                    .collect()
            })
            .collect();
        let event_frames = library
            .clips
            .iter()
            .map(|c| c.events.iter().map(|e| e.frame).collect())
            .collect();
        let mut transform_places = vec![Vec::new(); library.shapes.len()];
        for (i, place) in places.iter().enumerate() {
            if place.transform.is_some()
                && let Some(list) = transform_places.get_mut(place.slot)
            {
                list.push(i);
            }
        }
        Layout {
            places,
            transform_places,
            setup,
            tracks,
            event_frames,
        }
    }

    /// The numbers of place `i` in `pose`.
    fn range(&self, i: usize) -> std::ops::Range<usize> {
        let p = &self.places[i];
        p.offset..p.offset + p.len
    }

    /// `entry`'s pose over `below` (the layers under it, or the setup pose) into `out`: its
    /// clip's keyed channels replace `below`'s, and a clip it fades in from is mixed into it by
    /// the fade's progress.
    pub fn entry_pose(
        &self,
        entry: &Entry,
        below: &[f32],
        subframe: bool,
        switch: f32,
        out: &mut [f32],
        scratch: &mut Scratch,
    ) {
        out.copy_from_slice(below);
        self.sample(entry, subframe, out);
        if let Some(from) = &entry.from {
            let mut theirs = scratch.spare.pop().unwrap_or_default();
            theirs.clear();
            theirs.resize(below.len(), 0.0);
            self.entry_pose(from, below, subframe, switch, &mut theirs, scratch);
            let alpha = entry.alpha();
            for (i, place) in self.places.iter().enumerate() {
                let r = self.range(i);
                blend::mix_into(
                    place.blend,
                    &mut theirs[r.clone()],
                    &out[r.clone()],
                    alpha,
                    switch,
                );
                out[r.clone()].copy_from_slice(&theirs[r]);
            }
            scratch.spare.push(theirs);
        }
    }

    /// The clip's keyed channels at the entry's playhead, into `pose`.
    fn sample(&self, entry: &Entry, subframe: bool, pose: &mut [f32]) {
        let frame = entry.head.frame();
        // Whole frames unless asked: a time a hair below a frame (steps of 1/fps s that do not
        // add up exactly in binary) is that frame.
        let frame = if subframe {
            frame
        } else {
            (frame + 1e-6).floor()
        } as f32;
        let Some(tracks) = self.tracks.get(entry.clip) else {
            return;
        };
        for (place, track) in tracks {
            let p = &self.places[*place];
            if let Some(out) = pose.get_mut(p.offset..p.offset + p.len) {
                track.sample_into(frame, out);
            }
        }
    }

    /// Mixes `over` into `pose` by `weight` on the places whose shape `mask` lets through.
    pub fn mix_over(
        &self,
        pose: &mut [f32],
        over: &[f32],
        weight: f32,
        switch: f32,
        mask: Option<&[bool]>,
    ) {
        for (i, place) in self.places.iter().enumerate() {
            if mask.is_some_and(|m| !m.get(place.slot).copied().unwrap_or(false)) {
                continue;
            }
            let r = self.range(i);
            blend::mix_into(place.blend, &mut pose[r.clone()], &over[r], weight, switch);
        }
    }
}
