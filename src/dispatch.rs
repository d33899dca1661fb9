//! Carries out the editor's actions ([`EditorAction`]): the one place that wires a user's
//! request to the document, the history, the files, the clock and the view. The top of the
//! editor crate: it may use every module, and none uses it.

use bevy::prelude::*;
use inbetween_shapes::ShapeId;

use crate::actions::*;
use crate::animation::{AutoKey, KeySelection};
use crate::document::{DocumentSettings, ShapeIndex};
use crate::document_session::{self, OpenDocument};
use crate::history::{self, EditorCommand, History};
use crate::input::PointerState;
use crate::keys;
use crate::selection::Selection;
use crate::tools::ActiveTool;
use crate::view::CanvasView;
use inbetween_keyframes::{KeyframeClock, LoopMode};

/// Makes a clip-list edit: one command, or the reason it cannot be made shown to the user.
fn clip_edit(world: &mut World, edit: &crate::clip_list::ClipEdit) {
    match crate::clip_list::clip_command(world, edit) {
        Ok(Some(command)) => {
            if let Err(e) = history::execute(world, command) {
                world.resource_mut::<FileFlow>().error = Some(e.to_string());
            }
        }
        Ok(None) => {}
        Err(e) => world.resource_mut::<FileFlow>().error = Some(e),
    }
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
            EditorAction::DeleteSelection if !world.resource::<KeySelection>().is_empty() => {
                keys::delete(world);
            }
            EditorAction::DeleteSelection
                if !crate::clip_list::selected_events(world).is_empty() =>
            {
                let events = crate::clip_list::selected_events(world);
                clip_edit(world, &crate::clip_list::ClipEdit::DeleteEvents(events));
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
                                chains: Vec::new(),
                            },
                        );
                    }
                }
            }
            EditorAction::CancelGestures => {
                cancel_drags(world);
            }
            EditorAction::Cancel => {
                if !crate::mix_preview::stop(world) && !cancel_drags(world) {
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
            EditorAction::Order(step) => {
                cancel_drags(world);
                let selected = world.resource::<Selection>().0.clone();
                if let Some(command) = crate::draw_order::order_command(world, &selected, step) {
                    let _ = history::execute(world, command);
                }
            }
            EditorAction::PreviewMix { to, seconds } => {
                cancel_drags(world);
                crate::mix_preview::start(world, &to, seconds);
            }
            EditorAction::Clip(edit) => {
                crate::mix_preview::stop(world);
                cancel_drags(world);
                clip_edit(world, &edit);
            }
            EditorAction::Duplicate => {
                cancel_drags(world);
                if let Err(e) = crate::clipboard::duplicate(world) {
                    world.resource_mut::<FileFlow>().error = Some(e);
                }
            }
            EditorAction::Copy => {
                // Selected keys are copied before event keys, and those before shapes; Paste
                // pastes what was copied last.
                use crate::clipboard::Copied;
                let events = crate::clip_list::selected_events(world);
                let copied = if !world.resource::<KeySelection>().is_empty() {
                    keys::copy(world);
                    Copied::Keys
                } else if !events.is_empty() {
                    world.resource_mut::<crate::clip_list::EventClipboard>().0 = events;
                    Copied::Events
                } else if crate::clipboard::copy(world) {
                    Copied::Shapes
                } else {
                    continue;
                };
                world
                    .resource_mut::<crate::clipboard::ShapeClipboard>()
                    .last = copied;
            }
            EditorAction::Cut => {
                cancel_drags(world);
                let events = crate::clip_list::selected_events(world);
                if world.resource::<KeySelection>().is_empty() && !events.is_empty() {
                    world.resource_mut::<crate::clip_list::EventClipboard>().0 = events.clone();
                    world
                        .resource_mut::<crate::clipboard::ShapeClipboard>()
                        .last = crate::clipboard::Copied::Events;
                    clip_edit(world, &crate::clip_list::ClipEdit::DeleteEvents(events));
                } else {
                    crate::clipboard::cut(world);
                }
            }
            EditorAction::Paste => {
                cancel_drags(world);
                // Copied keys paste at the playhead, copied event keys at the playhead on the
                // shown clip, copied shapes as new shapes.
                match world.resource::<crate::clipboard::ShapeClipboard>().last {
                    crate::clipboard::Copied::Keys => keys::paste(world),
                    crate::clipboard::Copied::Events => {
                        let keys = world
                            .resource::<crate::clip_list::EventClipboard>()
                            .0
                            .clone();
                        let at = world
                            .get_resource::<inbetween_keyframes::KeyframeClock>()
                            .map_or(0, |c| c.frame());
                        let before = crate::document::spawn::clip_state(world);
                        clip_edit(world, &crate::clip_list::ClipEdit::PasteEvents(keys, at));
                        // The copies are what is selected after a paste, as pasted shapes are.
                        crate::clip_list::select_new_events(world, &before);
                    }
                    crate::clipboard::Copied::Shapes => {
                        if let Err(e) = crate::clipboard::paste(world) {
                            world.resource_mut::<FileFlow>().error = Some(e);
                        }
                    }
                }
            }
            EditorAction::PasteText(text) => {
                cancel_drags(world);
                let result = crate::clipboard::read_clipboard_text(&text).and_then(|file| {
                    crate::clipboard::insert_copies(world, &file, &Vec::new(), "Paste")
                });
                if let Err(e) = result {
                    world.resource_mut::<FileFlow>().error = Some(e);
                }
            }
            EditorAction::FirstFrame => {
                let mut clock = world.resource_mut::<KeyframeClock>();
                clock.pause();
                clock.seek_frame(0);
            }
            EditorAction::LastFrame => {
                let last = world
                    .resource::<DocumentSettings>()
                    .frames
                    .saturating_sub(1);
                let mut clock = world.resource_mut::<KeyframeClock>();
                clock.pause();
                clock.seek_frame(last);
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
            EditorAction::Quit => guard(world, Guarded::Quit),
            EditorAction::New => guard(world, Guarded::New),
            EditorAction::Open => guard(world, Guarded::Open),
            EditorAction::OpenPath(path) => guard(world, Guarded::OpenPath(path)),
            EditorAction::OpenChosen(path) => {
                world.resource_mut::<FileFlow>().dialog = None;
                proceed(world, Guarded::OpenPath(path));
            }
            EditorAction::Save => {
                save_then(world, None);
            }
            EditorAction::ImportImages => {
                world.resource_mut::<FileFlow>().dialog = Some(FileDialogRequest::ImportImages);
            }
            EditorAction::AddPartImages(id) => {
                world.resource_mut::<FileFlow>().dialog =
                    Some(FileDialogRequest::AddPartImages(id));
            }
            EditorAction::AddPartImagesFrom(id, paths) => {
                world.resource_mut::<FileFlow>().dialog = None;
                if let Err(e) = crate::images::add_part_images(world, id, &paths) {
                    world.resource_mut::<FileFlow>().error = Some(e);
                }
            }
            EditorAction::ImportPsd => {
                world.resource_mut::<FileFlow>().dialog = Some(FileDialogRequest::ImportPsd);
            }
            EditorAction::ImportPsdFrom(path) => {
                world.resource_mut::<FileFlow>().dialog = None;
                cancel_drags(world);
                if let Err(e) = crate::psd_import::import_psd(world, &path) {
                    world.resource_mut::<FileFlow>().error = Some(e);
                }
            }
            EditorAction::ImportImageFolder => {
                world.resource_mut::<FileFlow>().dialog =
                    Some(FileDialogRequest::ImportImageFolder);
            }
            EditorAction::ImportImagesFrom(paths) => {
                if matches!(
                    world.resource::<FileFlow>().dialog,
                    Some(FileDialogRequest::ImportImages | FileDialogRequest::ImportImageFolder)
                ) {
                    world.resource_mut::<FileFlow>().dialog = None;
                }
                cancel_drags(world);
                let (_, problems) = crate::images::import_images(world, &paths);
                if !problems.is_empty() {
                    world.resource_mut::<FileFlow>().error = Some(problems.join("\n"));
                }
            }
            EditorAction::ShowExport => {
                world
                    .resource_mut::<crate::export::task::ExportTask>()
                    .dialog_open = true;
            }
            EditorAction::CloseExport => {
                let mut task = world.resource_mut::<crate::export::task::ExportTask>();
                task.cancel();
                task.dialog_open = false;
            }
            EditorAction::StartExport(request) => {
                crate::export::task::start_export(world, *request);
            }
            EditorAction::CancelExport => {
                world.resource::<crate::export::task::ExportTask>().cancel();
            }
            EditorAction::OpenFolder(folder) => {
                if let Err(e) = opener::open(&folder) {
                    world.resource_mut::<FileFlow>().error =
                        Some(format!("cannot open {}: {e}", folder.display()));
                }
            }
            EditorAction::SaveAs => {
                world.resource_mut::<FileFlow>().dialog = Some(FileDialogRequest::SaveAs(None));
            }
            EditorAction::SaveTo(path) => {
                let then = match world.resource_mut::<FileFlow>().dialog.take() {
                    Some(FileDialogRequest::SaveAs(then)) => then,
                    _ => None,
                };
                if save_to(world, &path)
                    && let Some(then) = then
                {
                    proceed(world, then);
                }
            }
            EditorAction::ConfirmSave => {
                if let Some(then) = world.resource_mut::<FileFlow>().confirm.take() {
                    save_then(world, Some(then));
                }
            }
            EditorAction::ConfirmDiscard => {
                if let Some(then) = world.resource_mut::<FileFlow>().confirm.take() {
                    proceed(world, then);
                }
            }
            EditorAction::ConfirmCancel => {
                world.resource_mut::<FileFlow>().confirm = None;
            }
            EditorAction::Recover => document_session::recover(world),
            EditorAction::DiscardRecovery => document_session::discard_recovery(world),
            EditorAction::DismissError => world.resource_mut::<FileFlow>().error = None,
            EditorAction::CancelDialog => world.resource_mut::<FileFlow>().dialog = None,
            EditorAction::PlayPause => world.resource_mut::<KeyframeClock>().toggle(),
            EditorAction::StepFrames(n) => {
                let mut clock = world.resource_mut::<KeyframeClock>();
                clock.pause();
                clock.step(n);
            }
            EditorAction::PrevKey => keys::jump(world, false),
            EditorAction::NextKey => keys::jump(world, true),
            EditorAction::ToggleMotionPaths => {
                let mut paths = world.resource_mut::<crate::viewport::motion_path::MotionPaths>();
                paths.enabled = !paths.enabled;
            }
            EditorAction::Refused(reason) => {
                world.resource_mut::<History>().last_error = Some(reason);
            }
            EditorAction::SeekFrame(frame) => {
                let mut clock = world.resource_mut::<KeyframeClock>();
                clock.pause();
                let frame = frame.min(clock.range().end);
                clock.seek_frame(frame);
            }
            EditorAction::ToggleLoop => {
                let mut clock = world.resource_mut::<KeyframeClock>();
                let mode = if clock.loop_mode() == LoopMode::Once {
                    LoopMode::Loop
                } else {
                    LoopMode::Once
                };
                clock.set_loop_mode(mode);
            }
            EditorAction::RecordKey => keys::record(world),
            EditorAction::DeleteKeys => keys::delete(world),
            EditorAction::CopyKeys => keys::copy(world),
            EditorAction::PasteKeys => keys::paste(world),
            EditorAction::SetKeyTiming(timing) => keys::set_timing(world, timing),
            EditorAction::SetKeyHandles(kind) => keys::set_handles(world, kind),
            EditorAction::ToggleAutoKey => {
                let mut auto = world.resource_mut::<AutoKey>();
                auto.0 = !auto.0;
            }
            EditorAction::ToggleOnionSkins => {
                let before = world.resource::<crate::onion::OnionSkins>().0;
                let after = crate::onion::OnionRecord {
                    enabled: !before.enabled,
                    ..before
                };
                let _ = history::execute(world, EditorCommand::SetOnion { before, after });
            }
            EditorAction::ShowOnionSettings => {
                world.resource_mut::<crate::ui::Panels>().onion.open = true;
            }
            EditorAction::BakeKeys(every) => crate::bake::bake_selected(world, every),
            EditorAction::UnbakeKeys => crate::bake::unbake_selected(world),
            EditorAction::SetTiming { fps, frames } => {
                let current = world.resource::<DocumentSettings>().clone();
                // A typed rate is rounded to the whole number the clock and the format take.
                let fps = if fps.is_finite() {
                    fps.round().clamp(1.0, 240.0) as u32
                } else {
                    current.fps
                };
                // A length the field cannot offer (a loaded file's) stays unless it was changed.
                let frames = if frames == current.frames {
                    frames
                } else {
                    frames.clamp(1, crate::animation::MAX_FRAMES)
                };
                if (fps, frames) != (current.fps, current.frames) {
                    let _ = history::execute(
                        world,
                        EditorCommand::SetTiming {
                            before: (current.fps, current.frames),
                            after: (fps, frames),
                        },
                    );
                }
            }
        }
    }
}

