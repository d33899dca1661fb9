//! Onion skins: tinted ghosts of the frames (or keys) around the current one, drawn under it.
//!
//! The settings are the document's ([`OnionSkins`], the file's [`OnionRecord`]), changed by the
//! undoable `EditorCommand::SetOnion`. The ghosts are computed the way a game computes a frame:
//! the document is spawned in a separate app with the keyframe and IK plugins
//! ([`DocumentFrames`], what export uses), seeked to each ghost's frame and sampled, so a ghost
//! shows exactly what that frame looks like. That app and the sampled frames are kept
//! ([`OnionCache`]) until the document changes; the ghost entities are rebuilt only when the
//! document, the current frame, the settings or (for "selection only") the selection change.
//!
//! A ghost is a plain mesh entity ([`Ghost`]) with a blended tinted material, placed in z between
//! the page and the lowest shape, so it draws under every shape of the current frame. It has no
//! `ShapeId` or `Shape`: it is not part of the document, never selected, saved or exported, and
//! New and Open remove it ([`forget`]).

use std::collections::HashMap;

use bevy::prelude::*;
use bevy::sprite_render::{AlphaMode2d, ColorMaterial, MeshMaterial2d};
use inbetween_keyframes::KeyframeClock;
use inbetween_shapes::{DepthSpan, Shape, ShapeId};

use crate::document::DocumentSettings;
use crate::export::frames::{DocumentFrames, SampledShape};
use crate::history::History;
use crate::selection::Selection;

/// The onion-skin settings as the file stores them.
pub use inbetween_scene::schema::{MAX_ONION_GHOSTS, OnionRecord};

pub use crate::document::OnionSkins;

/// Which side of the current frame a ghost is on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    /// Before the current frame.
    Before,
    /// After it.
    After,
}

/// One ghost of one shape, planned: its frame, its side and rank (1 is the nearest), its opacity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GhostFrame {
    /// The frame it shows.
    pub frame: u32,
    /// Before or after.
    pub side: Side,
    /// 1 for the nearest ghost on its side, 2 for the next, ...
    pub rank: u32,
    /// Opacity: the tint's alpha for rank 1, falling linearly to `alpha / count` for the last.
    pub alpha: f32,
}

/// The opacity of the ghost of `rank` among `count` on its side with a tint of alpha `alpha`:
/// `alpha * (count + 1 - rank) / count`, so the nearest has the tint's alpha and the farthest
/// `alpha / count`.
pub fn falloff(alpha: f32, rank: u32, count: u32) -> f32 {
    let count = count.max(1);
    let alpha = if alpha.is_finite() {
        alpha.clamp(0.0, 1.0)
    } else {
        0.0
    };
    alpha * (count + 1).saturating_sub(rank) as f32 / count as f32
}

fn side_tint(settings: &OnionRecord, side: Side) -> [f32; 4] {
    match side {
        Side::Before => settings.before_tint,
        Side::After => settings.after_tint,
    }
}

fn ghost(settings: &OnionRecord, frame: u32, side: Side, rank: u32, count: u32) -> GhostFrame {
    GhostFrame {
        frame,
        side,
        rank,
        alpha: falloff(side_tint(settings, side)[3], rank, count),
    }
}

/// The ghosts at frame offsets: `current - k * step` for `k` in `1..=before` and `current + k *
/// step` for `k` in `1..=after`, inside `0..=last`. Counts past [`MAX_ONION_GHOSTS`] are capped
/// and a step of 0 counts as 1.
pub fn frame_ghosts(settings: &OnionRecord, current: u32, last: u32) -> Vec<GhostFrame> {
    let step = settings.step.max(1);
    let before = settings.before.min(MAX_ONION_GHOSTS);
    let after = settings.after.min(MAX_ONION_GHOSTS);
    let mut out = Vec::new();
    for k in 1..=before {
        if let Some(frame) = k.checked_mul(step).and_then(|d| current.checked_sub(d)) {
            out.push(ghost(settings, frame, Side::Before, k, before));
        }
    }
    for k in 1..=after {
        match k.checked_mul(step).and_then(|d| current.checked_add(d)) {
            Some(frame) if frame <= last => {
                out.push(ghost(settings, frame, Side::After, k, after));
            }
            _ => {}
        }
    }
    out
}

