//! The tool box: one file per tool, each a small state machine fed with [`PointerEvent`]s in world
//! space. Tools never change the document themselves; they submit commands.
//!
//! A tool's state is a resource implementing [`ToolState`] (how to abandon its drag), and the tool
//! is registered by one call, [`AddTool::add_tool`], with the system that runs it and the one
//! that draws its overlay; Escape, undo
//! and opening a document cancel every registered tool through `edit_session::cancel_all` without naming any.
//!
//! [`PointerEvent`]: crate::input::PointerEvent

pub mod bones;
pub mod draw;
pub mod fill;
pub mod frame;
pub mod ik_handle;
pub mod joint;
pub mod overlay;
pub mod path_edit;
pub mod prefs;
pub mod select;
pub mod vertex;

use bevy::math::Affine2;
use bevy::prelude::*;
use inbetween_shapes::{Shape, ShapeId};

use frame::{FrameShape, affine_of};

pub use crate::view::HANDLE_RADIUS_PX;
/// Distance of the rotate handle above the frame, in screen pixels.
pub const ROTATE_OFFSET_PX: f32 = 28.0;
/// A press becomes a drag once the pointer has moved this far, in screen pixels.
pub const DRAG_THRESHOLD_PX: f32 = 3.0;

pub use crate::actions::Tool;

/// The active tool.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ActiveTool(pub Tool);

/// The state machine of a tool, kept as a resource.
pub trait ToolState:
    Resource + Component<Mutability = bevy::ecs::component::Mutable> + Default
{
    /// Abandons the drag in progress (Escape, undo, another document): pushes the previews that
    /// put the document back as it was before the drag. True when there was a drag.
    fn cancel(&mut self, restore: &mut Vec<crate::history::SubmitCommand>) -> bool;
}

fn cancel_state<S: ToolState>(
    world: &mut World,
    restore: &mut Vec<crate::history::SubmitCommand>,
) -> bool {
    world
        .get_resource_mut::<S>()
        .is_some_and(|mut s| s.cancel(restore))
}

/// A system, as `add_tool` takes them.
pub trait ToolSystem<M>:
    bevy::ecs::schedule::IntoScheduleConfigs<bevy::ecs::system::ScheduleSystem, M>
{
}

impl<M, T> ToolSystem<M> for T where
    T: bevy::ecs::schedule::IntoScheduleConfigs<bevy::ecs::system::ScheduleSystem, M>
{
}

/// Registers a tool on the editor's `App`.
pub trait AddTool {
    /// Adds tool state `S` (initialised, cancelled with the others), the system that turns
    /// pointer events into commands (in `EditorSystems::Tools`) and the one that draws its
    /// overlay (in `EditorSystems::Gizmos`; `tools::overlay::no_overlay` for none).
    fn add_tool<S: ToolState, M1, M2>(
        &mut self,
        run: impl ToolSystem<M1>,
        overlay: impl ToolSystem<M2>,
    ) -> &mut Self;
}

impl AddTool for App {
    fn add_tool<S: ToolState, M1, M2>(
        &mut self,
        run: impl ToolSystem<M1>,
        overlay: impl ToolSystem<M2>,
    ) -> &mut Self {
        self.init_resource::<S>()
            .init_resource::<crate::edit_session::GestureRegistry>();
        self.world_mut()
            .resource_mut::<crate::edit_session::GestureRegistry>()
            .register(cancel_state::<S>);
        self.add_systems(Update, run.in_set(crate::EditorSystems::Tools))
            .add_systems(PostUpdate, overlay.in_set(crate::EditorSystems::Gizmos))
    }
}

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

pub use crate::document::MAX_DEPTH;

/// The shapes on the canvas, as tools read them: entity, id, geometry, local transform and parent.
///
/// A shape's `Transform` is relative to its parent (Bevy's hierarchy); use [`world_affine`] for
/// where it is. `GlobalTransform` is not read, since it is stale until propagation in `PostUpdate`.
pub type ShapeQuery<'w, 's> = Query<
    'w,
    's,
    (
        Entity,
        &'static ShapeId,
        &'static Shape,
        &'static Transform,
        Option<&'static ChildOf>,
    ),
>;

/// The world affine of a shape's parent, composed from the local transforms up the hierarchy
/// (`IDENTITY` for a top-level shape). Exactly Bevy's transform propagation restricted to 2D
/// (rotations about z): `W = L_root * ... * L_parent`.
pub fn parent_affine(shapes: &ShapeQuery, entity: Entity) -> Affine2 {
    let mut world = Affine2::IDENTITY;
    let mut current = shapes
        .get(entity)
        .ok()
        .and_then(|(.., c)| c.map(ChildOf::parent));
    for _ in 0..MAX_DEPTH {
        let Some(e) = current else { break };
        let Ok((_, _, _, t, parent)) = shapes.get(e) else {
            break;
        };
        world = affine_of(t) * world;
        current = parent.map(ChildOf::parent);
    }
    world
}

