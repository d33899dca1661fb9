//! IK handle tool: drag an end effector (a shape hanging from a chain of parents) and the chain
//! follows, solved with inverse kinematics on every move. The chain runs from the effector up to
//! its top-level ancestor (the root); a pinned root keeps its position (it may still turn).
//!
//! The tool solves on demand with the pure solvers of `inbetween_ik` ([`inbetween_ik::solve`]),
//! warm-started from the last previewed pose, previews the joints' local transforms live and
//! records one `SetTransforms` of every joint on release; Escape puts the chain back. The
//! document's own chains (`IkChain`s) are solved by `IkPlugin` every frame, in the editor as in
//! a game.
//!
//! The skeleton is read from the local transforms, and the solved pose written back, by
//! `inbetween_ik::Rig`, the conversion `IkPlugin` uses.

use bevy::prelude::*;
use inbetween_ik::{IkOutcome, IkSolver, IkWorkspace, Joint, Rig, SolveParams, Target};
use inbetween_shapes::ShapeId;

use super::{ActiveTool, ShapeQuery, Tool, ancestors, entity_of, topmost_at, world_affine};
use crate::edit_session::EditSession;
use crate::history::{Change, EditorCommand, SubmitCommand};
use crate::input::{PointerEvent, PointerKind};
use crate::selection::Selection;

/// How the IK handle solves (tool settings, not document data).
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct IkToolSettings {
    /// The algorithm (FABRIK by default).
    pub solver: IkSolver,
    /// Whether the chain's root keeps its position.
    pub pinned_root: bool,
    /// Converged when the effector's pivot is this close to the target, world units.
    pub tolerance: f32,
    /// Iteration cap per pointer move.
    pub max_iterations: u32,
}

impl Default for IkToolSettings {
    fn default() -> Self {
        Self {
            solver: IkSolver::Fabrik,
            pinned_root: true,
            tolerance: 1e-2,
            max_iterations: 200,
        }
    }
}

/// The solvers offered in the settings, with their names.
pub const SOLVERS: [(IkSolver, &str); 3] = [
    (IkSolver::Fabrik, "FABRIK"),
    (IkSolver::JacobianTranspose, "Jacobian transpose"),
    (IkSolver::DampedLeastSquares, "Damped least squares"),
];

/// One joint of the dragged chain, root first.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainLink {
    /// The shape.
    pub id: ShapeId,
    /// Its local transform before the drag.
    pub original: Transform,
    /// How it may move.
    pub joint: Option<Joint>,
}

/// State of the IK handle tool.
#[derive(Resource, Default, Debug, Clone, PartialEq)]
pub enum IkHandleTool {
    /// Waiting for a press on an end effector.
    #[default]
    Ready,
    /// Dragging an effector.
    Dragging {
        /// The chain, root first, effector last.
        chain: Vec<ChainLink>,
        /// Effector pivot minus the press point: the pivot follows the pointer at this offset.
        grab: Vec2,
        /// The last previewed local transforms, one per link.
        current: Vec<Transform>,
        /// Where the effector is asked to go.
        target: Vec2,
        /// What the last solve did.
        outcome: Option<IkOutcome>,
        /// The drag's preview.
        edit: EditSession,
    },
}

/// Solves a top-level chain (`pose[0]` the root's transform, each next one the local transform of
/// the child of the previous) so that the last pivot reaches `target`, and returns the new local
/// transforms. Only rotations (and prismatic slides, and the root's position when unpinned)
/// change. `None` when the input is unusable (the pose is then kept).
pub fn solve_chain(
    chain: &[ChainLink],
    pose: &[Transform],
    target: Vec2,
    settings: &IkToolSettings,
    workspace: &mut IkWorkspace,
) -> Option<(Vec<Transform>, IkOutcome)> {
    let (root, rest) = pose.split_first()?;
    if chain.len() != pose.len() || rest.is_empty() || !target.is_finite() {
        return None;
    }
    // The plugin's own conversion, so the tool and a game pose a chain alike.
    let mut rig = Rig::new(GlobalTransform::IDENTITY, root, chain[0].joint.as_ref());
    for (i, t) in rest.iter().enumerate() {
        rig.add(i, t, chain[i + 1].joint.as_ref())?;
    }
    let params = SolveParams {
        tolerance: settings.tolerance,
        max_iterations: settings.max_iterations,
        pinned_root: settings.pinned_root,
        ..SolveParams::default()
    };
    let effector = rig.skeleton.last();
    let outcome = inbetween_ik::solve(
        &mut rig.skeleton,
        &[Target::new(effector, target)],
        settings.solver,
        &params,
        workspace,
    );
    if outcome == IkOutcome::InvalidInput || !rig.skeleton.is_finite() {
        return None;
    }
    let mut out = pose.to_vec();
    for (i, t) in out.iter_mut().enumerate() {
        rig.write_back(i, t);
    }
    Some((out, outcome))
}

