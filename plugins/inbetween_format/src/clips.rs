//! Clips, events and mixes (format 4): one rig, several named animations.
//!
//! A document is one rig (its shapes, their setup pose, its IK chains) and one or more clips.
//! The **first clip** is the document's `frames` and `tracks`, as in every format before 4, with
//! its name, loop flag and events in [`SceneFile::clip`]; the others follow in
//! [`SceneFile::clips`]. So a file from before clips is one clip named `main` with no edits, and
//! a one-clip document keeps its bytes. A clip that does not key a channel of a shape leaves it
//! at the setup pose.
//!
//! **Events** are keys on a clip's event row ([`EventKey`]): a name and, optionally, an int, a
//! float and a string; a payload a key leaves out is its name's default
//! ([`SceneFile::events`], Spine's `EventData`). **Mixes** say how long a cross-fade from one
//! clip to another lasts ([`MixTable`], Spine's `AnimationStateData`): per pair, else the
//! default.

use serde::{Deserialize, Serialize};

use crate::schema::{SceneFile, TrackRecord};
use crate::whole;

/// The name of the clip a document from before clips holds.
pub const MAIN_CLIP: &str = "main";

/// The longest clip or event name, in bytes.
pub const MAX_NAME_BYTES: usize = 256;

/// The longest event string, in bytes.
pub const MAX_EVENT_STRING_BYTES: usize = 4096;

/// Why `name` cannot name a clip or an event, if it cannot: empty (or only spaces), longer
/// than [`MAX_NAME_BYTES`], or with a control character. The file's rule, which an editor checks
/// before it makes an edit.
pub fn name_problem(name: &str) -> Option<&'static str> {
    if name.trim().is_empty() {
        Some("is empty")
    } else if name.len() > MAX_NAME_BYTES {
        Some("is longer than 256 bytes")
    } else if name.chars().any(char::is_control) {
        Some("has a control character")
    } else {
        None
    }
}

/// The first clip's name, loop flag and events; its length and tracks are the document's
/// `frames` and `tracks`. Written only when not [`ClipHead::default`].
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ClipHead {
    /// Its name, unique among the document's clips, not empty.
    pub name: String,
    /// Whether it plays on a loop (else it stops on its last frame).
    #[serde(default = "yes", skip_serializing_if = "is_yes")]
    pub looping: bool,
    /// Its event keys, in frame order (several on one frame fire in this order).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub events: Vec<EventKey>,
}

impl Default for ClipHead {
    /// `main`, looping, no events: a document from before clips.
    fn default() -> Self {
        ClipHead {
            name: MAIN_CLIP.to_owned(),
            looping: true,
            events: Vec::new(),
        }
    }
}

impl ClipHead {
    /// True for `main`, looping, without events (which files leave out).
    pub fn is_default(&self) -> bool {
        *self == ClipHead::default()
    }
}

/// A clip after the first: its name, length, loop flag, tracks and events.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ClipRecord {
    /// Its name, unique among the document's clips, not empty.
    pub name: String,
    /// Its length in frames, as the document's `frames` (frames `0..frames` play).
    #[serde(deserialize_with = "whole::frames")]
    pub frames: u32,
    /// Whether it plays on a loop.
    #[serde(default = "yes", skip_serializing_if = "is_yes")]
    pub looping: bool,
    /// Its tracks, as the document's `tracks` (canonical: by shape, then channel).
    #[serde(default)]
    pub tracks: Vec<TrackRecord>,
    /// Its event keys, in frame order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub events: Vec<EventKey>,
}

/// One event key: at `frame`, event `name` with a payload; what it leaves out is the name's
/// default ([`EventRecord`]).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct EventKey {
    /// The frame it fires on.
    #[serde(deserialize_with = "whole::frame")]
    pub frame: u32,
    /// The event's name, not empty.
    pub name: String,
    /// An integer payload.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub int: Option<i32>,
    /// A float payload (finite).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub float: Option<f32>,
    /// A string payload.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub string: Option<String>,
}

impl EventKey {
    /// An event key with no payload of its own.
    pub fn new(frame: u32, name: impl Into<String>) -> Self {
        EventKey {
            frame,
            name: name.into(),
            int: None,
            float: None,
            string: None,
        }
    }
}

/// An event name's default payload.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct EventRecord {
    /// The event's name, unique among the defaults.
    pub name: String,
    /// The int a key of this name carries when it gives none.
    #[serde(default, skip_serializing_if = "is_zero_i32")]
    pub int: i32,
    /// The float, likewise (finite).
    #[serde(default, skip_serializing_if = "is_zero_f32")]
    pub float: f32,
    /// The string, likewise.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub string: String,
}

