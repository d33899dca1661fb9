//! The menu bar: File, Edit, View, Key. File items that the documents work brings are shown disabled.

use bevy_egui::egui;

use super::UiIntent;
use crate::actions::EditorAction;
use crate::history::History;
use crate::input::Keymap;

/// The menu bar.
pub struct MenuBar;

fn item(
    ui: &mut egui::Ui,
    label: &str,
    action: EditorAction,
    keymap: &Keymap,
    enabled: bool,
    out: &mut Vec<UiIntent>,
) {
    let mut button = egui::Button::new(label);
    if let Some(shortcut) = keymap.shortcut(&action) {
        button = button.shortcut_text(shortcut);
    }
    if ui.add_enabled(enabled, button).clicked() {
        out.push(UiIntent::Action(action));
        ui.close();
    }
}

impl MenuBar {
    /// Draws the menu bar and returns what was chosen.
    pub fn ui(
        ui: &mut egui::Ui,
        history: &History,
        keymap: &Keymap,
        has_selection: bool,
        recent: &[std::path::PathBuf],
        onion_on: bool,
        motion_paths: bool,
    ) -> Vec<UiIntent> {
        let mut out = Vec::new();
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                item(ui, "New", EditorAction::New, keymap, true, &mut out);
                item(ui, "Open…", EditorAction::Open, keymap, true, &mut out);
                ui.add_enabled_ui(!recent.is_empty(), |ui| {
                    ui.menu_button("Open Recent", |ui| {
                        for path in recent {
                            let label = path.display().to_string();
                            item(
                                ui,
                                &label,
                                EditorAction::OpenPath(path.clone()),
                                keymap,
                                true,
                                &mut out,
                            );
                        }
                    });
                });
                ui.separator();
                item(ui, "Save", EditorAction::Save, keymap, true, &mut out);
                item(ui, "Save As…", EditorAction::SaveAs, keymap, true, &mut out);
                ui.separator();
                item(
                    ui,
                    "Import Images…",
                    EditorAction::ImportImages,
                    keymap,
                    true,
                    &mut out,
                );
                item(
                    ui,
                    "Import Image Folder…",
                    EditorAction::ImportImageFolder,
                    keymap,
                    true,
                    &mut out,
                );
                item(
                    ui,
                    "Import PSD…",
                    EditorAction::ImportPsd,
                    keymap,
                    true,
                    &mut out,
                );
                ui.separator();
                item(
                    ui,
                    "Export…",
                    EditorAction::ShowExport,
                    keymap,
                    true,
                    &mut out,
                );
                ui.separator();
                item(ui, "Quit", EditorAction::Quit, keymap, true, &mut out);
            });
            ui.menu_button("Edit", |ui| {
                let undo = history
                    .undo_label()
                    .map_or("Undo".to_string(), |l| format!("Undo {l}"));
                let redo = history
                    .redo_label()
                    .map_or("Redo".to_string(), |l| format!("Redo {l}"));
                item(
                    ui,
                    &undo,
                    EditorAction::Undo,
                    keymap,
                    history.undo_label().is_some(),
                    &mut out,
                );
                item(
                    ui,
                    &redo,
                    EditorAction::Redo,
                    keymap,
                    history.redo_label().is_some(),
                    &mut out,
                );
                ui.separator();
                for (label, action) in [
                    ("Cut", EditorAction::Cut),
                    ("Copy", EditorAction::Copy),
                    ("Duplicate", EditorAction::Duplicate),
                ] {
                    item(ui, label, action, keymap, has_selection, &mut out);
                }
                item(ui, "Paste", EditorAction::Paste, keymap, true, &mut out);
                item(
                    ui,
                    "Delete",
                    EditorAction::DeleteSelection,
                    keymap,
                    has_selection,
                    &mut out,
                );
                ui.separator();
                use crate::draw_order::OrderStep;
                for step in [
                    OrderStep::ToFront,
                    OrderStep::Raise,
                    OrderStep::Lower,
                    OrderStep::ToBack,
                ] {
                    let action = EditorAction::Order(step);
                    item(ui, step.label(), action, keymap, has_selection, &mut out);
                }
                item(
                    ui,
                    "Select All",
                    EditorAction::SelectAll,
                    keymap,
                    true,
                    &mut out,
                );
            });
            ui.menu_button("View", |ui| {
                item(ui, "Zoom In", EditorAction::ZoomIn, keymap, true, &mut out);
                item(
                    ui,
                    "Zoom Out",
                    EditorAction::ZoomOut,
                    keymap,
                    true,
                    &mut out,
                );
                item(
                    ui,
                    "Fit Page",
                    EditorAction::FitPage,
                    keymap,
                    true,
                    &mut out,
                );
                ui.separator();
                let label = if onion_on {
                    "✔ Onion Skins"
                } else {
                    "Onion Skins"
                };
                item(
                    ui,
                    label,
                    EditorAction::ToggleOnionSkins,
                    keymap,
                    true,
                    &mut out,
                );
                item(
                    ui,
                    "Onion Skin Settings…",
                    EditorAction::ShowOnionSettings,
                    keymap,
                    true,
                    &mut out,
                );
                let mut shown = motion_paths;
                if ui.checkbox(&mut shown, "Motion Paths").clicked() {
                    out.push(UiIntent::Action(EditorAction::ToggleMotionPaths));
                    ui.close();
                }
            });
            ui.menu_button("Key", |ui| {
                super::bake::bake_items(ui, &mut out);
            });
        });
        out
    }
}
