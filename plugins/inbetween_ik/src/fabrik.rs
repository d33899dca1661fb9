//! FABRIK, Forward And Backward Reaching Inverse Kinematics (Aristidou & Lasenby 2011,
//! "FABRIK: A fast, iterative solver for the Inverse Kinematics problem", Graphical Models 73(5)).
//!
//! For joints `p_0..p_n` with link lengths `d_i = |p_{i+1} - p_i|` and target `t`:
//!
//! * reachability: the tip can reach the distances `r_in <= |t - p_0| <= sum d_i` from the root,
//!   with `r_in = max(0, d_max - (sum d_i - d_max))` (a link longer than all the others together
//!   leaves a hole). Beyond reach the chain is laid straight along `t - p_0`; in the hole the
//!   longest link points at the target and the others fold back along it, so the tip is at
//!   `p_0 + r_in (t - p_0) / |t - p_0|`. Both are the closest poses, reported as
//!   [`IkOutcome::Unreachable`]. Within the tolerance of either edge these same poses are within
//!   the tolerance of the target and are returned at once as converged;
//! * forward reaching: `p_n = t`, then for `i = n-1..0`:
//!   `p_i = p_{i+1} + d_i (p_i - p_{i+1}) / |p_i - p_{i+1}|`;
//! * backward reaching: `p_0 = b` (the original root), then for `i = 0..n-1`:
//!   `p_{i+1} = p_i + d_i (p_{i+1} - p_i) / |p_{i+1} - p_i|`;
//! * repeat until `|p_n - t| <= tolerance` or the iteration cap.
//!
//! [`solve_points`] is that loop over a plain slice of points (no joint limits, no allocation; the
//! crowd and benchmark path). It closes the last two links by the law of cosines once the tip is
//! close, and when the error shrinks too slowly for the iterations left (linear convergence near
//! the edges of the annulus, where the chain is nearly straight or nearly folded) it closes the
//! gap by scaling the bends of the pose reached (see `scale_bend` in the source). [`solve_skeleton`] solves a [`Skeleton`] tree with joint kinds:
//!
//! * several end effectors (paper, section 4.2): in the forward pass each node's new position is
//!   the **centroid** of the positions proposed by its active children (and its own target, if it
//!   has one), so sub-bases are shared; the backward pass runs from the root out to every effector;
//! * joint limits in 2D: in the backward pass a node's world rotation is the least-squares fit that
//!   turns its child offsets `w_c` onto the reached directions,
//!   `R_i ∝ sum_c (p_c - p_i) conj(w_c)` (complex numbers), and its local angle is clamped to the
//!   joint's limits before the children are placed, so the result always respects the limits;
//! * prismatic nodes stretch: the forward pass keeps their current extension, the backward pass
//!   projects the reached position onto the slide axis and clamps it to the joint's limits;
//! * warm start: the solve starts from the skeleton's current pose;
//! * collinear starts (a straight chain pointing at, or away from, the target) are a fixed point of
//!   the plain iteration; when an iteration makes no progress on a collinear pose, the chain is
//!   bent slightly and the solve goes on.

use crate::limits::{JointKind, cmul, cmul_conj, rotor};
use crate::skeleton::Skeleton;
use crate::solve::{IkOutcome, IkWorkspace, SolveParams, Target, usable};
use bevy::math::Vec2;

/// Angle by which a stalled collinear pose is bent, radians per link.
const BEND: f32 = 0.3;

/// Solves one open chain of points with FABRIK, no joint limits. `points[0]` is the root and never
/// moves; `lengths[i]` is the length of the link from `points[i]` to `points[i + 1]` (so it needs
/// `points.len() - 1` values). Link lengths are kept exactly (to rounding). Allocation-free.
///
/// Once the tip is within [`DEFAULT_FINISH`] of the last link's length from the target, the last
/// two links are closed analytically (see [`solve_points_with`]): only `p_{n-1}` moves, by about
/// that distance at most, from the pose FABRIK had reached (plain FABRIK would go on iterating
/// from there, so the two final poses can differ by more).
///
/// Targets outside the reachable annulus (see the module docs) get the closest pose in closed form
/// and [`IkOutcome::Unreachable`]; targets within `tolerance` of its edges get the same poses,
/// converged in one iteration. When the error falls too slowly for the iterations left, the pose
/// is finished by scaling its bends: a one-parameter family of poses with the same lengths, from
/// the straight pose through the current one (or from the current pose to a folded one), is
/// searched by safeguarded Newton steps for the one whose tip is `|t - p_0|` from the root, then
/// turned about the root onto the target.
///
/// Invalid input (non-finite target or points, negative or non-finite lengths, too few lengths)
/// returns [`IkOutcome::InvalidInput`] and leaves the points unchanged.
pub fn solve_points(
    points: &mut [Vec2],
    lengths: &[f32],
    target: Vec2,
    tolerance: f32,
    max_iterations: u32,
) -> IkOutcome {
    solve_points_with(
        points,
        lengths,
        target,
        tolerance,
        max_iterations,
        DEFAULT_FINISH,
    )
}

