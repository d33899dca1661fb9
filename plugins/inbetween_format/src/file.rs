//! Reading and writing `*.inb.ron` text: [`parse`] (deserialize, migrate, validate),
//! [`to_ron_string`], [`read_file`] and [`check_file`], and the typed [`SceneError`].

use std::fmt;
use std::io::Read;
use std::path::{Path, PathBuf};

use ron::ser::PrettyConfig;
use serde::Deserialize;
use thiserror::Error;

use crate::schema::{FORMAT, FORMATS_OF_THIS_SCHEMA, SceneFile};
use crate::validate::Problem;
use crate::{messages, migrate, ron_reader, ron_writer};

/// Caps applied while loading, all in one place. A file over any of them is an error, not a slow
/// load; [`Limits::DEFAULT`] is what [`parse`], [`read_file`], `inbetween check` and the editor use.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Largest file, bytes.
    pub max_bytes: usize,
    /// Deepest nesting of brackets (`(`, `[` and `{`, counted outside strings and comments): a
    /// file with a bracket nested deeper, anywhere, is refused with "nesting deeper than N
    /// brackets" at that bracket's line and column. The schema itself needs 7.
    pub max_ron_depth: usize,
    /// Most shapes in a document.
    pub max_shapes: usize,
    /// Most tracks in a document.
    pub max_tracks: usize,
    /// Most keys in one track (or speed graph).
    pub max_keys_per_track: usize,
    /// Deepest parent chain: a top-level shape is at depth 0.
    pub max_depth: usize,
    /// Longest shape name, bytes.
    pub max_name_bytes: usize,
    /// Most IK chains.
    pub max_ik_chains: usize,
    /// Largest magnitude of any float in the file (coordinates, angles, speeds, times, ...).
    /// Whole numbers have their own caps: [`Limits::max_frames`], `fps` in
    /// [`FPS_RANGE`](crate::FPS_RANGE), `max_iterations` in `1..=10000`, ids any `u64`.
    pub max_abs: f32,
    /// Longest animation, frames: `frames` is in `1..=max_frames` and every key's frame in
    /// `0..=max_frames` (keys past `frames` are kept, not played). Ten million frames is
    /// 11.5 hours at 240 fps; the editor's Length field offers up to 100,000 and opens longer
    /// documents unchanged.
    pub max_frames: u32,
}

impl Limits {
    /// The caps [`parse`] uses.
    pub const DEFAULT: Limits = Limits {
        max_bytes: 128 << 20,
        max_ron_depth: 32,
        max_shapes: 100_000,
        max_tracks: 500_000,
        max_keys_per_track: 100_000,
        max_depth: 256,
        max_name_bytes: 1024,
        max_ik_chains: 10_000,
        max_abs: 1.0e9,
        max_frames: 10_000_000,
    };
}

impl Default for Limits {
    fn default() -> Self {
        Limits::DEFAULT
    }
}

/// Why a document could not be loaded.
#[derive(Debug, Error)]
pub enum SceneError {
    /// The file is larger than [`Limits::max_bytes`].
    #[error("the file is {size} bytes, more than the limit of {limit} bytes")]
    TooLarge {
        /// Size of the input in bytes (at least; reading stops past the limit).
        size: u64,
        /// The limit.
        limit: u64,
    },
    /// The file is not UTF-8 text.
    #[error(
        "the file is not UTF-8 text (invalid byte at offset {offset}){}",
        if *utf16 { "; it starts with a UTF-16 byte-order mark: save it as UTF-8" } else { "" }
    )]
    NotUtf8 {
        /// Byte offset of the first invalid byte.
        offset: usize,
        /// The file starts with a UTF-16 byte-order mark (it is UTF-16 text).
        utf16: bool,
    },
    /// The text is not RON of the document's shape: bad syntax, an unknown field (named, with
    /// the nearest known name), a missing field, a wrong type, a fraction or a negative in a
    /// whole-number field, nesting over [`Limits::max_ron_depth`], ...
    #[error("line {line}, column {column}: {message}")]
    Syntax {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the parser expected or found.
        message: String,
    },
    /// The file's format number is newer than this build's.
    #[error(
        "the file is format {found}, newer than format {supported} which this version of Inbetween \
         reads; open it with a newer Inbetween"
    )]
    TooNew {
        /// The file's `format`.
        found: u32,
        /// [`FORMAT`].
        supported: u32,
    },
    /// The document parsed but breaks the rules; every problem found is listed.
    #[error("{}", ProblemList(.0))]
    Invalid(Vec<Problem>),
    /// The path names something other than a regular file (a folder, a named pipe, a device,
    /// a socket): refused before reading, as reading it could block or never end.
    #[error(
        "{} is not a regular file ({kind}); only regular files can be opened",
        path.display()
    )]
    NotRegularFile {
        /// The path given.
        path: PathBuf,
        /// What it is instead: "a folder", "a named pipe (FIFO)", "a character device", ...
        kind: &'static str,
    },
    /// The file could not be read.
    #[error("reading the file: {0}")]
    Io(#[from] std::io::Error),
}

