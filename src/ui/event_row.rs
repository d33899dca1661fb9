//! The event row over the dope sheet and the graph: the shown clip's event keys as markers on the
//! timeline's (or the plot's) frames. Double-click the row to add one at that frame, drag a
//! marker to move it (one edit on release; the frame shows while dragging), right-click it for a
//! window that edits its name and payload, copies it to the playhead or deletes it. Keys on one
//! frame share a marker with their count. A click selects a marker's keys (Shift or Ctrl adds),
//! as a click selects keys: then Copy, Cut, Paste (at the playhead) and Delete work on event keys.
//! Beside it, the events playback passed last ([`crate::event_log::EventLog`]).

use bevy_egui::egui;
use inbetween_scene::schema::EventKey;

use super::UiIntent;
use super::timeline::TimelineLayout;
use crate::actions::EditorAction;
use crate::clip_list::{ClipEdit, EventSelection};

/// Height of the row.
const ROW: f32 = 16.0;

/// The row's state: a marker being dragged, and the key the context menu edits.
#[derive(Default, Debug)]
pub struct EventRow {
    drag: Option<(usize, u32)>,
    editing: Option<(usize, EventKey)>,
    /// The screen y of the row's centre last frame.
    pub row_y: f32,
}

impl EventRow {
    /// Cancels a marker drag (Escape).
    pub fn cancel(&mut self) -> bool {
        self.drag.take().is_some()
    }

