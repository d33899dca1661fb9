//! Several clips per rig in the editor: the clip bar's edits and the shortcuts that step through
//! clips, keys kept per clip, and undo of each edit to the same bytes.

use bevy::prelude::*;
use inbetween::actions::EditorAction;
use inbetween::clip_list::ClipEdit;
use inbetween::document::DocumentClips;
use inbetween::document_session::document_text;
use inbetween_keyframes::RotationTrack;
use inbetween_scene::*;

use crate::harness::{Editor, fresh_dir};

fn act(editor: &mut Editor, action: EditorAction) {
    editor.app.world_mut().write_message(action);
    editor.frames(1);
}

fn clip(editor: &mut Editor, edit: ClipEdit) {
    act(editor, EditorAction::Clip(edit));
}

fn text(editor: &mut Editor) -> String {
    document_text(editor.app.world_mut())
}

fn names(editor: &Editor) -> Vec<String> {
    editor.app.world().resource::<DocumentClips>().names()
}

fn shown(editor: &Editor) -> String {
    let clips = editor.app.world().resource::<DocumentClips>();
    clips.clips[clips.current].name.clone()
}

/// The arm's rotation keys, as `(frame, value)`.
fn arm_keys(editor: &mut Editor) -> Vec<(u32, f32)> {
    let arm = editor.shapes()[0].id;
    let entity = editor.entity(arm);
    editor
        .app
        .world()
        .get::<RotationTrack>(entity)
        .map(|t| t.keys().iter().map(|k| (k.frame, k.value)).collect())
        .unwrap_or_default()
}

/// A one-shape rig with `idle` (the arm's rotation keyed 0 to 1 over 24 frames) and `wave` (12
/// frames, 2 to 3), opened from a file as an animator would.
fn open_two_clips(editor: &mut Editor) -> String {
    let arm = ShapeRecord {
        id: 1,
        name: "arm".into(),
        ..ShapeRecord::default()
    };
    let key = |frames: [(u32, f32); 2]| {
        vec![TrackRecord::keyed(
            Channel::Rotation,
            1,
            KeyList::Scalar(frames.iter().map(|&(f, v)| Key::linear(f, v)).collect()),
        )]
    };
    let file = SceneFile {
        frames: 24,
        shapes: vec![arm],
        tracks: key([(0, 0.0), (23, 1.0)]),
        clip: ClipHead {
            name: "idle".into(),
            ..ClipHead::default()
        },
        clips: vec![ClipRecord {
            name: "wave".into(),
            frames: 12,
            looping: true,
            tracks: key([(0, 2.0), (11, 3.0)]),
            events: Vec::new(),
        }],
        mix: MixTable {
            default: 0.0,
            pairs: vec![MixRecord {
                from: "idle".into(),
                to: "wave".into(),
                seconds: 0.3,
            }],
        },
        ..SceneFile::default()
    };
    let path = fresh_dir("clips").join("arm.inb.ron");
    std::fs::write(&path, to_ron_string(&file)).expect("writes");
    act(editor, EditorAction::OpenPath(path));
    text(editor)
}

#[test]
fn the_shortcuts_step_through_clips_each_with_its_own_keys_and_length() {
    let mut editor = Editor::new();
    let opened = open_two_clips(&mut editor);
    assert_eq!(names(&editor), ["idle", "wave"]);
    assert_eq!(arm_keys(&mut editor), [(0, 0.0), (23, 1.0)]);
    // Ctrl+PageDown shows the next clip: its keys on the arm, its length on the timeline.
    editor.key_down(KeyCode::ControlLeft);
    editor.tap(KeyCode::PageDown);
    editor.key_up(KeyCode::ControlLeft);
    assert_eq!(shown(&editor), "wave");
    assert_eq!(arm_keys(&mut editor), [(0, 2.0), (11, 3.0)]);
    let history = || editor.app.world().resource::<inbetween::history::History>();
    assert!(
        !history().is_dirty(),
        "showing another clip changes nothing a save writes"
    );
    assert_eq!(
        editor
            .app
            .world()
            .resource::<inbetween::document::DocumentSettings>()
            .frames,
        12
    );
    // A key recorded in wave stays in wave.
    editor.go_to(5);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyA);
    editor.tap(KeyCode::KeyK);
    assert_eq!(arm_keys(&mut editor).len(), 3, "a key at frame 5");
    let saved = parse(&text(&mut editor)).expect("a valid document");
    let rotation = |tracks: &[TrackRecord]| {
        tracks
            .iter()
            .find(|t| t.channel() == Channel::Rotation)
            .map_or(0, TrackRecord::key_count)
    };
    assert_eq!(rotation(&saved.tracks), 2, "idle untouched");
    assert_eq!(rotation(&saved.clips[0].tracks), 3, "wave has the new key");
    // Ctrl+PageUp goes back (wrapping), and idle's keys are there as they were.
    editor.key_down(KeyCode::ControlLeft);
    editor.tap(KeyCode::PageUp);
    editor.key_up(KeyCode::ControlLeft);
    assert_eq!(shown(&editor), "idle");
    assert_eq!(arm_keys(&mut editor), [(0, 0.0), (23, 1.0)]);
    // Undo walks back through the switch, the key and the first switch to the opened bytes.
    for _ in 0..3 {
        editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    }
    assert_eq!(text(&mut editor), opened);
    assert_eq!(shown(&editor), "idle");
}

