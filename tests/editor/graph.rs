//! The graph editor tab, driven like a user: Tab opens it, keys are box-selected, dragged in
//! time and value, scaled with S, added with Ctrl+click and deleted; Escape cancels a drag; one
//! undo restores the document's bytes; the drawn curve is where the sampled values say.

use bevy::prelude::*;
use inbetween::actions::EditorAction;
use inbetween::animation::{Channel, KeyRef, KeySelection, TrackSet, tracks_of};
use inbetween::document::ShapeIndex;
use inbetween::document_session::{document_text, open_document};
use inbetween::history::{Change, EditorCommand};
use inbetween::tools::Tool;
use inbetween::ui::Panels;
use inbetween::ui::graph::GraphLayout;
use inbetween::ui::graph_channels::{Component, sample};
use inbetween::ui::timeline::TimelineTab;
use inbetween_keyframes::{HandleKind, Key, RotationTrack, Side, Timing, Track};
use inbetween_shapes::ShapeId;

use crate::harness::Editor;

const BALL: ShapeId = ShapeId(3);

fn tracks(editor: &Editor, id: ShapeId) -> TrackSet {
    let world = editor.app.world();
    let entity = world.resource::<ShapeIndex>().get(id).expect("shape");
    tracks_of(world, entity)
}

fn layout(editor: &Editor) -> GraphLayout {
    editor.app.world().resource::<Panels>().graph.layout.clone()
}

fn selected(editor: &Editor) -> Vec<KeyRef> {
    let mut k = editor.app.world().resource::<KeySelection>().0.clone();
    k.sort();
    k
}

fn key_at(editor: &Editor, key: KeyRef, index: u8) -> Vec2 {
    let p = layout(editor)
        .key_pos(key, index)
        .unwrap_or_else(|| panic!("key {key:?}.{index} is drawn"));
    Vec2::new(p.x, p.y)
}

fn open_graph(editor: &mut Editor) {
    editor.tap(KeyCode::Tab);
    editor.frames(3);
    assert_eq!(
        editor.app.world().resource::<Panels>().timeline.tab,
        TimelineTab::Graph
    );
}

/// The bouncing ball example open, the ball selected and the graph tab open.
fn ball_in_graph() -> (Editor, String) {
    let mut editor = Editor::new();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/examples/bouncing_ball.inb.ron");
    open_document(editor.app.world_mut(), &path).expect("the example opens");
    editor.frames(5);
    let text = document_text(editor.app.world_mut());
    editor.use_tool(KeyCode::KeyV, Tool::Select);
    let ball = editor.screen_of(Vec2::new(0.0, 200.0));
    editor.click(ball);
    assert_eq!(editor.selection(), vec![BALL]);
    open_graph(&mut editor);
    (editor, text)
}

/// A rectangle with a rotation track keyed at `frames` (values 0, 0.1, 0.2, ...), selected, the
/// graph open.
fn rotating_rectangle(frames: &[u32]) -> (Editor, ShapeId) {
    let mut editor = Editor::new();
    let shape = editor.draw_rectangle(Vec2::new(-50.0, -25.0), Vec2::new(50.0, 25.0));
    let track = Track::from_keys(
        frames
            .iter()
            .enumerate()
            .map(|(i, f)| Key::new(*f, i as f32 * 0.1, Timing::Linear)),
    )
    .expect("keys");
    let after = TrackSet::default().with(RotationTrack(track));
    editor.execute(EditorCommand::SetTracks(vec![Change {
        id: shape.id,
        before: tracks(&editor, shape.id),
        after,
    }]));
    editor.use_tool(KeyCode::KeyV, Tool::Select);
    assert_eq!(
        editor.selection(),
        vec![shape.id],
        "the drawn shape is selected"
    );
    open_graph(&mut editor);
    (editor, shape.id)
}

const ROT: Component = Component {
    channel: Channel::Rotation,
    index: 0,
};

/// A box drag around the given dots (with a margin), starting off any key.
fn box_select(editor: &mut Editor, dots: &[Vec2]) {
    let min = dots.iter().copied().fold(Vec2::INFINITY, Vec2::min) - Vec2::splat(14.0);
    let max = dots.iter().copied().fold(Vec2::NEG_INFINITY, Vec2::max) + Vec2::splat(14.0);
    editor.drag(min, max);
}

