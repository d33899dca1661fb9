//! Every change to the document is an [`EditorCommand`] value that applies and reverts itself on the
//! `World`; [`History`] keeps the applied ones for undo and redo.
//!
//! Tools and panels never mutate the document: they write a [`SubmitCommand`] message, and
//! [`apply_submitted_commands`] applies it in one place. A drag sends `preview` commands while the
//! pointer moves (applied, not recorded) and one recorded command on release, whose `before`
//! values were captured when the drag began, so the drag is a single history entry.

use bevy::prelude::*;
use inbetween_ik::Joint;
use inbetween_shapes::{Fill, Shape, ShapeId};

use crate::document::{
    ShapeData, ShapeIndex, collect_shape, despawn_shape, spawn_shape, transform_is_valid,
};
use crate::selection::Selection;
use inbetween_curves::ChannelSpec;
use inbetween_keyframes::Pose;
use inbetween_scene::ShapeRecord;
use inbetween_scene::schema::IkRecord;
use inbetween_scene::schema::ImageRecord;

/// One property of one shape, before and after a change.
#[derive(Clone, Debug, PartialEq)]
pub struct Change<T> {
    /// The shape.
    pub id: ShapeId,
    /// The value to restore on revert.
    pub before: T,
    /// The value to set on apply.
    pub after: T,
}

/// A change to the document, as data.
#[derive(Clone, Debug, PartialEq)]
pub enum EditorCommand {
    /// Spawn a new shape, from the file format's record.
    CreateShape(ShapeRecord),
    /// Delete shapes; `deleted` is filled in when the command applies, so revert can restore them.
    DeleteShapes {
        /// The shapes to delete.
        ids: Vec<ShapeId>,
        /// What was deleted (the shapes and every shape hanging from them, parents first), with
        /// keyframe tracks and links (captured on apply).
        deleted: Vec<DeletedShape>,
        /// The document's IK chains before the delete (captured on apply): chains that use a
        /// deleted shape go with it, and come back on undo.
        chains: Vec<IkRecord>,
    },
    /// Set the `Transform` of shapes.
    SetTransforms(Vec<Change<Transform>>),
    /// Set the geometry of shapes (vertex edits, size fields, pivot moves).
    SetShapes(Vec<Change<Shape>>),
    /// Set the fill colour of shapes.
    SetFills(Vec<Change<Color>>),
    /// Set the images of image parts (add, rename, reorder, remove).
    SetImages(Vec<Change<inbetween_scene::PartImages>>),
    /// Rename a shape.
    Rename(Change<String>),
    /// Make a top-level shape the child of another through Bevy's `ChildOf`, with a joint.
    /// `before` is the child's transform at top level (its world pose), `after` its local
    /// transform under the parent (`parent_world^-1 * child_world`), so its world pose is kept.
    /// Refused when it would make a cycle, links a shape to itself, or the child has a parent.
    LinkJoint {
        /// The shape that becomes the child.
        child: ShapeId,
        /// The shape it hangs from.
        parent: ShapeId,
        /// How it moves relative to the parent.
        joint: Joint,
        /// Its transform before (top level).
        before: Transform,
        /// Its local transform under the parent.
        after: Transform,
    },
    /// Detach a child from its parent, back to top level; `before` is its local transform under
    /// `parent`, `after` its world pose (so it stays where it is), `joint` what revert puts back.
    UnlinkJoint {
        /// The child.
        child: ShapeId,
        /// Its parent (checked on apply).
        parent: ShapeId,
        /// Its joint, restored by revert.
        joint: Option<Joint>,
        /// Its local transform under the parent.
        before: Transform,
        /// Its transform at top level.
        after: Transform,
    },
    /// Set or clear the joint of a shape (type and limits).
    SetJoint(Change<Option<Joint>>),
    /// Set the keyframe tracks of shapes (record, delete, retime, paste keys, set interpolation).
    SetTracks(Vec<Change<crate::animation::TrackSet>>),
    /// Replace the document's IK chains (add, edit or remove chains), as the file's records.
    SetIkChains {
        /// The chains before.
        before: Vec<IkRecord>,
        /// The chains after.
        after: Vec<IkRecord>,
    },
    /// Set the document's frame rate and length in frames.
    SetTiming {
        /// Before.
        before: (u32, u32),
        /// After.
        after: (u32, u32),
    },
    /// Set the page's colour (what export draws behind the shapes), as sRGB with straight alpha.
    SetPageColour {
        /// Before.
        before: Color,
        /// After.
        after: Color,
    },
    /// Set the document's onion-skin settings.
    SetOnion {
        /// Before.
        before: inbetween_scene::schema::OnionRecord,
        /// After.
        after: inbetween_scene::schema::OnionRecord,
    },
    /// Set the document's clips (add, duplicate, rename, delete, reorder, loop, events, mixes)
    /// and which one the timeline shows: the shapes are spawned again with the shown clip's
    /// tracks ([`crate::document::spawn::show_clips`]).
    SetClips {
        /// Before, with the shown clip's tracks as they were.
        before: Box<crate::document::DocumentClips>,
        /// After.
        after: Box<crate::document::DocumentClips>,
    },
    /// Several commands as one history entry; reverts in reverse order.
    Group {
        /// The name shown in the Edit menu.
        label: String,
        /// The parts, applied in order.
        commands: Vec<EditorCommand>,
    },
}

