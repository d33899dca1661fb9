//! # inbetween_keyframes
//!
//! Keyframe animation for Bevy as plain components: one track per animated channel, a playback clock resource,
//! and two system sets in `PostUpdate`. A game uses [`KeyframePlugin`] alone; the Inbetween editor builds its
//! timeline on the same API.
//!
//! * [`track`]: [`Track<T>`], keys sorted by frame in one `Vec` ([`Key`]: frame, value, [`Timing`]), edited through
//!   methods that validate and return `Result`, sampled in O(log k), or O(1) during playback. Keys leaving with
//!   [`Timing::Bezier`] follow the graph editor's curves ([`Key::handles`], [`HandleKind`]), edited with
//!   [`Track::move_handle`], [`Track::set_handle_kind`], [`Track::set_component`] or, for any channel,
//!   [`TrackSet::edit_graph`].
//! * [`channels`]: the components [`TranslationTrack`] (with a [`PathKind`] and a [`TranslationTiming`]: by key
//!   times, constant speed, or a speed graph), [`RotationTrack`], [`ScaleTrack`], [`VerticesTrack`], [`FillTrack`].
//! * [`clock`]: [`KeyframeClock`], frame rate 1 to 240, playhead, play/pause, [`LoopMode`], [`FrameRange`].
//!
//! ## Frames and time
//! Key frames are `u32` frame numbers at the clock's frame rate; the clock's playhead is in seconds (`f64`) and
//! advances with Bevy's real time (`Time<Real>`, or `Time<Virtual>` by [`KeyframeSettings::time_source`]). By
//! default tracks are sampled at whole frames, so the animation steps at its own frame rate whatever the display
//! rate; [`KeyframeSettings::subframe`] samples in between. What is sampled depends only on the playhead time.
//!
//! ## Schedule
//! In `PostUpdate`: [`KeyframeSystems::Advance`] (the clock) then [`KeyframeSystems::Sample`] (tracks write the
//! local `Transform`, and with the `shapes` feature `Shape::Quad` vertices and `Fill`), before Bevy's
//! `TransformSystems::Propagate` (so tracks on children compose through the hierarchy) and before
//! `inbetween_shapes::ShapesSystems::Sync`. Both sets are in Bevy's `AnimationSystems`;
//! `inbetween_ik` solves after that set, so IK always sees this frame's sampled pose.
//!
//! A track writes its channel only when the sampled frame changed, the track changed, or
//! [`KeyframeClock::request_resample`] was called, so while the clock is paused the editor (or a game) can move
//! an animated shape by hand and the pose stays until the playhead moves.
//!
//! ## Example: a game that plays an animation
//! ```no_run
//! use bevy::prelude::*;
//! use inbetween_keyframes::prelude::*;
//!
//! fn setup(mut commands: Commands, mut clock: ResMut<KeyframeClock>) -> Result {
//!     clock.set_fps(24)?;
//!     clock.set_range(0, 48)?;
//!     clock.set_loop_mode(LoopMode::PingPong);
//!     clock.play();
//!
//!     let slide = TranslationTrack::from_positions([
//!         (0, Vec2::ZERO, Timing::Ease(EaseFunction::CubicInOut)),
//!         (24, Vec2::new(200.0, 50.0), Timing::Linear),
//!         (48, Vec2::new(0.0, 100.0), Timing::Linear),
//!     ])?
//!     .with_path_kind(PathKind::CatmullRom(CatmullRomParam::Centripetal))?;
//!     let spin = RotationTrack(Track::from_keys([
//!         Key::linear(0, 0.0),
//!         Key::linear(48, std::f32::consts::TAU), // one full turn
//!     ])?);
//!     let pulse = ScaleTrack(Track::from_keys([
//!         Key::new(0, Vec2::ONE, Timing::SineBlend),
//!         Key::linear(24, Vec2::splat(1.5)),
//!         Key::linear(48, Vec2::ONE),
//!     ])?);
//!     let parent = commands.spawn((Transform::default(), slide, spin, pulse)).id();
//!     // A child's track composes with its parent's through the hierarchy.
//!     commands.spawn((
//!         Transform::default(),
//!         ChildOf(parent),
//!         RotationTrack(Track::from_keys([Key::linear(0, 0.0), Key::linear(12, -1.0)])?),
//!     ));
//!     Ok(())
//! }
//!
//! App::new()
//!     .add_plugins((MinimalPlugins, TransformPlugin, KeyframePlugin))
//!     .add_systems(Startup, setup)
//!     .run();
//! ```

// `!(x > y)` is used on purpose: it is true for NaN, which routes NaN to the documented result.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod channels;
pub mod clock;
pub mod draw_order;
pub mod error;
pub mod image_swap;
pub mod opacity;
pub mod player;
pub mod registry;
pub mod track;
pub mod track_set;

