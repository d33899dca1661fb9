//! Documents: save, open, the unsaved-changes prompt, autosave and crash recovery, and saves that
//! fail or are killed halfway.

use std::path::{Path, PathBuf};
use std::time::Duration;

use bevy::prelude::*;
use inbetween::actions::{EditorAction, FileDialogRequest, FileFlow, Guarded};
use inbetween::document_session::{Autosave, OpenDocument, Recovery};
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
    // A second autosave keeps the first as its backup.
    editor.draw_rectangle(Vec2::new(50.0, 0.0), Vec2::new(90.0, 40.0));
    editor.frames(2);
    assert!(data.join("autosave.inb.ron.bak").exists());
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyQ);
    assert_eq!(flow(&editor).confirm, Some(Guarded::Quit));
    act(&mut editor, EditorAction::ConfirmDiscard);
    let left: Vec<_> = std::fs::read_dir(&data)
        .expect("the data folder")
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.starts_with("autosave"))
        .collect();
    assert!(
        left.is_empty(),
        "Don't Save leaves no autosave behind: {left:?}"
    );
    drop(editor);
    let editor = Editor::with_data_dir(data);
    assert!(!editor.app.world().contains_resource::<Recovery>());
}

/// The two documents the kill test's child saves in turn: a small one and a large one.
/// What the kill test's child prints once it stopped inside a save.
const PAUSED: &str = "inbetween-kill-test: paused inside the save";

fn kill_test_content(save: u32) -> Vec<u8> {
    if save.is_multiple_of(2) {
        vec![b'A'; 1 << 20]
    } else {
        vec![b'B'; 8 << 20]
    }
}

/// Entry point for the child process of the kill test: saves the test's documents in turn to
/// the path in `INBETWEEN_SAVE_LOOP`; in save number `INBETWEEN_PAUSE_SAVE` it writes
/// `INBETWEEN_PAUSE_PERMILLE` thousandths of the bytes, prints [`PAUSED`] on standard output and
/// waits to be killed. Run only by that test (`--ignored`).
#[test]
#[ignore = "run by a_save_killed_halfway_leaves_the_old_file_or_the_new_one as its child"]
fn save_loop_child() {
    use std::io::Write;
    let Some(path) = std::env::var_os("INBETWEEN_SAVE_LOOP") else {
        return;
    };
    let number = |name: &str| -> u32 {
        std::env::var(name)
            .ok()
            .and_then(|v| v.parse().ok())
            .expect("a number")
    };
    let (pause_save, permille) = (
        number("INBETWEEN_PAUSE_SAVE"),
        number("INBETWEEN_PAUSE_PERMILLE"),
    );
    let path = PathBuf::from(path);
    for save in 1.. {
        let bytes = kill_test_content(save);
        inbetween::document::files::write_atomic_with(&path, &bytes, |file, bytes| {
            if save != pause_save {
                return file.write_all(bytes);
            }
            let part = bytes.len() * permille as usize / 1000;
            file.write_all(&bytes[..part])?;
            file.flush()?;
            // libtest may have printed the test's name on this line already.
            println!("\n{PAUSED}");
            std::io::stdout().flush()?;
            loop {
                std::thread::park();
            }
        })
        .expect("save");
    }
}

#[test]
fn a_save_killed_halfway_leaves_the_old_file_or_the_new_one() {
    use std::io::BufRead;
    let dir = fresh_dir("kill");
    let path = dir.join("doc.inb.ron");
    let bak = inbetween::document::files::backup_path(&path);
    let mut current = kill_test_content(0);
    let mut previous: Option<Vec<u8>> = None;
    inbetween::document::files::write_atomic(&path, &current).expect("first save");
    let exe = std::env::current_exe().expect("test binary");
    let temporaries = || -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(&dir)
            .expect("folder")
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".tmp"))
            .collect();
        names.sort();
        names
    };
    // Each round kills the child inside a save it has provably begun: the child stops there
    // and says so. Rounds differ in which save (small over large, large over small) and how
    // much of it was on disk.
    for round in 0..8u32 {
        let pause_save = 1 + round % 3;
        let permille: u32 = [0, 250, 500, 999, 1000][round as usize % 5];
        let mut child = std::process::Command::new(&exe)
            .args([
                "--exact",
                "documents::save_loop_child",
                "--ignored",
                "--nocapture",
                "--test-threads=1",
            ])
            .env("INBETWEEN_SAVE_LOOP", &path)
            .env("INBETWEEN_PAUSE_SAVE", pause_save.to_string())
            .env("INBETWEEN_PAUSE_PERMILLE", permille.to_string())
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::null())
            .spawn()
            .expect("child");
        let pid = child.id();
        let stdout = child.stdout.take().expect("piped");
        let paused = std::io::BufReader::new(stdout)
            .lines()
            .map_while(Result::ok)
            .any(|line| line == PAUSED);
        child.kill().expect("killed");
        let _ = child.wait();
        assert!(paused, "round {round}: the child never reached its save");
        // The kill landed in save `pause_save`: the document is the last whole save before
        // it, and the backup the one before that.
        let saves: Vec<Vec<u8>> = (1..pause_save).map(kill_test_content).collect();
        let (document, backup) = match saves.as_slice() {
            [] => (current.clone(), previous.clone()),
            [one] => (one.clone(), Some(current.clone())),
            [.., before, last] => (last.clone(), Some(before.clone())),
        };
        assert!(
            std::fs::read(&path).expect("the file is always there") == document,
            "round {round}: the document is not the last whole save"
        );
        assert!(
            std::fs::read(&bak).ok() == backup,
            "round {round}: the backup is not the save before it"
        );
        // The half-written save is the one temporary left, of the child's, at the size it got to.
        let left = temporaries();
        let own = format!(".doc.inb.ron.save-{pid}.tmp");
        assert_eq!(left, vec![own.clone()], "round {round}");
        let partial = std::fs::metadata(dir.join(&own))
            .expect("the temporary")
            .len();
        let size = kill_test_content(pause_save).len() as u64;
        assert_eq!(partial, size * u64::from(permille) / 1000, "round {round}");
        // The next save completes, and takes the dead save's temporary away.
        let next = kill_test_content(round);
        inbetween::document::files::write_atomic(&path, &next).expect("the next save");
        assert!(std::fs::read(&path).expect("the file") == next);
        assert!(std::fs::read(&bak).expect("the backup") == document);
        assert_eq!(temporaries(), Vec::<String>::new(), "round {round}");
        (previous, current) = (Some(document), next);
    }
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
        &format!("format: {}", inbetween_scene::schema::FORMAT_WITHOUT_IMAGES),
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