#[test]
fn box_selected_keys_drag_in_whole_frames_and_one_undo_restores_the_bytes() {
    let (mut editor, text) = ball_in_graph();
    // The ball's height (position y) keys at 10, 12 and 14: the bottom of the bounce.
    let dots: Vec<Vec2> = [10, 12, 14]
        .iter()
        .map(|f| key_at(&editor, (BALL, Channel::Translation, *f), 1))
        .collect();
    box_select(&mut editor, &dots);
    let expected: Vec<KeyRef> = [10, 12, 14]
        .iter()
        .map(|f| (BALL, Channel::Translation, *f))
        .collect();
    assert_eq!(
        selected(&editor),
        expected,
        "the box picked those keys only"
    );

    // Drag the middle one 3 frames right (and a fraction, which snaps).
    let l = layout(&editor);
    let from = key_at(&editor, (BALL, Channel::Translation, 12), 1);
    let px = l.view.px_per_frame() as f32;
    editor.drag(from, from + Vec2::new(3.3 * px, 0.0));
    assert_eq!(
        tracks(&editor, BALL).frames(Channel::Translation),
        vec![0, 13, 15, 17, 24],
        "whole frames, order kept"
    );
    assert_eq!(
        tracks(&editor, BALL).frames(Channel::Scale),
        vec![0, 10, 12, 14, 20],
        "keys of other channels stay"
    );
    assert_eq!(
        selected(&editor),
        vec![
            (BALL, Channel::Translation, 13),
            (BALL, Channel::Translation, 15),
            (BALL, Channel::Translation, 17)
        ],
        "the moved keys stay selected, in the dope sheet too"
    );
    // The dope sheet shows the same frames.
    editor.tap(KeyCode::Tab);
    editor.frames(2);
    let world = editor.app.world();
    let entity = world.resource::<ShapeIndex>().get(BALL).expect("ball");
    let index = world.resource::<inbetween::ui::timeline_index::TimelineIndex>();
    assert_eq!(
        index.keys(entity).frames(Some(Channel::Translation)),
        &[0, 13, 15, 17, 24]
    );

    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    editor.frames(1);
    assert_eq!(
        document_text(editor.app.world_mut()),
        text,
        "one undo: every byte back"
    );
}

#[test]
fn s_scales_four_keys_by_two_about_the_playhead() {
    let (mut editor, id) = rotating_rectangle(&[10, 12, 14, 16]);
    editor.go_to(10);
    let dots: Vec<Vec2> = [10, 12, 14, 16]
        .iter()
        .map(|f| key_at(&editor, (id, Channel::Rotation, *f), 0))
        .collect();
    box_select(&mut editor, &dots);
    assert_eq!(selected(&editor).len(), 4);
    // Typed factor: S, 2, Enter with the pointer over the graph.
    editor.move_to(dots[1] + Vec2::new(0.0, 30.0));
    editor.tap(KeyCode::KeyS);
    editor.tap(KeyCode::Digit2);
    editor.tap(KeyCode::Enter);
    editor.frames(1);
    // 10 + (f - 10) * 2.
    assert_eq!(
        tracks(&editor, id).frames(Channel::Rotation),
        vec![10, 14, 18, 22]
    );
    assert_eq!(editor.selection(), vec![id], "Enter kept the selection");
    // F over the graph frames the selection; it does not pick the fill tool.
    editor.tap(KeyCode::KeyF);
    assert_eq!(
        editor.tool(),
        Tool::Select,
        "F over the graph is the graph's"
    );
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert_eq!(
        tracks(&editor, id).frames(Channel::Rotation),
        vec![10, 12, 14, 16]
    );
}

