//! The world side of the File menu: new, open and save, the autosave and crash recovery, recent
//! files. The file format itself is `inbetween_scene`'s, shared with games.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use bevy::prelude::*;

use crate::document::files::write_atomic;
pub use crate::document::spawn::{document_file, respawn_document};
use crate::history::History;
use crate::selection::Selection;

/// Most recent files remembered.
pub const MAX_RECENT: usize = 8;

/// Where the open document lives on disk.
#[derive(Resource, Default, Debug, Clone)]
pub struct OpenDocument {
    /// The file it was opened from or last saved to; `None` for a new document.
    pub path: Option<PathBuf>,
}

impl OpenDocument {
    /// The name shown in the title bar.
    pub fn display_name(&self) -> String {
        self.path
            .as_ref()
            .and_then(|p| p.file_name())
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "Untitled".into())
    }
}

/// Why opening or saving failed. The open document is left as it was.
#[derive(Debug, thiserror::Error)]
pub enum DocumentError {
    /// The file could not be read.
    #[error("cannot open {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// The file is not a valid document.
    #[error("{} is not a valid Inbetween document:\n{message}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Every problem found, one a line.
        message: String,
    },
    /// The file could not be written; the previous file is intact.
    #[error("cannot save {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
}

/// The document as the text of a `*.inb.ron` file.
pub fn document_text(world: &mut World) -> String {
    inbetween_scene::to_ron_string(&document_file(world))
}

/// Replaces the open document with `file` (despawning every entity of the old one first: shapes
/// and IK chains). History, selection and tool drags are reset; the result is clean.
pub fn replace_document(world: &mut World, file: &inbetween_scene::SceneFile) {
    // Another document's images are read afresh (a file changed on disk shows its new pixels).
    if let Some(mut library) = world.get_resource_mut::<crate::images::ImageLibrary>() {
        library.clear();
    }
    respawn_document(world, file);
    world.insert_resource(crate::document::DocumentClips::of(file));
    world.resource_mut::<History>().reset();
    world.resource_mut::<Selection>().clear();
    // Another document starts at its first frame.
    if let Some(mut clock) = world.get_resource_mut::<inbetween_keyframes::KeyframeClock>() {
        clock.pause();
        clock.seek_frame(0);
        clock.request_resample();
    }
    // What shows or edits the old document lets go of it (gestures, ghosts, the view).
    world.trigger(DocumentReplaced {
        page_size: Vec2::from_array(file.page_size),
    });
    world.flush();
}

/// Triggered when another document has replaced the open one (open, new, recover). Observers
/// above the model let go of the old one: gestures are dropped (not restored: their shapes are
/// gone), onion skins forget their cache, the view fits the new page.
#[derive(Event, Debug, Clone, Copy)]
pub struct DocumentReplaced {
    /// The new document's page size.
    pub page_size: Vec2,
}

/// Starts a new, empty document.
pub fn new_document(world: &mut World) {
    replace_document(world, &inbetween_scene::SceneFile::default());
    world.resource_mut::<OpenDocument>().path = None;
}

/// Opens `path`, replacing the open document. On error nothing changes.
pub fn open_document(world: &mut World, path: &Path) -> Result<(), DocumentError> {
    let mut file = read_document(path)?;
    crate::images::paths_absolute(&mut file, &crate::images::document_folder(path));
    replace_document(world, &file);
    world.resource_mut::<OpenDocument>().path = Some(path.to_path_buf());
    remember_recent(world, path);
    Ok(())
}

/// Reads and validates a document file, the way `inbetween check` and games read it: regular
/// files only, and never more than the size cap plus one byte.
pub fn read_document(path: &Path) -> Result<inbetween_scene::SceneFile, DocumentError> {
    match inbetween_scene::read_file_with(path, &inbetween_scene::Limits::default()) {
        Ok(file) => Ok(file),
        Err(inbetween_scene::SceneError::Io(source)) => Err(DocumentError::Read {
            path: path.into(),
            source,
        }),
        Err(e) => Err(DocumentError::Invalid {
            path: path.into(),
            message: e.messages().join("\n"),
        }),
    }
}

