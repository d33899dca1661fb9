//! The animated channels of a shape, named once for the file format, the keyframe tracks and the
//! editor: the Bevy-free half of a channel ([`ChannelSpec`]) and the registry that holds every
//! channel a process knows ([`register`], [`registered`], [`find`]).
//!
//! A channel is identified by a [`Channel`]: its name in the file (the track record's variant,
//! `Rotation(shape: 1, keys: [...])`) and its place in the canonical order of a shape's tracks.
//! The format reads, writes and validates any registered channel from its [`ChannelInfo`]
//! alone; `inbetween_keyframes` adds the Bevy half (the component, sampling) and registers both
//! with `app.register_channel::<C>()`.

use std::sync::{LazyLock, RwLock};

use serde::{Deserialize, Serialize};

/// The channel a track animates: its name in the file and its place in the canonical order of a
/// shape's tracks (ordered by `order`, then name).
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Channel {
    order: u16,
    name: &'static str,
}

// The built-in channels keep the names they had as enum variants, so `Channel::Rotation` reads
// (and matches) as before.
#[allow(non_upper_case_globals)]
impl Channel {
    /// Position along a path.
    pub const Translation: Channel = Channel::new(0, "Translation");
    /// Rotation angle.
    pub const Rotation: Channel = Channel::new(1, "Rotation");
    /// Scale.
    pub const Scale: Channel = Channel::new(2, "Scale");
    /// A quad's four vertices.
    pub const Vertices: Channel = Channel::new(3, "Vertices");
    /// Fill colour.
    pub const Fill: Channel = Channel::new(4, "Fill");
}

impl Channel {
    /// A channel named `name` in the file, placed `order` among a shape's tracks.
    pub const fn new(order: u16, name: &'static str) -> Self {
        Channel { order, name }
    }

    /// The channel's name in the file (the track record's variant).
    pub fn name(self) -> &'static str {
        self.name
    }

    /// Every registered channel, in the canonical order.
    pub fn all() -> Vec<Channel> {
        registered().into_iter().map(|c| c.channel).collect()
    }
}

impl std::fmt::Debug for Channel {
    /// The name, as the enum this type replaced printed it (messages show it).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name)
    }
}

impl std::fmt::Display for Channel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name)
    }
}

impl Serialize for Channel {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name)
    }
}

impl<'de> Deserialize<'de> for Channel {
    /// A registered channel's name.
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = std::borrow::Cow::<'de, str>::deserialize(deserializer)?;
        find(&name)
            .map(|c| c.channel)
            .ok_or_else(|| serde::de::Error::unknown_variant(&name, variant_names()))
    }
}

/// What a channel's value is, as the file writes a key's value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ValueKind {
    /// One number: `1.5`.
    Scalar,
    /// Two numbers: `(x, y)`.
    Pair,
    /// An sRGBA colour, four numbers in `0..=1`: `(r, g, b, a)`.
    Colour,
    /// Four points: `((x, y), (x, y), (x, y), (x, y))`.
    Quad,
}

impl ValueKind {
    /// How many numbers a value has.
    pub const fn components(self) -> usize {
        match self {
            ValueKind::Scalar => 1,
            ValueKind::Pair => 2,
            ValueKind::Colour => 4,
            ValueKind::Quad => 8,
        }
    }
}

/// The Bevy-free half of a channel: what the file and the editor need to know of it.
pub trait ChannelSpec: 'static {
    /// Its name in the file and its place among a shape's tracks.
    const CHANNEL: Channel;
    /// What a key's value is.
    const KIND: ValueKind;
    /// The range every component must be in (a [`ValueKind::Colour`] is always `0..=1`);
    /// `None`: any finite number.
    const RANGE: Option<[f32; 2]> = None;
    /// The editor's name for it (timeline row, graph tree).
    const LABEL: &'static str;
    /// The names of its components, in index order (empty for one component).
    const COMPONENTS: &'static [&'static str] = &[];
    /// The graph editor's colour of each component (the last repeats).
    const COLOURS: &'static [[u8; 3]];
    /// Factor from stored to shown values (degrees for an angle stored in radians).
    const DISPLAY_SCALE: f64 = 1.0;
    /// The unit of shown values, when not plain numbers (`"deg"`).
    const UNIT: &'static str = "";
    /// The value of a shape that has no track of this channel (empty: the shape's own value,
    /// as for the built-in channels, whose values the shape record holds).
    const DEFAULT: &'static [f32] = &[];
    /// How two values of it mix in a cross-fade.
    const BLEND: Blend = Blend::Linear;
}

