//! The editor shows what a game plays: every bundled example and a set of generated documents
//! (hierarchies, revolute and prismatic joints, IK chains with keyframed targets, every registered channel,
//! path kind and timing mode) are stepped through one loop and its wrap in a headless editor
//! (opened through its own document code) and in a headless game (`InbetweenPlugins` and an
//! `InbetweenSceneRoot`), and every shape's world transform, geometry and fill are compared at
//! every frame. Scrubbing the editor to each frame afterwards must give the same world again.

use std::collections::BTreeMap;
use std::path::Path;

use bevy::prelude::*;
use bevy::render::RenderPlugin;
use bevy::render::settings::WgpuSettings;
use bevy::window::ExitCondition;
use bevy::winit::WinitPlugin;
use inbetween_keyframes::{KeyframeClock, KeyframeSettings};
use inbetween_scene::PartImages;
use inbetween_scene::prelude::*;
use inbetween_scene::schema::*;
use inbetween_shapes::{Fill, Opacity, Shape, ShapeId, ShownImage};

use crate::harness::{Editor, fresh_dir};

/// What one frame looks like: per shape id, its world matrix (its z the draw order), geometry,
/// fill, and the image it shows (an image part's path, or none).
type Frame = BTreeMap<u64, (Mat4, Shape, [f32; 4], Option<String>)>;

fn snapshot(world: &mut World) -> Frame {
    let mut q = world.query::<(
        &ShapeId,
        &GlobalTransform,
        &Shape,
        &Fill,
        Option<&Opacity>,
        Option<&PartImages>,
        Option<&ShownImage>,
    )>();
    q.iter(world)
        .map(|(id, g, s, f, o, images, shown)| {
            // The colour drawn: the fill with its alpha times the opacity.
            let drawn = Opacity::apply(o, f.0).to_srgba().to_f32_array();
            let image = images.and_then(|i| i.shown(shown)).map(|i| {
                // The editor holds absolute paths; compare the file names.
                i.path.rsplit('/').next().unwrap_or_default().to_string()
            });
            (id.0, (g.to_matrix(), s.clone(), drawn, image))
        })
        .collect()
}

fn frames_differ(a: &Frame, b: &Frame, eps: f32) -> Option<String> {
    if a.len() != b.len() {
        return Some(format!("{} shapes vs {}", a.len(), b.len()));
    }
    for ((ia, (ma, sa, fa, ima)), (ib, (mb, sb, fb, imb))) in a.iter().zip(b) {
        if ima != imb {
            return Some(format!("shape {ia}: image {ima:?} vs {imb:?}"));
        }
        if ia != ib {
            return Some(format!("shape {ia} vs {ib}"));
        }
        if !ma.abs_diff_eq(*mb, eps * ma.w_axis.abs().max_element().max(1.0)) {
            return Some(format!("shape {ia}: world {ma:?} vs {mb:?}"));
        }
        let geometry_equal = match (sa, sb) {
            (Shape::Quad { vertices: va }, Shape::Quad { vertices: vb }) => {
                va.iter().zip(vb).all(|(p, q)| p.abs_diff_eq(*q, eps))
            }
            _ => sa == sb,
        };
        if !geometry_equal {
            return Some(format!("shape {ia}: geometry {sa:?} vs {sb:?}"));
        }
        if fa.iter().zip(fb).any(|(x, y)| (x - y).abs() > eps) {
            return Some(format!("shape {ia}: fill {fa:?} vs {fb:?}"));
        }
    }
    None
}

/// A headless game: Bevy's default plugins with no window system and no GPU, plus
/// `InbetweenPlugins`, playing `doc` under a scene root.
pub(crate) fn game(doc: &SceneFile) -> App {
    game_with(doc, ())
}

