//! The inspector's Motion section for the selected shape's translation track: whether motion
//! paths are shown, the path kind (linear, Bezier, Hermite, cardinal with its tension,
//! Catmull-Rom uniform, centripetal or chordal), the continuity of each key's handles (corner,
//! aligned, mirrored; Bezier and Hermite paths) and the timing mode (by key times, constant speed,
//! speed graph). Each choice is one `SetTracks` command; dragging the tension previews and
//! records one command when the drag ends. Refused input (a tension out of range) goes to the
//! status line.

use bevy_egui::egui;
use inbetween_curves::{CatmullRomParam, Continuity};
use inbetween_keyframes::{PathKind, TranslationTrack};
use inbetween_shapes::ShapeId;

use super::UiIntent;
use crate::actions::EditorAction;
use crate::animation::TrackSet;
use crate::history::{Change, EditorCommand, SubmitCommand};
use crate::motion::{
    TENSION_RANGE, TimingKind, set_continuity, set_path_kind, set_timing_kind, uses_handles,
};

/// The path kinds offered, in menu order, with their labels.
pub const PATH_KINDS: [(&str, PathKind); 7] = [
    ("Linear", PathKind::Linear),
    ("Bezier", PathKind::Bezier),
    ("Hermite", PathKind::Hermite),
    ("Cardinal", PathKind::Cardinal { tension: 0.5 }),
    (
        "Catmull-Rom uniform",
        PathKind::CatmullRom(CatmullRomParam::Uniform),
    ),
    (
        "Catmull-Rom centripetal",
        PathKind::CatmullRom(CatmullRomParam::Centripetal),
    ),
    (
        "Catmull-Rom chordal",
        PathKind::CatmullRom(CatmullRomParam::Chordal),
    ),
];

/// The continuities offered, with their labels.
pub const CONTINUITIES: [(&str, Continuity); 3] = [
    ("Corner", Continuity::Corner),
    ("Aligned", Continuity::Aligned),
    ("Mirrored", Continuity::Mirrored),
];

/// The label of a path kind.
pub fn path_kind_label(kind: PathKind) -> &'static str {
    match kind {
        PathKind::Linear => "Linear",
        PathKind::Bezier => "Bezier",
        PathKind::Hermite => "Hermite",
        PathKind::Cardinal { .. } => "Cardinal",
        PathKind::CatmullRom(CatmullRomParam::Uniform) => "Catmull-Rom uniform",
        PathKind::CatmullRom(CatmullRomParam::Centripetal) => "Catmull-Rom centripetal",
        PathKind::CatmullRom(CatmullRomParam::Chordal) => "Catmull-Rom chordal",
    }
}

/// The Motion section's state across frames: a tension drag in progress.
#[derive(Default, Debug)]
pub struct MotionSection {
    /// The shape, its tracks when the drag began and as last previewed.
    session: Option<(ShapeId, TrackSet, TrackSet)>,
    /// The tension drag's preview.
    edit: crate::edit_session::EditSession,
}

fn set(id: ShapeId, before: &TrackSet, track: TranslationTrack) -> EditorCommand {
    let mut after = before.clone();
    after.put(track);
    EditorCommand::SetTracks(vec![Change {
        id,
        before: before.clone(),
        after,
    }])
}