/// How a cross-fade mixes two values of a channel, `a` to `b` by weight `w` in `0..=1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Blend {
    /// Each number `a + (b - a) w`.
    Linear,
    /// An angle in radians, by the shortest arc: `a + wrap(b - a) w`, `wrap` into `(-pi, pi]`.
    Angle,
    /// An sRGBA colour, mixed in linear light (the alpha linearly).
    Colour,
    /// A held value (which image, draw order): `a` below the switch weight, `b` from it on.
    Step,
}

/// A channel's [`ChannelSpec`] as a value, what the registry holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChannelInfo {
    /// See [`ChannelSpec::CHANNEL`].
    pub channel: Channel,
    /// See [`ChannelSpec::KIND`].
    pub kind: ValueKind,
    /// See [`ChannelSpec::RANGE`].
    pub range: Option<[f32; 2]>,
    /// See [`ChannelSpec::LABEL`].
    pub label: &'static str,
    /// See [`ChannelSpec::COMPONENTS`].
    pub components: &'static [&'static str],
    /// See [`ChannelSpec::COLOURS`].
    pub colours: &'static [[u8; 3]],
    /// See [`ChannelSpec::DISPLAY_SCALE`].
    pub display_scale: f64,
    /// See [`ChannelSpec::UNIT`].
    pub unit: &'static str,
    /// See [`ChannelSpec::DEFAULT`].
    pub default: &'static [f32],
    /// See [`ChannelSpec::BLEND`].
    pub blend: Blend,
}

impl ChannelInfo {
    /// The info of `S`.
    pub const fn of<S: ChannelSpec>() -> Self {
        ChannelInfo {
            channel: S::CHANNEL,
            kind: S::KIND,
            range: match S::KIND {
                ValueKind::Colour => Some([0.0, 1.0]),
                _ => S::RANGE,
            },
            label: S::LABEL,
            components: S::COMPONENTS,
            colours: S::COLOURS,
            display_scale: S::DISPLAY_SCALE,
            unit: S::UNIT,
            default: S::DEFAULT,
            blend: S::BLEND,
        }
    }

    /// The label of component `i`: the channel's label with the component's name and the unit.
    pub fn component_label(&self, i: usize) -> String {
        let mut out = match self.components.get(i) {
            Some(name) => format!("{} {name}", self.label),
            None => self.label.to_string(),
        };
        if !self.unit.is_empty() {
            out.push_str(&format!(" ({})", self.unit));
        }
        out
    }

    /// The colour of component `i`'s curve.
    pub fn colour(&self, i: usize) -> [u8; 3] {
        self.colours
            .get(i)
            .or(self.colours.last())
            .copied()
            .unwrap_or([200, 200, 200])
    }
}

/// Translation: the file's and the editor's half (the path and its timing are the format's own
/// record, not a keyed value).
pub struct TranslationSpec;
impl ChannelSpec for TranslationSpec {
    const CHANNEL: Channel = Channel::Translation;
    const KIND: ValueKind = ValueKind::Pair;
    const LABEL: &'static str = "Position";
    const COMPONENTS: &'static [&'static str] = &["x", "y"];
    const COLOURS: &'static [[u8; 3]] = &[[235, 90, 90], [110, 210, 100]];
}
inventory::submit! { KnownChannel(ChannelInfo::of::<TranslationSpec>()) }

