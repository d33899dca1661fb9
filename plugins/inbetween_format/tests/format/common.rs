//! Documents and proptest strategies shared by the tests.
#![allow(dead_code)]

use bevy_math::curve::EaseFunction;
use inbetween_format::*;
use proptest::prelude::*;

/// Runs a property over `cases` generated documents on a thread with a large stack (the
/// nested strategies need more than the test thread's 2 MiB in debug builds).
pub fn check(
    cases: u32,
    property: impl Fn(SceneFile) -> Result<(), proptest::test_runner::TestCaseError> + Send + 'static,
) {
    std::thread::Builder::new()
        .stack_size(64 << 20)
        .spawn(move || {
            let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
                cases,
                ..ProptestConfig::default()
            });
            if let Err(e) = runner.run(&scene_file(), property) {
                panic!("{e}");
            }
        })
        .expect("spawn the property thread")
        .join()
        .expect("the property holds");
}

/// A small document using every feature: hierarchy, both joints, both geometries, every track
/// kind, an IK chain.
pub fn sample() -> SceneFile {
    let quad = Geometry::Quad {
        vertices: [[-10.0, -5.0], [10.0, -5.0], [10.0, 5.0], [-10.0, 5.0]],
    };
    SceneFile {
        format: FORMAT,
        page_size: [640.0, 480.0],
        page_color: inbetween_format::PAGE_WHITE,
        fps: 24,
        frames: 48,
        shapes: vec![
            ShapeRecord {
                id: 1,
                name: "upper arm".into(),
                transform: TransformRecord {
                    translation: [0.1, -20.5],
                    z: 1.0,
                    rotation: 0.3,
                    scale: [1.0, 1.0],
                },
                geometry: quad,
                fill: [0.9, 0.3, 0.2, 1.0],
                ..ShapeRecord::default()
            },
            ShapeRecord {
                id: 2,
                name: "forearm".into(),
                parent: Some(1),
                joint: Some(JointRecord::Revolute {
                    limits: Some([-1.5, 1.5]),
                }),
                transform: TransformRecord {
                    translation: [20.0, 0.0],
                    z: 0.5,
                    rotation: std::f32::consts::TAU,
                    scale: [0.5, 2.0],
                },
                geometry: quad,
                ..ShapeRecord::default()
            },
            ShapeRecord {
                id: 3,
                name: "hand \"slider\"".into(),
                parent: Some(2),
                joint: Some(JointRecord::Prismatic {
                    axis: [1.0, 0.0],
                    limits: [0.0, 10.0],
                }),
                geometry: Geometry::Ellipse {
                    center: [0.0, 0.0],
                    radii: [4.0, 3.0],
                },
                ..ShapeRecord::default()
            },
            ShapeRecord {
                id: 7,
                name: "target".into(),
                transform: TransformRecord {
                    translation: [30.0, 30.0],
                    ..TransformRecord::default()
                },
                geometry: Geometry::Ellipse {
                    center: [0.0, 0.0],
                    radii: [2.0, 2.0],
                },
                ..ShapeRecord::default()
            },
        ],
        tracks: vec![
            TrackRecord::Translation {
                shape: 1,
                path: PathKind::Bezier,
                timing: TimingMode::ByKeyTimes,
                keys: vec![
                    Key::linear(0, [0.0, 0.0]),
                    Key::new(12, [100.0, 50.0], Timing::Ease(EaseFunction::CubicInOut)),
                    Key::linear(24, [0.0, 0.0]),
                ],
                handles: vec![[[0.0, 0.0], [10.0, 0.0]]; 3],
                continuity: vec![
                    Continuity::Corner,
                    Continuity::Aligned,
                    Continuity::Mirrored,
                ],
            },
            TrackRecord::keyed(
                Channel::Rotation,
                1,
                KeyList::Scalar(vec![
                    Key::new(
                        0,
                        0.0,
                        Timing::CubicBezier(CubicBezierTiming {
                            x1: 0.25,
                            y1: 0.1,
                            x2: 0.25,
                            y2: 1.0,
                        }),
                    ),
                    Key::new(24, 1.5, Timing::Bezier).with_handles(vec![
                        HandleRecord(0, Side::Left, HandleSpec::Vector),
                        HandleRecord(0, Side::Right, HandleSpec::Free(4.5, -0.25)),
                    ]),
                    Key::linear(48, std::f32::consts::TAU),
                ]),
            ),
            TrackRecord::keyed(
                Channel::Scale,
                2,
                KeyList::Pair(vec![Key::new(0, [1.0, 1.0], Timing::Step).with_handles(
                    vec![HandleRecord(1, Side::Left, HandleSpec::Aligned(-2.0, 0.5))],
                )]),
            ),
            TrackRecord::keyed(
                Channel::Vertices,
                2,
                KeyList::Quad(vec![Key::linear(
                    3,
                    [[-10.0, -5.0], [12.0, -5.0], [10.0, 5.0], [-10.0, 5.0]],
                )]),
            ),
            TrackRecord::keyed(
                Channel::Fill,
                3,
                KeyList::Colour(vec![Key::linear(0, [1.0, 1.0, 1.0, 0.5])]),
            ),
            TrackRecord::Translation {
                shape: 7,
                path: PathKind::CatmullRom(CatmullRomParam::Centripetal),
                timing: TimingMode::SpeedGraph(vec![
                    SpeedKey {
                        time: 0.0,
                        speed: 1.0,
                    },
                    SpeedKey {
                        time: 10.0,
                        speed: 2.0,
                    },
                ]),
                keys: vec![Key::linear(0, [30.0, 30.0]), Key::linear(10, [0.0, 40.0])],
                handles: vec![],
                continuity: vec![],
            },
        ],
        ik: vec![IkRecord {
            root: 1,
            effector: 3,
            target: 7,
            solver: SolverRecord::Fabrik,
            tolerance: 0.001,
            max_iterations: 50,
            pinned_root: true,
        }],
        // Not the default, so that the corpus covers the onion-skin record too.
        onion: OnionRecord {
            enabled: true,
            before: 3,
            after: 2,
            step: 2,
            keys_only: false,
            selection_only: true,
            before_tint: [0.8, 0.2, 0.1, 0.6],
            after_tint: [0.1, 0.7, 0.25, 0.4],
        },
        ..SceneFile::default()
    }
}

