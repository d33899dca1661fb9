//! The player's transforms, composed by the player: while a character is posed (on all threads),
//! each shape it poses gets its local `Transform` (the channels that are part of one applied to
//! the shape's own) and its `GlobalTransform`, its parent's times its local
//! (`GlobalTransform::mul_transform`, the product Bevy's propagation takes); one parallel pass
//! then writes both. Bevy's propagation has nothing left to do for them: a character is posed
//! and placed in one walk of its shapes, parents first (Spine's `updateWorldTransform`), and its
//! shapes stay Bevy entities with Bevy's transforms.
//!
//! So a posed shape's `Transform` is written without flagging it changed (a flag would make
//! Bevy mark and walk the character again); its `GlobalTransform` is flagged when it changes,
//! and its `Transform` too when its depth (draw order) changes. What the player does not pose
//! under a posed shape (a prop in a hand, a character of its own) has its `Transform` flagged
//! each update, so Bevy's propagation carries it from the world transform written here; a
//! shape moved after the player (IK) is flagged as usual and Bevy recomputes its branch; a
//! character whose root (or anything above it) moved is recomputed by Bevy whole, from the same
//! locals. Each posed shape names its player with [`PosedBy`]; per-shape sampling leaves such
//! shapes to their player.
//!
//! A walk starts from the locals it wrote the update before rather than looking each shape up
//! (the lookup cost more than the rest of composing); the write pass, which reads the shapes in
//! table order, catches a local something else wrote by its change tick
//! ([`write_posed_transforms`]).

use bevy::ecs::lifecycle::HookContext;
use bevy::ecs::world::DeferredWorld;
use bevy::prelude::*;

use super::pose::Layout;

/// On a shape a [`super::ClipPlayer`] poses: the player's entity and the shape's place in its
/// walk. Removed when the player is taken off or despawned, or stops posing the shape. A shape
/// is posed by one player: the last one to claim it.
///
/// The player writes such a shape's `Transform` and `GlobalTransform` itself, after Bevy's
/// propagation would have: `Changed<GlobalTransform>` marks a shape it moved, while its
/// `Transform` is flagged changed only when its depth (draw order) changes. Per-shape sampling
/// (the shape's own tracks) leaves it to the player.
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq)]
#[relationship(relationship_target = PosedParts)]
pub struct PosedBy {
    #[relationship]
    player: Entity,
    index: u32,
}

impl PosedBy {
    /// The entity of the player that poses this shape.
    pub fn player(&self) -> Entity {
        self.player
    }
}

/// On a player's entity: the shapes it poses ([`PosedBy`]).
#[derive(Component, Debug, Default)]
#[relationship_target(relationship = PosedBy)]
pub struct PosedParts(Vec<Entity>);

/// Hands a player's shapes back (to per-shape sampling) when its [`super::ClipPlayer`] is taken
/// off or its entity despawned.
pub(super) fn release_shapes(mut world: DeferredWorld, context: HookContext) {
    world
        .commands()
        .entity(context.entity)
        .try_remove::<PosedParts>();
}

/// Where a posed shape's parent's world transform comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Parent {
    /// A shape earlier in the walk.
    Posed(usize),
    /// An entity the player does not pose (the scene root).
    Other(Entity),
    /// None: the shape is at the top of the world.
    Top,
}

/// One shape of the walk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Node {
    pub entity: Entity,
    pub slot: usize,
    pub parent: Parent,
}

/// A player's shapes in walk order (every parent before its children), what they carry, and
/// their transforms this update.
#[derive(Debug, Default, Clone)]
pub(super) struct PoseTree {
    pub nodes: Vec<Node>,
    /// Children of posed shapes that the player does not pose.
    pub carried: Vec<Entity>,
    /// Per node: its local and world transforms this update.
    pub world: Vec<(Transform, GlobalTransform)>,
    /// The other channels: `(shape, place)`, a shape's places together.
    pub writes: Vec<(Entity, usize)>,
    /// Of those, the ones whose numbers changed this update, to write.
    pub due: Vec<(Entity, usize)>,
    /// The numbers last written of the other channels (NaN: not yet).
    pub shown: Vec<f32>,
    /// Made anew this update: its shapes are named and placed by [`name_and_place`].
    pub fresh: bool,
    /// Shapes the walk had before it was made anew, to hand back unless it still has them.
    pub released: Vec<Entity>,
    /// Set when something else wrote one of its shapes' local transforms: the next update reads
    /// them all anew instead of starting from the ones it wrote.
    pub reread: Flag,
}