#[test]
fn the_clip_bar_adds_duplicates_renames_moves_and_deletes_and_each_undoes() {
    let mut editor = Editor::new();
    let opened = open_two_clips(&mut editor);
    let mut states = vec![opened.clone()];
    let undo_each = |editor: &mut Editor, states: &mut Vec<String>| {
        states.push(text(editor));
    };
    clip(&mut editor, ClipEdit::Add);
    assert_eq!(names(&editor), ["idle", "clip", "wave"]);
    assert_eq!(shown(&editor), "clip");
    assert!(arm_keys(&mut editor).is_empty(), "a new clip keys nothing");
    undo_each(&mut editor, &mut states);
    clip(&mut editor, ClipEdit::Show(0));
    clip(&mut editor, ClipEdit::Duplicate);
    assert_eq!(names(&editor), ["idle", "idle copy", "clip", "wave"]);
    assert_eq!(
        arm_keys(&mut editor),
        [(0, 0.0), (23, 1.0)],
        "with its keys"
    );
    undo_each(&mut editor, &mut states);
    clip(&mut editor, ClipEdit::Rename(1, "walk".into()));
    clip(&mut editor, ClipEdit::Rename(3, "wave2".into()));
    let file = parse(&text(&mut editor)).expect("valid");
    assert_eq!(file.mix.pairs[0].to, "wave2", "the mix follows the rename");
    // A name in use or empty is refused by name, nothing changed.
    let before = text(&mut editor);
    clip(&mut editor, ClipEdit::Rename(1, "idle".into()));
    assert!(editor.file_error().is_some_and(|e| e.contains("idle")));
    clip(&mut editor, ClipEdit::Rename(1, "  ".into()));
    assert_eq!(text(&mut editor), before);
    undo_each(&mut editor, &mut states);
    clip(&mut editor, ClipEdit::Move(1, 1));
    assert_eq!(names(&editor), ["idle", "clip", "walk", "wave2"]);
    assert_eq!(shown(&editor), "walk", "the shown clip moves with it");
    undo_each(&mut editor, &mut states);
    clip(&mut editor, ClipEdit::SetLooping(2, false));
    clip(&mut editor, ClipEdit::Delete(3));
    let file = parse(&text(&mut editor)).expect("valid");
    assert!(
        file.mix.pairs.is_empty(),
        "its mixes go with a deleted clip"
    );
    assert!(!file.clips[1].looping);
    for _ in 0..3 {
        clip(&mut editor, ClipEdit::Delete(0));
    }
    assert_eq!(names(&editor).len(), 1, "the last clip stays");
    assert!(editor.file_error().is_some());
    // Undo, step by step, gives back each earlier document exactly.
    let undo = |editor: &mut Editor| editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    for _ in 0..4 {
        undo(&mut editor); // the three deletes and the loop flag
    }
    assert_eq!(text(&mut editor), states[4]);
    undo(&mut editor);
    assert_eq!(text(&mut editor), states[3]);
    undo(&mut editor);
    undo(&mut editor);
    assert_eq!(text(&mut editor), states[2]);
    undo(&mut editor);
    undo(&mut editor);
    assert_eq!(text(&mut editor), states[1]);
    undo(&mut editor);
    assert_eq!(text(&mut editor), opened);
}

fn event_frames(editor: &Editor) -> Vec<(u32, String)> {
    let clips = editor.app.world().resource::<DocumentClips>();
    clips.clips[clips.current]
        .events
        .iter()
        .map(|e| (e.frame, e.name.clone()))
        .collect()
}

/// Where the event row puts a frame over the dope sheet, and the row's y.
fn event_row(editor: &Editor) -> (impl Fn(u32) -> f32 + use<>, f32) {
    let panels = editor.app.world().resource::<inbetween::ui::Panels>();
    let layout = panels.timeline.layout.clone();
    (move |f: u32| layout.x_of(f), panels.events.row_y)
}