/// The default `finish` of [`solve_points`]: a tenth of the last link's length.
pub const DEFAULT_FINISH: f32 = 0.1;

/// [`solve_points`] with the closed-form finish made explicit: after a backward pass, if the tip is
/// within `finish * d_{n-1}` of the target and the target lies within reach of the last two links
/// from `p_{n-2}`, then `p_{n-1}` is placed by the law of cosines (the two-link solution on the
/// side of the current `p_{n-1}`):
///
/// ```text
/// v = t - p_{n-2},  x = (|v|^2 + d_{n-2}^2 - d_{n-1}^2) / (2 |v|),  h = sqrt(d_{n-2}^2 - x^2)
/// p_{n-1} = p_{n-2} + x v/|v| +- h perp(v/|v|)
/// ```
///
/// which puts the tip on the target (for two links it is applied after the first pass, being the
/// whole solution). FABRIK converges linearly, and this removes its slow tail of small
/// corrections. `finish = 0.0` is plain FABRIK (no law-of-cosines step and no bend scaling; the
/// closed-form reachability cases above still apply).
pub fn solve_points_with(
    points: &mut [Vec2],
    lengths: &[f32],
    target: Vec2,
    tolerance: f32,
    max_iterations: u32,
    finish: f32,
) -> IkOutcome {
    let n = points.len();
    if n == 0 || lengths.len() + 1 < n || !usable(target) {
        return IkOutcome::InvalidInput;
    }
    let tip = n - 1;
    let lengths = &lengths[..tip];
    let (mut total, mut longest, mut k) = (0.0f32, 0.0f32, 0);
    for (i, &l) in lengths.iter().enumerate() {
        if !(0.0..=crate::solve::MAX_COORDINATE).contains(&l) {
            return IkOutcome::InvalidInput;
        }
        total += l;
        if l > longest {
            (longest, k) = (l, i);
        }
    }
    if !points.iter().all(|p| usable(*p)) {
        return IkOutcome::InvalidInput;
    }
    let tol = if tolerance.is_finite() && tolerance > 0.0 {
        tolerance
    } else {
        0.0
    };
    let base = points[0];
    let to_target = target - base;
    let dist = to_target.length();
    let tol2 = tol * tol;
    let mut err2 = (points[tip] - target).length_squared();
    if err2 <= tol2 {
        return IkOutcome::Converged {
            iterations: 0,
            error: err2.sqrt(),
        };
    }
    // Reachable distances from the root: the annulus `inner..=total`, `inner` = longest link
    // minus the sum of the others (when positive).
    let inner = (longest - (total - longest)).max(0.0);
    let dir = || {
        to_target
            .try_normalize()
            .or_else(|| (points[tip] - base).try_normalize())
            .unwrap_or(Vec2::X)
    };
    if dist >= total - tol {
        // Beyond reach, or within the tolerance of it: the straight pose towards the target (the
        // FABRIK optimum beyond reach; within `tol` of the target otherwise).
        lay_out(points, lengths, dir(), None);
        let err = points[tip].distance(target);
        if err <= tol || dist > total {
            return IkOutcome::classify(1, err, tol, true);
        }
    } else if inner > 0.0 && dist <= inner + tol {
        // In the inner hole, or within the tolerance of its edge: the longest link points at the
        // target and the others fold back along it, the tip at `base + dir * inner`, the closest
        // reachable point.
        lay_out(points, lengths, dir(), Some(k));
        let err = points[tip].distance(target);
        if err <= tol || dist < inner {
            return IkOutcome::classify(1, err, tol, true);
        }
    }
    err2 = (points[tip] - target).length_squared();
    if err2 > tol2 && collinear_start(points[tip] - base, to_target) && collinear(points, target) {
        // A straight chain on the target's line would fold onto the line; bend it first.
        bend(points, lengths);
        err2 = (points[tip] - target).length_squared();
    }
    if err2 <= tol2 {
        return IkOutcome::Converged {
            iterations: 0,
            error: err2.sqrt(),
        };
    }
    let last = lengths[tip - 1];
    let finish_radius = if finish.is_finite() && finish > 0.0 {
        if tip == 2 {
            // Two links: the law of cosines is the whole solution.
            f32::INFINITY
        } else {
            finish * last
        }
    } else {
        0.0
    };
    let scaling = finish.is_finite() && finish > 0.0 && tol > 0.0;
    if tip == 1 {
        // One link reaches only the circle of its length: point it at the target.
        let d = target - base;
        let dist = d.length();
        place_tip(points, d, dist, last);
        let err = points[1].distance(target);
        return IkOutcome::classify(1, err, tol, false);
    }
    // After a backward pass the tip lies on the ray from p_{n-1} towards the target (the target was
    // its previous position), so with `d = t - p_{n-1}` its error is `| |d| - d_{n-1} |`, and the
    // next forward pass starts with `p_{n-1} = t - d d_{n-1} / |d|`: one distance serves the
    // backward pass's last step, the convergence test and the forward pass's first step, and the
    // tip itself is written only once, at the end.
    let mut d = target - points[tip - 1];
    let mut dist_last = d.length();
    let mut err = err2.sqrt();
    let mut first = true;
    let mut bends = 0;
    let mut rescues = 0;
    let mut it = 0;
    while it < max_iterations {
        // Forward reaching: the tip goes to the target and drags the rest; the root's own new
        // position is not needed because the backward pass puts it back at `base`.
        let mut next = if first {
            // The tip was not yet on the ray: place p_{n-1} from the target directly.
            let e = points[tip - 1] - target;
            let l2 = e.length_squared();
            if l2 > 1e-30 {
                target + e * (last / l2.sqrt())
            } else {
                target + Vec2::new(0.0, last)
            }
        } else if dist_last > 1e-15 {
            target - d * (last / dist_last)
        } else {
            target + Vec2::new(0.0, last)
        };
        first = false;
        points[tip - 1] = next;
        for (p, &l) in points[1..tip - 1]
            .iter_mut()
            .zip(&lengths[1..tip - 1])
            .rev()
        {
            next = reach(*p, next, l);
            *p = next;
        }
        // Backward reaching from the root, up to p_{n-1}.
        let mut prev = base;
        for (p, &l) in points[1..tip].iter_mut().zip(&lengths[..tip - 1]) {
            prev = reach(*p, prev, l);
            *p = prev;
        }
        it += 1;
        d = target - prev;
        dist_last = d.length();
        let mut e = (dist_last - last).abs();
        if e > tol && e <= finish_radius {
            let a = points[tip - 2];
            let l1 = lengths[tip - 2];
            let v = target - a;
            let dv = v.length();
            if dv > 1e-12 && dv <= l1 + last && dv >= (l1 - last).abs() {
                let x = (dv * dv + l1 * l1 - last * last) / (2.0 * dv);
                let h = (l1 * l1 - x * x).max(0.0).sqrt();
                let u = v / dv;
                let side = if v.perp_dot(prev - a) >= 0.0 { h } else { -h };
                let elbow = a + u * x + u.perp() * side;
                if elbow.is_finite() {
                    points[tip - 1] = elbow;
                    d = target - elbow;
                    dist_last = d.length();
                    e = (dist_last - last).abs();
                }
            }
        }
        if e <= tol {
            // Confirm on the placed tip (rounding may differ from the formula by an ulp or two).
            place_tip(points, d, dist_last, last);
            let actual = points[tip].distance(target);
            if actual <= tol {
                return IkOutcome::Converged {
                    iterations: it,
                    error: actual,
                };
            }
        }
        if e >= err && bends < 4 {
            // No progress: a collinear pose is a fixed point. Bend it and go on.
            place_tip(points, d, dist_last, last);
            if collinear(points, target) {
                bend(points, lengths);
                bends += 1;
                first = true;
                err = points[tip].distance(target);
                continue;
            }
        }
        if scaling && rescues < 2 && it >= 3 && too_slow(e, err, tol, max_iterations - it) {
            // Linear convergence too slow for the iterations left: close the gap by scaling the
            // pose's bend instead (see `scale_bend`).
            rescues += 1;
            place_tip(points, d, dist_last, last);
            if scale_bend(points, lengths, target, dist, tol) {
                let actual = points[tip].distance(target);
                if actual <= tol {
                    return IkOutcome::Converged {
                        iterations: it,
                        error: actual,
                    };
                }
            }
            first = true;
            err = points[tip].distance(target);
            continue;
        }
        err = e;
    }
    if !first {
        place_tip(points, d, dist_last, last);
        err = points[tip].distance(target);
    }
    IkOutcome::classify(it, err, tol, false)
}

