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
        // Slower to straighten fully near the singular pose; the error is close to the optimum.
        let err = out.error().unwrap_or(f32::INFINITY);
        assert!(err < 45.0 + 0.25, "{solver:?}: {err}");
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
    // A Fixed effector joint keeps the free-chain fast path; an unpinned root forces the general
    // path; both reach.
    let mut rng = Rng(6);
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
        // Same chain with tiny (inactive) limits everywhere goes through the general path.
        let mut lim = limited_chain(5, PI);
        let out = solve(
            &mut lim,
            &[Target::new(5, t)],
            IkSolver::Fabrik,
            &params(1e-3, 200),
            &mut IkWorkspace::new(),
        );
        assert!(out.is_converged(), "{out:?}");
        assert!(lim.positions()[5].distance(t) <= 1e-3 + 1e-5);
        link_lengths_kept(&[1.0; 5], &lim);
    }
}