pub use channels::{
    ARC_LENGTH_ACCURACY, FillTrack, RotationTrack, ScaleTrack, TranslationTiming, TranslationTrack,
    TranslationTrackData, VerticesTrack,
};
pub use clock::{FPS_RANGE, FrameRange, KeyframeClock, KeyframeClockData, LoopMode, fps_from_f64};
pub use draw_order::{DrawOrderSpec, DrawOrderTrack};
pub use error::KeyframeError;
pub use image_swap::{ImageSpec, ImageTrack};
pub use opacity::{OpacitySpec, OpacityTrack};
pub use registry::{ChannelEntry, RegisterChannel, Sampled};
pub use track::{
    GraphKey, HandleSet, Key, KeyRecord, MAX_HANDLE_OFFSET, PathHandles, Segment, Track,
    TrackValue, timing_is_finite,
};
pub use track_set::{
    AnyTrack, ChannelTrack, GraphEdit, NumberKey, Pose, TrackData, TrackSet, unwrap_near,
};

pub use inbetween_curves::{
    CatmullRomParam, Channel, ChannelInfo, ChannelSpec, Continuity, CubicBezierTiming, Handle,
    HandleKind, KeySides, PathKey, PathKind, Side, SpeedKey, SpeedProfile, Srgba, Timing,
};

/// `use inbetween_keyframes::prelude::*;`: the components, the clock, the plugin, and the curve types keys use.
pub mod prelude {
    #[doc(hidden)]
    pub use crate::{
        CatmullRomParam, CubicBezierTiming, FillTrack, FrameRange, Key, KeyframeClock,
        KeyframeError, KeyframePlugin, KeyframeSettings, KeyframeSystems, LoopMode, OpacityTrack,
        PathKey, PathKind, RegisterChannel, RotationTrack, ScaleTrack, SpeedKey, SpeedProfile,
        Srgba, TimeSource, Timing, Track, TranslationTiming, TranslationTrack, VerticesTrack,
    };
    #[doc(hidden)]
    pub use bevy_math::curve::EaseFunction;
}

use bevy::ecs::change_detection::ContiguousMut;
use bevy::prelude::*;
use bevy::time::Real;

/// System sets of [`KeyframePlugin`], chained in this order.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum KeyframeSystems {
    /// Runs in `PostUpdate`: advances [`KeyframeClock`] by the frame's time (if
    /// [`KeyframeSettings::auto_advance`] and playing).
    Advance,
    /// Runs in `PostUpdate` after `Advance`, inside Bevy's `AnimationSystems` (so before IK, which
    /// runs after that set), before `TransformSystems::Propagate` and
    /// `ShapesSystems::Sync`: tracks write local `Transform`s (and shapes' vertices and fills). The systems
    /// iterate on one thread.
    Sample,
    /// Runs in `PostUpdate` after `Sample`, in the same sets: every [`player::ClipPlayer`]
    /// advances, fires its events and writes its blended pose on its shapes (which `Sample`
    /// leaves to it), their world transforms included ([`player::PosedBy`]).
    Play,
}

/// Which Bevy clock drives playback.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Reflect)]
#[reflect(Default, Debug, PartialEq, Clone)]
pub enum TimeSource {
    /// `Time<Real>`: wall-clock time, never clamped, so a slow frame skips ahead.
    #[default]
    Real,
    /// `Time<Virtual>`: follows the game's pause and speed (note Bevy clamps its delta, 250 ms by default).
    Virtual,
}

/// Settings of [`KeyframePlugin`].
#[derive(Resource, Debug, Clone, PartialEq, Reflect)]
#[reflect(Resource, Default, Debug, PartialEq, Clone)]
pub struct KeyframeSettings {
    /// Advance the clock from Bevy's time each update (default true). The editor may turn it off and drive the
    /// clock itself (seek, step, `advance`).
    pub auto_advance: bool,
    /// Sample at fractional frames instead of whole frames (default false: the animation steps at its fps).
    pub subframe: bool,
    /// Which Bevy clock to advance from (default real time).
    pub time_source: TimeSource,
}

impl Default for KeyframeSettings {
    fn default() -> Self {
        Self {
            auto_advance: true,
            subframe: false,
            time_source: TimeSource::Real,
        }
    }
}

impl KeyframeSettings {
    /// Run condition: true when the clock advances by itself.
    pub fn auto_advances(settings: Res<Self>) -> bool {
        settings.auto_advance
    }
}

/// Adds [`KeyframeClock`] and [`KeyframeSettings`] (unless already present), the [`KeyframeSystems`] sets and
/// the sampling systems.
pub struct KeyframePlugin;

