//! The ECS side: components, and the systems that keep each shape's mesh and material in sync.

use bevy::asset::{AssetPath, embedded_asset, embedded_path};
use bevy::prelude::*;
use bevy::render::render_resource::AsBindGroup;
use bevy::shader::ShaderRef;
use bevy::sprite_render::{
    AlphaMode2d, ColorMaterial, Material2d, Material2dPlugin, MeshMaterial2d,
};

use crate::batched::{
    BatchMaterial, DrawBatched, InBatch, lay_out_batches, release_unbatched, share_render_layers,
    upload_batches,
};
use crate::order::depth_biases;
use crate::{Shape, mesh::shape_mesh};

/// A shape's material: its fill (a tint on an image part's texture), always blended, and the
/// depth bias that orders it among shapes at the same world z (see [`crate::order`]). A flat
/// shape draws what `ColorMaterial` of the same colour draws.
#[derive(Asset, TypePath, AsBindGroup, Clone, Debug, PartialEq)]
pub struct ShapeMaterial {
    /// The fill in linear light, straight alpha (what `ColorMaterial` hands its shader).
    #[uniform(0)]
    pub color: LinearRgba,
    /// An image part's texture (sRGB, straight alpha), filtered in the shader with premultiplied
    /// bilinear weights; `None` for a flat shape (Bevy's white fallback).
    #[texture(1)]
    pub texture: Option<Handle<Image>>,
    /// The part of the texture the image is, `(x, y, width, height)` in texels (an image packed
    /// into an atlas); a width of 0 means the whole texture. Filtering clamps to it, so
    /// neighbours in the atlas never bleed in.
    #[uniform(2)]
    pub region: Vec4,
    /// Added to the world z in Bevy's back-to-front sort only; never to a transform.
    pub depth_bias: f32,
}

impl ShapeMaterial {
    /// The material of a fill, with no texture and no bias.
    pub fn new(colour: Color) -> Self {
        Self {
            color: colour.into(),
            texture: None,
            region: Vec4::ZERO,
            depth_bias: 0.0,
        }
    }
}

/// The image an image part shows: a texture stretched over its quad, corner to corner (the
/// quad's first vertex takes the image's bottom-left corner). Whoever knows where the image
/// comes from sets it: the scene plugin from the document's folder in a game, the editor from
/// its image cache. The shape's [`Fill`] tints it (white shows it as it is).
#[derive(Component, Clone, Debug, Default, PartialEq, Reflect)]
#[reflect(Component, Default, Debug, PartialEq, Clone)]
pub struct PartTexture {
    /// The texture.
    pub image: Handle<Image>,
    /// The part of it that is the image (an atlas's region, in texels), or the whole.
    pub region: Option<URect>,
}

impl PartTexture {
    /// The whole of `image`.
    pub fn whole(image: Handle<Image>) -> Self {
        Self {
            image,
            region: None,
        }
    }

    /// `region` (`x, y, width, height` in texels, as a document stores it) of `image`, or the
    /// whole of it.
    pub fn in_region(image: Handle<Image>, region: Option<[u32; 4]>) -> Self {
        Self {
            image,
            region: region
                .map(|[x, y, w, h]| URect::new(x, y, x.saturating_add(w), y.saturating_add(h))),
        }
    }

    /// The material's region uniform: `(x, y, width, height)`, zeros for the whole texture.
    pub(crate) fn region_uniform(&self) -> Vec4 {
        self.region.map_or(Vec4::ZERO, |r| {
            Vec4::new(
                r.min.x as f32,
                r.min.y as f32,
                r.width() as f32,
                r.height() as f32,
            )
        })
    }
}

/// The textures of an image part's images, in the document's order (`None` for one that could
/// not be loaded, which draws the part flat); [`ShownImage`] picks the one [`PartTexture`]
/// draws. A game's scene plugin and the editor's image library set it.
#[derive(Component, Clone, Debug, Default, PartialEq, Reflect)]
#[reflect(Component, Default, Debug, PartialEq, Clone)]
pub struct PartTextures(pub Vec<Option<PartTexture>>);

