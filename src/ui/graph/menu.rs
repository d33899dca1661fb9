//! The graph's menus: V (handle type) and T (interpolation) at the pointer, and the right-click
//! menu.

use std::collections::HashSet;

use bevy_egui::egui;

use super::*;

impl GraphPanel {
    /// The V and T menus and the context menu, and the key a right click picks.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn menus(
        &mut self,
        ui: &mut egui::Ui,
        response: &egui::Response,
        shapes: &[GraphShape],
        shared: &HashSet<KeyRef>,
        keys: &GraphKeys,
        plot: egui::Rect,
        out: &mut Vec<UiIntent>,
        new_keys: &mut Option<Vec<KeyRef>>,
    ) {
        // V and T: the handle type and interpolation menus at the pointer.
        if (keys.handle_menu || keys.timing_menu) && !self.busy() && !shared.is_empty() {
            let at = response.hover_pos().unwrap_or(plot.center());
            let menu = if keys.handle_menu {
                KeyMenu::HandleType
            } else {
                KeyMenu::Interpolation
            };
            self.menu = Some((menu, at));
        }
        self.key_menu(ui, shapes, keys.cancel, out);

        // Interpolation menu on a key: the dope sheet's presets, through its action.
        if let Some(p) = ui.input(|i| i.pointer.interact_pos())
            && response.secondary_clicked()
            && let Some(d) = self.hit(p)
            && !self.is_picked(shared, d.key, d.index)
        {
            *new_keys = Some(self.pick([(d.key, d.index)]));
        }
        response.context_menu(|ui| {
            ui.label("Interpolation to the next key");
            for (label, timing) in crate::ui::timeline::timing_choices() {
                if ui.button(label).clicked() {
                    out.push(UiIntent::Action(EditorAction::SetKeyTiming(timing)));
                    ui.close();
                }
            }
            ui.separator();
            ui.menu_button("Handle type (V)", |ui| {
                for kind in HandleKind::ALL {
                    if ui.button(kind.label()).clicked() {
                        out.push(self.set_handle_kind(kind, shapes));
                        ui.close();
                    }
                }
            });
            if ui.button("Delete keys (X)").clicked() {
                out.push(UiIntent::Action(EditorAction::DeleteKeys));
                ui.close();
            }
        });
    }

    /// Sets the selected handles to `kind` (one `SetTracks`), or every side of the selected keys
    /// when no handle is selected (the dope sheet's action).
    pub(super) fn set_handle_kind(&self, kind: HandleKind, shapes: &[GraphShape]) -> UiIntent {
        if self.picked_handles.is_empty() {
            return UiIntent::Action(EditorAction::SetKeyHandles(kind));
        }
        let before: Vec<(ShapeId, TrackSet)> = shapes
            .iter()
            .filter(|s| self.picked_handles.iter().any(|h| h.0.0 == s.id))
            .map(|s| (s.id, TrackSet::clone(&s.tracks)))
            .collect();
        let mut handles: Vec<HandleRef> = self.picked_handles.iter().copied().collect();
        handles.sort_unstable_by_key(|((id, ch, f), i, side)| (*id, *ch, *f, *i, *side as u8));
        let edits: Vec<(ShapeId, Channel, GraphEdit)> = handles
            .into_iter()
            .map(|((id, channel, frame), index, side)| {
                let edit = GraphEdit::SetHandleKind {
                    frame,
                    component: usize::from(index),
                    side,
                    kind,
                };
                (id, channel, edit)
            })
            .collect();
        UiIntent::Submit(SubmitCommand::record(EditorCommand::SetTracks(
            edit::graph_edits(&before, &edits),
        )))
    }

    /// The kind every handle the menu would set shares (the selected handles, else those drawn
    /// for the selected keys), if they share one.
    pub(super) fn current_kind(&self) -> Option<HandleKind> {
        let mut kinds = self
            .layout
            .handles
            .iter()
            .filter(|h| self.picked_handles.is_empty() || h.picked)
            .map(|h| h.kind);
        let first = kinds.next()?;
        kinds.all(|k| k == first).then_some(first)
    }

    /// The menu V or T opened: its entries at the pointer, until one is clicked, Escape, or a
    /// press elsewhere.
    pub(super) fn key_menu(
        &mut self,
        ui: &egui::Ui,
        shapes: &[GraphShape],
        cancel: bool,
        out: &mut Vec<UiIntent>,
    ) {
        self.layout.menu = None;
        let Some((menu, at)) = self.menu else {
            return;
        };
        if cancel {
            self.menu = None;
            return;
        }
        let mut items: Vec<(String, egui::Rect)> = Vec::new();
        let mut chosen: Option<UiIntent> = None;
        let shown = egui::Area::new(ui.id().with("graph_key_menu"))
            .order(egui::Order::Foreground)
            .fixed_pos(at)
            .show(ui.ctx(), |ui| {
                egui::Frame::menu(ui.style()).show(ui, |ui| match menu {
                    KeyMenu::HandleType => {
                        ui.label(if self.picked_handles.is_empty() {
                            "Handle type of the keys"
                        } else {
                            "Handle type of the handles"
                        });
                        let current = self.current_kind();
                        for kind in HandleKind::ALL {
                            let r = ui.selectable_label(current == Some(kind), kind.label());
                            items.push((kind.label().to_string(), r.rect));
                            if r.clicked() {
                                chosen = Some(self.set_handle_kind(kind, shapes));
                            }
                        }
                    }
                    KeyMenu::Interpolation => {
                        ui.label("Interpolation to the next key");
                        for (label, timing) in crate::ui::timeline::timing_choices() {
                            let r = ui.button(label);
                            items.push((label.to_string(), r.rect));
                            if r.clicked() {
                                chosen = Some(UiIntent::Action(EditorAction::SetKeyTiming(timing)));
                            }
                        }
                    }
                })
            });
        let elsewhere = ui.input(|i| i.pointer.any_pressed())
            && !ui
                .input(|i| i.pointer.interact_pos())
                .is_some_and(|p| shown.response.rect.contains(p));
        if let Some(intent) = chosen {
            out.push(intent);
            self.menu = None;
        } else if elsewhere {
            // As a click outside a menu does: it closes the menu and does nothing else, so the
            // rest of the press (its release, a drag) is ignored.
            self.menu = None;
            if matches!(self.gesture, Gesture::Idle) {
                self.gesture = Gesture::Ignore;
            }
        } else {
            self.layout.menu = Some((menu, items));
        }
    }
}
