//! The graph editor, the timeline's second tab: the channels of the selected shapes in a tree on
//! the left (shape > channel > component, each channel with visibility and lock toggles), their
//! curves on the right over a frame ruler and a value axis, keys as dots, the playhead.
//!
//! Gestures: click, Shift-click or box-drag keys (the selection is the dope sheet's
//! [`KeySelection`](crate::animation::KeySelection), so selecting in one selects in the other)
//! and the handle ends drawn beside a selected key's Bezier segments; drag selected keys (time in
//! whole frames, value free, Shift holds one axis) or handle ends (every selected handle follows
//! the one dragged); S scales the selection in time about the playhead (Shift+S: values about
//! the selection's centre; type a factor, click or Enter to confirm); X deletes; Ctrl+click on a
//! curve adds a key there; V opens the handle type menu and T the interpolation menu, as in
//! Blender (for the selected handles, else the selected keys), and a right click gives both.
//! Each gesture previews live and records
//! one `EditorCommand::SetTracks` when it ends; Escape cancels and restores. Middle-drag pans,
//! the wheel zooms time and Ctrl+wheel values about the pointer, Home frames every curve, F the
//! selection.
//!
//! Drawing is retained where it can be: the curves and their dots come from meshes kept between
//! frames ([`super::graph_curves`]), and each shape's tracks from a copy kept while their change
//! ticks stay ([`TrackCache`]).

use std::collections::{HashMap, HashSet};

use bevy_egui::egui;
use inbetween_shapes::ShapeId;

use super::UiIntent;
use super::graph_channels::{self as channels, Component};
use super::graph_curves::{CurveCache, KEY_RADIUS, Tessellation, colour};
use super::graph_edit::{self as edit, KeyComponent, Moves};
use super::graph_view::{Bounds, GraphView, Normalise, nice_step, whole_frame};
use crate::actions::EditorAction;
use crate::animation::{Channel, KeyRef, TrackSet, channel_label};
use crate::history::{Change, EditorCommand, SubmitCommand};
use inbetween_keyframes::{GraphEdit, HandleKind, Side, Timing};

mod cache;
mod draw;
mod gesture;
mod handles;
mod layout;
mod menu;
mod navigate;
mod tree;

pub use cache::{GraphShape, TrackCache, TrackTicks};
use gesture::About;
use gesture::{Gesture, Picked, Picks};
pub use layout::{DrawnHandle, DrawnKey, GraphKeys, GraphLayout, HandleRef, KeyMenu};
use tree::{Icon, flip, toggle};

/// The graph's state across frames.
#[derive(Debug, Default)]
pub struct GraphPanel {
    view: GraphView,
    /// The drag's (or the modal scale's) preview.
    edit: crate::edit_session::EditSession,
    /// The shapes the view was last framed for; another selection frames again.
    framed_for: Option<Vec<ShapeId>>,
    collapsed: HashSet<ShapeId>,
    hidden: HashSet<(ShapeId, Channel)>,
    locked: HashSet<(ShapeId, Channel)>,
    /// Each channel shown in `[-1, 1]`.
    pub normalise: bool,
    tree_scroll: usize,
    picked: Picked,
    /// Selected handle ends (only those drawn count: a picked key's, beside a Bezier segment).
    picked_handles: HashSet<HandleRef>,
    /// The menu V or T opened, and where.
    menu: Option<(KeyMenu, egui::Pos2)>,
    /// Each drawn curve's line and dots as meshes, kept while what they were drawn from stays
    /// as it was (an idle frame or a drag of another shape samples and tessellates nothing).
    curves: CurveCache,
    gesture: Gesture,
    /// Where things were drawn last frame.
    pub layout: GraphLayout,
}

const TREE_WIDTH: f32 = 170.0;
const AXIS_WIDTH: f32 = 46.0;
const RULER_HEIGHT: f32 = 18.0;
const ROW_HEIGHT: f32 = 16.0;
const PICK_RADIUS: f32 = 7.0;
/// How near a curve (pixels) a Ctrl+click adds a key.
const CURVE_PICK: f32 = 6.0;
/// How far outside the picked dots the selection box runs.
const BOX_MARGIN: f32 = 8.0;
const SELECTED: egui::Color32 = egui::Color32::from_rgb(255, 190, 60);

