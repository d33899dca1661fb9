//! The bundled cut-out character, Pip (`assets/examples/cutout/pip.inb.ron`), defined in code:
//! image parts drawn by `scripts/draw_cutout.py`, rigged with revolute joints, walking in place
//! for one second at 24 fps, blinking (an image swap of the eye), talking (a swap of the mouth),
//! and swinging its front arm behind the body on frames 6 to 17 (draw-order keys). The back
//! limbs share the front limbs' images, tinted darker.
//!
//! (A module of `tests/world.rs`.) The test checks that the file is exactly what `to_ron_string` writes for it (load-then-save
//! gives the same bytes); `INBETWEEN_WRITE_EXAMPLES=1 cargo test -p inbetween_scene --test
//! world cutout` rewrites it. (It lives here, not with the format's examples, because its image and
//! draw-order channels are registered by `inbetween_keyframes`.)

use inbetween_curves::ChannelSpec;
use inbetween_keyframes::{DrawOrderSpec, ImageSpec};
use inbetween_scene::*;

fn at(x: f32, y: f32, z: f32, rotation: f32) -> TransformRecord {
    TransformRecord {
        translation: [x, y],
        z,
        rotation,
        ..TransformRecord::default()
    }
}

/// A quad from `min` to `max`, vertices counter-clockwise from the bottom left (the image's
/// bottom-left corner on the first).
fn quad(min: [f32; 2], max: [f32; 2]) -> Geometry {
    Geometry::Quad {
        vertices: [
            [min[0], min[1]],
            [max[0], min[1]],
            [max[0], max[1]],
            [min[0], max[1]],
        ],
    }
}

fn image(name: &str) -> ImageRecord {
    ImageRecord {
        name: name.into(),
        path: format!("art/{name}.png"),
        // No hash: the script's PNG bytes depend on the zlib it runs with.
        hash: String::new(),
        region: None,
    }
}