/// Which of an image part's images shows: an index into its list (past the end shows the last).
/// Keyed by the image channel; without keys, the first.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq, Eq, Reflect)]
#[reflect(Component, Default, Debug, PartialEq, Clone)]
pub struct ShownImage(pub u32);

impl ShownImage {
    /// The image a keyed value picks: rounded to the nearest index, negative and NaN as 0.
    pub fn of(value: f32) -> Self {
        // `as` saturates: NaN and negatives give 0.
        ShownImage(value.round() as u32)
    }

    /// The index into a list of `len` images (the last one past the end); `None` when empty.
    pub fn index(self, len: usize) -> Option<usize> {
        len.checked_sub(1).map(|last| (self.0 as usize).min(last))
    }
}

impl Material2d for ShapeMaterial {
    fn fragment_shader() -> ShaderRef {
        ShaderRef::Path(
            AssetPath::from_path_buf(embedded_path!("shape_material.wgsl")).with_source("embedded"),
        )
    }

    /// Always blended, even when opaque: the transparent 2D phase orders shapes by z on the CPU
    /// (exact for any finite z, where the opaque phase's depth buffer runs out of precision far
    /// from 0), and a fill whose alpha animates below 1 blends at once.
    fn alpha_mode(&self) -> AlphaMode2d {
        AlphaMode2d::Blend
    }

    fn depth_bias(&self) -> f32 {
        self.depth_bias
    }
}

/// The fill colour of a shape.
#[derive(Component, Clone, Copy, Debug, PartialEq, Reflect)]
#[reflect(Component, Default, Debug, PartialEq, Clone)]
pub struct Fill(pub Color);

impl Default for Fill {
    fn default() -> Self {
        Fill(Color::srgb(0.8, 0.8, 0.8))
    }
}

/// A multiplier on a shape's fill alpha, in `0..=1` (1 when absent): what fades a part in and
/// out without touching its colour. Drawn as `Fill`'s alpha times this.
#[derive(Component, Clone, Copy, Debug, PartialEq, Reflect)]
#[reflect(Component, Default, Debug, PartialEq, Clone)]
pub struct Opacity(pub f32);

impl Default for Opacity {
    fn default() -> Self {
        Opacity(1.0)
    }
}

impl Opacity {
    /// `fill` as drawn under `opacity` (absent: 1); a non-finite opacity draws as 1.
    pub fn apply(opacity: Option<&Opacity>, fill: Color) -> Color {
        let o = opacity.map_or(1.0, |o| o.0);
        let o = if o.is_finite() {
            o.clamp(0.0, 1.0)
        } else {
            1.0
        };
        fill.with_alpha(fill.alpha() * o)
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
    /// Runs in `PostUpdate` after transform propagation: sets each shape's depth bias so shapes
    /// at equal world z draw in [`ShapeId`] order ([`crate::order`]).
    Order,
    /// Runs in `PostUpdate` after transform propagation: builds the meshes of every root
    /// marked [`DrawBatched`] ([`crate::batched`]).
    Batch,
}

/// Builds and updates `Mesh2d` and `MeshMaterial2d<ShapeMaterial>` for [`Shape`] entities.
pub struct ShapesPlugin;

impl Plugin for ShapesPlugin {
    /// The shaders' shared module, once every plugin is built and only where there are shaders
    /// (an app without a renderer has no `Shader` assets, and needs none).
    fn finish(&self, app: &mut App) {
        if app
            .world()
            .contains_resource::<Assets<bevy::shader::Shader>>()
        {
            bevy::shader::load_shader_library!(app, "filter.wgsl");
        }
    }

