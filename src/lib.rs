//! Inbetween, the editor: a 2D keyframe animation editor built on Bevy and the Inbetween plugins.
//!
//! [`EditorPlugin`] wires the shape plugin, input, tools, panels and the document together. The
//! binary (`src/main.rs`) adds it to Bevy's `DefaultPlugins`; tests add it to a headless app and
//! drive it with the same mouse and keyboard messages a window produces.
//!
//! One frame: in `PreUpdate` mouse and keys become [`input::PointerEvent`]s and
//! [`actions::EditorAction`]s (unless egui wants them); in `Update` the active tool turns pointer
//! events into [`history::EditorCommand`]s, which are applied in one place and recorded; the
//! panels draw in `EguiPrimaryContextPass` and emit more of the same; `PostUpdate` points the
//! camera, rebuilds shape meshes and renders.

pub mod actions;
pub mod animation;
pub mod bake;
pub mod capture;
pub mod chains;
pub mod clip_list;
pub mod clipboard;
pub mod dispatch;
pub mod document;
pub mod document_session;
pub mod draw_order;
pub mod edit_session;
pub mod event_log;
pub mod export;
pub mod headless;
pub mod history;
pub mod images;
pub mod input;
pub mod keys;
pub mod mix_preview;
pub mod motion;
pub mod onion;
pub mod pivot;
pub mod psd_import;
pub mod redraw;
pub mod selection;
pub mod tools;
pub mod ui;
pub mod view;
pub mod viewport;

use bevy::prelude::*;
use bevy_egui::{EguiPlugin, EguiPostUpdateSet, EguiPrimaryContextPass};
use edit_session::AddGestures;
use inbetween_shapes::ShapesPlugin;
use tools::AddTool;

/// Bevy's asset plugin with watching off: the editor reads and writes documents itself, and the
/// file watcher is only built in so that the run and test builds share one Bevy (Cargo.toml).
pub fn no_asset_watching() -> bevy::asset::AssetPlugin {
    bevy::asset::AssetPlugin {
        watch_for_changes_override: Some(false),
        ..default()
    }
}

/// The editor's system sets, in frame order.
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EditorSystems {
    /// `PreUpdate`: mouse and keyboard become pointer events and actions.
    Input,
    /// `Update`: the active tool turns pointer events into commands.
    Tools,
    /// `Update`: actions and commands are applied to the document, in one place.
    Apply,
    /// `Update`: what follows the applied commands (the inspector's rig view, title, autosave).
    Overlay,
    /// `EguiPrimaryContextPass`: the panels (menus, tool box, inspector, timeline, graph).
    Panels,
    /// `PostUpdate`: the camera, page and grid follow the view.
    View,
    /// `PostUpdate`, after sampling, IK and transform propagation: overlays are drawn on the pose
    /// this frame shows (drawn in `Update`, they would trail playback by a frame).
    Gizmos,
}

/// Background colour around the page.
pub const CANVAS_BACKGROUND: Color = Color::srgb(0.16, 0.17, 0.19);

/// The whole editor.
pub struct EditorPlugin;