/// [`game`] with `extra` on the scene root (a clip player).
pub(crate) fn game_with(doc: &SceneFile, extra: impl Bundle) -> App {
    let mut app = App::new();
    app.add_plugins(
        DefaultPlugins
            .set(RenderPlugin {
                render_creation: WgpuSettings {
                    backends: None,
                    ..default()
                }
                .into(),
                ..default()
            })
            .set(WindowPlugin {
                primary_window: None,
                exit_condition: ExitCondition::DontExit,
                ..default()
            })
            .disable::<WinitPlugin>()
            .disable::<bevy::log::LogPlugin>(),
    )
    .add_plugins(InbetweenPlugins);
    app.finish();
    app.cleanup();
    let handle = app
        .world_mut()
        .resource_mut::<Assets<InbetweenScene>>()
        .add(InbetweenScene::new(doc.clone()));
    app.world_mut().spawn((InbetweenSceneRoot(handle), extra));
    app
}

/// Drives a clock by hand, one frame per update, the same way in both apps.
pub(crate) fn hand_clock(app: &mut App) {
    app.world_mut()
        .resource_mut::<KeyframeSettings>()
        .auto_advance = false;
}

fn step(app: &mut App) {
    {
        let mut clock = app.world_mut().resource_mut::<KeyframeClock>();
        clock.play();
        let dt = 1.0 / clock.fps() as f64;
        clock.advance(dt);
    }
    app.update();
}

fn clock_frame(app: &App) -> u32 {
    app.world().resource::<KeyframeClock>().frame()
}

/// Plays `doc` in both apps over one loop and the wrap, comparing every frame; then scrubs the
/// editor to every frame and compares with what playing showed. Returns the frames compared.
fn check_document(doc: &SceneFile, path: &Path) -> usize {
    std::fs::write(path, to_ron_string(doc)).expect("write the document");
    let mut editor = Editor::new();
    inbetween::document_session::open_document(editor.app.world_mut(), path)
        .expect("the editor opens the document");
    let mut game = game(doc);
    hand_clock(&mut editor.app);
    hand_clock(&mut game);
    // Let the game spawn its root and both settle on frame 0.
    for app in [&mut editor.app, &mut game] {
        app.update();
        app.world_mut()
            .resource_mut::<KeyframeClock>()
            .seek_frame(0);
        app.world_mut()
            .resource_mut::<KeyframeClock>()
            .request_resample();
        app.update();
    }
    let frames = doc.frames.max(1);
    let mut played: Vec<Frame> = Vec::new();
    let mut compared = 0;
    // Frame 0, every frame of the loop, and the wrap back to 0 and 1.
    for i in 0..=frames + 1 {
        if i > 0 {
            step(&mut editor.app);
            step(&mut game);
        }
        let expected_frame = i % frames;
        assert_eq!(
            (clock_frame(&editor.app), clock_frame(&game)),
            (expected_frame, expected_frame),
            "step {i} of a {frames}-frame document: both clocks show frames 0..={}",
            frames - 1
        );
        let (a, b) = (snapshot(editor.app.world_mut()), snapshot(game.world_mut()));
        assert_eq!(a.len(), doc.shapes.len(), "every shape is in the editor");
        if let Some(why) = frames_differ(&a, &b, 1e-4) {
            panic!("frame {expected_frame}: the editor and the game differ: {why}");
        }
        if (i as usize) < frames as usize {
            played.push(a);
        }
        compared += 1;
    }
    // Scrubbing to a frame, in a scrambled order, shows what playing to it showed.
    let mut order: Vec<u32> = (0..frames).collect();
    order.reverse();
    order.rotate_left((frames / 3) as usize);
    for f in order {
        {
            let mut clock = editor.app.world_mut().resource_mut::<KeyframeClock>();
            clock.pause();
            clock.seek_frame(f);
        }
        editor.app.update();
        let now = snapshot(editor.app.world_mut());
        if let Some(why) = frames_differ(&now, &played[f as usize], 1e-4) {
            panic!("frame {f}: scrubbing shows another world than playing: {why}");
        }
    }
    compared
}

