//! The reference benchmarks of issues 22 and 23, both sides in one binary (`benches/characters.rs`).
//!
//! * [`ours`]: 1,000 cut-out characters as `benches/characters.rs` in the main workspace plays them:
//!   the bundled Pip plus 7 extra parts (20 parts), `inbetween_scene::spawn_scene` under a root each,
//!   `KeyframePlugin` + `IkPlugin` + `TransformPlugin` on `MinimalPlugins`, the clock playing, sub-frame
//!   sampling.
//! * [`reference`]: the same characters as Bevy `Sprite`s, each part an index into one
//!   `TextureAtlasLayout`, parented as Pip's parts are, animated by bevy_animation: one `AnimationClip`
//!   shared by every character, one `AnimationPlayer` per character root, the animated parts
//!   `AnimationTargetId` + `AnimatedBy`. The clip holds what the document keys: rotations and the bob
//!   as linear curves through our runtime's pose at each of the document's frames (the keys ease, a
//!   linear curve through the keys alone would be another animation), the image swaps as a stepped
//!   curve on `Sprite::texture_atlas`'s index and the draw-order key as a stepped curve on
//!   `Transform::translation.z` ([`SteppedCurve`] of [`AtlasIndex`] and [`Depth`]), both at the
//!   document's keys.
//! * [`ours_players`] and [`blending`]: issue 23's measure. Ours as the main workspace's
//!   `benches/characters.rs` has it (a `ClipPlayer` per character cross-fading walk and idle every
//!   second over a second, optionally four events a second per clip); the reference the same
//!   characters as sprites, an `AnimationGraph` of the two clips per character and
//!   `AnimationTransitions` cross-fading them, the events as bevy animation events.
//!
//! Every app advances `Time` by 1/60 s an update and runs on the same task pools (Bevy's are global:
//! the first app of the process sets them up, [`threads`] threads in all).

use std::any::{Any, TypeId};
use std::collections::{BTreeSet, HashMap};
use std::time::Duration;

use bevy::animation::animation_curves::{
    AnimatableCurve, AnimatableKeyframeCurve, AnimatedField, AnimationCurve,
    AnimationCurveEvaluator, EvaluatorId,
};
use bevy::animation::gltf_curves::SteppedKeyframeCurve;
use bevy::animation::graph::{AnimationGraph, AnimationGraphHandle, AnimationNodeIndex};
use bevy::animation::transition::AnimationTransitions;
use bevy::animation::{
    AnimatedBy, AnimationClip, AnimationEntityMut, AnimationEvaluationError, AnimationEvent,
    AnimationPlayer, AnimationPlugin, AnimationTargetId, animated_field,
};
use bevy::app::{TaskPoolOptions, TaskPoolPlugin};
use bevy::image::{TextureAtlas, TextureAtlasLayout};
use bevy::math::curve::{Curve, Interval};
use bevy::prelude::*;
use bevy::sprite::Sprite;
use bevy::time::TimeUpdateStrategy;
use inbetween_curves::{Channel, ChannelSpec};
use inbetween_keyframes::player::{ClipEvent, ClipPlayer};
use inbetween_keyframes::{
    DrawOrderSpec, ImageSpec, KeyframeClock, KeyframePlugin, KeyframeSettings,
};
use inbetween_scene::schema::*;
use inbetween_shapes::{ShapeId, ShownImage};

/// Frames per second of the game's clock (one `App::update` a frame).
pub const GAME_FPS: f64 = 60.0;

/// Task-pool threads of every app: `INB_THREADS`, or the machine's parallelism (Bevy's default, what
/// `benches/characters.rs` gets).
pub fn threads() -> usize {
    std::env::var("INB_THREADS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// `MinimalPlugins` with [`threads`] task-pool threads and `TransformPlugin`, the clock advancing
/// 1/60 s an update.
fn base_app() -> App {
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins.set(TaskPoolPlugin {
            task_pool_options: TaskPoolOptions::with_num_threads(threads()),
        }),
        bevy::transform::TransformPlugin,
    ))
    .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
        1.0 / GAME_FPS,
    )));
    app
}

