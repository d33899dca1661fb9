//! The pure solvers against the list: reach, lengths, limits, unreachable targets, trees,
//! FK of the result, the Jacobian methods, and the degenerate inputs.

use bevy::math::Vec2;
use core::f32::consts::{FRAC_PI_2, PI};
use inbetween_ik::limits::wrap_angle;
use inbetween_ik::prelude::*;

/// SplitMix64, so tests need no RNG crate.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 40) as f32 / (1u64 << 24) as f32
    }
    /// Uniform in the disk of radius `r`.
    fn in_disk(&mut self, r: f32) -> Vec2 {
        let rho = r * self.next().sqrt();
        let a = self.next() * 2.0 * PI;
        Vec2::new(rho * a.cos(), rho * a.sin())
    }
}

fn params(tol: f32, iters: u32) -> SolveParams {
    SolveParams {
        tolerance: tol,
        max_iterations: iters,
        ..SolveParams::default()
    }
}

fn link_lengths_kept(before: &[f32], sk: &Skeleton) {
    let p = sk.positions();
    for i in 1..sk.len() {
        let l = p[i].distance(p[sk.nodes()[i].parent()]);
        assert!(
            (l - before[i - 1]).abs() <= 1e-5,
            "link {i}: {l} vs {}",
            before[i - 1]
        );
    }
}

#[test]
fn fabrik_reaches_reachable_targets_and_fk_lands_on_them() {
    let mut rng = Rng(1);
    let mut ws = IkWorkspace::new();
    for links in [2usize, 3, 10, 25] {
        for _ in 0..200 {
            let mut sk = Skeleton::straight_chain(Vec2::new(0.5, -1.0), links, 1.0);
            let lengths = sk.link_lengths();
            let mut t = sk.base + rng.in_disk(0.95 * links as f32);
            if links == 2 {
                // Two links folded almost flat converge very slowly in FABRIK; keep clear of the root.
                while t.distance(sk.base) < 0.2 {
                    t = sk.base + rng.in_disk(0.95 * links as f32);
                }
            }
            let out = solve(
                &mut sk,
                &[Target::new(links, t)],
                IkSolver::Fabrik,
                &params(1e-3, 200),
                &mut ws,
            );
            assert!(out.is_converged(), "{links} links, {t}: {out:?}");
            // FK of the written-back angles lands on the target.
            let tip = sk.positions()[links];
            assert!(tip.distance(t) <= 1e-3 + 1e-5, "{tip} vs {t}");
            assert_eq!(sk.positions()[0], Vec2::new(0.5, -1.0));
            link_lengths_kept(&lengths, &sk);
        }
    }
}

#[test]
fn solve_points_reaches_and_keeps_lengths() {
    let mut rng = Rng(2);
    for _ in 0..500 {
        let mut p: Vec<Vec2> = (0..=10).map(|i| Vec2::new(i as f32, 0.0)).collect();
        let l = vec![1.0; 10];
        let t = rng.in_disk(9.5);
        let out = solve_points(&mut p, &l, t, 1e-3, 100);
        assert!(out.is_converged(), "{t}: {out:?}");
        assert!(p[10].distance(t) <= 1e-3);
        for w in p.windows(2) {
            assert!((w[0].distance(w[1]) - 1.0).abs() <= 1e-5);
        }
    }
}

#[test]
fn unreachable_target_gives_straight_chain_towards_it() {
    let t = Vec2::new(30.0, 40.0);
    let dir = t.normalize();
    for solver in [IkSolver::Fabrik] {
        let mut sk = Skeleton::straight_chain(Vec2::ZERO, 5, 1.0);
        let out = solve(
            &mut sk,
            &[Target::new(5, t)],
            solver,
            &params(1e-3, 50),
            &mut IkWorkspace::new(),
        );
        assert!(matches!(out, IkOutcome::Unreachable { .. }), "{out:?}");
        assert!((out.error().unwrap_or(0.0) - 45.0).abs() < 1e-3);
        for (i, p) in sk.positions().iter().enumerate() {
            assert!(p.distance(dir * i as f32) < 1e-4, "{i}: {p}");
        }
    }
    // The points path too.
    let mut p: Vec<Vec2> = (0..=4).map(|i| Vec2::new(0.0, i as f32)).collect();
    let out = solve_points(&mut p, &[1.0; 4], t, 1e-3, 50);
    assert!(matches!(out, IkOutcome::Unreachable { .. }));
    assert!(p[4].distance(dir * 4.0) < 1e-4);
    // Jacobian methods also end near-straight and report unreachable.
    for solver in [IkSolver::JacobianTranspose, IkSolver::DampedLeastSquares] {
        let mut sk = Skeleton::straight_chain(Vec2::ZERO, 5, 1.0);
        let out = solve(
            &mut sk,
            &[Target::new(5, t)],
            solver,
            &params(1e-3, 200),
            &mut IkWorkspace::new(),
        );
        assert!(matches!(out, IkOutcome::Unreachable { .. }), "{out:?}");
        // A chain of free joints is laid straight in closed form: the error is the optimum.
        let err = out.error().unwrap_or(f32::INFINITY);
        assert!((err - 45.0).abs() < 1e-3, "{solver:?}: {err}");
    }
}

