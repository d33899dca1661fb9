//! Documents: save, open, the unsaved-changes prompt, autosave and crash recovery, and saves that
//! fail or are killed halfway.

use std::path::{Path, PathBuf};
use std::time::Duration;

use bevy::prelude::*;
use inbetween::actions::{EditorAction, FileDialogRequest, FileFlow, Guarded};
use inbetween::document::session::{Autosave, OpenDocument, Recovery};
use inbetween::history::History;
use inbetween::tools::Tool;

use crate::harness::{Editor, assert_near, fresh_dir};

fn act(editor: &mut Editor, action: EditorAction) {
    editor.app.world_mut().write_message(action);
    editor.frames(1);
}

fn dirty(editor: &Editor) -> bool {
    editor.app.world().resource::<History>().is_dirty()
}

fn flow(editor: &Editor) -> FileFlow {
    editor.app.world().resource::<FileFlow>().clone()
}

fn title(editor: &mut Editor) -> String {
    let world = editor.app.world_mut();
    let mut q = world.query::<&Window>();
    q.iter(world)
        .next()
        .map(|w| w.title.clone())
        .unwrap_or_default()
}

/// Two shapes, one rotated and recoloured.
fn sketch(editor: &mut Editor) {
    editor.draw_rectangle(Vec2::new(-200.0, -100.0), Vec2::new(-50.0, 40.0));
    editor.use_tool(KeyCode::KeyE, Tool::Ellipse);
    editor.drag_world(Vec2::new(60.0, -60.0), Vec2::new(220.0, 90.0));
    editor.use_tool(KeyCode::KeyV, Tool::Select);
    let shape = editor.shapes()[1].clone();
    let mut t = shape.transform;
    t.rotation = Quat::from_rotation_z(0.75);
    editor
        .app
        .world_mut()
        .write_message(inbetween::history::SubmitCommand::record(
            inbetween::history::EditorCommand::SetTransforms(vec![inbetween::history::Change {
                id: shape.id,
                before: shape.transform,
                after: t,
            }]),
        ));
    editor.frames(1);
}

fn save_as(editor: &mut Editor, path: &Path) {
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyS);
    // A new document has no file yet: Save asks where, through the dialog.
    assert!(matches!(
        flow(editor).dialog,
        Some(FileDialogRequest::SaveAs(None))
    ));
    act(editor, EditorAction::SaveTo(path.to_path_buf()));
}

#[test]
fn save_new_and_open_bring_the_same_document_back() {
    let mut editor = Editor::new();
    sketch(&mut editor);
    let before = editor.shapes();
    let path = fresh_dir("save").join("sketch.inb.ron");
    save_as(&mut editor, &path);
    assert!(flow(&editor).error.is_none(), "{:?}", flow(&editor).error);
    assert!(!dirty(&editor));
    assert!(
        title(&mut editor).starts_with("sketch.inb.ron"),
        "{}",
        title(&mut editor)
    );
    let saved = std::fs::read_to_string(&path).expect("the file exists");

    editor.chord(KeyCode::ControlLeft, KeyCode::KeyN);
    assert!(
        editor.shapes().is_empty(),
        "a clean document is replaced without asking"
    );
    assert_eq!(editor.app.world().resource::<OpenDocument>().path, None);

    act(&mut editor, EditorAction::OpenPath(path.clone()));
    let after = editor.shapes();
    assert_eq!(after.len(), before.len());
    for (a, b) in before.iter().zip(&after) {
        assert_eq!(
            (a.id, &a.name, &a.shape, a.fill),
            (b.id, &b.name, &b.shape, b.fill)
        );
        assert_near(
            a.transform.translation.truncate(),
            b.transform.translation.truncate(),
            1e-4,
        );
        assert!(
            a.transform.rotation.abs_diff_eq(b.transform.rotation, 1e-6),
            "{:?} vs {:?}",
            a.transform.rotation,
            b.transform.rotation
        );
    }
    assert!(!dirty(&editor));
    // Saving what was loaded writes the same bytes.
    let again = fresh_dir("again").join("again.inb.ron");
    act(&mut editor, EditorAction::SaveTo(again.clone()));
    assert_eq!(std::fs::read_to_string(&again).expect("saved"), saved);
}

#[test]
fn the_unsaved_mark_follows_the_saved_point() {
    let mut editor = Editor::new();
    assert!(!dirty(&editor));
    editor.draw_rectangle(Vec2::ZERO, Vec2::new(50.0, 50.0));
    assert!(dirty(&editor));
    assert!(title(&mut editor).contains('•'));
    save_as(&mut editor, &fresh_dir("mark").join("m.inb.ron"));
    assert!(!dirty(&editor));
    assert!(!title(&mut editor).contains('•'));
    editor.drag_world(Vec2::new(25.0, 25.0), Vec2::new(80.0, 10.0));
    assert!(dirty(&editor));
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert!(
        !dirty(&editor),
        "undoing back to the saved point clears the mark"
    );
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyY);
    assert!(dirty(&editor));
}

