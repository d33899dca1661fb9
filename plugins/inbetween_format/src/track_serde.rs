//! Serde for [`TrackRecord`]: the variant is the channel's name, looked up in the channel
//! registry, so a registered channel reads and writes with no code of its own here.

use serde::de::{self, Deserializer, EnumAccess, MapAccess, VariantAccess, Visitor};
use serde::ser::{SerializeStructVariant, Serializer};
use serde::{Deserialize, Serialize};

use inbetween_curves::channel;

use crate::schema::{
    Channel, ChannelInfo, Continuity, Key, KeyList, KeyedRecord, PathKind, TimingMode, TrackRecord,
    ValueKind,
};

const TRANSLATION_FIELDS: &[&str] = &["shape", "path", "timing", "keys", "handles", "continuity"];
const KEYED_FIELDS: &[&str] = &["shape", "keys"];

impl Serialize for KeyList {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            KeyList::Scalar(k) => k.serialize(serializer),
            KeyList::Pair(k) => k.serialize(serializer),
            KeyList::Colour(k) => k.serialize(serializer),
            KeyList::Quad(k) => k.serialize(serializer),
        }
    }
}

impl Serialize for TrackRecord {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            TrackRecord::Translation {
                shape,
                path,
                timing,
                keys,
                handles,
                continuity,
            } => {
                let len =
                    4 + usize::from(!handles.is_empty()) + usize::from(!continuity.is_empty());
                let mut v =
                    serializer.serialize_struct_variant("TrackRecord", 0, "Translation", len)?;
                v.serialize_field("shape", shape)?;
                v.serialize_field("path", path)?;
                v.serialize_field("timing", timing)?;
                v.serialize_field("keys", keys)?;
                if handles.is_empty() {
                    v.skip_field("handles")?;
                } else {
                    v.serialize_field("handles", handles)?;
                }
                if continuity.is_empty() {
                    v.skip_field("continuity")?;
                } else {
                    v.serialize_field("continuity", continuity)?;
                }
                v.end()
            }
            TrackRecord::Keyed(k) => {
                let index = u32::from(channel_order(k.channel));
                let mut v = serializer.serialize_struct_variant(
                    "TrackRecord",
                    index,
                    k.channel.name(),
                    2,
                )?;
                v.serialize_field("shape", &k.shape)?;
                v.serialize_field("keys", &k.keys)?;
                v.end()
            }
        }
    }
}

fn channel_order(c: Channel) -> u16 {
    channel::registered()
        .iter()
        .position(|i| i.channel == c)
        .map_or(u16::MAX, |p| p as u16)
}

impl<'de> Deserialize<'de> for TrackRecord {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_enum("TrackRecord", channel::variant_names(), TrackVisitor)
    }
}

struct TrackVisitor;

impl<'de> Visitor<'de> for TrackVisitor {
    type Value = TrackRecord;
    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("a track (the kinds are channels)")
    }
    fn visit_enum<A: EnumAccess<'de>>(self, data: A) -> Result<TrackRecord, A::Error> {
        let (name, variant): (Name, _) = data.variant()?;
        let Some(info) = channel::find(&name.0) else {
            return Err(de::Error::unknown_variant(
                &name.0,
                channel::variant_names(),
            ));
        };
        let fields = if info.channel == Channel::Translation {
            TRANSLATION_FIELDS
        } else {
            KEYED_FIELDS
        };
        variant.struct_variant(fields, Fields(info))
    }
}

/// An identifier (a variant or field name), read as ron reads identifiers.
struct Name(String);

impl<'de> Deserialize<'de> for Name {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Name;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("an identifier")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Name, E> {
                Ok(Name(v.to_string()))
            }
        }
        deserializer.deserialize_identifier(V)
    }
}

/// A shape id, a whole number named as the field.
struct ShapeField(u64);

impl<'de> Deserialize<'de> for ShapeField {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        crate::whole::shape(deserializer).map(ShapeField)
    }
}

/// The fields of the record of channel `.0`.
struct Fields(ChannelInfo);

fn once<T, E: de::Error>(slot: &mut Option<T>, value: T, name: &'static str) -> Result<(), E> {
    if slot.replace(value).is_some() {
        return Err(E::duplicate_field(name));
    }
    Ok(())
}

impl<'de> Visitor<'de> for Fields {
    type Value = TrackRecord;
    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "a {} track", self.0.channel.name())
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<TrackRecord, A::Error> {
        let translation = self.0.channel == Channel::Translation;
        let fields = if translation {
            TRANSLATION_FIELDS
        } else {
            KEYED_FIELDS
        };
        let mut shape = None;
        let mut path: Option<PathKind> = None;
        let mut timing: Option<TimingMode> = None;
        let mut pair_keys: Option<Vec<Key<[f32; 2]>>> = None;
        let mut keys: Option<KeyList> = None;
        let mut handles: Option<Vec<[[f32; 2]; 2]>> = None;
        let mut continuity: Option<Vec<Continuity>> = None;
        while let Some(Name(field)) = map.next_key::<Name>()? {
            match (translation, field.as_str()) {
                (_, "shape") => once(&mut shape, map.next_value::<ShapeField>()?.0, "shape")?,
                (true, "path") => once(&mut path, map.next_value()?, "path")?,
                (true, "timing") => once(&mut timing, map.next_value()?, "timing")?,
                (true, "keys") => once(&mut pair_keys, map.next_value()?, "keys")?,
                (true, "handles") => once(&mut handles, map.next_value()?, "handles")?,
                (true, "continuity") => once(&mut continuity, map.next_value()?, "continuity")?,
                (false, "keys") => {
                    let list = match self.0.kind {
                        ValueKind::Scalar => KeyList::Scalar(map.next_value()?),
                        ValueKind::Pair => KeyList::Pair(map.next_value()?),
                        ValueKind::Colour => KeyList::Colour(map.next_value()?),
                        ValueKind::Quad => KeyList::Quad(map.next_value()?),
                    };
                    once(&mut keys, list, "keys")?
                }
                (_, other) => return Err(de::Error::unknown_field(other, fields)),
            }
        }
        let shape = shape.ok_or_else(|| de::Error::missing_field("shape"))?;
        if translation {
            return Ok(TrackRecord::Translation {
                shape,
                path: path.ok_or_else(|| de::Error::missing_field("path"))?,
                timing: timing.ok_or_else(|| de::Error::missing_field("timing"))?,
                keys: pair_keys.ok_or_else(|| de::Error::missing_field("keys"))?,
                handles: handles.unwrap_or_default(),
                continuity: continuity.unwrap_or_default(),
            });
        }
        Ok(TrackRecord::Keyed(KeyedRecord {
            channel: self.0.channel,
            shape,
            keys: keys.ok_or_else(|| de::Error::missing_field("keys"))?,
        }))
    }
}
