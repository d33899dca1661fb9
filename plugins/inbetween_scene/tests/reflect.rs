//! Every public component and resource of the plugin crates is registered by its plugin with
//! `ReflectComponent` / `ReflectResource`, so scenes and inspectors see them.
//!
//! Each app starts from an empty `AppTypeRegistry`: with Bevy's `reflect_auto_register` feature
//! (on in `default_app`, which these tests build with) every derived type would be registered
//! anyway, and a plugin that forgot `register_type` would pass unnoticed. A game built without
//! that feature only has what the plugins register.

use std::any::TypeId;

use bevy::asset::AssetPlugin;
use bevy::ecs::reflect::{AppTypeRegistry, ReflectComponent, ReflectResource};
use bevy::prelude::*;
use bevy::reflect::{ReflectDeserialize, ReflectSerialize, TypePath};

/// An app with `plugin` added to an empty type registry.
fn registry_after(plugin: impl Plugin) -> AppTypeRegistry {
    let mut app = App::new();
    app.add_plugins((MinimalPlugins, AssetPlugin::default()));
    app.insert_resource(AppTypeRegistry::default());
    app.add_plugins(plugin);
    app.world().resource::<AppTypeRegistry>().clone()
}

fn assert_component<T: Component + TypePath + 'static>(registry: &AppTypeRegistry) {
    let registry = registry.read();
    let Some(registration) = registry.get(TypeId::of::<T>()) else {
        panic!("{} is not registered", T::type_path());
    };
    assert!(
        registration.data::<ReflectComponent>().is_some(),
        "{} has no ReflectComponent",
        T::type_path()
    );
}

fn assert_resource<T: Resource + TypePath + 'static>(registry: &AppTypeRegistry) {
    let registry = registry.read();
    let Some(registration) = registry.get(TypeId::of::<T>()) else {
        panic!("{} is not registered", T::type_path());
    };
    assert!(
        registration.data::<ReflectResource>().is_some(),
        "{} has no ReflectResource",
        T::type_path()
    );
}

/// Opaque types reach scene files through serde only.
fn assert_serde<T: TypePath + 'static>(registry: &AppTypeRegistry) {
    let registry = registry.read();
    let Some(registration) = registry.get(TypeId::of::<T>()) else {
        panic!("{} is not registered", T::type_path());
    };
    assert!(
        registration.data::<ReflectSerialize>().is_some()
            && registration.data::<ReflectDeserialize>().is_some(),
        "{} has no ReflectSerialize/ReflectDeserialize",
        T::type_path()
    );
}

#[test]
fn shapes_plugin_registers_its_components() {
    use inbetween_shapes::{Fill, Shape, ShapeId, ShapesPlugin};
    let registry = registry_after(ShapesPlugin);
    assert_component::<Shape>(&registry);
    assert_component::<Fill>(&registry);
    assert_component::<ShapeId>(&registry);
}

#[test]
fn keyframe_plugin_registers_its_tracks_clock_and_settings() {
    use inbetween_keyframes::{
        FillTrack, KeyframeClock, KeyframePlugin, KeyframeSettings, RotationTrack, ScaleTrack,
        TranslationTrack, VerticesTrack,
    };
    let registry = registry_after(KeyframePlugin);
    assert_component::<TranslationTrack>(&registry);
    assert_component::<RotationTrack>(&registry);
    assert_component::<ScaleTrack>(&registry);
    assert_component::<VerticesTrack>(&registry);
    assert_component::<FillTrack>(&registry);
    assert_resource::<KeyframeClock>(&registry);
    assert_resource::<KeyframeSettings>(&registry);
    assert_serde::<TranslationTrack>(&registry);
    assert_serde::<RotationTrack>(&registry);
    assert_serde::<ScaleTrack>(&registry);
    assert_serde::<VerticesTrack>(&registry);
    assert_serde::<FillTrack>(&registry);
    assert_serde::<KeyframeClock>(&registry);
}

#[test]
fn ik_plugin_registers_its_components_and_settings() {
    use inbetween_ik::{IkChain, IkPlugin, IkRestPose, IkSettings, IkStatus, Joint};
    let registry = registry_after(IkPlugin);
    assert_component::<Joint>(&registry);
    assert_component::<IkChain>(&registry);
    assert_component::<IkStatus>(&registry);
    assert_component::<IkRestPose>(&registry);
    assert_resource::<IkSettings>(&registry);
}

#[test]
fn scene_plugin_registers_its_components_and_settings() {
    use inbetween_scene::{
        InbetweenScenePlugin, InbetweenSceneRoot, RotationAngle, SceneInfo, SceneInstance,
        plugin::SceneSettings,
    };
    let registry = registry_after(InbetweenScenePlugin);
    assert_component::<InbetweenSceneRoot>(&registry);
    assert_component::<SceneInstance>(&registry);
    assert_component::<SceneInfo>(&registry);
    assert_component::<RotationAngle>(&registry);
    assert_resource::<SceneSettings>(&registry);
}

/// A chain names entities: a scene spawned into another world must point them at the new
/// entities (`#[entities]` on its fields makes `Component::map_entities` do so).
#[test]
fn ik_chain_maps_its_entities() {
    use bevy::ecs::entity::EntityHashMap;
    use inbetween_ik::IkChain;
    let mut world = World::new();
    let [root, effector, target, new_root, new_effector, new_target] =
        std::array::from_fn(|_| world.spawn_empty().id());
    let mut map = EntityHashMap::default();
    map.insert(root, new_root);
    map.insert(effector, new_effector);
    map.insert(target, new_target);
    let mut chain = IkChain::new(root, effector, target);
    <IkChain as Component>::map_entities(&mut chain, &mut map);
    assert_eq!(
        (chain.root, chain.effector, chain.target),
        (new_root, new_effector, new_target)
    );
}
