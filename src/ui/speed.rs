//! The Speed tab beside the dope sheet: for the selected shape's translation track, the speed-time
//! graph on top and the distance-time graph under it, with the frames at which the shape passes
//! its keys as ticks.
//!
//! For a speed-graph track the speed keys are edited here: drag a key (time and speed), double-click
//! empty graph to add one, double-click or right-click a key to delete it, or type a selected key's
//! frame and speed. A drag previews live (the canvas dots follow) and records one `SetTracks` on
//! release. A negative or non-finite speed is refused with a message in the status line.
//!
//! For a track timed by key times or at constant speed the speed it implies is drawn read-only,
//! measured from the sampled motion: `v(t) = |p(t + h) - p(t - h)| / 2h` with `h` a quarter frame,
//! and the distance `s(t)` as the sum of the sampled steps.

use bevy::prelude::Vec2;
use bevy_egui::egui;
use inbetween_keyframes::{SpeedKey, TranslationTiming, TranslationTrack};
use inbetween_shapes::ShapeId;

use super::UiIntent;
use crate::actions::EditorAction;
use crate::animation::TrackSet;
use crate::history::{Change, EditorCommand, SubmitCommand};
use crate::motion::{
    add_speed_key, constant_speed_path, key_span, remove_speed_key, set_speed_key,
    speed_graph_key_times, with_speed_keys,
};

/// Width of the axis labels left of the graphs.
const AXIS_WIDTH: f32 = 48.0;
/// Pick radius of a speed key, in pixels.
const KEY_PICK_PX: f32 = 8.0;
/// Most samples a read-only graph takes.
const MAX_SAMPLES: usize = 4000;

/// Where the graphs were drawn last frame (for hit tests and for tests that drag speed keys).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SpeedLayout {
    /// The speed graph's plot rectangle (min x, min y, max x, max y).
    pub speed: [f32; 4],
    /// The distance graph's plot rectangle.
    pub distance: [f32; 4],
    /// The frames at the left and right edges.
    pub t0: f32,
    /// See `t0`.
    pub t1: f32,
    /// The speed at the top of the speed graph.
    pub v_max: f32,
    /// The distance at the top of the distance graph.
    pub d_max: f32,
    /// The tab buttons: dope sheet, speed.
    pub tabs: [[f32; 4]; 2],
    /// The frames at which the shape reaches each key (the ticks).
    pub key_times: Vec<Option<f32>>,
}

impl SpeedLayout {
    /// Screen x of a time.
    pub fn x_of(&self, t: f32) -> f32 {
        let [x0, _, x1, _] = self.speed;
        x0 + (t - self.t0) / (self.t1 - self.t0).max(1e-6) * (x1 - x0)
    }

    /// The time at screen x.
    pub fn time_at(&self, x: f32) -> f32 {
        let [x0, _, x1, _] = self.speed;
        self.t0 + (x - x0) / (x1 - x0).max(1e-6) * (self.t1 - self.t0)
    }

    /// Screen y of a speed on the speed graph.
    pub fn y_of_speed(&self, v: f32) -> f32 {
        let [_, y0, _, y1] = self.speed;
        y1 - v / self.v_max.max(1e-6) * (y1 - y0)
    }

    /// The speed at screen y on the speed graph.
    pub fn speed_at(&self, y: f32) -> f32 {
        let [_, y0, _, y1] = self.speed;
        (y1 - y) / (y1 - y0).max(1e-6) * self.v_max
    }

    /// The screen point of a speed key.
    pub fn point_of(&self, key: SpeedKey) -> Vec2 {
        Vec2::new(self.x_of(key.time), self.y_of_speed(key.speed))
    }
}

/// A speed key drag: the shape, the key, the tracks before and as last previewed.
#[derive(Clone, Debug)]
struct SpeedDrag {
    id: ShapeId,
    index: usize,
    before: TrackSet,
    current: Option<TrackSet>,
}

