//! Documents to entities and back: [`spawn_scene`] and [`collect_scene`].
//!
//! A shape record becomes an entity with `ShapeId`, `Name`, `Shape`, `Fill`, `Transform`
//! (`z` = stacking), [`RotationAngle`], `ChildOf` its parent (or the scene root), an
//! `inbetween_ik::Joint` when it has one, and the `inbetween_keyframes` track components of its tracks. Each IK record
//! becomes an entity of its own with an `inbetween_ik::IkChain` (a child of the scene root when
//! there is one). [`collect_scene`] reads the same components back into a canonical
//! [`SceneFile`].

use std::collections::HashMap;

use bevy::color::{Color, ColorToComponents};
use bevy::ecs::prelude::*;
use bevy::ecs::system::Commands;
use bevy::ecs::world::EntityRef;
use bevy::math::{EulerRot, Quat, Vec2, Vec3};
use bevy::prelude::{ChildOf, Children, Name, ReflectDefault};
use bevy::reflect::Reflect;
use bevy::transform::components::Transform;
use inbetween_ik::{IkChain, IkRestPose, IkSolver, Joint, authored_transform};
use inbetween_keyframes::player::Clips;
use inbetween_keyframes::{
    Handle, HandleKind, HandleSet, KeyRecord, KeySides, KeyframeError, NumberKey, PathHandles,
    PathKey, Side, SpeedProfile, Track, TrackData, TrackSet, TranslationTiming, TranslationTrack,
    registry,
};
use inbetween_shapes::{Fill, Shape, ShapeId};

use crate::file::SceneError;
use crate::schema::*;
use crate::validate::{Place, Problem, ProblemKind};

/// The unwrapped rotation of a shape, radians, as the file has it (a `Transform`'s quaternion
/// cannot tell 0 from a full turn). [`collect_scene`] writes this angle when the `Transform`'s
/// rotation is still exactly `Quat::from_rotation_z(angle)`, and the quaternion's angle
/// otherwise; editors that rotate a shape should update both.
#[derive(Component, Clone, Copy, Debug, PartialEq, Default, Reflect)]
#[reflect(Component, Default, Debug, PartialEq, Clone)]
pub struct RotationAngle(pub f32);

/// What a document's record says of the channels its tracks animate: the static translation,
/// rotation, scale, geometry and fill as the file has them, for each channel that had a track
/// when the document was spawned. While a track plays, the live components hold sampled values;
/// [`collect_scene`] writes these instead for those channels, so opening, playing and saving a
/// document gives back the bytes it was read from. Every other channel (not animated, or
/// animated since by an edit) is written from the live components.
#[derive(Component, Clone, Debug, Default, PartialEq, Reflect)]
#[reflect(Component, Default, Debug, PartialEq, Clone)]
pub struct StaticValues {
    /// `[x, y]` of the record's translation.
    pub translation: Option<[f32; 2]>,
    /// The record's unwrapped rotation, radians.
    pub rotation: Option<f32>,
    /// The record's scale.
    pub scale: Option<[f32; 2]>,
    /// The record's geometry.
    pub shape: Option<Shape>,
    /// The record's fill, sRGBA.
    pub fill: Option<[f32; 4]>,
}

impl StaticValues {
    /// The static values of `s` for the channels `set` animates.
    pub fn of(s: &ShapeRecord, set: &TrackSet) -> Self {
        Self {
            translation: set
                .has(Channel::Translation)
                .then_some(s.transform.translation),
            rotation: set.has(Channel::Rotation).then_some(s.transform.rotation),
            scale: set.has(Channel::Scale).then_some(s.transform.scale),
            shape: set.has(Channel::Vertices).then(|| shape_of(&s.geometry)),
            fill: set.has(Channel::Fill).then_some(s.fill),
        }
    }

    /// `record` with these values for the channels `set` animates. (The record's static
    /// fields are these five; a channel with no static value, such as opacity, has nothing here.)
    fn keep_animated(&self, record: &mut ShapeRecord, set: &TrackSet) {
        let [translation, rotation, scale, vertices, fill] = [
            Channel::Translation,
            Channel::Rotation,
            Channel::Scale,
            Channel::Vertices,
            Channel::Fill,
        ]
        .map(|c| set.has(c));
        if translation && let Some(v) = self.translation {
            record.transform.translation = v;
        }
        if rotation && let Some(v) = self.rotation {
            record.transform.rotation = v;
        }
        if scale && let Some(v) = self.scale {
            record.transform.scale = v;
        }
        if vertices && let Some(v) = &self.shape {
            record.geometry = geometry_of(v);
        }
        if fill && let Some(v) = self.fill {
            record.fill = v;
        }
    }
}