/// Pip (`assets/examples/cutout/pip.inb.ron`) with 7 more image parts hanging from its torso, each
/// swapping images: 20 parts, as `benches/characters.rs` builds it.
pub fn character() -> SceneFile {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/examples/cutout/pip.inb.ron");
    let mut doc = inbetween_scene::read_file_with(&path, &inbetween_scene::Limits::default())
        .unwrap_or_else(|e| panic!("Pip reads: {}", e.messages().join("\n")));
    let images = doc
        .shapes
        .iter()
        .find(|s| s.name == "mouth")
        .map(|s| s.images.clone())
        .expect("a mouth");
    for i in 0..7u64 {
        let id = 100 + i;
        doc.shapes.push(ShapeRecord {
            id,
            name: format!("patch {i}"),
            parent: Some(2),
            joint: Some(JointRecord::Revolute { limits: None }),
            transform: TransformRecord {
                translation: [i as f32 * 4.0 - 12.0, 60.0],
                z: 0.2,
                ..TransformRecord::default()
            },
            geometry: Geometry::Quad {
                vertices: [[-6.0, -3.0], [6.0, -3.0], [6.0, 3.0], [-6.0, 3.0]],
            },
            fill: [1.0; 4],
            images: images.clone(),
        });
        doc.tracks.push(TrackRecord::keyed(
            ImageSpec::CHANNEL,
            id,
            KeyList::Scalar(vec![
                Key::linear(0, 0.0),
                Key::linear(4 + i as u32, 1.0),
                Key::linear(12 + i as u32, 0.0),
            ]),
        ));
    }
    assert_eq!(doc.shapes.len(), 20);
    doc
}

// --- Ours -------------------------------------------------------------------------------------

/// Our side: `n` characters as `benches/characters.rs` spawns and plays them (its `game`), on the
/// shared [`base_app`].
pub fn ours(doc: &SceneFile, n: usize) -> App {
    let mut app = base_app();
    app.add_plugins((KeyframePlugin, inbetween_ik::IkPlugin))
        .insert_resource(KeyframeSettings {
            subframe: true,
            ..default()
        });
    app.finish();
    app.cleanup();
    for _ in 0..n {
        let root = app.world_mut().spawn(Transform::default()).id();
        inbetween_scene::spawn_scene(app.world_mut(), doc, Some(root)).expect("spawns");
    }
    {
        let mut clock = app.world_mut().resource_mut::<KeyframeClock>();
        clock
            .set_document_timing(doc.fps, doc.frames)
            .expect("timing");
        clock.play();
    }
    app
}

/// The sum of every part's world `x + y` and of the shown images' indices (ours).
pub fn pose_ours(app: &mut App) -> (f32, u64) {
    let world = app.world_mut();
    let mut q = world.query::<(&GlobalTransform, Option<&ShownImage>)>();
    q.iter(world)
        .map(|(g, s)| {
            (
                g.translation().x + g.translation().y,
                s.map_or(0, |s| s.0 as u64),
            )
        })
        .fold((0.0, 0), |(a, b), (x, s)| (a + x, b + s))
}

// --- The document's animation, frame by frame --------------------------------------------------

/// One part's local pose at one document frame, as our runtime samples it.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Pose {
    translation: Vec3,
    angle: f32,
    scale: Vec3,
    image: u32,
}

/// Our runtime's local pose of every part at each of the document's frames `0..=frames` (the last
/// one just below the loop's end, where the clock wraps).
fn sample_document(doc: &SceneFile) -> HashMap<u64, Vec<Pose>> {
    let mut app = App::new();
    app.add_plugins((MinimalPlugins, KeyframePlugin, inbetween_ik::IkPlugin))
        .insert_resource(KeyframeSettings {
            subframe: true,
            auto_advance: false,
            ..default()
        });
    app.finish();
    app.cleanup();
    inbetween_scene::spawn_scene(app.world_mut(), doc, None).expect("spawns");
    app.world_mut()
        .resource_mut::<KeyframeClock>()
        .set_document_timing(doc.fps, doc.frames)
        .expect("timing");
    let mut poses: HashMap<u64, Vec<Pose>> = HashMap::new();
    for f in 0..=doc.frames {
        app.world_mut()
            .resource_mut::<KeyframeClock>()
            .seek_frame_f64(f as f64)
            .expect("a frame");
        app.update();
        let world = app.world_mut();
        let mut q = world.query::<(&ShapeId, &Transform, Option<&ShownImage>)>();
        for (id, t, shown) in q.iter(world) {
            poses.entry(id.0).or_default().push(Pose {
                translation: t.translation,
                angle: 2.0 * t.rotation.z.atan2(t.rotation.w),
                scale: t.scale,
                image: shown.map_or(0, |s| s.0),
            });
        }
    }
    poses
}

// --- The reference: sprites and bevy_animation ------------------------------------------------

/// A value that switches and never blends (an image swap, a draw-order key), written into an
/// entity by bevy_animation through [`SteppedCurve`] and [`SteppedEvaluator`].
pub trait SteppedProperty: Send + Sync + 'static {
    /// The value.
    type Value: Copy + PartialEq + std::fmt::Debug + Send + Sync + 'static;
    /// Writes `value` (marking the component changed only when it changes).
    fn write(
        entity: &mut AnimationEntityMut,
        value: Self::Value,
    ) -> Result<(), AnimationEvaluationError>;
}

