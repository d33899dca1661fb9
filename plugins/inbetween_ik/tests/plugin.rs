//! IkPlugin in a headless App: the propagated GlobalTransform of the effector lands on the target.

use bevy::prelude::*;
use bevy::transform::TransformPlugin;
use inbetween_ik::prelude::*;

fn app() -> App {
    let mut app = App::new();
    app.add_plugins((TransformPlugin, IkPlugin));
    app
}

/// A three-link arm under `parent` (or at the top): root, two joints, effector, unit links on +x.
fn arm(app: &mut App, parent: Option<Entity>, at: Vec3) -> [Entity; 4] {
    let world = app.world_mut();
    let mut root = world.spawn((Transform::from_translation(at), Joint::default()));
    if let Some(p) = parent {
        root.insert(ChildOf(p));
    }
    let root = root.id();
    let a = world
        .spawn((
            Transform::from_xyz(1.0, 0.0, 0.0),
            ChildOf(root),
            Joint::default(),
        ))
        .id();
    let b = world
        .spawn((
            Transform::from_xyz(1.0, 0.0, 0.0),
            ChildOf(a),
            Joint::default(),
        ))
        .id();
    let e = world
        .spawn((Transform::from_xyz(1.0, 0.0, 0.0), ChildOf(b)))
        .id();
    [root, a, b, e]
}

fn world_pos(app: &App, e: Entity) -> Vec2 {
    app.world()
        .get::<GlobalTransform>(e)
        .map(|g| g.translation().truncate())
        .unwrap_or(Vec2::NAN)
}

#[test]
fn effector_global_transform_reaches_target() {
    let mut app = app();
    let [root, _, _, eff] = arm(&mut app, None, Vec3::new(1.0, 2.0, 0.0));
    let target = app
        .world_mut()
        .spawn(Transform::from_xyz(2.0, 4.0, 0.0))
        .id();
    let chain = app.world_mut().spawn(IkChain::new(root, eff, target)).id();
    app.update();
    let p = world_pos(&app, eff);
    assert!(p.distance(Vec2::new(2.0, 4.0)) <= 1e-3 + 1e-5, "{p}");
    assert_eq!(world_pos(&app, root), Vec2::new(1.0, 2.0));
    let status = app.world().get::<IkStatus>(chain).and_then(|s| s.outcome);
    assert!(status.is_some_and(|o| o.is_converged()), "{status:?}");

    // Move the target: solved again in the same frame, before propagation.
    app.world_mut()
        .entity_mut(target)
        .insert(Transform::from_xyz(-0.5, 1.0, 0.0));
    app.update();
    let p = world_pos(&app, eff);
    assert!(p.distance(Vec2::new(-0.5, 1.0)) <= 1e-3 + 1e-5, "{p}");
}

#[test]
fn works_under_a_rotated_scaled_parent_with_every_solver() {
    for solver in [
        IkSolver::Fabrik,
        IkSolver::JacobianTranspose,
        IkSolver::DampedLeastSquares,
    ] {
        let mut app = app();
        let parent = app
            .world_mut()
            .spawn(
                Transform::from_xyz(3.0, -1.0, 0.0)
                    .with_rotation(Quat::from_rotation_z(0.7))
                    .with_scale(Vec3::splat(2.0)),
            )
            .id();
        let [root, _, _, eff] = arm(&mut app, Some(parent), Vec3::new(0.5, 0.0, 0.0));
        // Target inside a hierarchy too.
        let holder = app
            .world_mut()
            .spawn(Transform::from_xyz(1.0, 1.0, 0.0))
            .id();
        let target = app
            .world_mut()
            .spawn((Transform::from_xyz(1.0, 3.0, 0.0), ChildOf(holder)))
            .id();
        app.world_mut().spawn(
            IkChain::new(root, eff, target)
                .with_solver(solver)
                .with_max_iterations(2000),
        );
        app.update();
        let p = world_pos(&app, eff);
        let t = world_pos(&app, target);
        assert!(p.distance(t) <= 1e-3 + 1e-4, "{solver:?}: {p} vs {t}");
    }
}

