//! Editor actions: what key bindings, menus and tool-box buttons ask for, as data. One exclusive
//! system carries them out, so a menu item and its shortcut do exactly the same thing.

use bevy::prelude::*;
use inbetween_shapes::ShapeId;

use crate::document::{DocumentSettings, ShapeIndex};
use crate::history::{self, EditorCommand};
use crate::input::PointerState;
use crate::selection::Selection;
use crate::tools::draw::DrawTool;
use crate::tools::select::{self, SelectTool};
use crate::tools::vertex::{self, VertexTool};
use crate::tools::{ActiveTool, Tool};
use crate::viewport::CanvasView;

/// Zoom factor of one zoom-in or zoom-out step.
pub const ZOOM_STEP: f32 = 1.25;

/// Something the user asked the editor to do.
#[derive(Message, Clone, Debug, PartialEq)]
pub enum EditorAction {
    /// Make a tool active.
    SelectTool(Tool),
    /// Delete the selected shapes.
    DeleteSelection,
    /// Abandon the drag in progress, or else clear the selection (Escape).
    Cancel,
    /// Undo the last command.
    Undo,
    /// Redo the last undone command.
    Redo,
    /// Select every shape.
    SelectAll,
    /// Zoom in about the canvas centre.
    ZoomIn,
    /// Zoom out about the canvas centre.
    ZoomOut,
    /// Fit the page in the canvas.
    FitPage,
    /// Quit the editor.
    Quit,
}

/// Carries out this frame's actions.
pub fn handle_actions(world: &mut World) {
    let actions: Vec<EditorAction> = world
        .resource_mut::<Messages<EditorAction>>()
        .drain()
        .collect();
    for action in actions {
        match action {
            EditorAction::SelectTool(tool) => {
                cancel_drags(world);
                world.resource_mut::<ActiveTool>().0 = tool;
            }
            EditorAction::DeleteSelection => {
                if !world.resource::<PointerState>().tool_drag {
                    let ids: Vec<ShapeId> = world.resource::<Selection>().0.clone();
                    if !ids.is_empty() {
                        let _ = history::execute(
                            world,
                            EditorCommand::DeleteShapes {
                                ids,
                                deleted: Vec::new(),
                            },
                        );
                    }
                }
            }
            EditorAction::Cancel => {
                if !cancel_drags(world) {
                    world.resource_mut::<Selection>().clear();
                }
            }
            EditorAction::Undo => {
                cancel_drags(world);
                history::undo(world);
            }
            EditorAction::Redo => {
                cancel_drags(world);
                history::redo(world);
            }
            EditorAction::SelectAll => {
                let mut q = world.query::<&ShapeId>();
                let all: Vec<ShapeId> = q.iter(world).copied().collect();
                let index = world.resource::<ShapeIndex>();
                let all = all
                    .into_iter()
                    .filter(|id| index.get(*id).is_some())
                    .collect();
                world.resource_mut::<Selection>().0 = all;
            }
            EditorAction::ZoomIn | EditorAction::ZoomOut => {
                let factor = if action == EditorAction::ZoomIn {
                    ZOOM_STEP
                } else {
                    1.0 / ZOOM_STEP
                };
                // Towards the cursor when it is on the canvas, else about the canvas centre.
                let pointer = world.resource::<PointerState>();
                let cursor = pointer.screen.filter(|_| pointer.over_canvas);
                let mut view = world.resource_mut::<CanvasView>();
                let anchor = cursor.unwrap_or(view.viewport.center());
                view.zoom_about(anchor, factor);
            }
            EditorAction::FitPage => {
                let page = world.resource::<DocumentSettings>().page_size;
                world.resource_mut::<CanvasView>().fit(page);
            }
            EditorAction::Quit => {
                world.write_message(AppExit::Success);
            }
        }
    }
}

/// Abandons any tool drag, applying the previews that restore the document. True if there was one.
fn cancel_drags(world: &mut World) -> bool {
    let mut restore = Vec::new();
    let mut any = select::cancel(&mut world.resource_mut::<SelectTool>(), &mut restore);
    any |= vertex::cancel(&mut world.resource_mut::<VertexTool>(), &mut restore);
    if *world.resource::<DrawTool>() != DrawTool::Ready {
        *world.resource_mut::<DrawTool>() = DrawTool::Ready;
        any = true;
    }
    for mut s in restore {
        let _ = s.command.apply(world);
    }
    if any {
        // The button is still down: ignore the rest of this drag.
        world.resource_mut::<PointerState>().tool_drag = false;
    }
    any
}
