//! Hit tests of the drawn keys and handles, and the handles' drawing.

use super::*;

impl GraphPanel {
    pub(super) fn hit_handle(&self, p: egui::Pos2) -> Option<DrawnHandle> {
        nearest_drawn(&self.layout.handles, |h| h.pos, p)
    }

    /// The handles of the picked keys of one curve whose segment on that side is Bezier: a line
    /// from the key to the handle's end and a small square there.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn draw_handles(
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

    pub(super) fn hit(&self, p: egui::Pos2) -> Option<DrawnKey> {
        nearest_drawn(&self.layout.keys, |d| d.pos, p)
    }
}

/// The drawn item nearest `p` within the pick radius.
pub(super) fn nearest_drawn<T: Copy>(
    items: &[T],
    pos: impl Fn(&T) -> egui::Pos2,
    p: egui::Pos2,
) -> Option<T> {
    let pts: Vec<(f32, f32)> = items.iter().map(|i| (pos(i).x, pos(i).y)).collect();
    crate::ui::graph_view::nearest(&pts, (p.x, p.y), PICK_RADIUS).map(|i| items[i])
}
