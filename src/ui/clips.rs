//! The clip bar over the timeline: the rig's clips as tabs (click one to show it; Ctrl+PageUp and
//! Ctrl+PageDown step through them), with buttons to add (+), duplicate, delete and move the shown
//! clip, its loop flag, and a double click on a tab to rename it.

use bevy_egui::egui;

use super::UiIntent;
use crate::actions::EditorAction;
use crate::clip_list::ClipEdit;
use crate::document::DocumentClips;

/// The bar's state: the clip being renamed and the name typed so far, the clip the mix preview
/// goes to and the mix length being dragged.
#[derive(Default, Debug)]
pub struct ClipBar {
    renaming: Option<(usize, String)>,
    /// The clip the mix goes into, by name (it stays put when clips move).
    mix_to: String,
    mix_drag: Option<f32>,
}

impl ClipBar {
    /// Draws the bar; the edits come back as intents. `preview` is where a mix preview that
    /// plays is (the clip and frame its player shows).
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        clips: &DocumentClips,
        preview: Option<&str>,
        out: &mut Vec<UiIntent>,
    ) {
        let edit = |e: ClipEdit| UiIntent::Action(EditorAction::Clip(e));
        ui.horizontal(|ui| {
            ui.label("Clips");
            for (i, clip) in clips.clips.iter().enumerate() {
                if let Some((at, name)) = &mut self.renaming
                    && *at == i
                {
                    let field = ui.add(egui::TextEdit::singleline(name).desired_width(90.0));
                    if !field.has_focus() && !field.lost_focus() {
                        field.request_focus();
                    }
                    let escape = ui.input(|i| i.key_pressed(egui::Key::Escape));
                    if field.lost_focus() {
                        if !escape {
                            out.push(edit(ClipEdit::Rename(i, name.clone())));
                        }
                        self.renaming = None;
                    }
                    continue;
                }
                let tab = ui
                    .selectable_label(i == clips.current, &clip.name)
                    .on_hover_text(format!(
                        "{} frames{} (double-click to rename)",
                        clip.frames,
                        if clip.looping { ", loops" } else { "" }
                    ));
                if tab.double_clicked() {
                    self.renaming = Some((i, clip.name.clone()));
                } else if tab.clicked() && i != clips.current {
                    out.push(edit(ClipEdit::Show(i)));
                }
            }
            ui.separator();
            let current = clips.current;
            if ui.button("+").on_hover_text("New clip").clicked() {
                out.push(edit(ClipEdit::Add));
            }
            if ui
                .button("Duplicate")
                .on_hover_text("Duplicate clip")
                .clicked()
            {
                out.push(edit(ClipEdit::Duplicate));
            }
            let many = clips.clips.len() > 1;
            if ui
                .add_enabled(many, egui::Button::new("Delete"))
                .on_hover_text("Delete clip")
                .clicked()
            {
                out.push(edit(ClipEdit::Delete(current)));
            }
            if ui
                .add_enabled(current > 0, egui::Button::new("◀"))
                .on_hover_text("Move clip left")
                .clicked()
            {
                out.push(edit(ClipEdit::Move(current, -1)));
            }
            if ui
                .add_enabled(current + 1 < clips.clips.len(), egui::Button::new("▶"))
                .on_hover_text("Move clip right")
                .clicked()
            {
                out.push(edit(ClipEdit::Move(current, 1)));
            }
            if let Some(clip) = clips.clips.get(current) {
                let mut looping = clip.looping;
                if ui
                    .checkbox(&mut looping, "Loops")
                    .on_hover_text("Whether a game plays this clip on a loop (playback follows)")
                    .changed()
                {
                    out.push(edit(ClipEdit::SetLooping(current, looping)));
                }
            }
            if clips.clips.len() > 1 {
                ui.separator();
                self.mix(ui, clips, preview, out);
            }
        });
    }

    /// The mix into another clip: which, how long (the document's mix table, what a game uses),
    /// and a preview of it.
    fn mix(
        &mut self,
        ui: &mut egui::Ui,
        clips: &DocumentClips,
        preview: Option<&str>,
        out: &mut Vec<UiIntent>,
    ) {
        let current = clips.clips[clips.current].name.clone();
        let known = clips.clips.iter().any(|c| c.name == self.mix_to);
        if !known || self.mix_to == current {
            let next = &clips.clips[(clips.current + 1) % clips.clips.len()];
            self.mix_to.clone_from(&next.name);
        }
        let to = self.mix_to.clone();
        ui.label("Mix into");
        egui::ComboBox::from_id_salt("mix into")
            .selected_text(&to)
            .show_ui(ui, |ui| {
                for c in clips.clips.iter().filter(|c| c.name != current) {
                    ui.selectable_value(&mut self.mix_to, c.name.clone(), &c.name);
                }
            });
        let table = clips.mix.seconds(&current, &to);
        let mut seconds = self.mix_drag.unwrap_or(table);
        let field = ui
            .add(
                egui::DragValue::new(&mut seconds)
                    .range(0.0..=10.0)
                    .speed(0.01)
                    .fixed_decimals(2)
                    .suffix(" s"),
            )
            .on_hover_text("How long a game cross-fades from this clip into that one");
        if field.dragged() {
            self.mix_drag = Some(seconds);
        } else if field.drag_stopped() || (field.changed() && !field.dragged()) {
            self.mix_drag = None;
            if seconds != table {
                let to = to.clone();
                out.push(UiIntent::Action(EditorAction::Clip(ClipEdit::SetMix(
                    to, seconds,
                ))));
            }
        }
        if let Some(status) = preview {
            // The timeline's clock is paused while the preview's own player plays.
            ui.label(status);
            if ui
                .button("Stop")
                .on_hover_text("Stop the mix preview (Escape)")
                .clicked()
            {
                out.push(UiIntent::Action(EditorAction::Cancel));
            }
        } else if ui
            .button("▶ Mix")
            .on_hover_text(
                "Play this clip, then cross-fade into that one as a game will (Escape stops)",
            )
            .clicked()
        {
            out.push(UiIntent::Action(EditorAction::PreviewMix { to, seconds }));
        }
    }
}