impl GraphPanel {
    /// Abandons a key, handle or scale gesture (Escape, focus lost, undo): the keys go back and
    /// the rest of the drag is ignored.
    pub fn cancel(&mut self, restore: &mut Vec<SubmitCommand>) -> bool {
        let open = self.edit.cancel_into(restore);
        if open {
            self.gesture = Gesture::Ignore;
        }
        open
    }

    /// The plot's time axis as the timeline's layout, for a row drawn over the plot (the event
    /// row), as the plot was laid out last frame.
    pub fn time_layout(&self) -> super::timeline::TimelineLayout {
        super::timeline::TimelineLayout {
            x0: self.view.rect[0],
            first_frame: self.view.first_frame,
            px_per_frame: self.view.px_per_frame() as f32,
            ruler: [0.0; 4],
            rows: Vec::new(),
        }
    }

    /// Whether a gesture is under way or a menu of V or T is open (so Escape and the keys they
    /// use belong to the graph, wherever the pointer is).
    pub fn busy(&self) -> bool {
        !matches!(self.gesture, Gesture::Idle) || self.menu.is_some()
    }

    fn is_picked(&self, shared: &HashSet<KeyRef>, key: KeyRef, index: u8) -> bool {
        if self.picked_valid(shared) {
            self.picked.values.contains(&(key, index))
        } else {
            shared.contains(&key)
        }
    }

    fn picked_valid(&self, shared: &HashSet<KeyRef>) -> bool {
        !self.picked.values.is_empty()
            && self.picked.for_keys.len() == shared.len()
            && self.picked.for_keys.iter().all(|k| shared.contains(k))
    }

    /// The picked keys by curve, for drawing and for walks over every drawn key.
    fn picks(&self, shared: &HashSet<KeyRef>) -> Picks {
        let by_component = self.picked_valid(shared);
        let mut frames: HashMap<(ShapeId, Channel, Option<u8>), Vec<u32>> = HashMap::new();
        if by_component {
            for &((id, channel, frame), index) in &self.picked.values {
                frames
                    .entry((id, channel, Some(index)))
                    .or_default()
                    .push(frame);
            }
        } else {
            for &(id, channel, frame) in shared {
                frames.entry((id, channel, None)).or_default().push(frame);
            }
        }
        for f in frames.values_mut() {
            f.sort_unstable();
            f.dedup();
        }
        Picks {
            by_component,
            frames,
        }
    }

    /// Picks `values` and returns the shared selection they make.
    fn pick(&mut self, values: impl IntoIterator<Item = KeyComponent>) -> Vec<KeyRef> {
        self.picked.values = values.into_iter().collect();
        let mut keys: Vec<KeyRef> = self.picked.values.iter().map(|v| v.0).collect();
        keys.sort_unstable();
        keys.dedup();
        self.picked.for_keys = keys.clone();
        keys
    }

