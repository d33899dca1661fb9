//! A game's batched character (`DrawBatched` on its root) draws what its parts show: at every
//! frame of every clip the batch's vertices are the parts' world vertices in draw order, with
//! their tints; a hidden part leaves it; unbatched, the parts draw themselves again.

use std::path::Path;

use bevy::mesh::VertexAttributeValues;
use bevy::prelude::*;
use inbetween_keyframes::player::ClipPlayer;
use inbetween_shapes::{
    BatchMesh, DrawBatched, Fill, InBatch, Opacity, Shape, ShapeId, ShapeMaterial,
};

use crate::equals_game::{game_with, hand_clock};

/// What the parts show, laid out as the batch must lay them: per vertex, its position in the
/// root's space and its tint, parts by (world z, id).
fn expected(world: &mut World, root: Entity) -> Vec<([f32; 2], [f32; 4])> {
    let from_root = world
        .get::<GlobalTransform>(root)
        .expect("root")
        .affine()
        .inverse();
    let mut q = world.query::<(
        &ShapeId,
        &GlobalTransform,
        &Shape,
        &Fill,
        Option<&Opacity>,
        &InheritedVisibility,
    )>();
    let mut parts: Vec<_> = q
        .iter(world)
        .filter(|(.., visible)| visible.get())
        .map(|(id, g, shape, fill, opacity, _)| {
            let tint = LinearRgba::from(Opacity::apply(opacity, fill.0)).to_f32_array();
            (
                g.translation().z,
                id.0,
                from_root * g.affine(),
                shape.clone(),
                tint,
            )
        })
        .collect();
    parts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    parts
        .into_iter()
        .flat_map(|(_, _, to_root, shape, tint)| {
            shape.triangulate().0.into_iter().map(move |p| {
                let at = to_root.transform_point3(p.extend(0.0));
                ([at.x, at.y], tint)
            })
        })
        .collect()
}

/// The batch's vertices, runs in order.
fn drawn(world: &mut World) -> Vec<([f32; 2], [f32; 4])> {
    let mut q = world.query::<(&BatchMesh, &Mesh2d)>();
    let mut runs: Vec<(usize, Handle<Mesh>)> =
        q.iter(world).map(|(b, m)| (b.run, m.0.clone())).collect();
    runs.sort_by_key(|r| r.0);
    let meshes = world.resource::<Assets<Mesh>>();
    runs.iter()
        .flat_map(|(_, handle)| {
            let mesh = meshes.get(handle).expect("the batch's mesh");
            let Some(VertexAttributeValues::Float32x3(positions)) =
                mesh.attribute(Mesh::ATTRIBUTE_POSITION)
            else {
                panic!("positions");
            };
            let Some(VertexAttributeValues::Float32x4(colors)) =
                mesh.attribute(Mesh::ATTRIBUTE_COLOR)
            else {
                panic!("colours");
            };
            positions
                .iter()
                .zip(colors)
                .map(|(p, c)| ([p[0], p[1]], *c))
                .collect::<Vec<_>>()
        })
        .collect()
}

/// The bundled cut-out character.
fn pip() -> inbetween_scene::SceneFile {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/examples/cutout/pip.inb.ron");
    inbetween_scene::read_file(&path).expect("Pip")
}

/// The game's one batched root.
fn batched_root(game: &mut App) -> Entity {
    let world = game.world_mut();
    let mut q = world.query_filtered::<Entity, With<DrawBatched>>();
    q.single(world).expect("one root")
}

/// The part called `name`, and how many vertices it draws.
fn part(game: &mut App, name: &str) -> (Entity, usize) {
    let world = game.world_mut();
    let mut q = world.query::<(Entity, &Name, &Shape)>();
    q.iter(world)
        .find(|(_, n, _)| n.as_str() == name)
        .map(|(e, _, shape)| (e, shape.triangulate().0.len()))
        .unwrap_or_else(|| panic!("no part {name}"))
}

fn assert_same(want: &[([f32; 2], [f32; 4])], got: &[([f32; 2], [f32; 4])], at: &str) {
    assert_eq!(want.len(), got.len(), "{at}: vertex count");
    for (i, (w, g)) in want.iter().zip(got).enumerate() {
        let close = |a: &[f32], b: &[f32]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-3);
        assert!(
            close(&w.0, &g.0) && close(&w.1, &g.1),
            "{at}: vertex {i}: want {w:?}, drawn {g:?}"
        );
    }
}

