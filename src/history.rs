//! Every change to the document is an [`EditorCommand`] value that applies and reverts itself on the
//! `World`; [`History`] keeps the applied ones for undo and redo.
//!
//! Tools and panels never mutate the document: they write a [`SubmitCommand`] message, and
//! [`apply_submitted_commands`] applies it in one place. A drag sends `preview` commands while the
//! pointer moves (applied, not recorded) and one recorded command on release, whose `before`
//! values were captured when the drag began, so the drag is a single history entry.

use bevy::prelude::*;
use inbetween_shapes::{Fill, Shape, ShapeId};

use crate::document::{
    ShapeData, ShapeIndex, collect_shape, despawn_shape, spawn_shape, transform_is_valid,
};
use crate::selection::Selection;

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
    /// Spawn a new shape.
    CreateShape(ShapeData),
    /// Delete shapes; `deleted` is filled in when the command applies, so revert can restore them.
    DeleteShapes {
        /// The shapes to delete.
        ids: Vec<ShapeId>,
        /// What was deleted (captured on apply).
        deleted: Vec<ShapeData>,
    },
    /// Set the `Transform` of shapes.
    SetTransforms(Vec<Change<Transform>>),
    /// Set the geometry of shapes (vertex edits, size fields, pivot moves).
    SetShapes(Vec<Change<Shape>>),
    /// Set the fill colour of shapes.
    SetFills(Vec<Change<Color>>),
    /// Rename a shape.
    Rename(Change<String>),
    /// Several commands as one history entry; reverts in reverse order.
    Group {
        /// The name shown in the Edit menu.
        label: String,
        /// The parts, applied in order.
        commands: Vec<EditorCommand>,
    },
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
    /// The command carries a NaN, an infinity, a zero scale or an out-of-range coordinate.
    #[error("refused a non-finite or out-of-range value for shape {0:?}")]
    InvalidValue(ShapeId),
}

impl EditorCommand {
    /// The name shown in the Edit menu ("Undo Move").
    pub fn label(&self) -> String {
        match self {
            EditorCommand::CreateShape(_) => "Create Shape".into(),
            EditorCommand::DeleteShapes { ids, .. } if ids.len() == 1 => "Delete Shape".into(),
            EditorCommand::DeleteShapes { .. } => "Delete Shapes".into(),
            EditorCommand::SetTransforms(_) => "Transform".into(),
            EditorCommand::SetShapes(_) => "Edit Geometry".into(),
            EditorCommand::SetFills(_) => "Set Fill".into(),
            EditorCommand::Rename(_) => "Rename".into(),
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
            EditorCommand::CreateShape(data) => {
                if index.get(data.id).is_some() {
                    return Err(CommandError::DuplicateShape(data.id));
                }
                if !transform_is_valid(&data.transform) || !data.shape.is_finite() {
                    return Err(CommandError::InvalidValue(data.id));
                }
                Ok(())
            }
            EditorCommand::DeleteShapes { ids, .. } => ids.iter().try_for_each(|id| exists(*id)),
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
            EditorCommand::CreateShape(data) => {
                spawn_shape(world, data);
            }
            EditorCommand::DeleteShapes { ids, deleted } => {
                *deleted = ids
                    .iter()
                    .filter_map(|id| despawn_shape(world, *id))
                    .collect();
                world
                    .resource_mut::<Selection>()
                    .retain(|id| !ids.contains(id));
            }
            EditorCommand::SetTransforms(changes) => {
                for c in changes.iter() {
                    set_component(world, c.id, c.after);
                }
            }
            EditorCommand::SetShapes(changes) => {
                for c in changes.iter() {
                    set_component(world, c.id, c.after.clone());
                }
            }
            EditorCommand::SetFills(changes) => {
                for c in changes.iter() {
                    set_component(world, c.id, Fill(c.after));
                }
            }
            EditorCommand::Rename(c) => set_component(world, c.id, Name::new(c.after.clone())),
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
            EditorCommand::CreateShape(data) => {
                despawn_shape(world, data.id).ok_or(CommandError::MissingShape(data.id))?;
                world
                    .resource_mut::<Selection>()
                    .retain(|id| *id != data.id);
            }
            EditorCommand::DeleteShapes { deleted, .. } => {
                for data in deleted.iter() {
                    if world.resource::<ShapeIndex>().get(data.id).is_none() {
                        spawn_shape(world, data);
                    }
                }
            }
            EditorCommand::SetTransforms(changes) => {
                for c in changes.iter() {
                    set_component(world, c.id, c.before);
                }
            }
            EditorCommand::SetShapes(changes) => {
                for c in changes.iter() {
                    set_component(world, c.id, c.before.clone());
                }
            }
            EditorCommand::SetFills(changes) => {
                for c in changes.iter() {
                    set_component(world, c.id, Fill(c.before));
                }
            }
            EditorCommand::Rename(c) => set_component(world, c.id, Name::new(c.before.clone())),
            EditorCommand::Group { commands, .. } => {
                for c in commands.iter_mut().rev() {
                    c.revert(world)?;
                }
            }
        }
        Ok(())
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

/// The undo and redo stacks.
#[derive(Resource, Debug)]
pub struct History {
    undo: Vec<EditorCommand>,
    redo: Vec<EditorCommand>,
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
            cap: 500,
            last_error: None,
        }
    }
}

impl History {
    /// The label of the command undo would revert.
    pub fn undo_label(&self) -> Option<String> {
        self.undo.last().map(EditorCommand::label)
    }

    /// The label of the command redo would apply.
    pub fn redo_label(&self) -> Option<String> {
        self.redo.last().map(EditorCommand::label)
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
    let result = command.apply(world);
    let mut history = world.resource_mut::<History>();
    match &result {
        Ok(()) => {
            history.undo.push(command);
            history.redo.clear();
            if history.undo.len() > history.cap {
                let excess = history.undo.len() - history.cap;
                history.undo.drain(..excess);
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
    let Some(mut command) = world.resource_mut::<History>().undo.pop() else {
        return false;
    };
    if let Err(e) = command.revert(world) {
        warn!("undo failed: {e}");
    }
    world.resource_mut::<History>().redo.push(command);
    true
}

/// Re-applies the last undone command. Returns false when there was nothing to redo.
pub fn redo(world: &mut World) -> bool {
    let Some(mut command) = world.resource_mut::<History>().redo.pop() else {
        return false;
    };
    match command.apply(world) {
        Ok(()) => world.resource_mut::<History>().undo.push(command),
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
    collect_shape(world, id)
}
