//! The bundled example documents in `assets/examples/`, defined here in code.
//!
//! The test checks that each file is exactly what `to_ron_string` writes for its document (so
//! load-then-save gives the same bytes); `INBETWEEN_WRITE_EXAMPLES=1 cargo test -p
//! inbetween_format --test format examples` rewrites the files after a change here or in the format.

use bevy_math::curve::EaseFunction;
use inbetween_format::*;

fn ellipse(radius: [f32; 2]) -> Geometry {
    Geometry::Ellipse {
        center: [0.0, 0.0],
        radii: radius,
    }
}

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

fn at(x: f32, y: f32, z: f32) -> TransformRecord {
    TransformRecord {
        translation: [x, y],
        z,
        ..TransformRecord::default()
    }
}

/// A ball falls, squashes on the ground, stretches as it leaves and rises again; its shadow
/// grows and darkens as it nears the ground. One second at 24 fps, looping.
pub fn bouncing_ball() -> SceneFile {
    let ease_in = Timing::Ease(EaseFunction::QuadraticIn);
    let ease_out = Timing::Ease(EaseFunction::QuadraticOut);
    SceneFile {
        format: FORMAT,
        page_size: [800.0, 600.0],
        page_color: inbetween_format::PAGE_WHITE,
        fps: 24,
        frames: 24,
        shapes: vec![
            ShapeRecord {
                id: 1,
                name: "ground".into(),
                transform: at(0.0, 0.0, 0.0),
                geometry: quad([-400.0, -300.0], [400.0, -180.0]),
                fill: [0.36, 0.55, 0.3, 1.0],
                ..ShapeRecord::default()
            },
            ShapeRecord {
                id: 2,
                name: "shadow".into(),
                transform: at(0.0, -182.0, 1.0),
                geometry: ellipse([40.0, 8.0]),
                fill: [0.0, 0.0, 0.0, 0.2],
                ..ShapeRecord::default()
            },
            ShapeRecord {
                id: 3,
                name: "ball".into(),
                transform: at(0.0, 200.0, 2.0),
                geometry: ellipse([40.0, 40.0]),
                fill: [0.9, 0.25, 0.2, 1.0],
                ..ShapeRecord::default()
            },
        ],
        tracks: vec![
            TrackRecord::Translation {
                shape: 3,
                path: PathKind::Linear,
                timing: TimingMode::ByKeyTimes,
                keys: vec![
                    Key::new(0, [0.0, 200.0], ease_in),
                    Key::linear(10, [0.0, -125.0]),
                    Key::linear(12, [0.0, -154.0]),
                    Key::new(14, [0.0, -125.0], ease_out),
                    Key::linear(24, [0.0, 200.0]),
                ],
                handles: vec![],
                continuity: vec![],
            },
            TrackRecord::keyed(
                Channel::Scale,
                3,
                KeyList::Pair(vec![
                    Key::new(0, [1.0, 1.0], ease_in),
                    Key::linear(10, [0.85, 1.2]),
                    Key::linear(12, [1.35, 0.65]),
                    Key::new(14, [0.9, 1.15], ease_out),
                    Key::linear(20, [1.0, 1.0]),
                ]),
            ),
            TrackRecord::keyed(
                Channel::Scale,
                2,
                KeyList::Pair(vec![
                    Key::new(0, [0.5, 0.5], ease_in),
                    Key::new(12, [1.3, 1.0], ease_out),
                    Key::linear(24, [0.5, 0.5]),
                ]),
            ),
            TrackRecord::keyed(
                Channel::Fill,
                2,
                KeyList::Colour(vec![
                    Key::new(0, [0.0, 0.0, 0.0, 0.1], ease_in),
                    Key::new(12, [0.0, 0.0, 0.0, 0.35], ease_out),
                    Key::linear(24, [0.0, 0.0, 0.0, 0.1]),
                ]),
            ),
        ],
        ik: vec![],
        onion: OnionRecord::default(),
        ..SceneFile::default()
    }
    .canonical()
}

