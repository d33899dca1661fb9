//! # inbetween_format
//!
//! Inbetween's document format, `*.inb.ron`, with no Bevy in it: what the editor writes, what a
//! game's loader ([`inbetween_scene`](https://docs.rs/inbetween_scene)) reads, and what a tool,
//! a fuzzer or a benchmark can build in seconds.
//!
//! * **The schema** ([`schema`]): serde types for `*.inb.ron`, versioned by [`FORMAT`]: page
//!   size, frame rate, shapes (id, name, parent, joint, transform, geometry, fill), keyframe
//!   tracks and IK chains. The files keep their own record types, not the runtime's components,
//!   so the format stays stable while the crates move.
//! * **Text** ([`file`](mod@file)): [`parse`] = deserialize + migrate older formats ([`migrate`]) +
//!   [`SceneFile::validate`]; [`to_ron_string`] writes the stable, diff-friendly form (shortest
//!   round-trip floats, one field per line); [`check_file`] is `inbetween check`. Every bad input is
//!   a typed [`SceneError`], never a panic: a [`SceneError::Syntax`] with a line and column, or a
//!   list of [`Problem`]s naming the shape, track, key (speed key, handle) or IK chain.
//! * **What is refused, and how** (every cap is in [`Limits`]; [`validate`] lists its rules):
//!   a file over 128 MiB, before it is read; not UTF-8 (a UTF-16 file is named as such); brackets
//!   nested deeper than 32 anywhere ("nesting deeper than 32 brackets" at that bracket); a field
//!   the schema does not have, anywhere ("unknown field `trakcs` in the document; did you mean
//!   `tracks`?"), so nothing a file holds is dropped on save; a missing field (except `tracks`,
//!   `ik`, `handles`, `parent`, `joint` and a revolute joint's `limits`, which default to empty or
//!   `None`); a fraction, a negative or a number too big for its type in a whole-number field
//!   (`fps = 23.976: must be a whole number from 1 to 240`); a newer format; then every rule of
//!   [`validate`]. Values are echoed as the file writes them. A UTF-8 byte-order mark at the
//!   start is skipped (saves write none). What a save keeps: every field and value; not comments
//!   or layout, and not a number's spelling (`1e-1` is saved `0.1`, `0x10` is saved `16`).
//! * **Speed** ([`ron_writer`], [`ron_reader`]): the text is exactly what `ron`'s pretty printer
//!   writes, but written by our own serializer ([`number_text`], two threads) and read
//!   by our own deserializer for the plain subset we write (two threads, verified split), with
//!   `ron` itself as the fallback for everything else and for every error (its place, in our
//!   words: the fast reader accepts only what `ron` accepts, with the same value). BENCHMARKS.md
//!   compares both paths with `ron`'s on large documents.
//!
//! ```
//! use inbetween_format::*;
//!
//! let text = r#"(
//!   format: 1, page_size: (640.0, 480.0), fps: 24, frames: 24,
//!   shapes: [(id: 1, name: "ball", parent: None, joint: None,
//!     transform: (translation: (0.0, 0.0), z: 1.0, rotation: 0.0, scale: (1.0, 1.0)),
//!     geometry: Ellipse(center: (0.0, 0.0), radii: (20.0, 20.0)), fill: (1.0, 0.5, 0.0, 1.0))],
//! )"#;
//! let doc = parse(text).unwrap();
//! assert_eq!(doc.shapes[0].name, "ball");
//! assert_eq!(parse(&to_ron_string(&doc)).unwrap(), doc);
//! ```

pub mod clips;
pub mod file;
mod locate;
mod messages;
pub mod migrate;
pub mod number_text;
mod parallel;
pub mod ron_reader;
pub mod ron_writer;
pub mod schema;
mod text_buf;
mod track_serde;
pub mod validate;
mod whole;

pub use file::{
    Limits, SceneError, check_file, parse, parse_bytes, parse_unvalidated, parse_with,
    pretty_config, read_file, read_file_with, to_ron_string, to_ron_string_with_ron,
};
pub use schema::*;
pub use validate::{MAX_IK_ITERATIONS, Number, Place, Problem, ProblemKind, TrackPart};
