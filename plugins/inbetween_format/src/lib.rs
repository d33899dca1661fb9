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
//! * **Text** ([`file`](mod@file)): [`parse`] = deserialize (with RON's nesting limit and a size cap) +
//!   migrate older formats ([`migrate`]) + [`SceneFile::validate`]; [`to_ron_string`] writes the
//!   stable, diff-friendly form (shortest round-trip floats, one field per line); [`check_file`]
//!   is `inbetween check`. Every bad input is a typed [`SceneError`] with a line and column or a
//!   list of [`Problem`]s naming the shape, track and key, never a panic.
//! * **Speed** ([`ron_writer`], [`ron_reader`]): the text is exactly what `ron`'s pretty printer
//!   writes, but written by our own serializer ([`number_text`], two threads) and read
//!   by our own deserializer for the plain subset we write (two threads, verified split), with
//!   `ron` itself as the fallback for everything else and for every error message. A document of
//!   10,000 shapes and 2.5 million keys (119 MB) loads about 13x and saves about 6x faster than
//!   through `ron` (BENCHMARKS.md).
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

pub mod file;
mod messages;
pub mod migrate;
pub mod number_text;
mod parallel;
pub mod ron_reader;
pub mod ron_writer;
pub mod schema;
mod text_buf;
pub mod validate;
mod whole;

pub use file::{
    Limits, SceneError, check_file, parse, parse_bytes, parse_unvalidated, parse_with,
    pretty_config, read_file, read_file_with, to_ron_string, to_ron_string_with_ron,
};
pub use schema::*;
pub use validate::{MAX_IK_ITERATIONS, Number, Place, Problem, ProblemKind, TrackPart};