    fn build(&self, app: &mut App) {
        embedded_asset!(app, "shape_material.wgsl");
        embedded_asset!(app, "batch.wgsl");
        app.add_plugins((
            Material2dPlugin::<ShapeMaterial>::default(),
            Material2dPlugin::<BatchMaterial>::default(),
        ))
        .register_type::<Shape>()
        .register_type::<Fill>()
        .register_type::<Opacity>()
        .register_type::<ShapeId>()
        .register_type::<PartTexture>()
        .register_type::<PartTextures>()
        .register_type::<ShownImage>()
        .register_type::<DrawBatched>()
        .configure_sets(
            PostUpdate,
            (
                ShapesSystems::Sync
                    .before(bevy::camera::visibility::VisibilitySystems::CalculateBounds),
                ShapesSystems::Order
                    .after(ShapesSystems::Sync)
                    .after(bevy::transform::TransformSystems::Propagate),
                // After the parts' world transforms and visibility, before the views' culling, so
                // a batch mesh made this frame is seen this frame.
                ShapesSystems::Batch
                    .after(ShapesSystems::Sync)
                    .after(bevy::transform::TransformSystems::Propagate)
                    .after(bevy::camera::visibility::VisibilitySystems::VisibilityPropagate)
                    .before(bevy::camera::visibility::VisibilitySystems::CheckVisibility),
            ),
        )
        .add_systems(
            PostUpdate,
            (
                (
                    release_unbatched,
                    show_part_images,
                    sync_shape_meshes,
                    sync_fill_materials,
                    sync_part_textures,
                )
                    .chain()
                    .in_set(ShapesSystems::Sync),
                (requeue_changed_depths, order_equal_depths)
                    .chain()
                    .in_set(ShapesSystems::Order),
                (lay_out_batches, upload_batches, share_render_layers)
                    .chain()
                    .in_set(ShapesSystems::Batch),
            ),
        );
    }
}

/// Rebuilds meshes of changed shapes, reusing the entity's mesh asset when it has one of its own.
fn sync_shape_meshes(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    shapes: Query<(Entity, &Shape, Option<&Mesh2d>), (Changed<Shape>, Without<InBatch>)>,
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

/// A `ColorMaterial` that draws like a shape's fill, for other meshes drawn among the shapes (the
/// editor's page). Always blended, like [`ShapeMaterial`].
pub fn fill_material(colour: Color) -> ColorMaterial {
    ColorMaterial {
        color: colour,
        alpha_mode: bevy::sprite_render::AlphaMode2d::Blend,
        ..default()
    }
}

/// Updates the colour of changed fills, giving each shape its own material (its depth bias
/// kept).
fn sync_fill_materials(
    mut commands: Commands,
    mut materials: ResMut<Assets<ShapeMaterial>>,
    fills: Query<
        (
            Entity,
            &Fill,
            Option<&Opacity>,
            Option<&MeshMaterial2d<ShapeMaterial>>,
        ),
        (Or<(Changed<Fill>, Changed<Opacity>)>, Without<InBatch>),
    >,
    mut faded: RemovedComponents<Opacity>,
    all: Query<
        (
            Entity,
            &Fill,
            Option<&Opacity>,
            Option<&MeshMaterial2d<ShapeMaterial>>,
        ),
        Without<InBatch>,
    >,
) {
    let unfaded: Vec<Entity> = faded.read().collect();
    let removed = unfaded.iter().filter_map(|e| all.get(*e).ok());
    for (entity, fill, opacity, material) in fills.iter().chain(removed) {
        let colour = Opacity::apply(opacity, fill.0);
        if let Some(mut existing) = material.and_then(|m| materials.get_mut(&m.0)) {
            existing.color = colour.into();
            continue;
        }
        commands
            .entity(entity)
            .insert(MeshMaterial2d(materials.add(ShapeMaterial::new(colour))));
    }
}

/// Sets each image part's [`PartTexture`] to the texture of the image it shows.
fn show_part_images(
    mut commands: Commands,
    parts: Query<
        (
            Entity,
            &PartTextures,
            Option<&ShownImage>,
            Option<&PartTexture>,
        ),
        Or<(Changed<PartTextures>, Changed<ShownImage>)>,
    >,
) {
    for (entity, textures, shown, current) in &parts {
        let shown = shown.copied().unwrap_or_default();
        let texture = shown
            .index(textures.0.len())
            .and_then(|i| textures.0[i].as_ref());
        match texture {
            Some(t) if current != Some(t) => {
                commands.entity(entity).insert(t.clone());
            }
            None if current.is_some() => {
                commands.entity(entity).remove::<PartTexture>();
            }
            _ => {}
        }
    }
}

/// Gives each image part's material its texture (and a part that lost its texture none). Runs
/// after [`sync_fill_materials`], which gives a new shape its material.
fn sync_part_textures(
    mut materials: ResMut<Assets<ShapeMaterial>>,
    parts: Query<
        (&PartTexture, &MeshMaterial2d<ShapeMaterial>),
        Or<(Changed<PartTexture>, Changed<MeshMaterial2d<ShapeMaterial>>)>,
    >,
    mut removed: RemovedComponents<PartTexture>,
    flat: Query<&MeshMaterial2d<ShapeMaterial>, Without<PartTexture>>,
) {
    for (texture, material) in &parts {
        let region = texture.region_uniform();
        let unchanged = materials
            .get(&material.0)
            .is_none_or(|m| m.texture.as_ref() == Some(&texture.image) && m.region == region);
        if !unchanged && let Some(mut m) = materials.get_mut(&material.0) {
            m.texture = Some(texture.image.clone());
            m.region = region;
        }
    }
    for entity in removed.read() {
        if let Ok(material) = flat.get(entity)
            && let Some(mut m) = materials.get_mut(&material.0)
        {
            m.texture = None;
            m.region = Vec4::ZERO;
        }
    }
}

/// Bevy 0.19 takes a blended 2D mesh's sort key (its world z) when it queues the mesh, and
/// queues it again only when its mesh or material changes: a shape whose world z changed (a
/// draw-order key, Raise or Lower, a parent's depth) would keep drawing at its old depth. Marking
/// its material component changed queues it again with the new one. Moves in x and y, which
/// leave the key alone, do not.
fn requeue_changed_depths(
    mut queued: Local<bevy::ecs::entity::EntityHashMap<f32>>,
    mut shapes: Query<
        (Entity, &GlobalTransform, &mut MeshMaterial2d<ShapeMaterial>),
        (With<ShapeId>, Changed<GlobalTransform>),
    >,
    mut removed: RemovedComponents<ShapeId>,
) {
    for entity in removed.read() {
        queued.remove(&entity);
    }
    for (entity, global, mut material) in &mut shapes {
        let z = global.translation().z;
        if let Some(old) = queued.insert(entity, z)
            && old.to_bits() != z.to_bits()
        {
            material.set_changed();
        }
    }
}

/// Gives every shape the depth bias that orders equal world z by id, touching only the
/// materials whose bias changes. Skipped in frames where no shape moved, came or went.
fn order_equal_depths(
    mut materials: ResMut<Assets<ShapeMaterial>>,
    shapes: Query<(&ShapeId, &GlobalTransform, &MeshMaterial2d<ShapeMaterial>)>,
    changed: Query<
        (),
        (
            With<ShapeId>,
            Or<(
                Changed<GlobalTransform>,
                Changed<ShapeId>,
                Changed<MeshMaterial2d<ShapeMaterial>>,
            )>,
        ),
    >,
    mut removed: RemovedComponents<ShapeId>,
) {
    let gone = removed.read().count() > 0;
    if !gone && changed.is_empty() {
        return;
    }
    let mut z = Vec::with_capacity(shapes.iter().len());
    let mut ids = Vec::with_capacity(z.capacity());
    let mut handles = Vec::with_capacity(z.capacity());
    for (id, global, material) in &shapes {
        z.push(global.translation().z);
        ids.push(id.0);
        handles.push(material.0.id());
    }
    for (bias, handle) in depth_biases(&z, &ids).into_iter().zip(handles) {
        let unchanged = materials
            .get(handle)
            .is_none_or(|m| m.depth_bias.to_bits() == bias.to_bits());
        if !unchanged && let Some(mut m) = materials.get_mut(handle) {
            m.depth_bias = bias;
        }
    }
}