#[test]
fn s_scale_follows_the_pointer_and_a_click_applies_it() {
    let (mut editor, id) = rotating_rectangle(&[10, 12, 14, 16]);
    editor.go_to(10);
    let dots: Vec<Vec2> = [10, 12, 14, 16]
        .iter()
        .map(|f| key_at(&editor, (id, Channel::Rotation, *f), 0))
        .collect();
    box_select(&mut editor, &dots);
    let four: Vec<KeyRef> = [10, 12, 14, 16]
        .iter()
        .map(|f| (id, Channel::Rotation, *f))
        .collect();
    assert_eq!(selected(&editor), four);
    assert_eq!(editor.current_frame(), 10);
    // From the playhead's distance d to 2 d, then a click.
    let l = layout(&editor);
    let x10 = l.view.x_of(10.0);
    // Away from the keys, inside the plot.
    let y = (l.view.rect[1] + l.view.rect[3]) / 2.0 + 40.0;
    assert!(l.view.contains(x10, y));
    let d = 2.0 * l.view.px_per_frame() as f32;
    editor.move_to(Vec2::new(x10 + d, y));
    editor.tap(KeyCode::KeyS);
    assert!(
        editor.app.world().resource::<Panels>().graph.busy(),
        "S over the graph starts a scale"
    );
    editor.move_to(Vec2::new(x10 + 1.5 * d, y));
    editor.move_to(Vec2::new(x10 + 2.0 * d, y));
    // A preview applies in the frame after the one that drew it.
    editor.frames(1);
    assert_eq!(
        tracks(&editor, id).frames(Channel::Rotation),
        vec![10, 14, 18, 22],
        "the preview follows the pointer"
    );
    editor.press(MouseButton::Left);
    editor.release(MouseButton::Left);
    editor.frames(1);
    assert_eq!(
        tracks(&editor, id).frames(Channel::Rotation),
        vec![10, 14, 18, 22]
    );
}

#[test]
fn dragging_a_side_of_the_selection_box_scales_about_the_other_side() {
    let (mut editor, id) = rotating_rectangle(&[10, 12, 14, 16]);
    let dots: Vec<Vec2> = [10, 12, 14, 16]
        .iter()
        .map(|f| key_at(&editor, (id, Channel::Rotation, *f), 0))
        .collect();
    box_select(&mut editor, &dots);
    editor.frames(1);
    let l = layout(&editor);
    let (outer, _) = l.selection_box.expect("a box around four keys");
    // The right side, dragged to twice its distance from the first key's frame.
    let x10 = l.view.x_of(10.0);
    let from = Vec2::new(outer.max.x, outer.center().y);
    let to = Vec2::new(x10 + 2.0 * (from.x - x10), from.y);
    editor.drag(from, to);
    assert_eq!(
        tracks(&editor, id).frames(Channel::Rotation),
        vec![10, 14, 18, 22]
    );
    let set = tracks(&editor, id);
    assert_eq!(sample(&set, ROT, 22.0), Some(0.3), "values ride along");
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert_eq!(
        tracks(&editor, id).frames(Channel::Rotation),
        vec![10, 12, 14, 16],
        "one undo step"
    );
}

#[test]
fn dragging_a_key_up_changes_its_value_by_the_dragged_amount() {
    let (mut editor, id) = rotating_rectangle(&[0, 12, 24]);
    let before = sample(&tracks(&editor, id), ROT, 12.0).expect("a value");
    let from = key_at(&editor, (id, Channel::Rotation, 12), 0);
    editor.drag(from, from - Vec2::new(0.0, 40.0));
    let l = layout(&editor);
    // 40 pixels up in shown units (degrees for rotation), back to stored radians.
    let shown = 40.0 / l.view.px_per_value();
    let expected = before as f64 + l.map_of(id, ROT).real_delta(shown);
    let after = sample(&tracks(&editor, id), ROT, 12.0).expect("a value");
    assert!(
        (after as f64 - expected).abs() < 1e-4,
        "{after} != {expected} (was {before})"
    );
    assert_eq!(
        tracks(&editor, id).frames(Channel::Rotation),
        vec![0, 12, 24],
        "a vertical drag keeps the frame"
    );
    // The dot is drawn where the new value is.
    let moved = key_at(&editor, (id, Channel::Rotation, 12), 0);
    assert!((moved.y - (from.y - 40.0)).abs() < 1.0, "{moved} vs {from}");
}