/// Whether an error going from `prev` to `e` per iteration, linearly, needs more than `left`
/// iterations to reach `tol`.
#[inline]
fn too_slow(e: f32, prev: f32, tol: f32, left: u32) -> bool {
    if e <= tol {
        return false;
    }
    if e >= prev {
        return true;
    }
    // e * (e / prev)^left > tol
    (left as f32) * (e / prev).ln() > (tol / e).ln()
}

/// Writes the collinear pose along `dir` from `points[0]`: every link along `dir`, or, with
/// `Some(k)`, link `k` along `dir` and every other link against it.
fn lay_out(points: &mut [Vec2], lengths: &[f32], dir: Vec2, fold: Option<usize>) {
    let mut p = points[0];
    for (i, &l) in lengths.iter().enumerate() {
        let s = match fold {
            Some(k) if k != i => -l,
            _ => l,
        };
        p += dir * s;
        points[i + 1] = p;
    }
}

/// The bend-scaling finish. With the link directions `u_i` of the current pose, the bends
/// `phi_i = angle(u_i conj(u_{i-1}))` and `Phi_i = phi_1 + .. + phi_i` (so `u_i = u_0 rot(Phi_i)`),
/// a one-parameter family of poses with the same link lengths
///
/// ```text
/// u_i(s) = u_0 rot(a_i + s b_i),   T(s) = sum_i d_i u_i(s),   f(s) = |T(s)|
/// ```
///
/// is searched for `f(s) = |t - p_0|`. When the tip is no farther from the root than the target,
/// `a_i = 0, b_i = Phi_i`: straight at `s = 0` (`f = sum d_i`), the current pose at `s = 1`, the
/// bends scaled by `s`. Otherwise `a_i = Phi_i` and `b_i = F_i - Phi_i`, from the current pose to a
/// folded one at `s = 1`: the longest link `k` keeps its direction (`F_k = Phi_k`) and every other
/// link lies along or against it (`F_i = Phi_k` or `Phi_k + pi`, the representative nearest
/// `Phi_i`), against it while the running sum `d_k +- ..` is positive, so the folded tip is at
/// most `max(inner radius, longest link)` from the root. Either way `f - |t - p_0|` changes sign on
/// `[0, 1]`, and a root is found by Newton steps (`f' = T . sum_i d_i b_i perp(u_i(s)) / f`)
/// safeguarded by bisection. The pose is then turned about the root so that `T(s)` points at the
/// target: the tip lands on it up to `|f(s) - |t - p_0||`, and the lengths are kept. Returns
/// whether the points were rewritten (they are unchanged otherwise).
fn scale_bend(points: &mut [Vec2], lengths: &[f32], target: Vec2, dist: f32, tol: f32) -> bool {
    let base = points[0];
    let tip = points.len() - 1;
    let goal = 0.5 * tol;
    let folding = points[tip].distance(base) > dist;
    let (mut longest, mut k) = (0.0f32, 0);
    for (i, &l) in lengths.iter().enumerate() {
        if l > longest {
            (longest, k) = (l, i);
        }
    }
    let phi_k = if folding {
        directions(points).take(k + 1).map(|(_, phi)| phi).sum()
    } else {
        0.0
    };
    let fam = Family {
        folding,
        k,
        phi_k,
        longest,
    };
    let g = |s: f32| -> (f32, f32, Vec2) {
        let (t, dt) = fam.sum(points, lengths, s);
        let f = t.length();
        let df = if f > 1e-20 { t.dot(dt) / f } else { 0.0 };
        (f - dist, df, t)
    };
    let (mut lo, mut hi) = (0.0f32, 1.0f32);
    let (g0, g1) = (g(lo).0, g(hi).0);
    // g falls from positive (straight, or the current pose) to non-positive along the family.
    let (glo, ghi) = (g0, g1);
    if !(glo > 0.0 && ghi <= 0.0) {
        return false;
    }
    let mut s = lo + (hi - lo) * glo / (glo - ghi);
    for _ in 0..40 {
        let (gs, dgs, t) = g(s);
        if !gs.is_finite() {
            return false;
        }
        if gs.abs() <= goal {
            // Turn the pose so that T(s) points at the target, and write it.
            let (Some(want), Some(have)) = ((target - base).try_normalize(), t.try_normalize())
            else {
                return false;
            };
            fam.write(points, lengths, s, cmul_conj(want, have));
            return true;
        }
        if gs > 0.0 {
            lo = s;
        } else {
            hi = s;
        }
        let newton = if dgs != 0.0 { s - gs / dgs } else { f32::NAN };
        s = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if hi - lo <= 1e-7 {
            break;
        }
    }
    false
}