/// A deleted shape as undo restores it: its record (parent and joint included) and its keys.
#[derive(Clone, Debug, PartialEq)]
pub struct DeletedShape {
    /// The shape, as the file stores it.
    pub record: ShapeRecord,
    /// Its keyframe tracks.
    pub tracks: crate::animation::TrackSet,
}

/// `ids` and every shape below them in the hierarchy, parents before children, each once.
pub fn with_descendants(world: &World, ids: &[ShapeId]) -> Vec<ShapeId> {
    let index = world.resource::<ShapeIndex>();
    let mut out: Vec<ShapeId> = Vec::new();
    let mut queue: std::collections::VecDeque<ShapeId> = ids.iter().copied().collect();
    while let Some(id) = queue.pop_front() {
        if out.contains(&id) {
            continue;
        }
        out.push(id);
        if let Some(children) = index.get(id).and_then(|e| world.get::<Children>(e)) {
            queue.extend(
                children
                    .iter()
                    .filter_map(|c| world.get::<ShapeId>(c).copied()),
            );
        }
    }
    out
}

/// Why a command could not apply. The document is left as it was.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CommandError {
    /// The command names a shape that does not exist (for example it was deleted).
    #[error("shape {0:?} does not exist")]
    MissingShape(ShapeId),
    /// A shape with this id exists already.
    #[error("shape {0:?} exists already")]
    DuplicateShape(ShapeId),
    /// A frame rate outside 1 to 240 or a length of zero frames.
    #[error("the frame rate must be 1 to 240 and the length at least one frame")]
    InvalidTiming,
    /// A page colour with a component that is not a number in 0 to 1.
    #[error("the page colour's components must be numbers from 0 to 1")]
    InvalidPageColour,
    /// The command carries a NaN, an infinity, a zero scale or an out-of-range coordinate.
    #[error("refused a non-finite or out-of-range value for shape {0:?}")]
    InvalidValue(ShapeId),
    /// A shape cannot be linked to itself.
    #[error("a shape cannot be linked to itself")]
    SelfLink(ShapeId),
    /// Linking would make a cycle (the parent hangs from the child already).
    #[error("linking would make a cycle: {parent:?} already hangs from {child:?}")]
    Cycle {
        /// The would-be child.
        child: ShapeId,
        /// The would-be parent.
        parent: ShapeId,
    },
    /// The shape already has a parent (unlink it first).
    #[error("shape {0:?} is linked already")]
    AlreadyLinked(ShapeId),
    /// An IK chain whose effector does not hang from its root, whose target is one of its joints,
    /// or whose tolerance or iteration cap is unusable.
    #[error(
        "the IK chain of effector {0:?} is not valid: the effector must hang from the root, the target must not be one of its joints, the tolerance must be above 0 and the iteration cap 1 to 10000"
    )]
    InvalidChain(ShapeId),
    /// The shape is not a child of the named parent.
    #[error("shape {0:?} is not linked to that parent")]
    NotLinked(ShapeId),
    /// Onion-skin settings a file could not hold (the format's rules, in its words).
    #[error("onion skins: {0}")]
    InvalidOnion(String),
    /// A clip list a file could not hold: a name empty or used twice, no clip at all.
    #[error("clips: {0}")]
    InvalidClips(String),
}

/// The Edit menu's name for a change of the clip list.
fn clips_label(
    before: &crate::document::DocumentClips,
    after: &crate::document::DocumentClips,
) -> &'static str {
    let names = |c: &crate::document::DocumentClips| c.names();
    match after.clips.len().cmp(&before.clips.len()) {
        std::cmp::Ordering::Greater => "Add Clip",
        std::cmp::Ordering::Less => "Delete Clip",
        std::cmp::Ordering::Equal if names(before) != names(after) => {
            let mut a = names(before);
            let mut b = names(after);
            a.sort();
            b.sort();
            if a == b {
                "Reorder Clips"
            } else {
                "Rename Clip"
            }
        }
        std::cmp::Ordering::Equal if before.current != after.current => "Switch Clip",
        std::cmp::Ordering::Equal => "Edit Clip",
    }
}

/// Why a file could not hold these clips, if it could not.
fn clips_problem(clips: &crate::document::DocumentClips) -> Option<String> {
    if clips.clips.is_empty() || clips.current >= clips.clips.len() {
        return Some("a document has at least one clip, and shows one of them".into());
    }
    let mut seen = std::collections::HashSet::new();
    for c in &clips.clips {
        if let Some(why) = inbetween_scene::schema::name_problem(&c.name) {
            return Some(format!("the clip name {:?} {why}", c.name));
        }
        if !seen.insert(c.name.as_str()) {
            return Some(format!("two clips are called {:?}", c.name));
        }
        if c.frames == 0 {
            return Some(format!("clip {:?} has no frames", c.name));
        }
    }
    None
}

