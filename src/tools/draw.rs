//! Rectangle and ellipse tools: press, drag, release draws a shape with the dragged corners.
//! Shift keeps it square or round; a drag smaller than a pixel creates nothing.

use bevy::prelude::*;
use inbetween_shapes::Shape;

use super::{ActiveTool, Tool, ToolSettings};
use crate::document::{MAX_COORDINATE, ShapeData, ShapeIndex, sanitize};
use crate::history::{EditorCommand, SubmitCommand};
use crate::input::{PointerEvent, PointerKind};
use crate::selection::Selection;
use crate::view::CanvasView;

/// State of the drawing tools.
#[derive(Resource, Default, Debug, Clone, PartialEq)]
pub enum DrawTool {
    /// Waiting for a press.
    #[default]
    Ready,
    /// Dragging out a shape from `start` to `current` (world).
    Drawing {
        /// Where the press was.
        start: Vec2,
        /// Where the pointer is, with Shift applied.
        current: Vec2,
    },
}

impl super::ToolState for DrawTool {
    /// A shape being dragged out is only previewed by the overlay: dropping it is the cancel.
    fn cancel(&mut self, _restore: &mut Vec<SubmitCommand>) -> bool {
        std::mem::take(self) != DrawTool::Ready
    }
}

/// The corner opposite `start`, squared up when `square` is set (the larger side wins).
pub fn constrained_corner(start: Vec2, p: Vec2, square: bool) -> Vec2 {
    if !square {
        return p;
    }
    let d = p - start;
    let side = d.x.abs().max(d.y.abs());
    let sign = |v: f32| if v < 0.0 { -1.0 } else { 1.0 };
    start + Vec2::new(side * sign(d.x), side * sign(d.y))
}

/// Runs the rectangle and ellipse tools.
pub fn run_draw_tool(
    mut state: ResMut<DrawTool>,
    mut events: MessageReader<PointerEvent>,
    active: Res<ActiveTool>,
    settings: Res<ToolSettings>,
    view: Res<CanvasView>,
    mut index: ResMut<ShapeIndex>,
    // World z: a child's stacking adds to its parent's, and a new shape goes above all of them.
    layers: Query<&GlobalTransform, With<inbetween_shapes::ShapeId>>,
    mut selection: ResMut<Selection>,
    mut submit: MessageWriter<SubmitCommand>,
) {
    if !matches!(active.0, Tool::Rectangle | Tool::Ellipse) {
        events.clear();
        return;
    }
    for event in events.read() {
        let p = event
            .world
            .clamp(Vec2::splat(-MAX_COORDINATE), Vec2::splat(MAX_COORDINATE));
        match (event.kind, state.clone()) {
            (PointerKind::Press, _) => {
                *state = DrawTool::Drawing {
                    start: p,
                    current: p,
                }
            }
            (PointerKind::Move, DrawTool::Drawing { start, .. }) => {
                *state = DrawTool::Drawing {
                    start,
                    current: constrained_corner(start, p, event.modifiers.shift),
                };
            }
            (PointerKind::Release, DrawTool::Drawing { start, .. }) => {
                *state = DrawTool::Ready;
                let end = constrained_corner(start, p, event.modifiers.shift);
                let size = (end - start).abs();
                // Less than a screen pixel either way is a click, not a shape.
                if size.min_element() * view.zoom < 1.0 || !size.is_finite() {
                    continue;
                }
                let center = (start + end) * 0.5;
                let z = layers.iter().map(|t| t.translation().z).fold(0.0, f32::max) + 1.0;
                let id = index.allocate();
                let (shape, kind) = match active.0 {
                    Tool::Ellipse => (Shape::ellipse(size), "Ellipse"),
                    _ => (Shape::rectangle(size), "Rectangle"),
                };
                let data = ShapeData {
                    id,
                    name: format!("{kind} {}", id.0),
                    transform: Transform::from_xyz(
                        sanitize(center.x, 0.0, MAX_COORDINATE),
                        sanitize(center.y, 0.0, MAX_COORDINATE),
                        z,
                    ),
                    shape,
                    fill: settings.fill,
                };
                selection.set_single(id);
                submit.write(SubmitCommand::record(EditorCommand::CreateShape(
                    data.to_record(),
                )));
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shift_squares_towards_the_pointer() {
        let c = constrained_corner(Vec2::ZERO, Vec2::new(-30.0, 10.0), true);
        assert_eq!(c, Vec2::new(-30.0, 30.0));
        assert_eq!(
            constrained_corner(Vec2::ZERO, Vec2::new(3.0, 4.0), false),
            Vec2::new(3.0, 4.0)
        );
    }
}