/// `Sprite::texture_atlas`'s index (the image swaps).
///
/// An `AnimatableProperty` cannot reach it: its value type must be `Animatable`, which `usize` is
/// not (and the orphan rule keeps us from making it so).
pub struct AtlasIndex;

impl SteppedProperty for AtlasIndex {
    type Value = usize;
    fn write(
        entity: &mut AnimationEntityMut,
        index: usize,
    ) -> Result<(), AnimationEvaluationError> {
        let mut sprite =
            entity
                .get_mut::<Sprite>()
                .ok_or(AnimationEvaluationError::ComponentNotPresent(TypeId::of::<
                    Sprite,
                >(
                )))?;
        // Read through `Deref` first: only a real swap marks the sprite changed.
        match sprite.texture_atlas.as_ref().map(|atlas| atlas.index) {
            Some(shown) if shown == index => Ok(()),
            Some(_) => {
                if let Some(atlas) = sprite.texture_atlas.as_mut() {
                    atlas.index = index;
                }
                Ok(())
            }
            None => Err(AnimationEvaluationError::PropertyNotPresent(TypeId::of::<
                Option<TextureAtlas>,
            >(
            ))),
        }
    }
}

/// `Transform::translation.z` alone (the draw-order keys). An `AnimatableProperty` on it would
/// interpolate the depth through a cross-fade; a draw-order key switches.
pub struct Depth;

impl SteppedProperty for Depth {
    type Value = f32;
    fn write(entity: &mut AnimationEntityMut, z: f32) -> Result<(), AnimationEvaluationError> {
        let mut transform =
            entity
                .get_mut::<Transform>()
                .ok_or(AnimationEvaluationError::ComponentNotPresent(TypeId::of::<
                    Transform,
                >(
                )))?;
        if transform.translation.z != z {
            transform.translation.z = z;
        }
        Ok(())
    }
}

/// A stepped curve of a [`SteppedProperty`]: bevy_animation's custom-curve route (the curve brings
/// its own evaluator, as bevy's morph weights do).
pub struct SteppedCurve<P: SteppedProperty>(pub SteppedKeyframeCurve<P::Value>);

impl<P: SteppedProperty> Clone for SteppedCurve<P> {
    fn clone(&self) -> Self {
        SteppedCurve(self.0.clone())
    }
}

impl<P: SteppedProperty> std::fmt::Debug for SteppedCurve<P> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_tuple("SteppedCurve").field(&self.0).finish()
    }
}

/// The evaluator of [`SteppedCurve`]: a stack of `(value, weight, node)` and a blend register, as
/// the trait's documentation lays out. Blending keeps the heavier value (ties to the later input,
/// so a cross-fade switches at its halfway point as ours does); a switch cannot be added, so
/// additive blending does the same.
pub struct SteppedEvaluator<P: SteppedProperty> {
    stack: Vec<(P::Value, f32, AnimationNodeIndex)>,
    register: Option<(P::Value, f32)>,
}

impl<P: SteppedProperty> Default for SteppedEvaluator<P> {
    fn default() -> Self {
        SteppedEvaluator {
            stack: Vec::new(),
            register: None,
        }
    }
}

fn inconsistent<P: SteppedProperty>() -> AnimationEvaluationError {
    AnimationEvaluationError::InconsistentEvaluatorImplementation(
        TypeId::of::<SteppedEvaluator<P>>(),
    )
}

impl<P: SteppedProperty> AnimationCurve for SteppedCurve<P> {
    fn clone_value(&self) -> Box<dyn AnimationCurve> {
        Box::new(self.clone())
    }

    fn domain(&self) -> Interval {
        self.0.domain()
    }

    fn evaluator_id(&self) -> EvaluatorId<'_> {
        EvaluatorId::Type(TypeId::of::<SteppedEvaluator<P>>())
    }

    fn create_evaluator(&self) -> Box<dyn AnimationCurveEvaluator> {
        Box::<SteppedEvaluator<P>>::default()
    }

    fn apply(
        &self,
        curve_evaluator: &mut dyn AnimationCurveEvaluator,
        t: f32,
        weight: f32,
        graph_node: AnimationNodeIndex,
    ) -> Result<(), AnimationEvaluationError> {
        let evaluator = curve_evaluator
            .downcast_mut::<SteppedEvaluator<P>>()
            .ok_or_else(inconsistent::<P>)?;
        evaluator
            .stack
            .push((self.0.sample_clamped(t), weight, graph_node));
        Ok(())
    }

    fn sample_clamped(&self, t: f32) -> Box<dyn Any> {
        Box::new(self.0.sample_clamped(t))
    }
}

