//! What every solver shares: the settings, the outcome, targets, the reusable workspace, and
//! [`solve`], which dispatches to FABRIK or a Jacobian method.

use crate::limits::{JointKind, angle_of, cmul, cmul_conj, rotor, wrap_angle};
use crate::skeleton::Skeleton;
use bevy::math::Vec2;
use bevy::reflect::{Reflect, std_traits::ReflectDefault};

/// Largest coordinate a solver accepts; beyond it squared distances could overflow `f32`.
pub const MAX_COORDINATE: f32 = 1.0e15;

/// Which algorithm solves a chain or tree.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Reflect)]
#[reflect(Default, Debug, PartialEq, Hash, Clone)]
pub enum IkSolver {
    /// FABRIK (Aristidou & Lasenby 2011): forward and backward reaching over positions.
    #[default]
    Fabrik,
    /// Jacobian transpose: `dtheta = alpha J^T e`, `alpha = (e . J J^T e) / |J J^T e|^2` (Buss 2004).
    JacobianTranspose,
    /// Damped least squares: `dtheta = J^T (J J^T + lambda^2 I)^-1 e` (Buss 2004, Wampler 1986).
    DampedLeastSquares,
}

/// Settings of one solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveParams {
    /// Converged when every end effector is within this distance of its target.
    pub tolerance: f32,
    /// Iteration cap (one FABRIK iteration is a forward and a backward pass; one Jacobian
    /// iteration is one step).
    pub max_iterations: u32,
    /// Whether the root stays where it is. An unpinned root is dragged along (FABRIK's forward
    /// pass only), and for the Jacobian methods its position is left alone as well.
    pub pinned_root: bool,
    /// Damped least squares: `lambda` as a fraction of the reach of the solved links.
    pub damping: f32,
    /// Jacobian methods: the largest change of any joint angle in one step, radians.
    pub max_angle_step: f32,
}

impl Default for SolveParams {
    fn default() -> Self {
        SolveParams {
            tolerance: 1e-3,
            max_iterations: 100,
            pinned_root: true,
            damping: 0.05,
            max_angle_step: 0.5,
        }
    }
}

impl SolveParams {
    /// The tolerance made usable: negative or non-finite becomes `0.0`.
    pub fn tolerance(&self) -> f32 {
        if self.tolerance.is_finite() && self.tolerance > 0.0 {
            self.tolerance
        } else {
            0.0
        }
    }
}

/// What a solve did. The pose is always finite afterwards.
#[derive(Clone, Copy, Debug, PartialEq, Reflect)]
#[reflect(Debug, PartialEq, Clone)]
pub enum IkOutcome {
    /// Every end effector is within the tolerance of its target.
    Converged {
        /// Iterations used (0 when the pose already satisfied the targets).
        iterations: u32,
        /// Largest distance between an end effector and its target.
        error: f32,
    },
    /// A target lies beyond the reach of its links: the chain was stretched straight towards it.
    Unreachable {
        /// Iterations used.
        iterations: u32,
        /// Largest distance between an end effector and its target.
        error: f32,
    },
    /// The iteration cap was hit before converging (for example because joint limits keep the
    /// effector away from the target).
    IterationCap {
        /// Iterations used (the cap).
        iterations: u32,
        /// Largest distance between an end effector and its target.
        error: f32,
    },
    /// A target or the pose was not finite (or absurdly large), or a target named a missing node:
    /// the pose was left unchanged.
    InvalidInput,
}

impl IkOutcome {
    /// The outcome of a solve that stopped after `iterations` with `error`: converged when within
    /// `tolerance`, else unreachable when the targets were out of reach, else stopped at the cap.
    pub fn classify(iterations: u32, error: f32, tolerance: f32, unreachable: bool) -> Self {
        if error <= tolerance {
            IkOutcome::Converged { iterations, error }
        } else if unreachable {
            IkOutcome::Unreachable { iterations, error }
        } else {
            IkOutcome::IterationCap { iterations, error }
        }
    }

    /// Whether the solve converged.
    pub fn is_converged(&self) -> bool {
        matches!(self, IkOutcome::Converged { .. })
    }

