//! The ECS side: components, and the systems that keep each shape's mesh and material in sync.

use bevy::prelude::*;
use bevy::sprite_render::{ColorMaterial, MeshMaterial2d};

use crate::{Shape, mesh::shape_mesh};

/// The fill colour of a shape.
#[derive(Component, Clone, Copy, Debug, PartialEq, Reflect)]
#[reflect(Component, Default, Debug, PartialEq, Clone)]
pub struct Fill(pub Color);

impl Default for Fill {
    fn default() -> Self {
        Fill(Color::srgb(0.8, 0.8, 0.8))
    }
}

/// A stable identifier for a shape, used by files and by the editor's history (an `Entity` is only
/// valid while the app runs).
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Reflect)]
#[reflect(Component, Debug, PartialEq, Hash, Clone)]
pub struct ShapeId(pub u64);

/// System sets of [`ShapesPlugin`].
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ShapesSystems {
    /// Runs in `PostUpdate`: rebuilds the mesh of every shape whose [`Shape`] changed and the
    /// material of every shape whose [`Fill`] changed. Order animation before it.
    Sync,
}

/// Builds and updates `Mesh2d` and `MeshMaterial2d<ColorMaterial>` for [`Shape`] entities.
pub struct ShapesPlugin;

impl Plugin for ShapesPlugin {
    fn build(&self, app: &mut App) {
        app.register_type::<Shape>()
            .register_type::<Fill>()
            .register_type::<ShapeId>()
            .configure_sets(
                PostUpdate,
                ShapesSystems::Sync
                    .before(bevy::camera::visibility::VisibilitySystems::CalculateBounds),
            )
            .add_systems(
                PostUpdate,
                (sync_shape_meshes, sync_fill_materials).in_set(ShapesSystems::Sync),
            );
    }
}

/// Rebuilds meshes of changed shapes, reusing the entity's mesh asset when it has one of its own.
fn sync_shape_meshes(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    shapes: Query<(Entity, &Shape, Option<&Mesh2d>), Changed<Shape>>,
) {
    for (entity, shape, mesh2d) in &shapes {
        if !shape.is_finite() {
            // Keep the last good mesh rather than upload NaNs.
            continue;
        }
        let mesh = shape_mesh(shape);
        if let Some(mut existing) = mesh2d.and_then(|m| meshes.get_mut(&m.0)) {
            *existing = mesh;
            continue;
        }
        commands.entity(entity).insert(Mesh2d(meshes.add(mesh)));
    }
}

/// The material of a fill. Always blended, even when opaque: the transparent 2D phase orders
/// shapes by z on the CPU (exact for any finite z, where the opaque phase's depth buffer runs out
/// of precision far from 0), and a fill whose alpha animates below 1 blends at once.
pub fn fill_material(colour: Color) -> ColorMaterial {
    ColorMaterial {
        color: colour,
        alpha_mode: bevy::sprite_render::AlphaMode2d::Blend,
        ..default()
    }
}

/// Updates the colour of changed fills, giving each shape its own material.
fn sync_fill_materials(
    mut commands: Commands,
    mut materials: ResMut<Assets<ColorMaterial>>,
    fills: Query<(Entity, &Fill, Option<&MeshMaterial2d<ColorMaterial>>), Changed<Fill>>,
) {
    for (entity, fill, material) in &fills {
        if let Some(mut existing) = material.and_then(|m| materials.get_mut(&m.0)) {
            *existing = fill_material(fill.0);
            continue;
        }
        commands
            .entity(entity)
            .insert(MeshMaterial2d(materials.add(fill_material(fill.0))));
    }
}
