//! The egui panels: one file per panel, each a plain struct whose `ui` method draws it and returns
//! what the user asked for as [`UiIntent`]s. Panels never touch the document; [`editor_ui`] turns
//! their intents into actions and commands, and gives the canvas the space the panels leave.

pub mod bake;
pub mod chains;
pub mod clips;
pub mod colour;
pub mod event_row;
pub mod export;
pub mod files;
pub mod graph;
pub mod graph_channels;
pub mod graph_curves;
pub mod graph_edit;
pub mod graph_view;
pub mod images;
pub mod inspector;
pub mod keyed_values;
pub mod menu;
pub mod motion;
pub mod onion;
pub mod speed;
pub mod timeline;
pub mod timeline_index;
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
use crate::view::CanvasView;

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
    /// The File menu's dialogs.
    pub files: files::FileDialogs,
    /// The timeline.
    pub timeline: timeline::TimelinePanel,
    /// The timeline's graph tab.
    pub graph: graph::GraphPanel,
    /// The tracks of the shapes the graph shows.
    pub graph_tracks: graph::TrackCache,
    /// File > Export's dialog.
    pub export: export::ExportDialog,
    /// View > Onion Skin Settings.
    pub onion: onion::OnionPanel,
    /// The inspector's Motion section.
    pub motion: motion::MotionSection,
    /// The inspector's Keyed values section.
    pub keyed_values: keyed_values::KeyedValuesSection,
    /// The inspector's Images section.
    pub images: images::ImagesSection,
    /// The clip bar over the timeline.
    pub clips: clips::ClipBar,
    /// The event row under it.
    pub events: event_row::EventRow,
}

impl crate::edit_session::CancelGestures for Panels {
    fn cancel_gestures(&mut self, restore: &mut Vec<SubmitCommand>) -> bool {
        // Each panel's own edits; `|` so that every one is cancelled.
        self.inspector.cancel(restore)
            | self.timeline.cancel(restore)
            | self.graph.cancel(restore)
            | self.onion.cancel(restore)
            | self.motion.cancel(restore)
            | self.keyed_values.cancel(restore)
            | self.events.cancel()
    }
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
            Option<&'static inbetween_ik::IkRestPose>,
        ),
    >,
    history: Res<'w, History>,
    keymap: Res<'w, Keymap>,
    active: Res<'w, ActiveTool>,
    pointer: Res<'w, PointerState>,
    flow: Res<'w, crate::actions::FileFlow>,
    document: Res<'w, crate::document_session::OpenDocument>,
    recent: Res<'w, crate::document_session::RecentFiles>,
    recovery: Option<Res<'w, crate::document_session::Recovery>>,
    index: Res<'w, crate::document::ShapeIndex>,
    tracks: Res<'w, crate::animation::TrackSets>,
    clips: Res<'w, crate::document::DocumentClips>,
    event_log: Res<'w, crate::event_log::EventLog>,
    preview: Res<'w, crate::mix_preview::MixPreview>,
    clock: Option<Res<'w, inbetween_keyframes::KeyframeClock>>,
    auto_key: Res<'w, crate::animation::AutoKey>,
    export: Res<'w, crate::export::task::ExportTask>,
    onion: Res<'w, crate::onion::OnionSkins>,
    motion_paths: Res<'w, crate::viewport::motion_path::MotionPaths>,
    parts: Query<
        'w,
        's,
        (
            &'static inbetween_scene::PartImages,
            Option<&'static inbetween_shapes::ShownImage>,
        ),
    >,
}

impl UiData<'_, '_> {
    /// Which track components `entity` has and when each last changed.
    fn track_ticks(&self, entity: Entity) -> graph::TrackTicks {
        self.tracks.stamp(entity)
    }

    fn shape_data(&self, id: ShapeId) -> Option<ShapeData> {
        let entity = self.index.get(id)?;
        self.shapes
            .get(entity)
            .ok()
            .map(|(id, name, t, shape, fill, rest)| {
                ShapeData::of(*id, Some(name), t, rest, shape, Some(fill))
            })
    }
}