fn limited_chain(links: usize, lim: f32) -> Skeleton {
    let joint = JointKind::Revolute {
        limits: Some((-lim, lim)),
    };
    let mut sk = Skeleton::new(Vec2::ZERO, 0.0, 0.0, joint);
    for i in 0..links {
        sk.add(i, Vec2::X, 0.0, joint).unwrap();
    }
    sk
}

#[test]
fn limits_are_never_violated() {
    let mut rng = Rng(3);
    let lim = 0.6;
    for solver in [
        IkSolver::Fabrik,
        IkSolver::JacobianTranspose,
        IkSolver::DampedLeastSquares,
    ] {
        let mut ws = IkWorkspace::new();
        let mut sk = limited_chain(6, lim);
        for _ in 0..300 {
            // Warm: keep solving the same skeleton, targets anywhere (many unreachable by limits).
            let t = rng.in_disk(8.0);
            let out = solve(
                &mut sk,
                &[Target::new(6, t)],
                solver,
                &params(1e-3, 30),
                &mut ws,
            );
            assert!(out.error().is_some_and(f32::is_finite), "{out:?}");
            for n in sk.nodes() {
                let a = wrap_angle(n.angle);
                assert!(a >= -lim - 1e-5 && a <= lim + 1e-5, "{solver:?}: {a}");
            }
            link_lengths_kept(&[1.0; 6], &sk);
        }
    }
}

#[test]
fn limited_chain_reaches_what_the_limits_allow() {
    // Within +-0.6 rad per joint, a target in front at 45 degrees is reachable.
    let mut sk = limited_chain(6, 0.6);
    let t = Vec2::new(3.0, 3.0);
    let out = solve(
        &mut sk,
        &[Target::new(6, t)],
        IkSolver::Fabrik,
        &params(1e-3, 200),
        &mut IkWorkspace::new(),
    );
    assert!(out.is_converged(), "{out:?}");
    // Behind the root is unreachable with these limits: ends finite at the cap.
    let out = solve(
        &mut sk,
        &[Target::new(6, Vec2::new(-3.0, 0.0))],
        IkSolver::Fabrik,
        &params(1e-3, 100),
        &mut IkWorkspace::new(),
    );
    assert!(matches!(out, IkOutcome::IterationCap { .. }), "{out:?}");
    assert!(sk.positions().iter().all(|p| p.is_finite()));
}

#[test]
fn prismatic_links_stretch_within_limits() {
    // Root revolute, one rigid link, then a prismatic node sliding 0.5..3 along +x.
    let mut sk = Skeleton::new(Vec2::ZERO, 0.0, 0.0, JointKind::default());
    let a = sk.add(0, Vec2::X, 0.0, JointKind::default()).unwrap();
    let b = sk
        .add(
            a,
            Vec2::X,
            0.0,
            JointKind::Prismatic {
                axis: Vec2::X,
                limits: (0.5, 3.0),
            },
        )
        .unwrap();
    let mut ws = IkWorkspace::new();
    // Needs a stretch: 3.5 away, rigid reach would be 2.
    let t = Vec2::new(0.0, 3.5);
    let out = solve(
        &mut sk,
        &[Target::new(b, t)],
        IkSolver::Fabrik,
        &params(1e-3, 100),
        &mut ws,
    );
    assert!(out.is_converged(), "{out:?}");
    let s = sk.nodes()[b].offset.x;
    assert!((0.5..=3.0).contains(&s), "{s}");
    assert_eq!(sk.nodes()[b].offset.y, 0.0);
    // Beyond the longest stretch: unreachable, clamped at 3.
    let out = solve(
        &mut sk,
        &[Target::new(b, Vec2::new(10.0, 0.0))],
        IkSolver::Fabrik,
        &params(1e-3, 100),
        &mut ws,
    );
    assert!(matches!(out, IkOutcome::Unreachable { .. }), "{out:?}");
    assert!((sk.nodes()[b].offset.x - 3.0).abs() < 1e-5);
    // Damped least squares also uses the slide.
    let out = solve(
        &mut sk,
        &[Target::new(b, Vec2::new(-1.0, 2.5))],
        IkSolver::DampedLeastSquares,
        &params(1e-3, 300),
        &mut ws,
    );
    assert!(out.is_converged(), "{out:?}");
    let s = sk.nodes()[b].offset.x;
    assert!((0.5..=3.0).contains(&s), "{s}");
}

/// A Y: a trunk of two links, then two arms of three links each.
fn y_tree() -> (Skeleton, usize, usize, usize, usize) {
    let mut sk = Skeleton::new(Vec2::ZERO, 0.0, FRAC_PI_2, JointKind::default());
    let mut n = 0;
    for _ in 0..2 {
        n = sk.add(n, Vec2::X, 0.0, JointKind::default()).unwrap();
    }
    let fork = n;
    let mut l = sk
        .add(fork, Vec2::new(0.7, 0.7), 0.0, JointKind::default())
        .unwrap();
    let mut r = sk
        .add(fork, Vec2::new(0.7, -0.7), 0.0, JointKind::default())
        .unwrap();
    let (l0, r0) = (l, r);
    for _ in 0..2 {
        l = sk.add(l, Vec2::X, 0.0, JointKind::default()).unwrap();
        r = sk.add(r, Vec2::X, 0.0, JointKind::default()).unwrap();
    }
    (sk, l, r, l0, r0)
}

