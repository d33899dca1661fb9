//! Fill tool: a click on a shape gives it the current fill colour.

use bevy::prelude::*;
use inbetween_shapes::Fill;

use super::{ActiveTool, ShapeQuery, Tool, ToolSettings, topmost_at};
use crate::history::{Change, EditorCommand, SubmitCommand};
use crate::input::{PointerEvent, PointerKind};
use crate::selection::Selection;

/// The fill tool has no state between clicks.
#[derive(Resource, Default, Debug, Clone, Copy, PartialEq)]
pub struct FillTool;

impl super::ToolState for FillTool {
    fn cancel(&mut self, _restore: &mut Vec<SubmitCommand>) -> bool {
        false
    }
}

/// Runs the fill tool.
pub fn run_fill_tool(
    mut events: MessageReader<PointerEvent>,
    shapes: ShapeQuery,
    fills: Query<(&inbetween_shapes::ShapeId, &Fill)>,
    settings: Res<ToolSettings>,
    mut selection: ResMut<Selection>,
    active: Res<ActiveTool>,
    mut submit: MessageWriter<SubmitCommand>,
) {
    if active.0 != Tool::Fill {
        events.clear();
        return;
    }
    for event in events.read() {
        if event.kind != PointerKind::Press {
            continue;
        }
        let Some(id) = topmost_at(&shapes, event.world) else {
            continue;
        };
        selection.set_single(id);
        let Some((_, before)) = fills.iter().find(|(sid, _)| **sid == id) else {
            continue;
        };
        if before.0 == settings.fill {
            continue;
        }
        submit.write(SubmitCommand::record(EditorCommand::SetFills(vec![
            Change {
                id,
                before: before.0,
                after: settings.fill,
            },
        ])));
    }
}