/// Runs `action` now, or asks first when it would lose unsaved changes.
fn guard(world: &mut World, action: Guarded) {
    if world.resource::<History>().is_dirty() {
        world.resource_mut::<FileFlow>().confirm = Some(action);
    } else {
        proceed(world, action);
    }
}

/// Carries out an action whose unsaved changes are saved or given up.
fn proceed(world: &mut World, action: Guarded) {
    match action {
        Guarded::New => document_session::new_document(world),
        Guarded::Open => world.resource_mut::<FileFlow>().dialog = Some(FileDialogRequest::Open),
        Guarded::OpenPath(path) => {
            if let Err(e) = document_session::open_document(world, &path) {
                world.resource_mut::<FileFlow>().error = Some(e.to_string());
            }
        }
        Guarded::Quit => {
            world.resource_mut::<document_session::Autosave>().stop();
            world.write_message(AppExit::Success);
        }
    }
}

/// Saves to the document's file (then goes on with `then`), or asks where when it has none.
fn save_then(world: &mut World, then: Option<Guarded>) {
    match world.resource::<OpenDocument>().path.clone() {
        Some(path) => {
            if save_to(world, &path)
                && let Some(then) = then
            {
                proceed(world, then);
            }
        }
        None => world.resource_mut::<FileFlow>().dialog = Some(FileDialogRequest::SaveAs(then)),
    }
}