/// A two-link arm (upper arm and forearm on revolute joints, the elbow limited) whose hand
/// follows a target moving on a closed Catmull-Rom loop, solved by FABRIK every frame.
pub fn two_link_arm() -> SceneFile {
    let limb = |length: f32| quad([0.0, -12.0], [length, 12.0]);
    SceneFile {
        format: FORMAT,
        page_size: [800.0, 600.0],
        page_color: inbetween_format::PAGE_WHITE,
        fps: 24,
        frames: 96,
        shapes: vec![
            ShapeRecord {
                id: 1,
                name: "shoulder".into(),
                transform: at(-120.0, -40.0, 0.0),
                geometry: quad([-30.0, -30.0], [30.0, 30.0]),
                fill: [0.3, 0.3, 0.35, 1.0],
                ..ShapeRecord::default()
            },
            ShapeRecord {
                id: 2,
                name: "upper arm".into(),
                parent: Some(1),
                joint: Some(JointRecord::Revolute { limits: None }),
                transform: at(0.0, 0.0, 1.0),
                geometry: limb(140.0),
                fill: [0.25, 0.5, 0.85, 1.0],
                images: Vec::new(),
            },
            ShapeRecord {
                id: 3,
                name: "forearm".into(),
                parent: Some(2),
                joint: Some(JointRecord::Revolute {
                    limits: Some([-2.6, 0.0]),
                }),
                transform: at(140.0, 0.0, 1.0),
                geometry: limb(120.0),
                fill: [0.35, 0.65, 0.95, 1.0],
                images: Vec::new(),
            },
            ShapeRecord {
                id: 4,
                name: "hand".into(),
                parent: Some(3),
                transform: at(120.0, 0.0, 1.0),
                geometry: ellipse([16.0, 16.0]),
                fill: [0.95, 0.8, 0.6, 1.0],
                ..ShapeRecord::default()
            },
            ShapeRecord {
                id: 5,
                name: "target".into(),
                transform: at(100.0, 120.0, 3.0),
                geometry: ellipse([6.0, 6.0]),
                fill: [0.9, 0.2, 0.2, 1.0],
                ..ShapeRecord::default()
            },
        ],
        tracks: vec![TrackRecord::Translation {
            shape: 5,
            path: PathKind::CatmullRom(CatmullRomParam::Centripetal),
            timing: TimingMode::ConstantSpeed,
            keys: vec![
                Key::linear(0, [100.0, 120.0]),
                Key::linear(24, [160.0, -40.0]),
                Key::linear(48, [20.0, -140.0]),
                Key::linear(72, [-40.0, 60.0]),
                Key::linear(95, [100.0, 120.0]),
            ],
            handles: vec![],
            continuity: vec![],
        }],
        ik: vec![IkRecord {
            root: 2,
            effector: 4,
            target: 5,
            solver: SolverRecord::Fabrik,
            tolerance: 0.5,
            max_iterations: 20,
            pinned_root: true,
        }],
        onion: OnionRecord::default(),
        ..SceneFile::default()
    }
    .canonical()
}