    /// Draws the row under the clip bar, with the frames where `layout` put them last frame.
    /// `selection` is the event keys selected; returns true when a click selected some (the
    /// shapes' key selection then goes, as one selection at a time is what Copy takes).
    #[allow(clippy::too_many_arguments)]
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        (clip, events): (&str, &[EventKey]),
        selection: &mut EventSelection,
        frames: u32,
        layout: &TimelineLayout,
        playhead: u32,
        log: &[String],
        out: &mut Vec<UiIntent>,
    ) -> bool {
        let edit = |e: ClipEdit| UiIntent::Action(EditorAction::Clip(e));
        let mut selected_now = false;
        ui.horizontal(|ui| {
            let (area, response) = ui.allocate_exact_size(
                egui::vec2(ui.available_width(), ROW),
                egui::Sense::click_and_drag(),
            );
            let painter = ui.painter_at(area);
            painter.rect_filled(area, 2.0, ui.visuals().extreme_bg_color);
            // The name column: the row's name, then what playback passed last, clear of a
            // marker on the first frame (half a marker wide, and a gap).
            let names =
                egui::Rect::from_min_max(area.min, egui::pos2(layout.x0 - 10.0, area.max.y));
            let label = match log {
                [] => "Events".to_owned(),
                // The newest first, as many as the column holds.
                _ => format!(
                    "Events ▶ {}",
                    log.iter().rev().cloned().collect::<Vec<_>>().join(" ")
                ),
            };
            painter.with_clip_rect(names).text(
                egui::pos2(area.min.x + 4.0, area.center().y),
                egui::Align2::LEFT_CENTER,
                label,
                egui::FontId::proportional(12.0),
                ui.visuals().text_color(),
            );
            let y = area.center().y;
            self.row_y = y;
            // Inside the clip: a key past its end would never fire, nor show.
            let frame_at = |x: f32| layout.frame_at(x).min(frames.saturating_sub(1));
            let pointer = response.interact_pointer_pos();
            // A drag is aimed where the button went down, not where it has moved to since.
            let aim = if response.drag_started() {
                ui.input(|i| i.pointer.press_origin()).or(pointer)
            } else {
                pointer
            };
            let near = |x: f32| aim.is_some_and(|p| (p.x - x).abs() <= 5.0);
            // What the pointer rests on, for the tooltip (no button down).
            let hover = response.hover_pos();
            let mut hit = None;
            let mut hovered = None;
            for (i, e) in events.iter().enumerate() {
                let frame = match self.drag {
                    Some((d, f)) if d == i => f,
                    _ => e.frame,
                };
                let x = layout.x_of(frame);
                if !(area.min.x..=area.max.x).contains(&x) || x < layout.x0 - 1.0 {
                    continue;
                }
                let colour = egui::Color32::from_rgb(240, 170, 70);
                let points = vec![
                    egui::pos2(x, y - 6.0),
                    egui::pos2(x + 5.0, y),
                    egui::pos2(x, y + 6.0),
                    egui::pos2(x - 5.0, y),
                ];
                let chosen = selection.in_clip(clip).contains(e);
                let stroke = if chosen {
                    egui::Stroke::new(1.5, ui.visuals().strong_text_color())
                } else {
                    egui::Stroke::NONE
                };
                painter.add(egui::Shape::convex_polygon(points, colour, stroke));
                // Keys on one frame (they fire in list order) share a marker, counted.
                let stacked = events
                    .iter()
                    .enumerate()
                    .filter(|(j, k)| *j != i && k.frame == frame)
                    .count();
                if stacked > 0 && events.iter().position(|k| k.frame == frame) == Some(i) {
                    painter.text(
                        egui::pos2(x + 6.0, y),
                        egui::Align2::LEFT_CENTER,
                        format!("{}", stacked + 1),
                        egui::FontId::proportional(10.0),
                        colour,
                    );
                }
                if hit.is_none() && near(x) {
                    hit = Some(i);
                }
                if hovered.is_none() && hover.is_some_and(|p| (p.x - x).abs() <= 5.0) {
                    hovered = Some(i);
                }
            }
            if let Some(i) = hovered {
                let e = &events[i];
                response
                    .clone()
                    .on_hover_text(format!("{} at frame {}", e.name, e.frame));
            }
            if let Some((_, frame)) = self.drag {
                painter.text(
                    egui::pos2(layout.x_of(frame), area.min.y),
                    egui::Align2::CENTER_BOTTOM,
                    format!("{frame}"),
                    egui::FontId::proportional(11.0),
                    ui.visuals().strong_text_color(),
                );
            }
            if response.drag_started()
                && let Some(i) = hit
            {
                self.drag = Some((i, events[i].frame));
            }
            if let (Some((i, _)), Some(p)) = (self.drag, pointer)
                && response.dragged()
            {
                self.drag = Some((i, frame_at(p.x)));
            }
            if response.drag_stopped()
                && let Some((i, frame)) = self.drag.take()
                && events.get(i).is_some_and(|e| e.frame != frame)
            {
                out.push(edit(ClipEdit::MoveEvent(i, frame)));
            }
            if response.double_clicked()
                && hit.is_none()
                && let Some(p) = pointer
            {
                out.push(edit(ClipEdit::AddEvent(frame_at(p.x))));
            }
            if response.secondary_clicked()
                && let Some(i) = hit
            {
                self.editing = Some((i, events[i].clone()));
            }
            if response.clicked() {
                let adding = ui.input(|i| i.modifiers.shift || i.modifiers.command);
                let mut keys = if adding && selection.clip == clip {
                    std::mem::take(&mut selection.keys)
                } else {
                    Vec::new()
                };
                if let Some(i) = hit {
                    // A marker stands for every key on its frame.
                    let frame = events[i].frame;
                    for k in events.iter().filter(|k| k.frame == frame) {
                        match keys.iter().position(|s| s == k) {
                            Some(at) if adding => {
                                keys.remove(at);
                            }
                            Some(_) => {}
                            None => keys.push(k.clone()),
                        }
                    }
                }
                selected_now = !keys.is_empty();
                *selection = EventSelection {
                    clip: clip.to_owned(),
                    keys,
                };
            }
        });
        self.editor_window(ui.ctx(), playhead, out);
        selected_now
    }

    /// The window that edits the event key right-clicked last: its fields stay open while
    /// typed into (a menu would close on the first click), Apply makes the edit.
    fn editor_window(&mut self, ctx: &egui::Context, playhead: u32, out: &mut Vec<UiIntent>) {
        if self.editing.is_none() {
            return;
        }
        let mut open = true;
        egui::Window::new("Event")
            .collapsible(false)
            .resizable(false)
            .open(&mut open)
            .show(ctx, |ui| self.menu(ui, playhead, out));
        if !open {
            self.editing = None;
        }
    }

    /// The context menu of the marker right-clicked: name, payload, copy, delete.
    fn menu(&mut self, ui: &mut egui::Ui, playhead: u32, out: &mut Vec<UiIntent>) {
        let edit = |e: ClipEdit| UiIntent::Action(EditorAction::Clip(e));
        let Some((i, key)) = &mut self.editing else {
            return;
        };
        let i = *i;
        ui.horizontal(|ui| {
            ui.label("Name");
            ui.text_edit_singleline(&mut key.name);
        });
        let mut int = key.int.is_some();
        let mut value = key.int.unwrap_or(0);
        ui.horizontal(|ui| {
            ui.checkbox(&mut int, "Int");
            ui.add_enabled(int, egui::DragValue::new(&mut value));
        });
        key.int = int.then_some(value);
        let mut float = key.float.is_some();
        let mut x = key.float.unwrap_or(0.0);
        ui.horizontal(|ui| {
            ui.checkbox(&mut float, "Float");
            ui.add_enabled(float, egui::DragValue::new(&mut x).speed(0.01));
        });
        key.float = float.then_some(x);
        let mut string = key.string.is_some();
        let mut text = key.string.clone().unwrap_or_default();
        ui.horizontal(|ui| {
            ui.checkbox(&mut string, "String");
            ui.add_enabled(string, egui::TextEdit::singleline(&mut text));
        });
        key.string = string.then_some(text);
        ui.separator();
        let mut done = false;
        ui.horizontal(|ui| {
            if ui.button("Apply").clicked() {
                out.push(edit(ClipEdit::SetEvent(i, key.clone())));
                done = true;
            }
            if ui.button(format!("Copy to frame {playhead}")).clicked() {
                out.push(edit(ClipEdit::CopyEvent(i, playhead)));
                done = true;
            }
            if ui.button("Delete").clicked() {
                out.push(edit(ClipEdit::DeleteEvent(i)));
                done = true;
            }
        });
        if done {
            self.editing = None;
        }
    }
}
