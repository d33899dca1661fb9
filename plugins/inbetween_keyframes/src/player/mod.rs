//! Several clips per rig, played per character: [`ClipPlayer`] on a scene's root plays, queues
//! and cross-fades its [`Clips`], stacks weighted layers with a shape mask on top, and raises
//! [`ClipEvent`]s, Spine's `AnimationState` semantics in Bevy's conventions.
//!
//! ```no_run
//! # use bevy::prelude::*;
//! # use inbetween_keyframes::player::{ClipEvent, ClipPlayer};
//! fn walk(keys: Res<ButtonInput<KeyCode>>, mut players: Query<&mut ClipPlayer>) {
//!     for mut player in &mut players {
//!         if keys.just_pressed(KeyCode::ArrowRight) {
//!             player.crossfade("walk", 0.25);
//!         }
//!         if keys.just_pressed(KeyCode::Space) {
//!             player.layer(1).play("wave").set_weight(0.8).set_mask(["arm", "hand"]);
//!         }
//!     }
//! }
//! fn footsteps(event: On<ClipEvent>) {
//!     println!("{} on {}: {} {:?}", event.clip, event.entity, event.name, event.payload);
//! }
//! ```
//!
//! Each update, in [`crate::KeyframeSystems::Play`] (after the per-shape tracks, before IK):
//! requests are resolved (an unknown clip is a warning, the current clip kept), every layer's
//! playheads advance by the frame's time times the speed, the events they cross fire (a clip
//! fading out fires none unless [`ClipPlayer::set_event_threshold`] asks), and the pose is
//! blended and written. A clip's pose is the rig's setup pose with the channels it keys
//! replaced; a cross-fade mixes the old clip's pose into the new one's over the mix
//! ([`blend::mix_into`]: rotations by the shortest arc, fills in linear light, image swaps and
//! draw order switching at the halfway point unless [`ClipPlayer::set_switch_threshold`] says
//! otherwise); a layer mixes its clip's keyed channels, on the shapes of its mask, over the
//! layers below with its weight (clamped to `0..=1`). The player places its shapes too: their
//! world transforms are composed with the pose, on all threads, so Bevy's propagation has
//! nothing left to do for them ([`PosedBy`] tells how). The other channels (an image, an
//! opacity, a fill) are written when their value changes, as a shape's own track writes them,
//! so a game may set one between its keys. IK then runs once, on the blended pose.

pub mod blend;
pub mod playhead;
mod pose;
mod posed;

use std::collections::VecDeque;
use std::sync::Arc;

use bevy::ecs::world::EntityWorldMut;
use bevy::prelude::*;
use inbetween_curves::Channel;

use crate::track_set::TrackSet;
pub use playhead::Playhead;
use pose::Layout;
pub(crate) use posed::write_posed_transforms;
pub use posed::{PosedBy, PosedParts};

/// A document's clips as the player samples them, shared (an `Arc`) by every character
/// spawned from the document.
#[derive(Debug, Default)]
pub struct ClipLibrary {
    /// The rig's shapes, by id; a slot's index is its place in [`Clips::targets`].
    pub shapes: Vec<u64>,
    /// The shapes' names, for layer masks.
    pub names: Vec<String>,
    /// Each shape's setup pose of every channel some clip keys: `(slot, channel, numbers)`.
    pub setup: Vec<(usize, Channel, Vec<f32>)>,
    /// The clips, in the document's order.
    pub clips: Vec<ClipData>,
    /// Frames per second of every clip.
    pub fps: u32,
    /// The mix table.
    pub mixes: Mixes,
    /// The flat pose the player blends in, laid out on first use.
    pub prepared: Prepared,
}

/// A [`ClipLibrary`]'s pose layout, made once, on first use.
#[derive(Default)]
pub struct Prepared(std::sync::OnceLock<Layout>);

impl std::fmt::Debug for Prepared {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.get().is_some() {
            "Prepared"
        } else {
            "Unprepared"
        })
    }
}

/// One clip: its tracks per shape slot, length, loop flag and events.
#[derive(Debug, Default)]
pub struct ClipData {
    /// Its name.
    pub name: String,
    /// Length in frames.
    pub frames: u32,
    /// Whether it loops.
    pub looping: bool,
    /// `(slot, the shape's tracks)`.
    pub tracks: Vec<(usize, TrackSet)>,
    /// Event keys, by frame (keys of one frame in the document's order).
    pub events: Vec<EventKeyData>,
}