    /// The picked components, as drawn (every component of each shared key when the graph did
    /// not make the selection).
    fn picked_values(&self, shared: &HashSet<KeyRef>) -> Vec<KeyComponent> {
        let picks = self.picks(shared);
        let mut out: Vec<KeyComponent> = self
            .layout
            .keys
            .iter()
            .filter(|d| picks.contains(d.key, d.index))
            .map(|d| (d.key, d.index))
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Draws the graph in the space left in `ui`; returns intents and a new key selection.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        shapes: &[GraphShape],
        selected: &[KeyRef],
        playhead: u32,
        keys: &GraphKeys,
    ) -> (Vec<UiIntent>, Option<Vec<KeyRef>>) {
        let mut out = Vec::new();
        let mut new_keys: Option<Vec<KeyRef>> = None;
        let shared: HashSet<KeyRef> = selected.iter().copied().collect();

        let (area, response) =
            ui.allocate_exact_size(ui.available_size(), egui::Sense::click_and_drag());
        let visuals = ui.visuals().clone();
        let tree_rect =
            egui::Rect::from_min_max(area.min, egui::pos2(area.min.x + TREE_WIDTH, area.max.y));
        let ruler = egui::Rect::from_min_max(
            egui::pos2(tree_rect.max.x + AXIS_WIDTH, area.min.y),
            egui::pos2(area.max.x, area.min.y + RULER_HEIGHT),
        );
        let plot = egui::Rect::from_min_max(
            egui::pos2(ruler.min.x, ruler.max.y + 2.0),
            egui::pos2(area.max.x - 4.0, area.max.y - 2.0),
        );
        self.view.rect = [
            plot.min.x,
            plot.min.y,
            plot.max.x,
            plot.max.y.max(plot.min.y + 1.0),
        ];

        // Which shapes and channels are shown, and each component's map to shown values.
        let ids: Vec<ShapeId> = shapes.iter().map(|s| s.id).collect();
        let mut curves: Vec<(usize, Component, Normalise)> = Vec::new();
        let mut key_buf = Vec::new();
        for (si, s) in shapes.iter().enumerate() {
            for c in channels::components_of(&s.tracks) {
                if self.hidden.contains(&(s.id, c.channel)) || self.collapsed.contains(&s.id) {
                    continue;
                }
                let scale = channels::display_scale(c);
                let map = if self.normalise {
                    channels::keys_of(&s.tracks, c, &mut key_buf);
                    let lo = key_buf
                        .iter()
                        .map(|k| f64::from(k.1))
                        .fold(f64::INFINITY, f64::min);
                    let hi = key_buf
                        .iter()
                        .map(|k| f64::from(k.1))
                        .fold(f64::NEG_INFINITY, f64::max);
                    Normalise::of_range(lo, hi)
                } else {
                    Normalise { centre: 0.0, scale }
                };
                curves.push((si, c, map));
            }
        }

        // A new set of shapes (or Home) frames every curve.
        if self.framed_for.as_deref() != Some(ids.as_slice()) || keys.frame_all {
            self.framed_for = Some(ids.clone());
            self.frame(shapes, &curves, None);
        }

        self.navigate(ui, &response, plot, tree_rect);

        let painter = ui.painter_at(area);
        self.draw_tree(ui, &painter, area, tree_rect, shapes, &visuals);
        let view = self.view;
        let plot_painter = self.draw_axes(ui, &painter, tree_rect, plot, ruler, view, &visuals);
        self.draw_curves(ui, &plot_painter, shapes, &curves, &shared, view, ruler);

        // Playhead.
        let px = view.x_of(f64::from(playhead));
        if px >= plot.min.x && px <= plot.max.x {
            painter.line_segment(
                [egui::pos2(px, ruler.min.y), egui::pos2(px, plot.max.y)],
                egui::Stroke::new(1.5, egui::Color32::from_rgb(240, 80, 70)),
            );
        }

        // Keys first: a gesture under way takes them.
        if keys.frame_selection {
            let sel = self.picked_values(&shared);
            self.frame(shapes, &curves, Some(&sel));
        }
        if keys.delete && !shared.is_empty() && !self.busy() {
            out.push(UiIntent::Action(EditorAction::DeleteKeys));
        }
        if keys.scale && !self.busy() && !shared.is_empty() {
            let values = ui.input(|i| i.modifiers.shift);
            let pointer = response.hover_pos().unwrap_or(plot.center());
            let snapshot = self.snapshot(shapes, selected, &shared);
            let (about, pivot) = if values {
                // The centre of the picked keys on screen (each component scales about its own
                // centre; the pointer's distance to this point sets the factor).
                let pts: Vec<egui::Pos2> = self
                    .layout
                    .keys
                    .iter()
                    .filter(|d| snapshot.values.contains(&(d.key, d.index)))
                    .map(|d| d.pos)
                    .collect();
                (About::Centres, egui::Rect::from_points(&pts).center())
            } else {
                (About::Frame(f64::from(playhead)), egui::pos2(px, pointer.y))
            };
            self.gesture = Gesture::Scale {
                about,
                modal: true,
                pivot,
                start: pointer,
                typed: String::new(),
                snapshot,
            };
        }

        self.run_gesture(
            ui,
            &response,
            &painter,
            &visuals,
            view,
            plot,
            tree_rect,
            shapes,
            selected,
            &shared,
            keys,
            &mut out,
            &mut new_keys,
        );
        self.menus(
            ui,
            &response,
            shapes,
            &shared,
            keys,
            plot,
            &mut out,
            &mut new_keys,
        );
        (out, new_keys)
    }
}

fn format_value(v: f64, step: f64) -> String {
    let decimals = (-step.log10()).ceil().clamp(0.0, 6.0) as usize;
    format!("{v:.decimals$}")
}
