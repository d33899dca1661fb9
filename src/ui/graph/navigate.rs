//! Framing the curves (Home, F) and navigating the view (middle-drag pans, the wheel zooms).

use super::*;

impl GraphPanel {
    /// Frames the curves (or the picked keys) in view.
    pub(super) fn frame(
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
    pub(super) fn navigate(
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
