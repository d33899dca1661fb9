//! The inspector: name, position, rotation, scale, size and fill of the selection.
//!
//! Edits preview live and become one command when the interaction ends (the pointer is released
//! and no field has focus), so dragging a number or a colour is one history entry. Every number is
//! checked before it goes anywhere: NaN, infinities and absurd sizes keep the old value or clamp.
//!
//! For a shape that hangs from a parent it also shows the joint: the parent's name, the joint type
//! (revolute or prismatic), its limits (degrees or lengths) and an Unlink button, all as commands;
//! and the IK handle's settings (solver, pinned root). [`sync_rig_inspector`] fills in what the
//! panel shows of the hierarchy each frame and applies the settings it asks for.

use bevy::prelude::*;
use bevy_egui::egui;
use inbetween_shapes::Shape;

use super::UiIntent;
use super::chains::{ChainEdit, ChainsInfo, chain_section};
use crate::document::{MAX_COORDINATE, ShapeData, sanitize};
use crate::edit_session::EditSession;
use crate::history::{Change, EditorCommand, SubmitCommand};
use crate::tools::frame::angle_of;
use crate::tools::ik_handle::{IkToolSettings, SOLVERS};
use inbetween_ik::Joint;
use inbetween_scene::schema::IkRecord;
use inbetween_shapes::ShapeId;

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
    /// What the panel shows of joints and the IK handle (filled by [`sync_rig_inspector`]).
    pub rig: RigInfo,
    /// IK handle settings the user chose, applied by [`sync_rig_inspector`].
    pub ik_request: Option<IkToolSettings>,
    /// The joint edit in progress: the shape, its joint before and now.
    joint_session: Option<(ShapeId, Option<Joint>, Option<Joint>)>,
    /// The chain edit in progress: the document's chains before and now.
    chain_session: Option<(Vec<IkRecord>, Vec<IkRecord>)>,
    /// The page colour edit in progress: the colour before and now.
    page_session: Option<(Color, Color)>,
    /// The previews of the four edits above: fields, joint, chains, page colour.
    edits: [EditSession; 4],
}

/// Which of [`InspectorPanel::edits`] an edit previews through.
const FIELDS: usize = 0;
const JOINT: usize = 1;
const CHAINS: usize = 2;
const PAGE: usize = 3;

/// The joint of the selected shape, as the inspector shows it.
#[derive(Clone, Debug, PartialEq)]
pub struct JointInfo {
    /// The child shape.
    pub id: ShapeId,
    /// Its parent's name.
    pub parent_name: String,
    /// Its joint (`None`: a free revolute joint).
    pub joint: Option<Joint>,
    /// Distance from the parent's pivot in the parent's space (the default prismatic range).
    pub rest_length: f32,
    /// The command that unlinks it keeping its world pose.
    pub unlink: Option<EditorCommand>,
}

/// What the inspector shows about rigging.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RigInfo {
    /// The single selected shape's joint, if it hangs from a parent.
    pub joint: Option<JointInfo>,
    /// The IK handle's settings.
    pub ik: IkToolSettings,
    /// Show the IK settings (the IK handle is active).
    pub show_ik: bool,
    /// The document's IK chains, those of the selection, and the one it could make.
    pub chains: ChainsInfo,
}

/// Largest prismatic extension the inspector accepts.
pub const MAX_EXTENSION: f32 = 1.0e5;

