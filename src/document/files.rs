//! Writing files so that a crash or a full disk never costs the user their work.
//!
//! [`write_atomic`]: the bytes go to a temporary file in the same folder, which is flushed to disk
//! (`fsync`) and renamed over the target, and the folder is flushed too; a rename within one
//! filesystem is atomic, so at every moment the target holds either the old file or the new one.
//! The previous file is kept beside it as `NAME.bak` (copied, never moved, so the target never
//! disappears).
//!
//! A save that was killed leaves its temporary file (`.NAME.save-PID.tmp`); the next save of
//! that document removes those of processes no longer running.
//!
//! A save keeps the file's identity: through a symbolic link it writes the link's target (the
//! temporary file goes in the target's folder) and the link stays; the new file gets the old
//! one's permissions, and its owner and group where the system permits. A hard link is not
//! followed: the saved name gets the new file, other names of the old file keep the old bytes.

use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// The backup path of `path`: `NAME.bak` beside it.
pub fn backup_path(path: &Path) -> PathBuf {
    let mut name = path
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    name.push(".bak");
    path.with_file_name(name)
}

fn temp_path(path: &Path, tag: &str) -> PathBuf {
    let mut name = std::ffi::OsString::from(".");
    name.push(path.file_name().unwrap_or_default());
    name.push(format!(".{tag}-{}.tmp", std::process::id()));
    path.with_file_name(name)
}

/// Writes `bytes` to `path` atomically, keeping the previous file as `NAME.bak`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_atomic_with(path, bytes, |file, bytes| file.write_all(bytes))
}

/// [`write_atomic`] with the write step supplied by the caller (tests inject a full disk here).
pub fn write_atomic_with(
    path: &Path,
    bytes: &[u8],
    mut write: impl FnMut(&mut File, &[u8]) -> io::Result<()>,
) -> io::Result<()> {
    // Through a symbolic link, save the file it points to.
    let resolved;
    let path = if fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) {
        resolved = fs::canonicalize(path)?;
        resolved.as_path()
    } else {
        path
    };
    let old = fs::metadata(path).ok();
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if path.file_name().is_none() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "the path names no file",
        ));
    }
    let temp = temp_path(path, "save");
    let result = (|| {
        let mut file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temp)?;
        write(&mut file, bytes)?;
        if let Some(old) = &old {
            file.set_permissions(old.permissions())?;
            #[cfg(unix)]
            {
                use std::os::unix::fs::MetadataExt;
                // Only root may give a file away; anyone else keeps their own ownership.
                let _ = std::os::unix::fs::fchown(&file, Some(old.uid()), Some(old.gid()));
            }
        }
        file.sync_all()?;
        drop(file);
        if path.exists() {
            keep_backup(path).map_err(|e| {
                io::Error::new(
                    e.kind(),
                    format!(
                        "the backup {} could not be written: {e}",
                        backup_path(path).display()
                    ),
                )
            })?;
        }
        fs::rename(&temp, path)?;
        // The rename is durable once the folder's entry is on disk.
        if let Ok(dir) = File::open(&folder) {
            let _ = dir.sync_all();
        }
        Ok(())
    })();
    match &result {
        Ok(()) => remove_dead_temporaries(path),
        Err(_) => {
            let _ = fs::remove_file(&temp);
        }
    }
    result
}

/// Removes this document's temporaries left by saves whose process was killed (their process id
/// names no running process). Where that cannot be told (not Linux), they are left.
fn remove_dead_temporaries(path: &Path) {
    let (Some(folder), Some(name)) = (path.parent(), path.file_name()) else {
        return;
    };
    let folder = if folder.as_os_str().is_empty() {
        Path::new(".")
    } else {
        folder
    };
    let prefix = format!(".{}.", name.to_string_lossy());
    let Ok(entries) = fs::read_dir(folder) else {
        return;
    };
    for entry in entries.flatten() {
        let file = entry.file_name();
        let file = file.to_string_lossy();
        let Some((tag, pid)) = file
            .strip_prefix(&prefix)
            .and_then(|rest| rest.strip_suffix(".tmp"))
            .and_then(|rest| rest.rsplit_once('-'))
        else {
            continue;
        };
        let Ok(pid) = pid.parse::<u32>() else {
            continue;
        };
        if matches!(tag, "save" | "bak") && pid != std::process::id() && !is_running(pid) {
            let _ = fs::remove_file(entry.path());
        }
    }
}