/// The world affine of a shape: its parent's world affine times its own local transform.
pub fn world_affine(shapes: &ShapeQuery, entity: Entity) -> Affine2 {
    match shapes.get(entity) {
        Ok((_, _, _, t, None)) => affine_of(t),
        Ok((_, _, _, t, Some(_))) => parent_affine(shapes, entity) * affine_of(t),
        Err(_) => Affine2::IDENTITY,
    }
}

/// The world z (stacking order) of a shape: the sum of the local z up the hierarchy.
pub fn world_z(shapes: &ShapeQuery, entity: Entity) -> f32 {
    let mut z = 0.0;
    let mut current = Some(entity);
    for _ in 0..MAX_DEPTH {
        let Some(e) = current else { break };
        let Ok((_, _, _, t, parent)) = shapes.get(e) else {
            break;
        };
        z += t.translation.z;
        current = parent.map(ChildOf::parent);
    }
    z
}

/// The entity of a shape id.
pub fn entity_of(shapes: &ShapeQuery, id: ShapeId) -> Option<Entity> {
    shapes
        .iter()
        .find(|(_, sid, ..)| **sid == id)
        .map(|(e, ..)| e)
}

/// The ancestors of a shape, nearest first (its parent, the parent's parent, ...).
pub fn ancestors(shapes: &ShapeQuery, entity: Entity) -> Vec<Entity> {
    let mut out = Vec::new();
    let mut current = shapes
        .get(entity)
        .ok()
        .and_then(|(.., c)| c.map(ChildOf::parent));
    while let Some(e) = current {
        if out.len() >= MAX_DEPTH || out.contains(&e) {
            break;
        }
        out.push(e);
        current = shapes
            .get(e)
            .ok()
            .and_then(|(.., c)| c.map(ChildOf::parent));
    }
    out
}

/// The topmost shape (highest world z) whose exact geometry contains world point `p`.
///
/// Shapes are hit-tested in their local space through the inverse of their world affine, composed
/// through their parents.
pub fn topmost_at(shapes: &ShapeQuery, p: Vec2) -> Option<ShapeId> {
    shapes
        .iter()
        .filter_map(|(e, id, shape, ..)| {
            let a = world_affine(shapes, e);
            (a.matrix2.determinant().abs() > f32::EPSILON
                && shape.contains(a.inverse().transform_point2(p)))
            .then(|| (*id, world_z(shapes, e)))
        })
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(id, _)| id)
}

/// One shape as the transform maths sees it.
pub fn frame_shape(shapes: &ShapeQuery, entity: Entity) -> Option<FrameShape> {
    let (e, id, shape, t, _) = shapes.get(entity).ok()?;
    Some(FrameShape {
        id: *id,
        transform: *t,
        shape: shape.clone(),
        parent: parent_affine(shapes, e),
    })
}

/// The selected shapes as the transform maths sees them, in selection order.
pub fn frame_shapes(shapes: &ShapeQuery, selection: &[ShapeId]) -> Vec<FrameShape> {
    let entities = entities_of(shapes, selection);
    selection
        .iter()
        .filter_map(|id| frame_shape(shapes, *entities.get(id)?))
        .collect()
}

/// The entities of `ids`, in one pass over the shapes (not a search per id).
fn entities_of(shapes: &ShapeQuery, ids: &[ShapeId]) -> std::collections::HashMap<ShapeId, Entity> {
    if ids.len() == 1 {
        return entity_of(shapes, ids[0])
            .map(|e| (ids[0], e))
            .into_iter()
            .collect();
    }
    let wanted: std::collections::HashSet<ShapeId> = ids.iter().copied().collect();
    shapes
        .iter()
        .filter(|(_, id, ..)| wanted.contains(id))
        .map(|(e, id, ..)| (*id, e))
        .collect()
}

/// The selected shapes that a transform moves: those without a selected ancestor (a child moves
/// with its parent, so moving both would move it twice).
pub fn transform_roots(shapes: &ShapeQuery, selection: &[ShapeId]) -> Vec<FrameShape> {
    let entities = entities_of(shapes, selection);
    let selected: Vec<Entity> = selection
        .iter()
        .filter_map(|id| entities.get(id).copied())
        .collect();
    let set: std::collections::HashSet<Entity> = selected.iter().copied().collect();
    selected
        .iter()
        .filter(|e| !ancestors(shapes, **e).iter().any(|a| set.contains(a)))
        .filter_map(|e| frame_shape(shapes, *e))
        .collect()
}