#[test]
fn limits_and_prismatic_joints_are_respected() {
    let mut app = app();
    let root = app
        .world_mut()
        .spawn((
            Transform::default(),
            Joint::Revolute {
                limits: Some((-1.0, 1.0)),
            },
        ))
        .id();
    let a = app
        .world_mut()
        .spawn((
            Transform::from_xyz(1.0, 0.0, 0.0),
            ChildOf(root),
            Joint::Revolute {
                limits: Some((-0.5, 0.5)),
            },
        ))
        .id();
    let slide = app
        .world_mut()
        .spawn((
            Transform::from_xyz(1.0, 0.0, 0.0),
            ChildOf(a),
            Joint::Prismatic {
                axis: Vec2::X,
                limits: (0.5, 2.5),
            },
        ))
        .id();
    let target = app
        .world_mut()
        .spawn(Transform::from_xyz(2.5, 1.5, 0.0))
        .id();
    app.world_mut().spawn(IkChain::new(root, slide, target));
    app.update();
    let p = world_pos(&app, slide);
    assert!(p.distance(Vec2::new(2.5, 1.5)) <= 1e-3 + 1e-5, "{p}");
    let w = app.world();
    let angle = |e| {
        w.get::<Transform>(e)
            .map(|t| t.rotation.to_euler(EulerRot::ZYX).0)
            .unwrap_or(f32::NAN)
    };
    assert!((-1.0 - 1e-5..=1.0 + 1e-5).contains(&angle(root)));
    assert!((-0.5 - 1e-5..=0.5 + 1e-5).contains(&angle(a)));
    let t = w
        .get::<Transform>(slide)
        .map(|t| t.translation)
        .unwrap_or(Vec3::NAN);
    assert!((0.5..=2.5).contains(&t.x) && t.y == 0.0, "{t}");
}

#[test]
fn chains_sharing_a_root_are_solved_as_a_tree() {
    let mut app = app();
    let w = app.world_mut();
    let root = w.spawn((Transform::default(), Joint::default())).id();
    let spine = w
        .spawn((Transform::from_xyz(0.0, 1.0, 0.0), ChildOf(root)))
        .id();
    let arm = |w: &mut World, dir: f32| {
        let mut last = spine;
        for _ in 0..3 {
            last = w
                .spawn((Transform::from_xyz(dir, 0.0, 0.0), ChildOf(last)))
                .id();
        }
        last
    };
    let left = arm(w, -1.0);
    let right = arm(w, 1.0);
    let tl = w.spawn(Transform::from_xyz(-2.0, 2.5, 0.0)).id();
    let tr = w.spawn(Transform::from_xyz(2.2, 2.0, 0.0)).id();
    w.spawn(IkChain::new(root, left, tl).with_max_iterations(200));
    w.spawn(IkChain::new(root, right, tr).with_max_iterations(200));
    app.update();
    assert!(world_pos(&app, left).distance(Vec2::new(-2.0, 2.5)) <= 1.1e-3);
    assert!(world_pos(&app, right).distance(Vec2::new(2.2, 2.0)) <= 1.1e-3);
}

#[test]
fn bad_input_keeps_the_pose() {
    let mut app = app();
    let [root, a, _, eff] = arm(&mut app, None, Vec3::ZERO);
    let target = app
        .world_mut()
        .spawn(Transform::from_xyz(f32::NAN, 0.0, 0.0))
        .id();
    let chain = app.world_mut().spawn(IkChain::new(root, eff, target)).id();
    // An effector that isn't below the root.
    let stray = app.world_mut().spawn(Transform::default()).id();
    let other = app.world_mut().spawn(IkChain::new(a, stray, target)).id();
    app.update();
    assert_eq!(world_pos(&app, eff), Vec2::new(3.0, 0.0));
    for c in [chain, other] {
        let status = app.world().get::<IkStatus>(c).and_then(|s| s.outcome);
        assert_eq!(status, Some(IkOutcome::InvalidInput));
    }
    // Disabled: nothing is solved.
    app.world_mut()
        .entity_mut(target)
        .insert(Transform::from_xyz(1.0, 1.0, 0.0));
    app.world_mut().resource_mut::<IkSettings>().enabled = false;
    app.update();
    assert_eq!(world_pos(&app, eff), Vec2::new(3.0, 0.0));
}

#[test]
fn solve_chains_now_poses_joints_immediately() {
    let mut app = app();
    let [root, _, _, eff] = arm(&mut app, None, Vec3::ZERO);
    let target = app
        .world_mut()
        .spawn(Transform::from_xyz(0.0, 2.5, 0.0))
        .id();
    let chain = IkChain::new(root, eff, target);
    let out = solve_chains_now(app.world_mut(), &[chain]);
    assert!(out.is_converged(), "{out:?}");
    // Local transforms are solved already; compose them by hand (no propagation yet).
    let w = app.world();
    let mut m = GlobalTransform::IDENTITY;
    let mut e = Some(eff);
    let mut path = Vec::new();
    while let Some(x) = e {
        path.push(x);
        e = w.get::<ChildOf>(x).map(|c| c.parent());
    }
    for x in path.iter().rev() {
        m = m.mul_transform(*w.get::<Transform>(*x).unwrap_or(&Transform::IDENTITY));
    }
    assert!(m.translation().truncate().distance(Vec2::new(0.0, 2.5)) <= 1.1e-3);
    // Mismatched roots are refused.
    let other = IkChain::new(eff, eff, target);
    assert_eq!(
        solve_chains_now(app.world_mut(), &[chain, other]),
        IkOutcome::InvalidInput
    );
}