impl SceneError {
    /// One line per problem (a single line for everything but [`SceneError::Invalid`]).
    pub fn messages(&self) -> Vec<String> {
        match self {
            SceneError::Invalid(problems) => problems.iter().map(ToString::to_string).collect(),
            other => vec![other.to_string()],
        }
    }

    /// The problems of an [`SceneError::Invalid`] error (empty for the other kinds).
    pub fn problems(&self) -> &[Problem] {
        match self {
            SceneError::Invalid(problems) => problems,
            _ => &[],
        }
    }

    /// A `ron` error in `text`, in the document's words ([`crate::messages`]).
    pub(crate) fn from_ron(e: ron::error::SpannedError, text: &str) -> Self {
        SceneError::Syntax {
            line: e.span.start.line,
            column: e.span.start.col,
            message: messages::ron_message(&e, text),
        }
    }

    /// Brackets nested past the cap, the first at byte `offset` of `text`.
    fn too_deep(text: &str, offset: usize, limit: usize) -> Self {
        let (line, column) = messages::line_column(text, offset);
        SceneError::Syntax {
            line,
            column,
            message: format!("nesting deeper than {limit} brackets"),
        }
    }
}

struct ProblemList<'a>(&'a [Problem]);

impl fmt::Display for ProblemList<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            [] => write!(f, "invalid document"),
            [one] => write!(f, "{one}"),
            [first, rest @ ..] => write!(f, "{first} (and {} more problems)", rest.len()),
        }
    }
}

/// `ron`'s own recursion limit: a guard for the stack only, never met first. It counts about two
/// levels per bracket, and [`parse_unvalidated`] refuses deeper brackets before `ron` reads them.
pub(crate) fn ron_options(limits: &Limits) -> ron::Options {
    ron::Options::default().with_recursion_limit(
        limits
            .max_ron_depth
            .saturating_mul(4)
            .saturating_add(16)
            .min(1024),
    )
}

/// A UTF-8 byte-order mark, which some editors put at the start of a file.
const BOM: char = '\u{feff}';

/// Parses, migrates and validates a document with [`Limits::DEFAULT`].
///
/// Never panics: every bad input is a [`SceneError`].
pub fn parse(text: &str) -> Result<SceneFile, SceneError> {
    parse_with(text, &Limits::DEFAULT)
}

/// [`parse`] with other caps.
pub fn parse_with(text: &str, limits: &Limits) -> Result<SceneFile, SceneError> {
    let doc = parse_unvalidated(text, limits)?;
    doc.validate_with(limits).map_err(|mut problems| {
        messages::echo_as_written(text, &mut problems);
        for p in &mut problems {
            if p.clip.is_none() {
                p.at = crate::locate::locate(text, &p.place);
            }
        }
        SceneError::Invalid(problems)
    })?;
    Ok(doc)
}

