//! The migration chain: each older format is parsed with its own types and upgraded one step at
//! a time until it is [`FORMAT`].
//!
//! To change the format: freeze the current types into a `vN` module here (a copy of the schema
//! types as they were), bump [`FORMAT`], add a `VN` arm to `Versioned` with an `upgrade` from
//! `vN` to `vN+1`, and add a test that a file of the old format loads.
//!
//! Format 0 is the pre-release draft layout (separate `width`/`height`, rotation in degrees,
//! no joints, tracks or IK). No released build wrote it; it is kept as the worked example of a
//! step, and its test pins the mechanism.

use crate::file::SceneError;
use crate::schema::{FORMAT, SceneFile};

/// A document at some format, on its way to [`FORMAT`].
enum Versioned {
    V0(v0::SceneFile),
    V1(SceneFile),
}

/// Parses `text` as format `found` and migrates it to [`FORMAT`]; refuses newer formats.
pub(crate) fn from_format(
    found: u32,
    text: &str,
    options: &ron::Options,
) -> Result<SceneFile, SceneError> {
    let mut doc = match found {
        0 => Versioned::V0(
            options
                .from_str(text)
                .map_err(|e| SceneError::from_ron(e, text))?,
        ),
        FORMAT => Versioned::V1(
            options
                .from_str(text)
                .map_err(|e| SceneError::from_ron(e, text))?,
        ),
        _ => {
            return Err(SceneError::TooNew {
                found,
                supported: FORMAT,
            });
        }
    };
    loop {
        doc = match doc {
            Versioned::V0(d) => Versioned::V1(d.upgrade()),
            Versioned::V1(d) => return Ok(d),
        };
    }
}

/// Format 0, the draft layout.
pub mod v0 {
    use serde::{Deserialize, Serialize};

    use crate::schema::{self, Geometry, OnionRecord, TransformRecord};

    /// A format-0 document.
    #[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
    #[serde(rename = "SceneFile", deny_unknown_fields)]
    pub struct SceneFile {
        /// Always 0.
        pub format: u32,
        /// Page width.
        pub width: f32,
        /// Page height.
        pub height: f32,
        /// Frames per second.
        pub fps: f32,
        /// Length in frames.
        pub frames: u32,
        /// The shapes.
        pub shapes: Vec<ShapeRecord>,
    }

    /// A format-0 shape.
    #[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
    #[serde(deny_unknown_fields)]
    pub struct ShapeRecord {
        /// Id.
        pub id: u64,
        /// Name.
        pub name: String,
        /// Parent id.
        pub parent: Option<u64>,
        /// Translation.
        pub position: [f32; 2],
        /// Stacking.
        pub depth: f32,
        /// Rotation in degrees.
        pub angle_degrees: f32,
        /// Scale.
        pub scale: [f32; 2],
        /// Geometry (unchanged in format 1).
        pub geometry: Geometry,
        /// sRGBA.
        pub color: [f32; 4],
    }

    impl SceneFile {
        /// The same document in format 1.
        pub fn upgrade(self) -> schema::SceneFile {
            schema::SceneFile {
                format: 1,
                page_size: [self.width, self.height],
                // Format 0 allowed fractional rates; the clock takes whole ones.
                fps: self.fps.round().clamp(0.0, u32::MAX as f32) as u32,
                frames: self.frames,
                shapes: self
                    .shapes
                    .into_iter()
                    .map(|s| schema::ShapeRecord {
                        id: s.id,
                        name: s.name,
                        parent: s.parent,
                        joint: None,
                        transform: TransformRecord {
                            translation: s.position,
                            z: s.depth,
                            rotation: s.angle_degrees.to_radians(),
                            scale: s.scale,
                        },
                        geometry: s.geometry,
                        fill: s.color,
                    })
                    .collect(),
                tracks: Vec::new(),
                ik: Vec::new(),
                onion: OnionRecord::default(),
            }
        }
    }
}
