//! The clip list: a rig's several animations (idle, walk, wave), each with its own length, loop
//! flag, tracks and events. Every edit here is one [`EditorCommand::SetClips`], so undo brings
//! back the list and the clip shown; the timeline, graph, motion paths, onion skins, bake and
//! export then work on the shown clip.

use bevy::prelude::*;
use inbetween_scene::schema::{ClipRecord, EventKey, MixRecord};

use crate::document::DocumentClips;
use crate::document::spawn::clip_state;
use crate::history::EditorCommand;

/// One edit of the clip list, as the panel and the shortcuts send it.
#[derive(Clone, Debug, PartialEq)]
pub enum ClipEdit {
    /// Show clip `i` on the timeline.
    Show(usize),
    /// Show the clip `n` places after the shown one (negative: before), wrapping.
    Step(i32),
    /// A new empty clip after the shown one, as long as it, shown.
    Add,
    /// A copy of the shown clip (keys and events), after it, shown.
    Duplicate,
    /// Rename clip `i` (mixes follow the name).
    Rename(usize, String),
    /// Delete clip `i` (not the last one); its mixes go with it.
    Delete(usize),
    /// Move clip `i` by `n` places.
    Move(usize, i32),
    /// Set whether clip `i` loops.
    SetLooping(usize, bool),
    /// A new event key on the shown clip at this frame.
    AddEvent(u32),
    /// Move the shown clip's event key `i` to a frame.
    MoveEvent(usize, u32),
    /// Replace the shown clip's event key `i` (its name and payload).
    SetEvent(usize, EventKey),
    /// A copy of the shown clip's event key `i` at a frame.
    CopyEvent(usize, u32),
    /// Delete the shown clip's event key `i`.
    DeleteEvent(usize),
    /// Copies of these event keys on the shown clip, moved together so the first lands on the
    /// frame (keys past the clip's end go to its last frame): what Paste does with copied events.
    PasteEvents(Vec<EventKey>, u32),
    /// Delete these event keys of the shown clip (each once).
    DeleteEvents(Vec<EventKey>),
    /// Set the cross-fade from the shown clip to clip `to`, seconds (what a game uses).
    SetMix(String, f32),
}

/// The command that makes `edit`, or why it cannot be made (`Ok(None)`: nothing to do).
pub fn clip_command(world: &mut World, edit: &ClipEdit) -> Result<Option<EditorCommand>, String> {
    let before = clip_state(world);
    let mut after = before.clone();
    let n = after.clips.len();
    match edit {
        ClipEdit::Show(i) => after.show(*i),
        ClipEdit::Step(k) => {
            let next = (after.current as i64 + i64::from(*k)).rem_euclid(n as i64);
            after.show(next as usize);
        }
        ClipEdit::Add => {
            let shown = &after.clips[after.current];
            let clip = ClipRecord {
                name: unused_name(&after, "clip"),
                frames: shown.frames,
                looping: true,
                tracks: Vec::new(),
                events: Vec::new(),
            };
            after.clips.insert(after.current + 1, clip);
            after.show(after.current + 1);
        }
        ClipEdit::Duplicate => {
            let mut copy = after.clips[after.current].clone();
            copy.name = unused_name(&after, &format!("{} copy", copy.name));
            after.clips.insert(after.current + 1, copy);
            after.show(after.current + 1);
        }
        ClipEdit::Rename(i, name) => {
            let name = name.trim().to_owned();
            let Some(old) = after.clips.get(*i).map(|c| c.name.clone()) else {
                return Ok(None);
            };
            if name == old {
                return Ok(None);
            }
            if let Some(why) = inbetween_scene::schema::name_problem(&name) {
                return Err(format!("the clip name {name:?} {why}"));
            }
            if after.clips.iter().any(|c| c.name == name) {
                return Err(format!("there is a clip called {name:?} already"));
            }
            for pair in &mut after.mix.pairs {
                for side in [&mut pair.from, &mut pair.to] {
                    if *side == old {
                        side.clone_from(&name);
                    }
                }
            }
            after.clips[*i].name = name;
        }
        ClipEdit::Delete(i) => {
            if n <= 1 {
                return Err("a document keeps at least one clip".into());
            }
            let Some(gone) = after.clips.get(*i).map(|c| c.name.clone()) else {
                return Ok(None);
            };
            after.clips.remove(*i);
            after.mix.pairs.retain(|p| p.from != gone && p.to != gone);
            if after.current > *i || after.current >= after.clips.len() {
                after.current = after.current.saturating_sub(1);
            }
        }
        ClipEdit::Move(i, k) => {
            let to = (*i as i64 + i64::from(*k)).clamp(0, n as i64 - 1) as usize;
            if *i >= n || to == *i {
                return Ok(None);
            }
            let shown = after.clips[after.current].name.clone();
            let clip = after.clips.remove(*i);
            after.clips.insert(to, clip);
            after.current = after
                .clips
                .iter()
                .position(|c| c.name == shown)
                .unwrap_or(0);
        }
        ClipEdit::SetLooping(i, looping) => match after.clips.get_mut(*i) {
            Some(c) => c.looping = *looping,
            None => return Ok(None),
        },
        ClipEdit::AddEvent(frame) => {
            let name = "event".to_owned();
            let events = &mut after.clips[after.current].events;
            events.push(EventKey::new(*frame, name));
        }
        ClipEdit::MoveEvent(i, frame) => match after.clips[after.current].events.get_mut(*i) {
            Some(e) => e.frame = *frame,
            None => return Ok(None),
        },
        ClipEdit::SetEvent(i, key) => {
            if let Some(why) = inbetween_scene::schema::name_problem(&key.name) {
                return Err(format!("the event name {:?} {why}", key.name));
            }
            if key.float.is_some_and(|x| !x.is_finite()) {
                return Err("an event's float must be a number".into());
            }
            match after.clips[after.current].events.get_mut(*i) {
                Some(e) => *e = key.clone(),
                None => return Ok(None),
            }
        }
        ClipEdit::CopyEvent(i, frame) => {
            let events = &mut after.clips[after.current].events;
            let Some(mut copy) = events.get(*i).cloned() else {
                return Ok(None);
            };
            copy.frame = *frame;
            events.push(copy);
        }
        ClipEdit::DeleteEvent(i) => {
            let events = &mut after.clips[after.current].events;
            if *i >= events.len() {
                return Ok(None);
            }
            events.remove(*i);
        }
        ClipEdit::PasteEvents(keys, at) => {
            let first = keys.iter().map(|k| k.frame).min().unwrap_or(0);
            let clip = &mut after.clips[after.current];
            let last = clip.frames.saturating_sub(1);
            for key in keys {
                let mut copy = key.clone();
                copy.frame = (key.frame - first).saturating_add(*at).min(last);
                clip.events.push(copy);
            }
        }
        ClipEdit::DeleteEvents(keys) => {
            let events = &mut after.clips[after.current].events;
            for key in keys {
                if let Some(i) = events.iter().position(|e| e == key) {
                    events.remove(i);
                }
            }
        }
        ClipEdit::SetMix(to, seconds) => {
            if !seconds.is_finite() || *seconds < 0.0 {
                return Err(format!("a mix of {seconds} s: give 0 or more seconds"));
            }
            let from = after.clips[after.current].name.clone();
            let pairs = &mut after.mix.pairs;
            match pairs.iter_mut().find(|m| m.from == from && m.to == *to) {
                Some(m) => m.seconds = *seconds,
                None => pairs.push(MixRecord {
                    from,
                    to: to.clone(),
                    seconds: *seconds,
                }),
            }
        }
    }
    // Event keys in frame order (keys of one frame keep their order).
    after.clips[after.current].events.sort_by_key(|e| e.frame);
    if after == before {
        return Ok(None);
    }
    Ok(Some(EditorCommand::SetClips {
        before: Box::new(before),
        after: Box::new(after),
    }))
}