/// The family of poses of [`scale_bend`].
struct Family {
    folding: bool,
    k: usize,
    phi_k: f32,
    longest: f32,
}

/// Walks the links of the current pose for a [`Family`]: fed each old link vector in order, gives
/// `rot(a_i + s b_i)` (the direction relative to `u_0`) and `b_i`.
struct Walk<'a> {
    fam: &'a Family,
    s: f32,
    i: usize,
    prev: Option<Vec2>,
    cum: f32,
    run: f32,
}

impl Walk<'_> {
    fn new(fam: &Family, s: f32) -> Walk<'_> {
        Walk {
            fam,
            s,
            i: 0,
            prev: None,
            cum: 0.0,
            run: fam.longest,
        }
    }

    #[inline]
    fn step(&mut self, link: Vec2, l: f32) -> (Vec2, f32) {
        let u = link.try_normalize().or(self.prev).unwrap_or(Vec2::X);
        if let Some(p) = self.prev {
            self.cum += crate::limits::angle_of(cmul_conj(u, p));
        }
        self.prev = Some(u);
        let fam = self.fam;
        let (a, b) = if !fam.folding {
            (0.0, self.cum)
        } else if self.i == fam.k {
            (self.cum, 0.0)
        } else {
            let against = self.run > 0.0;
            self.run += if against { -l } else { l };
            let want = if against {
                fam.phi_k + core::f32::consts::PI
            } else {
                fam.phi_k
            };
            let tau = core::f32::consts::TAU;
            let fold = want + tau * ((self.cum - want) / tau).round();
            (self.cum, fold - self.cum)
        };
        self.i += 1;
        (rotor(a + self.s * b), b)
    }
}

