//! The thin ECS layer: components naming chains and joints, [`IkPlugin`], and the solve system.
//!
//! A joint is Bevy's hierarchy: a child entity with `ChildOf(parent)` and a local `Transform`.
//! [`IkChain`] names the root, the end effector (a descendant of the root) and a target entity.
//! Each frame, in [`IkSystems::Solve`] (`PostUpdate`, before `TransformSystems::Propagate`), the
//! system reads the chain's world pose from the local transforms (not `GlobalTransform`, which is
//! stale until propagation), solves, and writes each joint's local rotation about `z` (and the
//! translation of [`Joint::Prismatic`] joints along their axis; and the root's translation when the
//! root is not pinned), so that propagation reproduces the solved pose.
//!
//! Several [`IkChain`]s with the same `root` form a tree and are solved together (FABRIK with
//! shared sub-bases); the solver settings of the group are those of its chain with the lowest
//! entity. Joints are assumed to have uniform scale; rotations other than about `z` are dropped
//! on the joints the solver writes.

use crate::limits::JointKind;
use crate::skeleton::Skeleton;
use crate::solve::{IkOutcome, IkSolver, IkWorkspace, SolveParams, Target, solve};
use bevy::app::{App, Plugin, PostUpdate};
use bevy::ecs::prelude::*;
use bevy::ecs::system::SystemState;
use bevy::math::{EulerRot, Quat, Vec2, Vec3};
use bevy::transform::TransformSystems;
use bevy::transform::components::{GlobalTransform, Transform};

/// Longest ancestor walk before a hierarchy is treated as broken (guards against cycles).
const MAX_DEPTH: usize = 4096;

/// System sets of the IK plugin.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum IkSystems {
    /// Solves every [`IkChain`] and writes joint transforms. Runs in `PostUpdate`, before
    /// `TransformSystems::Propagate`; order keyframe sampling before it.
    Solve,
}

/// Global switches of the IK plugin.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct IkSettings {
    /// When false, no chain is solved (joints keep whatever their keyframes or tools set).
    pub enabled: bool,
}

impl Default for IkSettings {
    fn default() -> Self {
        IkSettings { enabled: true }
    }
}

impl IkSettings {
    /// Run condition: whether IK is enabled.
    pub fn is_enabled(settings: Res<IkSettings>) -> bool {
        settings.enabled
    }
}

/// How a joint entity may move when a chain through it is solved. Entities in a chain without a
/// `Joint` are free revolute joints.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub enum Joint {
    /// Rotates about the entity's own origin (its pivot), turning its children. `limits` bound the
    /// local rotation angle about `z`, radians in `[-pi, pi]`.
    Revolute {
        /// `(min, max)` local angle, or `None` for a free joint.
        limits: Option<(f32, f32)>,
    },
    /// Slides along `axis` (in the parent's frame): the local translation becomes `axis * s`,
    /// `s` in `limits`. The entity's rotation is not solved.
    Prismatic {
        /// Slide direction in the parent's frame.
        axis: Vec2,
        /// `(min, max)` signed extension along `axis`, in the parent's units.
        limits: (f32, f32),
    },
}

impl Default for Joint {
    fn default() -> Self {
        Joint::Revolute { limits: None }
    }
}

/// An IK chain from `root` down to `effector` (a descendant of `root` through `ChildOf`),
/// which should reach the world position of `target`.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
#[require(IkStatus)]
pub struct IkChain {
    /// The first joint of the chain; its parent's frame stays put.
    pub root: Entity,
    /// The end effector.
    pub effector: Entity,
    /// Entity whose world position is the goal (it can carry keyframes).
    pub target: Entity,
    /// Algorithm.
    pub solver: IkSolver,
    /// Converged when the effector is this close to the target (world units).
    pub tolerance: f32,
    /// Iteration cap per frame.
    pub max_iterations: u32,
    /// Whether the root keeps its position (otherwise it is dragged along, FABRIK only).
    pub pinned_root: bool,
}

impl IkChain {
    /// A FABRIK chain with tolerance `1e-3`, at most 50 iterations, pinned root.
    pub fn new(root: Entity, effector: Entity, target: Entity) -> Self {
        IkChain {
            root,
            effector,
            target,
            solver: IkSolver::Fabrik,
            tolerance: 1e-3,
            max_iterations: 50,
            pinned_root: true,
        }
    }

    /// The same chain with another solver.
    pub fn with_solver(mut self, solver: IkSolver) -> Self {
        self.solver = solver;
        self
    }

    /// The same chain with another tolerance.
    pub fn with_tolerance(mut self, tolerance: f32) -> Self {
        self.tolerance = tolerance;
        self
    }

    /// The same chain with another iteration cap.
    pub fn with_max_iterations(mut self, max_iterations: u32) -> Self {
        self.max_iterations = max_iterations;
        self
    }