impl Plugin for KeyframePlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<KeyframeClock>()
            .init_resource::<KeyframeSettings>()
            .register_type::<KeyframeClock>()
            .register_type::<KeyframeSettings>()
            .configure_sets(
                PostUpdate,
                (
                    KeyframeSystems::Advance,
                    KeyframeSystems::Sample,
                    KeyframeSystems::Play,
                )
                    .chain()
                    // Bevy's animation set, so IK (and anything else posing joints) orders itself
                    // after sampling without depending on this crate.
                    .in_set(bevy::app::AnimationSystems)
                    .before(bevy::transform::TransformSystems::Propagate),
            )
            .add_systems(
                PostUpdate,
                advance_clock
                    .in_set(KeyframeSystems::Advance)
                    .run_if(KeyframeSettings::auto_advances),
            )
            .add_systems(
                PostUpdate,
                sample_transforms.in_set(KeyframeSystems::Sample),
            )
            .add_systems(
                PostUpdate,
                (
                    player::pose_players,
                    player::write_posed_transforms,
                    player::write_poses,
                )
                    .chain()
                    .in_set(KeyframeSystems::Play),
            );
        #[cfg(feature = "shapes")]
        app.configure_sets(
            PostUpdate,
            KeyframeSystems::Play.before(inbetween_shapes::ShapesSystems::Sync),
        );
        // Every registered channel's reflection and sampling (translation,
        // rotation and scale are sampled together above).
        for entry in registry::entries() {
            registry::install(app, entry);
        }
    }
}

/// Advances a playing clock by the frame's delta. The frame playback starts on does not
/// advance: its delta is the time since the frame before, which in an app that waits for input
/// (the editor, idle) can be seconds of not playing.
fn advance_clock(
    mut clock: ResMut<KeyframeClock>,
    settings: Res<KeyframeSettings>,
    real: Res<Time<Real>>,
    virt: Res<Time<Virtual>>,
    mut was_playing: Local<bool>,
) {
    let started = !*was_playing;
    *was_playing = clock.is_playing();
    if !clock.is_playing() || started {
        return;
    }
    let dt = match settings.time_source {
        TimeSource::Real => real.delta_secs_f64(),
        TimeSource::Virtual => virt.delta_secs_f64(),
    };
    clock.advance(dt);
}

/// The sampled frame and resample generation last written; a track writes when this changes or it changed.
pub(crate) type Stamp = Option<(u32, u64)>;

pub(crate) fn stamp(
    clock: &KeyframeClock,
    settings: &KeyframeSettings,
    last: &mut Stamp,
) -> (f32, bool) {
    let frame = clock.sample_frame(settings.subframe);
    let now = Some((frame.to_bits(), clock.resample_generation()));
    let all = *last != now;
    *last = now;
    (frame, all)
}

/// Entities per batch in [`sample_transforms`]: each batch first touches the keys it will read (see
/// [`Track::warm`]), then samples.
const BATCH: usize = 32;