impl Family {
    /// `T(s)` and `T'(s)`, relative to the first link's direction.
    fn sum(&self, points: &[Vec2], lengths: &[f32], s: f32) -> (Vec2, Vec2) {
        let (mut t, mut dt) = (Vec2::ZERO, Vec2::ZERO);
        let mut walk = Walk::new(self, s);
        for (w, &l) in points.windows(2).zip(lengths) {
            let (v, b) = walk.step(w[1] - w[0], l);
            t += v * l;
            dt += v.perp() * (l * b);
        }
        (t, dt)
    }

    /// Rewrites the points as the pose at `s`, turned by `turn` relative to the first link.
    fn write(&self, points: &mut [Vec2], lengths: &[f32], s: f32, turn: Vec2) {
        let rot = turn;
        let mut walk = Walk::new(self, s);
        let mut old = points[0];
        for (i, &l) in lengths.iter().enumerate().take(points.len() - 1) {
            let old_next = points[i + 1];
            let (v, _) = walk.step(old_next - old, l);
            points[i + 1] = points[i] + cmul(rot, v).normalize_or(Vec2::X) * l;
            old = old_next;
        }
    }
}

/// The unit direction of every link of the current pose, in order, with the bend angle from the
/// previous link (0 for the first link and for links of no length, which keep the previous
/// direction).
fn directions(points: &[Vec2]) -> impl Iterator<Item = (Vec2, f32)> + '_ {
    let mut prev: Option<Vec2> = None;
    points.windows(2).map(move |w| {
        let u = (w[1] - w[0]).try_normalize().or(prev).unwrap_or(Vec2::X);
        let phi = prev.map_or(0.0, |p| crate::limits::angle_of(cmul_conj(u, p)));
        prev = Some(u);
        (u, phi)
    })
}

/// The point at distance `l` from `from` towards `p` (straight up if they coincide).
#[inline(always)]
fn reach(p: Vec2, from: Vec2, l: f32) -> Vec2 {
    let e = p - from;
    let l2 = e.length_squared();
    from + if l2 > 1e-30 {
        e * (l / l2.sqrt())
    } else {
        Vec2::new(0.0, l)
    }
}

/// Puts the tip at `p_{n-1} + d * last / dist`, the backward pass's last step.
#[inline]
fn place_tip(points: &mut [Vec2], d: Vec2, dist: f32, last: f32) {
    let tip = points.len() - 1;
    points[tip] = if dist > 1e-15 {
        points[tip - 1] + d * (last / dist)
    } else {
        points[tip - 1] + Vec2::new(0.0, last)
    };
}

/// Cheap first test: whether the tip direction `a` and the target direction `b` (both from the
/// root) are parallel or one of them is zero.
#[inline]
fn collinear_start(a: Vec2, b: Vec2) -> bool {
    let c = a.perp_dot(b);
    c * c <= 1e-8 * a.length_squared() * b.length_squared()
}

/// Whether all points lie (nearly) on one line through `points[0]`, the one towards `target` or,
/// if the target is at the root, towards the farthest point.
fn collinear(points: &[Vec2], target: Vec2) -> bool {
    let base = points[0];
    let far = points.iter().map(|p| *p - base).fold(Vec2::ZERO, |a, b| {
        if b.length_squared() > a.length_squared() {
            b
        } else {
            a
        }
    });
    let dir = (target - base)
        .try_normalize()
        .or_else(|| far.try_normalize());
    let Some(dir) = dir else {
        return true;
    };
    let scale = far.length().max(1e-12);
    points
        .iter()
        .all(|p| (*p - base).perp_dot(dir).abs() <= 1e-4 * scale)
}

/// Curls the chain: link `i` turns by `BEND * (i + 1)`, lengths kept.
fn bend(points: &mut [Vec2], lengths: &[f32]) {
    let mut turn = rotor(BEND);
    let step = turn;
    let mut old = points[0];
    for i in 0..points.len() - 1 {
        let old_next = points[i + 1];
        let dir = (old_next - old).try_normalize().unwrap_or(Vec2::X);
        points[i + 1] = points[i] + cmul(turn, dir) * lengths[i];
        old = old_next;
        turn = cmul(turn, step);
    }
}

