//! The inspector's Keyed values section: every registered channel whose value lives only in its
//! keys (opacity, and whatever such channel is registered next), for the single selected shape. Each shows
//! its value at the playhead (the track's, or the channel's default when it has none), one
//! number per component; dragging a number keys the channel at the playhead with the new value
//! (previewed while dragging, one `SetTracks` command on release; Escape puts it back), and its
//! Key button (lit when a key is at the playhead) keys the value shown.

use bevy_egui::egui;
use inbetween_keyframes::{ChannelInfo, Pose};
use inbetween_shapes::ShapeId;

use super::UiIntent;
use crate::animation::{Channel, TrackSet};
use crate::edit_session::EditSession;
use crate::history::{Change, EditorCommand, SubmitCommand};

/// The section's state across frames: a drag in progress.
#[derive(Default, Debug)]
pub struct KeyedValuesSection {
    /// The shape and its tracks when the drag began and as last previewed.
    session: Option<(ShapeId, TrackSet, TrackSet)>,
    edit: EditSession,
}

/// The channels this section shows, in the canonical order: those with a default value, whose
/// value lives in their keys alone. (The others are the shape record's own position,
/// rotation, scale, geometry and fill, which the inspector's fields above edit.)
pub fn shown_channels() -> Vec<ChannelInfo> {
    inbetween_keyframes::registry::entries()
        .iter()
        .map(|e| e.info)
        .filter(|i| !i.default.is_empty())
        .collect()
}

/// Channel `info`'s value at `frame`: its track's, or its default.
pub fn value_at(tracks: &TrackSet, info: &ChannelInfo, frame: u32) -> Vec<f32> {
    let n = info.kind.components();
    (0..n)
        .map(|i| {
            tracks
                .sample_component(info.channel, i, frame as f32)
                .or_else(|| info.default.get(i).copied())
                .unwrap_or(0.0)
        })
        .collect()
}

/// `tracks` with `channel` keyed at `frame` to `value`.
fn keyed(tracks: &TrackSet, channel: Channel, frame: u32, value: Vec<f32>) -> TrackSet {
    let mut pose = Pose::new();
    pose.set_numbers(channel, value);
    let mut after = tracks.clone();
    after.record(frame, &pose, &[channel]);
    after
}

impl KeyedValuesSection {
    /// Draws the section for `shape` (the single selected shape and its tracks) at `frame`.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        shape: Option<(ShapeId, &TrackSet)>,
        frame: u32,
    ) -> Vec<UiIntent> {
        let mut out = Vec::new();
        let channels = shown_channels();
        let Some((id, tracks)) = shape.filter(|_| !channels.is_empty()) else {
            self.flush(&mut out);
            return out;
        };
        if self.session.as_ref().is_some_and(|(s, ..)| *s != id) {
            self.flush(&mut out);
        }
        ui.separator();
        ui.label("Keyed values");
        let down = ui.ctx().input(|i| i.pointer.any_down());
        let held = self.edit.held_after_cancel(down);
        let shown = self
            .session
            .as_ref()
            .map_or_else(|| tracks.clone(), |(_, _, after)| after.clone());
        egui::Grid::new("keyed_values").show(ui, |ui| {
            for info in &channels {
                let value = value_at(&shown, info, frame);
                let mut edited = value.clone();
                ui.label(info.label);
                let mut changed = false;
                for (i, v) in edited.iter_mut().enumerate() {
                    let mut drag = egui::DragValue::new(v).speed(0.01);
                    if let Some([lo, hi]) = info.range {
                        drag = drag.range(lo..=hi);
                    }
                    let response = ui.add(drag).on_hover_text(info.component_label(i));
                    changed |= response.changed();
                }
                // Shown selected when a key is at the playhead.
                let keyed_here = shown.frames(info.channel).contains(&frame);
                if ui
                    .selectable_label(keyed_here, "Key")
                    .on_hover_text("Key this value at the playhead")
                    .clicked()
                {
                    self.flush(&mut out);
                    let after = keyed(tracks, info.channel, frame, value.clone());
                    if after != *tracks {
                        out.push(UiIntent::Submit(SubmitCommand::record(
                            EditorCommand::SetTracks(vec![Change {
                                id,
                                before: tracks.clone(),
                                after,
                            }]),
                        )));
                    }
                }
                ui.end_row();
                if changed && !held && edited.iter().all(|v| v.is_finite()) && edited != value {
                    let (_, before, last) = self
                        .session
                        .get_or_insert_with(|| (id, tracks.clone(), tracks.clone()));
                    let after = keyed(before, info.channel, frame, edited);
                    *last = after.clone();
                    let command = EditorCommand::SetTracks(vec![Change {
                        id,
                        before: before.clone(),
                        after,
                    }]);
                    out.push(UiIntent::Submit(self.edit.preview(command)));
                }
            }
        });
        // A drag ends with its button; a typed number with its focus.
        let busy = down || ui.ctx().memory(|m| m.focused().is_some());
        if !busy {
            self.flush(&mut out);
        }
        out
    }

    /// Records the drag in progress as one command.
    fn flush(&mut self, out: &mut Vec<UiIntent>) {
        if let Some((id, before, after)) = self.session.take()
            && before != after
        {
            out.push(UiIntent::Submit(self.edit.commit(
                EditorCommand::SetTracks(vec![Change { id, before, after }]),
            )));
        }
        self.edit.close();
    }

    /// Abandons the drag (Escape, focus lost, undo): the value goes back.
    pub fn cancel(&mut self, restore: &mut Vec<SubmitCommand>) -> bool {
        self.session = None;
        self.edit.cancel_into(restore)
    }
}