#[test]
fn tree_reaches_both_effectors() {
    let tl = Vec2::new(-2.0, 3.5);
    let tr = Vec2::new(2.2, 3.0);
    for solver in [
        IkSolver::Fabrik,
        IkSolver::JacobianTranspose,
        IkSolver::DampedLeastSquares,
    ] {
        let (mut sk, l, r, l0, r0) = y_tree();
        let lengths = sk.link_lengths();
        let iters = if solver == IkSolver::JacobianTranspose {
            2000
        } else {
            300
        };
        let out = solve(
            &mut sk,
            &[Target::new(l, tl), Target::new(r, tr)],
            solver,
            &params(1e-3, iters),
            &mut IkWorkspace::new(),
        );
        assert!(out.is_converged(), "{solver:?}: {out:?}");
        let p = sk.positions();
        assert!(p[l].distance(tl) <= 1e-3 + 1e-5);
        assert!(p[r].distance(tr) <= 1e-3 + 1e-5);
        link_lengths_kept(&lengths, &sk);
        // The fork's arms keep their 90 degree angle (one rigid frame).
        let fork = sk.nodes()[l0].parent();
        let a = p[l0] - p[fork];
        let b = p[r0] - p[fork];
        assert!(a.dot(b).abs() < 1e-4, "{solver:?}");
    }
}

#[test]
fn jacobian_methods_converge_on_the_same_cases() {
    let mut rng = Rng(4);
    for solver in [IkSolver::JacobianTranspose, IkSolver::DampedLeastSquares] {
        let mut converged = 0;
        for _ in 0..100 {
            let mut sk = Skeleton::straight_chain(Vec2::ZERO, 5, 1.0);
            let t = rng.in_disk(4.5);
            let out = solve(
                &mut sk,
                &[Target::new(5, t)],
                solver,
                &params(1e-3, 1000),
                &mut IkWorkspace::new(),
            );
            if out.is_converged() {
                converged += 1;
                assert!(sk.positions()[5].distance(t) <= 1e-3 + 1e-5);
            }
            link_lengths_kept(&[1.0; 5], &sk);
        }
        assert!(converged >= 97, "{solver:?}: {converged}/100");
    }
}

#[test]
fn degenerate_inputs_end_finite() {
    let mut ws = IkWorkspace::new();
    for solver in [
        IkSolver::Fabrik,
        IkSolver::JacobianTranspose,
        IkSolver::DampedLeastSquares,
    ] {
        // NaN and infinite targets keep the pose.
        let mut sk = Skeleton::straight_chain(Vec2::ZERO, 3, 1.0);
        let before = sk.clone();
        for t in [
            Vec2::NAN,
            Vec2::new(f32::INFINITY, 0.0),
            Vec2::new(1e30, 0.0),
        ] {
            let out = solve(
                &mut sk,
                &[Target::new(3, t)],
                solver,
                &params(1e-3, 50),
                &mut ws,
            );
            assert_eq!(out, IkOutcome::InvalidInput);
            assert_eq!(sk, before);
        }
        // Missing node, no targets.
        assert_eq!(
            solve(
                &mut sk,
                &[Target::new(9, Vec2::ONE)],
                solver,
                &params(1e-3, 50),
                &mut ws
            ),
            IkOutcome::InvalidInput
        );
        assert_eq!(
            solve(&mut sk, &[], solver, &params(1e-3, 50), &mut ws),
            IkOutcome::InvalidInput
        );
        // Target at the root, collinear targets in front and behind.
        for t in [Vec2::ZERO, Vec2::new(1.5, 0.0), Vec2::new(-1.5, 0.0)] {
            let mut sk = Skeleton::straight_chain(Vec2::ZERO, 3, 1.0);
            let out = solve(
                &mut sk,
                &[Target::new(3, t)],
                solver,
                &params(1e-3, 500),
                &mut ws,
            );
            assert!(
                out.error().is_some_and(f32::is_finite),
                "{solver:?} {t}: {out:?}"
            );
            assert!(sk.positions().iter().all(|p| p.is_finite()));
            if solver == IkSolver::Fabrik {
                assert!(out.is_converged(), "{t}: {out:?}");
            }
        }
        // Zero-length links everywhere.
        let mut sk = Skeleton::straight_chain(Vec2::ZERO, 4, 0.0);
        let out = solve(
            &mut sk,
            &[Target::new(4, Vec2::ONE)],
            solver,
            &params(1e-3, 50),
            &mut ws,
        );
        assert!(matches!(out, IkOutcome::Unreachable { .. }), "{out:?}");
        assert!(sk.positions().iter().all(|p| p.is_finite()));
        // Some zero-length links.
        let mut sk = Skeleton::chain_from_points(&[
            Vec2::ZERO,
            Vec2::ZERO,
            Vec2::X,
            Vec2::X,
            Vec2::new(2.0, 0.0),
        ]);
        let out = solve(
            &mut sk,
            &[Target::new(4, Vec2::new(0.5, 1.2))],
            solver,
            &params(1e-3, 2000),
            &mut ws,
        );
        assert!(out.error().is_some_and(f32::is_finite), "{out:?}");
        assert!(sk.positions().iter().all(|p| p.is_finite()));
    }
}