impl<P: SteppedProperty> SteppedEvaluator<P> {
    fn combine(&mut self, graph_node: AnimationNodeIndex) -> Result<(), AnimationEvaluationError> {
        match self.stack.last() {
            Some(&(_, _, node)) if node == graph_node => {}
            _ => return Ok(()),
        }
        let (value, weight, _) = self.stack.pop().ok_or_else(inconsistent::<P>)?;
        self.register = Some(match self.register.take() {
            None => (value, weight),
            Some((current, total)) => {
                let total = total + weight;
                let heavier = total > 0.0 && weight / total >= 0.5;
                (if heavier { value } else { current }, total)
            }
        });
        Ok(())
    }
}

impl<P: SteppedProperty> AnimationCurveEvaluator for SteppedEvaluator<P> {
    fn blend(&mut self, graph_node: AnimationNodeIndex) -> Result<(), AnimationEvaluationError> {
        self.combine(graph_node)
    }

    fn add(&mut self, graph_node: AnimationNodeIndex) -> Result<(), AnimationEvaluationError> {
        self.combine(graph_node)
    }

    fn push_blend_register(
        &mut self,
        weight: f32,
        graph_node: AnimationNodeIndex,
    ) -> Result<(), AnimationEvaluationError> {
        if let Some((value, _)) = self.register.take() {
            self.stack.push((value, weight, graph_node));
        }
        Ok(())
    }

    fn commit(&mut self, mut entity: AnimationEntityMut) -> Result<(), AnimationEvaluationError> {
        let (value, _, _) = self.stack.pop().ok_or_else(inconsistent::<P>)?;
        self.stack.clear();
        P::write(&mut entity, value)
    }
}

/// The atlas: one cell per distinct image file of the document, and one for the flat ground.
struct Atlas {
    layout: Handle<TextureAtlasLayout>,
    cell: HashMap<String, usize>,
    flat: usize,
}

impl Atlas {
    /// The cell of part `s` showing image `shown` (the last past the end, as `ShownImage` does).
    fn index(&self, s: &ShapeRecord, shown: u32) -> usize {
        ShownImage(shown)
            .index(s.images.len())
            .map_or(self.flat, |i| self.cell[&s.images[i].path])
    }
}

fn atlas(app: &mut App, doc: &SceneFile) -> Atlas {
    let mut cell = HashMap::new();
    for s in &doc.shapes {
        for image in &s.images {
            let next = cell.len();
            cell.entry(image.path.clone()).or_insert(next);
        }
    }
    let flat = cell.len();
    let columns = 4;
    let rows = (flat as u32 + 1).div_ceil(columns);
    let layout = app
        .world_mut()
        .resource_mut::<Assets<TextureAtlasLayout>>()
        .add(TextureAtlasLayout::from_grid(
            UVec2::splat(128),
            columns,
            rows,
            None,
            None,
        ));
    Atlas { layout, cell, flat }
}

/// Each part's names from the character's root down (the `AnimationTargetId` path, as a glTF
/// loader makes them).
fn target_ids(doc: &SceneFile) -> HashMap<u64, AnimationTargetId> {
    let by_id: HashMap<u64, &ShapeRecord> = doc.shapes.iter().map(|s| (s.id, s)).collect();
    doc.shapes
        .iter()
        .map(|s| {
            let mut path = vec![s.name.as_str()];
            let mut parent = s.parent;
            while let Some(p) = parent {
                path.push(by_id[&p].name.as_str());
                parent = by_id[&p].parent;
            }
            path.reverse();
            (s.id, AnimationTargetId::from_iter(path))
        })
        .collect()
}

/// The `(shape, channel)` pairs the clips `names` of `doc` key: what every one of their
/// `AnimationClip`s animates. Our runtime poses a clip as the rig's setup pose with the channels it
/// keys replaced; bevy_animation blends only the curves clips have (a lone curve wins whatever its
/// weight), so each bevy clip carries a curve for every pair, at the setup pose where its own clip
/// keys nothing.
fn keyed(doc: &SceneFile, names: &[&str]) -> BTreeSet<(u64, Channel)> {
    names
        .iter()
        .flat_map(|name| doc.clip_named(name).expect("a clip").tracks)
        .map(|t| (t.shape(), t.channel()))
        .collect()
}

