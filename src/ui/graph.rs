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
use std::sync::Arc;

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

/// A selected shape as the graph shows it.
#[derive(Clone, Debug)]
pub struct GraphShape {
    /// The shape.
    pub id: ShapeId,
    /// Its name.
    pub name: String,
    /// Its tracks as they are now (live, so a drag's preview shows).
    pub tracks: Arc<TrackSet>,
}

/// When each of a shape's five track components last changed (`None`: it has none).
pub type TrackTicks = [Option<u32>; 5];

/// The shown shapes' tracks, rebuilt from the world only when their change ticks moved: an idle
/// frame clones no track.
#[derive(Debug, Default)]
pub struct TrackCache(HashMap<ShapeId, (TrackTicks, Arc<TrackSet>)>);

impl TrackCache {
    /// Shape `id`'s tracks, from `build` when `ticks` differ from the kept ones.
    pub fn get(
        &mut self,
        id: ShapeId,
        ticks: TrackTicks,
        build: impl FnOnce() -> TrackSet,
    ) -> Arc<TrackSet> {
        match self.0.get(&id) {
            Some((t, tracks)) if *t == ticks => tracks.clone(),
            _ => {
                let tracks = Arc::new(build());
                self.0.insert(id, (ticks, tracks.clone()));
                tracks
            }
        }
    }

    /// Forgets the shapes not shown.
    pub fn keep(&mut self, shapes: &[GraphShape]) {
        self.0.retain(|id, _| shapes.iter().any(|s| s.id == *id));
    }
}

/// The keys the graph reacts to, pressed this frame (read from the keyboard by the caller, so
/// the graph sees the same presses the shortcuts do).
#[derive(Clone, Debug, Default)]
pub struct GraphKeys {
    /// S (scale).
    pub scale: bool,
    /// F (frame the selection).
    pub frame_selection: bool,
    /// Home (frame everything).
    pub frame_all: bool,
    /// X (delete keys).
    pub delete: bool,
    /// Escape.
    pub cancel: bool,
    /// Enter.
    pub confirm: bool,
    /// Backspace (edits a typed factor).
    pub backspace: bool,
    /// Digits, a point or a minus typed (a scale factor).
    pub typed: String,
    /// V (the handle type menu).
    pub handle_menu: bool,
    /// T (the interpolation menu).
    pub timing_menu: bool,
}

/// One key dot drawn: which key, which component, where.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrawnKey {
    /// The key.
    pub key: KeyRef,
    /// Its component.
    pub index: u8,
    /// Screen position.
    pub pos: egui::Pos2,
}

/// One Bezier handle end drawn (a picked key's, on a side whose segment is `Timing::Bezier`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrawnHandle {
    /// The key.
    pub key: KeyRef,
    /// Its component.
    pub index: u8,
    /// Which handle.
    pub side: Side,
    /// Its offset from the key (frames, stored value units) when drawn.
    pub offset: (f32, f32),
    /// Screen position of its end.
    pub pos: egui::Pos2,
    /// Whether it is selected.
    pub picked: bool,
    /// Its kind.
    pub kind: HandleKind,
}

impl DrawnHandle {
    /// Which handle this is.
    pub fn id(&self) -> HandleRef {
        (self.key, self.index, self.side)
    }
}

/// A handle in the graph: its key, component and side.
pub type HandleRef = (KeyRef, u8, Side);

/// The menus V and T open at the pointer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum KeyMenu {
    /// Handle types.
    HandleType,
    /// How the key leaves for the next.
    Interpolation,
}

/// Where the panel drew things last frame, for hit tests and for tests.
#[derive(Clone, Debug, Default)]
pub struct GraphLayout {
    /// The plot's view transform.
    pub view: GraphView,
    /// The ruler's rectangle (min x, min y, max x, max y).
    pub ruler: [f32; 4],
    /// Every key dot drawn.
    pub keys: Vec<DrawnKey>,
    /// Every handle end drawn (hit before the keys).
    pub handles: Vec<DrawnHandle>,
    /// Tree rows: shape, channel (`None`: the shape's row), component, y centre.
    pub tree: Vec<(ShapeId, Option<Channel>, Option<u8>, f32)>,
    /// Screen x of each channel row's visibility and lock toggles.
    pub toggles: [f32; 2],
    /// The box around the picked keys (drawn when it holds two or more): its screen rectangle
    /// (a margin outside the dots; drag a side to scale) and the first and last frame and lowest
    /// and highest shown value inside.
    pub selection_box: Option<(egui::Rect, [f64; 4])>,
    /// The shown-value map of each drawn component (identity unless normalised), with its
    /// stored-to-shown factor folded in.
    pub maps: Vec<(ShapeId, Component, Normalise)>,
    /// The menu V or T opened, and its entries' labels and screen rectangles.
    pub menu: Option<(KeyMenu, Vec<(String, egui::Rect)>)>,
    /// How many curves were sampled anew this frame (the rest were kept from the last).
    pub resampled: usize,
}

impl GraphLayout {
    /// The screen position of a key's component dot.
    pub fn key_pos(&self, key: KeyRef, index: u8) -> Option<egui::Pos2> {
        self.keys
            .iter()
            .find(|d| d.key == key && d.index == index)
            .map(|d| d.pos)
    }

    /// The screen position of a key's handle end, when drawn.
    pub fn handle_pos(&self, key: KeyRef, index: u8, side: Side) -> Option<egui::Pos2> {
        self.handles
            .iter()
            .find(|h| h.key == key && h.index == index && h.side == side)
            .map(|h| h.pos)
    }

    /// The map from stored to shown values of a component.
    pub fn map_of(&self, id: ShapeId, c: Component) -> Normalise {
        self.maps
            .iter()
            .find(|(i, cc, _)| *i == id && *cc == c)
            .map_or(Normalise::IDENTITY, |m| m.2)
    }

    /// Whether a handle is drawn selected.
    pub fn handle_picked(&self, key: KeyRef, index: u8, side: Side) -> bool {
        self.handles
            .iter()
            .any(|h| h.id() == (key, index, side) && h.picked)
    }

    /// The centre of the open menu's entry `label`.
    pub fn menu_item(&self, label: &str) -> Option<egui::Pos2> {
        let (_, items) = self.menu.as_ref()?;
        items
            .iter()
            .find(|(l, _)| l == label)
            .map(|(_, r)| r.center())
    }

    /// The y centre of a tree row.
    pub fn row_y(&self, id: ShapeId, channel: Option<Channel>, index: Option<u8>) -> Option<f32> {
        self.tree
            .iter()
            .find(|r| r.0 == id && r.1 == channel && r.2 == index)
            .map(|r| r.3)
    }
}

