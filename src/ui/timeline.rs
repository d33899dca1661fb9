//! The timeline: transport controls, the shapes on the left (indented by hierarchy, expandable to
//! their channels), their keys as squares on the right over a frame ruler, and the playhead.
//!
//! Click the ruler to scrub (or drag along it); click a key to select it (Shift adds), drag on empty
//! rows to box-select, drag selected keys to retime them (one command on release), right-click a
//! key for its interpolation. The status line sits at the bottom.

use std::collections::HashSet;

use bevy::prelude::Vec2;
use bevy_egui::egui;
use inbetween_keyframes::{CubicBezierTiming, HandleKind, Timing};
use inbetween_shapes::ShapeId;

use super::UiIntent;
use super::timeline_index::{RowKeys, TimelineIndex};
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
    /// Screen x of the left edge of the keys area.
    pub x0: f32,
    /// The frame at `x0` (a fraction when zoomed in and panned).
    pub first_frame: f64,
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
        self.x0 + ((f64::from(frame) - self.first_frame) * f64::from(self.px_per_frame)) as f32
    }

    /// The frame nearest screen x (0 left of the first frame; `as` saturates far right).
    pub fn frame_at(&self, x: f32) -> u32 {
        (self.first_frame + f64::from(x - self.x0) / f64::from(self.px_per_frame))
            .round()
            .max(0.0) as u32
    }
}

/// A key drag in progress: the keys' tracks before, and the frame offset so far.
#[derive(Clone, Debug, Default)]
struct Retime {
    start_frame: u32,
    before: Vec<(ShapeId, TrackSet)>,
    delta: i64,
}

/// The frames the keys area shows: `span` frames from `first`. Fitted to the whole length until
/// the user zooms (Ctrl+wheel) or pans (Shift+wheel, or a horizontal wheel).
#[derive(Clone, Copy, Debug, Default)]
struct FrameView {
    first: f64,
    span: f64,
    /// The length the view was last fitted to; a new length fits it again.
    fitted_to: u32,
}

/// What the timeline area shows under the transport: the dope sheet or the graph editor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TimelineTab {
    /// Keys as squares per shape and channel.
    #[default]
    DopeSheet,
    /// Channels as curves ([`super::graph`]).
    Graph,
    /// The selected shape's speed and distance graphs ([`super::speed`]).
    Speed,
}

impl TimelineTab {
    /// The tab Tab switches to: the dope sheet and the graph swap; the Speed tab goes back to the
    /// dope sheet.
    pub fn toggled(self) -> Self {
        match self {
            TimelineTab::DopeSheet => TimelineTab::Graph,
            TimelineTab::Graph | TimelineTab::Speed => TimelineTab::DopeSheet,
        }
    }
}

/// The timeline's state across frames.
#[derive(Default, Debug)]
pub struct TimelinePanel {
    /// The tab shown; with the graph, [`TimelinePanel::ui`] draws the transport only and leaves
    /// the rest of the area to the caller.
    pub tab: TimelineTab,
    expanded: HashSet<ShapeId>,
    retime: Option<Retime>,
    /// The retime drag's preview.
    edit: crate::edit_session::EditSession,
    box_start: Option<egui::Pos2>,
    view: FrameView,
    /// The first line (shape or channel row) shown; the wheel scrolls it.
    scroll: usize,
    /// The selection last frame, to bring a newly selected shape's row into view.
    last_selection: Vec<ShapeId>,
    /// Where things were drawn last frame.
    pub layout: TimelineLayout,
    /// The Speed tab beside the dope sheet.
    pub speed: super::speed::SpeedPanel,
}

const NAME_WIDTH: f32 = 170.0;
const ROW_HEIGHT: f32 = 18.0;
const KEY_SIZE: f32 = 9.0;

