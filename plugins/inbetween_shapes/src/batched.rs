//! The ECS side of [`crate::batch`]: a root marked [`DrawBatched`] draws the shapes under it as
//! one mesh per run of parts that share a texture (one draw call for a character packed into
//! one atlas page, where a shape a mesh costs one a part).
//!
//! The parts stay entities, posed, keyed, picked and queried as before; only their drawing
//! moves: each gets [`InBatch`] and loses its own `Mesh2d`, and the root gets children with a
//! [`BatchMesh`] each, rebuilt after transform propagation whenever a part moved, changed or
//! came or went. A hidden part (its `InheritedVisibility` false) is left out. Removing
//! `DrawBatched` gives the parts their own meshes back.
//!
//! Parts of one root draw in the order of separate meshes (world z, then id); the root's batch
//! draws at the root's world z among everything else. A game's scene roots are batched by
//! default (`inbetween_scene::InbetweenSceneRoot` requires `DrawBatched`); the editor's canvas
//! draws a mesh a shape, each selectable and editable.

use bevy::asset::{AssetPath, RenderAssetUsages, embedded_path};
use bevy::camera::visibility::{NoFrustumCulling, RenderLayers};
use bevy::ecs::message::MessageCursor;
use bevy::mesh::{
    Indices, MeshVertexAttribute, MeshVertexBufferLayoutRef, PrimitiveTopology,
    VertexAttributeValues,
};
use bevy::prelude::*;
use bevy::render::render_resource::{
    AsBindGroup, RenderPipelineDescriptor, SpecializedMeshPipelineError, VertexFormat,
};
use bevy::shader::ShaderRef;
use bevy::sprite_render::{AlphaMode2d, Material2d, Material2dKey, MeshMaterial2d};

use crate::batch::{BatchPart, Run, batch_into};
use crate::order::depth_biases;
use crate::{Fill, Opacity, PartTexture, Shape, ShapeId, ShapeMaterial};

/// On a scene's root: draw the shapes under it batched ([`crate::batched`]).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq, Eq, Reflect)]
#[reflect(Component, Default, Debug, PartialEq, Clone)]
#[require(Batches)]
pub struct DrawBatched;

/// On a shape drawn in the batch of `root`: it has no mesh of its own.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct InBatch {
    /// The batched root.
    pub root: Entity,
}

/// One of a batched root's meshes (a child of the root): the `run`-th in draw order.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct BatchMesh {
    /// Its place in the root's draw order.
    pub run: usize,
}

/// What a batched root drew last: its mesh entities, the parts in them, its world z, and the
/// runs laid out (kept, so that laying out again allocates nothing).
#[derive(Component, Clone, Debug, Default)]
pub struct Batches {
    /// The mesh entities, in draw order.
    pub meshes: Vec<Entity>,
    /// The parts drawn.
    pub parts: Vec<Entity>,
    z: f32,
    runs: Vec<Run<Handle<Image>>>,
    /// Laid out this frame, not yet in the meshes.
    fresh: bool,
    /// Its world z changed since the last upload.
    moved: bool,
}

/// Each vertex's image region in a batch: `(x, y, width, height)` in texels, zeros for the
/// whole texture, x < 0 for a flat part.
pub const ATTRIBUTE_REGION: MeshVertexAttribute = MeshVertexAttribute::new(
    "Inbetween_Region",
    0x1b7e_9a04_5c3d_2f61,
    VertexFormat::Float32x4,
);

/// A batch's material: the texture its parts show (`None`: all flat); tints and regions are in
/// the vertices.
#[derive(Asset, TypePath, AsBindGroup, Clone, Debug, PartialEq)]
pub struct BatchMaterial {
    /// The texture page (sRGB, straight alpha).
    #[texture(0)]
    pub texture: Option<Handle<Image>>,
    /// Orders a root's runs at its one world z ([`crate::order`]).
    pub depth_bias: f32,
}

impl Material2d for BatchMaterial {
    fn vertex_shader() -> ShaderRef {
        batch_shader()
    }

    fn fragment_shader() -> ShaderRef {
        batch_shader()
    }

    /// Blended, as every shape is ([`ShapeMaterial`]).
    fn alpha_mode(&self) -> AlphaMode2d {
        AlphaMode2d::Blend
    }

    fn depth_bias(&self) -> f32 {
        self.depth_bias
    }