/// The longest gap between the two clicks of a double click, seconds (a triple click's
/// three: twice that).
pub const DOUBLE_CLICK_SECONDS: f64 = 0.5;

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
    mut key_selection: ResMut<crate::animation::KeySelection>,
    (mut timeline_index, mut index_source, keyboard, mut panel_keys, mut event_selection): (
        ResMut<timeline_index::TimelineIndex>,
        timeline_index::IndexSource,
        Res<ButtonInput<KeyCode>>,
        ResMut<crate::input::PanelKeys>,
        ResMut<crate::clip_list::EventSelection>,
    ),
    mut fitted: Local<bool>,
    mut was_tall: Local<bool>,
) -> Result {
    index_source.refresh(&mut timeline_index);
    let ctx = contexts.ctx_mut()?;
    // No bounding box per shape before tessellating: the panels paint inside their clip
    // rectangles, and the graph's curves are one mesh of thousands of vertices that is always in
    // view, whose bounds egui would otherwise recompute every frame.
    if ctx.tessellation_options(|o| o.coarse_tessellation_culling) {
        ctx.tessellation_options_mut(|o| o.coarse_tessellation_culling = false);
    }
    // egui times a click by the real time of the frame it arrives in, so when frames are slow (a
    // debug build on a software renderer: 200 ms) the two releases of a double click fall two
    // frames, 0.4 s, apart, past egui's 0.3 s. Half a second, the desktop's usual double-click
    // time (Windows' default), takes frames up to 250 ms; slower ones still split it.
    if ctx.options(|o| o.input_options.max_double_click_delay) != DOUBLE_CLICK_SECONDS {
        ctx.options_mut(|o| o.input_options.max_double_click_delay = DOUBLE_CLICK_SECONDS);
    }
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
            &data.recent.0,
            data.onion.enabled,
            data.motion_paths.enabled,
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
            intents.extend(panels.inspector.ui(ui, &selected, document.page_color));
            let motion = match selection.as_slice() {
                [id] => data.index.get(*id).map(|e| (*id, data.tracks.of(e))),
                _ => None,
            };
            intents.extend(panels.motion.ui(
                ui,
                motion.as_ref().map(|(id, t)| (*id, t)),
                data.motion_paths.enabled,
            ));
            let frame = data.clock.as_ref().map_or(0, |c| c.frame());
            let part = motion.as_ref().and_then(|(id, tracks)| {
                let (images, shown) = data.parts.get(data.index.get(*id)?).ok()?;
                Some(images::PartView {
                    id: *id,
                    images,
                    shown: shown
                        .copied()
                        .unwrap_or_default()
                        .index(images.0.len())
                        .unwrap_or(0),
                    tracks,
                    frame,
                    auto_key: data.auto_key.0,
                })
            });
            intents.extend(panels.images.ui(ui, part));
            intents.extend(panels.keyed_values.ui(
                ui,
                motion.as_ref().map(|(id, t)| (*id, t)),
                frame,
            ));
        });
    // The graph and speed tabs need room for curves; the dope sheet keeps its rows compact.
    // (Switching tabs resizes the canvas once; nothing drags across it.)
    let tall_tab = panels.timeline.tab != timeline::TimelineTab::DopeSheet;
    // Only a text field keeps keys from the graph (a focused button does not).
    let text_focus = ctx.text_edit_focused();
    let ctrl = keyboard.any_pressed([
        KeyCode::ControlLeft,
        KeyCode::ControlRight,
        KeyCode::SuperLeft,
        KeyCode::SuperRight,
    ]);
    let pressed = |k: KeyCode| !text_focus && !ctrl && keyboard.just_pressed(k);
    let mut over_timeline = false;
    egui::Panel::bottom("timeline")
        .exact_size(if tall_tab { 330.0 } else { 200.0 })
        .show(&mut root, |ui| {
            over_timeline = ui.rect_contains_pointer(ui.max_rect());
            // Tab switches the tabs over the timeline, or anywhere when no text field has focus.
            if keyboard.just_pressed(KeyCode::Tab) && (over_timeline || !text_focus) {
                panels.timeline.tab = panels.timeline.tab.toggled();
            }
            let status = timeline::Status {
                tool: data.active.0,
                zoom: view.zoom,
                // Page coordinates only where they mean something: over the canvas.
                cursor: data
                    .pointer
                    .screen
                    .filter(|_| data.pointer.over_canvas)
                    .map(|s| view.screen_to_world(s)),
                error: data.history.last_error.clone(),
            };
            let transport = timeline::Transport {
                frame: data.clock.as_ref().map_or(0, |c| c.frame()),
                fps: document.fps,
                frames: document.frames,
                playing: data.clock.as_ref().is_some_and(|c| c.is_playing()),
                looping: data
                    .clock
                    .as_ref()
                    .is_some_and(|c| c.loop_mode() != inbetween_keyframes::LoopMode::Once),
                auto_key: data.auto_key.0,
            };
            // The tracks of a shape, cloned only when a key drag starts.
            let tracks_of = |id: ShapeId| data.index.get(id).map(|e| data.tracks.of(e));
            let preview = data
                .preview
                .player
                .is_some()
                .then_some(data.preview.status.as_str());
            panels.clips.ui(ui, &data.clips, preview, &mut intents);
            // Over the dope sheet or the graph the markers sit on their frames' x; the speed
            // graph's axis is its motion's own time, so the row waits for the other tabs.
            let event_layout = match panels.timeline.tab {
                timeline::TimelineTab::DopeSheet => Some(panels.timeline.layout.clone()),
                timeline::TimelineTab::Graph => Some(panels.graph.time_layout()),
                timeline::TimelineTab::Speed => None,
            };
            if let Some(layout) = event_layout {
                let shown = data.clips.clips.get(data.clips.current);
                let log: Vec<String> = data.event_log.recent.iter().cloned().collect();
                let shown = shown.map_or(("", &[][..]), |c| (c.name.as_str(), &c.events[..]));
                // The selection is editor state: changed only when a click changes it.
                let mut events = event_selection.bypass_change_detection().clone();
                let picked = panels.events.ui(
                    ui,
                    shown,
                    &mut events,
                    transport.frames,
                    &layout,
                    transport.frame,
                    &log,
                    &mut intents,
                );
                if *event_selection != events {
                    *event_selection = events;
                }
                if picked && !key_selection.0.is_empty() {
                    key_selection.0.clear();
                }
            }
            let (timeline_intents, keys) = panels.timeline.ui(
                ui,
                &timeline_index,
                &selection,
                &key_selection,
                transport,
                &status,
                &tracks_of,
            );
            intents.extend(timeline_intents);
            let mut keys = keys;
            if panels.timeline.tab == timeline::TimelineTab::Graph {
                let graph_tracks = &mut panels.graph_tracks;
                let shapes: Vec<graph::GraphShape> = selection
                    .iter()
                    .filter_map(|id| {
                        let e = data.index.get(*id)?;
                        let name = data.shapes.get(e).ok()?.1.to_string();
                        let tracks =
                            graph_tracks.get(*id, data.track_ticks(e), || data.tracks.of(e));
                        Some(graph::GraphShape {
                            id: *id,
                            name,
                            tracks,
                        })
                    })
                    .collect();
                graph_tracks.keep(&shapes);
                // The graph's keys act while the pointer is over it, or while a gesture of its
                // own (an S scale) runs.
                let hover = ui.rect_contains_pointer(ui.available_rect_before_wrap());
                let own = hover || panels.graph.busy();
                let graph_keys = if own {
                    let digits = [
                        (KeyCode::Digit0, '0'),
                        (KeyCode::Digit1, '1'),
                        (KeyCode::Digit2, '2'),
                        (KeyCode::Digit3, '3'),
                        (KeyCode::Digit4, '4'),
                        (KeyCode::Digit5, '5'),
                        (KeyCode::Digit6, '6'),
                        (KeyCode::Digit7, '7'),
                        (KeyCode::Digit8, '8'),
                        (KeyCode::Digit9, '9'),
                        (KeyCode::Period, '.'),
                        (KeyCode::NumpadDecimal, '.'),
                    ];
                    graph::GraphKeys {
                        scale: pressed(KeyCode::KeyS),
                        frame_selection: pressed(KeyCode::KeyF),
                        frame_all: pressed(KeyCode::Home),
                        delete: pressed(KeyCode::KeyX),
                        cancel: pressed(KeyCode::Escape),
                        confirm: pressed(KeyCode::Enter) || pressed(KeyCode::NumpadEnter),
                        backspace: pressed(KeyCode::Backspace),
                        handle_menu: pressed(KeyCode::KeyV),
                        timing_menu: pressed(KeyCode::KeyT),
                        typed: if panels.graph.busy() {
                            digits
                                .iter()
                                .filter(|(k, _)| pressed(*k))
                                .map(|(_, c)| *c)
                                .collect()
                        } else {
                            String::new()
                        },
                    }
                } else {
                    graph::GraphKeys::default()
                };
                let frame = data.clock.as_ref().map_or(0, |c| c.frame());
                let (graph_intents, graph_selection) =
                    panels
                        .graph
                        .ui(ui, &shapes, &key_selection, frame, &graph_keys);
                intents.extend(graph_intents);
                keys = graph_selection.or(keys);
                // Next frame's shortcuts leave the graph's keys to it.
                let busy = panels.graph.busy();
                let mut taken = Vec::new();
                if hover || busy {
                    taken.extend([KeyCode::KeyF, KeyCode::Home, KeyCode::KeyS, KeyCode::KeyX]);
                    // V and T open the graph's key menus only when there are keys to set; with
                    // none, V still picks the select tool.
                    let has_keys = keys
                        .as_ref()
                        .map_or(!key_selection.0.is_empty(), |k| !k.is_empty());
                    if has_keys {
                        taken.extend([KeyCode::KeyV, KeyCode::KeyT]);
                    }
                }
                if busy {
                    // Escape cancels the gesture, not the shape selection; digits and the
                    // period type a factor, not a key jump.
                    taken.extend([
                        KeyCode::Escape,
                        KeyCode::Enter,
                        KeyCode::Backspace,
                        KeyCode::Period,
                        KeyCode::Delete,
                    ]);
                }
                if panel_keys.0 != taken {
                    panel_keys.0 = taken;
                }
            } else {
                // Over the dope sheet, Home goes to the first frame (End to the last is global);
                // elsewhere it fits the page.
                let taken = if over_timeline {
                    if pressed(KeyCode::Home) {
                        intents.push(UiIntent::Action(crate::actions::EditorAction::FirstFrame));
                    }
                    vec![KeyCode::Home]
                } else {
                    Vec::new()
                };
                if panel_keys.0 != taken {
                    panel_keys.0 = taken;
                }
            }
            if let Some(keys) = keys {
                // The key selection is editor state, not the document; keys selected take the
                // place of selected event keys.
                if !keys.is_empty() && !event_selection.keys.is_empty() {
                    event_selection.keys.clear();
                }
                key_selection.0 = keys;
            }
        });

    intents.extend(panels.export.ui(
        ctx,
        &data.export,
        document.frames,
        data.document.path.as_ref(),
    ));
    intents.extend(panels.onion.ui(ctx, &data.onion));
    intents.extend(panels.files.ui(
        ctx,
        &data.flow,
        &data.document.display_name(),
        data.document.path.as_ref(),
        data.recovery.as_deref(),
    ));

    let canvas = root.available_rect_before_wrap();
    let canvas = Rect::new(canvas.min.x, canvas.min.y, canvas.max.x, canvas.max.y);
    if canvas.width() >= 1.0 && canvas.height() >= 1.0 && view.viewport != canvas {
        view.viewport = canvas;
        // The page is fitted once the canvas has its real size, on the first layout, and again
        // when the timeline grows or shrinks with its tab (the canvas changes height under it).
        if !*fitted || *was_tall != tall_tab {
            view.fit(document.page_size);
            *fitted = true;
        }
    }
    *was_tall = tall_tab;

    // Tab is the tab switch here, not egui's focus walk (a focused button would hold the keys
    // from the shortcuts).
    if keyboard.just_pressed(KeyCode::Tab) && !text_focus {
        ctx.memory_mut(|m| {
            if let Some(id) = m.focused() {
                m.surrender_focus(id);
            }
        });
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