/// A flag a parallel pass can raise through a shared reference.
#[derive(Debug, Default)]
pub(super) struct Flag(std::sync::atomic::AtomicBool);

impl Flag {
    fn raise(&self) {
        self.0.store(true, std::sync::atomic::Ordering::Relaxed);
    }
    /// Whether it was raised, lowering it.
    fn take(&self) -> bool {
        self.0.swap(false, std::sync::atomic::Ordering::Relaxed)
    }
}

impl Clone for Flag {
    fn clone(&self) -> Self {
        Flag(std::sync::atomic::AtomicBool::new(
            self.0.load(std::sync::atomic::Ordering::Relaxed),
        ))
    }
}

/// What [`PoseTree::rebuild`] reads of the world.
pub(super) struct Lookups<'a, 'w, 's> {
    pub locals: &'a Query<'w, 's, &'static Transform>,
    pub parents: &'a Query<'w, 's, &'static ChildOf>,
    pub children: &'a Query<'w, 's, &'static Children>,
}

impl PoseTree {
    /// Makes the walk of `clips`' shapes anew ([`walk`]) and lists the other channels to write,
    /// all to be shown anew; [`name_and_place`] then names its shapes (and hands back those it no
    /// longer has). `numbers`: the length of the player's pose.
    pub fn rebuild(&mut self, clips: &super::Clips, numbers: usize, world: &Lookups) {
        let (nodes, carried) = walk(
            &clips.targets,
            |e| world.locals.contains(e),
            |e| world.parents.get(e).ok().map(ChildOf::parent),
            |e| {
                world
                    .children
                    .get(e)
                    .map(|c| c.to_vec())
                    .unwrap_or_default()
            },
        );
        // `name_and_place` drains it the same update.
        self.released.extend(self.nodes.iter().map(|n| n.entity));
        self.fresh = true;
        let layout = clips.library.layout();
        self.writes = (layout.places.iter().enumerate())
            .filter(|(_, p)| p.transform.is_none())
            .filter_map(|(i, p)| Some((clips.targets.get(p.slot).copied().flatten()?, i)))
            .collect();
        self.nodes = nodes;
        self.carried = carried;
        self.shown = vec![f32::NAN; numbers];
    }

    /// Whether the walk goes through an entity of `touched` (whose parent or children changed):
    /// one of its shapes, or a child of one it carries.
    pub fn touches(&self, touched: &std::collections::HashSet<Entity>) -> bool {
        !touched.is_empty()
            && (self.nodes.iter().any(|n| touched.contains(&n.entity))
                || self.carried.iter().any(|c| touched.contains(c)))
    }

    /// Which of the other channels (`writes`) to write: those whose numbers changed since they
    /// were last written (as a shape's own track writes only when its value may have changed),
    /// so that a stepped channel (an image swap) costs nothing between its keys.
    pub fn find_due(&mut self, layout: &Layout, numbers: &[f32]) {
        self.due.clear();
        for &(shape, i) in &self.writes {
            let Some(place) = layout.places.get(i) else {
                continue;
            };
            let range = place.offset..place.offset + place.len;
            let (Some(now), Some(was)) = (numbers.get(range.clone()), self.shown.get_mut(range))
            else {
                continue;
            };
            if now
                .iter()
                .zip(was.iter())
                .any(|(a, b)| a.to_bits() != b.to_bits())
            {
                was.copy_from_slice(now);
                self.due.push((shape, i));
            }
        }
    }
}