    fn specialize(
        descriptor: &mut RenderPipelineDescriptor,
        layout: &MeshVertexBufferLayoutRef,
        _key: Material2dKey<Self>,
    ) -> Result<(), SpecializedMeshPipelineError> {
        let vertex = layout.0.get_layout(&[
            Mesh::ATTRIBUTE_POSITION.at_shader_location(0),
            Mesh::ATTRIBUTE_UV_0.at_shader_location(1),
            Mesh::ATTRIBUTE_COLOR.at_shader_location(2),
            ATTRIBUTE_REGION.at_shader_location(3),
        ])?;
        descriptor.vertex.buffers = vec![vertex];
        Ok(())
    }
}

fn batch_shader() -> ShaderRef {
    ShaderRef::Path(AssetPath::from_path_buf(embedded_path!("batch.wgsl")).with_source("embedded"))
}

/// A run's mesh.
fn run_mesh(run: &Run<Handle<Image>>) -> Mesh {
    Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::RENDER_WORLD | RenderAssetUsages::MAIN_WORLD,
    )
    .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, run.positions.clone())
    .with_inserted_attribute(Mesh::ATTRIBUTE_UV_0, run.uvs.clone())
    .with_inserted_attribute(Mesh::ATTRIBUTE_COLOR, run.colors.clone())
    .with_inserted_attribute(ATTRIBUTE_REGION, run.regions.clone())
    .with_inserted_indices(Indices::U32(run.indices.clone()))
}

/// Copies `run` into `mesh`'s own buffers (no allocation once they have grown); a mesh not
/// laid out as [`run_mesh`] lays it out is made anew.
fn write_run(mesh: &mut Mesh, run: &Run<Handle<Image>>) {
    fn copy<T: Copy>(to: &mut Vec<T>, from: &[T]) {
        to.clear();
        to.extend_from_slice(from);
    }
    use VertexAttributeValues as V;
    let mut whole = true;
    match mesh.try_attribute_mut_option(Mesh::ATTRIBUTE_POSITION) {
        Ok(Some(V::Float32x3(v))) => copy(v, &run.positions),
        _ => whole = false,
    }
    match mesh.try_attribute_mut_option(Mesh::ATTRIBUTE_UV_0) {
        Ok(Some(V::Float32x2(v))) => copy(v, &run.uvs),
        _ => whole = false,
    }
    match mesh.try_attribute_mut_option(Mesh::ATTRIBUTE_COLOR) {
        Ok(Some(V::Float32x4(v))) => copy(v, &run.colors),
        _ => whole = false,
    }
    match mesh.try_attribute_mut_option(ATTRIBUTE_REGION) {
        Ok(Some(V::Float32x4(v))) => copy(v, &run.regions),
        _ => whole = false,
    }
    match mesh.try_indices_mut_option() {
        Ok(Some(Indices::U32(v))) => copy(v, &run.indices),
        _ => whole = false,
    }
    if !whole {
        *mesh = run_mesh(run);
    }
}

/// Gives back their own meshes to the parts of roots no longer batched and to parts no longer
/// under their batched root (at once: it runs before the shapes' meshes are synced), and
/// removes unbatched roots' batch meshes.
#[allow(clippy::too_many_arguments)]
pub(crate) fn release_unbatched(
    mut commands: Commands,
    batched: Query<(), With<DrawBatched>>,
    mut parts: Query<(Entity, &InBatch, &mut Shape, &mut Fill)>,
    (parents, moved, mut unparented): (
        Query<&ChildOf>,
        Query<(), Changed<ChildOf>>,
        RemovedComponents<ChildOf>,
    ),
    mut left: RemovedComponents<InBatch>,
    mut released: Query<(&mut Shape, &mut Fill), Without<InBatch>>,
    roots: Query<(Entity, &Batches), Without<DrawBatched>>,
) {
    // Ancestry is looked at only in an update where some hierarchy changed.
    let regrouped = !moved.is_empty() || unparented.read().count() > 0;
    for (entity, in_batch, mut shape, mut fill) in &mut parts {
        let moved_out = || !parents.iter_ancestors(entity).any(|a| a == in_batch.root);
        if !batched.contains(in_batch.root) || (regrouped && moved_out()) {
            commands.entity(entity).remove::<InBatch>();
            // ShapesPlugin builds the mesh and material of a changed shape and fill.
            shape.set_changed();
            fill.set_changed();
        }
    }
    for entity in left.read() {
        if let Ok((mut shape, mut fill)) = released.get_mut(entity) {
            shape.set_changed();
            fill.set_changed();
        }
    }
    for (root, batches) in &roots {
        for e in &batches.meshes {
            commands.entity(*e).try_despawn();
        }
        commands.entity(root).remove::<Batches>();
    }
}