#[test]
fn the_event_row_adds_and_drags_markers_and_playback_logs_what_it_passes() {
    let mut editor = Editor::new();
    let opened = open_two_clips(&mut editor);
    let (x_of, row_y) = event_row(&editor);
    assert!(row_y > 0.0, "the row is drawn");
    // A double click on the row adds an event at that frame.
    editor.move_to(Vec2::new(x_of(6), row_y));
    editor.double_click();
    assert_eq!(event_frames(&editor), [(6, "event".to_owned())]);
    // Dragging its marker moves it: one edit, on release.
    editor.drag(Vec2::new(x_of(6), row_y), Vec2::new(x_of(10), row_y));
    // The panel's edit is carried out on the next frame, as every panel's is.
    editor.frames(1);
    assert_eq!(event_frames(&editor), [(10, "event".to_owned())]);
    let saved = parse(&text(&mut editor)).expect("valid");
    assert_eq!(saved.clip.events.len(), 1, "saved with the first clip");
    // Playing past it logs it, by the runtime's rule.
    editor.tap(KeyCode::Space);
    for _ in 0..60 {
        editor.frames(1);
        if editor.current_frame() > 11 {
            break;
        }
    }
    editor.tap(KeyCode::Space);
    let log = editor
        .app
        .world()
        .resource::<inbetween::event_log::EventLog>();
    assert_eq!(log.recent.iter().collect::<Vec<_>>(), ["event@10"]);
    // Undo: the move, then the add, to the bytes that were opened.
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert_eq!(event_frames(&editor), [(6, "event".to_owned())]);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert_eq!(text(&mut editor), opened);
}

#[test]
fn event_keys_are_clicked_then_copied_cut_pasted_and_deleted_like_keys() {
    let mut editor = Editor::new();
    let opened = open_two_clips(&mut editor);
    let (x_of, row_y) = event_row(&editor);
    let at = |f: u32| Vec2::new(x_of(f), row_y);
    editor.move_to(at(3));
    editor.double_click();
    // The event window's Apply: a name and an int payload.
    let step = EventKey {
        int: Some(7),
        ..EventKey::new(3, "step")
    };
    clip(&mut editor, ClipEdit::SetEvent(0, step.clone()));
    editor.move_to(at(5));
    editor.double_click();
    assert_eq!(
        event_frames(&editor),
        [(3, "step".to_owned()), (5, "event".to_owned())]
    );
    let two = text(&mut editor);
    // A click selects a marker, Shift+click adds the other; Ctrl+C copies both.
    editor.click(at(3));
    editor.key_down(KeyCode::ShiftLeft);
    editor.click(at(5));
    editor.key_up(KeyCode::ShiftLeft);
    editor.frames(1);
    assert_eq!(
        inbetween::clip_list::selected_events(editor.app.world()).len(),
        2
    );
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyC);
    // Ctrl+V at frame 10: the two keys, two frames apart, the payload kept.
    editor.go_to(10);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyV);
    let clips = editor.app.world().resource::<DocumentClips>();
    let events = &clips.clips[clips.current].events;
    assert_eq!(
        events
            .iter()
            .map(|e| (e.frame, e.name.as_str()))
            .collect::<Vec<_>>(),
        [(3, "step"), (5, "event"), (10, "step"), (12, "event")]
    );
    assert_eq!(events[2].int, Some(7), "the payload is copied");
    let selected = inbetween::clip_list::selected_events(editor.app.world());
    assert_eq!(
        selected.iter().map(|e| e.frame).collect::<Vec<_>>(),
        [10, 12],
        "the copies are selected after the paste"
    );
    // Near the end the copies stop on the clip's last frame (23).
    editor.go_to(23);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyV);
    assert_eq!(
        event_frames(&editor)[4..],
        [(23, "step".to_owned()), (23, "event".to_owned())]
    );
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert_eq!(text(&mut editor), two, "two undos take both pastes away");
    // Delete removes the selected keys; Ctrl+X cuts, and pastes back at the playhead.
    editor.click(at(5));
    editor.frames(1);
    editor.tap(KeyCode::Delete);
    assert_eq!(event_frames(&editor), [(3, "step".to_owned())]);
    editor.click(at(3));
    editor.frames(1);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyX);
    assert!(event_frames(&editor).is_empty(), "cut");
    editor.go_to(8);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyV);
    assert_eq!(event_frames(&editor), [(8, "step".to_owned())]);
    // A click on the empty row selects nothing: Delete then leaves the events alone.
    editor.click(at(15));
    editor.frames(1);
    editor.tap(KeyCode::Delete);
    assert_eq!(event_frames(&editor), [(8, "step".to_owned())]);
    for _ in 0..7 {
        editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    }
    assert_eq!(
        text(&mut editor),
        opened,
        "undo goes back to the bytes opened"
    );
}