fn is_running(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new("/proc").join(pid.to_string()).exists()
    } else {
        true
    }
}

/// Copies the current file to `NAME.bak` (through a temporary file, so a crash leaves either the
/// old backup or the new one).
fn keep_backup(path: &Path) -> io::Result<()> {
    let backup = backup_path(path);
    let temp = temp_path(path, "bak");
    let result = fs::copy(path, &temp).and_then(|_| {
        File::open(&temp)?.sync_all()?;
        fs::rename(&temp, &backup)
    });
    if result.is_err() {
        let _ = fs::remove_file(&temp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    fn folder(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("inbetween-files-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).expect("temp folder");
        dir
    }

    #[test]
    fn saves_and_keeps_one_backup() {
        let dir = folder("backup");
        let path = dir.join("a.inb.ron");
        write_atomic(&path, b"one").unwrap();
        write_atomic(&path, b"two").unwrap();
        write_atomic(&path, b"three").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"three");
        assert_eq!(fs::read(backup_path(&path)).unwrap(), b"two");
        let leftovers: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            .collect();
        assert!(leftovers.is_empty(), "no temporary files are left behind");
    }

    #[test]
    fn a_failed_write_leaves_the_old_file() {
        let dir = folder("full");
        let path = dir.join("a.inb.ron");
        write_atomic(&path, b"old contents").unwrap();
        let full = io::Error::new(io::ErrorKind::StorageFull, "no space left on device");
        let err = write_atomic_with(&path, b"new contents", |f, b| {
            f.write_all(&b[..3])?;
            Err(io::Error::new(full.kind(), full.to_string()))
        })
        .unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::StorageFull);
        assert_eq!(fs::read(&path).unwrap(), b"old contents");
        assert_eq!(
            fs::read_dir(&dir).unwrap().count(),
            1,
            "the temporary file was removed"
        );
    }

    #[test]
    fn an_unwritable_folder_is_an_error() {
        // procfs refuses new files even to root.
        let err = write_atomic(Path::new("/proc/inbetween-cannot-write.inb.ron"), b"x");
        assert!(err.is_err());
        let err = write_atomic(Path::new("/nonexistent-folder/x.inb.ron"), b"x");
        assert!(err.is_err());
    }

    #[cfg(unix)]
    #[test]
    fn a_save_keeps_the_mode_and_writes_through_a_symlink() {
        use std::os::unix::fs::PermissionsExt;
        let dir = folder("identity");
        let path = dir.join("private.inb.ron");
        write_atomic(&path, b"one").unwrap();
        fs::set_permissions(&path, fs::Permissions::from_mode(0o600)).unwrap();
        write_atomic(&path, b"two").unwrap();
        let mode = fs::metadata(&path).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o600, "the mode is kept: {mode:o}");

        let elsewhere = folder("identity-target");
        let target = elsewhere.join("real.inb.ron");
        write_atomic(&target, b"old").unwrap();
        let link = dir.join("link.inb.ron");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(
            fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink(),
            "the link stays a link"
        );
        assert_eq!(
            fs::read(&target).unwrap(),
            b"new",
            "the target got the save"
        );
        assert_eq!(fs::read(backup_path(&target)).unwrap(), b"old");
    }

    #[test]
    fn a_backup_that_cannot_be_written_is_named() {
        let dir = folder("bak-folder");
        let path = dir.join("a.inb.ron");
        write_atomic(&path, b"one").unwrap();
        fs::create_dir_all(backup_path(&path)).unwrap();
        let err = write_atomic(&path, b"two").unwrap_err().to_string();
        assert!(err.contains("a.inb.ron.bak"), "{err}");
        assert_eq!(fs::read(&path).unwrap(), b"one", "the file is intact");
    }
}