/// The joint fields; returns the new joint if the user changed it.
fn joint_fields(ui: &mut egui::Ui, info: &JointInfo) -> Option<Joint> {
    let joint = info.joint.unwrap_or_default();
    let mut new = joint;
    ui.label(format!("Parent: {}", info.parent_name));
    let prismatic = matches!(joint, Joint::Prismatic { .. });
    egui::ComboBox::from_label("Joint type")
        .selected_text(if prismatic { "Prismatic" } else { "Revolute" })
        .show_ui(ui, |ui| {
            if ui.selectable_label(!prismatic, "Revolute").clicked() && prismatic {
                new = Joint::Revolute { limits: None };
            }
            if ui.selectable_label(prismatic, "Prismatic").clicked() && !prismatic {
                let l = info.rest_length.max(MIN_SIZE);
                new = Joint::Prismatic {
                    axis: Vec2::X,
                    limits: (0.0, 2.0 * l),
                };
            }
        });
    egui::Grid::new("joint_fields")
        .num_columns(4)
        .spacing([6.0, 4.0])
        .show(ui, |ui| match &mut new {
            Joint::Revolute { limits } => {
                let mut limited = limits.is_some();
                if ui.checkbox(&mut limited, "Limits").changed() {
                    *limits = limited
                        .then_some((-std::f32::consts::FRAC_PI_2, std::f32::consts::FRAC_PI_2));
                }
                ui.end_row();
                if let Some((lo, hi)) = limits {
                    let (mut a, mut b) = (lo.to_degrees(), hi.to_degrees());
                    let ca = number(ui, "Min °", &mut a, 1.0);
                    let cb = number(ui, "Max °", &mut b, 1.0);
                    if (ca || cb) && a.is_finite() && b.is_finite() {
                        let (a, b) = (a.clamp(-180.0, 180.0), b.clamp(-180.0, 180.0));
                        *lo = a.min(b).to_radians();
                        *hi = a.max(b).to_radians();
                    }
                    ui.end_row();
                }
            }
            Joint::Prismatic { axis, limits } => {
                let mut degrees = axis.to_angle().to_degrees();
                if number(ui, "Axis °", &mut degrees, 1.0) && degrees.is_finite() {
                    *axis = Vec2::from_angle(degrees.clamp(-360.0, 360.0).to_radians());
                }
                ui.end_row();
                let (mut a, mut b) = *limits;
                let ca = number(ui, "Min", &mut a, 1.0);
                let cb = number(ui, "Max", &mut b, 1.0);
                if (ca || cb) && a.is_finite() && b.is_finite() {
                    let (a, b) = (
                        a.clamp(-MAX_EXTENSION, MAX_EXTENSION),
                        b.clamp(-MAX_EXTENSION, MAX_EXTENSION),
                    );
                    *limits = (a.min(b), a.max(b));
                }
                ui.end_row();
            }
        });
    (new != joint).then_some(new)
}