#[test]
fn the_event_row_follows_the_graph_tab_on_its_time_axis() {
    let mut editor = Editor::new();
    open_two_clips(&mut editor);
    let arm = editor.shapes()[0].id;
    editor.use_tool(KeyCode::KeyV, inbetween::tools::Tool::Select);
    let on_arm = editor.screen_of(Vec2::ZERO);
    editor.click(on_arm);
    assert_eq!(editor.selection(), vec![arm]);
    editor.tap(KeyCode::Tab);
    editor.frames(3);
    let (layout, row_y) = {
        let panels = editor.app.world().resource::<inbetween::ui::Panels>();
        assert_eq!(
            panels.timeline.tab,
            inbetween::ui::timeline::TimelineTab::Graph
        );
        (panels.graph.time_layout(), panels.events.row_y)
    };
    assert!(layout.px_per_frame > 0.0, "the plot is laid out");
    // A double click on the row over the graph adds an event at the graph's frame there.
    editor.move_to(Vec2::new(layout.x_of(12), row_y));
    editor.double_click();
    assert_eq!(event_frames(&editor), [(12, "event".to_owned())]);
}

#[test]
fn the_mix_preview_plays_into_the_other_clip_then_gives_the_pose_back_and_the_mix_is_saved() {
    use inbetween::mix_preview::MixPreview;
    let mut editor = Editor::new();
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/examples/cutout/pip.inb.ron");
    act(&mut editor, EditorAction::OpenPath(path));
    let opened = text(&mut editor);
    let pose = |editor: &mut Editor| -> Vec<(u64, Transform)> {
        let world = editor.app.world_mut();
        let mut q = world.query::<(&inbetween_shapes::ShapeId, &Transform)>();
        let mut all: Vec<(u64, Transform)> = q.iter(world).map(|(id, t)| (id.0, *t)).collect();
        all.sort_by_key(|a| a.0);
        all
    };
    let before = pose(&mut editor);
    // The mix length is the document's: set from the bar, saved, undone.
    clip(&mut editor, ClipEdit::SetMix("wave".into(), 0.5));
    let file = parse(&text(&mut editor)).expect("valid");
    assert!(
        file.mix
            .pairs
            .iter()
            .any(|m| (m.from.as_str(), m.to.as_str(), m.seconds) == ("walk", "wave", 0.5))
    );
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert_eq!(text(&mut editor), opened);
    // Walk, then wave over 0.5 s: the canvas moves through both, by the runtime's player.
    act(
        &mut editor,
        EditorAction::PreviewMix {
            to: "wave".into(),
            seconds: 0.5,
        },
    );
    assert!(editor.app.world().resource::<MixPreview>().player.is_some());
    let mut moved = false;
    let mut waved = false;
    // The bar shows where the preview is: walk's frames, then the cross-fade, then wave's.
    let mut statuses: Vec<String> = Vec::new();
    for _ in 0..600 {
        editor.frames(1);
        let status = editor.app.world().resource::<MixPreview>().status.clone();
        if statuses.last() != Some(&status) {
            statuses.push(status);
        }
        let now = pose(&mut editor);
        moved |= now != before;
        // The front upper arm (12) raised over 1.5 rad: the wave, which walk never reaches.
        let arm = now
            .iter()
            .find(|(id, _)| *id == 12)
            .map(|(_, t)| t.rotation);
        waved |= arm.is_some_and(|r| r.to_euler(EulerRot::ZYX).0 > 1.5);
        if editor.app.world().resource::<MixPreview>().player.is_none() {
            break;
        }
    }
    assert!(moved && waved, "the preview played walk into wave");
    let seen = |needle: &str| statuses.iter().any(|s| s.contains(needle));
    assert!(
        seen("walk 3") && seen("wave") && seen("mixing in"),
        "{statuses:?}"
    );
    assert!(
        editor.app.world().resource::<MixPreview>().player.is_none(),
        "it ends after wave played once"
    );
    editor.frames(2);
    assert_eq!(pose(&mut editor), before, "the shown clip's pose is back");
    assert_eq!(text(&mut editor), opened, "a preview changes nothing");
}

#[test]
fn a_double_click_over_slow_frames_is_one() {
    // A slow frame (a debug build on a software renderer) gets each press and release a frame
    // of its own: the two releases are two frames apart.
    for frame_ms in [16u64, 100, 200] {
        let mut editor = Editor::new();
        open_two_clips(&mut editor);
        let (x_of, row_y) = event_row(&editor);
        editor.move_to(Vec2::new(x_of(10), row_y));
        editor.age_clicks();
        editor
            .app
            .insert_resource(bevy::time::TimeUpdateStrategy::ManualDuration(
                std::time::Duration::from_millis(frame_ms),
            ));
        editor.press(MouseButton::Left);
        editor.release(MouseButton::Left);
        editor.press(MouseButton::Left);
        editor.release(MouseButton::Left);
        editor.frames(2);
        assert_eq!(
            event_frames(&editor),
            [(10, "event".to_owned())],
            "a double click at {frame_ms} ms a frame adds an event"
        );
    }
}