/// The interpolations offered in a key's context menu: the graph editor's three (constant, linear,
/// Bezier through the keys' handles), then the named presets.
pub fn timing_choices() -> Vec<(&'static str, Timing)> {
    vec![
        ("Constant", Timing::Step),
        ("Linear", Timing::Linear),
        ("Bezier (graph handles)", Timing::Bezier),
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

/// The key refs a key at `frame` on a line means (a summary line means every channel keyed there).
fn refs_of(
    id: ShapeId,
    keys: &RowKeys,
    channel: Option<Channel>,
    frame: u32,
) -> impl Iterator<Item = KeyRef> + '_ {
    let channels: Vec<Channel> = match channel {
        Some(_) => Vec::new(),
        None => Channel::all(),
    };
    channel
        .into_iter()
        .chain(channels.into_iter().filter(move |c| keys.has(*c, frame)))
        .map(move |c| (id, c, frame))
}

/// The smallest of 1, 2, 5 x 10^k frames that is at least `min_px` pixels wide.
fn label_step(px_per_frame: f32, min_px: f32) -> u64 {
    let mut step = 1u64;
    for _ in 0..20 {
        for m in [1, 2, 5] {
            if (step * m) as f32 * px_per_frame >= min_px {
                return step * m;
            }
        }
        step *= 10;
    }
    step
}

/// A line of the timeline: a shape's summary (`None`) or one of its channels.
type Line = (usize, Option<Channel>);

impl TimelinePanel {
    /// Abandons the retime drag and the speed key drag (Escape, focus lost, undo).
    pub fn cancel(&mut self, restore: &mut Vec<SubmitCommand>) -> bool {
        self.retime = None;
        let retiming = self.edit.cancel_into(restore);
        self.speed.cancel(restore) | retiming
    }

    /// Draws the timeline; returns actions, commands and selection changes.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        index: &TimelineIndex,
        selection: &[ShapeId],
        keys: &[KeyRef],
        transport: Transport,
        status: &Status,
        tracks_of: &dyn Fn(ShapeId) -> Option<TrackSet>,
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
                // Last, so a narrow window shortens the hint rather than the numbers; the whole
                // hint shows on hover.
                ui.separator();
                let hint = status.tool.hint();
                ui.add(egui::Label::new(egui::RichText::new(hint).weak()).truncate())
                    .on_hover_text(hint);
            });
        });
        self.transport(ui, transport, &mut out);
        // The Speed tab (ui/speed.rs) shows instead of the dope sheet.
        self.speed.shown = self.tab == TimelineTab::Speed;
        if self.speed.shown {
            let frames = transport.frames;
            out.extend(
                self.speed
                    .ui(ui, selection, transport.frame, frames, tracks_of),
            );
            return (out, new_keys);
        }
        ui.separator();
        if self.tab == TimelineTab::Graph {
            return (out, None);
        }

        let (area, response) =
            ui.allocate_exact_size(ui.available_size(), egui::Sense::click_and_drag());
        let painter = ui.painter_at(area);
        let visuals = ui.visuals().clone();
        let rows = index.rows();
        // `frames` is a count: the frames shown and played are `0..=last`.
        let frames = transport.frames.max(1);
        let last = frames - 1;
        let keys_left = area.min.x + NAME_WIDTH + 8.0;
        let keys_width = (area.max.x - keys_left - 10.0).max(1.0);
        let ruler = egui::Rect::from_min_max(
            egui::pos2(keys_left - 4.0, area.min.y),
            egui::pos2(area.max.x, area.min.y + 18.0),
        );

        // The lines: every shape, and the channels of expanded ones.
        let mut lines: Vec<Line> = Vec::with_capacity(rows.len());
        for (i, row) in rows.iter().enumerate() {
            lines.push((i, None));
            if !self.expanded.is_empty() && self.expanded.contains(&row.id) {
                let channels = &index.keys(row.entity).channels;
                lines.extend(channels.iter().map(|(c, _)| (i, Some(*c))));
            }
        }
        let lines_top = ruler.max.y + 4.0;
        let visible_lines = (((area.max.y - lines_top) / ROW_HEIGHT).floor().max(0.0)) as usize;

        // Wheel: rows up and down; Shift+wheel (or a sideways wheel) pans frames; Ctrl+wheel
        // zooms frames about the pointer.
        self.fit_view(frames);
        let pointer_x = response.hover_pos().map(|p| p.x);
        if response.hovered() {
            let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta, i.zoom_delta()));
            let px = keys_width as f64 / self.view.span;
            if zoom != 1.0 {
                let anchor = pointer_x.map_or(0.0, |x| f64::from((x - keys_left).max(0.0)));
                let at = self.view.first + anchor / px;
                let min_span = (f64::from(keys_width) / 40.0).max(1.0);
                self.view.span = (self.view.span / f64::from(zoom))
                    .clamp(min_span.min(f64::from(frames)), f64::from(frames));
                self.view.first = at - anchor / (keys_width as f64 / self.view.span);
            }
            if scroll.x != 0.0 {
                self.view.first -= f64::from(scroll.x) / px;
            }
            if scroll.y != 0.0 {
                let step = (-scroll.y / ROW_HEIGHT).round() as i64;
                self.scroll = (self.scroll as i64 + step).max(0) as usize;
            }
        }
        // Playback pages the view along with the playhead.
        let frame_f = f64::from(transport.frame);
        if transport.playing
            && (frame_f < self.view.first || frame_f > self.view.first + self.view.span)
        {
            self.view.first = frame_f;
        }
        self.view.first = self
            .view
            .first
            .clamp(0.0, (f64::from(frames) - self.view.span).max(0.0));
        // A newly selected shape's row comes into view.
        if selection != self.last_selection.as_slice() {
            self.last_selection = selection.to_vec();
            let shown = self.scroll..self.scroll + visible_lines;
            if let Some(first) = selection.first()
                && let Some(line) = lines
                    .iter()
                    .position(|(i, c)| c.is_none() && rows[*i].id == *first)
                && !shown.contains(&line)
            {
                self.scroll = line.saturating_sub(visible_lines / 2);
            }
        }
        self.scroll = self
            .scroll
            .min(lines.len().saturating_sub(visible_lines.max(1)));

        let px_per_frame = (f64::from(keys_width) / self.view.span) as f32;
        self.layout.x0 = keys_left;
        self.layout.first_frame = self.view.first;
        self.layout.px_per_frame = px_per_frame;
        self.layout.ruler = [ruler.min.x, ruler.min.y, ruler.max.x, ruler.max.y];
        self.layout.rows.clear();
        // The whole frames in view: none left of the keys area; keys up to the right edge (a key
        // may sit at `frames`, one past the last frame, as a loop's closing pose), the ruler to
        // the last frame.
        let first_shown = self.view.first.ceil().max(0.0) as u32;
        let end_shown = (self.view.first + self.view.span).ceil() as u32;
        let last_shown = end_shown.min(last);

        // Ruler: a tick every frame when there is room, labels every few; only those in view.
        painter.rect_filled(ruler, 0.0, visuals.extreme_bg_color);
        let label_every = label_step(px_per_frame, 36.0);
        let tick_every = if px_per_frame >= 4.0 { 1 } else { label_every };
        let mut f = u64::from(first_shown).div_ceil(tick_every) * tick_every;
        while f <= u64::from(last_shown) {
            let x = self.layout.x_of(f as u32);
            let label = (f % label_every == 0).then(|| f.to_string());
            ruler_tick(&painter, ruler, x, label, &visuals);
            f += tick_every;
        }

        // Lines in view.
        let selected_keys: HashSet<KeyRef> = keys.iter().copied().collect();
        let mut hits: Vec<(egui::Rect, Line, u32)> = Vec::new();
        if rows.is_empty() {
            painter.text(
                egui::pos2(area.min.x + 8.0, lines_top + 4.0),
                egui::Align2::LEFT_TOP,
                "No shapes yet: pick the rectangle tool (R) and drag on the canvas.",
                egui::FontId::proportional(13.0),
                visuals.weak_text_color(),
            );
        }
        let mut y = lines_top;
        let end = (self.scroll + visible_lines).min(lines.len());
        for &(i, channel) in &lines[self.scroll.min(end)..end] {
            let row = &rows[i];
            let row_keys = index.keys(row.entity);
            let row_rect = egui::Rect::from_min_max(
                egui::pos2(area.min.x, y),
                egui::pos2(area.max.x, y + ROW_HEIGHT),
            );
            let cy = row_rect.center().y;
            self.layout.rows.push((row.id, channel, cy));
            if channel.is_none() && selection.contains(&row.id) {
                painter.rect_filled(
                    row_rect,
                    0.0,
                    visuals.selection.bg_fill.gamma_multiply(0.35),
                );
            }
            let indent = 8.0 + row.depth as f32 * 12.0 + if channel.is_some() { 16.0 } else { 0.0 };
            // The expander in the monospace font: the proportional fonts have no "▼".
            let label = match channel {
                Some(c) => channel_label(c).to_string(),
                None => {
                    let arrow = if row_keys.all.is_empty() {
                        None
                    } else if self.expanded.contains(&row.id) {
                        Some("▼")
                    } else {
                        Some("▶")
                    };
                    if let Some(arrow) = arrow {
                        painter.text(
                            egui::pos2(area.min.x + indent, cy),
                            egui::Align2::LEFT_CENTER,
                            arrow,
                            egui::FontId::monospace(11.0),
                            visuals.text_color(),
                        );
                    }
                    format!("    {}", row.name)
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
            // Keys in view, found by binary search; at most one drawn per pixel column.
            let frames_of_line = row_keys.frames(channel);
            let lo = frames_of_line.partition_point(|f| *f < first_shown);
            let hi = frames_of_line.partition_point(|f| *f <= end_shown);
            let mut last_x = f32::NEG_INFINITY;
            for &frame in &frames_of_line[lo..hi] {
                let x = self.layout.x_of(frame);
                if x - last_x < 1.0 {
                    continue;
                }
                last_x = x;
                let rect =
                    egui::Rect::from_center_size(egui::pos2(x, cy), egui::vec2(KEY_SIZE, KEY_SIZE));
                let mut refs = refs_of(row.id, row_keys, channel, frame).peekable();
                let selected = refs.peek().is_some() && refs.all(|r| selected_keys.contains(&r));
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
                hits.push((rect.expand(2.0), (i, channel), frame));
            }
            y += ROW_HEIGHT;
        }
        // Where the rows in view sit among all of them.
        if lines.len() > visible_lines && visible_lines > 0 {
            let track_h = area.max.y - lines_top;
            let top = lines_top + track_h * self.scroll as f32 / lines.len() as f32;
            let h = (track_h * visible_lines as f32 / lines.len() as f32).max(6.0);
            painter.rect_filled(
                egui::Rect::from_min_size(egui::pos2(area.max.x - 5.0, top), egui::vec2(4.0, h)),
                2.0,
                visuals.widgets.inactive.bg_fill,
            );
        }

        // Playhead.
        if (first_shown..=end_shown).contains(&transport.frame) {
            let px = self.layout.x_of(transport.frame);
            painter.line_segment(
                [egui::pos2(px, ruler.min.y), egui::pos2(px, area.max.y)],
                egui::Stroke::new(1.5, egui::Color32::from_rgb(240, 80, 70)),
            );
        }

        // Interaction.
        let pointer = response.interact_pointer_pos().or(response.hover_pos());
        // A drag begins where the button went down, not where egui noticed the drag.
        let press = ui.input(|i| i.pointer.press_origin());
        let shift = ui.input(|i| i.modifiers.shift);
        let hit_at = |p: egui::Pos2| hits.iter().find(|(r, ..)| r.contains(p)).copied();
        let refs_at = |(i, channel): Line, frame: u32| -> Vec<KeyRef> {
            refs_of(rows[i].id, index.keys(rows[i].entity), channel, frame).collect()
        };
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
                } else if let Some((_, line, frame)) = hit_at(p) {
                    let refs = refs_at(line, frame);
                    let mut next: Vec<KeyRef> = if shift { keys.to_vec() } else { Vec::new() };
                    let all_selected = refs.iter().all(|r| selected_keys.contains(r));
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
                        ids.sort_unstable();
                        ids.dedup();
                        self.retime = Some(Retime {
                            start_frame: frame,
                            before: ids
                                .into_iter()
                                .filter_map(|id| tracks_of(id).map(|t| (id, t)))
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
                            out.push(UiIntent::Submit(self.edit.preview(c)));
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
                // A drag back to where it began previewed the keys where they were.
                self.edit.close();
                if let Some(retime) = self.retime.take()
                    && retime.delta != 0
                    && let Some(c) = retimed_command(&retime, keys)
                {
                    out.push(UiIntent::Submit(self.edit.commit(c)));
                    // The moved keys stay selected at their new frames.
                    new_keys = Some(
                        keys.iter()
                            .map(|(id, ch, f)| (*id, *ch, (*f as i64 + retime.delta).max(0) as u32))
                            .collect(),
                    );
                }
                if let Some(start) = self.box_start.take() {
                    // Every key inside the box, drawn or hidden under a neighbour: the frames
                    // it spans on the lines it crosses.
                    let r = egui::Rect::from_two_pos(start, p);
                    let f0 = self.layout.frame_at(r.min.x - KEY_SIZE / 2.0);
                    let f1 = self.layout.frame_at(r.max.x + KEY_SIZE / 2.0);
                    let mut next: Vec<KeyRef> = if shift { keys.to_vec() } else { Vec::new() };
                    let mut seen: HashSet<KeyRef> = next.iter().copied().collect();
                    for (id, channel, cy) in &self.layout.rows {
                        if (cy - r.center().y).abs() > r.height() / 2.0 + KEY_SIZE / 2.0 {
                            continue;
                        }
                        let Some(row) = rows.iter().find(|row| row.id == *id) else {
                            continue;
                        };
                        let row_keys = index.keys(row.entity);
                        let line_frames = row_keys.frames(*channel);
                        let lo = line_frames.partition_point(|f| *f < f0);
                        let hi = line_frames.partition_point(|f| *f <= f1);
                        for &frame in &line_frames[lo..hi] {
                            for k in refs_of(*id, row_keys, *channel, frame) {
                                if seen.insert(k) {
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
            && let Some((_, line, frame)) = hit_at(p)
        {
            let refs = refs_at(line, frame);
            if !refs.iter().all(|r| selected_keys.contains(r)) {
                new_keys = Some(refs);
            }
        }
        response.context_menu(|ui| {
            ui.label("Interpolation to the next key");
            for (label, timing) in timing_choices() {
                if ui.button(label).clicked() {
                    out.push(UiIntent::Action(EditorAction::SetKeyTiming(timing)));
                    ui.close();
                }
            }
            ui.separator();
            ui.menu_button("Handle type", |ui| {
                for kind in HandleKind::ALL {
                    if ui.button(kind.label()).clicked() {
                        out.push(UiIntent::Action(EditorAction::SetKeyHandles(kind)));
                        ui.close();
                    }
                }
            });
            super::bake::bake_items(ui, &mut out);
            ui.separator();
            if ui.button("Delete keys").clicked() {
                out.push(UiIntent::Action(EditorAction::DeleteKeys));
                ui.close();
            }
        });
        (out, new_keys)
    }

    /// Fits the frame view to the whole length when the length changed (or on first use).
    fn fit_view(&mut self, frames: u32) {
        if self.view.fitted_to != frames || self.view.span <= 0.0 {
            self.view = FrameView {
                first: 0.0,
                span: f64::from(frames),
                fitted_to: frames,
            };
        }
    }

    fn transport(&mut self, ui: &mut egui::Ui, t: Transport, out: &mut Vec<UiIntent>) {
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
                "First frame (Home over the timeline)",
                EditorAction::FirstFrame,
                out,
            );
            act(
                ui,
                "◀◀",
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
                "▶▶",
                "Next key (Shift+Right)",
                EditorAction::NextKey,
                out,
            );
            act(ui, "⏭", "Last frame (End)", EditorAction::LastFrame, out);
            if ui
                .selectable_label(t.looping, "Loop")
                .on_hover_text("Loop playback")
                .clicked()
            {
                out.push(UiIntent::Action(EditorAction::ToggleLoop));
            }
            ui.separator();
            // A fixed width, so the controls after it stay put as the number gains digits.
            ui.add_sized(
                [72.0, ui.spacing().interact_size.y],
                egui::Label::new(format!("Frame {}", t.frame)),
            );
            ui.separator();
            let mut fps = f64::from(t.fps);
            ui.label("FPS");
            let fps_changed = ui
                .add(
                    egui::DragValue::new(&mut fps)
                        .range(1.0..=240.0)
                        .clamp_existing_to_range(false)
                        .fixed_decimals(0)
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
                        .fixed_decimals(0)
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
            ui.separator();
            for (tab, label, hint) in [
                (
                    TimelineTab::DopeSheet,
                    "Dope sheet",
                    "Tab switches to the graph",
                ),
                (
                    TimelineTab::Graph,
                    "Graph",
                    "Tab switches to the dope sheet",
                ),
                (
                    TimelineTab::Speed,
                    "Speed",
                    "The selected shape's speed along its path",
                ),
            ] {
                let response = ui
                    .selectable_label(self.tab == tab, label)
                    .on_hover_text(hint);
                match tab {
                    TimelineTab::DopeSheet => {
                        self.speed.layout.tabs[0] = super::speed::rect_of(response.rect)
                    }
                    TimelineTab::Speed => {
                        self.speed.layout.tabs[1] = super::speed::rect_of(response.rect)
                    }
                    TimelineTab::Graph => {}
                }
                if response.clicked() {
                    self.tab = tab;
                }
            }
        });
    }
}

/// One tick of a frame ruler at `x`: a tall one with its label, or a short one (the dope sheet's
/// and the graph's rulers look alike).
pub(super) fn ruler_tick(
    painter: &egui::Painter,
    ruler: egui::Rect,
    x: f32,
    label: Option<String>,
    visuals: &egui::Visuals,
) {
    let height = if label.is_some() { 8.0 } else { 4.0 };
    painter.line_segment(
        [
            egui::pos2(x, ruler.max.y - height),
            egui::pos2(x, ruler.max.y),
        ],
        visuals.widgets.noninteractive.fg_stroke,
    );
    if let Some(label) = label {
        painter.text(
            egui::pos2(x + 2.0, ruler.min.y + 1.0),
            egui::Align2::LEFT_TOP,
            label,
            egui::FontId::proportional(10.0),
            visuals.weak_text_color(),
        );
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
            for channel in Channel::all() {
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