type PartData<'a> = (
    Entity,
    &'a ShapeId,
    &'a Shape,
    &'a GlobalTransform,
    &'a Fill,
    Option<&'a Opacity>,
    Option<&'a PartTexture>,
    Option<&'a InheritedVisibility>,
    Has<InBatch>,
);

type Touched = Or<(
    Changed<ShapeId>,
    Changed<GlobalTransform>,
    Changed<Shape>,
    Changed<Fill>,
    Changed<Opacity>,
    Changed<PartTexture>,
    Changed<InheritedVisibility>,
)>;

/// The shapes under `root`, depth first, not into another batched root's (a prop's scene
/// under a character's hand draws in its own batch).
fn parts_under(
    root: Entity,
    children: &Query<&Children>,
    nested: &Query<(), With<DrawBatched>>,
    parts: &Query<PartData, Without<BatchMesh>>,
) -> Vec<Entity> {
    let mut found = Vec::new();
    let mut stack: Vec<Entity> = children.get(root).map_or(Vec::new(), |c| c.to_vec());
    while let Some(e) = stack.pop() {
        if nested.contains(e) {
            continue;
        }
        if parts.contains(e) {
            found.push(e);
        }
        if let Ok(c) = children.get(e) {
            stack.extend(c.iter());
        }
    }
    found
}

/// Lays out every batched root's runs from the parts under it, roots in parallel, after
/// transform propagation. A root none of whose parts changed is skipped.
pub(crate) fn lay_out_batches(
    commands: ParallelCommands,
    mut roots: Query<(Entity, &GlobalTransform, &mut Batches), With<DrawBatched>>,
    (children, nested): (Query<&Children>, Query<(), With<DrawBatched>>),
    parts: Query<PartData, Without<BatchMesh>>,
    touched: Query<(), (With<ShapeId>, Touched)>,
    regrouped: Query<(), Or<(Changed<ChildOf>, Added<ShapeId>, Added<Shape>, Added<Fill>)>>,
    (mut untextured, mut unfaded, mut unparented, mut gone): (
        RemovedComponents<PartTexture>,
        RemovedComponents<Opacity>,
        RemovedComponents<ChildOf>,
        RemovedComponents<ShapeId>,
    ),
    (images, image_events, mut cursor): (
        Option<Res<Assets<Image>>>,
        Option<Res<Messages<AssetEvent<Image>>>>,
        Local<MessageCursor<AssetEvent<Image>>>,
    ),
) {
    // A removal is not a change, nor an image that arrived: any re-lays out every root (rare: a
    // track or texture taken off, images loading). (An app without images has none to wait for.)
    let arrived = image_events.is_some_and(|m| cursor.read(&m).count() > 0);
    let removed = untextured.read().count() > 0 || unfaded.read().count() > 0 || arrived;
    // A root's parts are found again only when something came, went or moved in a hierarchy.
    let regrouped =
        !regrouped.is_empty() || unparented.read().count() > 0 || gone.read().count() > 0;
    roots
        .par_iter_mut()
        .for_each(|(root, root_global, mut batches)| {
            let found = if regrouped || batches.parts.is_empty() {
                parts_under(root, &children, &nested, &parts)
            } else {
                batches.parts.clone()
            };
            let z = root_global.translation().z;
            let same_parts = batches.parts == found;
            let moved = batches.z.to_bits() != z.to_bits();
            let changed =
                !same_parts || moved || removed || found.iter().any(|e| touched.contains(*e));
            if !changed {
                return;
            }
            let batches = &mut *batches;
            if !same_parts {
                // A part that is no longer under the root (reparented) draws itself again.
                for e in batches.parts.iter().filter(|e| !found.contains(e)) {
                    commands.command_scope(|mut c| {
                        c.entity(*e).try_remove::<InBatch>();
                    });
                }
            }
            let from_root = root_global.affine().inverse();
            let mut laid = Vec::with_capacity(found.len());
            for data in parts.iter_many(&found) {
                let (entity, id, shape, global, fill, opacity, texture, visible, in_batch) = data;
                if !in_batch {
                    commands.command_scope(|mut c| {
                        c.entity(entity)
                            .insert(InBatch { root })
                            .remove::<(Mesh2d, MeshMaterial2d<ShapeMaterial>)>();
                    });
                }
                if visible.is_some_and(|v| !v.get()) {
                    continue;
                }
                // A part whose image is not there yet (loading, or failed) draws nothing, as
                // its own mesh would; it must not hold back the flat parts of its run.
                if texture.is_some_and(|t| !images.as_ref().is_some_and(|i| i.contains(&t.image))) {
                    continue;
                }
                let tint = LinearRgba::from(Opacity::apply(opacity, fill.0)).to_f32_array();
                laid.push(BatchPart {
                    transform: from_root * global.affine(),
                    shape,
                    tint,
                    texture: texture.map(|t| t.image.clone()),
                    region: texture.map_or(Vec4::ZERO, PartTexture::region_uniform),
                    z: global.translation().z,
                    id: id.0,
                });
            }
            batch_into(&mut laid, &mut batches.runs);
            batches.parts = found;
            batches.moved |= moved;
            batches.z = z;
            batches.fresh = true;
        });
}

