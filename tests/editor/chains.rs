//! IK chains are document data: made, edited and removed in the inspector as commands, solved
//! in the editor as in a game, kept through delete and undo, and gone with the document on New.

use std::path::{Path, PathBuf};

use bevy::prelude::*;
use bevy_egui::egui;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use inbetween::document::ShapeData;
use inbetween::document_session::{document_text, new_document, open_document, save_document};
use inbetween::history::{EditorCommand, execute};
use inbetween::selection::Selection;
use inbetween::ui::inspector::{InspectorPanel, RigInfo};
use inbetween::ui::{Panels, UiIntent};
use inbetween_ik::IkChain;
use inbetween_scene::schema::IkRecord;
use inbetween_shapes::ShapeId;

use crate::harness::{Editor, fresh_dir};

const SHOULDER: ShapeId = ShapeId(1);
const FOREARM: ShapeId = ShapeId(3);
const HAND: ShapeId = ShapeId(4);
const TARGET: ShapeId = ShapeId(5);

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/examples")
        .join(name)
}

fn open(editor: &mut Editor, path: &Path) {
    open_document(editor.app.world_mut(), path).expect("the document opens");
    editor.frames(2);
}

fn chains(editor: &mut Editor) -> Vec<IkRecord> {
    inbetween::chains::chain_records(editor.app.world_mut())
}

/// The two-link arm with its IK chain taken out.
fn arm_without_chain(dir: &Path) -> PathBuf {
    let mut doc = inbetween_scene::read_file(example("two_link_arm.inb.ron")).expect("example");
    assert_eq!(doc.ik.len(), 1, "the arm has one chain");
    doc.ik.clear();
    let path = dir.join("arm.inb.ron");
    std::fs::write(&path, inbetween_scene::to_ron_string(&doc)).expect("write");
    path
}

type State = (InspectorPanel, Vec<ShapeData>, Vec<UiIntent>);

/// The inspector as the editor fills it for its current selection, in a test harness of its own.
fn inspector_of(editor: &mut Editor) -> Harness<'static, State> {
    editor.frames(2);
    let rig: RigInfo = editor
        .app
        .world()
        .resource::<Panels>()
        .inspector
        .rig
        .clone();
    let selected: Vec<ShapeData> = editor
        .selection()
        .into_iter()
        .filter_map(|id| inbetween::history::shape_data(editor.app.world(), id))
        .collect();
    let mut panel = InspectorPanel::default();
    panel.rig = rig;
    Harness::builder()
        .with_size(egui::vec2(320.0, 900.0))
        .build_ui_state(
            |ui, state: &mut State| {
                let intents = state.0.ui(ui, &state.1, Color::WHITE);
                state.2.extend(intents);
            },
            (panel, selected, Vec::new()),
        )
}

/// The commands the panel recorded (not previews).
fn recorded(harness: &Harness<'static, State>) -> Vec<EditorCommand> {
    harness
        .state()
        .2
        .iter()
        .filter_map(|i| match i {
            UiIntent::Submit(s) if !s.preview => Some(s.command.clone()),
            _ => None,
        })
        .collect()
}

fn hand_to_target(editor: &mut Editor) -> f32 {
    let hand = editor.global(HAND).translation().truncate();
    let target = editor.global(TARGET).translation().truncate();
    hand.distance(target)
}

