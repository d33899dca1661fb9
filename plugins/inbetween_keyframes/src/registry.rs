//! The channels a process knows, Bevy half: for each, how its component is read off, put on
//! and taken off an entity, made from a file's keys, and played. [`RegisterChannel`] adds a
//! channel (and its file half, [`inbetween_curves::channel::register`]) with one call; each
//! built-in channel submits itself beside its track type ([`builtin_channel!`]), so no list of
//! them is kept by hand.

use std::sync::{LazyLock, RwLock};

use bevy::ecs::change_detection::Tick;
use bevy::ecs::component::Mutable;
use bevy::ecs::world::{EntityRef, EntityWorldMut};
use bevy::prelude::*;
use inbetween_curves::channel::{self, ChannelClash};
use inbetween_curves::{Channel, ChannelInfo};

use crate::error::KeyframeError;
use crate::track_set::{AnyTrack, ChannelTrack, NumberKey, track_from_numbers};
use crate::{KeyframeClock, KeyframeSettings, KeyframeSystems, Stamp, stamp};

/// One registered channel, type-erased.
#[derive(Clone, Copy)]
pub struct ChannelEntry {
    /// The file's and the editor's half.
    pub info: ChannelInfo,
    /// The entity's track of this channel.
    pub read: fn(&EntityRef) -> Option<Box<dyn AnyTrack>>,
    /// Takes the track off an entity.
    pub remove: fn(&mut EntityWorldMut),
    /// A track with no keys.
    pub empty: fn() -> Box<dyn AnyTrack>,
    /// The value the entity shows now, as numbers ([`ChannelTrack::current`]).
    pub current: fn(&EntityRef) -> Option<Vec<f32>>,
    /// The track of a file's keys (refused as [`crate::Track::from_records`] refuses).
    pub from_keys: fn(Vec<NumberKey>) -> Result<Box<dyn AnyTrack>, KeyframeError>,
    /// When the entity's track last changed (sampling does not count).
    pub last_changed: fn(&EntityRef) -> Option<Tick>,
    /// Registers the component's type and adds what plays it.
    pub install: fn(&mut App),
    /// Shows a value, as numbers, on an entity ([`ChannelTrack::write`]).
    pub write: fn(&mut EntityWorldMut, &[f32]),
    /// Shows a value, as numbers, on a local transform, for a channel that is part of one
    /// ([`ChannelTrack::pose_transform`]).
    pub pose_transform: Option<fn(&mut Transform, &[f32])>,
}

impl ChannelEntry {
    /// The entry of `C`.
    pub const fn of<C: ChannelTrack>() -> Self {
        ChannelEntry {
            info: ChannelInfo::of::<C::Spec>(),
            read: |e| {
                e.get::<C>()
                    .map(|t| Box::new(t.clone()) as Box<dyn AnyTrack>)
            },
            remove: |e| {
                e.remove::<C>();
            },
            empty: || Box::new(C::default()),
            current: |e| C::current(e).map(|v| crate::TrackValue::components(&v)),
            from_keys: |keys| Ok(Box::new(track_from_numbers(&C::default(), keys)?)),
            last_changed: |e| e.get_ref::<C>().map(|r| r.last_changed()),
            write: |e, numbers| C::write(e, value_of::<C>(numbers)),
            pose_transform: if C::IN_TRANSFORM {
                Some(|t, numbers| C::pose_transform(t, value_of::<C>(numbers)))
            } else {
                None
            },
            install: |app| {
                app.register_type::<C>();
                C::install(app);
            },
        }
    }
}

/// A channel's value from its numbers.
fn value_of<C: ChannelTrack>(numbers: &[f32]) -> C::Value {
    let mut value = <C::Value as crate::TrackValue>::zero();
    for (i, x) in numbers.iter().enumerate() {
        crate::TrackValue::set_component(&mut value, i, *x);
    }
    value
}

/// [`ChannelTrack::write`] of a channel that is part of the local transform: its
/// [`ChannelTrack::pose_transform`], flagging the `Transform` changed only when it changes.
pub fn write_in_transform<C: ChannelTrack>(entity: &mut EntityWorldMut, value: C::Value) {
    if let Some(mut t) = entity.get_mut::<Transform>() {
        let mut next = *t;
        C::pose_transform(&mut next, value);
        t.set_if_neq(next);
    }
}

inventory::collect!(ChannelEntry);

/// Adds a channel of this crate to every process that links it: its entry here and its spec
/// for the format, which reads files before any app exists. A built-in channel is a file with
/// its component, its `ChannelTrack` impl and this line.
macro_rules! builtin_channel {
    ($track:ty) => {
        inventory::submit! { $crate::registry::ChannelEntry::of::<$track>() }
        inventory::submit! {
            inbetween_curves::channel::KnownChannel(inbetween_curves::ChannelInfo::of::<
                <$track as $crate::ChannelTrack>::Spec,
            >())
        }
    };
}
pub(crate) use builtin_channel;

