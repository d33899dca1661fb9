//! The graph editor's edits as plain functions from the tracks before a gesture to the tracks
//! after it: move keys in time and value, scale them in time about a frame or in value about a
//! centre, insert a key on a curve. The panel turns each into one `EditorCommand::SetTracks`
//! (previewed while the pointer moves, recorded on release), so undo restores what was before.
//!
//! Keys moved onto a key that stays merge by the dope sheet's rule: the moved key wins
//! (`TrackSet::shift`, `TrackSet::merged`).

use std::collections::HashMap;

use inbetween_shapes::ShapeId;

use super::graph_channels::{Component, add_to_key, insert_sampled};
use super::graph_view::scale_frames;
use crate::animation::{Channel, KeyRef, TrackSet};
use crate::history::Change;
use inbetween_keyframes::GraphEdit;

/// A key's component picked in the graph: the key and which of its channel's numbers.
pub type KeyComponent = (KeyRef, u8);

/// Where each moved key went: its old reference and its new frame.
pub type Moves = HashMap<KeyRef, u32>;

fn changes_of(
    before: &[(ShapeId, TrackSet)],
    mut edit: impl FnMut(ShapeId, &mut TrackSet),
) -> Vec<Change<TrackSet>> {
    before
        .iter()
        .map(|(id, b)| {
            let mut after = b.clone();
            edit(*id, &mut after);
            Change {
                id: *id,
                before: b.clone(),
                after,
            }
        })
        .filter(|c| c.before != c.after)
        .collect()
}

/// The selected frames per shape and channel, sorted, once each.
fn frames_by_channel(keys: &[KeyRef]) -> HashMap<(ShapeId, Channel), Vec<u32>> {
    let mut out: HashMap<(ShapeId, Channel), Vec<u32>> = HashMap::new();
    for (id, ch, f) in keys {
        out.entry((*id, *ch)).or_default().push(*f);
    }
    for frames in out.values_mut() {
        frames.sort_unstable();
        frames.dedup();
    }
    out
}

/// Moves the selected keys by `dframe` frames (whole frames; held so that the earliest stays at
/// frame 0 or later, keeping their order) and adds `dvalue(shape, component)` to the selected
/// components' values (a non-finite or huge result keeps the old value). Returns the changes and
/// where each key went.
pub fn move_keys(
    before: &[(ShapeId, TrackSet)],
    keys: &[KeyRef],
    values: &[KeyComponent],
    dframe: i64,
    dvalue: &dyn Fn(ShapeId, Component) -> f64,
) -> (Vec<Change<TrackSet>>, Moves) {
    let earliest = keys.iter().map(|k| k.2).min().unwrap_or(0);
    let dframe = dframe.max(-i64::from(earliest));
    let by_channel = frames_by_channel(keys);
    let changes = changes_of(before, |id, set| {
        for (kr, index) in values.iter().filter(|v| v.0.0 == id) {
            let c = Component {
                channel: kr.1,
                index: *index,
            };
            let d = dvalue(id, c);
            if d != 0.0 {
                add_to_key(set, c, kr.2, d);
            }
        }
        if dframe != 0 {
            for channel in Channel::all() {
                if let Some(frames) = by_channel.get(&(id, channel)) {
                    set.shift(channel, frames, dframe);
                }
            }
        }
    });
    let moves = keys
        .iter()
        .map(|k| {
            (
                *k,
                (i64::from(k.2) + dframe).clamp(0, i64::from(u32::MAX)) as u32,
            )
        })
        .collect();
    (changes, moves)
}

/// Scales the selected keys' frames by `factor` about frame `pivot` (whole frames, order kept:
/// [`scale_frames`]); keys landing on a key that stays replace it.
pub fn scale_time(
    before: &[(ShapeId, TrackSet)],
    keys: &[KeyRef],
    pivot: f64,
    factor: f64,
) -> (Vec<Change<TrackSet>>, Moves) {
    let by_channel = frames_by_channel(keys);
    let mut moves = Moves::new();
    for ((id, channel), frames) in &by_channel {
        for (old, new) in frames.iter().zip(scale_frames(frames, pivot, factor)) {
            moves.insert((*id, *channel, *old), new);
        }
    }
    let changes = changes_of(before, |id, set| {
        for channel in Channel::all() {
            let Some(frames) = by_channel.get(&(id, channel)) else {
                continue;
            };
            let map: HashMap<u32, u32> = frames
                .iter()
                .map(|f| (*f, moves.get(&(id, channel, *f)).copied().unwrap_or(*f)))
                .collect();
            let mut staying = set.clone();
            staying.retime(channel, &mut |f| (!map.contains_key(&f)).then_some(f));
            let mut moving = set.clone();
            moving.retime(channel, &mut |f| map.get(&f).copied());
            *set = staying.merged(channel, &moving);
        }
    });
    (changes, moves)
}