/// The page colour is part of the document: it is saved (and only when not white), opened again,
/// undone in one step, and the canvas's page shows it.
#[test]
fn the_page_colour_is_saved_opened_and_undone() {
    use inbetween::document::{DocumentSettings, PAGE_WHITE};
    use inbetween::history::{EditorCommand, SubmitCommand};
    let page_colour = |editor: &mut Editor| {
        let world = editor.app.world_mut();
        let mut pages = world.query_filtered::<&MeshMaterial2d<ColorMaterial>, With<
            inbetween::viewport::page::Page,
        >>();
        let handle = pages.single(world).expect("one page").0.clone();
        world
            .resource::<Assets<ColorMaterial>>()
            .get(&handle)
            .expect("the page's material")
            .color
    };
    let mut editor = Editor::new();
    sketch(&mut editor);
    let dir = fresh_dir("page-colour");
    let white = dir.join("white.inb.ron");
    save_as(&mut editor, &white);
    let white_text = std::fs::read_to_string(&white).expect("saved");
    assert!(!white_text.contains("page_color"), "{white_text}");

    // What the inspector sends while the picker is dragged, then once when it is let go.
    let grey = Color::srgb(0.3, 0.35, 0.4);
    let mid = Color::srgb(0.5, 0.5, 0.5);
    for (command, preview) in [(mid, true), (grey, true), (grey, false)] {
        let command = EditorCommand::SetPageColour {
            before: PAGE_WHITE,
            after: command,
        };
        let submit = if preview {
            SubmitCommand::preview(command)
        } else {
            SubmitCommand::record(command)
        };
        editor.app.world_mut().write_message(submit);
        editor.frames(1);
    }
    assert_eq!(
        editor.app.world().resource::<DocumentSettings>().page_color,
        grey
    );
    assert_eq!(page_colour(&mut editor), grey);
    let grey_path = dir.join("grey.inb.ron");
    act(&mut editor, EditorAction::SaveTo(grey_path.clone()));
    let grey_text = std::fs::read_to_string(&grey_path).expect("saved");
    assert!(
        grey_text.contains("  page_color: (0.3, 0.35, 0.4, 1.0),\n"),
        "{grey_text}"
    );

    // One undo step back to white, the bytes of the white save.
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert_eq!(
        editor.app.world().resource::<DocumentSettings>().page_color,
        PAGE_WHITE
    );
    assert_eq!(page_colour(&mut editor), PAGE_WHITE);
    let again = dir.join("again.inb.ron");
    act(&mut editor, EditorAction::SaveTo(again.clone()));
    assert_eq!(std::fs::read_to_string(&again).expect("saved"), white_text);

    // Opening the grey document brings its colour back.
    act(&mut editor, EditorAction::OpenPath(grey_path));
    assert_eq!(
        editor.app.world().resource::<DocumentSettings>().page_color,
        grey
    );
    assert_eq!(page_colour(&mut editor), grey);
}

#[test]
fn a_document_with_several_clips_keeps_them_through_an_edit_and_a_save() {
    let mut editor = Editor::new();
    sketch(&mut editor);
    let path = fresh_dir("clips").join("clips.inb.ron");
    save_as(&mut editor, &path);
    // The same document with a named first clip, a second clip, an event default and a mix, as
    // a game's character has them.
    let mut file = inbetween_scene::read_file(&path).expect("reads");
    let id = file.shapes[0].id;
    file.clip.name = "idle".into();
    file.clip
        .events
        .push(inbetween_scene::EventKey::new(6, "step"));
    file.clips.push(inbetween_scene::ClipRecord {
        name: "wave".into(),
        frames: 12,
        looping: false,
        tracks: vec![inbetween_scene::TrackRecord::keyed(
            inbetween_scene::Channel::Rotation,
            id,
            inbetween_scene::KeyList::Scalar(vec![inbetween_scene::Key::linear(0, 1.0)]),
        )],
        events: Vec::new(),
    });
    file.events.push(inbetween_scene::EventRecord {
        name: "step".into(),
        int: 2,
        ..Default::default()
    });
    file.mix.default = 0.25;
    std::fs::write(&path, inbetween_scene::to_ron_string(&file)).expect("writes");

    act(&mut editor, EditorAction::OpenPath(path.clone()));
    assert!(flow(&editor).error.is_none(), "{:?}", flow(&editor).error);
    // An edit of the open clip, then a save: the other clips, events and mixes are kept.
    sketch(&mut editor);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyS);
    let saved = inbetween_scene::read_file(&path).expect("reads back");
    assert_eq!(
        saved.shapes.len(),
        file.shapes.len() + 2,
        "the edit was saved"
    );
    assert_eq!(
        (&saved.clip, &saved.clips, &saved.events, &saved.mix),
        (&file.clip, &file.clips, &file.events, &file.mix)
    );
}
