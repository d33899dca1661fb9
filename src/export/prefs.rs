//! The export dialog's last choices, kept across sessions in a small RON file in the user's
//! config folder (`export.ron` in `directories`' config dir for "Inbetween", or in
//! `$INBETWEEN_CONFIG_DIR` when that is set). A missing file gives the defaults; a corrupt or
//! unreadable one gives the defaults and a log line, never an error the user must handle.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// The environment variable that moves the config folder (tests, portable installs).
pub const CONFIG_DIR_VAR: &str = "INBETWEEN_CONFIG_DIR";

/// The file's name in the config folder.
pub const FILE_NAME: &str = "export.ron";

/// The largest file read back: the choices are a few hundred bytes.
const MAX_BYTES: u64 = 64 * 1024;

/// Where the choices are kept by default: `$INBETWEEN_CONFIG_DIR/export.ron`, else the user's
/// config folder; `None` when there is neither (no home folder).
pub fn default_location() -> Option<PathBuf> {
    let dir = match std::env::var_os(CONFIG_DIR_VAR) {
        Some(dir) if !dir.is_empty() => PathBuf::from(dir),
        _ => directories::ProjectDirs::from("", "", "Inbetween")?
            .config_dir()
            .to_path_buf(),
    };
    Some(dir.join(FILE_NAME))
}

/// The dialog's choices as stored. Every field has a default, so a file from an older or newer
/// build reads; names, not enum indices, so the file stays readable.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SavedChoices {
    /// The format's `--format` name (`png`, `gif`, `apng`, `sheet`, `mp4`, `webm`).
    pub format: String,
    /// Every frame, or `first..=last`.
    pub whole: bool,
    /// First frame of a range.
    pub first: u32,
    /// Last frame of a range.
    pub last: u32,
    /// A size in pixels rather than a scale.
    pub by_pixels: bool,
    /// Scale of the page.
    pub scale: f32,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `page`, `transparent` or `colour`.
    pub background: String,
    /// The background colour, sRGB.
    pub colour: [f32; 3],
    /// Plays of a GIF or APNG, 0 for forever.
    pub loops: u16,
    /// The output path last exported to.
    pub path: String,
    /// The document that path was for (`None`: an unsaved document).
    pub document: Option<PathBuf>,
}

impl Default for SavedChoices {
    fn default() -> Self {
        Self {
            format: "gif".into(),
            whole: true,
            first: 0,
            last: 0,
            by_pixels: false,
            scale: 1.0,
            width: 512,
            height: 512,
            background: "page".into(),
            colour: [1.0, 1.0, 1.0],
            loops: 0,
            path: String::new(),
            document: None,
        }
    }
}

/// Why the stored choices could not be read.
#[derive(Debug, thiserror::Error)]
pub enum PrefsError {
    /// Reading the file failed (other than its absence).
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The file is larger than any choices are.
    #[error("{} is too large to be export choices", .0.display())]
    TooLarge(PathBuf),
    /// The file is not valid RON of the choices.
    #[error("{} is not valid export choices: {message}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// What the parser said.
        message: String,
    },
    /// Writing failed.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

/// Reads the choices at `path`: `Ok(None)` when there is no file yet.
pub fn load(path: &Path) -> Result<Option<SavedChoices>, PrefsError> {
    let read_error = |source| PrefsError::Read {
        path: path.to_path_buf(),
        source,
    };
    let meta = match std::fs::metadata(path) {
        Ok(meta) => meta,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(read_error(e)),
    };
    if meta.len() > MAX_BYTES {
        return Err(PrefsError::TooLarge(path.to_path_buf()));
    }
    let text = std::fs::read_to_string(path).map_err(read_error)?;
    ron::from_str(&text)
        .map(Some)
        .map_err(|e| PrefsError::Parse {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
}

/// Writes `choices` to `path` atomically (a temporary file in the same folder, renamed over
/// it), creating the folder if needed.
pub fn save(path: &Path, choices: &SavedChoices) -> Result<(), PrefsError> {
    let write_error = |source| PrefsError::Write {
        path: path.to_path_buf(),
        source,
    };
    let text = ron::ser::to_string_pretty(choices, ron::ser::PrettyConfig::default())
        .map_err(|e| write_error(std::io::Error::other(e)))?;
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(folder).map_err(write_error)?;
    let mut temp = tempfile::NamedTempFile::new_in(folder).map_err(write_error)?;
    temp.write_all(text.as_bytes()).map_err(write_error)?;
    temp.persist(path).map_err(|e| write_error(e.error))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn choices_round_trip_and_bad_files_are_errors_not_panics() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("sub").join(FILE_NAME);
        assert!(matches!(load(&path), Ok(None)), "no file yet");
        let choices = SavedChoices {
            format: "apng".into(),
            whole: false,
            first: 3,
            last: 9,
            scale: 2.5,
            background: "transparent".into(),
            path: "/tmp/walk.apng".into(),
            document: Some("/tmp/walk.inb.ron".into()),
            ..SavedChoices::default()
        };
        save(&path, &choices).expect("saves");
        assert_eq!(load(&path).expect("reads"), Some(choices));
        // Fields missing from an older file take their defaults.
        std::fs::write(&path, "(format: \"png\")").expect("write");
        let partial = load(&path).expect("reads").expect("a file");
        assert_eq!(partial.format, "png");
        assert_eq!(partial.scale, 1.0);
        for bad in ["(format: ", "[1, 2, 3]", "\u{0}\u{1}", "(scale: \"big\")"] {
            std::fs::write(&path, bad).expect("write");
            assert!(
                matches!(load(&path), Err(PrefsError::Parse { .. })),
                "{bad:?}"
            );
        }
        std::fs::write(&path, vec![b' '; MAX_BYTES as usize + 1]).expect("write");
        assert!(matches!(load(&path), Err(PrefsError::TooLarge(_))));
        // A folder where the file should be cannot be read.
        let folder = dir.path().join("folder.ron");
        std::fs::create_dir(&folder).expect("folder");
        assert!(load(&folder).is_err());
    }
}