/// Pip, the cut-out character.
pub fn pip() -> SceneFile {
    let sine = Timing::SineBlend;
    let white = [1.0; 4];
    let back = [0.78, 0.78, 0.86, 1.0];
    #[allow(clippy::too_many_arguments)]
    let part = |id: u64,
                name: &str,
                parent: u64,
                transform: TransformRecord,
                geometry: Geometry,
                fill: [f32; 4],
                images: &[&str]| ShapeRecord {
        id,
        name: name.into(),
        parent: Some(parent),
        joint: Some(JointRecord::Revolute { limits: None }),
        transform,
        geometry,
        fill,
        images: images.iter().map(|i| image(i)).collect(),
    };
    let arm = quad([-11.0, -51.0], [11.0, 11.0]);
    let forearm = quad([-10.0, -48.0], [10.0, 10.0]);
    let thigh = quad([-13.0, -57.0], [13.0, 13.0]);
    let shin = quad([-12.0, -61.0], [22.0, 11.0]);
    // Rotation keys on the contact (0, 12) and passing (6, 18) poses.
    let swing = |shape: u64, amplitude: f32, phase: f32| {
        TrackRecord::keyed(
            Channel::Rotation,
            shape,
            KeyList::Scalar(
                (0..=4)
                    .map(|i| {
                        let a = phase + i as f32 * std::f32::consts::FRAC_PI_2;
                        Key::new(i * 6, amplitude * a.cos(), sine)
                    })
                    .collect(),
            ),
        )
    };
    let bend = |shape: u64, rest: f32, bent: f32, passing: u32| {
        TrackRecord::keyed(
            Channel::Rotation,
            shape,
            KeyList::Scalar(
                [0, 6, 12, 18, 24]
                    .into_iter()
                    .map(|f| Key::new(f, if f == passing { bent } else { rest }, sine))
                    .collect(),
            ),
        )
    };
    let held = |channel: Channel, shape: u64, keys: &[(u32, f32)]| {
        TrackRecord::keyed(
            channel,
            shape,
            KeyList::Scalar(
                keys.iter()
                    .map(|&(f, v)| Key::new(f, v, Timing::Linear))
                    .collect(),
            ),
        )
    };
    SceneFile {
        format: FORMAT,
        page_size: [560.0, 420.0],
        page_color: [0.93, 0.95, 0.98, 1.0],
        fps: 24,
        frames: 24,
        shapes: vec![
            ShapeRecord {
                id: 1,
                name: "ground".into(),
                transform: at(0.0, 0.0, 0.0, 0.0),
                geometry: quad([-280.0, -210.0], [280.0, -128.0]),
                fill: [0.45, 0.62, 0.38, 1.0],
                ..ShapeRecord::default()
            },
            ShapeRecord {
                id: 2,
                name: "torso".into(),
                transform: at(0.0, -20.0, 5.0, 0.0),
                geometry: quad([-32.0, -10.0], [32.0, 110.0]),
                fill: white,
                images: vec![image("torso")],
                ..ShapeRecord::default()
            },
            part(
                3,
                "head",
                2,
                at(0.0, 105.0, 1.0, 0.0),
                quad([-42.0, -4.0], [42.0, 80.0]),
                white,
                &["head"],
            ),
            part(
                4,
                "eye",
                3,
                at(16.0, 40.0, 0.5, 0.0),
                quad([-8.0, -8.0], [8.0, 8.0]),
                white,
                &["eye_open", "eye_closed"],
            ),
            part(
                5,
                "mouth",
                3,
                at(20.0, 18.0, 0.5, 0.0),
                quad([-12.0, -6.0], [12.0, 6.0]),
                white,
                &["mouth_closed", "mouth_open"],
            ),
            part(
                6,
                "back upper arm",
                2,
                at(0.0, 94.0, -3.0, 0.0),
                arm,
                back,
                &["upper_arm"],
            ),
            part(
                7,
                "back forearm",
                6,
                at(0.0, -40.0, 0.1, 0.35),
                forearm,
                back,
                &["forearm"],
            ),
            part(
                8,
                "back thigh",
                2,
                at(0.0, 0.0, -2.0, 0.0),
                thigh,
                back,
                &["thigh"],
            ),
            part(
                9,
                "back shin",
                8,
                at(0.0, -44.0, 0.1, 0.0),
                shin,
                back,
                &["shin"],
            ),
            part(
                10,
                "front thigh",
                2,
                at(0.0, 0.0, 2.0, 0.0),
                thigh,
                white,
                &["thigh"],
            ),
            part(
                11,
                "front shin",
                10,
                at(0.0, -44.0, 0.1, 0.0),
                shin,
                white,
                &["shin"],
            ),
            part(
                12,
                "front upper arm",
                2,
                at(0.0, 94.0, 3.0, 0.0),
                arm,
                white,
                &["upper_arm"],
            ),
            part(
                13,
                "front forearm",
                12,
                at(0.0, -40.0, 0.1, 0.35),
                forearm,
                white,
                &["forearm"],
            ),
        ],
        tracks: vec![
            TrackRecord::Translation {
                shape: 2,
                path: PathKind::Linear,
                timing: TimingMode::ByKeyTimes,
                keys: [
                    (0, -20.0),
                    (6, -13.0),
                    (12, -20.0),
                    (18, -13.0),
                    (24, -20.0),
                ]
                .into_iter()
                .map(|(f, y)| Key::new(f, [0.0, y], sine))
                .collect(),
                handles: vec![],
                continuity: vec![],
            },
            swing(10, 0.42, 0.0),
            swing(8, 0.42, std::f32::consts::PI),
            bend(11, -0.1, -0.9, 18),
            bend(9, -0.1, -0.9, 6),
            swing(12, 0.5, std::f32::consts::PI),
            swing(6, 0.5, 0.0),
            // The front arm swings behind the body on its back swing.
            held(
                DrawOrderSpec::CHANNEL,
                12,
                &[(0, 3.0), (6, -1.0), (18, 3.0)],
            ),
            // A blink, and a word.
            held(ImageSpec::CHANNEL, 4, &[(0, 0.0), (19, 1.0), (21, 0.0)]),
            held(ImageSpec::CHANNEL, 5, &[(0, 0.0), (8, 1.0), (14, 0.0)]),
        ],
        ik: vec![],
        onion: OnionRecord::default(),
        // The walk is the first clip; a footstep as each foot lands.
        clip: ClipHead {
            name: "walk".into(),
            looping: true,
            events: vec![
                EventKey {
                    string: Some("front".into()),
                    ..EventKey::new(0, "footstep")
                },
                EventKey {
                    string: Some("back".into()),
                    ..EventKey::new(12, "footstep")
                },
            ],
        },
        clips: vec![idle(sine), wave(sine)],
        events: vec![EventRecord {
            name: "footstep".into(),
            float: 1.0,
            ..EventRecord::default()
        }],
        mix: MixTable {
            default: 0.2,
            pairs: vec![
                MixRecord {
                    from: "idle".into(),
                    to: "walk".into(),
                    seconds: 0.3,
                },
                MixRecord {
                    from: "walk".into(),
                    to: "idle".into(),
                    seconds: 0.4,
                },
            ],
        },
    }
    .canonical()
}