/// Document-level settings, on the scene root entity after [`spawn_scene`] (and as a field of
/// the [`crate::InbetweenScene`] asset).
#[derive(Component, Clone, Copy, Debug, PartialEq, Reflect)]
#[reflect(Component, Debug, PartialEq, Clone)]
pub struct SceneInfo {
    /// Page width and height.
    pub page_size: Vec2,
    /// Frames per second.
    pub fps: u32,
    /// Length in frames.
    pub frames: u32,
}

impl SceneInfo {
    /// The header of a document.
    pub fn of(file: &SceneFile) -> Self {
        SceneInfo {
            page_size: Vec2::from(file.page_size),
            fps: file.fps,
            frames: file.frames,
        }
    }
}

/// What [`spawn_scene`] made: the entity of each shape id and of each IK chain.
#[derive(Clone, Debug, Default, PartialEq, Reflect)]
#[reflect(Default, Debug, PartialEq, Clone)]
pub struct SpawnedScene {
    /// Shape id to entity.
    pub shapes: HashMap<u64, Entity>,
    /// The entity of each IK chain, in the order of the file's `ik` list.
    pub ik_chains: Vec<Entity>,
}

impl SpawnedScene {
    /// Every entity spawned (shapes, then chains).
    pub fn entities(&self) -> impl Iterator<Item = Entity> + '_ {
        self.shapes
            .values()
            .copied()
            .chain(self.ik_chains.iter().copied())
    }
}

/// Converts a geometry record to the shape component.
pub fn shape_of(geometry: &Geometry) -> Shape {
    match *geometry {
        Geometry::Quad { vertices } => Shape::Quad {
            vertices: vertices.map(Vec2::from),
        },
        Geometry::Ellipse { center, radii } => Shape::Ellipse {
            center: center.into(),
            radii: radii.into(),
        },
    }
}

/// Converts the shape component to a geometry record.
pub fn geometry_of(shape: &Shape) -> Geometry {
    match *shape {
        Shape::Quad { vertices } => Geometry::Quad {
            vertices: vertices.map(|v| v.to_array()),
        },
        Shape::Ellipse { center, radii } => Geometry::Ellipse {
            center: center.to_array(),
            radii: radii.to_array(),
        },
    }
}

/// Converts a transform record to a `Transform` (translation `z` = stacking, rotation about `z`).
pub fn transform_of(t: &TransformRecord) -> Transform {
    Transform {
        translation: Vec3::new(t.translation[0], t.translation[1], t.z),
        rotation: Quat::from_rotation_z(t.rotation),
        scale: Vec3::new(t.scale[0], t.scale[1], 1.0),
    }
}

/// Converts a `Transform` to a record; `angle` is the unwrapped rotation if known (see
/// [`RotationAngle`]).
pub fn transform_record(t: &Transform, angle: Option<f32>) -> TransformRecord {
    let rotation = match angle {
        Some(a) if Quat::from_rotation_z(a) == t.rotation => a,
        _ => t.rotation.to_euler(EulerRot::ZYX).0,
    };
    TransformRecord {
        translation: [t.translation.x, t.translation.y],
        z: t.translation.z,
        rotation,
        scale: [t.scale.x, t.scale.y],
    }
}

/// Converts a joint record to the IK component.
pub fn joint_of(joint: &JointRecord) -> Joint {
    match *joint {
        JointRecord::Revolute { limits } => Joint::Revolute {
            limits: limits.map(|[a, b]| (a, b)),
        },
        JointRecord::Prismatic { axis, limits } => Joint::Prismatic {
            axis: axis.into(),
            limits: (limits[0], limits[1]),
        },
    }
}

/// Converts the IK component to a joint record.
pub fn joint_record(joint: &Joint) -> JointRecord {
    match *joint {
        Joint::Revolute { limits } => JointRecord::Revolute {
            limits: limits.map(|(a, b)| [a, b]),
        },
        Joint::Prismatic { axis, limits } => JointRecord::Prismatic {
            axis: axis.to_array(),
            limits: [limits.0, limits.1],
        },
    }
}