/// Saves to `path`; an error is shown and the document stays open and unsaved.
fn save_to(world: &mut World, path: &std::path::Path) -> bool {
    match document_session::save_document(world, path) {
        Ok(()) => true,
        Err(e) => {
            world.resource_mut::<FileFlow>().error = Some(e.to_string());
            false
        }
    }
}

/// Shows the image files that could not be read (a missing file, a corrupt or too large
/// image) in the file flow's message, unless another message is showing.
pub fn report_image_problems(
    mut library: ResMut<crate::images::ImageLibrary>,
    mut flow: ResMut<FileFlow>,
) {
    if flow.error.is_some() {
        return;
    }
    let problems = library.take_problems();
    if !problems.is_empty() {
        flow.error = Some(format!(
            "{}\n\nThese parts show a checkerboard instead; saving keeps their paths.",
            problems.join("\n")
        ));
    }
}

/// Abandons every gesture when the window loses focus (the button's release goes elsewhere).
pub fn cancel_on_focus_loss(
    world: &mut World,
    mut cursor: Local<bevy::ecs::message::MessageCursor<bevy::window::WindowFocused>>,
) {
    let lost = world
        .get_resource::<Messages<bevy::window::WindowFocused>>()
        .is_some_and(|m| cursor.read(m).any(|m| !m.focused));
    if lost {
        cancel_drags(world);
    }
}