/// One clip as an `AnimationClip` for every character: `shown` is the document with that clip at the
/// top level ([`SceneFile::showing`]), `poses` our runtime's pose of it at each frame, `keyed` the
/// pairs to animate ([`keyed`]). A part's curve holds its pose at each of the clip's frames (two
/// samples when it does not move); rotations, translation and scale interpolate linearly, image
/// swaps and draw order step at the frames they change.
fn clip(
    shown: &SceneFile,
    poses: &HashMap<u64, Vec<Pose>>,
    atlas: &Atlas,
    targets: &HashMap<u64, AnimationTargetId>,
    keyed: &BTreeSet<(u64, Channel)>,
) -> AnimationClip {
    let frames = shown.frames as usize;
    let fps = shown.fps as f32;
    let time = |f: usize| f as f32 / fps;
    // Every frame's value, or the first and last when all are equal.
    fn samples<T: PartialEq + Copy>(
        frames: usize,
        time: impl Fn(usize) -> f32,
        value: impl Fn(usize) -> T,
    ) -> Vec<(f32, T)> {
        let all: Vec<(f32, T)> = (0..=frames).map(|f| (time(f), value(f))).collect();
        if all.iter().all(|&(_, v)| v == all[0].1) {
            vec![all[0], all[frames]]
        } else {
            all
        }
    }
    let mut clip = AnimationClip::default();
    for &(id, channel) in keyed {
        let record = shown.shape(id).expect("the track's shape");
        let at = &poses[&id];
        let target = targets[&id];
        if channel == Channel::Translation {
            clip.add_curve_to_target(
                target,
                AnimatableCurve::new(
                    animated_field!(Transform::translation),
                    AnimatableKeyframeCurve::new(samples(frames, time, |f| at[f].translation))
                        .expect("a curve"),
                ),
            );
        } else if channel == Channel::Rotation {
            clip.add_curve_to_target(
                target,
                AnimatableCurve::new(
                    animated_field!(Transform::rotation),
                    AnimatableKeyframeCurve::new(samples(frames, time, |f| {
                        Quat::from_rotation_z(at[f].angle)
                    }))
                    .expect("a curve"),
                ),
            );
        } else if channel == Channel::Scale {
            clip.add_curve_to_target(
                target,
                AnimatableCurve::new(
                    animated_field!(Transform::scale),
                    AnimatableKeyframeCurve::new(samples(frames, time, |f| at[f].scale))
                        .expect("a curve"),
                ),
            );
        } else if channel == ImageSpec::CHANNEL {
            let steps = stepped(frames, |f| atlas.index(record, at[f].image));
            clip.add_curve_to_target(
                target,
                SteppedCurve::<AtlasIndex>(
                    SteppedKeyframeCurve::new(steps.into_iter().map(|(f, v)| (time(f), v)))
                        .expect("a curve"),
                ),
            );
        } else if channel == DrawOrderSpec::CHANNEL {
            assert!(
                !keyed.contains(&(id, Channel::Translation)),
                "draw order and translation on one part: both would write translation.z"
            );
            let steps = stepped(frames, |f| at[f].translation.z);
            clip.add_curve_to_target(
                target,
                SteppedCurve::<Depth>(
                    SteppedKeyframeCurve::new(steps.into_iter().map(|(f, v)| (time(f), v)))
                        .expect("a curve"),
                ),
            );
        } else {
            panic!("the reference plays no {channel:?} track");
        }
    }
    clip
}

/// Clip `name` of `doc` as an `AnimationClip` animating `keyed`, with `events` (seconds) of
/// [`Tick`] on the player.
fn clip_named(
    doc: &SceneFile,
    name: &str,
    atlas: &Atlas,
    targets: &HashMap<u64, AnimationTargetId>,
    keyed: &BTreeSet<(u64, Channel)>,
    events: &[f32],
) -> AnimationClip {
    let shown = doc.showing(name).expect("a clip");
    let poses = sample_document(&shown);
    let mut clip = clip(&shown, &poses, atlas, targets, keyed);
    for &t in events {
        clip.add_event(t, Tick);
    }
    clip
}

/// The frames where a held value changes (its keys), and the last frame, so that the curve spans the
/// clip.
fn stepped<T: PartialEq + Copy>(frames: usize, value: impl Fn(usize) -> T) -> Vec<(usize, T)> {
    let mut steps: Vec<(usize, T)> = Vec::new();
    for f in 0..=frames {
        let v = value(f);
        if steps.last().is_none_or(|&(_, last)| last != v) {
            steps.push((f, v));
        }
    }
    if steps.last().is_some_and(|&(f, _)| f != frames) {
        let last = steps.last().expect("a step").1;
        steps.push((frames, last));
    }
    steps
}

/// The sprite app: `base_app` with assets, animation and atlas layouts.
fn sprite_app() -> App {
    let mut app = base_app();
    app.add_plugins((bevy::asset::AssetPlugin::default(), AnimationPlugin))
        .init_asset::<TextureAtlasLayout>();
    app
}