impl EditorCommand {
    /// True for a command that changes what the editor shows but nothing a save writes: showing
    /// another clip.
    pub fn only_shows(&self) -> bool {
        match self {
            EditorCommand::SetClips { before, after } => {
                before.clips == after.clips
                    && before.events == after.events
                    && before.mix == after.mix
            }
            EditorCommand::Group { commands, .. } => commands.iter().all(Self::only_shows),
            _ => false,
        }
    }

    /// The name shown in the Edit menu ("Undo Move").
    pub fn label(&self) -> String {
        match self {
            EditorCommand::CreateShape(_) => "Create Shape".into(),
            EditorCommand::DeleteShapes { ids, .. } if ids.len() == 1 => "Delete Shape".into(),
            EditorCommand::DeleteShapes { .. } => "Delete Shapes".into(),
            EditorCommand::SetTransforms(_) => "Transform".into(),
            EditorCommand::SetShapes(_) => "Edit Geometry".into(),
            EditorCommand::SetFills(_) => "Set Fill".into(),
            EditorCommand::SetImages(_) => "Edit Images".into(),
            EditorCommand::Rename(_) => "Rename".into(),
            EditorCommand::LinkJoint { .. } => "Link Joint".into(),
            EditorCommand::UnlinkJoint { .. } => "Unlink Joint".into(),
            EditorCommand::SetJoint(_) => "Set Joint".into(),
            EditorCommand::SetTracks(_) => "Edit Keys".into(),
            EditorCommand::SetIkChains { before, after } if after.len() > before.len() => {
                "Add IK Chain".into()
            }
            EditorCommand::SetIkChains { before, after } if after.len() < before.len() => {
                "Remove IK Chain".into()
            }
            EditorCommand::SetIkChains { .. } => "Edit IK Chain".into(),
            EditorCommand::SetTiming { .. } => "Set Frame Rate and Length".into(),
            EditorCommand::SetPageColour { .. } => "Set Page Colour".into(),
            EditorCommand::SetOnion { before, after } if before.enabled != after.enabled => {
                if after.enabled {
                    "Show Onion Skins".into()
                } else {
                    "Hide Onion Skins".into()
                }
            }
            EditorCommand::SetOnion { .. } => "Onion Skin Settings".into(),
            EditorCommand::SetClips { before, after } => clips_label(before, after).into(),
            EditorCommand::Group { label, .. } => label.clone(),
        }
    }