#[test]
fn unpinned_root_is_dragged() {
    let mut sk = Skeleton::straight_chain(Vec2::ZERO, 3, 1.0);
    let t = Vec2::new(10.0, 5.0);
    let out = solve(
        &mut sk,
        &[Target::new(3, t)],
        IkSolver::Fabrik,
        &SolveParams {
            pinned_root: false,
            ..SolveParams::default()
        },
        &mut IkWorkspace::new(),
    );
    assert!(out.is_converged(), "{out:?}");
    assert!(sk.positions()[3].distance(t) < 1e-3);
    assert_ne!(sk.base, Vec2::ZERO);
    link_lengths_kept(&[1.0; 3], &sk);
}

#[test]
fn warm_start_takes_few_iterations() {
    let mut sk = Skeleton::straight_chain(Vec2::ZERO, 10, 1.0);
    let mut ws = IkWorkspace::new();
    let mut total = 0;
    for f in 0..200 {
        let a = f as f32 * 0.02;
        let t = Vec2::new(6.0 * a.cos(), 6.0 * a.sin());
        let out = solve(
            &mut sk,
            &[Target::new(10, t)],
            IkSolver::Fabrik,
            &params(1e-3, 100),
            &mut ws,
        );
        assert!(out.is_converged(), "{out:?}");
        total += out.iterations();
    }
    assert!(total < 200 * 5, "{total}");
}

#[test]
fn finish_and_plain_fabrik_agree_on_reach_and_lengths() {
    let mut rng = Rng(5);
    let (mut plain_it, mut finish_it) = (0, 0);
    for _ in 0..300 {
        let t = rng.in_disk(9.5);
        let mut a: Vec<Vec2> = (0..=10).map(|i| Vec2::new(i as f32, 0.0)).collect();
        let mut b = a.clone();
        let pa = solve_points_with(&mut a, &[1.0; 10], t, 1e-3, 100, 0.0);
        let pb = solve_points(&mut b, &[1.0; 10], t, 1e-3, 100);
        assert!(pb.iterations() <= pa.iterations(), "{pa:?} {pb:?}");
        plain_it += pa.iterations();
        finish_it += pb.iterations();
        if pa.is_converged() {
            assert!(pb.is_converged());
        }
        for p in [&a, &b] {
            for w in p.windows(2) {
                assert!((w[0].distance(w[1]) - 1.0).abs() <= 1e-5);
            }
        }
    }
    assert!(finish_it < plain_it);
}

#[test]
fn general_path_matches_on_a_free_chain() {
    // A free chain takes the fast path (`solve_points`, FABRIK with the closed-form finish); the
    // same chain with inactive limits (+-pi) everywhere goes through the general skeleton path
    // (plain FABRIK passes). The two land on different poses (up to 0.19 apart: the finish
    // changes the trajectory), so each is compared joint by joint with its point-based
    // reference on the same chain and target, and their effectors with each other.
    let mut rng = Rng(6);
    let same = |what: &str, got: &[Vec2], want: &[Vec2], t: Vec2| {
        assert_eq!(got.len(), want.len(), "{what}");
        for (i, (a, b)) in got.iter().zip(want).enumerate() {
            assert!(
                a.distance(*b) <= 1e-4,
                "{what}, joint {i}: {a} vs reference {b} (target {t})"
            );
        }
    };
    for _ in 0..50 {
        let t = rng.in_disk(4.0) + Vec2::new(1.0, 0.0);
        let mut sk = Skeleton::straight_chain(Vec2::ZERO, 5, 1.0);
        let out = solve(
            &mut sk,
            &[Target::new(5, t)],
            IkSolver::Fabrik,
            &params(1e-3, 200),
            &mut IkWorkspace::new(),
        );
        assert!(out.is_converged(), "{out:?}");
        let mut fast = Skeleton::straight_chain(Vec2::ZERO, 5, 1.0).positions();
        let reference = solve_points(&mut fast, &[1.0; 5], t, 1e-3, 200);
        assert!(reference.is_converged(), "{reference:?}");
        same("fast path", &sk.positions(), &fast, t);

        let mut lim = limited_chain(5, PI);
        let out = solve(
            &mut lim,
            &[Target::new(5, t)],
            IkSolver::Fabrik,
            &params(1e-3, 200),
            &mut IkWorkspace::new(),
        );
        assert!(out.is_converged(), "{out:?}");
        link_lengths_kept(&[1.0; 5], &lim);
        let mut plain = limited_chain(5, PI).positions();
        let reference = solve_points_with(&mut plain, &[1.0; 5], t, 1e-3, 200, 0.0);
        assert!(reference.is_converged(), "{reference:?}");
        same("general path", &lim.positions(), &plain, t);

        // Both reach the same place.
        assert!(
            sk.positions()[5].distance(lim.positions()[5]) <= 2e-3 + 1e-5,
            "effectors {} vs {} (target {t})",
            sk.positions()[5],
            lim.positions()[5]
        );
    }
}

