//! The runtime: the [`InbetweenScene`] asset, its [`InbetweenSceneLoader`] for `*.inb.ron`,
//! [`InbetweenSceneRoot`] (spawns a document under an entity, and re-spawns it when the file
//! changes), and [`InbetweenScenePlugin`].
//!
//! Hot reload: with Bevy's `file_watcher` feature (or `AssetServer::reload`), saving the file
//! re-runs the loader. A good file replaces the asset (`AssetEvent::Modified`) and every root
//! showing it is re-spawned. A broken file fails to load: Bevy sends
//! `AssetLoadFailedEvent<InbetweenScene>` and leaves the asset as it was, so the game keeps
//! showing the last good version; this plugin logs why the file was refused.

use bevy::app::{App, Plugin, PreUpdate};
use bevy::asset::io::Reader;
use bevy::asset::{
    Asset, AssetApp, AssetEvent, AssetId, AssetLoadFailedEvent, AssetLoader, Assets, Handle,
    LoadContext,
};
use bevy::camera::visibility::Visibility;
use bevy::ecs::prelude::*;
use bevy::image::Image;
use bevy::log::{error, info};
use bevy::prelude::ReflectDefault;
use bevy::reflect::{Reflect, TypePath};
use bevy::transform::components::Transform;
use inbetween_keyframes::KeyframeClock;
use inbetween_shapes::{PartTexture, PartTextures};

use crate::file::{Limits, SceneError, parse_bytes};
use crate::schema::SceneFile;
use crate::world::{RotationAngle, SceneInfo, SpawnedScene, spawn_scene_sharing};

/// A loaded `*.inb.ron` document (validated), and the images its image parts show, loaded as
/// its dependencies (so `LoadedWithDependencies` means the pixels are there too, and a changed
/// PNG hot-reloads in place), keyed by their path in the document.
#[derive(Asset, TypePath, Clone, Debug, PartialEq)]
pub struct InbetweenScene(
    pub SceneFile,
    #[dependency] pub bevy::platform::collections::HashMap<String, Handle<Image>>,
);

impl InbetweenScene {
    /// A document with no images loaded (an app that inserts documents into `Assets` itself;
    /// its image parts draw flat, in their fill).
    pub fn new(file: SceneFile) -> Self {
        InbetweenScene(file, Default::default())
    }
}

/// Loads `*.inb.ron` files: reads at most [`Limits::max_bytes`], then parses, migrates and
/// validates them ([`crate::parse`]). A bad file is a [`SceneError`], which Bevy reports as an
/// `AssetLoadFailedEvent`.
#[derive(TypePath, Clone, Copy, Debug, Default)]
pub struct InbetweenSceneLoader {
    /// The caps applied.
    pub limits: Limits,
}

impl AssetLoader for InbetweenSceneLoader {
    type Asset = InbetweenScene;
    type Settings = ();
    type Error = SceneError;

    async fn load(
        &self,
        reader: &mut dyn Reader,
        _settings: &(),
        load_context: &mut LoadContext<'_>,
    ) -> Result<InbetweenScene, SceneError> {
        let mut bytes = Vec::new();
        reader.read_to_end(&mut bytes).await?;
        let file = parse_bytes(&bytes, &self.limits)?;
        // An image outside the assets folder (an absolute path, or one that climbs out) is
        // refused here, by name, and its part draws flat.
        let mut images = bevy::platform::collections::HashMap::default();
        for s in &file.shapes {
            for image in &s.images {
                if images.contains_key(&image.path) {
                    continue;
                }
                let document = load_context.path().clone_owned();
                match document.resolve_embed_str(&image.path) {
                    Ok(path) if !path.is_unapproved() => {
                        images.insert(image.path.clone(), load_context.load::<Image>(path));
                    }
                    Ok(_) => error!(
                        "{document}: image {:?} of shape {} lies outside the assets folder; \
                         move it inside (next to the document) and import it again",
                        image.path, s.id
                    ),
                    Err(e) => error!("{document}: image {:?} of shape {}: {e}", image.path, s.id),
                }
            }
        }
        Ok(InbetweenScene(file, images))
    }

    fn extensions(&self) -> &[&str] {
        &["inb.ron"]
    }
}

/// Spawns the document of its handle under this entity once it is loaded, and again whenever
/// the asset changes (hot reload); the shapes become children of this entity. The root draws
/// them batched ([`inbetween_shapes::DrawBatched`], required: a character packed into one atlas
/// page is one draw call); remove `DrawBatched` to give every shape a mesh of its own.
#[derive(Component, Clone, Debug, Default, Reflect)]
#[reflect(Component, Default, Debug, Clone)]
#[require(Transform, Visibility, inbetween_shapes::DrawBatched)]
pub struct InbetweenSceneRoot(pub Handle<InbetweenScene>);

/// What is currently spawned under an [`InbetweenSceneRoot`] (added by the plugin).
#[derive(Component, Clone, Debug, Reflect)]
#[reflect(Component, Debug, Clone)]
pub struct SceneInstance {
    /// The asset it was spawned from.
    pub asset: AssetId<InbetweenScene>,
    /// The entities spawned.
    pub spawned: SpawnedScene,
}