/// `n` characters of Bevy sprites under a root each, parented as the document's parts; each root gets
/// `player(character)` and `graph`. The animated parts are animation targets.
fn spawn_sprites(
    app: &mut App,
    doc: &SceneFile,
    atlas: &Atlas,
    targets: &HashMap<u64, AnimationTargetId>,
    graph: &Handle<AnimationGraph>,
    n: usize,
    player: impl Fn() -> AnimationPlayer,
) {
    let animated: std::collections::HashSet<u64> = doc.tracks.iter().map(|t| t.shape()).collect();
    let world = app.world_mut();
    for _ in 0..n {
        let root = world
            .spawn((
                Transform::default(),
                player(),
                AnimationGraphHandle(graph.clone()),
            ))
            .id();
        let mut entity_of = HashMap::new();
        for s in &doc.shapes {
            let [min, max] = bounds(&s.geometry);
            let sprite = Sprite {
                texture_atlas: Some(TextureAtlas {
                    layout: atlas.layout.clone(),
                    index: atlas.index(s, 0),
                }),
                custom_size: Some(max - min),
                ..default()
            };
            let t = &s.transform;
            let transform = Transform {
                translation: Vec2::from(t.translation).extend(t.z),
                rotation: Quat::from_rotation_z(t.rotation),
                scale: Vec2::from(t.scale).extend(1.0),
            };
            let mut e = world.spawn((sprite, transform, Name::new(s.name.clone())));
            if animated.contains(&s.id) {
                e.insert((targets[&s.id], AnimatedBy(root)));
            }
            entity_of.insert(s.id, e.id());
        }
        for s in &doc.shapes {
            let parent = s.parent.map_or(root, |p| entity_of[&p]);
            world.entity_mut(entity_of[&s.id]).insert(ChildOf(parent));
        }
    }
}

fn bounds(geometry: &Geometry) -> [Vec2; 2] {
    match geometry {
        Geometry::Quad { vertices } => {
            let (min, max) = vertices
                .iter()
                .map(|&v| Vec2::from(v))
                .fold((Vec2::MAX, Vec2::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)));
            [min, max]
        }
        _ => [Vec2::splat(-1.0), Vec2::splat(1.0)],
    }
}

/// The reference side: `n` characters as sprites, one shared clip of the document.
pub fn reference(doc: &SceneFile, n: usize) -> App {
    let mut app = sprite_app();
    app.finish();
    app.cleanup();
    let atlas = atlas(&mut app, doc);
    let targets = target_ids(doc);
    let walk = doc.clip.name.clone();
    let clip = clip_named(doc, &walk, &atlas, &targets, &keyed(doc, &[&walk]), &[]);
    let clip = app
        .world_mut()
        .resource_mut::<Assets<AnimationClip>>()
        .add(clip);
    let (graph, node) = AnimationGraph::from_clip(clip);
    let graph = app
        .world_mut()
        .resource_mut::<Assets<AnimationGraph>>()
        .add(graph);
    spawn_sprites(&mut app, doc, &atlas, &targets, &graph, n, || {
        let mut player = AnimationPlayer::default();
        player.play(node).repeat();
        player
    });
    app
}

/// The event the reference's clips carry ([`blending`] with events).
#[derive(AnimationEvent, Clone)]
pub struct Tick;

/// Counts the clip events observers receive (either side).
#[derive(Resource, Default)]
pub struct Fired(pub u64);

/// Issue 23, our side, as the main workspace's `benches/characters.rs` (`players`) has it: `n`
/// characters played by a `ClipPlayer` each, cross-fading between walk and idle every second over a
/// second; with `events`, walk and idle carry four event keys a second each and an observer counts
/// them.
pub fn ours_players(doc: &SceneFile, n: usize, events: bool) -> App {
    let mut app = base_app();
    app.add_plugins((KeyframePlugin, inbetween_ik::IkPlugin))
        .insert_resource(KeyframeSettings {
            subframe: settings_subframe(),
            ..default()
        })
        .init_resource::<Fired>()
        .add_systems(Update, alternate)
        .add_observer(|_: On<ClipEvent>, mut fired: ResMut<Fired>| fired.0 += 1);
    app.finish();
    app.cleanup();
    let mut doc = doc.clone();
    let four = |frames: u32| {
        (0..frames)
            .step_by(6)
            .map(|f| EventKey::new(f, "tick"))
            .collect()
    };
    doc.clip.events = if events { four(doc.frames) } else { Vec::new() };
    for clip in &mut doc.clips {
        clip.events = if events {
            four(clip.frames)
        } else {
            Vec::new()
        };
    }
    // One library of clips for every character, as a game's scene asset shares it.
    let library = std::sync::Arc::new(inbetween_scene::clips::clip_library(&doc));
    for _ in 0..n {
        let root = app.world_mut().spawn(Transform::default()).id();
        let world = app.world_mut();
        inbetween_scene::spawn_scene_sharing(
            &mut world.commands(),
            &doc,
            Some(root),
            Some(library.clone()),
        )
        .expect("spawns");
        world.flush();
        world.entity_mut(root).insert(ClipPlayer::playing("walk"));
    }
    app
}

