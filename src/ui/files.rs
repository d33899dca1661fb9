//! The File menu's dialogs: unsaved-changes prompt, open and save dialogs (egui-file-dialog, so no
//! desktop portal or GTK is needed), crash recovery, and error messages.

use std::path::PathBuf;

use bevy_egui::egui;
use egui_file_dialog::FileDialog;

use super::UiIntent;
use crate::actions::{EditorAction, FileDialogRequest, FileFlow, Guarded};

/// The dialogs' state across frames.
#[derive(Default)]
pub struct FileDialogs {
    open: Option<(FileDialog, FileDialogRequest)>,
}

impl std::fmt::Debug for FileDialogs {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FileDialogs")
            .field("open", &self.open.as_ref().map(|(_, r)| r))
            .finish()
    }
}

fn new_dialog(start: Option<&PathBuf>, request: &FileDialogRequest) -> FileDialog {
    let mut dialog = match request {
        FileDialogRequest::ImportImageFolder => FileDialog::new(),
        FileDialogRequest::ImportPsd => FileDialog::new()
            .add_file_filter_extensions("Photoshop files", vec!["psd", "PSD"])
            .default_file_filter("Photoshop files"),
        FileDialogRequest::ImportImages | FileDialogRequest::AddPartImages(_) => FileDialog::new()
            .add_file_filter_extensions("PNG images", vec!["png", "PNG"])
            .default_file_filter("PNG images"),
        _ => FileDialog::new()
            .add_file_filter_extensions("Inbetween documents", vec!["ron"])
            .default_file_filter("Inbetween documents")
            .default_file_name(
                start
                    .and_then(|p| p.file_name())
                    .map_or("untitled.inb.ron".into(), |n| {
                        n.to_string_lossy().into_owned()
                    })
                    .as_str(),
            ),
    };
    if let Some(dir) = start.and_then(|p| p.parent()) {
        dialog = dialog.initial_directory(dir.to_path_buf());
    }
    dialog
}

fn action(a: EditorAction) -> UiIntent {
    UiIntent::Action(a)
}

/// A short question in a modal window with buttons; returns the index of the button clicked.
fn modal(
    ctx: &egui::Context,
    id: &str,
    title: &str,
    text: &str,
    buttons: &[&str],
) -> Option<usize> {
    let mut clicked = None;
    egui::Modal::new(egui::Id::new(id)).show(ctx, |ui| {
        ui.set_max_width(420.0);
        ui.heading(title);
        ui.add_space(6.0);
        ui.label(text);
        ui.add_space(10.0);
        ui.horizontal(|ui| {
            for (i, b) in buttons.iter().enumerate() {
                if ui.button(*b).clicked() {
                    clicked = Some(i);
                }
            }
        });
    });
    clicked
}

