//! The bones and joints overlay: a line from each parent's pivot to each child's pivot and a small
//! circle at each joint (a square for a prismatic joint), a ring on chain roots (double when the
//! IK handle pins them), the parent picked by the joint tool, and the IK target during a drag.
//! Positions are the shapes' world transforms (the overlay draws after propagation, so they are
//! this frame's). Sizes are in screen pixels. Only bones on screen are drawn, and past
//! [`MAX_JOINT_MARKERS`] of them only their lines: a rig of thousands costs what it shows.

use bevy::prelude::*;
use inbetween_ik::Joint;

use super::overlay::{ACCENT, HANDLE_RING};
use crate::tools::ik_handle::{IkHandleTool, IkToolSettings};
use crate::tools::joint::{JointTool, picked_parent};
use crate::tools::{ActiveTool, ShapeQuery, Tool};
use crate::view::CanvasView;

/// Bone colour.
const BONE: Color = Color::srgb(1.0, 0.62, 0.12);

/// Joint circle radius in screen pixels.
pub const JOINT_RADIUS_PX: f32 = 5.0;

/// Bones on screen beyond which joints are drawn as lines only (markers would be a smear).
pub const MAX_JOINT_MARKERS: usize = 500;

/// Segments of a joint circle (small on screen; Bevy's default is 32).
const JOINT_SEGMENTS: u32 = 12;

/// Draws bones and joints.
pub fn draw_bones(
    mut gizmos: Gizmos,
    view: Res<CanvasView>,
    active: Res<ActiveTool>,
    shapes: ShapeQuery,
    placed: Query<(Entity, &GlobalTransform, Option<&ChildOf>), With<inbetween_shapes::Shape>>,
    joints: Query<&Joint>,
    joint_tool: Res<JointTool>,
    ik: Res<IkHandleTool>,
    ik_settings: Res<IkToolSettings>,
) {
    let px = view.pixel();
    let r = JOINT_RADIUS_PX * px;
    let rigging = matches!(active.0, Tool::Joint | Tool::IkHandle);
    let alpha = if rigging { 1.0 } else { 0.55 };
    let visible = view.visible_world().inflate(3.0 * r);
    let bones: Vec<(Vec2, Vec2, Entity, bool)> = placed
        .iter()
        .filter_map(|(e, global, parent)| {
            let parent = parent?.parent();
            let (_, p_global, grandparent) = placed.get(parent).ok()?;
            let (from, to) = (
                p_global.translation().truncate(),
                global.translation().truncate(),
            );
            let bounds = Rect::from_corners(from, to);
            (!bounds.intersect(visible).is_empty() || visible.contains(from)).then_some((
                from,
                to,
                e,
                grandparent.is_none(),
            ))
        })
        .collect();
    let markers = bones.len() <= MAX_JOINT_MARKERS;
    for (from, to, e, is_root) in bones {
        gizmos.line_2d(from, to, BONE.with_alpha(alpha));
        if !markers {
            continue;
        }
        match joints.get(e) {
            Ok(Joint::Prismatic { .. }) => {
                gizmos.rect_2d(to, Vec2::splat(2.0 * r), HANDLE_RING.with_alpha(alpha));
                gizmos.rect_2d(to, Vec2::splat(1.4 * r), BONE.with_alpha(alpha));
            }
            _ => {
                gizmos
                    .circle_2d(to, r, HANDLE_RING.with_alpha(alpha))
                    .resolution(JOINT_SEGMENTS);
                gizmos
                    .circle_2d(to, r * 0.7, BONE.with_alpha(alpha))
                    .resolution(JOINT_SEGMENTS);
            }
        }
        if is_root {
            // The root of a chain.
            gizmos
                .circle_2d(from, r * 1.2, BONE.with_alpha(alpha))
                .resolution(JOINT_SEGMENTS);
            if active.0 == Tool::IkHandle && ik_settings.pinned_root {
                gizmos
                    .circle_2d(from, r * 1.7, BONE.with_alpha(alpha))
                    .resolution(JOINT_SEGMENTS);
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