impl MotionSection {
    /// Draws the section for `shape` (the single selected shape and its tracks) and returns what
    /// the user asked for.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        shape: Option<(ShapeId, &TrackSet)>,
        paths_shown: bool,
    ) -> Vec<UiIntent> {
        let mut out = Vec::new();
        ui.separator();
        ui.label("Motion");
        let mut shown = paths_shown;
        if ui.checkbox(&mut shown, "Show motion paths").clicked() {
            out.push(UiIntent::Action(EditorAction::ToggleMotionPaths));
        }
        let Some((id, tracks)) = shape else {
            self.flush(&mut out);
            return out;
        };
        let Some(track) = tracks
            .get::<TranslationTrack>()
            .filter(|t| !t.keys().is_empty())
        else {
            ui.weak("No position keys: key the position (K) to give it a path.");
            self.flush(&mut out);
            return out;
        };
        if self.session.as_ref().is_some_and(|(s, ..)| *s != id) {
            self.flush(&mut out);
        }
        let kind = track.path_kind();
        let mut chosen = None;
        egui::ComboBox::new("motion_path_kind", "Path")
            .selected_text(path_kind_label(kind))
            .show_ui(ui, |ui| {
                for (label, k) in PATH_KINDS {
                    let selected = path_kind_label(kind) == label;
                    if ui.selectable_label(selected, label).clicked() && !selected {
                        chosen = Some(k);
                    }
                }
            });
        if let Some(k) = chosen {
            self.flush(&mut out);
            match set_path_kind(track, k) {
                Ok(t) => out.push(UiIntent::Submit(SubmitCommand::record(set(id, tracks, t)))),
                Err(e) => out.push(UiIntent::Action(EditorAction::Refused(e))),
            }
        }
        if let PathKind::Cardinal { tension } = kind {
            let mut t = tension;
            let response = ui.add(
                egui::Slider::new(&mut t, TENSION_RANGE)
                    .text("Tension")
                    .clamping(egui::SliderClamping::Never),
            );
            let held = self
                .edit
                .held_after_cancel(ui.ctx().input(|i| i.pointer.any_down()));
            if response.changed() && t != tension && !held {
                let before = self
                    .session
                    .get_or_insert_with(|| (id, tracks.clone(), tracks.clone()))
                    .1
                    .clone();
                match set_path_kind(track, PathKind::Cardinal { tension: t }) {
                    Ok(new) => {
                        let command = set(id, &before, new);
                        if let (Some(s), EditorCommand::SetTracks(c)) =
                            (&mut self.session, &command)
                        {
                            s.2 = c[0].after.clone();
                        }
                        out.push(UiIntent::Submit(self.edit.preview(command)));
                    }
                    Err(e) => out.push(UiIntent::Action(EditorAction::Refused(e))),
                }
            }
        }
        let timing = TimingKind::of(track.timing_mode());
        let mut chosen = None;
        egui::ComboBox::new("motion_timing", "Timing")
            .selected_text(
                TimingKind::ALL
                    .iter()
                    .find(|(k, _)| *k == timing)
                    .map_or("", |(_, l)| *l),
            )
            .show_ui(ui, |ui| {
                for (k, label) in TimingKind::ALL {
                    if ui.selectable_label(k == timing, label).clicked() && k != timing {
                        chosen = Some(k);
                    }
                }
            });
        if let Some(k) = chosen {
            self.flush(&mut out);
            out.push(UiIntent::Submit(SubmitCommand::record(set(
                id,
                tracks,
                set_timing_kind(track, k),
            ))));
        }
        match timing {
            TimingKind::ConstantSpeed => {
                ui.weak("Key times are ignored: the path is travelled evenly from the first key's frame to the last's.");
            }
            TimingKind::SpeedGraph => {
                ui.weak("The Speed tab beside the dope sheet sets the speed.");
            }
            TimingKind::ByKeyTimes => {}
        }
        if uses_handles(kind) {
            ui.label("Handles");
            egui::ScrollArea::vertical()
                .id_salt("motion_continuity")
                .max_height(110.0)
                .show(ui, |ui| {
                    egui::Grid::new("motion_continuity_grid")
                        .num_columns(4)
                        .spacing([4.0, 2.0])
                        .show(ui, |ui| {
                            for (i, k) in track.keys().keys().iter().enumerate() {
                                ui.label(format!("Frame {}", k.frame));
                                for (label, c) in CONTINUITIES {
                                    let on = track.continuity(i) == Some(c);
                                    if ui.selectable_label(on, label).clicked()
                                        && !on
                                        && let Some(t) = set_continuity(track, i, c)
                                    {
                                        out.push(UiIntent::Submit(SubmitCommand::record(set(
                                            id, tracks, t,
                                        ))));
                                    }
                                }
                                ui.end_row();
                            }
                        });
                });
        }
        let interacting =
            ui.ctx().input(|i| i.pointer.any_down()) || ui.ctx().memory(|m| m.focused().is_some());
        if !interacting {
            self.flush(&mut out);
        }
        out
    }

    /// Records the tension drag in progress as one command.
    fn flush(&mut self, out: &mut Vec<UiIntent>) {
        if let Some((id, before, after)) = self.session.take()
            && before != after
        {
            out.push(UiIntent::Submit(self.edit.commit(
                EditorCommand::SetTracks(vec![Change { id, before, after }]),
            )));
        }
        self.edit.close();
    }

    /// Abandons the tension drag (Escape, focus lost, undo): the path goes back.
    pub fn cancel(&mut self, restore: &mut Vec<SubmitCommand>) -> bool {
        self.session = None;
        self.edit.cancel_into(restore)
    }
}
