//! Undo and redo over random command sequences: undo all returns the first document, redo all
//! the last one, compared as the whole file (shapes, links, keys, IK chains, settings).

use bevy::ecs::system::SystemState;
use bevy::prelude::*;
use inbetween::animation::{Channel, pose_of, tracks_of};
use inbetween::chains::chain_records;
use inbetween::document::{DocumentSettings, ShapeData, ShapeIndex, shape_view};
use inbetween::document_session::document_file;
use inbetween::history::{self, Change, EditorCommand, History};
use inbetween::selection::Selection;
use inbetween::tools::ShapeQuery;
use inbetween::tools::joint::link_command;
use inbetween_ik::Joint;
use inbetween_scene::SceneFile;
use inbetween_scene::schema::IkRecord;
use inbetween_shapes::{Shape, ShapeId};
use proptest::prelude::*;

/// A user edit, resolved against the document when it runs.
#[derive(Clone, Debug)]
enum Edit {
    Create {
        x: f32,
        y: f32,
        w: f32,
        h: f32,
        ellipse: bool,
    },
    Move {
        pick: usize,
        dx: f32,
        dy: f32,
    },
    Rotate {
        pick: usize,
        angle: f32,
    },
    Recolour {
        pick: usize,
        r: f32,
    },
    Reshape {
        pick: usize,
        dx: f32,
    },
    Rename {
        pick: usize,
        name: String,
    },
    Delete {
        pick: usize,
    },
    Link {
        child: usize,
        parent: usize,
    },
    Key {
        pick: usize,
        frame: u32,
    },
    Chain {
        effector: usize,
        target: usize,
    },
    Timing {
        fps: u32,
        frames: u32,
    },
}

fn edit() -> impl Strategy<Value = Edit> {
    let coord = -500.0f32..500.0;
    prop_oneof![
        1 => (
            coord.clone(),
            coord.clone(),
            1.0f32..300.0,
            1.0f32..300.0,
            any::<bool>()
        )
            .prop_map(|(x, y, w, h, ellipse)| Edit::Create {
                x,
                y,
                w,
                h,
                ellipse
            }),
        1 => (any::<usize>(), coord.clone(), coord.clone()).prop_map(|(pick, dx, dy)| Edit::Move {
            pick,
            dx,
            dy
        }),
        1 => (any::<usize>(), -7.0f32..7.0).prop_map(|(pick, angle)| Edit::Rotate { pick, angle }),
        1 => (any::<usize>(), 0.0f32..1.0).prop_map(|(pick, r)| Edit::Recolour { pick, r }),
        1 => (any::<usize>(), -50.0f32..50.0).prop_map(|(pick, dx)| Edit::Reshape { pick, dx }),
        1 => (any::<usize>(), "[a-z]{1,8}").prop_map(|(pick, name)| Edit::Rename { pick, name }),
        1 => any::<usize>().prop_map(|pick| Edit::Delete { pick }),
        3 => (any::<usize>(), any::<usize>()).prop_map(|(child, parent)| Edit::Link { child, parent }),
        1 => (any::<usize>(), 0u32..48).prop_map(|(pick, frame)| Edit::Key { pick, frame }),
        3 => (any::<usize>(), any::<usize>())
            .prop_map(|(effector, target)| Edit::Chain { effector, target }),
        1 => (1u32..=240, 1u32..500).prop_map(|(fps, frames)| Edit::Timing { fps, frames }),
    ]
}

fn world() -> World {
    let mut world = World::new();
    world.init_resource::<ShapeIndex>();
    world.init_resource::<Selection>();
    world.init_resource::<History>();
    world.init_resource::<DocumentSettings>();
    world
}

/// The whole document as the file's records.
fn document(world: &mut World) -> SceneFile {
    document_file(world)
}

fn shapes(world: &mut World) -> Vec<ShapeData> {
    let mut ids: Vec<ShapeId> = world.query::<&ShapeId>().iter(world).copied().collect();
    ids.sort();
    ids.into_iter()
        .filter_map(|id| shape_view(world, id))
        .collect()
}

fn entity(world: &World, id: ShapeId) -> Option<Entity> {
    world.resource::<ShapeIndex>().get(id)
}

