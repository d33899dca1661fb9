//! The graph editor's curves: each channel of a shape split into the numbers it animates
//! (translation x and y, rotation, scale x and y, fill r, g, b and a, each vertex's x and y),
//! read, sampled and edited one number at a time.
//!
//! Curves are drawn by sampling the tracks as playback does (the keyframes crate's own
//! `sample`), so whatever shapes a segment (a timing preset today, per-key handles later) draws
//! as it plays with no change here. Key edits go through the tracks' own checked setters
//! (`Track::set_value`), so a non-finite value is refused and the key keeps its old one.

use bevy::math::Vec2;
use inbetween_keyframes::{
    ChannelTrack, FillTrack, PathKey, RotationTrack, ScaleTrack, Srgba, Track, TrackSet,
    TrackValue, TranslationTrack, VerticesTrack,
};

use crate::animation::Channel;

/// One number of a channel: which channel, and which of its components.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Component {
    /// The channel.
    pub channel: Channel,
    /// The component's index within the channel's value (x = 0, y = 1; r, g, b, a; vertex
    /// `i`'s x is `2 i`, its y `2 i + 1`).
    pub index: u8,
}

/// A value type split into numbers: the keyframes crate's own components
/// ([`TrackValue::component`]), indexed by `u8` as [`Component::index`] is.
pub trait Components: TrackValue {
    /// How many numbers.
    const COUNT: u8;
    /// Number `i` (0 beyond the count).
    fn number(&self, i: u8) -> f32 {
        TrackValue::component(self, usize::from(i))
    }
    /// Sets number `i` (ignored beyond the count).
    fn set_number(&mut self, i: u8, v: f32) {
        TrackValue::set_component(self, usize::from(i), v);
    }
}

impl Components for f32 {
    const COUNT: u8 = 1;
}
impl Components for Vec2 {
    const COUNT: u8 = 2;
}
impl Components for PathKey {
    const COUNT: u8 = 2;
}
impl Components for [Vec2; 4] {
    const COUNT: u8 = 8;
}
impl Components for Srgba {
    const COUNT: u8 = 4;
}

/// A channel's track as the graph reads it: its value splits into numbers. Sampling is the
/// keyframes crate's [`ChannelTrack::sample_component`] (a translation through its path and timing
/// mode, as playback samples it).
pub trait GraphTrack: ChannelTrack<Value: Components> {}

impl GraphTrack for RotationTrack {}
impl GraphTrack for ScaleTrack {}
impl GraphTrack for VerticesTrack {}
impl GraphTrack for FillTrack {}
impl GraphTrack for TranslationTrack {}

/// Work on one channel's graph track, whichever it is.
pub trait GraphVisitor {
    /// What the work gives back.
    type Output;
    /// Does the work on channel `C`.
    fn visit<C: GraphTrack>(self) -> Self::Output;
}

/// Runs `visitor` on the track type of `channel`. (The keyframes crate's `dispatch` does the
/// same for its `ChannelTrack`; this one adds the bound that values split into numbers.)
pub fn dispatch<V: GraphVisitor>(channel: Channel, visitor: V) -> V::Output {
    match channel {
        Channel::Translation => visitor.visit::<TranslationTrack>(),
        Channel::Rotation => visitor.visit::<RotationTrack>(),
        Channel::Scale => visitor.visit::<ScaleTrack>(),
        Channel::Vertices => visitor.visit::<VerticesTrack>(),
        Channel::Fill => visitor.visit::<FillTrack>(),
    }
}

/// The components a set animates, channel by channel in canonical order (a quad's vertices
/// give eight).
pub fn components_of(set: &TrackSet) -> Vec<Component> {
    struct Count<'a>(&'a TrackSet);
    impl GraphVisitor for Count<'_> {
        type Output = u8;
        fn visit<C: GraphTrack>(self) -> u8 {
            if C::slot(self.0).is_some() {
                <C::Value as Components>::COUNT
            } else {
                0
            }
        }
    }
    let mut out = Vec::new();
    for channel in Channel::ALL {
        let n = dispatch(channel, Count(set));
        out.extend((0..n).map(|index| Component { channel, index }));
    }
    out
}