#[test]
fn a_batched_character_draws_what_its_parts_show_at_every_frame() {
    let doc = pip();
    let clips: Vec<(String, u32)> = doc
        .clip_views()
        .iter()
        .map(|c| (c.name.to_owned(), c.frames))
        .collect();
    for (name, frames) in clips {
        let mut game = game_with(&doc, (ClipPlayer::playing(name.clone()), DrawBatched));
        hand_clock(&mut game);
        game.insert_resource(bevy::time::TimeUpdateStrategy::ManualDuration(
            std::time::Duration::from_secs_f64(1.0 / f64::from(doc.fps)),
        ));
        let root = {
            let mut q = game
                .world_mut()
                .query_filtered::<Entity, With<DrawBatched>>();
            q.single(game.world()).expect("one root")
        };
        let mut seen = Vec::new();
        for frame in 0..frames + 3 {
            game.update();
            let want = expected(game.world_mut(), root);
            if want.is_empty() {
                continue; // the scene spawns on the first update
            }
            assert_same(
                &want,
                &drawn(game.world_mut()),
                &format!("{name} frame {frame}"),
            );
            seen.push(want);
        }
        assert!(seen.len() >= frames as usize, "{name}: drawn every frame");
        if name == "walk" {
            assert!(
                seen.windows(2).any(|w| w[0] != w[1]),
                "the walk moves the batch"
            );
        }
        // The parts draw in the batch only.
        let world = game.world_mut();
        let mut q = world.query_filtered::<(Has<Mesh2d>, Has<InBatch>), With<ShapeId>>();
        assert!(q.iter(world).all(|(mesh, batched)| !mesh && batched));
    }
}

#[test]
fn a_hidden_part_leaves_the_batch_and_unbatched_parts_draw_again() {
    let doc = pip();
    let mut game = game_with(&doc, DrawBatched);
    hand_clock(&mut game);
    game.world_mut()
        .query_filtered::<&mut Transform, With<DrawBatched>>()
        .single_mut(game.world_mut())
        .expect("one root")
        .translation = Vec3::new(30.0, -20.0, 2.0);
    game.update();
    // The update that spawned the scene drew it: its batch is visible and placed at once (it
    // came after this update's propagation).
    {
        let world = game.world_mut();
        let root_global = *world
            .query_filtered::<&GlobalTransform, With<DrawBatched>>()
            .single(world)
            .expect("one root");
        let mut q = world.query::<(&BatchMesh, &InheritedVisibility, &GlobalTransform)>();
        let batches: Vec<_> = q.iter(world).collect();
        assert!(!batches.is_empty(), "a batch on the first update");
        for (_, visible, global) in batches {
            assert!(visible.get(), "visible on its first frame");
            assert_eq!(*global, root_global, "at the root on its first frame");
        }
    }
    game.update();
    let root = batched_root(&mut game);
    let all = drawn(game.world_mut()).len();
    assert!(all > 0);
    let head = part(&mut game, "head");
    game.world_mut()
        .entity_mut(head.0)
        .insert(Visibility::Hidden);
    game.update();
    let hidden = drawn(game.world_mut());
    assert!(
        hidden.len() <= all - head.1,
        "the head and what hangs from it leave the batch: {all} -> {}",
        hidden.len()
    );
    assert_same(&expected(game.world_mut(), root), &hidden, "head hidden");
    // Unbatched: in the same update the batch goes and every part has its own mesh and
    // material again (no frame draws nothing).
    game.world_mut().entity_mut(root).remove::<DrawBatched>();
    game.update();
    let world = game.world_mut();
    let mut q = world.query::<&BatchMesh>();
    assert_eq!(q.iter(world).count(), 0, "the batch meshes are gone");
    let mut q = world.query_filtered::<(
        Has<Mesh2d>,
        Has<MeshMaterial2d<ShapeMaterial>>,
        Has<InBatch>,
    ), With<ShapeId>>();
    assert!(
        q.iter(world)
            .all(|(mesh, material, batched)| mesh && material && !batched)
    );
}

