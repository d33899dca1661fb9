//! File > Export…: format, frames, size, background and path, then a progress bar with Cancel
//! while the export runs on its own thread. The choices stay for the next export, in this session
//! and the next ones (saved on Export to [`ExportTask::prefs_file`], read when the dialog first
//! opens; the path is kept for the document it was chosen for).

use std::path::{Path, PathBuf};

use bevy_egui::egui;
use inbetween_export::{Background, Looping};

use super::UiIntent;
use crate::actions::EditorAction;
use crate::export::job::{ExportFormat, ExportRequest, OutputSize};
use crate::export::prefs::{self, SavedChoices};
use crate::export::task::{ExportOutcome, ExportTask};

/// What is behind the shapes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BackgroundChoice {
    /// The page colour.
    #[default]
    Page,
    /// Transparent (PNG, APNG, sheet; GIF keeps one transparent index).
    Transparent,
    /// A colour of the user's.
    Colour,
}

/// The dialog's fields.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportChoices {
    /// What to write.
    pub format: ExportFormat,
    /// Every frame of the document, or `first..=last`.
    pub whole: bool,
    /// First frame when not `whole`.
    pub first: u32,
    /// Last frame when not `whole`.
    pub last: u32,
    /// A size in pixels instead of a scale.
    pub by_pixels: bool,
    /// Scale of the page's size.
    pub scale: f32,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Background.
    pub background: BackgroundChoice,
    /// The background colour, sRGB.
    pub colour: [f32; 3],
    /// Output path (a folder for a PNG sequence).
    pub path: String,
    /// Plays of a GIF or APNG, 0 for forever.
    pub loops: u16,
}

impl Default for ExportChoices {
    fn default() -> Self {
        Self {
            format: ExportFormat::Gif,
            whole: true,
            first: 0,
            last: 0,
            by_pixels: false,
            scale: 1.0,
            width: 512,
            height: 512,
            background: BackgroundChoice::Page,
            colour: [1.0, 1.0, 1.0],
            path: String::new(),
            loops: 0,
        }
    }
}

impl ExportChoices {
    /// The request these choices make.
    pub fn request(&self) -> ExportRequest {
        ExportRequest {
            output: PathBuf::from(self.path.trim()),
            format: self.format,
            frames: (!self.whole).then_some((self.first, self.last)),
            fps: None,
            size: if self.by_pixels {
                OutputSize::Pixels(self.width, self.height)
            } else {
                OutputSize::Scale(self.scale)
            },
            background: match self.background {
                BackgroundChoice::Page => Background::Page,
                BackgroundChoice::Transparent => Background::Transparent,
                BackgroundChoice::Colour => {
                    let [r, g, b] = self.colour;
                    Background::Color([r, g, b, 1.0])
                }
            },
            looping: match self.loops {
                0 => Looping::Forever,
                n => Looping::Plays(n),
            },
            threads: None,
        }
    }

    /// The choices as stored between sessions, the path for `document`.
    pub fn to_saved(&self, document: Option<&Path>) -> SavedChoices {
        SavedChoices {
            format: self.format.name().into(),
            whole: self.whole,
            first: self.first,
            last: self.last,
            by_pixels: self.by_pixels,
            scale: self.scale,
            width: self.width,
            height: self.height,
            background: match self.background {
                BackgroundChoice::Page => "page",
                BackgroundChoice::Transparent => "transparent",
                BackgroundChoice::Colour => "colour",
            }
            .into(),
            colour: self.colour,
            loops: self.loops,
            path: self.path.clone(),
            document: document.map(Path::to_path_buf),
        }
    }

    /// Stored choices back as the dialog's fields: what is unknown or out of range takes the
    /// default, and sizes, scale and colour are clamped to what the fields accept.
    pub fn from_saved(saved: &SavedChoices) -> Self {
        let d = Self::default();
        let finite_or = |v: f32, or: f32| if v.is_finite() { v } else { or };
        Self {
            format: ExportFormat::from_name(&saved.format).unwrap_or(d.format),
            whole: saved.whole,
            first: saved.first,
            last: saved.last.max(saved.first),
            by_pixels: saved.by_pixels,
            scale: finite_or(saved.scale, d.scale).clamp(0.05, 16.0),
            width: saved.width.clamp(1, 8192),
            height: saved.height.clamp(1, 8192),
            background: match saved.background.as_str() {
                "transparent" => BackgroundChoice::Transparent,
                "colour" => BackgroundChoice::Colour,
                _ => BackgroundChoice::Page,
            },
            colour: saved.colour.map(|c| finite_or(c, 1.0).clamp(0.0, 1.0)),
            path: saved.path.clone(),
            loops: saved.loops.min(1000),
        }
    }