/// The chain's links set to `pose`; with `only_moved`, only the links it moves (a preview sets
/// every link, so that one back where it began is put back too).
fn changes(chain: &[ChainLink], pose: &[Transform], only_moved: bool) -> EditorCommand {
    EditorCommand::SetTransforms(
        chain
            .iter()
            .zip(pose)
            .filter(|(l, t)| !only_moved || l.original != **t)
            .map(|(l, t)| Change {
                id: l.id,
                before: l.original,
                after: *t,
            })
            .collect(),
    )
}

/// The chain from the top-level ancestor of `effector` down to it; `None` for a top-level shape.
fn chain_of(
    shapes: &ShapeQuery,
    joints: &Query<&Joint>,
    effector: Entity,
) -> Option<Vec<ChainLink>> {
    let mut entities = ancestors(shapes, effector);
    if entities.is_empty() {
        return None;
    }
    entities.reverse();
    entities.push(effector);
    entities
        .into_iter()
        .map(|e| {
            let (_, id, _, t, _) = shapes.get(e).ok()?;
            Some(ChainLink {
                id: *id,
                original: *t,
                joint: joints.get(e).ok().copied(),
            })
        })
        .collect()
}

/// Runs the IK handle tool.
pub fn run_ik_tool(
    mut state: ResMut<IkHandleTool>,
    mut events: MessageReader<PointerEvent>,
    shapes: ShapeQuery,
    joints: Query<&Joint>,
    settings: Res<IkToolSettings>,
    mut selection: ResMut<Selection>,
    active: Res<ActiveTool>,
    mut workspace: Local<IkWorkspace>,
    mut submit: MessageWriter<SubmitCommand>,
) {
    // Escape, another tool, undo and redo abandon the drag through `cancel_all`, with every
    // other gesture.
    if active.0 != Tool::IkHandle {
        events.clear();
        return;
    }
    for event in events.read() {
        let p = event.world;
        let next = match (event.kind, std::mem::take(&mut *state)) {
            (PointerKind::Press, _) => {
                let hit = topmost_at(&shapes, p);
                match hit.and_then(|id| Some((id, entity_of(&shapes, id)?))) {
                    Some((id, e)) => {
                        selection.set_single(id);
                        match chain_of(&shapes, &joints, e) {
                            Some(chain) => {
                                let pivot = world_affine(&shapes, e).translation;
                                IkHandleTool::Dragging {
                                    current: chain.iter().map(|l| l.original).collect(),
                                    chain,
                                    grab: pivot - p,
                                    target: pivot,
                                    outcome: None,
                                    edit: EditSession::default(),
                                }
                            }
                            None => IkHandleTool::Ready,
                        }
                    }
                    None => {
                        selection.clear();
                        IkHandleTool::Ready
                    }
                }
            }
            (
                PointerKind::Move,
                IkHandleTool::Dragging {
                    chain,
                    grab,
                    current,
                    target,
                    outcome,
                    mut edit,
                },
            ) => {
                let goal = p + grab;
                match solve_chain(&chain, &current, goal, &settings, &mut workspace) {
                    Some((pose, result)) => {
                        submit.write(edit.preview(changes(&chain, &pose, false)));
                        IkHandleTool::Dragging {
                            chain,
                            grab,
                            current: pose,
                            target: goal,
                            outcome: Some(result),
                            edit,
                        }
                    }
                    None => IkHandleTool::Dragging {
                        chain,
                        grab,
                        current,
                        target,
                        outcome,
                        edit,
                    },
                }
            }
            (
                PointerKind::Release,
                IkHandleTool::Dragging {
                    chain,
                    current,
                    mut edit,
                    ..
                },
            ) => {
                if chain.iter().zip(&current).any(|(l, t)| l.original != *t) {
                    submit.write(edit.commit(changes(&chain, &current, true)));
                }
                IkHandleTool::Ready
            }
            (_, other) => other,
        };
        *state = next;
    }
}