    /// The same chain with the root pinned or free.
    pub fn with_pinned_root(mut self, pinned_root: bool) -> Self {
        self.pinned_root = pinned_root;
        self
    }

    fn params(&self) -> SolveParams {
        SolveParams {
            tolerance: self.tolerance,
            max_iterations: self.max_iterations,
            pinned_root: self.pinned_root,
            ..SolveParams::default()
        }
    }
}

/// What the last solve of a chain did (`None` before the first solve).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct IkStatus {
    /// Outcome of the most recent solve of the chain's group.
    pub outcome: Option<IkOutcome>,
}

/// Solves 2D IK chains each frame. See the module docs.
#[derive(Default)]
pub struct IkPlugin;

impl Plugin for IkPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<IkSettings>()
            .configure_sets(
                PostUpdate,
                IkSystems::Solve.before(TransformSystems::Propagate),
            )
            .add_systems(
                PostUpdate,
                solve_ik_chains
                    .in_set(IkSystems::Solve)
                    .run_if(IkSettings::is_enabled),
            );
    }
}

/// Buffers kept between frames.
#[derive(Default)]
pub struct IkScratch {
    chains: Vec<(Entity, IkChain)>,
    nodes: Vec<Entity>,
    node_scale: Vec<Vec2>,
    targets: Vec<Target>,
    members: Vec<(Entity, bool)>,
    path: Vec<Entity>,
    workspace: IkWorkspace,
}

/// The solve system of [`IkSystems::Solve`]; public so that tools can run it on demand
/// (`world.run_system_once(solve_ik_chains)`).
pub fn solve_ik_chains(
    mut chains: Query<(Entity, &IkChain, &mut IkStatus)>,
    mut transforms: Query<(&mut Transform, Option<&Joint>)>,
    parents: Query<&ChildOf>,
    mut scratch: Local<IkScratch>,
) {
    let scratch = &mut *scratch;
    scratch.chains.clear();
    scratch
        .chains
        .extend(chains.iter().map(|(e, c, _)| (e, *c)));
    scratch.chains.sort_by_key(|(e, c)| (c.root, *e));
    let mut start = 0;
    while start < scratch.chains.len() {
        let root = scratch.chains[start].1.root;
        let mut end = start + 1;
        while end < scratch.chains.len() && scratch.chains[end].1.root == root {
            end += 1;
        }
        let outcome = solve_group(scratch, start, end, &mut transforms, &parents);
        for m in 0..scratch.members.len() {
            let (i, valid) = scratch.members[m];
            if let Ok((_, _, mut status)) = chains.get_mut(i) {
                let o = if valid {
                    outcome
                } else {
                    IkOutcome::InvalidInput
                };
                if status.outcome != Some(o) {
                    status.outcome = Some(o);
                }
            }
        }
        start = end;
    }
}

/// Solves `chains` (which must share one `root`) right now, on `world`'s local transforms, the same
/// way [`IkSystems::Solve`] does, and returns the outcome. For tools that need the solved pose
/// immediately (a drag that previews live, a command that captures the joints before and after);
/// transform propagation still happens in `PostUpdate`. Chains with another root than the first
/// one, and an empty list, give [`IkOutcome::InvalidInput`].
pub fn solve_chains_now(world: &mut World, chains: &[IkChain]) -> IkOutcome {
    let Some(first) = chains.first() else {
        return IkOutcome::InvalidInput;
    };
    if chains.iter().any(|c| c.root != first.root) {
        return IkOutcome::InvalidInput;
    }
    let mut state: SystemState<(Query<(&mut Transform, Option<&Joint>)>, Query<&ChildOf>)> =
        SystemState::new(world);
    let Ok((mut transforms, parents)) = state.get_mut(world) else {
        return IkOutcome::InvalidInput;
    };
    let mut scratch = IkScratch::default();
    scratch
        .chains
        .extend(chains.iter().map(|c| (Entity::PLACEHOLDER, *c)));
    let outcome = solve_group(&mut scratch, 0, chains.len(), &mut transforms, &parents);
    if scratch.members.iter().any(|(_, valid)| !valid) {
        IkOutcome::InvalidInput
    } else {
        outcome
    }
}

/// World transform of `entity` composed from local transforms up the hierarchy.
fn world_of(
    entity: Entity,
    transforms: &Query<(&mut Transform, Option<&Joint>)>,
    parents: &Query<&ChildOf>,
) -> Option<GlobalTransform> {
    let mut world = GlobalTransform::IDENTITY;
    let mut current = Some(entity);
    let mut depth = 0;
    while let Some(e) = current {
        depth += 1;
        if depth > MAX_DEPTH {
            return None;
        }
        let (t, _) = transforms.get(e).ok()?;
        world = GlobalTransform::from(*t) * world;
        current = parents.get(e).ok().map(ChildOf::parent);
    }
    Some(world)
}

fn z_angle(rotation: Quat) -> f32 {
    rotation.to_euler(EulerRot::ZYX).0
}