    /// Checks the command against the world without changing it, so a group applies all or nothing.
    fn validate(&self, world: &World) -> Result<(), CommandError> {
        let index = world.resource::<ShapeIndex>();
        let exists = |id: ShapeId| {
            index
                .get(id)
                .map(|_| ())
                .ok_or(CommandError::MissingShape(id))
        };
        match self {
            EditorCommand::CreateShape(record) => {
                let id = ShapeId(record.id);
                if index.get(id).is_some() {
                    return Err(CommandError::DuplicateShape(id));
                }
                let transform = inbetween_scene::world::transform_of(&record.transform);
                let shape = inbetween_scene::world::shape_of(&record.geometry);
                if !transform_is_valid(&transform)
                    || !shape.is_finite()
                    || !record.fill.iter().all(|c| c.is_finite())
                {
                    return Err(CommandError::InvalidValue(id));
                }
                Ok(())
            }
            EditorCommand::DeleteShapes { ids, .. } => ids.iter().try_for_each(|id| exists(*id)),
            EditorCommand::LinkJoint {
                child,
                parent,
                joint,
                after,
                ..
            } => {
                let c = index
                    .get(*child)
                    .ok_or(CommandError::MissingShape(*child))?;
                let p = index
                    .get(*parent)
                    .ok_or(CommandError::MissingShape(*parent))?;
                if child == parent {
                    return Err(CommandError::SelfLink(*child));
                }
                if hangs_from(world, p, c) {
                    return Err(CommandError::Cycle {
                        child: *child,
                        parent: *parent,
                    });
                }
                if world.get::<ChildOf>(c).is_some() {
                    return Err(CommandError::AlreadyLinked(*child));
                }
                if !transform_is_valid(after) || !joint_is_valid(joint) {
                    return Err(CommandError::InvalidValue(*child));
                }
                Ok(())
            }
            EditorCommand::UnlinkJoint {
                child,
                parent,
                after,
                ..
            } => {
                let c = index
                    .get(*child)
                    .ok_or(CommandError::MissingShape(*child))?;
                let p = index
                    .get(*parent)
                    .ok_or(CommandError::MissingShape(*parent))?;
                if world.get::<ChildOf>(c).map(ChildOf::parent) != Some(p) {
                    return Err(CommandError::NotLinked(*child));
                }
                if !transform_is_valid(after) {
                    return Err(CommandError::InvalidValue(*child));
                }
                Ok(())
            }
            EditorCommand::SetJoint(c) => {
                exists(c.id)?;
                if c.after.as_ref().is_none_or(joint_is_valid) {
                    Ok(())
                } else {
                    Err(CommandError::InvalidValue(c.id))
                }
            }
            EditorCommand::SetTransforms(changes) => changes.iter().try_for_each(|c| {
                exists(c.id)?;
                if transform_is_valid(&c.after) {
                    Ok(())
                } else {
                    Err(CommandError::InvalidValue(c.id))
                }
            }),
            EditorCommand::SetShapes(changes) => changes.iter().try_for_each(|c| {
                exists(c.id)?;
                if c.after.is_finite() {
                    Ok(())
                } else {
                    Err(CommandError::InvalidValue(c.id))
                }
            }),
            EditorCommand::SetFills(changes) => changes.iter().try_for_each(|c| {
                exists(c.id)?;
                let finite = c
                    .after
                    .to_srgba()
                    .to_f32_array()
                    .iter()
                    .all(|v| v.is_finite());
                if finite {
                    Ok(())
                } else {
                    Err(CommandError::InvalidValue(c.id))
                }
            }),
            EditorCommand::Rename(c) => exists(c.id),
            EditorCommand::SetImages(changes) => changes.iter().try_for_each(|c| {
                exists(c.id)?;
                let bad = c.after.0.iter().any(|i| {
                    i.name.trim().is_empty() || ImageRecord::path_problem(&i.path).is_some()
                });
                if bad {
                    Err(CommandError::InvalidValue(c.id))
                } else {
                    Ok(())
                }
            }),
            EditorCommand::SetTracks(changes) => changes.iter().try_for_each(|c| exists(c.id)),
            EditorCommand::SetIkChains { after, .. } => after
                .iter()
                .try_for_each(|c| crate::chains::validate_chain(world, c).map_err(Into::into)),
            EditorCommand::SetTiming { after, .. } => {
                if inbetween_keyframes::FPS_RANGE.contains(&after.0) && after.1 >= 1 {
                    Ok(())
                } else {
                    Err(CommandError::InvalidTiming)
                }
            }
            EditorCommand::SetPageColour { after, .. } => {
                let c = after.to_srgba().to_f32_array();
                if c.iter().all(|v| (0.0..=1.0).contains(v)) {
                    Ok(())
                } else {
                    Err(CommandError::InvalidPageColour)
                }
            }
            EditorCommand::SetOnion { after, .. } => after.validate().map_err(|problems| {
                let text: Vec<String> = problems.iter().map(|p| p.kind.to_string()).collect();
                CommandError::InvalidOnion(text.join("; "))
            }),
            EditorCommand::SetClips { after, .. } => {
                clips_problem(after).map_or(Ok(()), |why| Err(CommandError::InvalidClips(why)))
            }
            EditorCommand::Group { commands, .. } => {
                // Parts may depend on earlier parts (create then edit); only the first is checked
                // against the current world, the rest are checked as they apply.
                commands.first().map_or(Ok(()), |c| c.validate(world))
            }
        }
    }

    /// Applies the command, capturing what revert needs. On error nothing changed.
    pub fn apply(&mut self, world: &mut World) -> Result<(), CommandError> {
        self.validate(world)?;
        match self {
            EditorCommand::CreateShape(record) => {
                spawn_shape(world, record);
            }
            EditorCommand::DeleteShapes {
                ids,
                deleted,
                chains,
            } => {
                // A deleted parent takes the shapes hanging from it; keys and links go with each
                // shape and come back with it on undo.
                let all = with_descendants(world, ids);
                *deleted = all
                    .iter()
                    .filter_map(|id| {
                        let entity = world.resource::<ShapeIndex>().get(*id)?;
                        Some(DeletedShape {
                            record: collect_shape(world, *id)?,
                            tracks: crate::animation::tracks_of(world, entity),
                        })
                    })
                    .collect();
                *chains = crate::chains::chain_records(world);
                let kept = crate::chains::without_shapes(chains, &all);
                if kept != *chains {
                    crate::chains::set_chain_records(world, &kept);
                }
                // Children first, so no despawn takes a shape the index still lists.
                for d in deleted.iter().rev() {
                    despawn_shape(world, ShapeId(d.record.id));
                }
                world
                    .resource_mut::<Selection>()
                    .retain(|id| !all.contains(id));
            }
            EditorCommand::SetTransforms(changes) => set_all(world, changes, true, |t| t),
            EditorCommand::SetShapes(changes) => set_all(world, changes, true, |s| s),
            EditorCommand::SetFills(changes) => set_all(world, changes, true, Fill),
            EditorCommand::SetImages(changes) => set_all(world, changes, true, |i| i),
            EditorCommand::Rename(c) => set_all(world, std::slice::from_ref(c), true, Name::new),
            EditorCommand::LinkJoint {
                child,
                parent,
                joint,
                after,
                ..
            } => link(world, *child, Some((*parent, Some(*joint))), *after),
            EditorCommand::UnlinkJoint {
                child,
                before,
                after,
                ..
            } => {
                // Undo puts back the authored pose, not what an IK chain had solved it to.
                if let Some(e) = world.resource::<ShapeIndex>().get(*child)
                    && let Some(t) = world.get::<Transform>(e)
                {
                    *before = inbetween_ik::authored_transform(t, world.get(e));
                }
                link(world, *child, None, *after)
            }
            EditorCommand::SetJoint(c) => set_joint(world, c.id, c.after),
            EditorCommand::SetTracks(changes) => set_tracks(world, changes, true),
            EditorCommand::SetIkChains { after, .. } => {
                crate::chains::set_chain_records(world, after)
            }
            EditorCommand::SetTiming { after, .. } => set_timing(world, *after),
            EditorCommand::SetPageColour { after, .. } => set_page_colour(world, *after),
            EditorCommand::SetOnion { after, .. } => {
                world.resource_mut::<crate::document::OnionSkins>().0 = *after;
            }
            EditorCommand::SetClips { after, .. } => {
                crate::document::spawn::show_clips(world, after);
            }
            EditorCommand::Group { commands, .. } => {
                for i in 0..commands.len() {
                    if let Err(e) = commands[i].apply(world) {
                        for done in commands[..i].iter_mut().rev() {
                            // Reverting what just applied cannot fail.
                            let _ = done.revert(world);
                        }
                        return Err(e);
                    }
                }
            }
        }
        Ok(())
    }

