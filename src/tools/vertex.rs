//! Vertex tool: drag any of a quad's four vertices; only that vertex moves. A click on a shape
//! selects it; vertex handles show on the selected quad.

use bevy::prelude::*;
use inbetween_shapes::{Shape, ShapeId};

use super::{ActiveTool, HANDLE_RADIUS_PX, ShapeQuery, Tool, entity_of, topmost_at, world_affine};
use crate::edit_session::EditSession;
use crate::history::{Change, EditorCommand, SubmitCommand};
use crate::input::{PointerEvent, PointerKind};
use crate::selection::Selection;
use crate::view::CanvasView;

/// State of the vertex tool.
#[derive(Resource, Default, Debug, Clone, PartialEq)]
pub enum VertexTool {
    /// Waiting for a press.
    #[default]
    Ready,
    /// Dragging vertex `index` of shape `id`.
    Dragging {
        /// The shape.
        id: ShapeId,
        /// Which vertex.
        index: usize,
        /// The geometry before the drag.
        original: Shape,
        /// The inverse of the shape's world affine (through its parents), world to local.
        to_local: bevy::math::Affine2,
        /// The last previewed geometry.
        current: Shape,
        /// The drag's preview.
        edit: EditSession,
    },
}

/// The world positions of a quad's vertices, or nothing for other shapes; `world` is the shape's
/// world affine.
pub fn vertex_handles(shape: &Shape, world: &bevy::math::Affine2) -> Vec<Vec2> {
    match shape {
        Shape::Quad { vertices } => vertices
            .iter()
            .map(|v| world.transform_point2(*v))
            .collect(),
        Shape::Ellipse { .. } => Vec::new(),
    }
}

fn with_vertex(shape: &Shape, index: usize, local: Vec2) -> Shape {
    match shape {
        Shape::Quad { vertices } => {
            let mut vertices = *vertices;
            if let Some(v) = vertices.get_mut(index) {
                *v = local;
            }
            Shape::Quad { vertices }
        }
        other => other.clone(),
    }
}

fn change(id: ShapeId, before: Shape, after: Shape) -> EditorCommand {
    EditorCommand::SetShapes(vec![Change { id, before, after }])
}

/// Runs the vertex tool.
pub fn run_vertex_tool(
    mut state: ResMut<VertexTool>,
    mut events: MessageReader<PointerEvent>,
    shapes: ShapeQuery,
    view: Res<CanvasView>,
    mut selection: ResMut<Selection>,
    active: Res<ActiveTool>,
    mut submit: MessageWriter<SubmitCommand>,
) {
    if active.0 != Tool::Vertex {
        events.clear();
        return;
    }
    let radius = HANDLE_RADIUS_PX * view.pixel();
    for event in events.read() {
        let p = event.world;
        match (event.kind, std::mem::take(&mut *state)) {
            (PointerKind::Press, _) => {
                let grabbed = selection.iter().find_map(|id| {
                    let entity = entity_of(&shapes, *id)?;
                    let (_, _, shape, _, _) = shapes.get(entity).ok()?;
                    let a = world_affine(&shapes, entity);
                    let index = vertex_handles(shape, &a)
                        .iter()
                        .position(|v| v.distance(p) <= radius)?;
                    (a.matrix2.determinant().abs() > f32::EPSILON).then(|| VertexTool::Dragging {
                        id: *id,
                        index,
                        original: shape.clone(),
                        to_local: a.inverse(),
                        current: shape.clone(),
                        edit: EditSession::default(),
                    })
                });
                match grabbed {
                    Some(drag) => *state = drag,
                    None => match topmost_at(&shapes, p) {
                        Some(id) => selection.set_single(id),
                        None => selection.clear(),
                    },
                }
            }
            (
                PointerKind::Move,
                VertexTool::Dragging {
                    id,
                    index,
                    original,
                    to_local,
                    mut edit,
                    ..
                },
            ) => {
                let local = to_local.transform_point2(p);
                let current = with_vertex(&original, index, local);
                submit.write(edit.preview(change(id, original.clone(), current.clone())));
                *state = VertexTool::Dragging {
                    id,
                    index,
                    original,
                    to_local,
                    current,
                    edit,
                };
            }
            (
                PointerKind::Release,
                VertexTool::Dragging {
                    id,
                    original,
                    current,
                    mut edit,
                    ..
                },
            ) => {
                if current != original {
                    submit.write(edit.commit(change(id, original, current)));
                }
            }
            (_, other) => *state = other,
        }
    }
}

impl super::ToolState for VertexTool {
    fn cancel(&mut self, restore: &mut Vec<SubmitCommand>) -> bool {
        cancel(self, restore)
    }
}

/// Escape: puts the dragged vertex back. Returns true if a drag was in progress.
pub fn cancel(state: &mut VertexTool, submit: &mut Vec<SubmitCommand>) -> bool {
    match std::mem::take(state) {
        VertexTool::Dragging { mut edit, .. } => {
            edit.cancel_into(submit);
            true
        }
        VertexTool::Ready => false,
    }
}