/// The gesture under way.
#[derive(Clone, Debug, Default)]
enum Gesture {
    #[default]
    Idle,
    /// A selection box from `start`.
    Box { start: egui::Pos2 },
    /// Selected keys follow the pointer.
    Move {
        start: egui::Pos2,
        snapshot: Snapshot,
        last: Option<(i64, i64)>,
    },
    /// The selection scales about `about` by the pointer's distance to `pivot` (on screen) over
    /// its distance at the start, or by a typed factor. `modal`: started by S, applied by a
    /// click or Enter; else a drag of the selection box's side, applied on release.
    Scale {
        about: About,
        modal: bool,
        pivot: egui::Pos2,
        start: egui::Pos2,
        typed: String,
        snapshot: Snapshot,
    },
    /// Bezier handle ends follow the pointer (each one's new offset is the drawn one plus the
    /// drag): the one grabbed, and every other selected handle with it.
    Handle {
        start: egui::Pos2,
        handles: Vec<DrawnHandle>,
        snapshot: Snapshot,
        last: Option<(i64, i64)>,
    },
    /// After Escape: the pointer does nothing until the button is let go.
    Ignore,
}

/// What a scale keeps in place.
#[derive(Clone, Copy, Debug, PartialEq)]
enum About {
    /// Time, about this frame (the playhead, or the box's opposite side).
    Frame(f64),
    /// Values, each component about the middle of its picked keys' values.
    Centres,
    /// Values, about this shown value (the box's opposite side).
    Shown(f64),
}

/// What a gesture started from: the tracks, the selection, and the shown-value maps.
#[derive(Clone, Debug)]
struct Snapshot {
    before: Vec<(ShapeId, TrackSet)>,
    keys: Vec<KeyRef>,
    values: Vec<KeyComponent>,
    maps: Vec<(ShapeId, Component, Normalise)>,
}

/// Which components of the selected keys are picked. The shared selection names keys (shape,
/// channel, frame); the graph also remembers which of a key's numbers were clicked, as long as
/// the shared selection is still the one it made.
#[derive(Clone, Debug, Default)]
struct Picked {
    for_keys: Vec<KeyRef>,
    values: HashSet<KeyComponent>,
}

/// The picked keys of one frame by curve, as sorted frames: asked per curve and per key while
/// drawing, where a lookup in the shared selection per key would cost a hash per key drawn.
struct Picks {
    /// The graph's own component picks are the selection (else every component of a shared key).
    by_component: bool,
    frames: HashMap<(ShapeId, Channel, Option<u8>), Vec<u32>>,
}

impl Picks {
    fn frames(&self, id: ShapeId, channel: Channel, index: u8) -> &[u32] {
        let key = (id, channel, self.by_component.then_some(index));
        self.frames.get(&key).map_or(&[], Vec::as_slice)
    }

