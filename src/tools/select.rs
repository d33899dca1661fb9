//! Select tool: click to select (Shift adds), drag on empty canvas to box-select, drag a shape to
//! move the selection (anywhere on its body, the pivot marker included), drag a handle to scale
//! (Shift keeps aspect, Alt scales from the centre) or rotate (Shift snaps to 15 degrees),
//! Alt+drag the pivot marker to move the pivot. Each drag previews live and records one command on
//! release; Escape during a drag puts everything back.
//!
//! Shapes may be children of other shapes: handles sit on their world outline, and the new pivots
//! are taken back into each parent's space. A selected child of a selected parent is carried by the
//! parent rather than moved twice; moving a parent's pivot keeps its children where they are.
//! Moving the pivot of an animated shape rewrites its keys (and its children's) so the drawing
//! stays put at every frame, not only at the playhead (see [`crate::pivot`]).

use bevy::prelude::*;
use inbetween_shapes::{Shape, ShapeId};

use super::frame::{self, FrameShape, HandleKind, SelectionFrame};
use super::{
    ActiveTool, DRAG_THRESHOLD_PX, HANDLE_RADIUS_PX, ROTATE_OFFSET_PX, ShapeQuery, Tool, entity_of,
    frame_shape, frame_shapes, topmost_at, transform_roots,
};
use crate::animation::{TrackSet, TrackSets};
use crate::document::DocumentSettings;
use crate::edit_session::EditSession;
use crate::history::{Change, EditorCommand, SubmitCommand};
use crate::input::{PointerEvent, PointerKind};
use crate::selection::Selection;
use crate::view::CanvasView;

/// What a press landed on.
#[derive(Clone, Debug, PartialEq)]
pub enum PressTarget {
    /// A shape; `was_selected` tells a click on a selected shape from a new pick.
    Shape {
        /// The shape.
        id: ShapeId,
        /// It was selected before the press.
        was_selected: bool,
    },
    /// Empty canvas.
    Empty,
}

/// State of the select tool.
#[derive(Resource, Default, Debug, Clone, PartialEq)]
pub enum SelectTool {
    /// Waiting for a press.
    #[default]
    Ready,
    /// Pressed, not yet dragged far enough to be a drag.
    Pressed {
        /// Screen position of the press.
        screen: Vec2,
        /// World position of the press.
        world: Vec2,
        /// What was under it.
        target: PressTarget,
        /// Shift was held.
        shift: bool,
    },
    /// Moving the selection.
    Translating {
        /// World position of the press.
        start: Vec2,
        /// The selection as it was.
        originals: Vec<FrameShape>,
        /// The last previewed transforms.
        current: Vec<Transform>,
        /// The drag's preview.
        edit: EditSession,
    },
    /// Dragging a scale handle.
    Scaling {
        /// The handle direction.
        handle: IVec2,
        /// The frame as it was.
        frame: SelectionFrame,
        /// The selection as it was.
        originals: Vec<FrameShape>,
        /// The last previewed transforms.
        current: Vec<Transform>,
        /// The drag's preview.
        edit: EditSession,
    },
    /// Dragging the rotate handle.
    Rotating {
        /// World position of the press.
        start: Vec2,
        /// The frame as it was.
        frame: SelectionFrame,
        /// The selection as it was.
        originals: Vec<FrameShape>,
        /// The last previewed transforms.
        current: Vec<Transform>,
        /// The drag's preview.
        edit: EditSession,
    },
    /// Dragging the pivot of a single shape (Alt+drag on the pivot marker).
    MovingPivot {
        /// The shape as it was.
        original: FrameShape,
        /// Its keys as they were (boxed: the other states are small).
        tracks: Box<TrackSet>,
        /// Its children, their local transforms and keys as they were (they move the other way
        /// in its space, so they stay put in the world).
        children: Vec<PivotChild>,
        /// The last previewed transform and geometry.
        current: Option<(Transform, Shape)>,
        /// The drag's preview.
        edit: EditSession,
    },
    /// Dragging a selection box (world corners).
    BoxSelecting {
        /// Where the press was.
        start: Vec2,
        /// Where the pointer is.
        current: Vec2,
        /// Shift was held: add to the selection.
        additive: bool,
    },
}

