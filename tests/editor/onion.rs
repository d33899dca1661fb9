//! Onion skins: O and the View menu's action toggle them, the ghosts render tinted under the
//! current frame where the shape is at the neighbouring frames (through the real renderer), they
//! are rebuilt only when something they show changes, and the settings travel with the document.

use bevy::prelude::*;
use inbetween::actions::EditorAction;
use inbetween::document_session::{document_text, open_document, save_document};
use inbetween::history::{EditorCommand, History};
use inbetween::onion::{Ghost, OnionCache, OnionRecord, OnionSkins};
use inbetween_keyframes::KeyframeClock;
use inbetween_scene::schema::*;

use crate::harness::{Editor, fresh_dir};

/// A 60-unit blue square at x = -200, 0 and 200 at frames 0, 1 and 2 (linear), on a white page.
fn three_frames() -> SceneFile {
    SceneFile {
        page_size: [800.0, 400.0],
        page_color: inbetween_scene::PAGE_WHITE,
        frames: 3,
        shapes: vec![ShapeRecord {
            id: 1,
            name: "square".into(),
            transform: TransformRecord {
                z: 1.0,
                ..default()
            },
            geometry: Geometry::Quad {
                vertices: [[-30.0, -30.0], [30.0, -30.0], [30.0, 30.0], [-30.0, 30.0]],
            },
            fill: [0.0, 0.0, 1.0, 1.0],
            ..default()
        }],
        tracks: vec![TrackRecord::Translation {
            shape: 1,
            path: PathKind::Linear,
            timing: TimingMode::ByKeyTimes,
            keys: vec![
                Key::linear(0, [-200.0, 0.0]),
                Key::linear(1, [0.0, 0.0]),
                Key::linear(2, [200.0, 0.0]),
            ],
            handles: vec![],
            continuity: vec![],
        }],
        ..default()
    }
}

fn open(editor: &mut Editor, doc: &SceneFile, name: &str) -> std::path::PathBuf {
    let path = fresh_dir("onion").join(name);
    std::fs::write(&path, inbetween_scene::to_ron_string(doc)).expect("written");
    open_document(editor.app.world_mut(), &path).expect("opens");
    editor.frames(2);
    path
}

fn onion(editor: &Editor) -> OnionRecord {
    editor.app.world().resource::<OnionSkins>().0
}

fn ghosts(editor: &mut Editor) -> Vec<Ghost> {
    let world = editor.app.world_mut();
    let mut q = world.query::<&Ghost>();
    let mut g: Vec<Ghost> = q.iter(world).copied().collect();
    g.sort_by_key(|g| g.frame);
    g
}

fn act(editor: &mut Editor, action: EditorAction) {
    editor.app.world_mut().write_message(action);
    editor.frames(2);
}

fn pixel(image: &image::RgbaImage, at: Vec2) -> [u8; 3] {
    let p = image.get_pixel(at.x.round() as u32, at.y.round() as u32).0;
    [p[0], p[1], p[2]]
}

#[test]
fn ghosts_render_tinted_where_the_shape_is_at_the_neighbouring_frames() {
    let mut editor = Editor::rendering();
    open(&mut editor, &three_frames(), "three.inb.ron");
    let target = editor.canvas_target();
    // Frame 1, with the arrow key.
    editor.tap(KeyCode::ArrowRight);
    assert_eq!(editor.app.world().resource::<KeyframeClock>().frame(), 1);
    let left = editor.screen_of(Vec2::new(-200.0, 0.0));
    let middle = editor.screen_of(Vec2::ZERO);
    let right = editor.screen_of(Vec2::new(200.0, 0.0));

    let off = editor.capture(&target);
    off.save(std::env::temp_dir().join("inbetween-onion-off.png"))
        .ok();
    let white = [255, 255, 255];
    assert_eq!(
        pixel(&off, left),
        white,
        "no ghost when onion skins are off"
    );
    assert_eq!(pixel(&off, right), white);
    let blue = pixel(&off, middle);
    assert!(
        blue[2] > 200 && blue[0] < 40,
        "the square at frame 1: {blue:?}"
    );

    editor.tap(KeyCode::KeyO);
    assert!(onion(&editor).enabled, "O shows onion skins");
    let on = editor.capture(&target);
    on.save(std::env::temp_dir().join("inbetween-onion-on.png"))
        .ok();
    // Before: the default red-ish tint at half opacity over the white page.
    let [r, g, b] = pixel(&on, left);
    assert!(
        r > 200 && r > g + 30 && r > b + 30,
        "a red-ish ghost at frame 0's place: {:?}",
        [r, g, b]
    );
    let [r, g, b] = pixel(&on, right);
    assert!(
        g > 200 && g > r + 20 && g > b + 20,
        "a green-ish ghost at frame 2's place: {:?}",
        [r, g, b]
    );
    // The current frame draws over its ghosts, untinted; the page elsewhere stays white.
    assert_eq!(pixel(&on, middle), blue);
    assert_eq!(
        pixel(&on, editor.screen_of(Vec2::new(-100.0, 120.0))),
        white
    );

    // O again: gone.
    editor.tap(KeyCode::KeyO);
    assert!(ghosts(&mut editor).is_empty());
    let again = editor.capture(&target);
    assert_eq!(pixel(&again, left), white);
}