/// The IK handle's settings; returns new ones if the user changed them.
fn ik_fields(ui: &mut egui::Ui, settings: &IkToolSettings) -> Option<IkToolSettings> {
    let mut new = *settings;
    ui.label("IK handle");
    let name = SOLVERS
        .iter()
        .find(|(s, _)| *s == settings.solver)
        .map_or("FABRIK", |(_, n)| *n);
    egui::ComboBox::from_label("Solver")
        .selected_text(name)
        .show_ui(ui, |ui| {
            for (solver, label) in SOLVERS {
                ui.selectable_value(&mut new.solver, solver, label);
            }
        });
    ui.checkbox(&mut new.pinned_root, "Pin root");
    (new != *settings).then_some(new)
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

            // Depth is the draw order: higher draws in front (Ctrl+] and Ctrl+[ step it).
            let mut z = t.translation.z;
            if number(ui, "Depth", &mut z, 0.1) {
                t.translation.z = sanitize(z, t.translation.z, MAX_COORDINATE);
                changed = true;
            }
            ui.end_row();

            // Below the field's last decimal a rotation shows as 0, never "-0".
            let mut degrees = angle_of(t).to_degrees();
            if degrees.abs() < 5e-4 {
                degrees = 0.0;
            }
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

/// sRGB sliders and a colour picker (showing what the canvas draws); returns the new colour if it
/// changed.
fn fill_fields(ui: &mut egui::Ui, fill: Color) -> Option<Color> {
    let mut rgba = fill.to_srgba().to_f32_array();
    let mut changed = false;
    for (i, label) in ["R", "G", "B", "A"].iter().enumerate() {
        changed |= ui
            .add(egui::Slider::new(&mut rgba[i], 0.0..=1.0).text(*label))
            .changed();
    }
    if let Some(picked) = super::colour::colour_button(ui, fill, None) {
        return Some(picked);
    }
    (changed && rgba.iter().all(|c| c.is_finite())).then(|| {
        let c = rgba.map(|c| c.clamp(0.0, 1.0));
        Color::srgba(c[0], c[1], c[2], c[3])
    })
}

impl InspectorPanel {
    /// Draws the inspector for `selected` and returns the commands its edits make.
    ///
    /// With nothing selected it shows the document's own settings: the page colour.
    pub fn ui(&mut self, ui: &mut egui::Ui, selected: &[ShapeData], page: Color) -> Vec<UiIntent> {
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
                ui.separator();
                ui.strong("Document");
                ui.horizontal(|ui| {
                    ui.label("Page colour");
                    let tip = Some("The colour export draws behind the shapes");
                    if let Some(picked) = super::colour::colour_button(ui, page, tip) {
                        let (before, after) = self.page_session.get_or_insert((page, page));
                        *after = picked;
                        out.push(UiIntent::Submit(self.edits[PAGE].preview(
                            EditorCommand::SetPageColour {
                                before: *before,
                                after: picked,
                            },
                        )));
                    }
                });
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
                if let Some(info) = self.rig.joint.clone().filter(|j| j.id == one.id) {
                    ui.separator();
                    ui.label("Joint");
                    ui.weak("Position, rotation and scale above are in the parent's space.");
                    if let Some(joint) = joint_fields(ui, &info) {
                        let (_, before, after) = self
                            .joint_session
                            .get_or_insert((info.id, info.joint, info.joint));
                        *after = Some(joint);
                        let before = *before;
                        out.push(UiIntent::Submit(self.edits[JOINT].preview(
                            EditorCommand::SetJoint(Change {
                                id: info.id,
                                before,
                                after: Some(joint),
                            }),
                        )));
                    }
                    if let Some(unlink) = &info.unlink
                        && ui.button("Unlink").clicked()
                    {
                        self.flush_joint(&mut out);
                        out.push(UiIntent::Submit(SubmitCommand::record(unlink.clone())));
                    }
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
        if self.rig.show_ik {
            ui.separator();
            if let Some(settings) = ik_fields(ui, &self.rig.ik) {
                self.rig.ik = settings;
                self.ik_request = Some(settings);
            }
        }
        match chain_section(ui, &self.rig.chains) {
            Some(ChainEdit::Edit(after)) => {
                let (before, now) = self
                    .chain_session
                    .get_or_insert_with(|| (self.rig.chains.all.clone(), Vec::new()));
                *now = after.clone();
                out.push(UiIntent::Submit(self.edits[CHAINS].preview(
                    EditorCommand::SetIkChains {
                        before: before.clone(),
                        after,
                    },
                )));
            }
            Some(ChainEdit::Commit(after)) => {
                self.flush_chains(&mut out);
                out.push(UiIntent::Submit(SubmitCommand::record(
                    EditorCommand::SetIkChains {
                        before: self.rig.chains.all.clone(),
                        after,
                    },
                )));
            }
            None => {}
        }
        if changed {
            let (before, after) = self
                .session
                .get_or_insert_with(|| (selected.to_vec(), selected.to_vec()));
            *after = edited;
            if let Some(command) = diff(before, after) {
                out.push(UiIntent::Submit(self.edits[FIELDS].preview(command)));
            }
        }
        let down = ui.ctx().input(|i| i.pointer.any_down());
        let held = self
            .edits
            .iter_mut()
            .fold(false, |held, e| e.held_after_cancel(down) | held);
        if held {
            // The widget dragged when the edit was cancelled still moves: it changes nothing.
            out.retain(|i| !matches!(i, UiIntent::Submit(s) if s.preview));
            (self.session, self.joint_session) = (None, None);
            (self.chain_session, self.page_session) = (None, None);
            self.edits.iter_mut().for_each(EditSession::close);
        }
        let interacting = down || ui.ctx().memory(|m| m.focused().is_some());
        if !interacting {
            self.flush(&mut out);
            self.flush_joint(&mut out);
            self.flush_chains(&mut out);
            self.flush_page(&mut out);
        }
        out
    }

    /// Records the page colour edit in progress as one command.
    fn flush_page(&mut self, out: &mut Vec<UiIntent>) {
        if let Some((before, after)) = self.page_session.take()
            && before != after
        {
            out.push(UiIntent::Submit(
                self.edits[PAGE].commit(EditorCommand::SetPageColour { before, after }),
            ));
        }
        self.edits[PAGE].close();
    }

    /// Abandons every edit in progress (Escape, focus lost, undo): fields, joint, chains and
    /// page colour go back, the last begun first.
    pub fn cancel(&mut self, restore: &mut Vec<SubmitCommand>) -> bool {
        self.session = None;
        self.joint_session = None;
        self.chain_session = None;
        self.page_session = None;
        self.name = None;
        let mut any = false;
        for edit in self.edits.iter_mut().rev() {
            any |= edit.cancel_into(restore);
        }
        any
    }

    /// Records the chain edit in progress as one command.
    fn flush_chains(&mut self, out: &mut Vec<UiIntent>) {
        if let Some((before, after)) = self.chain_session.take()
            && before != after
        {
            out.push(UiIntent::Submit(
                self.edits[CHAINS].commit(EditorCommand::SetIkChains { before, after }),
            ));
        }
        self.edits[CHAINS].close();
    }

    /// Records the joint edit in progress as one command.
    fn flush_joint(&mut self, out: &mut Vec<UiIntent>) {
        if let Some((id, before, after)) = self.joint_session.take()
            && before != after
        {
            out.push(UiIntent::Submit(
                self.edits[JOINT].commit(EditorCommand::SetJoint(Change { id, before, after })),
            ));
        }
        self.edits[JOINT].close();
    }

    /// Records the edit in progress as one command.
    fn flush(&mut self, out: &mut Vec<UiIntent>) {
        if let Some((before, after)) = self.session.take()
            && let Some(command) = diff(&before, &after)
        {
            out.push(UiIntent::Submit(self.edits[FIELDS].commit(command)));
        }
        self.edits[FIELDS].close();
    }
}

/// Fills in [`InspectorPanel::rig`] from the world (the single selected shape's parent and joint,
/// the IK handle's settings) and applies the IK settings the panel asked for. Runs in `Update`
/// after the commands are applied, so the panel shows this frame's hierarchy.
pub fn sync_rig_inspector(
    mut panels: ResMut<super::Panels>,
    selection: Res<crate::selection::Selection>,
    shapes: crate::tools::ShapeQuery,
    names: Query<&Name>,
    joints: Query<&Joint>,
    active: Res<crate::tools::ActiveTool>,
    mut ik: ResMut<IkToolSettings>,
    chains: Query<&inbetween_ik::IkChain>,
    ids: Query<&ShapeId>,
) {
    let panel = &mut panels.inspector;
    if let Some(settings) = panel.ik_request.take() {
        *ik = settings;
    }
    let joint = match selection.as_slice() {
        [id] => crate::tools::entity_of(&shapes, *id).and_then(|e| {
            let (_, id, _, t, parent) = shapes.get(e).ok()?;
            let parent = parent?.parent();
            Some(JointInfo {
                id: *id,
                parent_name: names.get(parent).map(|n| n.to_string()).unwrap_or_default(),
                joint: joints.get(e).ok().copied(),
                rest_length: t.translation.truncate().length(),
                unlink: crate::tools::joint::unlink_command(&shapes, &joints, e),
            })
        }),
        _ => None,
    };
    let rig = RigInfo {
        joint,
        ik: *ik,
        show_ik: active.0 == crate::tools::Tool::IkHandle,
        chains: chains_info(&selection, &shapes, &names, &chains, &ids),
    };
    if panel.rig != rig {
        panel.rig = rig;
    }
}

/// The chains the inspector shows for `selection`.
fn chains_info(
    selection: &crate::selection::Selection,
    shapes: &crate::tools::ShapeQuery,
    names: &Query<&Name>,
    chains: &Query<&inbetween_ik::IkChain>,
    ids: &Query<&ShapeId>,
) -> ChainsInfo {
    let mut all: Vec<IkRecord> = chains
        .iter()
        .filter_map(|c| inbetween_scene::ik_record_of(c, |e| ids.get(e).ok().map(|id| id.0)))
        .collect();
    all.sort_by_key(|c| (c.root, c.effector, c.target));
    let name_of = |id: u64| {
        crate::tools::entity_of(shapes, ShapeId(id))
            .and_then(|e| names.get(e).ok())
            .map(|n| n.to_string())
            .unwrap_or_default()
    };
    let shown: Vec<usize> = match selection.as_slice() {
        [one] => (0..all.len())
            .filter(|&i| {
                let c = &all[i];
                [c.root, c.effector, c.target].contains(&one.0)
            })
            .collect(),
        _ => Vec::new(),
    };
    let proposal = match selection.as_slice() {
        [effector, target] if effector != target => {
            // The effector's top-level ancestor is the chain's root.
            crate::tools::entity_of(shapes, *effector).and_then(|e| {
                let top = crate::tools::ancestors(shapes, e).last().copied()?;
                let root = *ids.get(top).ok()?;
                Some((
                    IkRecord {
                        root: root.0,
                        effector: effector.0,
                        target: target.0,
                        solver: Default::default(),
                        tolerance: 1e-2,
                        max_iterations: 50,
                        pinned_root: true,
                    },
                    name_of(effector.0),
                    name_of(target.0),
                ))
            })
        }
        _ => None,
    };
    let mut names_out = Vec::new();
    for &i in &shown {
        for id in [all[i].root, all[i].effector, all[i].target] {
            names_out.push((id, name_of(id)));
        }
    }
    ChainsInfo {
        all,
        shown,
        proposal,
        names: names_out,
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
