//! Jacobian methods over a [`Skeleton`]: the Jacobian transpose and damped least squares
//! (Buss 2004, "Introduction to Inverse Kinematics with Jacobian Transpose, Pseudoinverse and
//! Damped Least Squares methods"; Wampler 1986; Nakamura & Hanafusa 1986).
//!
//! The degrees of freedom are the local angles `theta_i` of the revolute nodes that move an end
//! effector, and the extensions `s_i` of the prismatic nodes. For effector `e` below node `i`, in 2D:
//!
//! ```text
//! d p_e / d theta_i = perp(p_e - p_i)          perp(x, y) = (-y, x)
//! d p_e / d s_i     = R_parent(i) * axis_i
//! ```
//!
//! Stacking the effector errors `e_j = t_j - p_j` (each clamped to a length `D_max`, as Buss
//! recommends), one step is
//!
//! * transpose: `dtheta = alpha J^T e` with `alpha = (e . J J^T e) / (J J^T e . J J^T e)`;
//! * damped least squares: `dtheta = J^T (J J^T + lambda^2 I)^-1 e`, solved by Cholesky on the
//!   `2k x 2k` system (`k` effectors), `lambda = damping * reach`.
//!
//! The step is scaled down so that no angle changes by more than `max_angle_step`, then every value
//! is clamped to its joint's limits, and the forward kinematics are redone.
//!
//! A target outside the annulus its links reach (farther than their sum, or nearer than the longest
//! link minus the others) is reported unreachable. On a chain of free joints its closest pose is
//! known in closed form and taken directly (straight towards the target, or the longest link
//! towards it and the others folded back, as in [`crate::fabrik::solve_points`]): there `J` is
//! singular along the chain and the iteration would only creep towards it.

use crate::limits::{JointKind, cmul, rotor};
use crate::skeleton::Skeleton;
use crate::solve::{IkOutcome, IkSolver, IkWorkspace, SolveParams, Target};
use bevy::math::Vec2;

/// Most targets a Jacobian solve accepts (one bit each in a `u64` mask).
pub const MAX_TARGETS: usize = 64;