/// The keys of one component: `(frame, value)`, sorted by frame.
pub fn keys_of(set: &TrackSet, c: Component, out: &mut Vec<(u32, f32)>) {
    struct Keys<'a>(&'a TrackSet, u8, &'a mut Vec<(u32, f32)>);
    impl GraphVisitor for Keys<'_> {
        type Output = ();
        fn visit<C: GraphTrack>(self) {
            if let Some(t) = C::slot(self.0) {
                self.2.extend(
                    t.track()
                        .keys()
                        .iter()
                        .map(|k| (k.frame, k.value.number(self.1))),
                );
            }
        }
    }
    out.clear();
    dispatch(c.channel, Keys(set, c.index, out));
}

/// The played value of a component at `frame`.
pub fn sample(set: &TrackSet, c: Component, frame: f32) -> Option<f32> {
    struct Sample<'a>(&'a TrackSet, u8, f32);
    impl GraphVisitor for Sample<'_> {
        type Output = Option<f32>;
        fn visit<C: GraphTrack>(self) -> Option<f32> {
            C::slot(self.0)
                .as_ref()?
                .sample_component(usize::from(self.1), self.2)
        }
    }
    dispatch(c.channel, Sample(set, c.index, frame))
}

/// Adds `delta` to the component of the key at `frame`; `false` (set unchanged) when there is no
/// such key or the new value is not finite or beyond [`super::graph_view::MAX_VALUE`].
pub fn add_to_key(set: &mut TrackSet, c: Component, frame: u32, delta: f64) -> bool {
    struct Add<'a>(&'a mut TrackSet, u8, u32, f64);
    impl GraphVisitor for Add<'_> {
        type Output = bool;
        fn visit<C: GraphTrack>(self) -> bool {
            let Add(set, i, frame, delta) = self;
            let Some(t) = C::slot_mut(set) else {
                return false;
            };
            let Some(key) = t.track().get(frame) else {
                return false;
            };
            let mut value = key.value;
            let Some(v) = super::graph_view::moved_value(value.number(i), delta) else {
                return false;
            };
            value.set_number(i, v);
            let mut keys: Track<C::Value> = t.track().clone();
            if keys.set_value(frame, value).is_err() {
                return false;
            }
            *t = t.with_track(keys);
            true
        }
    }
    dispatch(c.channel, Add(set, c.index, frame, delta))
}

/// Adds a key to `channel` at `frame` holding the value played there, so the curve passes where
/// it did (the key leaves as the key before it does). `false` when the channel is not animated
/// or a key is already there.
pub fn insert_sampled(set: &mut TrackSet, channel: Channel, frame: u32) -> bool {
    struct Insert<'a>(&'a mut TrackSet, u32);
    impl GraphVisitor for Insert<'_> {
        type Output = bool;
        fn visit<C: GraphTrack>(self) -> bool {
            let Insert(set, frame) = self;
            let Some(t) = C::slot_mut(set) else {
                return false;
            };
            let track = t.track();
            if track.get(frame).is_some() {
                return false;
            }
            // The nearest key's value with every component set to the played one, so a
            // translation key keeps its path handles.
            let Some(near) = track.prev_key(frame).or(track.next_key(frame)).copied() else {
                return false;
            };
            let mut value = near.value;
            for i in 0..<C::Value as Components>::COUNT {
                match t.sample_component(usize::from(i), frame as f32) {
                    Some(v) if v.is_finite() => value.set_number(i, v),
                    _ => return false,
                }
            }
            let mut keys = track.clone();
            // The new key copies its neighbour (frame changed, value as sampled), so whatever a
            // key carries besides its value comes along.
            let key = inbetween_keyframes::Key {
                frame,
                value,
                ..near
            };
            if keys.insert(key).is_err() {
                return false;
            }
            *t = t.with_track(keys);
            true
        }
    }
    dispatch(channel, Insert(set, frame))
}

