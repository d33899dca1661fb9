//! An articulated body as plain values: a tree of nodes, each with a local offset, a local
//! rotation and a [`JointKind`], and its forward kinematics.
//!
//! This is the same model as a Bevy hierarchy of 2D transforms: node `i` sits at
//! `offset_i` in its parent's frame, and its frame is turned by `angle_i` relative to the parent's:
//!
//! ```text
//! R_0 = R(base_angle + angle_0)        p_0 = base
//! R_i = R_parent * R(angle_i)          p_i = p_parent + R_parent * offset_i
//! ```
//!
//! so a revolute node rotates its *child* links, exactly as rotating an entity rotates its
//! children. A chain is a tree in which every node has one child.

use crate::limits::{JointKind, cmul, rotor};
use bevy::math::Vec2;

/// One node of a [`Skeleton`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Node {
    parent: usize,
    /// Position in the parent's frame (ignored for the root, which sits at [`Skeleton::base`]).
    pub offset: Vec2,
    /// Local rotation relative to the parent's frame, radians.
    pub angle: f32,
    /// What the solver may change about this node.
    pub joint: JointKind,
}

impl Node {
    /// Index of the parent node (the root is its own parent, index 0).
    pub fn parent(&self) -> usize {
        self.parent
    }
}

/// A tree of nodes in topological order: a node's parent always has a smaller index, node 0 is the
/// root.
#[derive(Clone, Debug, PartialEq)]
pub struct Skeleton {
    /// World position of the root node.
    pub base: Vec2,
    /// World rotation of the root's parent frame, radians (the root's `angle` is relative to it).
    pub base_angle: f32,
    nodes: Vec<Node>,
}

impl Skeleton {
    /// A skeleton with only a root at `base`, rotated by `root_angle` within a parent frame of
    /// `base_angle`.
    pub fn new(base: Vec2, base_angle: f32, root_angle: f32, root_joint: JointKind) -> Self {
        Skeleton {
            base,
            base_angle,
            nodes: vec![Node {
                parent: 0,
                offset: Vec2::ZERO,
                angle: root_angle,
                joint: root_joint.sanitized(),
            }],
        }
    }

    /// Adds a node under `parent` and returns its index, or `None` if `parent` doesn't exist.
    /// A prismatic joint's offset is projected onto its axis.
    pub fn add(
        &mut self,
        parent: usize,
        offset: Vec2,
        angle: f32,
        joint: JointKind,
    ) -> Option<usize> {
        if parent >= self.nodes.len() {
            return None;
        }
        let joint = joint.sanitized();
        let offset = match joint {
            JointKind::Prismatic { axis, .. } => axis * offset.dot(axis),
            _ => offset,
        };
        self.nodes.push(Node {
            parent,
            offset,
            angle,
            joint,
        });
        Some(self.nodes.len() - 1)
    }

    /// A chain of free revolute joints through world positions `points[0]` (root) to the last point
    /// (end effector): all angles are zero, so each offset is the world vector between two points.
    pub fn chain_from_points(points: &[Vec2]) -> Self {
        let base = points.first().copied().unwrap_or(Vec2::ZERO);
        let mut sk = Skeleton::new(base, 0.0, 0.0, JointKind::default());
        for (i, w) in points.windows(2).enumerate() {
            // parent is i, always present
            let _ = sk.add(i, w[1] - w[0], 0.0, JointKind::default());
        }
        sk
    }

    /// A straight chain of `links` links of `length` along `+x` from `base`, free revolute joints.
    pub fn straight_chain(base: Vec2, links: usize, length: f32) -> Self {
        let mut sk = Skeleton::new(base, 0.0, 0.0, JointKind::default());
        for i in 0..links {
            let _ = sk.add(i, Vec2::new(length, 0.0), 0.0, JointKind::default());
        }
        sk
    }

    /// The nodes, root first.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// Mutable access to the nodes (the tree structure itself can't change).
    pub fn nodes_mut(&mut self) -> &mut [Node] {
        &mut self.nodes
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Always false: a skeleton has at least its root.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Index of the last node (the end effector of a chain).
    pub fn last(&self) -> usize {
        self.nodes.len() - 1
    }

    /// Whether every number in the skeleton is finite.
    pub fn is_finite(&self) -> bool {
        self.base.is_finite()
            && self.base_angle.is_finite()
            && self
                .nodes
                .iter()
                .all(|n| n.offset.is_finite() && n.angle.is_finite())
    }

    /// Forward kinematics: world positions and world rotations (unit complex numbers) of all nodes,
    /// written into the two buffers (resized to [`len`](Self::len)).
    pub fn forward_kinematics_into(&self, positions: &mut Vec<Vec2>, rotations: &mut Vec<Vec2>) {
        positions.clear();
        rotations.clear();
        for (i, n) in self.nodes.iter().enumerate() {
            if i == 0 {
                positions.push(self.base);
                rotations.push(rotor(self.base_angle + n.angle));
            } else {
                let pr = rotations[n.parent];
                positions.push(positions[n.parent] + cmul(pr, n.offset));
                rotations.push(cmul(pr, rotor(n.angle)));
            }
        }
    }

    /// World positions of all nodes.
    pub fn positions(&self) -> Vec<Vec2> {
        let (mut p, mut r) = (Vec::new(), Vec::new());
        self.forward_kinematics_into(&mut p, &mut r);
        p
    }

    /// World position of node `i` (`None` if out of range).
    pub fn position(&self, i: usize) -> Option<Vec2> {
        (i < self.len()).then(|| self.positions()[i])
    }

    /// Link lengths: `|offset_i|` for every node after the root (index `i - 1`).
    pub fn link_lengths(&self) -> Vec<f32> {
        self.nodes[1..].iter().map(|n| n.offset.length()).collect()
    }

    /// The longest distance node `i` can be from the root: the sum of the longest lengths of the
    /// links on its path.
    pub fn reach_of(&self, mut i: usize) -> f32 {
        let mut total = 0.0;
        while i != 0 && i < self.len() {
            let n = &self.nodes[i];
            total += n.joint.length_range(n.offset.length()).1;
            i = n.parent;
        }
        total
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f32::consts::FRAC_PI_2;

    #[test]
    fn fk_matches_hand_computation() {
        // root at (1,0), rotated 90 degrees; child 1 along its local +x, child 2 also rotated 90.
        let mut sk = Skeleton::new(Vec2::new(1.0, 0.0), 0.0, FRAC_PI_2, JointKind::default());
        let a = sk
            .add(0, Vec2::new(2.0, 0.0), FRAC_PI_2, JointKind::default())
            .unwrap();
        let b = sk
            .add(a, Vec2::new(1.0, 0.0), 0.0, JointKind::Fixed)
            .unwrap();
        let p = sk.positions();
        assert!((p[a] - Vec2::new(1.0, 2.0)).length() < 1e-6);
        assert!((p[b] - Vec2::new(0.0, 2.0)).length() < 1e-6);
        assert_eq!(sk.add(10, Vec2::X, 0.0, JointKind::Fixed), None);
    }

    #[test]
    fn chain_from_points_round_trips() {
        let pts = [Vec2::ZERO, Vec2::new(1.0, 1.0), Vec2::new(1.0, 3.0)];
        let sk = Skeleton::chain_from_points(&pts);
        for (a, b) in sk.positions().iter().zip(&pts) {
            assert!((*a - *b).length() < 1e-6);
        }
        assert!((sk.reach_of(2) - (2f32.sqrt() + 2.0)).abs() < 1e-6);
    }
}
