//! Baking to steps, "on ones, twos, threes": over a span of a track, a key on every N-th frame
//! holding the value the smooth motion had there, each leaving with [`Timing::Step`], so the
//! motion jumps from drawing to drawing as hand-drawn animation shot on N's does. And the
//! reverse ("unbake"): stepped keys switched back to linear.
//!
//! **What a bake samples.** Each track is sampled on its own, before the change, exactly as the
//! keyframe plugin samples it (the translation track along its path and timing mode), so at
//! every baked frame the shape is where it was. IK is not baked into joints: chains keep solving
//! on top of the baked tracks (a target baked on twos moves on twos, and the chain follows it).
//!
//! **The span.** From the first to the last frame given; keys inside it are replaced, keys
//! outside it are kept, and the key at the span's end is kept as it was (its value and the way it
//! leaves), so the motion after the span is unchanged. A translation track timed by constant
//! speed or by a speed graph ignores key times, so stepped keys would mean nothing to it: it is
//! baked over its whole span and timed by key times afterwards.
//!
//! **Unbake** sets each [`Timing::Step`] key to [`Timing::Linear`]: the interpolation a baked
//! key had before is not stored (the baked keys did not exist before), and linear is what a
//! fresh key has.

use bevy::prelude::*;
use inbetween_keyframes::{
    AnyTrack, ChannelTrack, NumberKey, Timing, TranslationTiming, TranslationTrack,
};
use inbetween_shapes::ShapeId;

use crate::animation::{Channel, KeyRef, KeySelection, TrackSet, tracks_of};
use crate::document::ShapeIndex;
use crate::history::{self, Change, EditorCommand, History};
use crate::selection::Selection;

/// The largest N a bake takes (every N-th frame).
pub const MAX_EVERY: u32 = 1000;

/// The frames a bake keys over `first..=last` every `every` frames: `first, first + every, ...`
/// and `last`. Empty when `first > last`; `every` is taken in `1..=`[`MAX_EVERY`].
pub fn bake_frames(first: u32, last: u32, every: u32) -> Vec<u32> {
    let every = every.clamp(1, MAX_EVERY);
    if first > last {
        return Vec::new();
    }
    let mut out: Vec<u32> = (first..last).step_by(every as usize).collect();
    out.push(last);
    out
}

/// `keys` baked over `first..=last` on N's (`every`), sampling with `sample` (the smooth motion,
/// before the change). See the module docs.
pub fn bake_keys(
    keys: &[NumberKey],
    (first, last): (u32, u32),
    every: u32,
    sample: impl Fn(u32) -> Option<Vec<f32>>,
) -> Option<Vec<NumberKey>> {
    if keys.is_empty() || first >= last {
        return None;
    }
    let frames = bake_frames(first, last, every);
    let key = |frame: u32, timing: Timing| -> Option<NumberKey> {
        Some(NumberKey {
            frame,
            value: sample(frame)?,
            timing,
            sides: Vec::new(),
        })
    };
    // Keys outside the span and the key at its end stay as they were, graph handles and all.
    let mut baked: Vec<NumberKey> = keys
        .iter()
        .filter(|k| k.frame < first || k.frame >= last)
        .cloned()
        .collect();
    for &frame in &frames[..frames.len() - 1] {
        baked.push(key(frame, Timing::Step)?);
    }
    // The span's end, when no key was there: the value there leaving as that segment did.
    if !keys.iter().any(|k| k.frame == last) {
        let timing = keys
            .iter()
            .rev()
            .find(|k| k.frame < last)
            .map_or(Timing::Linear, |k| k.timing);
        baked.push(key(last, timing)?);
    }
    baked.sort_by_key(|k| k.frame);
    Some(baked)
}