#[test]
fn the_editor_plays_every_bundled_example_as_a_game_does() {
    let dir = fresh_dir("equals-game");
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/examples");
    let mut checked = 0;
    let mut paths: Vec<std::path::PathBuf> = std::fs::read_dir(&examples)
        .expect("examples folder")
        .map(|e| e.expect("entry").path())
        .collect();
    // The cut-out character has a folder of its own, with its art.
    paths.push(examples.join("cutout/pip.inb.ron"));
    for path in paths {
        let Some(name) = path.file_name().and_then(|n| n.to_str()) else {
            continue;
        };
        if !name.ends_with(".inb.ron") {
            continue;
        }
        let doc = inbetween_scene::read_file(&path).expect("a bundled example is valid");
        let frames = check_document(&doc, &dir.join(name));
        assert_eq!(frames, doc.frames as usize + 2, "{name}");
        checked += 1;
    }
    assert!(checked >= 4, "found {checked} bundled examples");
}

/// Every clip of the bundled cut-out character, shown in the editor (the clip bar's edit) and
/// played in a game by a `ClipPlayer` on the scene root, agrees at every frame of a loop and
/// its wrap.
#[test]
fn the_editor_shows_every_clip_as_a_games_clip_player_plays_it() {
    use inbetween_keyframes::player::ClipPlayer;
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/examples/cutout/pip.inb.ron");
    let doc = inbetween_scene::read_file(&path).expect("the bundled character is valid");
    let clips: Vec<(String, u32)> = doc
        .clip_views()
        .iter()
        .map(|c| (c.name.to_owned(), c.frames))
        .collect();
    assert!(clips.len() >= 3, "walk, idle and wave");
    for (index, (name, frames)) in clips.into_iter().enumerate() {
        let mut editor = Editor::new();
        inbetween::document_session::open_document(editor.app.world_mut(), &path)
            .expect("the editor opens it");
        editor
            .app
            .world_mut()
            .write_message(inbetween::actions::EditorAction::Clip(
                inbetween::clip_list::ClipEdit::Show(index),
            ));
        editor.frames(2);
        hand_clock(&mut editor.app);
        {
            let mut clock = editor.app.world_mut().resource_mut::<KeyframeClock>();
            clock.seek_frame(0);
            clock.request_resample();
        }
        editor.app.update();
        // The game: the global clock stays on frame 0; the player plays the clip in real time,
        // one frame of the document a game frame.
        let mut game = game_with(&doc, ClipPlayer::playing(name.clone()));
        hand_clock(&mut game);
        game.insert_resource(bevy::time::TimeUpdateStrategy::ManualDuration(
            std::time::Duration::from_secs_f64(1.0 / f64::from(doc.fps)),
        ));
        for _ in 0..10 {
            game.update();
            let mut q = game.world_mut().query::<&ClipPlayer>();
            if q.iter(game.world())
                .any(|p| p.current(0) == Some(name.as_str()))
            {
                break;
            }
        }
        for i in 0..=frames + 1 {
            if i > 0 {
                step(&mut editor.app);
                game.update();
            }
            let (a, b) = (snapshot(editor.app.world_mut()), snapshot(game.world_mut()));
            if let Some(why) = frames_differ(&a, &b, 1e-4) {
                panic!(
                    "clip {name}, frame {}: the editor and the game differ: {why}",
                    i % frames
                );
            }
        }
    }
}

/// A small deterministic generator (xorshift64*), so a failure names a seed that reproduces.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * ((self.next() >> 40) as f32 / (1u64 << 24) as f32)
    }
    fn below(&mut self, n: u32) -> u32 {
        (self.next() % n as u64) as u32
    }
}

fn timing(rng: &mut Rng) -> Timing {
    match rng.below(6) {
        0 => Timing::Step,
        1 => Timing::Linear,
        2 => Timing::SineBlend,
        3 => Timing::Cubic,
        4 => Timing::Ease(bevy::math::curve::EaseFunction::QuadraticInOut),
        _ => Timing::CubicBezier(CubicBezierTiming {
            x1: 0.42,
            y1: 0.0,
            x2: 0.58,
            y2: 1.0,
        }),
    }
}

fn key_frames(rng: &mut Rng, frames: u32) -> Vec<u32> {
    let n = 2 + rng.below(3);
    let mut out: Vec<u32> = (0..n).map(|_| rng.below(frames)).collect();
    out.push(0);
    out.sort_unstable();
    out.dedup();
    if out.len() < 2 {
        out.push(frames - 1);
    }
    out
}