/// The IK component of a chain record, its shapes' entities found by `entity_of`; `None` when one
/// of them is missing.
pub fn ik_chain_of(
    record: &IkRecord,
    entity_of: impl Fn(u64) -> Option<Entity>,
) -> Option<IkChain> {
    Some(
        IkChain::new(
            entity_of(record.root)?,
            entity_of(record.effector)?,
            entity_of(record.target)?,
        )
        .with_solver(solver_of(record.solver))
        .with_tolerance(record.tolerance)
        .with_max_iterations(record.max_iterations)
        .with_pinned_root(record.pinned_root),
    )
}

/// The record of an IK component, its entities' shape ids found by `id_of`; `None` when one of
/// them is not a shape.
pub fn ik_record_of(chain: &IkChain, id_of: impl Fn(Entity) -> Option<u64>) -> Option<IkRecord> {
    Some(IkRecord {
        root: id_of(chain.root)?,
        effector: id_of(chain.effector)?,
        target: id_of(chain.target)?,
        solver: solver_record(chain.solver),
        tolerance: chain.tolerance,
        max_iterations: chain.max_iterations,
        pinned_root: chain.pinned_root,
    })
}

fn solver_of(s: SolverRecord) -> IkSolver {
    match s {
        SolverRecord::Fabrik => IkSolver::Fabrik,
        SolverRecord::JacobianTranspose => IkSolver::JacobianTranspose,
        SolverRecord::DampedLeastSquares => IkSolver::DampedLeastSquares,
    }
}

fn solver_record(s: IkSolver) -> SolverRecord {
    match s {
        IkSolver::Fabrik => SolverRecord::Fabrik,
        IkSolver::JacobianTranspose => SolverRecord::JacobianTranspose,
        IkSolver::DampedLeastSquares => SolverRecord::DampedLeastSquares,
    }
}

/// The components a shape record puts on its entity (its joint and parent link apart): what
/// spawning a document, and an editor's undo of a delete, insert.
pub fn shape_components(
    s: &ShapeRecord,
) -> (
    ShapeId,
    Name,
    Shape,
    Fill,
    Transform,
    RotationAngle,
    PartImages,
) {
    (
        ShapeId(s.id),
        Name::new(s.name.clone()),
        shape_of(&s.geometry),
        Fill(Color::srgba(s.fill[0], s.fill[1], s.fill[2], s.fill[3])),
        transform_of(&s.transform),
        RotationAngle(s.transform.rotation),
        PartImages::of(&s.images),
    )
}

/// The images of an image part as its document lists them; empty on a flat shape. The one shown
/// is the first, or what the image channel keys (`inbetween_shapes::ShownImage`). The pixels
/// come as `inbetween_shapes::PartTextures`, set by whoever reads the files:
/// [`crate::InbetweenScenePlugin`] in a game, the editor from its image library.
#[derive(Component, Clone, Debug, Default, PartialEq, Eq, Reflect)]
#[reflect(Component, Default, Debug, PartialEq, Clone)]
pub struct PartImages(pub Vec<PartImage>);

/// One image of an image part (the document's [`ImageRecord`]).
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash, Reflect)]
#[reflect(Default, Debug, PartialEq, Clone)]
pub struct PartImage {
    /// Its name.
    pub name: String,
    /// The file, relative to the document's folder.
    pub path: String,
    /// The BLAKE3 hash of the file's bytes (hex), or empty.
    pub hash: String,
    /// The part of the file that is this image (`x, y, width, height` in pixels), or the whole.
    pub region: Option<[u32; 4]>,
}

impl PartImages {
    /// The component of a record's images.
    pub fn of(images: &[ImageRecord]) -> Self {
        PartImages(
            images
                .iter()
                .map(|i| PartImage {
                    name: i.name.clone(),
                    path: i.path.clone(),
                    hash: i.hash.clone(),
                    region: i.region,
                })
                .collect(),
        )
    }

    /// The records of these images.
    pub fn records(&self) -> Vec<ImageRecord> {
        self.0
            .iter()
            .map(|i| ImageRecord {
                name: i.name.clone(),
                path: i.path.clone(),
                hash: i.hash.clone(),
                region: i.region,
            })
            .collect()
    }

    /// The image `shown` picks (the last past the end), if this is an image part.
    pub fn shown(&self, shown: Option<&inbetween_shapes::ShownImage>) -> Option<&PartImage> {
        let i = shown.copied().unwrap_or_default().index(self.0.len())?;
        self.0.get(i)
    }
}

