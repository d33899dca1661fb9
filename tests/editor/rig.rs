//! Rigging: linking shapes with the joint tool, forward kinematics through the hierarchy, unlinking,
//! the IK handle, and the other tools on children of transformed parents.

use bevy::prelude::*;
use inbetween::history::{Change, EditorCommand};
use inbetween::tools::Tool;
use inbetween::tools::ik_handle::{IkToolSettings, SOLVERS};
use inbetween_shapes::ShapeId;

use crate::harness::{Editor, assert_near};

/// World positions agree to this after a round trip through screen pixels and propagation.
const EPS: f32 = 1e-3;

fn assert_same_pose(a: &GlobalTransform, b: &GlobalTransform, eps: f32) {
    let (sa, ra, ta) = a.to_scale_rotation_translation();
    let (sb, rb, tb) = b.to_scale_rotation_translation();
    assert!((ta - tb).length() <= eps, "translation {ta} vs {tb}");
    assert!((sa - sb).length() <= eps, "scale {sa} vs {sb}");
    assert!(ra.angle_between(rb) <= eps, "rotation {ra} vs {rb}");
}

/// Two rectangles: a parent on the left, a child on the right (pivots at their centres).
fn two_shapes() -> (Editor, ShapeId, ShapeId) {
    let mut editor = Editor::new();
    let parent = editor.draw_rectangle(Vec2::new(-250.0, -50.0), Vec2::new(-50.0, 50.0));
    let child = editor.draw_rectangle(Vec2::new(100.0, -30.0), Vec2::new(220.0, 30.0));
    (editor, parent.id, child.id)
}

/// Clicks `parent`, then `child`, with the joint tool.
fn link(editor: &mut Editor, parent: Vec2, child: Vec2) {
    editor.use_tool(KeyCode::KeyJ, Tool::Joint);
    let (a, b) = (editor.screen_of(parent), editor.screen_of(child));
    editor.click(a);
    editor.click(b);
}

fn turn(angle: f32) -> Quat {
    Quat::from_rotation_z(angle)
}

#[test]
fn the_joint_tool_links_keeping_the_world_pose() {
    let (mut editor, parent, child) = two_shapes();
    // A turned, scaled parent, so the child's local transform is not its world one.
    let before = editor.local(parent);
    let turned = Transform {
        rotation: turn(0.4),
        scale: Vec3::new(1.5, 1.5, 1.0),
        ..before
    };
    editor.execute(EditorCommand::SetTransforms(vec![Change {
        id: parent,
        before,
        after: turned,
    }]));
    let world_before = editor.global(child);
    link(&mut editor, Vec2::new(-150.0, 0.0), Vec2::new(160.0, 0.0));
    assert_eq!(editor.parent_of(child), Some(parent));
    assert!(editor.joint_of(child).is_some(), "the child has a joint");
    assert_ne!(editor.local(child), world_before.compute_transform());
    editor.frames(1);
    assert_same_pose(&editor.global(child), &world_before, EPS);
    assert_eq!(
        editor
            .app
            .world()
            .resource::<inbetween::history::History>()
            .undo_label(),
        Some("Link Joint".into())
    );
}

#[test]
fn a_cycle_or_a_self_link_is_refused_with_a_message() {
    let (mut editor, parent, child) = two_shapes();
    link(&mut editor, Vec2::new(-150.0, 0.0), Vec2::new(160.0, 0.0));
    assert_eq!(editor.parent_of(child), Some(parent));
    let history = editor
        .app
        .world()
        .resource::<inbetween::history::History>()
        .len();
    let before = (editor.local(parent), editor.local(child));
    // Child, then parent: the parent would hang from its own child.
    link(&mut editor, Vec2::new(160.0, 0.0), Vec2::new(-150.0, 0.0));
    assert_eq!(editor.parent_of(parent), None);
    assert_eq!(editor.parent_of(child), Some(parent));
    assert!(
        editor.last_error().is_some_and(|e| e.contains("cycle")),
        "{:?}",
        editor.last_error()
    );
    assert_eq!((editor.local(parent), editor.local(child)), before);
    // A shape under itself.
    link(&mut editor, Vec2::new(-150.0, 0.0), Vec2::new(-150.0, 0.0));
    assert_eq!(editor.parent_of(parent), None);
    assert!(editor.last_error().is_some_and(|e| e.contains("itself")));
    // Escape forgets a picked parent: the next click picks a parent again.
    let (a, b) = (
        editor.screen_of(Vec2::new(160.0, 0.0)),
        editor.screen_of(Vec2::new(-150.0, 0.0)),
    );
    editor.click(a);
    editor.tap(KeyCode::Escape);
    editor.click(b);
    assert_eq!(editor.parent_of(parent), None);
    assert_eq!(
        *editor
            .app
            .world()
            .resource::<inbetween::tools::joint::JointTool>(),
        inbetween::tools::joint::JointTool::ParentPicked { parent }
    );
    assert_eq!(
        editor
            .app
            .world()
            .resource::<inbetween::history::History>()
            .len(),
        history,
        "refused links are not recorded"
    );
}

