//! The opacity channel, added to the registry in one file: it reads, writes and validates in
//! the file (NaN refused with its line and column), plays in a game and in the editor, and shows
//! in the dope sheet, the graph, bake, onion skins, export and the inspector, with no code of
//! its own anywhere but its file.

use bevy::prelude::*;
use bevy_egui::egui;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use inbetween::actions::EditorAction;
use inbetween::animation::{KeySelection, TrackSet, channel_label, tracks_of};
use inbetween::document::ShapeIndex;
use inbetween::history::EditorCommand;
use inbetween::ui::UiIntent;
use inbetween::ui::graph_channels::{self, Component};
use inbetween::ui::keyed_values::KeyedValuesSection;
use inbetween::ui::timeline_index::RowKeys;
use inbetween_keyframes::{ChannelSpec, KeyframeClock, OpacitySpec, OpacityTrack, Timing};
use inbetween_scene::schema::*;
use inbetween_scene::{ProblemKind, check_file, parse, to_ron_string};
use inbetween_shapes::{Opacity, ShapeId, ShapeMaterial};

use crate::harness::{Editor, fresh_dir};

const OPACITY: Channel = OpacitySpec::CHANNEL;

/// One quad fading from opaque at frame 0 to 0.2 at frame 10 (linear), 24 frames long.
fn fading() -> SceneFile {
    let mut doc = SceneFile {
        frames: 24,
        shapes: vec![ShapeRecord {
            id: 1,
            name: "Card".into(),
            geometry: Geometry::Quad {
                vertices: [[-40.0, -30.0], [40.0, -30.0], [40.0, 30.0], [-40.0, 30.0]],
            },
            fill: [0.9, 0.3, 0.2, 0.8],
            ..ShapeRecord::default()
        }],
        ..SceneFile::default()
    };
    doc.tracks.push(TrackRecord::keyed(
        OPACITY,
        1,
        KeyList::Scalar(vec![Key::linear(0, 1.0), Key::linear(10, 0.2)]),
    ));
    doc
}

#[test]
fn opacity_reads_writes_and_refuses_nan_with_its_line_and_column() {
    let doc = fading();
    let text = to_ron_string(&doc);
    assert!(text.contains("Opacity("), "written by its name: {text}");
    let read = parse(&text).expect("reads");
    assert_eq!(read, doc);
    assert_eq!(to_ron_string(&read), text, "saved again, the same bytes");

    // NaN in a key: refused, naming the track and key, at the key's line and column.
    let bad = text.replacen("(10, 0.2)", "(10, NaN)", 1);
    assert_ne!(bad, text, "the key is written as expected: {text}");
    let err = parse(&bad).expect_err("NaN is refused");
    let problem = err
        .problems()
        .iter()
        .find(|p| matches!(p.kind, ProblemKind::NotFinite { .. }))
        .cloned()
        .expect("a not-finite problem");
    assert_eq!(
        problem.to_string(),
        "track 0 (Opacity of shape 1) key 1: value is not finite (NaN)"
    );
    let line = 1 + bad[..bad.find("(10, NaN)").expect("key")]
        .matches('\n')
        .count();
    let column = 1 + bad
        .lines()
        .nth(line - 1)
        .and_then(|l| l.find("(10, NaN)"))
        .expect("column");
    assert_eq!(problem.at, Some((line, column)));
    let dir = fresh_dir("opacity_check");
    let path = dir.join("bad.inb.ron");
    std::fs::write(&path, &bad).expect("write");
    let report = check_file(&path);
    assert_eq!(
        report,
        vec![format!(
            "{}:{line}:{column}: track 0 (Opacity of shape 1) key 1: value is not finite (NaN)",
            path.display()
        )]
    );
    // Out of its range: refused too.
    let over = text.replacen("(10, 0.2)", "(10, 1.5)", 1);
    let message = parse(&over).expect_err("1.5 is refused").to_string();
    assert!(message.contains("must be in 0..=1"), "{message}");
}

