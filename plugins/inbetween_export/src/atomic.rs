//! Files that appear only when complete: written to a temporary file in the destination's folder
//! and renamed over the destination at the end (rename is atomic within one file system). A file
//! dropped before [`AtomicFile::commit`] is deleted, so an error or a cancel leaves nothing.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use tempfile::{Builder, TempPath};

use crate::error::ExportError;

/// A temporary file that becomes `dest` on [`AtomicFile::commit`].
#[derive(Debug)]
pub(crate) struct AtomicFile {
    file: File,
    temp: TempPath,
    dest: PathBuf,
}

/// A temporary-file builder whose files get the mode a new file would (0666 less the umask), not
/// the 0600 tempfile uses: an export is for sharing, and renaming keeps the temporary's mode.
pub(crate) fn new_file_builder<'a, 'b>() -> Builder<'a, 'b> {
    let mut builder = Builder::new();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    builder
}

/// The folder `path` is in (`.` for a bare file name).
pub(crate) fn parent_folder(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

impl AtomicFile {
    /// A hidden temporary file beside `dest` (`.name.XXXXXX.tmp`).
    pub(crate) fn create(dest: &Path) -> Result<Self, ExportError> {
        let folder = parent_folder(dest);
        let name = dest
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let named = new_file_builder()
            .prefix(&format!(".{name}."))
            .suffix(".tmp")
            .tempfile_in(folder)
            .map_err(|e| ExportError::io(dest, e))?;
        let (file, temp) = named.into_parts();
        Ok(Self {
            file,
            temp,
            dest: dest.to_path_buf(),
        })
    }

    /// A buffered writer to the temporary file (a second handle; the encoders own it).
    pub(crate) fn writer(&self) -> Result<BufWriter<File>, ExportError> {
        let file = self
            .file
            .try_clone()
            .map_err(|e| ExportError::io(&self.dest, e))?;
        Ok(BufWriter::with_capacity(1 << 16, file))
    }

    /// Writes `bytes` as the whole content.
    pub(crate) fn write_all(&mut self, bytes: &[u8]) -> Result<(), ExportError> {
        self.file
            .write_all(bytes)
            .map_err(|e| ExportError::io(&self.dest, e))
    }

    /// Flushes to disk and closes the file, keeping it temporary until [`Staged::persist`].
    pub(crate) fn stage(self) -> Result<Staged, ExportError> {
        self.file
            .sync_all()
            .map_err(|e| ExportError::io(&self.dest, e))?;
        Ok(self.stage_unsynced())
    }

    /// Closes the file without waiting for the disk, keeping it temporary until
    /// [`Staged::persist`]. The rename is still atomic for every reader; only a power cut right
    /// after the export could lose the content. Used for the frames of a PNG sequence, where
    /// one `fsync` a frame would cost more than encoding it.
    pub(crate) fn stage_unsynced(self) -> Staged {
        Staged {
            temp: self.temp,
            dest: self.dest,
        }
    }

    /// Flushes to disk and renames the file over its destination.
    pub(crate) fn commit(self) -> Result<(), ExportError> {
        self.stage()?.persist()
    }
}

/// A complete, closed temporary file waiting to be renamed over its destination (deleted if
/// dropped first). Holds no open file, so a PNG sequence of thousands of frames can wait.
#[derive(Debug)]
pub(crate) struct Staged {
    temp: TempPath,
    dest: PathBuf,
}

impl Staged {
    /// The destination path.
    pub(crate) fn dest(&self) -> &Path {
        &self.dest
    }

    /// Renames the file over its destination.
    pub(crate) fn persist(self) -> Result<(), ExportError> {
        let dest = self.dest;
        self.temp
            .persist(&dest)
            .map_err(|e| ExportError::io(&dest, e.error))
    }
}
