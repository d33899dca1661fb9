//! Valid but extreme documents open as they are and stay usable; bad command lines get a clear
//! message.

use bevy::prelude::*;
use inbetween::document_session::{document_text, open_document};
use inbetween_scene::schema::*;

use crate::harness::{Editor, fresh_dir};

fn one_shape(id: u64) -> ShapeRecord {
    ShapeRecord {
        id,
        name: format!("shape {id}"),
        parent: None,
        joint: None,
        transform: TransformRecord {
            translation: [0.0, 0.0],
            z: 1.0,
            rotation: 0.0,
            scale: [1.0, 1.0],
        },
        geometry: Geometry::Quad {
            vertices: [[-10.0, -10.0], [10.0, -10.0], [10.0, 10.0], [-10.0, 10.0]],
        },
        fill: [0.2, 0.4, 0.6, 1.0],
        images: Vec::new(),
    }
}

fn open_doc(editor: &mut Editor, doc: &SceneFile, name: &str) -> String {
    let text = inbetween_scene::to_ron_string(doc);
    let path = fresh_dir("hostile").join(name);
    std::fs::write(&path, &text).expect("write");
    open_document(editor.app.world_mut(), &path).expect("a valid document opens");
    editor.frames(5);
    text
}

#[test]
fn a_length_beyond_the_length_field_opens_unchanged_and_clean() {
    let mut editor = Editor::new();
    let doc = SceneFile {
        frames: 10_000_000,
        shapes: vec![one_shape(1)],
        ..SceneFile::default()
    };
    let text = open_doc(&mut editor, &doc, "long.inb.ron");
    let settings = editor
        .app
        .world()
        .resource::<inbetween::document::DocumentSettings>()
        .clone();
    assert_eq!(
        settings.frames, 10_000_000,
        "the length field did not clamp it"
    );
    assert!(
        !editor
            .app
            .world()
            .resource::<inbetween::history::History>()
            .is_dirty(),
        "opening marks nothing unsaved"
    );
    assert_eq!(
        document_text(editor.app.world_mut()),
        text,
        "open then save: the same bytes"
    );
}

#[test]
fn drawing_after_the_largest_id_there_is_does_not_overflow() {
    let mut editor = Editor::new();
    let doc = SceneFile {
        shapes: vec![one_shape(u64::MAX)],
        ..SceneFile::default()
    };
    open_doc(&mut editor, &doc, "max-id.inb.ron");
    // The harness checks the drag drew one shape more.
    editor.draw_rectangle(Vec2::new(100.0, 100.0), Vec2::new(200.0, 180.0));
    let mut ids: Vec<u64> = editor.shapes().iter().map(|s| s.id.0).collect();
    ids.sort_unstable();
    assert_eq!(
        ids,
        vec![1, u64::MAX],
        "the new shape gets the smallest free id"
    );
}

#[test]
fn two_files_on_the_command_line_get_a_clear_message() {
    let dir = fresh_dir("two-files");
    let (a, b) = (dir.join("a.inb.ron"), dir.join("b.inb.ron"));
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .arg(&a)
        .arg(&b)
        .output()
        .expect("run inbetween");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("one document at a time") && err.contains("inbetween check"),
        "{err}"
    );
}

#[test]
fn the_editor_refuses_devices_and_folders_at_once() {
    let mut editor = Editor::new();
    // Refused from the metadata: a read of /dev/zero would never end, so the message is the
    // proof that nothing was read.
    for path in [std::path::PathBuf::from("/dev/zero"), fresh_dir("a-folder")] {
        let err = open_document(editor.app.world_mut(), &path).expect_err("not a document");
        assert!(
            err.to_string().contains("not a regular file"),
            "{}: {err}",
            path.display()
        );
    }
    assert!(editor.shapes().is_empty());
}

/// Valid but extreme documents: each opens in a bounded number of frames, stays usable while the
/// playhead moves, and saves back to the bytes it was read from with nothing marked unsaved.
#[test]
fn accepted_extremes_open_unchanged_clean_and_usable() {
    use inbetween::actions::EditorAction;
    use inbetween::headless::generated_document;

    let mut far_z = SceneFile::default();
    for (i, z) in [1.0e9f32, -1.0e9, 0.0, 1.0e8, -1.0e8]
        .into_iter()
        .enumerate()
    {
        let mut s = one_shape(i as u64 + 1);
        s.transform.z = z;
        far_z.shapes.push(s);
    }
    let mut names = SceneFile::default();
    for (i, name) in ["", "Ünïcødé 形 🎬", &"x".repeat(1024)]
        .into_iter()
        .enumerate()
    {
        let mut s = one_shape(i as u64 + 1);
        s.name = name.to_string();
        names.shapes.push(s);
    }
    let mut deep = SceneFile::default();
    for i in 0..200u64 {
        let mut s = one_shape(i + 1);
        s.parent = (i > 0).then_some(i);
        deep.shapes.push(s);
    }
    let mut cases: Vec<(&str, SceneFile)> = vec![
        ("far z", far_z),
        ("names", names),
        ("200 deep", deep),
        (
            "fps 1, long",
            SceneFile {
                fps: 1,
                frames: 1_000_000,
                ..generated_document(3, 5)
            },
        ),
        (
            "fps 240",
            SceneFile {
                fps: 240,
                ..generated_document(3, 5)
            },
        ),
        ("100k keys", generated_document(1, 100_000)),
        ("5k shapes", generated_document(5_000, 2)),
    ];
    // The bundled examples too, which are saved exactly as the editor writes them.
    for name in ["bouncing_ball", "walk_cycle", "two_link_arm"] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(format!("assets/examples/{name}.inb.ron"));
        let text = std::fs::read_to_string(&path).expect("example");
        let doc = inbetween_scene::parse(&text).expect("a valid example");
        assert_eq!(
            inbetween_scene::to_ron_string(&doc),
            text,
            "{name} is stored as the editor saves it"
        );
        cases.push((name, doc));
    }
    for (name, doc) in cases {
        let mut editor = Editor::new();
        let text = open_doc(&mut editor, &doc, "extreme.inb.ron");
        // Scrub to the middle and the end, and play a few frames.
        let frames = doc.frames.max(1);
        for f in [frames / 2, frames - 1] {
            editor
                .app
                .world_mut()
                .write_message(EditorAction::SeekFrame(f));
            editor.frames(2);
        }
        editor
            .app
            .world_mut()
            .write_message(EditorAction::PlayPause);
        editor.frames(3);
        editor
            .app
            .world_mut()
            .write_message(EditorAction::PlayPause);
        editor
            .app
            .world_mut()
            .write_message(EditorAction::SeekFrame(0));
        editor.frames(2);
        assert!(
            !editor
                .app
                .world()
                .resource::<inbetween::history::History>()
                .is_dirty(),
            "{name}: opening and moving the playhead mark nothing unsaved"
        );
        let saved = document_text(editor.app.world_mut());
        let first_difference = saved
            .lines()
            .zip(text.lines())
            .enumerate()
            .find(|(_, (a, b))| a != b);
        assert!(
            saved == text,
            "{name}: open then save gives other bytes; first at line {:?}",
            first_difference.map(|(i, (a, b))| (i + 1, a.to_string(), b.to_string()))
        );
    }
}
