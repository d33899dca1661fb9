//! The mix preview: the shown clip, then another with the cross-fade a game will show, played
//! on the canvas by the runtime's own [`ClipPlayer`] (put for the preview on an entity whose
//! [`Clips`] are the document's shapes), so the animator judges the mix length that the
//! document saves and a game uses by default. It ends after the second clip has played once,
//! or on Escape, and the shapes go back to the shown clip's pose.

use std::sync::Arc;

use bevy::prelude::*;
use inbetween_keyframes::KeyframeClock;
use inbetween_keyframes::player::{ClipPlayer, Clips};
use inbetween_shapes::ShapeId;

use crate::document::ShapeIndex;
use crate::document::spawn::shown_file;

/// The preview playing, if one is: its player's entity and the clip it ends on.
#[derive(Resource, Default, Debug, Clone, PartialEq)]
pub struct MixPreview {
    /// The entity with the player.
    pub player: Option<Entity>,
    /// The clip the preview mixes into.
    pub to: String,
    /// What the shapes showed before, of every channel the player writes, to put back.
    saved: Vec<(Entity, inbetween_keyframes::Channel, Vec<f32>)>,
    /// Where the preview is, for the clip bar: the clip playing and its frame, and whether it
    /// is cross-fading ("walk 14, mixing into idle").
    pub status: String,
}

/// Starts the preview: the shown clip from its frame 0, then `to` over `seconds`.
pub fn start(world: &mut World, to: &str, seconds: f32) {
    stop(world);
    let file = shown_file(world);
    if file.clip_named(to).is_none() {
        return;
    }
    let library = Arc::new(inbetween_scene::clips::clip_library(&file));
    let index = world.resource::<ShapeIndex>();
    let targets: Vec<Option<Entity>> = library
        .shapes
        .iter()
        .map(|id| index.get(ShapeId(*id)))
        .collect();
    // The player writes every channel some clip keys; what the shapes show of those now goes
    // back when the preview ends (a channel the shown clip does not key has no track to
    // resample it).
    let saved = library
        .setup
        .iter()
        .filter_map(|(slot, channel, _)| {
            let entity = (*targets.get(*slot)?)?;
            let entry = inbetween_keyframes::registry::entry(*channel)?;
            let numbers = (entry.current)(&world.get_entity(entity).ok()?)?;
            Some((entity, *channel, numbers))
        })
        .collect();
    let mut player = ClipPlayer::playing(file.clip.name.clone());
    player.layer(0).queue_crossfade(to, seconds);
    let entity = world
        .spawn((Name::new("Mix preview"), player, Clips { library, targets }))
        .id();
    world.resource_mut::<KeyframeClock>().pause();
    *world.resource_mut::<MixPreview>() = MixPreview {
        player: Some(entity),
        to: to.to_owned(),
        saved,
        status: String::new(),
    };
}

/// Ends the preview (if one plays) and shows the shown clip's pose again; `true` if one did.
pub fn stop(world: &mut World) -> bool {
    let Some(entity) = world.resource_mut::<MixPreview>().player.take() else {
        return false;
    };
    if let Ok(e) = world.get_entity_mut(entity) {
        e.despawn();
    }
    let saved = std::mem::take(&mut world.resource_mut::<MixPreview>().saved);
    for (shape, channel, numbers) in saved {
        if let (Some(entry), Ok(mut e)) = (
            inbetween_keyframes::registry::entry(channel),
            world.get_entity_mut(shape),
        ) {
            (entry.write)(&mut e, &numbers);
        }
    }
    world.resource_mut::<KeyframeClock>().request_resample();
    true
}

/// Ends the preview once the clip it mixes into has played through; until then keeps
/// [`MixPreview::status`] up to date.
pub fn end_finished_preview(world: &mut World) {
    let preview = world.resource::<MixPreview>().clone();
    let Some(entity) = preview.player else {
        return;
    };
    let done = match world.get::<ClipPlayer>(entity) {
        Some(p) => {
            let frames = world
                .get::<Clips>(entity)
                .and_then(|c| c.library.clips.iter().find(|c| c.name == preview.to))
                .map_or(1, |c| c.frames);
            p.current(0) == Some(preview.to.as_str())
                && !p.has_queued(0)
                && p.time(0).is_some_and(|t| t >= f64::from(frames))
        }
        None => true,
    };
    if done {
        stop(world);
        return;
    }
    // The frame the player shows (the document's clock is paused while it plays).
    let status = world
        .get::<ClipPlayer>(entity)
        .map_or_else(String::new, |p| {
            let clip = p.current(0).unwrap_or_default();
            let frame = p.frame(0).map_or(0, |f| f.max(0.0).floor() as u64);
            if p.is_mixing(0) {
                format!("{clip} {frame}, mixing in")
            } else {
                format!("{clip} {frame}")
            }
        });
    if world.resource::<MixPreview>().status != status {
        world.resource_mut::<MixPreview>().status = status;
    }
}
