//! Arranging and reusing shapes as an animator does from the keyboard: draw order (Ctrl+] and
//! Ctrl+[, with Shift to the front and back), draw-order keys that reorder from their frame on,
//! duplicate (Ctrl+D) and copy and paste (Ctrl+C, Ctrl+V) with children and keys,
//! pasting into another editor through clipboard text, image swaps, and the first and last frame.

use bevy::prelude::*;
use inbetween::actions::EditorAction;
use inbetween::document_session::document_text;
use inbetween_curves::ChannelSpec;
use inbetween_keyframes::{DrawOrderSpec, ImageSpec};
use inbetween_shapes::ShapeId;

use crate::harness::*;

/// The shapes back to front, as every renderer draws them: by depth, then id.
fn draw_order(editor: &mut Editor) -> Vec<ShapeId> {
    let world = editor.app.world_mut();
    let mut q = world.query::<(&ShapeId, &GlobalTransform)>();
    let mut all: Vec<(ShapeId, f32)> = q
        .iter(world)
        .map(|(id, g)| (*id, g.translation().z))
        .collect();
    all.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    all.into_iter().map(|(id, _)| id).collect()
}

fn select(editor: &mut Editor, ids: &[ShapeId]) {
    editor
        .app
        .world_mut()
        .resource_mut::<inbetween::selection::Selection>()
        .0 = ids.to_vec();
}

fn act(editor: &mut Editor, action: EditorAction) {
    editor.app.world_mut().write_message(action);
    editor.frames(1);
}

fn three_squares(editor: &mut Editor) -> [ShapeId; 3] {
    let a = editor
        .draw_rectangle(Vec2::new(-150.0, -50.0), Vec2::new(-50.0, 50.0))
        .id;
    let b = editor
        .draw_rectangle(Vec2::new(-100.0, -50.0), Vec2::new(0.0, 50.0))
        .id;
    let c = editor
        .draw_rectangle(Vec2::new(-50.0, -50.0), Vec2::new(50.0, 50.0))
        .id;
    [a, b, c]
}

#[test]
fn the_draw_order_steps_from_the_keyboard_and_undoes_to_the_same_bytes() {
    let mut editor = Editor::new();
    let [a, b, c] = three_squares(&mut editor);
    editor.frames(1);
    assert_eq!(draw_order(&mut editor), vec![a, b, c]);
    let original = document_text(editor.app.world_mut());
    select(&mut editor, &[a]);
    editor.chord(KeyCode::ControlLeft, KeyCode::BracketRight);
    editor.frames(1);
    assert_eq!(draw_order(&mut editor), vec![b, a, c], "raised one place");
    editor.key_down(KeyCode::ControlLeft);
    editor.chord(KeyCode::ShiftLeft, KeyCode::BracketRight);
    editor.key_up(KeyCode::ControlLeft);
    editor.frames(1);
    assert_eq!(draw_order(&mut editor), vec![b, c, a], "to the front");
    select(&mut editor, &[c]);
    editor.key_down(KeyCode::ControlLeft);
    editor.chord(KeyCode::ShiftLeft, KeyCode::BracketLeft);
    editor.key_up(KeyCode::ControlLeft);
    editor.frames(1);
    assert_eq!(draw_order(&mut editor), vec![c, b, a], "to the back");
    select(&mut editor, &[b]);
    editor.chord(KeyCode::ControlLeft, KeyCode::BracketLeft);
    editor.frames(1);
    assert_eq!(draw_order(&mut editor), vec![b, c, a], "lowered one place");
    for _ in 0..4 {
        editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    }
    editor.frames(1);
    assert_eq!(draw_order(&mut editor), vec![a, b, c]);
    assert_eq!(document_text(editor.app.world_mut()), original);
}

#[test]
fn a_draw_order_key_puts_an_arm_behind_the_body_from_its_frame_on() {
    let mut editor = Editor::new();
    let [arm, body, _] = three_squares(&mut editor);
    act(&mut editor, EditorAction::ToggleAutoKey);
    editor.go_to(12);
    select(&mut editor, &[arm]);
    editor.chord(KeyCode::ControlLeft, KeyCode::BracketRight);
    editor.frames(1);
    let order = |editor: &mut Editor| {
        let o = draw_order(editor);
        o.iter().position(|id| *id == arm) > o.iter().position(|id| *id == body)
    };
    assert!(order(&mut editor), "in front of the body at frame 12");
    let tracks = inbetween::animation::tracks_of(editor.app.world(), editor.entity(arm));
    assert_eq!(
        tracks.frames(DrawOrderSpec::CHANNEL),
        vec![0, 12],
        "keyed, and frame 0 kept"
    );
    editor.go_to(11);
    assert!(!order(&mut editor), "still behind the body at frame 11");
    editor.go_to(20);
    assert!(order(&mut editor), "and in front from 12 on");
}