#[test]
fn a_chain_made_in_the_inspector_poses_the_arm_and_undo_takes_it_away() {
    let dir = fresh_dir("chains-make");
    let mut editor = Editor::new();
    open(&mut editor, &arm_without_chain(&dir));
    let far = hand_to_target(&mut editor);
    assert!(
        far > 10.0,
        "without a chain the hand is away from the target: {far}"
    );
    let rest = document_text(editor.app.world_mut());
    // Select the hand, then the target, as Shift-click does.
    editor.app.world_mut().resource_mut::<Selection>().0 = vec![HAND, TARGET];
    let mut panel = inspector_of(&mut editor);
    panel.get_by_label_contains("Make IK chain").click();
    panel.run();
    let commands = recorded(&panel);
    assert_eq!(commands.len(), 1, "one command: {commands:?}");
    for c in commands {
        execute(editor.app.world_mut(), c).expect("the chain command applies");
    }
    editor.frames(2);
    let made = chains(&mut editor);
    assert_eq!(
        made.iter()
            .map(|c| (c.root, c.effector, c.target))
            .collect::<Vec<_>>(),
        vec![(SHOULDER.0, HAND.0, TARGET.0)],
        "the chain runs from the hand's top-level parent to the hand and reaches for the target"
    );
    // The target is beyond the arm's reach at frame 0: the solved arm points straight at it.
    let shoulder = editor.global(SHOULDER).translation().truncate();
    let target = editor.global(TARGET).translation().truncate();
    let gap = shoulder.distance(target) - (140.0 + 120.0);
    let near = hand_to_target(&mut editor);
    assert!(
        gap > 0.0 && (near - gap).abs() < 0.5,
        "the editor solves the new chain: the hand is {near} from the target, the closest is {gap}"
    );
    // The solved pose is not saved as the arm's own pose.
    let with_chain = document_text(editor.app.world_mut());
    let without: Vec<&str> = with_chain.lines().filter(|l| !rest.contains(l)).collect();
    assert!(
        without.iter().all(|l| !l.contains("rotation")),
        "only the chain was added, no joint rotation changed: {without:?}"
    );
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    editor.frames(2);
    assert!(chains(&mut editor).is_empty(), "undo removes the chain");
    assert_eq!(document_text(editor.app.world_mut()), rest);
    let back = hand_to_target(&mut editor);
    assert!(
        (back - far).abs() < 1e-3,
        "without its chain the arm goes back to its own pose: {back} vs {far}"
    );
}

#[test]
fn a_chain_is_edited_and_removed_in_the_inspector() {
    let mut editor = Editor::new();
    open(&mut editor, &example("two_link_arm.inb.ron"));
    let before = chains(&mut editor);
    assert!(before[0].pinned_root);
    editor.app.world_mut().resource_mut::<Selection>().0 = vec![HAND];
    let mut panel = inspector_of(&mut editor);
    panel.get_by_label("Pin root").click();
    panel.run();
    panel.run();
    let commands = recorded(&panel);
    assert_eq!(commands.len(), 1, "{commands:?}");
    execute(editor.app.world_mut(), commands[0].clone()).expect("applies");
    let after = chains(&mut editor);
    assert!(!after[0].pinned_root, "the root is free now");
    assert_eq!(after[0].effector, before[0].effector);
    let mut panel = inspector_of(&mut editor);
    panel.get_by_label("Remove IK chain").click();
    panel.run();
    for c in recorded(&panel) {
        execute(editor.app.world_mut(), c).expect("applies");
    }
    assert!(chains(&mut editor).is_empty(), "the chain is gone");
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert_eq!(chains(&mut editor), after, "undo brings it back");
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert_eq!(chains(&mut editor), before, "and the edit undoes too");
}

#[test]
fn deleting_a_joint_of_a_chain_and_undoing_keeps_the_document_byte_for_byte() {
    let dir = fresh_dir("chains-delete");
    let mut editor = Editor::new();
    open(&mut editor, &example("two_link_arm.inb.ron"));
    let original = document_text(editor.app.world_mut());
    editor.app.world_mut().resource_mut::<Selection>().0 = vec![FOREARM];
    editor.tap(KeyCode::Delete);
    editor.frames(1);
    assert!(
        chains(&mut editor).is_empty(),
        "a chain whose joint is deleted goes with it"
    );
    let deleted = dir.join("deleted.inb.ron");
    save_document(editor.app.world_mut(), &deleted).expect("a document without the chain saves");
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    editor.frames(2);
    assert_eq!(chains(&mut editor).len(), 1, "undo restores the chain");
    assert_eq!(document_text(editor.app.world_mut()), original);
    let path = dir.join("restored.inb.ron");
    save_document(editor.app.world_mut(), &path).expect("saves");
    let mut again = Editor::new();
    open(&mut again, &path);
    assert_eq!(document_text(again.app.world_mut()), original);
    assert_eq!(
        std::fs::read_to_string(&path).expect("read"),
        std::fs::read_to_string(example("two_link_arm.inb.ron")).expect("read"),
        "the saved file is the example, byte for byte"
    );
}