/// Rotation keys on `shape`, each leaving with `timing`.
fn eased_rotation(shape: u64, keys: &[(u32, f32)], timing: Timing) -> TrackRecord {
    TrackRecord::keyed(
        Channel::Rotation,
        shape,
        KeyList::Scalar(keys.iter().map(|&(f, v)| Key::new(f, v, timing)).collect()),
    )
}

/// Standing: a slow breath (the torso rises and falls), the arms hanging a little forward, a
/// blink at the end; 48 frames.
fn idle(sine: Timing) -> ClipRecord {
    let rotation = |shape, keys: &[(u32, f32)]| eased_rotation(shape, keys, sine);
    ClipRecord {
        name: "idle".into(),
        frames: 48,
        looping: true,
        tracks: vec![
            TrackRecord::Translation {
                shape: 2,
                path: PathKind::Linear,
                timing: TimingMode::ByKeyTimes,
                keys: [(0, -20.0), (24, -16.0), (48, -20.0)]
                    .into_iter()
                    .map(|(f, y)| Key::new(f, [0.0, y], sine))
                    .collect(),
                handles: vec![],
                continuity: vec![],
            },
            rotation(12, &[(0, 0.08), (24, 0.14), (48, 0.08)]),
            rotation(6, &[(0, -0.06), (24, -0.1), (48, -0.06)]),
            TrackRecord::keyed(
                ImageSpec::CHANNEL,
                4,
                KeyList::Scalar(vec![
                    Key::new(0, 0.0, Timing::Linear),
                    Key::new(40, 1.0, Timing::Linear),
                    Key::new(43, 0.0, Timing::Linear),
                ]),
            ),
        ],
        events: vec![],
    }
}

/// A wave of the front arm alone (the forearm swinging above the raised upper arm), 24 frames:
/// keyed on the arm only, so a game can play it as a layer over the walk with the arm's mask.
fn wave(sine: Timing) -> ClipRecord {
    let rotation = |shape, keys: &[(u32, f32)]| eased_rotation(shape, keys, sine);
    ClipRecord {
        name: "wave".into(),
        frames: 24,
        looping: true,
        tracks: vec![
            rotation(12, &[(0, 1.9), (24, 1.9)]),
            rotation(
                13,
                &[(0, -0.2), (6, 0.7), (12, -0.2), (18, 0.7), (24, -0.2)],
            ),
            TrackRecord::keyed(
                DrawOrderSpec::CHANNEL,
                12,
                KeyList::Scalar(vec![Key::new(0, 3.0, Timing::Linear)]),
            ),
        ],
        events: vec![EventKey::new(6, "wave"), EventKey::new(18, "wave")],
    }
}

#[test]
fn the_bundled_cut_out_character_is_in_saved_form_and_its_art_is_there() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/examples/cutout");
    let doc = pip();
    doc.validate().expect("valid");
    let text = to_ron_string(&doc);
    let path = dir.join("pip.inb.ron");
    if std::env::var_os("INBETWEEN_WRITE_EXAMPLES").is_some() {
        std::fs::write(&path, &text).expect("write the example");
    }
    let on_disk = std::fs::read_to_string(&path).expect("the bundled example exists");
    assert_eq!(
        on_disk, text,
        "pip.inb.ron differs; rerun with INBETWEEN_WRITE_EXAMPLES=1"
    );
    assert_eq!(parse(&on_disk).expect("parses"), doc);
    for image in doc.shapes.iter().flat_map(|s| &s.images) {
        assert!(
            dir.join(&image.path).is_file(),
            "{} is drawn by scripts/draw_cutout.py",
            image.path
        );
    }
}
