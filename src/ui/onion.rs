//! View > Onion Skin Settings: a small window with the ghost counts, the step, the modes and the
//! two tints. A slider drag or a colour pick previews live and is one command when the pointer is
//! let go (the settings are the document's, so a change is undoable and makes it dirty).

use bevy_egui::egui;

use super::UiIntent;
use crate::edit_session::EditSession;
use crate::history::{EditorCommand, SubmitCommand};
use crate::onion::{MAX_ONION_GHOSTS, OnionRecord};

/// The settings window.
#[derive(Default, Debug)]
pub struct OnionPanel {
    /// Whether the window shows.
    pub open: bool,
    /// The settings when the change under way began (a drag, a colour pick).
    start: Option<OnionRecord>,
    /// The change under way.
    edit: EditSession,
}

/// A colour button for an sRGBA tint in `0..=1` (egui's sRGB-byte editor, so the swatch shows
/// the colour the ghost gets).
fn tint_button(ui: &mut egui::Ui, tint: &mut [f32; 4]) {
    let to_byte = |c: f32| (c.clamp(0.0, 1.0) * 255.0).round() as u8;
    let mut bytes = tint.map(to_byte);
    if ui
        .color_edit_button_srgba_unmultiplied(&mut bytes)
        .changed()
    {
        *tint = bytes.map(|b| f32::from(b) / 255.0);
    }
}

impl OnionPanel {
    /// Draws the window over `ctx` for the document's `current` settings.
    pub fn ui(&mut self, ctx: &egui::Context, current: &OnionRecord) -> Vec<UiIntent> {
        let mut out = Vec::new();
        if !self.open {
            return out;
        }
        let mut edit = *current;
        let mut open = self.open;
        egui::Window::new("Onion Skins")
            .open(&mut open)
            .resizable(false)
            .collapsible(false)
            .default_pos(egui::pos2(680.0, 40.0))
            .show(ctx, |ui| {
                ui.checkbox(&mut edit.enabled, "Show onion skins (O)");
                ui.add(egui::Slider::new(&mut edit.before, 0..=MAX_ONION_GHOSTS).text("before"));
                ui.add(egui::Slider::new(&mut edit.after, 0..=MAX_ONION_GHOSTS).text("after"));
                ui.add_enabled(
                    !edit.keys_only,
                    egui::Slider::new(&mut edit.step, 1..=MAX_ONION_GHOSTS).text("every Nth frame"),
                );
                ui.checkbox(&mut edit.keys_only, "Keys only (the neighbouring keys)");
                ui.checkbox(&mut edit.selection_only, "Selected shapes only");
                ui.horizontal(|ui| {
                    tint_button(ui, &mut edit.before_tint);
                    ui.label("before");
                    tint_button(ui, &mut edit.after_tint);
                    ui.label("after");
                });
                ui.small("The tint's alpha is the nearest ghost's opacity; farther ones fade.");
            });
        self.open = open;
        let down = ctx.input(|i| i.pointer.any_down());
        if self.edit.held_after_cancel(down) {
            return out;
        }
        let changed = edit != *current;
        if changed {
            let start = *self.start.get_or_insert(*current);
            out.push(UiIntent::Submit(self.edit.preview(
                EditorCommand::SetOnion {
                    before: start,
                    after: edit,
                },
            )));
        }
        // Recorded once the pointer is let go: a drag or a pick is one history entry.
        if !down && let Some(start) = self.start.take() {
            let after = if changed { edit } else { *current };
            if start != after {
                out.push(UiIntent::Submit(self.edit.commit(
                    EditorCommand::SetOnion {
                        before: start,
                        after,
                    },
                )));
            } else {
                self.edit.close();
            }
        }
        out
    }

    /// Abandons the change under way (Escape, focus lost, undo): the settings go back.
    pub fn cancel(&mut self, restore: &mut Vec<SubmitCommand>) -> bool {
        self.start = None;
        self.edit.cancel_into(restore)
    }
}