/// FABRIK on a [`Skeleton`] (a chain or a tree with several targets), with joint limits,
/// prismatic nodes and an optionally unpinned root. See the module docs.
pub fn solve_skeleton(
    sk: &mut Skeleton,
    targets: &[Target],
    params: &SolveParams,
    ws: &mut IkWorkspace,
) -> IkOutcome {
    if !ws.prepare(sk, targets) {
        return IkOutcome::InvalidInput;
    }
    let tol = params.tolerance();
    let pinned = params.pinned_root;
    let base_rot = rotor(sk.base_angle);
    let base = sk.base;
    let mut err = ws.error(targets);
    if err <= tol {
        return IkOutcome::Converged {
            iterations: 0,
            error: err,
        };
    }
    if let Some(out) = solve_free_chain(sk, targets, params, ws) {
        return out;
    }
    let unreachable = pinned && ws.any_unreachable(sk, targets);
    if unreachable && targets.len() == 1 {
        // Stretch straight towards the target: every node reaches for it.
        let t = targets[0].position;
        for i in 1..sk.len() {
            if ws.active[i] {
                ws.pos[i] = t;
            }
        }
        accumulate_fits(sk, ws);
        backward(sk, ws, base_rot);
        ws.write_back(sk, pinned, false);
        return IkOutcome::Unreachable {
            iterations: 1,
            error: ws.error(targets),
        };
    }
    let single = targets.len() == 1;
    let mut kicks = 0;
    if single {
        let (t, e) = (targets[0].position, ws.pos[targets[0].node]);
        if collinear_start(e - ws.pos[0], t - ws.pos[0]) && collinear_active(ws, t) {
            kick(sk, ws);
            kicks += 1;
            err = ws.error(targets);
        }
    }
    let mut it = 0;
    while it < params.max_iterations {
        forward(sk, ws, pinned, base);
        backward(sk, ws, base_rot);
        it += 1;
        let e = ws.error(targets);
        if e <= tol {
            err = e;
            break;
        }
        if e >= err && single && kicks < 4 && collinear_active(ws, targets[0].position) {
            kick(sk, ws);
            kicks += 1;
            err = ws.error(targets);
        } else {
            err = e;
        }
    }
    ws.write_back(sk, pinned, false);
    IkOutcome::classify(it, err, tol, unreachable)
}

/// The common case as points: one target, a pinned root, and free revolute joints all the way
/// (the effector's own joint aside, unless it slides). Runs [`solve_points`] on the chain's world
/// positions and turns the solved links back into local angles. `None` if the case doesn't apply.
fn solve_free_chain(
    sk: &mut Skeleton,
    targets: &[Target],
    params: &SolveParams,
    ws: &mut IkWorkspace,
) -> Option<IkOutcome> {
    let target = free_chain_points(sk, targets, params.pinned_root, ws)?;
    let out = solve_points(
        &mut ws.pts,
        &ws.lens,
        target,
        params.tolerance(),
        params.max_iterations,
    );
    if out == IkOutcome::InvalidInput {
        return Some(out);
    }
    points_to_angles(sk, ws);
    ws.write_back(sk, true, false);
    Some(out)
}

/// For one target on a chain of free revolute joints from a pinned root (the effector's own joint
/// aside, unless it slides): fills `ws.path` (root to effector), `ws.pts` (their world positions)
/// and `ws.lens` (the link lengths) and returns the target's position; `None` otherwise.
pub(crate) fn free_chain_points(
    sk: &Skeleton,
    targets: &[Target],
    pinned_root: bool,
    ws: &mut IkWorkspace,
) -> Option<Vec2> {
    let [target] = targets else {
        return None;
    };
    if !pinned_root || target.node == 0 {
        return None;
    }
    let nodes = sk.nodes();
    if nodes[target.node].joint.slides() {
        return None;
    }
    ws.path.clear();
    let mut i = target.node;
    while i != 0 {
        i = nodes[i].parent();
        if nodes[i].joint != (JointKind::Revolute { limits: None }) {
            return None;
        }
        ws.path.push(i);
    }
    ws.path.reverse();
    ws.path.push(target.node);
    ws.pts.clear();
    ws.lens.clear();
    for (k, &n) in ws.path.iter().enumerate() {
        ws.pts.push(ws.pos[n]);
        if k > 0 {
            ws.lens.push(ws.s[n]);
        }
    }
    Some(target.position)
}