    /// Iterations used (0 for [`IkOutcome::InvalidInput`]).
    pub fn iterations(&self) -> u32 {
        match *self {
            IkOutcome::Converged { iterations, .. }
            | IkOutcome::Unreachable { iterations, .. }
            | IkOutcome::IterationCap { iterations, .. } => iterations,
            IkOutcome::InvalidInput => 0,
        }
    }

    /// The final error (`None` for [`IkOutcome::InvalidInput`]).
    pub fn error(&self) -> Option<f32> {
        match *self {
            IkOutcome::Converged { error, .. }
            | IkOutcome::Unreachable { error, .. }
            | IkOutcome::IterationCap { error, .. } => Some(error),
            IkOutcome::InvalidInput => None,
        }
    }
}

/// An end effector and where it should go.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target {
    /// Index of the end-effector node in the [`Skeleton`].
    pub node: usize,
    /// World position to reach.
    pub position: Vec2,
}

impl Target {
    /// Node `node` should reach `position`.
    pub fn new(node: usize, position: Vec2) -> Self {
        Target { node, position }
    }
}

/// Whether `v` is finite and within [`MAX_COORDINATE`].
#[inline]
pub fn usable(v: Vec2) -> bool {
    v.is_finite() && v.x.abs() <= MAX_COORDINATE && v.y.abs() <= MAX_COORDINATE
}

/// Scratch buffers reused across solves so that a solve allocates nothing once warmed up.
#[derive(Clone, Debug, Default)]
pub struct IkWorkspace {
    /// World positions of the nodes.
    pub(crate) pos: Vec<Vec2>,
    /// World rotations (unit complex numbers).
    pub(crate) rot: Vec<Vec2>,
    /// Local rotations (unit complex numbers).
    pub(crate) q: Vec<Vec2>,
    /// Local angles (Jacobian methods).
    pub(crate) angle: Vec<f32>,
    /// Unit offset direction in the parent's frame.
    pub(crate) u: Vec<Vec2>,
    /// Signed extension along `u` (the link length for non-prismatic nodes).
    pub(crate) s: Vec<f32>,
    /// Whether the node lies on a path from a target to the root.
    pub(crate) active: Vec<bool>,
    /// Whether an active child exists (the node's rotation moves an effector).
    pub(crate) drives: Vec<bool>,
    /// Sum and count of targets on each node.
    pub(crate) goal: Vec<Vec2>,
    pub(crate) goal_n: Vec<u32>,
    /// FABRIK: sum and count of the positions proposed for a node by its children.
    pub(crate) acc: Vec<Vec2>,
    pub(crate) acc_n: Vec<u32>,
    /// FABRIK: rotation fit `A_i = sum conj-products`, `W_i = sum of child offsets`.
    pub(crate) fit_a: Vec<Vec2>,
    pub(crate) fit_w: Vec<Vec2>,
    /// Jacobian: bitmask of the targets below each node.
    pub(crate) mask: Vec<u64>,
    /// Jacobian scratch.
    pub(crate) jac: Vec<Vec2>,
    pub(crate) dofs: Vec<(usize, bool)>,
    pub(crate) grad: Vec<f32>,
    pub(crate) err: Vec<Vec2>,
    pub(crate) mat: Vec<f32>,
    pub(crate) vec: Vec<f32>,
    /// Free-chain fast path: node indices root to effector, their points and link lengths.
    pub(crate) path: Vec<usize>,
    pub(crate) pts: Vec<Vec2>,
    pub(crate) lens: Vec<f32>,
}

impl IkWorkspace {
    /// An empty workspace.
    pub fn new() -> Self {
        Self::default()
    }