/// The record of a live shape: its authored pose (not what an IK chain solved it to), its
/// joint, and its parent's shape id as `parent_id` finds it. `None` for an entity that is not a
/// shape.
pub fn shape_record_of(
    entity: &EntityRef,
    parent_id: impl Fn(Entity) -> Option<u64>,
) -> Option<ShapeRecord> {
    let mut record = shape_record(
        entity.get::<ShapeId>()?,
        entity.get::<Shape>()?,
        entity.get::<Name>(),
        entity.get::<Transform>(),
        entity.get::<RotationAngle>(),
        entity.get::<Fill>(),
        entity.get::<Joint>(),
        entity.get::<ChildOf>().and_then(|c| parent_id(c.parent())),
        entity.get::<IkRestPose>(),
        entity.get::<PartImages>(),
    );
    if let Some(statics) = entity.get::<StaticValues>() {
        statics.keep_animated(&mut record, &TrackSet::of(entity));
    }
    Some(record)
}

#[allow(clippy::too_many_arguments)]
fn shape_record(
    id: &ShapeId,
    shape: &Shape,
    name: Option<&Name>,
    transform: Option<&Transform>,
    angle: Option<&RotationAngle>,
    fill: Option<&Fill>,
    joint: Option<&Joint>,
    parent: Option<u64>,
    rest: Option<&IkRestPose>,
    images: Option<&PartImages>,
) -> ShapeRecord {
    ShapeRecord {
        id: id.0,
        name: name.map(|n| n.as_str().to_owned()).unwrap_or_default(),
        parent,
        joint: joint.map(joint_record),
        transform: transform_record(
            &authored_transform(&transform.copied().unwrap_or_default(), rest),
            angle.map(|a| a.0),
        ),
        geometry: geometry_of(shape),
        fill: fill
            .copied()
            .unwrap_or_default()
            .0
            .to_srgba()
            .to_f32_array(),
        images: images.map(PartImages::records).unwrap_or_default(),
    }
}

/// Spawns a document with `commands`: one entity per shape (top-level shapes become children of
/// `root` when given, which also gets [`SceneInfo`]), one per IK chain. Validates first (an
/// invalid document, say with a parent cycle, would make a broken hierarchy), so a document
/// from [`crate::parse`] always spawns.
pub fn spawn_scene_commands(
    commands: &mut Commands,
    file: &SceneFile,
    root: Option<Entity>,
) -> Result<SpawnedScene, SceneError> {
    spawn_scene_sharing(commands, file, root, None)
}

/// [`spawn_scene_commands`] with the document's clips made once for every character spawned
/// from it (`library`: [`crate::clips::clip_library`] of `file`; `None` makes it here).
pub fn spawn_scene_sharing(
    commands: &mut Commands,
    file: &SceneFile,
    root: Option<Entity>,
    library: Option<std::sync::Arc<inbetween_keyframes::player::ClipLibrary>>,
) -> Result<SpawnedScene, SceneError> {
    file.validate().map_err(SceneError::Invalid)?;
    let mut spawned = SpawnedScene::default();
    spawned.shapes.reserve(file.shapes.len());
    for s in &file.shapes {
        let mut e = commands.spawn(shape_components(s));
        if let Some(joint) = &s.joint {
            e.insert(joint_of(joint));
        }
        spawned.shapes.insert(s.id, e.id());
    }
    // Each shape's tracks gathered into one set, then put on its entity at once.
    let mut sets: HashMap<u64, TrackSet> = HashMap::new();
    for (index, track) in file.tracks.iter().enumerate() {
        if !spawned.shapes.contains_key(&track.shape()) {
            continue;
        }
        let set = sets.entry(track.shape()).or_default();
        if let Err(e) = put_track(set, track) {
            return Err(SceneError::Invalid(vec![Problem {
                place: Place::Track {
                    index,
                    shape: track.shape(),
                    channel: track.channel(),
                    key: None,
                    part: None,
                },
                clip: None,
                kind: ProblemKind::Rejected {
                    reason: e.to_string(),
                },
                at: None,
            }]));
        }
    }
    let records: HashMap<u64, &ShapeRecord> = file.shapes.iter().map(|s| (s.id, s)).collect();
    for (id, set) in sets {
        if let Some(&entity) = spawned.shapes.get(&id) {
            let mut e = commands.entity(entity);
            if let Some(record) = records.get(&id) {
                e.insert(StaticValues::of(record, &set));
            }
            set.insert_with(&mut e);
        }
    }
    for s in &file.shapes {
        let parent = match s.parent {
            Some(p) => spawned.shapes.get(&p).copied(),
            None => root,
        };
        if let (Some(parent), Some(&child)) = (parent, spawned.shapes.get(&s.id)) {
            commands.entity(child).insert(ChildOf(parent));
        }
    }
    for chain in &file.ik {
        let Some(component) = ik_chain_of(chain, |id| spawned.shapes.get(&id).copied()) else {
            continue;
        };
        let mut entity = commands.spawn((Name::new("IK chain"), component));
        if let Some(root) = root {
            entity.insert(ChildOf(root));
        }
        spawned.ik_chains.push(entity.id());
    }
    if let Some(root) = root {
        let library =
            library.unwrap_or_else(|| std::sync::Arc::new(crate::clips::clip_library(file)));
        let targets = library
            .shapes
            .iter()
            .map(|id| spawned.shapes.get(id).copied())
            .collect();
        commands
            .entity(root)
            .insert((SceneInfo::of(file), Clips { library, targets }));
    }
    Ok(spawned)
}