#[test]
fn moving_the_parent_carries_the_child() {
    let (mut editor, parent, child) = two_shapes();
    link(&mut editor, Vec2::new(-150.0, 0.0), Vec2::new(160.0, 0.0));
    let local = editor.local(child);
    let world = editor.global(child).translation();
    editor.use_tool(KeyCode::KeyV, Tool::Select);
    let parent_screen = editor.screen_of(Vec2::new(-150.0, 0.0));
    editor.click(parent_screen);
    assert_eq!(editor.selection(), vec![parent]);
    // Away from the pivot marker (a plain drag there moves the shape too).
    editor.drag_world(Vec2::new(-120.0, 20.0), Vec2::new(-70.0, 100.0));
    editor.frames(1);
    assert_eq!(
        editor.local(child),
        local,
        "the child's local transform is untouched"
    );
    let moved = editor.global(child).translation();
    assert_near(
        moved.truncate(),
        world.truncate() + Vec2::new(50.0, 80.0),
        0.05,
    );
    // Selecting both and moving them moves the child once, with its parent.
    editor.key_down(KeyCode::ShiftLeft);
    let child_screen = editor.screen_of(moved.truncate());
    editor.click(child_screen);
    editor.key_up(KeyCode::ShiftLeft);
    assert_eq!(editor.selection().len(), 2);
    editor.drag_world(Vec2::new(-120.0, 100.0), Vec2::new(-120.0, 20.0));
    editor.frames(1);
    assert_eq!(editor.local(child), local);
    assert_near(
        editor.global(child).translation().truncate(),
        moved.truncate() - Vec2::new(0.0, 80.0),
        0.05,
    );
}

#[test]
fn unlink_keeps_the_world_pose_and_link_and_unlink_undo_and_redo() {
    let (mut editor, parent, child) = two_shapes();
    let top = editor.local(child);
    link(&mut editor, Vec2::new(-150.0, 0.0), Vec2::new(160.0, 0.0));
    let linked = editor.local(child);
    // Turn the parent so the child swings round with it.
    let p = editor.local(parent);
    editor.execute(EditorCommand::SetTransforms(vec![Change {
        id: parent,
        before: p,
        after: Transform {
            rotation: turn(0.7),
            ..p
        },
    }]));
    let world = editor.global(child);
    assert!((world.translation() - top.translation).length() > 10.0);
    // Alt-click the child: back to top level, where it is now.
    editor.use_tool(KeyCode::KeyJ, Tool::Joint);
    let at = editor.screen_of(world.translation().truncate());
    editor.key_down(KeyCode::AltLeft);
    editor.click(at);
    editor.key_up(KeyCode::AltLeft);
    assert_eq!(editor.parent_of(child), None);
    assert_eq!(editor.joint_of(child), None);
    editor.frames(1);
    assert_same_pose(&editor.global(child), &world, EPS);
    assert_same_pose(&GlobalTransform::from(editor.local(child)), &world, EPS);

    // Undo the unlink: linked again with the same local transform.
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert_eq!(editor.parent_of(child), Some(parent));
    assert_eq!(editor.local(child), linked);
    assert!(editor.joint_of(child).is_some());
    // Undo the turn and the link: top level where it started.
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert_eq!(editor.parent_of(child), None);
    assert_eq!(editor.local(child), top);
    // Redo all three.
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyY);
    assert_eq!(editor.parent_of(child), Some(parent));
    assert_eq!(editor.local(child), linked);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyY);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyY);
    assert_eq!(editor.parent_of(child), None);
    editor.frames(1);
    assert_same_pose(&editor.global(child), &world, EPS);
}

