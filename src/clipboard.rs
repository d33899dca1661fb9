//! Duplicate, copy, cut and paste of shapes: the selected shapes with every shape hanging from
//! them, their keys and the IK chains that lie wholly among them. The clipboard holds document
//! text (a `*.inb.ron` file of just those shapes, image paths relative to the document's folder,
//! which a first-line comment names), so a paste into another editor's document works through
//! the system clipboard, and pasted text is read and validated like any file.
//!
//! Pasted and duplicated shapes get new ids. A duplicate, or a paste of what this editor copied
//! into the same document, keeps each copied root under its parent; a paste from elsewhere makes
//! the roots top-level shapes (their keys stay in their old parent's space).

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use bevy::prelude::*;
use inbetween_scene::SceneFile;
use inbetween_shapes::ShapeId;

use crate::animation::TrackSet;
use crate::document::ShapeIndex;
use crate::history::{self, Change, EditorCommand};
use crate::selection::Selection;

/// The first line of copied shapes' text, before the folder their image paths are relative to.
const HEADER: &str = "// Inbetween shapes; images relative to: ";

/// Where each copied root hung: its id, its parent's and its joint.
pub type Attachments = Vec<(u64, u64, Option<inbetween_scene::schema::JointRecord>)>;

/// What was copied last: the text (the system clipboard's copy when there is one), and, for text
/// copied from the document now open, where its roots hung.
#[derive(Resource, Default)]
pub struct ShapeClipboard {
    text: Option<String>,
    /// The text this editor copied from the document now open, and its roots' parents (cleared
    /// when another document opens).
    own: Option<(String, Attachments)>,
    system: Mutex<Option<arboard::Clipboard>>,
    /// What was copied last, which Paste pastes.
    pub last: Copied,
}

/// What Copy took last: shapes, keys or event keys.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Copied {
    /// Shapes (as document text).
    #[default]
    Shapes,
    /// Keys of shapes' tracks.
    Keys,
    /// Event keys of a clip.
    Events,
}

impl std::fmt::Debug for ShapeClipboard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ShapeClipboard")
            .field("text", &self.text.as_ref().map(String::len))
            .finish()
    }
}

impl ShapeClipboard {
    /// Keeps `text`, and puts it on the system clipboard when there is one.
    fn set(&mut self, text: String, attachments: Attachments) {
        let mut system = self.system.lock().unwrap_or_else(|e| e.into_inner());
        if system.is_none() {
            *system = arboard::Clipboard::new().ok();
        }
        if let Some(clipboard) = system.as_mut()
            && let Err(e) = clipboard.set_text(text.clone())
        {
            warn!("the system clipboard refused the copy: {e}");
        }
        drop(system);
        self.own = Some((text.clone(), attachments));
        self.text = Some(text);
    }

    /// The text to paste: the system clipboard's when it holds text, else what was copied here.
    fn get(&mut self) -> Option<String> {
        let mut system = self.system.lock().unwrap_or_else(|e| e.into_inner());
        if system.is_none() {
            *system = arboard::Clipboard::new().ok();
        }
        let from_system = system.as_mut().and_then(|c| c.get_text().ok());
        drop(system);
        from_system
            .filter(|t| t.starts_with(HEADER))
            .or_else(|| self.text.clone())
    }

    /// What was copied last in this editor.
    pub fn text(&self) -> Option<&str> {
        self.text.as_deref()
    }

    /// Forgets which text came from the open document (another document replaced it).
    pub fn forget_document(&mut self) {
        self.own = None;
    }
}