/// [`spawn_scene_commands`] on a `World`, applied at once.
pub fn spawn_scene(
    world: &mut World,
    file: &SceneFile,
    root: Option<Entity>,
) -> Result<SpawnedScene, SceneError> {
    let spawned = spawn_scene_commands(&mut world.commands(), file, root);
    world.flush();
    spawned
}

/// What [`collect_scene`] reads and the header it writes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CollectSettings {
    /// Only shapes below this entity (through `Children`); every shape in the world when `None`.
    pub root: Option<Entity>,
    /// Page size to write.
    pub page_size: [f32; 2],
    /// Page colour to write (sRGBA).
    pub page_color: [f32; 4],
    /// Frame rate to write.
    pub fps: u32,
    /// Length to write.
    pub frames: u32,
    /// The editor's onion-skin settings to write (no component holds them).
    pub onion: OnionRecord,
}

impl CollectSettings {
    /// Collects every shape in the world, with the header of `file`.
    pub fn like(file: &SceneFile) -> Self {
        CollectSettings {
            root: None,
            page_size: file.page_size,
            page_color: file.page_color,
            fps: file.fps,
            frames: file.frames,
            onion: file.onion,
        }
    }

    /// The same settings, collecting below `root` only.
    pub fn below(mut self, root: Entity) -> Self {
        self.root = Some(root);
        self
    }
}

impl Default for CollectSettings {
    fn default() -> Self {
        CollectSettings::like(&SceneFile::default())
    }
}