fn transform_changes(originals: &[FrameShape], current: &[Transform]) -> EditorCommand {
    EditorCommand::SetTransforms(
        originals
            .iter()
            .zip(current)
            .map(|(o, c)| Change {
                id: o.id,
                before: o.transform,
                after: *c,
            })
            .collect(),
    )
}

/// A child of a shape whose pivot moves, as it was.
#[derive(Clone, Debug, PartialEq)]
pub struct PivotChild {
    /// The child.
    pub id: ShapeId,
    /// Its local transform.
    pub transform: Transform,
    /// Its keys.
    pub tracks: TrackSet,
}

/// The new pivot in the shape's old local space (children shift by minus it).
fn pivot_delta(original: &FrameShape, transform: &Transform) -> Vec2 {
    original.world().inverse().transform_point2(
        original
            .parent
            .transform_point2(transform.translation.truncate()),
    )
}

/// The pivot move at the playhead: the geometry, the shape's transform and its children's (what a
/// drag previews).
fn pivot_command(
    original: &FrameShape,
    children: &[PivotChild],
    transform: Transform,
    shape: Shape,
) -> EditorCommand {
    let d = pivot_delta(original, &transform);
    let mut transforms = vec![Change {
        id: original.id,
        before: original.transform,
        after: transform,
    }];
    transforms.extend(children.iter().map(|c| {
        let mut after = c.transform;
        after.translation -= d.extend(0.0);
        Change {
            id: c.id,
            before: c.transform,
            after,
        }
    }));
    EditorCommand::Group {
        label: "Move Pivot".into(),
        commands: vec![
            EditorCommand::SetShapes(vec![Change {
                id: original.id,
                before: original.shape.clone(),
                after: shape,
            }]),
            EditorCommand::SetTransforms(transforms),
        ],
    }
}

/// The recorded pivot move: [`pivot_command`] plus the keys of the shape and its children,
/// rewritten so the drawing stays put at every frame of a `frames` long document. The tracks of
/// every shape it moves are in it (changed or not), so the edit is not also keyed at the playhead.
fn pivot_record(
    original: &FrameShape,
    tracks: &TrackSet,
    children: &[PivotChild],
    transform: Transform,
    shape: Shape,
    frames: u32,
) -> EditorCommand {
    let d = pivot_delta(original, &transform);
    let mut keys = vec![Change {
        id: original.id,
        before: tracks.clone(),
        after: crate::pivot::pivot_tracks(tracks, &original.transform, d, frames),
    }];
    keys.extend(children.iter().map(|c| Change {
        id: c.id,
        before: c.tracks.clone(),
        after: crate::pivot::child_tracks(&c.tracks, d),
    }));
    let mut command = pivot_command(original, children, transform, shape);
    if let EditorCommand::Group { commands, .. } = &mut command {
        commands.push(EditorCommand::SetTracks(keys));
    }
    command
}

/// The children of a shape with their local transforms and keys.
fn children_of(shapes: &ShapeQuery, tracks: &TrackSets, id: ShapeId) -> Vec<PivotChild> {
    let Some(parent) = entity_of(shapes, id) else {
        return Vec::new();
    };
    shapes
        .iter()
        .filter(|(.., c)| c.is_some_and(|c| c.parent() == parent))
        .map(|(e, id, _, t, _)| PivotChild {
            id: *id,
            transform: *t,
            tracks: tracks.of(e),
        })
        .collect()
}

/// World-space bounds of a shape's outline.
fn world_bounds(s: &FrameShape) -> Rect {
    let a = s.world();
    s.shape
        .outline()
        .into_iter()
        .map(|p| a.transform_point2(p))
        .fold(None, |r: Option<Rect>, p| {
            Some(r.map_or(Rect::from_center_size(p, Vec2::ZERO), |r| r.union_point(p)))
        })
        .unwrap_or_default()
}