/// How a component is shown: its label, colour and the factor from stored to shown values
/// (rotation is stored in radians, shown in degrees).
pub fn label(c: Component) -> String {
    let xy = if c.index.is_multiple_of(2) { "x" } else { "y" };
    match c.channel {
        Channel::Translation => format!("Position {xy}"),
        Channel::Rotation => "Rotation (deg)".into(),
        Channel::Scale => format!("Scale {xy}"),
        Channel::Vertices => format!("Vertex {} {xy}", c.index / 2 + 1),
        Channel::Fill => ["Fill r", "Fill g", "Fill b", "Fill a"]
            .get(usize::from(c.index))
            .copied()
            .unwrap_or("Fill")
            .into(),
    }
}

/// Stored-to-shown factor of a component (degrees for rotation).
pub fn display_scale(c: Component) -> f64 {
    match c.channel {
        Channel::Rotation => 180.0 / std::f64::consts::PI,
        _ => 1.0,
    }
}

/// The colour a component's curve is drawn in: x reds, y greens as in most curve editors, a
/// fill's r, g, b in their own hue and alpha grey, each vertex a step round the hue circle.
pub fn colour(c: Component) -> [u8; 3] {
    match (c.channel, c.index) {
        (Channel::Translation, 0) => [235, 90, 90],
        (Channel::Translation, _) => [110, 210, 100],
        (Channel::Rotation, _) => [90, 160, 250],
        (Channel::Scale, 0) => [245, 165, 60],
        (Channel::Scale, _) => [70, 205, 200],
        (Channel::Fill, 0) => [250, 70, 70],
        (Channel::Fill, 1) => [70, 235, 70],
        (Channel::Fill, 2) => [80, 120, 255],
        (Channel::Fill, _) => [200, 200, 200],
        (Channel::Vertices, i) => {
            let hue = f32::from(i) / 8.0;
            hsv(hue, 0.55, 0.95)
        }
    }
}

fn hsv(h: f32, s: f32, v: f32) -> [u8; 3] {
    let i = (h * 6.0).floor();
    let f = h * 6.0 - i;
    let (p, q, t) = (v * (1.0 - s), v * (1.0 - f * s), v * (1.0 - (1.0 - f) * s));
    let (r, g, b) = match (i as i32).rem_euclid(6) {
        0 => (v, t, p),
        1 => (q, v, p),
        2 => (p, v, t),
        3 => (p, q, v),
        4 => (t, p, v),
        _ => (v, p, q),
    };
    [(r * 255.0) as u8, (g * 255.0) as u8, (b * 255.0) as u8]
}

#[cfg(test)]
mod tests {
    use super::*;
    use inbetween_keyframes::{Key, Timing};

    fn set() -> TrackSet {
        let mut rotation = Track::new();
        let _ = rotation.insert(Key::new(0, 0.0, Timing::Linear));
        let _ = rotation.insert(Key::new(10, 1.0, Timing::Linear));
        let translation = Track::from_keys([
            Key::linear(0, PathKey::at(Vec2::new(0.0, 5.0))),
            Key::linear(20, PathKey::at(Vec2::new(100.0, 5.0))),
        ])
        .expect("keys");
        TrackSet {
            translation: Some(TranslationTrack::from_track(translation)),
            rotation: Some(RotationTrack(rotation)),
            ..Default::default()
        }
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
        let s = TrackSet {
            rotation: Some(RotationTrack(rotation)),
            ..Default::default()
        };
        let c = Component {
            channel: Channel::Rotation,
            index: 0,
        };
        for f in [-10.0, 0.0, 4.0, 1e9, f32::NAN] {
            assert_eq!(sample(&s, c, f), Some(2.0), "at {f}");
        }
    }
}