/// Onion-skin settings in their valid ranges (the default among them).
pub fn onion() -> impl Strategy<Value = OnionRecord> {
    prop_oneof![
        1 => Just(OnionRecord::default()),
        2 => (
            any::<bool>(),
            0..=MAX_ONION_GHOSTS,
            0..=MAX_ONION_GHOSTS,
            1..=MAX_ONION_GHOSTS,
            any::<(bool, bool)>(),
            [unit(), unit(), unit(), unit()],
            [unit(), unit(), unit(), unit()],
        )
            .prop_map(
                |(enabled, before, after, step, (keys_only, selection_only), b, a)| OnionRecord {
                    enabled,
                    before,
                    after,
                    step,
                    keys_only,
                    selection_only,
                    before_tint: b,
                    after_tint: a,
                }
            ),
    ]
}

/// Finite numbers including the awkward ones (0.1, negative zero, tiny, large).
pub fn num() -> impl Strategy<Value = f32> {
    prop_oneof![
        4 => -1.0e6f32..1.0e6f32,
        1 => Just(0.1f32),
        1 => Just(-0.0f32),
        1 => Just(1.0e-30f32),
        1 => Just(1.0e-45f32),
        1 => Just(9.9e8f32),
        1 => (-1000i32..1000).prop_map(|i| i as f32 * 0.01),
    ]
}

fn unit() -> impl Strategy<Value = f32> {
    prop_oneof![0.0f32..=1.0, Just(0.1f32), Just(1.0f32)]
}

fn v2() -> impl Strategy<Value = [f32; 2]> {
    [num(), num()]
}

fn geometry() -> impl Strategy<Value = Geometry> {
    prop_oneof![
        [v2(), v2(), v2(), v2()].prop_map(|vertices| Geometry::Quad { vertices }),
        (v2(), v2()).prop_map(|(center, radii)| Geometry::Ellipse { center, radii }),
    ]
}

fn ordered() -> impl Strategy<Value = [f32; 2]> {
    (num(), num()).prop_map(|(a, b)| if a <= b { [a, b] } else { [b, a] })
}

/// Angles in `[-pi, pi]`, the ends included, in order.
fn angle_limits() -> impl Strategy<Value = [f32; 2]> {
    use std::f32::consts::PI;
    let angle = prop_oneof![4 => -PI..=PI, 1 => Just(PI), 1 => Just(-PI), 1 => Just(0.0f32)];
    (angle.clone(), angle).prop_map(|(a, b)| if a <= b { [a, b] } else { [b, a] })
}

/// A scale component: any number but zero (a zero scale is refused).
fn scale() -> impl Strategy<Value = f32> {
    num().prop_map(|v| if v == 0.0 { 1.0 } else { v })
}

fn joint() -> impl Strategy<Value = Option<JointRecord>> {
    prop_oneof![
        Just(None),
        proptest::option::of(angle_limits())
            .prop_map(|limits| Some(JointRecord::Revolute { limits })),
        (v2(), ordered()).prop_map(|(mut axis, limits)| {
            // An axis that normalises in f32 (not (0, 0), not (1e-45, 0)).
            if !(1.0 / (axis[0] * axis[0] + axis[1] * axis[1]).sqrt()).is_finite() {
                axis = [1.0, 0.0];
            }
            Some(JointRecord::Prismatic { axis, limits })
        }),
    ]
}

