//! The document's IK chains as the file format's records ([`IkRecord`]): what commands capture
//! and restore, read from and written to the `IkChain` entities that `IkPlugin` solves.
//!
//! A chain names shapes by id, so a record outlives the entities of one spawn: undo of a delete
//! respawns the shapes and then the chains that used them.

use bevy::prelude::*;
use inbetween_ik::IkChain;
use inbetween_scene::schema::IkRecord;
use inbetween_shapes::ShapeId;

use crate::document::ShapeIndex;

/// Largest iteration cap a chain may have (the file format's).
pub const MAX_ITERATIONS: u32 = 10_000;

/// The document's chains, in the file's canonical order.
pub fn chain_records(world: &mut World) -> Vec<IkRecord> {
    let mut chains = world.query::<&IkChain>();
    let mut out: Vec<IkRecord> = chains
        .iter(world)
        .filter_map(|c| {
            inbetween_scene::ik_record_of(c, |e| world.get::<ShapeId>(e).map(|id| id.0))
        })
        .collect();
    out.sort_by_key(|c| (c.root, c.effector, c.target));
    out
}

/// Replaces the document's chains with `records` (chains whose shapes are gone are skipped).
pub fn set_chain_records(world: &mut World, records: &[IkRecord]) {
    let mut chains = world.query_filtered::<Entity, With<IkChain>>();
    let old: Vec<Entity> = chains.iter(world).collect();
    for e in old {
        world.despawn(e);
    }
    for record in records {
        let chain = {
            let index = world.resource::<ShapeIndex>();
            inbetween_scene::ik_chain_of(record, |id| index.get(ShapeId(id)))
        };
        if let Some(chain) = chain {
            world.spawn((Name::new("IK chain"), chain));
        }
    }
}

/// The chains of `records` that use none of `shapes`.
pub fn without_shapes(records: &[IkRecord], shapes: &[ShapeId]) -> Vec<IkRecord> {
    records
        .iter()
        .filter(|c| {
            ![c.root, c.effector, c.target]
                .iter()
                .any(|id| shapes.contains(&ShapeId(*id)))
        })
        .cloned()
        .collect()
}

/// Whether `entity` is `ancestor` or hangs from it.
fn is_below(world: &World, mut entity: Entity, ancestor: Entity) -> bool {
    for _ in 0..inbetween_scene::Limits::default().max_depth + 1 {
        if entity == ancestor {
            return true;
        }
        match world.get::<ChildOf>(entity) {
            Some(c) => entity = c.parent(),
            None => return false,
        }
    }
    false
}

/// Why a chain cannot be used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ChainError {
    /// One of its shapes does not exist.
    MissingShape(ShapeId),
    /// Its effector (named) does not hang from its root, its target is one of its joints, or a
    /// number is unusable.
    Invalid(ShapeId),
}

/// Checks a chain against the live document: its shapes exist, the effector hangs from the root
/// (at least one link), the target is not one of the chain's joints, and its numbers are usable.
pub fn validate_chain(world: &World, c: &IkRecord) -> Result<(), ChainError> {
    let index = world.resource::<ShapeIndex>();
    let entity = |id: u64| {
        index
            .get(ShapeId(id))
            .ok_or(ChainError::MissingShape(ShapeId(id)))
    };
    let (root, effector, target) = (entity(c.root)?, entity(c.effector)?, entity(c.target)?);
    let invalid = ChainError::Invalid(ShapeId(c.effector));
    if root == effector || !is_below(world, effector, root) {
        return Err(invalid);
    }
    if is_below(world, effector, target) && is_below(world, target, root) {
        return Err(invalid);
    }
    let numbers_ok = c.tolerance.is_finite()
        && c.tolerance > 0.0
        && (1..=MAX_ITERATIONS).contains(&c.max_iterations);
    if !numbers_ok {
        return Err(invalid);
    }
    Ok(())
}