    /// Undoes what [`EditorCommand::apply`] did.
    pub fn revert(&mut self, world: &mut World) -> Result<(), CommandError> {
        match self {
            EditorCommand::CreateShape(record) => {
                let id = ShapeId(record.id);
                despawn_shape(world, id).ok_or(CommandError::MissingShape(id))?;
                world.resource_mut::<Selection>().retain(|s| *s != id);
            }
            EditorCommand::DeleteShapes {
                deleted, chains, ..
            } => {
                // Parents come first in `deleted`, so each parent is back before its children.
                for d in deleted.iter() {
                    if world
                        .resource::<ShapeIndex>()
                        .get(ShapeId(d.record.id))
                        .is_some()
                    {
                        continue;
                    }
                    let entity = spawn_shape(world, &d.record);
                    crate::animation::set_tracks(world, entity, &d.tracks);
                }
                // The shapes are back: so are the chains that used them.
                if crate::chains::chain_records(world) != *chains {
                    crate::chains::set_chain_records(world, chains);
                }
            }
            EditorCommand::SetTransforms(changes) => set_all(world, changes, false, |t| t),
            EditorCommand::SetShapes(changes) => set_all(world, changes, false, |s| s),
            EditorCommand::SetFills(changes) => set_all(world, changes, false, Fill),
            EditorCommand::SetImages(changes) => set_all(world, changes, false, |i| i),
            EditorCommand::Rename(c) => set_all(world, std::slice::from_ref(c), false, Name::new),
            EditorCommand::LinkJoint { child, before, .. } => link(world, *child, None, *before),
            EditorCommand::UnlinkJoint {
                child,
                parent,
                joint,
                before,
                ..
            } => link(world, *child, Some((*parent, *joint)), *before),
            EditorCommand::SetJoint(c) => set_joint(world, c.id, c.before),
            EditorCommand::SetTracks(changes) => set_tracks(world, changes, false),
            EditorCommand::SetIkChains { before, .. } => {
                crate::chains::set_chain_records(world, before)
            }
            EditorCommand::SetTiming { before, .. } => set_timing(world, *before),
            EditorCommand::SetPageColour { before, .. } => set_page_colour(world, *before),
            EditorCommand::SetOnion { before, .. } => {
                world.resource_mut::<crate::document::OnionSkins>().0 = *before;
            }
            EditorCommand::SetClips { before, .. } => {
                crate::document::spawn::show_clips(world, before);
            }
            EditorCommand::Group { commands, .. } => {
                for c in commands.iter_mut().rev() {
                    c.revert(world)?;
                }
            }
        }
        Ok(())
    }
}

fn set_timing(world: &mut World, (fps, frames): (u32, u32)) {
    let mut settings = world.resource_mut::<crate::document::DocumentSettings>();
    settings.fps = fps;
    settings.frames = frames;
}

fn set_page_colour(world: &mut World, colour: Color) {
    world
        .resource_mut::<crate::document::DocumentSettings>()
        .page_color = colour;
}

fn set_tracks(world: &mut World, changes: &[Change<crate::animation::TrackSet>], forward: bool) {
    for c in changes {
        if let Some(entity) = world.resource::<ShapeIndex>().get(c.id) {
            crate::animation::set_tracks(world, entity, if forward { &c.after } else { &c.before });
        }
    }
}

/// True when `entity` is `ancestor` or hangs from it through `ChildOf` (a broken, cyclic
/// hierarchy counts as hanging, so nothing links into it).
fn hangs_from(world: &World, entity: Entity, ancestor: Entity) -> bool {
    let mut current = Some(entity);
    for _ in 0..crate::document::MAX_DEPTH {
        match current {
            Some(e) if e == ancestor => return true,
            Some(e) => current = world.get::<ChildOf>(e).map(ChildOf::parent),
            None => return false,
        }
    }
    true
}

