//! Turning a [`Shape`] into a `Mesh` for `Mesh2d`.

use bevy::asset::RenderAssetUsages;
use bevy::math::Vec2;
use bevy::mesh::{Indices, Mesh, PrimitiveTopology};

use crate::Shape;

/// Builds a triangle-list mesh of the shape with positions, normals and UVs (UVs span the local
/// bounds, so a textured material would stretch over the shape).
pub fn shape_mesh(shape: &Shape) -> Mesh {
    let (points, indices) = shape.triangulate();
    let bounds = shape.local_bounds();
    let size = bounds.size().max(Vec2::splat(f32::MIN_POSITIVE));
    let positions: Vec<[f32; 3]> = points.iter().map(|p| [p.x, p.y, 0.0]).collect();
    let uvs: Vec<[f32; 2]> = points
        .iter()
        .map(|p| {
            let uv = (*p - bounds.min) / size;
            [uv.x, 1.0 - uv.y]
        })
        .collect();
    let normals = vec![[0.0, 0.0, 1.0]; points.len()];
    Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::RENDER_WORLD | RenderAssetUsages::MAIN_WORLD,
    )
    .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, positions)
    .with_inserted_attribute(Mesh::ATTRIBUTE_NORMAL, normals)
    .with_inserted_attribute(Mesh::ATTRIBUTE_UV_0, uvs)
    .with_inserted_indices(Indices::U32(indices))
}
