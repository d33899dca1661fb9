//! Property tests: any chain and any target (NaN and infinities included) end in a finite pose,
//! without a panic.

use bevy::math::Vec2;
use inbetween_ik::prelude::*;
use proptest::prelude::*;

fn coord() -> impl Strategy<Value = f32> {
    prop_oneof![
        8 => -20.0f32..20.0,
        1 => Just(0.0f32),
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(f32::NEG_INFINITY),
        1 => Just(1e30f32),
        1 => -1e6f32..1e6,
    ]
}

fn joint() -> impl Strategy<Value = JointKind> {
    prop_oneof![
        3 => Just(JointKind::default()),
        2 => (-4.0f32..4.0, -4.0f32..4.0)
            .prop_map(|(a, b)| JointKind::Revolute { limits: Some((a, b)) }),
        1 => (-1.0f32..1.0, -1.0f32..1.0, -3.0f32..3.0, -3.0f32..3.0).prop_map(|(x, y, a, b)| {
            JointKind::Prismatic { axis: Vec2::new(x, y), limits: (a, b) }
        }),
        1 => Just(JointKind::Fixed),
    ]
}

fn link() -> impl Strategy<Value = (Vec2, f32, JointKind, usize)> {
    (
        prop_oneof![3 => -3.0f32..3.0, 1 => Just(0.0f32)],
        prop_oneof![3 => -3.0f32..3.0, 1 => Just(0.0f32)],
        -7.0f32..7.0,
        joint(),
        0usize..100,
    )
        .prop_map(|(x, y, a, j, p)| (Vec2::new(x, y), a, j, p))
}

fn solver() -> impl Strategy<Value = IkSolver> {
    prop_oneof![
        Just(IkSolver::Fabrik),
        Just(IkSolver::JacobianTranspose),
        Just(IkSolver::DampedLeastSquares),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn skeleton_solves_are_total(
        links in prop::collection::vec(link(), 0..12),
        targets in prop::collection::vec((0usize..100, coord(), coord()), 0..4),
        solver in solver(),
        pinned in any::<bool>(),
        tol in prop_oneof![Just(1e-3f32), Just(0.0f32), Just(f32::NAN), Just(-1.0f32)],
    ) {
        let mut sk = Skeleton::new(Vec2::new(0.5, -0.5), 0.3, 0.0, JointKind::default());
        for (offset, angle, j, p) in links {
            let parent = p % sk.len();
            sk.add(parent, offset, angle, j);
        }
        // Joints edited in place skip sanitizing: reversed and NaN limits must not panic either.
        if let Some(n) = sk.nodes_mut().last_mut() {
            if n.angle > 3.0 {
                n.joint = JointKind::Revolute { limits: Some((1.0, -1.0)) };
            } else if n.angle < -3.0 {
                n.joint = JointKind::Prismatic { axis: Vec2::ZERO, limits: (f32::NAN, -2.0) };
            }
        }
        let targets: Vec<Target> = targets
            .into_iter()
            .map(|(n, x, y)| Target::new(n % (sk.len() + 1), Vec2::new(x, y)))
            .collect();
        let before = sk.clone();
        let params = SolveParams { tolerance: tol, max_iterations: 40, pinned_root: pinned, ..SolveParams::default() };
        let out = solve(&mut sk, &targets, solver, &params, &mut IkWorkspace::new());
        match out {
            IkOutcome::InvalidInput => prop_assert_eq!(format!("{sk:?}"), format!("{before:?}")),
            o => prop_assert!(o.error().is_some_and(f32::is_finite), "{:?}", o),
        }
        prop_assert!(sk.is_finite());
        prop_assert!(sk.positions().iter().all(|p| p.is_finite()));
    }

    #[test]
    fn solve_points_is_total(
        pts in prop::collection::vec((-10.0f32..10.0, -10.0f32..10.0), 0..16),
        lens in prop::collection::vec(prop_oneof![3 => 0.0f32..3.0, 1 => Just(0.0f32), 1 => Just(f32::NAN), 1 => Just(-1.0f32)], 0..16),
        tx in coord(),
        ty in coord(),
    ) {
        let mut p: Vec<Vec2> = pts.into_iter().map(|(x, y)| Vec2::new(x, y)).collect();
        let before = p.clone();
        let out = solve_points(&mut p, &lens, Vec2::new(tx, ty), 1e-3, 50);
        match out {
            IkOutcome::InvalidInput => prop_assert_eq!(&p, &before),
            o => prop_assert!(o.error().is_some_and(f32::is_finite), "{:?}", o),
        }
        prop_assert!(p.iter().all(|v| v.is_finite()));
    }
}