/// Finite limits and a usable axis.
fn joint_is_valid(joint: &Joint) -> bool {
    match *joint {
        Joint::Revolute { limits: None } => true,
        Joint::Revolute {
            limits: Some((a, b)),
        } => a.is_finite() && b.is_finite(),
        Joint::Prismatic { axis, limits } => {
            axis.is_finite() && axis != Vec2::ZERO && limits.0.is_finite() && limits.1.is_finite()
        }
    }
}

/// Puts `child` under `parent` with its joint (or at top level for `None`) and sets its transform.
fn link(
    world: &mut World,
    child: ShapeId,
    parent: Option<(ShapeId, Option<Joint>)>,
    transform: Transform,
) {
    let index = world.resource::<ShapeIndex>();
    let Some(c) = index.get(child) else { return };
    let p = parent.and_then(|(p, j)| Some((index.get(p)?, j)));
    let Ok(mut e) = world.get_entity_mut(c) else {
        return;
    };
    match p {
        Some((p, joint)) => {
            e.insert(ChildOf(p));
            match joint {
                Some(j) => e.insert(j),
                None => e.remove::<Joint>(),
            };
        }
        None => {
            e.remove::<(ChildOf, Joint)>();
        }
    }
    e.insert(transform);
}

fn set_joint(world: &mut World, id: ShapeId, joint: Option<Joint>) {
    let Some(entity) = world.resource::<ShapeIndex>().get(id) else {
        return;
    };
    if let Ok(mut e) = world.get_entity_mut(entity) {
        match joint {
            Some(j) => e.insert(j),
            None => e.remove::<Joint>(),
        };
    }
}

impl<T> Change<T> {
    /// The value applying (`forward`) or reverting writes.
    pub fn value(&self, forward: bool) -> &T {
        if forward { &self.after } else { &self.before }
    }
}

/// Writes each change's value (after, or before when reverting) into its shape's component.
fn set_all<T: Clone, C: Component<Mutability = bevy::ecs::component::Mutable>>(
    world: &mut World,
    changes: &[Change<T>],
    forward: bool,
    wrap: impl Fn(T) -> C,
) {
    for c in changes {
        set_component(world, c.id, wrap(c.value(forward).clone()));
    }
}

fn set_component<C: Component<Mutability = bevy::ecs::component::Mutable>>(
    world: &mut World,
    id: ShapeId,
    value: C,
) {
    if let Some(entity) = world.resource::<ShapeIndex>().get(id)
        && let Some(mut c) = world.get_mut::<C>(entity)
    {
        *c = value;
    }
}

/// A request to change the document.
#[derive(Message, Clone, Debug)]
pub struct SubmitCommand {
    /// The change.
    pub command: EditorCommand,
    /// A live preview during a drag: applied but not recorded.
    pub preview: bool,
}

impl SubmitCommand {
    /// A change that goes on the history.
    pub fn record(command: EditorCommand) -> Self {
        Self {
            command,
            preview: false,
        }
    }

    /// A live preview that does not go on the history.
    pub fn preview(command: EditorCommand) -> Self {
        Self {
            command,
            preview: true,
        }
    }
}

/// The undo and redo stacks, and where the document was last saved.
///
/// Every recorded command gets a serial number; the document is dirty when the command on top of
/// the undo stack is not the one that was on top when it was saved, so undoing back to the saved
/// point makes it clean again.
#[derive(Resource, Debug)]
pub struct History {
    undo: Vec<(u64, EditorCommand)>,
    redo: Vec<(u64, EditorCommand)>,
    next_serial: u64,
    /// Serial on top of the undo stack at the last save (`None`: the empty stack).
    saved: Option<u64>,
    /// Most entries kept; the oldest are dropped beyond it.
    pub cap: usize,
    /// The last error, for the status bar.
    pub last_error: Option<String>,
}

impl Default for History {
    fn default() -> Self {
        Self {
            undo: Vec::new(),
            redo: Vec::new(),
            next_serial: 0,
            saved: None,
            cap: 500,
            last_error: None,
        }
    }
}

impl History {
    /// The label of the command undo would revert.
    pub fn undo_label(&self) -> Option<String> {
        self.undo.last().map(|(_, c)| c.label())
    }

    /// The label of the command redo would apply.
    pub fn redo_label(&self) -> Option<String> {
        self.redo.last().map(|(_, c)| c.label())
    }

    /// The serial of the newest entry that changed the saved document (showing another clip
    /// is undoable, so that each edit is undone in its clip, but saves nothing new).
    fn top(&self) -> Option<u64> {
        self.undo
            .iter()
            .rev()
            .find(|(_, c)| !c.only_shows())
            .map(|(serial, _)| *serial)
    }

    /// True when the document differs from what was last saved (or loaded).
    pub fn is_dirty(&self) -> bool {
        self.top() != self.saved
    }

    /// Marks the current state as saved.
    pub fn mark_saved(&mut self) {
        self.saved = self.top();
    }

    /// Marks the current state as not saved anywhere (recovered work).
    pub fn mark_unsaved(&mut self) {
        self.saved = Some(u64::MAX);
    }

    /// A value that changes whenever the document changes through the history.
    pub fn state(&self) -> (Option<u64>, usize) {
        (self.top(), self.undo.len())
    }