/// An event key with its payload resolved (the key's own, else its name's default).
#[derive(Debug, Clone, PartialEq)]
pub struct EventKeyData {
    /// The frame.
    pub frame: u32,
    /// The event's name.
    pub name: String,
    /// Its payload.
    pub payload: EventPayload,
}

/// An event's payload: an int, a float and a string (zero and empty when not given).
#[derive(Debug, Clone, PartialEq, Default, Reflect)]
pub struct EventPayload {
    /// The int.
    pub int: i32,
    /// The float.
    pub float: f32,
    /// The string.
    pub string: String,
}

/// Mix durations in seconds: per `(from, to)` pair, else `default`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mixes {
    /// A pair's mix when the table has none.
    pub default: f32,
    /// `(from, to, seconds)`.
    pub pairs: Vec<(String, String, f32)>,
}

impl Mixes {
    /// The mix from `from` to `to`, seconds.
    pub fn seconds(&self, from: &str, to: &str) -> f32 {
        self.pairs
            .iter()
            .find(|(f, t, _)| f == from && t == to)
            .map_or(self.default, |p| p.2)
    }
}

impl ClipLibrary {
    fn layout(&self) -> &Layout {
        self.prepared.0.get_or_init(|| Layout::of(self))
    }

    /// The index of the clip called `name`.
    pub fn clip(&self, name: &str) -> Option<usize> {
        self.clips.iter().position(|c| c.name == name)
    }
}

/// The clips of a scene's root and the entities its shape slots are: what [`ClipPlayer`]
/// plays. Inserted by the scene crate when it spawns a document under a root.
#[derive(Component, Clone, Debug)]
pub struct Clips {
    /// The document's clips.
    pub library: Arc<ClipLibrary>,
    /// The entity of each slot of [`ClipLibrary::shapes`] (`None`: not spawned).
    pub targets: Vec<Option<Entity>>,
}

/// A clip event, triggered on the root whose [`ClipPlayer`] crossed its key: observe it with
/// `app.add_observer(|event: On<ClipEvent>| ...)` or on the root entity. Fires exactly once each
/// time playback crosses the key ([`playhead`]), never from a seek.
#[derive(EntityEvent, Debug, Clone, PartialEq)]
pub struct ClipEvent {
    /// The scene root.
    pub entity: Entity,
    /// The clip's name.
    pub clip: String,
    /// The layer it plays on (0: the base).
    pub layer: usize,
    /// The event's name.
    pub name: String,
    /// The frame of its key.
    pub frame: u32,
    /// Its payload.
    pub payload: EventPayload,
}

/// What a game asked of a player, applied on its next update (so a request names a clip that
/// the update checks against the document).
#[derive(Debug, Clone, PartialEq)]
enum Request {
    Play {
        layer: usize,
        clip: String,
        mix: Option<f32>,
    },
    Queue {
        layer: usize,
        clip: String,
        delay: Option<f32>,
        mix: Option<f32>,
    },
    Stop {
        layer: usize,
        mix: f32,
    },
    Seek {
        layer: usize,
        frame: f32,
    },
}

/// One clip playing on a layer, and the one it is fading in from.
#[derive(Debug, Clone)]
struct Entry {
    clip: usize,
    /// The clip's name, to find it again in a reloaded document.
    name: String,
    head: Playhead,
    /// Seconds it has played.
    played: f32,
    /// The entry fading out under this one, with the mix's length and progress.
    from: Option<Box<Entry>>,
    mix: f32,
    mixed: f32,
    /// Whether it has shown its first frame (a clip shows frame 0 on the update it starts).
    started: bool,
}

impl Entry {
    fn new(library: &ClipLibrary, clip: usize) -> Self {
        let c = &library.clips[clip];
        Entry {
            clip,
            name: c.name.clone(),
            head: Playhead::start(c.frames, c.looping),
            played: 0.0,
            from: None,
            mix: 0.0,
            mixed: 0.0,
            started: false,
        }
    }

