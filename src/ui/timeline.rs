//! The timeline area at the bottom: the shapes of the document (click to select) and the status
//! line. Keys, the ruler and playback fill it with the keyframes work.

use bevy::prelude::Vec2;
use bevy_egui::egui;
use inbetween_shapes::ShapeId;

use super::UiIntent;
use crate::tools::Tool;

/// What the status line shows.
pub struct Status {
    /// The active tool.
    pub tool: Tool,
    /// Current zoom.
    pub zoom: f32,
    /// The pointer in world units.
    pub cursor: Option<Vec2>,
    /// The last refused command.
    pub error: Option<String>,
}

/// The timeline panel.
pub struct TimelinePanel;

impl TimelinePanel {
    /// Draws the layer list and status line; returns a new selection when a row is clicked.
    pub fn ui(
        ui: &mut egui::Ui,
        layers: &[(ShapeId, String, f32)],
        selection: &[ShapeId],
        status: &Status,
    ) -> Vec<UiIntent> {
        let mut out = Vec::new();
        let mut layers: Vec<_> = layers.iter().collect();
        // Topmost first, as in a layer list.
        layers.sort_by(|a, b| b.2.total_cmp(&a.2));
        egui::Panel::bottom("status_line").show(ui, |ui| {
            ui.horizontal(|ui| {
                ui.label(status.tool.name());
                ui.separator();
                ui.label(format!("{:.0}%", status.zoom * 100.0));
                if let Some(c) = status.cursor {
                    ui.separator();
                    ui.label(format!("x {:.1}  y {:.1}", c.x, c.y));
                }
                if let Some(e) = &status.error {
                    ui.separator();
                    ui.colored_label(egui::Color32::from_rgb(230, 120, 80), e);
                }
            });
        });
        ui.heading("Timeline");
        egui::ScrollArea::vertical().show(ui, |ui| {
            if layers.is_empty() {
                ui.weak("No shapes yet: pick the rectangle tool (R) and drag on the canvas.");
            }
            for (id, name, _) in layers {
                let selected = selection.contains(id);
                if ui.selectable_label(selected, name.as_str()).clicked() {
                    out.push(UiIntent::Select(vec![*id]));
                }
            }
        });
        out
    }
}