impl Plugin for EditorPlugin {
    fn build(&self, app: &mut App) {
        if !app.is_plugin_added::<EguiPlugin>() {
            app.add_plugins(EguiPlugin::default());
        }
        // egui gets a camera of its own over the whole window; the canvas camera only has the
        // part the panels leave.
        app.world_mut()
            .resource_mut::<bevy_egui::EguiGlobalSettings>()
            .auto_create_primary_context = false;
        if !app.is_plugin_added::<ShapesPlugin>() {
            app.add_plugins(ShapesPlugin);
        }
        app.add_plugins((
            document_session::DocumentPlugin,
            animation::TimelinePlugin,
            onion::OnionPlugin,
        ));
        app.insert_resource(ClearColor(CANVAS_BACKGROUND))
            .init_resource::<document::DocumentSettings>()
            .init_resource::<document::DocumentClips>()
            .init_resource::<clip_list::EventSelection>()
            .init_resource::<clip_list::EventClipboard>()
            .init_resource::<document::ShapeIndex>()
            .init_resource::<history::History>()
            .init_resource::<selection::Selection>()
            .init_resource::<input::PointerState>()
            .init_resource::<input::HeldModifiers>()
            .init_resource::<input::Keymap>()
            .init_resource::<input::PanelKeys>()
            .init_resource::<tools::ActiveTool>()
            .init_resource::<tools::ToolSettings>()
            .init_resource::<viewport::CanvasView>()
            .init_resource::<ui::Panels>()
            .add_gestures::<ui::Panels>()
            .init_resource::<ui::timeline_index::TimelineIndex>()
            .init_resource::<export::task::ExportTask>()
            .add_message::<input::PointerEvent>()
            .add_message::<actions::EditorAction>()
            .add_message::<history::SubmitCommand>()
            .configure_sets(
                PreUpdate,
                EditorSystems::Input
                    .after(bevy::input::InputSystems)
                    .after(bevy_egui::EguiPreUpdateSet::ProcessInput),
            )
            .configure_sets(
                Update,
                (
                    EditorSystems::Tools,
                    EditorSystems::Apply,
                    EditorSystems::Overlay,
                )
                    .chain(),
            )
            .configure_sets(
                PostUpdate,
                EditorSystems::View
                    .after(EguiPostUpdateSet::EndPass)
                    .before(bevy::camera::CameraUpdateSystems),
            )
            .configure_sets(
                PostUpdate,
                EditorSystems::Gizmos.after(bevy::transform::TransformSystems::Propagate),
            )
            .add_systems(
                Startup,
                (
                    viewport::camera::spawn_canvas_camera,
                    viewport::page::spawn_page_and_grid,
                    fit_page_on_start,
                ),
            )
            .init_resource::<actions::FileFlow>()
            .init_resource::<images::ImageLibrary>()
            .init_resource::<tools::prefs::ToolPrefsFile>()
            .add_systems(PostStartup, tools::prefs::load_tool_prefs)
            .add_systems(Last, tools::prefs::save_tool_prefs)
            .init_resource::<clipboard::ShapeClipboard>()
            .add_observer(
                |_: On<document_session::DocumentReplaced>,
                 mut clipboard: ResMut<clipboard::ShapeClipboard>| {
                    clipboard.forget_document();
                },
            )
            .add_systems(
                Update,
                (
                    images::refresh_changed_images,
                    images::attach_part_textures,
                    dispatch::report_image_problems,
                )
                    .chain()
                    .in_set(EditorSystems::Overlay),
            )
            .add_observer(dispatch::drop_gestures_of_replaced_document)
            .add_observer(viewport::fit_replaced_document)
            .add_systems(
                PreUpdate,
                (
                    input::read_pointer,
                    input::read_shortcuts,
                    input::read_window_requests,
                )
                    .in_set(EditorSystems::Input),
            )
            .add_systems(
                PreUpdate,
                redraw::drop_unchanged_modifier_events
                    .after(bevy_egui::EguiPreUpdateSet::ProcessInput)
                    .before(bevy_egui::EguiPreUpdateSet::BeginPass),
            )
            .add_systems(
                Update,
                (
                    dispatch::cancel_on_focus_loss,
                    dispatch::handle_actions,
                    history::apply_submitted_commands,
                    export::task::poll_export,
                )
                    .chain()
                    .in_set(EditorSystems::Apply),
            )
            .add_systems(
                PostUpdate,
                (
                    tools::overlay::draw_overlays.in_set(EditorSystems::Gizmos),
                    redraw::request_redraw_while_busy,
                    redraw::wake_for_timers,
                ),
            )
            .init_resource::<animation::TrackSets>()
            .init_resource::<event_log::EventLog>()
            .init_resource::<mix_preview::MixPreview>()
            .add_systems(
                PostUpdate,
                mix_preview::end_finished_preview.after(inbetween_keyframes::KeyframeSystems::Play),
            )
            .add_systems(
                PostUpdate,
                event_log::log_passed_events.after(inbetween_keyframes::KeyframeSystems::Advance),
            )
            .add_systems(
                Update,
                animation::refresh_track_sets.before(EditorSystems::Tools),
            )
            .add_systems(
                EguiPrimaryContextPass,
                (animation::refresh_track_sets, ui::editor_ui)
                    .chain()
                    .in_set(EditorSystems::Panels),
            )
            .add_systems(
                PostUpdate,
                (
                    viewport::camera::sync_camera_to_view,
                    viewport::page::sync_page,
                    viewport::page::sync_grid,
                )
                    .in_set(EditorSystems::View),
            )
            .add_systems(
                PostUpdate,
                viewport::page::keep_backdrop_behind
                    .after(bevy::transform::TransformSystems::Propagate)
                    .before(bevy::camera::CameraUpdateSystems)
                    .before(bevy::camera::visibility::VisibilitySystems::UpdateFrusta),
            );
        // The tools: one line each (state, system; cancelled together by Escape and undo).
        // Joints and the IK handle share the bones overlay (tools::bones), drawn for both.
        use tools::overlay as o;
        app.add_tool::<tools::select::SelectTool, _, _>(
            tools::select::run_select_tool,
            o::select_overlay,
        )
        .add_tool::<tools::draw::DrawTool, _, _>(tools::draw::run_draw_tool, o::draw_tool_overlay)
        .add_tool::<tools::vertex::VertexTool, _, _>(
            tools::vertex::run_vertex_tool,
            o::vertex_overlay,
        )
        .add_tool::<tools::fill::FillTool, _, _>(tools::fill::run_fill_tool, o::no_overlay)
        .add_tool::<tools::joint::JointTool, _, _>(tools::joint::run_joint_tool, o::no_overlay)
        .add_tool::<tools::ik_handle::IkHandleTool, _, _>(
            tools::ik_handle::run_ik_tool,
            o::no_overlay,
        )
        // Keys and handles of motion paths, grabbed before the select tool sees the press.
        .add_tool::<tools::path_edit::PathEdit, _, _>(
            tools::path_edit::run_path_edit.before(tools::select::run_select_tool),
            o::no_overlay,
        )
        .add_plugins(viewport::motion_path::MotionPathPlugin);
        // Rigging: joints are Bevy's hierarchy; the document's IK chains are solved by IkPlugin
        // every frame after sampling, exactly as in a game, and the IK handle solves on demand.
        if !app.is_plugin_added::<inbetween_ik::IkPlugin>() {
            app.add_plugins(inbetween_ik::IkPlugin);
        }
        app.init_resource::<tools::ik_handle::IkToolSettings>()
            .add_systems(
                Update,
                ui::inspector::sync_rig_inspector.in_set(EditorSystems::Overlay),
            )
            .add_systems(
                PostUpdate,
                tools::bones::draw_bones.in_set(EditorSystems::Gizmos),
            );
    }
}

fn fit_page_on_start(
    settings: Res<document::DocumentSettings>,
    mut view: ResMut<viewport::CanvasView>,
) {
    view.fit(settings.page_size);
}