#[test]
fn new_with_unsaved_changes_asks_first() {
    let mut editor = Editor::new();
    editor.draw_rectangle(Vec2::ZERO, Vec2::new(50.0, 50.0));
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyN);
    assert_eq!(flow(&editor).confirm, Some(Guarded::New));
    assert_eq!(
        editor.shapes().len(),
        1,
        "nothing is lost while the question is open"
    );
    act(&mut editor, EditorAction::ConfirmCancel);
    assert_eq!(flow(&editor).confirm, None);
    assert_eq!(editor.shapes().len(), 1);

    // Save, then go on: the document has no file, so Save As comes first.
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyN);
    act(&mut editor, EditorAction::ConfirmSave);
    assert_eq!(
        flow(&editor).dialog,
        Some(FileDialogRequest::SaveAs(Some(Guarded::New)))
    );
    let path = fresh_dir("confirm").join("kept.inb.ron");
    act(&mut editor, EditorAction::SaveTo(path.clone()));
    assert!(path.exists());
    assert!(editor.shapes().is_empty(), "then the new document");

    editor.draw_rectangle(Vec2::ZERO, Vec2::new(30.0, 30.0));
    act(&mut editor, EditorAction::OpenPath(path.clone()));
    assert_eq!(flow(&editor).confirm, Some(Guarded::OpenPath(path.clone())));
    act(&mut editor, EditorAction::ConfirmDiscard);
    assert_eq!(editor.shapes().len(), 1);
    assert_eq!(
        editor.app.world().resource::<OpenDocument>().path,
        Some(path)
    );
}

#[test]
fn a_bad_file_is_refused_and_the_open_document_stays() {
    let mut editor = Editor::new();
    editor.draw_rectangle(Vec2::ZERO, Vec2::new(50.0, 50.0));
    save_as(&mut editor, &fresh_dir("keep").join("keep.inb.ron"));
    let before = editor.shapes();
    let dir = fresh_dir("bad");
    let garbage = dir.join("garbage.inb.ron");
    std::fs::write(&garbage, "SceneFile(format: 1, page_size: [1.0, oops").expect("written");
    act(&mut editor, EditorAction::OpenPath(garbage));
    let error = flow(&editor).error.expect("an error is shown");
    assert!(error.contains("garbage.inb.ron"), "{error}");
    assert_eq!(editor.shapes(), before);
    act(
        &mut editor,
        EditorAction::OpenPath(dir.join("missing.inb.ron")),
    );
    act(&mut editor, EditorAction::DismissError);
    assert!(flow(&editor).error.is_none());
    assert_eq!(editor.shapes(), before);
}

#[test]
fn a_save_that_cannot_be_written_keeps_the_document_unsaved() {
    let mut editor = Editor::new();
    editor.draw_rectangle(Vec2::ZERO, Vec2::new(50.0, 50.0));
    let before = editor.shapes();
    act(
        &mut editor,
        EditorAction::SaveTo(PathBuf::from("/proc/inbetween-readonly.inb.ron")),
    );
    assert!(flow(&editor).error.is_some());
    assert!(dirty(&editor), "still unsaved");
    assert_eq!(editor.shapes(), before);
    assert_eq!(editor.app.world().resource::<OpenDocument>().path, None);
}

#[test]
fn autosave_is_offered_back_after_a_crash() {
    let data = fresh_dir("autosave");
    let mut editor = Editor::with_data_dir(data.clone());
    editor.app.world_mut().resource_mut::<Autosave>().interval = Duration::ZERO;
    editor.draw_rectangle(Vec2::new(-40.0, -40.0), Vec2::new(40.0, 40.0));
    editor.frames(2);
    let autosave = data.join("autosave.inb.ron");
    assert!(autosave.exists(), "unsaved work is autosaved");
    let shapes = editor.shapes();
    // The session dies without a clean exit.
    drop(editor);

    let mut editor = Editor::with_data_dir(data.clone());
    assert!(
        editor.app.world().contains_resource::<Recovery>(),
        "the next start offers it"
    );
    assert!(editor.shapes().is_empty());
    act(&mut editor, EditorAction::Recover);
    assert_eq!(editor.shapes().len(), shapes.len());
    assert_eq!(editor.shapes()[0].shape, shapes[0].shape);
    assert!(dirty(&editor), "recovered work is unsaved");

    // Saving it puts it in a real file; the autosave is no longer needed.
    save_as(&mut editor, &fresh_dir("recovered").join("r.inb.ron"));
    assert!(!autosave.exists());
}