/// Sets the local rotations (`ws.q`, and `ws.angle` for the Jacobian write-back) of the nodes on
/// `ws.path` so that each link points along the solved `ws.pts`.
pub(crate) fn points_to_angles(sk: &Skeleton, ws: &mut IkWorkspace) {
    // World rotation of each path node: the one that turns its child's offset onto the solved link.
    let mut parent_rot = rotor(sk.base_angle);
    for k in 0..ws.path.len().saturating_sub(1) {
        let (n, c) = (ws.path[k], ws.path[k + 1]);
        let r = match (ws.pts[k + 1] - ws.pts[k]).try_normalize() {
            Some(dir) if ws.s[c] > 0.0 => cmul_conj(dir, ws.u[c]),
            _ => ws.rot[n],
        };
        ws.q[n] = cmul_conj(r, parent_rot).normalize_or(Vec2::X);
        ws.angle[n] = crate::limits::angle_of(ws.q[n]);
        parent_rot = r;
    }
}

/// Forward reaching over the active nodes, leaves first (reverse topological order). A node's
/// world rotation is fitted to its already-placed children, and the link towards its parent is
/// turned so that the node's local angle stays within its limits (or fixed, for locked nodes).
/// Also fills the rotation fits the backward pass uses.
fn forward(sk: &Skeleton, ws: &mut IkWorkspace, pinned: bool, base: Vec2) {
    let nodes = sk.nodes();
    for i in 0..nodes.len() {
        ws.acc[i] = Vec2::ZERO;
        ws.acc_n[i] = 0;
        ws.fit_a[i] = Vec2::ZERO;
        ws.fit_w[i] = Vec2::ZERO;
    }
    for i in (1..nodes.len()).rev() {
        if !ws.active[i] {
            continue;
        }
        let cnt = ws.acc_n[i] + ws.goal_n[i];
        let p = if cnt > 0 {
            (ws.acc[i] + ws.goal[i]) / cnt as f32
        } else {
            ws.pos[i]
        };
        ws.pos[i] = p;
        let node = &nodes[i];
        let par = node.parent();
        let d = ws.pos[par] - p;
        // This node's world rotation as implied by its children.
        let r_i = if ws.drives[i] {
            (ws.fit_a[i] - cmul_conj(p, ws.fit_w[i])).try_normalize()
        } else {
            None
        };
        let cand = match r_i {
            Some(r_i) => {
                let q = if node.joint.rotates() {
                    match (-d).try_normalize() {
                        // The parent frame that would point offset u_i from the parent to p.
                        Some(dir) => {
                            IkWorkspace::limited_local(&node.joint, r_i, cmul_conj(dir, ws.u[i]))
                        }
                        None => ws.q[i],
                    }
                } else {
                    ws.q[i]
                };
                let r_par = cmul_conj(r_i, q);
                p - cmul(r_par, ws.u[i]) * ws.s[i]
            }
            None => {
                // Prismatic links keep their current extension here and slide in the backward
                // pass (stretching here would let the slide absorb every move and stall the
                // joints above it).
                let dist = d.length();
                if dist > 1e-20 {
                    p + d * (ws.s[i].abs() / dist)
                } else {
                    p - cmul(ws.rot[par], ws.u[i]) * ws.s[i]
                }
            }
        };
        ws.acc[par] += cand;
        ws.acc_n[par] += 1;
        let w = ws.u[i] * ws.s[i];
        ws.fit_a[par] += cmul_conj(p, w);
        ws.fit_w[par] += w;
    }
    let cnt = ws.acc_n[0] + ws.goal_n[0];
    ws.pos[0] = if pinned {
        base
    } else if cnt > 0 {
        (ws.acc[0] + ws.goal[0]) / cnt as f32
    } else {
        ws.pos[0]
    };
}

/// `fit_a[i] = sum_c p_c conj(w_c)` and `fit_w[i] = sum_c w_c` over the active children `c`,
/// with `w_c` the child's offset in the parent's frame.
fn accumulate_fits(sk: &Skeleton, ws: &mut IkWorkspace) {
    let nodes = sk.nodes();
    for i in 0..nodes.len() {
        ws.fit_a[i] = Vec2::ZERO;
        ws.fit_w[i] = Vec2::ZERO;
    }
    for (i, node) in nodes.iter().enumerate().skip(1) {
        if !ws.active[i] {
            continue;
        }
        let par = node.parent();
        let w = ws.u[i] * ws.s[i];
        ws.fit_a[par] += cmul_conj(ws.pos[i], w);
        ws.fit_w[par] += w;
    }
}