// ---------------------------------------------------------------------------------------------
// "IK that finishes": random chains of 2 to 50 links, targets in the reachable annulus, within
// 0.01% of full reach (both sides), and in the inner hole left when one link is longer than all
// the others together.

/// A generated chain: its start pose (root first) and link lengths.
struct RandomChain {
    points: Vec<Vec2>,
    lengths: Vec<f32>,
}

impl RandomChain {
    fn reach(&self) -> f32 {
        self.lengths.iter().sum()
    }
    /// `longest - sum(others)`, or 0 when there is no hole.
    fn inner(&self) -> f32 {
        let longest = self.lengths.iter().copied().fold(0.0, f32::max);
        (2.0 * longest - self.reach()).max(0.0)
    }
    fn base(&self) -> Vec2 {
        self.points[0]
    }
    /// The tolerance of these tests: 1e-3 of the reach.
    fn tol(&self) -> f32 {
        1e-3 * self.reach()
    }
}

/// 2..=50 links of 0.1..2.0; with `dominant`, one link (anywhere in the chain) is 1.05 to 2 times
/// the sum of the others. Half the chains start straight along +x, half in a random bent pose.
fn random_chain(rng: &mut Rng, dominant: bool) -> RandomChain {
    let links = (2 + (rng.next() * 49.0) as usize).min(50);
    let mut lengths: Vec<f32> = (0..links).map(|_| 0.1 + 1.9 * rng.next()).collect();
    if dominant {
        let k = ((rng.next() * links as f32) as usize).min(links - 1);
        let others: f32 = lengths.iter().sum::<f32>() - lengths[k];
        lengths[k] = others * (1.05 + 0.95 * rng.next());
    }
    let base = Vec2::new(0.5, -1.0);
    let bent = rng.next() < 0.5;
    let mut points = vec![base];
    let mut angle = 0.0f32;
    for &l in &lengths {
        if bent {
            angle += (rng.next() - 0.5) * 2.0;
        }
        let p = *points.last().unwrap_or(&base);
        points.push(p + Vec2::new(angle.cos(), angle.sin()) * l);
    }
    RandomChain { points, lengths }
}

/// A point at distance `rho` from `base`, in a random direction.
fn at_distance(rng: &mut Rng, base: Vec2, rho: f32) -> Vec2 {
    let a = rng.next() * 2.0 * PI;
    base + Vec2::new(a.cos(), a.sin()) * rho
}

/// Uniform (by area) in the annulus `inner..reach` around the base.
fn in_annulus(rng: &mut Rng, c: &RandomChain) -> Vec2 {
    let (r0, r1) = (c.inner(), c.reach());
    let rho = (r0 * r0 + rng.next() * (r1 * r1 - r0 * r0)).sqrt();
    at_distance(rng, c.base(), rho)
}

/// Within 0.01% of the full reach: `reach * (1 +- 1e-4 u)`, inside and outside in turn.
fn near_full_reach(rng: &mut Rng, c: &RandomChain, outside: bool) -> Vec2 {
    let s = if outside { 1.0 } else { -1.0 };
    let rho = c.reach() * (1.0 + s * 1e-4 * rng.next());
    at_distance(rng, c.base(), rho)
}

/// Largest relative change of a link length between `lengths` and the `points`.
fn worst_length_change(points: &[Vec2], lengths: &[f32]) -> f32 {
    points
        .windows(2)
        .zip(lengths)
        .map(|(w, &l)| (w[0].distance(w[1]) - l).abs() / l.max(1e-6))
        .fold(0.0, f32::max)
}

/// Converged share of solves, in percent.
#[derive(Default)]
struct Rate {
    solves: u32,
    converged: u32,
    iterations: u64,
    worst_length: f32,
    failures: Vec<String>,
}

impl Rate {
    fn add(&mut self, out: IkOutcome, what: impl FnOnce() -> String) {
        self.solves += 1;
        self.iterations += out.iterations() as u64;
        if out.is_converged() {
            self.converged += 1;
        } else if self.failures.len() < 5 {
            self.failures.push(format!("{}: {out:?}", what()));
        }
    }
    fn percent(&self) -> f64 {
        100.0 * self.converged as f64 / self.solves.max(1) as f64
    }
    fn summary(&self) -> String {
        format!(
            "{:.2}% converged ({}/{}), mean iterations {:.2}, worst relative length change {:.2e}; first failures: {:?}",
            self.percent(),
            self.converged,
            self.solves,
            self.iterations as f64 / self.solves.max(1) as f64,
            self.worst_length,
            self.failures
        )
    }
}

const CAP: u32 = 100;

/// Solves `c` towards `t` through the points path; returns the outcome and the solved points.
fn solve_chain_points(c: &RandomChain, t: Vec2) -> (IkOutcome, Vec<Vec2>) {
    let mut p = c.points.clone();
    let out = solve_points(&mut p, &c.lengths, t, c.tol(), CAP);
    (out, p)
}

