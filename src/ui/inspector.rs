//! The inspector: name, position, rotation, scale, size and fill of the selection.
//!
//! Edits preview live and become one command when the interaction ends (the pointer is released
//! and no field has focus), so dragging a number or a colour is one history entry. Every number is
//! checked before it goes anywhere: NaN, infinities and absurd sizes keep the old value or clamp.

use bevy::prelude::*;
use bevy_egui::egui;
use inbetween_shapes::Shape;

use super::UiIntent;
use crate::document::{MAX_COORDINATE, ShapeData, sanitize};
use crate::history::{Change, EditorCommand, SubmitCommand};
use crate::tools::frame::angle_of;

/// Largest scale factor the inspector accepts.
pub const MAX_SCALE: f32 = 1.0e4;
/// Smallest scale magnitude the inspector accepts.
pub const MIN_SCALE: f32 = 1.0e-4;
/// Largest size the inspector accepts.
pub const MAX_SIZE: f32 = 1.0e6;
/// Smallest size the inspector accepts.
pub const MIN_SIZE: f32 = 1.0e-3;

/// The inspector's state across frames: the edit in progress.
#[derive(Default, Debug)]
pub struct InspectorPanel {
    /// The selection as it was when the edit began, and as it is now.
    session: Option<(Vec<ShapeData>, Vec<ShapeData>)>,
    /// The name being typed.
    name: Option<String>,
}

/// A scale component typed by the user: finite and not too close to zero, else the old value.
pub fn sanitize_scale(value: f32, old: f32) -> f32 {
    if value.is_finite() && value.abs() >= MIN_SCALE {
        value.clamp(-MAX_SCALE, MAX_SCALE)
    } else {
        old
    }
}

/// A size typed by the user: finite and positive, else the old value.
pub fn sanitize_size(value: f32, old: f32) -> f32 {
    if value.is_finite() && value >= MIN_SIZE {
        value.min(MAX_SIZE)
    } else {
        old
    }
}

/// The command that takes `before` to `after`, or `None` when nothing differs.
pub fn diff(before: &[ShapeData], after: &[ShapeData]) -> Option<EditorCommand> {
    let mut transforms = Vec::new();
    let mut shapes = Vec::new();
    let mut fills = Vec::new();
    for (b, a) in before.iter().zip(after) {
        if b.transform != a.transform {
            transforms.push(Change {
                id: b.id,
                before: b.transform,
                after: a.transform,
            });
        }
        if b.shape != a.shape {
            shapes.push(Change {
                id: b.id,
                before: b.shape.clone(),
                after: a.shape.clone(),
            });
        }
        if b.fill != a.fill {
            fills.push(Change {
                id: b.id,
                before: b.fill,
                after: a.fill,
            });
        }
    }
    let mut commands = Vec::new();
    if !transforms.is_empty() {
        commands.push(EditorCommand::SetTransforms(transforms));
    }
    if !shapes.is_empty() {
        commands.push(EditorCommand::SetShapes(shapes));
    }
    if !fills.is_empty() {
        commands.push(EditorCommand::SetFills(fills));
    }
    match commands.len() {
        0 => None,
        1 => commands.pop(),
        _ => Some(EditorCommand::Group {
            label: "Edit Properties".into(),
            commands,
        }),
    }
}

fn number(ui: &mut egui::Ui, label: &str, value: &mut f32, speed: f64) -> bool {
    ui.label(label);
    let mut v = *value as f64;
    let changed = ui
        .add(
            egui::DragValue::new(&mut v)
                .speed(speed)
                .max_decimals(3)
                .update_while_editing(false),
        )
        .changed();
    if changed {
        *value = v as f32;
    }
    changed
}

/// The fields of one shape; returns true if any changed. Values are sanitised here.
fn shape_fields(ui: &mut egui::Ui, data: &mut ShapeData) -> bool {
    let mut changed = false;
    let t = &mut data.transform;
    egui::Grid::new("transform_fields")
        .num_columns(4)
        .spacing([6.0, 4.0])
        .show(ui, |ui| {
            let (mut x, mut y) = (t.translation.x, t.translation.y);
            let cx = number(ui, "X", &mut x, 1.0);
            let cy = number(ui, "Y", &mut y, 1.0);
            if cx || cy {
                t.translation.x = sanitize(x, t.translation.x, MAX_COORDINATE);
                t.translation.y = sanitize(y, t.translation.y, MAX_COORDINATE);
                changed = true;
            }
            ui.end_row();

            let mut degrees = angle_of(t).to_degrees();
            if number(ui, "Rotation", &mut degrees, 1.0) && degrees.is_finite() {
                t.rotation = Quat::from_rotation_z(degrees.clamp(-1.0e6, 1.0e6).to_radians());
                changed = true;
            }
            ui.end_row();

            let (mut sx, mut sy) = (t.scale.x, t.scale.y);
            let csx = number(ui, "Scale X", &mut sx, 0.01);
            let csy = number(ui, "Scale Y", &mut sy, 0.01);
            if csx || csy {
                t.scale.x = sanitize_scale(sx, t.scale.x);
                t.scale.y = sanitize_scale(sy, t.scale.y);
                changed = true;
            }
            ui.end_row();

            let size = data.shape.local_bounds().size();
            let (mut w, mut h) = (size.x, size.y);
            let cw = number(ui, "Width", &mut w, 1.0);
            let ch = number(ui, "Height", &mut h, 1.0);
            if cw || ch {
                let new = Vec2::new(sanitize_size(w, size.x), sanitize_size(h, size.y));
                // A degenerate side cannot be scaled up from nothing; it keeps its size.
                let factor = Vec2::new(
                    if size.x > 0.0 { new.x / size.x } else { 1.0 },
                    if size.y > 0.0 { new.y / size.y } else { 1.0 },
                );
                if factor != Vec2::ONE && factor.is_finite() {
                    data.shape = data.shape.scaled(factor);
                    changed = true;
                }
            }
            ui.end_row();
        });
    if let Shape::Quad { .. } = data.shape {
        ui.weak("Quad: drag its vertices with the vertex tool (A).");
    }
    changed
}