fn shape(id: u64, parent: Option<u64>, joint: Option<JointRecord>, t: [f32; 2]) -> ShapeRecord {
    ShapeRecord {
        id,
        name: format!("shape {id}"),
        parent,
        joint,
        transform: TransformRecord {
            translation: t,
            z: id as f32,
            rotation: 0.0,
            scale: [1.0, 1.0],
        },
        geometry: Geometry::Quad {
            vertices: [[0.0, -8.0], [60.0, -8.0], [60.0, 8.0], [0.0, 8.0]],
        },
        fill: [0.2, 0.5, 0.8, 1.0],
        images: Vec::new(),
    }
}

/// A document with a jointed arm reaching for a keyframed target, and a free shape animated on
/// every channel with the path kind and timing mode picked by `seed`.
fn generated(seed: u64) -> SceneFile {
    let mut rng = Rng(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
    let frames = 12 + rng.below(30);
    let mut doc = SceneFile {
        fps: [12, 24, 30][rng.below(3) as usize],
        frames,
        ..SceneFile::default()
    };
    // The arm: a top-level root and 2 to 4 links, revolute (some limited) or prismatic.
    let links = 2 + rng.below(3) as u64;
    doc.shapes.push(shape(1, None, None, [-200.0, 0.0]));
    for i in 2..=links + 1 {
        let joint = match rng.below(4) {
            0 => JointRecord::Revolute {
                limits: Some([-1.5, 1.5]),
            },
            1 if i > 2 => JointRecord::Prismatic {
                axis: [1.0, 0.0],
                limits: [20.0, 90.0],
            },
            _ => JointRecord::Revolute { limits: None },
        };
        let offset = if i == 2 { [0.0, 0.0] } else { [60.0, 0.0] };
        doc.shapes.push(shape(i, Some(i - 1), Some(joint), offset));
    }
    let effector = links + 1;
    // The target, keyframed.
    let target = links + 2;
    doc.shapes.push(shape(target, None, None, [0.0, 60.0]));
    doc.tracks.push(TrackRecord::Translation {
        shape: target,
        path: PathKind::Linear,
        timing: TimingMode::ByKeyTimes,
        keys: key_frames(&mut rng, frames)
            .into_iter()
            .map(|f| {
                let p = [rng.range(-150.0, 50.0), rng.range(-150.0, 150.0)];
                Key::new(f, p, timing(&mut rng))
            })
            .collect(),
        handles: Vec::new(),
        continuity: vec![],
    });
    doc.ik.push(IkRecord {
        root: 1,
        effector,
        target,
        solver: [
            SolverRecord::Fabrik,
            SolverRecord::JacobianTranspose,
            SolverRecord::DampedLeastSquares,
        ][rng.below(3) as usize],
        tolerance: 1e-2,
        max_iterations: 30,
        pinned_root: rng.below(2) == 0,
    });
    // A free shape on every channel, with a child that follows it.
    let free = target + 1;
    doc.shapes.push(shape(free, None, None, [100.0, -100.0]));
    doc.shapes.push(shape(
        free + 1,
        Some(free),
        Some(JointRecord::Revolute { limits: None }),
        [60.0, 0.0],
    ));
    let path = match rng.below(7) {
        0 => PathKind::Linear,
        1 => PathKind::Bezier,
        2 => PathKind::Hermite,
        3 => PathKind::Cardinal { tension: 0.3 },
        4 => PathKind::CatmullRom(CatmullRomParam::Uniform),
        5 => PathKind::CatmullRom(CatmullRomParam::Centripetal),
        _ => PathKind::CatmullRom(CatmullRomParam::Chordal),
    };
    let timing_mode = match rng.below(3) {
        0 => TimingMode::ByKeyTimes,
        1 => TimingMode::ConstantSpeed,
        _ => TimingMode::SpeedGraph(vec![
            SpeedKey {
                time: 0.0,
                speed: 2.0,
            },
            SpeedKey {
                time: frames as f32 / 2.0,
                speed: 12.0,
            },
            SpeedKey {
                time: frames as f32,
                speed: 4.0,
            },
        ]),
    };
    let kf = key_frames(&mut rng, frames);
    let handles = kf
        .iter()
        .map(|_| {
            [
                [rng.range(-40.0, 40.0), rng.range(-40.0, 40.0)],
                [rng.range(-40.0, 40.0), rng.range(-40.0, 40.0)],
            ]
        })
        .collect();
    doc.tracks.push(TrackRecord::Translation {
        shape: free,
        path,
        timing: timing_mode,
        keys: kf
            .iter()
            .map(|&f| {
                let p = [rng.range(-300.0, 300.0), rng.range(-200.0, 200.0)];
                Key::new(f, p, timing(&mut rng))
            })
            .collect(),
        handles,
        continuity: vec![],
    });
    let kf = key_frames(&mut rng, frames);
    doc.tracks.push(TrackRecord::keyed(
        Channel::Rotation,
        free,
        KeyList::Scalar(
            kf.iter()
                .map(|&f| Key::new(f, rng.range(-7.0, 7.0), timing(&mut rng)))
                .collect(),
        ),
    ));
    let kf = key_frames(&mut rng, frames);
    doc.tracks.push(TrackRecord::keyed(
        Channel::Scale,
        free,
        KeyList::Pair(
            kf.iter()
                .map(|&f| {
                    Key::new(
                        f,
                        [rng.range(0.3, 2.0), rng.range(0.3, 2.0)],
                        timing(&mut rng),
                    )
                })
                .collect(),
        ),
    ));
    let kf = key_frames(&mut rng, frames);
    doc.tracks.push(TrackRecord::keyed(
        Channel::Vertices,
        free,
        KeyList::Quad(
            kf.iter()
                .map(|&f| {
                    let w = rng.range(20.0, 80.0);
                    let h = rng.range(10.0, 40.0);
                    Key::new(
                        f,
                        [[-w, -h], [w, -h], [w + rng.range(-10.0, 10.0), h], [-w, h]],
                        timing(&mut rng),
                    )
                })
                .collect(),
        ),
    ));
    let kf = key_frames(&mut rng, frames);
    doc.tracks.push(TrackRecord::keyed(
        Channel::Fill,
        free,
        KeyList::Colour(
            kf.iter()
                .map(|&f| {
                    let c = [
                        rng.range(0.0, 1.0),
                        rng.range(0.0, 1.0),
                        rng.range(0.0, 1.0),
                    ];
                    Key::new(f, [c[0], c[1], c[2], rng.range(0.3, 1.0)], timing(&mut rng))
                })
                .collect(),
        ),
    ));
    // Every other registered channel (opacity, and whatever is registered next): values drawn
    // in its range.
    for entry in inbetween_keyframes::registry::entries() {
        let info = entry.info;
        if doc.tracks.iter().any(|t| t.channel() == info.channel) {
            continue;
        }
        let [lo, hi] = info.range.unwrap_or([-1.0, 1.0]);
        let kf = key_frames(&mut rng, frames);
        let keys = kf.iter().map(|&f| {
            let value = (0..info.kind.components())
                .map(|_| rng.range(lo, hi))
                .collect();
            (f, value, timing(&mut rng), Vec::new())
        });
        let keys: Vec<_> = keys.collect();
        doc.tracks.push(TrackRecord::keyed(
            info.channel,
            free,
            KeyList::from_numbered(info.kind, keys),
        ));
    }
    let kf = key_frames(&mut rng, frames);
    doc.tracks.push(TrackRecord::keyed(
        Channel::Rotation,
        free + 1,
        KeyList::Scalar(
            kf.iter()
                .map(|&f| Key::new(f, rng.range(-3.0, 3.0), timing(&mut rng)))
                .collect(),
        ),
    ));
    doc.canonicalize();
    doc
}

#[test]
fn the_editor_plays_generated_rigs_as_a_game_does() {
    let dir = fresh_dir("equals-game-generated");
    for seed in 0..24 {
        let doc = generated(seed);
        if let Err(problems) = doc.validate() {
            panic!("seed {seed}: the generator made an invalid document: {problems:?}");
        }
        let path = dir.join(format!("generated_{seed}.inb.ron"));
        let frames = check_document(&doc, &path);
        assert_eq!(frames, doc.frames as usize + 2, "seed {seed}");
    }
}
