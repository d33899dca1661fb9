//! Which shapes are selected. Selection is editor state, not document data: changing it never
//! makes the document dirty.

use bevy::prelude::*;
use inbetween_shapes::ShapeId;

/// The selected shapes, in the order they were selected.
#[derive(Resource, Default, Debug, Clone, PartialEq, Deref, DerefMut)]
pub struct Selection(pub Vec<ShapeId>);

impl Selection {
    /// Selects only `id`.
    pub fn set_single(&mut self, id: ShapeId) {
        self.0.clear();
        self.0.push(id);
    }

    /// Adds `id` if absent, removes it if present (Shift-click).
    pub fn toggle(&mut self, id: ShapeId) {
        if let Some(i) = self.0.iter().position(|s| *s == id) {
            self.0.remove(i);
        } else {
            self.0.push(id);
        }
    }
}