/// An event's payload, the key's own or its name's default.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Payload {
    /// The int.
    pub int: i32,
    /// The float.
    pub float: f32,
    /// The string.
    pub string: String,
}

/// How long cross-fades last, in seconds: per (from, to) pair, else `default`.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct MixTable {
    /// The mix of a pair the table does not list, seconds (finite, `>= 0`; 0 switches at once,
    /// Spine's default).
    #[serde(default, skip_serializing_if = "is_zero_f32")]
    pub default: f32,
    /// The listed pairs.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub pairs: Vec<MixRecord>,
}

impl MixTable {
    /// True for no mixes (which files leave out).
    pub fn is_default(&self) -> bool {
        *self == MixTable::default()
    }

    /// The mix from clip `from` to clip `to`, seconds.
    pub fn seconds(&self, from: &str, to: &str) -> f32 {
        self.pairs
            .iter()
            .find(|m| m.from == from && m.to == to)
            .map_or(self.default, |m| m.seconds)
    }
}

/// One pair's mix.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MixRecord {
    /// The clip faded out.
    pub from: String,
    /// The clip faded in.
    pub to: String,
    /// The mix's length, seconds (finite, `>= 0`).
    pub seconds: f32,
}

/// One clip of a document, whichever place it has in the file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClipView<'a> {
    /// Its name.
    pub name: &'a str,
    /// Its length in frames.
    pub frames: u32,
    /// Whether it loops.
    pub looping: bool,
    /// Its tracks.
    pub tracks: &'a [TrackRecord],
    /// Its event keys.
    pub events: &'a [EventKey],
}

impl SceneFile {
    /// Every clip, the first one first.
    pub fn clip_views(&self) -> Vec<ClipView<'_>> {
        let first = ClipView {
            name: &self.clip.name,
            frames: self.frames,
            looping: self.clip.looping,
            tracks: &self.tracks,
            events: &self.clip.events,
        };
        std::iter::once(first)
            .chain(self.clips.iter().map(|c| ClipView {
                name: &c.name,
                frames: c.frames,
                looping: c.looping,
                tracks: &c.tracks,
                events: &c.events,
            }))
            .collect()
    }

    /// The clip called `name`.
    pub fn clip_named(&self, name: &str) -> Option<ClipView<'_>> {
        self.clip_views().into_iter().find(|c| c.name == name)
    }

    /// The same document with clip `name` first (its length and tracks at the top level, where
    /// a one-clip reader, a sampler or an exporter looks) and the first clip in its place.
    /// `None` when no clip has that name.
    pub fn showing(&self, name: &str) -> Option<SceneFile> {
        if self.clip.name == name {
            return Some(self.clone());
        }
        let i = self.clips.iter().position(|c| c.name == name)?;
        let mut out = self.clone();
        let shown = std::mem::replace(
            &mut out.clips[i],
            ClipRecord {
                name: std::mem::take(&mut out.clip.name),
                frames: out.frames,
                looping: out.clip.looping,
                tracks: std::mem::take(&mut out.tracks),
                events: std::mem::take(&mut out.clip.events),
            },
        );
        out.frames = shown.frames;
        out.tracks = shown.tracks;
        out.clip = ClipHead {
            name: shown.name,
            looping: shown.looping,
            events: shown.events,
        };
        Some(out)
    }

    /// The payload `key` carries: its own, else its name's default, else zero and empty.
    pub fn payload(&self, key: &EventKey) -> Payload {
        let default = self.events.iter().find(|e| e.name == key.name);
        Payload {
            int: key.int.or(default.map(|d| d.int)).unwrap_or(0),
            float: key.float.or(default.map(|d| d.float)).unwrap_or(0.0),
            string: key
                .string
                .clone()
                .or(default.map(|d| d.string.clone()))
                .unwrap_or_default(),
        }
    }

    /// Whether the document uses anything of format 4: clips after the first, a named,
    /// non-looping or evented first clip, event defaults or mixes.
    pub fn has_clips(&self) -> bool {
        !(self.clip.is_default()
            && self.clips.is_empty()
            && self.events.is_empty()
            && self.mix.is_default())
    }
}

fn yes() -> bool {
    true
}

fn is_yes(b: &bool) -> bool {
    *b
}

fn is_zero_f32(x: &f32) -> bool {
    *x == 0.0 && x.is_sign_positive()
}

fn is_zero_i32(x: &i32) -> bool {
    *x == 0
}