#[test]
fn dragging_a_bezier_handle_up_bends_the_segment_and_one_undo_restores_the_bytes() {
    let (mut editor, id) = rotating_rectangle(&[0, 12, 24]);
    let first = (id, Channel::Rotation, 0);
    let next = (id, Channel::Rotation, 12);
    // Select the first key in the graph and leave it with Bezier, as the key menu's entry does.
    editor.click(key_at(&editor, first, 0));
    assert_eq!(selected(&editor), vec![first]);
    assert!(
        layout(&editor).handle_pos(first, 0, Side::Right).is_none(),
        "no handle on a linear segment"
    );
    editor
        .app
        .world_mut()
        .write_message(EditorAction::SetKeyTiming(Timing::Bezier));
    editor.frames(3);
    let set = tracks(&editor, id);
    let (v0, v12, mid) = (
        sample(&set, ROT, 0.0).expect("a value"),
        sample(&set, ROT, 12.0).expect("a value"),
        sample(&set, ROT, 4.0).expect("a value"),
    );
    let text = document_text(editor.app.world_mut());
    let l = layout(&editor);
    let handle = l
        .handle_pos(first, 0, Side::Right)
        .expect("the selected Bezier key's right handle is drawn");
    assert!(
        l.handle_pos(next, 0, Side::Left).is_none(),
        "only selected keys show handles"
    );
    let from = Vec2::new(handle.x, handle.y);
    // Nothing changed since the last frame: no curve is sampled again.
    editor.frames(1);
    assert_eq!(
        layout(&editor).resampled,
        0,
        "an idle frame keeps the curves"
    );
    // Press, move and check the live preview, then release.
    editor.move_to(from);
    editor.press(MouseButton::Left);
    for i in 1..=6 {
        editor.move_to(from - Vec2::new(0.0, 10.0 * i as f32));
    }
    assert!(
        layout(&editor).resampled >= 1,
        "the preview's curve is sampled again"
    );
    // Held still: the preview has caught up with the pointer.
    editor.frames(2);
    let live = sample(&tracks(&editor, id), ROT, 4.0).expect("a value");
    assert!(
        live > mid + 1e-4,
        "the preview bends the curve: {live} vs {mid}"
    );
    editor.release(MouseButton::Left);
    editor.frames(2);
    let set = tracks(&editor, id);
    let after = sample(&set, ROT, 4.0).expect("a value");
    assert!(after > mid + 1e-4, "{after} vs {mid}");
    assert!((after - live).abs() < 1e-6, "release keeps the preview");
    assert_eq!(sample(&set, ROT, 0.0), Some(v0), "the key's value stays");
    assert_eq!(
        sample(&set, ROT, 12.0),
        Some(v12),
        "the next key's value stays"
    );
    assert_eq!(set.frames(Channel::Rotation), vec![0, 12, 24]);
    // The handle end is drawn where it was dragged to.
    let moved = layout(&editor)
        .handle_pos(first, 0, Side::Right)
        .expect("still drawn");
    assert!(
        (moved.y - (from.y - 60.0)).abs() < 1.5,
        "{moved:?} vs {from}"
    );
    // One undo: every byte back.
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    editor.frames(2);
    assert_eq!(document_text(editor.app.world_mut()), text);
}

#[test]
fn ctrl_click_adds_a_key_on_the_curve_delete_removes_it_escape_cancels_a_drag() {
    let (mut editor, id) = rotating_rectangle(&[0, 10, 20]);
    let set = tracks(&editor, id);
    let at = sample(&set, ROT, 15.0).expect("a value");
    let l = layout(&editor);
    let map = l.map_of(id, ROT);
    let p = Vec2::new(l.view.x_of(15.0), l.view.y_of(map.show(f64::from(at))));
    editor.key_down(KeyCode::ControlLeft);
    editor.click(p);
    editor.key_up(KeyCode::ControlLeft);
    let set = tracks(&editor, id);
    assert_eq!(set.frames(Channel::Rotation), vec![0, 10, 15, 20]);
    assert_eq!(
        set.get::<inbetween_keyframes::RotationTrack>()
            .and_then(|r| r.get(15))
            .map(|k| k.value),
        Some(at)
    );
    assert_eq!(selected(&editor), vec![(id, Channel::Rotation, 15)]);

    editor.tap(KeyCode::Delete);
    assert_eq!(
        tracks(&editor, id).frames(Channel::Rotation),
        vec![0, 10, 20]
    );
    assert_eq!(
        editor.shapes().len(),
        1,
        "Delete took the key, not the shape"
    );

    // Escape mid-drag: the key goes back, nothing is recorded, the shape stays selected.
    editor.frames(1);
    let text = document_text(editor.app.world_mut());
    let from = key_at(&editor, (id, Channel::Rotation, 10), 0);
    let px = layout(&editor).view.px_per_frame() as f32;
    editor.move_to(from);
    editor.press(MouseButton::Left);
    for i in 1..=4 {
        editor.move_to(from + Vec2::new(i as f32 * px, -10.0 * i as f32));
    }
    editor.frames(1);
    assert_eq!(
        tracks(&editor, id).frames(Channel::Rotation),
        vec![0, 14, 20],
        "the drag previews live"
    );
    editor.tap(KeyCode::Escape);
    editor.move_to(from + Vec2::new(6.0 * px, 0.0));
    editor.release(MouseButton::Left);
    editor.frames(1);
    assert_eq!(document_text(editor.app.world_mut()), text, "restored");
    assert_eq!(editor.selection(), vec![id]);
    editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
    assert_eq!(
        tracks(&editor, id).frames(Channel::Rotation),
        vec![0, 10, 15, 20],
        "the cancelled drag left no history entry: undo undoes the delete"
    );
}