impl FileDialogs {
    /// Draws whatever the file flow needs this frame and returns the user's answers.
    pub fn ui(
        &mut self,
        ctx: &egui::Context,
        flow: &FileFlow,
        document_name: &str,
        document_path: Option<&PathBuf>,
        recovery: Option<&crate::document_session::Recovery>,
    ) -> Vec<UiIntent> {
        let mut out = Vec::new();
        if let Some(error) = &flow.error {
            if modal(ctx, "file_error", "Something went wrong", error, &["OK"]).is_some() {
                out.push(action(EditorAction::DismissError));
            }
            return out;
        }
        if let Some(recovery) = recovery {
            let from = recovery
                .source
                .as_ref()
                .map(|p| format!(" (last saved as {})", p.display()))
                .unwrap_or_default();
            let text = format!(
                "Inbetween did not close properly last time. Unsaved work{from} was kept: {} shapes.",
                recovery.file.shapes.len()
            );
            match modal(
                ctx,
                "recovery",
                "Recover unsaved work?",
                &text,
                &["Recover", "Discard"],
            ) {
                Some(0) => out.push(action(EditorAction::Recover)),
                Some(_) => out.push(action(EditorAction::DiscardRecovery)),
                None => {}
            }
            return out;
        }
        if let Some(then) = &flow.confirm {
            let what = match then {
                Guarded::Quit => "before quitting",
                Guarded::New => "before starting a new document",
                Guarded::Open | Guarded::OpenPath(_) => "before opening another document",
            };
            let text = format!("{document_name} has unsaved changes. Save them {what}?");
            match modal(
                ctx,
                "confirm",
                "Unsaved changes",
                &text,
                &["Save", "Don't Save", "Cancel"],
            ) {
                Some(0) => out.push(action(EditorAction::ConfirmSave)),
                Some(1) => out.push(action(EditorAction::ConfirmDiscard)),
                Some(_) => out.push(action(EditorAction::ConfirmCancel)),
                None => {}
            }
            return out;
        }
        // Open the dialog the flow asks for.
        if let Some(request) = &flow.dialog
            && self.open.as_ref().is_none_or(|(_, r)| r != request)
        {
            let mut dialog = new_dialog(document_path, request);
            match request {
                FileDialogRequest::Open => dialog.pick_file(),
                FileDialogRequest::SaveAs(_) => dialog.save_file(),
                FileDialogRequest::ImportImages | FileDialogRequest::AddPartImages(_) => {
                    dialog.pick_multiple()
                }
                FileDialogRequest::ImportImageFolder => dialog.pick_directory(),
                FileDialogRequest::ImportPsd => dialog.pick_file(),
            }
            self.open = Some((dialog, request.clone()));
        }
        if flow.dialog.is_none() {
            self.open = None;
        }
        if let Some((dialog, request)) = &mut self.open {
            dialog.update(ctx);
            if let FileDialogRequest::ImportImages | FileDialogRequest::AddPartImages(_) = request {
                if let Some(paths) = dialog.take_picked_multiple() {
                    out.push(action(match request {
                        FileDialogRequest::AddPartImages(id) => {
                            EditorAction::AddPartImagesFrom(*id, paths)
                        }
                        _ => EditorAction::ImportImagesFrom(paths),
                    }));
                    self.open = None;
                } else if matches!(dialog.state(), egui_file_dialog::DialogState::Cancelled) {
                    out.push(action(EditorAction::CancelDialog));
                    self.open = None;
                }
            } else if let Some(path) = dialog.take_picked() {
                match request {
                    FileDialogRequest::Open => out.push(action(EditorAction::OpenChosen(path))),
                    FileDialogRequest::SaveAs(_) => {
                        out.push(action(EditorAction::SaveTo(document_path_of(path))));
                    }
                    FileDialogRequest::ImportImageFolder => {
                        out.push(action(EditorAction::ImportImagesFrom(vec![path])));
                    }
                    FileDialogRequest::ImportPsd => {
                        out.push(action(EditorAction::ImportPsdFrom(path)));
                    }
                    FileDialogRequest::ImportImages | FileDialogRequest::AddPartImages(_) => {}
                }
                self.open = None;
            } else if matches!(dialog.state(), egui_file_dialog::DialogState::Cancelled) {
                out.push(action(EditorAction::CancelDialog));
                self.open = None;
            }
        }
        out
    }
}

/// The file a name typed in the Save dialog saves to: `.inb.ron` added unless the name ends in it
/// (a bare `.ron`, which the file filter may add, becomes `.inb.ron` too), so a game's loader,
/// registered for `inb.ron`, finds it.
pub fn document_path_of(path: PathBuf) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    if name.ends_with(".inb.ron") {
        return path;
    }
    let stem = name.strip_suffix(".ron").unwrap_or(&name);
    path.with_file_name(format!("{stem}.inb.ron"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_saved_name_always_ends_in_inb_ron() {
        let p = |s: &str| document_path_of(PathBuf::from(s));
        assert_eq!(p("/d/walk"), PathBuf::from("/d/walk.inb.ron"));
        assert_eq!(p("/d/walk.ron"), PathBuf::from("/d/walk.inb.ron"));
        assert_eq!(p("/d/walk.inb.ron"), PathBuf::from("/d/walk.inb.ron"));
        assert_eq!(p("/d/walk.v2"), PathBuf::from("/d/walk.v2.inb.ron"));
    }
}