/// The registered entries, sorted by channel: a list leaked once per registration (a handful
/// per process), so readers take a `&'static` slice without copying or locking for long.
static ENTRIES: LazyLock<RwLock<&'static [ChannelEntry]>> = LazyLock::new(|| {
    let mut list: Vec<ChannelEntry> = inventory::iter::<ChannelEntry>
        .into_iter()
        .copied()
        .collect();
    list.retain(|e| channel::register(e.info).is_ok());
    list.sort_by_key(|e| e.info.channel);
    list.dedup_by_key(|e| e.info.channel);
    RwLock::new(Box::leak(list.into_boxed_slice()))
});

/// Every registered channel's entry, in the canonical order.
pub fn entries() -> &'static [ChannelEntry] {
    *ENTRIES.read().unwrap_or_else(|e| e.into_inner())
}

/// The entry of `channel`.
pub fn entry(channel: Channel) -> Option<&'static ChannelEntry> {
    entries().iter().find(|e| e.info.channel == channel)
}

/// Registers `C` for this process: the format reads and writes its tracks, scenes spawn and
/// collect them, and [`TrackSet`](crate::TrackSet) holds them. Registering it again does
/// nothing; a channel whose name or place another has is refused.
pub fn register<C: ChannelTrack>() -> Result<(), ChannelClash> {
    let new = ChannelEntry::of::<C>();
    if entries().iter().any(|e| e.info == new.info) {
        return Ok(());
    }
    channel::register(new.info)?;
    let mut slot = ENTRIES.write().unwrap_or_else(|e| e.into_inner());
    let mut list = slot.to_vec();
    list.push(new);
    list.sort_by_key(|e| e.info.channel);
    *slot = Box::leak(list.into_boxed_slice());
    Ok(())
}

/// A stamp of `entity`'s tracks that changes whenever one of them is edited, added or removed
/// (sampling does not count): the latest change tick among them, and which channels it has.
pub fn edit_stamp(entity: &EntityRef) -> (u32, u64) {
    let mut latest = 0;
    let mut present = 0u64;
    for (i, e) in entries().iter().enumerate() {
        if let Some(tick) = (e.last_changed)(entity) {
            latest = latest.max(tick.get());
            present |= 1 << (i % 64);
        }
    }
    (latest, present)
}

/// `app.register_channel::<C>()`: the one call that adds a channel to an app.
pub trait RegisterChannel {
    /// Registers `C` ([`register`]) and adds its sampling and reflection to this app (once).
    /// A clash is logged and the channel left out.
    fn register_channel<C: ChannelTrack>(&mut self) -> &mut Self;
}

impl RegisterChannel for App {
    fn register_channel<C: ChannelTrack>(&mut self) -> &mut Self {
        match register::<C>() {
            Ok(()) => install(self, &ChannelEntry::of::<C>()),
            Err(clash) => log::error!("{clash}: not registered"),
        }
        self
    }
}

/// The channels installed in an app.
#[derive(Resource, Default)]
struct Installed(Vec<Channel>);

/// Installs `entry` in `app` unless it already is.
pub(crate) fn install(app: &mut App, entry: &ChannelEntry) {
    let mut installed = app.world_mut().get_resource_or_init::<Installed>();
    if installed.0.contains(&entry.info.channel) {
        return;
    }
    installed.0.push(entry.info.channel);
    (entry.install)(app);
}

/// A channel played by [`sample_channel`]: sampled at the clock's frame and written into a
/// component of the entity.
pub trait Sampled: ChannelTrack + Component<Mutability = Mutable> {
    /// The component the value is written into.
    type Target: Component<Mutability = Mutable>;
    /// The value at `frame` (updating the track's playback cursor).
    fn sample_mut(&mut self, frame: f32) -> Option<Self::Value>;
    /// Writes `value` into `target`, marking it changed only when it changed.
    fn apply(value: Self::Value, target: &mut Mut<Self::Target>);
}

/// [`ChannelTrack::write`] of a [`Sampled`] channel: [`Sampled::apply`] on its target.
pub fn write_sampled<C: Sampled>(entity: &mut EntityWorldMut, value: C::Value) {
    if let Some(mut target) = entity.get_mut::<C::Target>() {
        C::apply(value, &mut target);
    }
}

/// Adds [`sample_channel::<C>`] to the sampling set.
pub fn add_sampler<C: Sampled>(app: &mut App) {
    app.add_systems(
        PostUpdate,
        sample_channel::<C>.in_set(KeyframeSystems::Sample),
    );
}

/// Writes each `C` track's value at the clock's frame into its entity's target, when the frame
/// or the track changed (as the transform sampler does).
pub fn sample_channel<C: Sampled>(
    clock: Res<KeyframeClock>,
    settings: Res<KeyframeSettings>,
    mut last: Local<Stamp>,
    // A clip player's shapes are its own to pose.
    mut query: Query<(&mut C::Target, &mut C), Without<crate::player::PosedBy>>,
) {
    let (frame, all) = stamp(&clock, &settings, &mut last);
    for (mut target, mut track) in &mut query {
        if !all && !track.is_changed() {
            continue;
        }
        // Sampling moves the track's playback cursor; that is not an edit.
        if let Some(v) = track.bypass_change_detection().sample_mut(frame) {
            C::apply(v, &mut target);
        }
    }
}