#[test]
fn a_single_key_and_huge_drags_stay_finite() {
    let (mut editor, id) = rotating_rectangle(&[5]);
    let l = layout(&editor);
    assert!(l.view.frame_span.is_finite() && l.view.value_span.is_finite());
    let from = key_at(&editor, (id, Channel::Rotation, 5), 0);
    assert!(from.x.is_finite() && from.y.is_finite());
    // Zoom values far in, then drag far: the value stays finite.
    editor.move_to(from);
    editor.key_down(KeyCode::ControlLeft);
    for _ in 0..10 {
        editor.wheel(-20.0);
    }
    editor.key_up(KeyCode::ControlLeft);
    editor.tap(KeyCode::Home);
    let from = key_at(&editor, (id, Channel::Rotation, 5), 0);
    editor.drag(from, from + Vec2::new(0.0, -5000.0));
    let v = sample(&tracks(&editor, id), ROT, 5.0).expect("a value");
    assert!(v.is_finite(), "{v}");
    // Home (with the pointer back over the graph) frames it again.
    editor.move_to(from);
    editor.tap(KeyCode::Home);
    let l = layout(&editor);
    let p = key_at(&editor, (id, Channel::Rotation, 5), 0);
    assert!(l.view.contains(p.x, p.y), "{p} in {:?}", l.view);
}

/// Rasterises egui's tessellated output (the triangles the renderer would draw, untextured:
/// text comes out as blocks) into an RGB image.
fn rasterise(jobs: &[bevy_egui::egui::ClippedPrimitive], w: usize, h: usize) -> Vec<[f32; 3]> {
    use bevy_egui::egui::epaint::{Primitive, WHITE_UV};
    let mut img = vec![[0.0f32; 3]; w * h];
    for job in jobs {
        let Primitive::Mesh(mesh) = &job.primitive else {
            continue;
        };
        let clip = job.clip_rect;
        for tri in mesh.indices.chunks_exact(3) {
            let v = [0, 1, 2].map(|i| mesh.vertices[tri[i] as usize]);
            if v.iter().any(|v| v.uv != WHITE_UV) {
                continue;
            }
            let (x0, x1) = (
                v.iter()
                    .map(|v| v.pos.x)
                    .fold(f32::INFINITY, f32::min)
                    .max(clip.min.x),
                v.iter()
                    .map(|v| v.pos.x)
                    .fold(f32::NEG_INFINITY, f32::max)
                    .min(clip.max.x),
            );
            let (y0, y1) = (
                v.iter()
                    .map(|v| v.pos.y)
                    .fold(f32::INFINITY, f32::min)
                    .max(clip.min.y),
                v.iter()
                    .map(|v| v.pos.y)
                    .fold(f32::NEG_INFINITY, f32::max)
                    .min(clip.max.y),
            );
            let area = (v[1].pos - v[0].pos).x * (v[2].pos - v[0].pos).y
                - (v[1].pos - v[0].pos).y * (v[2].pos - v[0].pos).x;
            if area.abs() < 1e-6 {
                continue;
            }
            for py in (y0.floor().max(0.0) as usize)..(y1.ceil().max(0.0) as usize).min(h) {
                for px in (x0.floor().max(0.0) as usize)..(x1.ceil().max(0.0) as usize).min(w) {
                    let p = bevy_egui::egui::pos2(px as f32 + 0.5, py as f32 + 0.5);
                    let edge = |a: bevy_egui::egui::Pos2, b: bevy_egui::egui::Pos2| {
                        ((b - a).x * (p - a).y - (b - a).y * (p - a).x) / area
                    };
                    let (w0, w1, w2) = (
                        edge(v[1].pos, v[2].pos),
                        edge(v[2].pos, v[0].pos),
                        edge(v[0].pos, v[1].pos),
                    );
                    if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                        continue;
                    }
                    // Premultiplied sRGB bytes blended "over", as egui's renderers do.
                    let c = |i: usize| {
                        (w0 * f32::from(v[0].color[i])
                            + w1 * f32::from(v[1].color[i])
                            + w2 * f32::from(v[2].color[i]))
                            / 255.0
                    };
                    let a = c(3);
                    let dst = &mut img[py * w + px];
                    for (i, d) in dst.iter_mut().enumerate() {
                        *d = c(i) + *d * (1.0 - a);
                    }
                }
            }
        }
    }
    img
}