fn timing() -> impl Strategy<Value = Timing> {
    prop_oneof![
        3 => Just(Timing::Linear),
        1 => Just(Timing::Step),
        1 => Just(Timing::SineBlend),
        1 => Just(Timing::Cubic),
        1 => Just(Timing::Ease(EaseFunction::BounceOut)),
        1 => (1usize..5).prop_map(|n| Timing::Ease(EaseFunction::Steps(n, bevy_math::curve::JumpAt::End))),
        1 => (unit(), num(), unit(), num()).prop_map(|(x1, y1, x2, y2)| Timing::CubicBezier(CubicBezierTiming { x1, y1, x2, y2 })),
        2 => Just(Timing::Bezier),
    ]
}

/// Graph handles of one key (format 2): none mostly, else valid sides of component 0 (which every
/// channel has).
fn graph_handles() -> impl Strategy<Value = Vec<HandleRecord>> {
    prop_oneof![
        4 => Just(Vec::new()),
        1 => Just(vec![HandleRecord(0, Side::Left, HandleSpec::Vector)]),
        1 => (unit(), num()).prop_map(|(dt, dv)| vec![
            HandleRecord(0, Side::Left, HandleSpec::Auto),
            HandleRecord(0, Side::Right, HandleSpec::Free(dt * 10.0, dv)),
        ]),
        1 => (unit(), num()).prop_map(|(dt, dv)| vec![HandleRecord(0, Side::Left, HandleSpec::Aligned(-dt, dv))]),
    ]
}

fn keys<T: std::fmt::Debug + Clone>(
    value: impl Strategy<Value = T>,
) -> impl Strategy<Value = Vec<Key<T>>> {
    proptest::collection::vec((1u32..100, value, timing(), graph_handles()), 0..6).prop_map(|raw| {
        let mut frame = 0u32;
        raw.into_iter()
            .map(|(step, value, timing, handles)| {
                frame += step;
                Key {
                    frame,
                    value,
                    timing,
                    handles,
                }
            })
            .collect()
    })
}

fn speed_keys() -> impl Strategy<Value = Vec<SpeedKey>> {
    proptest::collection::vec((0.0f32..50.0, 0.0f32..100.0), 1..5).prop_map(|raw| {
        let mut time = 0.0f32;
        raw.into_iter()
            .map(|(dt, speed)| {
                time += dt;
                SpeedKey { time, speed }
            })
            .collect()
    })
}

fn track(shape: u64, quad: bool, channel: u8) -> BoxedStrategy<TrackRecord> {
    match channel {
        0 => (
            prop_oneof![
                Just(PathKind::Linear),
                Just(PathKind::Bezier),
                Just(PathKind::Hermite),
                num().prop_map(|tension| PathKind::Cardinal { tension }),
                Just(PathKind::CatmullRom(CatmullRomParam::Chordal)),
            ],
            prop_oneof![
                Just(TimingMode::ByKeyTimes),
                Just(TimingMode::ConstantSpeed),
                speed_keys().prop_map(TimingMode::SpeedGraph),
            ],
            keys(v2()),
            any::<bool>(),
        )
            .prop_flat_map(move |(path, timing, keys, with_handles)| {
                let n = if with_handles { keys.len() } else { 0 };
                let continuity = prop_oneof![
                    Just(Continuity::Corner),
                    Just(Continuity::Aligned),
                    Just(Continuity::Mirrored),
                ];
                (
                    proptest::collection::vec([v2(), v2()], n),
                    proptest::collection::vec(continuity, n),
                )
                    .prop_map(move |(handles, continuity)| {
                        TrackRecord::Translation {
                            shape,
                            path,
                            timing: timing.clone(),
                            keys: keys.clone(),
                            handles,
                            continuity,
                        }
                    })
            })
            .boxed(),
        1 => keys(num())
            .prop_map(move |keys| {
                TrackRecord::keyed(Channel::Rotation, shape, KeyList::Scalar(keys))
            })
            .boxed(),
        2 => keys(v2())
            .prop_map(move |keys| TrackRecord::keyed(Channel::Scale, shape, KeyList::Pair(keys)))
            .boxed(),
        3 if quad => keys([v2(), v2(), v2(), v2()])
            .prop_map(move |keys| TrackRecord::keyed(Channel::Vertices, shape, KeyList::Quad(keys)))
            .boxed(),
        _ => keys([unit(), unit(), unit(), unit()])
            .prop_map(move |keys| TrackRecord::keyed(Channel::Fill, shape, KeyList::Colour(keys)))
            .boxed(),
    }
}

fn shape_parts() -> impl Strategy<
    Value = (
        String,
        Option<JointRecord>,
        TransformRecord,
        Geometry,
        [f32; 4],
    ),
