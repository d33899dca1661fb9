//! Video through an `ffmpeg` found on PATH: frames go to its standard input as raw RGBA, it
//! encodes to a temporary file beside the destination, renamed into place when ffmpeg succeeds.
//!
//! - `.mp4`: H.264 (`libx264`), `yuv420p` (what players accept), padded to an even size.
//! - `.webm`: VP9 (`libvpx-vp9`), `yuva420p` so a transparent background stays transparent.
//!
//! Video is the one format whose bytes depend on the installed ffmpeg.

use std::ffi::{OsStr, OsString};
use std::fs::File;
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};

use tempfile::TempPath;

use crate::atomic::parent_folder;
use crate::error::ExportError;
use crate::frame::RgbaFrame;
use crate::sink::{FrameSink, SequenceInfo, SinkState};

/// The container and codec, from the destination's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VideoContainer {
    /// MP4 with H.264.
    Mp4,
    /// WebM with VP9.
    WebM,
}

impl VideoContainer {
    /// The container for a path ending in `.mp4` or `.webm` (any case).
    pub fn from_path(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "mp4" => Some(Self::Mp4),
            "webm" => Some(Self::WebM),
            _ => None,
        }
    }

    fn extension(self) -> &'static str {
        match self {
            Self::Mp4 => "mp4",
            Self::WebM => "webm",
        }
    }

    /// The output arguments after the input.
    fn codec_args(self) -> &'static [&'static str] {
        match self {
            Self::Mp4 => &[
                "-vf",
                "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                "-c:v",
                "libx264",
                "-pix_fmt",
                "yuv420p",
                "-movflags",
                "+faststart",
                "-f",
                "mp4",
            ],
            Self::WebM => &[
                "-c:v",
                "libvpx-vp9",
                "-pix_fmt",
                "yuva420p",
                "-b:v",
                "0",
                "-crf",
                "32",
                "-f",
                "webm",
            ],
        }
    }
}

/// Which program to run and where to look for it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct VideoOptions {
    /// The container and codec.
    pub container: VideoContainer,
    /// The program: a name looked up in `search_path`, or a path (with a separator) used as is.
    pub program: OsString,
    /// The folders to look in, in `PATH`'s format; `None` reads `PATH` from the environment.
    pub search_path: Option<OsString>,
}

impl VideoOptions {
    /// `ffmpeg` from `PATH`, writing `container`.
    pub fn new(container: VideoContainer) -> Self {
        Self {
            container,
            program: OsString::from("ffmpeg"),
            search_path: None,
        }
    }
}

/// Finds `program` in `search_path` (`PATH`'s format; `None` reads `PATH`). A program given
/// with a path separator is taken as is if it is a file.
pub fn find_program(program: &OsStr, search_path: Option<&OsStr>) -> Option<PathBuf> {
    let as_path = Path::new(program);
    if as_path.components().count() > 1 {
        return is_executable(as_path).then(|| as_path.to_path_buf());
    }
    let env_path = std::env::var_os("PATH");
    let search = search_path.or(env_path.as_deref())?;
    std::env::split_paths(search)
        .filter(|dir| !dir.as_os_str().is_empty())
        .map(|dir| dir.join(program))
        .find(|candidate| is_executable(candidate))
}

fn is_executable(path: &Path) -> bool {
    let Ok(meta) = std::fs::metadata(path) else {
        return false;
    };
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        meta.is_file() && meta.permissions().mode() & 0o111 != 0
    }
    #[cfg(not(unix))]
    {
        meta.is_file()
    }
}

/// A video at `path`, encoded by ffmpeg.
#[derive(Debug)]
pub struct VideoSink {
    path: PathBuf,
    options: VideoOptions,
    state: SinkState,
    child: Option<Child>,
    stdin: Option<ChildStdin>,
    log: Option<File>,
    temp: Option<TempPath>,
}

impl VideoSink {
    /// A video at `path` made by the program `options` name.
    pub fn new(path: impl Into<PathBuf>, options: VideoOptions) -> Self {
        Self {
            path: path.into(),
            options,
            state: SinkState::default(),
            child: None,
            stdin: None,
            log: None,
            temp: None,
        }
    }