/// Three small squares with pivots at (0, 0), (150, 0) and (270, 0), linked into a chain.
fn arm() -> (Editor, [ShapeId; 3]) {
    let mut editor = Editor::new();
    let square = |c: Vec2| (c - Vec2::splat(20.0), c + Vec2::splat(20.0));
    let centres = [
        Vec2::new(0.0, 0.0),
        Vec2::new(150.0, 0.0),
        Vec2::new(270.0, 0.0),
    ];
    let ids = centres.map(|c| {
        let (a, b) = square(c);
        editor.draw_rectangle(a, b).id
    });
    link(&mut editor, centres[0], centres[1]);
    link(&mut editor, centres[1], centres[2]);
    assert_eq!(editor.parent_of(ids[1]), Some(ids[0]));
    assert_eq!(editor.parent_of(ids[2]), Some(ids[1]));
    editor.frames(1);
    (editor, ids)
}

fn pivots(editor: &Editor, ids: &[ShapeId]) -> Vec<Vec2> {
    ids.iter()
        .map(|id| editor.global(*id).translation().truncate())
        .collect()
}

#[test]
fn the_ik_handle_drags_an_effector_onto_the_target_in_one_undoable_command() {
    let (mut editor, ids) = arm();
    let rest: Vec<Transform> = ids.iter().map(|id| editor.local(*id)).collect();
    let history = editor
        .app
        .world()
        .resource::<inbetween::history::History>()
        .len();
    editor.use_tool(KeyCode::KeyI, Tool::IkHandle);
    let target = Vec2::new(140.0, 160.0);
    editor.drag_world(Vec2::new(270.0, 0.0), target);
    editor.frames(1);
    let p = pivots(&editor, &ids);
    let tolerance = IkToolSettings::default().tolerance;
    // The target went through screen pixels: allow for the round trip.
    assert_near(p[2], target, tolerance + 0.01);
    assert!((p[1].distance(p[0]) - 150.0).abs() < 1e-4, "{p:?}");
    assert!((p[2].distance(p[1]) - 120.0).abs() < 1e-4, "{p:?}");
    assert_near(p[0], Vec2::ZERO, 1e-4);
    assert_eq!(
        editor
            .app
            .world()
            .resource::<inbetween::history::History>()
            .len(),
        history + 1,
        "the drag is one command"
    );
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    let back: Vec<Transform> = ids.iter().map(|id| editor.local(*id)).collect();
    assert_eq!(back, rest, "one undo restores the pose");
}

#[test]
fn every_solver_follows_and_unreachable_targets_stretch_without_nan() {
    for (solver, name) in SOLVERS {
        let (mut editor, ids) = arm();
        editor
            .app
            .world_mut()
            .resource_mut::<IkToolSettings>()
            .solver = solver;
        editor.use_tool(KeyCode::KeyI, Tool::IkHandle);
        let target = Vec2::new(100.0, 180.0);
        editor.drag_world(Vec2::new(270.0, 0.0), target);
        editor.frames(1);
        let p = pivots(&editor, &ids);
        assert!(p[2].distance(target) < 0.5, "{name}: {p:?}");
        assert!((p[1].distance(p[0]) - 150.0).abs() < 1e-3, "{name}: {p:?}");
        // Far out of reach (270): the arm points straight at the target.
        let far = Vec2::new(-400.0, 300.0);
        editor.drag_world(p[2], far);
        editor.frames(1);
        let p = pivots(&editor, &ids);
        assert!(p.iter().all(|v| v.is_finite()), "{name}: {p:?}");
        let dir = far.normalize();
        assert!(
            (p[2] - dir * 270.0).length() < 5.0,
            "{name}: stretched towards the target: {p:?}"
        );
    }
}

#[test]
fn escape_during_an_ik_drag_puts_the_chain_back() {
    let (mut editor, ids) = arm();
    let rest: Vec<Transform> = ids.iter().map(|id| editor.local(*id)).collect();
    let history = editor
        .app
        .world()
        .resource::<inbetween::history::History>()
        .len();
    editor.use_tool(KeyCode::KeyI, Tool::IkHandle);
    let from = editor.screen_of(Vec2::new(270.0, 0.0));
    let to = editor.screen_of(Vec2::new(100.0, 150.0));
    editor.move_to(from);
    editor.press(MouseButton::Left);
    editor.move_to(to);
    assert_ne!(editor.local(ids[0]), rest[0], "the chain follows live");
    editor.tap(KeyCode::Escape);
    editor.release(MouseButton::Left);
    let back: Vec<Transform> = ids.iter().map(|id| editor.local(*id)).collect();
    assert_eq!(back, rest);
    assert_eq!(
        editor
            .app
            .world()
            .resource::<inbetween::history::History>()
            .len(),
        history
    );
}