/// The ghosts at keys: the `before` nearest of `keys` below `current` and the `after` nearest
/// above it (`keys` in any order, duplicates allowed).
pub fn key_ghosts(settings: &OnionRecord, current: u32, keys: &[u32]) -> Vec<GhostFrame> {
    let mut keys = keys.to_vec();
    keys.sort_unstable();
    keys.dedup();
    let before = settings.before.min(MAX_ONION_GHOSTS);
    let after = settings.after.min(MAX_ONION_GHOSTS);
    let below: Vec<u32> = keys
        .iter()
        .rev()
        .filter(|&&f| f < current)
        .copied()
        .collect();
    let above: Vec<u32> = keys.iter().filter(|&&f| f > current).copied().collect();
    let mut out = Vec::new();
    let n = (before as usize).min(below.len()) as u32;
    for (k, frame) in below.into_iter().take(n as usize).enumerate() {
        out.push(ghost(settings, frame, Side::Before, k as u32 + 1, n));
    }
    let n = (after as usize).min(above.len()) as u32;
    for (k, frame) in above.into_iter().take(n as usize).enumerate() {
        out.push(ghost(settings, frame, Side::After, k as u32 + 1, n));
    }
    out
}

/// The key frames that count for a shape in keys-only mode: its own tracks' and its ancestors'
/// (a child moved by its parent has ghosts where the parent is keyed).
pub fn key_frames_by_shape(file: &inbetween_scene::SceneFile) -> HashMap<u64, Vec<u32>> {
    let mut own: HashMap<u64, Vec<u32>> = HashMap::new();
    for track in &file.tracks {
        own.entry(track.shape())
            .or_default()
            .extend(track_frames(track));
    }
    let parents: HashMap<u64, Option<u64>> = file.shapes.iter().map(|s| (s.id, s.parent)).collect();
    let mut out = HashMap::new();
    for s in &file.shapes {
        let mut frames = Vec::new();
        let mut at = Some(s.id);
        // Bounded: a valid document's parent chains are acyclic and at most 256 deep.
        for _ in 0..=crate::document::MAX_DEPTH {
            let Some(id) = at else { break };
            frames.extend(own.get(&id).into_iter().flatten());
            at = parents.get(&id).copied().flatten();
        }
        frames.sort_unstable();
        frames.dedup();
        out.insert(s.id, frames);
    }
    out
}

fn track_frames(track: &inbetween_scene::schema::TrackRecord) -> Vec<u32> {
    use inbetween_scene::schema::TrackRecord as T;
    match track {
        T::Translation { keys, .. } => keys.iter().map(|k| k.frame).collect(),
        T::Keyed(k) => k.keys.numbered().iter().map(|k| k.0).collect(),
    }
}

/// A ghost entity: one shape at one other frame.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Ghost {
    /// The shape it is a ghost of.
    pub shape: ShapeId,
    /// The frame it shows.
    pub frame: u32,
    /// Before or after the current frame.
    pub side: Side,
}

/// What the ghosts on the canvas were made from; they are rebuilt when it changes.
#[derive(Clone, Debug, PartialEq)]
struct Shown {
    document: (u64, (Option<u64>, usize)),
    frame: u32,
    settings: OnionRecord,
    selection: Vec<ShapeId>,
}

/// The document spawned for sampling, the frames sampled so far, and what the ghosts show.
#[derive(Resource, Default)]
pub struct OnionCache {
    /// Bumped by [`forget`] (New, Open): the history state alone repeats across documents.
    generation: u64,
    /// The document the sampler holds: (generation, history state).
    document: Option<(u64, (Option<u64>, usize))>,
    frames: HashMap<u32, Vec<SampledShape>>,
    key_frames: HashMap<u64, Vec<u32>>,
    shown: Option<Shown>,
    /// How many times the ghosts were rebuilt (for tests: not every frame).
    pub rebuilds: u64,
    /// How many times the document was spawned for sampling.
    pub documents: u64,
}

/// The document spawned for sampling (an app of its own, which stays on the main thread).
struct OnionSampler(DocumentFrames);

/// Most sampled frames kept; beyond it the cache starts again (a long playback).
const MAX_CACHED_FRAMES: usize = 512;

/// Removes the ghosts and forgets the sampled document (New, Open, recovery).
pub fn forget(world: &mut World) {
    despawn_ghosts(world);
    world.remove_non_send::<OnionSampler>();
    if let Some(mut cache) = world.get_resource_mut::<OnionCache>() {
        let generation = cache.generation.wrapping_add(1);
        let (rebuilds, documents) = (cache.rebuilds, cache.documents);
        *cache = OnionCache {
            generation,
            rebuilds,
            documents,
            ..default()
        };
    }
}

fn despawn_ghosts(world: &mut World) {
    let mut q = world.query_filtered::<Entity, With<Ghost>>();
    let ghosts: Vec<Entity> = q.iter(world).collect();
    for e in ghosts {
        world.despawn(e);
    }
}

