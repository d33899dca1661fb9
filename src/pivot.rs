//! Moving a shape's pivot without moving its drawing, at every frame.
//!
//! The pivot is the origin of the shape's local space. Moving it by `delta` (in that local space)
//! moves every local vertex by `-delta` and the translation by what `delta` is in the parent's
//! space, `R(angle) * S(scale) * delta`, so the world outline `T + R S v` stays put. An animated
//! shape has a different angle and scale at each frame, so each frame needs its own translation
//! change, and its children (whose local positions are in its space) move by `-delta`:
//!
//! - vertex keys: every key's vertices `- delta` (exact at every time);
//! - translation keys, when angle and scale are the same at every frame: every key `+ R S delta`,
//!   one constant offset (exact at every time, whatever the path kind and timing mode);
//! - translation keys otherwise: each key `+ R(f_k) S(f_k) delta` at its own frame `f_k`; a linear
//!   track timed by key times then gets a key at every frame of each stretch between keys where
//!   that is not enough (the angle or scale changes in it), and any other track, or a shape with no
//!   translation keys, is keyed at every frame on a linear path. The drawing then stays put at
//!   every whole frame (what playback shows when paused, and what export renders); between whole
//!   frames it is off by at most what one frame's turn moves `delta`;
//! - a child's translation keys `- delta` (exact at every time).
//!
//! [`pivot_tracks`] does this on plain values; the select tool puts the result in the same command
//! as the geometry and transform changes, so one undo restores all of it.

use bevy::prelude::*;
use inbetween_keyframes::{
    Key, PathKey, PathKind, RotationTrack, ScaleTrack, Timing, TranslationTiming, TranslationTrack,
    VerticesTrack,
};

use crate::animation::TrackSet;
use crate::document::angle_of;

/// Largest difference, in world units, between where the drawing was and where it is after the
/// pivot move that counts as "the same place".
pub const PIVOT_TOLERANCE: f32 = 1.0e-4;

/// Most frames a pivot move keys (the timeline's limit).
const MAX_BAKED_FRAMES: u32 = crate::animation::MAX_FRAMES;

/// What the pivot shift `delta` (local space) is in the parent's space at a given angle and scale:
/// `R(angle) * S(scale) * delta`.
pub fn pivot_offset(angle: f32, scale: Vec2, delta: Vec2) -> Vec2 {
    Vec2::from_angle(angle).rotate(scale * delta)
}

/// The tracks of a shape whose pivot moves by `delta` in its local space, so its drawing stays
/// where it was at every whole frame `0..frames` (and at every key beyond). `rest` is the shape's
/// transform, which gives the values of the channels it does not animate.
///
/// The shape's `Transform` and geometry at the playhead change as the select tool's pivot drag
/// says; this only rewrites keys.
pub fn pivot_tracks(tracks: &TrackSet, rest: &Transform, delta: Vec2, frames: u32) -> TrackSet {
    let mut out = tracks.clone();
    if delta == Vec2::ZERO || !delta.is_finite() {
        return out;
    }
    // Vertices: the geometry moves by -delta in local space, at every key.
    if let Some(v) = out.get_mut::<VerticesTrack>() {
        let keys: Vec<Key<[Vec2; 4]>> = v.keys().to_vec();
        for k in keys {
            let _ = v.set_value(k.frame, k.value.map(|p| p - delta));
        }
    }

    let rest_angle = angle_of(rest);
    let rest_scale = rest.scale.truncate();
    let offset = |f: u32| {
        let angle = tracks
            .get::<RotationTrack>()
            .and_then(|r| r.sample(f as f32))
            .unwrap_or(rest_angle);
        let scale = tracks
            .get::<ScaleTrack>()
            .and_then(|s| s.sample(f as f32))
            .unwrap_or(rest_scale);
        pivot_offset(angle, scale, delta)
    };
    // The frames to keep still: the document's, and any key past its end.
    let last_key = tracks.all_frames().last().copied().unwrap_or(0);
    let end = frames.max(last_key.saturating_add(1)).min(MAX_BAKED_FRAMES);
    let offsets: Vec<Vec2> = (0..end).map(offset).collect();
    let first = offsets.first().copied().unwrap_or_else(|| offset(0));
    let constant = offsets
        .iter()
        .all(|o| o.distance(first) <= PIVOT_TOLERANCE * 0.1);

    if constant {
        // One offset for every key: the whole path moves, so every time is exact.
        if let Some(t) = out.get_mut::<TranslationTrack>() {
            let keys: Vec<Key<PathKey>> = t.keys().keys().to_vec();
            for k in keys {
                let _ = t.set_value(
                    k.frame,
                    PathKey {
                        position: k.value.position + first,
                        ..k.value
                    },
                );
            }
        }
        return out;
    }

    let rest_position = rest.translation.truncate();
    let before = |f: u32| {
        tracks
            .get::<TranslationTrack>()
            .and_then(|t| t.sample(f as f32))
            .unwrap_or(rest_position)
    };
    let target: Vec<Vec2> = (0..end).map(|f| before(f) + offsets[f as usize]).collect();
    let plain = tracks.get::<TranslationTrack>().filter(|t| {
        t.path_kind() == PathKind::Linear && *t.timing_mode() == TranslationTiming::ByKeyTimes
    });
    out.put(match plain {
        Some(track) => keep_linear_track_still(track, &target, &offset),
        None => baked(&target),
    });
    out
}