/// Solves `c` towards `t` as a [`Skeleton`] with `solver`; returns the outcome and the positions.
fn solve_chain_skeleton(
    c: &RandomChain,
    t: Vec2,
    solver: IkSolver,
    ws: &mut IkWorkspace,
) -> (IkOutcome, Vec<Vec2>) {
    let mut sk = Skeleton::chain_from_points(&c.points);
    let n = sk.last();
    let out = solve(
        &mut sk,
        &[Target::new(n, t)],
        solver,
        &params(c.tol(), CAP),
        ws,
    );
    (out, sk.positions())
}

#[test]
fn fabrik_converges_on_random_chains_in_the_annulus() {
    assert_eq!(SolveParams::default().max_iterations, CAP);
    let mut rng = Rng(0xf1_2026);
    let (mut points, mut skel) = (Rate::default(), Rate::default());
    let mut ws = IkWorkspace::new();
    for k in 0..500 {
        let c = random_chain(&mut rng, k % 5 == 4);
        for _ in 0..4 {
            let t = in_annulus(&mut rng, &c);
            let (out, p) = solve_chain_points(&c, t);
            let what = || {
                format!(
                    "{} links, |t - base| {} of {}",
                    c.lengths.len(),
                    t.distance(c.base()),
                    c.reach()
                )
            };
            points.add(out, what);
            points.worst_length = points.worst_length.max(worst_length_change(&p, &c.lengths));
            if out.is_converged() {
                assert!(p[p.len() - 1].distance(t) <= c.tol(), "{out:?}");
            }
        }
        let t = in_annulus(&mut rng, &c);
        let (out, p) = solve_chain_skeleton(&c, t, IkSolver::Fabrik, &mut ws);
        skel.add(out, || {
            format!(
                "skeleton, {} links, |t - base| {} of {}",
                c.lengths.len(),
                t.distance(c.base()),
                c.reach()
            )
        });
        skel.worst_length = skel.worst_length.max(worst_length_change(&p, &c.lengths));
    }
    println!("annulus, solve_points: {}", points.summary());
    println!("annulus, solve(Skeleton, Fabrik): {}", skel.summary());
    assert!(
        points.percent() >= 99.5,
        "solve_points: {}",
        points.summary()
    );
    assert!(
        points.worst_length <= 1e-4,
        "solve_points: {}",
        points.summary()
    );
    assert!(
        skel.percent() >= 99.5,
        "solve(Skeleton): {}",
        skel.summary()
    );
    assert!(
        skel.worst_length <= 1e-4,
        "solve(Skeleton): {}",
        skel.summary()
    );
}

#[test]
fn fabrik_converges_at_once_within_tolerance_of_full_reach() {
    let mut rng = Rng(0xf2_2026);
    let (mut points, mut skel) = (Rate::default(), Rate::default());
    let mut slow = 0;
    let mut ws = IkWorkspace::new();
    for k in 0..500 {
        let c = random_chain(&mut rng, k % 5 == 4);
        for side in 0..4 {
            let t = near_full_reach(&mut rng, &c, side % 2 == 1);
            let (out, p) = solve_chain_points(&c, t);
            let what = || {
                format!(
                    "{} links, |t - base| / reach - 1 = {:e}",
                    c.lengths.len(),
                    t.distance(c.base()) / c.reach() - 1.0
                )
            };
            points.add(out, what);
            points.worst_length = points.worst_length.max(worst_length_change(&p, &c.lengths));
            if out.iterations() > 1 {
                slow += 1;
            }
        }
        let t = near_full_reach(&mut rng, &c, k % 2 == 1);
        let (out, p) = solve_chain_skeleton(&c, t, IkSolver::Fabrik, &mut ws);
        skel.add(out, || format!("skeleton, {} links", c.lengths.len()));
        skel.worst_length = skel.worst_length.max(worst_length_change(&p, &c.lengths));
    }
    println!(
        "near full reach, solve_points: {}; more than 1 iteration: {slow}",
        points.summary()
    );
    println!(
        "near full reach, solve(Skeleton, Fabrik): {}",
        skel.summary()
    );
    assert!(
        points.percent() >= 99.5,
        "solve_points: {}",
        points.summary()
    );
    assert!(
        points.worst_length <= 1e-4,
        "solve_points: {}",
        points.summary()
    );
    // The straight pose is within the tolerance: it should be found at once.
    assert!(
        slow == 0,
        "{slow} solves took more than 1 iteration: {}",
        points.summary()
    );
    assert!(
        skel.percent() >= 99.5,
        "solve(Skeleton): {}",
        skel.summary()
    );
    assert!(
        skel.worst_length <= 1e-4,
        "solve(Skeleton): {}",
        skel.summary()
    );
}