    /// How far the fade-in is: 1 when not mixing.
    fn alpha(&self) -> f32 {
        if self.from.is_none() || self.mix <= 0.0 {
            1.0
        } else {
            (self.mixed / self.mix).clamp(0.0, 1.0)
        }
    }
}

#[derive(Debug, Clone)]
struct Queued {
    clip: usize,
    name: String,
    delay: Option<f32>,
    mix: Option<f32>,
}

/// One layer (a track, in Spine's words): what plays on it, what is queued, its weight and mask.
#[derive(Debug, Clone)]
struct Layer {
    entry: Option<Entry>,
    queue: VecDeque<Queued>,
    weight: f32,
    mask: Option<Vec<String>>,
    /// Fading the layer out: (seconds, progress).
    stopping: Option<(f32, f32)>,
}

impl Default for Layer {
    fn default() -> Self {
        Layer {
            entry: None,
            queue: VecDeque::new(),
            weight: 1.0,
            mask: None,
            stopping: None,
        }
    }
}

/// Most layers a player has.
pub const MAX_LAYERS: usize = 16;

/// Plays a scene's [`Clips`]: put it on the scene root. Layer 0 is the base; each layer plays one
/// clip at a time, queues the next, and cross-fades between them over the document's mix for
/// the pair (or the one given).
#[derive(Component, Debug, Clone)]
#[require(ClipPose)]
#[component(on_remove = posed::release_shapes)]
pub struct ClipPlayer {
    requests: Vec<Request>,
    layers: Vec<Layer>,
    speed: f32,
    paused: bool,
    switch: f32,
    event_threshold: f32,
    now_playing: Vec<Option<String>>,
    /// The library the clip indices refer to (its address), to notice a reloaded document.
    library: usize,
}

impl Default for ClipPlayer {
    fn default() -> Self {
        ClipPlayer {
            requests: Vec::new(),
            layers: vec![Layer::default()],
            speed: 1.0,
            paused: false,
            switch: 0.5,
            event_threshold: 0.0,
            now_playing: Vec::new(),
            library: 0,
        }
    }
}

impl ClipPlayer {
    /// A player that starts `clip` on the base layer.
    pub fn playing(clip: impl Into<String>) -> Self {
        let mut player = ClipPlayer::default();
        player.play(clip);
        player
    }

    /// Plays `clip` on the base layer now, cross-fading over the document's mix for the pair
    /// (none when nothing plays); the clip already playing plays on, so this may be called every
    /// frame.
    pub fn play(&mut self, clip: impl Into<String>) -> &mut Self {
        self.layer(0).play(clip);
        self
    }

    /// Cross-fades the base layer to `clip` over `seconds`.
    pub fn crossfade(&mut self, clip: impl Into<String>, seconds: f32) -> &mut Self {
        self.layer(0).crossfade(clip, seconds);
        self
    }

    /// Plays `clip` on the base layer when the current clip ends (a looping clip at the end of
    /// its current loop).
    pub fn queue(&mut self, clip: impl Into<String>) -> &mut Self {
        self.layer(0).queue(clip);
        self
    }

    /// Plays `clip` on the base layer `seconds` after the clip before it started.
    pub fn queue_after(&mut self, clip: impl Into<String>, seconds: f32) -> &mut Self {
        self.layer(0).queue_after(clip, seconds);
        self
    }

    /// Moves the base layer's clip to `frame` without firing events.
    pub fn seek(&mut self, frame: f32) -> &mut Self {
        self.layer(0).seek(frame);
        self
    }

