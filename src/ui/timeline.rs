//! The timeline: transport controls, the shapes on the left (indented by hierarchy, expandable to
//! their channels), their keys as squares on the right over a frame ruler, and the playhead.
//!
//! Click the ruler to scrub (or drag along it); click a key to select it (Shift adds), drag on empty
//! rows to box-select, drag selected keys to retime them (one command on release), right-click a
//! key for its interpolation. The status line sits at the bottom.

use std::collections::HashSet;

use bevy::prelude::Vec2;
use bevy_egui::egui;
use inbetween_keyframes::{CubicBezierTiming, Timing};
use inbetween_shapes::ShapeId;

use super::UiIntent;
use crate::actions::EditorAction;
use crate::animation::{Channel, KeyRef, TrackSet, channel_label};
use crate::history::{Change, EditorCommand, SubmitCommand};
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

/// One shape's row.
#[derive(Clone, Debug)]
pub struct Row {
    /// The shape.
    pub id: ShapeId,
    /// Its name.
    pub name: String,
    /// Depth in the hierarchy (0 for top-level shapes).
    pub depth: usize,
    /// Its keys.
    pub tracks: TrackSet,
}

/// The playback state the panel shows.
#[derive(Clone, Copy, Debug)]
pub struct Transport {
    /// Frame under the playhead.
    pub frame: u32,
    /// Frames per second.
    pub fps: u32,
    /// Length in frames.
    pub frames: u32,
    /// Playing.
    pub playing: bool,
    /// Looping.
    pub looping: bool,
    /// Auto-key on.
    pub auto_key: bool,
}

/// Where the panel drew things, for hit tests and for tests that click on keys.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TimelineLayout {
    /// Screen x of frame 0.
    pub x0: f32,
    /// Pixels per frame.
    pub px_per_frame: f32,
    /// The ruler's rectangle (min x, min y, max x, max y).
    pub ruler: [f32; 4],
    /// Each visible row: the shape, the channel (`None` for the shape's summary row), and its y centre.
    pub rows: Vec<(ShapeId, Option<Channel>, f32)>,
}

impl TimelineLayout {
    /// Screen x of a frame.
    pub fn x_of(&self, frame: u32) -> f32 {
        self.x0 + frame as f32 * self.px_per_frame
    }

    /// The frame nearest screen x.
    pub fn frame_at(&self, x: f32) -> u32 {
        ((x - self.x0) / self.px_per_frame).round().max(0.0) as u32
    }
}

/// A key drag in progress: the keys' tracks before, and the frame offset so far.
#[derive(Clone, Debug, Default)]
struct Retime {
    start_frame: u32,
    before: Vec<(ShapeId, TrackSet)>,
    delta: i64,
}

/// The timeline's state across frames.
#[derive(Default, Debug)]
pub struct TimelinePanel {
    expanded: HashSet<ShapeId>,
    retime: Option<Retime>,
    box_start: Option<egui::Pos2>,
    /// Where things were drawn last frame.
    pub layout: TimelineLayout,
}

const NAME_WIDTH: f32 = 170.0;
const ROW_HEIGHT: f32 = 18.0;
const KEY_SIZE: f32 = 9.0;

/// The interpolations offered in a key's context menu.
pub fn timing_choices() -> Vec<(&'static str, Timing)> {
    vec![
        ("Step", Timing::Step),
        ("Linear", Timing::Linear),
        ("Sine ease", Timing::SineBlend),
        ("Cubic (smoothstep)", Timing::Cubic),
        ("Bezier ease", Timing::CubicBezier(CubicBezierTiming::EASE)),
        (
            "Bezier ease in",
            Timing::CubicBezier(CubicBezierTiming::EASE_IN),
        ),
        (
            "Bezier ease out",
            Timing::CubicBezier(CubicBezierTiming::EASE_OUT),
        ),
        (
            "Bezier ease in-out",
            Timing::CubicBezier(CubicBezierTiming::EASE_IN_OUT),
        ),
    ]
}