    fn program_name(&self) -> String {
        self.options.program.to_string_lossy().into_owned()
    }

    /// Waits for ffmpeg and turns a failure into an error with the end of what it printed.
    fn wait(&mut self) -> Result<(), ExportError> {
        self.stdin = None;
        let Some(mut child) = self.child.take() else {
            return Err(ExportError::Sequence("ffmpeg is not running"));
        };
        let status = child
            .wait()
            .map_err(|e| self.program_error(e.to_string()))?;
        if status.success() {
            Ok(())
        } else {
            let log = self.log_tail();
            Err(self.program_error(format!("{status}: {log}")))
        }
    }

    fn program_error(&self, message: String) -> ExportError {
        ExportError::Program {
            program: self.program_name(),
            path: self.path.clone(),
            message,
        }
    }

    /// The last 1,000 bytes ffmpeg wrote to its standard error.
    fn log_tail(&mut self) -> String {
        let Some(log) = self.log.as_mut() else {
            return String::new();
        };
        let mut text = String::new();
        if log.seek(SeekFrom::Start(0)).is_ok() {
            let _ = log.read_to_string(&mut text);
        }
        let trimmed = text.trim();
        let start = trimmed.len().saturating_sub(1000);
        let start = (start..=trimmed.len())
            .find(|i| trimmed.is_char_boundary(*i))
            .unwrap_or(trimmed.len());
        trimmed[start..].to_owned()
    }
}

impl FrameSink for VideoSink {
    fn begin(&mut self, info: &SequenceInfo) -> Result<(), ExportError> {
        self.state.begin(info)?;
        let Some(program) =
            find_program(&self.options.program, self.options.search_path.as_deref())
        else {
            return Err(ExportError::ProgramNotFound {
                program: self.program_name(),
            });
        };
        let name = self
            .path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let temp = crate::atomic::new_file_builder()
            .prefix(&format!(".{name}."))
            .suffix(&format!(".{}", self.options.container.extension()))
            .tempfile_in(parent_folder(&self.path))
            .map_err(|e| ExportError::io(&self.path, e))?
            .into_temp_path();
        let log = tempfile::tempfile().map_err(|e| ExportError::io(&self.path, e))?;
        let log_for_child = log
            .try_clone()
            .map_err(|e| ExportError::io(&self.path, e))?;
        let mut command = Command::new(&program);
        command
            .args(["-hide_banner", "-loglevel", "error", "-y"])
            .args(["-f", "rawvideo", "-pix_fmt", "rgba"])
            .arg("-s")
            .arg(format!("{}x{}", info.width, info.height))
            .arg("-framerate")
            .arg(info.fps.to_string())
            .args(["-i", "pipe:0"])
            .args(self.options.container.codec_args())
            .arg(temp.as_os_str())
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::from(log_for_child));
        let mut child = command
            .spawn()
            .map_err(|e| self.program_error(e.to_string()))?;
        self.stdin = child.stdin.take();
        self.child = Some(child);
        self.log = Some(log);
        self.temp = Some(temp);
        Ok(())
    }

    fn push_frame(&mut self, frame: &RgbaFrame) -> Result<(), ExportError> {
        self.state.next_frame(frame)?;
        let Some(stdin) = self.stdin.as_mut() else {
            return Err(ExportError::Sequence("a frame before begin"));
        };
        if let Err(e) = stdin.write_all(frame.as_bytes()) {
            // ffmpeg stopped reading: its exit status and log say why.
            self.wait()?;
            return Err(self.program_error(e.to_string()));
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), ExportError> {
        self.state.finish()?;
        self.wait()?;
        let temp = self
            .temp
            .take()
            .ok_or(ExportError::Sequence("finish before begin"))?;
        temp.persist(&self.path)
            .map_err(|e| ExportError::io(&self.path, e.error))
    }
}

impl Drop for VideoSink {
    fn drop(&mut self) {
        self.stdin = None;
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
        // `temp` is deleted as it drops.
    }
}