    /// Forgets everything (a new or freshly opened document), clean.
    pub fn reset(&mut self) {
        self.undo.clear();
        self.redo.clear();
        self.saved = None;
        self.last_error = None;
    }

    /// Number of undoable entries.
    pub fn len(&self) -> usize {
        self.undo.len()
    }

    /// True when there is nothing to undo.
    pub fn is_empty(&self) -> bool {
        self.undo.is_empty()
    }
}

/// Applies a command and records it. Errors are kept in [`History::last_error`] and logged.
pub fn execute(world: &mut World, mut command: EditorCommand) -> Result<(), CommandError> {
    let mut result = command.apply(world);
    // A hierarchy edit that breaks an IK chain removes the chain: one history entry for both.
    if result.is_ok()
        && let Some(mut repair) = repair_after(world, &command)
    {
        result = repair.apply(world);
        if result.is_ok() {
            command = EditorCommand::Group {
                label: command.label(),
                commands: vec![command, repair],
            };
        } else {
            let _ = command.revert(world);
        }
    }
    // An edit of an animated channel also keys it at the playhead: one history entry for both.
    if result.is_ok()
        && let Some(mut keys) = keys_for_edit(world, &command)
    {
        result = keys.apply(world);
        if result.is_ok() {
            command = EditorCommand::Group {
                label: command.label(),
                commands: vec![command, keys],
            };
        } else {
            let _ = command.revert(world);
        }
    }
    let mut history = world.resource_mut::<History>();
    match &result {
        Ok(()) => {
            history.next_serial += 1;
            let serial = history.next_serial;
            history.undo.push((serial, command));
            history.redo.clear();
            if history.undo.len() > history.cap {
                let excess = history.undo.len() - history.cap;
                history.undo.drain(..excess);
                // The saved state was below what dropped off (or was the empty stack): it can
                // never be on top again, so the document stays dirty until the next save.
                let reachable = history
                    .saved
                    .is_some_and(|s| history.undo.iter().any(|(id, _)| *id == s));
                if !reachable {
                    history.saved = Some(u64::MAX);
                }
            }
            history.last_error = None;
        }
        Err(e) => {
            warn!("command refused: {e}");
            history.last_error = Some(e.to_string());
        }
    }
    result
}

/// Reverts the last command. Returns false when there was nothing to undo.
pub fn undo(world: &mut World) -> bool {
    let Some((serial, mut command)) = world.resource_mut::<History>().undo.pop() else {
        return false;
    };
    if let Err(e) = command.revert(world) {
        warn!("undo failed: {e}");
    }
    world.resource_mut::<History>().redo.push((serial, command));
    true
}

/// Re-applies the last undone command. Returns false when there was nothing to redo.
pub fn redo(world: &mut World) -> bool {
    let Some((serial, mut command)) = world.resource_mut::<History>().redo.pop() else {
        return false;
    };
    match command.apply(world) {
        Ok(()) => world.resource_mut::<History>().undo.push((serial, command)),
        Err(e) => warn!("redo failed: {e}"),
    }
    true
}

/// Applies every submitted command, in order: previews directly, the rest through [`execute`].
pub fn apply_submitted_commands(world: &mut World) {
    let submitted: Vec<SubmitCommand> = world
        .resource_mut::<Messages<SubmitCommand>>()
        .drain()
        .collect();
    for SubmitCommand {
        mut command,
        preview,
    } in submitted
    {
        if preview {
            if let Err(e) = command.apply(world) {
                debug!("preview refused: {e}");
            }
        } else {
            let _ = execute(world, command);
        }
    }
}

/// Reads a shape's current value of a property, for building a [`Change`].
pub fn current<T: Component + Clone>(world: &World, id: ShapeId) -> Option<T> {
    let entity = world.resource::<ShapeIndex>().get(id)?;
    world.get::<T>(entity).cloned()
}

/// Convenience for tests and tools: the data of a live shape.
pub fn shape_data(world: &World, id: ShapeId) -> Option<ShapeData> {
    crate::document::shape_view(world, id)
}

// Auto-key: executing an edit of an animated channel keys it at the playhead.

/// The channels a command edits, per shape, each with its value before the command.
/// Which channels a change touches is read off the values, not listed: the before and after
/// components are put on two entities of a scratch world (made on the first such change) and
/// every registered channel reads them
/// ([`Pose::of`]); the channels that read differently are the edited ones.
fn edited_channels(
    command: &EditorCommand,
    scratch: &mut Option<World>,
    out: &mut Vec<(ShapeId, crate::animation::Channel, Vec<f32>)>,
) {
    use EditorCommand as C;
    match command {
        C::SetTransforms(changes) => {
            for c in changes {
                edited_by(scratch, c.id, c.before, c.after, out);
            }
        }
        C::SetShapes(changes) => {
            for c in changes {
                edited_by(scratch, c.id, c.before.clone(), c.after.clone(), out);
            }
        }
        C::SetFills(changes) => {
            for c in changes {
                edited_by(scratch, c.id, Fill(c.before), Fill(c.after), out);
            }
        }
        C::Group { commands, .. } => commands
            .iter()
            .for_each(|c| edited_channels(c, scratch, out)),
        _ => {}
    }
}

