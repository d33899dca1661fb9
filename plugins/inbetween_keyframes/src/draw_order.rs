//! The draw-order channel: a shape's depth (`Transform::translation.z`, which the canvas, a game
//! and export all draw back to front by), keyed so that parts reorder mid-animation, as Spine's
//! draw-order keys do: an arm passes behind the body from its key's frame on. Keys hold until the
//! next one (stepped, [`Track::held`]). Written in the file as
//! `DrawOrder(shape: 3, keys: [(0, 2.0), (12, 0.5)])`.

use bevy::ecs::world::EntityRef;
use bevy::prelude::*;
use inbetween_curves::{Channel, ChannelSpec, ValueKind};
use serde::{Deserialize, Serialize};

use crate::track::Track;
use crate::track_set::ChannelTrack;

/// The file's and the editor's half.
pub struct DrawOrderSpec;

impl ChannelSpec for DrawOrderSpec {
    const CHANNEL: Channel = Channel::new(7, "DrawOrder");
    const BLEND: inbetween_curves::Blend = inbetween_curves::Blend::Step;
    const KIND: ValueKind = ValueKind::Scalar;
    const RANGE: Option<[f32; 2]> = Some([-1.0e6, 1.0e6]);
    const LABEL: &'static str = "Draw order";
    const COLOURS: &'static [[u8; 3]] = &[[180, 140, 240]];
}

/// Draw-order keys: the shape's depth from each key's frame on.
#[derive(
    Component, Debug, Clone, PartialEq, Default, Serialize, Deserialize, Deref, DerefMut, Reflect,
)]
#[reflect(opaque)]
#[reflect(Component, Default, Debug, PartialEq, Clone, Serialize, Deserialize)]
#[serde(transparent)]
pub struct DrawOrderTrack(pub Track<f32>);

impl ChannelTrack for DrawOrderTrack {
    type Spec = DrawOrderSpec;
    type Value = f32;
    fn track(&self) -> &Track<f32> {
        &self.0
    }
    fn with_track(&self, keys: Track<f32>) -> Self {
        DrawOrderTrack(keys)
    }
    fn current(entity: &EntityRef) -> Option<f32> {
        entity.get::<Transform>().map(|t| t.translation.z)
    }
    fn write(entity: &mut bevy::ecs::world::EntityWorldMut, value: Self::Value) {
        crate::registry::write_in_transform::<Self>(entity, value);
    }
    const IN_TRANSFORM: bool = true;
    fn pose_transform(t: &mut Transform, depth: f32) {
        if depth.is_finite() {
            t.translation.z = depth;
        }
    }
    fn install(app: &mut App) {
        crate::registry::add_sampler::<Self>(app);
    }
    fn sample_value(&self, frame: f32) -> Option<f32> {
        self.0.held(frame)
    }
    fn graph_editable(&self) -> bool {
        false
    }
}

crate::registry::builtin_channel!(DrawOrderTrack);

impl crate::registry::Sampled for DrawOrderTrack {
    type Target = Transform;
    fn sample_mut(&mut self, frame: f32) -> Option<f32> {
        self.0.held(frame)
    }
    fn apply(value: f32, target: &mut Mut<Transform>) {
        if value.is_finite() && target.translation.z != value {
            target.translation.z = value;
        }
    }
}