/// Deserializes and migrates to [`FORMAT`] without validating: for tools that repair files.
/// The size and nesting caps still apply, and so do the types (an unknown field, a fraction in a
/// whole-number field).
///
/// A UTF-8 byte-order mark at the start is skipped (line 1's columns count from after it); a
/// save writes none.
pub fn parse_unvalidated(text: &str, limits: &Limits) -> Result<SceneFile, SceneError> {
    if text.len() > limits.max_bytes {
        return Err(SceneError::TooLarge {
            size: text.len() as u64,
            limit: limits.max_bytes as u64,
        });
    }
    let text = text.strip_prefix(BOM).unwrap_or(text);
    // The fast reader takes the plain RON this crate writes; anything else, and every error, is
    // read again by `ron` (which gives the line and column). It counts nesting as the cap does
    // (every bracket it opens), so what it accepts is within the cap.
    if let Ok(mut doc) = ron_reader::document(text, limits.max_ron_depth) {
        if current(&mut doc) {
            return Ok(doc);
        }
        if let Some(doc) = migrate::upgrade_read_as_current(doc) {
            return Ok(doc);
        }
    }
    if let Some(offset) = messages::too_deep(text, limits.max_ron_depth) {
        return Err(SceneError::too_deep(text, offset, limits.max_ron_depth));
    }
    let options = ron_options(limits);
    match options.from_str::<SceneFile>(text) {
        Ok(mut doc) => {
            if current(&mut doc) {
                return Ok(doc);
            }
            let found = doc.format;
            match migrate::upgrade_read_as_current(doc) {
                Some(doc) => Ok(doc),
                None => migrate::from_format(found, text, &options),
            }
        }
        Err(error) => match probe_format(text, &options) {
            Some(found) if !FORMATS_OF_THIS_SCHEMA.contains(&found) => {
                migrate::from_format(found, text, &options)
            }
            _ => Err(SceneError::from_ron(error, text)),
        },
    }
}

/// True for a document read in one of the current formats (2; 3 with image parts; 4 with
/// clips: one schema), which it numbers [`FORMAT`], as every document in memory is.
fn current(doc: &mut SceneFile) -> bool {
    let current = FORMATS_OF_THIS_SCHEMA.contains(&doc.format);
    if current {
        doc.format = FORMAT;
    }
    current
}

/// Only the `format` field; every other field is skipped unread.
#[derive(Deserialize)]
#[serde(rename = "SceneFile")]
struct FormatProbe {
    format: u32,
}

/// The file's format number, when the file is well-formed RON with a `format` field.
fn probe_format(text: &str, options: &ron::Options) -> Option<u32> {
    options
        .from_str::<FormatProbe>(text)
        .ok()
        .map(|probe| probe.format)
}

/// The pretty-printer settings of [`to_ron_string`]: two-space indentation, one field per line
/// down to a key or a transform, which stay on one line each; no struct names.
pub fn pretty_config() -> PrettyConfig {
    PrettyConfig::new()
        .depth_limit(4)
        .indentor("  ")
        .new_line("\n")
        .struct_names(false)
        .separate_tuple_members(false)
        .enumerate_arrays(false)
}

/// The document as `*.inb.ron` text. Deterministic: the same document always gives the same
/// bytes, and [`parse`] of the result gives the document back (floats are written in their
/// shortest round-trip form, so `0.1` is written `0.1`).
///
/// Written by [`crate::ron_writer`], which gives the same bytes as `ron`'s own pretty printer
/// ([`to_ron_string_with_ron`]) several times faster.
pub fn to_ron_string(doc: &SceneFile) -> String {
    match ron_writer::document(doc) {
        Ok(mut text) => {
            text.push('\n');
            text
        }
        Err(_) => to_ron_string_with_ron(doc),
    }
}

/// [`to_ron_string`] through `ron`'s serializer with [`pretty_config`]: the reference the fast
/// writer is tested against.
pub fn to_ron_string_with_ron(doc: &SceneFile) -> String {
    let doc = SceneFile {
        format: doc.written_format(),
        ..doc.clone()
    };
    let mut text = ron::Options::default()
        .without_recursion_limit()
        .to_string_pretty(&doc, pretty_config())
        .expect("serializing plain data to a String cannot fail");
    text.push('\n');
    text
}

