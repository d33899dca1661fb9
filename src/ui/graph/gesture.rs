//! The graph's gestures: a press picks or starts a drag (keys, handles, a box, the tree), drags
//! preview through the panel's edit session and record one `SetTracks` on release, S scales.

use std::collections::HashSet;

use bevy_egui::egui;

use super::*;

/// The gesture under way.
#[derive(Clone, Debug, Default)]
pub(super) enum Gesture {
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
pub(super) enum About {
    /// Time, about this frame (the playhead, or the box's opposite side).
    Frame(f64),
    /// Values, each component about the middle of its picked keys' values.
    Centres,
    /// Values, about this shown value (the box's opposite side).
    Shown(f64),
}

/// What a gesture started from: the tracks, the selection, and the shown-value maps.
#[derive(Clone, Debug)]
pub(super) struct Snapshot {
    pub(super) before: Vec<(ShapeId, TrackSet)>,
    pub(super) keys: Vec<KeyRef>,
    pub(super) values: Vec<KeyComponent>,
    pub(super) maps: Vec<(ShapeId, Component, Normalise)>,
}

/// Which components of the selected keys are picked. The shared selection names keys (shape,
/// channel, frame); the graph also remembers which of a key's numbers were clicked, as long as
/// the shared selection is still the one it made.
#[derive(Clone, Debug, Default)]
pub(super) struct Picked {
    pub(super) for_keys: Vec<KeyRef>,
    pub(super) values: HashSet<KeyComponent>,
}

/// The picked keys of one frame by curve, as sorted frames: asked per curve and per key while
/// drawing, where a lookup in the shared selection per key would cost a hash per key drawn.
pub(super) struct Picks {
    /// The graph's own component picks are the selection (else every component of a shared key).
    pub(super) by_component: bool,
    pub(super) frames: HashMap<(ShapeId, Channel, Option<u8>), Vec<u32>>,
}

impl Picks {
    pub(super) fn frames(&self, id: ShapeId, channel: Channel, index: u8) -> &[u32] {
        let key = (id, channel, self.by_component.then_some(index));
        self.frames.get(&key).map_or(&[], Vec::as_slice)
    }

    pub(super) fn contains(&self, key: KeyRef, index: u8) -> bool {
        self.frames(key.0, key.1, index)
            .binary_search(&key.2)
            .is_ok()
    }
}

impl GraphPanel {
    /// Runs the gesture under way (or starts one) for this frame's pointer and keys.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn run_gesture(
        &mut self,
        ui: &mut egui::Ui,
        response: &egui::Response,
        painter: &egui::Painter,
        visuals: &egui::Visuals,
        view: GraphView,
        plot: egui::Rect,
        tree_rect: egui::Rect,
        shapes: &[GraphShape],
        selected: &[KeyRef],
        shared: &HashSet<KeyRef>,
        keys: &GraphKeys,
        out: &mut Vec<UiIntent>,
        new_keys: &mut Option<Vec<KeyRef>>,
    ) {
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
                    self.restore(&snapshot, out, new_keys);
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
                    *new_keys = Some(self.after_moves(&snapshot, &moves));
                    self.gesture = if any_down {
                        Gesture::Ignore
                    } else {
                        Gesture::Idle
                    };
                } else {
                    out.push(UiIntent::Submit(self.edit.preview(
                        EditorCommand::SetTracks(full_changes(&snapshot, changes)),
                    )));
                    *new_keys = Some(self.after_moves(&snapshot, &moves));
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
                    self.restore(&snapshot, out, new_keys);
                    self.gesture = Gesture::Ignore;
                } else if response.drag_stopped() || !any_down {
                    self.edit.close();
                    if !changes.is_empty() {
                        out.push(UiIntent::Submit(
                            self.edit.commit(EditorCommand::SetTracks(changes)),
                        ));
                    }
                    *new_keys = Some(self.after_moves(&snapshot, &moves));
                } else {
                    if last != Some((dframe, dpx)) {
                        out.push(UiIntent::Submit(self.edit.preview(
                            EditorCommand::SetTracks(full_changes(&snapshot, changes)),
                        )));
                        *new_keys = Some(self.after_moves(&snapshot, &moves));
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
                    self.restore(&snapshot, out, new_keys);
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
                        self.picked_values(shared)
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
                    *new_keys = Some(self.pick(next));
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
                            snapshot: self.snapshot(shapes, selected, shared),
                            last: None,
                        };
                    } else {
                        self.press(
                            p, shapes, selected, shared, response, shift, ctrl, plot, tree_rect,
                            out, new_keys,
                        );
                    }
                }
            }
        }
    }

    /// A press (or the start of a drag) on the panel when no gesture is under way.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn press(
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

    /// Ctrl+click near a curve: a key on that curve's channel at the frame under the pointer,
    /// holding the curve's value there.
    pub(super) fn insert_on_curve(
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

    pub(super) fn snapshot(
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
    pub(super) fn scaled(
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
    pub(super) fn after_moves(&mut self, snapshot: &Snapshot, moves: &Moves) -> Vec<KeyRef> {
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
    pub(super) fn restore(
        &mut self,
        snapshot: &Snapshot,
        out: &mut Vec<UiIntent>,
        new_keys: &mut Option<Vec<KeyRef>>,
    ) {
        out.extend(self.edit.cancel().map(UiIntent::Submit));
        *new_keys = Some(self.after_moves(snapshot, &Moves::new()));
    }
}

/// Every shape of a gesture with its tracks set absolutely: a preview (or a restore) sets the
/// whole state, so it never depends on what the previous preview did.
pub(super) fn full_changes(
    snapshot: &Snapshot,
    changes: Vec<Change<TrackSet>>,
) -> Vec<Change<TrackSet>> {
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

pub(super) fn map_of(
    maps: &[(ShapeId, Component, Normalise)],
    id: ShapeId,
    c: Component,
) -> Normalise {
    maps.iter()
        .find(|(i, cc, _)| *i == id && *cc == c)
        .map_or(Normalise::IDENTITY, |m| m.2)
}

/// The factor of a scale: time by the signed horizontal distance from the pivot, values about
/// their centres by the distance from the selection's centre, values about a side by the signed
/// vertical distance, each over that distance at the start.
pub(super) fn scale_factor(
    about: About,
    pivot: egui::Pos2,
    start: egui::Pos2,
    p: egui::Pos2,
) -> f64 {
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