/// Keeps the ghosts on the canvas in step with the settings, the document and the current frame.
/// Runs in `PostUpdate` after the clock advanced and before transforms propagate.
pub fn update_onion_skins(world: &mut World) {
    let settings = world.resource::<OnionSkins>().0;
    if !settings.enabled {
        let has = world.resource::<OnionCache>().shown.is_some();
        if has {
            despawn_ghosts(world);
            let mut cache = world.resource_mut::<OnionCache>();
            cache.shown = None;
            // Off: the sampling app is not kept alive for nothing.
            cache.document = None;
            cache.frames.clear();
            world.remove_non_send::<OnionSampler>();
        }
        return;
    }
    let Some(frame) = world.get_resource::<KeyframeClock>().map(|c| c.frame()) else {
        return;
    };
    let generation = world.resource::<OnionCache>().generation;
    let document = (generation, world.resource::<History>().state());
    let selection = if settings.selection_only {
        world.resource::<Selection>().0.clone()
    } else {
        Vec::new()
    };
    let shown = Shown {
        document,
        frame,
        settings,
        selection,
    };
    if world.resource::<OnionCache>().shown.as_ref() == Some(&shown) {
        return;
    }
    if world.resource::<OnionCache>().document != Some(document) {
        let file = crate::document::spawn::shown_file(world);
        match DocumentFrames::new(&file, Color::WHITE, false) {
            Ok(s) => world.insert_non_send(OnionSampler(s)),
            Err(e) => {
                warn!("onion skins: {e}");
                world.remove_non_send::<OnionSampler>();
            }
        }
        let mut cache = world.resource_mut::<OnionCache>();
        cache.key_frames = key_frames_by_shape(&file);
        cache.frames.clear();
        cache.document = Some(document);
        cache.documents += 1;
    }
    let last = world
        .resource::<DocumentSettings>()
        .frames
        .saturating_sub(1);
    let ghosts = plan(world, &shown, last);
    despawn_ghosts(world);
    spawn_ghosts(world, &settings, &ghosts);
    let mut cache = world.resource_mut::<OnionCache>();
    cache.shown = Some(shown);
    cache.rebuilds += 1;
}

/// Every (shape, ghost frame) to draw, sampling the frames not cached yet.
fn plan(world: &mut World, shown: &Shown, last: u32) -> Vec<(SampledShape, GhostFrame)> {
    let Some(mut sampler) = world.remove_non_send::<OnionSampler>() else {
        return Vec::new();
    };
    let mut cache = world.resource_mut::<OnionCache>();
    let settings = &shown.settings;
    let wanted = |id: u64| !settings.selection_only || shown.selection.contains(&ShapeId(id));
    // (shape filter, ghost) pairs: every shape shares the frame ghosts; keys are per shape.
    let mut pairs: Vec<(Option<u64>, GhostFrame)> = Vec::new();
    if settings.keys_only {
        let mut ids: Vec<u64> = cache.key_frames.keys().copied().collect();
        ids.sort_unstable();
        for id in ids.into_iter().filter(|id| wanted(*id)) {
            let keys = cache.key_frames.get(&id).cloned().unwrap_or_default();
            pairs.extend(
                key_ghosts(settings, shown.frame, &keys)
                    .into_iter()
                    .filter(|g| g.frame <= last)
                    .map(|g| (Some(id), g)),
            );
        }
    } else {
        pairs.extend(
            frame_ghosts(settings, shown.frame, last)
                .into_iter()
                .map(|g| (None, g)),
        );
    }
    if cache.frames.len() > MAX_CACHED_FRAMES {
        cache.frames.clear();
    }
    let mut out = Vec::new();
    for (only, g) in pairs {
        let shapes = cache
            .frames
            .entry(g.frame)
            .or_insert_with(|| sampler.0.sample(f64::from(g.frame)));
        for s in shapes {
            if only.is_none_or(|id| id == s.id) && wanted(s.id) {
                out.push((s.clone(), g));
            }
        }
    }
    world.insert_non_send(sampler);
    out
}

