//! The graph's copy of each shown shape's tracks, kept while their change ticks stay.

use std::collections::HashMap;
use std::sync::Arc;

use inbetween_shapes::ShapeId;

use crate::animation::TrackSet;

/// A selected shape as the graph shows it.
#[derive(Clone, Debug)]
pub struct GraphShape {
    /// The shape.
    pub id: ShapeId,
    /// Its name.
    pub name: String,
    /// Its tracks as they are now (live, so a drag's preview shows).
    pub tracks: Arc<TrackSet>,
}

/// When a shape's tracks last changed, and which it has (`inbetween_keyframes::registry::edit_stamp`).
pub type TrackTicks = (u32, u64);

/// The shown shapes' tracks, rebuilt from the world only when their change ticks moved: an idle
/// frame clones no track.
#[derive(Debug, Default)]
pub struct TrackCache(HashMap<ShapeId, (TrackTicks, Arc<TrackSet>)>);

impl TrackCache {
    /// Shape `id`'s tracks, from `build` when `ticks` differ from the kept ones.
    pub fn get(
        &mut self,
        id: ShapeId,
        ticks: TrackTicks,
        build: impl FnOnce() -> TrackSet,
    ) -> Arc<TrackSet> {
        match self.0.get(&id) {
            Some((t, tracks)) if *t == ticks => tracks.clone(),
            _ => {
                let tracks = Arc::new(build());
                self.0.insert(id, (ticks, tracks.clone()));
                tracks
            }
        }
    }

    /// Forgets the shapes not shown.
    pub fn keep(&mut self, shapes: &[GraphShape]) {
        self.0.retain(|id, _| shapes.iter().any(|s| s.id == *id));
    }
}