/// A cut-out character walks in place: torso, head, two arms and two legs of two parts each,
/// linked by revolute joints; the limbs swing in opposite phase, the knees and elbows bend on
/// the passing pose, and the torso bobs twice per cycle. One second at 24 fps, looping.
pub fn walk_cycle() -> SceneFile {
    let limb = |width: f32, length: f32| quad([-width / 2.0, -length], [width / 2.0, 0.0]);
    let sine = Timing::SineBlend;
    let swing = |shape: u64, amplitude: f32, phase: f32| {
        TrackRecord::keyed(
            Channel::Rotation,
            shape,
            KeyList::Scalar(
                (0..=4)
                    .map(|i| {
                        // Extremes (contact poses) on frames 0 and 12, passing poses on 6 and 18.
                        let a = phase + i as f32 * std::f32::consts::FRAC_PI_2;
                        Key::new(i * 6, amplitude * a.cos(), sine)
                    })
                    .collect(),
            ),
        )
    };
    // A knee or elbow bends on one passing pose (frame 6 or 18) and straightens to `rest` between.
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
    let part = |id: u64,
                name: &str,
                parent: u64,
                x: f32,
                y: f32,
                z: f32,
                geometry: Geometry,
                fill: [f32; 4]| ShapeRecord {
        id,
        name: name.into(),
        parent: Some(parent),
        joint: Some(JointRecord::Revolute { limits: None }),
        transform: at(x, y, z),
        geometry,
        fill,
        images: Vec::new(),
    };
    let skin = [0.96, 0.8, 0.64, 1.0];
    let shirt = [0.2, 0.45, 0.8, 1.0];
    let shirt_back = [0.14, 0.32, 0.6, 1.0];
    let trousers = [0.25, 0.25, 0.3, 1.0];
    let trousers_back = [0.17, 0.17, 0.21, 1.0];
    SceneFile {
        format: FORMAT,
        page_size: [800.0, 600.0],
        page_color: inbetween_format::PAGE_WHITE,
        fps: 24,
        frames: 24,
        shapes: vec![
            ShapeRecord {
                id: 1,
                name: "torso".into(),
                transform: at(0.0, 40.0, 10.0),
                geometry: quad([-40.0, -70.0], [40.0, 70.0]),
                fill: shirt,
                ..ShapeRecord::default()
            },
            part(
                2,
                "head",
                1,
                0.0,
                70.0,
                1.0,
                Geometry::Ellipse {
                    center: [0.0, 42.0],
                    radii: [34.0, 40.0],
                },
                skin,
            ),
            part(
                3,
                "back upper arm",
                1,
                0.0,
                60.0,
                -2.0,
                limb(22.0, 80.0),
                shirt_back,
            ),
            part(
                4,
                "back forearm",
                3,
                0.0,
                -80.0,
                0.1,
                limb(18.0, 75.0),
                skin,
            ),
            part(
                5,
                "back thigh",
                1,
                0.0,
                -65.0,
                -3.0,
                limb(30.0, 95.0),
                trousers_back,
            ),
            part(
                6,
                "back shin",
                5,
                0.0,
                -95.0,
                0.1,
                limb(26.0, 95.0),
                trousers_back,
            ),
            part(
                7,
                "front thigh",
                1,
                0.0,
                -65.0,
                3.0,
                limb(30.0, 95.0),
                trousers,
            ),
            part(
                8,
                "front shin",
                7,
                0.0,
                -95.0,
                0.1,
                limb(26.0, 95.0),
                trousers,
            ),
            part(
                9,
                "front upper arm",
                1,
                0.0,
                60.0,
                4.0,
                limb(22.0, 80.0),
                [0.3, 0.58, 0.95, 1.0],
            ),
            part(
                10,
                "front forearm",
                9,
                0.0,
                -80.0,
                0.1,
                limb(18.0, 75.0),
                skin,
            ),
        ],
        tracks: vec![
            TrackRecord::Translation {
                shape: 1,
                path: PathKind::Linear,
                timing: TimingMode::ByKeyTimes,
                keys: (0..=4)
                    .map(|i| Key::new(i * 6, [0.0, if i % 2 == 0 { 40.0 } else { 52.0 }], sine))
                    .collect(),
                handles: vec![],
                continuity: vec![],
            },
            swing(3, 0.45, 0.0),
            swing(9, 0.45, std::f32::consts::PI),
            bend(4, 0.25, 0.7, 6),
            bend(10, 0.25, 0.7, 18),
            swing(5, 0.5, std::f32::consts::PI),
            swing(7, 0.5, 0.0),
            bend(6, -0.1, -0.9, 18),
            bend(8, -0.1, -0.9, 6),
        ],
        ik: vec![],
        onion: OnionRecord::default(),
        ..SceneFile::default()
    }
    .canonical()
}

#[test]
fn bundled_examples_are_in_saved_form() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/examples");
    let write = std::env::var_os("INBETWEEN_WRITE_EXAMPLES").is_some();
    for (name, doc) in [
        ("bouncing_ball.inb.ron", bouncing_ball()),
        ("two_link_arm.inb.ron", two_link_arm()),
        ("walk_cycle.inb.ron", walk_cycle()),
    ] {
        doc.validate().expect("valid");
        let text = to_ron_string(&doc);
        let path = dir.join(name);
        if write {
            std::fs::write(&path, &text).expect("write example");
        }
        let on_disk = std::fs::read_to_string(&path).expect("bundled example exists");
        assert_eq!(
            on_disk, text,
            "{name} differs; rerun with INBETWEEN_WRITE_EXAMPLES=1"
        );
        assert_eq!(parse(&on_disk).expect("parses"), doc);
    }
}
