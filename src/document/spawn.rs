//! The open document between the world and the file: collected into a file's records, and
//! spawned from them again (opening a document, showing another clip of it).

use bevy::prelude::*;
use inbetween_shapes::ShapeId;

use super::{DocumentClips, DocumentSettings, ShapeIndex};

/// The document as file data.
pub fn document_file(world: &mut World) -> inbetween_scene::SceneFile {
    let settings = world.resource::<DocumentSettings>().clone();
    let collect = inbetween_scene::CollectSettings {
        root: None,
        page_size: settings.page_size.to_array(),
        page_color: settings.page_color.to_srgba().to_f32_array(),
        fps: settings.fps,
        frames: settings.frames,
        onion: world
            .get_resource::<super::OnionSkins>()
            .map(|o| o.0)
            .unwrap_or_default(),
    };
    let mut file = inbetween_scene::collect_scene(world, &collect);
    if let Some(clips) = world.get_resource::<DocumentClips>() {
        clips.put_into(&mut file);
    }
    file
}

/// The document with the clip the timeline shows first ([`inbetween_scene::SceneFile::showing`]):
/// what the canvas shows, for whatever samples it (export, onion skins, motion paths, copy).
pub fn shown_file(world: &mut World) -> inbetween_scene::SceneFile {
    let file = document_file(world);
    let clips = world.resource::<DocumentClips>();
    let name = clips.clips.get(clips.current).map(|c| c.name.clone());
    name.and_then(|n| file.showing(&n)).unwrap_or(file)
}

/// Despawns the open document's shapes and chains and spawns `file`'s (its first clip's
/// tracks), with its page, timing and onion settings; history, selection and the clip list are
/// left as they are (an editor showing another clip of the same rig).
pub fn respawn_document(world: &mut World, file: &inbetween_scene::SceneFile) {
    let mut shapes =
        world.query_filtered::<Entity, Or<(With<ShapeId>, With<inbetween_ik::IkChain>)>>();
    let old: Vec<Entity> = shapes.iter(world).collect();
    for entity in old {
        if let Ok(e) = world.get_entity_mut(entity) {
            e.despawn();
        }
    }
    *world.resource_mut::<ShapeIndex>() = ShapeIndex::default();
    if let Err(e) = inbetween_scene::spawn_scene(world, file, None) {
        // Files are validated before they get here; this is a bug, not a bad file.
        error!("could not spawn the document: {e}");
    }
    let mut ids = world.query::<(Entity, &ShapeId)>();
    let spawned: Vec<(Entity, ShapeId)> = ids.iter(world).map(|(e, id)| (e, *id)).collect();
    world.resource_mut::<ShapeIndex>().rebuild(spawned);
    {
        let mut settings = world.resource_mut::<DocumentSettings>();
        settings.page_size = Vec2::from_array(file.page_size);
        settings.page_color = Color::Srgba(Srgba::from_f32_array(file.page_color));
        settings.fps = file.fps;
        settings.frames = file.frames;
    }
    if let Some(mut onion) = world.get_resource_mut::<super::OnionSkins>() {
        onion.0 = file.onion;
    }
}

/// The clip list with the open clip's length and tracks taken from the world (the list's own
/// copy of them goes stale while it is edited).
pub fn clip_state(world: &mut World) -> DocumentClips {
    let file = document_file(world);
    let mut state = DocumentClips::of(&file);
    let current = world.resource::<DocumentClips>().current;
    state.show(current);
    state
}

/// Makes `state` the document's clip list, showing its current clip: the shapes are spawned
/// again (the rig as the world has it) with that clip's tracks and length.
pub fn show_clips(world: &mut World, state: &DocumentClips) {
    let mut file = document_file(world);
    let Some(clip) = state.clips.get(state.current) else {
        return;
    };
    file.frames = clip.frames;
    file.tracks = clip.tracks.clone();
    world.insert_resource(state.clone());
    respawn_document(world, &file);
    if let Some(mut clock) = world.get_resource_mut::<inbetween_keyframes::KeyframeClock>() {
        // The clock follows the new length (`animation::sync_clock_to_document`); the playhead
        // stays where it was when the clip is long enough.
        let frame = clock.frame().min(clip.frames.saturating_sub(1));
        clock.seek_frame(frame);
        // Playback loops as the clip does in a game (the transport's Loop still toggles it).
        clock.set_loop_mode(if clip.looping {
            inbetween_keyframes::LoopMode::Loop
        } else {
            inbetween_keyframes::LoopMode::Once
        });
        clock.request_resample();
    }
}