/// Backward reaching from the root: place each active node from its parent's frame, then fit and
/// limit its own rotation.
fn backward(sk: &Skeleton, ws: &mut IkWorkspace, base_rot: Vec2) {
    for (i, node) in sk.nodes().iter().enumerate() {
        if !ws.active[i] {
            continue;
        }
        let rp = if i == 0 {
            base_rot
        } else {
            let par = node.parent();
            let pr = ws.rot[par];
            let dir = cmul(pr, ws.u[i]);
            if node.joint.slides() {
                ws.s[i] = node
                    .joint
                    .clamp_extension((ws.pos[i] - ws.pos[par]).dot(dir));
            }
            ws.pos[i] = ws.pos[par] + dir * ws.s[i];
            pr
        };
        if ws.drives[i] && node.joint.rotates() {
            let f = ws.fit_a[i] - cmul_conj(ws.pos[i], ws.fit_w[i]);
            if let Some(want) = f.try_normalize() {
                ws.q[i] = IkWorkspace::limited_local(&node.joint, want, rp);
            }
        }
        ws.rot[i] = cmul(rp, ws.q[i]).normalize_or(Vec2::X);
    }
}

/// Whether the active nodes lie on one line through the root (see [`collinear`]).
fn collinear_active(ws: &IkWorkspace, target: Vec2) -> bool {
    let base = ws.pos[0];
    let mut far = Vec2::ZERO;
    for (p, a) in ws.pos.iter().zip(&ws.active) {
        let d = *p - base;
        if *a && d.length_squared() > far.length_squared() {
            far = d;
        }
    }
    let Some(dir) = (target - base)
        .try_normalize()
        .or_else(|| far.try_normalize())
    else {
        return true;
    };
    let scale = far.length().max(1e-12);
    ws.pos
        .iter()
        .zip(&ws.active)
        .all(|(p, a)| !*a || (*p - base).perp_dot(dir).abs() <= 1e-4 * scale)
}

/// Turns every driving revolute node by `BEND` (within its limits) and redoes the kinematics.
fn kick(sk: &Skeleton, ws: &mut IkWorkspace) {
    for (i, node) in sk.nodes().iter().enumerate() {
        if ws.active[i] && ws.drives[i] && node.joint.rotates() {
            let a = crate::limits::angle_of(ws.q[i]) + BEND;
            ws.q[i] = rotor(node.joint.clamp_angle(a));
        }
    }
    ws.fk(sk);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn straight(n: usize) -> (Vec<Vec2>, Vec<f32>) {
        (
            (0..=n).map(|i| Vec2::new(i as f32, 0.0)).collect(),
            vec![1.0; n],
        )
    }

    #[test]
    fn points_reach_and_keep_lengths() {
        let (mut p, l) = straight(10);
        let t = Vec2::new(-3.0, 4.0);
        let out = solve_points(&mut p, &l, t, 1e-4, 200);
        assert!(out.is_converged(), "{out:?}");
        assert!(p[10].distance(t) <= 1e-4);
        for (w, l) in p.windows(2).zip(&l) {
            assert!((w[0].distance(w[1]) - l).abs() < 1e-5);
        }
        assert_eq!(p[0], Vec2::ZERO);
    }

    #[test]
    fn points_collinear_target_on_the_line() {
        // Straight along +x, target behind the root on the same line, and at the root.
        for t in [Vec2::new(-2.5, 0.0), Vec2::ZERO, Vec2::new(1.5, 0.0)] {
            let (mut p, l) = straight(4);
            let out = solve_points(&mut p, &l, t, 1e-3, 200);
            assert!(out.is_converged(), "{t}: {out:?}");
        }
    }

    #[test]
    fn points_degenerate_inputs() {
        let (mut p, l) = straight(3);
        assert_eq!(
            solve_points(&mut p, &l, Vec2::NAN, 1e-3, 10),
            IkOutcome::InvalidInput
        );
        assert_eq!(p, straight(3).0);
        assert_eq!(
            solve_points(&mut p, &l[..1], Vec2::ONE, 1e-3, 10),
            IkOutcome::InvalidInput
        );
        let mut one = [Vec2::ZERO];
        assert!(solve_points(&mut one, &[], Vec2::ZERO, 1e-3, 10).is_converged());
        // zero-length links: effectively one unit link, so only the unit circle is reachable
        let mut z = vec![Vec2::ZERO; 4];
        let out = solve_points(&mut z, &[0.0, 1.0, 0.0], Vec2::new(0.6, 0.8), 1e-3, 50);
        assert!(out.is_converged(), "{out:?}");
        // inside the unit circle: the inner hole, unreachable, closest pose 0.5 away
        let out = solve_points(&mut z, &[0.0, 1.0, 0.0], Vec2::new(0.3, 0.4), 1e-3, 50);
        assert!(matches!(out, IkOutcome::Unreachable { .. }), "{out:?}");
        assert!((out.error().unwrap_or(0.0) - 0.5).abs() < 1e-5, "{out:?}");
        assert!(z[3].distance(Vec2::new(0.6, 0.8)) < 1e-5, "{z:?}");
        let out = solve_points(&mut z, &[0.0, 1.0, 0.0], Vec2::new(0.0, 0.0), 1e-3, 50);
        assert!(out.error().is_some_and(f32::is_finite), "{out:?}");
        assert!(z.iter().all(|p| p.is_finite()));
    }
}
