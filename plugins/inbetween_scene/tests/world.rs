//! Spawning documents into a `World` and collecting them back.

mod clips;
#[path = "../../inbetween_format/tests/format/common.rs"]
mod common;
#[path = "examples/cutout.rs"]
mod cutout;

use bevy::prelude::*;
use inbetween_ik::{IkChain, Joint};
use inbetween_scene::*;
use inbetween_shapes::{Fill, Shape, ShapeId};
use proptest::prelude::*;

#[test]
fn spawn_makes_the_components() {
    let doc = common::sample();
    let mut world = World::new();
    let root = world.spawn_empty().id();
    let spawned = spawn_scene(&mut world, &doc, Some(root)).expect("valid");
    assert_eq!(spawned.shapes.len(), 4);
    let arm = spawned.shapes[&1];
    let forearm = spawned.shapes[&2];
    let hand = spawned.shapes[&3];
    assert_eq!(world.get::<ShapeId>(arm), Some(&ShapeId(1)));
    assert_eq!(
        world.get::<Name>(forearm).map(Name::as_str),
        Some("forearm")
    );
    assert_eq!(world.get::<ChildOf>(arm).map(ChildOf::parent), Some(root));
    assert_eq!(
        world.get::<ChildOf>(forearm).map(ChildOf::parent),
        Some(arm)
    );
    assert_eq!(
        world.get::<Joint>(hand),
        Some(&Joint::Prismatic {
            axis: Vec2::X,
            limits: (0.0, 10.0)
        })
    );
    let t = world.get::<Transform>(arm).expect("transform");
    assert_eq!(t.translation, Vec3::new(0.1, -20.5, 1.0));
    assert!(matches!(
        world.get::<Shape>(hand),
        Some(Shape::Ellipse { .. })
    ));
    assert_eq!(
        world.get::<Fill>(arm),
        Some(&Fill(Color::srgba(0.9, 0.3, 0.2, 1.0)))
    );
    assert!(
        world
            .get::<inbetween_keyframes::TranslationTrack>(arm)
            .is_some()
    );
    assert_eq!(
        world
            .get::<inbetween_keyframes::RotationTrack>(arm)
            .map(|t| t.len()),
        Some(3)
    );
    assert_eq!(spawned.ik_chains.len(), 1);
    let chain = world.get::<IkChain>(spawned.ik_chains[0]).expect("chain");
    assert_eq!(
        (chain.root, chain.effector, chain.target),
        (arm, hand, spawned.shapes[&7])
    );
    assert_eq!(world.get::<SceneInfo>(root).map(|i| i.fps), Some(24));
}

#[test]
fn collect_of_spawn_is_identity_with_and_without_a_root() {
    let doc = common::sample();
    let mut world = World::new();
    spawn_scene(&mut world, &doc, None).expect("valid");
    assert_eq!(collect_scene(&mut world, &CollectSettings::like(&doc)), doc);

    let mut world = World::new();
    // Unrelated entities and shapes outside the root are not collected.
    world.spawn((ShapeId(1000), Shape::default()));
    let root = world.spawn(Transform::default()).id();
    spawn_scene(&mut world, &doc, Some(root)).expect("valid");
    assert_eq!(
        collect_scene(&mut world, &CollectSettings::like(&doc).below(root)),
        doc
    );
}

#[test]
fn collect_sees_edits() {
    let doc = common::sample();
    let mut world = World::new();
    let spawned = spawn_scene(&mut world, &doc, None).expect("valid");
    let arm = spawned.shapes[&1];
    // Rotating the Transform without updating RotationAngle: the quaternion's angle is used.
    world.get_mut::<Transform>(arm).expect("t").rotation = Quat::from_rotation_z(0.5);
    // While a rotation track animates the arm, its static rotation is the file's (the live
    // Transform holds a sampled pose); without the track, the edit is the static value.
    assert!(
        world
            .get::<inbetween_keyframes::RotationTrack>(arm)
            .is_some(),
        "the sample animates the arm's rotation"
    );
    let kept = collect_scene(&mut world, &CollectSettings::like(&doc));
    assert_eq!(
        kept.shapes[0].transform.rotation,
        doc.shapes[0].transform.rotation
    );
    world
        .entity_mut(arm)
        .remove::<inbetween_keyframes::RotationTrack>();
    world.entity_mut(spawned.shapes[&3]).remove::<ChildOf>();
    let out = collect_scene(&mut world, &CollectSettings::like(&doc));
    assert!((out.shapes[0].transform.rotation - 0.5).abs() < 1e-6);
    let hand = out.shape(3).expect("hand");
    assert_eq!(hand.parent, None);
    // The chain's effector is no longer below its root: the collected file says so.
    assert!(out.validate().is_err());
    // A full turn survives via RotationAngle.
    assert_eq!(
        out.shape(2).map(|s| s.transform.rotation),
        Some(std::f32::consts::TAU)
    );
}

