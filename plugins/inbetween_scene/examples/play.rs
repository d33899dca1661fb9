//! Plays a bundled Inbetween animation in a window.
//!
//! `cargo run -p inbetween_scene --example play [ASSET]`, where ASSET is a path under the
//! repository's `assets/` folder (default `examples/bouncing_ball.inb.ron`; also
//! `examples/two_link_arm.inb.ron`, and `examples/cutout/pip.inb.ron`, whose image parts load
//! as dependencies of the document). Edit and save the file while it runs, or one of its
//! images: the scene reloads (a broken save is logged and the last good version stays on
//! screen).
//!
//! Bevy reads assets relative to `CARGO_MANIFEST_DIR` when run through cargo, which is this
//! crate's folder; the example points its `AssetPlugin` at `../../assets`, the repository's
//! asset folder, where the editor's bundled documents live.

use bevy::prelude::*;
use inbetween_scene::prelude::*;

fn main() {
    let asset = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "examples/bouncing_ball.inb.ron".to_owned());
    App::new()
        .add_plugins((
            DefaultPlugins.set(AssetPlugin {
                file_path: "../../assets".to_owned(),
                ..default()
            }),
            InbetweenPlugins,
        ))
        .add_systems(
            Startup,
            move |mut commands: Commands, assets: Res<AssetServer>| {
                commands.spawn(Camera2d);
                commands.spawn(InbetweenSceneRoot(assets.load(asset.clone())));
            },
        )
        .run();
}
