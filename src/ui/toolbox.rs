//! The tool box: one icon button per tool (tooltip with its shortcut) and the current fill colour.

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
                let button =
                    egui::Button::selectable(active == tool, "").min_size(egui::vec2(44.0, 40.0));
                let response = ui.add(button).on_hover_text(tip);
                let colour = ui
                    .style()
                    .interact_selectable(&response, active == tool)
                    .fg_stroke
                    .color;
                paint_icon(ui.painter(), tool, response.rect.shrink(11.0), colour);
                if response.clicked() {
                    out.push(UiIntent::Action(action));
                }
            }
            ui.separator();
            if let Some(c) = super::colour::colour_button(
                ui,
                fill,
                Some("Fill for new shapes and the fill tool"),
            ) {
                out.push(UiIntent::SetToolFill(c));
            }
        });
        out
    }
}

/// Draws a tool's icon into `rect` (vector shapes, so no icon font is needed).
fn paint_icon(painter: &egui::Painter, tool: Tool, rect: egui::Rect, colour: egui::Color32) {
    let stroke = egui::Stroke::new(1.8, colour);
    let at = |x: f32, y: f32| rect.lerp_inside(egui::vec2(x, y));
    match tool {
        Tool::Select => {
            let arrow = vec![
                at(0.2, 0.0),
                at(0.2, 0.85),
                at(0.42, 0.65),
                at(0.6, 1.0),
                at(0.72, 0.94),
                at(0.55, 0.6),
                at(0.85, 0.6),
            ];
            painter.add(egui::Shape::convex_polygon(
                arrow.clone(),
                colour,
                egui::Stroke::NONE,
            ));
            painter.add(egui::Shape::closed_line(arrow, stroke));
        }
        Tool::Rectangle => {
            painter.rect_stroke(
                rect.shrink2(egui::vec2(0.0, 3.0)),
                1.0,
                stroke,
                egui::StrokeKind::Middle,
            );
        }
        Tool::Ellipse => {
            let r = rect.size() * egui::vec2(0.5, 0.4);
            painter.add(egui::Shape::ellipse_stroke(rect.center(), r, stroke));
        }
        Tool::Vertex => {
            let quad = vec![at(0.1, 0.8), at(0.9, 0.95), at(0.75, 0.15), at(0.25, 0.3)];
            painter.add(egui::Shape::closed_line(quad.clone(), stroke));
            for p in quad {
                painter.circle_filled(p, 2.6, colour);
            }
        }
        Tool::Fill => {
            let drop = vec![
                at(0.5, 0.0),
                at(0.85, 0.55),
                at(0.7, 0.9),
                at(0.3, 0.9),
                at(0.15, 0.55),
            ];
            painter.add(egui::Shape::convex_polygon(
                drop,
                colour,
                egui::Stroke::NONE,
            ));
        }
        Tool::Joint => {
            // Two bones meeting at a joint.
            let (a, b, c) = (at(0.1, 0.9), at(0.45, 0.45), at(0.95, 0.2));
            painter.line_segment([a, b], stroke);
            painter.line_segment([b, c], stroke);
            painter.circle_stroke(b, 3.2, stroke);
            painter.circle_filled(a, 2.4, colour);
            painter.circle_filled(c, 2.4, colour);
        }
        Tool::IkHandle => {
            // A bent arm reaching for a target.
            let (a, b, c) = (at(0.05, 0.95), at(0.2, 0.35), at(0.65, 0.3));
            painter.line_segment([a, b], stroke);
            painter.line_segment([b, c], stroke);
            painter.circle_filled(b, 2.4, colour);
            let t = at(0.8, 0.7);
            painter.circle_stroke(t, 4.0, stroke);
            painter.line_segment([t - egui::vec2(6.5, 0.0), t + egui::vec2(6.5, 0.0)], stroke);
            painter.line_segment([t - egui::vec2(0.0, 6.5), t + egui::vec2(0.0, 6.5)], stroke);
            painter.line_segment([c, t], egui::Stroke::new(1.0, colour.gamma_multiply(0.6)));
        }
    }
}