/// RGBA sliders and a colour picker; returns the new colour if it changed.
fn fill_fields(ui: &mut egui::Ui, fill: Color) -> Option<Color> {
    let mut rgba = fill.to_srgba().to_f32_array();
    let mut changed = false;
    for (i, label) in ["R", "G", "B", "A"].iter().enumerate() {
        changed |= ui
            .add(egui::Slider::new(&mut rgba[i], 0.0..=1.0).text(*label))
            .changed();
    }
    changed |= ui.color_edit_button_rgba_unmultiplied(&mut rgba).changed();
    (changed && rgba.iter().all(|c| c.is_finite())).then(|| {
        let c = rgba.map(|c| c.clamp(0.0, 1.0));
        Color::srgba(c[0], c[1], c[2], c[3])
    })
}

impl InspectorPanel {
    /// Draws the inspector for `selected` and returns the commands its edits make.
    pub fn ui(&mut self, ui: &mut egui::Ui, selected: &[ShapeData]) -> Vec<UiIntent> {
        let mut out = Vec::new();
        // An edit of another selection ends here.
        if let Some((before, _)) = &self.session
            && (before.len() != selected.len()
                || before.iter().zip(selected).any(|(b, s)| b.id != s.id))
        {
            self.flush(&mut out);
        }
        ui.heading("Inspector");
        let mut edited = selected.to_vec();
        let mut changed = false;
        match edited.as_mut_slice() {
            [] => {
                ui.weak("Nothing selected.");
            }
            [one] => {
                ui.horizontal(|ui| {
                    ui.label("Name");
                    let name = self.name.get_or_insert_with(|| one.name.clone());
                    let response = ui.text_edit_singleline(name);
                    if response.lost_focus() {
                        let typed = name.trim().to_string();
                        if !typed.is_empty() && typed != one.name {
                            out.push(UiIntent::Submit(SubmitCommand::record(
                                EditorCommand::Rename(Change {
                                    id: one.id,
                                    before: one.name.clone(),
                                    after: typed,
                                }),
                            )));
                        }
                        self.name = None;
                    } else if !response.has_focus() {
                        self.name = None;
                    }
                });
                ui.separator();
                changed |= shape_fields(ui, one);
                ui.separator();
                ui.label("Fill");
                if let Some(c) = fill_fields(ui, one.fill) {
                    one.fill = c;
                    changed = true;
                }
            }
            many => {
                ui.label(format!("{} shapes selected", many.len()));
                ui.separator();
                ui.label("Fill");
                if let Some(c) = fill_fields(ui, many[0].fill) {
                    many.iter_mut().for_each(|s| s.fill = c);
                    changed = true;
                }
            }
        }
        if changed {
            let (before, after) = self
                .session
                .get_or_insert_with(|| (selected.to_vec(), selected.to_vec()));
            *after = edited;
            if let Some(command) = diff(before, after) {
                out.push(UiIntent::Submit(SubmitCommand::preview(command)));
            }
        }
        let interacting =
            ui.ctx().input(|i| i.pointer.any_down()) || ui.ctx().memory(|m| m.focused().is_some());
        if !interacting {
            self.flush(&mut out);
        }
        out
    }

    /// Records the edit in progress as one command.
    fn flush(&mut self, out: &mut Vec<UiIntent>) {
        if let Some((before, after)) = self.session.take()
            && let Some(command) = diff(&before, &after)
        {
            out.push(UiIntent::Submit(SubmitCommand::record(command)));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typed_numbers_are_sanitised() {
        assert_eq!(sanitize_scale(f32::NAN, 2.0), 2.0);
        assert_eq!(sanitize_scale(0.0, 2.0), 2.0);
        assert_eq!(sanitize_scale(1e30, 2.0), MAX_SCALE);
        assert_eq!(sanitize_size(f32::INFINITY, 5.0), 5.0);
        assert_eq!(sanitize_size(-3.0, 5.0), 5.0);
        assert_eq!(sanitize_size(1e12, 5.0), MAX_SIZE);
        assert_eq!(sanitize(f32::NAN, 7.0, MAX_COORDINATE), 7.0);
        assert_eq!(sanitize(-1e30, 7.0, MAX_COORDINATE), -MAX_COORDINATE);
    }
}
