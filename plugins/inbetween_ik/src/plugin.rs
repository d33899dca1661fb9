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

use crate::rig::Rig;
use crate::solve::{IkOutcome, IkSolver, IkWorkspace, SolveParams, Target, solve};
use bevy::app::{App, Plugin, PostUpdate};
use bevy::ecs::prelude::*;
use bevy::ecs::system::{SystemParam, SystemState};
use bevy::math::Vec2;
use bevy::reflect::{Reflect, std_traits::ReflectDefault};
use bevy::transform::TransformSystems;
use bevy::transform::components::{GlobalTransform, Transform};

/// Longest ancestor walk before a hierarchy is treated as broken (guards against cycles).
const MAX_DEPTH: usize = 4096;

/// System sets of the IK plugin.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum IkSystems {
    /// Solves every [`IkChain`] and writes joint transforms. Runs in `PostUpdate`, after Bevy's
    /// `AnimationSystems` (where `inbetween_keyframes` samples) and before
    /// `TransformSystems::Propagate`.
    Solve,
}

/// Global switches of the IK plugin.
#[derive(Resource, Clone, Copy, Debug, PartialEq, Reflect)]
#[reflect(Resource, Default, Debug, PartialEq, Clone)]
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
#[derive(Component, Clone, Copy, Debug, PartialEq, Reflect)]
#[reflect(Component, Default, Debug, PartialEq, Clone)]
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
#[derive(Component, Clone, Copy, Debug, PartialEq, Reflect)]
#[reflect(Component, Debug, PartialEq, Clone)]
#[require(IkStatus)]
pub struct IkChain {
    /// The first joint of the chain; its parent's frame stays put.
    #[entities]
    pub root: Entity,
    /// The end effector.
    #[entities]
    pub effector: Entity,
    /// Entity whose world position is the goal (it can carry keyframes).
    #[entities]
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
#[derive(Component, Clone, Copy, Debug, Default, PartialEq, Reflect)]
#[reflect(Component, Default, Debug, PartialEq, Clone)]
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
            .register_type::<IkSettings>()
            .register_type::<Joint>()
            .register_type::<IkChain>()
            .register_type::<IkStatus>()
            .register_type::<IkRestPose>()
            .configure_sets(
                PostUpdate,
                // After Bevy's animation set, where keyframe sampling runs: chains solve from this
                // frame's sampled pose (and keyframed targets), then propagation.
                IkSystems::Solve
                    .after(bevy::app::AnimationSystems)
                    .before(TransformSystems::Propagate),
            )
            .add_systems(
                PostUpdate,
                solve_ik_chains
                    .in_set(IkSystems::Solve)
                    .run_if(IkSettings::is_enabled),
            );
    }
}

/// The authored local transform of a joint that an [`IkChain`] poses (`rest`), and the transform
/// the solver last wrote (`solved`); added by the solve system to every joint it writes.
///
/// Each solve starts from `rest`, unless something else wrote the joint's `Transform` since the
/// last solve (keyframe sampling, an editor command): that value is then the new rest. So the pose
/// solved at a frame depends only on the authored pose and the targets at that frame, never on
/// the frames played before it: seeking to a frame gives what playing to it gives. Savers read the
/// authored pose with [`authored_transform`]. A joint that no chain uses any more goes back to
/// its rest pose and loses this component.
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Component, Debug, PartialEq)]
pub struct IkRestPose {
    /// The local transform before the solver moved it.
    pub rest: Transform,
    /// The local transform the solver wrote.
    pub solved: Transform,
}

/// The authored local transform of an entity: its rest pose while its `Transform` is the one the
/// IK solver wrote, else its `Transform`.
pub fn authored_transform(transform: &Transform, pose: Option<&IkRestPose>) -> Transform {
    match pose {
        Some(p) if p.solved == *transform => p.rest,
        _ => *transform,
    }
}

/// The joints' transforms as the solver reads and writes them.
type JointQuery<'w, 's> = Query<
    'w,
    's,
    (
        &'static mut Transform,
        Option<&'static Joint>,
        Option<&'static mut IkRestPose>,
    ),
>;

/// Buffers kept between frames.
#[derive(Default)]
pub struct IkScratch {
    chains: Vec<(Entity, IkChain)>,
    /// Entities of the current group's nodes, in skeleton order, with the pose each started from.
    nodes: Vec<(Entity, Transform)>,
    targets: Vec<Target>,
    members: Vec<(Entity, bool)>,
    path: Vec<Entity>,
    /// Every joint written this frame (to tell which rest poses are stale).
    posed: Vec<Entity>,
    /// Rest poses to add to joints that have none yet.
    new_poses: Vec<(Entity, IkRestPose)>,
    /// Joints no chain posed this frame, whose rest pose goes.
    unposed: Vec<Entity>,
    workspace: IkWorkspace,
}

/// What [`solve_ik_chains`] reads and writes through queries.
type SolveQueries = (
    Query<'static, 'static, (Entity, &'static IkChain, &'static mut IkStatus)>,
    JointQuery<'static, 'static>,
    Query<'static, 'static, Entity, With<IkRestPose>>,
    Query<'static, 'static, &'static ChildOf>,
);