#[test]
fn spawn_refuses_an_invalid_document() {
    let mut doc = common::sample();
    doc.shapes[0].parent = Some(3);
    let mut world = World::new();
    assert!(matches!(
        spawn_scene(&mut world, &doc, None),
        Err(SceneError::Invalid(_))
    ));
    assert_eq!(world.query::<&ShapeId>().iter(&world).count(), 0);
}

#[test]
fn collect_of_spawn_is_identity() {
    common::check(128, |doc| {
        let mut world = World::new();
        let root = world.spawn_empty().id();
        spawn_scene(&mut world, &doc, Some(root)).expect("valid");
        prop_assert_eq!(
            collect_scene(&mut world, &CollectSettings::like(&doc).below(root)),
            doc
        );
        Ok(())
    });
}

/// Format 1 to 2: every bundled example and a generated set of format-1 documents, read through the
/// migration and spawned, play at every frame what format 1 plays: each key's preset timing on its
/// own (`lerp(a, b, timing.apply(t))`, Oklab for fills), recomputed here from the format-1 text
/// with the frozen format-1 types (curved translation paths through the keyframes crate directly,
/// from format-1 keys with no handles).
mod migration_v1 {
    use bevy::prelude::*;
    use inbetween_curves::{Interpolate, PathKey, PathKind};
    use inbetween_format::migrate::v1;
    use inbetween_keyframes::{
        FillTrack, RotationTrack, ScaleTrack, Srgba, Timing, TranslationTiming, TranslationTrack,
        VerticesTrack,
    };
    use inbetween_scene::*;

    fn timing(t: v1::Timing) -> Timing {
        match t {
            v1::Timing::Step => Timing::Step,
            v1::Timing::Linear => Timing::Linear,
            v1::Timing::SineBlend => Timing::SineBlend,
            v1::Timing::Cubic => Timing::Cubic,
            v1::Timing::Ease(f) => Timing::Ease(f),
            v1::Timing::CubicBezier(c) => Timing::CubicBezier(c),
        }
    }

    /// Format 1's sampling of plain keys: hold before the first and after the last key, else the
    /// leaving key's timing between the two values.
    fn reference<T: Copy>(
        keys: &[v1::Key<T>],
        frame: f32,
        lerp: impl Fn(T, T, f32) -> T,
    ) -> Option<T> {
        let first = keys.first()?;
        if frame.is_nan() || frame <= first.frame as f32 {
            return Some(first.value);
        }
        let last = keys.last()?;
        if frame >= last.frame as f32 {
            return Some(last.value);
        }
        let i = keys.partition_point(|k| k.frame as f32 <= frame) - 1;
        let (a, b) = (&keys[i], &keys[i + 1]);
        if frame == a.frame as f32 {
            return Some(a.value);
        }
        let t = (frame - a.frame as f32) / (b.frame - a.frame) as f32;
        Some(lerp(a.value, b.value, timing(a.timing).apply(t)))
    }

    fn close(a: &[f32], b: &[f32], what: &str) {
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(b) {
            assert!(
                (x - y).abs() <= 1e-6 * (1.0 + y.abs()),
                "{what}: {a:?} vs {b:?}"
            );
        }
    }

    fn lerp2(a: [f32; 2], b: [f32; 2], t: f32) -> [f32; 2] {
        [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t]
    }

