//! The tool box: one icon button per tool (tooltip with its shortcut) and the current fill colour.

use bevy::color::ColorToComponents;
use bevy::prelude::Color;
use bevy_egui::egui;

use super::UiIntent;
use crate::actions::EditorAction;
use crate::input::Keymap;
use crate::tools::Tool;

/// The tool box.
pub struct ToolBox;

impl ToolBox {
    /// Draws the tool box and returns what was chosen.
    pub fn ui(ui: &mut egui::Ui, active: Tool, fill: Color, keymap: &Keymap) -> Vec<UiIntent> {
        let mut out = Vec::new();
        ui.vertical_centered(|ui| {
            ui.add_space(4.0);
            for tool in Tool::ALL {
                let action = EditorAction::SelectTool(tool);
                let tip = match keymap.shortcut(&action) {
                    Some(key) => format!("{} ({key})", tool.name()),
                    None => tool.name().to_string(),
                };
                let button = egui::Button::selectable(
                    active == tool,
                    egui::RichText::new(tool.icon()).size(22.0),
                )
                .min_size(egui::vec2(44.0, 40.0));
                if ui.add(button).on_hover_text(tip).clicked() {
                    out.push(UiIntent::Action(action));
                }
            }
            ui.separator();
            let mut rgba = fill.to_srgba().to_f32_array();
            if ui
                .color_edit_button_rgba_unmultiplied(&mut rgba)
                .on_hover_text("Fill for new shapes and the fill tool")
                .changed()
                && rgba.iter().all(|c| c.is_finite())
            {
                out.push(UiIntent::SetToolFill(Color::srgba(
                    rgba[0], rgba[1], rgba[2], rgba[3],
                )));
            }
        });
        out
    }
}