/// The event keys selected on the event row, of the clip named `clip` (a selection in another
/// clip counts for nothing there). Kept by value: a key an edit changed is no longer selected.
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct EventSelection {
    /// The clip the keys are in.
    pub clip: String,
    /// The selected keys.
    pub keys: Vec<EventKey>,
}

impl EventSelection {
    /// The selected keys of the clip named `clip`.
    pub fn in_clip(&self, clip: &str) -> &[EventKey] {
        if self.clip == clip { &self.keys } else { &[] }
    }
}

/// The event keys copied last, in frame order.
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct EventClipboard(pub Vec<EventKey>);

/// The selected event keys of the shown clip.
pub fn selected_events(world: &World) -> Vec<EventKey> {
    let clips = world.resource::<DocumentClips>();
    let Some(shown) = clips.clips.get(clips.current) else {
        return Vec::new();
    };
    let selected = world.resource::<EventSelection>().in_clip(&shown.name);
    // Only keys the clip still has (an undo may have taken one away).
    selected
        .iter()
        .filter(|k| shown.events.contains(k))
        .cloned()
        .collect()
}

/// Selects the event keys the shown clip has now and did not have in `before` (what a paste
/// added), and only those.
pub fn select_new_events(world: &mut World, before: &DocumentClips) {
    let clips = world.resource::<DocumentClips>();
    let Some(shown) = clips.clips.get(clips.current) else {
        return;
    };
    let mut old: Vec<&EventKey> = before
        .clips
        .iter()
        .find(|c| c.name == shown.name)
        .map(|c| c.events.iter().collect())
        .unwrap_or_default();
    let mut added = Vec::new();
    for key in &shown.events {
        match old.iter().position(|k| *k == key) {
            Some(i) => {
                old.remove(i);
            }
            None => added.push(key.clone()),
        }
    }
    let clip = shown.name.clone();
    *world.resource_mut::<EventSelection>() = EventSelection { clip, keys: added };
}

/// `base`, or `base 2`, `base 3`... whichever no clip has.
fn unused_name(clips: &DocumentClips, base: &str) -> String {
    let taken = |name: &str| clips.clips.iter().any(|c| c.name == name);
    if !taken(base) {
        return base.to_owned();
    }
    (2..)
        .map(|i| format!("{base} {i}"))
        .find(|name| !taken(name))
        .unwrap_or_else(|| base.to_owned())
}