/// The channels whose values differ between a component's value before and after an edit.
fn edited_by<T: Component>(
    scratch: &mut Option<World>,
    id: ShapeId,
    before: T,
    after: T,
    out: &mut Vec<(ShapeId, crate::animation::Channel, Vec<f32>)>,
) {
    let scratch = scratch.get_or_insert_with(World::new);
    let a = scratch.spawn(before).id();
    let b = scratch.spawn(after).id();
    let (earlier, later) = (Pose::of(&scratch.entity(a)), Pose::of(&scratch.entity(b)));
    scratch.despawn(a);
    scratch.despawn(b);
    for channel in earlier.channels() {
        if let Some(value) = earlier.numbers(channel)
            && later.numbers(channel) != Some(value)
        {
            out.push((id, channel, value.to_vec()));
        }
    }
}

/// The shapes whose tracks a command sets.
fn tracks_set_by(command: &EditorCommand, out: &mut Vec<ShapeId>) {
    use EditorCommand as C;
    match command {
        C::SetTracks(changes) => out.extend(changes.iter().map(|c| c.id)),
        C::Group { commands, .. } => commands.iter().for_each(|c| tracks_set_by(c, out)),
        _ => {}
    }
}

/// The keys an edit makes: an edit of an animated channel (or of any channel with auto-key on)
/// sets that channel's key at the playhead, so scrubbing back shows the edit and the neighbouring
/// keys stay as they were. A shape whose tracks the command itself sets is left to the command.
/// Call after the edit applied; `None` when nothing is keyed.
pub fn keys_for_edit(world: &World, command: &EditorCommand) -> Option<EditorCommand> {
    let clock = world.get_resource::<inbetween_keyframes::KeyframeClock>()?;
    let frame = clock.frame();
    let auto = world
        .get_resource::<crate::animation::AutoKey>()
        .is_some_and(|a| a.0);
    // A command that sets a shape's tracks has keyed that shape as it means to (a pivot move
    // rewrites every key so the drawing stays put): no key at the playhead on top.
    let mut keyed = Vec::new();
    tracks_set_by(command, &mut keyed);
    let mut edited = Vec::new();
    edited_channels(command, &mut None, &mut edited);
    edited.retain(|(id, ..)| !keyed.contains(id));
    let mut ids: Vec<ShapeId> = edited.iter().map(|(id, ..)| *id).collect();
    ids.sort();
    ids.dedup();
    let mut changes = Vec::new();
    for id in ids {
        let entity = world.resource::<ShapeIndex>().get(id)?;
        let before = crate::animation::tracks_of(world, entity);
        let animated = before.channels();
        let channels: Vec<crate::animation::Channel> = edited
            .iter()
            .filter(|(i, c, _)| *i == id && (auto || animated.contains(c)))
            .map(|(_, c, _)| *c)
            .collect();
        if channels.is_empty() {
            continue;
        }
        let pose = crate::animation::pose_of(world, id)?;
        let mut after = before.clone();
        // A first draw-order key after frame 0 also keys frame 0 with the depth before the edit,
        // so the reorder happens on its frame (draw-order keys hold until the next one).
        let order = inbetween_keyframes::DrawOrderSpec::CHANNEL;
        if frame > 0
            && channels.contains(&order)
            && before.frames(order).is_empty()
            && let Some(z) = edited
                .iter()
                .find(|(i, c, _)| *i == id && *c == order)
                .and_then(|(.., before)| before.first().copied())
        {
            let mut first = Pose::new();
            first.set_numbers(order, vec![z]);
            after.record(0, &first, &[order]);
        }
        after.record(frame, &pose, &channels);
        if after != before {
            changes.push(Change { id, before, after });
        }
    }
    (!changes.is_empty()).then_some(EditorCommand::SetTracks(changes))
}

/// After a command that changed the hierarchy (link, unlink), the command that removes the chains
/// it broke (an effector no longer below its root); `None` when every chain still holds.
fn repair_after(world: &mut World, command: &EditorCommand) -> Option<EditorCommand> {
    fn relinks(c: &EditorCommand) -> bool {
        match c {
            EditorCommand::LinkJoint { .. } | EditorCommand::UnlinkJoint { .. } => true,
            EditorCommand::Group { commands, .. } => commands.iter().any(relinks),
            _ => false,
        }
    }
    if !relinks(command) {
        return None;
    }
    let before = crate::chains::chain_records(world);
    let after: Vec<IkRecord> = before
        .iter()
        .filter(|c| crate::chains::validate_chain(world, c).is_ok())
        .cloned()
        .collect();
    (after != before).then_some(EditorCommand::SetIkChains { before, after })
}

impl From<crate::chains::ChainError> for CommandError {
    fn from(e: crate::chains::ChainError) -> Self {
        match e {
            crate::chains::ChainError::MissingShape(id) => CommandError::MissingShape(id),
            crate::chains::ChainError::Invalid(id) => CommandError::InvalidChain(id),
        }
    }
}