    fn contains(&self, key: KeyRef, index: u8) -> bool {
        self.frames(key.0, key.1, index)
            .binary_search(&key.2)
            .is_ok()
    }
}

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

        // The tree.
        let mut tree = Vec::new();
        let painter = ui.painter_at(area);
        painter.rect_filled(tree_rect, 0.0, visuals.faint_bg_color);
        let header_y = area.min.y + RULER_HEIGHT / 2.0;
        let norm_rect = egui::Rect::from_center_size(
            egui::pos2(tree_rect.min.x + 60.0, header_y),
            egui::vec2(112.0, RULER_HEIGHT - 2.0),
        );
        painter.rect_filled(
            norm_rect,
            3.0,
            if self.normalise {
                visuals.selection.bg_fill
            } else {
                visuals.widgets.inactive.bg_fill
            },
        );
        painter.text(
            norm_rect.center(),
            egui::Align2::CENTER_CENTER,
            "Normalise [-1, 1]",
            egui::FontId::proportional(11.0),
            visuals.text_color(),
        );
        let eye_x = tree_rect.max.x - 34.0;
        let lock_x = tree_rect.max.x - 14.0;
        self.layout.toggles = [eye_x, lock_x];
        let mut rows: Vec<(ShapeId, Option<Channel>, Option<u8>)> = Vec::new();
        for s in shapes {
            rows.push((s.id, None, None));
            if self.collapsed.contains(&s.id) {
                continue;
            }
            let comps = channels::components_of(&s.tracks);
            for channel in s.tracks.channels() {
                rows.push((s.id, Some(channel), None));
                if self.hidden.contains(&(s.id, channel)) {
                    continue;
                }
                rows.extend(
                    comps
                        .iter()
                        .filter(|c| c.channel == channel)
                        .map(|c| (s.id, Some(channel), Some(c.index))),
                );
            }
        }
        let rows_top = area.min.y + RULER_HEIGHT + 2.0;
        let visible_rows = ((area.max.y - rows_top) / ROW_HEIGHT).floor().max(0.0) as usize;
        self.tree_scroll = self
            .tree_scroll
            .min(rows.len().saturating_sub(visible_rows.max(1)));
        let tree_painter = ui.painter_at(tree_rect);
        if shapes.is_empty() {
            tree_painter.text(
                egui::pos2(tree_rect.min.x + 8.0, rows_top + 4.0),
                egui::Align2::LEFT_TOP,
                "Select a shape to see\nits curves.",
                egui::FontId::proportional(12.0),
                visuals.weak_text_color(),
            );
        }
        let mut y = rows_top;
        for &(id, channel, index) in rows.iter().skip(self.tree_scroll).take(visible_rows) {
            let cy = y + ROW_HEIGHT / 2.0;
            tree.push((id, channel, index, cy));
            let (text, indent, fg) = match (channel, index) {
                (None, _) => {
                    // A triangle drawn, not a glyph: pointing right when collapsed, down when open.
                    let c = egui::pos2(tree_rect.min.x + 10.0, cy);
                    let pts = if self.collapsed.contains(&id) {
                        vec![
                            c + egui::vec2(-3.0, -4.0),
                            c + egui::vec2(3.0, 0.0),
                            c + egui::vec2(-3.0, 4.0),
                        ]
                    } else {
                        vec![
                            c + egui::vec2(-4.0, -3.0),
                            c + egui::vec2(4.0, -3.0),
                            c + egui::vec2(0.0, 3.0),
                        ]
                    };
                    tree_painter.add(egui::Shape::convex_polygon(
                        pts,
                        visuals.text_color(),
                        egui::Stroke::NONE,
                    ));
                    let name = shapes
                        .iter()
                        .find(|s| s.id == id)
                        .map_or("", |s| s.name.as_str());
                    (name.to_string(), 20.0, visuals.text_color())
                }
                (Some(ch), None) => (channel_label(ch).to_string(), 18.0, visuals.text_color()),
                (Some(ch), Some(i)) => {
                    let c = Component {
                        channel: ch,
                        index: i,
                    };
                    tree_painter.rect_filled(
                        egui::Rect::from_center_size(
                            egui::pos2(tree_rect.min.x + 34.0, cy),
                            egui::vec2(8.0, 8.0),
                        ),
                        1.0,
                        colour(c),
                    );
                    (channels::label(c), 42.0, visuals.weak_text_color())
                }
            };
            tree_painter.text(
                egui::pos2(tree_rect.min.x + indent, cy),
                egui::Align2::LEFT_CENTER,
                text,
                egui::FontId::proportional(12.0),
                fg,
            );
            if let (Some(ch), None) = (channel, index) {
                let shown = !self.hidden.contains(&(id, ch));
                let locked = self.locked.contains(&(id, ch));
                toggle(&tree_painter, &visuals, eye_x, cy, shown, Icon::Eye);
                toggle(&tree_painter, &visuals, lock_x, cy, locked, Icon::Lock);
            }
            y += ROW_HEIGHT;
        }
        self.layout.tree = tree;

        // The value axis and its grid.
        let view = self.view;
        let plot_painter = ui.painter_at(plot);
        plot_painter.rect_filled(plot, 0.0, visuals.extreme_bg_color.gamma_multiply(0.6));
        let axis = egui::Rect::from_min_max(
            egui::pos2(tree_rect.max.x, plot.min.y),
            egui::pos2(plot.min.x, plot.max.y),
        );
        let axis_painter = ui.painter_at(axis.expand2(egui::vec2(0.0, 6.0)));
        let vstep = nice_step(24.0 / view.px_per_value());
        if vstep.is_finite() && vstep > 0.0 {
            let mut v = (view.low_value / vstep).ceil() * vstep;
            let top = view.low_value + view.value_span;
            let mut n = 0;
            while v <= top && n < 200 {
                let yv = view.y_of(v);
                plot_painter.line_segment(
                    [egui::pos2(plot.min.x, yv), egui::pos2(plot.max.x, yv)],
                    egui::Stroke::new(
                        1.0,
                        if v.abs() < vstep * 1e-6 {
                            visuals.widgets.noninteractive.bg_stroke.color
                        } else {
                            visuals.faint_bg_color
                        },
                    ),
                );
                axis_painter.text(
                    egui::pos2(plot.min.x - 4.0, yv),
                    egui::Align2::RIGHT_CENTER,
                    format_value(v, vstep),
                    egui::FontId::proportional(10.0),
                    visuals.weak_text_color(),
                );
                v += vstep;
                n += 1;
            }
        }

        // The frame ruler: the dope sheet's look (ticks, labels every 1, 2 or 5 x 10^k frames).
        painter.rect_filled(ruler, 0.0, visuals.extreme_bg_color);
        let ruler_painter = ui.painter_at(ruler);
        let fstep = nice_step(36.0 / view.px_per_frame()).max(1.0);
        let tick = if view.px_per_frame() >= 4.0 {
            1.0
        } else {
            fstep
        };
        let mut f = (view.first_frame.max(0.0) / tick).ceil() * tick;
        let end = view.first_frame + view.frame_span;
        let mut n = 0;
        while f <= end && n < 2000 {
            let x = view.x_of(f);
            let tall = (f / fstep).fract().abs() < 1e-9;
            let label = tall.then(|| format!("{f:.0}"));
            super::timeline::ruler_tick(&ruler_painter, ruler, x, label, &visuals);
            if tall {
                plot_painter.line_segment(
                    [egui::pos2(x, plot.min.y), egui::pos2(x, plot.max.y)],
                    egui::Stroke::new(1.0, visuals.faint_bg_color),
                );
            }
            f += tick;
            n += 1;
        }

        // Curves and their keys, kept from the last frame where nothing they depend on changed.
        self.curves.keep_unchanged(shapes);
        let tessellation = Tessellation::of(ui.ctx());
        let picks = self.picks(&shared);
        let mut drawn = Vec::new();
        let mut handles = Vec::new();
        let mut maps = Vec::new();
        let mut picked_pts = Vec::new();
        let mut order = Vec::with_capacity(curves.len());
        let mut on_top = Vec::new();
        for &(si, c, map) in &curves {
            let s = &shapes[si];
            maps.push((s.id, c, map));
            order.push((s.id, c));
            let picked = picks.frames(s.id, c.channel, c.index);
            let curve = self.curves.curve(s, c, &view, map, &tessellation, picked);
            let locked = self.locked.contains(&(s.id, c.channel));
            let picked_dots: Vec<egui::Pos2> = curve.picked_positions().collect();
            if !locked {
                drawn.extend(curve.keys.iter().map(|&(frame, pos)| DrawnKey {
                    key: (s.id, c.channel, frame),
                    index: c.index,
                    pos,
                }));
                picked_pts.extend(&picked_dots);
            }
            on_top.push((s, c, map, locked, picked_dots));
        }
        // The curves' lines and dots, runs of those unchanged for a while joined in one mesh. Each
        // mesh has a clip rectangle other than its neighbours' (a thousandth of a pixel inside the
        // plot's, the same pixels), so egui gives it an output mesh of its own and copies it once;
        // among other shapes it would grow (and copy again) an output mesh around it.
        let clip = plot_painter.clip_rect();
        for (i, mesh) in self.curves.meshes(&order).into_iter().enumerate() {
            let inset = if i % 2 == 0 { 1.0e-3 } else { 2.0e-3 };
            plot_painter
                .with_clip_rect(clip.shrink(inset))
                .add(egui::Shape::Mesh(mesh));
        }
        // Over them, the picked keys' handles, and the picked keys as outlined circles.
        for (s, c, map, locked, picked_dots) in on_top {
            if !locked && s.tracks.graph_editable(c.channel) {
                let picked = picks.frames(s.id, c.channel, c.index);
                self.draw_handles(&plot_painter, &view, s, c, map, picked, &mut handles);
            }
            for pos in picked_dots {
                plot_painter.circle_filled(pos, KEY_RADIUS + 0.5, SELECTED);
                plot_painter.circle_stroke(
                    pos,
                    KEY_RADIUS + 0.5,
                    egui::Stroke::new(1.0, egui::Color32::BLACK),
                );
            }
        }
        // The box around the picked keys, with a handle mid-side.
        self.layout.selection_box = None;
        if picked_pts.len() >= 2 {
            let r = egui::Rect::from_points(&picked_pts);
            if r.width() >= 2.0 || r.height() >= 2.0 {
                let outer = r.expand(BOX_MARGIN);
                plot_painter.rect_stroke(
                    outer,
                    2.0,
                    egui::Stroke::new(1.0, SELECTED.gamma_multiply(0.5)),
                    egui::StrokeKind::Middle,
                );
                for c in [
                    outer.left_center(),
                    outer.right_center(),
                    outer.center_top(),
                    outer.center_bottom(),
                ] {
                    plot_painter.rect_filled(
                        egui::Rect::from_center_size(c, egui::vec2(6.0, 6.0)),
                        1.0,
                        SELECTED.gamma_multiply(0.8),
                    );
                }
                self.layout.selection_box = Some((
                    outer,
                    [
                        view.frame_at(r.min.x).round(),
                        view.frame_at(r.max.x).round(),
                        view.value_at(r.max.y),
                        view.value_at(r.min.y),
                    ],
                ));
            }
        }
        if matches!(self.gesture, Gesture::Idle) {
            // A handle no longer drawn (its key deselected, its segment no longer Bezier) is
            // no longer selected.
            self.picked_handles
                .retain(|h| handles.iter().any(|d| d.id() == *h));
        }
        self.layout.resampled = self.curves.resampled;
        self.layout.keys = drawn;
        self.layout.handles = handles;
        self.layout.maps = maps;
        self.layout.view = view;
        self.layout.ruler = [ruler.min.x, ruler.min.y, ruler.max.x, ruler.max.y];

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

        let pointer = response.interact_pointer_pos().or(response.hover_pos());
        let press = ui.input(|i| i.pointer.press_origin());
        let (shift, ctrl) = ui.input(|i| (i.modifiers.shift, i.modifiers.command));
        let primary_pressed = ui.input(|i| i.pointer.primary_pressed());
        let secondary_pressed = ui.input(|i| i.pointer.secondary_pressed());
        let any_down = ui.input(|i| i.pointer.any_down());

        match std::mem::take(&mut self.gesture) {
            Gesture::Scale {
                about,
                modal,
                pivot,
                start,
                mut typed,
                snapshot,
            } => {
                typed.push_str(&keys.typed);
                if keys.backspace {
                    typed.pop();
                }
                let p = ui.input(|i| i.pointer.latest_pos()).unwrap_or(start);
                let factor = match typed.parse::<f64>() {
                    Ok(f) if !typed.is_empty() => f,
                    _ => scale_factor(about, pivot, start, p),
                };
                let what = if matches!(about, About::Frame(_)) {
                    "time"
                } else {
                    "values"
                };
                let hint = if modal {
                    format!(
                        "Scale {what} x{factor:.3}: move, or type a factor; click or Enter to apply, Esc to cancel"
                    )
                } else {
                    format!("Scale {what} x{factor:.3}")
                };
                painter.text(
                    egui::pos2(plot.min.x + 6.0, plot.min.y + 4.0),
                    egui::Align2::LEFT_TOP,
                    hint,
                    egui::FontId::proportional(12.0),
                    visuals.strong_text_color(),
                );
                let (changes, moves) = self.scaled(&snapshot, about, factor);
                let done = if modal {
                    keys.confirm || primary_pressed
                } else {
                    response.drag_stopped() || !any_down
                };
                if keys.cancel || (modal && secondary_pressed) {
                    self.restore(&snapshot, &mut out, &mut new_keys);
                    self.gesture = if any_down {
                        Gesture::Ignore
                    } else {
                        Gesture::Idle
                    };
                } else if done {
                    self.edit.close();
                    if !changes.is_empty() {
                        out.push(UiIntent::Submit(
                            self.edit.commit(EditorCommand::SetTracks(changes)),
                        ));
                    }
                    new_keys = Some(self.after_moves(&snapshot, &moves));
                    self.gesture = if any_down {
                        Gesture::Ignore
                    } else {
                        Gesture::Idle
                    };
                } else {
                    out.push(UiIntent::Submit(self.edit.preview(
                        EditorCommand::SetTracks(full_changes(&snapshot, changes)),
                    )));
                    new_keys = Some(self.after_moves(&snapshot, &moves));
                    self.gesture = Gesture::Scale {
                        about,
                        modal,
                        pivot,
                        start,
                        typed,
                        snapshot,
                    };
                }
            }
            Gesture::Move {
                start,
                snapshot,
                last,
            } => {
                let p = pointer.unwrap_or(start);
                let mut dx = p.x - start.x;
                let mut dy = p.y - start.y;
                if shift {
                    // One axis: the one moved along more.
                    if dx.abs() >= dy.abs() {
                        dy = 0.0;
                    } else {
                        dx = 0.0;
                    }
                }
                let dframe = (f64::from(dx) / view.px_per_frame()).round() as i64;
                // Shown value per pixel, kept as whole pixels so previews repeat exactly.
                let dpx = dy.round() as i64;
                let dshown = -(dpx as f64) / view.px_per_value();
                let (changes, moves) = edit::move_keys(
                    &snapshot.before,
                    &snapshot.keys,
                    &snapshot.values,
                    dframe,
                    &|id, c| map_of(&snapshot.maps, id, c).real_delta(dshown),
                );
                if keys.cancel {
                    self.restore(&snapshot, &mut out, &mut new_keys);
                    self.gesture = Gesture::Ignore;
                } else if response.drag_stopped() || !any_down {
                    self.edit.close();
                    if !changes.is_empty() {
                        out.push(UiIntent::Submit(
                            self.edit.commit(EditorCommand::SetTracks(changes)),
                        ));
                    }
                    new_keys = Some(self.after_moves(&snapshot, &moves));
                } else {
                    if last != Some((dframe, dpx)) {
                        out.push(UiIntent::Submit(self.edit.preview(
                            EditorCommand::SetTracks(full_changes(&snapshot, changes)),
                        )));
                        new_keys = Some(self.after_moves(&snapshot, &moves));
                    }
                    self.gesture = Gesture::Move {
                        start,
                        snapshot,
                        last: Some((dframe, dpx)),
                    };
                }
            }
            Gesture::Handle {
                start,
                handles,
                snapshot,
                last,
            } => {
                let p = pointer.unwrap_or(start);
                // Whole pixels, so previews repeat exactly.
                let dpx = (
                    (p.x - start.x).round() as i64,
                    (p.y - start.y).round() as i64,
                );
                let dt = dpx.0 as f64 / view.px_per_frame();
                // The same move on screen for every handle, in each one's own value units.
                let edits: Vec<(ShapeId, Channel, GraphEdit)> = handles
                    .iter()
                    .map(|handle| {
                        let (id, channel, frame) = handle.key;
                        let c = Component {
                            channel,
                            index: handle.index,
                        };
                        let dv = map_of(&snapshot.maps, id, c)
                            .real_delta(-(dpx.1 as f64) / view.px_per_value());
                        let edit = GraphEdit::MoveHandle {
                            frame,
                            component: usize::from(handle.index),
                            side: handle.side,
                            dt: (f64::from(handle.offset.0) + dt) as f32,
                            dv: (f64::from(handle.offset.1) + dv) as f32,
                        };
                        (id, channel, edit)
                    })
                    .collect();
                let changes = edit::graph_edits(&snapshot.before, &edits);
                if keys.cancel {
                    self.restore(&snapshot, &mut out, &mut new_keys);
                    self.gesture = Gesture::Ignore;
                } else if response.drag_stopped() || !any_down {
                    self.edit.close();
                    if !changes.is_empty() {
                        out.push(UiIntent::Submit(
                            self.edit.commit(EditorCommand::SetTracks(changes)),
                        ));
                    }
                } else {
                    if last != Some(dpx) {
                        out.push(UiIntent::Submit(self.edit.preview(
                            EditorCommand::SetTracks(full_changes(&snapshot, changes)),
                        )));
                    }
                    self.gesture = Gesture::Handle {
                        start,
                        handles,
                        snapshot,
                        last: Some(dpx),
                    };
                }
            }
            Gesture::Box { start } => {
                let p = pointer.unwrap_or(start);
                let r = egui::Rect::from_two_pos(start, p);
                if keys.cancel {
                    self.gesture = Gesture::Ignore;
                } else if response.drag_stopped() || !any_down {
                    let inside: Vec<KeyComponent> = self
                        .layout
                        .keys
                        .iter()
                        .filter(|d| r.expand(KEY_RADIUS).contains(d.pos))
                        .map(|d| (d.key, d.index))
                        .collect();
                    let handles_inside = self
                        .layout
                        .handles
                        .iter()
                        .filter(|h| r.expand(KEY_RADIUS).contains(h.pos))
                        .map(DrawnHandle::id);
                    let mut next: Vec<KeyComponent> = if shift {
                        self.picked_values(&shared)
                    } else {
                        self.picked_handles.clear();
                        Vec::new()
                    };
                    // A handle inside keeps its key selected, so that it stays drawn.
                    for h in handles_inside {
                        self.picked_handles.insert(h);
                        next.push((h.0, h.1));
                    }
                    next.extend(inside);
                    new_keys = Some(self.pick(next));
                } else {
                    painter.rect_stroke(
                        r,
                        0.0,
                        egui::Stroke::new(1.0, visuals.selection.stroke.color),
                        egui::StrokeKind::Middle,
                    );
                    self.gesture = Gesture::Box { start };
                }
            }
            Gesture::Ignore => {
                if any_down {
                    self.gesture = Gesture::Ignore;
                }
            }
            Gesture::Idle => {
                // With a V or T menu open, a press elsewhere only closes it (below).
                if self.menu.is_none()
                    && let Some(p) = pointer
                    && (response.drag_started_by(egui::PointerButton::Primary)
                        || response.clicked())
                {
                    let p = if response.drag_started() {
                        press.unwrap_or(p)
                    } else {
                        p
                    };
                    if response.drag_started()
                        && plot.contains(p)
                        && let Some(handle) = self.hit_handle(p)
                    {
                        // A selected handle drags every selected one; another is selected alone.
                        if !handle.picked {
                            self.picked_handles = HashSet::from([handle.id()]);
                        }
                        let mut handles = vec![handle];
                        handles.extend(self.layout.handles.iter().filter(|h| {
                            h.id() != handle.id() && self.picked_handles.contains(&h.id())
                        }));
                        self.gesture = Gesture::Handle {
                            start: p,
                            handles,
                            snapshot: self.snapshot(shapes, selected, &shared),
                            last: None,
                        };
                    } else {
                        self.press(
                            p,
                            shapes,
                            selected,
                            &shared,
                            &response,
                            shift,
                            ctrl,
                            plot,
                            tree_rect,
                            &mut out,
                            &mut new_keys,
                        );
                    }
                }
            }
        }

        // V and T: the handle type and interpolation menus at the pointer.
        if (keys.handle_menu || keys.timing_menu) && !self.busy() && !shared.is_empty() {
            let at = response.hover_pos().unwrap_or(plot.center());
            let menu = if keys.handle_menu {
                KeyMenu::HandleType
            } else {
                KeyMenu::Interpolation
            };
            self.menu = Some((menu, at));
        }
        self.key_menu(ui, shapes, keys.cancel, &mut out);

        // Interpolation menu on a key: the dope sheet's presets, through its action.
        if let Some(p) = ui.input(|i| i.pointer.interact_pos())
            && response.secondary_clicked()
            && let Some(d) = self.hit(p)
            && !self.is_picked(&shared, d.key, d.index)
        {
            new_keys = Some(self.pick([(d.key, d.index)]));
        }
        response.context_menu(|ui| {
            ui.label("Interpolation to the next key");
            for (label, timing) in super::timeline::timing_choices() {
                if ui.button(label).clicked() {
                    out.push(UiIntent::Action(EditorAction::SetKeyTiming(timing)));
                    ui.close();
                }
            }
            ui.separator();
            ui.menu_button("Handle type (V)", |ui| {
                for kind in HandleKind::ALL {
                    if ui.button(kind.label()).clicked() {
                        out.push(self.set_handle_kind(kind, shapes));
                        ui.close();
                    }
                }
            });
            if ui.button("Delete keys (X)").clicked() {
                out.push(UiIntent::Action(EditorAction::DeleteKeys));
                ui.close();
            }
        });
        (out, new_keys)
    }

    /// Sets the selected handles to `kind` (one `SetTracks`), or every side of the selected keys
    /// when no handle is selected (the dope sheet's action).
    fn set_handle_kind(&self, kind: HandleKind, shapes: &[GraphShape]) -> UiIntent {
        if self.picked_handles.is_empty() {
            return UiIntent::Action(EditorAction::SetKeyHandles(kind));
        }
        let before: Vec<(ShapeId, TrackSet)> = shapes
            .iter()
            .filter(|s| self.picked_handles.iter().any(|h| h.0.0 == s.id))
            .map(|s| (s.id, TrackSet::clone(&s.tracks)))
            .collect();
        let mut handles: Vec<HandleRef> = self.picked_handles.iter().copied().collect();
        handles.sort_unstable_by_key(|((id, ch, f), i, side)| (*id, *ch, *f, *i, *side as u8));
        let edits: Vec<(ShapeId, Channel, GraphEdit)> = handles
            .into_iter()
            .map(|((id, channel, frame), index, side)| {
                let edit = GraphEdit::SetHandleKind {
                    frame,
                    component: usize::from(index),
                    side,
                    kind,
                };
                (id, channel, edit)
            })
            .collect();
        UiIntent::Submit(SubmitCommand::record(EditorCommand::SetTracks(
            edit::graph_edits(&before, &edits),
        )))
    }

    /// The kind every handle the menu would set shares (the selected handles, else those drawn
    /// for the selected keys), if they share one.
    fn current_kind(&self) -> Option<HandleKind> {
        let mut kinds = self
            .layout
            .handles
            .iter()
            .filter(|h| self.picked_handles.is_empty() || h.picked)
            .map(|h| h.kind);
        let first = kinds.next()?;
        kinds.all(|k| k == first).then_some(first)
    }

    /// The menu V or T opened: its entries at the pointer, until one is clicked, Escape, or a
    /// press elsewhere.
    fn key_menu(
        &mut self,
        ui: &egui::Ui,
        shapes: &[GraphShape],
        cancel: bool,
        out: &mut Vec<UiIntent>,
    ) {
        self.layout.menu = None;
        let Some((menu, at)) = self.menu else {
            return;
        };
        if cancel {
            self.menu = None;
            return;
        }
        let mut items: Vec<(String, egui::Rect)> = Vec::new();
        let mut chosen: Option<UiIntent> = None;
        let shown = egui::Area::new(ui.id().with("graph_key_menu"))
            .order(egui::Order::Foreground)
            .fixed_pos(at)
            .show(ui.ctx(), |ui| {
                egui::Frame::menu(ui.style()).show(ui, |ui| match menu {
                    KeyMenu::HandleType => {
                        ui.label(if self.picked_handles.is_empty() {
                            "Handle type of the keys"
                        } else {
                            "Handle type of the handles"
                        });
                        let current = self.current_kind();
                        for kind in HandleKind::ALL {
                            let r = ui.selectable_label(current == Some(kind), kind.label());
                            items.push((kind.label().to_string(), r.rect));
                            if r.clicked() {
                                chosen = Some(self.set_handle_kind(kind, shapes));
                            }
                        }
                    }
                    KeyMenu::Interpolation => {
                        ui.label("Interpolation to the next key");
                        for (label, timing) in super::timeline::timing_choices() {
                            let r = ui.button(label);
                            items.push((label.to_string(), r.rect));
                            if r.clicked() {
                                chosen = Some(UiIntent::Action(EditorAction::SetKeyTiming(timing)));
                            }
                        }
                    }
                })
            });
        let elsewhere = ui.input(|i| i.pointer.any_pressed())
            && !ui
                .input(|i| i.pointer.interact_pos())
                .is_some_and(|p| shown.response.rect.contains(p));
        if let Some(intent) = chosen {
            out.push(intent);
            self.menu = None;
        } else if elsewhere {
            // As a click outside a menu does: it closes the menu and does nothing else, so the
            // rest of the press (its release, a drag) is ignored.
            self.menu = None;
            if matches!(self.gesture, Gesture::Idle) {
                self.gesture = Gesture::Ignore;
            }
        } else {
            self.layout.menu = Some((menu, items));
        }
    }

    /// A press (or the start of a drag) on the panel when no gesture is under way.
    #[allow(clippy::too_many_arguments)]
    fn press(
        &mut self,
        p: egui::Pos2,
        shapes: &[GraphShape],
        selected: &[KeyRef],
        shared: &HashSet<KeyRef>,
        response: &egui::Response,
        shift: bool,
        ctrl: bool,
        plot: egui::Rect,
        tree_rect: egui::Rect,
        out: &mut Vec<UiIntent>,
        new_keys: &mut Option<Vec<KeyRef>>,
    ) {
        let view = self.view;
        if tree_rect.contains(p) {
            if response.clicked() {
                self.tree_click(p, tree_rect);
            }
            return;
        }
        if egui::Rect::from_min_max(
            egui::pos2(view.rect[0], view.rect[1] - RULER_HEIGHT - 2.0),
            egui::pos2(view.rect[2], view.rect[1]),
        )
        .contains(p)
        {
            out.push(UiIntent::Action(EditorAction::SeekFrame(
                view.whole_frame_at(p.x),
            )));
            return;
        }
        if !plot.contains(p) {
            return;
        }
        if ctrl && response.clicked() {
            self.insert_on_curve(p, shapes, out, new_keys);
            return;
        }
        if response.clicked()
            && let Some(h) = self.hit_handle(p)
        {
            // Selects the handle (Shift: toggles it); the keys stay selected, so it stays drawn.
            if shift {
                flip(&mut self.picked_handles, h.id());
            } else {
                self.picked_handles = HashSet::from([h.id()]);
            }
            return;
        }
        let hit = self.hit(p);
        if hit.is_none()
            && response.drag_started()
            && let Some((outer, [f0, f1, v0, v1])) = self.layout.selection_box
        {
            // A side of the selection box: scale about the opposite side.
            let near = |a: f32, b: f32| (a - b).abs() <= 4.0;
            // Off the corners, so a box drag started beside the box is still a box drag.
            let inside_y = p.y > outer.min.y + 4.0 && p.y < outer.max.y - 4.0;
            let inside_x = p.x > outer.min.x + 4.0 && p.x < outer.max.x - 4.0;
            let side = if inside_y && near(p.x, outer.min.x) {
                Some((About::Frame(f1), egui::pos2(view.x_of(f1), p.y)))
            } else if inside_y && near(p.x, outer.max.x) {
                Some((About::Frame(f0), egui::pos2(view.x_of(f0), p.y)))
            } else if inside_x && near(p.y, outer.min.y) {
                Some((About::Shown(v0), egui::pos2(p.x, view.y_of(v0))))
            } else if inside_x && near(p.y, outer.max.y) {
                Some((About::Shown(v1), egui::pos2(p.x, view.y_of(v1))))
            } else {
                None
            };
            if let Some((about, pivot)) = side {
                let snapshot = self.snapshot(shapes, selected, shared);
                self.gesture = Gesture::Scale {
                    about,
                    modal: false,
                    pivot,
                    start: p,
                    typed: String::new(),
                    snapshot,
                };
                return;
            }
        }
        match hit {
            Some(d) => {
                let picked = self.is_picked(shared, d.key, d.index);
                let mut values = self.picked_values(shared);
                if shift {
                    if picked {
                        values.retain(|v| *v != (d.key, d.index));
                    } else {
                        values.push((d.key, d.index));
                    }
                } else if !(picked && response.drag_started()) {
                    values = vec![(d.key, d.index)];
                    self.picked_handles.clear();
                }
                let keys = self.pick(values);
                if response.drag_started() && (!shift || !picked) {
                    let snapshot = self.snapshot(shapes, &keys, &keys.iter().copied().collect());
                    self.gesture = Gesture::Move {
                        start: p,
                        snapshot,
                        last: None,
                    };
                }
                *new_keys = Some(keys);
            }
            None => {
                if response.drag_started() {
                    self.gesture = Gesture::Box { start: p };
                } else if !shift && !selected.is_empty() {
                    self.picked = Picked::default();
                    self.picked_handles.clear();
                    *new_keys = Some(Vec::new());
                }
            }
        }
    }

    fn hit_handle(&self, p: egui::Pos2) -> Option<DrawnHandle> {
        nearest_drawn(&self.layout.handles, |h| h.pos, p)
    }

    /// The handles of the picked keys of one curve whose segment on that side is Bezier: a line
    /// from the key to the handle's end and a small square there.
    #[allow(clippy::too_many_arguments)]
    fn draw_handles(
        &self,
        painter: &egui::Painter,
        view: &GraphView,
        s: &GraphShape,
        c: Component,
        map: Normalise,
        picked: &[u32],
        handles: &mut Vec<DrawnHandle>,
    ) {
        if picked.is_empty() {
            return;
        }
        let gks = s.tracks.graph_keys(c.channel, usize::from(c.index));
        let screen = |(f, v): (f32, f32)| {
            egui::pos2(view.x_of(f64::from(f)), view.y_of(map.show(f64::from(v))))
        };
        for (i, gk) in gks.iter().enumerate() {
            let key = (s.id, c.channel, gk.frame);
            if picked.binary_search(&gk.frame).is_err() {
                continue;
            }
            let left = i > 0 && matches!(gks[i - 1].timing, Timing::Bezier);
            let right = i + 1 < gks.len() && matches!(gk.timing, Timing::Bezier);
            let at = screen(gk.point());
            for (side, shown, end, h) in [
                (Side::Left, left, gk.left_point(), gk.left),
                (Side::Right, right, gk.right_point(), gk.right),
            ] {
                if !shown {
                    continue;
                }
                let pos = screen(end);
                if !pos.is_finite() {
                    continue;
                }
                let picked = self.picked_handles.contains(&(key, c.index, side));
                painter.line_segment(
                    [at, pos],
                    egui::Stroke::new(1.0, SELECTED.gamma_multiply(0.7)),
                );
                // A selected end is larger, white with an outline, as Blender draws it.
                let (size, fill) = if picked {
                    (7.0, egui::Color32::WHITE)
                } else {
                    (5.0, SELECTED)
                };
                let r = egui::Rect::from_center_size(pos, egui::vec2(size, size));
                painter.rect_filled(r, 0.0, fill);
                if picked {
                    painter.rect_stroke(
                        r,
                        0.0,
                        egui::Stroke::new(1.0, egui::Color32::BLACK),
                        egui::StrokeKind::Outside,
                    );
                }
                handles.push(DrawnHandle {
                    key,
                    index: c.index,
                    side,
                    offset: (h.dt, h.dv),
                    pos,
                    picked,
                    kind: h.kind,
                });
            }
        }
    }

    fn hit(&self, p: egui::Pos2) -> Option<DrawnKey> {
        nearest_drawn(&self.layout.keys, |d| d.pos, p)
    }

    fn tree_click(&mut self, p: egui::Pos2, tree_rect: egui::Rect) {
        if p.y < tree_rect.min.y + RULER_HEIGHT {
            if (p.x - (tree_rect.min.x + 60.0)).abs() <= 56.0 {
                self.normalise = !self.normalise;
                self.framed_for = None;
            }
            return;
        }
        let Some(&(id, channel, index, _)) = self
            .layout
            .tree
            .iter()
            .find(|r| (p.y - r.3).abs() <= ROW_HEIGHT / 2.0)
        else {
            return;
        };
        match (channel, index) {
            (None, _) => flip(&mut self.collapsed, id),
            (Some(ch), None) => {
                let [eye, lock] = self.layout.toggles;
                if (p.x - lock).abs() <= 9.0 {
                    flip(&mut self.locked, (id, ch));
                } else if (p.x - eye).abs() <= 9.0 {
                    flip(&mut self.hidden, (id, ch));
                }
            }
            _ => {}
        }
    }

    /// Ctrl+click near a curve: a key on that curve's channel at the frame under the pointer,
    /// holding the curve's value there.
    fn insert_on_curve(
        &mut self,
        p: egui::Pos2,
        shapes: &[GraphShape],
        out: &mut Vec<UiIntent>,
        new_keys: &mut Option<Vec<KeyRef>>,
    ) {
        let view = self.view;
        let at = view.frame_at(p.x);
        let mut best: Option<(f32, usize, Component)> = None;
        for (id, c, map) in &self.layout.maps {
            if self.locked.contains(&(*id, c.channel)) {
                continue;
            }
            let Some(si) = shapes.iter().position(|s| s.id == *id) else {
                continue;
            };
            let Some(v) = channels::sample(&shapes[si].tracks, *c, at as f32) else {
                continue;
            };
            let d = (view.y_of(map.show(f64::from(v))) - p.y).abs();
            if d <= CURVE_PICK && best.is_none_or(|b| d < b.0) {
                best = Some((d, si, *c));
            }
        }
        let Some((_, si, c)) = best else {
            return;
        };
        let frame = whole_frame(at);
        let s = &shapes[si];
        if let Some(change) = edit::insert_key(s.id, &s.tracks, c.channel, frame) {
            out.push(UiIntent::Submit(SubmitCommand::record(
                EditorCommand::SetTracks(vec![change]),
            )));
            *new_keys = Some(self.pick([((s.id, c.channel, frame), c.index)]));
        }
    }

    fn snapshot(
        &self,
        shapes: &[GraphShape],
        keys: &[KeyRef],
        shared: &HashSet<KeyRef>,
    ) -> Snapshot {
        // Keys that exist (an undo may have left the selection naming moved keys) and are not
        // locked.
        let keys: Vec<KeyRef> = keys
            .iter()
            .filter(|k| !self.locked.contains(&(k.0, k.1)))
            .filter(|k| {
                shapes
                    .iter()
                    .any(|s| s.id == k.0 && s.tracks.frames(k.1).binary_search(&k.2).is_ok())
            })
            .copied()
            .collect();
        let ids: HashSet<ShapeId> = keys.iter().map(|k| k.0).collect();
        Snapshot {
            before: shapes
                .iter()
                .filter(|s| ids.contains(&s.id))
                .map(|s| (s.id, TrackSet::clone(&s.tracks)))
                .collect(),
            values: self
                .picked_values(shared)
                .into_iter()
                .filter(|v| keys.contains(&v.0))
                .collect(),
            keys,
            maps: self.layout.maps.clone(),
        }
    }

    /// Changes and key moves of a scale by `factor`.
    fn scaled(
        &self,
        snapshot: &Snapshot,
        about: About,
        factor: f64,
    ) -> (Vec<Change<TrackSet>>, Moves) {
        let shown_pivot = match about {
            About::Frame(pivot) => {
                return edit::scale_time(&snapshot.before, &snapshot.keys, pivot, factor);
            }
            About::Centres => None,
            About::Shown(v) => Some(v),
        };
        let value_of = |id: ShapeId, c: Component, f: u32| {
            let set = &snapshot.before.iter().find(|b| b.0 == id)?.1;
            let mut keys = Vec::new();
            channels::keys_of(set, c, &mut keys);
            keys.iter().find(|k| k.0 == f).map(|k| f64::from(k.1))
        };
        // Each component about the middle of its picked keys' values.
        let mut ranges: HashMap<(ShapeId, Component), (f64, f64)> = HashMap::new();
        for (k, i) in &snapshot.values {
            let c = Component {
                channel: k.1,
                index: *i,
            };
            if let Some(v) = value_of(k.0, c, k.2) {
                let r = ranges.entry((k.0, c)).or_insert((v, v));
                *r = (r.0.min(v), r.1.max(v));
            }
        }
        let centre = |id: ShapeId, c: Component| match shown_pivot {
            // The shown value back in stored units: shown = (v - centre) * scale.
            Some(shown) => {
                let m = map_of(&snapshot.maps, id, c);
                m.centre + shown / m.scale
            }
            None => ranges.get(&(id, c)).map_or(0.0, |r| (r.0 + r.1) / 2.0),
        };
        let changes = edit::scale_values(
            &snapshot.before,
            &snapshot.values,
            factor,
            &value_of,
            &centre,
        );
        (changes, Moves::new())
    }

    /// The shared selection after a gesture moved keys (and the graph's picks with it).
    fn after_moves(&mut self, snapshot: &Snapshot, moves: &Moves) -> Vec<KeyRef> {
        let values = edit::moved_components(&snapshot.values, moves);
        let keys = edit::moved_selection(&snapshot.keys, moves);
        self.picked.values = values.into_iter().collect();
        let mut for_keys = keys.clone();
        for_keys.sort_unstable();
        for_keys.dedup();
        self.picked.for_keys = for_keys.clone();
        for_keys
    }

    /// Escape: the tracks and the selection as the gesture found them.
    fn restore(
        &mut self,
        snapshot: &Snapshot,
        out: &mut Vec<UiIntent>,
        new_keys: &mut Option<Vec<KeyRef>>,
    ) {
        out.extend(self.edit.cancel().map(UiIntent::Submit));
        *new_keys = Some(self.after_moves(snapshot, &Moves::new()));
    }

    /// Frames the curves (or the picked keys) in view.
    fn frame(
        &mut self,
        shapes: &[GraphShape],
        curves: &[(usize, Component, Normalise)],
        only: Option<&[KeyComponent]>,
    ) {
        let mut pts = Vec::new();
        let mut buf = Vec::new();
        for &(si, c, map) in curves {
            let s = &shapes[si];
            channels::keys_of(&s.tracks, c, &mut buf);
            for &(f, v) in &buf {
                if only.is_none_or(|o| o.contains(&((s.id, c.channel, f), c.index))) {
                    pts.push((f64::from(f), map.show(f64::from(v))));
                }
            }
        }
        if let Some(b) = Bounds::of(pts) {
            self.view.frame_bounds(b);
        } else if only.is_none() {
            self.view.frame_bounds(Bounds {
                frames: (0.0, 24.0),
                values: (-1.0, 1.0),
            });
        }
    }

    /// Wheel zoom (time; Ctrl: values) about the pointer, middle-drag pan, the tree's scroll.
    fn navigate(
        &mut self,
        ui: &egui::Ui,
        response: &egui::Response,
        plot: egui::Rect,
        tree_rect: egui::Rect,
    ) {
        let Some(p) = response.hover_pos() else {
            return;
        };
        let (scroll, zoom, ctrl) =
            ui.input(|i| (i.smooth_scroll_delta, i.zoom_delta(), i.modifiers.command));
        if tree_rect.contains(p) {
            if scroll.y != 0.0 {
                let step = (-scroll.y / ROW_HEIGHT).round() as i64;
                self.tree_scroll = (self.tree_scroll as i64 + step).max(0) as usize;
            }
            return;
        }
        let p = p.clamp(plot.min, plot.max);
        if zoom != 1.0 {
            if ctrl {
                self.view.zoom_value(p.y, f64::from(zoom));
            } else {
                self.view.zoom_time(p.x, f64::from(zoom));
            }
        }
        if scroll.y != 0.0 {
            let factor = (f64::from(scroll.y) / 200.0).exp();
            if ctrl {
                self.view.zoom_value(p.y, factor);
            } else {
                self.view.zoom_time(p.x, factor);
            }
        }
        if scroll.x != 0.0 {
            self.view.pan(scroll.x, 0.0);
        }
        if response.dragged_by(egui::PointerButton::Middle) {
            let d = response.drag_delta();
            self.view.pan(d.x, d.y);
        }
    }
}