/// The selected shapes, those hanging from them, their keys and their chains, as a document of
/// their own (ids as they are, the roots top-level), and where the roots hung; `None` when
/// nothing is selected.
pub fn copied_shapes(world: &mut World) -> Option<(SceneFile, Attachments)> {
    let selected = world.resource::<Selection>().0.clone();
    if selected.is_empty() {
        return None;
    }
    let all = crate::history::with_descendants(world, &selected);
    let mut file = crate::document::spawn::shown_file(world);
    let ids: Vec<u64> = all.iter().map(|id| id.0).collect();
    // Parents first, as `all` lists them.
    let mut shapes = Vec::new();
    let mut attachments = Vec::new();
    for id in &ids {
        if let Some(s) = file.shapes.iter().find(|s| s.id == *id) {
            let mut s = s.clone();
            if let Some(parent) = s.parent.filter(|p| !ids.contains(p)) {
                attachments.push((s.id, parent, s.joint.take()));
                s.parent = None;
            }
            shapes.push(s);
        }
    }
    file.shapes = shapes;
    file.tracks.retain(|t| ids.contains(&t.shape()));
    // The shown clip's keys travel with the shapes; the other clips stay with their rig.
    file.clip = Default::default();
    file.clips.clear();
    file.events.clear();
    file.mix = Default::default();
    file.ik
        .retain(|c| ids.contains(&c.root) && ids.contains(&c.effector) && ids.contains(&c.target));
    Some((file, attachments))
}

/// `file` as clipboard text, image paths relative to `folder`.
pub fn clipboard_text(mut file: SceneFile, folder: &Path) -> String {
    crate::images::paths_relative(&mut file, folder);
    format!(
        "{HEADER}{}\n{}",
        folder.display(),
        inbetween_scene::to_ron_string(&file)
    )
}

/// Reads clipboard text: the shapes' document, its image paths made absolute. An error says
/// why the text is not shapes.
pub fn read_clipboard_text(text: &str) -> Result<SceneFile, String> {
    let folder = text
        .lines()
        .next()
        .and_then(|l| l.strip_prefix(HEADER))
        .map(PathBuf::from);
    let mut file =
        inbetween_scene::parse_bytes(text.as_bytes(), &inbetween_scene::Limits::default())
            .map_err(|e| {
                format!(
                    "the clipboard holds no Inbetween shapes: {}",
                    e.messages().join("; ")
                )
            })?;
    if let Some(folder) = folder {
        crate::images::paths_absolute(&mut file, &folder);
    }
    Ok(file)
}

/// The folder the open document's image paths are relative to in copied text.
fn document_folder(world: &World) -> PathBuf {
    world
        .resource::<crate::document_session::OpenDocument>()
        .path
        .as_deref()
        .map(crate::images::document_folder)
        .or_else(|| std::env::current_dir().ok())
        .unwrap_or_default()
}

/// Copies the selected shapes to the clipboard; false when nothing is selected.
pub fn copy(world: &mut World) -> bool {
    let Some((file, attachments)) = copied_shapes(world) else {
        return false;
    };
    let text = clipboard_text(file, &document_folder(world));
    world
        .resource_mut::<ShapeClipboard>()
        .set(text, attachments);
    true
}

/// Copies the selected shapes and deletes them (one undo brings them back).
pub fn cut(world: &mut World) -> bool {
    if !copy(world) {
        return false;
    }
    let ids = world.resource::<Selection>().0.clone();
    let _ = history::execute(
        world,
        EditorCommand::DeleteShapes {
            ids,
            deleted: Vec::new(),
            chains: Vec::new(),
        },
    );
    true
}

/// Pastes the clipboard's shapes (see the module's rules on parents); `Ok(false)` when the
/// clipboard holds none.
pub fn paste(world: &mut World) -> Result<bool, String> {
    let Some(text) = world.resource_mut::<ShapeClipboard>().get() else {
        return Ok(false);
    };
    let attachments = match &world.resource::<ShapeClipboard>().own {
        Some((own, attachments)) if *own == text => attachments.clone(),
        _ => Vec::new(),
    };
    let file = read_clipboard_text(&text)?;
    insert_copies(world, &file, &attachments, "Paste").map(|n| n > 0)
}