/// Saves the document to `path` atomically (the previous file is kept as `NAME.bak`) and marks
/// it saved. On error the document stays open and unsaved and the old file is intact.
pub fn save_document(world: &mut World, path: &Path) -> Result<(), DocumentError> {
    let mut file = document_file(world);
    if let Some(library) = world.get_resource::<crate::images::ImageLibrary>() {
        crate::images::current_hashes(&mut file, library);
    }
    crate::images::paths_relative(&mut file, &crate::images::document_folder(path));
    // Never write a file that would not open again; the document stays open and unsaved.
    if let Err(problems) = file.validate() {
        let message = inbetween_scene::SceneError::Invalid(problems)
            .messages()
            .join("\n");
        return Err(DocumentError::Invalid {
            path: path.into(),
            message,
        });
    }
    let text = inbetween_scene::to_ron_string(&file);
    write_atomic(path, text.as_bytes()).map_err(|source| DocumentError::Write {
        path: path.into(),
        source,
    })?;
    world.resource_mut::<History>().mark_saved();
    world.resource_mut::<OpenDocument>().path = Some(path.to_path_buf());
    remember_recent(world, path);
    // What the autosave held is now on disk under its own name.
    world.resource_mut::<Autosave>().clear();
    Ok(())
}

/// Recent files, newest first, kept in the data folder.
#[derive(Resource, Default, Debug, Clone)]
pub struct RecentFiles(pub Vec<PathBuf>);

fn remember_recent(world: &mut World, path: &Path) {
    let path = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
    let dir = world.resource::<Autosave>().dir.clone();
    let mut recent = world.resource_mut::<RecentFiles>();
    recent.0.retain(|p| p != &path);
    recent.0.insert(0, path);
    recent.0.truncate(MAX_RECENT);
    let text: String = recent
        .0
        .iter()
        .map(|p| format!("{}\n", p.display()))
        .collect();
    if let Some(dir) = dir {
        let _ = std::fs::create_dir_all(&dir);
        let _ = write_atomic(&dir.join("recent.txt"), text.as_bytes());
    }
}

/// Loads the recent-files list from the data folder.
pub fn load_recent(autosave: Res<Autosave>, mut recent: ResMut<RecentFiles>) {
    let Some(dir) = &autosave.dir else { return };
    if let Ok(text) = std::fs::read_to_string(dir.join("recent.txt")) {
        recent.0 = text
            .lines()
            .filter(|l| !l.is_empty())
            .map(PathBuf::from)
            .take(MAX_RECENT)
            .collect();
    }
}

/// Autosave: every `interval` while there are unsaved changes, the document is written to the
/// data folder. A clean exit deletes it; finding it at start means the last session crashed.
#[derive(Resource, Debug, Clone)]
pub struct Autosave {
    /// The data folder (`None`: autosave off).
    pub dir: Option<PathBuf>,
    /// Time between autosaves.
    pub interval: Duration,
    last: Option<Instant>,
    /// The history state last autosaved, so an unchanged document is not written again.
    written: Option<(Option<u64>, usize)>,
}

impl Default for Autosave {
    fn default() -> Self {
        Self::in_folder(
            directories::ProjectDirs::from("", "", "Inbetween").map(|d| d.data_dir().to_path_buf()),
            Duration::from_secs(30),
        )
    }
}

impl Autosave {
    /// Autosave into `dir` every `interval`.
    pub fn in_folder(dir: Option<PathBuf>, interval: Duration) -> Self {
        Self {
            dir,
            interval,
            last: None,
            written: None,
        }
    }

    /// This autosave with another interval.
    pub fn every(mut self, interval: Duration) -> Self {
        self.interval = interval;
        self
    }

    /// How long until [`autosave`] has something to write at `now`: `None` while there is
    /// nothing to protect (autosave off, or no change since the last autosave or save).
    pub fn until_due(&self, history: &History, now: Instant) -> Option<Duration> {
        self.dir.as_ref()?;
        if !history.is_dirty() || self.written == Some(history.state()) {
            return None;
        }
        Some(self.last.map_or(Duration::ZERO, |t| {
            self.interval.saturating_sub(now.duration_since(t))
        }))
    }

    /// The autosave file.
    pub fn file(&self) -> Option<PathBuf> {
        self.dir.as_ref().map(|d| d.join("autosave.inb.ron"))
    }

    fn source_file(&self) -> Option<PathBuf> {
        self.dir.as_ref().map(|d| d.join("autosave.source"))
    }

    /// Deletes the autosave and stops autosaving (the editor is quitting cleanly).
    pub fn stop(&mut self) {
        self.clear();
        self.dir = None;
    }

    /// Deletes the autosave (after a save or a clean exit).
    pub fn clear(&mut self) {
        for f in [self.file(), self.source_file()].into_iter().flatten() {
            // The atomic write keeps the previous autosave as `NAME.bak`: it goes too.
            let _ = std::fs::remove_file(crate::document::files::backup_path(&f));
            let _ = std::fs::remove_file(f);
        }
        self.written = None;
    }
}