/// The floor under both sides of the `clips` group: the same 1,000 characters (20 parts each,
/// the same hierarchy) with no animation at all, one system turning every part a little each
/// update (one `Transform` write a part, in parallel), then Bevy's transform propagation. Any
/// player of these characters, ours or bevy_animation, pays at least this per frame.
pub fn propagation_floor(doc: &SceneFile, n: usize) -> App {
    let mut doc = doc.clone();
    doc.tracks.clear();
    for clip in &mut doc.clips {
        clip.tracks.clear();
    }
    let mut app = ours_players(&doc, n, false);
    let world = app.world_mut();
    let mut roots = world.query_filtered::<Entity, With<ClipPlayer>>();
    let roots: Vec<Entity> = roots.iter(world).collect();
    for root in roots {
        world.entity_mut(root).remove::<ClipPlayer>();
    }
    app.add_systems(Update, turn_every_part);
    app
}

fn turn_every_part(time: Res<Time>, mut parts: Query<&mut Transform, With<ShapeId>>) {
    let angle = 0.1 * time.elapsed_secs().sin();
    parts
        .par_iter_mut()
        .for_each(|mut t| t.rotation = Quat::from_rotation_z(angle));
}

/// Whether [`ours_players`] samples between frames: yes (as [`ours`] and bevy_animation do), unless
/// `INB_WHOLE_FRAMES` is set (`benches/characters.rs`'s `players` leaves `KeyframeSettings` at its
/// default, whole frames).
fn settings_subframe() -> bool {
    std::env::var_os("INB_WHOLE_FRAMES").is_none()
}

/// Cross-fades every character between walk and idle every second, over a second (ours).
fn alternate(time: Res<Time>, mut last: Local<f64>, mut players: Query<&mut ClipPlayer>) {
    let now = time.elapsed_secs_f64();
    if now - *last < 1.0 {
        return;
    }
    *last = now;
    for mut player in &mut players {
        let next = if player.current(0) == Some("walk") {
            "idle"
        } else {
            "walk"
        };
        player.crossfade(next, 1.0);
    }
}

/// Characters of ours in a cross-fade.
pub fn mixing_ours(app: &mut App) -> usize {
    let world = app.world_mut();
    let mut q = world.query::<&ClipPlayer>();
    q.iter(world).filter(|p| p.is_mixing(0)).count()
}

/// The walk's and the idle's nodes of [`blending`]'s graph.
#[derive(Resource, Clone, Copy)]
pub struct BlendNodes {
    /// The walk's clip node.
    pub walk: AnimationNodeIndex,
    /// The idle's clip node.
    pub idle: AnimationNodeIndex,
}

/// Cross-fades every character between walk and idle every second, over a second (the reference):
/// `AnimationTransitions::play`, bevy's counterpart of `ClipPlayer::crossfade` (the new clip starts
/// over, the old one's weight falls linearly to zero, then it stops).
fn alternate_bevy(
    time: Res<Time>,
    mut last: Local<f64>,
    nodes: Res<BlendNodes>,
    mut players: Query<(&mut AnimationPlayer, &mut AnimationTransitions)>,
) {
    let now = time.elapsed_secs_f64();
    if now - *last < 1.0 {
        return;
    }
    *last = now;
    for (mut player, mut transitions) in &mut players {
        let next = if transitions.get_main_animation() == Some(nodes.walk) {
            nodes.idle
        } else {
            nodes.walk
        };
        transitions
            .play(&mut player, next, Duration::from_secs(1))
            .repeat();
    }
}

/// Characters of the reference with two clips playing at a weight above zero.
pub fn mixing_reference(app: &mut App) -> usize {
    let world = app.world_mut();
    let mut q = world.query::<&AnimationPlayer>();
    q.iter(world)
        .filter(|p| {
            p.playing_animations()
                .filter(|(_, a)| a.weight() > 0.0)
                .count()
                == 2
        })
        .count()
}