/// Drops every gesture when another document replaced the open one: their restores would land
/// on the new document's shapes, so they are not applied.
pub fn drop_gestures_of_replaced_document(
    _: On<crate::document_session::DocumentReplaced>,
    mut commands: Commands,
) {
    commands.queue(|world: &mut World| {
        if crate::edit_session::cancel_all(world, &mut Vec::new()) {
            world.resource_mut::<PointerState>().tool_drag = false;
        }
    });
}

/// Abandons every gesture (tools and panels), applying the previews that restore the document.
/// True if there was one.
pub fn cancel_drags(world: &mut World) -> bool {
    // Previews still queued (a panel sends its own in its pass, applied the next frame) belong
    // to the gestures being cancelled: applied after the restores, they would undo them.
    if let Some(mut queued) = world.get_resource_mut::<Messages<crate::history::SubmitCommand>>() {
        let kept: Vec<_> = queued.drain().filter(|s| !s.preview).collect();
        for s in kept {
            queued.write(s);
        }
    }
    let mut restore = Vec::new();
    let any = crate::edit_session::cancel_all(world, &mut restore);
    for mut s in restore {
        let _ = s.command.apply(world);
    }
    if any {
        // The button is still down: ignore the rest of this drag.
        world.resource_mut::<PointerState>().tool_drag = false;
    }
    any
}