    /// The layer `index` (made when new; at most [`MAX_LAYERS`], a higher index is the last).
    pub fn layer(&mut self, index: usize) -> LayerControl<'_> {
        let index = index.min(MAX_LAYERS - 1);
        if self.layers.len() <= index {
            self.layers.resize_with(index + 1, Layer::default);
        }
        LayerControl {
            player: self,
            index,
        }
    }

    /// Playback speed of every layer: 1 is the document's frame rate, -1 backwards; a
    /// non-finite speed is refused (the speed kept).
    pub fn set_speed(&mut self, speed: f32) -> &mut Self {
        if speed.is_finite() {
            self.speed = speed;
        } else {
            log::warn!(
                "ClipPlayer: speed {speed} is not finite; kept {}",
                self.speed
            );
        }
        self
    }

    /// The speed.
    pub fn speed(&self) -> f32 {
        self.speed
    }

    /// Stops time (the pose holds).
    pub fn pause(&mut self) -> &mut Self {
        self.paused = true;
        self
    }

    /// Lets time run again.
    pub fn resume(&mut self) -> &mut Self {
        self.paused = false;
        self
    }

    /// Whether time is stopped.
    pub fn is_paused(&self) -> bool {
        self.paused
    }

    /// The mix weight from which an image swap or a draw-order key of the incoming clip shows
    /// (default 0.5, the mix's halfway point; clamped to `0..=1`).
    pub fn set_switch_threshold(&mut self, weight: f32) -> &mut Self {
        if weight.is_finite() {
            self.switch = weight.clamp(0.0, 1.0);
        }
        self
    }

    /// A clip fading out still fires its events while the mix is below this weight (default
    /// 0: never; 1: always), Spine's `eventThreshold`.
    pub fn set_event_threshold(&mut self, weight: f32) -> &mut Self {
        if weight.is_finite() {
            self.event_threshold = weight.clamp(0.0, 1.0);
        }
        self
    }

    /// The clip playing on `layer` as of the last update (requests made since not counted).
    pub fn current(&self, layer: usize) -> Option<&str> {
        self.now_playing.get(layer)?.as_deref()
    }

    /// The frame shown on `layer` as of the last update.
    pub fn frame(&self, layer: usize) -> Option<f64> {
        self.layers
            .get(layer)?
            .entry
            .as_ref()
            .map(|e| e.head.frame())
    }

    /// The playhead of `layer`'s clip as of the last update: frames since it started,
    /// unwrapped (past its length after a loop).
    pub fn time(&self, layer: usize) -> Option<f64> {
        self.layers.get(layer)?.entry.as_ref().map(|e| e.head.time)
    }

    /// Whether `layer` has clips queued.
    pub fn has_queued(&self, layer: usize) -> bool {
        self.layers.get(layer).is_some_and(|l| !l.queue.is_empty())
            || self
                .requests
                .iter()
                .any(|r| matches!(r, Request::Queue { layer: l, .. } if *l == layer))
    }

    /// Whether `layer` is in a cross-fade.
    pub fn is_mixing(&self, layer: usize) -> bool {
        self.layers
            .get(layer)
            .and_then(|l| l.entry.as_ref())
            .is_some_and(|e| e.from.is_some())
    }
}

/// One layer of a [`ClipPlayer`], to change.
pub struct LayerControl<'a> {
    player: &'a mut ClipPlayer,
    index: usize,
}

