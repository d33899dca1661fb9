//! The egui panels: one file per panel, each a plain struct whose `ui` method draws it and returns
//! what the user asked for as [`UiIntent`]s. Panels never touch the document; [`editor_ui`] turns
//! their intents into actions and commands, and gives the canvas the space the panels leave.

pub mod inspector;
pub mod menu;
pub mod timeline;
pub mod toolbox;

use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use bevy_egui::{EguiContexts, egui};
use inbetween_shapes::{Fill, Shape, ShapeId};

use crate::actions::EditorAction;
use crate::document::{DocumentSettings, ShapeData};
use crate::history::{History, SubmitCommand};
use crate::input::{Keymap, PointerState};
use crate::selection::Selection;
use crate::tools::{ActiveTool, ToolSettings};
use crate::viewport::CanvasView;

/// What a panel asks for.
#[derive(Clone, Debug)]
pub enum UiIntent {
    /// An editor action (tool change, undo, zoom, ...).
    Action(EditorAction),
    /// A change to the document.
    Submit(SubmitCommand),
    /// Set the colour new shapes and the fill tool use.
    SetToolFill(Color),
    /// Replace the selection.
    Select(Vec<ShapeId>),
}

/// Panel state that lives across frames.
#[derive(Resource, Default)]
pub struct Panels {
    /// The inspector.
    pub inspector: inspector::InspectorPanel,
}

/// What the panels read.
#[derive(SystemParam)]
pub struct UiData<'w, 's> {
    shapes: Query<
        'w,
        's,
        (
            &'static ShapeId,
            &'static Name,
            &'static Transform,
            &'static Shape,
            &'static Fill,
        ),
    >,
    history: Res<'w, History>,
    keymap: Res<'w, Keymap>,
    active: Res<'w, ActiveTool>,
    pointer: Res<'w, PointerState>,
}

impl UiData<'_, '_> {
    fn shape_data(&self, id: ShapeId) -> Option<ShapeData> {
        self.shapes
            .iter()
            .find(|(sid, ..)| **sid == id)
            .map(|(id, name, t, shape, fill)| ShapeData {
                id: *id,
                name: name.to_string(),
                transform: *t,
                shape: shape.clone(),
                fill: fill.0,
            })
    }
}

/// Draws every panel, then hands the rest of the window to the canvas.
pub fn editor_ui(
    mut contexts: EguiContexts,
    mut panels: ResMut<Panels>,
    data: UiData,
    mut view: ResMut<CanvasView>,
    mut actions: MessageWriter<EditorAction>,
    mut submit: MessageWriter<SubmitCommand>,
    mut selection: ResMut<Selection>,
    mut settings: ResMut<ToolSettings>,
    document: Res<DocumentSettings>,
    mut fitted: Local<bool>,
) -> Result {
    let ctx = contexts.ctx_mut()?;
    let mut root = egui::Ui::new(
        ctx.clone(),
        "inbetween_root".into(),
        egui::UiBuilder::new()
            .layer_id(egui::LayerId::background())
            .max_rect(ctx.viewport_rect()),
    );
    let selected: Vec<ShapeData> = selection
        .iter()
        .filter_map(|id| data.shape_data(*id))
        .collect();
    let mut intents = Vec::new();

    egui::Panel::top("menu_bar").show(&mut root, |ui| {
        intents.extend(menu::MenuBar::ui(
            ui,
            &data.history,
            &data.keymap,
            !selected.is_empty(),
        ));
    });
    egui::Panel::left("tool_box")
        .exact_size(64.0)
        .show(&mut root, |ui| {
            intents.extend(toolbox::ToolBox::ui(
                ui,
                data.active.0,
                settings.fill,
                &data.keymap,
            ));
        });
    // Fixed sizes: a panel that grew with its content would shift the canvas under the pointer.
    egui::Panel::right("inspector")
        .exact_size(270.0)
        .show(&mut root, |ui| {
            intents.extend(panels.inspector.ui(ui, &selected));
        });
    egui::Panel::bottom("timeline")
        .exact_size(170.0)
        .show(&mut root, |ui| {
            let layers: Vec<(ShapeId, String, f32)> = data
                .shapes
                .iter()
                .map(|(id, name, t, ..)| (*id, name.to_string(), t.translation.z))
                .collect();
            let status = timeline::Status {
                tool: data.active.0,
                zoom: view.zoom,
                cursor: data.pointer.screen.map(|s| view.screen_to_world(s)),
                error: data.history.last_error.clone(),
            };
            intents.extend(timeline::TimelinePanel::ui(
                ui, &layers, &selection, &status,
            ));
        });

    let canvas = root.available_rect_before_wrap();
    let canvas = Rect::new(canvas.min.x, canvas.min.y, canvas.max.x, canvas.max.y);
    if canvas.width() >= 1.0 && canvas.height() >= 1.0 && view.viewport != canvas {
        view.viewport = canvas;
        // The page is fitted once the canvas has its real size, on the first layout.
        if !*fitted {
            view.fit(document.page_size);
            *fitted = true;
        }
    }

    for intent in intents {
        match intent {
            UiIntent::Action(a) => {
                actions.write(a);
            }
            UiIntent::Submit(s) => {
                submit.write(s);
            }
            // Tool settings and the selection are editor state, not the document.
            UiIntent::SetToolFill(c) => settings.fill = c,
            UiIntent::Select(ids) => selection.0 = ids,
        }
    }
    Ok(())
}