/// Runs the select tool.
#[allow(clippy::too_many_arguments)]
pub fn run_select_tool(
    mut state: ResMut<SelectTool>,
    mut events: MessageReader<PointerEvent>,
    shapes: ShapeQuery,
    tracks: Res<TrackSets>,
    settings: Res<DocumentSettings>,
    view: Res<CanvasView>,
    mut selection: ResMut<Selection>,
    active: Res<ActiveTool>,
    mut submit: MessageWriter<SubmitCommand>,
    path_edit: Res<super::path_edit::PathEdit>,
) {
    // A key or handle of a motion path has the pointer (grabbed this frame or earlier).
    if active.0 != Tool::Select || path_edit.is_dragging() {
        events.clear();
        return;
    }
    let px = view.pixel();
    for event in events.read() {
        let p = event.world;
        let next = match (event.kind, std::mem::take(&mut *state)) {
            (PointerKind::Press, _) => {
                let all = frame_shapes(&shapes, &selection);
                let frame = SelectionFrame::around(&all);
                let current = transform_roots(&shapes, &selection);
                let handle = frame.and_then(|f| {
                    f.handle_at(
                        p,
                        HANDLE_RADIUS_PX * px,
                        ROTATE_OFFSET_PX * px,
                        event.modifiers.alt,
                    )
                });
                match (handle, frame) {
                    (Some(HandleKind::Scale(dir)), Some(frame)) => SelectTool::Scaling {
                        handle: dir,
                        frame,
                        current: current.iter().map(|s| s.transform).collect(),
                        originals: current,
                        edit: EditSession::default(),
                    },
                    (Some(HandleKind::Rotate), Some(frame)) => SelectTool::Rotating {
                        start: p,
                        frame,
                        current: current.iter().map(|s| s.transform).collect(),
                        originals: current,
                        edit: EditSession::default(),
                    },
                    (Some(HandleKind::Pivot), Some(_)) if all.len() == 1 => {
                        SelectTool::MovingPivot {
                            children: children_of(&shapes, &tracks, all[0].id),
                            tracks: Box::new(
                                entity_of(&shapes, all[0].id)
                                    .map(|e| tracks.of(e))
                                    .unwrap_or_default(),
                            ),
                            original: all[0].clone(),
                            current: None,
                            edit: EditSession::default(),
                        }
                    }
                    _ => {
                        let target = match topmost_at(&shapes, p) {
                            Some(id) => {
                                let was_selected = selection.contains(&id);
                                if event.modifiers.shift {
                                    selection.toggle(id);
                                } else if !was_selected {
                                    selection.set_single(id);
                                }
                                PressTarget::Shape { id, was_selected }
                            }
                            None => PressTarget::Empty,
                        };
                        SelectTool::Pressed {
                            screen: event.screen,
                            world: p,
                            target,
                            shift: event.modifiers.shift,
                        }
                    }
                }
            }
            (
                PointerKind::Move,
                SelectTool::Pressed {
                    screen,
                    world,
                    target,
                    shift,
                },
            ) => {
                if event.screen.distance(screen) < DRAG_THRESHOLD_PX {
                    SelectTool::Pressed {
                        screen,
                        world,
                        target,
                        shift,
                    }
                } else {
                    match target {
                        PressTarget::Shape { id, .. } if selection.contains(&id) => {
                            let originals = transform_roots(&shapes, &selection);
                            let current = frame::translated(&originals, p - world);
                            let mut edit = EditSession::default();
                            submit.write(edit.preview(transform_changes(&originals, &current)));
                            SelectTool::Translating {
                                start: world,
                                originals,
                                current,
                                edit,
                            }
                        }
                        PressTarget::Shape { .. } => SelectTool::Ready,
                        PressTarget::Empty => SelectTool::BoxSelecting {
                            start: world,
                            current: p,
                            additive: shift,
                        },
                    }
                }
            }
            (
                PointerKind::Move,
                SelectTool::Translating {
                    start,
                    originals,
                    mut edit,
                    ..
                },
            ) => {
                let current = frame::translated(&originals, p - start);
                submit.write(edit.preview(transform_changes(&originals, &current)));
                SelectTool::Translating {
                    start,
                    originals,
                    current,
                    edit,
                }
            }
            (
                PointerKind::Move,
                SelectTool::Scaling {
                    handle,
                    frame,
                    originals,
                    current,
                    mut edit,
                },
            ) => {
                let current = match frame.scale_factors(
                    handle,
                    p,
                    event.modifiers.shift,
                    event.modifiers.alt,
                ) {
                    Some((f, anchor)) => frame.scaled(&originals, f, anchor),
                    None => current,
                };
                submit.write(edit.preview(transform_changes(&originals, &current)));
                SelectTool::Scaling {
                    handle,
                    frame,
                    originals,
                    current,
                    edit,
                }
            }
            (
                PointerKind::Move,
                SelectTool::Rotating {
                    start,
                    frame,
                    originals,
                    mut edit,
                    ..
                },
            ) => {
                let delta = frame.rotation_delta(&originals, start, p, event.modifiers.shift);
                let current = frame.rotated(&originals, delta);
                submit.write(edit.preview(transform_changes(&originals, &current)));
                SelectTool::Rotating {
                    start,
                    frame,
                    originals,
                    current,
                    edit,
                }
            }
            (
                PointerKind::Move,
                SelectTool::MovingPivot {
                    original,
                    tracks,
                    children,
                    current,
                    mut edit,
                },
            ) => {
                let current = frame::move_pivot(&original, p).or(current);
                if let Some((t, s)) = &current {
                    submit.write(edit.preview(pivot_command(&original, &children, *t, s.clone())));
                }
                SelectTool::MovingPivot {
                    original,
                    tracks,
                    children,
                    current,
                    edit,
                }
            }
            (
                PointerKind::Move,
                SelectTool::BoxSelecting {
                    start, additive, ..
                },
            ) => SelectTool::BoxSelecting {
                start,
                current: p,
                additive,
            },
            (PointerKind::Release, SelectTool::Pressed { target, shift, .. }) => {
                match target {
                    PressTarget::Empty if !shift => selection.clear(),
                    // A plain click on one shape of a multi-selection picks it alone.
                    PressTarget::Shape {
                        id,
                        was_selected: true,
                    } if !shift => selection.set_single(id),
                    _ => {}
                }
                SelectTool::Ready
            }
            (
                PointerKind::Release,
                SelectTool::Translating {
                    originals,
                    current,
                    mut edit,
                    ..
                }
                | SelectTool::Scaling {
                    originals,
                    current,
                    mut edit,
                    ..
                }
                | SelectTool::Rotating {
                    originals,
                    current,
                    mut edit,
                    ..
                },
            ) => {
                if originals
                    .iter()
                    .zip(&current)
                    .any(|(o, c)| o.transform != *c)
                {
                    submit.write(edit.commit(transform_changes(&originals, &current)));
                }
                SelectTool::Ready
            }
            (
                PointerKind::Release,
                SelectTool::MovingPivot {
                    original,
                    tracks,
                    children,
                    current,
                    mut edit,
                },
            ) => {
                if let Some((t, s)) = current {
                    submit.write(edit.commit(pivot_record(
                        &original,
                        &tracks,
                        &children,
                        t,
                        s,
                        settings.frames,
                    )));
                }
                SelectTool::Ready
            }
            (
                PointerKind::Release,
                SelectTool::BoxSelecting {
                    start,
                    current,
                    additive,
                },
            ) => {
                let area = Rect::from_corners(start, current);
                if !additive {
                    selection.clear();
                }
                let all: Vec<FrameShape> = shapes
                    .iter()
                    .filter_map(|(e, ..)| frame_shape(&shapes, e))
                    .collect();
                for s in &all {
                    let b = world_bounds(s);
                    if area.contains(b.min) && area.contains(b.max) && !selection.contains(&s.id) {
                        selection.push(s.id);
                    }
                }
                SelectTool::Ready
            }
            (_, other) => other,
        };
        *state = next;
    }
}

impl super::ToolState for SelectTool {
    fn cancel(&mut self, restore: &mut Vec<SubmitCommand>) -> bool {
        cancel(self, restore)
    }
}

/// Escape: abandons a drag in progress, restoring what it previewed. Returns true if there was one.
pub fn cancel(state: &mut SelectTool, submit: &mut Vec<SubmitCommand>) -> bool {
    match std::mem::take(state) {
        SelectTool::Translating { mut edit, .. }
        | SelectTool::Scaling { mut edit, .. }
        | SelectTool::Rotating { mut edit, .. }
        | SelectTool::MovingPivot { mut edit, .. } => {
            edit.cancel_into(submit);
            true
        }
        SelectTool::BoxSelecting { .. } | SelectTool::Pressed { .. } => true,
        SelectTool::Ready => false,
    }
}