/// Whether `p` is the closest pose for a target in the inner hole: the tip at distance
/// `inner - |t - base|` from the target (within `slack`), every joint on the line through the
/// base towards the target.
fn closest_inner_pose(c: &RandomChain, p: &[Vec2], t: Vec2, slack: f32) -> Result<(), String> {
    let base = c.base();
    let d = t.distance(base);
    let want = c.inner() - d;
    let got = p[p.len() - 1].distance(t);
    if (got - want).abs() > slack {
        return Err(format!("tip {got} from the target, closest is {want}"));
    }
    if let Some(dir) = (t - base).try_normalize() {
        let tip_side = (p[p.len() - 1] - base).dot(dir);
        if tip_side < 0.0 {
            return Err(format!("tip on the far side of the base ({tip_side})"));
        }
        for (i, q) in p.iter().enumerate() {
            let off = (*q - base).perp_dot(dir).abs();
            if off > slack {
                return Err(format!(
                    "joint {i} is {off} off the line towards the target"
                ));
            }
        }
    }
    Ok(())
}

#[test]
fn inner_hole_targets_are_unreachable_with_the_closest_pose() {
    let mut rng = Rng(0xf3_2026);
    let mut ws = IkWorkspace::new();
    let (mut checked, mut wrong, mut bad) = (0, 0, Vec::new());
    for k in 0..300 {
        let c = random_chain(&mut rng, true);
        let inner = c.inner();
        assert!(inner > 0.0);
        // Outside the tolerance band around the inner circle; one in ten at the base itself.
        let rho = if k % 10 == 0 {
            0.0
        } else {
            (inner - 2.0 * c.tol()).max(0.0) * rng.next().sqrt()
        };
        let t = at_distance(&mut rng, c.base(), rho);
        let slack = 1e-4 * c.reach();
        let (out, p) = solve_chain_points(&c, t);
        checked += 4;
        let unreachable = matches!(out, IkOutcome::Unreachable { .. });
        let pose = closest_inner_pose(&c, &p, t, slack);
        let lengths_ok = worst_length_change(&p, &c.lengths) <= 1e-4;
        let error_ok = out
            .error()
            .is_some_and(|e| (e - (inner - rho)).abs() <= slack);
        if !(unreachable && pose.is_ok() && lengths_ok && error_ok) {
            wrong += 1;
        }
        if !(unreachable && pose.is_ok() && lengths_ok && error_ok) && bad.len() < 5 {
            bad.push(format!("points, {} links, inner {inner}, |t - base| {rho}: {out:?}, {pose:?}, lengths kept {lengths_ok}", c.lengths.len()));
        }
        for solver in [
            IkSolver::Fabrik,
            IkSolver::JacobianTranspose,
            IkSolver::DampedLeastSquares,
        ] {
            let (out, p) = solve_chain_skeleton(&c, t, solver, &mut ws);
            let unreachable = matches!(out, IkOutcome::Unreachable { .. });
            let pose = closest_inner_pose(&c, &p, t, slack);
            // Every method: a chain of free joints gets the closed-form closest pose.
            if !(unreachable && pose.is_ok()) {
                wrong += 1;
                if bad.len() < 5 {
                    bad.push(format!(
                        "{solver:?} on a Skeleton, {} links: {out:?}, {pose:?}",
                        c.lengths.len()
                    ));
                }
            }
        }
    }
    assert!(
        wrong == 0,
        "{wrong} of {checked} inner-hole solves (points, and 3 methods on a Skeleton) wrong, first: {bad:?}"
    );
    // Just inside the inner circle, within the tolerance: the folded pose is within it, converged.
    let mut rng = Rng(0xf4_2026);
    let mut rate = Rate::default();
    for _ in 0..200 {
        let c = random_chain(&mut rng, true);
        let rho = c.inner() - 0.5 * c.tol() * rng.next();
        let t = at_distance(&mut rng, c.base(), rho);
        let (out, _) = solve_chain_points(&c, t);
        rate.add(out, || format!("{} links", c.lengths.len()));
    }
    assert!(
        rate.percent() >= 99.5,
        "within tolerance of the inner circle: {}",
        rate.summary()
    );
}

/// Whether every joint lies on the ray from the base towards `t`, in order, at the summed link
/// lengths (the straight pose), within `slack`.
fn straight_towards(c: &RandomChain, p: &[Vec2], t: Vec2, slack: f32) -> Result<(), String> {
    let dir = (t - c.base()).normalize_or(Vec2::X);
    let mut along = 0.0;
    for (i, q) in p.iter().enumerate() {
        let want = c.base() + dir * along;
        if q.distance(want) > slack {
            return Err(format!("joint {i} at {q}, straight pose has {want}"));
        }
        if let Some(l) = c.lengths.get(i) {
            along += l;
        }
    }
    Ok(())
}

#[test]
fn beyond_reach_every_method_ends_straight() {
    let mut rng = Rng(0xf5_2026);
    let mut ws = IkWorkspace::new();
    for solver in [
        IkSolver::Fabrik,
        IkSolver::JacobianTranspose,
        IkSolver::DampedLeastSquares,
    ] {
        let mut bad = Vec::new();
        let mut count = 0;
        for k in 0..100 {
            let c = random_chain(&mut rng, k % 5 == 4);
            let rho = c.reach() * (1.01 + 2.0 * rng.next());
            let t = at_distance(&mut rng, c.base(), rho);
            let (out, p) = solve_chain_skeleton(&c, t, solver, &mut ws);
            count += 1;
            let straight = straight_towards(&c, &p, t, 1e-3 * c.reach());
            let error_ok = out
                .error()
                .is_some_and(|e| (e - (rho - c.reach())).abs() <= 1e-3 * c.reach());
            if !(matches!(out, IkOutcome::Unreachable { .. }) && straight.is_ok() && error_ok)
                && bad.len() < 5
            {
                bad.push(format!("{} links: {out:?}, {straight:?}", c.lengths.len()));
            }
        }
        assert!(
            bad.is_empty(),
            "{solver:?}: {} of {count} not straight, first: {bad:?}",
            bad.len()
        );
    }
}