#[test]
fn duplicate_and_paste_bring_children_and_keys_and_paste_into_another_editor() {
    let mut editor = Editor::new();
    let upper = editor
        .draw_rectangle(Vec2::new(-20.0, 0.0), Vec2::new(20.0, 100.0))
        .id;
    let lower = editor
        .draw_rectangle(Vec2::new(-15.0, 100.0), Vec2::new(15.0, 180.0))
        .id;
    editor.execute(inbetween::history::EditorCommand::LinkJoint {
        child: lower,
        parent: upper,
        joint: inbetween_ik::Joint::default(),
        before: editor.local(lower),
        after: editor
            .local(lower)
            .with_translation(Vec3::new(0.0, 140.0, 0.0)),
    });
    select(&mut editor, &[upper]);
    editor.tap(KeyCode::KeyK);
    editor.go_to(6);
    editor.tap(KeyCode::KeyK);
    editor.frames(1);
    let before = editor.shapes().len();
    select(&mut editor, &[upper]);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyD);
    editor.frames(1);
    let shapes = editor.shapes();
    assert_eq!(shapes.len(), before + 2, "the shape and its child");
    let copy = editor.selection()[0];
    assert!(copy != upper && copy != lower);
    let child = shapes
        .iter()
        .map(|s| s.id)
        .find(|id| editor.parent_of(*id) == Some(copy))
        .expect("the copy has the child's copy");
    assert!(child != lower);
    let keys = |editor: &Editor, id| {
        inbetween::animation::tracks_of(editor.app.world(), editor.entity(id)).all_frames()
    };
    assert_eq!(
        keys(&editor, copy),
        keys(&editor, upper),
        "the keys came along"
    );
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert_eq!(
        editor.shapes().len(),
        before,
        "one undo takes the duplicate away"
    );

    // Copy, paste here, and paste the same text into another editor.
    select(&mut editor, &[upper]);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyC);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyV);
    editor.frames(1);
    assert_eq!(editor.shapes().len(), before + 2);
    let text = editor
        .app
        .world()
        .resource::<inbetween::clipboard::ShapeClipboard>()
        .text()
        .expect("copied")
        .to_string();
    let mut other = Editor::new();
    act(&mut other, EditorAction::PasteText(text));
    assert_eq!(other.shapes().len(), 2, "pasted into another document");
    let error = other.file_error();
    assert!(error.is_none(), "{error:?}");
    act(&mut other, EditorAction::PasteText("not shapes".into()));
    assert_eq!(
        other.shapes().len(),
        2,
        "text that is not shapes pastes nothing"
    );
    assert!(
        other
            .file_error()
            .as_deref()
            .is_some_and(|e| e.contains("no Inbetween shapes")),
        "and says so"
    );
}

#[test]
fn end_and_the_first_frame_button_jump_to_the_ends() {
    let mut editor = Editor::new();
    let frames = editor
        .app
        .world()
        .resource::<inbetween::document::DocumentSettings>()
        .frames;
    editor.tap(KeyCode::End);
    assert_eq!(editor.current_frame(), frames - 1);
    act(&mut editor, EditorAction::FirstFrame);
    assert_eq!(editor.current_frame(), 0);
}

#[test]
fn an_image_swap_key_shows_another_image_from_its_frame() {
    let dir = fresh_dir("swap");
    let write = |name: &str, rgba: [u8; 4]| {
        let path = dir.join(name);
        image::RgbaImage::from_pixel(2, 2, image::Rgba(rgba))
            .save(&path)
            .expect("png");
        path
    };
    let open = write("open.png", [255, 0, 0, 255]);
    let closed = write("closed.png", [0, 0, 255, 255]);
    let mut editor = Editor::new();
    act(&mut editor, EditorAction::ImportImagesFrom(vec![open]));
    let part = editor.selection()[0];
    act(
        &mut editor,
        EditorAction::AddPartImagesFrom(part, vec![closed]),
    );
    let shown = |editor: &mut Editor| {
        editor.frames(1);
        let e = editor.entity(part);
        let world = editor.app.world();
        let images = world.get::<inbetween_scene::PartImages>(e).expect("images");
        let shown = world.get::<inbetween_shapes::ShownImage>(e).copied();
        images.shown(shown.as_ref()).map(|i| i.name.clone())
    };
    assert_eq!(shown(&mut editor).as_deref(), Some("open"));
    // What the inspector's image list does on a click at frame 6 with auto-key on.
    act(&mut editor, EditorAction::ToggleAutoKey);
    editor.go_to(6);
    let tracks = inbetween::animation::tracks_of(editor.app.world(), editor.entity(part));
    let mut after = tracks.clone();
    let mut pose = inbetween_keyframes::Pose::new();
    pose.set_numbers(ImageSpec::CHANNEL, vec![0.0]);
    after.record(0, &pose, &[ImageSpec::CHANNEL]);
    pose.set_numbers(ImageSpec::CHANNEL, vec![1.0]);
    after.record(6, &pose, &[ImageSpec::CHANNEL]);
    editor.execute(inbetween::history::EditorCommand::SetTracks(vec![
        inbetween::history::Change {
            id: part,
            before: tracks,
            after,
        },
    ]));
    assert_eq!(shown(&mut editor).as_deref(), Some("closed"));
    editor.go_to(5);
    assert_eq!(shown(&mut editor).as_deref(), Some("open"));
    // The canvas draws the texture of the image shown.
    let e = editor.entity(part);
    let world = editor.app.world();
    let drawn = world
        .get::<inbetween_shapes::PartTexture>(e)
        .expect("a texture");
    let textures = world
        .get::<inbetween_shapes::PartTextures>(e)
        .expect("textures");
    assert_eq!(Some(drawn), textures.0[0].as_ref());
}