/// Reads the shapes (entities with a `ShapeId` and a `Shape`), their tracks and the IK chains
/// between them back into a canonical document (see [`SceneFile::canonicalize`]).
///
/// A shape's `parent` is its `ChildOf` target when that is a collected shape, `None` otherwise;
/// a chain is written when its root, effector and target are all collected shapes. Missing
/// optional components take defaults (an unnamed shape has the name `""`).
pub fn collect_scene(world: &mut World, settings: &CollectSettings) -> SceneFile {
    let mut entities: Vec<Entity> = Vec::new();
    match settings.root {
        Some(root) => {
            let mut children = world.query::<&Children>();
            let mut stack = vec![root];
            let mut seen = std::collections::HashSet::new();
            while let Some(e) = stack.pop() {
                if !seen.insert(e) {
                    continue;
                }
                if e != root {
                    entities.push(e);
                }
                if let Ok(c) = children.get(world, e) {
                    stack.extend(c.iter());
                }
            }
        }
        None => {
            let mut all = world.query_filtered::<Entity, (With<ShapeId>, With<Shape>)>();
            entities.extend(all.iter(world));
        }
    }
    let mut shapes_q = world.query::<(
        &ShapeId,
        &Shape,
        Option<&Name>,
        Option<&Transform>,
        Option<&RotationAngle>,
        Option<&Fill>,
        Option<&Joint>,
        Option<&ChildOf>,
        Option<&IkRestPose>,
        Option<&StaticValues>,
        Option<&PartImages>,
    )>();
    let mut tracks_q = world.query::<TrackData>();
    let mut ids: HashMap<Entity, u64> = HashMap::with_capacity(entities.len());
    for &e in &entities {
        if let Ok((id, ..)) = shapes_q.get(world, e) {
            ids.insert(e, id.0);
        }
    }
    let mut file = SceneFile {
        format: FORMAT,
        page_size: settings.page_size,
        page_color: settings.page_color,
        fps: settings.fps,
        frames: settings.frames,
        shapes: Vec::with_capacity(ids.len()),
        tracks: Vec::new(),
        ik: Vec::new(),
        onion: settings.onion,
        // The world holds one clip's tracks; the caller keeps the others (an editor's clip list).
        ..SceneFile::default()
    };
    for &e in &entities {
        let Ok((id, shape, name, transform, angle, fill, joint, child_of, rest, statics, images)) =
            shapes_q.get(world, e)
        else {
            continue;
        };
        let mut record = shape_record(
            id,
            shape,
            name,
            transform,
            angle,
            fill,
            joint,
            child_of.and_then(|c| ids.get(&c.parent()).copied()),
            rest,
            images,
        );
        let tracks = tracks_q.get(world, e).ok().map(|t| TrackSet::of(&t));
        if let (Some(statics), Some(t)) = (statics, &tracks) {
            statics.keep_animated(&mut record, t);
        }
        file.shapes.push(record);
        if let Some(tracks) = tracks {
            push_track_records(&mut file.tracks, id.0, &tracks);
        }
    }
    let mut chains = world.query::<&IkChain>();
    file.ik.extend(
        chains
            .iter(world)
            .filter_map(|chain| ik_record_of(chain, |e| ids.get(&e).copied())),
    );
    file.canonicalize();
    file
}

/// The sides of a key's `components` values from its handle records.
fn sides_of(records: &[HandleRecord], components: usize) -> Vec<KeySides> {
    let mut sides = vec![KeySides::default(); components];
    put_handles(&mut sides, records);
    sides
}

fn inbetween_curves_info(channel: Channel) -> Option<ChannelInfo> {
    registry::entry(channel).map(|e| e.info)
}

/// A key's graph handles from its records (validation has checked the components; any other is
/// ignored). Sides not named stay `AutoClamped`.
fn handles_of<H: HandleSet>(records: &[HandleRecord]) -> H {
    let mut handles = H::default();
    put_handles(handles.sides_mut(), records);
    handles
}

/// Sets the sides `records` name (others stay as they are).
fn put_handles(sides_of: &mut [KeySides], records: &[HandleRecord]) {
    for &HandleRecord(component, side, spec) in records {
        let (kind, (dt, dv)) = match spec {
            HandleSpec::Auto => (HandleKind::Auto, (0.0, 0.0)),
            HandleSpec::Vector => (HandleKind::Vector, (0.0, 0.0)),
            HandleSpec::Aligned(dt, dv) => (HandleKind::Aligned, (dt, dv)),
            HandleSpec::Free(dt, dv) => (HandleKind::Free, (dt, dv)),
        };
        if let Some(sides) = sides_of.get_mut(component as usize) {
            *sides.get_mut(side) = Handle::new(kind, dt, dv);
        }
    }
}

/// The records of a key's graph handles: every side that is not `AutoClamped`, by component,
/// left before right (the offsets of the stored kinds only).
fn handle_records(handles: &[KeySides]) -> Vec<HandleRecord> {
    let mut out = Vec::new();
    for (c, sides) in handles.iter().enumerate() {
        for side in [Side::Left, Side::Right] {
            let h = sides.get(side);
            let spec = match h.kind {
                HandleKind::AutoClamped => continue,
                HandleKind::Auto => HandleSpec::Auto,
                HandleKind::Vector => HandleSpec::Vector,
                HandleKind::Aligned => HandleSpec::Aligned(h.dt, h.dv),
                HandleKind::Free => HandleSpec::Free(h.dt, h.dv),
            };
            out.push(HandleRecord(c as u32, side, spec));
        }
    }
    out
}

fn records_of<T: inbetween_keyframes::TrackValue, U>(
    track: &Track<T>,
    value: impl Fn(T) -> U,
) -> Vec<Key<U>> {
    track
        .records()
        .map(|k| {
            Key::new(k.frame, value(k.value), k.timing)
                .with_handles(handle_records(k.handles.sides()))
        })
        .collect()
}