/// `track` baked over `span` on N's, whichever channel; `None` when there is nothing to bake
/// (an empty track, a span of one frame). Each baked value is the track's own sample (a
/// translation's along its path and timing mode).
pub fn bake_any(track: &dyn AnyTrack, span: (u32, u32), every: u32) -> Option<Box<dyn AnyTrack>> {
    let translation = track.as_any().downcast_ref::<TranslationTrack>();
    let mut span = span;
    if let Some(t) = translation
        && !matches!(t.timing_mode(), TranslationTiming::ByKeyTimes)
    {
        // Sampled under its own timing over its whole span, then timed by key times.
        let whole = t.keys().frame_span().unwrap_or(span);
        span = (whole.0.min(span.0), whole.1.max(span.1));
    }
    let n = track.component_count();
    let sample = |f: u32| -> Option<Vec<f32>> {
        (0..n)
            .map(|i| track.sample_component(i, f as f32))
            .collect()
    };
    let keys = bake_keys(&track.number_keys(), span, every, sample)?;
    let baked = track.with_number_keys(keys).ok()?;
    match baked.as_any().downcast_ref::<TranslationTrack>() {
        Some(t) => Some(Box::new(
            t.clone().with_timing_mode(TranslationTiming::ByKeyTimes),
        )),
        None => Some(baked),
    }
}

/// [`bake_any`] of a typed track.
pub fn bake_track<C: ChannelTrack>(track: &C, span: (u32, u32), every: u32) -> Option<C> {
    bake_any(track, span, every)?
        .as_any()
        .downcast_ref::<C>()
        .cloned()
}

/// The keys at `frames` (every key for `None`) that leave with [`Timing::Step`] switched to
/// linear.
pub fn unbake_any(track: &dyn AnyTrack, frames: Option<&[u32]>) -> Option<Box<dyn AnyTrack>> {
    let keys = track
        .number_keys()
        .into_iter()
        .map(|mut k| {
            let chosen = frames.is_none_or(|f| f.contains(&k.frame));
            if chosen && k.timing == Timing::Step {
                k.timing = Timing::Linear;
            }
            k
        })
        .collect();
    track.with_number_keys(keys).ok()
}

/// [`unbake_any`] of a typed track.
pub fn unbake_track<C: ChannelTrack>(track: &C, frames: Option<&[u32]>) -> C {
    unbake_any(track, frames)
        .and_then(|t| t.as_any().downcast_ref::<C>().cloned())
        .unwrap_or_else(|| track.clone())
}

/// One channel of a [`TrackSet`] baked over `span`. Returns whether it changed.
pub fn bake_channel(set: &mut TrackSet, channel: Channel, span: (u32, u32), every: u32) -> bool {
    let Some(track) = set.track(channel) else {
        return false;
    };
    match bake_any(track, span, every) {
        Some(baked) if !baked.same(track) => {
            set.put_any(baked);
            true
        }
        _ => false,
    }
}

/// One channel of a [`TrackSet`] unbaked at `frames` (every key for `None`).
pub fn unbake_channel(set: &mut TrackSet, channel: Channel, frames: Option<&[u32]>) {
    if let Some(after) = set.track(channel).and_then(|t| unbake_any(t, frames)) {
        set.put_any(after);
    }
}

/// What a bake or unbake works on: per shape, per channel, the chosen key frames (`None`: the
/// whole track).
type Targets = Vec<(ShapeId, TrackSet, Vec<(Channel, Option<Vec<u32>>)>)>;

/// The selected keys by track; with none, every track of the selected shapes; with no selection,
/// every track of every shape.
fn targets(world: &mut World) -> Targets {
    let keys: Vec<KeyRef> = world.resource::<KeySelection>().0.clone();
    let mut out: Targets = Vec::new();
    if !keys.is_empty() {
        for (id, channel, frame) in keys {
            let Some(entity) = world.resource::<ShapeIndex>().get(id) else {
                continue;
            };
            if !out.iter().any(|(i, ..)| *i == id) {
                out.push((id, tracks_of(world, entity), Vec::new()));
            }
            let Some((_, _, channels)) = out.iter_mut().find(|(i, ..)| *i == id) else {
                continue;
            };
            match channels.iter_mut().find(|(c, _)| *c == channel) {
                Some((_, Some(frames))) => frames.push(frame),
                _ => channels.push((channel, Some(vec![frame]))),
            }
        }
        return out;
    }
    let mut ids = world.resource::<Selection>().0.clone();
    if ids.is_empty() {
        let mut q = world.query::<&ShapeId>();
        ids = q.iter(world).copied().collect();
        ids.sort();
    }
    for id in ids {
        let Some(entity) = world.resource::<ShapeIndex>().get(id) else {
            continue;
        };
        let tracks = tracks_of(world, entity);
        let channels = tracks.channels().into_iter().map(|c| (c, None)).collect();
        out.push((id, tracks, channels));
    }
    out
}