/// System sets of [`InbetweenScenePlugin`].
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SceneSystems {
    /// Runs in `PreUpdate`: spawns and re-spawns scene roots whose document loaded or changed,
    /// and logs documents that failed to load.
    Spawn,
}

/// Settings of [`InbetweenScenePlugin`].
#[derive(Resource, Clone, Copy, Debug, PartialEq, Reflect)]
#[reflect(Resource, Default, Debug, PartialEq, Clone)]
pub struct SceneSettings {
    /// When a scene root is spawned, set the `KeyframeClock` (if the app has one) to the
    /// document's frame rate and its frames `0..frames` ([`KeyframeClock::set_document_timing`]), playing. Default true; turn it off when
    /// the game drives the clock itself (the clock is one resource for the whole app).
    pub drive_clock: bool,
}

impl Default for SceneSettings {
    fn default() -> Self {
        SceneSettings { drive_clock: true }
    }
}

/// Registers the [`InbetweenScene`] asset and its loader, and spawns [`InbetweenSceneRoot`]s.
/// Needs `AssetPlugin` (in `DefaultPlugins`).
#[derive(Default)]
pub struct InbetweenScenePlugin;

impl Plugin for InbetweenScenePlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<SceneSettings>()
            .register_type::<SceneSettings>()
            .register_type::<InbetweenSceneRoot>()
            .register_type::<SceneInstance>()
            .register_type::<SceneInfo>()
            .register_type::<RotationAngle>()
            .register_type::<crate::world::PartImages>()
            .register_type::<crate::world::StaticValues>()
            .init_asset::<InbetweenScene>()
            .register_asset_loader(InbetweenSceneLoader::default())
            .add_systems(
                PreUpdate,
                (log_failed_loads, spawn_scene_roots)
                    .chain()
                    .in_set(SceneSystems::Spawn),
            );
    }
}

/// Logs why a document was refused; the previous version (if any) stays.
fn log_failed_loads(mut failed: MessageReader<AssetLoadFailedEvent<InbetweenScene>>) {
    for event in failed.read() {
        error!(
            "{} was not loaded (the last good version, if any, stays): {}",
            event.path, event.error
        );
    }
}

/// Spawns roots that have no instance of their current asset yet, and re-spawns those whose
/// asset was modified.
fn spawn_scene_roots(
    mut commands: Commands,
    scenes: Res<Assets<InbetweenScene>>,
    mut events: MessageReader<AssetEvent<InbetweenScene>>,
    roots: Query<(Entity, &InbetweenSceneRoot, Option<&SceneInstance>)>,
    settings: Res<SceneSettings>,
    mut clock: Option<ResMut<KeyframeClock>>,
    mut libraries: Local<
        bevy::platform::collections::HashMap<
            AssetId<InbetweenScene>,
            std::sync::Arc<inbetween_keyframes::player::ClipLibrary>,
        >,
    >,
) {
    let mut modified: Vec<AssetId<InbetweenScene>> = Vec::new();
    for event in events.read() {
        if let AssetEvent::Modified { id } | AssetEvent::Removed { id } = event {
            modified.push(*id);
            // A changed document's clips are made again, once for all its characters.
            libraries.remove(id);
        }
    }
    for (root, handle, instance) in &roots {
        let id = handle.0.id();
        let stale = match instance {
            None => true,
            Some(instance) => instance.asset != id || modified.contains(&id),
        };
        if !stale {
            continue;
        }
        let Some(scene) = scenes.get(id) else {
            continue;
        };
        if let Some(instance) = instance {
            for e in instance.spawned.entities() {
                commands.entity(e).try_despawn();
            }
            info!("re-spawning scene under {root}");
        }
        let library = libraries
            .entry(id)
            .or_insert_with(|| std::sync::Arc::new(crate::clips::clip_library(&scene.0)))
            .clone();
        match spawn_scene_sharing(&mut commands, &scene.0, Some(root), Some(library)) {
            Ok(spawned) => {
                for s in scene.0.shapes.iter().filter(|s| !s.images.is_empty()) {
                    if let Some(&e) = spawned.shapes.get(&s.id) {
                        let textures = s.images.iter().map(|i| {
                            let image = scene.1.get(&i.path)?.clone();
                            Some(PartTexture::in_region(image, i.region))
                        });
                        commands.entity(e).insert(PartTextures(textures.collect()));
                    }
                }
                if let (true, Some(clock)) = (settings.drive_clock, clock.as_deref_mut()) {
                    let doc = &scene.0;
                    if let Err(e) = clock.set_document_timing(doc.fps, doc.frames) {
                        error!("keyframe clock not set for the scene under {root}: {e}");
                    }
                    clock.play();
                }
                commands
                    .entity(root)
                    .insert(SceneInstance { asset: id, spawned });
            }
            Err(e) => {
                // Unreachable for loaded assets (the loader validates), but an app may insert
                // an unvalidated document into `Assets` directly.
                error!("scene under {root} not spawned: {e}");
                commands.entity(root).insert(SceneInstance {
                    asset: id,
                    spawned: SpawnedScene::default(),
                });
            }
        }
    }
}