/// Solves with [`IkSolver::JacobianTranspose`] or [`IkSolver::DampedLeastSquares`] (FABRIK is
/// treated as damped least squares here; use [`crate::solve::solve`] to dispatch). The root stays
/// where it is even when `params.pinned_root` is false.
pub fn solve_skeleton(
    sk: &mut Skeleton,
    targets: &[Target],
    method: IkSolver,
    params: &SolveParams,
    ws: &mut IkWorkspace,
) -> IkOutcome {
    if targets.len() > MAX_TARGETS || !ws.prepare(sk, targets) {
        return IkOutcome::InvalidInput;
    }
    let n = sk.len();
    let k = targets.len();
    let tol = params.tolerance();
    ws.mask.clear();
    ws.mask.resize(n, 0);
    for (j, t) in targets.iter().enumerate() {
        let mut i = t.node;
        loop {
            ws.mask[i] |= 1u64 << j;
            if i == 0 {
                break;
            }
            i = sk.nodes()[i].parent();
        }
    }
    ws.dofs.clear();
    let mut reach = 0.0f32;
    for (i, node) in sk.nodes().iter().enumerate() {
        if !ws.active[i] {
            continue;
        }
        if i > 0 {
            reach += node.joint.length_range(ws.s[i].abs()).1;
        }
        if node.joint.rotates() && ws.drives[i] {
            ws.dofs.push((i, true));
        }
        if i > 0 && node.joint.slides() {
            ws.dofs.push((i, false));
        }
    }
    let unreachable = ws.any_unreachable(sk, targets);
    if unreachable && let Some(t) = crate::fabrik::free_chain_points(sk, targets, true, ws) {
        // A chain of free joints and a target outside its annulus: the minimiser of the error is
        // known in closed form (straight towards a target beyond reach; the longest link towards
        // one in the inner hole, the others folded back along it), see
        // [`crate::fabrik::solve_points`]. Iterating would approach it only slowly, the Jacobian
        // being singular there.
        let out = crate::fabrik::solve_points(&mut ws.pts, &ws.lens, t, tol, 1);
        if out != IkOutcome::InvalidInput {
            crate::fabrik::points_to_angles(sk, ws);
            ws.write_back(sk, true, true);
            return out;
        }
    }
    let mut err = ws.error(targets);
    let m = ws.dofs.len();
    let d_max = (0.25 * reach).max(1e-6);
    let lambda = params.damping.abs() * reach;
    let lambda2 = if lambda.is_finite() {
        lambda * lambda
    } else {
        0.0
    };
    let max_step = if params.max_angle_step.is_finite() && params.max_angle_step > 0.0 {
        params.max_angle_step
    } else {
        0.5
    };
    let mut it = 0;
    while err > tol && it < params.max_iterations && m > 0 {
        // Clamped errors.
        ws.err.clear();
        for t in targets {
            let e = t.position - ws.pos[t.node];
            let l = e.length();
            ws.err.push(if l > d_max { e * (d_max / l) } else { e });
        }
        // Jacobian, column-major: jac[d * k + j] = d p_j / d dof_d.
        ws.jac.clear();
        for &(i, is_angle) in &ws.dofs {
            for (j, t) in targets.iter().enumerate() {
                let col = if ws.mask[i] & (1u64 << j) == 0 {
                    Vec2::ZERO
                } else if is_angle {
                    (ws.pos[t.node] - ws.pos[i]).perp()
                } else {
                    cmul(ws.rot[sk.nodes()[i].parent()], ws.u[i])
                };
                ws.jac.push(col);
            }
        }
        ws.grad.clear();
        match method {
            IkSolver::JacobianTranspose => {
                // g = J^T e, v = J g, alpha = (e . v) / (v . v)
                for d in 0..m {
                    let g: f32 = (0..k).map(|j| ws.jac[d * k + j].dot(ws.err[j])).sum();
                    ws.grad.push(g);
                }
                let mut ev = 0.0f32;
                let mut vv = 0.0f32;
                for j in 0..k {
                    let v: Vec2 = (0..m).map(|d| ws.jac[d * k + j] * ws.grad[d]).sum();
                    ev += ws.err[j].dot(v);
                    vv += v.length_squared();
                }
                let alpha = if vv > 0.0 { ev / vv } else { 0.0 };
                for g in &mut ws.grad {
                    *g *= alpha;
                }
            }
            _ => {
                // (J J^T + lambda^2 I) f = e, dtheta = J^T f
                let r = 2 * k;
                ws.mat.clear();
                ws.mat.resize(r * r, 0.0);
                for a in 0..r {
                    for b in 0..=a {
                        let mut sum = 0.0f32;
                        for d in 0..m {
                            sum += comp(ws.jac[d * k + a / 2], a) * comp(ws.jac[d * k + b / 2], b);
                        }
                        ws.mat[a * r + b] = sum;
                        ws.mat[b * r + a] = sum;
                    }
                    ws.mat[a * r + a] += lambda2.max(1e-12);
                }
                ws.vec.clear();
                for e in &ws.err {
                    ws.vec.push(e.x);
                    ws.vec.push(e.y);
                }
                if !cholesky_solve(&mut ws.mat, &mut ws.vec, r) {
                    break;
                }
                for d in 0..m {
                    let g: f32 = (0..k)
                        .map(|j| ws.jac[d * k + j].dot(Vec2::new(ws.vec[2 * j], ws.vec[2 * j + 1])))
                        .sum();
                    ws.grad.push(g);
                }
            }
        }
        // Limit the largest angle change.
        let mut biggest = 0.0f32;
        for (d, &(_, is_angle)) in ws.dofs.iter().enumerate() {
            if is_angle {
                biggest = biggest.max(ws.grad[d].abs());
            }
        }
        let scale = if biggest > max_step {
            max_step / biggest
        } else {
            1.0
        };
        if !scale.is_finite() || !ws.grad.iter().all(|g| g.is_finite()) {
            break;
        }
        for (d, &(i, is_angle)) in ws.dofs.iter().enumerate() {
            let joint = &sk.nodes()[i].joint;
            let step = ws.grad[d] * scale;
            if is_angle {
                let a = ws.angle[i] + step;
                let a = match joint {
                    JointKind::Revolute { limits: Some(_) } => joint.clamp_angle(a),
                    _ => a,
                };
                ws.angle[i] = a;
                ws.q[i] = rotor(a);
            } else {
                ws.s[i] = joint.clamp_extension(ws.s[i] + step);
            }
        }
        ws.fk(sk);
        err = ws.error(targets);
        it += 1;
    }
    ws.write_back(sk, true, true);
    IkOutcome::classify(it, err, tol, unreachable)
}

/// Component `row % 2` of `v` (x for even rows, y for odd).
#[inline]
fn comp(v: Vec2, row: usize) -> f32 {
    if row.is_multiple_of(2) { v.x } else { v.y }
}

/// Solves `a x = b` in place (`b` becomes `x`) for a symmetric positive definite `n x n` row-major
/// `a`, by Cholesky factorisation. Returns `false` if `a` is not positive definite.
pub(crate) fn cholesky_solve(a: &mut [f32], b: &mut [f32], n: usize) -> bool {
    // a = L L^T, L stored in the lower triangle.
    for j in 0..n {
        let mut d = a[j * n + j];
        for p in 0..j {
            d -= a[j * n + p] * a[j * n + p];
        }
        if d.is_nan() || d <= 0.0 || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for p in 0..j {
                s -= a[i * n + p] * a[j * n + p];
            }
            a[i * n + j] = s / d;
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for p in 0..i {
            s -= a[i * n + p] * b[p];
        }
        b[i] = s / a[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for p in i + 1..n {
            s -= a[p * n + i] * b[p];
        }
        b[i] = s / a[i * n + i];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves_a_small_system() {
        let mut a = vec![4.0, 2.0, 2.0, 3.0];
        let mut b = vec![2.0, 1.0];
        assert!(cholesky_solve(&mut a, &mut b, 2));
        // 4x + 2y = 2, 2x + 3y = 1 -> x = 0.5, y = 0
        assert!((b[0] - 0.5).abs() < 1e-6 && b[1].abs() < 1e-6);
        let mut bad = vec![0.0, 0.0, 0.0, 0.0];
        assert!(!cholesky_solve(&mut bad, &mut [1.0, 1.0], 2));
    }
}
