//! A game using `IkPlugin` with no editor: a ten-link arm with joint limits follows the cursor.
//! The arm is a hierarchy of entities (each link a child with `ChildOf` and a `Joint`), the target
//! is an entity moved to the cursor, and the chain is drawn with gizmos, so no assets are needed.
//!
//! Run: `cargo run -p inbetween_ik --example follow_cursor` (press 1, 2, 3 to switch between
//! FABRIK, Jacobian transpose and damped least squares; the colour shows the last outcome).

use bevy::color::palettes::css;
use bevy::prelude::*;
use bevy::transform::TransformSystems;
use inbetween_ik::prelude::*;

fn main() {
    App::new()
        .add_plugins((DefaultPlugins, IkPlugin))
        .add_systems(Startup, setup)
        .add_systems(Update, (move_target_to_cursor, pick_solver))
        .add_systems(PostUpdate, draw_arm.after(TransformSystems::Propagate))
        .run();
}

/// Marks the entity that follows the cursor.
#[derive(Component)]
struct CursorTarget;

/// The arm's joints, root first, and the chain entity.
#[derive(Resource)]
struct Arm {
    joints: Vec<Entity>,
    chain: Entity,
}

fn setup(mut commands: Commands) {
    commands.spawn(Camera2d);
    let target = commands
        .spawn((Transform::from_xyz(150.0, 100.0, 0.0), CursorTarget))
        .id();
    let root = commands
        .spawn((
            Transform::from_xyz(0.0, -250.0, 0.0).with_rotation(Quat::from_rotation_z(1.2)),
            Joint::Revolute {
                limits: Some((-0.2, 2.9)),
            },
        ))
        .id();
    let mut joints = vec![root];
    let mut last = root;
    for _ in 0..10 {
        last = commands
            .spawn((
                Transform::from_xyz(45.0, 0.0, 0.0),
                ChildOf(last),
                Joint::Revolute {
                    limits: Some((-1.0, 1.0)),
                },
            ))
            .id();
        joints.push(last);
    }
    let chain = commands
        .spawn(IkChain::new(root, last, target).with_tolerance(0.5))
        .id();
    commands.insert_resource(Arm { joints, chain });
}

fn move_target_to_cursor(
    windows: Query<&Window>,
    cameras: Query<(&Camera, &GlobalTransform)>,
    mut targets: Query<&mut Transform, With<CursorTarget>>,
) {
    let Ok(window) = windows.single() else {
        return;
    };
    let Some(cursor) = window.cursor_position() else {
        return;
    };
    let Ok((camera, camera_transform)) = cameras.single() else {
        return;
    };
    let Ok(world) = camera.viewport_to_world_2d(camera_transform, cursor) else {
        return;
    };
    for mut t in &mut targets {
        t.translation = world.extend(0.0);
    }
}

fn pick_solver(keys: Res<ButtonInput<KeyCode>>, arm: Res<Arm>, mut chains: Query<&mut IkChain>) {
    let solver = if keys.just_pressed(KeyCode::Digit1) {
        IkSolver::Fabrik
    } else if keys.just_pressed(KeyCode::Digit2) {
        IkSolver::JacobianTranspose
    } else if keys.just_pressed(KeyCode::Digit3) {
        IkSolver::DampedLeastSquares
    } else {
        return;
    };
    if let Ok(mut chain) = chains.get_mut(arm.chain) {
        chain.solver = solver;
    }
}

fn draw_arm(
    mut gizmos: Gizmos,
    arm: Res<Arm>,
    globals: Query<&GlobalTransform>,
    status: Query<&IkStatus>,
    targets: Query<&GlobalTransform, With<CursorTarget>>,
) {
    let colour = match status.get(arm.chain).ok().and_then(|s| s.outcome) {
        Some(IkOutcome::Converged { .. }) => css::LIME,
        Some(IkOutcome::Unreachable { .. }) => css::ORANGE,
        Some(IkOutcome::IterationCap { .. }) => css::YELLOW,
        _ => css::RED,
    };
    let points: Vec<Vec2> = arm
        .joints
        .iter()
        .filter_map(|e| globals.get(*e).ok())
        .map(|g| g.translation().truncate())
        .collect();
    for w in points.windows(2) {
        gizmos.line_2d(w[0], w[1], colour);
    }
    for p in &points {
        gizmos.circle_2d(*p, 5.0, css::WHITE);
    }
    for t in &targets {
        gizmos.circle_2d(t.translation().truncate(), 10.0, css::AQUA);
    }
}