    /// Checks one format-1 text at every frame of its length (and a few past it).
    fn same_motion(name: &str, text: &str) {
        let old: v1::SceneFile = ron::from_str(text).expect("format 1");
        let doc = inbetween_format::parse(text).expect("migrates");
        assert_eq!(doc.format, inbetween_format::FORMAT);
        let mut world = World::new();
        let spawned = spawn_scene(&mut world, &doc, None).expect("spawns");
        for track in &old.tracks {
            let (shape, what) = match track {
                v1::TrackRecord::Translation { shape, .. } => (*shape, "translation"),
                v1::TrackRecord::Rotation { shape, .. } => (*shape, "rotation"),
                v1::TrackRecord::Scale { shape, .. } => (*shape, "scale"),
                v1::TrackRecord::Vertices { shape, .. } => (*shape, "vertices"),
                v1::TrackRecord::Fill { shape, .. } => (*shape, "fill"),
            };
            let e = world.entity(spawned.shapes[&shape]);
            for f in 0..old.frames + 3 {
                let frame = f as f32;
                let what = format!("{name}: {what} of shape {shape} at frame {f}");
                match track {
                    v1::TrackRecord::Translation {
                        path,
                        timing: mode,
                        keys,
                        handles,
                        ..
                    } => {
                        let got = e.get::<TranslationTrack>().unwrap().sample(frame).unwrap();
                        let plain = *path == PathKind::Linear
                            && matches!(mode, inbetween_format::TimingMode::ByKeyTimes);
                        let want = if plain {
                            reference(keys, frame, lerp2).unwrap()
                        } else {
                            // Curved paths and other modes: the keyframes crate on format-1 keys.
                            let keyed = inbetween_keyframes::Track::from_keys(
                                keys.iter().enumerate().map(|(i, k)| {
                                    let [hi, ho] = handles.get(i).copied().unwrap_or_default();
                                    inbetween_keyframes::Key::new(
                                        k.frame,
                                        PathKey {
                                            position: k.value.into(),
                                            handle_in: hi.into(),
                                            handle_out: ho.into(),
                                        },
                                        timing(k.timing),
                                    )
                                }),
                            )
                            .unwrap();
                            let mode = match mode {
                                inbetween_format::TimingMode::ByKeyTimes => {
                                    TranslationTiming::ByKeyTimes
                                }
                                inbetween_format::TimingMode::ConstantSpeed => {
                                    TranslationTiming::ConstantSpeed
                                }
                                inbetween_format::TimingMode::SpeedGraph(k) => {
                                    TranslationTiming::SpeedGraph(
                                        inbetween_keyframes::SpeedProfile::new(k.clone()).unwrap(),
                                    )
                                }
                            };
                            TranslationTrack::from_track(keyed)
                                .with_path_kind(*path)
                                .unwrap()
                                .with_timing_mode(mode)
                                .sample(frame)
                                .unwrap()
                                .to_array()
                        };
                        close(&got.to_array(), &want, &what);
                    }
                    v1::TrackRecord::Rotation { keys, .. } => {
                        let got = e.get::<RotationTrack>().unwrap().sample(frame).unwrap();
                        let want = reference(keys, frame, |a, b, t| a + (b - a) * t).unwrap();
                        close(&[got], &[want], &what);
                    }
                    v1::TrackRecord::Scale { keys, .. } => {
                        let got = e.get::<ScaleTrack>().unwrap().sample(frame).unwrap();
                        close(
                            &got.to_array(),
                            &reference(keys, frame, lerp2).unwrap(),
                            &what,
                        );
                    }
                    v1::TrackRecord::Vertices { keys, .. } => {
                        let got = e.get::<VerticesTrack>().unwrap().sample(frame).unwrap();
                        let want = reference(keys, frame, |a, b, t| {
                            core::array::from_fn(|i| lerp2(a[i], b[i], t))
                        })
                        .unwrap();
                        close(&got.map(|v| v.to_array()).concat(), &want.concat(), &what);
                    }
                    v1::TrackRecord::Fill { keys, .. } => {
                        let got = e.get::<FillTrack>().unwrap().sample(frame).unwrap();
                        let c = |v: [f32; 4]| Srgba::new(v[0], v[1], v[2], v[3]);
                        let want = reference(keys, frame, |a, b, t| {
                            let m = <Srgba as Interpolate>::lerp(c(a), c(b), t);
                            [m.r, m.g, m.b, m.a]
                        })
                        .unwrap();
                        close(&[got.r, got.g, got.b, got.a], &want, &what);
                    }
                }
            }
        }
    }