fn command(world: &mut World, edit: &Edit) -> Option<EditorCommand> {
    let shapes = shapes(world);
    let pick = |i: usize| (!shapes.is_empty()).then(|| shapes[i % shapes.len()].clone());
    Some(match edit {
        Edit::Create {
            x,
            y,
            w,
            h,
            ellipse,
        } => {
            let id = world.resource_mut::<ShapeIndex>().allocate();
            let size = Vec2::new(*w, *h);
            EditorCommand::CreateShape(
                ShapeData {
                    id,
                    name: format!("shape {}", id.0),
                    transform: Transform::from_xyz(*x, *y, id.0 as f32),
                    shape: if *ellipse {
                        Shape::ellipse(size)
                    } else {
                        Shape::rectangle(size)
                    },
                    fill: Color::WHITE,
                }
                .to_record(),
            )
        }
        Edit::Move { pick: i, dx, dy } => {
            let s = pick(*i)?;
            let mut after = s.transform;
            after.translation += Vec3::new(*dx, *dy, 0.0);
            EditorCommand::SetTransforms(vec![Change {
                id: s.id,
                before: s.transform,
                after,
            }])
        }
        Edit::Rotate { pick: i, angle } => {
            let s = pick(*i)?;
            let mut after = s.transform;
            after.rotation = Quat::from_rotation_z(*angle);
            EditorCommand::SetTransforms(vec![Change {
                id: s.id,
                before: s.transform,
                after,
            }])
        }
        Edit::Recolour { pick: i, r } => {
            let s = pick(*i)?;
            EditorCommand::SetFills(vec![Change {
                id: s.id,
                before: s.fill,
                after: Color::srgb(*r, 0.5, 0.5),
            }])
        }
        Edit::Reshape { pick: i, dx } => {
            let s = pick(*i)?;
            let after = s.shape.translated(Vec2::new(*dx, 0.0));
            EditorCommand::Group {
                label: "Move Pivot".into(),
                commands: vec![EditorCommand::SetShapes(vec![Change {
                    id: s.id,
                    before: s.shape.clone(),
                    after,
                }])],
            }
        }
        Edit::Rename { pick: i, name } => {
            let s = pick(*i)?;
            EditorCommand::Rename(Change {
                id: s.id,
                before: s.name.clone(),
                after: name.clone(),
            })
        }
        Edit::Delete { pick: i } => {
            let s = pick(*i)?;
            EditorCommand::DeleteShapes {
                ids: vec![s.id],
                deleted: Vec::new(),
                chains: Vec::new(),
            }
        }
        Edit::Link { child, parent } => {
            let (c, p) = (pick(*child)?, pick(*parent)?);
            let (c, p) = (entity(world, c.id)?, entity(world, p.id)?);
            // The joint tool's own command (it may be refused: a cycle or a self-link).
            let mut state: SystemState<(ShapeQuery, Query<&Joint>)> = SystemState::new(world);
            let (shapes, joints) = state.get(world).ok()?;
            let command = link_command(&shapes, &joints, c, p)?;
            let mut probe = command.clone();
            // Only edits that apply are recorded; a refused one leaves the world as it was.
            probe.apply(world).ok()?;
            probe.revert(world).ok()?;
            command
        }
        Edit::Key { pick: i, frame } => {
            let s = pick(*i)?;
            let e = entity(world, s.id)?;
            let before = tracks_of(world, e);
            let mut after = before.clone();
            let pose = pose_of(world, s.id)?;
            after.record(*frame, &pose, &Channel::all());
            (after != before).then_some(EditorCommand::SetTracks(vec![Change {
                id: s.id,
                before,
                after,
            }]))?
        }
        Edit::Chain { effector, target } => {
            // The effector is one of the shapes that hang from a parent.
            let linked: Vec<&ShapeData> = shapes
                .iter()
                .filter(|s| entity(world, s.id).is_some_and(|e| world.get::<ChildOf>(e).is_some()))
                .collect();
            let eff = (*linked.get(effector % linked.len().max(1))?).clone();
            // The effector's top-level ancestor is the root; the target is none of its joints.
            let mut root = entity(world, eff.id)?;
            let mut joints = vec![eff.id];
            while let Some(p) = world.get::<ChildOf>(root).map(ChildOf::parent) {
                root = p;
                joints.extend(world.get::<ShapeId>(p).copied());
            }
            let targets: Vec<&ShapeData> =
                shapes.iter().filter(|s| !joints.contains(&s.id)).collect();
            let target = (*targets.get(target % targets.len().max(1))?).clone();
            let root = *world.get::<ShapeId>(root)?;
            let before = chain_records(world);
            let mut after = before.clone();
            after.push(IkRecord {
                root: root.0,
                effector: eff.id.0,
                target: target.id.0,
                solver: Default::default(),
                tolerance: 0.5,
                max_iterations: 20,
                pinned_root: true,
            });
            let command = EditorCommand::SetIkChains { before, after };
            let mut probe = command.clone();
            probe.apply(world).ok()?;
            probe.revert(world).ok()?;
            command
        }
        Edit::Timing { fps, frames } => {
            let s = world.resource::<DocumentSettings>();
            EditorCommand::SetTiming {
                before: (s.fps, s.frames),
                after: (*fps, *frames),
            }
        }
    })
}