/// Scales the selected components' values by `factor` about `centre(shape, component)`
/// (`v' = c + (v - c) factor`); a non-finite or huge result keeps the old value.
pub fn scale_values(
    before: &[(ShapeId, TrackSet)],
    values: &[KeyComponent],
    factor: f64,
    value_of: &dyn Fn(ShapeId, Component, u32) -> Option<f64>,
    centre: &dyn Fn(ShapeId, Component) -> f64,
) -> Vec<Change<TrackSet>> {
    if !factor.is_finite() {
        return Vec::new();
    }
    changes_of(before, |id, set| {
        for (kr, index) in values.iter().filter(|v| v.0.0 == id) {
            let c = Component {
                channel: kr.1,
                index: *index,
            };
            if let Some(v) = value_of(id, c, kr.2) {
                let d = (v - centre(id, c)) * (factor - 1.0);
                add_to_key(set, c, kr.2, d);
            }
        }
    })
}

/// Graph edits (a handle moved or its kind set), each on its shape's channel, applied in turn; an
/// edit the track refuses (a NaN offset, a key that is gone) leaves that track as it was.
pub fn graph_edits(
    before: &[(ShapeId, TrackSet)],
    edits: &[(ShapeId, Channel, GraphEdit)],
) -> Vec<Change<TrackSet>> {
    changes_of(before, |i, set| {
        for (id, channel, graph_edit) in edits {
            if *id == i {
                let mut next = set.clone();
                if next.edit_graph(*channel, *graph_edit).is_ok() {
                    *set = next;
                }
            }
        }
    })
}

/// A key on `channel` at `frame` holding the value the curve has there.
pub fn insert_key(
    id: ShapeId,
    before: &TrackSet,
    channel: Channel,
    frame: u32,
) -> Option<Change<TrackSet>> {
    let mut after = before.clone();
    insert_sampled(&mut after, channel, frame).then(|| Change {
        id,
        before: before.clone(),
        after,
    })
}

/// A selection after a move: every key at its new frame.
pub fn moved_selection(keys: &[KeyRef], moves: &Moves) -> Vec<KeyRef> {
    let mut out: Vec<KeyRef> = keys
        .iter()
        .map(|k| (k.0, k.1, moves.get(k).copied().unwrap_or(k.2)))
        .collect();
    out.dedup();
    out
}