/// Reads and parses a file, refusing files over [`Limits::max_bytes`] before reading them, and
/// anything but a regular file (a folder, a FIFO, a device) before opening it
/// ([`SceneError::NotRegularFile`]).
pub fn read_file(path: impl AsRef<Path>) -> Result<SceneFile, SceneError> {
    read_file_with(path.as_ref(), &Limits::DEFAULT)
}

/// [`read_file`] with other caps.
pub fn read_file_with(path: &Path, limits: &Limits) -> Result<SceneFile, SceneError> {
    let file = open_regular_file(path)?;
    let mut bytes = Vec::new();
    // Read at most one byte past the limit, whatever the metadata says (it can change under us).
    file.take(limits.max_bytes as u64 + 1)
        .read_to_end(&mut bytes)?;
    parse_bytes(&bytes, limits)
}

/// What a file type is, for [`SceneError::NotRegularFile`].
fn describe(file_type: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if file_type.is_fifo() {
            return "a named pipe (FIFO)";
        }
        if file_type.is_char_device() {
            return "a character device";
        }
        if file_type.is_block_device() {
            return "a block device";
        }
        if file_type.is_socket() {
            return "a socket";
        }
    }
    if file_type.is_dir() {
        "a folder"
    } else {
        "not a file"
    }
}

/// Opens `path` for reading when it is a regular file (symlinks followed), and refuses anything
/// else at once. The type is checked before opening (opening a FIFO waits for a writer), and the
/// opened file is checked again, in case the path changed in between; on unix it is opened
/// non-blocking, so even then the open returns at once (regular files ignore the flag).
fn open_regular_file(path: &Path) -> Result<std::fs::File, SceneError> {
    let refuse = |file_type: std::fs::FileType| SceneError::NotRegularFile {
        path: path.to_path_buf(),
        kind: describe(file_type),
    };
    let file_type = std::fs::metadata(path)?.file_type();
    if !file_type.is_file() {
        return Err(refuse(file_type));
    }
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options.open(path)?;
    let file_type = file.metadata()?.file_type();
    if !file_type.is_file() {
        return Err(refuse(file_type));
    }
    Ok(file)
}

/// Parses bytes (UTF-8 checked) with caps.
pub fn parse_bytes(bytes: &[u8], limits: &Limits) -> Result<SceneFile, SceneError> {
    if bytes.len() > limits.max_bytes {
        return Err(SceneError::TooLarge {
            size: bytes.len() as u64,
            limit: limits.max_bytes as u64,
        });
    }
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let utf16 = bytes.starts_with(&[0xFF, 0xFE]) || bytes.starts_with(&[0xFE, 0xFF]);
        SceneError::NotUtf8 {
            offset: e.valid_up_to(),
            utf16,
        }
    })?;
    parse_with(text, limits)
}

/// What `inbetween check FILE` prints for one file: one line per problem, each starting with
/// the path (`path:line:column: message` for syntax errors); empty when the file is good.
pub fn check_file(path: impl AsRef<Path>) -> Vec<String> {
    let path = path.as_ref();
    let shown = path.display();
    match read_file(path) {
        Ok(_) => Vec::new(),
        Err(SceneError::Syntax {
            line,
            column,
            message,
        }) => vec![format!("{shown}:{line}:{column}: {message}")],
        Err(SceneError::NotRegularFile { kind, .. }) => vec![format!(
            "{shown}: not a regular file ({kind}); only regular files can be opened"
        )],
        Err(SceneError::Invalid(problems)) => problems
            .iter()
            .map(|p| match p.at {
                Some((line, column)) => format!("{shown}:{line}:{column}: {p}"),
                None => format!("{shown}: {p}"),
            })
            .collect(),
        Err(error) => error
            .messages()
            .into_iter()
            .map(|m| format!("{shown}: {m}"))
            .collect(),
    }
}
