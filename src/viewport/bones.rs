//! The bones and joints overlay: a line from each parent's pivot to each child's pivot and a small
//! circle at each joint (a square for a prismatic joint), a ring on chain roots (double when the
//! IK handle pins them), the parent picked by the joint tool, and the IK target during a drag.
//! Positions are composed from the local transforms (see [`crate::tools::world_affine`]), so they
//! are right within the frame an edit happens. Sizes are in screen pixels.

use bevy::prelude::*;
use inbetween_ik::Joint;

use super::CanvasView;
use super::overlay::{ACCENT, HANDLE_RING};
use crate::tools::ik_handle::{IkHandleTool, IkToolSettings};
use crate::tools::joint::{JointTool, picked_parent};
use crate::tools::{ActiveTool, ShapeQuery, Tool, world_affine};

/// Bone colour.
const BONE: Color = Color::srgb(1.0, 0.62, 0.12);

/// Joint circle radius in screen pixels.
pub const JOINT_RADIUS_PX: f32 = 5.0;

/// Draws bones and joints.
pub fn draw_bones(
    mut gizmos: Gizmos,
    view: Res<CanvasView>,
    active: Res<ActiveTool>,
    shapes: ShapeQuery,
    joints: Query<&Joint>,
    joint_tool: Res<JointTool>,
    ik: Res<IkHandleTool>,
    ik_settings: Res<IkToolSettings>,
) {
    let px = view.pixel();
    let r = JOINT_RADIUS_PX * px;
    let rigging = matches!(active.0, Tool::Joint | Tool::IkHandle);
    let alpha = if rigging { 1.0 } else { 0.55 };
    for (e, _, _, _, parent) in shapes.iter() {
        let Some(parent) = parent.map(ChildOf::parent) else {
            continue;
        };
        let Ok((p, _, _, _, grandparent)) = shapes.get(parent) else {
            continue;
        };
        let from = world_affine(&shapes, p).translation;
        let to = world_affine(&shapes, e).translation;
        gizmos.line_2d(from, to, BONE.with_alpha(alpha));
        match joints.get(e) {
            Ok(Joint::Prismatic { .. }) => {
                gizmos.rect_2d(to, Vec2::splat(2.0 * r), HANDLE_RING.with_alpha(alpha));
                gizmos.rect_2d(to, Vec2::splat(1.4 * r), BONE.with_alpha(alpha));
            }
            _ => {
                gizmos.circle_2d(to, r, HANDLE_RING.with_alpha(alpha));
                gizmos.circle_2d(to, r * 0.7, BONE.with_alpha(alpha));
            }
        }
        if grandparent.is_none() {
            // The root of a chain.
            gizmos.circle_2d(from, r * 1.2, BONE.with_alpha(alpha));
            if active.0 == Tool::IkHandle && ik_settings.pinned_root {
                gizmos.circle_2d(from, r * 1.7, BONE.with_alpha(alpha));
            }
        }
    }
    if active.0 == Tool::Joint
        && let Some((_, a)) = picked_parent(&joint_tool, &shapes)
    {
        gizmos.circle_2d(a.translation, r * 2.0, ACCENT);
    }
    if let IkHandleTool::Dragging { target, .. } = *ik {
        gizmos.line_2d(
            target - Vec2::X * r * 1.5,
            target + Vec2::X * r * 1.5,
            ACCENT,
        );
        gizmos.line_2d(
            target - Vec2::Y * r * 1.5,
            target + Vec2::Y * r * 1.5,
            ACCENT,
        );
    }
}