impl LayerControl<'_> {
    /// Plays `clip` now, cross-fading over the document's mix for the pair.
    pub fn play(&mut self, clip: impl Into<String>) -> &mut Self {
        let (layer, clip) = (self.index, clip.into());
        self.player.request(Request::Play {
            layer,
            clip,
            mix: None,
        });
        self
    }

    /// Cross-fades to `clip` over `seconds` (negative or non-finite: refused, the table's mix).
    pub fn crossfade(&mut self, clip: impl Into<String>, seconds: f32) -> &mut Self {
        let (layer, clip) = (self.index, clip.into());
        let mix = mix_seconds(seconds);
        self.player
            .requests
            .push(Request::Play { layer, clip, mix });
        self
    }

    /// Plays `clip` when the current one ends.
    pub fn queue(&mut self, clip: impl Into<String>) -> &mut Self {
        let (layer, clip) = (self.index, clip.into());
        let request = Request::Queue {
            layer,
            clip,
            delay: None,
            mix: None,
        };
        self.player.request(request);
        self
    }

    /// Plays `clip` when the current one ends, cross-fading over `seconds` (refused when
    /// negative or not finite: the table's mix).
    pub fn queue_crossfade(&mut self, clip: impl Into<String>, seconds: f32) -> &mut Self {
        let (layer, clip) = (self.index, clip.into());
        let request = Request::Queue {
            layer,
            clip,
            delay: None,
            mix: mix_seconds(seconds),
        };
        self.player.request(request);
        self
    }

    /// Plays `clip` `seconds` after the clip before it started.
    pub fn queue_after(&mut self, clip: impl Into<String>, seconds: f32) -> &mut Self {
        let (layer, clip) = (self.index, clip.into());
        let delay = mix_seconds(seconds).or(Some(0.0));
        let request = Request::Queue {
            layer,
            clip,
            delay,
            mix: None,
        };
        self.player.request(request);
        self
    }

    /// Fades this layer out over `seconds` (0: at once) and empties its queue.
    pub fn stop(&mut self, seconds: f32) -> &mut Self {
        let mix = mix_seconds(seconds).unwrap_or(0.0);
        self.player.request(Request::Stop {
            layer: self.index,
            mix,
        });
        self
    }

    /// Moves this layer's clip to `frame` without firing events.
    pub fn seek(&mut self, frame: f32) -> &mut Self {
        if frame.is_finite() {
            self.player.request(Request::Seek {
                layer: self.index,
                frame,
            });
        }
        self
    }

    /// How much this layer counts over the ones below, clamped to `0..=1` (NaN: 0).
    pub fn set_weight(&mut self, weight: f32) -> &mut Self {
        if !(0.0..=1.0).contains(&weight) {
            log::warn!("ClipPlayer: layer weight {weight} clamped to 0..=1");
        }
        let weight = if weight.is_nan() {
            0.0
        } else {
            weight.clamp(0.0, 1.0)
        };
        self.player.layers[self.index].weight = weight;
        self
    }

    /// Limits this layer to the shapes with these names (and nothing else of the rig).
    pub fn set_mask<S: Into<String>>(&mut self, shapes: impl IntoIterator<Item = S>) -> &mut Self {
        self.player.layers[self.index].mask = Some(shapes.into_iter().map(Into::into).collect());
        self
    }

    /// Lets this layer affect every shape again.
    pub fn clear_mask(&mut self) -> &mut Self {
        self.player.layers[self.index].mask = None;
        self
    }
}

/// Most requests kept between two updates (a player whose scene never loads drops the oldest).
const MAX_REQUESTS: usize = 256;

impl ClipPlayer {
    fn request(&mut self, request: Request) {
        if self.requests.len() >= MAX_REQUESTS {
            self.requests.remove(0);
        }
        self.requests.push(request);
    }
}

/// A mix length a game gives: finite and not negative, else refused with a warning.
fn mix_seconds(seconds: f32) -> Option<f32> {
    if seconds.is_finite() && seconds >= 0.0 {
        Some(seconds)
    } else {
        log::warn!(
            "ClipPlayer: mix of {seconds} s refused (must be finite and >= 0); the table's mix"
        );
        None
    }
}

/// A player's last pose and the events it crossed, between [`pose_players`] (which computes
/// them for every character at once, on all threads) and [`write_poses`] (which shows them).
#[derive(Component, Debug, Default, Clone)]
pub struct ClipPose {
    numbers: Vec<f32>,
    events: Vec<ClipEvent>,
    tree: posed::PoseTree,
    scratch: pose::Scratch,
}