#[test]
fn unlinking_a_joint_of_a_chain_removes_the_chain_in_the_same_command() {
    let mut editor = Editor::new();
    open(&mut editor, &example("two_link_arm.inb.ron"));
    let original = document_text(editor.app.world_mut());
    let entity = editor.entity(FOREARM);
    let unlink = {
        let world = editor.app.world_mut();
        let mut state: bevy::ecs::system::SystemState<(
            inbetween::tools::ShapeQuery,
            Query<&inbetween_ik::Joint>,
        )> = bevy::ecs::system::SystemState::new(world);
        let (shapes, joints) = state.get(world).expect("the queries");
        inbetween::tools::joint::unlink_command(&shapes, &joints, entity)
    }
    .expect("the forearm can be unlinked");
    editor.execute(unlink);
    assert!(
        chains(&mut editor).is_empty(),
        "the broken chain is removed"
    );
    let path = fresh_dir("chains-unlink").join("unlinked.inb.ron");
    save_document(editor.app.world_mut(), &path).expect("the document still saves");
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    editor.frames(2);
    assert_eq!(
        document_text(editor.app.world_mut()),
        original,
        "one undo restores the link and the chain"
    );
}

#[test]
fn new_leaves_no_entity_of_the_old_document() {
    let mut fresh = Editor::new();
    fresh.frames(2);
    let count = |editor: &mut Editor| {
        editor
            .app
            .world_mut()
            .query::<Entity>()
            .iter(editor.app.world())
            .count()
    };
    let empty = count(&mut fresh);
    let mut editor = Editor::new();
    open(&mut editor, &example("two_link_arm.inb.ron"));
    assert!(count(&mut editor) > empty, "the arm adds entities");
    new_document(editor.app.world_mut());
    editor.frames(2);
    let mut chains = editor.app.world_mut().query::<&IkChain>();
    assert_eq!(
        chains.iter(editor.app.world()).count(),
        0,
        "no chain survives New"
    );
    assert_eq!(
        count(&mut editor),
        empty,
        "New leaves what a fresh editor has"
    );
}

#[test]
fn the_arm_reaches_its_target_at_every_frame_it_can() {
    let mut editor = Editor::new();
    open(&mut editor, &example("two_link_arm.inb.ron"));
    let upper_arm = ShapeId(2);
    // Upper arm 140, forearm 120, elbow bending at most 2.6 rad: the hand reaches from
    // |(140, 0) + 120 (cos 2.6, sin 2.6)| to 260 from the shoulder.
    let nearest = (140.0f32.powi(2) + 120.0f32.powi(2) + 2.0 * 140.0 * 120.0 * 2.6f32.cos()).sqrt();
    let mut reachable = 0;
    for frame in 0..96 {
        {
            let mut clock = editor
                .app
                .world_mut()
                .resource_mut::<inbetween_keyframes::KeyframeClock>();
            clock.pause();
            clock.seek_frame(frame);
        }
        editor.frames(1);
        let shoulder = editor.global(upper_arm).translation().truncate();
        let target = editor.global(TARGET).translation().truncate();
        let d = shoulder.distance(target);
        let gap = hand_to_target(&mut editor);
        if d > nearest + 1.0 && d < 259.0 {
            reachable += 1;
            // The chain's tolerance is 0.5.
            assert!(
                gap <= 0.5 + 1e-3,
                "frame {frame}: the hand is {gap} from a target {d} away"
            );
        } else {
            let closest = if d >= 259.0 { d - 260.0 } else { nearest - d };
            assert!(
                gap <= closest.max(0.0) + 1.5,
                "frame {frame}: {gap} from an out-of-reach target"
            );
        }
    }
    assert!(
        reachable > 48,
        "most of the loop is in reach: {reachable} frames"
    );
}