/// The opacity a shape shows at `frame` in `app`, and the alpha it is drawn with: its
/// material's (the editor's canvas, a mesh a shape), or its vertices' in its root's batch (a
/// game's scene root draws batched; the card is the batch's one part).
fn shown(app: &mut App, frame: u32) -> (f32, f32) {
    {
        let mut clock = app.world_mut().resource_mut::<KeyframeClock>();
        clock.pause();
        clock.seek_frame(frame);
        clock.request_resample();
    }
    app.update();
    let world = app.world_mut();
    let mut q = world.query::<(&ShapeId, &Opacity, Option<&MeshMaterial2d<ShapeMaterial>>)>();
    let (opacity, material) = q
        .iter(world)
        .find(|(id, ..)| id.0 == 1)
        .map(|(_, o, m)| (o.0, m.map(|m| m.0.clone())))
        .expect("the card has an opacity");
    let alpha = match material {
        Some(handle) => world
            .resource::<Assets<ShapeMaterial>>()
            .get(&handle)
            .map(|m| m.color.alpha)
            .expect("its material"),
        None => {
            let mut batches = world.query::<(&inbetween_shapes::BatchMesh, &Mesh2d)>();
            let (_, mesh) = batches
                .single(world)
                .expect("drawn batched when it has no material of its own");
            let mesh = world.resource::<Assets<Mesh>>().get(&mesh.0).expect("mesh");
            let Some(bevy::mesh::VertexAttributeValues::Float32x4(colors)) =
                mesh.attribute(Mesh::ATTRIBUTE_COLOR)
            else {
                panic!("the batch's colours");
            };
            assert!(
                colors.windows(2).all(|w| w[0] == w[1]),
                "one part, one tint"
            );
            colors[0][3]
        }
    };
    (opacity, alpha)
}

#[test]
fn the_game_and_the_editor_draw_the_opacity_keys() {
    let doc = fading();
    let mut game = crate::equals_game::game(&doc);
    crate::equals_game::hand_clock(&mut game);
    game.update();
    game.update();
    let dir = fresh_dir("opacity_play");
    let path = dir.join("fade.inb.ron");
    std::fs::write(&path, to_ron_string(&doc)).expect("write");
    let mut editor = Editor::new();
    inbetween::document_session::open_document(editor.app.world_mut(), &path).expect("opens");
    editor.frames(2);
    for (frame, opacity) in [(0, 1.0), (5, 0.6), (10, 0.2), (20, 0.2)] {
        for (who, app) in [("game", &mut game), ("editor", &mut editor.app)] {
            let (o, alpha) = shown(app, frame);
            assert!((o - opacity).abs() < 1e-5, "{who} frame {frame}: {o}");
            assert!(
                (alpha - 0.8 * opacity).abs() < 1e-5,
                "{who} frame {frame}: drawn alpha {alpha}"
            );
        }
    }
    // Taking the track off shows the shape opaque again (its fill's own alpha).
    let id = ShapeId(1);
    let entity = editor
        .app
        .world()
        .resource::<ShapeIndex>()
        .get(id)
        .expect("card");
    let before = tracks_of(editor.app.world(), entity);
    let mut after = before.clone();
    after.remove(OPACITY);
    editor.execute(EditorCommand::SetTracks(vec![inbetween::history::Change {
        id,
        before,
        after,
    }]));
    let world = editor.app.world_mut();
    assert!(world.get::<Opacity>(entity).is_none(), "no opacity left");
}

