//! The animated channels of a shape, named once for the file format and the keyframe tracks.

use serde::{Deserialize, Serialize};

/// The channel a track animates. The order of the variants is the canonical order of a shape's
/// tracks.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Channel {
    /// Position along a path.
    Translation,
    /// Rotation angle.
    Rotation,
    /// Scale.
    Scale,
    /// A quad's four vertices.
    Vertices,
    /// Fill colour.
    Fill,
}

impl Channel {
    /// Every channel, in the canonical order.
    pub const ALL: [Channel; 5] = [
        Channel::Translation,
        Channel::Rotation,
        Channel::Scale,
        Channel::Vertices,
        Channel::Fill,
    ];
}