/// The walk of `targets` (a slot's entity, `None` when not spawned): the targets that have a
/// `Transform`, parents before children, each with where its parent's world transform comes
/// from, and the children of targets that are not targets.
pub(super) fn walk(
    targets: &[Option<Entity>],
    has_transform: impl Fn(Entity) -> bool,
    parent_of: impl Fn(Entity) -> Option<Entity>,
    children_of: impl Fn(Entity) -> Vec<Entity>,
) -> (Vec<Node>, Vec<Entity>) {
    let mut slots: std::collections::HashMap<Entity, usize> = Default::default();
    for (slot, e) in targets.iter().enumerate() {
        if let Some(e) = *e
            && has_transform(e)
        {
            slots.entry(e).or_insert(slot);
        }
    }
    // Depth among the targets: how many targets are above it (at most all of them, so a broken
    // hierarchy cannot loop).
    let depth = |e: Entity| {
        let mut d = 0;
        let mut at = e;
        while d <= slots.len() {
            match parent_of(at) {
                Some(p) if slots.contains_key(&p) => {
                    d += 1;
                    at = p;
                }
                _ => break,
            }
        }
        d
    };
    let mut order: Vec<(usize, usize, Entity)> = slots
        .iter()
        .map(|(&e, &slot)| (depth(e), slot, e))
        .collect();
    order.sort_unstable();
    let index: std::collections::HashMap<Entity, usize> = order
        .iter()
        .enumerate()
        .map(|(i, &(_, _, e))| (e, i))
        .collect();
    let mut nodes = Vec::with_capacity(order.len());
    let mut carried = Vec::new();
    for &(_, slot, entity) in &order {
        let parent = match parent_of(entity) {
            Some(p) => match index.get(&p) {
                Some(&i) if i < nodes.len() => Parent::Posed(i),
                // Not posed (or, in a broken hierarchy, a cycle among targets): its world as
                // Bevy has it.
                _ => Parent::Other(p),
            },
            None => Parent::Top,
        };
        nodes.push(Node {
            entity,
            slot,
            parent,
        });
        carried.extend(
            children_of(entity)
                .into_iter()
                .filter(|c| !index.contains_key(c)),
        );
    }
    (nodes, carried)
}

/// The pose's transform channels of the shape in `slot` shown on its local transform.
fn show_transform(local: &mut Transform, layout: &Layout, slot: usize, numbers: &[f32]) {
    for &i in layout.transform_places.get(slot).into_iter().flatten() {
        if let Some(place) = layout.places.get(i)
            && let (Some(show), Some(values)) = (
                place.transform,
                numbers.get(place.offset..place.offset + place.len),
            )
        {
            show(local, values);
        }
    }
}

/// Each node's local transform (its own with the pose's transform channels applied) and world
/// transform, into `tree.world`. A shape's own local is the one this walk wrote the update
/// before, which [`write_posed_transforms`] checks is still the shape's; after a walk was made
/// anew or that check failed, `local_of` reads it (a lookup that costs more than the rest of
/// composing the shape). `world_of` reads an entity's world transform.
pub(super) fn compose(
    tree: &mut PoseTree,
    layout: &Layout,
    numbers: &[f32],
    local_of: impl Fn(Entity) -> Option<Transform>,
    world_of: impl Fn(Entity) -> Option<GlobalTransform>,
) {
    let kept = !tree.reread.take() && !tree.fresh && tree.world.len() == tree.nodes.len();
    if !kept {
        tree.world.clear();
    }
    for (n, node) in tree.nodes.iter().enumerate() {
        let mut local = if kept {
            tree.world[n].0
        } else {
            local_of(node.entity).unwrap_or_default()
        };
        show_transform(&mut local, layout, node.slot, numbers);
        let world = match node.parent {
            Parent::Posed(i) => tree.world[i].1.mul_transform(local),
            Parent::Other(e) => world_of(e).unwrap_or_default().mul_transform(local),
            Parent::Top => GlobalTransform::from(local),
        };
        if kept {
            tree.world[n] = (local, world);
        } else {
            tree.world.push((local, world));
        }
    }
}

/// Names the shapes of `player`'s walk made anew this update with their [`PosedBy`] (hands
/// back those it no longer has) and places them, from the exclusive step after
/// [`write_posed_transforms`] (which places only shapes already named): so the player needs
/// no commands, and no sync point, between its two parallel passes.
pub(super) fn name_and_place(world: &mut World, player: Entity, tree: &mut PoseTree) {
    tree.fresh = false;
    for old in tree.released.drain(..) {
        if !tree.nodes.iter().any(|n| n.entity == old)
            && let Ok(mut e) = world.get_entity_mut(old)
            && e.get::<PosedBy>().is_some_and(|b| b.player == player)
        {
            e.remove::<PosedBy>();
        }
    }
    for (i, (node, (local, global))) in tree.nodes.iter().zip(&tree.world).enumerate() {
        let Ok(mut e) = world.get_entity_mut(node.entity) else {
            continue;
        };
        let by = posed_by(player, i);
        if e.get::<PosedBy>() != Some(&by) {
            e.insert(by);
        }
        if let Some(transform) = e.get_mut::<Transform>() {
            place_local(transform, local);
        }
        if let Some(mut world) = e.get_mut::<GlobalTransform>() {
            world.set_if_neq(*global);
        }
    }
}