#[test]
fn an_unpinned_root_is_dragged_along() {
    let (mut editor, ids) = arm();
    editor
        .app
        .world_mut()
        .resource_mut::<IkToolSettings>()
        .pinned_root = false;
    editor.use_tool(KeyCode::KeyI, Tool::IkHandle);
    let far = Vec2::new(600.0, 0.0);
    editor.drag_world(Vec2::new(270.0, 0.0), far);
    editor.frames(1);
    let p = pivots(&editor, &ids);
    assert_near(p[2], far, 0.05);
    assert!(p[0].x > 100.0, "the root followed: {p:?}");
    assert!((p[1].distance(p[0]) - 150.0).abs() < 1e-3);
}

#[test]
fn a_child_of_a_turned_scaled_parent_hit_tests_and_scales_in_the_world() {
    let (mut editor, parent, child) = two_shapes();
    link(&mut editor, Vec2::new(-150.0, 0.0), Vec2::new(160.0, 0.0));
    // Turn the parent and stretch it along its own x: the child swings and stretches with it.
    let p = editor.local(parent);
    editor.execute(EditorCommand::SetTransforms(vec![Change {
        id: parent,
        before: p,
        after: Transform {
            rotation: turn(0.6),
            scale: Vec3::new(1.3, 0.8, 1.0),
            ..p
        },
    }]));
    let corners = editor.global_corners(child);
    let centre = (corners[0] + corners[2]) * 0.5;
    // Where the child was drawn is no longer the child.
    editor.use_tool(KeyCode::KeyV, Tool::Select);
    let old = editor.screen_of(Vec2::new(200.0, 20.0));
    editor.click(old);
    assert!(!editor.selection().contains(&child));
    let at = editor.screen_of(centre);
    editor.click(at);
    assert_eq!(editor.selection(), vec![child]);
    // Drag its top-right corner: the opposite corner stays, the dragged one follows the cursor.
    let target = corners[2] + Vec2::new(30.0, 25.0);
    editor.drag_world(corners[2], target);
    editor.frames(1);
    let after = editor.global_corners(child);
    assert_near(after[0], corners[0], 0.05);
    assert_near(after[2], target, 0.1);
    assert_eq!(editor.parent_of(child), Some(parent));
    // Moving the child's pivot keeps its outline.
    let outline = editor.global_corners(child);
    let pivot = editor.global(child).translation().truncate();
    editor.key_down(KeyCode::AltLeft);
    editor.drag_world(pivot, pivot + Vec2::new(10.0, -15.0));
    editor.key_up(KeyCode::AltLeft);
    editor.frames(1);
    for (a, b) in editor.global_corners(child).iter().zip(&outline) {
        assert_near(*a, *b, 0.05);
    }
    assert_near(
        editor.global(child).translation().truncate(),
        pivot + Vec2::new(10.0, -15.0),
        0.05,
    );
}

#[test]
fn moving_a_parents_pivot_keeps_its_children_in_place() {
    let (mut editor, parent, child) = two_shapes();
    link(&mut editor, Vec2::new(-150.0, 0.0), Vec2::new(160.0, 0.0));
    let world = editor.global(child);
    editor.use_tool(KeyCode::KeyV, Tool::Select);
    let at = editor.screen_of(Vec2::new(-150.0, 0.0));
    editor.click(at);
    assert_eq!(editor.selection(), vec![parent]);
    editor.key_down(KeyCode::AltLeft);
    editor.drag_world(Vec2::new(-150.0, 0.0), Vec2::new(-200.0, 30.0));
    editor.key_up(KeyCode::AltLeft);
    editor.frames(1);
    assert_near(
        editor.global(parent).translation().truncate(),
        Vec2::new(-200.0, 30.0),
        0.05,
    );
    assert_same_pose(&editor.global(child), &world, EPS);
}

