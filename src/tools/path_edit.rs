//! Editing motion paths on the canvas with the select tool: press on a key marker of a selected
//! shape's motion path and drag to move the key; press on a Bezier or Hermite handle and drag to
//! turn it (the other handle follows the key's continuity). Each drag previews live and records
//! one `EditorCommand::SetTracks` on release; Escape puts the keys back. The positions are taken
//! into the parent's space at the key's frame, so a child's key lands under the pointer.
//!
//! Runs before the select tool in the same frame; while it drags, the select tool ignores the
//! pointer (see `select::run_select_tool`).

use bevy::math::Affine2;
use bevy::prelude::*;
use inbetween_keyframes::{PathKind, TranslationTrack};
use inbetween_shapes::ShapeId;

use super::{ActiveTool, HANDLE_RADIUS_PX, Tool};
use crate::animation::{TrackSet, TrackSets};
use crate::document::ShapeIndex;
use crate::edit_session::EditSession;
use crate::history::{Change, EditorCommand, SubmitCommand};
use crate::input::{PointerEvent, PointerKind};
use crate::motion::{HandleSide, handle_stored, move_handle, move_key};
use crate::view::CanvasView;
use crate::viewport::motion_path::MotionPaths;

/// What a press on a path took hold of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PathPart {
    /// The key's position.
    Key,
    /// One of its handles.
    Handle(HandleSide),
}

/// A drag on a motion path in progress.
#[derive(Clone, Debug, PartialEq)]
pub struct PathDrag {
    /// The shape.
    pub id: ShapeId,
    /// The key's index in its translation track.
    pub index: usize,
    /// What is dragged.
    pub part: PathPart,
    /// Pointer minus the grabbed point at the press (world), so the point does not jump.
    grab: Vec2,
    /// The parent's world affine at the key's frame.
    to_world: Affine2,
    /// The key's position in the parent's space at the press.
    origin: Vec2,
    /// The path kind (how handles are stored).
    kind: PathKind,
    /// The shape's tracks at the press.
    before: TrackSet,
    /// As last previewed.
    current: TrackSet,
    /// The drag's preview.
    edit: EditSession,
}

/// State of path editing.
#[derive(Resource, Default, Debug, Clone, PartialEq)]
pub enum PathEdit {
    /// Nothing held.
    #[default]
    Ready,
    /// Dragging a key or a handle.
    Dragging(Box<PathDrag>),
}

impl PathEdit {
    /// True while a key or handle is dragged (the select tool stands aside).
    pub fn is_dragging(&self) -> bool {
        matches!(self, PathEdit::Dragging(_))
    }
}

/// The key or handle of a shown path under world point `p` within `reach`: handles first (they
/// sit on top), then keys; the nearest wins.
pub fn hit(paths: &MotionPaths, p: Vec2, reach: f32) -> Option<(ShapeId, usize, PathPart, Vec2)> {
    let mut best: Option<(f32, (ShapeId, usize, PathPart, Vec2))> = None;
    let mut consider = |d: f32, item| {
        if d <= reach && best.as_ref().is_none_or(|b| d < b.0) {
            best = Some((d, item));
        }
    };
    for (id, path) in &paths.paths {
        for k in &path.keys {
            if let Some([h_in, h_out]) = k.handles {
                // A handle on top of its key (zero length) yields to the key.
                for (h, side) in [(h_in, HandleSide::In), (h_out, HandleSide::Out)] {
                    if h.distance(k.world) > reach * 0.5 {
                        consider(
                            h.distance(p) * 0.9,
                            (*id, k.index, PathPart::Handle(side), h),
                        );
                    }
                }
            }
            consider(k.world.distance(p), (*id, k.index, PathPart::Key, k.world));
        }
    }
    best.map(|(_, item)| item)
}

fn command(id: ShapeId, before: &TrackSet, after: &TrackSet) -> EditorCommand {
    EditorCommand::SetTracks(vec![Change {
        id,
        before: before.clone(),
        after: after.clone(),
    }])
}

/// The tracks with the dragged part at world point `target`.
fn dragged(drag: &PathDrag, target: Vec2) -> Option<TrackSet> {
    let inverse = drag.to_world.inverse();
    let local = inverse.transform_point2(target);
    if !local.is_finite() {
        return None;
    }
    let track = drag.before.get::<TranslationTrack>()?;
    let moved = match drag.part {
        PathPart::Key => move_key(track, drag.index, local)?,
        PathPart::Handle(side) => move_handle(
            track,
            drag.index,
            side,
            handle_stored(drag.kind, local - drag.origin),
        )?,
    };
    let mut out = drag.before.clone();
    out.put(moved);
    Some(out)
}

/// Runs path editing (select tool only, with motion paths shown).
#[allow(clippy::too_many_arguments)]
pub fn run_path_edit(
    mut state: ResMut<PathEdit>,
    mut events: MessageReader<PointerEvent>,
    paths: Res<MotionPaths>,
    view: Res<CanvasView>,
    active: Res<ActiveTool>,
    index: Res<ShapeIndex>,
    tracks: Res<TrackSets>,
    mut submit: MessageWriter<SubmitCommand>,
) {
    if active.0 != Tool::Select || !paths.enabled {
        events.clear();
        return;
    }
    let reach = HANDLE_RADIUS_PX * view.pixel();
    for event in events.read() {
        let next = match (event.kind, std::mem::take(&mut *state)) {
            (PointerKind::Press, PathEdit::Ready) if !event.modifiers.alt => {
                match hit(&paths, event.world, reach) {
                    Some((id, key, part, at)) => {
                        let path = &paths.paths[&id];
                        let marker = path.keys.iter().find(|k| k.index == key);
                        match (index.get(id), marker) {
                            (Some(entity), Some(marker)) => {
                                let before = tracks.of(entity);
                                PathEdit::Dragging(Box::new(PathDrag {
                                    id,
                                    index: key,
                                    part,
                                    grab: event.world - at,
                                    to_world: marker.to_world,
                                    origin: marker.local,
                                    kind: path.kind,
                                    current: before.clone(),
                                    before,
                                    edit: EditSession::default(),
                                }))
                            }
                            _ => PathEdit::Ready,
                        }
                    }
                    None => PathEdit::Ready,
                }
            }
            (PointerKind::Move, PathEdit::Dragging(mut drag)) => {
                if let Some(after) = dragged(&drag, event.world - drag.grab) {
                    let preview = command(drag.id, &drag.before, &after);
                    submit.write(drag.edit.preview(preview));
                    drag.current = after;
                }
                PathEdit::Dragging(drag)
            }
            (PointerKind::Release, PathEdit::Dragging(mut drag)) => {
                if drag.current != drag.before {
                    let done = command(drag.id, &drag.before, &drag.current);
                    submit.write(drag.edit.commit(done));
                }
                PathEdit::Ready
            }
            (_, other) => other,
        };
        *state = next;
    }
}

impl super::ToolState for PathEdit {
    fn cancel(&mut self, restore: &mut Vec<SubmitCommand>) -> bool {
        match std::mem::take(self) {
            PathEdit::Dragging(mut drag) => {
                drag.edit.cancel_into(restore);
                true
            }
            PathEdit::Ready => false,
        }
    }
}