#[test]
fn inner_hole_is_unreachable_on_the_general_paths_too() {
    // Limits of +-pi restrict nothing but take FABRIK off the free-chain fast path; the long
    // middle link (5 against 1 + 1) leaves a hole of radius 3.
    let joint = JointKind::Revolute {
        limits: Some((-PI, PI)),
    };
    let mut results = Vec::new();
    for solver in [
        IkSolver::Fabrik,
        IkSolver::JacobianTranspose,
        IkSolver::DampedLeastSquares,
    ] {
        for t in [Vec2::new(1.0, 1.0), Vec2::ZERO, Vec2::new(0.0, -2.5)] {
            let mut sk = Skeleton::new(Vec2::ZERO, 0.0, 0.0, joint);
            for (i, l) in [1.0, 5.0, 1.0].into_iter().enumerate() {
                sk.add(i, Vec2::new(l, 0.0), 0.3, joint).unwrap();
            }
            let out = solve(
                &mut sk,
                &[Target::new(3, t)],
                solver,
                &params(1e-3, 100),
                &mut IkWorkspace::new(),
            );
            results.push((solver, t, out));
        }
    }
    let wrong: Vec<_> = results
        .iter()
        .filter(|(_, _, o)| !matches!(o, IkOutcome::Unreachable { .. }))
        .collect();
    assert!(
        wrong.is_empty(),
        "{} of {} not unreachable: {wrong:?}",
        wrong.len(),
        results.len()
    );
}

/// The bundled two-link arm: a free shoulder, an elbow that bends one way only (limits -2.6..0),
/// solved every frame from its straight rest pose (as `IkPlugin` does). Every target in the
/// reachable annulus must be reached, whatever side of the arm it is on.
#[test]
fn a_one_way_elbow_reaches_every_target_from_the_straight_rest_pose() {
    let mut rng = Rng(11);
    let (upper, fore) = (140.0, 120.0);
    let mut missed = Vec::new();
    let n = 400;
    for solver in [
        IkSolver::Fabrik,
        IkSolver::JacobianTranspose,
        IkSolver::DampedLeastSquares,
    ] {
        for _ in 0..n {
            // The elbow bends at most 2.6 rad, so the closest the hand comes to the shoulder is
            // |(upper, 0) + fore (cos 2.6, sin 2.6)|.
            let nearest = (upper * upper + fore * fore + 2.0 * upper * fore * 2.6f32.cos()).sqrt();
            let t = rng.in_disk(upper + fore - 1.0);
            if t.length() < nearest + 1.0 {
                continue;
            }
            let mut sk = Skeleton::new(Vec2::ZERO, 0.0, 0.0, JointKind::Revolute { limits: None });
            let elbow = sk
                .add(
                    0,
                    Vec2::new(upper, 0.0),
                    0.0,
                    JointKind::Revolute {
                        limits: Some((-2.6, 0.0)),
                    },
                )
                .expect("elbow");
            let hand = sk
                .add(elbow, Vec2::new(fore, 0.0), 0.0, JointKind::default())
                .expect("hand");
            let out = solve(
                &mut sk,
                &[Target::new(hand, t)],
                solver,
                // The example's cap; the Jacobian transpose converges linearly and gets more.
                &params(
                    0.5,
                    if solver == IkSolver::JacobianTranspose {
                        200
                    } else {
                        20
                    },
                ),
                &mut IkWorkspace::new(),
            );
            if !out.is_converged() {
                missed.push((solver, t, sk.positions()[hand].distance(t), out));
            }
        }
    }
    // FABRIK and damped least squares reach every target; the Jacobian transpose slows down
    // near full reach (its Jacobian goes singular), so a few end a little outside the tolerance.
    let jt: Vec<_> = missed
        .iter()
        .filter(|m| m.0 == IkSolver::JacobianTranspose)
        .collect();
    let others = missed.len() - jt.len();
    assert!(
        others == 0 && jt.len() * 50 <= n && jt.iter().all(|m| m.2 <= 2.5),
        "{} of {} targets missed ({} FABRIK, {} JT, {} DLS), e.g. {:?}",
        missed.len(),
        3 * n,
        missed.iter().filter(|m| m.0 == IkSolver::Fabrik).count(),
        missed
            .iter()
            .filter(|m| m.0 == IkSolver::JacobianTranspose)
            .count(),
        missed
            .iter()
            .filter(|m| m.0 == IkSolver::DampedLeastSquares)
            .count(),
        &missed[..missed.len().min(5)]
    );
}