/// Rotation, radians, shown in degrees.
pub struct RotationSpec;
impl ChannelSpec for RotationSpec {
    const CHANNEL: Channel = Channel::Rotation;
    const KIND: ValueKind = ValueKind::Scalar;
    const BLEND: Blend = Blend::Angle;
    const LABEL: &'static str = "Rotation";
    const COLOURS: &'static [[u8; 3]] = &[[90, 160, 250]];
    const DISPLAY_SCALE: f64 = 180.0 / std::f64::consts::PI;
    const UNIT: &'static str = "deg";
}
inventory::submit! { KnownChannel(ChannelInfo::of::<RotationSpec>()) }

/// Scale.
pub struct ScaleSpec;
impl ChannelSpec for ScaleSpec {
    const CHANNEL: Channel = Channel::Scale;
    const KIND: ValueKind = ValueKind::Pair;
    const LABEL: &'static str = "Scale";
    const COMPONENTS: &'static [&'static str] = &["x", "y"];
    const COLOURS: &'static [[u8; 3]] = &[[245, 165, 60], [70, 205, 200]];
}
inventory::submit! { KnownChannel(ChannelInfo::of::<ScaleSpec>()) }

/// A quad's four vertices.
pub struct VerticesSpec;
impl ChannelSpec for VerticesSpec {
    const CHANNEL: Channel = Channel::Vertices;
    const KIND: ValueKind = ValueKind::Quad;
    const LABEL: &'static str = "Vertices";
    const COMPONENTS: &'static [&'static str] =
        &["1 x", "1 y", "2 x", "2 y", "3 x", "3 y", "4 x", "4 y"]; // "Vertices 1 x"
    // A step round the hue circle per vertex.
    const COLOURS: &'static [[u8; 3]] = &[
        [242, 109, 109],
        [242, 214, 109],
        [162, 242, 109],
        [109, 242, 162],
        [109, 214, 242],
        [109, 109, 242],
        [214, 109, 242],
        [242, 109, 162],
    ];
}
inventory::submit! { KnownChannel(ChannelInfo::of::<VerticesSpec>()) }

/// Fill colour, sRGBA.
pub struct FillSpec;
impl ChannelSpec for FillSpec {
    const CHANNEL: Channel = Channel::Fill;
    const KIND: ValueKind = ValueKind::Colour;
    const BLEND: Blend = Blend::Colour;
    const LABEL: &'static str = "Fill";
    const COMPONENTS: &'static [&'static str] = &["r", "g", "b", "a"];
    const COLOURS: &'static [[u8; 3]] = &[
        [250, 70, 70],
        [70, 235, 70],
        [80, 120, 255],
        [200, 200, 200],
    ];
}
inventory::submit! { KnownChannel(ChannelInfo::of::<FillSpec>()) }

/// Two channels with one name or one place, and a channel registered twice with other settings.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("channel {new} clashes with the registered channel {old}")]
pub struct ChannelClash {
    /// The channel already registered.
    pub old: Channel,
    /// The channel refused.
    pub new: Channel,
}

/// A channel every process that links the submitting crate knows, with no app and no call:
/// submitted beside its spec (`inventory::submit! { KnownChannel(ChannelInfo::of::<S>()) }`),
/// so the format reads its tracks before any app exists and no list of channels is kept by hand.
pub struct KnownChannel(pub ChannelInfo);

inventory::collect!(KnownChannel);

/// The registry: the submitted channels ([`KnownChannel`]), then what [`register`] added.
/// Sorted by channel. A submission that clashes with an earlier one is left out (a test of
/// each crate that submits checks there is none).
static REGISTRY: LazyLock<RwLock<Vec<ChannelInfo>>> = LazyLock::new(|| {
    let mut list: Vec<ChannelInfo> = Vec::new();
    for KnownChannel(info) in inventory::iter::<KnownChannel> {
        if !list.iter().any(|c| clashes(c, info) || c == info) {
            list.push(*info);
        }
    }
    list.sort_by_key(|c| c.channel);
    RwLock::new(list)
});