/// Issue 23's reference: [`ours_players`] as sprites and bevy_animation. Each character's
/// `AnimationGraph` holds the walk and the idle under its root blend node, an
/// `AnimationTransitions` cross-fades them every second over a second ([`alternate_bevy`]); with
/// `events`, each clip carries four [`Tick`]s a second (untargeted: on the player) and an observer
/// counts them.
pub fn blending(doc: &SceneFile, n: usize, events: bool) -> App {
    let mut app = sprite_app();
    app.init_resource::<Fired>()
        .add_systems(Update, alternate_bevy)
        .add_observer(|_: On<Tick>, mut fired: ResMut<Fired>| fired.0 += 1);
    app.finish();
    app.cleanup();
    let atlas = atlas(&mut app, doc);
    let targets = target_ids(doc);
    let keyed = keyed(doc, &["walk", "idle"]);
    let [walk, idle] = ["walk", "idle"].map(|name| {
        let frames = doc.clip_named(name).expect("a clip").frames;
        let ticks: Vec<f32> = if events {
            (0..frames)
                .step_by(6)
                .map(|f| f as f32 / doc.fps as f32)
                .collect()
        } else {
            Vec::new()
        };
        let clip = clip_named(doc, name, &atlas, &targets, &keyed, &ticks);
        app.world_mut()
            .resource_mut::<Assets<AnimationClip>>()
            .add(clip)
    });
    // The graph's root is a blend node: the clips under it blend by their weights.
    let (graph, nodes) = AnimationGraph::from_clips([walk, idle]);
    let nodes = BlendNodes {
        walk: nodes[0],
        idle: nodes[1],
    };
    let graph = app
        .world_mut()
        .resource_mut::<Assets<AnimationGraph>>()
        .add(graph);
    app.insert_resource(nodes);
    spawn_sprites(&mut app, doc, &atlas, &targets, &graph, n, || {
        AnimationPlayer::default()
    });
    // `AnimationTransitions` starts the walk, as `ClipPlayer::playing("walk")` does.
    let world = app.world_mut();
    let mut roots = world.query_filtered::<Entity, With<AnimationPlayer>>();
    let roots: Vec<Entity> = roots.iter(world).collect();
    for root in roots {
        let mut transitions = AnimationTransitions::new();
        let mut entity = world.entity_mut(root);
        let mut player = entity.get_mut::<AnimationPlayer>().expect("a player");
        transitions
            .play(&mut player, nodes.walk, Duration::ZERO)
            .repeat();
        entity.insert(transitions);
    }
    app
}

/// The sum of every part's world `x + y` and of the sprites' atlas indices (reference).
pub fn pose_reference(app: &mut App) -> (f32, u64) {
    let world = app.world_mut();
    let mut q = world.query_filtered::<(&GlobalTransform, &Sprite), With<Name>>();
    q.iter(world)
        .map(|(g, s)| {
            (
                g.translation().x + g.translation().y,
                s.texture_atlas.as_ref().map_or(0, |a| a.index as u64),
            )
        })
        .fold((0.0, 0), |(a, b), (x, s)| (a + x, b + s))
}

/// How far the reference's pose is from ours, one character each after the same updates: the largest
/// distance between a part's world positions in the page's plane, the largest difference of their
/// depths (z, the draw order), the largest angle between its world rotations, and the parts showing
/// another image.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Difference {
    /// Largest distance in x and y, page units.
    pub distance: f32,
    /// Largest difference in z.
    pub depth: f32,
    /// Largest angle, radians.
    pub angle: f32,
    /// Parts whose shown image differs.
    pub images: usize,
    /// Parts compared.
    pub parts: usize,
}

/// [`Difference`] between `ours` and `reference` (one character each) as they stand.
pub fn difference(doc: &SceneFile, ours: &mut App, reference: &mut App) -> Difference {
    let atlas_cells = {
        let mut cell = HashMap::new();
        for s in &doc.shapes {
            for image in &s.images {
                let next = cell.len();
                cell.entry(image.path.clone()).or_insert(next);
            }
        }
        cell
    };
    let by_name: HashMap<&str, &ShapeRecord> =
        doc.shapes.iter().map(|s| (s.name.as_str(), s)).collect();
    let world = ours.world_mut();
    let mut q = world.query::<(&Name, &GlobalTransform, Option<&ShownImage>)>();
    let mine: HashMap<String, (GlobalTransform, Option<usize>)> = q
        .iter(world)
        .map(|(name, g, shown)| {
            let s = by_name[name.as_str()];
            let cell = ShownImage(shown.map_or(0, |s| s.0))
                .index(s.images.len())
                .map(|i| atlas_cells[&s.images[i].path]);
            (name.as_str().to_owned(), (*g, cell))
        })
        .collect();
    let world = reference.world_mut();
    let mut q = world.query::<(&Name, &GlobalTransform, &Sprite)>();
    let mut d = Difference::default();
    for (name, g, sprite) in q.iter(world) {
        let (g_ours, cell) = mine[name.as_str()];
        d.parts += 1;
        let (p, q) = (g_ours.translation(), g.translation());
        d.distance = d.distance.max(p.truncate().distance(q.truncate()));
        d.depth = d.depth.max((p.z - q.z).abs());
        d.angle = d.angle.max(g_ours.rotation().angle_between(g.rotation()));
        let index = sprite.texture_atlas.as_ref().map(|a| a.index);
        if cell.is_some() && cell != index {
            d.images += 1;
        }
    }
    d
}
