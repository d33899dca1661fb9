//! Turning a [`Shape`] into a `Mesh` for `Mesh2d`.

use bevy::asset::RenderAssetUsages;
use bevy::mesh::{Indices, Mesh, PrimitiveTopology};

use crate::Shape;

/// Builds a triangle-list mesh of the shape with positions, normals and UVs ([`Shape::uvs`]: a
/// quad's image is pinned to its corners, two triangles split as [`Shape::triangulate`] splits
/// them, each mapped affinely, exactly as the export's rasteriser maps them).
pub fn shape_mesh(shape: &Shape) -> Mesh {
    let (points, indices) = shape.triangulate();
    let positions: Vec<[f32; 3]> = points.iter().map(|p| [p.x, p.y, 0.0]).collect();
    let uvs: Vec<[f32; 2]> = shape.uvs(&points).iter().map(|uv| uv.to_array()).collect();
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