#[test]
fn the_drawn_curve_is_where_the_sampled_values_say() {
    let (mut editor, id) = rotating_rectangle(&[0, 8, 20]);
    editor.frames(2);
    let world = editor.app.world_mut();
    let mut q = world.query::<&bevy_egui::EguiRenderOutput>();
    let jobs = q
        .iter(world)
        .map(|o| o.paint_jobs.clone())
        .max_by_key(|j| j.len())
        .expect("egui painted");
    assert!(!jobs.is_empty(), "egui produced triangles headless");
    let (w, h) = (1280usize, 800usize);
    let img = rasterise(&jobs, w, h);
    let l = layout(&editor);
    let set = tracks(&editor, id);
    let map = l.map_of(id, ROT);
    let [r, g, b] = inbetween::ui::graph_channels::colour(ROT).map(|c| f32::from(c) / 255.0);
    let near_curve = |x: usize, y: usize| {
        (y.saturating_sub(1)..=y + 1).any(|y| {
            let p = img[y * w + x];
            (p[0] - r).abs() < 0.2 && (p[1] - g).abs() < 0.2 && (p[2] - b).abs() < 0.2
        })
    };
    let mut checked = 0;
    for frame in [2.5f64, 5.0, 11.0, 14.5, 17.0] {
        let x = l.view.x_of(frame);
        let v = sample(&set, ROT, frame as f32).expect("a value");
        let y = l.view.y_of(map.show(f64::from(v)));
        let (xi, yi) = (x.floor() as usize, y.floor() as usize);
        assert!(l.view.contains(x, y), "frame {frame} is in view");
        assert!(
            near_curve(xi, yi),
            "curve pixel at frame {frame}: {:?}",
            img[yi * w + xi]
        );
        // Well above and below the curve there is no curve colour.
        assert!(
            !near_curve(xi, yi - 12),
            "no curve 12 px above at frame {frame}"
        );
        assert!(
            !near_curve(xi, yi + 12),
            "no curve 12 px below at frame {frame}"
        );
        checked += 1;
    }
    assert_eq!(checked, 5);
}

/// A point in the plot away from the keys, for the pointer to rest on.
fn plot_corner(editor: &Editor) -> Vec2 {
    let r = layout(editor).view.rect;
    Vec2::new(r[0] + 30.0, r[3] - 12.0)
}

/// Opens the V or T menu at the pointer and clicks its entry `label`.
fn menu_choice(editor: &mut Editor, key: KeyCode, label: &str) {
    editor.move_to(plot_corner(editor));
    editor.tap(key);
    editor.frames(2);
    let item = layout(editor)
        .menu_item(label)
        .unwrap_or_else(|| panic!("the menu offers {label}"));
    editor.click(Vec2::new(item.x, item.y));
    editor.frames(2);
    assert!(layout(editor).menu.is_none(), "a choice closes the menu");
}