/// Each shape's tracks of `records` (one clip's), as sets: what an editor puts on the shapes
/// when it opens another clip. A record the keyframes refuse is an error.
pub fn track_sets(records: &[TrackRecord]) -> Result<HashMap<u64, TrackSet>, KeyframeError> {
    let mut sets: HashMap<u64, TrackSet> = HashMap::new();
    for track in records {
        put_track(sets.entry(track.shape()).or_default(), track)?;
    }
    Ok(sets)
}

/// Puts the keyframe component a track record makes into `set` (the format's conversion, one arm
/// per record kind).
pub(crate) fn put_track(set: &mut TrackSet, track: &TrackRecord) -> Result<(), KeyframeError> {
    match track {
        TrackRecord::Translation {
            path,
            timing,
            keys,
            handles,
            continuity,
            ..
        } => {
            let keyed = Track::from_records(keys.iter().enumerate().map(|(i, k)| {
                let [handle_in, handle_out] = handles.get(i).copied().unwrap_or_default();
                let value = PathKey {
                    position: k.value.into(),
                    handle_in: handle_in.into(),
                    handle_out: handle_out.into(),
                };
                let mut graph: PathHandles = handles_of(&k.handles);
                graph.continuity = continuity.get(i).copied().unwrap_or_default();
                KeyRecord::new(
                    inbetween_keyframes::Key::new(k.frame, value, k.timing),
                    graph,
                )
            }))?;
            let mode = match timing {
                TimingMode::ByKeyTimes => TranslationTiming::ByKeyTimes,
                TimingMode::ConstantSpeed => TranslationTiming::ConstantSpeed,
                TimingMode::SpeedGraph(keys) => {
                    TranslationTiming::SpeedGraph(SpeedProfile::new(keys.clone()).map_err(
                        |_| KeyframeError::NonFiniteTiming {
                            frame: keys.first().map_or(0, |k| k.time as u32),
                        },
                    )?)
                }
            };
            set.put(
                TranslationTrack::from_track(keyed)
                    .with_path_kind(*path)?
                    .with_timing_mode(mode),
            );
        }
        TrackRecord::Keyed(k) => {
            // The reader only makes records of registered channels.
            let Some(entry) = registry::entry(k.channel) else {
                return Ok(());
            };
            let keys = k
                .keys
                .numbered()
                .into_iter()
                .map(|(frame, value, timing, handles)| NumberKey {
                    sides: sides_of(handles, value.len()),
                    frame,
                    value,
                    timing,
                })
                .collect();
            set.put_any((entry.from_keys)(keys)?);
        }
    }
    Ok(())
}

/// Appends the records of a shape's keyframe components, in channel order.
fn push_track_records(out: &mut Vec<TrackRecord>, shape: u64, set: &TrackSet) {
    if let Some(t) = set.get::<TranslationTrack>() {
        let keys = t.keys();
        let mut handles: Vec<[[f32; 2]; 2]> = keys
            .keys()
            .iter()
            .map(|k| [k.value.handle_in.to_array(), k.value.handle_out.to_array()])
            .collect();
        if handles.iter().flatten().flatten().all(|&h| h == 0.0) {
            handles.clear();
        }
        let mut continuity: Vec<_> = keys.records().map(|k| k.handles.continuity).collect();
        if continuity.iter().all(|c| *c == Default::default()) {
            continuity.clear();
        }
        out.push(TrackRecord::Translation {
            shape,
            path: t.path_kind(),
            timing: match t.timing_mode() {
                TranslationTiming::ByKeyTimes => TimingMode::ByKeyTimes,
                TranslationTiming::ConstantSpeed => TimingMode::ConstantSpeed,
                TranslationTiming::SpeedGraph(profile) => {
                    TimingMode::SpeedGraph(profile.keys().to_vec())
                }
            },
            keys: records_of(keys, |p: PathKey| p.position.to_array()),
            handles,
            continuity,
        });
    }
    for channel in set.channels() {
        let (Some(track), Some(info)) = (set.track(channel), inbetween_curves_info(channel)) else {
            continue;
        };
        if channel == Channel::Translation {
            continue;
        }
        let keys = track.number_keys().into_iter().map(|k| {
            let handles = handle_records(&k.sides);
            (k.frame, k.value, k.timing, handles)
        });
        out.push(TrackRecord::keyed(
            channel,
            shape,
            KeyList::from_numbered(info.kind, keys),
        ));
    }
}