/// Spawns the ghosts: nearer ghosts above farther ones, each frame's shapes in their own order,
/// all between the page and the lowest live shape.
fn spawn_ghosts(world: &mut World, settings: &OnionRecord, ghosts: &[(SampledShape, GhostFrame)]) {
    if ghosts.is_empty() {
        return;
    }
    let mut q = world.query_filtered::<&GlobalTransform, With<Shape>>();
    let span = DepthSpan::of(q.iter(world).map(|t| t.translation().z));
    // The page sits one margin below the lowest shape (`DepthSpan::behind(1.0)`); the ghosts
    // share the 10%..90% of that gap.
    let top = span.min.min(0.0);
    let gap = top - span.behind(1.0);
    let mut order: Vec<usize> = (0..ghosts.len()).collect();
    order.sort_by(|&a, &b| {
        let (sa, ga) = &ghosts[a];
        let (sb, gb) = &ghosts[b];
        ga.rank
            .cmp(&gb.rank)
            .then(ga.frame.cmp(&gb.frame))
            .then(sb.translation.z.total_cmp(&sa.translation.z))
    });
    let count = order.len() as f32;
    for (i, &index) in order.iter().enumerate() {
        let (shape, g) = &ghosts[index];
        if !shape.shape.is_finite() {
            continue;
        }
        let [r, gr, b, _] = side_tint(settings, g.side);
        // A fill that is see-through is a see-through ghost.
        let alpha = (g.alpha * shape.fill[3].clamp(0.0, 1.0)).clamp(0.0, 1.0);
        let colour = Color::srgba(r, gr, b, alpha);
        let mesh = world
            .resource_mut::<Assets<Mesh>>()
            .add(inbetween_shapes::mesh::shape_mesh(&shape.shape));
        let material = world
            .resource_mut::<Assets<ColorMaterial>>()
            .add(ColorMaterial {
                color: colour,
                alpha_mode: AlphaMode2d::Blend,
                ..default()
            });
        let mut transform = shape.world;
        transform.translation.z = top - gap * (0.1 + 0.8 * i as f32 / count);
        world.spawn((
            Ghost {
                shape: ShapeId(shape.id),
                frame: g.frame,
                side: g.side,
            },
            Name::new("onion ghost"),
            Mesh2d(mesh),
            MeshMaterial2d(material),
            transform,
            GlobalTransform::from(transform),
        ));
    }
}

/// Onion skins in the editor: the settings, the cache and the system that keeps the ghosts.
pub struct OnionPlugin;

impl Plugin for OnionPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<OnionSkins>()
            .init_resource::<OnionCache>()
            .add_observer(
                |_: On<crate::document_session::DocumentReplaced>, mut commands: Commands| {
                    commands.queue(forget);
                },
            )
            .add_systems(
                PostUpdate,
                update_onion_skins
                    .after(inbetween_keyframes::KeyframeSystems::Advance)
                    .before(bevy::transform::TransformSystems::Propagate),
            );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(before: u32, after: u32, step: u32) -> OnionRecord {
        OnionRecord {
            enabled: true,
            before,
            after,
            step,
            ..default()
        }
    }

    #[test]
    fn frame_ghosts_step_and_stay_in_range() {
        let s = settings(3, 2, 2);
        let g = frame_ghosts(&s, 4, 7);
        let frames: Vec<(u32, Side, u32)> = g.iter().map(|g| (g.frame, g.side, g.rank)).collect();
        assert_eq!(
            frames,
            [
                (2, Side::Before, 1),
                (0, Side::Before, 2),
                (6, Side::After, 1)
            ]
        );
        // Opacity falls with distance: rank 1 of 3 has the tint's alpha, rank 2 two thirds.
        let a = s.before_tint[3];
        assert!((g[0].alpha - a).abs() < 1e-6);
        assert!((g[1].alpha - a * 2.0 / 3.0).abs() < 1e-6);
        assert!((g[2].alpha - s.after_tint[3]).abs() < 1e-6);
        // Nothing before frame 0, a step of 0 is 1, counts are capped.
        assert!(frame_ghosts(&settings(2, 0, 1), 0, 10).is_empty());
        assert_eq!(frame_ghosts(&settings(1, 1, 0), 5, 10).len(), 2);
        assert_eq!(frame_ghosts(&settings(99, 99, 1), 50, 100).len(), 20);
        assert!(frame_ghosts(&settings(0, 3, 1), u32::MAX, u32::MAX).is_empty());
        assert_eq!(frame_ghosts(&settings(3, 3, u32::MAX), 7, 100).len(), 0);
    }

    #[test]
    fn key_ghosts_take_the_nearest_keys() {
        let s = settings(2, 1, 5);
        let g = key_ghosts(&s, 10, &[30, 0, 4, 10, 4, 12]);
        let frames: Vec<(u32, u32)> = g.iter().map(|g| (g.frame, g.rank)).collect();
        // The key at the current frame is the current frame, not a ghost.
        assert_eq!(frames, [(4, 1), (0, 2), (12, 1)]);
        assert!(key_ghosts(&s, 10, &[]).is_empty());
    }

    #[test]
    fn falloff_is_linear_and_sane() {
        assert_eq!(falloff(0.6, 1, 1), 0.6);
        assert!((falloff(0.6, 3, 3) - 0.2).abs() < 1e-6);
        assert_eq!(falloff(f32::NAN, 1, 1), 0.0);
        assert_eq!(falloff(2.0, 1, 0), 1.0);
        assert_eq!(falloff(0.5, 9, 3), 0.0);
    }
}