#[test]
fn the_dope_sheet_graph_bake_onion_skins_and_export_see_opacity() {
    let doc = fading();
    let dir = fresh_dir("opacity_panels");
    let path = dir.join("fade.inb.ron");
    std::fs::write(&path, to_ron_string(&doc)).expect("write");
    let mut editor = Editor::new();
    inbetween::document_session::open_document(editor.app.world_mut(), &path).expect("opens");
    editor.frames(2);
    let id = ShapeId(1);
    let entity = editor
        .app
        .world()
        .resource::<ShapeIndex>()
        .get(id)
        .expect("card");
    let tracks = tracks_of(editor.app.world(), entity);

    // Dope sheet: a row labelled as the channel registers it, with its keys.
    assert_eq!(channel_label(OPACITY), "Opacity");
    assert_eq!(RowKeys::of(&tracks).frames(Some(OPACITY)), &[0, 10]);

    // Graph: one curve, labelled and coloured from the registry, sampled as it plays.
    let c = Component {
        channel: OPACITY,
        index: 0,
    };
    assert!(graph_channels::components_of(&tracks).contains(&c));
    assert_eq!(graph_channels::label(c), "Opacity");
    assert_eq!(graph_channels::colour(c), OpacitySpec::COLOURS[0]);
    let mid = graph_channels::sample(&tracks, c, 5.0).expect("sampled");
    assert!((mid - 0.6).abs() < 1e-5, "{mid}");

    // Bake on twos: stepped keys every second frame holding the fade.
    editor.app.world_mut().resource_mut::<KeySelection>().0 =
        vec![(id, OPACITY, 0), (id, OPACITY, 10)];
    editor
        .app
        .world_mut()
        .write_message(EditorAction::BakeKeys(2));
    editor.frames(2);
    let baked = tracks_of(editor.app.world(), entity);
    assert_eq!(baked.frames(OPACITY), vec![0, 2, 4, 6, 8, 10]);
    assert_eq!(baked.timing(OPACITY, 4), Some(Timing::Step));
    let held = baked.sample_component(OPACITY, 0, 5.0).expect("held");
    assert!(
        (held - 0.68).abs() < 1e-5,
        "frame 5 holds frame 4's value: {held}"
    );

    // Onion skins and export sample the document as a game plays it: the drawn alpha is the
    // fill's times the opacity.
    let file = inbetween_scene::parse(&to_ron_string(&doc)).expect("doc");
    let mut frames = inbetween::export::frames::DocumentFrames::new(&file, Color::WHITE, false)
        .expect("a sampler");
    let ghost = frames.sample(5.0);
    assert!(
        (ghost[0].fill[3] - 0.8 * 0.6).abs() < 1e-5,
        "{:?}",
        ghost[0].fill
    );
    let scene = frames.scene_at(10.0);
    assert!(
        (scene.shapes[0].fill[3] - 0.8 * 0.2).abs() < 1e-5,
        "{:?}",
        scene.shapes[0].fill
    );
}

type State = (KeyedValuesSection, TrackSet, Vec<UiIntent>);

fn section() -> Harness<'static, State> {
    let tracks = TrackSet::default().with(OpacityTrack(
        inbetween_keyframes::Track::from_keys([
            inbetween_keyframes::Key::linear(0, 1.0f32),
            inbetween_keyframes::Key::linear(10, 0.2),
        ])
        .expect("keys"),
    ));
    Harness::builder()
        .with_size(egui::vec2(300.0, 200.0))
        .build_ui_state(
            |ui, state: &mut State| {
                let intents = state.0.ui(ui, Some((ShapeId(1), &state.1)), 5);
                state.2.extend(intents);
            },
            (KeyedValuesSection::default(), tracks, Vec::new()),
        )
}

/// The inspector's Keyed values section shows opacity at the playhead; its key button keys it
/// there, and a drag on its value cancelled halfway puts the tracks back.
#[test]
fn the_inspector_keys_opacity_and_a_cancelled_drag_restores_it() {
    let mut harness = section();
    harness.run();
    let value = harness
        .get_all_by_role(egui::accesskit::Role::SpinButton)
        .next()
        .expect("the opacity field");
    assert_eq!(
        value.value().as_deref(),
        Some("0.60"),
        "the value at frame 5"
    );
    harness.get_by_label("Key").click();
    harness.run();
    let recorded: Vec<_> = harness
        .state()
        .2
        .iter()
        .filter_map(|i| match i {
            UiIntent::Submit(s) if !s.preview => Some(s.command.clone()),
            _ => None,
        })
        .collect();
    let [EditorCommand::SetTracks(c)] = recorded.as_slice() else {
        panic!("one SetTracks: {recorded:?}")
    };
    assert_eq!(
        c[0].after.frames(OPACITY),
        vec![0, 5, 10],
        "keyed at the playhead"
    );

    let mut harness = section();
    harness.run();
    let at = harness
        .get_all_by_role(egui::accesskit::Role::SpinButton)
        .next()
        .expect("the opacity field")
        .rect()
        .center();
    let before = harness.state().1.clone();
    let restore = crate::harness::widget_drag_cancelled_halfway(
        &mut harness,
        at,
        |s| &mut s.2,
        |s, r| s.0.cancel(r),
    );
    let EditorCommand::SetTracks(c) = &restore.command else {
        panic!("{:?}", restore.command)
    };
    assert_eq!(c[0].after, before, "the restore puts the tracks back");
}
