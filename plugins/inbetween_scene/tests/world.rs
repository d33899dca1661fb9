//! Spawning documents into a `World` and collecting them back.

#[path = "../../inbetween_format/tests/format/common.rs"]
mod common;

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
        Some(2)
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