/// A linear track timed by key times with each key moved by the offset at its frame, and a key at
/// every frame of each stretch between keys (or before the first, or after the last) where some
/// frame would still be off its target.
fn keep_linear_track_still(
    track: &TranslationTrack,
    target: &[Vec2],
    offset: &dyn Fn(u32) -> Vec2,
) -> TranslationTrack {
    let mut out = track.clone();
    let keys: Vec<Key<PathKey>> = track.keys().keys().to_vec();
    for k in &keys {
        let _ = out.set_value(
            k.frame,
            PathKey {
                position: k.value.position + offset(k.frame),
                ..k.value
            },
        );
    }
    let end = target.len() as u32;
    // Stretches of frames strictly between consecutive keys, with the open ends.
    let mut bounds: Vec<u32> = keys.iter().map(|k| k.frame).collect();
    bounds.dedup();
    let mut stretches: Vec<(u32, u32)> = Vec::new();
    let mut start = 0;
    for b in &bounds {
        if *b > start {
            stretches.push((start, *b));
        }
        start = b.saturating_add(1);
    }
    if start < end {
        stretches.push((start, end));
    }
    let moved = out.clone();
    for (a, b) in stretches {
        let b = b.min(end);
        let off = (a..b).any(|f| {
            moved
                .sample(f as f32)
                .is_none_or(|p| p.distance(target[f as usize]) > PIVOT_TOLERANCE)
        });
        if off {
            for f in a..b {
                let _ = out.insert(Key::new(f, PathKey::at(target[f as usize]), Timing::Linear));
            }
        }
    }
    out
}

/// A linear track with a key at every frame on its target.
fn baked(target: &[Vec2]) -> TranslationTrack {
    let mut out = TranslationTrack::new();
    for (f, p) in target.iter().enumerate() {
        let _ = out.insert(Key::new(f as u32, PathKey::at(*p), Timing::Linear));
    }
    out
}