/// The hierarchy as [`pose_players`] reads it: parents, children, and whether it changed.
type Hierarchy<'w, 's> = (
    Query<'w, 's, &'static ChildOf>,
    Query<'w, 's, &'static Children>,
    Query<'w, 's, (Entity, &'static ChildOf), Changed<ChildOf>>,
    RemovedComponents<'w, 's, ChildOf>,
);

/// Advances every [`ClipPlayer`], blends its pose and composes its shapes' transforms
/// ([`posed`]), characters in parallel.
pub(crate) fn pose_players(
    settings: Res<crate::KeyframeSettings>,
    real: Res<Time<Real>>,
    virt: Res<Time<Virtual>>,
    mut roots: Query<(Entity, &mut ClipPlayer, Ref<Clips>, &mut ClipPose)>,
    (parents, children, moved, mut unparented): Hierarchy,
    (locals, globals): (Query<&'static Transform>, Query<&'static GlobalTransform>),
) {
    let dt = match settings.time_source {
        crate::TimeSource::Real => real.delta_secs_f64(),
        crate::TimeSource::Virtual => virt.delta_secs_f64(),
    };
    let subframe = settings.subframe;
    // Entities whose parent or children changed this update: a walk through one is made again.
    let touched: std::collections::HashSet<Entity> = (moved.iter())
        .flat_map(|(e, parent)| [e, parent.parent()])
        .chain(unparented.read())
        .collect();
    roots
        .par_iter_mut()
        .for_each(|(root, mut player, clips, mut pose)| {
            let library = &clips.library;
            let added = player.is_added();
            let player = &mut *player;
            let address = Arc::as_ptr(library) as usize;
            if player.library != address {
                // Another document (a hot reload): what plays is found again by name.
                relink(player, library);
                player.library = address;
            }
            apply_requests(player, library);
            let step = if player.paused {
                0.0
            } else {
                dt * f64::from(player.speed)
            };
            advance(player, library, root, step, &mut pose.events);
            name_what_plays(player, library);
            let pose = &mut *pose;
            pose_of(
                player,
                library,
                library.layout(),
                subframe,
                &mut pose.numbers,
                &mut pose.scratch,
            );
            // A new player (or one put back), a reloaded document or a moved shape: walk anew.
            if added || clips.is_changed() || pose.tree.touches(&touched) {
                let lookups = posed::Lookups {
                    locals: &locals,
                    parents: &parents,
                    children: &children,
                };
                pose.tree.rebuild(&clips, pose.numbers.len(), &lookups);
            }
            pose.tree.find_due(library.layout(), &pose.numbers);
            posed::compose(
                &mut pose.tree,
                library.layout(),
                &pose.numbers,
                |e| locals.get(e).ok().copied(),
                |e| globals.get(e).ok().copied(),
            );
        });
}

/// Keeps [`ClipPlayer::current`] up to date, naming anew only what changed (no strings made per
/// character per frame).
fn name_what_plays(player: &mut ClipPlayer, library: &ClipLibrary) {
    let now = |l: &Layer| {
        l.entry
            .as_ref()
            .map(|e| library.clips[e.clip].name.as_str())
    };
    let same = player.now_playing.len() == player.layers.len()
        && player
            .layers
            .iter()
            .zip(&player.now_playing)
            .all(|(l, n)| now(l) == n.as_deref());
    if !same {
        player.now_playing = player
            .layers
            .iter()
            .map(|l| now(l).map(str::to_owned))
            .collect();
    }
}

/// Shows every player's pose on its shapes (what is not a transform: those were written with
/// the world transforms, [`write_posed_transforms`], but for a walk made anew this update,
/// [`posed::name_and_place`]) and fires the events it crossed.
pub(crate) fn write_poses(
    world: &mut World,
    roots: &mut QueryState<(Entity, &mut ClipPose, &Clips)>,
    mut jobs: Local<Vec<(Entity, Arc<ClipLibrary>)>>,
    mut fresh: Local<Vec<Entity>>,
) {
    let mut events: Vec<ClipEvent> = Vec::new();
    let mut carried: Vec<Entity> = Vec::new();
    jobs.clear();
    fresh.clear();
    for (root, mut pose, clips) in roots.iter_mut(world) {
        events.append(&mut pose.events);
        carried.extend_from_slice(&pose.tree.carried);
        if !pose.tree.due.is_empty() {
            jobs.push((root, clips.library.clone()));
        }
        if pose.tree.fresh {
            fresh.push(root);
        }
    }
    for &root in fresh.iter() {
        let Some(mut pose) = world.get_mut::<ClipPose>(root) else {
            continue;
        };
        let mut tree = std::mem::take(&mut pose.tree);
        posed::name_and_place(world, root, &mut tree);
        if let Some(mut pose) = world.get_mut::<ClipPose>(root) {
            pose.tree = tree;
        }
    }
    // What the players do not pose under their shapes is carried by Bevy's propagation.
    for e in carried {
        if let Some(mut t) = world.get_mut::<Transform>(e) {
            t.set_changed();
        }
    }
    for (root, library) in jobs.drain(..) {
        let Some(mut pose) = world.get_mut::<ClipPose>(root) else {
            continue;
        };
        let numbers = std::mem::take(&mut pose.numbers);
        let writes = std::mem::take(&mut pose.tree.due);
        let layout = library.layout();
        if numbers.len() == layout.setup.len() {
            let mut current: Option<EntityWorldMut> = None;
            for &(shape, place) in &writes {
                if current.as_ref().is_none_or(|e| e.id() != shape) {
                    current = world.get_entity_mut(shape).ok();
                }
                if let (Some(e), Some(place)) = (&mut current, layout.places.get(place))
                    && let Some(values) = numbers.get(place.offset..place.offset + place.len)
                {
                    (place.write)(e, values);
                }
            }
        }
        if let Some(mut pose) = world.get_mut::<ClipPose>(root) {
            pose.numbers = numbers;
            pose.tree.due = writes;
        }
    }
    for event in events {
        world.trigger(event);
    }
}

/// Points every entry and queued clip at `library`'s clip of the same name, dropping those it
/// no longer has.
fn relink(player: &mut ClipPlayer, library: &ClipLibrary) {
    fn entry(e: Entry, library: &ClipLibrary) -> Option<Entry> {
        let clip = library.clip(&e.name)?;
        let from = e.from.and_then(|f| entry(*f, library)).map(Box::new);
        let c = &library.clips[clip];
        let mut head = e.head;
        head.length = c.frames.max(1);
        head.looping = c.looping;
        Some(Entry {
            clip,
            from,
            head,
            ..e
        })
    }
    for layer in &mut player.layers {
        layer.entry = layer.entry.take().and_then(|e| entry(e, library));
        layer.queue = std::mem::take(&mut layer.queue)
            .into_iter()
            .filter_map(|q| {
                Some(Queued {
                    clip: library.clip(&q.name)?,
                    ..q
                })
            })
            .collect();
    }
}

fn apply_requests(player: &mut ClipPlayer, library: &ClipLibrary) {
    let requests = std::mem::take(&mut player.requests);
    for request in requests {
        let find = |name: &str| {
            let found = library.clip(name);
            if found.is_none() {
                let known: Vec<&str> = library.clips.iter().map(|c| c.name.as_str()).collect();
                log::warn!(
                    "ClipPlayer: no clip {name:?} (the document has {known:?}); kept the current clip"
                );
            }
            found
        };
        match request {
            Request::Play { layer, clip, mix } => {
                let Some(clip) = find(&clip) else { continue };
                let l = &mut player.layers[layer];
                l.queue.clear();
                // The clip already playing plays on (Bevy's `AnimationPlayer::play`), so a game
                // may ask for it every frame.
                let playing = l.entry.as_ref().is_some_and(|e| e.clip == clip);
                if playing && l.stopping.is_none() {
                    continue;
                }
                l.stopping = None;
                start(l, library, clip, mix);
            }
            Request::Queue {
                layer,
                clip,
                delay,
                mix,
            } => {
                let Some(clip) = find(&clip) else { continue };
                let l = &mut player.layers[layer];
                if l.entry.is_none() && l.queue.is_empty() {
                    start(l, library, clip, mix);
                } else {
                    let name = library.clips[clip].name.clone();
                    l.queue.push_back(Queued {
                        clip,
                        name,
                        delay,
                        mix,
                    });
                }
            }
            Request::Stop { layer, mix } => {
                let l = &mut player.layers[layer];
                l.queue.clear();
                if mix <= 0.0 {
                    l.entry = None;
                } else if l.entry.is_some() {
                    l.stopping = Some((mix, 0.0));
                }
            }
            Request::Seek { layer, frame } => {
                if let Some(e) = &mut player.layers[layer].entry {
                    e.head.seek(f64::from(frame));
                }
            }
        }
    }
}

/// Starts `clip` on `layer`, fading from what plays there over `mix` (else the table's).
fn start(layer: &mut Layer, library: &ClipLibrary, clip: usize, mix: Option<f32>) {
    let mut entry = Entry::new(library, clip);
    if let Some(old) = layer.entry.take() {
        let seconds = mix.unwrap_or_else(|| {
            library
                .mixes
                .seconds(&library.clips[old.clip].name, &library.clips[clip].name)
        });
        if seconds > 0.0 {
            entry.mix = seconds;
            entry.from = Some(Box::new(old));
        }
    }
    layer.entry = Some(entry);
}

/// Moves every layer's playheads by `seconds` (times the speed already), collecting events.
fn advance(
    player: &mut ClipPlayer,
    library: &ClipLibrary,
    root: Entity,
    seconds: f64,
    events: &mut Vec<ClipEvent>,
) {
    let fps = f64::from(library.fps.max(1));
    let threshold = player.event_threshold;
    for (index, layer) in player.layers.iter_mut().enumerate() {
        if let Some((length, done)) = &mut layer.stopping {
            *done += seconds.abs() as f32;
            if *done >= *length {
                layer.entry = None;
                layer.stopping = None;
            }
        }
        let Some(entry) = &mut layer.entry else {
            continue;
        };
        step_entry(
            entry, library, root, index, seconds, fps, threshold, true, events,
        );
        // What is queued starts when the entry ends (or its loop does), or after its delay.
        if let Some(next) = layer.queue.front() {
            let ready = match next.delay {
                Some(delay) => entry.played >= delay,
                None => {
                    let c = &library.clips[entry.clip];
                    entry.head.ended() || (c.looping && entry.head.time >= f64::from(c.frames))
                }
            };
            if ready && let Some(next) = layer.queue.pop_front() {
                start(layer, library, next.clip, next.mix);
                if let Some(entry) = &mut layer.entry {
                    step_entry(
                        entry, library, root, index, 0.0, fps, threshold, true, events,
                    );
                }
            }
        }
    }
}

/// Steps one entry and the ones fading under it; `fires`: its events count.
#[allow(clippy::too_many_arguments)]
fn step_entry(
    entry: &mut Entry,
    library: &ClipLibrary,
    root: Entity,
    layer: usize,
    seconds: f64,
    fps: f64,
    threshold: f32,
    fires: bool,
    events: &mut Vec<ClipEvent>,
) {
    // A clip shows frame 0 (and fires its keys there) on the update it starts; the fade into it
    // starts there too.
    let alpha = entry.alpha();
    if let Some(from) = &mut entry.from {
        // A clip fading out plays on, and fires while the mix is below the threshold.
        let fires = fires && alpha < threshold;
        step_entry(
            from, library, root, layer, seconds, fps, threshold, fires, events,
        );
    }
    let seconds = if entry.started { seconds } else { 0.0 };
    entry.started = true;
    entry.mixed += seconds.abs() as f32;
    if entry.from.is_some() && entry.mixed >= entry.mix {
        entry.from = None;
    }
    entry.played += seconds.abs() as f32;
    let clip = &library.clips[entry.clip];
    let frames = &library.layout().event_frames[entry.clip];
    let mut crossed = Vec::new();
    if entry.head.step(seconds * fps, frames, &mut crossed) {
        log::warn!(
            "ClipPlayer: one update crossed more than {} events of {:?}; the rest were dropped",
            playhead::MAX_EVENTS_PER_STEP,
            clip.name
        );
    }
    if fires {
        events.extend(crossed.into_iter().map(|i| {
            let key = &clip.events[i];
            ClipEvent {
                entity: root,
                clip: clip.name.clone(),
                layer,
                name: key.name.clone(),
                frame: key.frame,
                payload: key.payload.clone(),
            }
        }));
    }
}

/// The blended pose of every layer over the setup pose, flat as `layout` lays it out, into `pose`.
fn pose_of(
    player: &ClipPlayer,
    library: &ClipLibrary,
    layout: &Layout,
    subframe: bool,
    pose: &mut Vec<f32>,
    scratch: &mut pose::Scratch,
) {
    pose.clear();
    pose.extend_from_slice(&layout.setup);
    let mut over = std::mem::take(&mut scratch.over);
    over.resize(pose.len(), 0.0);
    for (index, layer) in player.layers.iter().enumerate() {
        let Some(entry) = &layer.entry else { continue };
        let mut weight = if index == 0 { 1.0 } else { layer.weight };
        if let Some((length, done)) = layer.stopping {
            weight *= 1.0 - (done / length).clamp(0.0, 1.0);
        }
        let mask: Option<Vec<bool>> = layer.mask.as_ref().map(|names| {
            library
                .names
                .iter()
                .map(|n| names.iter().any(|m| m == n))
                .collect()
        });
        layout.entry_pose(entry, pose, subframe, player.switch, &mut over, scratch);
        if weight >= 1.0 && mask.is_none() {
            // All of it: the layer's pose is the pose.
            std::mem::swap(pose, &mut over);
        } else {
            layout.mix_over(pose, &over, weight, player.switch, mask.as_deref());
        }
    }
    scratch.over = over;
}