thread_local! {
    /// The kinds of edit that applied, across the cases of the property test.
    static APPLIED: std::cell::RefCell<Vec<std::mem::Discriminant<Edit>>> = const { std::cell::RefCell::new(Vec::new()) };
}

proptest! {
    // A fixed seed: the same cases every run, so the coverage check below is not left to chance.
    #![proptest_config(ProptestConfig {
        cases: 64,
        rng_seed: proptest::test_runner::RngSeed::Fixed(2026),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn undo_all_and_redo_all(edits in proptest::collection::vec(edit(), 1..40)) {
        let mut world = world();
        // The document after each recorded edit, the first one before any.
        let mut documents = vec![document(&mut world)];
        for e in &edits {
            if let Some(c) = command(&mut world, e) {
                history::execute(&mut world, c).expect("a valid edit applies");
                APPLIED.with(|a| a.borrow_mut().push(std::mem::discriminant(e)));
                documents.push(document(&mut world));
            }
        }
        let steps = world.resource::<History>().len();
        prop_assert_eq!(steps + 1, documents.len());
        // Each undo goes back exactly one document, each redo forward one.
        for k in (0..steps).rev() {
            prop_assert!(history::undo(&mut world));
            prop_assert_eq!(&document(&mut world), &documents[k], "undo to step {}", k);
        }
        prop_assert!(!history::undo(&mut world));
        for (k, expected) in documents.iter().enumerate().skip(1) {
            prop_assert!(history::redo(&mut world));
            prop_assert_eq!(&document(&mut world), expected, "redo to step {}", k);
        }
    }
}

#[test]
fn the_history_is_capped() {
    let mut world = world();
    world.resource_mut::<History>().cap = 10;
    for _ in 0..25 {
        let c = command(
            &mut world,
            &Edit::Create {
                x: 0.0,
                y: 0.0,
                w: 5.0,
                h: 5.0,
                ellipse: false,
            },
        )
        .expect("create");
        history::execute(&mut world, c).expect("applies");
    }
    assert_eq!(world.resource::<History>().len(), 10);
    let mut undone = 0;
    while history::undo(&mut world) {
        undone += 1;
    }
    assert_eq!(undone, 10);
    assert_eq!(
        shapes(&mut world).len(),
        15,
        "the oldest entries are kept in the document, not the history"
    );
    assert!(world.resource::<History>().is_dirty());
}

#[test]
fn the_property_test_exercises_every_kind_of_edit() {
    // The property holds only if the edits it makes apply; run it and check they did.
    APPLIED.with(|a| a.borrow_mut().clear());
    undo_all_and_redo_all();
    let applied = APPLIED.with(|a| a.borrow().clone());
    let kinds = [
        Edit::Create {
            x: 0.0,
            y: 0.0,
            w: 1.0,
            h: 1.0,
            ellipse: false,
        },
        Edit::Move {
            pick: 0,
            dx: 0.0,
            dy: 0.0,
        },
        Edit::Delete { pick: 0 },
        Edit::Link {
            child: 0,
            parent: 0,
        },
        Edit::Key { pick: 0, frame: 0 },
        Edit::Chain {
            effector: 0,
            target: 0,
        },
        Edit::Timing { fps: 1, frames: 1 },
    ];
    for kind in &kinds {
        let n = applied
            .iter()
            .filter(|d| **d == std::mem::discriminant(kind))
            .count();
        assert!(n >= 3, "{kind:?} applied {n} times in the property test");
    }
}
