//! The tool box: one file per tool, each a small state machine fed with [`PointerEvent`]s in world
//! space. Tools never change the document themselves; they submit commands.
//!
//! [`PointerEvent`]: crate::input::PointerEvent

pub mod draw;
pub mod fill;
pub mod frame;
pub mod select;
pub mod vertex;

use bevy::prelude::*;
use inbetween_shapes::{Shape, ShapeId};

use frame::{FrameShape, affine_of};

/// Handle hit radius in screen pixels.
pub const HANDLE_RADIUS_PX: f32 = 7.0;
/// Distance of the rotate handle above the frame, in screen pixels.
pub const ROTATE_OFFSET_PX: f32 = 28.0;
/// A press becomes a drag once the pointer has moved this far, in screen pixels.
pub const DRAG_THRESHOLD_PX: f32 = 3.0;

/// The tools in the tool box.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Tool {
    /// Select, move, scale, rotate, move the pivot.
    #[default]
    Select,
    /// Draw rectangles (quads).
    Rectangle,
    /// Draw ellipses.
    Ellipse,
    /// Drag a quad's vertices.
    Vertex,
    /// Click a shape to give it the current fill colour.
    Fill,
}

impl Tool {
    /// Every tool, in tool-box order.
    pub const ALL: [Tool; 5] = [
        Tool::Select,
        Tool::Rectangle,
        Tool::Ellipse,
        Tool::Vertex,
        Tool::Fill,
    ];

    /// The name shown in tooltips.
    pub fn name(self) -> &'static str {
        match self {
            Tool::Select => "Select and transform",
            Tool::Rectangle => "Rectangle",
            Tool::Ellipse => "Ellipse",
            Tool::Vertex => "Edit vertices",
            Tool::Fill => "Fill colour",
        }
    }
}

/// The active tool.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ActiveTool(pub Tool);

/// A run condition: the given tool is active.
pub fn tool_active(tool: Tool) -> impl Fn(Res<ActiveTool>) -> bool + Clone {
    move |active: Res<ActiveTool>| active.0 == tool
}

/// Settings shared by the tools.
#[derive(Resource, Clone, Debug)]
pub struct ToolSettings {
    /// Fill of newly drawn shapes and of the fill tool.
    pub fill: Color,
}

impl Default for ToolSettings {
    fn default() -> Self {
        Self {
            fill: Color::srgb(0.25, 0.55, 0.9),
        }
    }
}

/// The shapes on the canvas, as tools read them.
pub type ShapeQuery<'w, 's> = Query<'w, 's, (&'static ShapeId, &'static Shape, &'static Transform)>;

/// The topmost shape (highest z) whose exact geometry contains world point `p`.
///
/// Shapes are hit-tested in their local space through the inverse of their transform (shapes
/// without a parent: their transform is their world placement).
pub fn topmost_at(shapes: &ShapeQuery, p: Vec2) -> Option<ShapeId> {
    shapes
        .iter()
        .filter(|(_, shape, t)| {
            let a = affine_of(t);
            a.matrix2.determinant().abs() > f32::EPSILON
                && shape.contains(a.inverse().transform_point2(p))
        })
        .max_by(|a, b| a.2.translation.z.total_cmp(&b.2.translation.z))
        .map(|(id, _, _)| *id)
}

/// The selected shapes as the transform maths sees them, in selection order.
pub fn frame_shapes(shapes: &ShapeQuery, selection: &[ShapeId]) -> Vec<FrameShape> {
    selection
        .iter()
        .filter_map(|id| {
            shapes
                .iter()
                .find(|(sid, _, _)| *sid == id)
                .map(|(id, shape, t)| FrameShape {
                    id: *id,
                    transform: *t,
                    shape: shape.clone(),
                })
        })
        .collect()
}