/// The drawn item nearest `p` within the pick radius.
fn nearest_drawn<T: Copy>(items: &[T], pos: impl Fn(&T) -> egui::Pos2, p: egui::Pos2) -> Option<T> {
    let pts: Vec<(f32, f32)> = items.iter().map(|i| (pos(i).x, pos(i).y)).collect();
    super::graph_view::nearest(&pts, (p.x, p.y), PICK_RADIUS).map(|i| items[i])
}

/// Adds `v` to `set`, or removes it when it was there.
fn flip<T: std::hash::Hash + Eq>(set: &mut HashSet<T>, v: T) {
    if !set.remove(&v) {
        set.insert(v);
    }
}

/// Every shape of a gesture with its tracks set absolutely: a preview (or a restore) sets the
/// whole state, so it never depends on what the previous preview did.
fn full_changes(snapshot: &Snapshot, changes: Vec<Change<TrackSet>>) -> Vec<Change<TrackSet>> {
    snapshot
        .before
        .iter()
        .map(|(id, before)| {
            changes
                .iter()
                .find(|c| c.id == *id)
                .cloned()
                .unwrap_or_else(|| Change {
                    id: *id,
                    before: before.clone(),
                    after: before.clone(),
                })
        })
        .collect()
}

fn map_of(maps: &[(ShapeId, Component, Normalise)], id: ShapeId, c: Component) -> Normalise {
    maps.iter()
        .find(|(i, cc, _)| *i == id && *cc == c)
        .map_or(Normalise::IDENTITY, |m| m.2)
}

