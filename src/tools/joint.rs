//! Joint tool: click a parent shape, then a child shape, to link them through Bevy's `ChildOf`
//! with a revolute joint at the child's pivot; Alt-click a child to unlink it. Both keep the
//! child's world pose: linking sets its local transform to `parent_world^-1 * child_world`,
//! unlinking sets it back to `child_world`.
//!
//! The tool only builds commands; a self-link or a link that would make a cycle is refused by the
//! command's validation, which leaves the reason in `History::last_error` (the status line).

use bevy::math::Affine2;
use bevy::prelude::*;
use inbetween_ik::Joint;
use inbetween_shapes::ShapeId;

use super::{ActiveTool, ShapeQuery, Tool, entity_of, topmost_at, world_affine, world_z};
use crate::actions::EditorAction;
use crate::history::{EditorCommand, SubmitCommand};
use crate::input::{PointerEvent, PointerKind};
use crate::selection::Selection;

/// State of the joint tool.
#[derive(Resource, Default, Debug, Clone, PartialEq)]
pub enum JointTool {
    /// Waiting for a click on the parent.
    #[default]
    Ready,
    /// The parent is chosen; the next click picks the child.
    ParentPicked {
        /// The parent.
        parent: ShapeId,
    },
}

impl super::ToolState for JointTool {
    /// A picked parent is not a drag: it stays picked (the tool's own Escape handling drops it).
    fn cancel(&mut self, _restore: &mut Vec<SubmitCommand>) -> bool {
        false
    }
}

/// A 2D affine map as a `Transform` at depth `z` (scale z 1). Exact when `a` has no shear.
pub fn transform_from_affine(a: Affine2, z: f32) -> Transform {
    let (scale, angle, translation) = a.to_scale_angle_translation();
    Transform {
        translation: translation.extend(z),
        rotation: Quat::from_rotation_z(angle),
        scale: scale.extend(1.0),
    }
}

/// The transform that puts `child` under `parent` without moving it in the world:
/// `parent_world^-1 * child_world` (and the difference of their world depths).
pub fn local_under(shapes: &ShapeQuery, child: Entity, parent: Entity) -> Option<Transform> {
    let p = world_affine(shapes, parent);
    if p.matrix2.determinant().abs() <= f32::EPSILON {
        return None;
    }
    let local = p.inverse() * world_affine(shapes, child);
    let mut t = transform_from_affine(local, world_z(shapes, child) - world_z(shapes, parent));
    t.scale.z = shapes.get(child).map_or(1.0, |(.., t, _)| t.scale.z);
    Some(t)
}

/// The child's world pose as a top-level transform.
pub fn world_pose(shapes: &ShapeQuery, child: Entity) -> Option<Transform> {
    let (.., local, parent) = shapes.get(child).ok()?;
    if parent.is_none() {
        return Some(*local);
    }
    let mut t = transform_from_affine(world_affine(shapes, child), world_z(shapes, child));
    t.scale.z = local.scale.z;
    Some(t)
}

/// The command that detaches `child` from its parent keeping its world pose; `None` for a
/// top-level shape.
pub fn unlink_command(
    shapes: &ShapeQuery,
    joints: &Query<&Joint>,
    child: Entity,
) -> Option<EditorCommand> {
    let (_, id, _, local, parent) = shapes.get(child).ok()?;
    let (_, parent_id, ..) = shapes.get(parent?.parent()).ok()?;
    Some(EditorCommand::UnlinkJoint {
        child: *id,
        parent: *parent_id,
        joint: joints.get(child).ok().copied(),
        before: *local,
        after: world_pose(shapes, child)?,
    })
}

/// The command that links `child` under `parent` with a free revolute joint, keeping its world
/// pose. A child that hangs from another parent is unlinked first (one history entry). Self-links
/// and cycles are built anyway and refused when they apply, with the reason on the status line.
/// `None` when there is nothing to do (already linked there, or a degenerate parent).
pub fn link_command(
    shapes: &ShapeQuery,
    joints: &Query<&Joint>,
    child: Entity,
    parent: Entity,
) -> Option<EditorCommand> {
    let (_, child_id, _, local, current) = shapes.get(child).ok()?;
    let (_, parent_id, ..) = shapes.get(parent).ok()?;
    if current.map(ChildOf::parent) == Some(parent) {
        return None;
    }
    let top = world_pose(shapes, child)?;
    let after = if child == parent {
        *local
    } else {
        local_under(shapes, child, parent)?
    };
    let link = EditorCommand::LinkJoint {
        child: *child_id,
        parent: *parent_id,
        joint: Joint::default(),
        before: top,
        after,
    };
    match unlink_command(shapes, joints, child) {
        Some(unlink) => Some(EditorCommand::Group {
            label: "Link Joint".into(),
            commands: vec![unlink, link],
        }),
        None => Some(link),
    }
}

/// Runs the joint tool.
pub fn run_joint_tool(
    mut state: ResMut<JointTool>,
    mut events: MessageReader<PointerEvent>,
    mut actions: MessageReader<EditorAction>,
    shapes: ShapeQuery,
    joints: Query<&Joint>,
    mut selection: ResMut<Selection>,
    active: Res<ActiveTool>,
    mut submit: MessageWriter<SubmitCommand>,
) {
    // Escape forgets the picked parent.
    if actions.read().any(|a| *a == EditorAction::Cancel) && *state != JointTool::Ready {
        *state = JointTool::Ready;
    }
    if active.0 != Tool::Joint {
        events.clear();
        if *state != JointTool::Ready {
            *state = JointTool::Ready;
        }
        return;
    }
    for event in events.read() {
        if event.kind != PointerKind::Press {
            continue;
        }
        let hit = topmost_at(&shapes, event.world);
        let hit_entity = hit.and_then(|id| entity_of(&shapes, id));
        let next = match (std::mem::take(&mut *state), hit, hit_entity) {
            (_, Some(id), Some(e)) if event.modifiers.alt => {
                selection.set_single(id);
                if let Some(command) = unlink_command(&shapes, &joints, e) {
                    submit.write(SubmitCommand::record(command));
                }
                JointTool::Ready
            }
            (JointTool::Ready, Some(id), Some(_)) => {
                selection.set_single(id);
                JointTool::ParentPicked { parent: id }
            }
            (JointTool::ParentPicked { parent }, Some(id), Some(child)) => {
                selection.set_single(id);
                if let Some(p) = entity_of(&shapes, parent)
                    && let Some(command) = link_command(&shapes, &joints, child, p)
                {
                    submit.write(SubmitCommand::record(command));
                }
                JointTool::Ready
            }
            _ => {
                selection.clear();
                JointTool::Ready
            }
        };
        *state = next;
    }
}

/// The parent's world affine, for overlays that mark the picked parent.
pub fn picked_parent(state: &JointTool, shapes: &ShapeQuery) -> Option<(Entity, Affine2)> {
    match state {
        JointTool::ParentPicked { parent } => {
            let e = entity_of(shapes, *parent)?;
            Some((e, world_affine(shapes, e)))
        }
        JointTool::Ready => None,
    }
}