    /// A path for `format` beside the document: its name with the format's extension (none for
    /// a PNG sequence's folder).
    pub fn default_path(format: ExportFormat, document: Option<&Path>) -> String {
        let folder = document
            .and_then(Path::parent)
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
        let stem = document
            .and_then(Path::file_name)
            .map(|n| n.to_string_lossy().trim_end_matches(".inb.ron").to_string())
            .filter(|s| !s.is_empty())
            .unwrap_or_else(|| "untitled".into());
        let name = match format {
            ExportFormat::PngSequence => format!("{stem}_frames"),
            ExportFormat::Sheet => format!("{stem}_sheet.png"),
            other => format!("{stem}.{}", other.name()),
        };
        folder.join(name).display().to_string()
    }
}

/// Where the dialog's buttons were drawn last frame (screen points), for tests that click them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ExportButtons {
    /// Export.
    pub export: Option<egui::Rect>,
    /// Cancel (while running).
    pub cancel: Option<egui::Rect>,
}

/// The dialog's state across frames.
#[derive(Debug, Default)]
pub struct ExportDialog {
    /// The fields, kept between exports.
    pub choices: ExportChoices,
    /// Where its buttons were drawn.
    pub buttons: ExportButtons,
    /// The document the path was last defaulted for.
    defaulted_for: Option<Option<PathBuf>>,
    /// Whether the stored choices were read (once, when the dialog first opens).
    loaded: bool,
    /// The stored path, taken instead of the default for the document it was chosen for.
    restored_path: Option<(Option<PathBuf>, String)>,
}

impl ExportDialog {
    /// Takes the choices stored in `file`, if any: a corrupt or unreadable file leaves the
    /// defaults, with a log line. The stored path is kept when it was for the open document;
    /// otherwise the path defaults beside the document as usual.
    fn load(&mut self, file: Option<&Path>) {
        let Some(file) = file else {
            return;
        };
        match prefs::load(file) {
            Ok(None) => {}
            Ok(Some(saved)) => {
                self.choices = ExportChoices::from_saved(&saved);
                if !saved.path.trim().is_empty() {
                    self.restored_path = Some((saved.document, saved.path));
                }
            }
            Err(e) => bevy::log::warn!("export choices reset to the defaults: {e}"),
        }
    }