    /// Validates the input and fills the per-node buffers. Returns `false` for invalid input.
    pub(crate) fn prepare(&mut self, sk: &Skeleton, targets: &[Target]) -> bool {
        let n = sk.len();
        if n == 0 || targets.is_empty() || !sk.is_finite() || !usable(sk.base) {
            return false;
        }
        for t in targets {
            if t.node >= n || !usable(t.position) {
                return false;
            }
        }
        sk.forward_kinematics_into(&mut self.pos, &mut self.rot);
        if !self.pos.iter().all(|p| usable(*p)) {
            return false;
        }
        let reset_v = |v: &mut Vec<Vec2>| {
            v.clear();
            v.resize(n, Vec2::ZERO);
        };
        self.q.clear();
        self.angle.clear();
        self.u.clear();
        self.s.clear();
        for node in sk.nodes() {
            self.q.push(rotor(node.angle));
            self.angle.push(node.angle);
            let (u, s) = match node.joint {
                JointKind::Prismatic { axis, .. } => {
                    (axis, node.joint.clamp_extension(node.offset.dot(axis)))
                }
                _ => {
                    let l = node.offset.length();
                    if l > 0.0 {
                        (node.offset / l, l)
                    } else {
                        (Vec2::X, 0.0)
                    }
                }
            };
            self.u.push(u);
            self.s.push(s);
        }
        self.active.clear();
        self.active.resize(n, false);
        self.drives.clear();
        self.drives.resize(n, false);
        self.goal_n.clear();
        self.goal_n.resize(n, 0);
        reset_v(&mut self.goal);
        reset_v(&mut self.acc);
        reset_v(&mut self.fit_a);
        reset_v(&mut self.fit_w);
        self.acc_n.clear();
        self.acc_n.resize(n, 0);
        for t in targets {
            self.goal[t.node] += t.position;
            self.goal_n[t.node] += 1;
            let mut i = t.node;
            while i != 0 && !self.active[i] {
                self.active[i] = true;
                let p = sk.nodes()[i].parent();
                self.drives[p] = true;
                i = p;
            }
            self.active[0] = true;
        }
        for i in 0..n {
            if self.goal_n[i] > 1 {
                self.goal[i] /= self.goal_n[i] as f32;
                self.goal_n[i] = 1;
            }
        }
        true
    }

    /// Largest distance between a target's node and the target.
    pub(crate) fn error(&self, targets: &[Target]) -> f32 {
        targets
            .iter()
            .map(|t| self.pos[t.node].distance(t.position))
            .fold(0.0, f32::max)
    }

    /// Whether some target lies outside the annulus its links can reach from the root: farther
    /// than the sum of their longest lengths, or nearer than the inner radius
    /// `max_i (min_i + max_i) - sum_j max_j` (a link whose shortest length exceeds the longest
    /// lengths of all the others together; the reachable distances of free links with length
    /// ranges `[min_i, max_i]` form that annulus, and joint limits only shrink it).
    pub(crate) fn any_unreachable(&self, sk: &Skeleton, targets: &[Target]) -> bool {
        targets.iter().any(|t| {
            let (mut total, mut widest) = (0.0f32, 0.0f32);
            let mut i = t.node;
            while i != 0 && i < sk.len() {
                let n = &sk.nodes()[i];
                let (lo, hi) = n.joint.length_range(n.offset.length());
                total += hi;
                widest = widest.max(lo + hi);
                i = n.parent();
            }
            let inner = widest - total;
            let dist = self.pos[0].distance(t.position);
            dist > total * (1.0 + 1e-6) + 1e-9 || dist < inner * (1.0 - 1e-6) - 1e-9
        })
    }

    /// Recomputes world positions and rotations from the local values (`q`, `u`, `s`).
    pub(crate) fn fk(&mut self, sk: &Skeleton) {
        self.rot[0] = cmul(rotor(sk.base_angle), self.q[0]);
        for (i, node) in sk.nodes().iter().enumerate().skip(1) {
            let p = node.parent();
            let pr = self.rot[p];
            self.pos[i] = self.pos[p] + cmul(pr, self.u[i]) * self.s[i];
            self.rot[i] = cmul(pr, self.q[i]);
        }
    }