impl super::ToolState for IkHandleTool {
    fn cancel(&mut self, restore: &mut Vec<SubmitCommand>) -> bool {
        cancel(self, restore)
    }
}

/// Escape: puts the chain back as it was before the drag. Returns true if a drag was in progress.
pub fn cancel(state: &mut IkHandleTool, submit: &mut Vec<SubmitCommand>) -> bool {
    match std::mem::take(state) {
        IkHandleTool::Dragging { mut edit, .. } => {
            edit.cancel_into(submit);
            true
        }
        IkHandleTool::Ready => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn link(id: u64, t: Transform) -> ChainLink {
        ChainLink {
            id: ShapeId(id),
            original: t,
            joint: None,
        }
    }

    /// World pivots of a chain pose (uniform scales), by composing the local transforms.
    fn pivots(pose: &[Transform]) -> Vec<Vec2> {
        let mut world = GlobalTransform::IDENTITY;
        pose.iter()
            .map(|t| {
                world = world * GlobalTransform::from(*t);
                world.translation().truncate()
            })
            .collect()
    }

    #[test]
    fn every_solver_reaches_and_keeps_lengths() {
        let pose = vec![
            Transform::from_xyz(0.0, 0.0, 1.0),
            Transform::from_xyz(100.0, 0.0, 0.0),
            Transform::from_xyz(80.0, 0.0, 0.0),
        ];
        let chain: Vec<ChainLink> = pose
            .iter()
            .enumerate()
            .map(|(i, t)| link(i as u64, *t))
            .collect();
        for (solver, _) in SOLVERS {
            let settings = IkToolSettings {
                solver,
                ..IkToolSettings::default()
            };
            let target = Vec2::new(60.0, 120.0);
            let mut ws = IkWorkspace::new();
            let mut current = pose.clone();
            // A few moves, as during a drag (warm starts).
            for _ in 0..20 {
                current = solve_chain(&chain, &current, target, &settings, &mut ws)
                    .unwrap()
                    .0;
            }
            let p = pivots(&current);
            assert!(p[2].distance(target) < 0.05, "{solver:?}: {}", p[2]);
            assert!((p[1].distance(p[0]) - 100.0).abs() < 1e-3);
            assert!((p[2].distance(p[1]) - 80.0).abs() < 1e-3);
        }
    }

    #[test]
    fn unreachable_targets_stretch_and_stay_finite() {
        let pose = vec![
            Transform::default(),
            Transform::from_xyz(50.0, 0.0, 0.0),
            Transform::from_xyz(50.0, 0.0, 0.0),
        ];
        let chain: Vec<ChainLink> = pose
            .iter()
            .enumerate()
            .map(|(i, t)| link(i as u64, *t))
            .collect();
        let far = Vec2::new(0.0, 1000.0);
        let (out, outcome) = solve_chain(
            &chain,
            &pose,
            far,
            &IkToolSettings::default(),
            &mut IkWorkspace::new(),
        )
        .unwrap();
        assert!(matches!(outcome, IkOutcome::Unreachable { .. }));
        let p = pivots(&out);
        assert!((p[2] - Vec2::new(0.0, 100.0)).length() < 1e-2, "{p:?}");
        assert!(
            solve_chain(
                &chain,
                &pose,
                Vec2::NAN,
                &IkToolSettings::default(),
                &mut IkWorkspace::new()
            )
            .is_none()
        );
    }
}
