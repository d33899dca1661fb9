//! The image channel: which of an image part's images shows (Spine's attachment keys). A key's
//! value is the image's index in the part's list; keys hold until the next one (stepped,
//! [`Track::held`]), so a mouth switches shape on its frame and never blends. Written in the
//! file as `Image(shape: 4, keys: [(0, 0.0), (6, 2.0)])`; played into
//! `inbetween_shapes::ShownImage` (feature `shapes`).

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
pub struct ImageSpec;

impl ChannelSpec for ImageSpec {
    const CHANNEL: Channel = Channel::new(6, "Image");
    const BLEND: inbetween_curves::Blend = inbetween_curves::Blend::Step;
    const KIND: ValueKind = ValueKind::Scalar;
    const RANGE: Option<[f32; 2]> = Some([0.0, 65_535.0]);
    const LABEL: &'static str = "Image";
    const COLOURS: &'static [[u8; 3]] = &[[240, 200, 120]];
}

/// Image keys: indices into the part's images. Taking the track off shows the first image.
#[derive(
    Component, Debug, Clone, PartialEq, Default, Serialize, Deserialize, Deref, DerefMut, Reflect,
)]
#[reflect(opaque)]
#[reflect(Component, Default, Debug, PartialEq, Clone, Serialize, Deserialize)]
#[serde(transparent)]
#[component(on_remove = show_first)]
#[cfg_attr(feature = "shapes", require(inbetween_shapes::ShownImage))]
pub struct ImageTrack(pub Track<f32>);

fn show_first(mut world: DeferredWorld, context: HookContext) {
    #[cfg(feature = "shapes")]
    world
        .commands()
        .entity(context.entity)
        .try_remove::<inbetween_shapes::ShownImage>();
    #[cfg(not(feature = "shapes"))]
    let _ = (&mut world, context);
}

impl ChannelTrack for ImageTrack {
    type Spec = ImageSpec;
    type Value = f32;
    fn track(&self) -> &Track<f32> {
        &self.0
    }
    fn with_track(&self, keys: Track<f32>) -> Self {
        ImageTrack(keys)
    }
    #[cfg(feature = "shapes")]
    fn current(entity: &EntityRef) -> Option<f32> {
        Some(
            entity
                .get::<inbetween_shapes::ShownImage>()
                .map_or(0.0, |s| s.0 as f32),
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
    fn sample_value(&self, frame: f32) -> Option<f32> {
        self.0.held(frame)
    }
    fn graph_editable(&self) -> bool {
        false
    }
}

crate::registry::builtin_channel!(ImageTrack);

#[cfg(feature = "shapes")]
impl crate::registry::Sampled for ImageTrack {
    type Target = inbetween_shapes::ShownImage;
    fn sample_mut(&mut self, frame: f32) -> Option<f32> {
        self.0.held(frame)
    }
    fn apply(value: f32, target: &mut Mut<inbetween_shapes::ShownImage>) {
        target.set_if_neq(inbetween_shapes::ShownImage::of(value));
    }
}
