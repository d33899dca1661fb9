//! The channel tree's clicks (expand, show, lock) and its toggle icons.

use std::collections::HashSet;

use bevy_egui::egui;

use super::*;

impl GraphPanel {
    pub(super) fn tree_click(&mut self, p: egui::Pos2, tree_rect: egui::Rect) {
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
}

/// Adds `v` to `set`, or removes it when it was there.
pub(super) fn flip<T: std::hash::Hash + Eq>(set: &mut HashSet<T>, v: T) {
    if !set.remove(&v) {
        set.insert(v);
    }
}

/// The icons of a channel row.
#[derive(Clone, Copy)]
pub(super) enum Icon {
    Eye,
    Lock,
}

/// A channel's visibility or lock toggle, drawn as shapes (bright when on).
pub(super) fn toggle(
    painter: &egui::Painter,
    visuals: &egui::Visuals,
    x: f32,
    y: f32,
    on: bool,
    icon: Icon,
) {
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
