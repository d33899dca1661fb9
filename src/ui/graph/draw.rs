//! The graph's drawing: the channel tree, the value axis and frame ruler, the curves with their
//! keys and the selection box.

use std::collections::HashSet;

use bevy_egui::egui;

use super::*;

impl GraphPanel {
    /// The channel tree: shape > channel > component rows with their toggles.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn draw_tree(
        &mut self,
        ui: &egui::Ui,
        painter: &egui::Painter,
        area: egui::Rect,
        tree_rect: egui::Rect,
        shapes: &[GraphShape],
        visuals: &egui::Visuals,
    ) {
        // The tree.
        let mut tree = Vec::new();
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
                toggle(&tree_painter, visuals, eye_x, cy, shown, Icon::Eye);
                toggle(&tree_painter, visuals, lock_x, cy, locked, Icon::Lock);
            }
            y += ROW_HEIGHT;
        }
        self.layout.tree = tree;
    }

    /// The value axis with its grid and the frame ruler; returns the plot's painter.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn draw_axes(
        &self,
        ui: &egui::Ui,
        painter: &egui::Painter,
        tree_rect: egui::Rect,
        plot: egui::Rect,
        ruler: egui::Rect,
        view: GraphView,
        visuals: &egui::Visuals,
    ) -> egui::Painter {
        // The value axis and its grid.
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
            crate::ui::timeline::ruler_tick(&ruler_painter, ruler, x, label, visuals);
            if tall {
                plot_painter.line_segment(
                    [egui::pos2(x, plot.min.y), egui::pos2(x, plot.max.y)],
                    egui::Stroke::new(1.0, visuals.faint_bg_color),
                );
            }
            f += tick;
            n += 1;
        }

        plot_painter
    }

    /// The curves, their keys, the picked keys' handles and the selection box; fills the layout.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn draw_curves(
        &mut self,
        ui: &egui::Ui,
        plot_painter: &egui::Painter,
        shapes: &[GraphShape],
        curves: &[(usize, Component, Normalise)],
        shared: &HashSet<KeyRef>,
        view: GraphView,
        ruler: egui::Rect,
    ) {
        // Curves and their keys, kept from the last frame where nothing they depend on changed.
        self.curves.keep_unchanged(shapes);
        let tessellation = Tessellation::of(ui.ctx());
        let picks = self.picks(shared);
        let mut drawn = Vec::new();
        let mut handles = Vec::new();
        let mut maps = Vec::new();
        let mut picked_pts = Vec::new();
        let mut order = Vec::with_capacity(curves.len());
        let mut on_top = Vec::new();
        for &(si, c, map) in curves {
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
                self.draw_handles(plot_painter, &view, s, c, map, picked, &mut handles);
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
    }
}