#[test]
fn deleting_a_parent_takes_its_child_and_undo_relinks_both() {
    let (mut editor, parent, child) = two_shapes();
    link(&mut editor, Vec2::new(-150.0, 0.0), Vec2::new(160.0, 0.0));
    let child_world = editor.global(child);
    editor.use_tool(KeyCode::KeyV, Tool::Select);
    let at = editor.screen_of(Vec2::new(-150.0, 0.0));
    editor.click(at);
    editor.tap(KeyCode::Delete);
    assert!(
        editor.shapes().is_empty(),
        "the child hangs from the parent and goes with it"
    );
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    editor.frames(1);
    assert_eq!(editor.shapes().len(), 2);
    assert_eq!(editor.parent_of(child), Some(parent), "the link comes back");
    assert_same_pose(&editor.global(child), &child_world, EPS);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyY);
    assert!(editor.shapes().is_empty());
}

#[test]
fn a_vertex_of_a_child_follows_the_cursor_in_the_world() {
    let (mut editor, parent, child) = two_shapes();
    link(&mut editor, Vec2::new(-150.0, 0.0), Vec2::new(160.0, 0.0));
    let p = editor.local(parent);
    editor.execute(EditorCommand::SetTransforms(vec![Change {
        id: parent,
        before: p,
        after: Transform {
            rotation: turn(-0.5),
            scale: Vec3::new(0.9, 1.2, 1.0),
            ..p
        },
    }]));
    let corners = editor.global_corners(child);
    editor.use_tool(KeyCode::KeyA, Tool::Vertex);
    let centre = editor.screen_of((corners[0] + corners[2]) * 0.5);
    editor.click(centre);
    assert_eq!(editor.selection(), vec![child]);
    let target = corners[2] + Vec2::new(25.0, 10.0);
    editor.drag_world(corners[2], target);
    editor.frames(1);
    let g = editor.global(child);
    let world_vertices: Vec<Vec2> = match editor.shapes().iter().find(|s| s.id == child) {
        Some(data) => match &data.shape {
            inbetween_shapes::Shape::Quad { vertices } => vertices
                .iter()
                .map(|v| g.transform_point(v.extend(0.0)).truncate())
                .collect(),
            other => panic!("a quad, not {other:?}"),
        },
        None => panic!("the child exists"),
    };
    assert!(
        world_vertices.iter().any(|v| v.distance(target) < 0.05),
        "{world_vertices:?}"
    );
    assert!(world_vertices.iter().any(|v| v.distance(corners[0]) < 0.05));
}

#[test]
fn a_rig_survives_save_and_open() {
    use inbetween::actions::EditorAction;
    let (mut editor, parent, child) = two_shapes();
    link(&mut editor, Vec2::new(-150.0, 0.0), Vec2::new(160.0, 0.0));
    let p = editor.local(parent);
    editor.execute(EditorCommand::SetTransforms(vec![Change {
        id: parent,
        before: p,
        after: Transform {
            rotation: turn(0.3),
            ..p
        },
    }]));
    let limits = Some(inbetween_ik::Joint::Revolute {
        limits: Some((-0.5, 1.0)),
    });
    editor.execute(EditorCommand::SetJoint(Change {
        id: child,
        before: editor.joint_of(child),
        after: limits,
    }));
    let world = editor.global(child);
    let path = crate::harness::fresh_dir("rig").join("arm.inb.ron");
    editor
        .app
        .world_mut()
        .write_message(EditorAction::SaveTo(path.clone()));
    editor.frames(1);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyN);
    assert!(editor.shapes().is_empty());
    editor
        .app
        .world_mut()
        .write_message(EditorAction::OpenPath(path));
    editor.frames(2);
    assert_eq!(editor.parent_of(child), Some(parent));
    assert_eq!(editor.joint_of(child), limits);
    assert_same_pose(&editor.global(child), &world, EPS);
}

mod inspector_joint {
    use bevy::prelude::*;
    use bevy_egui::egui;
    use egui_kittest::Harness;
    use egui_kittest::kittest::Queryable;
    use inbetween::document::ShapeData;
    use inbetween::history::EditorCommand;
    use inbetween::ui::UiIntent;
    use inbetween::ui::inspector::{InspectorPanel, JointInfo};
    use inbetween_shapes::{Shape, ShapeId};

    type State = (InspectorPanel, Vec<ShapeData>, Vec<UiIntent>);