/// The Speed tab's state.
#[derive(Default, Debug)]
pub struct SpeedPanel {
    /// The Speed tab is shown instead of the dope sheet.
    pub shown: bool,
    drag: Option<SpeedDrag>,
    /// The drag's preview.
    edit: crate::edit_session::EditSession,
    /// The speed key whose numbers are shown (shape, index).
    selected: Option<(ShapeId, usize)>,
    /// The v axis keeps its scale during a drag (so the key stays under the pointer).
    held_scale: Option<f32>,
    /// Where things were drawn.
    pub layout: SpeedLayout,
}

fn to_egui(p: Vec2) -> egui::Pos2 {
    egui::pos2(p.x, p.y)
}

pub(super) fn rect_of(r: egui::Rect) -> [f32; 4] {
    [r.min.x, r.min.y, r.max.x, r.max.y]
}

fn command(id: ShapeId, before: &TrackSet, after: &TrackSet) -> EditorCommand {
    EditorCommand::SetTracks(vec![Change {
        id,
        before: before.clone(),
        after: after.clone(),
    }])
}

fn with_track(tracks: &TrackSet, track: TranslationTrack) -> TrackSet {
    let mut out = tracks.clone();
    out.put(track);
    out
}

/// The motion a graph shows: speed and distance samples, and when each key is reached.
struct Curves {
    speed: Vec<(f32, f32)>,
    distance: Vec<(f32, f32)>,
    key_times: Vec<Option<f32>>,
    length: f64,
    /// The distance the speed graph covers by its last key (speed graphs only).
    covered: Option<f64>,
}

fn curves(track: &TranslationTrack, t0: f32, t1: f32) -> Curves {
    let cs = constant_speed_path(track);
    let length = cs.as_ref().map_or(0.0, |c| c.length());
    let n_keys = track.keys().len();
    let key_d: Vec<f64> = cs
        .as_ref()
        .map(|c| {
            c.table()
                .key_distances()
                .iter()
                .take(n_keys)
                .copied()
                .collect()
        })
        .unwrap_or_default();
    match track.timing_mode() {
        TranslationTiming::SpeedGraph(profile) => {
            let n = 400;
            let distance = (0..=n)
                .map(|i| {
                    let t = t0 + (t1 - t0) * i as f32 / n as f32;
                    (t, profile.distance_at(t).min(length) as f32)
                })
                .collect();
            let mut speed = Vec::with_capacity(profile.keys().len() + 2);
            let keys = profile.keys();
            if let Some(first) = keys.first() {
                speed.push((t0.min(first.time), first.speed));
            }
            speed.extend(keys.iter().map(|k| (k.time, k.speed)));
            if let Some(last) = keys.last() {
                speed.push((t1.max(last.time), last.speed));
            }
            let last_time = keys.last().map_or(t0, |k| k.time);
            Curves {
                speed,
                distance,
                key_times: speed_graph_key_times(profile, &key_d),
                length,
                covered: Some(profile.distance_at(last_time)),
            }
        }
        timing => {
            let span = (t1 - t0).max(1.0);
            let n = ((span * 4.0) as usize).clamp(2, MAX_SAMPLES);
            let h = 0.25;
            let at = |t: f32| track.sample(t).unwrap_or_default();
            let mut speed = Vec::with_capacity(n + 1);
            let mut distance = Vec::with_capacity(n + 1);
            let mut s = 0.0f32;
            let mut last = at(t0);
            for i in 0..=n {
                let t = t0 + span * i as f32 / n as f32;
                let p = at(t);
                s += p.distance(last);
                last = p;
                let v = at(t + h).distance(at(t - h)) / (2.0 * h);
                speed.push((t, if v.is_finite() { v } else { 0.0 }));
                distance.push((t, s));
            }
            let key_times = match (timing, key_span(track)) {
                (TranslationTiming::ConstantSpeed, Some((f0, f1))) if length > 0.0 => key_d
                    .iter()
                    .map(|d| Some(f0 as f32 + (f1 - f0) as f32 * (*d / length) as f32))
                    .collect(),
                _ => track
                    .keys()
                    .keys()
                    .iter()
                    .map(|k| Some(k.frame as f32))
                    .collect(),
            };
            Curves {
                speed,
                distance,
                key_times,
                length,
                covered: None,
            }
        }
    }
}