/// A document recovered from the autosave of a session that did not exit cleanly.
#[derive(Resource, Debug, Clone)]
pub struct Recovery {
    /// The recovered document.
    pub file: inbetween_scene::SceneFile,
    /// Where the document was saved before, if it had a name.
    pub source: Option<PathBuf>,
}

/// At start: an autosave left behind means the last session crashed; offer it back.
pub fn find_recovery(mut commands: Commands, autosave: Res<Autosave>) {
    let Some(file) = autosave.file() else { return };
    if !file.exists() {
        return;
    }
    match read_document(&file) {
        Ok(mut doc) => {
            crate::images::paths_absolute(&mut doc, &crate::images::document_folder(&file));
            let source = autosave
                .source_file()
                .and_then(|f| std::fs::read_to_string(f).ok())
                .map(|s| PathBuf::from(s.trim()))
                .filter(|p| !p.as_os_str().is_empty());
            commands.insert_resource(Recovery { file: doc, source });
        }
        Err(e) => warn!("ignoring an unreadable autosave: {e}"),
    }
}

/// Writes the autosave when it is due and the document has changed since the last one.
pub fn autosave(world: &mut World) {
    let now = Instant::now();
    let (due, dir) = {
        let a = world.resource::<Autosave>();
        (
            a.last.is_none_or(|t| now.duration_since(t) >= a.interval),
            a.dir.clone(),
        )
    };
    // Nothing to protect while a recovered document is still being offered.
    if !due || dir.is_none() || world.contains_resource::<Recovery>() {
        return;
    }
    world.resource_mut::<Autosave>().last = Some(now);
    let history = world.resource::<History>();
    if !history.is_dirty() {
        return;
    }
    let state = history.state();
    if world.resource::<Autosave>().written == Some(state) {
        return;
    }
    let autosave = world.resource::<Autosave>().clone();
    // Image paths relative to the autosave's folder, as in any document file.
    let mut file = document_file(world);
    if let Some(dir) = &autosave.dir {
        crate::images::paths_relative(&mut file, dir);
    }
    let text = inbetween_scene::to_ron_string(&file);
    let source = world.resource::<OpenDocument>().path.clone();
    let (Some(dir), Some(file), Some(source_file)) = (
        autosave.dir.clone(),
        autosave.file(),
        autosave.source_file(),
    ) else {
        return;
    };
    let result = std::fs::create_dir_all(&dir)
        .and_then(|_| write_atomic(&file, text.as_bytes()))
        .and_then(|_| {
            let s = source.map(|p| p.display().to_string()).unwrap_or_default();
            write_atomic(&source_file, s.as_bytes())
        });
    match result {
        Ok(()) => world.resource_mut::<Autosave>().written = Some(state),
        Err(e) => warn!("autosave to {} failed: {e}", dir.display()),
    }
}

/// Takes the recovered document into the editor (unsaved, so the user saves it where they like).
pub fn recover(world: &mut World) {
    let Some(recovery) = world.remove_resource::<Recovery>() else {
        return;
    };
    replace_document(world, &recovery.file);
    world.resource_mut::<OpenDocument>().path = recovery.source;
    // Recovered work is unsaved work.
    world.resource_mut::<History>().mark_unsaved();
}

/// Drops the recovered document and its autosave.
pub fn discard_recovery(world: &mut World) {
    world.remove_resource::<Recovery>();
    world.resource_mut::<Autosave>().clear();
}

/// Keeps the window title on the file name, with a mark while there are unsaved changes.
pub fn update_title(
    document: Res<OpenDocument>,
    history: Res<History>,
    mut windows: Query<&mut Window, With<bevy::window::PrimaryWindow>>,
) {
    let title = format!(
        "{}{} — Inbetween",
        document.display_name(),
        if history.is_dirty() { " •" } else { "" }
    );
    for mut window in &mut windows {
        if window.title != title {
            window.title = title.clone();
        }
    }
}

/// The document's life cycle in the editor: file state, recent files, autosave, recovery, title.
pub struct DocumentPlugin;

impl Plugin for DocumentPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<OpenDocument>()
            .init_resource::<RecentFiles>()
            .init_resource::<Autosave>()
            .add_systems(Startup, (load_recent, find_recovery))
            .add_systems(
                Update,
                (update_title, autosave).in_set(crate::EditorSystems::Overlay),
            );
    }
}