#[test]
fn quitting_cleanly_asks_then_removes_the_autosave() {
    let data = fresh_dir("quit");
    let mut editor = Editor::with_data_dir(data.clone());
    editor.app.world_mut().resource_mut::<Autosave>().interval = Duration::ZERO;
    editor.draw_rectangle(Vec2::ZERO, Vec2::new(40.0, 40.0));
    editor.frames(2);
    assert!(data.join("autosave.inb.ron").exists());
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyQ);
    assert_eq!(flow(&editor).confirm, Some(Guarded::Quit));
    act(&mut editor, EditorAction::ConfirmDiscard);
    assert!(!data.join("autosave.inb.ron").exists());
    drop(editor);
    let editor = Editor::with_data_dir(data);
    assert!(!editor.app.world().contains_resource::<Recovery>());
}

/// Entry point for the child process of the kill test: saves alternating documents to the path
/// in `INBETWEEN_SAVE_LOOP` until it is killed. Run only by that test (`--ignored`).
#[test]
#[ignore = "run by a_save_killed_halfway_leaves_the_old_file_or_the_new_one as its child"]
fn save_loop_child() {
    let Some(path) = std::env::var_os("INBETWEEN_SAVE_LOOP") else {
        return;
    };
    let path = PathBuf::from(path);
    let small = "A".repeat(1 << 20);
    let large = "B".repeat(8 << 20);
    for i in 0.. {
        let text = if i % 2 == 0 { &small } else { &large };
        inbetween::document::files::write_atomic(&path, text.as_bytes()).expect("save");
    }
}

#[test]
fn a_save_killed_halfway_leaves_the_old_file_or_the_new_one() {
    let dir = fresh_dir("kill");
    let path = dir.join("doc.inb.ron");
    inbetween::document::files::write_atomic(&path, "A".repeat(1 << 20).as_bytes())
        .expect("first save");
    let exe = std::env::current_exe().expect("test binary");
    let is_whole = |bytes: &[u8]| {
        let whole_a = bytes.len() == 1 << 20 && bytes.iter().all(|b| *b == b'A');
        let whole_b = bytes.len() == 8 << 20 && bytes.iter().all(|b| *b == b'B');
        (whole_a || whole_b, whole_b)
    };
    let mut saw_new = 0;
    for round in 0..8 {
        let mut child = std::process::Command::new(&exe)
            .args([
                "--exact",
                "documents::save_loop_child",
                "--ignored",
                "--nocapture",
                "--test-threads=1",
            ])
            .env("INBETWEEN_SAVE_LOOP", &path)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .expect("child");
        // Wait until the child has saved the new content once (so the kill below lands in a
        // running save loop, not before the child got going), checking every read on the way.
        let started = std::time::Instant::now();
        loop {
            let bytes = std::fs::read(&path).expect("the file is always there");
            let (whole, new) = is_whole(&bytes);
            assert!(
                whole,
                "round {round}: a partial file of {} bytes",
                bytes.len()
            );
            if new {
                saw_new += 1;
                break;
            }
            if started.elapsed() > Duration::from_secs(30) {
                let _ = child.kill();
                let _ = child.wait();
                panic!("round {round}: the child never saved the new content");
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        std::thread::sleep(Duration::from_millis(40 + 37 * round));
        child.kill().expect("killed");
        let _ = child.wait();
        let bytes = std::fs::read(&path).expect("the file is always there");
        let (whole, _) = is_whole(&bytes);
        assert!(
            whole,
            "round {round}: a partial file of {} bytes",
            bytes.len()
        );
    }
    assert_eq!(saw_new, 8, "every round saw the child's new content");
}

#[test]
fn inbetween_check_reports_bad_files_and_passes_good_ones() {
    let dir = fresh_dir("check");
    let good = dir.join("good.inb.ron");
    let mut editor = Editor::new();
    editor.draw_rectangle(Vec2::ZERO, Vec2::new(30.0, 30.0));
    act(&mut editor, EditorAction::SaveTo(good.clone()));
    let bad = dir.join("bad.inb.ron");
    let text = std::fs::read_to_string(&good).expect("saved").replace(
        &format!("format: {}", inbetween_scene::schema::FORMAT),
        "format: 999",
    );
    std::fs::write(&bad, text).expect("written");

    let run = |files: &[&Path]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_inbetween"))
            .arg("check")
            .args(files)
            .output()
            .expect("inbetween check runs")
    };
    let ok = run(&[&good]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stdout)
    );
    let out = run(&[&good, &bad]);
    assert!(!out.status.success(), "a bad file fails the check");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("bad.inb.ron") && stdout.contains("999"),
        "{stdout}"
    );
}