    /// Copies the solved local values back into the skeleton (only the nodes that were solved).
    /// Angles keep their winding: the new angle is the old one plus the wrapped difference.
    pub(crate) fn write_back(&self, sk: &mut Skeleton, pinned_root: bool, from_angles: bool) {
        if !pinned_root && usable(self.pos[0]) {
            sk.base = self.pos[0];
        }
        for (i, node) in sk.nodes_mut().iter_mut().enumerate() {
            if !self.active[i] {
                continue;
            }
            match node.joint {
                JointKind::Revolute { .. } if self.drives[i] => {
                    let new = if from_angles {
                        self.angle[i]
                    } else {
                        angle_of(self.q[i])
                    };
                    let a = node.angle + wrap_angle(new - node.angle);
                    if a.is_finite() {
                        node.angle = a;
                    }
                }
                JointKind::Prismatic { axis, .. } if i > 0 => {
                    let o = axis * self.s[i];
                    if usable(o) {
                        node.offset = o;
                    }
                }
                _ => {}
            }
        }
    }

    /// Local rotation `q` of node `i` whose world rotation should be `want`, with the joint's
    /// limits applied, given the parent's world rotation `parent`.
    #[inline]
    pub(crate) fn limited_local(joint: &JointKind, want: Vec2, parent: Vec2) -> Vec2 {
        let q = cmul_conj(want, parent).normalize_or(Vec2::X);
        match joint {
            JointKind::Revolute {
                limits: Some((lo, hi)),
            } => {
                let a = angle_of(q);
                let c = crate::limits::clamp(a, *lo, *hi);
                if c == a { q } else { rotor(c) }
            }
            _ => q,
        }
    }
}

/// Solves `skeleton` so that each target's node reaches its position, with the chosen method,
/// writing the solved local angles (and prismatic offsets, and the root's position if unpinned)
/// back into it. Nodes that are not on a path from a target to the root are left alone.
pub fn solve(
    skeleton: &mut Skeleton,
    targets: &[Target],
    solver: IkSolver,
    params: &SolveParams,
    workspace: &mut IkWorkspace,
) -> IkOutcome {
    let run_with = |solver: IkSolver, sk: &mut Skeleton, ws: &mut IkWorkspace| match solver {
        IkSolver::Fabrik => crate::fabrik::solve_skeleton(sk, targets, params, ws),
        IkSolver::JacobianTranspose | IkSolver::DampedLeastSquares => {
            crate::jacobian::solve_skeleton(sk, targets, solver, params, ws)
        }
    };
    let limited = skeleton
        .nodes()
        .iter()
        .any(|n| matches!(n.joint, JointKind::Revolute { limits: Some(_) }));
    if !limited {
        return run_with(solver, skeleton, workspace);
    }
    // A limit can hold a solver at the end of its range: a one-way elbow that starts straight
    // (at its limit) is pushed the wrong way by every pass and clamped back, and FABRIK's
    // clamped backward pass can stall far from a reachable target. When the first solve does
    // not converge, solve again from every limited joint at the middle of its range, then at its
    // far end (with damped least squares, which steps in joint space where the limits live, when
    // FABRIK stalled), and keep the best pose. The starts depend only on the input, so the result
    // does too.
    let start = skeleton.clone();
    let first = run_with(solver, skeleton, workspace);
    if first.is_converged() || first == IkOutcome::InvalidInput {
        return first;
    }
    let retry = match solver {
        IkSolver::Fabrik => IkSolver::DampedLeastSquares,
        other => other,
    };
    let mut best = first;
    // Every limited joint at the middle of its range, then at the end of its range farthest from
    // where it started.
    for far in [false, true] {
        let mut sk = start.clone();
        for node in sk.nodes_mut() {
            if let JointKind::Revolute {
                limits: Some((lo, hi)),
            } = node.joint
            {
                node.angle = match far {
                    false => 0.5 * (lo + hi),
                    true if (node.angle - lo).abs() > (node.angle - hi).abs() => lo,
                    true => hi,
                };
            }
        }
        let out = run_with(retry, &mut sk, workspace);
        let better = match (out.error(), best.error()) {
            _ if out.is_converged() => true,
            (Some(b), Some(a)) => b < a,
            _ => false,
        };
        if better {
            *skeleton = sk;
            best = out;
            if out.is_converged() {
                break;
            }
        }
    }
    best
}