/// The picked components after a move.
pub fn moved_components(values: &[KeyComponent], moves: &Moves) -> Vec<KeyComponent> {
    values
        .iter()
        .map(|(k, i)| ((k.0, k.1, moves.get(k).copied().unwrap_or(k.2)), *i))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ui::graph_channels::sample;
    use inbetween_keyframes::{Key, RotationTrack, Timing, Track};

    fn rotation(frames: &[(u32, f32)]) -> TrackSet {
        let track = Track::from_keys(frames.iter().map(|(f, v)| Key::new(*f, *v, Timing::Linear)))
            .expect("keys");
        TrackSet::default().with(RotationTrack(track))
    }

    const ID: ShapeId = ShapeId(7);
    const ROT: Component = Component {
        channel: Channel::Rotation,
        index: 0,
    };

    #[test]
    fn moving_keys_in_time_and_value() {
        let before = vec![(ID, rotation(&[(0, 0.0), (10, 1.0), (20, 2.0)]))];
        let keys = [(ID, Channel::Rotation, 10)];
        let values = [((ID, Channel::Rotation, 10), 0)];
        let (changes, moves) = move_keys(&before, &keys, &values, 3, &|_, _| 0.5);
        assert_eq!(changes.len(), 1);
        let after = &changes[0].after;
        assert_eq!(after.frames(Channel::Rotation), vec![0, 13, 20]);
        assert_eq!(sample(after, ROT, 13.0), Some(1.5));
        assert_eq!(moves[&keys[0]], 13);
        // Onto another key's frame: the moved key wins.
        let (changes, _) = move_keys(&before, &keys, &[], 10, &|_, _| 0.0);
        assert_eq!(changes[0].after.frames(Channel::Rotation), vec![0, 20]);
        assert_eq!(sample(&changes[0].after, ROT, 20.0), Some(1.0));
        // Past frame 0 the move stops, so order is kept.
        let keys = [(ID, Channel::Rotation, 10), (ID, Channel::Rotation, 20)];
        let (changes, _) = move_keys(&before, &keys, &[], -50, &|_, _| 0.0);
        assert_eq!(changes[0].after.frames(Channel::Rotation), vec![0, 10]);
        assert_eq!(sample(&changes[0].after, ROT, 10.0), Some(2.0));
        // A NaN value change keeps the value.
        let (changes, _) = move_keys(&before, &[], &values, 0, &|_, _| f64::NAN);
        assert!(changes.is_empty());
    }

    #[test]
    fn scaling_four_keys_by_two_about_the_playhead() {
        let before = vec![(
            ID,
            rotation(&[(4, 0.0), (6, 1.0), (8, 2.0), (10, 3.0), (30, 9.0)]),
        )];
        let keys: Vec<KeyRef> = [4, 6, 8, 10]
            .iter()
            .map(|f| (ID, Channel::Rotation, *f))
            .collect();
        let (changes, moves) = scale_time(&before, &keys, 5.0, 2.0);
        // 5 + (f - 5) * 2: 3, 7, 11, 15.
        assert_eq!(
            changes[0].after.frames(Channel::Rotation),
            vec![3, 7, 11, 15, 30]
        );
        assert_eq!(moves[&(ID, Channel::Rotation, 10)], 15);
        assert_eq!(sample(&changes[0].after, ROT, 15.0), Some(3.0));
    }

    #[test]
    fn a_handle_moves_and_nan_or_huge_offsets_keep_the_old_one() {
        let track = Track::from_keys([
            Key::new(0, 0.0_f32, Timing::Bezier),
            Key::new(12, 1.0, Timing::Linear),
        ])
        .expect("keys");
        let set = TrackSet::default().with(RotationTrack(track));
        let before = vec![(ID, set)];
        let edit = |dt: f32, dv: f32| GraphEdit::MoveHandle {
            frame: 0,
            component: 0,
            side: inbetween_keyframes::Side::Right,
            dt,
            dv,
        };
        let changes = graph_edits(&before, &[(ID, Channel::Rotation, edit(4.0, 2.0))]);
        assert_eq!(changes.len(), 1);
        let mid = |s: &TrackSet| sample(s, ROT, 4.0).expect("a value");
        assert!(mid(&changes[0].after) > mid(&before[0].1));
        for (dt, dv) in [
            (f32::NAN, 0.0),
            (4.0, f32::NAN),
            (4.0, f32::MAX),
            (f32::INFINITY, 0.0),
        ] {
            let changes = graph_edits(&before, &[(ID, Channel::Rotation, edit(dt, dv))]);
            assert!(changes.is_empty(), "{dt} {dv}");
        }
    }

    #[test]
    fn scaling_values_about_a_centre() {
        let before = vec![(ID, rotation(&[(0, 1.0), (10, 3.0)]))];
        let values = [
            ((ID, Channel::Rotation, 0), 0),
            ((ID, Channel::Rotation, 10), 0),
        ];
        let set = before[0].1.clone();
        let value_of = |_: ShapeId, c: Component, f: u32| sample(&set, c, f as f32).map(f64::from);
        let changes = scale_values(&before, &values, 2.0, &value_of, &|_, _| 2.0);
        assert_eq!(sample(&changes[0].after, ROT, 0.0), Some(0.0));
        assert_eq!(sample(&changes[0].after, ROT, 10.0), Some(4.0));
        assert!(scale_values(&before, &values, f64::NAN, &value_of, &|_, _| 2.0).is_empty());
    }
}