#[test]
fn handles_are_picked_by_click_shift_click_and_box_v_sets_their_type_and_t_the_interpolation() {
    let (mut editor, id) = rotating_rectangle(&[0, 12, 24]);
    let text = document_text(editor.app.world_mut());
    let key = |f: u32| (id, Channel::Rotation, f);
    let kinds = |editor: &Editor| {
        tracks(editor, id)
            .graph_keys(Channel::Rotation, 0)
            .iter()
            .map(|k| (k.left.kind, k.right.kind))
            .collect::<Vec<_>>()
    };
    // With no key selected, V over the graph is still the select tool's key.
    editor.use_tool(KeyCode::KeyR, Tool::Rectangle);
    editor.move_to(plot_corner(&editor));
    editor.frames(1);
    editor.tap(KeyCode::KeyV);
    editor.frames(2);
    assert_eq!(editor.tool(), Tool::Select);
    assert!(layout(&editor).menu.is_none());
    // Every key, then T > Bezier: both segments become graph curves.
    let dots: Vec<Vec2> = [0, 12, 24].map(|f| key_at(&editor, key(f), 0)).to_vec();
    box_select(&mut editor, &dots);
    assert_eq!(selected(&editor), vec![key(0), key(12), key(24)]);
    menu_choice(&mut editor, KeyCode::KeyT, "Bezier (graph handles)");
    let set = tracks(&editor, id);
    let timings: Vec<Timing> = set
        .graph_keys(Channel::Rotation, 0)
        .iter()
        .map(|k| k.timing)
        .collect();
    assert_eq!(timings, vec![Timing::Bezier; 3]);
    assert_eq!(
        editor.tool(),
        Tool::Select,
        "T and V over the graph are the graph's"
    );

    // The middle key alone shows both its handles; a click picks one, Shift-click adds the other.
    editor.click(key_at(&editor, key(12), 0));
    editor.frames(1);
    let l = layout(&editor);
    let left = l
        .handle_pos(key(12), 0, Side::Left)
        .expect("left handle drawn");
    let right = l
        .handle_pos(key(12), 0, Side::Right)
        .expect("right handle drawn");
    let (left, right) = (Vec2::new(left.x, left.y), Vec2::new(right.x, right.y));
    editor.click(left);
    editor.frames(1);
    let l = layout(&editor);
    assert!(l.handle_picked(key(12), 0, Side::Left));
    assert!(!l.handle_picked(key(12), 0, Side::Right));
    assert_eq!(selected(&editor), vec![key(12)], "the key stays selected");
    editor.key_down(KeyCode::ShiftLeft);
    editor.click(right);
    editor.key_up(KeyCode::ShiftLeft);
    editor.frames(1);
    assert!(layout(&editor).handle_picked(key(12), 0, Side::Right));
    assert!(layout(&editor).handle_picked(key(12), 0, Side::Left));

    // V > Free sets the picked sides only.
    let before = kinds(&editor);
    menu_choice(&mut editor, KeyCode::KeyV, "Free");
    let after = kinds(&editor);
    assert_eq!(after[1], (HandleKind::Free, HandleKind::Free));
    assert_eq!(after[0], before[0], "other keys keep their handles");
    assert_eq!(after[2], before[2]);

    // Dragging one picked handle moves both by the same amount on screen (free handles do not
    // follow each other by themselves).
    editor.drag(left, left - Vec2::new(0.0, 30.0));
    editor.frames(2);
    let l = layout(&editor);
    let (nl, nr) = (
        l.handle_pos(key(12), 0, Side::Left).expect("drawn"),
        l.handle_pos(key(12), 0, Side::Right).expect("drawn"),
    );
    assert!((nl.y - (left.y - 30.0)).abs() < 1.5, "{nl:?} vs {left}");
    assert!((nr.y - (right.y - 30.0)).abs() < 1.5, "{nr:?} vs {right}");
    assert_eq!(kinds(&editor)[1], (HandleKind::Free, HandleKind::Free));

    // A box around one handle end picks just it (the key stays selected, so it stays drawn).
    let nr = Vec2::new(nr.x, nr.y);
    editor.drag(nr - Vec2::splat(5.0), nr + Vec2::splat(5.0));
    editor.frames(1);
    let l = layout(&editor);
    assert!(l.handle_picked(key(12), 0, Side::Right));
    assert!(!l.handle_picked(key(12), 0, Side::Left));
    assert_eq!(selected(&editor), vec![key(12)]);

    // Escape closes a menu without a change; undo takes every step back to the first bytes.
    let now = document_text(editor.app.world_mut());
    editor.move_to(plot_corner(&editor));
    editor.tap(KeyCode::KeyV);
    editor.frames(2);
    assert!(layout(&editor).menu.is_some());
    editor.tap(KeyCode::Escape);
    editor.frames(2);
    assert!(layout(&editor).menu.is_none());
    assert_eq!(document_text(editor.app.world_mut()), now);
    // A click on empty plot space outside an open menu closes it and does nothing else (it would
    // otherwise clear the key selection).
    // (The menu opens at the pointer, bottom left; the curve rises to the right, so the bottom
    // right is empty.)
    editor.tap(KeyCode::KeyV);
    editor.frames(2);
    assert!(layout(&editor).menu.is_some());
    let r = layout(&editor).view.rect;
    let empty = Vec2::new(r[2] - 20.0, r[3] - 12.0);
    editor.click(empty);
    editor.frames(2);
    assert!(layout(&editor).menu.is_none(), "the click closed the menu");
    assert_eq!(selected(&editor), vec![key(12)], "and left the selection");
    editor.click(empty);
    editor.frames(2);
    assert!(
        selected(&editor).is_empty(),
        "with no menu open the same click deselects"
    );
    assert_eq!(document_text(editor.app.world_mut()), now);
    for _ in 0..3 {
        editor.chord(KeyCode::ControlLeft, KeyCode::KeyZ);
        editor.frames(1);
    }
    editor.frames(1);
    assert_eq!(document_text(editor.app.world_mut()), text);
}