/// Duplicates the selected shapes in place (Ctrl+D), each root under its own parent.
pub fn duplicate(world: &mut World) -> Result<bool, String> {
    let Some((file, attachments)) = copied_shapes(world) else {
        return Ok(false);
    };
    insert_copies(world, &file, &attachments, "Duplicate").map(|n| n > 0)
}

/// Adds copies of `file`'s shapes with new ids, as one undoable step, and selects the copies'
/// roots. A root `attachments` names goes under that parent with that joint when the parent
/// exists; the others are top-level. Returns how many shapes were added.
pub fn insert_copies(
    world: &mut World,
    file: &SceneFile,
    attachments: &Attachments,
    label: &str,
) -> Result<usize, String> {
    if file.shapes.is_empty() {
        return Ok(0);
    }
    // The keys as the editor holds them: the shapes spawned in a world of their own.
    let mut scratch = World::new();
    let spawned = inbetween_scene::spawn_scene(&mut scratch, file, None)
        .map_err(|e| format!("the shapes could not be read: {e}"))?;
    let mut new_ids = std::collections::HashMap::new();
    for s in &file.shapes {
        let id = world.resource_mut::<ShapeIndex>().allocate();
        new_ids.insert(s.id, id.0);
    }
    let mut commands = Vec::new();
    let mut roots = Vec::new();
    let mut keyed = Vec::new();
    for s in &file.shapes {
        let mut record = s.clone();
        record.id = new_ids[&s.id];
        match s.parent {
            Some(p) => record.parent = new_ids.get(&p).copied(),
            None => {
                roots.push(ShapeId(record.id));
                let attached = attachments.iter().find(|(id, ..)| *id == s.id);
                if let Some((_, parent, joint)) = attached
                    && world
                        .resource::<ShapeIndex>()
                        .get(ShapeId(*parent))
                        .is_some()
                {
                    record.parent = Some(*parent);
                    record.joint = *joint;
                }
            }
        }
        let tracks = spawned
            .shapes
            .get(&s.id)
            .and_then(|e| scratch.get_entity(*e).ok())
            .map(|e| TrackSet::of(&e))
            .unwrap_or_default();
        commands.push(EditorCommand::CreateShape(record.clone()));
        if tracks != TrackSet::default() {
            keyed.push(Change {
                id: ShapeId(record.id),
                before: TrackSet::default(),
                after: tracks,
            });
        }
    }
    if !keyed.is_empty() {
        commands.push(EditorCommand::SetTracks(keyed));
    }
    if !file.ik.is_empty() {
        let before = crate::chains::chain_records(world);
        let mut after = before.clone();
        for chain in &file.ik {
            let mut c = *chain;
            c.root = new_ids[&chain.root];
            c.effector = new_ids[&chain.effector];
            c.target = new_ids[&chain.target];
            after.push(c);
        }
        commands.push(EditorCommand::SetIkChains { before, after });
    }
    let count = file.shapes.len();
    history::execute(
        world,
        EditorCommand::Group {
            label: label.into(),
            commands,
        },
    )
    .map_err(|e| format!("the shapes could not be added: {e}"))?;
    world.resource_mut::<Selection>().0 = roots;
    Ok(count)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipboard_text_is_a_document_with_its_image_folder() {
        let mut file = SceneFile::default();
        file.shapes.push(inbetween_scene::ShapeRecord {
            images: vec![inbetween_scene::schema::ImageRecord {
                name: "head".into(),
                path: "/art/head.png".into(),
                hash: String::new(),
                region: None,
            }],
            ..Default::default()
        });
        let text = clipboard_text(file.clone(), Path::new("/anim"));
        assert!(text.starts_with(HEADER));
        assert!(text.contains("\"../art/head.png\""), "{text}");
        let back = read_clipboard_text(&text).expect("reads");
        assert_eq!(back.shapes[0].images[0].path, "/art/head.png");
        assert!(read_clipboard_text("hello").is_err());
    }
}