/// The factor of a scale: time by the signed horizontal distance from the pivot, values about
/// their centres by the distance from the selection's centre, values about a side by the signed
/// vertical distance, each over that distance at the start.
fn scale_factor(about: About, pivot: egui::Pos2, start: egui::Pos2, p: egui::Pos2) -> f64 {
    let (now, then) = match about {
        About::Frame(_) => (f64::from(p.x - pivot.x), f64::from(start.x - pivot.x)),
        About::Centres => (
            f64::from(p.distance(pivot)),
            f64::from(start.distance(pivot)),
        ),
        About::Shown(_) => (f64::from(p.y - pivot.y), f64::from(start.y - pivot.y)),
    };
    if then.abs() < 1.0 {
        return 1.0;
    }
    (now / then).max(0.0)
}

fn format_value(v: f64, step: f64) -> String {
    let decimals = (-step.log10()).ceil().clamp(0.0, 6.0) as usize;
    format!("{v:.decimals$}")
}

/// The icons of a channel row.
#[derive(Clone, Copy)]
enum Icon {
    Eye,
    Lock,
}

/// A channel's visibility or lock toggle, drawn as shapes (bright when on).
fn toggle(painter: &egui::Painter, visuals: &egui::Visuals, x: f32, y: f32, on: bool, icon: Icon) {
    let colour = if on {
        visuals.strong_text_color()
    } else {
        visuals.weak_text_color().gamma_multiply(0.5)
    };
    let stroke = egui::Stroke::new(1.2, colour);
    let c = egui::pos2(x, y);
    match icon {
        Icon::Eye => {
            // An eye: a lens of two arcs and a pupil.
            let arc = |sign: f32| -> Vec<egui::Pos2> {
                (0..=8)
                    .map(|i| {
                        let t = i as f32 / 8.0;
                        let px = -5.0 + 10.0 * t;
                        c + egui::vec2(px, sign * 3.5 * (1.0 - (px / 5.0).powi(2)))
                    })
                    .collect()
            };
            painter.add(egui::Shape::line(arc(1.0), stroke));
            painter.add(egui::Shape::line(arc(-1.0), stroke));
            if on {
                painter.circle_filled(c, 1.8, colour);
            }
        }
        Icon::Lock => {
            // A padlock: a body and a shackle (open when unlocked).
            let body = egui::Rect::from_center_size(c + egui::vec2(0.0, 1.5), egui::vec2(8.0, 6.0));
            if on {
                painter.rect_filled(body, 1.0, colour);
            } else {
                painter.rect_stroke(body, 1.0, stroke, egui::StrokeKind::Middle);
            }
            let lift = if on { 0.0 } else { 2.0 };
            let top = body.min.y - 3.5 - lift;
            painter.add(egui::Shape::line(
                vec![
                    egui::pos2(body.min.x + 1.5, body.min.y - if on { 0.0 } else { lift }),
                    egui::pos2(body.min.x + 1.5, top),
                    egui::pos2(body.max.x - 1.5, top),
                    egui::pos2(body.max.x - 1.5, body.min.y),
                ],
                stroke,
            ));
        }
    }
}
