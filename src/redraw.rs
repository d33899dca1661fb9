//! An idle editor costs nothing: the binary runs winit in its reactive mode ([`update_mode`]),
//! so a frame runs only on input, a redraw request or the wait's timeout, and
//! [`request_redraw_while_busy`] asks for the next frame while something moves on its own
//! (playback, an export's progress, a capture waiting for its pipelines). egui asks for the
//! frames its own animations need through bevy_egui.
//!
//! bevy_egui 0.42 gives egui a `ModifiersChanged` event every frame, changed or not, and egui
//! repaints at once on any event, so the editor would never rest:
//! [`drop_unchanged_modifier_events`] keeps only the events that change something.

use std::time::Duration;

use bevy::prelude::*;
use bevy::window::RequestRedraw;
use bevy::winit::{UpdateMode, WinitSettings};
use bevy_egui::EguiInput;
use bevy_egui::egui;
use inbetween_keyframes::KeyframeClock;

use crate::capture::{CaptureRequest, PipelinesReady};
use crate::export::task::ExportTask;

/// The longest an idle editor sleeps when no timer is due (a safety net: every wake-up it
/// needs comes from input, a redraw request or [`wake_for_timers`]).
pub const IDLE_WAKE: Duration = Duration::from_secs(60);

/// How the editor's window loop runs: only when something happened, focused or not, or when
/// `wait` has passed.
pub fn update_mode_waiting(wait: Duration) -> WinitSettings {
    WinitSettings {
        focused_mode: UpdateMode::reactive(wait),
        unfocused_mode: UpdateMode::reactive_low_power(wait),
    }
}

/// The binary's starting mode: nothing due yet.
pub fn update_mode() -> WinitSettings {
    update_mode_waiting(IDLE_WAKE)
}

/// Sets the window loop's wait to the next timer: the autosave, when there is a change it has
/// not written (a frame in a debug build on a software renderer costs a fifth of a second, so
/// waking once a second would cost a fifth of a core).
pub fn wake_for_timers(
    autosave: Res<crate::document_session::Autosave>,
    history: Res<crate::history::History>,
    recovery: Option<Res<crate::document_session::Recovery>>,
    settings: Option<ResMut<WinitSettings>>,
) {
    let Some(mut settings) = settings else {
        return;
    };
    let due = if recovery.is_some() {
        None
    } else {
        autosave.until_due(&history, std::time::Instant::now())
    };
    // At least a frame's time, so a late autosave does not spin.
    let wait = due.map_or(IDLE_WAKE, |d| d.clamp(Duration::from_millis(16), IDLE_WAKE));
    let mode = update_mode_waiting(wait);
    if settings.focused_mode != mode.focused_mode {
        *settings = mode;
    }
}

/// What makes frames change without input.
#[derive(bevy::ecs::system::SystemParam)]
pub struct Busy<'w> {
    clock: Res<'w, KeyframeClock>,
    export: Res<'w, ExportTask>,
    capture: Option<Res<'w, CaptureRequest>>,
    pipelines: Option<Res<'w, PipelinesReady>>,
    preview: Option<Res<'w, crate::mix_preview::MixPreview>>,
}

impl Busy<'_> {
    /// Whether the next frame must come at once: playback, a mix preview, an export, a capture,
    /// or pipelines still compiling.
    pub fn now(&self) -> bool {
        self.clock.is_playing()
            || self.preview.as_ref().is_some_and(|p| p.player.is_some())
            || self.export.progress().is_some()
            || self.capture.as_ref().is_some_and(|c| c.waiting())
            || self.pipelines.as_ref().is_some_and(|p| p.settling())
    }
}

/// Asks winit for the next frame while [`Busy`].
pub fn request_redraw_while_busy(busy: Busy, mut redraw: MessageWriter<RequestRedraw>) {
    if busy.now() {
        redraw.write(RequestRedraw);
    }
}

/// Removes the `ModifiersChanged` events bevy_egui wrote this frame that repeat the modifiers
/// egui already has (see the module docs). Runs between bevy_egui's input and its pass.
pub fn drop_unchanged_modifier_events(
    mut inputs: Query<(Entity, &mut EguiInput)>,
    mut last: Local<bevy::platform::collections::HashMap<Entity, egui::Modifiers>>,
) {
    for (entity, mut input) in &mut inputs {
        let before = last.get(&entity).copied();
        let mut now = before;
        input.events.retain(|event| match event {
            egui::Event::ModifiersChanged(m) => {
                let changed = now != Some(*m);
                now = Some(*m);
                changed
            }
            _ => true,
        });
        if let Some(m) = now {
            last.insert(entity, m);
        }
    }
}