/// Copies the runs laid out this frame into the roots' meshes (made, reused or removed as the
/// number of runs changes) and materials.
pub(crate) fn upload_batches(
    mut commands: Commands,
    mut roots: Query<
        (
            Entity,
            &mut Batches,
            &GlobalTransform,
            Option<&InheritedVisibility>,
        ),
        With<DrawBatched>,
    >,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<BatchMaterial>>,
    mut drawn: Query<(&Mesh2d, &mut MeshMaterial2d<BatchMaterial>), With<BatchMesh>>,
) {
    for (root, mut batches, root_global, root_visible) in &mut roots {
        if !batches.fresh {
            continue;
        }
        let root_visible = root_visible
            .copied()
            .unwrap_or(InheritedVisibility::VISIBLE);
        let batches = &mut *batches;
        batches.fresh = false;
        let n = batches.runs.len();
        let biases = depth_biases(&vec![batches.z; n], &(0..n as u64).collect::<Vec<_>>());
        let mut kept = Vec::with_capacity(n);
        for (i, (run, depth_bias)) in batches.runs.iter().zip(biases).enumerate() {
            let material = BatchMaterial {
                texture: run.texture.clone(),
                depth_bias,
            };
            if let Some(&e) = batches.meshes.get(i)
                && let Ok((mesh2d, mut material2d)) = drawn.get_mut(e)
            {
                if let Some(mut m) = meshes.get_mut(&mesh2d.0) {
                    write_run(&mut m, run);
                }
                if materials.get(&material2d.0) != Some(&material)
                    && let Some(mut m) = materials.get_mut(&material2d.0)
                {
                    *m = material;
                }
                if batches.moved {
                    // Bevy 0.19 keeps a blended mesh's sort key until its material component
                    // changes (see `requeue_changed_depths`).
                    material2d.set_changed();
                }
                kept.push(e);
                continue;
            }
            // Visible and placed from its first frame: propagation ran before it came.
            let e = commands
                .spawn((
                    BatchMesh { run: i },
                    Mesh2d(meshes.add(run_mesh(run))),
                    MeshMaterial2d(materials.add(material)),
                    Transform::IDENTITY,
                    *root_global,
                    root_visible,
                    // The mesh moves with the pose; its bounds are not recomputed.
                    NoFrustumCulling,
                    ChildOf(root),
                ))
                .id();
            kept.push(e);
        }
        for e in batches.meshes.iter().skip(kept.len()) {
            commands.entity(*e).try_despawn();
        }
        batches.meshes = kept;
        batches.moved = false;
    }
}

/// A batch mesh is seen by the cameras that see its root: it takes the root's `RenderLayers`
/// (none: the default layer), when it is made and whenever the root's change.
pub(crate) fn share_render_layers(
    mut commands: Commands,
    roots: Query<(Option<&RenderLayers>, &Batches), With<DrawBatched>>,
    relayered: Query<Entity, (With<DrawBatched>, Changed<RenderLayers>)>,
    mut unlayered: RemovedComponents<RenderLayers>,
    made: Query<&ChildOf, Added<BatchMesh>>,
) {
    let mut touched: Vec<Entity> = relayered
        .iter()
        .chain(unlayered.read())
        .chain(made.iter().map(ChildOf::parent))
        .collect();
    touched.sort_unstable();
    touched.dedup();
    for root in touched {
        let Ok((layers, batches)) = roots.get(root) else {
            continue;
        };
        for e in &batches.meshes {
            match layers {
                Some(layers) => {
                    commands.entity(*e).try_insert(layers.clone());
                }
                None => {
                    commands.entity(*e).try_remove::<RenderLayers>();
                }
            }
        }
    }
}
