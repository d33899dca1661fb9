//! Local transforms to a [`Skeleton`] and back: the one conversion that `IkPlugin` and editor
//! tools (the IK handle) share, so a chain solved by either lands on the same transforms.
//!
//! Node `i` sits at `S_parent * t_i` in its parent's frame, where `t_i` is the entity's local
//! translation and `S_parent` the accumulated scale of its ancestors within the chain (joints are
//! assumed to have uniform scale), and turns by the local angle about `z`. The root sits at
//! `parent_world * t_0` and its frame is turned by the parent's world angle. Writing back inverts
//! the same maps: a changed angle becomes `Quat::from_rotation_z(angle)`; a prismatic node's
//! changed offset becomes the local translation `offset / S_parent`; a moved base becomes the
//! root's translation through `parent_world^-1`.

use bevy::math::{EulerRot, Quat, Vec2, Vec3};
use bevy::transform::components::{GlobalTransform, Transform};

use crate::limits::JointKind;
use crate::plugin::Joint;
use crate::skeleton::Skeleton;

/// The angle about `z` of a rotation (the 2D part of a joint's `Transform`).
pub fn z_angle(rotation: Quat) -> f32 {
    rotation.to_euler(EulerRot::ZYX).0
}

/// The solver's joint kind for `joint` (free revolute when `None`) under a parent of world scale
/// `parent_scale`: prismatic axes and limits are taken to world units.
pub fn joint_kind(joint: Option<&Joint>, parent_scale: Vec2) -> JointKind {
    match joint.copied().unwrap_or_default() {
        Joint::Revolute { limits } => JointKind::Revolute { limits },
        Joint::Prismatic { axis, limits } => {
            let axis = axis.try_normalize().unwrap_or(Vec2::X);
            let world = parent_scale * axis;
            let k = world.length();
            let k = if k.is_finite() && k > 0.0 { k } else { 1.0 };
            JointKind::Prismatic {
                axis: world / k,
                limits: (limits.0 * k, limits.1 * k),
            }
        }
    }
}

/// A skeleton read from local transforms, with what it takes to write a solved pose back.
#[derive(Clone, Debug)]
pub struct Rig {
    /// The skeleton, node 0 the chain's root; solve this.
    pub skeleton: Skeleton,
    /// The pose as read, to tell what the solver changed.
    before: Skeleton,
    /// Accumulated world scale of each node.
    scales: Vec<Vec2>,
    /// World transform of the root's parent (identity for a top-level root).
    parent_world: GlobalTransform,
}

impl Rig {
    /// A rig whose root has local transform `root` under a parent at `parent_world`.
    pub fn new(
        parent_world: GlobalTransform,
        root: &Transform,
        root_joint: Option<&Joint>,
    ) -> Self {
        let (pscale, prot, _) = parent_world.to_scale_rotation_translation();
        let base = parent_world.transform_point(root.translation).truncate();
        let skeleton = Skeleton::new(
            base,
            z_angle(prot),
            z_angle(root.rotation),
            joint_kind(root_joint, pscale.truncate()),
        );
        Rig {
            before: skeleton.clone(),
            skeleton,
            scales: vec![pscale.truncate() * root.scale.truncate()],
            parent_world,
        }
    }

    /// Adds the node of an entity with local transform `local` under node `parent`; its index,
    /// or `None` when `parent` does not exist.
    pub fn add(
        &mut self,
        parent: usize,
        local: &Transform,
        joint: Option<&Joint>,
    ) -> Option<usize> {
        let ps = *self.scales.get(parent)?;
        let kind = joint_kind(joint, ps);
        let i = self.skeleton.add(
            parent,
            ps * local.translation.truncate(),
            z_angle(local.rotation),
            kind,
        )?;
        let _ = self.before.add(
            parent,
            ps * local.translation.truncate(),
            z_angle(local.rotation),
            kind,
        );
        self.scales.push(ps * local.scale.truncate());
        Some(i)
    }

    /// Writes what the solver changed about node `i` into its entity's local transform: the
    /// rotation when the angle changed, the translation of a prismatic joint that slid, and the
    /// root's translation when its base moved. Untouched parts of `local` stay bit for bit.
    pub fn write_back(&self, i: usize, local: &mut Transform) {
        let (Some(new), Some(old)) = (self.skeleton.nodes().get(i), self.before.nodes().get(i))
        else {
            return;
        };
        if new.angle != old.angle && new.angle.is_finite() {
            local.rotation = Quat::from_rotation_z(new.angle);
        }
        if i > 0 && new.offset != old.offset && new.joint.slides() {
            let t = new.offset / self.scales[new.parent()];
            if t.is_finite() {
                local.translation.x = t.x;
                local.translation.y = t.y;
            }
        }
        if i == 0 && self.skeleton.base != self.before.base {
            let base = self.skeleton.base;
            let t = self
                .parent_world
                .affine()
                .inverse()
                .transform_point3(Vec3::new(base.x, base.y, 0.0));
            if t.is_finite() {
                local.translation.x = t.x;
                local.translation.y = t.y;
            }
        }
    }
}