#[test]
fn o_and_the_view_menu_toggle_undoably_and_the_ghosts_follow_frame_settings_and_document() {
    let mut editor = Editor::new();
    open(&mut editor, &three_frames(), "three.inb.ron");
    editor.tap(KeyCode::ArrowRight);
    assert!(ghosts(&mut editor).is_empty());
    editor.tap(KeyCode::KeyO);
    editor.frames(1);
    let g = ghosts(&mut editor);
    assert_eq!(
        g.iter().map(|g| g.frame).collect::<Vec<_>>(),
        [0, 2],
        "one ghost before and one after"
    );
    // Under every shape of the current frame, over the page.
    let world = editor.app.world_mut();
    let lowest = world
        .query_filtered::<&GlobalTransform, With<inbetween_shapes::Shape>>()
        .iter(world)
        .map(|t| t.translation().z)
        .fold(f32::INFINITY, f32::min);
    let page = world
        .query_filtered::<&GlobalTransform, With<inbetween::viewport::page::Page>>()
        .single(world)
        .expect("the page")
        .translation()
        .z;
    for (_, t) in world.query::<(&Ghost, &GlobalTransform)>().iter(world) {
        let z = t.translation().z;
        assert!(
            page < z && z < lowest,
            "ghost z {z}: page {page}, lowest shape {lowest}"
        );
    }
    let history = editor.app.world().resource::<History>();
    assert!(history.is_dirty(), "the settings are the document's");
    assert_eq!(history.undo_label().as_deref(), Some("Show Onion Skins"));
    // Nothing changes: the ghosts are not rebuilt every frame.
    let rebuilds = editor.app.world().resource::<OnionCache>().rebuilds;
    editor.frames(10);
    assert_eq!(
        editor.app.world().resource::<OnionCache>().rebuilds,
        rebuilds
    );
    // Another frame: rebuilt, from the same spawned document.
    let documents = editor.app.world().resource::<OnionCache>().documents;
    editor.tap(KeyCode::ArrowRight);
    editor.frames(1);
    assert_eq!(
        ghosts(&mut editor)
            .iter()
            .map(|g| g.frame)
            .collect::<Vec<_>>(),
        [1]
    );
    assert_eq!(
        editor.app.world().resource::<OnionCache>().documents,
        documents
    );
    // Keys only, two before: the keys at 1 and 0.
    let before = onion(&editor);
    editor.execute(EditorCommand::SetOnion {
        before,
        after: OnionRecord {
            before: 2,
            keys_only: true,
            ..before
        },
    });
    editor.frames(1);
    assert_eq!(
        ghosts(&mut editor)
            .iter()
            .map(|g| g.frame)
            .collect::<Vec<_>>(),
        [0, 1]
    );
    // Bad settings are refused with a message, and change nothing.
    let current = onion(&editor);
    let bad = OnionRecord {
        step: 0,
        after_tint: [f32::NAN, 0.0, 0.0, 1.0],
        ..current
    };
    let refused = inbetween::history::execute(
        editor.app.world_mut(),
        EditorCommand::SetOnion {
            before: current,
            after: bad,
        },
    );
    assert!(refused.is_err());
    assert!(
        editor
            .last_error()
            .is_some_and(|e| e.contains("onion step")),
        "{:?}",
        editor.last_error()
    );
    assert_eq!(onion(&editor), current);
    // Undo twice: back to no onion skins, clean, no ghosts.
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    editor.frames(1);
    assert_eq!(onion(&editor), OnionRecord::default());
    assert!(!editor.app.world().resource::<History>().is_dirty());
    assert!(ghosts(&mut editor).is_empty());
    // The View menu's entry does what O does.
    act(&mut editor, EditorAction::ToggleOnionSkins);
    assert!(onion(&editor).enabled);
    assert!(!ghosts(&mut editor).is_empty());
    // Opening a document takes the ghosts away (and its own settings: none).
    open(&mut editor, &three_frames(), "again.inb.ron");
    editor.frames(1);
    assert!(!onion(&editor).enabled);
    assert!(ghosts(&mut editor).is_empty());
}

