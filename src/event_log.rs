//! The events playback passes, for the event row's log: each update of a playing clock, the
//! shown clip's event keys between the last frame and this one, by the runtime's own rule
//! ([`inbetween_keyframes::player::playhead`]), so the editor lists what a game would fire.
//! A scrub or a seek passes none.

use std::collections::VecDeque;

use bevy::prelude::*;
use inbetween_keyframes::KeyframeClock;
use inbetween_keyframes::player::Playhead;

use crate::document::DocumentClips;

/// How many passed events the log keeps.
const KEPT: usize = 6;

/// The events playback passed last, oldest first, as `name@frame`.
#[derive(Resource, Default, Debug, Clone, PartialEq)]
pub struct EventLog {
    /// The entries.
    pub recent: VecDeque<String>,
    /// The frame of the last update while playing (`None`: not playing then).
    last: Option<u32>,
    /// The clip the entries are of (another clip shown clears them).
    clip: Option<String>,
}

/// Adds the events the clock passed since the last update to the log.
pub fn log_passed_events(
    clock: Res<KeyframeClock>,
    clips: Res<DocumentClips>,
    mut log: ResMut<EventLog>,
) {
    let frame = clock.frame();
    let Some(clip) = clips.clips.get(clips.current) else {
        return;
    };
    if log.clip.as_deref() != Some(clip.name.as_str()) {
        log.recent.clear();
        log.clip = Some(clip.name.clone());
    }
    if !clock.is_playing() {
        log.last = None;
        return;
    }
    let frames: Vec<u32> = clip.events.iter().map(|e| e.frame).collect();
    let mut head = Playhead::start(clip.frames, true);
    let mut crossed = Vec::new();
    match log.last {
        // Playback starting fires the keys on its first frame.
        None => {
            head.seek(f64::from(frame));
            head.step(0.0, &frames, &mut crossed);
        }
        Some(last) if last != frame => {
            head.seek(f64::from(last));
            head.fresh = false;
            let step =
                (i64::from(frame) - i64::from(last)).rem_euclid(i64::from(clip.frames.max(1)));
            head.step(step as f64, &frames, &mut crossed);
        }
        Some(_) => {}
    }
    log.last = Some(frame);
    for i in crossed {
        let e = &clip.events[i];
        log.recent.push_back(format!("{}@{}", e.name, e.frame));
        while log.recent.len() > KEPT {
            log.recent.pop_front();
        }
    }
}