    /// Draws the dialog when `task.dialog_open`.
    pub fn ui(
        &mut self,
        ctx: &egui::Context,
        task: &ExportTask,
        frames: u32,
        document: Option<&PathBuf>,
    ) -> Vec<UiIntent> {
        let mut out = Vec::new();
        self.buttons = ExportButtons::default();
        if !task.dialog_open {
            return out;
        }
        if !self.loaded {
            self.loaded = true;
            self.load(task.prefs_file.as_deref());
        }
        let buttons = &mut self.buttons;
        let last_frame = frames.max(1) - 1;
        let c = &mut self.choices;
        if self.defaulted_for.as_ref() != Some(&document.cloned()) {
            self.defaulted_for = Some(document.cloned());
            c.path = match self.restored_path.take() {
                Some((doc, path)) if doc.as_ref() == document => path,
                _ => ExportChoices::default_path(c.format, document.map(PathBuf::as_path)),
            };
            c.last = c.last.min(last_frame).max(c.first.min(last_frame));
            if c.whole {
                c.last = last_frame;
            }
        }
        let running = task.progress_detail();
        let mut open = true;
        egui::Window::new("Export")
            .open(&mut open)
            .collapsible(false)
            .resizable(false)
            .show(ctx, |ui| {
                ui.add_enabled_ui(running.is_none(), |ui| {
                    egui::Grid::new("export_fields")
                        .num_columns(2)
                        .show(ui, |ui| {
                            ui.label("Format");
                            let before = c.format;
                            egui::ComboBox::from_id_salt("export_format")
                                .selected_text(c.format.label())
                                .show_ui(ui, |ui| {
                                    for f in ExportFormat::ALL {
                                        ui.selectable_value(&mut c.format, f, f.label());
                                    }
                                });
                            if c.format != before {
                                c.path = ExportChoices::default_path(
                                    c.format,
                                    document.map(PathBuf::as_path),
                                );
                            }
                            ui.end_row();

                            ui.label("Frames");
                            ui.horizontal(|ui| {
                                ui.checkbox(&mut c.whole, "All");
                                ui.add_enabled_ui(!c.whole, |ui| {
                                    ui.add(
                                        egui::DragValue::new(&mut c.first).range(0..=last_frame),
                                    );
                                    ui.label("to");
                                    ui.add(egui::DragValue::new(&mut c.last).range(0..=last_frame));
                                });
                            });
                            ui.end_row();

                            ui.label("Size");
                            ui.horizontal(|ui| {
                                ui.radio_value(&mut c.by_pixels, false, "Scale");
                                ui.radio_value(&mut c.by_pixels, true, "Pixels");
                                if c.by_pixels {
                                    ui.add(egui::DragValue::new(&mut c.width).range(1..=8192));
                                    ui.label("×");
                                    ui.add(egui::DragValue::new(&mut c.height).range(1..=8192));
                                } else {
                                    ui.add(
                                        egui::DragValue::new(&mut c.scale)
                                            .range(0.05..=16.0)
                                            .speed(0.05)
                                            .suffix("×"),
                                    );
                                }
                            });
                            ui.end_row();

                            ui.label("Background");
                            ui.horizontal(|ui| {
                                ui.radio_value(&mut c.background, BackgroundChoice::Page, "Page");
                                ui.radio_value(
                                    &mut c.background,
                                    BackgroundChoice::Transparent,
                                    "Transparent",
                                );
                                ui.radio_value(
                                    &mut c.background,
                                    BackgroundChoice::Colour,
                                    "Colour",
                                );
                                if c.background == BackgroundChoice::Colour {
                                    ui.color_edit_button_rgb(&mut c.colour);
                                }
                            });
                            ui.end_row();

                            if matches!(c.format, ExportFormat::Gif | ExportFormat::Apng) {
                                ui.label("Loops");
                                ui.horizontal(|ui| {
                                    ui.add(egui::DragValue::new(&mut c.loops).range(0..=1000));
                                    ui.weak("0 plays forever");
                                });
                                ui.end_row();
                            }

                            ui.label("Path");
                            ui.add(egui::TextEdit::singleline(&mut c.path).desired_width(300.0));
                            ui.end_row();
                        });
                });
                ui.separator();
                if let Some(progress) = running {
                    let share = if progress.total == 0 {
                        0.0
                    } else {
                        progress.done as f32 / progress.total as f32
                    };
                    // A GIF looks at every frame twice (its colours, then the frames): the bar
                    // counts frames of the pass under way.
                    let (pass, done) = progress.in_pass();
                    let frames = progress.frames();
                    let text = if progress.passes > 1 {
                        format!(
                            "{done} / {frames} frames (pass {pass} of {})",
                            progress.passes
                        )
                    } else {
                        format!("{done} / {frames} frames")
                    };
                    ui.add(egui::ProgressBar::new(share).text(text));
                    let cancel = ui.button("Cancel");
                    buttons.cancel = Some(cancel.rect);
                    if cancel.clicked() {
                        out.push(UiIntent::Action(EditorAction::CancelExport));
                    }
                    return;
                }
                match &task.outcome {
                    Some(ExportOutcome::Written(paths)) => {
                        let shown: Vec<String> =
                            paths.iter().map(|p| p.display().to_string()).collect();
                        ui.label(format!("Exported to {}", shown.join(" and ")));
                        if let Some(first) = paths.first()
                            && ui.button("Open folder").clicked()
                        {
                            let folder = if first.is_dir() {
                                first.clone()
                            } else {
                                first
                                    .parent()
                                    .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
                            };
                            out.push(UiIntent::Action(EditorAction::OpenFolder(folder)));
                        }
                    }
                    Some(ExportOutcome::Cancelled) => {
                        ui.label("Cancelled; nothing was written.");
                    }
                    Some(ExportOutcome::Failed(e)) => {
                        ui.colored_label(egui::Color32::from_rgb(230, 120, 80), e);
                    }
                    None => {}
                }
                ui.horizontal(|ui| {
                    let export = ui.button("Export");
                    buttons.export = Some(export.rect);
                    if export.clicked() {
                        if let Some(file) = &task.prefs_file
                            && let Err(e) =
                                prefs::save(file, &c.to_saved(document.map(PathBuf::as_path)))
                        {
                            bevy::log::warn!("the export choices are not kept: {e}");
                        }
                        let mut request = c.request();
                        if c.whole {
                            request.frames = None;
                        }
                        out.push(UiIntent::Action(EditorAction::StartExport(Box::new(
                            request,
                        ))));
                    }
                    if ui.button("Close").clicked() {
                        out.push(UiIntent::Action(EditorAction::CloseExport));
                    }
                });
            });
        if !open {
            out.push(UiIntent::Action(EditorAction::CloseExport));
        }
        out
    }
}