/// Solves chains `start..end` of `scratch.chains` (same root) together. Fills `scratch.members`.
fn solve_group(
    scratch: &mut IkScratch,
    start: usize,
    end: usize,
    transforms: &mut Query<(&mut Transform, Option<&Joint>)>,
    parents: &Query<&ChildOf>,
) -> IkOutcome {
    scratch.members.clear();
    scratch.nodes.clear();
    scratch.node_scale.clear();
    scratch.targets.clear();
    let (root, first) = (scratch.chains[start].1.root, scratch.chains[start].1);
    let params = first.params();
    let parent_world = match parents.get(root) {
        Ok(p) => world_of(p.parent(), transforms, parents),
        Err(_) => Some(GlobalTransform::IDENTITY),
    };
    let (Some(parent_world), Ok((root_tf, root_joint))) = (parent_world, transforms.get(root))
    else {
        for (e, _) in &scratch.chains[start..end] {
            scratch.members.push((*e, false));
        }
        return IkOutcome::InvalidInput;
    };
    let (pscale, prot, _) = parent_world.to_scale_rotation_translation();
    let base = parent_world.transform_point(root_tf.translation).truncate();
    let root_scale = pscale.truncate() * root_tf.scale.truncate();
    let mut sk = Skeleton::new(
        base,
        z_angle(prot),
        z_angle(root_tf.rotation),
        root_joint.map_or(JointKind::default(), |j| joint_kind(j, pscale.truncate())),
    );
    scratch.nodes.push(root);
    scratch.node_scale.push(root_scale);
    for ci in start..end {
        let (chain_entity, chain) = scratch.chains[ci];
        // Path from the effector up to the root.
        scratch.path.clear();
        let mut current = chain.effector;
        let mut ok = false;
        for _ in 0..MAX_DEPTH {
            if current == root {
                ok = true;
                break;
            }
            scratch.path.push(current);
            match parents.get(current) {
                Ok(p) => current = p.parent(),
                Err(_) => break,
            }
        }
        let target = world_of(chain.target, transforms, parents);
        let (true, Some(target)) = (ok, target) else {
            scratch.members.push((chain_entity, false));
            continue;
        };
        let mut parent_index = 0;
        let mut valid = true;
        for k in (0..scratch.path.len()).rev() {
            let e = scratch.path[k];
            if let Some(i) = scratch.nodes.iter().position(|n| *n == e) {
                parent_index = i;
                continue;
            }
            let Ok((tf, joint)) = transforms.get(e) else {
                valid = false;
                break;
            };
            let ps = scratch.node_scale[parent_index];
            let kind = joint.map_or(JointKind::default(), |j| joint_kind(j, ps));
            let offset = ps * tf.translation.truncate();
            let Some(i) = sk.add(parent_index, offset, z_angle(tf.rotation), kind) else {
                valid = false;
                break;
            };
            scratch.nodes.push(e);
            scratch.node_scale.push(ps * tf.scale.truncate());
            parent_index = i;
        }
        if !valid {
            scratch.members.push((chain_entity, false));
            continue;
        }
        let node = if chain.effector == root {
            0
        } else {
            parent_index
        };
        scratch
            .targets
            .push(Target::new(node, target.translation().truncate()));
        scratch.members.push((chain_entity, true));
    }
    if scratch.targets.is_empty() {
        return IkOutcome::InvalidInput;
    }
    let before = sk.clone();
    let outcome = solve(
        &mut sk,
        &scratch.targets,
        first.solver,
        &params,
        &mut scratch.workspace,
    );
    if outcome == IkOutcome::InvalidInput {
        return outcome;
    }
    // Write back what changed.
    for (i, (new, old)) in sk.nodes().iter().zip(before.nodes()).enumerate() {
        let Ok((mut tf, _)) = transforms.get_mut(scratch.nodes[i]) else {
            continue;
        };
        if new.angle != old.angle {
            tf.rotation = Quat::from_rotation_z(new.angle);
        }
        if i > 0 && new.offset != old.offset && new.joint.slides() {
            let ps = scratch.node_scale[new.parent()];
            let local = new.offset / ps;
            if local.is_finite() {
                tf.translation.x = local.x;
                tf.translation.y = local.y;
            }
        }
    }
    if sk.base != before.base {
        let local = parent_world
            .affine()
            .inverse()
            .transform_point3(Vec3::new(sk.base.x, sk.base.y, 0.0));
        if let Ok((mut tf, _)) = transforms.get_mut(root)
            && local.is_finite()
        {
            tf.translation.x = local.x;
            tf.translation.y = local.y;
        }
    }
    outcome
}

/// The solver's joint kind for `joint` under a parent of world scale `parent_scale` (prismatic
/// axes and limits are taken to world units).
fn joint_kind(joint: &Joint, parent_scale: Vec2) -> JointKind {
    match *joint {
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