#[test]
fn a_part_added_later_joins_the_batch_and_one_moved_out_draws_itself() {
    let doc = pip();
    let mut game = game_with(&doc, DrawBatched);
    hand_clock(&mut game);
    game.update();
    game.update();
    let root = batched_root(&mut game);
    let before = drawn(game.world_mut()).len();
    // A patch on the torso, spawned while the batch stands.
    let (torso, _) = part(&mut game, "torso");
    let patch = game
        .world_mut()
        .spawn((
            ShapeId(999),
            Shape::rectangle(Vec2::new(10.0, 10.0)),
            Fill(Color::srgb(1.0, 0.0, 0.0)),
            Transform::from_xyz(0.0, 0.0, 5.0),
            ChildOf(torso),
        ))
        .id();
    game.update();
    let with_patch = drawn(game.world_mut());
    assert_eq!(
        with_patch.len(),
        before + 4,
        "the patch's four vertices join"
    );
    assert_same(
        &expected(game.world_mut(), root),
        &with_patch,
        "patch added",
    );
    assert!(game.world().get::<InBatch>(patch).is_some());
    // Moved out from under the root: it leaves the batch and draws itself.
    let elsewhere = game
        .world_mut()
        .spawn((Transform::default(), Visibility::default()))
        .id();
    game.world_mut()
        .entity_mut(patch)
        .insert(ChildOf(elsewhere));
    // In the same update (no frame without it).
    game.update();
    assert_eq!(
        drawn(game.world_mut()).len(),
        before,
        "the batch is Pip again"
    );
    let world = game.world();
    assert!(world.get::<InBatch>(patch).is_none());
    assert!(
        world.get::<Mesh2d>(patch).is_some(),
        "the patch has its own mesh"
    );
    assert!(world.get::<MeshMaterial2d<ShapeMaterial>>(patch).is_some());
    // A batched root under a part (a prop in the hand) draws its own shapes; the character's
    // batch leaves them out.
    let prop = game
        .world_mut()
        .spawn((Transform::default(), DrawBatched, ChildOf(torso)))
        .id();
    game.world_mut().spawn((
        ShapeId(1000),
        Shape::rectangle(Vec2::new(4.0, 4.0)),
        Fill(Color::WHITE),
        Transform::default(),
        ChildOf(prop),
    ));
    game.update();
    game.update();
    assert_eq!(
        drawn(game.world_mut()).len() - before,
        4,
        "Pip's batch and the prop's"
    );
    let world = game.world_mut();
    let mut q = world.query::<(&BatchMesh, &ChildOf)>();
    let owners: Vec<Entity> = q.iter(world).map(|(_, c)| c.parent()).collect();
    assert_eq!(owners.len(), 2);
    assert!(owners.contains(&root) && owners.contains(&prop));
    let pip = world
        .get::<inbetween_shapes::Batches>(root)
        .expect("Pip's batches");
    assert_eq!(pip.parts.len(), doc.shapes.len(), "the prop is not Pip's");
}

#[test]
fn a_part_whose_image_is_not_there_yet_draws_nothing_and_holds_back_no_other() {
    let doc = pip();
    let mut game = game_with(&doc, DrawBatched);
    hand_clock(&mut game);
    game.update();
    game.update();
    let all = drawn(game.world_mut()).len();
    let (head, corners) = part(&mut game, "head");
    // The head's image is still loading: its handle names nothing yet.
    let handle = game.world().resource::<Assets<Image>>().reserve_handle();
    game.world_mut()
        .entity_mut(head)
        .insert(inbetween_shapes::PartTexture::whole(handle.clone()));
    game.update();
    assert_eq!(
        drawn(game.world_mut()).len(),
        all - corners,
        "the head waits; every other part draws"
    );
    // It arrives: the head draws, in a run of its texture.
    game.world_mut()
        .resource_mut::<Assets<Image>>()
        .insert(handle.id(), Image::default())
        .expect("inserted");
    game.update();
    assert_eq!(drawn(game.world_mut()).len(), all);
    let world = game.world_mut();
    let mut q = world.query::<&MeshMaterial2d<inbetween_shapes::BatchMaterial>>();
    let textures: Vec<_> = q
        .iter(world)
        .filter_map(|m| {
            world
                .resource::<Assets<inbetween_shapes::BatchMaterial>>()
                .get(&m.0)
                .and_then(|m| m.texture.clone())
        })
        .collect();
    assert!(textures.contains(&handle), "a run shows the head's image");
}

#[test]
fn a_batch_is_seen_by_the_cameras_that_see_its_root() {
    use bevy::camera::visibility::RenderLayers;
    let doc = pip();
    let mut game = game_with(&doc, (DrawBatched, RenderLayers::layer(1)));
    hand_clock(&mut game);
    game.update();
    let layers = |game: &mut App| -> Vec<Option<RenderLayers>> {
        let world = game.world_mut();
        let mut q = world.query_filtered::<Option<&RenderLayers>, With<BatchMesh>>();
        q.iter(world).map(|l| l.cloned()).collect()
    };
    let first = layers(&mut game);
    assert!(!first.is_empty());
    assert!(
        first.iter().all(|l| *l == Some(RenderLayers::layer(1))),
        "on its first update: {first:?}"
    );
    let root = batched_root(&mut game);
    game.world_mut()
        .entity_mut(root)
        .insert(RenderLayers::layer(2));
    game.update();
    assert!(
        layers(&mut game)
            .iter()
            .all(|l| *l == Some(RenderLayers::layer(2)))
    );
    game.world_mut().entity_mut(root).remove::<RenderLayers>();
    game.update();
    assert!(layers(&mut game).iter().all(Option::is_none));
}