#[test]
fn settings_survive_save_and_load_and_a_document_without_them_saves_byte_identical() {
    let mut editor = Editor::new();
    let path = open(&mut editor, &three_frames(), "plain.inb.ron");
    let original = std::fs::read_to_string(&path).expect("read");
    // On and off again: the default settings, so the same bytes.
    editor.tap(KeyCode::KeyO);
    editor.tap(KeyCode::KeyO);
    assert_eq!(document_text(editor.app.world_mut()), original);
    save_document(editor.app.world_mut(), &path).expect("saved");
    assert_eq!(std::fs::read_to_string(&path).expect("read"), original);
    assert!(!original.contains("onion"));

    let settings = OnionRecord {
        enabled: true,
        before: 4,
        after: 0,
        step: 1,
        keys_only: false,
        selection_only: true,
        before_tint: [0.5, 0.1, 0.9, 0.75],
        after_tint: [0.0, 0.5, 0.5, 0.25],
    };
    editor.execute(EditorCommand::SetOnion {
        before: onion(&editor),
        after: settings,
    });
    let saved = fresh_dir("onion").join("with.inb.ron");
    save_document(editor.app.world_mut(), &saved).expect("saved");
    let mut other = Editor::new();
    open_document(other.app.world_mut(), &saved).expect("opens");
    other.frames(2);
    assert_eq!(onion(&other), settings);
    assert!(!other.app.world().resource::<History>().is_dirty());
    assert_eq!(
        document_text(other.app.world_mut()),
        std::fs::read_to_string(&saved).expect("read")
    );
    // Selection only and nothing selected: no ghosts; select the square: its ghosts.
    other.tap(KeyCode::ArrowRight);
    other.frames(1);
    assert!(ghosts(&mut other).is_empty());
    act(&mut other, EditorAction::SelectAll);
    assert!(!ghosts(&mut other).is_empty());
}

/// A drag of an onion-skin slider previews; cancelled halfway (Escape, focus loss), it gives the
/// preview that puts the settings back, and the rest of the drag records nothing.
#[test]
fn an_onion_slider_drag_cancelled_halfway_restores_and_records_nothing() {
    use bevy_egui::egui;
    use egui_kittest::Harness;
    use egui_kittest::kittest::Queryable;
    use inbetween::ui::UiIntent;
    use inbetween::ui::onion::OnionPanel;
    type State = (OnionPanel, OnionRecord, Vec<UiIntent>);
    let current = OnionRecord {
        enabled: true,
        ..OnionRecord::default()
    };
    let mut panel = OnionPanel::default();
    panel.open = true;
    let mut harness = Harness::builder()
        .with_size(egui::vec2(700.0, 500.0))
        .build_ui_state(
            |ui, s: &mut State| {
                let intents = s.0.ui(ui.ctx(), &s.1);
                s.2.extend(intents);
            },
            (panel, current, Vec::new()),
        );
    harness.run();
    let at = harness
        .get_all_by_role(egui::accesskit::Role::Slider)
        .next()
        .expect("the ghosts-before slider")
        .rect()
        .center();
    let restore = crate::harness::widget_drag_cancelled_halfway(
        &mut harness,
        at,
        |s| &mut s.2,
        |s, r| s.0.cancel(r),
    );
    assert!(
        matches!(restore.command, EditorCommand::SetOnion { after, .. } if after == current),
        "{:?}",
        restore.command
    );
}