/// A modal S scale and a handle drag, each abandoned halfway (Escape, then the window losing
/// focus), leave the document's bytes and the history as they were.
#[test]
fn a_scale_or_a_handle_drag_cancelled_halfway_changes_nothing() {
    let history = |editor: &Editor| {
        editor
            .app
            .world()
            .resource::<inbetween::history::History>()
            .len()
    };
    let (mut editor, id) = rotating_rectangle(&[10, 12, 14, 16]);
    editor.go_to(10);
    let dots: Vec<Vec2> = [10, 12, 14, 16]
        .iter()
        .map(|f| key_at(&editor, (id, Channel::Rotation, *f), 0))
        .collect();
    box_select(&mut editor, &dots);
    editor.frames(1);
    let text = document_text(editor.app.world_mut());
    let entries = history(&editor);
    let l = layout(&editor);
    let x10 = l.view.x_of(10.0);
    let y = (l.view.rect[1] + l.view.rect[3]) / 2.0 + 40.0;
    let d = 2.0 * l.view.px_per_frame() as f32;
    editor.move_to(Vec2::new(x10 + d, y));
    editor.tap(KeyCode::KeyS);
    editor.move_to(Vec2::new(x10 + 2.0 * d, y));
    editor.frames(1);
    assert_ne!(
        document_text(editor.app.world_mut()),
        text,
        "the scale previews"
    );
    editor.tap(KeyCode::Escape);
    editor.frames(2);
    assert!(
        document_text(editor.app.world_mut()) == text,
        "Escape: the keys are back"
    );
    assert_eq!(history(&editor), entries);

    // A Bezier handle of the first key, dragged halfway, then the window loses focus.
    let first = (id, Channel::Rotation, 10);
    editor.click(key_at(&editor, first, 0));
    editor
        .app
        .world_mut()
        .write_message(EditorAction::SetKeyTiming(Timing::Bezier));
    editor.frames(3);
    let text = document_text(editor.app.world_mut());
    let entries = history(&editor);
    let handle = layout(&editor)
        .handle_pos(first, 0, Side::Right)
        .expect("the selected Bezier key's handle");
    let from = Vec2::new(handle.x, handle.y);
    editor.move_to(from);
    editor.press(MouseButton::Left);
    for i in 1..=4 {
        editor.move_to(from - Vec2::new(0.0, 10.0 * i as f32));
    }
    editor.frames(2);
    assert_ne!(
        document_text(editor.app.world_mut()),
        text,
        "the handle previews"
    );
    let window = editor.window();
    editor.send(bevy::window::WindowFocused {
        window,
        focused: false,
    });
    editor.frames(1);
    editor.move_to(from - Vec2::new(0.0, 60.0));
    editor.release(MouseButton::Left);
    editor.frames(2);
    assert!(
        document_text(editor.app.world_mut()) == text,
        "focus lost: the handle is back"
    );
    assert_eq!(history(&editor), entries);
}
