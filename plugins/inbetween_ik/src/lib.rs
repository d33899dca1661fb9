//! # inbetween_ik
//!
//! 2D inverse kinematics for chains and trees of joints: forward kinematics, FABRIK, the Jacobian
//! transpose and damped least squares as pure functions over plain values, and [`IkPlugin`], which
//! solves chains made of Bevy hierarchies every frame.
//!
//! ## The model
//!
//! A [`Skeleton`] is a tree of nodes in topological order. Node `i` sits at `offset_i` in its
//! parent's frame and turns its own frame by `angle_i` (a [`JointKind`]: revolute with optional
//! limits, prismatic sliding along an axis within limits, or fixed):
//!
//! ```text
//! R_0 = R(base_angle + angle_0),  p_0 = base
//! R_i = R_parent R(angle_i),      p_i = p_parent + R_parent offset_i
//! ```
//!
//! which is exactly Bevy's transform propagation restricted to 2D, so a solved skeleton maps back
//! onto entities as local rotations (and prismatic translations).
//!
//! ## The solvers
//!
//! * **FABRIK** (Aristidou & Lasenby 2011, *FABRIK: A fast, iterative solver for the Inverse
//!   Kinematics problem*, Graphical Models 73(5)): reachability test (`|t - p_0| > sum d_i` lays
//!   the chain straight towards the target), forward reaching `p_i = p_{i+1} + d_i (p_i -
//!   p_{i+1}) / |p_i - p_{i+1}|` from the target, backward reaching from the root, repeated until
//!   `|p_n - t| <= tolerance`. Trees use the centroid of the positions proposed by each branch at
//!   a sub-base; 2D angle limits are applied in the backward pass by fitting each node's rotation
//!   and clamping its local angle; prismatic links stretch within their limits
//!   ([`fabrik::solve_skeleton`]). [`fabrik::solve_points`] is the allocation-free loop over a
//!   slice of points for crowds; it closes the last two links by the law of cosines once the tip
//!   is close (see [`fabrik::solve_points_with`], `finish = 0` for plain FABRIK), and a
//!   [`Skeleton`] chain with free joints and a pinned root is solved through it.
//! * **Jacobian transpose** (Buss 2004, *Introduction to Inverse Kinematics with Jacobian
//!   Transpose, Pseudoinverse and Damped Least Squares methods*): `dtheta = alpha J^T e` with
//!   `alpha = (e . J J^T e) / (J J^T e . J J^T e)`, where in 2D `d p_e / d theta_i = perp(p_e -
//!   p_i)`.
//! * **Damped least squares** (Wampler 1986; Nakamura & Hanafusa 1986; Buss 2004):
//!   `dtheta = J^T (J J^T + lambda^2 I)^-1 e`.
//!
//! Reach: with link lengths `d_i`, a target is reachable when `max(0, 2 max d_i - sum d_i) <=
//! |t - p_0| <= sum d_i`. Beyond the outer radius the chain lies straight towards the target;
//! inside the inner disk (one link longer than all the others together) the long link points at
//! the target and the others fold back along it; both are reported unreachable, and a target
//! within tolerance of either radius converges at once with that pose.
//!
//! Every solve returns an [`IkOutcome`]: converged, unreachable (with the closest pose), stopped
//! at the iteration cap, each with the final error; or invalid input (a NaN target, say), in which
//! case the pose is left as it was. A chain with joint limits that does not converge is solved
//! again from its limited joints at mid-range and at their far ends ([`solve()`]), keeping the best
//! pose, so a one-way elbow that starts straight still bends. Zero-length links, a target at the
//! root, collinear starts and limits that make a target unreachable all end in a finite pose.
//!
//! ```
//! use inbetween_ik::prelude::*;
//! use bevy::math::Vec2;
//!
//! // Three unit links along +x from the origin; reach for (1, 2).
//! let mut arm = Skeleton::straight_chain(Vec2::ZERO, 3, 1.0);
//! let hand = arm.last();
//! let target = Vec2::new(1.0, 2.0);
//! let mut ws = IkWorkspace::new();
//! let outcome = solve(&mut arm, &[Target::new(hand, target)], IkSolver::Fabrik,
//!                     &SolveParams::default(), &mut ws);
//! assert!(outcome.is_converged());
//! assert!(arm.positions()[hand].distance(target) <= 1e-3);
//! ```
//!
//! ## The plugin
//!
//! [`IkPlugin`] adds [`IkSystems::Solve`] to `PostUpdate`, before
//! `TransformSystems::Propagate`: each [`IkChain`] (root, effector, target entity, solver,
//! tolerance, iteration cap, pinned root) is solved from the local transforms of its hierarchy,
//! [`Joint`] components give joint kinds and limits, and the result is written to the local
//! transforms. Chains sharing a root are solved together as a tree. Tools that need the pose at
//! once call [`plugin::solve_chains_now`]. Each solve starts from the joints' authored pose
//! ([`IkRestPose`]), so a frame's pose never depends on the frames before it. [`rig`] is the one
//! conversion between local transforms and a [`Skeleton`], for the plugin and for tools. See
//! [`plugin`].

pub mod fabrik;
pub mod jacobian;
pub mod limits;
pub mod plugin;
pub mod rig;
pub mod skeleton;
pub mod solve;

/// The common imports.
pub mod prelude {
    #[doc(hidden)]
    pub use crate::fabrik::{solve_points, solve_points_with};
    #[doc(hidden)]
    pub use crate::limits::JointKind;
    #[doc(hidden)]
    pub use crate::plugin::{
        IkChain, IkPlugin, IkRestPose, IkSettings, IkStatus, IkSystems, Joint, authored_transform,
        solve_chains_now,
    };
    #[doc(hidden)]
    pub use crate::rig::Rig;
    #[doc(hidden)]
    pub use crate::skeleton::{Node, Skeleton};
    #[doc(hidden)]
    pub use crate::solve::{IkOutcome, IkSolver, IkWorkspace, SolveParams, Target, solve};
}

pub use limits::JointKind;
pub use plugin::{
    IkChain, IkPlugin, IkRestPose, IkSettings, IkStatus, IkSystems, Joint, authored_transform,
};
pub use rig::Rig;
pub use skeleton::Skeleton;
pub use solve::{IkOutcome, IkSolver, IkWorkspace, SolveParams, Target, solve};