/// Writes a posed shape's local transform without flagging it changed, unless its depth (draw
/// order) changed.
fn place_local(mut transform: Mut<Transform>, local: &Transform) {
    if *transform != *local {
        if transform.translation.z != local.translation.z {
            *transform = *local;
        } else {
            *transform.bypass_change_detection() = *local;
        }
    }
}

/// Writes every posed shape's transforms, composed by [`compose`], shapes in parallel.
///
/// A shape whose local transform something else wrote since this pass last ran (IK, a game,
/// the editor) was composed from a stale one: its local is made again from the one it has, and
/// flagged changed, so that Bevy's propagation places it and what hangs from it; its walk reads
/// its shapes anew next update.
pub(crate) fn write_posed_transforms(
    poses: Query<(&super::ClipPose, &super::Clips)>,
    mut shapes: Query<(Entity, &PosedBy, &mut Transform, &mut GlobalTransform)>,
) {
    type Posing<'a> = (Entity, &'a super::ClipPose, &'a Layout);
    shapes.par_iter_mut().for_each_init(
        || None,
        |last: &mut Option<Posing>, (entity, by, mut transform, mut global)| {
            // A character's shapes are mostly side by side: its pose is looked up once for them.
            let (pose, layout) = match *last {
                Some((player, pose, layout)) if player == by.player => (pose, layout),
                _ => {
                    let Ok((pose, clips)) = poses.get(by.player) else {
                        return;
                    };
                    let layout = clips.library.layout();
                    *last = Some((by.player, pose, layout));
                    (pose, layout)
                }
            };
            let index = by.index as usize;
            let tree = &pose.tree;
            let (Some(node), Some((local, world))) = (tree.nodes.get(index), tree.world.get(index))
            else {
                return;
            };
            if node.entity != entity {
                return;
            }
            if transform.is_changed() {
                let mut mine = *transform;
                show_transform(&mut mine, layout, node.slot, &pose.numbers);
                *transform = mine;
                tree.reread.raise();
            } else {
                place_local(transform, local);
            }
            global.set_if_neq(*world);
        },
    );
}

/// The [`PosedBy`] of node `index` of `player`'s walk.
fn posed_by(player: Entity, index: usize) -> PosedBy {
    PosedBy {
        player,
        index: u32::try_from(index).unwrap_or(u32::MAX),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_walk_is_parents_first_and_made_again_only_for_its_own_hierarchy() {
        let e = |i: u32| Entity::from_raw_u32(i).expect("an index");
        // Slots: 0 the hand (under the arm), 1 the arm (under the root, 9), 2 not spawned;
        // the hand holds a prop (8), which no slot is.
        let targets = [Some(e(2)), Some(e(1)), None];
        let parent = |x: Entity| match x.index_u32() {
            1 | 3 => Some(e(9)),
            2 => Some(e(1)),
            8 => Some(e(2)),
            _ => None,
        };
        let children = |x: Entity| match x.index_u32() {
            1 => vec![e(2)],
            2 => vec![e(8)],
            _ => vec![],
        };
        let (nodes, carried) = walk(&targets, |_| true, parent, children);
        assert_eq!(
            nodes,
            vec![
                Node {
                    entity: e(1),
                    slot: 1,
                    parent: Parent::Other(e(9))
                },
                Node {
                    entity: e(2),
                    slot: 0,
                    parent: Parent::Posed(0)
                },
            ]
        );
        assert_eq!(carried, vec![e(8)]);
        let tree = PoseTree {
            nodes,
            carried,
            ..PoseTree::default()
        };
        let set = |xs: &[u32]| xs.iter().map(|&i| e(i)).collect();
        assert!(!tree.touches(&set(&[])));
        assert!(
            !tree.touches(&set(&[3, 9])),
            "a sibling under the root is not the walk's"
        );
        assert!(
            tree.touches(&set(&[2])),
            "the hand moved, or a child came or went"
        );
        assert!(tree.touches(&set(&[8])), "the prop moved");
    }
}