    #[test]
    fn bundled_examples_play_as_in_format_1() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/examples");
        let mut n = 0;
        for entry in std::fs::read_dir(dir).expect("examples") {
            let path = entry.expect("entry").path();
            if !path.to_string_lossy().ends_with(".inb.ron") {
                continue;
            }
            let text = std::fs::read_to_string(&path).expect("read");
            // The examples use nothing format 2 added, so as format 1 they are what format 1 wrote.
            let v1_text = text.replacen("format: 2,", "format: 1,", 1);
            assert_ne!(v1_text, text, "{}", path.display());
            same_motion(&path.display().to_string(), &v1_text);
            n += 1;
        }
        assert!(n >= 3, "{n} examples");
    }

    /// splitmix64.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }
        fn f(&mut self, lo: f32, hi: f32) -> f32 {
            let u = (self.next() >> 40) as f32 / (1u64 << 24) as f32;
            // Rounded to 1/64 so the text holds the value exactly.
            ((lo + (hi - lo) * u) * 64.0).round() / 64.0
        }
    }

    fn v1_timing(rng: &mut Rng) -> &'static str {
        [
            "",
            ", Step",
            ", SineBlend",
            ", Cubic",
            ", Ease(QuadraticInOut)",
            ", Ease(BackOut)",
            ", Ease(Steps(3, End))",
            ", CubicBezier((x1: 0.42, y1: 0.0, x2: 0.58, y2: 1.0))",
            ", CubicBezier((x1: 0.1, y1: 1.6, x2: 0.3, y2: -0.5))",
        ][(rng.next() % 9) as usize]
    }

    fn keys(rng: &mut Rng, value: &mut dyn FnMut(&mut Rng) -> String) -> String {
        let mut out = Vec::new();
        let mut frame = (rng.next() % 4) as u32;
        for _ in 0..1 + rng.next() % 7 {
            let v = value(rng);
            let t = v1_timing(rng);
            out.push(format!("({frame}, {v}{t})"));
            frame += 1 + (rng.next() % 15) as u32;
        }
        out.join(", ")
    }

    #[test]
    fn generated_format_1_documents_play_as_in_format_1() {
        let mut rng = Rng(2);
        for doc in 0..40 {
            let mut tracks = Vec::new();
            let pair = |r: &mut Rng| format!("({}, {})", r.f(-300.0, 300.0), r.f(-300.0, 300.0));
            let scale = |r: &mut Rng| format!("({}, {})", r.f(0.25, 3.0), r.f(0.25, 3.0));
            let path = [
                "Linear",
                "Linear",
                "Bezier",
                "Hermite",
                "CatmullRom(Centripetal)",
                "Cardinal(tension: 0.3)",
            ][(rng.next() % 6) as usize];
            let mode = ["ByKeyTimes", "ByKeyTimes", "ConstantSpeed"][(rng.next() % 3) as usize];
            tracks.push(format!(
                "Translation(shape: 1, path: {path}, timing: {mode}, keys: [{}])",
                keys(&mut rng, &mut |r| pair(r))
            ));
            tracks.push(format!(
                "Rotation(shape: 1, keys: [{}])",
                keys(&mut rng, &mut |r| format!("{}", r.f(-7.0, 7.0)))
            ));
            tracks.push(format!(
                "Scale(shape: 1, keys: [{}])",
                keys(&mut rng, &mut |r| scale(r))
            ));
            tracks.push(format!(
                "Vertices(shape: 1, keys: [{}])",
                keys(&mut rng, &mut |r| {
                    let v: Vec<String> = (0..4).map(|_| pair(r)).collect();
                    format!("({})", v.join(", "))
                })
            ));
            tracks.push(format!(
                "Fill(shape: 1, keys: [{}])",
                keys(&mut rng, &mut |r| format!(
                    "({}, {}, {}, {})",
                    r.f(0.0, 1.0),
                    r.f(0.0, 1.0),
                    r.f(0.0, 1.0),
                    r.f(0.0, 1.0)
                ))
            ));
            let text = format!(
                "(format: 1, page_size: (640.0, 480.0), fps: 24, frames: 60, shapes: [(id: 1, name: \"s\", \
                 parent: None, joint: None, transform: (translation: (0.0, 0.0), z: 0.0, rotation: 0.0, \
                 scale: (1.0, 1.0)), geometry: Quad(vertices: ((-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), \
                 (-1.0, 1.0))), fill: (0.5, 0.5, 0.5, 1.0))], tracks: [{}], ik: [])",
                tracks.join(", ")
            );
            same_motion(&format!("generated {doc}"), &text);
        }
    }
}