/// The span a bake covers on a track given the chosen key frames: from the first to the last;
/// one key, the segment it leaves (to the next key); the whole track for `None`.
pub fn span_of(track_frames: &[u32], chosen: Option<&[u32]>) -> Option<(u32, u32)> {
    let (lo, hi) = match chosen {
        Some(frames) => (frames.iter().min()?, frames.iter().max()?),
        None => (track_frames.first()?, track_frames.last()?),
    };
    if lo < hi {
        return Some((*lo, *hi));
    }
    let next = track_frames.iter().find(|f| **f > *lo)?;
    Some((*lo, *next))
}

/// Bakes what [`targets`] chooses on N's, as one `SetTracks` command; the baked keys become the
/// key selection.
pub fn bake_selected(world: &mut World, every: u32) {
    let mut changes = Vec::new();
    let mut selected: Vec<KeyRef> = Vec::new();
    for (id, before, channels) in targets(world) {
        let mut after = before.clone();
        for (channel, chosen) in channels {
            let frames = before.frames(channel);
            let Some(span) = span_of(&frames, chosen.as_deref()) else {
                continue;
            };
            if bake_channel(&mut after, channel, span, every) {
                selected.extend(
                    after
                        .frames(channel)
                        .into_iter()
                        .filter(|f| (span.0..=span.1).contains(f))
                        .map(|f| (id, channel, f)),
                );
            }
        }
        if after != before {
            changes.push(Change { id, before, after });
        }
    }
    if changes.is_empty() {
        world.resource_mut::<History>().last_error =
            Some("nothing to bake: choose keys that span at least two frames".into());
        return;
    }
    let label = match every {
        1 => "Bake on Ones".to_string(),
        2 => "Bake on Twos".to_string(),
        3 => "Bake on Threes".to_string(),
        n => format!("Bake on {n}s"),
    };
    let command = EditorCommand::Group {
        label,
        commands: vec![EditorCommand::SetTracks(changes)],
    };
    if history::execute(world, command).is_ok() {
        world.resource_mut::<KeySelection>().0 = selected;
    }
}

/// Switches what [`targets`] chooses from stepped to linear, as one `SetTracks` command.
pub fn unbake_selected(world: &mut World) {
    let mut changes = Vec::new();
    for (id, before, channels) in targets(world) {
        let mut after = before.clone();
        for (channel, chosen) in channels {
            unbake_channel(&mut after, channel, chosen.as_deref());
        }
        if after != before {
            changes.push(Change { id, before, after });
        }
    }
    if changes.is_empty() {
        return;
    }
    let command = EditorCommand::Group {
        label: "Unbake Keys".into(),
        commands: vec![EditorCommand::SetTracks(changes)],
    };
    let _ = history::execute(world, command);
}

#[cfg(test)]
mod tests {
    use super::*;
    use bevy::math::Vec2;
    use inbetween_keyframes::prelude::EaseFunction;
    use inbetween_keyframes::{Key, PathKind, RotationTrack, ScaleTrack, Track};

    #[test]
    fn frames_on_ones_twos_threes_keep_the_end() {
        assert_eq!(bake_frames(0, 6, 2), [0, 2, 4, 6]);
        assert_eq!(bake_frames(0, 7, 3), [0, 3, 6, 7]);
        assert_eq!(bake_frames(5, 8, 1), [5, 6, 7, 8]);
        assert_eq!(bake_frames(4, 4, 2), [4]);
        assert!(bake_frames(5, 4, 2).is_empty());
        assert_eq!(bake_frames(0, 4, 0), [0, 1, 2, 3, 4], "0 is taken as 1");
    }

