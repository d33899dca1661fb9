//! # inbetween_scene
//!
//! Inbetween's document format and the runtime that plays documents in a game.
//!
//! * **The format** ([`inbetween_format`], re-exported here whole): the schema of `*.inb.ron`,
//!   [`parse`] (deserialize, migrate, validate) and [`to_ron_string`]. It needs no Bevy, so tools
//!   and fuzzers depend on it alone.
//! * **World** ([`world`]): [`spawn_scene`] makes entities (`ShapeId`, `Name`, `Shape`, `Fill`,
//!   `Transform`, `ChildOf`, `Joint`, `IkChain`, the keyframe track components); [`collect_scene`] reads them
//!   back, so `collect(spawn(doc)) == doc` for canonical documents.
//! * **Runtime** ([`plugin`]): the [`InbetweenScene`] asset and loader, [`InbetweenSceneRoot`]
//!   with hot reload, [`InbetweenScenePlugin`], and [`InbetweenPlugins`] for games.
//!
//! ```
//! use inbetween_scene::prelude::*;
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
//!
//! A game:
//!
//! ```no_run
//! use bevy::prelude::*;
//! use inbetween_scene::prelude::*;
//!
//! App::new()
//!     .add_plugins((DefaultPlugins, InbetweenPlugins))
//!     .add_systems(Startup, |mut commands: Commands, assets: Res<AssetServer>| {
//!         commands.spawn(Camera2d);
//!         commands.spawn(InbetweenSceneRoot(assets.load("examples/bouncing_ball.inb.ron")));
//!     })
//!     .run();
//! ```

pub mod clips;
pub mod plugin;
pub mod world;

pub use inbetween_format::{self as format, file, migrate, schema, validate};

use bevy::app::{PluginGroup, PluginGroupBuilder};

pub use inbetween_format::file::{
    Limits, SceneError, check_file, parse, parse_bytes, parse_unvalidated, parse_with,
    pretty_config, read_file, read_file_with, to_ron_string,
};
pub use inbetween_format::schema::*;
pub use inbetween_format::validate::{Place, Problem, ProblemKind, TrackPart};
pub use plugin::{
    InbetweenScene, InbetweenSceneLoader, InbetweenScenePlugin, InbetweenSceneRoot, SceneInstance,
    SceneSystems,
};
pub use world::{
    CollectSettings, PartImage, PartImages, RotationAngle, SceneInfo, SpawnedScene, StaticValues,
    collect_scene, ik_chain_of, ik_record_of, shape_components, shape_record_of, spawn_scene,
    spawn_scene_commands, spawn_scene_sharing,
};

/// `use inbetween_scene::prelude::*;` brings the document types, the functions and the plugins.
pub mod prelude {
    #[doc(hidden)]
    pub use crate::{
        CollectSettings, FORMAT, InbetweenPlugins, InbetweenScene, InbetweenScenePlugin,
        InbetweenSceneRoot, SceneError, SceneFile, ShapeRecord, check_file, collect_scene, parse,
        spawn_scene, spawn_scene_commands, to_ron_string,
    };
    #[doc(hidden)]
    pub use inbetween_keyframes::player::{ClipEvent, ClipPlayer};
    #[doc(hidden)]
    pub use inbetween_shapes::DrawBatched;
}

/// Everything a game needs to play Inbetween documents: `inbetween_shapes::ShapesPlugin`
/// (meshes; needs Bevy's 2D renderer), `inbetween_keyframes::KeyframePlugin` (the clock and
/// track sampling), `inbetween_ik::IkPlugin` and [`InbetweenScenePlugin`].
pub struct InbetweenPlugins;

impl PluginGroup for InbetweenPlugins {
    fn build(self) -> PluginGroupBuilder {
        PluginGroupBuilder::start::<Self>()
            .add(inbetween_shapes::ShapesPlugin)
            .add(inbetween_keyframes::KeyframePlugin)
            .add(inbetween_ik::IkPlugin)
            .add(InbetweenScenePlugin)
    }
}

// A document's frame rate must be one the clock can play.
const _: () = assert!(
    *FPS_RANGE.start() == *inbetween_keyframes::FPS_RANGE.start()
        && *FPS_RANGE.end() == *inbetween_keyframes::FPS_RANGE.end()
);
