//! Inbetween's shapes: quads with four editable vertices and ellipses, as Bevy components, and
//! image parts: quads that show a texture ([`PartTexture`]).
//!
//! A shape is an entity with a [`Shape`] (its geometry in local space, kept apart from its position),
//! a [`Fill`] colour and a `Transform`. [`ShapesPlugin`] builds the entity's `Mesh2d` and
//! [`ShapeMaterial`] whenever the shape or its fill changes; nothing else touches those meshes, so
//! the editor, keyframe playback and a game all animate shapes by writing these two components.
//! Shapes draw back to front by world z, and at equal z by [`ShapeId`] ([`order`]).
//! A root marked [`DrawBatched`] draws the shapes under it as one mesh a run of parts that share
//! a texture instead ([`batched`]: a character packed into one atlas page is one draw call).
//!
//! ```no_run
//! use bevy::prelude::*;
//! use inbetween_shapes::prelude::*;
//!
//! fn setup(mut commands: Commands) {
//!     commands.spawn(Camera2d);
//!     commands.spawn((
//!         Shape::rectangle(Vec2::new(120.0, 80.0)),
//!         Fill(Color::srgb(0.9, 0.3, 0.2)),
//!         Transform::from_xyz(0.0, 0.0, 1.0),
//!     ));
//! }
//!
//! App::new()
//!     .add_plugins((DefaultPlugins, ShapesPlugin))
//!     .add_systems(Startup, setup)
//!     .run();
//! ```

pub mod batch;
pub mod batched;
pub mod depth;
pub mod geometry;
pub mod mesh;
pub mod order;
mod plugin;

pub use batched::{BatchMaterial, BatchMesh, Batches, DrawBatched, InBatch};
pub use depth::DepthSpan;
pub use geometry::Shape;
pub use plugin::{
    Fill, Opacity, PartTexture, PartTextures, ShapeId, ShapeMaterial, ShapesPlugin, ShapesSystems,
    ShownImage, fill_material,
};

/// `use inbetween_shapes::prelude::*;` brings the components and the plugin.
pub mod prelude {
    #[doc(hidden)]
    pub use crate::{
        DrawBatched, Fill, Opacity, PartTexture, PartTextures, Shape, ShapeId, ShapesPlugin,
        ShapesSystems, ShownImage,
    };
}
