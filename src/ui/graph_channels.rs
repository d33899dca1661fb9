//! The graph editor's curves: each channel of a shape split into the numbers it animates
//! (translation x and y, rotation, scale x and y, fill r, g, b and a, each vertex's x and y),
//! read, sampled and edited one number at a time.
//!
//! Curves are drawn by sampling the tracks as playback does (the keyframes crate's own
//! `sample`), so whatever shapes a segment (a timing preset today, per-key handles later) draws
//! as it plays with no change here. Key edits go through the tracks' own checked setters
//! (`Track::set_value`), so a non-finite value is refused and the key keeps its old one.

use crate::animation::{Channel, TrackSet};

/// One number of a channel: which channel, and which of its components.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Component {
    /// The channel.
    pub channel: Channel,
    /// The component's index within the channel's value (x = 0, y = 1; r, g, b, a; vertex
    /// `i`'s x is `2 i`, its y `2 i + 1`).
    pub index: u8,
}

/// The components a set animates, channel by channel in canonical order (a quad's vertices
/// give eight).
pub fn components_of(set: &TrackSet) -> Vec<Component> {
    let mut out = Vec::new();
    for channel in set.channels() {
        let n = set.track(channel).map_or(0, |t| t.component_count());
        out.extend((0..n as u8).map(|index| Component { channel, index }));
    }
    out
}

/// The keys of one component: `(frame, value)`, sorted by frame.
pub fn keys_of(set: &TrackSet, c: Component, out: &mut Vec<(u32, f32)>) {
    out.clear();
    if let Some(t) = set.track(c.channel) {
        out.extend(t.component_keys(usize::from(c.index)));
    }
}

/// The played value of a component at `frame`.
pub fn sample(set: &TrackSet, c: Component, frame: f32) -> Option<f32> {
    set.track(c.channel)?
        .sample_component(usize::from(c.index), frame)
}

/// Adds `delta` to the component of the key at `frame`; `false` (set unchanged) when there is no
/// such key or the new value is not finite or beyond [`super::graph_view::MAX_VALUE`].
pub fn add_to_key(set: &mut TrackSet, c: Component, frame: u32, delta: f64) -> bool {
    set.track_mut(c.channel).is_some_and(|t| {
        t.map_component(usize::from(c.index), frame, &|v| {
            super::graph_view::moved_value(v, delta)
        })
    })
}

/// Adds a key to `channel` at `frame` holding the value played there, so the curve passes where
/// it did (the key leaves as the key before it does). `false` when the channel is not animated
/// or a key is already there.
pub fn insert_sampled(set: &mut TrackSet, channel: Channel, frame: u32) -> bool {
    set.track_mut(channel)
        .is_some_and(|t| t.insert_sampled(frame))
}

fn info(channel: Channel) -> Option<inbetween_keyframes::ChannelInfo> {
    inbetween_keyframes::registry::entry(channel).map(|e| e.info)
}

/// How a component is shown: its label (the channel's, with the component's name), as the
/// channel registers it.
pub fn label(c: Component) -> String {
    info(c.channel).map_or_else(
        || c.channel.name().to_string(),
        |i| i.component_label(usize::from(c.index)),
    )
}

/// Stored-to-shown factor of a component (degrees for rotation).
pub fn display_scale(c: Component) -> f64 {
    info(c.channel).map_or(1.0, |i| i.display_scale)
}

/// The colour a component's curve is drawn in, as its channel registers it (x reds, y greens as
/// in most curve editors, a fill's r, g, b in their own hue and alpha grey).
pub fn colour(c: Component) -> [u8; 3] {
    info(c.channel).map_or([200, 200, 200], |i| i.colour(usize::from(c.index)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use bevy::math::Vec2;
    use inbetween_keyframes::{Key, PathKey, RotationTrack, Timing, Track, TranslationTrack};

    fn set() -> TrackSet {
        let mut rotation = Track::new();
        let _ = rotation.insert(Key::new(0, 0.0, Timing::Linear));
        let _ = rotation.insert(Key::new(10, 1.0, Timing::Linear));
        let translation = Track::from_keys([
            Key::linear(0, PathKey::at(Vec2::new(0.0, 5.0))),
            Key::linear(20, PathKey::at(Vec2::new(100.0, 5.0))),
        ])
        .expect("keys");
        TrackSet::default()
            .with(TranslationTrack::from_track(translation))
            .with(RotationTrack(rotation))
    }

    #[test]
    fn components_are_listed_read_and_sampled() {
        let s = set();
        let comps = components_of(&s);
        assert_eq!(comps.len(), 3);
        assert_eq!(comps[0].channel, Channel::Translation);
        assert_eq!(comps[2].channel, Channel::Rotation);
        let mut keys = Vec::new();
        keys_of(&s, comps[0], &mut keys);
        assert_eq!(keys, vec![(0, 0.0), (20, 100.0)]);
        assert_eq!(sample(&s, comps[0], 5.0), Some(25.0));
        assert_eq!(sample(&s, comps[1], 5.0), Some(5.0));
        assert_eq!(sample(&s, comps[2], 5.0), Some(0.5));
        assert_eq!(
            sample(
                &s,
                Component {
                    channel: Channel::Fill,
                    index: 0
                },
                5.0
            ),
            None
        );
    }

    #[test]
    fn key_values_move_and_refuse_nan() {
        let mut s = set();
        let x = Component {
            channel: Channel::Translation,
            index: 0,
        };
        assert!(add_to_key(&mut s, x, 20, -40.0));
        assert_eq!(sample(&s, x, 20.0), Some(60.0));
        let before = s.clone();
        assert!(!add_to_key(&mut s, x, 20, f64::NAN));
        assert!(!add_to_key(&mut s, x, 20, 1e20));
        assert!(!add_to_key(&mut s, x, 7, 1.0), "no key at 7");
        assert_eq!(s, before);
    }

    #[test]
    fn inserting_a_sampled_key_keeps_the_curve() {
        let mut s = set();
        let x = Component {
            channel: Channel::Translation,
            index: 0,
        };
        let mid = sample(&s, x, 8.0);
        assert!(insert_sampled(&mut s, Channel::Translation, 8));
        assert_eq!(s.frames(Channel::Translation), vec![0, 8, 20]);
        assert_eq!(sample(&s, x, 8.0), mid);
        assert!(
            !insert_sampled(&mut s, Channel::Translation, 8),
            "already keyed"
        );
        assert!(!insert_sampled(&mut s, Channel::Fill, 8), "not animated");
    }

    #[test]
    fn one_key_samples_without_nan() {
        let mut rotation = Track::new();
        let _ = rotation.insert(Key::new(4, 2.0, Timing::Linear));
        let s = TrackSet::default().with(RotationTrack(rotation));
        let c = Component {
            channel: Channel::Rotation,
            index: 0,
        };
        for f in [-10.0, 0.0, 4.0, 1e9, f32::NAN] {
            assert_eq!(sample(&s, c, f), Some(2.0), "at {f}");
        }
    }
}