> {
    (
        "[a-zA-Z0-9 \"\\\\()é\n]{0,12}",
        joint(),
        (v2(), num(), num(), [scale(), scale()]).prop_map(|(translation, z, rotation, scale)| {
            TransformRecord {
                translation,
                z,
                rotation,
                scale,
            }
        }),
        geometry(),
        [unit(), unit(), unit(), unit()],
    )
}

/// Valid canonical documents: ids sorted and unique, parents earlier in the list (so no
/// cycles), tracks per shape in channel order, IK chains from a shape to one of its
/// descendants with a target outside the chain.
pub fn scene_file() -> impl Strategy<Value = SceneFile> {
    (
        proptest::collection::btree_set(any::<u64>(), 0..8),
        (1.0f32..5000.0, 1.0f32..5000.0),
        1u32..=240,
        1u32..10_000,
    )
        .prop_flat_map(|(ids, (w, h), fps, frames)| {
            let ids: Vec<u64> = ids.into_iter().collect();
            let n = ids.len();
            let shapes = proptest::collection::vec(
                (shape_parts(), any::<prop::sample::Index>(), any::<bool>()),
                n,
            );
            let channels =
                proptest::collection::vec(proptest::collection::btree_set(0u8..5, 0..3), n);
            (Just(ids), shapes, channels).prop_flat_map(move |(ids, parts, channels)| {
                let shapes: Vec<ShapeRecord> = ids
                    .iter()
                    .enumerate()
                    .map(|(i, &id)| {
                        let ((name, joint, transform, geometry, fill), pick, has_parent) =
                            parts[i].clone();
                        let parent = (i > 0 && has_parent).then(|| ids[pick.index(i)]);
                        ShapeRecord {
                            id,
                            name,
                            parent,
                            joint: if parent.is_some() { joint } else { None },
                            transform,
                            geometry,
                            fill,
                            images: Vec::new(),
                        }
                    })
                    .collect();
                let mut track_strategies = Vec::new();
                for (i, set) in channels.iter().enumerate() {
                    let quad = matches!(shapes[i].geometry, Geometry::Quad { .. });
                    let mut used = std::collections::BTreeSet::new();
                    for &c in set {
                        let c = if c == 3 && !quad { 4 } else { c };
                        if used.insert(c) {
                            track_strategies.push(track(ids[i], quad, c));
                        }
                    }
                }
                let ik = ik_chains(&shapes);
                (Just(shapes), track_strategies, ik, onion()).prop_map(
                    move |(shapes, tracks, ik, onion)| {
                        SceneFile {
                            format: FORMAT,
                            page_size: [w, h],
                            page_color: inbetween_format::PAGE_WHITE,
                            fps,
                            frames,
                            shapes,
                            tracks,
                            ik,
                            onion,
                            ..SceneFile::default()
                        }
                        .canonical()
                    },
                )
            })
        })
}

fn ik_chains(shapes: &[ShapeRecord]) -> BoxedStrategy<Vec<IkRecord>> {
    // Candidate (root, effector, target) triples.
    let index = |id: u64| shapes.iter().position(|s| s.id == id);
    let mut triples = Vec::new();
    for (e, eff) in shapes.iter().enumerate() {
        let mut chain = vec![e];
        let mut cur = eff.parent.and_then(index);
        while let Some(c) = cur {
            chain.push(c);
            for (t, target) in shapes.iter().enumerate() {
                if !chain.contains(&t) {
                    triples.push((shapes[c].id, eff.id, target.id));
                }
            }
            cur = shapes[c].parent.and_then(index);
        }
    }
    if triples.is_empty() {
        return Just(Vec::new()).boxed();
    }
    proptest::collection::vec(
        (
            proptest::sample::select(triples),
            prop_oneof![
                Just(SolverRecord::Fabrik),
                Just(SolverRecord::JacobianTranspose),
                Just(SolverRecord::DampedLeastSquares)
            ],
            0.0001f32..10.0,
            1u32..200,
            any::<bool>(),
        ),
        0..3,
    )
    .prop_map(|raw| {
        raw.into_iter()
            .map(
                |((root, effector, target), solver, tolerance, max_iterations, pinned_root)| {
                    IkRecord {
                        root,
                        effector,
                        target,
                        solver,
                        tolerance,
                        max_iterations,
                        pinned_root,
                    }
                },
            )
            .collect()
    })
    .boxed()
}

/// A document as a raw reader gives it (its file's format number, 2 or 3) numbered as the
/// public reader numbers every current document: [`FORMAT`].
pub fn as_current(mut doc: SceneFile) -> SceneFile {
    if doc.format == FORMAT_WITHOUT_IMAGES {
        doc.format = FORMAT;
    }
    doc
}
