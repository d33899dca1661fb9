//! The tool box's fill colour, kept across sessions in `tools.ron` beside the export dialog's
//! choices (the config folder, or `$INBETWEEN_CONFIG_DIR`). Only an app that names the file
//! ([`ToolPrefsFile`]; the editor's binary does) reads and writes it, so tests and embedders
//! start from the defaults. A missing or corrupt file gives the defaults and a log line.

use std::path::{Path, PathBuf};

use bevy::prelude::*;
use serde::{Deserialize, Serialize};

use super::ToolSettings;

/// The file's name in the config folder.
pub const FILE_NAME: &str = "tools.ron";

/// Where the tool settings are kept; `None` (the default) keeps them for this session only.
#[derive(Resource, Clone, Debug, Default)]
pub struct ToolPrefsFile(pub Option<PathBuf>);

impl ToolPrefsFile {
    /// `tools.ron` in the config folder the export dialog's choices use.
    pub fn in_config_folder() -> Self {
        ToolPrefsFile(crate::export::prefs::default_location().map(|p| p.with_file_name(FILE_NAME)))
    }
}

/// The settings as stored; every field optional, so other builds' files read.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
struct SavedTools {
    /// The fill, sRGBA.
    fill: Option<[f32; 4]>,
}

fn read(path: &Path) -> Option<SavedTools> {
    let text = std::fs::read_to_string(path).ok()?;
    if text.len() > 64 * 1024 {
        return None;
    }
    match ron::from_str(&text) {
        Ok(saved) => Some(saved),
        Err(e) => {
            warn!("ignoring the tool settings in {}: {e}", path.display());
            None
        }
    }
}

/// At start: the saved fill, if any (a colour with a component outside 0..=1 is ignored).
pub fn load_tool_prefs(file: Res<ToolPrefsFile>, mut settings: ResMut<ToolSettings>) {
    let Some(fill) = file.0.as_deref().and_then(read).and_then(|s| s.fill) else {
        return;
    };
    if fill.iter().all(|c| (0.0..=1.0).contains(c)) {
        settings.fill = Color::srgba(fill[0], fill[1], fill[2], fill[3]);
    }
}

/// Writes the settings when they change.
pub fn save_tool_prefs(file: Res<ToolPrefsFile>, settings: Res<ToolSettings>) {
    let Some(path) = file.0.as_deref() else {
        return;
    };
    if !settings.is_changed() || settings.is_added() {
        return;
    }
    let saved = SavedTools {
        fill: Some(settings.fill.to_srgba().to_f32_array()),
    };
    let written = ron::ser::to_string_pretty(&saved, ron::ser::PrettyConfig::default())
        .map_err(std::io::Error::other)
        .and_then(|text| {
            if let Some(dir) = path.parent() {
                std::fs::create_dir_all(dir)?;
            }
            crate::document::files::write_atomic(path, text.as_bytes())
        });
    if let Err(e) = written {
        warn!(
            "could not keep the tool settings in {}: {e}",
            path.display()
        );
    }
}