fn keys_of_row(tracks: &TrackSet, channel: Option<Channel>) -> Vec<u32> {
    match channel {
        Some(c) => tracks.frames(c),
        None => tracks.all_frames(),
    }
}

/// The key refs a click on a row's key at `frame` means (a summary row means every channel).
fn refs_of(row: &Row, channel: Option<Channel>, frame: u32) -> Vec<KeyRef> {
    match channel {
        Some(c) => vec![(row.id, c, frame)],
        None => Channel::ALL
            .iter()
            .filter(|c| row.tracks.frames(**c).contains(&frame))
            .map(|c| (row.id, *c, frame))
            .collect(),
    }
}

impl TimelinePanel {
    /// Draws the timeline; returns actions, commands and selection changes.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        rows: &[Row],
        selection: &[ShapeId],
        keys: &[KeyRef],
        transport: Transport,
        status: &Status,
    ) -> (Vec<UiIntent>, Option<Vec<KeyRef>>) {
        let mut out = Vec::new();
        let mut new_keys: Option<Vec<KeyRef>> = None;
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
                // Last, so a narrow window cuts the hint rather than the numbers.
                ui.separator();
                ui.weak(status.tool.hint());
            });
        });
        self.transport(ui, transport, &mut out);
        ui.separator();

        let (area, response) =
            ui.allocate_exact_size(ui.available_size(), egui::Sense::click_and_drag());
        let painter = ui.painter_at(area);
        let visuals = ui.visuals().clone();
        // `frames` is a count: the frames shown and played are `0..=last`.
        let frames = transport.frames.max(1);
        let last = frames - 1;
        let keys_left = area.min.x + NAME_WIDTH + 8.0;
        let px_per_frame = ((area.max.x - keys_left - 10.0) / frames as f32).max(0.5);
        let ruler = egui::Rect::from_min_max(
            egui::pos2(keys_left - 4.0, area.min.y),
            egui::pos2(area.max.x, area.min.y + 18.0),
        );
        self.layout.x0 = keys_left;
        self.layout.px_per_frame = px_per_frame;
        self.layout.ruler = [ruler.min.x, ruler.min.y, ruler.max.x, ruler.max.y];
        self.layout.rows.clear();

        // Ruler: a tick every frame when there is room, labels every few.
        painter.rect_filled(ruler, 0.0, visuals.extreme_bg_color);
        let label_every = [1u32, 2, 5, 10, 20, 50, 100, 200, 500, 1000]
            .into_iter()
            .find(|n| *n as f32 * px_per_frame >= 36.0)
            .unwrap_or(1000);
        let tick_every = if px_per_frame >= 4.0 { 1 } else { label_every };
        let mut f = 0;
        while f <= last {
            let x = self.layout.x_of(f);
            let tall = f % label_every == 0;
            painter.line_segment(
                [
                    egui::pos2(x, ruler.max.y - if tall { 8.0 } else { 4.0 }),
                    egui::pos2(x, ruler.max.y),
                ],
                visuals.widgets.noninteractive.fg_stroke,
            );
            if tall {
                painter.text(
                    egui::pos2(x + 2.0, ruler.min.y + 1.0),
                    egui::Align2::LEFT_TOP,
                    f.to_string(),
                    egui::FontId::proportional(10.0),
                    visuals.weak_text_color(),
                );
            }
            f += tick_every;
        }

        // Rows.
        let selected_keys: HashSet<KeyRef> = keys.iter().copied().collect();
        let mut y = ruler.max.y + 4.0;
        let mut hits: Vec<(egui::Rect, usize, Option<Channel>, u32)> = Vec::new();
        if rows.is_empty() {
            painter.text(
                egui::pos2(area.min.x + 8.0, y + 4.0),
                egui::Align2::LEFT_TOP,
                "No shapes yet: pick the rectangle tool (R) and drag on the canvas.",
                egui::FontId::proportional(13.0),
                visuals.weak_text_color(),
            );
        }
        for (i, row) in rows.iter().enumerate() {
            let mut channels: Vec<Option<Channel>> = vec![None];
            if self.expanded.contains(&row.id) {
                channels.extend(row.tracks.channels().into_iter().map(Some));
            }
            for channel in channels {
                if y + ROW_HEIGHT > area.max.y {
                    break;
                }
                let row_rect = egui::Rect::from_min_max(
                    egui::pos2(area.min.x, y),
                    egui::pos2(area.max.x, y + ROW_HEIGHT),
                );
                let cy = row_rect.center().y;
                self.layout.rows.push((row.id, channel, cy));
                if selection.contains(&row.id) && channel.is_none() {
                    painter.rect_filled(
                        row_rect,
                        0.0,
                        visuals.selection.bg_fill.gamma_multiply(0.35),
                    );
                }
                let indent =
                    8.0 + row.depth as f32 * 12.0 + if channel.is_some() { 16.0 } else { 0.0 };
                let label = match channel {
                    Some(c) => channel_label(c).to_string(),
                    None => {
                        let arrow = if row.tracks.is_empty() {
                            "  "
                        } else if self.expanded.contains(&row.id) {
                            "▼ "
                        } else {
                            "▶ "
                        };
                        format!("{arrow}{}", row.name)
                    }
                };
                painter.text(
                    egui::pos2(area.min.x + indent, cy),
                    egui::Align2::LEFT_CENTER,
                    label,
                    egui::FontId::proportional(13.0),
                    if channel.is_some() {
                        visuals.weak_text_color()
                    } else {
                        visuals.text_color()
                    },
                );
                for frame in keys_of_row(&row.tracks, channel) {
                    let x = self.layout.x_of(frame);
                    let rect = egui::Rect::from_center_size(
                        egui::pos2(x, cy),
                        egui::vec2(KEY_SIZE, KEY_SIZE),
                    );
                    let refs = refs_of(row, channel, frame);
                    let selected =
                        refs.iter().all(|r| selected_keys.contains(r)) && !refs.is_empty();
                    let fill = if selected {
                        egui::Color32::from_rgb(255, 190, 60)
                    } else {
                        visuals.widgets.inactive.fg_stroke.color
                    };
                    painter.rect_filled(rect, 1.0, fill);
                    painter.rect_stroke(
                        rect,
                        1.0,
                        egui::Stroke::new(1.0, egui::Color32::BLACK),
                        egui::StrokeKind::Middle,
                    );
                    hits.push((rect.expand(2.0), i, channel, frame));
                }
                y += ROW_HEIGHT;
            }
        }

        // Playhead.
        let px = self.layout.x_of(transport.frame);
        painter.line_segment(
            [egui::pos2(px, ruler.min.y), egui::pos2(px, area.max.y)],
            egui::Stroke::new(1.5, egui::Color32::from_rgb(240, 80, 70)),
        );

        // Interaction.
        let pointer = response.interact_pointer_pos().or(response.hover_pos());
        // A drag begins where the button went down, not where egui noticed the drag.
        let press = ui.input(|i| i.pointer.press_origin());
        let shift = ui.input(|i| i.modifiers.shift);
        let hit_at = |p: egui::Pos2| hits.iter().find(|(r, ..)| r.contains(p)).copied();
        if let Some(p) = pointer {
            if response.drag_started() || response.clicked() {
                let p = if response.drag_started() {
                    press.unwrap_or(p)
                } else {
                    p
                };
                if ruler.contains(p) {
                    out.push(UiIntent::Action(EditorAction::SeekFrame(
                        self.layout.frame_at(p.x).min(last),
                    )));
                } else if let Some((_, i, channel, frame)) = hit_at(p) {
                    let refs = refs_of(&rows[i], channel, frame);
                    let mut next: Vec<KeyRef> = if shift { keys.to_vec() } else { Vec::new() };
                    let all_selected = refs.iter().all(|r| keys.contains(r));
                    if shift && all_selected {
                        next.retain(|k| !refs.contains(k));
                    } else if !shift && all_selected && response.drag_started() {
                        next = keys.to_vec();
                    } else {
                        let fresh: Vec<KeyRef> =
                            refs.into_iter().filter(|r| !next.contains(r)).collect();
                        next.extend(fresh);
                    }
                    if response.drag_started() && next.iter().any(|k| k.2 == frame) {
                        let mut ids: Vec<ShapeId> = next.iter().map(|k| k.0).collect();
                        ids.dedup();
                        self.retime = Some(Retime {
                            start_frame: frame,
                            before: rows
                                .iter()
                                .filter(|r| ids.contains(&r.id))
                                .map(|r| (r.id, r.tracks.clone()))
                                .collect(),
                            delta: 0,
                        });
                    }
                    new_keys = Some(next);
                } else if p.x < keys_left {
                    // A click on a name selects the shape and toggles its channel rows.
                    let row = self
                        .layout
                        .rows
                        .iter()
                        .find(|(_, _, cy)| (p.y - cy).abs() <= ROW_HEIGHT / 2.0);
                    if let Some((id, None, _)) = row.copied() {
                        if response.clicked() && !self.expanded.remove(&id) {
                            self.expanded.insert(id);
                        }
                        out.push(UiIntent::Select(vec![id]));
                    }
                } else if response.drag_started() {
                    self.box_start = Some(p);
                } else if response.clicked() && !shift {
                    new_keys = Some(Vec::new());
                }
            }
            if response.dragged() {
                if ruler.contains(p) && self.retime.is_none() && self.box_start.is_none() {
                    out.push(UiIntent::Action(EditorAction::SeekFrame(
                        self.layout.frame_at(p.x).min(last),
                    )));
                }
                if let Some(retime) = &mut self.retime {
                    let delta = self.layout.frame_at(p.x.max(self.layout.x0)) as i64
                        - retime.start_frame as i64;
                    if delta != retime.delta {
                        retime.delta = delta;
                        if let Some(c) = retimed_command(retime, keys) {
                            out.push(UiIntent::Submit(SubmitCommand::preview(c)));
                        }
                    }
                }
                if let Some(start) = self.box_start {
                    let r = egui::Rect::from_two_pos(start, p);
                    painter.rect_stroke(
                        r,
                        0.0,
                        egui::Stroke::new(1.0, visuals.selection.stroke.color),
                        egui::StrokeKind::Middle,
                    );
                }
            }
            if response.drag_stopped() {
                if let Some(retime) = self.retime.take()
                    && retime.delta != 0
                    && let Some(c) = retimed_command(&retime, keys)
                {
                    out.push(UiIntent::Submit(SubmitCommand::record(c)));
                    // The moved keys stay selected at their new frames.
                    new_keys = Some(
                        keys.iter()
                            .map(|(id, ch, f)| (*id, *ch, (*f as i64 + retime.delta).max(0) as u32))
                            .collect(),
                    );
                }
                if let Some(start) = self.box_start.take() {
                    let r = egui::Rect::from_two_pos(start, p);
                    let mut next: Vec<KeyRef> = if shift { keys.to_vec() } else { Vec::new() };
                    for (rect, i, channel, frame) in &hits {
                        if r.intersects(*rect) {
                            for k in refs_of(&rows[*i], *channel, *frame) {
                                if !next.contains(&k) {
                                    next.push(k);
                                }
                            }
                        }
                    }
                    new_keys = Some(next);
                }
            }
        }
        // Interpolation menu on a key.
        if let Some(p) = ui.input(|i| i.pointer.interact_pos())
            && response.secondary_clicked()
            && let Some((_, i, channel, frame)) = hit_at(p)
        {
            let refs = refs_of(&rows[i], channel, frame);
            if !refs.iter().all(|r| keys.contains(r)) {
                new_keys = Some(refs);
            }
        }
        response.context_menu(|ui| {
            ui.label("Leave the key with");
            for (label, timing) in timing_choices() {
                if ui.button(label).clicked() {
                    out.push(UiIntent::Action(EditorAction::SetKeyTiming(timing)));
                    ui.close();
                }
            }
            ui.separator();
            if ui.button("Delete keys").clicked() {
                out.push(UiIntent::Action(EditorAction::DeleteKeys));
                ui.close();
            }
        });
        (out, new_keys)
    }

    fn transport(&self, ui: &mut egui::Ui, t: Transport, out: &mut Vec<UiIntent>) {
        ui.horizontal(|ui| {
            let act = |ui: &mut egui::Ui,
                       label: &str,
                       tip: &str,
                       action: EditorAction,
                       out: &mut Vec<UiIntent>| {
                if ui.button(label).on_hover_text(tip).clicked() {
                    out.push(UiIntent::Action(action));
                }
            };
            act(
                ui,
                "⏮",
                "Previous key (Shift+Left)",
                EditorAction::PrevKey,
                out,
            );
            act(
                ui,
                "◀",
                "Previous frame (Left)",
                EditorAction::StepFrames(-1),
                out,
            );
            act(
                ui,
                if t.playing { "⏸" } else { "▶" },
                "Play / pause (Space)",
                EditorAction::PlayPause,
                out,
            );
            act(
                ui,
                "▶|",
                "Next frame (Right)",
                EditorAction::StepFrames(1),
                out,
            );
            act(
                ui,
                "⏭",
                "Next key (Shift+Right)",
                EditorAction::NextKey,
                out,
            );
            if ui
                .selectable_label(t.looping, "Loop")
                .on_hover_text("Loop playback")
                .clicked()
            {
                out.push(UiIntent::Action(EditorAction::ToggleLoop));
            }
            ui.separator();
            ui.label(format!("Frame {}", t.frame));
            ui.separator();
            let mut fps = f64::from(t.fps);
            ui.label("FPS");
            let fps_changed = ui
                .add(
                    egui::DragValue::new(&mut fps)
                        .range(1.0..=240.0)
                        .clamp_existing_to_range(false)
                        .speed(0.2),
                )
                .changed();
            let mut frames = t.frames as f64;
            ui.label("Length");
            let frames_changed = ui
                .add(
                    egui::DragValue::new(&mut frames)
                        .range(1.0..=crate::animation::MAX_FRAMES as f64)
                        // A loaded length beyond what the field offers stays as the file has it.
                        .clamp_existing_to_range(false)
                        .speed(0.5),
                )
                .changed();
            if (fps_changed || frames_changed) && fps.is_finite() && frames.is_finite() {
                out.push(UiIntent::Action(EditorAction::SetTiming {
                    fps: fps as f32,
                    frames: frames as u32,
                }));
            }
            ui.separator();
            act(
                ui,
                "Key",
                "Record a key for the selected shapes (K)",
                EditorAction::RecordKey,
                out,
            );
            if ui
                .selectable_label(t.auto_key, "Auto-key")
                .on_hover_text("Record a key whenever a shape is edited")
                .clicked()
            {
                out.push(UiIntent::Action(EditorAction::ToggleAutoKey));
            }
        });
    }
}

/// The retime drag as one command: the keys' tracks before the drag, and with the selected keys
/// moved by the drag's offset.
fn retimed_command(retime: &Retime, keys: &[KeyRef]) -> Option<EditorCommand> {
    let changes: Vec<Change<TrackSet>> = retime
        .before
        .iter()
        .map(|(id, before)| {
            let mut after = before.clone();
            for channel in Channel::ALL {
                let frames: Vec<u32> = keys
                    .iter()
                    .filter(|k| k.0 == *id && k.1 == channel)
                    .map(|k| k.2)
                    .collect();
                if !frames.is_empty() {
                    after.shift(channel, &frames, retime.delta);
                }
            }
            Change {
                id: *id,
                before: before.clone(),
                after,
            }
        })
        .filter(|c| c.before != c.after)
        .collect();
    (!changes.is_empty()).then_some(EditorCommand::SetTracks(changes))
}