/// The tracks of a child of a shape whose pivot moves by `delta`: its local position is in the
/// parent's space, so every translation key moves by `-delta` (the whole path moves; exact at every
/// time).
pub fn child_tracks(tracks: &TrackSet, delta: Vec2) -> TrackSet {
    let mut out = tracks.clone();
    if let Some(t) = out.get_mut::<TranslationTrack>() {
        let keys: Vec<Key<PathKey>> = t.keys().keys().to_vec();
        for k in keys {
            let _ = t.set_value(
                k.frame,
                PathKey {
                    position: k.value.position - delta,
                    ..k.value
                },
            );
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::animation::{Channel, Pose};
    use inbetween_keyframes::Srgba;

    fn pose(x: f32, angle: f32, scale: f32) -> Pose {
        Pose::new()
            .with::<TranslationTrack>(PathKey::at(Vec2::new(x, 10.0)))
            .with::<RotationTrack>(angle)
            .with::<ScaleTrack>(Vec2::splat(scale))
            .with::<VerticesTrack>([
                Vec2::new(-50.0, -20.0),
                Vec2::new(50.0, -20.0),
                Vec2::new(50.0, 20.0),
                Vec2::new(-50.0, 20.0),
            ])
            .with::<inbetween_keyframes::FillTrack>(Srgba::new(1.0, 1.0, 1.0, 1.0))
    }

    /// World corners of a track set at a frame (what sampling then propagation draws).
    fn outline(t: &TrackSet, rest: &Transform, f: u32) -> Vec<Vec2> {
        let at = f as f32;
        let p = t.get::<TranslationTrack>().and_then(|t| t.sample(at));
        let a = t.get::<RotationTrack>().and_then(|t| t.sample(at));
        let s = t.get::<ScaleTrack>().and_then(|t| t.sample(at));
        let v = t.get::<VerticesTrack>().and_then(|t| t.sample(at));
        let affine = bevy::math::Affine2::from_scale_angle_translation(
            s.unwrap_or(rest.scale.truncate()),
            a.unwrap_or(angle_of(rest)),
            p.unwrap_or(rest.translation.truncate()),
        );
        v.map(|v| v.map(|q| affine.transform_point2(q)).to_vec())
            .unwrap_or_default()
    }

    fn check(tracks: &TrackSet, rest: &Transform, delta: Vec2, frames: u32) -> TrackSet {
        let moved = pivot_tracks(tracks, rest, delta, frames);
        for f in 0..frames {
            for (a, b) in outline(tracks, rest, f)
                .iter()
                .zip(outline(&moved, rest, f))
            {
                assert!(a.distance(b) < 1e-3, "frame {f}: {a} vs {b}");
            }
        }
        moved
    }

    #[test]
    fn a_constant_angle_shifts_every_key_by_one_offset() {
        let mut t = TrackSet::default();
        t.record(0, &pose(0.0, 0.4, 2.0), &Channel::all());
        t.record(24, &pose(200.0, 0.4, 2.0), &Channel::all());
        let rest = Transform::default();
        let moved = check(&t, &rest, Vec2::new(30.0, -5.0), 48);
        assert_eq!(
            moved.frames(Channel::Translation),
            vec![0, 24],
            "no keys added"
        );
    }

    #[test]
    fn a_turning_shape_gets_keys_where_it_turns() {
        let mut t = TrackSet::default();
        t.record(0, &pose(0.0, 0.0, 1.0), &Channel::all());
        t.record(24, &pose(150.0, 1.2, 1.5), &Channel::all());
        let rest = Transform::default();
        let moved = check(&t, &rest, Vec2::new(-40.0, 12.0), 48);
        // Keyed through the turn; after the last key the pose holds, so no keys are needed there.
        assert_eq!(
            moved.frames(Channel::Translation),
            (0..=24).collect::<Vec<_>>()
        );
    }

    #[test]
    fn rotation_alone_creates_a_translation_track() {
        let mut t = TrackSet::default();
        t.record(
            0,
            &pose(0.0, 0.0, 1.0),
            &[Channel::Rotation, Channel::Vertices],
        );
        t.record(10, &pose(0.0, 2.0, 1.0), &[Channel::Rotation]);
        let rest = Transform::from_xyz(5.0, 6.0, 1.0);
        let moved = check(&t, &rest, Vec2::new(20.0, 0.0), 12);
        assert!(moved.has(Channel::Translation));
    }

    #[test]
    fn children_move_by_minus_delta() {
        let mut t = TrackSet::default();
        t.record(0, &pose(10.0, 0.0, 1.0), &[Channel::Translation]);
        let moved = child_tracks(&t, Vec2::new(3.0, 4.0));
        let p = moved.get::<TranslationTrack>().and_then(|t| t.sample(0.0));
        assert_eq!(p, Some(Vec2::new(7.0, 6.0)));
    }
}