/// Whether `a` and `b` share a name or a place but are not the same channel.
fn clashes(a: &ChannelInfo, b: &ChannelInfo) -> bool {
    a != b && (a.channel.name == b.channel.name || a.channel.order == b.channel.order)
}

/// The submitted channels that clash with another submission (empty unless two crates give
/// one name or one place to different channels).
pub fn clashing_submissions() -> Vec<Channel> {
    let all: Vec<&ChannelInfo> = inventory::iter::<KnownChannel>
        .into_iter()
        .map(|k| &k.0)
        .collect();
    all.iter()
        .filter(|a| all.iter().any(|b| clashes(a, b)))
        .map(|a| a.channel)
        .collect()
}

/// The variant names the file knows, for error messages (rebuilt when a channel is registered;
/// leaked once per registration, which happens a handful of times per process).
static NAMES: LazyLock<RwLock<&'static [&'static str]>> =
    LazyLock::new(|| RwLock::new(leak_names(&read())));

fn read() -> Vec<ChannelInfo> {
    // A panic while holding the lock cannot leave the list half-written (pushes are whole).
    REGISTRY
        .read()
        .map_or_else(|e| e.into_inner().clone(), |r| r.clone())
}

fn leak_names(infos: &[ChannelInfo]) -> &'static [&'static str] {
    Box::leak(infos.iter().map(|c| c.channel.name).collect())
}

/// Registers a channel so files may hold its tracks. Registering the same info again does
/// nothing; another channel with its name or its place is refused.
pub fn register(info: ChannelInfo) -> Result<(), ChannelClash> {
    // The names first: building them reads the registry, which the write below locks.
    let _ = variant_names();
    let mut list = REGISTRY.write().unwrap_or_else(|e| e.into_inner());
    if let Some(old) = list
        .iter()
        .find(|c| c.channel.name == info.channel.name || c.channel.order == info.channel.order)
    {
        return if *old == info {
            Ok(())
        } else {
            Err(ChannelClash {
                old: old.channel,
                new: info.channel,
            })
        };
    }
    list.push(info);
    list.sort_by_key(|c| c.channel);
    let names = leak_names(&list);
    drop(list);
    *NAMES.write().unwrap_or_else(|e| e.into_inner()) = names;
    Ok(())
}

/// Every registered channel, in the canonical order.
pub fn registered() -> Vec<ChannelInfo> {
    read()
}

/// The registered channel named `name` in the file.
pub fn find(name: &str) -> Option<ChannelInfo> {
    REGISTRY
        .read()
        .unwrap_or_else(|e| e.into_inner())
        .iter()
        .find(|c| c.channel.name == name)
        .copied()
}

/// The registered info of `channel`.
pub fn info(channel: Channel) -> Option<ChannelInfo> {
    find(channel.name).filter(|c| c.channel == channel)
}

/// The names of the registered channels (for "expected one of" messages).
pub fn variant_names() -> &'static [&'static str] {
    *NAMES.read().unwrap_or_else(|e| e.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_builtins_are_registered_in_order_and_clashes_are_refused() {
        let all = Channel::all();
        let builtins = [
            Channel::Translation,
            Channel::Rotation,
            Channel::Scale,
            Channel::Vertices,
            Channel::Fill,
        ];
        assert_eq!(&all[..5], &builtins);
        assert_eq!(find("Rotation").map(|c| c.kind), Some(ValueKind::Scalar));
        assert_eq!(register(ChannelInfo::of::<RotationSpec>()), Ok(()));
        let clash = ChannelInfo {
            channel: Channel::new(1, "Spin"),
            ..ChannelInfo::of::<RotationSpec>()
        };
        assert!(register(clash).is_err(), "same place as rotation");
        assert!(find("Spin").is_none());
        assert_eq!(clashing_submissions(), Vec::<Channel>::new());
        assert_eq!(
            ChannelInfo::of::<FillSpec>().range,
            Some([0.0, 1.0]),
            "a colour is in 0..=1"
        );
    }
}