    #[test]
    fn a_baked_rotation_holds_the_smooth_value_at_each_key() {
        let smooth = RotationTrack(
            Track::from_keys([
                Key::new(0, 0.0, Timing::Ease(EaseFunction::CubicInOut)),
                Key::new(10, 5.0, Timing::Cubic),
                Key::linear(20, 1.0),
            ])
            .expect("keys"),
        );
        let baked = bake_track(&smooth, (0, 10), 2).expect("baked");
        let frames: Vec<u32> = baked.0.keys().iter().map(|k| k.frame).collect();
        assert_eq!(frames, [0, 2, 4, 6, 8, 10, 20]);
        for k in &baked.0.keys()[..5] {
            assert_eq!(k.timing, Timing::Step);
            assert_eq!(Some(k.value), smooth.0.sample(k.frame as f32));
            // Held until the next key: frame + 1 shows the same value.
            assert_eq!(baked.0.sample(k.frame as f32 + 1.0), Some(k.value));
        }
        // The span's end is kept as it was, so the motion after it is unchanged.
        assert_eq!(baked.0.get(10), smooth.0.get(10));
        for f in 10..=20 {
            assert_eq!(baked.0.sample(f as f32), smooth.0.sample(f as f32));
        }
    }

    #[test]
    fn a_curved_path_is_baked_where_it_passes() {
        let smooth = TranslationTrack::from_positions([
            (0, Vec2::ZERO, Timing::Linear),
            (6, Vec2::new(60.0, 40.0), Timing::Linear),
            (12, Vec2::new(120.0, 0.0), Timing::Linear),
        ])
        .expect("keys")
        .with_path_kind(PathKind::CatmullRom(
            inbetween_keyframes::CatmullRomParam::Centripetal,
        ))
        .expect("kind")
        .with_timing_mode(TranslationTiming::ConstantSpeed);
        let baked = bake_track(&smooth, (0, 6), 3).expect("baked");
        // Constant speed ignores key times: baked over the whole track, then timed by key times.
        let frames: Vec<u32> = baked.keys().keys().iter().map(|k| k.frame).collect();
        assert_eq!(frames, [0, 3, 6, 9, 12]);
        let mut set = TrackSet::default().with(smooth.clone());
        assert!(bake_channel(&mut set, Channel::Translation, (0, 6), 3));
        let baked = set.get::<TranslationTrack>().cloned().expect("track");
        assert_eq!(baked.timing_mode(), &TranslationTiming::ByKeyTimes);
        for f in [0u32, 3, 6, 9, 12] {
            let (a, b) = (baked.sample(f as f32), smooth.sample(f as f32));
            let (a, b) = (a.expect("a"), b.expect("b"));
            assert!(a.distance(b) < 1e-3, "frame {f}: {a} vs {b}");
        }
    }

    #[test]
    fn spans_and_unbake() {
        assert_eq!(span_of(&[0, 10, 20], None), Some((0, 20)));
        assert_eq!(span_of(&[0, 10, 20], Some(&[10])), Some((10, 20)));
        assert_eq!(span_of(&[0, 10, 20], Some(&[20])), None);
        assert_eq!(span_of(&[0, 10, 20], Some(&[20, 0])), Some((0, 20)));
        assert_eq!(span_of(&[], None), None);
        let stepped = ScaleTrack(
            Track::from_keys([
                Key::new(0, Vec2::ONE, Timing::Step),
                Key::new(2, Vec2::ONE, Timing::Step),
                Key::new(4, Vec2::ONE, Timing::Cubic),
            ])
            .expect("keys"),
        );
        let back = unbake_track(&stepped, Some(&[2, 4]));
        let timings: Vec<Timing> = back.0.keys().iter().map(|k| k.timing).collect();
        assert_eq!(timings, [Timing::Step, Timing::Linear, Timing::Cubic]);
        let all = unbake_track(&stepped, None);
        assert!(all.0.keys()[..2].iter().all(|k| k.timing == Timing::Linear));
    }

    #[test]
    fn nothing_to_bake_is_none() {
        let one = RotationTrack(Track::from_keys([Key::linear(3, 1.0f32)]).expect("key"));
        assert!(bake_track(&one, (3, 3), 2).is_none());
        assert!(bake_track(&RotationTrack::default(), (0, 10), 2).is_none());
    }
}