/// The solve system of [`IkSystems::Solve`]; public so that tools can run it on demand
/// (`world.run_system_once(solve_ik_chains)`).
///
/// Exclusive, so that it adds and removes [`IkRestPose`]s itself: with commands, Bevy would put
/// a sync point between it and propagation, which costs more each frame than the solve of a
/// few chains.
pub fn solve_ik_chains(
    world: &mut World,
    state: &mut SystemState<SolveQueries>,
    mut scratch: Local<IkScratch>,
) {
    let scratch = &mut *scratch;
    // The queries cannot fail to validate (no resources, no single-entity queries).
    let Ok(queries) = state.get_mut(world) else {
        return;
    };
    solve_all(queries, scratch);
    for (e, pose) in scratch.new_poses.drain(..) {
        if let Ok(mut e) = world.get_entity_mut(e) {
            e.insert(pose);
        }
    }
    for e in scratch.unposed.drain(..) {
        if let Ok(mut e) = world.get_entity_mut(e) {
            e.remove::<IkRestPose>();
        }
    }
}

/// Solves every chain, root by root, into the joints' transforms; the rest poses to add and to
/// remove are left in `scratch`.
fn solve_all(
    (mut chains, mut transforms, rested, parents): <SolveQueries as SystemParam>::Item<'_, '_>,
    scratch: &mut IkScratch,
) {
    scratch.chains.clear();
    scratch.posed.clear();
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
    // Joints no chain posed this frame go back to their authored pose.
    scratch.posed.sort_unstable();
    for e in &rested {
        if scratch.posed.binary_search(&e).is_ok() {
            continue;
        }
        if let Ok((mut tf, _, pose)) = transforms.get_mut(e) {
            let rest = authored_transform(&tf, pose.as_deref());
            if *tf != rest {
                *tf = rest;
            }
        }
        scratch.unposed.push(e);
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
    let mut state: SystemState<(JointQuery, Query<&ChildOf>)> = SystemState::new(world);
    let Ok((mut transforms, parents)) = state.get_mut(world) else {
        return IkOutcome::InvalidInput;
    };
    let mut scratch = IkScratch::default();
    scratch
        .chains
        .extend(chains.iter().map(|c| (Entity::PLACEHOLDER, *c)));
    let outcome = solve_group(&mut scratch, 0, chains.len(), &mut transforms, &parents);
    for (e, pose) in scratch.new_poses.drain(..) {
        if let Ok(mut e) = world.get_entity_mut(e) {
            e.insert(pose);
        }
    }
    if scratch.members.iter().any(|(_, valid)| !valid) {
        IkOutcome::InvalidInput
    } else {
        outcome
    }
}

/// World transform of `entity` composed from local transforms up the hierarchy.
fn world_of(
    entity: Entity,
    transforms: &JointQuery,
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
        let (t, _, _) = transforms.get(e).ok()?;
        world = GlobalTransform::from(*t) * world;
        current = parents.get(e).ok().map(ChildOf::parent);
    }
    Some(world)
}

/// The pose a joint starts this frame's solve from, and its joint.
fn start_pose(transforms: &JointQuery, e: Entity) -> Option<(Transform, Option<Joint>)> {
    let (tf, joint, pose) = transforms.get(e).ok()?;
    Some((authored_transform(tf, pose), joint.copied()))
}

/// Solves chains `start..end` of `scratch.chains` (same root) together. Fills `scratch.members`.
fn solve_group(
    scratch: &mut IkScratch,
    start: usize,
    end: usize,
    transforms: &mut JointQuery,
    parents: &Query<&ChildOf>,
) -> IkOutcome {
    scratch.members.clear();
    scratch.nodes.clear();
    scratch.targets.clear();
    let (root, first) = (scratch.chains[start].1.root, scratch.chains[start].1);
    let params = first.params();
    let parent_world = match parents.get(root) {
        Ok(p) => world_of(p.parent(), transforms, parents),
        Err(_) => Some(GlobalTransform::IDENTITY),
    };
    let (Some(parent_world), Some((root_tf, root_joint))) =
        (parent_world, start_pose(transforms, root))
    else {
        for (e, _) in &scratch.chains[start..end] {
            scratch.members.push((*e, false));
        }
        return IkOutcome::InvalidInput;
    };
    let mut rig = Rig::new(parent_world, &root_tf, root_joint.as_ref());
    scratch.nodes.push((root, root_tf));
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
            if let Some(i) = scratch.nodes.iter().position(|(n, _)| *n == e) {
                parent_index = i;
                continue;
            }
            let Some((tf, joint)) = start_pose(transforms, e) else {
                valid = false;
                break;
            };
            let Some(i) = rig.add(parent_index, &tf, joint.as_ref()) else {
                valid = false;
                break;
            };
            scratch.nodes.push((e, tf));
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
    scratch.posed.extend(scratch.nodes.iter().map(|(e, _)| *e));
    if scratch.targets.is_empty() {
        return IkOutcome::InvalidInput;
    }
    let outcome = solve(
        &mut rig.skeleton,
        &scratch.targets,
        first.solver,
        &params,
        &mut scratch.workspace,
    );
    if outcome == IkOutcome::InvalidInput {
        return outcome;
    }
    for (i, &(e, rest)) in scratch.nodes.iter().enumerate() {
        let mut solved = rest;
        rig.write_back(i, &mut solved);
        let Ok((mut tf, _, pose)) = transforms.get_mut(e) else {
            continue;
        };
        if *tf != solved {
            *tf = solved;
        }
        let new = IkRestPose { rest, solved };
        match pose {
            Some(mut p) => {
                if *p != new {
                    *p = new;
                }
            }
            None => scratch.new_poses.push((e, new)),
        }
    }
    outcome
}