impl SpeedPanel {
    /// Draws the graphs of the single selected shape's translation track.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        selection: &[ShapeId],
        frame: u32,
        frames: u32,
        tracks_of: &dyn Fn(ShapeId) -> Option<TrackSet>,
    ) -> Vec<UiIntent> {
        let mut out = Vec::new();
        let shape = match selection {
            [id] => tracks_of(*id).map(|t| (*id, t)),
            _ => None,
        };
        let Some((id, tracks)) = shape else {
            self.finish_drag(&mut out);
            ui.weak("Select one shape to see its speed.");
            return out;
        };
        let Some(track) = tracks
            .get::<TranslationTrack>()
            .cloned()
            .filter(|t| !t.keys().is_empty())
        else {
            self.finish_drag(&mut out);
            ui.weak("This shape has no position keys.");
            return out;
        };
        let profile = match track.timing_mode() {
            TranslationTiming::SpeedGraph(p) => Some(p.clone()),
            _ => None,
        };
        // The frames shown: the document, and every key and speed key.
        let (k0, k1) = key_span(&track).unwrap_or((0, 0));
        let mut t0 = 0f32.min(k0 as f32);
        let mut t1 = (frames.max(1) - 1).max(k1) as f32;
        if let Some(p) = &profile {
            for k in p.keys() {
                t0 = t0.min(k.time);
                t1 = t1.max(k.time);
            }
        }
        if t1 - t0 < 1.0 {
            t1 = t0 + 1.0;
        }
        let c = curves(&track, t0, t1);

        // Numbers of the selected speed key, and the notes.
        ui.horizontal(|ui| {
            if let Some(p) = &profile {
                let selected = self
                    .selected
                    .filter(|(s, i)| *s == id && *i < p.keys().len());
                match selected {
                    Some((_, i)) => {
                        let k = p.keys()[i];
                        let (mut t, mut v) = (k.time, k.speed);
                        ui.label(format!("Speed key {}", i + 1));
                        ui.label("Frame");
                        let ct = ui
                            .add(egui::DragValue::new(&mut t).speed(0.1).max_decimals(2))
                            .changed();
                        ui.label("Speed");
                        let cv = ui
                            .add(egui::DragValue::new(&mut v).speed(0.05).max_decimals(3))
                            .changed();
                        if ct || cv {
                            match set_speed_key(p.keys(), i, t, v)
                                .and_then(|keys| with_speed_keys(&track, keys))
                            {
                                Ok(new) => out.push(UiIntent::Submit(SubmitCommand::record(
                                    command(id, &tracks, &with_track(&tracks, new)),
                                ))),
                                Err(e) => out.push(UiIntent::Action(EditorAction::Refused(e))),
                            }
                        }
                    }
                    None => {
                        ui.weak("Drag a speed key; double-click to add one, double-click or right-click a key to delete it.");
                    }
                }
                if let Some(covered) = c.covered
                    && covered + 1e-3 < c.length
                {
                    ui.colored_label(
                        egui::Color32::from_rgb(230, 160, 80),
                        format!(
                            "The graph covers {covered:.1} of the path's {:.1}: the shape stops short.",
                            c.length
                        ),
                    );
                }
            } else {
                ui.weak(match track.timing_mode() {
                    TranslationTiming::ConstantSpeed => "Constant speed along the path (read-only). Choose Timing: Speed graph in the inspector to edit it.",
                    _ => "Speed implied by the key times (read-only). Choose Timing: Speed graph in the inspector to edit it.",
                });
            }
        });

        let (area, response) =
            ui.allocate_exact_size(ui.available_size(), egui::Sense::click_and_drag());
        let painter = ui.painter_at(area);
        let visuals = ui.visuals().clone();
        let gap = 6.0;
        let plot_left = area.min.x + AXIS_WIDTH;
        let half = ((area.height() - gap) / 2.0).max(10.0);
        let speed_rect = egui::Rect::from_min_max(
            egui::pos2(plot_left, area.min.y + 2.0),
            egui::pos2(area.max.x - 10.0, area.min.y + half),
        );
        let dist_rect = egui::Rect::from_min_max(
            egui::pos2(plot_left, area.min.y + half + gap),
            egui::pos2(area.max.x - 10.0, area.max.y - 2.0),
        );
        let v_top = c
            .speed
            .iter()
            .map(|(_, v)| *v)
            .fold(0.0f32, f32::max)
            .max(1e-3)
            * 1.25;
        let v_max = match (self.drag.is_some(), self.held_scale) {
            (true, Some(v)) => v,
            _ => v_top,
        };
        self.held_scale = Some(v_max);
        let d_max = (c.length as f32)
            .max(c.distance.iter().map(|(_, d)| *d).fold(0.0, f32::max))
            .max(1e-3)
            * 1.1;
        self.layout.speed = rect_of(speed_rect);
        self.layout.distance = rect_of(dist_rect);
        self.layout.t0 = t0;
        self.layout.t1 = t1;
        self.layout.v_max = v_max;
        self.layout.d_max = d_max;
        self.layout.key_times = c.key_times.clone();
        let l = self.layout.clone();
        let y_of_d = |d: f32| dist_rect.max.y - d / d_max * dist_rect.height();

        for (r, label) in [(speed_rect, "speed"), (dist_rect, "distance")] {
            painter.rect_filled(r, 0.0, visuals.extreme_bg_color);
            painter.text(
                egui::pos2(area.min.x + 2.0, r.min.y),
                egui::Align2::LEFT_TOP,
                label,
                egui::FontId::proportional(10.0),
                visuals.weak_text_color(),
            );
        }
        for (r, top) in [(speed_rect, v_max), (dist_rect, d_max)] {
            painter.text(
                egui::pos2(r.min.x - 3.0, r.min.y + 10.0),
                egui::Align2::RIGHT_TOP,
                format!("{top:.1}"),
                egui::FontId::proportional(9.0),
                visuals.weak_text_color(),
            );
        }
        // The path's length on the distance graph.
        let ly = y_of_d(c.length as f32);
        painter.line_segment(
            [
                egui::pos2(dist_rect.min.x, ly),
                egui::pos2(dist_rect.max.x, ly),
            ],
            egui::Stroke::new(1.0, visuals.weak_text_color()),
        );
        // Key ticks on both graphs.
        let tick = egui::Stroke::new(1.0, egui::Color32::from_rgb(255, 240, 200));
        for (i, t) in c.key_times.iter().enumerate() {
            let Some(t) = t else { continue };
            let x = l.x_of(*t);
            if !(speed_rect.min.x..=speed_rect.max.x).contains(&x) {
                continue;
            }
            for r in [speed_rect, dist_rect] {
                painter.line_segment([egui::pos2(x, r.max.y - 6.0), egui::pos2(x, r.max.y)], tick);
            }
            painter.text(
                egui::pos2(x + 2.0, dist_rect.max.y - 6.0),
                egui::Align2::LEFT_BOTTOM,
                format!("{}", i + 1),
                egui::FontId::proportional(9.0),
                tick.color,
            );
        }
        // The playhead.
        let px = l.x_of(frame as f32);
        if (speed_rect.min.x..=speed_rect.max.x).contains(&px) {
            for r in [speed_rect, dist_rect] {
                painter.line_segment(
                    [egui::pos2(px, r.min.y), egui::pos2(px, r.max.y)],
                    egui::Stroke::new(1.0, egui::Color32::from_rgb(230, 80, 80)),
                );
            }
        }
        let curve = egui::Stroke::new(
            1.5,
            if profile.is_some() {
                egui::Color32::from_rgb(255, 150, 40)
            } else {
                visuals.weak_text_color()
            },
        );
        let clampv = |v: f32| v.min(v_max);
        painter.add(egui::Shape::line(
            c.speed
                .iter()
                .map(|(t, v)| egui::pos2(l.x_of(*t), l.y_of_speed(clampv(*v))))
                .collect(),
            curve,
        ));
        painter.add(egui::Shape::line(
            c.distance
                .iter()
                .map(|(t, d)| egui::pos2(l.x_of(*t), y_of_d(*d)))
                .collect(),
            curve,
        ));

        let Some(profile) = profile else {
            self.finish_drag(&mut out);
            return out;
        };
        // Speed keys.
        let pointer = response.interact_pointer_pos().or(response.hover_pos());
        let near = |p: egui::Pos2| {
            profile
                .keys()
                .iter()
                .enumerate()
                .map(|(i, k)| (i, to_egui(l.point_of(*k)).distance(p)))
                .filter(|(_, d)| *d <= KEY_PICK_PX)
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(i, _)| i)
        };
        let hovered = pointer.and_then(near);
        for (i, k) in profile.keys().iter().enumerate() {
            let p = to_egui(l.point_of(*k));
            let on = hovered == Some(i) || self.selected == Some((id, i));
            painter.circle_filled(
                p,
                if on { 5.0 } else { 4.0 },
                egui::Color32::from_rgb(255, 200, 90),
            );
            painter.circle_stroke(
                p,
                if on { 5.0 } else { 4.0 },
                egui::Stroke::new(1.0, egui::Color32::BLACK),
            );
        }
        if response.double_clicked()
            && let Some(p) = pointer
        {
            self.finish_drag(&mut out);
            let edit = match near(p) {
                Some(i) => {
                    self.selected = None;
                    remove_speed_key(profile.keys(), i)
                }
                None => {
                    let t = (l.time_at(p.x) * 10.0).round() / 10.0;
                    add_speed_key(&profile, t, Some(l.speed_at(p.y).max(0.0)))
                }
            };
            match edit.and_then(|keys| with_speed_keys(&track, keys)) {
                Ok(new) => out.push(UiIntent::Submit(SubmitCommand::record(command(
                    id,
                    &tracks,
                    &with_track(&tracks, new),
                )))),
                Err(e) => out.push(UiIntent::Action(EditorAction::Refused(e))),
            }
            return out;
        }
        if response.secondary_clicked()
            && let Some(i) = pointer.and_then(near)
        {
            self.selected = None;
            match remove_speed_key(profile.keys(), i).and_then(|keys| with_speed_keys(&track, keys))
            {
                Ok(new) => out.push(UiIntent::Submit(SubmitCommand::record(command(
                    id,
                    &tracks,
                    &with_track(&tracks, new),
                )))),
                Err(e) => out.push(UiIntent::Action(EditorAction::Refused(e))),
            }
            return out;
        }
        let press = ui.input(|i| i.pointer.press_origin());
        let held = self
            .edit
            .held_after_cancel(ui.input(|i| i.pointer.any_down()));
        if response.drag_started()
            && !held
            && let Some(i) = press.and_then(near)
        {
            self.selected = Some((id, i));
            self.drag = Some(SpeedDrag {
                id,
                index: i,
                before: tracks.clone(),
                current: None,
            });
        } else if response.clicked() {
            self.selected = pointer.and_then(near).map(|i| (id, i));
        }
        if let Some(drag) = &mut self.drag
            && response.dragged()
            && let Some(p) = response.interact_pointer_pos()
            && let Some(TranslationTiming::SpeedGraph(before)) = drag
                .before
                .get::<TranslationTrack>()
                .map(|t| t.timing_mode())
        {
            let t = (l.time_at(p.x) * 10.0).round() / 10.0;
            let v = l.speed_at(p.y).clamp(0.0, v_max);
            if let Ok(new) = set_speed_key(before.keys(), drag.index, t, v)
                .and_then(|keys| with_speed_keys(&track, keys))
            {
                let after = with_track(&drag.before, new);
                out.push(UiIntent::Submit(self.edit.preview(command(
                    drag.id,
                    &drag.before,
                    &after,
                ))));
                drag.current = Some(after);
            }
        }
        if !response.dragged() {
            self.finish_drag(&mut out);
        }
        out
    }

    /// Records the speed key drag in progress as one command.
    fn finish_drag(&mut self, out: &mut Vec<UiIntent>) {
        if let Some(SpeedDrag {
            id,
            before,
            current: Some(after),
            ..
        }) = self.drag.take()
            && before != after
        {
            out.push(UiIntent::Submit(
                self.edit.commit(command(id, &before, &after)),
            ));
        }
        self.drag = None;
        self.edit.close();
    }

    /// Abandons the speed key drag (Escape, focus lost, undo): the keys go back.
    pub fn cancel(&mut self, restore: &mut Vec<SubmitCommand>) -> bool {
        self.drag = None;
        self.edit.cancel_into(restore)
    }
}
