//! The opacity channel: a multiplier on a shape's fill alpha, keyed like any value (linear,
//! eased or on Bezier graph curves), default 1. Written in the file as
//! `Opacity(shape: 1, keys: [(0, 1.0), (12, 0.25)])`, each value in `0..=1`; played into
//! `inbetween_shapes::Opacity` (feature `shapes`).

use bevy::ecs::lifecycle::HookContext;
use bevy::ecs::world::DeferredWorld;
#[cfg(feature = "shapes")]
use bevy::ecs::world::EntityRef;
use bevy::prelude::*;
use inbetween_curves::{Channel, ChannelSpec, ValueKind};
use serde::{Deserialize, Serialize};

use crate::track::Track;
use crate::track_set::ChannelTrack;

/// The file's and the editor's half.
pub struct OpacitySpec;

impl ChannelSpec for OpacitySpec {
    const CHANNEL: Channel = Channel::new(5, "Opacity");
    const KIND: ValueKind = ValueKind::Scalar;
    const RANGE: Option<[f32; 2]> = Some([0.0, 1.0]);
    const LABEL: &'static str = "Opacity";
    const COLOURS: &'static [[u8; 3]] = &[[230, 230, 230]];
    const DEFAULT: &'static [f32] = &[1.0];
}

/// Opacity keys, each in `0..=1`. Taking the track off a shape shows it opaque again (a
/// document stores no opacity but its keys).
#[derive(
    Component, Debug, Clone, PartialEq, Default, Serialize, Deserialize, Deref, DerefMut, Reflect,
)]
#[reflect(opaque)]
#[reflect(Component, Default, Debug, PartialEq, Clone, Serialize, Deserialize)]
#[serde(transparent)]
#[component(on_remove = show_opaque)]
#[cfg_attr(feature = "shapes", require(inbetween_shapes::Opacity))]
pub struct OpacityTrack(pub Track<f32>);

fn show_opaque(mut world: DeferredWorld, context: HookContext) {
    #[cfg(feature = "shapes")]
    world
        .commands()
        .entity(context.entity)
        .try_remove::<inbetween_shapes::Opacity>();
    #[cfg(not(feature = "shapes"))]
    let _ = (&mut world, context);
}

impl ChannelTrack for OpacityTrack {
    type Spec = OpacitySpec;
    type Value = f32;
    fn track(&self) -> &Track<f32> {
        &self.0
    }
    fn with_track(&self, keys: Track<f32>) -> Self {
        OpacityTrack(keys)
    }
    #[cfg(feature = "shapes")]
    fn current(entity: &EntityRef) -> Option<f32> {
        Some(
            entity
                .get::<inbetween_shapes::Opacity>()
                .map_or(1.0, |o| o.0),
        )
    }
    #[cfg(feature = "shapes")]
    fn write(entity: &mut bevy::ecs::world::EntityWorldMut, value: Self::Value) {
        crate::registry::write_sampled::<Self>(entity, value);
    }
    #[cfg(feature = "shapes")]
    fn install(app: &mut App) {
        crate::registry::add_sampler::<Self>(app);
    }
}

crate::registry::builtin_channel!(OpacityTrack);

#[cfg(feature = "shapes")]
impl crate::registry::Sampled for OpacityTrack {
    type Target = inbetween_shapes::Opacity;
    fn sample_mut(&mut self, frame: f32) -> Option<f32> {
        self.0.sample_mut(frame)
    }
    fn apply(value: f32, target: &mut Mut<inbetween_shapes::Opacity>) {
        target.set_if_neq(inbetween_shapes::Opacity(value.clamp(0.0, 1.0)));
    }
}