    fn harness() -> Harness<'static, State> {
        let shape = ShapeData {
            id: ShapeId(2),
            name: "Forearm".into(),
            transform: Transform::from_xyz(120.0, 0.0, 1.0),
            shape: Shape::rectangle(Vec2::new(40.0, 20.0)),
            fill: Color::WHITE,
        };
        let mut panel = InspectorPanel::default();
        panel.rig.joint = Some(JointInfo {
            id: ShapeId(2),
            parent_name: "Upper arm".into(),
            joint: None,
            rest_length: 120.0,
            unlink: Some(EditorCommand::UnlinkJoint {
                child: ShapeId(2),
                parent: ShapeId(1),
                joint: None,
                before: Transform::from_xyz(120.0, 0.0, 1.0),
                after: Transform::from_xyz(20.0, 0.0, 2.0),
            }),
        });
        Harness::builder()
            .with_size(egui::vec2(300.0, 700.0))
            .build_ui_state(
                |ui, state: &mut State| {
                    let intents = state.0.ui(ui, &state.1, Color::WHITE);
                    state.2.extend(intents);
                },
                (panel, vec![shape], Vec::new()),
            )
    }

    #[test]
    fn the_inspector_shows_the_parent_and_unlinks_as_a_command() {
        let mut harness = harness();
        harness.run();
        assert!(harness.query_by_label("Parent: Upper arm").is_some());
        harness.get_by_label("Unlink").click();
        harness.run();
        let recorded: Vec<EditorCommand> = harness
            .state()
            .2
            .iter()
            .filter_map(|i| match i {
                UiIntent::Submit(s) if !s.preview => Some(s.command.clone()),
                _ => None,
            })
            .collect();
        assert!(
            recorded.iter().any(|c| matches!(
                c,
                EditorCommand::UnlinkJoint {
                    child: ShapeId(2),
                    ..
                }
            )),
            "{recorded:?}"
        );
    }

    /// A drag on the joint's Min limit previews a `SetJoint`; cancelled halfway (Escape, focus
    /// loss), it gives the preview that puts the joint back, and the release records nothing.
    #[test]
    fn a_joint_limit_drag_cancelled_halfway_restores_and_records_nothing() {
        let limited = Some(inbetween_ik::Joint::Revolute {
            limits: Some((-std::f32::consts::FRAC_PI_2, std::f32::consts::FRAC_PI_2)),
        });
        let mut harness = harness();
        if let Some(j) = harness.state_mut().0.rig.joint.as_mut() {
            j.joint = limited;
        }
        harness.run();
        let at = harness
            .get_all_by_role(egui::accesskit::Role::SpinButton)
            .find(|n| n.value().is_some_and(|v| v.starts_with("-90")))
            .expect("the Min limit field")
            .rect()
            .center();
        let restore = crate::harness::widget_drag_cancelled_halfway(
            &mut harness,
            at,
            |s| &mut s.2,
            |s, r| s.0.cancel(r),
        );
        assert!(
            matches!(&restore.command, EditorCommand::SetJoint(c) if c.after == limited),
            "{:?}",
            restore.command
        );
    }

    #[test]
    fn turning_on_limits_records_one_set_joint() {
        let mut harness = harness();
        harness.run();
        harness.get_by_label("Limits").click();
        harness.run();
        harness.run();
        let recorded: Vec<EditorCommand> = harness
            .state()
            .2
            .iter()
            .filter_map(|i| match i {
                UiIntent::Submit(s) if !s.preview => Some(s.command.clone()),
                _ => None,
            })
            .collect();
        assert!(
            recorded.iter().any(|c| matches!(
                c,
                EditorCommand::SetJoint(change)
                    if change.before.is_none()
                        && matches!(change.after, Some(inbetween_ik::Joint::Revolute { limits: Some(_) }))
            )),
            "{recorded:?}"
        );
    }
}

#[test]
fn a_new_shape_stacks_above_linked_children() {
    let (mut editor, _parent, child) = two_shapes();
    link(&mut editor, Vec2::new(-150.0, 0.0), Vec2::new(160.0, 0.0));
    editor.frames(1);
    let child_z = editor.global(child).translation().z;
    let new = editor.draw_rectangle(Vec2::new(300.0, 200.0), Vec2::new(340.0, 240.0));
    assert!(
        new.transform.translation.z > child_z,
        "{} <= {child_z}",
        new.transform.translation.z
    );
}