fn sample_transforms(
    clock: Res<KeyframeClock>,
    settings: Res<KeyframeSettings>,
    mut last: Local<Stamp>,
    mut query: Query<
        (
            &mut Transform,
            Option<&mut TranslationTrack>,
            Option<&mut RotationTrack>,
            Option<&mut ScaleTrack>,
        ),
        (
            Or<(
                With<TranslationTrack>,
                With<RotationTrack>,
                With<ScaleTrack>,
            )>,
            // A clip player's shapes are its own to pose.
            Without<player::PosedBy>,
        ),
    >,
) {
    let (frame, all) = stamp(&clock, &settings, &mut last);
    let write = |(mut transform, mut translation, mut rotation, mut scale): (
        Mut<Transform>,
        Option<Mut<TranslationTrack>>,
        Option<Mut<RotationTrack>>,
        Option<Mut<ScaleTrack>>,
    )| {
        // Sampling updates each track's playback copy of its segment; that is not an edit, so it bypasses
        // change detection (the editor watches tracks for edits).
        let next = pose(
            &transform,
            frame,
            translation.as_mut().map(|t| t.bypass_change_detection()),
            rotation.as_mut().map(|t| t.bypass_change_detection()),
            scale.as_mut().map(|t| t.bypass_change_detection()),
        );
        transform.set_if_neq(next);
    };
    if !all {
        // Same frame as last time: only tracks that changed (or were just added) write.
        for item in &mut query {
            if item.1.as_ref().is_some_and(|t| t.is_changed())
                || item.2.as_ref().is_some_and(|t| t.is_changed())
                || item.3.as_ref().is_some_and(|t| t.is_changed())
            {
                write(item);
            }
        }
        return;
    }
    // Each track's keys are a heap block of their own, read when the playhead enters a new segment: touching
    // a batch's keys first lets those cache misses overlap (about 2x faster at 100k entities). Sequential on
    // purpose: the batching needs the table's rows in order.
    if let Ok(tables) = query.contiguous_iter_mut() {
        // Whole table columns as slices: no per-entity `Mut` to build, and the columns stream in order.
        for (transforms, translation, rotation, scale) in tables {
            let (transforms, mut ticks) = ContiguousMut::bypass_change_detection_split(transforms);
            let this_run = ticks.this_run();
            let mut translation =
                translation.map(|c| ContiguousMut::bypass_change_detection_split(c).0);
            let mut rotation = rotation.map(|c| ContiguousMut::bypass_change_detection_split(c).0);
            let mut scale = scale.map(|c| ContiguousMut::bypass_change_detection_split(c).0);
            let n = transforms.len();
            let mut start = 0;
            while start < n {
                let end = (start + BATCH).min(n);
                {
                    // First where the batch's misses are, then only the loads, back to back.
                    static ZERO: u32 = 0;
                    let mut refs = [&ZERO; BATCH * 9];
                    let mut len = 0;
                    for i in start..end {
                        if let Some(t) = translation.as_deref() {
                            t[i].warm_refs(frame, &mut refs, &mut len);
                        }
                        if let Some(t) = rotation.as_deref() {
                            t[i].warm_refs(frame, &mut refs, &mut len);
                        }
                        if let Some(t) = scale.as_deref() {
                            t[i].warm_refs(frame, &mut refs, &mut len);
                        }
                    }
                    let mut touched = 0u32;
                    for r in &refs[..len] {
                        touched ^= **r;
                    }
                    core::hint::black_box(touched);
                }
                for i in start..end {
                    let next = pose(
                        &transforms[i],
                        frame,
                        translation.as_deref_mut().map(|t| &mut t[i]),
                        rotation.as_deref_mut().map(|t| &mut t[i]),
                        scale.as_deref_mut().map(|t| &mut t[i]),
                    );
                    // As `Mut::set_if_neq`: write and mark changed only when different.
                    if transforms[i] != next {
                        transforms[i] = next;
                        ticks.changed_mut()[i] = this_run;
                        ticks
                            .changed_by_mut()
                            .map(|by| by[i] = core::panic::Location::caller());
                    }
                }
                start = end;
            }
        }
        return;
    }
    let mut batch = Vec::with_capacity(BATCH);
    let mut iter = query.iter_mut();
    loop {
        batch.extend(iter.by_ref().take(BATCH));
        if batch.is_empty() {
            break;
        }
        let mut touched = 0u32;
        for (_, translation, rotation, scale) in &batch {
            touched ^= translation.as_ref().map_or(0, |t| t.warm(frame))
                ^ rotation.as_ref().map_or(0, |t| t.warm(frame))
                ^ scale.as_ref().map_or(0, |t| t.warm(frame));
        }
        core::hint::black_box(touched);
        batch.drain(..).for_each(write);
    }
}

/// The transform with the tracks sampled at `frame` written into it (one path for every iteration above).
#[inline(always)]
fn pose(
    transform: &Transform,
    frame: f32,
    translation: Option<&mut TranslationTrack>,
    rotation: Option<&mut RotationTrack>,
    scale: Option<&mut ScaleTrack>,
) -> Transform {
    with_values(
        transform,
        translation.and_then(|t| t.sample_mut(frame)),
        rotation.and_then(|t| t.sample_mut(frame)),
        scale.and_then(|t| t.sample_mut(frame)),
    )
}

/// A shape's local transform at `frame` from its translation, rotation and scale tracks (each
/// absent or keyless channel keeps `transform`'s own value): what the sampler writes at that
/// frame, for a caller that reads tracks without playing them (the editor's motion paths).
pub fn transform_at(
    transform: &Transform,
    frame: f32,
    translation: Option<&TranslationTrack>,
    rotation: Option<&RotationTrack>,
    scale: Option<&ScaleTrack>,
) -> Transform {
    with_values(
        transform,
        translation.and_then(|t| t.sample(frame)),
        rotation.and_then(|t| t.sample(frame)),
        scale.and_then(|t| t.sample(frame)),
    )
}

/// `transform` with the sampled values written into it: the translation's x and y, a rotation
/// about z, the scale's x and y (z, and a channel without a value, kept).
#[inline(always)]
fn with_values(
    transform: &Transform,
    translation: Option<Vec2>,
    rotation: Option<f32>,
    scale: Option<Vec2>,
) -> Transform {
    let mut next = *transform;
    if let Some(p) = translation {
        next.translation.x = p.x;
        next.translation.y = p.y;
    }
    if let Some(a) = rotation {
        next.rotation = Quat::from_rotation_z(a);
    }
    if let Some(s) = scale {
        next.scale.x = s.x;
        next.scale.y = s.y;
    }
    next
}

#[cfg(test)]
mod graph_tests;
#[cfg(test)]
mod tests;
