//! The page rectangle (the document's frame) and the background grid behind the shapes.
//!
//! Both are ordinary meshes below the lowest shape in z ([`keep_backdrop_behind`] moves them and
//! the camera's clip planes with the document's z range), so shapes always draw over them. The grid
//! covers the visible canvas and picks its spacing from the zoom (1, 2 or 5 times a power of ten
//! world units, at least [`MIN_GRID_PX`] pixels apart), so it never turns into a grey wash.

use bevy::asset::RenderAssetUsages;
use bevy::mesh::{Mesh, PrimitiveTopology};
use bevy::prelude::*;

use inbetween_shapes::{DepthSpan, Shape, fill_material};

use super::CanvasView;
use super::camera::CanvasCamera;
use crate::document::DocumentSettings;

/// Closest two grid lines get on screen.
pub const MIN_GRID_PX: f32 = 16.0;

/// Marks the page entity.
#[derive(Component)]
pub struct Page;

/// Marks the grid entity, with the spacing and area it was last built for.
#[derive(Component, Default)]
pub struct Grid {
    spacing: f32,
    area: Rect,
}

/// The grid spacing for a zoom: the smallest of 1, 2, 5 x 10^k world units that is at least
/// [`MIN_GRID_PX`] pixels on screen.
pub fn grid_spacing(zoom: f32) -> f32 {
    let min_world = MIN_GRID_PX / zoom.max(f32::MIN_POSITIVE);
    let base = 10f32.powf(min_world.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| base * m)
        .find(|s| *s >= min_world)
        .unwrap_or(base * 10.0)
}

/// Spawns the page and the grid.
pub fn spawn_page_and_grid(
    mut commands: Commands,
    settings: Res<DocumentSettings>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<ColorMaterial>>,
) {
    commands.spawn((
        Page,
        Mesh2d(meshes.add(Rectangle::from_size(Vec2::ONE))),
        MeshMaterial2d(materials.add(fill_material(settings.page_color))),
        Transform::from_xyz(0.0, 0.0, DepthSpan::of([]).behind(1.0))
            .with_scale(settings.page_size.extend(1.0)),
    ));
    commands.spawn((
        Grid::default(),
        Mesh2d(meshes.add(Mesh::new(
            PrimitiveTopology::LineList,
            RenderAssetUsages::default(),
        ))),
        MeshMaterial2d(materials.add(fill_material(Color::srgb(0.21, 0.22, 0.245)))),
        Transform::from_xyz(0.0, 0.0, DepthSpan::of([]).behind(2.0)),
    ));
}

/// Keeps the page sized and coloured as the document says.
pub fn sync_page(
    settings: Res<DocumentSettings>,
    mut materials: ResMut<Assets<ColorMaterial>>,
    mut pages: Query<(&mut Transform, &MeshMaterial2d<ColorMaterial>), With<Page>>,
) {
    if !settings.is_changed() {
        return;
    }
    for (mut t, material) in &mut pages {
        t.scale = settings.page_size.extend(1.0);
        if let Some(mut m) = materials.get_mut(&material.0)
            && m.color != settings.page_color
        {
            m.color = settings.page_color;
        }
    }
}

/// Keeps the page and the grid behind the lowest shape and the canvas camera's clip planes around
/// every shape, for any finite z the document holds. Runs after transform propagation (it reads
/// world z), so it writes the backdrop's `GlobalTransform` too: both are root entities.
pub fn keep_backdrop_behind(
    shapes: Query<&GlobalTransform, With<Shape>>,
    mut backdrop: ParamSet<(
        Query<(&mut Transform, &mut GlobalTransform), (With<Page>, Without<Shape>)>,
        Query<(&mut Transform, &mut GlobalTransform), (With<Grid>, Without<Shape>)>,
    )>,
    mut cameras: Query<
        (&GlobalTransform, &mut Projection),
        (With<CanvasCamera>, Without<Page>, Without<Grid>),
    >,
) {
    let span = DepthSpan::of(shapes.iter().map(|t| t.translation().z));
    let place = |(mut t, mut global): (Mut<Transform>, Mut<GlobalTransform>), z: f32| {
        if t.translation.z != z {
            t.translation.z = z;
            *global = GlobalTransform::from(*t);
        }
    };
    for item in &mut backdrop.p0() {
        place(item, span.behind(1.0));
    }
    for item in &mut backdrop.p1() {
        place(item, span.behind(2.0));
    }
    for (camera, mut projection) in &mut cameras {
        if let Projection::Orthographic(ortho) = projection.as_mut() {
            let (near, far) = span.clip_planes(camera.translation().z);
            // Compared first, so an unchanged span does not mark the projection changed.
            if (ortho.near, ortho.far) != (near, far) {
                (ortho.near, ortho.far) = (near, far);
            }
        }
    }
}

/// Rebuilds the grid when the visible area leaves what it covers or the spacing changes.
pub fn sync_grid(
    view: Res<CanvasView>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut grids: Query<(&mut Grid, &Mesh2d)>,
) {
    let spacing = grid_spacing(view.zoom);
    let half = view.viewport.size() * 0.5 / view.zoom;
    let visible = Rect::from_center_half_size(view.center, half);
    for (mut grid, mesh) in &mut grids {
        let covered = grid.area.contains(visible.min) && grid.area.contains(visible.max);
        if grid.spacing == spacing && covered {
            continue;
        }
        // Cover twice the visible area so small pans need no rebuild.
        let area = Rect::from_center_half_size(view.center, half * 2.0);
        let Some(mut m) = meshes.get_mut(&mesh.0) else {
            continue;
        };
        let mut positions = Vec::new();
        let x0 = (area.min.x / spacing).floor() as i64;
        let x1 = (area.max.x / spacing).ceil() as i64;
        let y0 = (area.min.y / spacing).floor() as i64;
        let y1 = (area.max.y / spacing).ceil() as i64;
        if (x1 - x0) > 4000 || (y1 - y0) > 4000 {
            continue;
        }
        for i in x0..=x1 {
            let x = i as f32 * spacing;
            positions.push([x, area.min.y, 0.0]);
            positions.push([x, area.max.y, 0.0]);
        }
        for j in y0..=y1 {
            let y = j as f32 * spacing;
            positions.push([area.min.x, y, 0.0]);
            positions.push([area.max.x, y, 0.0]);
        }
        let normals = vec![[0.0, 0.0, 1.0]; positions.len()];
        let uvs = vec![[0.0, 0.0]; positions.len()];
        m.insert_attribute(Mesh::ATTRIBUTE_POSITION, positions);
        m.insert_attribute(Mesh::ATTRIBUTE_NORMAL, normals);
        m.insert_attribute(Mesh::ATTRIBUTE_UV_0, uvs);
        grid.spacing = spacing;
        grid.area = area;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spacing_is_one_two_five_and_wide_enough() {
        for zoom in [0.01, 0.3, 1.0, 2.7, 40.0, 256.0] {
            let s = grid_spacing(zoom);
            assert!(s * zoom >= MIN_GRID_PX - 1e-3, "zoom {zoom}: {s}");
            assert!(s * zoom < MIN_GRID_PX * 5.0 + 1e-3, "zoom {zoom}: {s}");
        }
        assert_eq!(grid_spacing(1.0), 20.0);
    }
}
